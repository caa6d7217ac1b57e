//! The polynomial route of thesis Sec. 6.4.1 (Eq. 6.2–6.8, Tab. 6.4): force against
//! velocity from one pure test, with the acceleration terms cancelled by pairing.
//!
//! In a pure test x = x̂ cos θ, and the samples at θ and 2π − θ share the velocity while
//! the acceleration ẋ = −x̂ω sin θ changes sign. Every term linear in the acceleration
//! (Tẋ ẋ, Tẋx ẋx, Tẋxx ẋx²) is odd in sin θ, so the mean of the pair is the velocity
//! part `F'(x') = a + b x' + c x'² + d x'³` and the half-difference the acceleration
//! part. The cubic is fitted by least squares to the pairs of the last period; the
//! mirrored sample is interpolated linearly where the sampling does not hold it.

use crate::core::motion::TestKind;
use crate::core::terms::Force;
use crate::identify::run_fit::RunFit;
use nalgebra::{Matrix4, Vector4};
use serde::Serialize;

/// One channel's polynomial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolynomialFit {
    /// Run id.
    pub run: String,
    /// Test kind.
    pub test: TestKind,
    /// Channel.
    pub force: Force,
    /// a, b, c, d of F' = a + b x' + c x'² + d x'³ (x' = Δu', v' or r').
    pub coef: [f64; 4],
    /// The mirrored data points (x', mean of the pair F').
    pub points: Vec<(f64, f64)>,
    /// The acceleration-dependent part (x', half-difference of the pair F').
    pub acceleration: Vec<(f64, f64)>,
}

/// Where `at` falls in `t`: (lo, hi, w) with the value y[lo] + w (y[hi] − y[lo]) (lo =
/// hi on a sample, to 1e-9 of the record's span); None outside.
fn bracket(t: &[f64], at: f64) -> Option<(usize, usize, f64)> {
    let i = t.partition_point(|&x| x < at);
    if i < t.len() && (t[i] - at).abs() <= 1e-9 * (t[t.len() - 1] - t[0]).abs().max(1.0) {
        return Some((i, i, 0.0));
    }
    if i == 0 || i >= t.len() {
        return None;
    }
    Some((i - 1, i, (at - t[i - 1]) / (t[i] - t[i - 1])))
}

/// The polynomial route for the three channels of a pure surge, sway or yaw run
/// (None for a combined run, whose velocities are not one variable).
pub fn polynomial_route(fit: &RunFit, lpp: f64, rho: f64) -> Option<Vec<PolynomialFit>> {
    let m = &fit.spec.motion;
    let (amp_prime, kind) = match m.kind {
        TestKind::Surge => (m.u_amp / m.speed, m.kind),
        TestKind::Sway => (m.v_amp / m.speed, m.kind),
        TestKind::Yaw => (m.r_amp * lpp / m.speed, m.kind),
        TestKind::SwayYaw => return None,
    };
    let t = &fit.window_time;
    let period = m.period();
    let t_end = *t.last()?;
    let start = t.partition_point(|&x| x <= t_end - period + 1e-9 * period);
    let two_pi = 2.0 * std::f64::consts::PI;
    let q = 0.5 * rho * m.speed * m.speed * lpp * lpp;
    // Each sample of the first half period and its mirror, once for the three channels:
    // (i, x′, where the mirror falls).
    let mut pairs = Vec::new();
    for i in start..t.len() {
        let phi = m.theta(t[i]).rem_euclid(two_pi);
        if phi > std::f64::consts::PI + 1e-12 {
            continue;
        }
        let mut tm = t[i] + (two_pi - 2.0 * phi) / m.omega;
        while tm > t_end + 1e-9 * period {
            tm -= period;
        }
        while tm <= t_end - period - 1e-9 * period {
            tm += period;
        }
        let Some(at) = bracket(t, tm) else {
            continue;
        };
        pairs.push((i, amp_prime * phi.cos(), at));
    }
    let mut out = Vec::new();
    for force in Force::ALL {
        let y = &fit.window_values[force.index()];
        let scale = if force == Force::N { q * lpp } else { q };
        let mut points = Vec::with_capacity(pairs.len());
        let mut acceleration = Vec::with_capacity(pairs.len());
        for &(i, x, (lo, hi, w)) in &pairs {
            let ym = y[lo] + w * (y[hi] - y[lo]);
            points.push((x, 0.5 * (y[i] + ym) / scale));
            acceleration.push((x, 0.5 * (y[i] - ym) / scale));
        }
        let mut ata = Matrix4::zeros();
        let mut aty = Vector4::zeros();
        for &(x, f) in &points {
            let row = Vector4::new(1.0, x, x * x, x * x * x);
            ata += row * row.transpose();
            aty += row * f;
        }
        let coef = ata.lu().solve(&aty)?;
        out.push(PolynomialFit {
            run: fit.spec.id.clone(),
            test: kind,
            force,
            coef: [coef[0], coef[1], coef[2], coef[3]],
            points,
            acceleration,
        });
    }
    Some(out)
}
