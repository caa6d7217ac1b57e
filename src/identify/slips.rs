//! Unit and scale slips: a run whose forces are off the others' by one of the factors
//! people slip by (kN for N, kgf or lbf for N, and the reverse). When runs of a group
//! contradict each other, each run's forces are divided in turn by each factor and the
//! group identified again; a single run and factor that make every run consistent is the
//! slip, and the warning names that run (the runs it spoiled through their shared terms,
//! as a sway run spoils the sway-yaw runs from which its Y′v is subtracted, are cleared).

use crate::identify::checks::inconsistent_runs;
use crate::identify::groups::{build_groups, identify_group};
use crate::identify::report::IdentifyOptions;
use crate::identify::report::{Warning, WarningKind};
use crate::identify::run_fit::RunFit;

/// The factors of the common slips: (factor the record is too large by, the slip).
pub const SLIPS: [(f64, &str); 6] = [
    (
        1000.0,
        "forces in N labelled kN (or moments in N·m labelled kN·m)",
    ),
    (
        1e-3,
        "forces in kN labelled N (or moments in kN·m labelled N·m)",
    ),
    (9.80665, "forces in N read as kgf"),
    (1.0 / 9.80665, "forces in kgf read as N"),
    (4.448_221_615_260_5, "forces in N read as lbf"),
    (1.0 / 4.448_221_615_260_5, "forces in lbf read as N"),
];

/// `fit` with its forces and moments divided by `k`.
fn scaled(fit: &RunFit, k: f64) -> RunFit {
    let mut f = fit.clone();
    for c in 0..3 {
        let ls = &mut f.fits[c];
        ls.series.a0 /= k;
        ls.series.a.iter_mut().for_each(|x| *x /= k);
        ls.series.b.iter_mut().for_each(|x| *x /= k);
        ls.residual_rms /= k;
        ls.signal_rms /= k;
        ls.sigma2 /= k * k;
        f.window_values[c].iter_mut().for_each(|x| *x /= k);
    }
    f
}

/// The runs of the group of `fits` (one configuration, one speed) that contradict it.
fn contradicting(fits: &[RunFit], lpp: f64, rho: f64, opts: &IdentifyOptions) -> Option<usize> {
    let mut errors = Vec::new();
    let groups = build_groups(fits, &[], &mut errors);
    let [g] = groups.as_slice() else {
        return None;
    };
    let mut ignored = Vec::new();
    let r = identify_group(g, lpp, rho, &opts.thresholds, &mut ignored).ok()?;
    Some(inconsistent_runs(g, &r, fits).len())
}

/// Replaces the inconsistency warnings of each group whose contradiction one run's unit
/// slip explains with one warning on that run.
pub(super) fn slip_warnings(
    fits: &[RunFit],
    lpp: f64,
    rho: f64,
    opts: &IdentifyOptions,
    warnings: &mut Vec<Warning>,
) {
    let flagged: Vec<String> = warnings
        .iter()
        .filter(|w| w.kind == WarningKind::Inconsistent)
        .filter_map(|w| w.run.clone())
        .collect();
    // One search per group (configuration and speed, as the groups are formed).
    let same_group = |a: &RunFit, b: &RunFit| {
        a.spec.config == b.spec.config
            && crate::core::motion::same_speed(a.spec.motion.speed, b.spec.motion.speed)
    };
    let mut done: Vec<&RunFit> = Vec::new();
    for run in &flagged {
        let Some(at) = fits.iter().find(|f| &f.spec.id == run) else {
            continue;
        };
        if done.iter().any(|d| same_group(d, at)) {
            continue;
        }
        done.push(at);
        let group: Vec<RunFit> = fits.iter().filter(|f| same_group(f, at)).cloned().collect();
        let mut found = Vec::new();
        for (i, suspect) in group.iter().enumerate() {
            for (k, slip) in SLIPS {
                let mut trial = group.clone();
                trial[i] = scaled(suspect, k);
                if contradicting(&trial, lpp, rho, opts) == Some(0) {
                    found.push((suspect.spec.id.clone(), k, slip));
                }
            }
        }
        let [(id, k, slip)] = found.as_slice() else {
            continue;
        };
        let ids: Vec<&str> = group.iter().map(|f| f.spec.id.as_str()).collect();
        warnings.retain(|w| {
            !(w.kind == WarningKind::Inconsistent
                && w.run.as_deref().is_some_and(|r| ids.contains(&r)))
        });
        warnings.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::Inconsistent,
            message: crate::core::problem::Problem::new(format!("its forces are {}× what the other runs of config `{}` at U = {} m/s imply: divided by that factor, every run of the group agrees with the model, and without it the runs that share its terms look wrong; likely {slip}",
                crate::core::text::num_sig(*k, 4),
                at.spec.config,
                crate::core::text::num(at.spec.motion.speed)
            ), "correct the run's `units` (or the record) and identify again").to_string(),
        });
    }
}
