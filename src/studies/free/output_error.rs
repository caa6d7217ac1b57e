//! The output-error refinement of an update (`"refine": "output-error"`): from the
//! equation-error posterior, θ that minimises the misfit of the simulated against the
//! measured ψ, r, u, v over every train record, each record simulated on its own rudder
//! (and propeller) history from its approach, plus the same prior term
//! (θ − θ0)ᵀ Σ0⁻¹ (θ − θ0). Levenberg–Marquardt with a finite-difference Jacobian (one
//! simulation of every record per parameter); the residuals weighted per channel by
//! their own precision reduced by their autocorrelation time, as the equation-error
//! fit weighs its forces. A simulation that diverges refuses the step.

use super::error::FreeError;
use super::fit::{channel_weights, damped_step, map_cost, normal_equations, Problem};
use super::validate::{record_states, with_rate_history};
use crate::ingest::free::FreeRecord;
use crate::simulate::{simulate, Maneuver, RunOptions, ShipModel, State};
use nalgebra::{DMatrix, DVector};

/// The channels of the output misfit: ψ \[rad\], r \[rad/s\], u and v \[m/s\].
const CHANNELS: usize = 4;

/// One record prepared for simulation: its measured states (every `stride`-th kept),
/// its schedule and its run options.
struct Case {
    record: usize,
    states: Vec<State>,
    schedule: Vec<(f64, f64)>,
    opts: RunOptions,
    t0: f64,
}

/// The refined posterior: θ over the problem's free parameters and its covariance.
pub(super) struct Refined {
    pub(super) theta: DVector<f64>,
    pub(super) covariance: DMatrix<f64>,
    pub(super) iterations: usize,
}

/// The cases of the train records, each started from its smoothed first state
/// (`initial`: u, v, r; the track's own rates would start every simulation with the
/// noise of a numerical derivative, which the parameters would then absorb).
fn cases(train: &[FreeRecord], initial: &[[f64; 3]], run: &RunOptions, stride: usize) -> Vec<Case> {
    train
        .iter()
        .enumerate()
        .map(|(record, rec)| {
            let states = record_states(rec);
            let t0 = states[0].t;
            let schedule = states.iter().map(|s| (s.t - t0, s.delta)).collect();
            let mut opts = run.clone();
            opts.step = rec.step();
            opts.duration = states[states.len() - 1].t - t0;
            opts.trim = false;
            opts.initial = Some(initial[record]);
            let kept = states.iter().step_by(stride.max(1)).copied().collect();
            Case {
                record,
                states: kept,
                schedule,
                opts,
                t0,
            }
        })
        .collect()
}

/// The residuals of every case at θ (CHANNELS per kept sample), or None where a
/// simulation fails.
fn residuals(pb: &Problem, cases: &[Case], theta: &DVector<f64>) -> Option<Vec<f64>> {
    let file = pb.dist.with_values(&pb.values(theta));
    let base = ShipModel::from_file(&file).ok()?;
    let mut out = Vec::new();
    for c in cases {
        let model = with_rate_history(&base, &pb.records[c.record], pb.records[c.record].t[0]);
        let run = simulate(
            &model,
            &Maneuver::Schedule(crate::simulate::Schedule {
                commands: c.schedule.clone(),
            }),
            &c.opts,
        )
        .ok()?;
        if run.validity.diverged.is_some() {
            return None;
        }
        for s in &c.states {
            let t = s.t - c.t0;
            let at = |f: fn(&State) -> f64| super::validate::at(&run.states, t, f);
            out.push(at(|x| x.psi) - s.psi);
            out.push(at(|x| x.r) - s.r);
            out.push(at(|x| x.u) - s.u);
            out.push(at(|x| x.v) - s.v);
        }
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The misfit over the cases: residuals, their weights, the Jacobian and the normal
/// matrix of the MAP cost.
struct Misfit<'a> {
    pb: &'a Problem<'a>,
    cases: Vec<Case>,
    record_of: Vec<usize>,
    prior_sd: Vec<f64>,
}

impl Misfit<'_> {
    fn residuals(&self, theta: &DVector<f64>) -> Option<Vec<f64>> {
        residuals(self.pb, &self.cases, theta)
    }

    fn weights(&self, e: &[f64]) -> Vec<f64> {
        channel_weights(e, CHANNELS, &|i| self.record_of[i]).0
    }

    /// Forward differences of 1 % of each prior σ (backward where forward fails).
    fn jacobian(&self, theta: &DVector<f64>, e0: &[f64]) -> DMatrix<f64> {
        let p = theta.len();
        let cols = crate::core::parallel::map(
            p,
            self.pb.threads,
            &|j| {
                let h = 1e-2 * self.prior_sd[j];
                let mut th = theta.clone();
                th[j] += h;
                match self.residuals(&th) {
                    Some(e) => e.iter().zip(e0).map(|(a, b)| (a - b) / h).collect(),
                    None => {
                        th[j] = theta[j] - h;
                        self.residuals(&th).map_or_else(
                            || vec![0.0; e0.len()],
                            |e| e.iter().zip(e0).map(|(a, b)| (b - a) / h).collect(),
                        )
                    }
                }
            },
            &|_, _| {},
        );
        DMatrix::from_fn(e0.len(), p, |i, j| cols[j][i])
    }
}

/// Refines the problem's posterior by output error, from `start`.
///
/// # Errors
/// The model cannot be simulated on the records from the start.
pub(super) fn refine(
    pb: &Problem,
    train: &[FreeRecord],
    initial: &[[f64; 3]],
    run: &RunOptions,
    (stride, max_iterations): (usize, usize),
    start: &DVector<f64>,
) -> Result<Refined, FreeError> {
    let cases = cases(train, initial, run, stride);
    let record_of: Vec<usize> = cases
        .iter()
        .flat_map(|c| std::iter::repeat_n(c.record, c.states.len()))
        .collect();
    let p = start.len();
    let prior_sd: Vec<f64> = (0..p)
        .map(|i| pb.dist.covariance[(pb.free[i], pb.free[i])].sqrt())
        .collect();
    let m = Misfit {
        pb,
        cases,
        record_of,
        prior_sd,
    };
    let mut theta = start.clone();
    let Some(mut e) = m.residuals(&theta) else {
        return Err(FreeError::input(
            "the output-error refinement cannot simulate the records with the equation-error update",
            "leave out `refine` (the equation-error update stands), or estimate fewer parameters",
        ));
    };
    let mut w = m.weights(&e);
    let mut lambda = 1e-2;
    let mut iterations = 0;
    for _ in 0..max_iterations {
        iterations += 1;
        let c0 = map_cost(pb, &e, &theta, &w);
        let (h, g) = normal_equations(pb, &m.jacobian(&theta, &e), &e, &theta, &w);
        let mut improved = false;
        for _ in 0..10 {
            let Some(step) = damped_step(&h, &g, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &theta + &step;
            let tried = m.residuals(&trial).map(|et| {
                let ct = map_cost(pb, &et, &trial, &w);
                (et, ct)
            });
            match tried {
                Some((et, ct)) if ct < c0 => {
                    let small = (0..p).all(|i| step[i].abs() < 1e-3 * m.prior_sd[i]);
                    improved = !small && (c0 - ct) / c0 > 1e-8;
                    theta = trial;
                    e = et;
                    lambda = (lambda / 3.0).max(1e-9);
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !improved {
            break;
        }
        w = m.weights(&e);
    }
    let (h, _) = normal_equations(pb, &m.jacobian(&theta, &e), &e, &theta, &w);
    let covariance = h.try_inverse().ok_or_else(|| {
        FreeError::input(
            "the output-error refinement's information matrix is singular",
            "estimate fewer parameters (`estimate`)",
        )
    })?;
    Ok(Refined {
        theta,
        covariance,
        iterations,
    })
}
