//! The maximum a posteriori fit of the update: the inverse-dynamics samples, their
//! residuals and weights, the prior's precision, and Levenberg–Marquardt.

use super::error::FreeError;
use super::smoother::Smoothed;
use super::validate::with_rate_history;
use crate::ingest::free::FreeRecord;
use crate::simulate::ShipModel;
use crate::studies::uncertainty::Distribution;
use nalgebra::{DMatrix, DVector};

/// A sample of the inverse dynamics: the smoothed motion and the rudder.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sample {
    pub(super) record: usize,
    pub(super) t: f64,
    pub(super) x: [f64; 3],
    pub(super) a: [f64; 3],
    pub(super) delta: f64,
    pub(super) delta_rate: f64,
}

/// The problem: parameters, prior, samples.
pub(super) struct Problem<'a> {
    pub(super) dist: &'a Distribution,
    /// Indices in `dist.names` of the estimated parameters.
    pub(super) free: Vec<usize>,
    pub(super) theta0: DVector<f64>,
    pub(super) prior_precision: DMatrix<f64>,
    pub(super) samples: Vec<Sample>,
    /// Per record: its scaled record (for its rate history).
    pub(super) records: Vec<FreeRecord>,
    pub(super) scale: [f64; 3],
    pub(super) threads: usize,
}

impl Problem<'_> {
    pub(super) fn values(&self, theta: &DVector<f64>) -> Vec<f64> {
        let mut v = self.dist.mean.clone();
        for (k, &i) in self.free.iter().enumerate() {
            v[i] = theta[k];
        }
        v
    }

    pub(super) fn models(&self, theta: &DVector<f64>) -> Result<Vec<ShipModel>, FreeError> {
        let file = self.dist.with_values(&self.values(theta));
        let base = ShipModel::from_file(&file)?;
        Ok(self
            .records
            .iter()
            .map(|r| with_rate_history(&base, r, r.t[0]))
            .collect())
    }

    /// The residuals (3 per sample, nondimensional) at θ, the samples in `keep`.
    pub(super) fn residuals(
        &self,
        theta: &DVector<f64>,
        keep: &[usize],
    ) -> Result<Vec<f64>, FreeError> {
        let models = self.models(theta)?;
        let mut out = Vec::with_capacity(3 * keep.len());
        for &i in keep {
            let s = &self.samples[i];
            let m = &models[s.record];
            let (mm, f) = m.system_at(s.t, s.x[0], s.x[1], s.x[2], s.delta, s.delta_rate);
            let a = nalgebra::Vector3::new(s.a[0], s.a[1], s.a[2]);
            let e = mm * a - f;
            for c in 0..3 {
                out.push(e[c] / self.scale[c]);
            }
        }
        Ok(out)
    }

    /// The Jacobian of the residuals (forward differences, one parameter a column).
    fn jacobian(
        &self,
        theta: &DVector<f64>,
        e0: &[f64],
        keep: &[usize],
        steps: &[f64],
    ) -> Result<DMatrix<f64>, FreeError> {
        let p = theta.len();
        let cols = crate::core::parallel::map(
            p,
            self.threads,
            &|j| -> Result<Vec<f64>, FreeError> {
                // Forward, or backward where the forward step leaves the parameter's range.
                let mut th = theta.clone();
                th[j] += steps[j];
                let (e, h) = match self.residuals(&th, keep) {
                    Ok(e) => (e, steps[j]),
                    Err(_) => {
                        th[j] = theta[j] - steps[j];
                        (self.residuals(&th, keep)?, -steps[j])
                    }
                };
                Ok(e.iter().zip(e0).map(|(a, b)| (a - b) / h).collect())
            },
            &|_, _| {},
        );
        let mut jac = DMatrix::zeros(e0.len(), p);
        for (j, c) in cols.into_iter().enumerate() {
            let c = c?;
            for (i, v) in c.into_iter().enumerate() {
                jac[(i, j)] = v;
            }
        }
        Ok(jac)
    }
}

/// The residuals' weight per axis: 1/σ² reduced by the integrated autocorrelation time
/// of each axis's residual sequence (per record), and the effective sample numbers.
pub(super) fn weights(e: &[f64], keep: &[usize], samples: &[Sample]) -> ([f64; 3], [f64; 3]) {
    let (w, eff) = channel_weights(e, 3, &|i| samples[keep[i]].record);
    ([w[0], w[1], w[2]], [eff[0], eff[1], eff[2]])
}

/// The weight of each of `channels` interleaved residual channels (`e[channels·i + c]`,
/// sample i of record `record_of(i)`): 1/σ² over the integrated autocorrelation time
/// τ = 1 + 2 Σ ρ_k (within records, summed to the first non-positive lag), and the
/// effective number of independent samples N/τ.
pub(super) fn channel_weights(
    e: &[f64],
    channels: usize,
    record_of: &dyn Fn(usize) -> usize,
) -> (Vec<f64>, Vec<f64>) {
    let n = e.len() / channels.max(1);
    let mut w = vec![0.0; channels];
    let mut eff = vec![0.0; channels];
    for c in 0..channels {
        let x: Vec<f64> = (0..n).map(|i| e[channels * i + c]).collect();
        let var = x.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
        let mut tau = 1.0;
        for lag in 1..n.min(400) {
            let mut num = 0.0;
            let mut cnt = 0usize;
            for i in lag..n {
                if record_of(i) == record_of(i - lag) {
                    num += x[i] * x[i - lag];
                    cnt += 1;
                }
            }
            if cnt == 0 || var <= 0.0 {
                break;
            }
            let rho = num / cnt as f64 / var;
            if rho <= 0.0 {
                break;
            }
            tau += 2.0 * rho;
        }
        eff[c] = n as f64 / tau;
        w[c] = if var > 0.0 { 1.0 / (var * tau) } else { 0.0 };
    }
    (w, eff)
}

/// The prior over the parameters to estimate: their indices in the distribution and the
/// prior precision.
pub(super) fn prior_block(dist: &Distribution, free: &[usize]) -> Result<DMatrix<f64>, FreeError> {
    let p = free.len();
    let c = DMatrix::from_fn(p, p, |i, j| dist.covariance[(free[i], free[j])]);
    let sd: Vec<f64> = (0..p).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
    // `<= 0.0 || NaN`: a zero, negative or undefined se.
    if let Some(i) = (0..p).find(|&i| sd[i].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
    {
        return Err(FreeError::input(
            format!("the prior's se of `{}` is zero", dist.names[free[i]]),
            "give every estimated parameter a positive se in the prior (or leave it out of `estimate`)",
        ));
    }
    let r = DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (sd[i] * sd[j]));
    let eig = r.clone().symmetric_eigen();
    let smallest = eig.eigenvalues.min();
    let floor = 1e-12 * eig.eigenvalues.max().max(1.0);
    if smallest.partial_cmp(&floor) != Some(std::cmp::Ordering::Greater) {
        return Err(FreeError::input(
            format!(
                "the prior covariance of the estimated parameters is not positive definite (smallest eigenvalue of its correlation matrix {})",
                crate::core::text::num_sig(smallest, 3)
            ),
            "correct the prior's `covariance` (a symmetric matrix with positive eigenvalues), or estimate fewer parameters",
        ));
    }
    let rinv = r.try_inverse().ok_or_else(|| {
        FreeError::input(
            "the prior covariance cannot be inverted",
            "correct the prior's `covariance`",
        )
    })?;
    Ok(DMatrix::from_fn(p, p, |i, j| {
        rinv[(i, j)] / (sd[i] * sd[j])
    }))
}

/// The samples of the inverse dynamics from the smoothed records: every `stride`-th,
/// the first and last seconds (the smoother's ends) left out.
pub(super) fn samples_of(smoothed: &[Smoothed], stride: usize) -> Vec<Sample> {
    let mut out = Vec::new();
    for (r, s) in smoothed.iter().enumerate() {
        let n = s.t.len();
        let edge = (n / 50).max(2);
        for k in (edge..n.saturating_sub(edge)).step_by(stride.max(1)) {
            let x = s.state[k];
            out.push(Sample {
                record: r,
                t: s.t[k],
                x: [x[3], x[4], x[5]],
                a: s.rates[k],
                delta: s.delta[k],
                delta_rate: s.delta_rate[k],
            });
        }
    }
    out
}

/// The MAP cost Σ w_c e² + (θ − θ0)ᵀ Σ0⁻¹ (θ − θ0), the residuals' channels
/// interleaved (`w.len()` of them) and each weighted by its channel's weight.
pub(super) fn map_cost(pb: &Problem, e: &[f64], theta: &DVector<f64>, w: &[f64]) -> f64 {
    let data: f64 = e
        .iter()
        .enumerate()
        .map(|(i, v)| w[i % w.len()] * v * v)
        .sum();
    let d = theta - &pb.theta0;
    data + (d.transpose() * &pb.prior_precision * &d)[(0, 0)]
}

/// The Gauss–Newton normal matrix JᵀWJ + Σ0⁻¹ and gradient JᵀWe + Σ0⁻¹(θ − θ0) of
/// [`map_cost`] (half of them), W the channels' weights.
pub(super) fn normal_equations(
    pb: &Problem,
    jac: &DMatrix<f64>,
    e: &[f64],
    theta: &DVector<f64>,
    w: &[f64],
) -> (DMatrix<f64>, DVector<f64>) {
    let mut jtw = jac.transpose();
    for i in 0..jtw.ncols() {
        jtw.column_mut(i).scale_mut(w[i % w.len()]);
    }
    let h = &jtw * jac + &pb.prior_precision;
    let g = &jtw * DVector::from_column_slice(e) + &pb.prior_precision * (theta - &pb.theta0);
    (h, g)
}

/// The Levenberg–Marquardt step (Marquardt 1963): (H + λ diag H) δ = −g, None where
/// that matrix is not positive definite.
pub(super) fn damped_step(h: &DMatrix<f64>, g: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let mut a = h.clone();
    for i in 0..a.nrows() {
        a[(i, i)] *= 1.0 + lambda;
    }
    a.cholesky().map(|c| c.solve(&(-g)))
}

pub(super) struct Fit {
    pub(super) theta: DVector<f64>,
    pub(super) hessian: DMatrix<f64>,
    pub(super) residual_sd: [f64; 3],
    pub(super) effective: [f64; 3],
    pub(super) iterations: usize,
}

/// Levenberg–Marquardt on the MAP cost over the samples `keep`, from θ.
pub(super) fn solve(
    pb: &Problem,
    keep: &[usize],
    start: &DVector<f64>,
    max_iterations: usize,
) -> Result<Fit, FreeError> {
    let p = pb.free.len();
    let prior_sd: Vec<f64> = (0..p)
        .map(|i| pb.dist.covariance[(pb.free[i], pb.free[i])].sqrt())
        .collect();
    let steps: Vec<f64> = prior_sd.iter().map(|s| 1e-3 * s).collect();
    let mut theta = start.clone();
    let mut e = pb.residuals(&theta, keep)?;
    let (mut w, mut eff) = weights(&e, keep, &pb.samples);
    let cost = |e: &[f64], th: &DVector<f64>, w: &[f64; 3]| map_cost(pb, e, th, w);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for outer in 0..3 {
        let mut c0 = cost(&e, &theta, &w);
        for _ in 0..max_iterations {
            iterations += 1;
            let jac = pb.jacobian(&theta, &e, keep, &steps)?;
            let (h, g) = normal_equations(pb, &jac, &e, &theta, &w);
            let mut improved = false;
            for _ in 0..12 {
                let Some(step) = damped_step(&h, &g, lambda) else {
                    lambda *= 10.0;
                    continue;
                };
                let trial = &theta + &step;
                // A step to a model the simulator refuses (a parameter out of its
                // range) is refused like one that raises the cost.
                let Ok(et) = pb.residuals(&trial, keep) else {
                    lambda *= 10.0;
                    continue;
                };
                let ct = cost(&et, &trial, &w);
                if ct.is_finite() && ct < c0 {
                    let small = (0..p).all(|i| step[i].abs() < 1e-4 * prior_sd[i]);
                    let rel = (c0 - ct) / c0.max(f64::MIN_POSITIVE);
                    theta = trial;
                    e = et;
                    c0 = ct;
                    lambda = (lambda / 3.0).max(1e-9);
                    improved = !(small || rel < 1e-10);
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        // Re-weigh with the residuals at the new θ; stop when the weights settle.
        let (w2, eff2) = weights(&e, keep, &pb.samples);
        let settled = (0..3).all(|c| (w2[c] / w[c] - 1.0).abs() < 0.05);
        w = w2;
        eff = eff2;
        if settled && outer > 0 {
            break;
        }
    }
    // The Hessian at the final weights.
    let jac = pb.jacobian(&theta, &e, keep, &steps)?;
    let (hessian, _) = normal_equations(pb, &jac, &e, &theta, &w);
    let n = keep.len().max(1) as f64;
    let residual_sd = std::array::from_fn(|c| {
        ((0..keep.len()).map(|i| e[3 * i + c].powi(2)).sum::<f64>() / n).sqrt()
    });
    Ok(Fit {
        theta,
        hessian,
        residual_sd,
        effective: eff,
        iterations,
    })
}
