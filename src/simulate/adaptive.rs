//! The adaptive integrator: the embedded Runge–Kutta pair of Dormand and Prince, 5(4)
//! with local extrapolation, its error estimate, step-size control and continuous
//! (dense) output of order 4.
//!
//! Source: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, Sec. II.4 (Table 4.6, the tableau), II.5
//! (dense output, the coefficients of the code DOPRI5's `contd5`), II.4 (the
//! starting step, Eq. 4.14 and the procedure after it; the step control, Eq. 4.12–4.13).
//!
//! The error of a step is the weighted root mean square of the difference between the
//! orders 5 and 4, each component weighted by `atol_i + rtol · max(|y0_i|, |y1_i|)`; a
//! step is accepted when it is at most 1. The absolute tolerances are scaled by the ship
//! ([`Tolerance`]): lengths by L, velocities by U0, the yaw rate by U0/L, angles by 1.

/// The integrated state: u, v, r, ψ, x, y, δ.
pub(super) type Vec7 = [f64; 7];
use serde::Serialize;

/// The adaptive integrator's accuracy: a step is accepted when its estimated error is
/// within `atol · scale + rtol · |y|` in the weighted root-mean-square norm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, dimensionless: × L for x0, y0 \[m\], × U0 for u, v \[m/s\],
    /// × U0/L for r \[rad/s\], × 1 for ψ and δ \[rad\].
    pub atol: f64,
    /// Largest step, in ship lengths travelled at U0 (× L/U0 \[s\]).
    pub max_step: f64,
}

impl Default for Tolerance {
    /// rtol = atol = 1e-6, the largest step one ship length: the measures then agree
    /// with RK4 at h = 0.005 s within 0.05 % (the accuracy test in `tests/`).
    fn default() -> Self {
        Tolerance {
            rtol: 1e-6,
            atol: 1e-6,
            max_step: 1.0,
        }
    }
}

impl Tolerance {
    /// Checks the tolerances: within \[1e-12, 0.1\] (below 1e-12 the rounding of the
    /// state's own digits exceeds them), the largest step positive and finite.
    ///
    /// # Errors
    /// [`crate::simulate::SimError::Options`] for a tolerance that is not positive and finite, with the fix.
    pub fn check(&self) -> Result<(), crate::simulate::error::SimError> {
        for (name, v, range) in [
            ("relative tolerance", self.rtol, (1e-12, 0.1)),
            ("absolute tolerance", self.atol, (1e-12, 0.1)),
            ("largest step (ship lengths)", self.max_step, (1e-6, 1e3)),
        ] {
            if !(v.is_finite() && v >= range.0 && v <= range.1) {
                return Err(crate::simulate::error::SimError::options(
                    format!(
                        "the adaptive integrator's {name} is {}",
                        crate::core::text::num(v)
                    ),
                    format!(
                        "give a value from {} to {}",
                        crate::core::text::num(range.0),
                        crate::core::text::num(range.1)
                    ),
                ));
            }
        }
        Ok(())
    }
}

// Dormand–Prince 5(4), Hairer et al. Table II.4.6.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [0.2];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// The fifth-order weights (also the last stage's row: first same as last).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// b − b̂: the fifth-order weights less the fourth-order ones.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// The dense output's coefficients (DOPRI5's `contd5`).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// One accepted step's continuous output: y(t0 + θh) for θ in \[0, 1\].
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start \[s\].
    pub t0: f64,
    /// Length \[s\].
    pub h: f64,
    rc: [Vec7; 5],
    /// The state at the end.
    pub y1: Vec7,
}

impl Segment {
    /// The state at θ ∈ \[0, 1\] of the step (order 4).
    pub fn at_theta(&self, theta: f64) -> Vec7 {
        let t1 = 1.0 - theta;
        let r = &self.rc;
        std::array::from_fn(|i| {
            r[0][i] + theta * (r[1][i] + t1 * (r[2][i] + theta * (r[3][i] + t1 * r[4][i])))
        })
    }

    /// The state at the start.
    pub fn y0(&self) -> Vec7 {
        self.rc[0]
    }

    /// The state at time t (clamped to the step).
    pub fn at(&self, t: f64) -> Vec7 {
        self.at_theta(((t - self.t0) / self.h).clamp(0.0, 1.0))
    }
}

/// A step attempt: the state at its end, the derivative there, its error (the weighted
/// norm, 1 at the tolerance; infinite when a value is not finite), and its segment.
pub(super) struct Attempt {
    pub(super) y1: Vec7,
    pub(super) k7: Vec7,
    pub(super) error: f64,
    pub(super) segment: Segment,
}

fn combine(y: &Vec7, h: f64, ks: &[Vec7], a: &[f64]) -> Vec7 {
    std::array::from_fn(|i| {
        let mut s = 0.0;
        for (k, c) in ks.iter().zip(a) {
            s += c * k[i];
        }
        y[i] + h * s
    })
}

/// The weights `atol_i + rtol · max(|a_i|, |b_i|)`.
pub(super) fn weights(tol: &Tolerance, scale: &Vec7, a: &Vec7, b: &Vec7) -> Vec7 {
    std::array::from_fn(|i| tol.atol * scale[i] + tol.rtol * a[i].abs().max(b[i].abs()))
}

/// The weighted root mean square of `e`.
pub(super) fn norm(e: &Vec7, w: &Vec7) -> f64 {
    let s: f64 = e.iter().zip(w).map(|(e, w)| (e / w) * (e / w)).sum();
    (s / 7.0).sqrt()
}

/// One Dormand–Prince step of size h from (t, y) with the derivative k1 there.
pub(super) fn attempt<E>(
    f: &mut impl FnMut(f64, &Vec7) -> Result<Vec7, E>,
    t: f64,
    y: &Vec7,
    k1: &Vec7,
    h: f64,
    tol: &Tolerance,
    scale: &Vec7,
) -> Result<Attempt, E> {
    let k2 = f(t + C[1] * h, &combine(y, h, &[*k1], &A2))?;
    let k3 = f(t + C[2] * h, &combine(y, h, &[*k1, k2], &A3))?;
    let k4 = f(t + C[3] * h, &combine(y, h, &[*k1, k2, k3], &A4))?;
    let k5 = f(t + C[4] * h, &combine(y, h, &[*k1, k2, k3, k4], &A5))?;
    let k6 = f(t + h, &combine(y, h, &[*k1, k2, k3, k4, k5], &A6))?;
    let ks = [*k1, k2, k3, k4, k5, k6];
    let y1 = combine(y, h, &ks, &B);
    let k7 = f(t + h, &y1)?;
    let all = [*k1, k2, k3, k4, k5, k6, k7];
    let e: Vec7 =
        std::array::from_fn(|i| h * all.iter().zip(E).map(|(k, c)| c * k[i]).sum::<f64>());
    let finite = y1.iter().chain(&k7).all(|x| x.is_finite());
    let error = if finite {
        norm(&e, &weights(tol, scale, y, &y1))
    } else {
        f64::INFINITY
    };
    let error = if error.is_nan() { f64::INFINITY } else { error };
    let diff: Vec7 = std::array::from_fn(|i| y1[i] - y[i]);
    let bspl: Vec7 = std::array::from_fn(|i| h * k1[i] - diff[i]);
    let rc = [
        *y,
        diff,
        bspl,
        std::array::from_fn(|i| diff[i] - h * k7[i] - bspl[i]),
        std::array::from_fn(|i| h * all.iter().zip(D).map(|(k, c)| c * k[i]).sum::<f64>()),
    ];
    Ok(Attempt {
        y1,
        k7,
        error,
        segment: Segment { t0: t, h, rc, y1 },
    })
}

/// The factor the next step is scaled by after a step of error `error` (Hairer et al.
/// Eq. II.4.13, safety 0.9, within \[0.2, 5\]; at most 1 right after a rejection).
pub(super) fn factor(error: f64, rejected: bool) -> f64 {
    let f = if error > 0.0 {
        0.9 * error.powf(-0.2)
    } else {
        5.0
    };
    f.clamp(0.2, if rejected { 1.0 } else { 5.0 })
}

/// The starting step (Hairer et al. Sec. II.4, "starting step size"): from the sizes of
/// y, f(y) and the change of f over a trial Euler step, at most `max_step`.
pub(super) fn first_step<E>(
    f: &mut impl FnMut(f64, &Vec7) -> Result<Vec7, E>,
    t: f64,
    y: &Vec7,
    k1: &Vec7,
    tol: &Tolerance,
    scale: &Vec7,
    max_step: f64,
) -> Result<f64, E> {
    let w = weights(tol, scale, y, y);
    let d0 = norm(y, &w);
    let d1 = norm(k1, &w);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(max_step);
    let y1: Vec7 = std::array::from_fn(|i| y[i] + h0 * k1[i]);
    let k2 = f(t + h0, &y1)?;
    let dk: Vec7 = std::array::from_fn(|i| k2[i] - k1[i]);
    let d2 = norm(&dk, &w) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    let h = (100.0 * h0).min(h1).min(max_step);
    Ok(if h.is_finite() && h > 0.0 {
        h
    } else {
        max_step
    })
}

/// A root of `g` on the segment between θ = 0 and 1 (g(0) and g(1) of opposite signs
/// or one zero), by the Illinois variant of regula falsi to 1e-12 of the step.
pub fn root_on(seg: &Segment, g: impl Fn(&Vec7) -> f64) -> f64 {
    let (mut a, mut b) = (0.0, 1.0);
    let (mut ga, mut gb) = (g(&seg.y0()), g(&seg.y1));
    if ga == 0.0 {
        return 0.0;
    }
    if gb == 0.0 {
        return 1.0;
    }
    let mut side = 0;
    for _ in 0..200 {
        let c = if ga != gb {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        let gc = g(&seg.at_theta(c));
        if gc == 0.0 || (b - a) < 1e-12 {
            return c;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b)
}

/// The continuous output of a run: its accepted steps in time order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dense {
    /// The steps.
    pub segments: Vec<Segment>,
}

impl Dense {
    /// The first time at or after `from` \[s\] where `g` crosses `level` (from either
    /// side, or reaches it), and the state there.
    pub fn crossing(&self, g: impl Fn(&Vec7) -> f64, level: f64, from: f64) -> Option<(f64, Vec7)> {
        let start = self.segments.partition_point(|s| s.t0 + s.h <= from);
        for seg in &self.segments[start..] {
            let (a, b) = (g(&seg.y0()) - level, g(&seg.y1) - level);
            if a * b <= 0.0 && a != b {
                let theta = root_on(seg, |y| g(y) - level);
                let t = seg.t0 + theta * seg.h;
                if t >= from {
                    return Some((t, seg.at_theta(theta)));
                }
            }
        }
        None
    }

    /// Every time in \[from, to\] where `g` changes sign, and the state there.
    pub fn roots(&self, g: impl Fn(&Vec7) -> f64, from: f64, to: f64) -> Vec<(f64, Vec7)> {
        let start = self.segments.partition_point(|s| s.t0 + s.h <= from);
        let mut out = Vec::new();
        for seg in &self.segments[start..] {
            if seg.t0 > to {
                break;
            }
            let (a, b) = (g(&seg.y0()), g(&seg.y1));
            if a * b < 0.0 {
                let theta = root_on(seg, &g);
                let t = seg.t0 + theta * seg.h;
                if t >= from && t <= to {
                    out.push((t, seg.at_theta(theta)));
                }
            }
        }
        out
    }

    /// The state at time t (None outside the run).
    pub fn at(&self, t: f64) -> Option<Vec7> {
        let k = self.segments.partition_point(|s| s.t0 + s.h < t);
        let seg = self.segments.get(k)?;
        (t >= seg.t0 - 1e-12).then(|| seg.at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::Vec7;
    use super::{attempt, factor, first_step, Dense, Tolerance};

    /// y' = A y for a rotation plus decay, solved exactly: the pair's steps and its
    /// dense output agree with the exact solution to the tolerance.
    #[test]
    fn linear_system_to_tolerance() {
        let lambda = -0.1;
        let w = 0.7;
        let mut f = |_t: f64, y: &Vec7| -> Result<Vec7, ()> {
            let mut d = [0.0; 7];
            d[0] = lambda * y[0] - w * y[1];
            d[1] = w * y[0] + lambda * y[1];
            d[2] = 1.0;
            Ok(d)
        };
        let exact = |t: f64| {
            let e = (lambda * t).exp();
            [e * (w * t).cos(), e * (w * t).sin(), t]
        };
        let tol = Tolerance {
            rtol: 1e-9,
            atol: 1e-9,
            max_step: 1.0,
        };
        let scale = [1.0; 7];
        let (mut t, mut y) = (0.0, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut k1 = f(t, &y).unwrap();
        let mut h = first_step(&mut f, t, &y, &k1, &tol, &scale, 1.0).unwrap();
        let mut dense = Dense::default();
        while t < 20.0 {
            let hh = h.min(20.0 - t);
            let a = attempt(&mut f, t, &y, &k1, hh, &tol, &scale).unwrap();
            if a.error <= 1.0 {
                t += hh;
                y = a.y1;
                k1 = a.k7;
                dense.segments.push(a.segment);
            }
            h = hh * factor(a.error, a.error > 1.0);
        }
        let e = exact(20.0);
        for i in 0..3 {
            assert!((y[i] - e[i]).abs() < 1e-7, "{i}: {} vs {}", y[i], e[i]);
        }
        for k in 0..200 {
            let tt = 0.1 * k as f64 + 0.013;
            let d = dense.at(tt).unwrap();
            let e = exact(tt);
            assert!((d[0] - e[0]).abs() < 1e-6 && (d[1] - e[1]).abs() < 1e-6);
        }
        // The first crossing of y0 = 0 is at ωt = π/2.
        let (tc, _) = dense.crossing(|y| y[0], 0.0, 0.0).unwrap();
        assert!((tc - std::f64::consts::FRAC_PI_2 / w).abs() < 1e-6, "{tc}");
        let roots = dense.roots(|y| y[1], 0.1, 20.0);
        // sin ωt = 0 at ωt = π, 2π, 3π, 4π within 20 s.
        assert_eq!(roots.len(), 4);
        assert!((roots[0].0 - std::f64::consts::PI / w).abs() < 1e-6);
    }

    #[test]
    fn fifth_order_convergence() {
        // y' = y on [0, 1] with fixed steps: halving h divides the error by about 32.
        let mut f = |_t: f64, y: &Vec7| -> Result<Vec7, ()> { Ok(*y) };
        let tol = Tolerance::default();
        let mut err = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [1.0; 7];
            for i in 0..n {
                let k1 = f(i as f64 * h, &y).unwrap();
                y = attempt(&mut f, i as f64 * h, &y, &k1, h, &tol, &[1.0; 7])
                    .unwrap()
                    .y1;
            }
            (y[0] - std::f64::consts::E).abs()
        };
        let (e10, e20) = (err(10), err(20));
        let ratio = e10 / e20;
        assert!(ratio > 25.0 && ratio < 40.0, "{ratio}");
    }
}
