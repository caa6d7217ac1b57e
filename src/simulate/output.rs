//! The one writer of simulation results: the measures of a run (`metrics.json`), its
//! states (`trajectory.csv`) and the lines printed for people. `pmm simulate`,
//! `pmm run` and the studies all use it, so every run has the same schema.
//!
//! `metrics.json` keys: `maneuver`, `description`, `step_s` (the integration step, or
//! the adaptive integrator's output step), `integrator`, `tolerance` (adaptive only:
//! `rtol`, `atol`, `max_step_lengths`), `rhs_evaluations`, `trim`
//! (`u_m_s`, `v_m_s`, `delta_rad`, `residual`, `iterations`), `valid`, `diverged`,
//! `envelope`, `share_outside_envelope`, the measures of the maneuver (SI units in the
//! key names: `advance_m`, `drift_deg`, ... as [`TurningMetrics`] and [`ZigZagMetrics`]),
//! `imo` (the criteria, only for a valid run), `thrusters` (state at the end) and
//! `azimuth_options`. A measure the run does not reach (no 180° turn, say) is left out,
//! never written as null.

use serde::Serialize;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

use super::crab::CrabMetrics;
use super::integrate::Integrator;
use super::maneuvers::Maneuver;
use super::maneuvers::{Figure, MeasureSet, Steering};
use super::measures::{Criterion, TurningMetrics, ZigZagMetrics};
use super::model::ShipModel;
use super::run::{Run, RunOptions};
use crate::coefficients::{write_atomic, ThrusterMode};
use crate::core::text::fixed;

/// The measures of a run and how to tell them to people.
#[derive(Debug, Clone)]
pub struct Measures {
    /// `metrics.json` (an object).
    pub metrics: Value,
    /// The maneuver's measures (None when the run gives none).
    pub set: Option<MeasureSet>,
    /// The figures the maneuver is read by, beyond the track and the histories.
    pub figures: Vec<Figure>,
    /// IMO criteria (empty when the run diverged: not judged).
    pub criteria: Vec<Criterion>,
    /// Lines for people: validity findings first, then the measures.
    pub lines: Vec<String>,
    /// The run did not diverge.
    pub valid: bool,
}

/// The maneuver in words, with the sign convention: "turning circle, δ = −30° (to
/// starboard; δ > 0 is rudder to port)".
pub fn describe(maneuver: &Maneuver) -> String {
    maneuver.logic().describe()
}

impl Measures {
    /// The turning measures (turning circles and schedules).
    pub fn turning(&self) -> Option<&TurningMetrics> {
        match &self.set {
            Some(MeasureSet::Turning(t)) => Some(t),
            _ => None,
        }
    }

    /// The zig-zag measures.
    pub fn zigzag(&self) -> Option<&ZigZagMetrics> {
        match &self.set {
            Some(MeasureSet::ZigZag(z)) => Some(z),
            _ => None,
        }
    }

    /// The crab measures.
    pub fn crab(&self) -> Option<&CrabMetrics> {
        match &self.set {
            Some(MeasureSet::Crab(c)) => Some(c),
            _ => None,
        }
    }
}

fn integrator_name(i: Integrator) -> &'static str {
    match i {
        Integrator::Euler => "euler",
        Integrator::Rk4 => "rk4",
        Integrator::Adaptive => "adaptive",
    }
}

/// How a thruster runs, in words: `steered`, `fixed at 30°`, `off`.
pub fn mode_text(m: ThrusterMode) -> String {
    match m {
        ThrusterMode::Steered => "steered".into(),
        ThrusterMode::Fixed(d) => format!("fixed at {}°", crate::core::text::num(d)),
        ThrusterMode::Off => "off".into(),
    }
}

fn insert_all(map: &mut Map<String, Value>, v: impl Serialize) {
    if let Ok(Value::Object(o)) = serde_json::to_value(v) {
        for (k, v) in o {
            map.insert(k, v);
        }
    }
}

/// Drops nulls (measures not reached, non-finite values) from an object, recursively.
fn no_nulls(v: Value) -> Value {
    match v {
        Value::Object(o) => Value::Object(
            o.into_iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| (k, no_nulls(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(no_nulls).collect()),
        v => v,
    }
}

/// The maneuver measures of a [`Measures`] alone (the turning or zig-zag keys of
/// metrics.json): what `metrics.json`'s `measured` object holds.
pub fn measures_only(m: &Measures) -> Value {
    let mut o = Map::new();
    if let Some(set) = &m.set {
        insert_all(&mut o, set);
    }
    no_nulls(Value::Object(o))
}

/// Measures a run of `maneuver` with `opts` on `model`.
pub fn measure(model: &ShipModel, maneuver: &Maneuver, opts: &RunOptions, run: &Run) -> Measures {
    let mut m = Map::new();
    let mut lines = run.validity.messages();
    let valid = run.validity.is_valid();
    header(maneuver, opts, run, &mut m, &mut lines);
    let logic = maneuver.logic();
    let mut measured = logic.measure(model, run);
    if !model.rigid_in_derivatives {
        let unusual =
            crate::simulate::body::unusual_body(model.mass, model.izz, model.xg, model.lpp);
        measured.warnings.extend(unusual);
    }
    if let Some(set) = &measured.set {
        insert_all(&mut m, set);
    }
    lines.extend(measured.lines);
    if !measured.warnings.is_empty() {
        m.insert("warnings".into(), json!(measured.warnings));
        lines.extend(measured.warnings);
    }
    let mut criteria: Vec<Criterion> = measured.criteria;
    if valid {
        for c in &criteria {
            lines.push(format!(
                "IMO MSC.137(76): {} — {} vs {}: {}",
                c.name,
                fixed(c.value, 3),
                fixed(c.limit, 3),
                if c.pass { "pass" } else { "FAIL" }
            ));
        }
    } else {
        criteria.clear();
        m.insert(
            "imo_note".into(),
            json!("not judged: the run diverged, so its measures are not valid"),
        );
    }
    m.insert("imo".into(), json!(criteria));
    match logic.steering() {
        Steering::Crab { side, .. } => {
            thrusters_at_end(&super::crab::abeam(model, side), run, &mut m, &mut lines)
        }
        _ => thrusters_at_end(model, run, &mut m, &mut lines),
    }
    let figures = measured
        .set
        .as_ref()
        .map_or_else(Vec::new, |set| logic.figures(set, run));
    Measures {
        metrics: no_nulls(Value::Object(m)),
        set: measured.set,
        figures,
        criteria,
        lines,
        valid,
    }
}

/// The keys and lines every run has: the maneuver, the integration, the trim and the
/// validity findings.
fn header(
    maneuver: &Maneuver,
    opts: &RunOptions,
    run: &Run,
    m: &mut Map<String, Value>,
    lines: &mut Vec<String>,
) {
    let valid = run.validity.is_valid();
    m.insert("maneuver".into(), json!(maneuver.logic().word()));
    m.insert("description".into(), json!(describe(maneuver)));
    m.insert("step_s".into(), json!(opts.step));
    m.insert("integrator".into(), json!(integrator_name(opts.integrator)));
    if opts.integrator == Integrator::Adaptive {
        let t = &opts.tolerance;
        m.insert(
            "tolerance".into(),
            json!({"rtol": t.rtol, "atol": t.atol, "max_step_lengths": t.max_step}),
        );
    }
    m.insert("rhs_evaluations".into(), json!(run.evaluations));
    if let Some(t) = &run.trim {
        m.insert(
            "trim".into(),
            json!({"u_m_s": t.u, "v_m_s": t.v, "delta_rad": t.delta, "residual": t.residual, "iterations": t.iterations}),
        );
        lines.insert(
            0,
            format!(
                "trimmed approach: u = {} m/s, v = {} m/s, δ = {}° (residual {}, {} Newton steps)",
                fixed(t.u, 4),
                fixed(t.v, 4),
                fixed(t.delta.to_degrees(), 3),
                crate::core::text::num_sig(t.residual, 2),
                t.iterations
            ),
        );
    }
    m.insert("valid".into(), json!(valid));
    m.insert("diverged".into(), json!(run.validity.diverged));
    m.insert("envelope".into(), json!(run.validity.envelope));
    m.insert("envelope_known".into(), json!(run.validity.envelope_known));
    m.insert(
        "share_outside_envelope".into(),
        json!(run.validity.share_outside),
    );
    if let Some(l) = &run.validity.low_speed {
        m.insert("low_speed".into(), json!(l));
    }
}

/// Each azimuth thruster's state at the end of the run: a line for people and the
/// `thrusters` and `azimuth_options` entries of `metrics.json`.
fn thrusters_at_end(
    model: &ShipModel,
    run: &Run,
    m: &mut Map<String, Value>,
    lines: &mut Vec<String>,
) {
    if !model.thrusters.is_empty() {
        if !run.validity.is_valid() {
            // The state a diverged run stopped in is no operating point of a thruster.
            m.insert(
                "thrusters_note".into(),
                json!("not reported: the run diverged"),
            );
            return;
        }
        if let Some(last) = run.states.last() {
            let mut list = Vec::new();
            for (k, th) in model.thrusters.iter().enumerate() {
                let t = model.thruster_state(k, last.u, last.v, last.r, last.delta, 0.0);
                let values = [
                    t.angle,
                    t.va,
                    t.crossflow,
                    t.inflow,
                    t.effective,
                    t.corrector,
                    t.force[0],
                    t.force[1],
                    t.force[2],
                ];
                if values.iter().any(|x| !x.is_finite()) {
                    lines.push(format!(
                        "thruster {}: its state at the end is not finite, so it is not reported",
                        th.name
                    ));
                    continue;
                }
                lines.push(format!(
                    "thruster {} ({}) at the end: azimuth {}°, cross-flow {} m/s (sway {}, yaw {}), inflow angle {}°, effective angle {}°, corrector {}, X {} kN, Y {} kN",
                    th.name,
                    mode_text(th.mode),
                    fixed(t.angle.to_degrees(), 2),
                    fixed(t.crossflow, 3),
                    fixed(t.sway_part, 3),
                    fixed(t.yaw_part, 3),
                    fixed(t.inflow.to_degrees(), 3),
                    fixed(t.effective.to_degrees(), 3),
                    fixed(t.corrector, 4),
                    fixed(t.force[0] / 1e3, 1),
                    fixed(t.force[1] / 1e3, 1)
                ));
                if let Some(o) = t.open_water {
                    let last = lines.last_mut().expect("just pushed");
                    last.push_str(&format!(
                        " (low-speed handover: Eq. 6.18 share {}, open-water J {}, thrust {} kN)",
                        fixed(o.eq_6_18_share, 3),
                        fixed(o.advance_ratio, 3),
                        fixed(o.thrust_n / 1e3, 1)
                    ));
                }
                list.push(json!({"name": th.name, "mode": th.mode, "end": t}));
            }
            m.insert("thrusters".into(), json!(list));
            m.insert("azimuth_options".into(), json!(model.azimuth));
        }
    }
}

/// The columns of `trajectory.csv` and of the Python package's `Simulation.trajectory`
/// (SI, radians): time, earth-fixed position, heading, body velocities, yaw rate,
/// rudder angle, drift angle and speed.
pub const TRAJECTORY_COLUMNS: [&str; 10] =
    ["t", "x0", "y0", "psi", "u", "v", "r", "delta", "beta", "U"];

/// One state as the values of [`TRAJECTORY_COLUMNS`].
pub fn trajectory_row(s: &super::model::State) -> [f64; 10] {
    [
        s.t,
        s.x0,
        s.y0,
        s.psi,
        s.u,
        s.v,
        s.r,
        s.delta,
        s.drift(),
        s.speed(),
    ]
}

/// `trajectory.csv`: the [`TRAJECTORY_COLUMNS`], one row per state, every number in
/// the shortest form that reads back to the same f64.
pub fn trajectory_csv(run: &Run) -> String {
    use std::fmt::Write as _;
    let mut csv = TRAJECTORY_COLUMNS.join(",") + "\n";
    for s in &run.states {
        let row = trajectory_row(s).map(|v| v.to_string());
        let _ = writeln!(csv, "{}", row.join(","));
    }
    csv
}

/// Writes `trajectory.csv` and `metrics.json` into `dir` (created), atomically;
/// `render` spells the options the texts of `metrics.json` name (a warning's
/// `⟨hold=600⟩`) as the front end that writes it does (`front::options::render`).
///
/// # Errors
/// The file system's, when `dir` cannot be created or a file written.
pub fn write(
    dir: &Path,
    run: &Run,
    measures: &Measures,
    render: impl Fn(&str) -> String,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let p = dir.join("trajectory.csv");
    write_atomic(&p, trajectory_csv(run).as_bytes())?;
    let m = dir.join("metrics.json");
    let text = serde_json::to_string_pretty(&measures.metrics).map_err(std::io::Error::other)?;
    write_atomic(&m, render(&text).as_bytes())?;
    Ok(vec![p, m])
}

/// The beam the track plot draws the ship's outline with: the first file's that gives
/// one, else L/6.5 (a typical L/B; the outline only, never the physics).
pub fn outline_beam(files: &[crate::coefficients::CoefficientFile], lpp: f64) -> f64 {
    files.iter().find_map(|f| f.ship.beam).unwrap_or(lpp / 6.5)
}
