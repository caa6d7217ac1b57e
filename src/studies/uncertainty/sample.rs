//! One sample of a study: a derivative set simulated, its measures read, its state on the band times.

use crate::coefficients::CoefficientFile;
use crate::simulate::{output, simulate, Maneuver, Run, RunOptions, ShipModel};
use crate::studies::uncertainty::types::SampleStatus;

/// The numeric measures of a run, keyed as in metrics.json (whatever the maneuver:
/// its [`crate::simulate::MeasureSet`]'s scalar keys; a nested object's as
/// `object.key`, a pull-out's `first.r_residual_deg_s`; arrays are curves, not
/// measures).
pub(crate) fn measures_of(m: &output::Measures) -> Vec<(String, f64)> {
    fn scalars(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
        if let serde_json::Value::Object(o) = v {
            for (k, v) in o {
                let key = [prefix, k].join(if prefix.is_empty() { "" } else { "." });
                match v.as_f64().filter(|x| x.is_finite()) {
                    Some(x) => out.push((key, x)),
                    None => scalars(&key, v, out),
                }
            }
        }
    }
    let mut out = Vec::new();
    scalars("", &output::measures_only(m), &mut out);
    out
}

/// Simulates one model: (status, measures, band states).
pub(crate) fn run_one(
    file: &CoefficientFile,
    maneuver: &Maneuver,
    opts: &RunOptions,
    keys: &[String],
    band_t: &[f64],
) -> (SampleStatus, Vec<Option<f64>>, Vec<[f64; 7]>) {
    let none = || vec![None; keys.len()];
    let Ok(model) = ShipModel::from_file(file) else {
        return (SampleStatus::Failed, none(), Vec::new());
    };
    let Ok(run) = simulate(&model, maneuver, opts) else {
        return (SampleStatus::Failed, none(), Vec::new());
    };
    if !run.validity.is_valid() {
        return (SampleStatus::Diverged, none(), Vec::new());
    }
    let m = output::measure(&model, maneuver, opts, &run);
    let got = measures_of(&m);
    let values = keys
        .iter()
        .map(|k| got.iter().find(|(g, _)| g == k).map(|(_, v)| *v))
        .collect();
    let outside = !run.validity.envelope.is_empty();
    let status = if outside {
        SampleStatus::Outside
    } else {
        SampleStatus::Used
    };
    (status, values, band_states(&run, band_t))
}

/// States at the band times (nearest state at or before each).
pub(in crate::studies::uncertainty) fn band_states(run: &Run, band_t: &[f64]) -> Vec<[f64; 7]> {
    let st = &run.states;
    band_t
        .iter()
        .filter_map(|&t| {
            let k = st.partition_point(|s| s.t <= t + 1e-9).checked_sub(1)?;
            let s = &st[k];
            Some([
                s.t,
                s.x0,
                s.y0,
                s.psi.to_degrees(),
                s.speed(),
                s.r.to_degrees(),
                s.drift().to_degrees(),
            ])
        })
        .collect()
}
