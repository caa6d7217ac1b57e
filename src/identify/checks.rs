//! Reconstruction (Fig. 6.17) and the consistency checks of each run against its
//! group's model.

use crate::coefficients::Model;
use crate::core::terms::{Force, Term};
use crate::identify::groups::{group_runs, Group};
use crate::identify::report::GroupResult;
use crate::identify::report::Reconstruction;
use crate::identify::report::Warning;
use crate::identify::report::WarningKind;
use crate::identify::run_fit::RunFit;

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
    reconstruction_warnings(fits, reconstruction, warnings);
    sign_warnings(results, warnings);
}

/// The constant channels, and the runs the model of their group misses far beyond
/// their own noise.
fn reconstruction_warnings(
    fits: &[RunFit],
    reconstruction: &[Reconstruction],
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
            let (abs, noise) = (rc.nrms_shape[c] * range, run.fits[c].residual_rms);
            if misses(run, rc, c) {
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
}

/// Whether the group's model misses channel `c` of `run` (its reconstruction `rc`) far
/// beyond the run's own noise: by more than [`INCONSISTENT_NOISE`] times the fit's
/// residual and [`INCONSISTENT_SIGNAL`] of the record's oscillation.
fn misses(run: &RunFit, rc: &Reconstruction, c: usize) -> bool {
    let (range, ac) = window_stats(run)[c];
    let abs = rc.nrms_shape[c] * range;
    let noise = run.fits[c].residual_rms;
    range > 0.0 && ac > 0.0 && abs > INCONSISTENT_NOISE * noise && abs > INCONSISTENT_SIGNAL * ac
}

/// The runs of group `g` that its model `r` misses in some channel (`fits`: the runs).
pub(super) fn inconsistent_runs(g: &Group, r: &GroupResult, fits: &[RunFit]) -> Vec<String> {
    reconstruct(g, r)
        .into_iter()
        .filter(|rc| {
            fits.iter()
                .find(|f| f.spec.id == rc.run)
                .is_some_and(|run| (0..3).any(|c| misses(run, rc, c)))
        })
        .map(|rc| rc.run)
        .collect()
}

/// Damping derivatives of the wrong sign, and single-run values of one test that
/// disagree in sign.
fn sign_warnings(results: &[GroupResult], warnings: &mut Vec<Warning>) {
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
    let along = AlongMotion::new(model, m);
    run.window_time
        .iter()
        .map(|&t| along.forces(m.theta(t)))
        .collect()
}

/// A model on one harmonic motion. Every variable there is an amplitude times cos θ
/// (Δu, v, r) or sin θ (u̇, v̇, ṙ), and δ is 0, so each term is a coefficient times
/// cosᵃ θ sinᵇ θ |cos θ|ᶜ |sin θ|ᵈ: the terms that share the powers are summed once, the
/// terms that vanish on the motion are left out, and a sample costs one sincos and a
/// few products (the same forces as [`Model::forces`] at [`Motion::state`], to
/// rounding).
///
/// [`Motion::state`]: crate::core::motion::Motion::state
struct AlongMotion {
    /// (powers a, b, c, d; the coefficients of X, Y, N).
    shapes: Vec<([usize; 4], [f64; 3])>,
    top: usize,
}

impl AlongMotion {
    fn new(model: &Model, m: &crate::core::motion::Motion) -> Self {
        use crate::core::terms::Var;
        let mut shapes: Vec<([usize; 4], [f64; 3])> = Vec::new();
        for (term, value) in model.iter() {
            let mut coef = value;
            let mut powers = [0usize; 4];
            for f in term.factors() {
                let (amp, sine) = match f.var {
                    Var::U => (m.u_amp, false),
                    Var::V => (m.v_amp, false),
                    Var::R => (m.r_amp, false),
                    Var::Udot => (-m.u_amp * m.omega, true),
                    Var::Vdot => (-m.v_amp * m.omega, true),
                    Var::Rdot => (-m.r_amp * m.omega, true),
                    Var::D => (0.0, false),
                };
                coef *= if f.plain { amp } else { amp.abs() };
                powers[usize::from(sine) + if f.plain { 0 } else { 2 }] += 1;
            }
            if coef == 0.0 {
                continue;
            }
            let k = term.force().index();
            match shapes.iter_mut().find(|(p, _)| *p == powers) {
                Some((_, c)) => c[k] += coef,
                None => {
                    let mut c = [0.0; 3];
                    c[k] = coef;
                    shapes.push((powers, c));
                }
            }
        }
        let top = shapes
            .iter()
            .flat_map(|(p, _)| p.iter().copied())
            .max()
            .unwrap_or(0);
        AlongMotion { shapes, top }
    }

    /// X, Y, N at phase θ.
    fn forces(&self, theta: f64) -> [f64; 3] {
        let (s, c) = theta.sin_cos();
        let mut pow = [[1.0f64; 4]; 8];
        let base = [c, s, c.abs(), s.abs()];
        let top = self.top.min(7);
        for k in 1..=top {
            for j in 0..4 {
                pow[k][j] = pow[k - 1][j] * base[j];
            }
        }
        let mut f = [0.0; 3];
        for (p, coef) in &self.shapes {
            let g = if p.iter().all(|&e| e <= top) {
                pow[p[0]][0] * pow[p[1]][1] * pow[p[2]][2] * pow[p[3]][3]
            } else {
                c.powi(p[0] as i32)
                    * s.powi(p[1] as i32)
                    * c.abs().powi(p[2] as i32)
                    * s.abs().powi(p[3] as i32)
            };
            for k in 0..3 {
                f[k] += coef[k] * g;
            }
        }
        f
    }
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

#[cfg(test)]
mod along_tests {
    use super::AlongMotion;
    use crate::coefficients::Model;
    use crate::core::motion::{Motion, TestKind};
    use crate::core::terms::{Factor, Force, Term, Var};
    use proptest::prelude::{any, prop, prop_assert, proptest};

    const VARS: [Var; 7] = [
        Var::U,
        Var::V,
        Var::R,
        Var::Udot,
        Var::Vdot,
        Var::Rdot,
        Var::D,
    ];

    proptest! {
        /// The oracle: the collapsed form gives Model::forces at Motion::state, term by
        /// term, for any model of up to 12 terms of up to 9 factors (plain or absolute,
        /// δ among them) on any kind of motion.
        #[test]
        fn the_collapsed_model_gives_the_forces_term_by_term(
            terms in prop::collection::vec(
                (0usize..3, prop::collection::vec((0usize..7, any::<bool>()), 0..10), -1e4f64..1e4),
                0..12,
            ),
            kind in 0usize..4,
            amps in (-2.0f64..2.0, -2.0f64..2.0, -0.5f64..0.5),
            omega in 0.05f64..3.0,
            phase in -5.0f64..5.0,
            times in prop::collection::vec(-50.0f64..50.0, 1..20),
        ) {
            let kind = [TestKind::Surge, TestKind::Sway, TestKind::Yaw, TestKind::SwayYaw][kind];
            let m = Motion::new(kind, 2.0, omega, phase, amps.0, amps.1, amps.2);
            let mut model = Model::default();
            for (force, factors, value) in &terms {
                let factors = factors
                    .iter()
                    .map(|&(v, plain)| if plain { Factor::plain(VARS[v]) } else { Factor::abs(VARS[v]) })
                    .collect();
                model.add(Term::new([Force::X, Force::Y, Force::N][*force], factors), *value);
            }
            let along = AlongMotion::new(&model, &m);
            for t in times {
                let a = along.forces(m.theta(t));
                let b = model.forces(&m.state(t));
                let scale: f64 = model
                    .iter()
                    .map(|(term, v)| (v * term.monomial(&m.state(t))).abs())
                    .sum::<f64>()
                    .max(1e-300);
                for k in 0..3 {
                    prop_assert!((a[k] - b[k]).abs() <= 1e-12 * scale, "{k}: {} vs {}", a[k], b[k]);
                }
            }
        }
    }
}
