//! The bow tunnel thruster as a device (thesis Sec. 4.3.2): the momentum model of
//! Eq. 4.31–4.34 and the effect of ship speed.
//!
//! The propeller gives the share λ = Y_p / Y_r (Eq. 4.31) of the total transverse force
//! Y_r; with the tunnel velocity v_p and j = v_p/(nD), Eq. 4.33 gives its thrust
//! coefficient k_t = λ π j² / 4 (from Y_p = λ ρ A v_p²), and the propeller's k_t line
//! k_t = m j + n₀ (Eq. 4.34) another. The operating point is where they meet:
//! λ π j²/4 − m j − n₀ = 0, the root with j > 0. Then Y_p = k_t ρ n² D⁴ and
//! Y_r = Y_p / λ, at the bollard condition. The operating point does not depend on n, so
//! Y_r ∝ n²: a setting s (fraction of the rate, negative to reverse) gives s|s| Y_r.
//!
//! With the ship under way the jet is bent and the hull pressure changes (Sec. 4.4): the
//! force falls to Y_r(U) = Y_r(0) f(U), and its centre moves; a device carries both as a
//! table of (U, f, lever), interpolated linearly, held at its ends (outside them the
//! validity check says so). The moment about the origin is lever · Y − y · X (X = 0).
//!
//! ```
//! use pmm::devices::tunnel::operating_point;
//! // The thesis's bollard condition: λ = 0.68 at j = 0.91, on a line through it.
//! let kt = 0.68 * std::f64::consts::PI * 0.91 * 0.91 / 4.0;
//! let p = operating_point(0.68, -0.6, kt + 0.6 * 0.91).unwrap();
//! assert!((p.j - 0.91).abs() < 1e-12 && (p.kt - kt).abs() < 1e-12);
//! ```

use serde::{Deserialize, Serialize};

/// Problems of a tunnel thruster's data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TunnelError {
    /// A value out of range.
    #[error("tunnel thruster `{name}`: {what}; fix: {fix}")]
    Value {
        /// Device.
        name: String,
        /// What is wrong.
        what: String,
        /// What to do.
        fix: String,
    },
    /// The k_t line never meets λπj²/4 at a positive j.
    #[error("the k_t line k_t = {line} never meets λπj²/4 (λ = {lambda}) at j > 0; fix: {fix}", fix = self.fix_text())]
    NoOperatingPoint {
        /// The line, for people: `-0.6 j + 0.988`.
        line: String,
        /// λ.
        lambda: String,
    },
}

/// The bollard operating point of Eq. 4.33 = 4.34.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TunnelPoint {
    /// Advance ratio j = v_p/(nD) in the tunnel.
    pub j: f64,
    /// Thrust coefficient k_t there.
    pub kt: f64,
}

/// The operating point j > 0 where λπj²/4 = m j + n₀.
///
/// # Errors
/// [`TunnelError::NoOperatingPoint`] when the k_t line never meets λπj²/4 at j > 0.
pub fn operating_point(lambda: f64, m: f64, n0: f64) -> Result<TunnelPoint, TunnelError> {
    let none = || TunnelError::NoOperatingPoint {
        line: format!(
            "{} j {} {}",
            crate::core::text::num(m),
            if n0 < 0.0 { "−" } else { "+" },
            crate::core::text::num(n0.abs())
        ),
        lambda: crate::core::text::num(lambda),
    };
    let a = lambda * std::f64::consts::PI / 4.0;
    let disc = m * m + 4.0 * a * n0;
    if !(a > 0.0 && disc.is_finite() && disc >= 0.0) {
        return Err(none());
    }
    let j = (m + disc.sqrt()) / (2.0 * a);
    if !(j > 0.0 && j.is_finite()) {
        return Err(none());
    }
    Ok(TunnelPoint { j, kt: m * j + n0 })
}

/// Which way the force of a positive setting points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// +y.
    #[default]
    Starboard,
    /// −y.
    Port,
}

/// One row of a device's speed table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedPoint {
    /// Ship speed U \[m/s\].
    pub speed_mps: f64,
    /// Y_r(U) / Y_r(0).
    pub force_factor: f64,
    /// x where the force acts \[m\] (default: the device's x).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lever_m: Option<f64>,
}

/// A bow tunnel thruster in a coefficient file (`tunnel_thrusters`, extension of
/// spec §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunnelThruster {
    /// Name, used by commands (the tunnel command `bow=1@120`, a schedule column `bow`).
    pub name: String,
    /// Position x from the origin \[m\] (forward positive).
    pub x_m: f64,
    /// Position y \[m\].
    #[serde(default)]
    pub y_m: f64,
    /// Propeller diameter D \[m\].
    pub diameter_m: f64,
    /// Rate n at full setting \[rev/s\].
    pub rate_hz: f64,
    /// λ = Y_p / Y_r (Eq. 4.31), 0 < λ ≤ 1.
    pub thrust_ratio: f64,
    /// The k_t line of Eq. 4.34: \[slope m, intercept n₀\].
    pub kt_line: [f64; 2],
    /// Which way a positive setting pushes.
    #[serde(default)]
    pub direction: Direction,
    /// Setting at the start: fraction of n, negative to reverse, 0 off.
    #[serde(default = "one")]
    pub setting: f64,
    /// Y_r(U)/Y_r(0) and the lever by ship speed, speeds increasing (none: f = 1).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_table: Vec<SpeedPoint>,
}

fn one() -> f64 {
    1.0
}

impl TunnelThruster {
    /// Checks every value; the operating point must exist.
    ///
    /// # Errors
    /// [`TunnelError`] for a value out of range, or no operating point.
    pub fn check(&self) -> Result<TunnelPoint, TunnelError> {
        let bad = |what: String, fix: &str| TunnelError::Value {
            name: self.name.clone(),
            what,
            fix: fix.into(),
        };
        for (what, v) in [("diameter_m", self.diameter_m), ("rate_hz", self.rate_hz)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(
                    format!("{what} = {} is not positive", crate::core::text::num(v)),
                    "give the propeller's diameter [m] and rate [rev/s]",
                ));
            }
        }
        if !(self.thrust_ratio > 0.0 && self.thrust_ratio <= 1.0) {
            return Err(bad(
                format!(
                    "thrust_ratio λ = {} is outside (0, 1]",
                    crate::core::text::num(self.thrust_ratio)
                ),
                "give Y_p / Y_r (0.5 in ideal flow, 0.68 for the thesis's thruster)",
            ));
        }
        let finite = [
            self.x_m,
            self.y_m,
            self.kt_line[0],
            self.kt_line[1],
            self.setting,
        ];
        if finite.iter().any(|v| !v.is_finite()) || self.setting.abs() > 1.0 {
            return Err(bad(
                "x_m, y_m, kt_line and setting must be finite, the setting within ±1".into(),
                "give numbers; the setting is a fraction of the rate",
            ));
        }
        for (i, p) in self.speed_table.iter().enumerate() {
            let ok = p.speed_mps.is_finite()
                && p.speed_mps >= 0.0
                && p.force_factor.is_finite()
                && p.force_factor >= 0.0
                && p.lever_m.is_none_or(f64::is_finite);
            if !ok {
                return Err(bad(
                    format!("speed_table[{i}] is not a speed ≥ 0 with a factor ≥ 0"),
                    "give speed_mps, force_factor (and lever_m) as numbers",
                ));
            }
            if i > 0 && p.speed_mps <= self.speed_table[i - 1].speed_mps {
                return Err(bad(
                    format!(
                        "speed_table speeds do not increase at row {i} ({} m/s)",
                        crate::core::text::num(p.speed_mps)
                    ),
                    "sort the rows by speed, each speed once",
                ));
            }
        }
        operating_point(self.thrust_ratio, self.kt_line[0], self.kt_line[1])
    }

    /// The bollard forces at full setting: (point, Y_p \[N\], Y_r \[N\]).
    ///
    /// # Errors
    /// [`TunnelError`] for a value out of range, or no operating point.
    pub fn bollard(&self, rho: f64) -> Result<(TunnelPoint, f64, f64), TunnelError> {
        let p = self.check()?;
        let yp = p.kt * rho * self.rate_hz.powi(2) * self.diameter_m.powi(4);
        Ok((p, yp, yp / self.thrust_ratio))
    }

    /// The speed table at U: (force factor, lever \[m\]); linear between rows, held at
    /// the ends.
    pub fn at_speed(&self, u: f64) -> (f64, f64) {
        let t = &self.speed_table;
        if t.is_empty() {
            return (1.0, self.x_m);
        }
        let lever = |p: &SpeedPoint| p.lever_m.unwrap_or(self.x_m);
        let (a, b, w) = crate::devices::low_speed::bracket(t, |p| p.speed_mps, u);
        let (a, b) = (&t[a], &t[b]);
        (
            a.force_factor + w * (b.force_factor - a.force_factor),
            lever(a) + w * (lever(b) - lever(a)),
        )
    }

    /// The speeds its table covers (None without a table).
    pub fn speed_range(&self) -> Option<[f64; 2]> {
        Some([
            self.speed_table.first()?.speed_mps,
            self.speed_table.last()?.speed_mps,
        ])
    }

    /// Force and moment \[X, Y, N\] at ship speed U with setting s, given the bollard
    /// total force `yr0` \[N\].
    pub fn force(&self, yr0: f64, u: f64, setting: f64) -> [f64; 3] {
        let (f, lever) = self.at_speed(u);
        let sign = match self.direction {
            Direction::Starboard => 1.0,
            Direction::Port => -1.0,
        };
        let y = sign * setting * setting.abs() * yr0 * f;
        [0.0, y, lever * y]
    }
}

impl TunnelError {
    /// What to do, as data.
    pub fn fix(&self) -> Option<String> {
        match self {
            TunnelError::Value { fix, .. } => Some(fix.clone()),
            TunnelError::NoOperatingPoint { .. } => Some(
                "check the line's slope and intercept (k_t falls with j: m < 0, n₀ > 0)".into(),
            ),
        }
    }

    /// The fix, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}
