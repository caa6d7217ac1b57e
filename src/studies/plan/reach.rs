//! What each maneuver asks of the campaign: the prior simulated through it, and the
//! range of Δu′, v′, r′, β and δ its states reach (prime system of the prior's U0, as
//! the validity envelope of spec §3 is).

use super::error::PlanError;
use super::spec::ManeuverSpec;
use crate::coefficients::CoefficientFile;
use crate::simulate::setup::{ManeuverKind, Setup, Side};
use crate::simulate::{simulate, Maneuver, RunOptions, ShipModel};
use serde::Serialize;

/// The motion one maneuver reaches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reach {
    /// The maneuver's name.
    pub maneuver: String,
    /// Δu′ = (u − U0)/U0, lowest and highest.
    pub du: [f64; 2],
    /// Largest |v′| = |v|/U0.
    pub v: f64,
    /// Largest |r′| = |r|L/U0.
    pub r: f64,
    /// v′ at the state of largest |r′| (the sway that comes with the yaw in this turn).
    pub v_at_r: f64,
    /// Largest |β| \[deg\].
    pub beta_deg: f64,
    /// Largest |δ| \[deg\].
    pub delta_deg: f64,
    /// Whether the prior's run stayed valid (did not diverge).
    pub valid: bool,
    /// Why the prior's run stopped, when it diverged.
    pub messages: Vec<String>,
    /// The v′–r′ path, every tenth state (for the envelope figure).
    pub path: Vec<[f64; 2]>,
}

/// The simulator set-up of a planned maneuver.
///
/// # Errors
/// [`PlanError::Maneuver`] for a maneuver other than a turn or a zig-zag, a side other than starboard or port, or a rudder angle outside 1° to 90°.
pub fn setup(m: &ManeuverSpec) -> Result<Setup, PlanError> {
    let bad = maneuver_error(m);
    let maneuver = match m.maneuver.as_str() {
        "turning" => ManeuverKind::Turning,
        "zigzag" => ManeuverKind::ZigZag,
        other => {
            return Err(bad(format!(
                "`maneuver` is `{other}`; a plan predicts `turning` or `zigzag`"
            )))
        }
    };
    let side = match m.side.as_str() {
        "starboard" => Side::Starboard,
        "port" => Side::Port,
        other => {
            return Err(bad(format!(
                "`side` is `{other}`; write `starboard` or `port`"
            )))
        }
    };
    if !(m.rudder.is_finite() && (1.0..=90.0).contains(&m.rudder)) {
        return Err(bad(format!(
            "`rudder` is {}; give the angle in degrees, 1 to 90",
            m.rudder
        )));
    }
    Ok(Setup {
        maneuver,
        rudder: m.rudder,
        heading: m.heading,
        side,
        duration: m.duration,
        no_trim: m.no_trim,
        ..Setup::default()
    })
}

/// The measures of a planned maneuver in `metrics.json`, as the plan reports them: a
/// zig-zag's first and second overshoot, a turn's advance, tactical and turning
/// diameter.
pub fn measures(m: &ManeuverSpec) -> &'static [&'static str] {
    if m.maneuver == "zigzag" {
        &["overshoot1_deg", "overshoot2_deg"]
    } else {
        &["advance_m", "tactical_diameter_m", "turning_diameter_m"]
    }
}

/// The headline measure of a planned maneuver: the one whose variance the ranking
/// splits and the run-budget search scores (a zig-zag's first overshoot, a turn's
/// tactical diameter).
pub fn headline(m: &ManeuverSpec) -> &'static str {
    if m.maneuver == "zigzag" {
        "overshoot1_deg"
    } else {
        "tactical_diameter_m"
    }
}

/// An error of maneuver `m`.
pub fn maneuver_error(m: &ManeuverSpec) -> impl Fn(String) -> PlanError + '_ {
    move |message| PlanError::Maneuver {
        maneuver: m.name.clone(),
        message,
    }
}

/// The files of a planned maneuver (`model`, then its `with` files) with the set-up
/// applied, and the maneuver and run options they give.
///
/// # Errors
/// [`PlanError::Maneuver`] when a file cannot be read or the set-up does not apply.
pub fn maneuver_files(
    m: &ManeuverSpec,
    model: &CoefficientFile,
) -> Result<(Vec<CoefficientFile>, Maneuver, RunOptions), PlanError> {
    let bad = maneuver_error(m);
    let set = setup(m)?;
    let mut files = vec![model.clone()];
    for w in &m.with {
        files.push(CoefficientFile::read(w).map_err(|e| bad(e.to_string()))?);
    }
    let files = set.apply(files).map_err(|e| bad(e.to_string()))?;
    let (maneuver, opts) = set.plan(&files).map_err(|e| bad(e.to_string()))?;
    Ok((files, maneuver, opts))
}

/// Simulates the prior through one maneuver and measures what it reaches.
///
/// # Errors
/// [`PlanError::Maneuver`] when a file cannot be read or the prior cannot be simulated.
pub fn reach(prior: &CoefficientFile, m: &ManeuverSpec) -> Result<Reach, PlanError> {
    let bad = maneuver_error(m);
    let (files, maneuver, opts) = maneuver_files(m, prior)?;
    let model = ShipModel::from_files(&files).map_err(|e| bad(e.to_string()))?;
    let run = simulate(&model, &maneuver, &opts).map_err(|e| bad(e.to_string()))?;
    let u0 = prior.reference_speed;
    let l = prior.ship.lpp;
    let mut r = Reach {
        maneuver: m.name.clone(),
        du: [0.0, 0.0],
        v: 0.0,
        r: 0.0,
        v_at_r: 0.0,
        beta_deg: 0.0,
        delta_deg: 0.0,
        valid: run.validity.is_valid(),
        // Only the divergence matters here: the prior's own envelope is what the plan
        // replaces.
        messages: run
            .validity
            .diverged
            .iter()
            .map(|d| format!("DIVERGED: {d}"))
            .collect(),
        path: Vec::new(),
    };
    for (k, s) in run.states.iter().enumerate() {
        let (du, v, rp) = ((s.u - u0) / u0, s.v / u0, s.r * l / u0);
        r.du = [r.du[0].min(du), r.du[1].max(du)];
        r.v = r.v.max(v.abs());
        if rp.abs() > r.r {
            r.r = rp.abs();
            r.v_at_r = v * rp.signum();
        }
        r.beta_deg = r.beta_deg.max(s.drift().to_degrees().abs());
        r.delta_deg = r.delta_deg.max(s.delta.to_degrees().abs());
        if k % 10 == 0 {
            r.path.push([v, rp]);
        }
    }
    Ok(r)
}
