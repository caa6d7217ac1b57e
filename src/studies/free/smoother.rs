//! State estimation of a free-running record: an extended Kalman filter with a ship
//! model as the process model and the measured track (x0, y0, ψ, and u, v, r where
//! measured) as the measurements, then the Rauch–Tung–Striebel fixed-interval smoother
//! (Rauch, Tung & Striebel 1965; Gelb 1974, Ch. 5). The result is the smoothed
//! u, v, r, their rates u̇, v̇, ṙ and their covariances at every sample.
//!
//! State x = \[x0, y0, ψ, u, v, r\]; dynamics ẋ = \[u cos ψ − v sin ψ, u sin ψ + v cos ψ,
//! r, M⁻¹F(u, v, r, δ)\] with δ the record's (linear between samples), one RK4 step per
//! sample interval, its Jacobian by central differences. The rates are the central
//! differences of the smoothed velocities. The model's error enters as
//! white noise on the accelerations; the measurements' noise is estimated from the
//! record itself (the third differences of each channel, which remove the motion up to
//! its quadratic part: var(Δ³e) = 20 σ² for white noise e), so a noise-free record is
//! followed to its last digit and a noisy one is smoothed by its own noise.

use super::error::FreeError;
use crate::ingest::free::FreeRecord;
use crate::simulate::ShipModel;
use nalgebra::{SMatrix, SVector};

type V6 = SVector<f64, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// Options of the smoother.
#[derive(Debug, Clone, PartialEq)]
pub struct SmootherOptions {
    /// The model's acceleration error as a fraction of the accelerations' scale
    /// (U²/L for u̇ and v̇, U²/L² for ṙ), with a correlation time of L/U: the white
    /// noise on the accelerations has the spectral density 2 (f·a)² L/U.
    pub model_error: f64,
    /// Measurement noise of x0, y0 \[m\] (None: estimated from the record).
    pub sigma_position: Option<f64>,
    /// Measurement noise of ψ \[rad\] (None: estimated from the record).
    pub sigma_heading: Option<f64>,
}

impl Default for SmootherOptions {
    fn default() -> Self {
        SmootherOptions {
            model_error: 0.001,
            sigma_position: None,
            sigma_heading: None,
        }
    }
}

/// A smoothed record.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// The record's id.
    pub id: String,
    /// Time \[s\].
    pub t: Vec<f64>,
    /// The smoothed state \[x0, y0, ψ, u, v, r\] (SI, radians) at each sample.
    pub state: Vec<[f64; 6]>,
    /// The standard deviation of each state component at each sample.
    pub state_sd: Vec<[f64; 6]>,
    /// The rates \[u̇, v̇, ṙ\] (central differences of the smoothed velocities).
    pub rates: Vec<[f64; 3]>,
    /// The standard deviation of each rate.
    pub rates_sd: Vec<[f64; 3]>,
    /// The record's δ \[rad\] at each sample.
    pub delta: Vec<f64>,
    /// The record's δ̇ \[rad/s\] at each sample.
    pub delta_rate: Vec<f64>,
    /// The measurement noise used: x0 and y0 \[m\], ψ \[rad\].
    pub sigma: [f64; 2],
}

/// The standard deviation of white noise on a smooth signal, from its third
/// differences (median absolute deviation: robust to the odd spike).
pub fn noise_sd(x: &[f64]) -> f64 {
    if x.len() < 8 {
        return 0.0;
    }
    let mut d: Vec<f64> = x
        .windows(4)
        .map(|w| (w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]).abs())
        .collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2] / 0.6745 / 20f64.sqrt()
}

fn interp(t: &[f64], x: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&s| s < at);
    if k == 0 {
        return x[0];
    }
    if k >= t.len() {
        return x[x.len() - 1];
    }
    let w = (at - t[k - 1]) / (t[k] - t[k - 1]);
    x[k - 1] + w * (x[k] - x[k - 1])
}

struct Process<'a> {
    model: &'a ShipModel,
    t: &'a [f64],
    delta: &'a [f64],
    delta_rate: Vec<f64>,
}

impl Process<'_> {
    fn rhs(&self, time: f64, x: &V6) -> Result<V6, FreeError> {
        let (sn, cs) = x[2].sin_cos();
        let d = interp(self.t, self.delta, time);
        let dd = interp(self.t, &self.delta_rate, time);
        let a = self.model.accelerations(time, x[3], x[4], x[5], d, dd)?;
        Ok(V6::new(
            x[3] * cs - x[4] * sn,
            x[3] * sn + x[4] * cs,
            x[5],
            a[0],
            a[1],
            a[2],
        ))
    }

    fn step(&self, t0: f64, h: f64, x: &V6) -> Result<V6, FreeError> {
        let k1 = self.rhs(t0, x)?;
        let k2 = self.rhs(t0 + 0.5 * h, &(x + 0.5 * h * k1))?;
        let k3 = self.rhs(t0 + 0.5 * h, &(x + 0.5 * h * k2))?;
        let k4 = self.rhs(t0 + h, &(x + h * k3))?;
        Ok(x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))
    }

    /// The step and its Jacobian (central differences, steps scaled per component).
    fn step_jacobian(&self, t0: f64, h: f64, x: &V6, scale: &V6) -> Result<(V6, M6), FreeError> {
        let f = self.step(t0, h, x)?;
        let mut jac = M6::zeros();
        for j in 0..6 {
            let e = 1e-6 * scale[j];
            let mut xp = *x;
            let mut xm = *x;
            xp[j] += e;
            xm[j] -= e;
            let col = (self.step(t0, h, &xp)? - self.step(t0, h, &xm)?) / (2.0 * e);
            jac.set_column(j, &col);
        }
        Ok((f, jac))
    }
}

/// Smooths a record (at `model`'s scale) with `model` as the process model.
///
/// # Errors
/// The model's mass matrix turns singular, or the filter's covariance stops being
/// positive definite (a record the model cannot follow at all).
pub fn smooth(
    model: &ShipModel,
    rec: &FreeRecord,
    opts: &SmootherOptions,
) -> Result<Smoothed, FreeError> {
    let n = rec.len();
    let lpp = model.lpp;
    let u_scale = rec.approach_speed().max(1e-3);
    let delta_rate: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (rec.delta[b] - rec.delta[a]) / (rec.t[b] - rec.t[a])
        })
        .collect();
    let process = Process {
        model,
        t: &rec.t,
        delta: &rec.delta,
        delta_rate: delta_rate.clone(),
    };
    let (channels, sigma) = measurements(rec, opts, lpp, u_scale);
    // Process noise: white accelerations of density 2 (f a)² L/U.
    let tl = lpp / u_scale;
    let a_lin = u_scale * u_scale / lpp;
    let f = opts.model_error;
    let q = [
        2.0 * (f * a_lin).powi(2) * tl,
        2.0 * (f * a_lin).powi(2) * tl,
        2.0 * (f * a_lin / lpp).powi(2) * tl,
    ];
    let pass = filter(&process, rec, &channels, q, sigma, (lpp, u_scale))?;
    let (smoothed, gains) = backward(rec, &pass)?;
    let (rates, rates_sd) = rates(rec, &smoothed, &gains);
    Ok(Smoothed {
        id: rec.id.clone(),
        t: rec.t.clone(),
        state: smoothed
            .iter()
            .map(|(x, _)| [x[0], x[1], x[2], x[3], x[4], x[5]])
            .collect(),
        state_sd: smoothed
            .iter()
            .map(|(_, p)| std::array::from_fn(|i| p[(i, i)].max(0.0).sqrt()))
            .collect(),
        rates,
        rates_sd,
        delta: rec.delta.clone(),
        delta_rate,
        sigma,
    })
}

/// One measured channel: the state component, its samples, its noise sd.
type Channel = (usize, Vec<f64>, f64);

/// The measured channels and the noise of x0, y0 \[m\] and ψ \[rad\]: given, or the
/// record's own, floored at 1e-6 L and 1e-6 rad.
fn measurements(
    rec: &FreeRecord,
    opts: &SmootherOptions,
    lpp: f64,
    u_scale: f64,
) -> (Vec<Channel>, [f64; 2]) {
    let sp = opts
        .sigma_position
        .unwrap_or_else(|| noise_sd(&rec.x0).max(noise_sd(&rec.y0)))
        .max(1e-6 * lpp);
    let sh = opts
        .sigma_heading
        .unwrap_or_else(|| noise_sd(&rec.psi))
        .max(1e-6);
    let mut channels: Vec<Channel> = vec![
        (0, rec.x0.clone(), sp),
        (1, rec.y0.clone(), sp),
        (2, rec.psi.clone(), sh),
    ];
    for (k, m) in [(3, &rec.u), (4, &rec.v), (5, &rec.r)] {
        if let Some(m) = m {
            let s = noise_sd(m).max(if k == 5 { 1e-6 } else { 1e-6 * u_scale });
            channels.push((k, m.clone(), s));
        }
    }
    (channels, [sp, sh])
}

/// The forward pass: filtered and predicted states and the step Jacobians.
struct Pass {
    filtered: Vec<(V6, M6)>,
    predicted: Vec<(V6, M6)>,
    jacobians: Vec<M6>,
}

/// The extended Kalman filter over the record, from its first state (the rates from
/// the track) with the measurement noise as its spread.
fn filter(
    process: &Process,
    rec: &FreeRecord,
    channels: &[Channel],
    q: [f64; 3],
    [sp, sh]: [f64; 2],
    (lpp, u_scale): (f64, f64),
) -> Result<Pass, FreeError> {
    let n = rec.len();
    let scale = V6::new(lpp, lpp, 1.0, u_scale, u_scale, u_scale / lpp);
    let s0 = super::validate::record_states(rec)[0];
    let mut x = V6::new(s0.x0, s0.y0, s0.psi, s0.u, s0.v, s0.r);
    let mut p = M6::from_diagonal(&V6::new(
        sp * sp,
        sp * sp,
        sh * sh,
        (0.05 * u_scale).powi(2),
        (0.05 * u_scale).powi(2),
        (0.05 * u_scale / lpp).powi(2),
    ));
    let mut pass = Pass {
        filtered: Vec::with_capacity(n),
        predicted: Vec::with_capacity(n),
        jacobians: Vec::with_capacity(n),
    };
    for k in 0..n {
        if k > 0 {
            let h = rec.t[k] - rec.t[k - 1];
            let (xp, f) = process.step_jacobian(rec.t[k - 1], h, &x, &scale)?;
            let mut qd = M6::zeros();
            for i in 0..3 {
                qd[(3 + i, 3 + i)] = q[i] * h;
            }
            // The accelerations' noise reaches the positions and heading within the step.
            let a = (f - M6::identity()) / h;
            let gq = qd;
            qd += 0.5 * h * (a * gq + gq * a.transpose()) + h * h / 3.0 * a * gq * a.transpose();
            p = f * p * f.transpose() + qd;
            p = 0.5 * (p + p.transpose());
            x = xp;
            pass.jacobians.push(f);
            pass.predicted.push((x, p));
        }
        // Sequential scalar updates (the measurements' noise is independent).
        for (i, z, s) in channels {
            let innovation = z[k] - x[*i];
            let si = p[(*i, *i)] + s * s;
            if !(si.is_finite() && si > 0.0) {
                return Err(diverged(rec, k));
            }
            let gain = p.column(*i) / si;
            x += gain * innovation;
            // Joseph form with a scalar measurement.
            let mut ikh = M6::identity();
            for r in 0..6 {
                ikh[(r, *i)] -= gain[r];
            }
            p = ikh * p * ikh.transpose() + (gain * gain.transpose()) * (s * s);
            p = 0.5 * (p + p.transpose());
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(diverged(rec, k));
        }
        pass.filtered.push((x, p));
    }
    Ok(pass)
}

/// Rauch–Tung–Striebel, backwards: the smoothed states and the smoother gains C_k (for
/// the lag covariances of the rates).
#[allow(clippy::type_complexity)]
fn backward(rec: &FreeRecord, pass: &Pass) -> Result<(Vec<(V6, M6)>, Vec<M6>), FreeError> {
    let n = pass.filtered.len();
    let mut smoothed = pass.filtered.clone();
    let mut gains: Vec<M6> = vec![M6::zeros(); n];
    for k in (0..n.saturating_sub(1)).rev() {
        let (xf, pf) = pass.filtered[k];
        let (xp, pp) = pass.predicted[k];
        let f = pass.jacobians[k];
        let Some(pp_inv) = pp.try_inverse() else {
            return Err(diverged(rec, k));
        };
        let c = pf * f.transpose() * pp_inv;
        let (xs1, ps1) = smoothed[k + 1];
        let xs = xf + c * (xs1 - xp);
        let ps = pf + c * (ps1 - pp) * c.transpose();
        smoothed[k] = (xs, 0.5 * (ps + ps.transpose()));
        gains[k] = c;
    }
    Ok((smoothed, gains))
}

/// The rates: central differences of the smoothed velocities (second order in the
/// step; the model enters only through the smoothing), with their spread from the
/// smoothed covariances and the lag covariances cov(x_b, x_a) = P_b|N Cᵀ_{b−1}⋯Cᵀ_a.
#[allow(clippy::type_complexity)]
fn rates(rec: &FreeRecord, smoothed: &[(V6, M6)], gains: &[M6]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let n = smoothed.len();
    let mut rates = Vec::with_capacity(n);
    let mut sds = Vec::with_capacity(n);
    for k in 0..n {
        let (ka, kb) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let h = rec.t[kb] - rec.t[ka];
        let ((xa, pa), (xb, pb)) = (smoothed[ka], smoothed[kb]);
        let mut cross = pb;
        for g in gains.iter().take(kb).skip(ka).rev() {
            cross *= g.transpose();
        }
        rates.push(std::array::from_fn(|i| (xb[3 + i] - xa[3 + i]) / h));
        sds.push(std::array::from_fn(|i| {
            let j = 3 + i;
            (pb[(j, j)] + pa[(j, j)] - 2.0 * cross[(j, j)])
                .max(0.0)
                .sqrt()
                / h
        }));
    }
    (rates, sds)
}

fn diverged(rec: &FreeRecord, k: usize) -> FreeError {
    FreeError::input(
        format!(
            "record `{}`: the state estimate diverged at t = {} s: the prior model cannot follow the record",
            rec.id,
            crate::core::text::fixed(rec.t[k], 2)
        ),
        "check the record's signs and units (ψ, δ, x0, y0), its scale, and that the prior is a model of this ship",
    )
}

#[cfg(test)]
mod tests {
    use super::noise_sd;

    #[test]
    fn noise_sd_recovers_white_noise_on_a_cubic() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let x: Vec<f64> = (0..20000)
            .map(|k| {
                let t = k as f64 * 0.05;
                0.5 * t + 1e-3 * t * t + 1e-6 * t * t * t + noise.sample(&mut rng)
            })
            .collect();
        let s = noise_sd(&x);
        assert!((s / 0.02 - 1.0).abs() < 0.05, "{s}");
        let smooth: Vec<f64> = (0..100).map(|k| 0.3 * k as f64).collect();
        assert!(noise_sd(&smooth) < 1e-12);
    }
}
