//! Azimuth thruster models (thesis Ch. 4.2 and Sec. 6.4.3): thruster-fixed to
//! ship-fixed coefficients (Tab. 6.8/6.9), propulsion points (Eq. 6.15–6.17, Tab. 6.10),
//! the odd polynomial in the azimuth angle (Eq. 6.18) as coefficient terms, the
//! regression model of kF_y with the azimuth-speed corrector (Eq. 4.2, 4.3, Tab. 4.5)
//! and Glauert's momentum bound on kF_x (Eq. 4.4–4.9, Tab. 4.6).
//!
//! Coefficients are per thruster: `kF = F / (ρ n² D⁴)`, `kQ = Q / (ρ n² D⁵)`, with n the
//! propeller rate \[rev/s\] and D its diameter; `j = v_a / (n D)` (ERRATA: not ρnD). The
//! azimuth angle δ is positive to starboard (the thruster's jet to port, the stern
//! pushed to port), in radians inside; azimuth rates f and yaw rates r enter the
//! corrector in rev/s.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Thruster-fixed (kF_x, kF_y) to ship-fixed (k_x, k_y) at azimuth δ \[rad\]:
/// `k_x = kF_x cos δ − kF_y sin δ`, `k_y = kF_x sin δ + kF_y cos δ` (Tab. 6.8/6.9).
pub fn ship_fixed(kfx: f64, kfy: f64, delta: f64) -> (f64, f64) {
    let (s, c) = delta.sin_cos();
    (kfx * c - kfy * s, kfx * s + kfy * c)
}

/// Yaw moment coefficient about G of a thruster at (x, y) \[in diameters\] from G, with
/// the unit's own torque kQ_z: `k_n = (x k_y − y k_x) / D + kQ_z`. The thesis's OSV:
/// x = −14.34 D (34.4 m aft for D = 2.4 m), y taken as 0; Tab. 6.8/6.9's k_n then
/// follows to 0.028 (without kQ_z, to 0.12).
pub fn yaw_coefficient(kx: f64, ky: f64, kqz: f64, x_over_d: f64, y_over_d: f64) -> f64 {
    x_over_d * ky - y_over_d * kx + kqz
}

/// Least-squares polynomial `Σ cₖ xᵏ` of `degree` (coefficients from c₀).
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Vec<f64> {
    let a = DMatrix::from_fn(x.len(), degree + 1, |i, k| x[i].powi(k as i32));
    let b = DVector::from_column_slice(y);
    let sol = a.svd(true, true).solve(&b, 1e-14).expect("SVD solves");
    sol.iter().copied().collect()
}

/// Evaluates `Σ cₖ xᵏ`.
pub fn polyval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * x + ck)
}

/// One row of an open-water/oblique-flow table (Tab. 6.8/6.9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TablePoint {
    /// Azimuth angle \[rad\].
    pub delta: f64,
    /// Advance ratio j.
    pub j: f64,
    /// Ship-fixed k_x.
    pub kx: f64,
    /// Ship-fixed k_y.
    pub ky: f64,
    /// Ship-fixed k_n.
    pub kn: f64,
}

/// The curves k_x(j), k_y(j), k_n(j) of one azimuth angle, cubic least-squares fits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AzimuthCurve {
    /// Azimuth angle \[rad\].
    pub delta: f64,
    /// Coefficients of k_x(j).
    pub kx: Vec<f64>,
    /// Coefficients of k_y(j).
    pub ky: Vec<f64>,
    /// Coefficients of k_n(j).
    pub kn: Vec<f64>,
}

impl AzimuthCurve {
    /// Fits the points of one δ (at least four advance ratios).
    pub fn fit(points: &[TablePoint]) -> Option<Self> {
        if points.len() < 4 {
            return None;
        }
        let j: Vec<f64> = points.iter().map(|p| p.j).collect();
        let col = |f: &dyn Fn(&TablePoint) -> f64| points.iter().map(f).collect::<Vec<f64>>();
        Some(AzimuthCurve {
            delta: points[0].delta,
            kx: polyfit(&j, &col(&|p| p.kx), 3),
            ky: polyfit(&j, &col(&|p| p.ky), 3),
            kn: polyfit(&j, &col(&|p| p.kn), 3),
        })
    }
}

/// The ship and thruster data that set a propulsion point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Propulsion {
    /// Resistance R_t \[N\] (its magnitude is used).
    pub resistance: f64,
    /// Ship speed U0 \[m/s\].
    pub speed: f64,
    /// Water density ρ \[kg/m³\].
    pub rho: f64,
    /// Propeller diameter D \[m\].
    pub diameter: f64,
    /// Share of the thrust this thruster gives (½ for one of two).
    pub share: f64,
}

/// What the ship asks of one thruster on a straight course at U0 (Eq. 6.17):
/// `k_t = C j²` with `C = share·R_t / (ρ v_a² D² (1 − t))` and `v_a = (1 − w) U0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Demand {
    /// C of Eq. 6.17.
    pub c: f64,
    /// Advance speed v_a \[m/s\].
    pub va: f64,
    /// Propeller diameter D \[m\].
    pub diameter: f64,
}

impl Propulsion {
    /// The demand with thrust deduction t and wake fraction w.
    pub fn demand(&self, t: f64, w: f64) -> Demand {
        let va = (1.0 - w) * self.speed;
        let d = self.diameter;
        Demand {
            c: self.share * self.resistance.abs() / (self.rho * va * va * d * d * (1.0 - t)),
            va,
            diameter: d,
        }
    }

    /// The thrust deduction t and wake fraction w that make a known operating point
    /// (k_x at j, rate n \[rev/s\]) the propulsion point: `v_a = n j D`,
    /// `w = 1 − v_a/U0`, `C = k_x / j²`, `t = 1 − share·R_t/(ρ v_a² D² C)`.
    pub fn calibrate(&self, kx: f64, j: f64, n: f64) -> (f64, f64) {
        let d = self.diameter;
        let va = n * j * d;
        let c = kx / (j * j);
        let t = 1.0 - self.share * self.resistance.abs() / (self.rho * va * va * d * d * c);
        (t, 1.0 - va / self.speed)
    }
}

/// A propulsion point (Tab. 6.10) with the forces at it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// Azimuth angle \[rad\].
    pub delta: f64,
    /// Advance ratio where k_x(j) = C j².
    pub j: f64,
    /// Propeller rate n = v_a / (j D) \[rev/s\].
    pub n: f64,
    /// k_x there.
    pub kx: f64,
    /// k_y there.
    pub ky: f64,
    /// k_n there.
    pub kn: f64,
}

/// The intersection of a curve's k_x(j) with the demand C j² on 0 < j ≤ 1.5 (None
/// where the thruster cannot meet it there).
pub fn operating_point(curve: &AzimuthCurve, demand: &Demand) -> Option<OperatingPoint> {
    let g = |j: f64| polyval(&curve.kx, j) - demand.c * j * j;
    let (mut a, mut b) = (1e-9, 1.5);
    if g(a) <= 0.0 || g(b) >= 0.0 {
        return None;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if g(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let j = 0.5 * (a + b);
    Some(OperatingPoint {
        delta: curve.delta,
        j,
        n: demand.va / (j * demand.diameter),
        kx: polyval(&curve.kx, j),
        ky: polyval(&curve.ky, j),
        kn: polyval(&curve.kn, j),
    })
}

/// The thruster's contribution as terms of the prime system (Eq. 6.18):
/// `X = X0`, `Y = Y0 + Y_δ δ + Y_δδδ δ³`, `N = N0 + N_δ δ + N_δδδ δ³`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AzimuthTerms {
    /// X'0: the thrust at δ = 0.
    pub x0: f64,
    /// Y'0.
    pub y0: f64,
    /// Y'_δ \[1/rad\].
    pub yd: f64,
    /// Y'_δδδ \[1/rad³\].
    pub yddd: f64,
    /// N'0.
    pub n0: f64,
    /// N'_δ.
    pub nd: f64,
    /// N'_δδδ.
    pub nddd: f64,
    /// RMS of the Y' fit residual.
    pub y_rms: f64,
    /// RMS of the N' fit residual.
    pub n_rms: f64,
}

/// Least squares `v = c0 + c1 δ + c3 δ³`, with the residual RMS.
fn odd_cubic(delta: &[f64], v: &[f64]) -> ([f64; 3], f64) {
    let a = DMatrix::from_fn(delta.len(), 3, |i, k| match k {
        0 => 1.0,
        1 => delta[i],
        _ => delta[i].powi(3),
    });
    let b = DVector::from_column_slice(v);
    let c = a
        .clone()
        .svd(true, true)
        .solve(&b, 1e-14)
        .expect("SVD solves");
    let r = &a * &c - b;
    (
        [c[0], c[1], c[2]],
        (r.norm_squared() / delta.len() as f64).sqrt(),
    )
}

/// Eq. 6.18 from the propulsion points of a thruster of diameter D \[m\]: the forces at
/// each point in the prime system (`Y' = k_y ρ n² D⁴ / (½ρU0²L²)`,
/// `N' = k_n ρ n² D⁵ / (½ρU0²L³)`), an odd cubic in δ fitted through them; X'0 is the
/// thrust of the point nearest δ = 0.
pub fn azimuth_terms(
    points: &[OperatingPoint],
    diameter: f64,
    u0: f64,
    lpp: f64,
) -> Option<AzimuthTerms> {
    if points.len() < 3 {
        return None;
    }
    let f = |k: f64, n: f64, power: i32| {
        2.0 * k * n * n * diameter.powi(power) / (u0 * u0 * lpp.powi(power - 2))
    };
    let d: Vec<f64> = points.iter().map(|p| p.delta).collect();
    let y: Vec<f64> = points.iter().map(|p| f(p.ky, p.n, 4)).collect();
    let n: Vec<f64> = points.iter().map(|p| f(p.kn, p.n, 5)).collect();
    let p0 = points
        .iter()
        .min_by(|a, b| a.delta.abs().total_cmp(&b.delta.abs()))
        .expect("points");
    let (cy, y_rms) = odd_cubic(&d, &y);
    let (cn, n_rms) = odd_cubic(&d, &n);
    Some(AzimuthTerms {
        x0: f(p0.kx, p0.n, 4),
        y0: cy[0],
        yd: cy[1],
        yddd: cy[2],
        n0: cn[0],
        nd: cn[1],
        nddd: cn[2],
        y_rms,
        n_rms,
    })
}

/// kF_y of the regression model (Eq. 4.3): `−0.53 j δ² + 1.62 j δ + 2.5 f` for
/// 0 < δ < 90° (δ in rad, f the azimuth rate in rev/s).
pub fn kfy_regression(delta: f64, j: f64, f: f64) -> f64 {
    -0.53 * j * delta * delta + 1.62 * j * delta + azimuth_speed_correction(f)
}

/// The azimuth-speed corrector of kF_y (Eq. 4.2): `2.5 f`, f in rev/s.
pub fn azimuth_speed_correction(f: f64) -> f64 {
    2.5 * f
}

/// Induced advance ratio `j_i = v_ix/(nD)` that gives kF_x by Glauert's momentum theory
/// at δ = 90° (Eq. 4.5–4.7): `kF_x = (π/2) j_i √(j² + j_i²)`, solved for j_i.
pub fn induced_advance(kfx: f64, j: f64) -> f64 {
    let c = 2.0 * kfx / std::f64::consts::PI;
    let j2 = j * j;
    (0.5 * (-j2 + (j2 * j2 + 4.0 * c * c).sqrt())).sqrt()
}

/// The fit of the induced advance ratio over j (Eq. 4.8): `j_i = −0.4 j² + 0.5 j + 0.7`.
pub fn induced_advance_fit(j: f64) -> f64 {
    -0.4 * j * j + 0.5 * j + 0.7
}

/// Largest kF_x (at δ = 90°) by Eq. 4.7 with Eq. 4.8; with `reverse` (the unit turning
/// the other way, Eq. 4.9) less `0.9 j + 0.1`.
pub fn kfx_max(j: f64, reverse: bool) -> f64 {
    let ji = induced_advance_fit(j);
    let k = 0.5 * std::f64::consts::PI * ji * (j * j + ji * ji).sqrt();
    if reverse {
        k - (0.9 * j + 0.1)
    } else {
        k
    }
}

#[cfg(test)]
mod tests {

    use crate::devices::thruster::{induced_advance, polyfit, polyval};
    #[test]
    fn polyfit_recovers_a_cubic() {
        let x: Vec<f64> = (0..7).map(|i| i as f64 * 0.2).collect();
        let c = [0.7, -0.6, 0.1, -0.05];
        let y: Vec<f64> = x.iter().map(|&v| polyval(&c, v)).collect();
        let f = polyfit(&x, &y, 3);
        for (a, b) in f.iter().zip(c) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn induced_advance_inverts_glauert() {
        for (j, ji) in [(0.0f64, 0.68f64), (0.3, 0.8), (1.0, 0.79)] {
            let k = 0.5 * std::f64::consts::PI * ji * (j * j + ji * ji).sqrt();
            assert!((induced_advance(k, j) - ji).abs() < 1e-12);
        }
    }
}
