//! A coefficient set carried to another ship length (`pmm scale`): the same
//! nondimensional derivatives (prime system), the speed Froude-similar by default
//! (U = U0 √λ, λ = L/L0), and the body's mass, inertia and x_G scaled so that m′, I′z
//! and x′G stay the same, unless given. Times scale with L/U (Froude: √λ), so the
//! steering gear's rate and lag, and the thrusters' rates, follow; the thrusters'
//! positions and diameters scale with λ, a tunnel thruster's speed table with U, and an
//! MMG block's propeller diameter (λ), rudder span (λ) and area (λ²) and propeller rate.
//!
//! ```
//! use pmm::coefficients::CoefficientFile;
//! use pmm::studies::scale::{scale, ScaleOptions};
//! let model = CoefficientFile::read(std::path::Path::new("fixtures/mariner/mariner.coefficients.json")).unwrap();
//! let l = model.ship.lpp;
//! let big = scale(&model, &ScaleOptions { lpp: 2.0 * l, ..Default::default() }).unwrap();
//! assert!((big.file.reference_speed - model.reference_speed * 2f64.sqrt()).abs() < 1e-12);
//! assert_eq!(big.file.derivatives["Yv"].nd, model.derivatives["Yv"].nd);
//! ```

use crate::coefficients::CoefficientFile;

/// Errors of scaling.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScaleError {
    /// A value that is not a positive finite number.
    #[error("{what} = {value}: give a positive number ({unit})")]
    NotPositive {
        /// Which value.
        what: &'static str,
        /// It, for people.
        value: String,
        /// Its unit.
        unit: &'static str,
    },
}

/// What to scale to; `None` keeps the Froude-similar (or the set's) value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScaleOptions {
    /// The new Lpp \[m\].
    pub lpp: f64,
    /// U0 \[m/s\] (default: Froude-similar, U0 √λ).
    pub speed: Option<f64>,
    /// Water density \[kg/m³\] (default: the set's).
    pub rho: Option<f64>,
    /// Mass \[kg\] (default: m′ kept).
    pub mass: Option<f64>,
    /// Yaw inertia \[kg m²\] (default: I′z kept).
    pub izz: Option<f64>,
    /// x_G \[m\] (default: x′G kept).
    pub xg: Option<f64>,
}

/// A scaled set and what changed, for people.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaled {
    /// The set at the new length.
    pub file: CoefficientFile,
    /// λ = L/L0.
    pub scale: f64,
    /// Notes (also appended to the file's `notes`).
    pub notes: Vec<String>,
}

/// The set at another length; see the module docs.
///
/// # Errors
/// [`ScaleError::NotPositive`] for a length, speed, density, mass or inertia that is not a positive finite number, or an x_G that is not finite.
pub fn scale(set: &CoefficientFile, o: &ScaleOptions) -> Result<Scaled, ScaleError> {
    let check = |what: &'static str, v: f64, unit: &'static str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(ScaleError::NotPositive {
                what,
                value: crate::core::text::num(v),
                unit,
            })
        }
    };
    let lpp = check("⟨lpp⟩", o.lpp, "m")?;
    let lambda = lpp / set.ship.lpp;
    let froude = set.reference_speed * lambda.sqrt();
    let speed = check("⟨speed⟩", o.speed.unwrap_or(froude), "m/s")?;
    let rho = check("⟨rho⟩", o.rho.unwrap_or(set.ship.rho), "kg/m³")?;
    for (what, v, unit) in [("⟨mass⟩", o.mass, "kg"), ("⟨izz⟩", o.izz, "kg m²")] {
        if let Some(v) = v {
            check(what, v, unit)?;
        }
    }
    if let Some(x) = o.xg.filter(|x| !x.is_finite()) {
        return Err(ScaleError::NotPositive {
            what: "⟨xg⟩",
            value: crate::core::text::num(x),
            unit: "m, finite",
        });
    }
    // Mass ∝ ρL³, inertia ∝ ρL⁵, time ∝ L/U.
    let density = rho / set.ship.rho;
    let time = (lpp / speed) / (set.ship.lpp / set.reference_speed);
    let mut f = set.clone();
    let s = &mut f.ship;
    s.lpp = lpp;
    s.rho = rho;
    s.mass = o.mass.or(s.mass.map(|m| m * density * lambda.powi(3)));
    s.izz = o.izz.or(s.izz.map(|i| i * density * lambda.powi(5)));
    s.xg = o.xg.or(s.xg.map(|x| x * lambda));
    s.beam = s.beam.map(|b| b * lambda);
    s.draft = s.draft.map(|d| d * lambda);
    f.reference_speed = speed;
    for d in f.derivatives.values_mut() {
        d.si = None;
    }
    scale_devices(&mut f, lambda, time);
    let mut notes = vec![format!(
        "scaled by pmm scale from Lpp {} m, U0 {} m/s (λ = {}): nondimensional values kept",
        crate::core::text::num_sig(set.ship.lpp, 6),
        crate::core::text::num_sig(set.reference_speed, 6),
        crate::core::text::num_sig(lambda, 6)
    )];
    if (speed / froude - 1.0).abs() > 1e-9 {
        notes.push(format!(
            "U0 {} m/s is not Froude-similar ({} m/s): the derivatives were measured at another Froude number",
            crate::core::text::num_sig(speed, 6),
            crate::core::text::num_sig(froude, 6)
        ));
    }
    if o.mass.is_some() || o.izz.is_some() || o.xg.is_some() {
        notes.push("mass, izz or xg given: m′, I′z or x′G differ from the set's".into());
    }
    let mut all: Vec<serde_json::Value> = match f.notes.take() {
        Some(serde_json::Value::Array(v)) => v,
        Some(other) => vec![other],
        None => Vec::new(),
    };
    all.extend(notes.iter().cloned().map(serde_json::Value::from));
    f.notes = Some(serde_json::Value::Array(all));
    f.name = format!(
        "{} at Lpp {} m",
        set.name,
        crate::core::text::num_sig(lpp, 6)
    );
    Ok(Scaled {
        file: f,
        scale: lambda,
        notes,
    })
}

/// The steering gear, the thrusters and the MMG block of `f` at scale `lambda` with time
/// scaled by `time`: lengths × λ, areas × λ², rates / time, speeds × λ / time; the
/// nondimensional parameters kept.
fn scale_devices(f: &mut CoefficientFile, lambda: f64, time: f64) {
    if let Some(r) = f.rudder.as_mut() {
        r.rate_max_degps /= time;
        r.time_constant_s *= time;
    }
    for t in &mut f.azimuth_thrusters {
        t.x_m *= lambda;
        t.y_m *= lambda;
        t.diameter_m *= lambda;
        t.rate_hz /= time;
    }
    // Speeds scale with L / time.
    let speed_scale = lambda / time;
    for t in &mut f.tunnel_thrusters {
        t.x_m *= lambda;
        t.y_m *= lambda;
        t.diameter_m *= lambda;
        t.rate_hz /= time;
        for p in &mut t.speed_table {
            p.speed_mps *= speed_scale;
            p.lever_m = p.lever_m.map(|x| x * lambda);
        }
    }
    if let Some(m) = f.mmg.as_mut() {
        // Lengths × λ, areas × λ², rates / time; the nondimensional parameters kept.
        let p = &mut m.propeller;
        p.diameter_m = p.diameter_m.scaled(lambda);
        p.rps /= time;
        for c in &mut p.rps_commands {
            c[0] *= time;
            c[1] /= time;
        }
        let r = &mut m.rudder;
        r.area_m2 = r.area_m2.scaled(lambda * lambda);
        r.height_m = r.height_m.scaled(lambda);
    }
}
