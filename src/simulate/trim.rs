//! The straight-course equilibrium before execute (IMO MSC.137(76)).

use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// The straight-course equilibrium: Δu, v, δ with r = 0 that zero X, Y, N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trim {
    /// u \[m/s\].
    pub u: f64,
    /// v \[m/s\].
    pub v: f64,
    /// δ \[rad\].
    pub delta: f64,
    /// max |F_i| / (½ρU0²L²) (N: L³) at the solution.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
}

/// Newton on the 3×3 system F(u, v, δ) = 0 at r = 0 (IMO MSC.137(76): a steady approach
/// with zero yaw rate), from u = U0, v = 0, δ = 0.
///
/// # Errors
/// [`SimError::NoTrim`] when Newton meets a singular Jacobian, leaves the physical
/// range (u ≤ 0, |δ| > 1 rad) or does not converge in 50 iterations.
pub fn trim(model: &ShipModel) -> Result<Trim, SimError> {
    steady(model, 0.0, [model.u0, 0.0, 0.0])
}

/// The steady turn at yaw rate `r` \[rad/s\]: Newton on F(u, v, δ) = 0 (every
/// acceleration zero) from `start` (u, v \[m/s\], δ \[rad\]); r = 0 is the
/// straight-course [`trim`]. The reverse spiral (Bech) is this at a ladder of r.
///
/// # Errors
/// As [`trim`].
pub fn steady(model: &ShipModel, r: f64, start: [f64; 3]) -> Result<Trim, SimError> {
    let q = 0.5 * model.rho * model.u0 * model.u0 * model.lpp * model.lpp;
    let norm = [q, q, q * model.lpp];
    let resid = |x: &Vector3<f64>| -> Vector3<f64> {
        let (_, f) = model.system(x[0], x[1], r, x[2]);
        Vector3::new(f[0] / norm[0], f[1] / norm[1], f[2] / norm[2])
    };
    let mut x = Vector3::from(start);
    let scales = [model.u0, model.u0, 1.0];
    for it in 0..50 {
        let f0 = resid(&x);
        let res = f0.amax();
        if res < 1e-13 {
            return Ok(Trim {
                u: x[0],
                v: x[1],
                delta: x[2],
                residual: res,
                iterations: it,
            });
        }
        let mut j = Matrix3::zeros();
        for k in 0..3 {
            let h = 1e-6 * scales[k];
            let mut xp = x;
            xp[k] += h;
            let mut xm = x;
            xm[k] -= h;
            let col = (resid(&xp) - resid(&xm)) / (2.0 * h);
            j.set_column(k, &col);
        }
        let dx = j.lu().solve(&(-f0)).ok_or_else(|| SimError::NoTrim(format!("the Jacobian of X, Y, N in (u, v, δ) is singular at u = {:.4} m/s, v = {:.4} m/s, δ = {:.3}°", x[0], x[1], x[2].to_degrees())))?;
        x += dx;
        if !x.iter().all(|v| v.is_finite()) || x[0] <= 0.0 || x[2].abs() > 1.0 {
            return Err(SimError::NoTrim(format!("Newton left the physical range (u = {:.4} m/s, v = {:.4} m/s, δ = {:.2}°) from a residual of {res:.3e}", x[0], x[1], x[2].to_degrees())));
        }
    }
    let res = resid(&x).amax();
    if res < 1e-9 {
        return Ok(Trim {
            u: x[0],
            v: x[1],
            delta: x[2],
            residual: res,
            iterations: 50,
        });
    }
    Err(SimError::NoTrim(format!(
        "Newton did not converge in 50 iterations (residual {res:.3e})"
    )))
}
