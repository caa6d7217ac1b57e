//! The low-speed hull: what the simulator uses where the identified derivatives, an
//! expansion about straight-ahead motion at U0, do not hold (a ship at rest, crabbing
//! sideways under its thrusters). An extension of spec §3: `low_speed` in a coefficient
//! file, and `open_water` on its azimuth thrusters.
//!
//! **Hull.** Cross-flow drag by strip theory (Hooft, "The cross flow drag on a
//! manoeuvring ship", Ocean Eng. 21(3), 1994; Fossen, *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, 2nd ed., 2021, Sec. 6.7): each strip of the
//! lateral area, from `x_aft_m` to `x_fore_m` at draft T, meets the local cross-flow
//! v + x r and is dragged by ½ρ T C_D(x) |v + x r| (v + x r) per metre,
//!
//! `Y = −½ρT ∫ C_D(x) |v + xr| (v + xr) dx`, `N = −½ρT ∫ C_D(x) x |v + xr| (v + xr) dx`,
//!
//! with C_D one number or a table over x (linear between rows, held at the ends). The
//! integrals are exact: between the table's rows and the point where v + x r changes
//! sign the integrand is a polynomial of degree ≤ 4, which three-point Gauss–Legendre
//! integrates exactly. Ahead, the resistance at U0 scaled with u²:
//! `X = −R0 u|u| / U0²` (a constant resistance coefficient, as at low Froude numbers).
//! The lift: the simulator adds the identified linear terms (Y_v v, Y_r r, N_v v, N_r r,
//! dimensional at U0) scaled by |u|/U0, as the lift of a slender body and its Munk
//! moment grow with the speed ahead; at rest they vanish. The identified nonlinear
//! terms (Y_vvv, ...), which hold the cross-flow drag at U0, are left out: the strips
//! give it.
//!
//! **Handover.** Between the forward speeds u_a < u_b of `handover_u_m_s` the hull
//! hands over with the weight w(u) = 3s² − 2s³, s = (u − u_a)/(u_b − u_a) clamped to
//! \[0, 1\]: the velocity forces are w · (identified terms) + (1 − w) · (low-speed
//! model); above u_b the identified terms alone, below u_a the low-speed model alone.
//! The acceleration terms (the added masses) hold at every speed and are not weighed.
//! Each azimuth thruster hands over the same way, from Eq. 6.18 (fitted at U0) to its
//! open-water thrust `K_T(J) ρ n² D⁴` along its azimuth angle α, with
//! `J = ((1 − w_T)(u − y r) cos α + (v + x r) sin α) / (nD)` (the thruster's own
//! velocity along its thrust, the wake on the ahead part only).
//!
//! ```
//! use pmm::devices::low_speed::{CrossFlowDrag, LowSpeed};
//! let hull = LowSpeed {
//!     handover_u_m_s: [0.5, 1.5],
//!     draft_m: 5.0,
//!     x_aft_m: -37.2,
//!     x_fore_m: 37.2,
//!     drag_coefficient: CrossFlowDrag::Uniform(0.67),
//!     resistance_at_u0_n: 15_560.0,
//!     source: None,
//! };
//! hull.check(2.0).unwrap();
//! // Pure sway at 1 m/s: Y = −½ρ T C_D L v|v|.
//! let [_, y, n] = hull.forces(1025.0, 2.0, 0.0, 1.0, 0.0);
//! assert!((y + 0.5 * 1025.0 * 5.0 * 0.67 * 74.4).abs() < 1e-6 && n.abs() < 1e-6);
//! assert_eq!(hull.weight(0.2), 0.0);
//! assert_eq!(hull.weight(1.5), 1.0);
//! ```

use serde::{Deserialize, Serialize};

/// The sectional cross-flow drag coefficient C_D.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CrossFlowDrag {
    /// One value along the whole length.
    Uniform(f64),
    /// Rows \[x \[m\], C_D\], x increasing: linear between rows, held at the ends.
    Table(Vec<[f64; 2]>),
}

/// The low-speed hull model of a coefficient file (`low_speed`, extension of spec §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowSpeed {
    /// Forward speeds \[u_a, u_b\] \[m/s\] of the handover: below u_a this model alone,
    /// above u_b the identified derivatives alone; 0 ≤ u_a < u_b ≤ U0.
    pub handover_u_m_s: [f64; 2],
    /// Draft T of the strips \[m\].
    pub draft_m: f64,
    /// Aft end of the lateral area, x from the origin \[m\] (negative).
    pub x_aft_m: f64,
    /// Fore end of the lateral area \[m\].
    pub x_fore_m: f64,
    /// Sectional cross-flow drag coefficient C_D (Hoerner's 2D curve gives it from
    /// B/2T; a 90° static drift test measures it).
    pub drag_coefficient: CrossFlowDrag,
    /// Straight-ahead resistance R0 of the hull at U0 \[N\].
    pub resistance_at_u0_n: f64,
    /// Where the values come from, for people (an assumption, a test).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// Why a low-speed model or an open-water table cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what}; fix: {fix}")]
pub struct LowSpeedError {
    /// What is wrong, with the value.
    pub what: String,
    /// What to do.
    pub fix: String,
}

fn bad(what: String, fix: &str) -> LowSpeedError {
    LowSpeedError {
        what,
        fix: fix.into(),
    }
}

/// Checks a table of rows \[x, y\]: finite, at least one row, x increasing.
///
/// # Errors
/// [`LowSpeedError`] for a table that is empty, not finite, or not in increasing angle, with `fix`.
pub fn check_table(table: &[[f64; 2]], what: &str, fix: &str) -> Result<(), LowSpeedError> {
    if table.is_empty() {
        return Err(bad(format!("{what} has no rows"), fix));
    }
    for (i, [x, y]) in table.iter().enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            return Err(bad(
                format!("{what} row {i} is not two finite numbers"),
                fix,
            ));
        }
        if i > 0 && *x <= table[i - 1][0] {
            return Err(bad(
                format!(
                    "{what}: the first column does not increase at row {i} ({})",
                    crate::core::text::num(*x)
                ),
                "sort the rows, each value once",
            ));
        }
    }
    Ok(())
}

/// Where x falls among `rows` whose `key` increases (at least one row): the rows
/// (i, j) around it and the weight w of row j, so that a column y at x is
/// y_i + w (y_j − y_i); at or beyond an end, i = j and w = 0 (held at the ends). The
/// open-water and drag tables here and the tunnel thruster's speed table use it.
pub fn bracket<T>(rows: &[T], key: impl Fn(&T) -> f64, x: f64) -> (usize, usize, f64) {
    let last = rows.len() - 1;
    if x <= key(&rows[0]) {
        return (0, 0, 0.0);
    }
    if x >= key(&rows[last]) {
        return (last, last, 0.0);
    }
    let k = rows.partition_point(|r| key(r) <= x);
    let (x0, x1) = (key(&rows[k - 1]), key(&rows[k]));
    (k - 1, k, (x - x0) / (x1 - x0))
}

/// A table of rows \[x, y\] at x: linear between rows, held at the ends.
pub fn interpolate(table: &[[f64; 2]], x: f64) -> f64 {
    let (i, j, w) = bracket(table, |p| p[0], x);
    table[i][1] + w * (table[j][1] - table[i][1])
}

/// Three-point Gauss–Legendre nodes and weights on \[−1, 1\]: exact to degree 5.
const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

impl LowSpeed {
    /// Checks every value; `u0` is the file's reference speed \[m/s\].
    ///
    /// # Errors
    /// [`LowSpeedError`] for a table or value out of range, with the fix.
    pub fn check(&self, u0: f64) -> Result<(), LowSpeedError> {
        let [ua, ub] = self.handover_u_m_s;
        if !(ua.is_finite() && ub.is_finite() && 0.0 <= ua && ua < ub && ub <= u0) {
            return Err(bad(
                format!(
                    "handover_u_m_s = [{}, {}] is not 0 ≤ u_a < u_b ≤ U0 = {} m/s",
                    crate::core::text::num(ua),
                    crate::core::text::num(ub),
                    crate::core::text::num(u0)
                ),
                "give the forward speeds [m/s] between which the identified derivatives take over, at most U0, where they were measured",
            ));
        }
        if !(self.draft_m.is_finite() && self.draft_m > 0.0) {
            return Err(bad(
                format!(
                    "draft_m = {} is not positive",
                    crate::core::text::num(self.draft_m)
                ),
                "give the draft [m]",
            ));
        }
        let (a, f) = (self.x_aft_m, self.x_fore_m);
        if !(a.is_finite() && f.is_finite() && a < f) {
            return Err(bad(
                format!(
                    "x_aft_m = {}, x_fore_m = {}: not an aft end behind a fore end",
                    crate::core::text::num(a),
                    crate::core::text::num(f)
                ),
                "give the ends of the lateral area [m] from the origin, aft negative",
            ));
        }
        let cd_fix = "give C_D ≥ 0 as one number or as rows [x_m, C_D] with x increasing";
        match &self.drag_coefficient {
            CrossFlowDrag::Uniform(c) if !(c.is_finite() && *c >= 0.0) => {
                return Err(bad(
                    format!(
                        "drag_coefficient = {} is not ≥ 0",
                        crate::core::text::num(*c)
                    ),
                    cd_fix,
                ));
            }
            CrossFlowDrag::Uniform(_) => {}
            CrossFlowDrag::Table(t) => {
                check_table(t, "drag_coefficient", cd_fix)?;
                if let Some([x, c]) = t.iter().find(|[_, c]| *c < 0.0) {
                    return Err(bad(
                        format!(
                            "drag_coefficient at x = {} m is {}, below 0",
                            crate::core::text::num(*x),
                            crate::core::text::num(*c)
                        ),
                        cd_fix,
                    ));
                }
            }
        }
        let r0 = self.resistance_at_u0_n;
        if !(r0.is_finite() && r0 >= 0.0) {
            return Err(bad(
                format!(
                    "resistance_at_u0_n = {} is not ≥ 0",
                    crate::core::text::num(r0)
                ),
                "give the hull's straight-ahead resistance at U0 [N]",
            ));
        }
        Ok(())
    }

    /// The identified terms' share w(u) of the hull forces at forward speed u.
    pub fn weight(&self, u: f64) -> f64 {
        let [ua, ub] = self.handover_u_m_s;
        let s = ((u - ua) / (ub - ua)).clamp(0.0, 1.0);
        s * s * (3.0 - 2.0 * s)
    }

    /// C_D at x.
    pub fn drag_at(&self, x: f64) -> f64 {
        match &self.drag_coefficient {
            CrossFlowDrag::Uniform(c) => *c,
            CrossFlowDrag::Table(t) => interpolate(t, x),
        }
    }

    /// The cross-flow drag \[Y \[N\], N \[N m\]\] at sway v \[m/s\] and yaw rate r
    /// \[rad/s\], integrated exactly.
    pub fn cross_flow(&self, rho: f64, v: f64, r: f64) -> [f64; 2] {
        let (a, b) = (self.x_aft_m, self.x_fore_m);
        let mut cuts = vec![a, b];
        if let CrossFlowDrag::Table(t) = &self.drag_coefficient {
            cuts.extend(t.iter().map(|p| p[0]).filter(|x| *x > a && *x < b));
        }
        if r != 0.0 {
            let x0 = -v / r;
            if x0 > a && x0 < b {
                cuts.push(x0);
            }
        }
        cuts.sort_by(f64::total_cmp);
        let (mut y, mut n) = (0.0, 0.0);
        for w in cuts.windows(2) {
            let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            for (node, weight) in GAUSS3 {
                let x = mid + half * node;
                let c = v + x * r;
                let q = weight * half * self.drag_at(x) * c.abs() * c;
                y += q;
                n += q * x;
            }
        }
        let k = -0.5 * rho * self.draft_m;
        [k * y, k * n]
    }

    /// The low-speed hull forces \[X, Y, N\] at (u, v, r); `u0` the reference speed.
    pub fn forces(&self, rho: f64, u0: f64, u: f64, v: f64, r: f64) -> [f64; 3] {
        let [y, n] = self.cross_flow(rho, v, r);
        [-self.resistance_at_u0_n * u * u.abs() / (u0 * u0), y, n]
    }
}

/// An azimuth thruster's open-water thrust \[N\] at advance ratio J, from its
/// `open_water` rows \[J, K_T\]: `K_T(J) ρ n² D⁴`.
pub fn open_water_thrust(table: &[[f64; 2]], j: f64, rho: f64, n: f64, d: f64) -> f64 {
    interpolate(table, j) * rho * n * n * d.powi(4)
}
