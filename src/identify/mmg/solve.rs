//! Least squares, linear and nonlinear (Levenberg-damped Gauss–Newton), and the
//! open-water curve's inverse.

use nalgebra::{DMatrix, DVector};

/// Least squares of y on the columns of `a`: (coefficients, their covariance, RMS).
pub(super) fn linear(
    a: &DMatrix<f64>,
    y: &DVector<f64>,
) -> Option<(DVector<f64>, DMatrix<f64>, f64)> {
    let (n, p) = a.shape();
    if n < p || p == 0 {
        return None;
    }
    let ata = a.transpose() * a;
    let inv = ata.try_inverse()?;
    let x = &inv * a.transpose() * y;
    let r = y - a * &x;
    let dof = (n - p).max(1) as f64;
    let s2 = r.norm_squared() / dof;
    let rms = (r.norm_squared() / n as f64).sqrt();
    Some((x, inv * s2, rms))
}

/// Gauss–Newton with Levenberg damping on residuals `res(x)`, numeric Jacobian:
/// (x, covariance, RMS).
pub(super) fn nonlinear(
    res: &dyn Fn(&[f64]) -> Vec<f64>,
    x0: &[f64],
) -> Option<(Vec<f64>, DMatrix<f64>, f64)> {
    let p = x0.len();
    let mut x = x0.to_vec();
    let mut lambda = 1e-3;
    let cost = |x: &[f64]| res(x).iter().map(|r| r * r).sum::<f64>();
    let jac = |x: &[f64]| {
        let r0 = res(x);
        let mut j = DMatrix::zeros(r0.len(), p);
        for k in 0..p {
            let h = 1e-7 * x[k].abs().max(1e-3);
            let mut xp = x.to_vec();
            xp[k] += h;
            let rp = res(&xp);
            for i in 0..r0.len() {
                j[(i, k)] = (rp[i] - r0[i]) / h;
            }
        }
        (DVector::from_vec(r0), j)
    };
    let mut c = cost(&x);
    for _ in 0..200 {
        let (r, j) = jac(&x);
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..20 {
            let mut m = jtj.clone();
            for k in 0..p {
                m[(k, k)] *= 1.0 + lambda;
            }
            let Some(dx) = m.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let xn: Vec<f64> = x.iter().zip(dx.iter()).map(|(a, b)| a + b).collect();
            let cn = cost(&xn);
            if cn.is_finite() && cn <= c {
                let done = (c - cn) <= 1e-14 * c.max(1e-300);
                x = xn;
                c = cn;
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                if done {
                    break;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let (r, j) = jac(&x);
    let n = r.len();
    if n <= p {
        return None;
    }
    let inv = (j.transpose() * &j).try_inverse()?;
    let s2 = r.norm_squared() / (n - p) as f64;
    Some((x, inv * s2, (r.norm_squared() / n as f64).sqrt()))
}

/// J where the open-water K_T (decreasing) equals `kt`, by linear interpolation.
pub(super) fn advance_ratio(table: &[[f64; 2]], kt: f64) -> Option<f64> {
    table.windows(2).find_map(|w| {
        let ([j0, k0], [j1, k1]) = (w[0], w[1]);
        ((k0 - kt) * (k1 - kt) <= 0.0 && k0 != k1).then(|| j0 + (kt - k0) * (j1 - j0) / (k1 - k0))
    })
}
