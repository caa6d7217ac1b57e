//! Models scored on free-running records (`pmm validate`): each record simulated on its
//! own rudder and propeller history from its own approach, at the model's scale, and
//! measured the same way as the record.

use super::error::{approach_warning, check_particulars, FreeError};
use crate::coefficients::CoefficientFile;
use crate::ingest::free::{FreeCampaign, FreeRecord, FreeUse};
use crate::simulate::output::Measures;
use crate::simulate::{Maneuver, Measured, Run, RunOptions, ShipModel, State};

/// A model to score: its label and its coefficient files (summed, as the simulator
/// takes them).
#[derive(Debug, Clone)]
pub struct FreeModel {
    /// The label tables and figures use.
    pub label: String,
    /// The files.
    pub files: Vec<CoefficientFile>,
}

/// Options of a validation.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationOptions {
    /// The simulator's run options (step, integrator, gear); the step is replaced by
    /// each record's sampling step at the model's scale, duration and start by the
    /// record's.
    pub run: RunOptions,
}

/// One model on one record.
#[derive(Debug, Clone)]
pub struct Score {
    /// The model's label.
    pub model: String,
    /// Its run on the record's rudder history (at the model's scale).
    pub run: Run,
    /// Its measures, as the record's maneuver defines them.
    pub measures: Measures,
    /// The zig-zag's overshoots: (angle \[deg\], time \[s after execute\]).
    pub overshoots: Vec<(f64, f64)>,
    /// RMS heading error over the record \[deg\].
    pub rms_psi_deg: f64,
    /// RMS yaw-rate error over the record \[deg/s\].
    pub rms_r_deg_s: f64,
    /// Distance between the simulated and the measured position at the record's end,
    /// in ship lengths.
    pub position_error_l: f64,
    /// The run stayed within the model's envelope and did not diverge.
    pub valid: bool,
}

/// Every model on one record.
#[derive(Debug, Clone)]
pub struct RecordValidation {
    /// The record's id.
    pub id: String,
    /// Train or validate.
    pub use_: FreeUse,
    /// The maneuver the record shows.
    pub maneuver: Maneuver,
    /// λ that carried the record to the models' scale.
    pub scale: f64,
    /// The record from execute, at the models' scale.
    pub measured: Run,
    /// Its measures.
    pub measured_measures: Measures,
    /// Its overshoots: (angle \[deg\], time \[s after execute\]).
    pub measured_overshoots: Vec<(f64, f64)>,
    /// One score per model, in the order given.
    pub scores: Vec<Score>,
}

/// A validation: every model on every record.
#[derive(Debug, Clone)]
pub struct Validation {
    /// The models' labels.
    pub models: Vec<String>,
    /// The models' Lpp \[m\] (one scale for all).
    pub lpp: f64,
    /// One entry per record, in manifest order.
    pub records: Vec<RecordValidation>,
    /// Physics warnings (approach speeds off U0, runs leaving the envelope).
    pub warnings: Vec<String>,
}

/// A record's states at its own scale (SI, radians): the measured u, v, r where the
/// record gives them, else the track's rates (local least-squares lines over ±0.05 L/U).
pub fn record_states(rec: &FreeRecord) -> Vec<State> {
    let n = rec.len();
    let h = rec.step().max(f64::MIN_POSITIVE);
    let u_app = rec.approach_speed().max(1e-6);
    let half = ((0.05 * rec.lpp / u_app / h).round() as usize).clamp(2, 50);
    let slope = |x: &[f64], k: usize| -> f64 {
        let (a, b) = (k.saturating_sub(half), (k + half).min(n - 1));
        let m = (b - a + 1) as f64;
        let tm = rec.t[a..=b].iter().sum::<f64>() / m;
        let xm = x[a..=b].iter().sum::<f64>() / m;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (t, xi) in rec.t[a..=b].iter().zip(&x[a..=b]) {
            sxy += (t - tm) * (xi - xm);
            sxx += (t - tm).powi(2);
        }
        if sxx > 0.0 {
            sxy / sxx
        } else {
            0.0
        }
    };
    (0..n)
        .map(|k| {
            let (dx, dy) = (slope(&rec.x0, k), slope(&rec.y0, k));
            let (sn, cs) = rec.psi[k].sin_cos();
            let pick = |m: &Option<Vec<f64>>, derived: f64| m.as_ref().map_or(derived, |v| v[k]);
            State {
                t: rec.t[k],
                x0: rec.x0[k],
                y0: rec.y0[k],
                psi: rec.psi[k],
                u: pick(&rec.u, cs * dx + sn * dy),
                v: pick(&rec.v, -sn * dx + cs * dy),
                r: pick(&rec.r, slope(&rec.psi, k)),
                delta: rec.delta[k],
            }
        })
        .collect()
}

/// The maneuver as people name it: "20°/5° zig-zag, starboard first".
pub fn maneuver_text(m: &Maneuver) -> String {
    let side = |a: f64| if a < 0.0 { "starboard" } else { "port" };
    match *m {
        Maneuver::ZigZag(crate::simulate::ZigZag { angle, heading }) => format!(
            "{}°/{}° zig-zag, {} first",
            degrees(angle),
            degrees(heading),
            side(angle)
        ),
        Maneuver::Turning(crate::simulate::Turning { angle }) => {
            format!("{}° turn to {}", degrees(angle), side(angle))
        }
        _ => "a rudder schedule".into(),
    }
}

/// An angle in whole degrees where it is within 0.1° of one (a gear's 19.98° for the
/// ordered 20°), else to 0.1°.
fn degrees(a: f64) -> String {
    let d = a.abs().to_degrees();
    if (d - d.round()).abs() <= 0.1 {
        crate::core::text::num(d.round())
    } else {
        crate::core::text::fixed(d, 1)
    }
}

/// What a record shows, for people (`pmm inspect` on a free-running manifest): its
/// duration and rate, the maneuver it is read as (turn or zig-zag, angles, first side),
/// its approach speed and rudder, and its overshoots or turning measures, at its own
/// scale.
///
/// # Errors
/// A record without a maneuver (the rudder never moves).
pub fn describe(rec: &FreeRecord) -> Result<Vec<String>, FreeError> {
    use crate::core::text::{fixed, num_sig};
    let m = Measured::from_states(&rec.path, record_states(rec))?;
    let maneuver = m.maneuver();
    let st = &m.run.states;
    let s0 = st[0];
    let mut out = vec![
        format!(
            "{} ({}, {}): {} samples over {} s, every {} s ({} Hz); Lpp {} m",
            rec.id,
            rec.path.display(),
            rec.format.word(),
            rec.len(),
            fixed(rec.t[rec.len() - 1] - rec.t[0], 2),
            num_sig(rec.step(), 3),
            num_sig(1.0 / rec.step(), 3),
            num_sig(rec.lpp, 4)
        ),
        format!(
            "  {}; execute at t = {} s",
            maneuver_text(&maneuver),
            fixed(m.execute_s, 2)
        ),
        format!(
            "  approach: U = {} m/s (u {} m/s, v {} m/s, r {} deg/s), δ = {} deg",
            num_sig(s0.speed(), 4),
            num_sig(s0.u, 4),
            num_sig(s0.v, 3),
            num_sig(s0.r.to_degrees(), 3),
            fixed(s0.delta.to_degrees(), 2)
        ),
    ];
    match maneuver {
        Maneuver::ZigZag(_) => {
            let os = overshoots(st, &maneuver);
            if os.is_empty() {
                out.push("  no overshoot: the record ends before the heading is back through the other check".into());
            }
            for (k, (a, t)) in os.iter().enumerate() {
                out.push(format!(
                    "  overshoot {}: {} deg at t = {} s",
                    k + 1,
                    fixed(*a, 2),
                    fixed(*t, 1)
                ));
            }
        }
        _ => {
            let t = crate::simulate::turning_metrics(&m.run, rec.lpp, s0.speed());
            let m_or = |x: Option<f64>| x.map_or_else(|| "–".to_string(), |v| fixed(v, 2));
            out.push(format!(
                "  advance {} m, transfer {} m, tactical diameter {} m, steady diameter {} m, U/U0 {}",
                m_or(t.advance_m),
                m_or(t.transfer_m),
                m_or(t.tactical_diameter_m),
                fixed(t.turning_diameter_m, 2),
                fixed(t.speed_ratio, 3)
            ));
        }
    }
    Ok(out)
}

/// The value of a run's channel at time t (linear between states; the ends held).
pub(crate) fn at(states: &[State], t: f64, f: impl Fn(&State) -> f64) -> f64 {
    let k = states.partition_point(|s| s.t < t);
    if k == 0 {
        return f(&states[0]);
    }
    if k >= states.len() {
        return f(&states[states.len() - 1]);
    }
    let (a, b) = (&states[k - 1], &states[k]);
    let w = (t - a.t) / (b.t - a.t);
    f(a) + w * (f(b) - f(a))
}

/// A zig-zag's overshoots as (angle \[deg\], time \[s after execute\]): the heading's
/// extreme beyond the check after each check, until the heading comes back through the
/// check on the other side (the definitions of [`crate::simulate::zigzag_metrics`]),
/// on the states; the record and every model are measured by this one rule.
pub(crate) fn overshoots(states: &[State], maneuver: &Maneuver) -> Vec<(f64, f64)> {
    let Maneuver::ZigZag(crate::simulate::ZigZag { angle, heading }) = *maneuver else {
        return Vec::new();
    };
    let mut side = -angle.signum();
    let mut out = Vec::new();
    let mut k = 0;
    while k < states.len() {
        // The next check on this side.
        let Some(c) = states[k..].iter().position(|s| side * s.psi >= heading) else {
            break;
        };
        let start = k + c;
        // Until the heading is back through the other check.
        let Some(e) = states[start..]
            .iter()
            .position(|s| side * s.psi <= -heading)
        else {
            break; // the record ends before the heading is back: no overshoot measured
        };
        let end = start + e;
        let peak = (start..end)
            .max_by(|&a, &b| (side * states[a].psi).total_cmp(&(side * states[b].psi)))
            .unwrap_or(start);
        out.push((
            (side * states[peak].psi - heading).to_degrees(),
            states[peak].t,
        ));
        side = -side;
        k = end;
    }
    out
}

/// The RMS heading error \[deg\] of a simulated run against a measured one.
pub(crate) fn rms_psi(states: &[State], sim: &[State]) -> f64 {
    rms(states, sim, |s| s.psi).to_degrees()
}

fn rms(states: &[State], sim: &[State], f: impl Fn(&State) -> f64 + Copy) -> f64 {
    let n = states.len().max(1) as f64;
    (states
        .iter()
        .map(|s| (at(sim, s.t, f) - f(s)).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The propeller rate history of a record at the model's scale, from its time
/// `from` on (times shifted to start there), relative to its rate at `from`, on the
/// model's own rate: the model's propeller is not the record's, so the record's
/// relative changes are applied to the model's self-propulsion rate. The model as it
/// is where the record gives no rate, it does not vary by 1 %, or the model has no
/// MMG propeller.
pub(crate) fn with_rate_history(model: &ShipModel, rec: &FreeRecord, from: f64) -> ShipModel {
    let mut model = model.clone();
    let (Some(n), Some(mmg)) = (rec.n.as_ref(), model.mmg.as_mut()) else {
        return model;
    };
    let k0 = rec.t.iter().position(|&t| t >= from).unwrap_or(0);
    let n0 = n[k0];
    if n0.abs() <= 1e-9 || n.iter().all(|x| (x / n0 - 1.0).abs() <= 0.01) {
        return model;
    }
    let base = mmg.block.propeller.rps;
    mmg.block.propeller.rps_commands = rec
        .t
        .iter()
        .zip(n)
        .skip(k0)
        .map(|(t, x)| [t - from, base * x / n0])
        .collect();
    model
}

/// Scores every model on every record of `campaign`.
///
/// # Errors
/// Models of different lengths, ship particulars that disagree with the records' body,
/// a record without a maneuver, a zig-zag record that ends before its first
/// overshoot, a model the simulator refuses.
pub fn validate(
    models: &[FreeModel],
    campaign: &FreeCampaign,
    opts: &ValidationOptions,
) -> Result<Validation, FreeError> {
    let ships: Vec<ShipModel> = models
        .iter()
        .map(|m| ShipModel::from_files(&m.files))
        .collect::<Result<_, _>>()?;
    let Some(first) = ships.first() else {
        return Err(FreeError::input(
            "no model to validate",
            "name at least one coefficient file",
        ));
    };
    let lpp = first.lpp;
    for (m, s) in models.iter().zip(&ships) {
        if (s.lpp / lpp - 1.0).abs() > 1e-6 {
            return Err(FreeError::input(
                format!(
                    "the models are at two scales (Lpp {} m and {} m of {})",
                    crate::core::text::num(lpp),
                    crate::core::text::num(s.lpp),
                    m.label
                ),
                "validate models of one scale together (pmm scale carries a model to another)",
            ));
        }
        check_particulars(&campaign.tested, &m.files[0].ship, &m.label)?;
    }
    let mut warnings = Vec::new();
    let mut records = Vec::new();
    for rec in &campaign.records {
        records.push(validate_record(models, &ships, rec, opts, &mut warnings)?);
    }
    Ok(Validation {
        models: models.iter().map(|m| m.label.clone()).collect(),
        lpp,
        records,
        warnings,
    })
}

fn validate_record(
    models: &[FreeModel],
    ships: &[ShipModel],
    rec: &FreeRecord,
    opts: &ValidationOptions,
    warnings: &mut Vec<String>,
) -> Result<RecordValidation, FreeError> {
    let lambda = ships[0].lpp / rec.lpp;
    let scaled = rec.froude_scaled(lambda);
    let measured = Measured::from_states(&rec.path, record_states(&scaled))?;
    let maneuver = measured.maneuver();
    let measured_overshoots = overshoots(&measured.run.states, &maneuver);
    if matches!(maneuver, Maneuver::ZigZag(_)) && measured_overshoots.is_empty() {
        return Err(FreeError::input(
            format!(
                "record `{}` ({}): the zig-zag record ends before its first overshoot",
                rec.id,
                rec.path.display()
            ),
            "give the whole record (at least to the second rudder order), or leave it out",
        ));
    }
    let mut scores = Vec::new();
    let mut measured_measures = None;
    for (m, ship) in models.iter().zip(ships) {
        if let Some(w) = approach_warning(rec, lambda, ship.u0, &m.label) {
            warnings.push(w);
        }
        let ship = with_rate_history(ship, &scaled, measured.execute_s);
        let mut run_opts = opts.run.clone();
        run_opts.step = rec.step() * lambda.sqrt();
        let b = measured.beside(&ship, &maneuver, &run_opts)?;
        let st = &measured.run.states;
        let sim = &b.run.states;
        let (Some(end), Some(sim_end)) = (st.last(), sim.last()) else {
            continue;
        };
        let last = |f: fn(&State) -> f64| at(sim, end.t, f);
        let position_error_l = (last(|s| s.x0) - end.x0).hypot(last(|s| s.y0) - end.y0) / ship.lpp;
        if !b.simulated.valid || sim_end.t < end.t - 1e-6 {
            warnings.push(format!(
                "record `{}`: {} is not valid on it (it diverged or left what its data support); its scores are shown, not used",
                rec.id, m.label
            ));
        }
        scores.push(Score {
            model: m.label.clone(),
            overshoots: overshoots(sim, &maneuver),
            rms_psi_deg: rms(st, sim, |s| s.psi).to_degrees(),
            rms_r_deg_s: rms(st, sim, |s| s.r).to_degrees(),
            position_error_l,
            valid: b.simulated.valid,
            measures: b.simulated,
            run: b.run,
        });
        measured_measures.get_or_insert(b.measured);
    }
    Ok(RecordValidation {
        id: rec.id.clone(),
        use_: rec.use_,
        maneuver,
        scale: lambda,
        measured_measures: measured_measures.expect("at least one model"),
        measured: measured.run,
        measured_overshoots,
        scores,
    })
}

#[cfg(test)]
mod tests {
    use super::{at, overshoots, Maneuver, State};

    fn state(t: f64, psi: f64) -> State {
        State {
            t,
            x0: 0.0,
            y0: 0.0,
            psi,
            u: 1.0,
            v: 0.0,
            r: 0.0,
            delta: 0.0,
        }
    }

    #[test]
    fn overshoots_are_the_heading_extremes_after_each_check() {
        // ψ = 0.3 sin(t): checks at ±0.1 rad, extremes at π/2 and 3π/2.
        let st: Vec<State> = (0..1000)
            .map(|k| state(k as f64 * 0.01, 0.3 * (k as f64 * 0.01).sin()))
            .collect();
        let m = Maneuver::ZigZag(crate::simulate::ZigZag {
            angle: -0.1,
            heading: 0.1,
        });
        let o = overshoots(&st, &m);
        assert_eq!(o.len(), 3, "{o:?}");
        assert!(
            (o[0].1 - std::f64::consts::FRAC_PI_2).abs() < 0.011,
            "{o:?}"
        );
        assert!(
            (o[1].1 - 3.0 * std::f64::consts::FRAC_PI_2).abs() < 0.011,
            "{o:?}"
        );
        assert!((o[0].0 - 0.2f64.to_degrees()).abs() < 1e-3, "{o:?}");
    }

    #[test]
    fn interpolation_holds_the_ends() {
        let st = vec![state(0.0, 0.0), state(1.0, 1.0)];
        assert_eq!(at(&st, -1.0, |s| s.psi), 0.0);
        assert!((at(&st, 0.25, |s| s.psi) - 0.25).abs() < 1e-12);
        assert_eq!(at(&st, 2.0, |s| s.psi), 1.0);
    }
}
