//! Reconstruction (Fig. 6.17) and the consistency checks of each run against its
//! group's model.

use crate::coefficients::Model;
use crate::core::terms::{Force, Term};
use crate::identify::groups::{group_runs, Group};
use crate::identify::{GroupResult, Reconstruction, RunFit, Warning, WarningKind};

/// The window's range and its RMS about the mean, per channel.
pub(super) fn window_stats(run: &RunFit) -> [(f64, f64); 3] {
    std::array::from_fn(|c| {
        let y = &run.window_values[c];
        let n = y.len().max(1) as f64;
        let mean = y.iter().sum::<f64>() / n;
        let ac = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        ((hi - lo).max(0.0), ac)
    })
}

/// Consistency of each run with the model identified from its group: a run the model
/// reproduces far worse than the run's own noise allows contradicts the other runs; a
/// channel that is constant holds no measured force; a damping derivative of the wrong
/// sign, or runs of one test whose single-run values disagree in sign, point at a
/// flipped amplitude or channel.
pub(super) fn consistency_warnings(
    fits: &[RunFit],
    reconstruction: &[Reconstruction],
    results: &[GroupResult],
    warnings: &mut Vec<Warning>,
) {
    for rc in reconstruction {
        let Some(run) = fits.iter().find(|f| f.spec.id == rc.run) else {
            continue;
        };
        let stats = window_stats(run);
        for f in Force::ALL {
            let c = f.index();
            let (range, ac) = stats[c];
            if range == 0.0 || ac == 0.0 {
                warnings.push(Warning {
                    run: Some(rc.run.clone()),
                    kind: WarningKind::ConstantChannel,
                    message: format!(
                        "channel {} is constant over the analysed window: the record holds no measured {} response, so every derivative of {} from this run is meaningless; check the column mapping and the record",
                        f.letter(),
                        f.letter(),
                        f.letter()
                    ),
                });
                continue;
            }
            let abs = rc.nrms_shape[c] * range;
            let noise = run.fits[c].residual_rms;
            if std::env::var_os("PMM_DEBUG_CONSISTENCY").is_some() {
                eprintln!(
                    "{} {}: recon/noise {:.3} recon/ac {:.3}",
                    rc.run,
                    f.letter(),
                    abs / noise.max(f64::MIN_POSITIVE),
                    abs / ac
                );
            }
            if abs > INCONSISTENT_NOISE * noise && abs > INCONSISTENT_SIGNAL * ac {
                warnings.push(Warning {
                    run: Some(rc.run.clone()),
                    kind: WarningKind::Inconsistent,
                    message: format!(
                        "channel {}: the model identified from the run's group misses this record by {} % of its oscillation (RMS), {}: the run contradicts the other runs; likely causes: the amplitude's sign or unit, `phase_time`, the channel's sign or unit, or the run's `test`",
                        f.letter(),
                        crate::core::text::num_sig(100.0 * abs / ac, 2),
                        if abs > 1e6 * noise {
                            "while the fit itself leaves only round-off".to_string()
                        } else {
                            format!("{}× the fit's own residual", crate::core::text::num_sig(abs / noise, 2))
                        }
                    ),
                });
            }
        }
    }
    for g in results {
        for (name, what) in [("Yv", "sway damping Y′v"), ("Nr", "yaw damping N′r")] {
            let Some(d) = g.derivatives.iter().find(|d| d.term.name() == name) else {
                continue;
            };
            if d.nd > 0.0 && d.nd > 2.0 * d.se {
                warnings.push(Warning {
                    run: Some(d.from.clone()),
                    kind: WarningKind::Sign,
                    message: format!(
                        "config `{}`, U = {} m/s: the {what} is positive ({} × 1e5), where every ship's is negative in these axes; likely a flipped amplitude or channel sign in run(s) {}",
                        g.config,
                        crate::core::text::num(g.speed),
                        crate::core::text::num_sig(d.nd * 1e5, 4),
                        d.from
                    ),
                });
            }
        }
        let mut names: Vec<&str> = Vec::new();
        for r in &g.srm_by_run {
            for (n, _) in &r.values {
                if !names.contains(&n.as_str()) {
                    names.push(n);
                }
            }
        }
        for n in names {
            let t: Option<Term> = n.parse().ok();
            // The linear damping terms, whose sign does not depend on the amplitude.
            if !t.is_some_and(|t| t.factors().len() == 1 && !t.is_constant()) {
                continue;
            }
            let vals: Vec<(&str, f64)> = g
                .srm_by_run
                .iter()
                .filter_map(|r| {
                    r.values
                        .iter()
                        .find(|(m, _)| m == n)
                        .map(|(_, v)| (r.run.as_str(), *v))
                })
                .collect();
            let pos: Vec<&str> = vals.iter().filter(|(_, v)| *v > 0.0).map(|x| x.0).collect();
            let neg: Vec<&str> = vals.iter().filter(|(_, v)| *v < 0.0).map(|x| x.0).collect();
            if !pos.is_empty() && !neg.is_empty() {
                warnings.push(Warning {
                    run: None,
                    kind: WarningKind::Sign,
                    message: format!(
                        "config `{}`, U = {} m/s: {n} is positive from run(s) {} and negative from {}: the runs of one test contradict each other; likely a flipped amplitude or channel sign",
                        g.config,
                        crate::core::text::num(g.speed),
                        pos.join(", "),
                        neg.join(", ")
                    ),
                });
            }
        }
    }
}

/// A run is called inconsistent when the model of its group misses it by more than
/// this many times the fit's residual RMS…
pub const INCONSISTENT_NOISE: f64 = 5.0;
/// …and by more than this share of the record's oscillation (RMS about the mean).
pub const INCONSISTENT_SIGNAL: f64 = 0.25;

pub(super) fn reconstruct(g: &Group, r: &GroupResult) -> Vec<Reconstruction> {
    let model = r.model();
    let runs = group_runs(g);
    // The model along each run's motion once for both measures, the runs in parallel
    // (results in run order).
    let job = |i: usize| {
        let run = &runs[i];
        let f = model_forces(&model, run);
        Reconstruction {
            run: run.spec.id.clone(),
            nrms: nrms_of(run, &f, false),
            nrms_shape: nrms_of(run, &f, true),
        }
    };
    crate::core::parallel::map(runs.len(), 0, &job, &|_, _| {})
}

/// The model's X, Y, N along the run's motion at the window's samples.
fn model_forces(model: &Model, run: &RunFit) -> Vec<[f64; 3]> {
    let m = &run.spec.motion;
    run.window_time
        .iter()
        .map(|&t| model.forces(&m.state(t)))
        .collect()
}

/// The reconstruction error of Fig. 6.17: the RMS of record − model along the run's
/// motion over the analysed window, relative to the record's range there (X, Y, N).
/// A channel that is constant over the window is measured by the plain RMS. With
/// `about_mean` both record and model lose their window means first (the curves of
/// Fig. 6.18, which leave out X'0, Y'0, N'0): a model whose X0 is a propulsion balance
/// rather than the captive resistance is then judged by the shape it gives.
pub fn record_nrms(model: &Model, run: &RunFit, about_mean: bool) -> [f64; 3] {
    nrms_of(run, &model_forces(model, run), about_mean)
}

/// [`record_nrms`] of the model's forces `f` at the window's samples.
fn nrms_of(run: &RunFit, f: &[[f64; 3]], about_mean: bool) -> [f64; 3] {
    let n = run.window_time.len().max(1) as f64;
    let mut shift = [0.0; 3];
    if about_mean {
        for c in 0..3 {
            let rec: f64 = run.window_values[c].iter().sum::<f64>() / n;
            let mdl: f64 = f.iter().map(|x| x[c]).sum::<f64>() / n;
            shift[c] = rec - mdl;
        }
    }
    let mut ss = [0.0; 3];
    for (i, fi) in f.iter().enumerate() {
        for c in 0..3 {
            ss[c] += (run.window_values[c][i] - fi[c] - shift[c]).powi(2);
        }
    }
    let mut nrms = [0.0; 3];
    for c in 0..3 {
        let y = &run.window_values[c];
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let rms = (ss[c] / n).sqrt();
        nrms[c] = if hi > lo { rms / (hi - lo) } else { rms };
    }
    nrms
}
