//! The prescribed PMM motions of thesis Tab. 5.3, and the solver-to-ship frame
//! conversion of Sec. 6.3.1 (in the general form of `shared/seed/ERRATA.md`).
//!
//! With `θ = ω (t − t_phase)`:
//!
//! | test | Δu | v | r | ψ | ship origin in the solver frame (x_s, y_s) |
//! |---|---|---|---|---|---|
//! | surge | û cos θ | 0 | 0 | 0 | (û/ω sin θ, 0) |
//! | sway | 0 | v̂ cos θ | 0 | 0 | (0, v̂/ω sin θ) |
//! | yaw | 0 | 0 | r̂ cos θ | r̂/ω sin θ | (0, ∫ U tan ψ dt) |
//! | sway-yaw | 0 | v̂ cos θ | r̂ cos θ | r̂/ω sin θ | (0, ∫ (v̂ cos θ + U sin ψ)/cos ψ dt) |
//!
//! The solver frame is the one the CFD solver evaluates forces in: earth-fixed axes
//! moving with the carriage speed U along x0 (the inlet velocity replaces the ship's
//! forward speed). The integrals are taken as the zero-mean periodic solution, i.e. the
//! mechanism oscillates the ship about the solver origin; they are evaluated spectrally
//! (64 harmonics), exact to rounding. As the thesis does, the surge velocity change that
//! the yaw angle causes in the yaw tests (u_s = U/cos ψ, Eq. 5.15) is not part of the
//! motion: Δu = 0 in yaw and sway-yaw tests.

use crate::core::terms::MotionState;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The kind of captive test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TestKind {
    /// Pure surge.
    Surge,
    /// Pure sway.
    Sway,
    /// Pure yaw.
    Yaw,
    /// Combined sway and yaw, v and r in phase.
    SwayYaw,
}

impl TestKind {
    /// The manifest spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            TestKind::Surge => "surge",
            TestKind::Sway => "sway",
            TestKind::Yaw => "yaw",
            TestKind::SwayYaw => "sway-yaw",
        }
    }

    /// From the manifest spelling.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "surge" => Some(TestKind::Surge),
            "sway" => Some(TestKind::Sway),
            "yaw" => Some(TestKind::Yaw),
            "sway-yaw" => Some(TestKind::SwayYaw),
            _ => None,
        }
    }
}

impl std::fmt::Display for TestKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

const PATH_HARMONICS: usize = 64;

/// The one rule for "the same speed" (runs of one group, the reference speed, a
/// speed filter): equal to 1e-9 relative, so that 2 and 2.0000000001 m/s are one
/// speed and decimal round trips cannot split a group.
pub fn same_speed(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Harmonics of θ: `(k, a_k, b_k)` of Σ a_k sin kθ + b_k cos kθ.
pub type Harmonics = Vec<(usize, f64, f64)>;

/// One prescribed motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Test kind.
    pub kind: TestKind,
    /// Carriage speed U \[m/s\].
    pub speed: f64,
    /// ω \[rad/s\].
    pub omega: f64,
    /// Time of θ = 0 \[s\].
    pub phase_time: f64,
    /// û \[m/s\].
    pub u_amp: f64,
    /// v̂ \[m/s\].
    pub v_amp: f64,
    /// r̂ \[rad/s\].
    pub r_amp: f64,
    /// Sine and cosine coefficients of y_s(θ) for yaw and sway-yaw: y_s = Σ p_k sin kθ + q_k cos kθ.
    path: Vec<(f64, f64)>,
}

impl Motion {
    /// A motion; amplitudes not used by the test kind are set to zero.
    pub fn new(
        kind: TestKind,
        speed: f64,
        omega: f64,
        phase_time: f64,
        u_amp: f64,
        v_amp: f64,
        r_amp: f64,
    ) -> Self {
        let (u_amp, v_amp, r_amp) = match kind {
            TestKind::Surge => (u_amp, 0.0, 0.0),
            TestKind::Sway => (0.0, v_amp, 0.0),
            TestKind::Yaw => (0.0, 0.0, r_amp),
            TestKind::SwayYaw => (0.0, v_amp, r_amp),
        };
        let mut m = Motion {
            kind,
            speed,
            omega,
            phase_time,
            u_amp,
            v_amp,
            r_amp,
            path: Vec::new(),
        };
        if matches!(kind, TestKind::Yaw | TestKind::SwayYaw) {
            m.path = m.lateral_path_series();
        }
        m
    }

    /// Period T = 2π/ω \[s\].
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// Nondimensional frequency ω' = ωL/U.
    pub fn omega_prime(&self, lpp: f64) -> f64 {
        self.omega * lpp / self.speed
    }

    /// Phase θ at time t.
    pub fn theta(&self, t: f64) -> f64 {
        self.omega * (t - self.phase_time)
    }

    /// Velocities and accelerations at time t.
    pub fn state(&self, t: f64) -> MotionState {
        let (s, c) = self.theta(t).sin_cos();
        let w = self.omega;
        MotionState {
            du: self.u_amp * c,
            v: self.v_amp * c,
            r: self.r_amp * c,
            udot: -self.u_amp * w * s,
            vdot: -self.v_amp * w * s,
            rdot: -self.r_amp * w * s,
            d: 0.0,
        }
    }

    /// The rigid-body inertial force of the prescribed motion at t on a body of mass m,
    /// yaw inertia I_z (about the origin) and centre of gravity x_G (spec §2):
    /// m(u̇ − v r − x_G r²), m(v̇ + u r + x_G ṙ), I_z ṙ + m x_G (v̇ + u r), with u = U + Δu.
    /// A dynamometer reports the hydrodynamic force minus this.
    pub fn rigid_body_force(&self, t: f64, mass: f64, izz: f64, xg: f64) -> [f64; 3] {
        let s = self.state(t);
        let u = self.speed + s.du;
        [
            mass * (s.udot - s.v * s.r - xg * s.r * s.r),
            mass * (s.vdot + u * s.r + xg * s.rdot),
            izz * s.rdot + mass * xg * (s.vdot + u * s.r),
        ]
    }

    /// Heading ψ = r̂/ω sin θ \[rad\].
    pub fn psi(&self, t: f64) -> f64 {
        self.r_amp / self.omega * self.theta(t).sin()
    }

    /// Ship origin in the solver frame (x_s, y_s) \[m\].
    pub fn origin_in_solver(&self, t: f64) -> (f64, f64) {
        let th = self.theta(t);
        match self.kind {
            TestKind::Surge => (self.u_amp / self.omega * th.sin(), 0.0),
            TestKind::Sway => (0.0, self.v_amp / self.omega * th.sin()),
            TestKind::Yaw | TestKind::SwayYaw => {
                let mut y = 0.0;
                for (k, &(p, q)) in self.path.iter().enumerate() {
                    let kt = (k + 1) as f64 * th;
                    y += p * kt.sin() + q * kt.cos();
                }
                (0.0, y)
            }
        }
    }

    /// The ship origin's path in the solver frame as harmonics of θ: `(k, a_k, b_k)` with
    /// x_s = Σ a_k sin kθ + b_k cos kθ for `x`, y_s likewise for `y` (what
    /// [`Motion::origin_in_solver`] sums): one term for surge and sway, the spectral
    /// series of the yaw path otherwise.
    pub fn path_harmonics(&self) -> (Harmonics, Harmonics) {
        let one = |amp: f64| vec![(1, amp / self.omega, 0.0)];
        match self.kind {
            TestKind::Surge => (one(self.u_amp), Vec::new()),
            TestKind::Sway => (Vec::new(), one(self.v_amp)),
            TestKind::Yaw | TestKind::SwayYaw => (
                Vec::new(),
                self.path
                    .iter()
                    .enumerate()
                    .map(|(k, &(p, q))| (k + 1, p, q))
                    .collect(),
            ),
        }
    }

    /// dy_s/dt = (v̂ cos θ + U sin ψ)/cos ψ (Eq. 5.18; Eq. 5.13 with v̂ = 0).
    fn lateral_velocity(&self, theta: f64) -> f64 {
        let psi = self.r_amp / self.omega * theta.sin();
        (self.v_amp * theta.cos() + self.speed * psi.sin()) / psi.cos()
    }

    fn lateral_path_series(&self) -> Vec<(f64, f64)> {
        // Project dy/dt on harmonics with a dense uniform rule (exact for a trig
        // polynomial below the sample count; the integrand's spectrum decays fast),
        // then integrate term by term: ∫ a cos kθ dt = a/(kω) sin kθ, ∫ b sin kθ dt = −b/(kω) cos kθ.
        let n = 8 * PATH_HARMONICS;
        let vals: Vec<f64> = (0..n)
            .map(|i| self.lateral_velocity(2.0 * PI * i as f64 / n as f64))
            .collect();
        (1..=PATH_HARMONICS)
            .map(|k| {
                let (mut a, mut b) = (0.0, 0.0);
                for (i, &f) in vals.iter().enumerate() {
                    let th = 2.0 * PI * (k * i) as f64 / n as f64;
                    a += 2.0 / n as f64 * f * th.cos();
                    b += 2.0 / n as f64 * f * th.sin();
                }
                let kw = k as f64 * self.omega;
                (a / kw, -b / kw)
            })
            .collect()
    }

    /// Converts forces from the solver frame (X_e, Y_e, N about the solver origin) to
    /// ship axes and the ship-fixed origin:
    /// `X = X_e cos ψ + Y_e sin ψ`, `Y = −X_e sin ψ + Y_e cos ψ`,
    /// `N = N_e − x_s Y_e + y_s X_e`.
    pub fn solver_to_ship(&self, t: f64, xe: f64, ye: f64, ne: f64) -> (f64, f64, f64) {
        let (s, c) = self.psi(t).sin_cos();
        let (xs, ys) = self.origin_in_solver(t);
        (xe * c + ye * s, -xe * s + ye * c, ne - xs * ye + ys * xe)
    }

    /// The inverse of [`Motion::solver_to_ship`].
    pub fn ship_to_solver(&self, t: f64, x: f64, y: f64, n: f64) -> (f64, f64, f64) {
        let (s, c) = self.psi(t).sin_cos();
        let (xs, ys) = self.origin_in_solver(t);
        let xe = x * c - y * s;
        let ye = x * s + y * c;
        (xe, ye, n + xs * ye - ys * xe)
    }
}

#[cfg(test)]
mod tests {

    use crate::core::motion::{Motion, TestKind};
    #[test]
    fn lateral_path_derivative_matches_eq_5_18() {
        let m = Motion::new(
            TestKind::SwayYaw,
            2.0,
            0.053763,
            1.5,
            0.0,
            -0.7,
            0.46_f64.to_radians(),
        );
        for i in 0..50 {
            let t = 1.5 + i as f64 * 2.7;
            let h = 1e-4;
            let dydt = (m.origin_in_solver(t + h).1 - m.origin_in_solver(t - h).1) / (2.0 * h);
            let want = m.lateral_velocity(m.theta(t));
            assert!((dydt - want).abs() < 1e-7, "{dydt} vs {want}");
        }
    }

    #[test]
    fn thesis_special_cases() {
        // Sway: N = N0 + X0 ŷ sin ωt; surge: N = N0 − Y0 x̂ sin ωt (Sec. 6.3.1).
        let sway = Motion::new(TestKind::Sway, 2.0, 0.05, 0.0, 0.0, 0.7, 0.0);
        let t = 11.0;
        let (_, _, n) = sway.solver_to_ship(t, 3.0, 5.0, 7.0);
        assert!((n - (7.0 + 3.0 * 0.7 / 0.05 * (0.05 * t).sin())).abs() < 1e-12);
        let surge = Motion::new(TestKind::Surge, 2.0, 0.05, 0.0, 0.2, 0.0, 0.0);
        let (_, _, n) = surge.solver_to_ship(t, 3.0, 5.0, 7.0);
        assert!((n - (7.0 - 5.0 * 0.2 / 0.05 * (0.05 * t).sin())).abs() < 1e-12);
    }

    #[test]
    fn frame_round_trip() {
        let m = Motion::new(
            TestKind::Yaw,
            2.0,
            0.053763,
            0.0,
            0.0,
            0.0,
            0.46_f64.to_radians(),
        );
        for i in 0..20 {
            let t = i as f64 * 7.1;
            let (a, b, c) = m.ship_to_solver(t, 1.0e4, -2.0e4, 3.0e5);
            let (x, y, n) = m.solver_to_ship(t, a, b, c);
            assert!(
                (x - 1.0e4).abs() < 1e-9 && (y + 2.0e4).abs() < 1e-9 && (n - 3.0e5).abs() < 1e-7
            );
        }
    }
}
