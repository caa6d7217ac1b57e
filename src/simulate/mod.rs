//! The bundled 3-DOF maneuvering simulator (thesis Sec. 5.4, 5.6, Eq. 5.3, 5.30–5.37).
//!
//! State: earth position (x0, y0), heading ψ, body velocities u (total surge velocity,
//! Δu = u − U0 in the expansion), v, r, and the rudder (or thrust) angle δ.
//! **Sign convention**: positive δ is rudder to port and turns the ship to port
//! (negative r), as thesis Sec. 5.2 and the Mariner set define it.
//!
//! Equations of motion: the rigid-body equations (Eq. 5.3)
//! `m(u̇ − vr − x_G r²) = X`, `m(v̇ + ur + x_G ṙ) = Y`, `I_zz ṙ + m x_G(v̇ + ur) = N`
//! with X, Y, N the sum of every term of the coefficient files. Every acceleration term
//! (`Xudot`, `Yvdotvv`, `Nrdotr`, ...) enters the mass matrix with its velocity factor
//! evaluated at the current state (ERRATA: the generalization of Eq. 5.32), which is
//! solved at every evaluation. `speed_scaling: fixed` evaluates the prime system with
//! U0, `instantaneous` with U = √(u² + v²). `rigid_body: in-derivatives` means the set
//! already holds the Coriolis terms (m v r, m u r, ...): only the rigid-body mass stays
//! on the left; `separate` adds them.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::coefficients::{
    AzimuthOptions, AzimuthThruster, CoefficientFile, ThrusterMode, Validity,
};
use crate::terms::{Factor, MotionState, Term, Var};

/// Simulation errors.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Coefficient files that do not belong together.
    #[error("{0}")]
    Model(String),
    /// The mass matrix became singular.
    #[error("the mass matrix is singular at t = {t:.3} s (added-mass terms cancel the rigid-body mass); check Xudot, Yvdot, Nrdot and the ship's mass and inertia")]
    SingularMass {
        /// Time \[s\].
        t: f64,
    },
    /// The straight-course equilibrium was not found.
    #[error("no straight-course equilibrium found: {0}; fix: give the set the thrust that balances its resistance (an X0 or thruster term), or run with --no-trim")]
    NoTrim(String),
    /// The motion blew up.
    #[error("the simulation diverged at t = {t:.3} s ({what}); reduce the step or check the derivatives")]
    Diverged {
        /// Time \[s\].
        t: f64,
        /// Which quantity.
        what: String,
    },
    /// Bad option.
    #[error("{0}")]
    Options(String),
}

/// How the prime system's speed is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SpeedScaling {
    /// U0.
    Fixed,
    /// √(u² + v²).
    Instantaneous,
}

/// A term with its nondimensional value, split for fast evaluation.
#[derive(Debug, Clone)]
struct SimTerm {
    force: usize,
    nd: f64,
    /// Factors other than the acceleration.
    rest: Vec<Factor>,
    /// 0, 1, 2 for u̇, v̇, ṙ; None for a velocity term.
    accel: Option<usize>,
    /// ½ρ L^q of the prime divisor (q with N's extra L).
    l_scale: f64,
    /// The power p of U in the prime divisor.
    u_power: i32,
}

/// A ship model assembled from one or more coefficient files (terms of the same name add up).
#[derive(Debug, Clone)]
pub struct ShipModel {
    /// Lpp \[m\].
    pub lpp: f64,
    /// ρ \[kg/m³\].
    pub rho: f64,
    /// U0 \[m/s\].
    pub u0: f64,
    /// Prime-system speed.
    pub scaling: SpeedScaling,
    /// Coriolis terms already in the derivatives.
    pub rigid_in_derivatives: bool,
    /// m \[kg\].
    pub mass: f64,
    /// I_zz \[kg m²\].
    pub izz: f64,
    /// x_G \[m\].
    pub xg: f64,
    /// Azimuth thrusters simulated as devices.
    pub thrusters: Vec<AzimuthThruster>,
    /// How they are simulated.
    pub azimuth: AzimuthOptions,
    /// The envelope the derivatives were identified in (None: not known).
    pub validity: Option<Validity>,
    terms: Vec<SimTerm>,
}

/// What an azimuth thruster sees and gives at a state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThrusterState {
    /// Azimuth angle \[rad\].
    pub angle: f64,
    /// Advance speed v_a = (1 − w) u \[m/s\].
    pub va: f64,
    /// Lateral velocity of the thruster through the water with the cross-flow factors,
    /// `c1 v + c2 r x` \[m/s\] (Eq. 6.27; without cross-flow, 0).
    pub crossflow: f64,
    /// Its sway part c1 v \[m/s\] (Tab. 6.13 "ship transverse velocity").
    pub sway_part: f64,
    /// Its yaw part c2 r x \[m/s\] (Tab. 6.13 "yaw induced transverse velocity").
    pub yaw_part: f64,
    /// Inflow angle β_p = atan(v_q / v_a) \[rad\] (Eq. 6.28).
    pub inflow: f64,
    /// Angle the Eq. 6.18 polynomial is evaluated at: azimuth − β_p \[rad\].
    pub effective: f64,
    /// Azimuth-speed corrector term 2.5 (f + r) \[-\] (f, r in rev/s).
    pub corrector: f64,
    /// Force and moment \[X, Y, N\] (N, N·m).
    pub force: [f64; 3],
}

/// The simulated state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct State {
    /// Time \[s\].
    pub t: f64,
    /// Earth x0 \[m\].
    pub x0: f64,
    /// Earth y0 \[m\].
    pub y0: f64,
    /// Heading ψ \[rad\].
    pub psi: f64,
    /// Total surge velocity u \[m/s\].
    pub u: f64,
    /// Sway velocity v \[m/s\].
    pub v: f64,
    /// Yaw rate r \[rad/s\].
    pub r: f64,
    /// Rudder angle δ \[rad\].
    pub delta: f64,
}

impl State {
    /// Speed U = √(u² + v²).
    pub fn speed(&self) -> f64 {
        self.u.hypot(self.v)
    }

    /// Drift angle β = atan(−v/u) (Eq. 5.2).
    pub fn drift(&self) -> f64 {
        (-self.v).atan2(self.u)
    }
}

impl ShipModel {
    /// Assembles a model from coefficient files; ship data from the first file that has
    /// them. All files must share Lpp, ρ, U0, speed scaling and rigid-body convention.
    pub fn from_files(files: &[CoefficientFile]) -> Result<Self, SimError> {
        let merged =
            crate::coefficients::merge(files).map_err(|e| SimError::Model(e.to_string()))?;
        Self::from_file(&merged)
    }

    /// Assembles a model from one coefficient file (see [`crate::coefficients::merge`]
    /// for several).
    pub fn from_file(first: &CoefficientFile) -> Result<Self, SimError> {
        let scaling = match first.speed_scaling.as_str() {
            "fixed" => SpeedScaling::Fixed,
            "instantaneous" => SpeedScaling::Instantaneous,
            s => {
                return Err(SimError::Model(format!(
                    "speed_scaling `{s}`: write fixed or instantaneous"
                )))
            }
        };
        let rigid_in_derivatives = match first.rigid_body.as_str() {
            "separate" => false,
            "in-derivatives" => true,
            s => {
                return Err(SimError::Model(format!(
                    "rigid_body `{s}`: write separate or in-derivatives"
                )))
            }
        };
        let ship = Some(&first.ship).filter(|s| s.mass.is_some() && s.izz.is_some()).ok_or_else(|| {
            SimError::Model("no file gives ship.mass and ship.izz, which the simulator needs; fix: add them (kg, kg m²) to the hull's coefficient file".into())
        })?;
        let mut sum: indexmap::IndexMap<Term, f64> = indexmap::IndexMap::new();
        for (name, d) in &first.derivatives {
            let t: Term = name
                .parse()
                .map_err(|e| SimError::Model(format!("{}: {e}", first.name)))?;
            *sum.entry(t).or_insert(0.0) += d.nd;
        }
        let mut terms = Vec::new();
        for (t, nd) in sum {
            let accels: Vec<&Factor> = t
                .factors()
                .iter()
                .filter(|f| matches!(f.var, Var::Udot | Var::Vdot | Var::Rdot))
                .collect();
            if accels.len() > 1 || accels.iter().any(|f| !f.plain) {
                return Err(SimError::Model(format!(
                    "{t}: terms nonlinear in the accelerations are not simulated"
                )));
            }
            let accel = accels.first().map(|f| match f.var {
                Var::Udot => 0,
                Var::Vdot => 1,
                _ => 2,
            });
            let mut rest = t.factors().to_vec();
            if let Some(pos) = rest
                .iter()
                .position(|f| matches!(f.var, Var::Udot | Var::Vdot | Var::Rdot))
            {
                rest.remove(pos);
            }
            let (pa, pb, pc, pd) = t.prime_exponents();
            let mut q = 2 + pb + pc + 2 * pd;
            if t.force() == crate::terms::Force::N {
                q += 1;
            }
            terms.push(SimTerm {
                force: t.force().index(),
                nd,
                rest,
                accel,
                l_scale: 0.5 * first.ship.rho * first.ship.lpp.powi(q),
                u_power: 2 - pa - pb - 2 * pc - 2 * pd,
            });
        }
        Ok(ShipModel {
            lpp: first.ship.lpp,
            rho: first.ship.rho,
            u0: first.reference_speed,
            scaling,
            rigid_in_derivatives,
            mass: ship.mass.expect("checked"),
            izz: ship.izz.expect("checked"),
            xg: ship.xg.unwrap_or(0.0),
            thrusters: first.azimuth_thrusters.clone(),
            azimuth: first.azimuth_options.unwrap_or_default(),
            validity: first.validity,
            terms,
        })
    }

    /// True when a steering command changes a force: a term with δ, or an azimuth
    /// thruster that follows the steering.
    pub fn steers(&self) -> bool {
        self.terms
            .iter()
            .any(|t| t.rest.iter().any(|f| f.var == Var::D))
            || self
                .thrusters
                .iter()
                .any(|t| t.mode == ThrusterMode::Steered)
    }

    /// The speed the prime system is taken with at (u, v).
    fn prime_speed(&self, u: f64, v: f64) -> f64 {
        match self.scaling {
            SpeedScaling::Fixed => self.u0,
            SpeedScaling::Instantaneous => u.hypot(v),
        }
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True without terms.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Velocity forces F (with the Coriolis terms where they are separate) and the mass
    /// matrix M at a state: M \[u̇ v̇ ṙ\]ᵀ = F, the steering at rest.
    pub fn system(&self, u: f64, v: f64, r: f64, delta: f64) -> (Matrix3<f64>, Vector3<f64>) {
        self.system_at(u, v, r, delta, 0.0)
    }

    /// What thruster `k` sees and gives at a state, with the steering moving at
    /// `delta_rate` \[rad/s\]. Eq. 6.18 at the effective angle, scaled like the hull's
    /// terms (½ρU²L², N: L³); the corrector of Eq. 6.25–6.26 in ρn²D⁴ with f the
    /// azimuth rate and r the yaw rate in rev/s; the cross-flow of Eq. 6.27–6.28.
    pub fn thruster_state(
        &self,
        k: usize,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> ThrusterState {
        let th = &self.thrusters[k];
        let (angle, rate) = match th.mode {
            ThrusterMode::Steered => (delta, delta_rate),
            ThrusterMode::Fixed(deg) => (deg.to_radians(), 0.0),
            ThrusterMode::Off => (0.0, 0.0),
        };
        let va = (1.0 - th.wake) * u;
        let (sway_part, yaw_part) = match self.azimuth.crossflow {
            Some([c1, c2]) => (c1 * v, c2 * r * th.x_m),
            None => (0.0, 0.0),
        };
        let crossflow = sway_part + yaw_part;
        let inflow = if self.azimuth.crossflow.is_some() {
            crossflow.atan2(va)
        } else {
            0.0
        };
        let effective = angle - inflow;
        let corrector = if self.azimuth.corrector {
            2.5 * (rate + r) / std::f64::consts::TAU
        } else {
            0.0
        };
        let mut state = ThrusterState {
            angle,
            va,
            crossflow,
            sway_part,
            yaw_part,
            inflow,
            effective,
            corrector,
            force: [0.0; 3],
        };
        if th.mode == ThrusterMode::Off {
            state.corrector = 0.0;
            return state;
        }
        let speed = match self.scaling {
            SpeedScaling::Fixed => self.u0,
            SpeedScaling::Instantaneous => u.hypot(v),
        };
        let q = 0.5 * self.rho * speed * speed * self.lpp * self.lpp;
        let d3 = effective.powi(3);
        let mut x = th.x0 * q;
        let mut y = (th.y0 + th.yd * effective + th.yddd * d3) * q;
        let mut n = (th.n0 + th.nd * effective + th.nddd * d3) * q * self.lpp;
        if corrector != 0.0 {
            let k = self.rho * th.rate_hz * th.rate_hz * th.diameter_m.powi(4);
            let (s, c) = angle.sin_cos();
            let (dx, dy) = (-corrector * s * k, corrector * c * k);
            x += dx;
            y += dy;
            n += th.x_m * dy - th.y_m * dx;
        }
        state.force = [x, y, n];
        state
    }

    /// [`Self::system`] with the steering moving at `delta_rate` \[rad/s\] (the azimuth
    /// thrusters' corrector uses it).
    pub fn system_at(
        &self,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let speed = match self.scaling {
            SpeedScaling::Fixed => self.u0,
            SpeedScaling::Instantaneous => u.hypot(v),
        };
        let s = MotionState {
            du: u - self.u0,
            v,
            r,
            udot: 0.0,
            vdot: 0.0,
            rdot: 0.0,
            d: delta,
        };
        let (m, xg) = (self.mass, self.xg);
        let mut mm = Matrix3::new(m, 0.0, 0.0, 0.0, m, m * xg, 0.0, m * xg, self.izz);
        let mut f = Vector3::zeros();
        // U^p for the powers that occur (−8..=2), computed once per evaluation.
        let mut upow = [0.0; 11];
        let inv = 1.0 / speed;
        upow[8] = 1.0;
        for k in 1..=2 {
            upow[8 + k] = upow[8 + k - 1] * speed;
        }
        for k in 1..=8 {
            upow[8 - k] = upow[8 - k + 1] * inv;
        }
        for t in &self.terms {
            let scale = t.l_scale
                * if (-8..=2).contains(&t.u_power) {
                    upow[(8 + t.u_power) as usize]
                } else {
                    speed.powi(t.u_power)
                };
            let mono: f64 = t.rest.iter().map(|fa| fa.value(&s)).product();
            let value = t.nd * scale * mono;
            match t.accel {
                None => f[t.force] += value,
                Some(k) => mm[(t.force, k)] -= value,
            }
        }
        for k in 0..self.thrusters.len() {
            let t = self.thruster_state(k, u, v, r, delta, delta_rate);
            for c in 0..3 {
                f[c] += t.force[c];
            }
        }
        if !self.rigid_in_derivatives {
            f[0] += m * (v * r + xg * r * r);
            f[1] -= m * u * r;
            f[2] -= m * xg * u * r;
        }
        (mm, f)
    }

    /// Accelerations (u̇, v̇, ṙ), the steering moving at `delta_rate` \[rad/s\].
    pub fn accelerations(
        &self,
        t: f64,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> Result<Vector3<f64>, SimError> {
        let (m, f) = self.system_at(u, v, r, delta, delta_rate);
        m.lu().solve(&f).ok_or(SimError::SingularMass { t })
    }
}

/// The steering gear.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rudder {
    /// Largest angle \[rad\].
    pub max_angle: f64,
    /// Largest rate \[rad/s\].
    pub max_rate: f64,
    /// First-order lag time constant \[s\] (0: none, the angle moves at the rate limit).
    pub lag: f64,
}

impl Rudder {
    /// δ̇ towards the command.
    fn rate(&self, delta: f64, command: f64, h: f64) -> f64 {
        // max/min rather than clamp: no panic on limits a caller left unchecked.
        let m = self.max_angle.abs();
        let target = command.max(-m).min(m);
        let tau = if self.lag > 0.0 { self.lag } else { h };
        let r = self.max_rate.abs();
        ((target - delta) / tau).max(-r).min(r)
    }

    /// Checks the limits: finite, angle and lag not negative, rate positive.
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |what: &str, v: f64, unit: &str, need: &str| {
            Err(SimError::Options(format!(
                "the steering gear's {what} is {} {unit}; fix: give a finite {need} value",
                crate::text::num(v),
            )))
        };
        if !(self.max_angle.is_finite() && self.max_angle >= 0.0) {
            return bad(
                "largest angle",
                self.max_angle.to_degrees(),
                "°",
                "not negative",
            );
        }
        if !(self.max_rate.is_finite() && self.max_rate > 0.0) {
            return bad(
                "largest rate",
                self.max_rate.to_degrees(),
                "°/s",
                "positive",
            );
        }
        if !(self.lag.is_finite() && self.lag >= 0.0) {
            return bad("time constant", self.lag, "s", "not negative");
        }
        Ok(())
    }
}

/// Time integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Integrator {
    /// Explicit Euler (thesis Eq. 5.33–5.37).
    Euler,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
}

type Vec7 = [f64; 7];

fn derivative(
    model: &ShipModel,
    rudder: &Rudder,
    t: f64,
    y: &Vec7,
    command: f64,
    h: f64,
) -> Result<Vec7, SimError> {
    let [_, _, psi, u, v, r, delta] = *y;
    let rate = rudder.rate(delta, command, h);
    let a = model.accelerations(t, u, v, r, delta, rate)?;
    let (s, c) = psi.sin_cos();
    Ok([u * c - v * s, u * s + v * c, r, a[0], a[1], a[2], rate])
}

fn axpy(y: &Vec7, k: &Vec7, h: f64) -> Vec7 {
    std::array::from_fn(|i| y[i] + h * k[i])
}

/// One step of size h, the command held over the step.
pub fn step(
    model: &ShipModel,
    rudder: &Rudder,
    integrator: Integrator,
    s: &State,
    command: f64,
    h: f64,
) -> Result<State, SimError> {
    let y: Vec7 = [s.x0, s.y0, s.psi, s.u, s.v, s.r, s.delta];
    let t = s.t;
    let f = |tt: f64, yy: &Vec7| derivative(model, rudder, tt, yy, command, h);
    let next = match integrator {
        Integrator::Euler => axpy(&y, &f(t, &y)?, h),
        Integrator::Rk4 => {
            let k1 = f(t, &y)?;
            let k2 = f(t + h / 2.0, &axpy(&y, &k1, h / 2.0))?;
            let k3 = f(t + h / 2.0, &axpy(&y, &k2, h / 2.0))?;
            let k4 = f(t + h, &axpy(&y, &k3, h))?;
            std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        }
    };
    if let Some(i) = next.iter().position(|x| !x.is_finite()) {
        return Err(SimError::Diverged {
            t: t + h,
            what: ["x0", "y0", "ψ", "u", "v", "r", "δ"][i].into(),
        });
    }
    Ok(State {
        t: t + h,
        x0: next[0],
        y0: next[1],
        psi: next[2],
        u: next[3],
        v: next[4],
        r: next[5],
        delta: next[6],
    })
}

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
pub fn trim(model: &ShipModel) -> Result<Trim, SimError> {
    let q = 0.5 * model.rho * model.u0 * model.u0 * model.lpp * model.lpp;
    let norm = [q, q, q * model.lpp];
    let resid = |x: &Vector3<f64>| -> Vector3<f64> {
        let (_, f) = model.system(x[0], x[1], 0.0, x[2]);
        Vector3::new(f[0] / norm[0], f[1] / norm[1], f[2] / norm[2])
    };
    let mut x = Vector3::new(model.u0, 0.0, 0.0);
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

/// A rudder command schedule. Commands are absolute angles (from midships): the trim
/// only sets the approach; at execute the rudder goes from the trim angle to the command.
#[derive(Debug, Clone, PartialEq)]
pub enum Maneuver {
    /// Step to `angle` \[rad\] at t = 0 and hold (sign as the convention: + to port).
    Turning {
        /// Rudder angle \[rad\].
        angle: f64,
    },
    /// Zig-zag: `angle` \[rad\] first, reversed whenever the heading is `heading` \[rad\] off
    /// the initial course on the side the rudder turns to.
    ZigZag {
        /// Rudder angle \[rad\] (sign gives the first side).
        angle: f64,
        /// Heading change that triggers each reversal \[rad\].
        heading: f64,
    },
    /// Commands (t \[s\], δ \[rad\]), each held until the next.
    Schedule(Vec<(f64, f64)>),
}

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Step \[s\].
    pub step: f64,
    /// Duration after execute \[s\].
    pub duration: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Start from the trimmed approach (else u = U0, v = 0, δ = 0).
    pub trim: bool,
    /// Steering gear.
    pub rudder: Rudder,
}

/// A run is called diverged when U/U0 exceeds this: under constant thrust a ship loses
/// speed in a turn, and even from an unbalanced approach (`--no-trim`) reaching 1.5 U0
/// would need the thrust to exceed the resistance at U0 by 125 % (resistance ∝ U²).
pub const MAX_SPEED_RATIO: f64 = 1.5;

/// A run is called diverged when the drift angle |β| exceeds this \[deg\]: the ship
/// then moves more sideways than ahead (v′ > 0.87), far outside any captive test and
/// outside what an Abkowitz expansion about straight-ahead motion describes.
pub const MAX_DRIFT_DEG: f64 = 60.0;

/// The most steps one run may take (duration / step); the states take 64 bytes each.
pub const MAX_STEPS: usize = 2_000_000;

/// Why a run stopped as diverged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DivergenceKind {
    /// A state became infinite or not a number.
    NonFinite,
    /// U/U0 exceeded [`MAX_SPEED_RATIO`].
    Speed,
    /// |β| exceeded [`MAX_DRIFT_DEG`].
    Drift,
}

/// A diverged run: where and why it stopped. Its measures are not valid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Why.
    pub kind: DivergenceKind,
    /// Time of the state that crossed the bound \[s\].
    pub t_s: f64,
    /// The value that crossed it (U/U0, |β| in degrees; not a number for `non-finite`).
    pub value: Option<f64>,
    /// The bound.
    pub bound: Option<f64>,
    /// What it means, for people.
    pub message: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// A run's excursion outside the validity envelope of one variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Excursion {
    /// `u` (Δu′), `v` (v′), `r` (r′) or `d` (δ \[rad\]), as in spec §3 `validity`.
    pub variable: &'static str,
    /// The range the tests covered.
    pub tested: [f64; 2],
    /// First time outside it \[s\].
    pub from_s: f64,
    /// The value furthest outside.
    pub peak: f64,
    /// |peak| over the tested limit on its side (None when the tests held it at zero).
    pub ratio: Option<f64>,
    /// Share of the run's states outside the range (0–1).
    pub share: f64,
    /// What it means, for people.
    pub message: String,
}

/// What the simulator checks a run against, and what it found.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunValidity {
    /// The run stopped as diverged (None: it did not).
    pub diverged: Option<Divergence>,
    /// Excursions outside the identification's envelope, per variable.
    pub envelope: Vec<Excursion>,
    /// Share of the run's states outside the envelope in any variable (0–1).
    pub share_outside: f64,
    /// Whether the model carried an envelope to check against.
    pub envelope_known: bool,
}

impl RunValidity {
    /// True when the run did not diverge (its measures may be used).
    pub fn is_valid(&self) -> bool {
        self.diverged.is_none()
    }

    /// One line per finding, for people (empty when there is none).
    pub fn messages(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(d) = &self.diverged {
            out.push(format!(
                "DIVERGED: {d}; the run stops there and its measures are not valid"
            ));
        }
        for e in &self.envelope {
            out.push(format!("outside the tested motion: {}", e.message));
        }
        if !self.envelope_known {
            out.push("no validity envelope in the coefficient files: the run is not checked against the motion the derivatives were identified from".into());
        }
        out
    }
}

/// A simulated maneuver.
#[derive(Debug, Clone)]
pub struct Run {
    /// The states, from execute (t = 0).
    pub states: Vec<State>,
    /// The commanded δ at each state.
    pub commands: Vec<f64>,
    /// The trim used (None with --no-trim).
    pub trim: Option<Trim>,
    /// Divergence and envelope checks.
    pub validity: RunValidity,
}

/// Tracks a run against the envelope.
struct EnvelopeTracker {
    ranges: Vec<(&'static str, [f64; 2])>,
    first: Vec<Option<f64>>,
    peak: Vec<f64>,
    outside: Vec<usize>,
    any_outside: usize,
    states: usize,
}

impl EnvelopeTracker {
    fn new(v: Option<&Validity>) -> Self {
        let ranges: Vec<(&'static str, [f64; 2])> = v
            .map(|v| {
                v.ranges()
                    .into_iter()
                    .filter_map(|(k, r)| r.map(|r| (k, r)))
                    .collect()
            })
            .unwrap_or_default();
        let n = ranges.len();
        EnvelopeTracker {
            ranges,
            first: vec![None; n],
            peak: vec![0.0; n],
            outside: vec![0; n],
            any_outside: 0,
            states: 0,
        }
    }

    fn observe(&mut self, model: &ShipModel, s: &State) {
        self.states += 1;
        let us = model.prime_speed(s.u, s.v);
        let mut any = false;
        for (i, (k, [lo, hi])) in self.ranges.iter().enumerate() {
            let x = match *k {
                "u" => (s.u - model.u0) / us,
                "v" => s.v / us,
                "r" => s.r * model.lpp / us,
                _ => s.delta,
            };
            let tol = 1e-9 * lo.abs().max(hi.abs()).max(1e-12);
            if x < lo - tol || x > hi + tol {
                any = true;
                self.outside[i] += 1;
                self.first[i].get_or_insert(s.t);
                let dist = |y: f64| if y < *lo { lo - y } else { y - hi };
                if self.outside[i] == 1 || dist(x) > dist(self.peak[i]) {
                    self.peak[i] = x;
                }
            }
        }
        if any {
            self.any_outside += 1;
        }
    }

    fn finish(self, diverged: Option<Divergence>) -> RunValidity {
        let n = self.states.max(1) as f64;
        let mut envelope = Vec::new();
        for (i, (k, range)) in self.ranges.iter().enumerate() {
            let Some(from) = self.first[i] else { continue };
            let peak = self.peak[i];
            let limit = if peak < range[0] { range[0] } else { range[1] };
            let ratio = (limit != 0.0).then(|| (peak / limit).abs());
            let share = self.outside[i] as f64 / n;
            let label = match *k {
                "u" => "Δu′",
                "v" => "v′",
                "r" => "r′",
                _ => "δ [rad]",
            };
            let how = match ratio {
                Some(q) => format!(
                    "{label} reaches {}, {}× the tested bound {}",
                    crate::text::num_sig(peak, 3),
                    crate::text::num_sig(q, 2),
                    crate::text::num_sig(limit, 3)
                ),
                None => format!(
                    "{label} reaches {}, where the tests held it at 0",
                    crate::text::num_sig(peak, 3)
                ),
            };
            envelope.push(Excursion {
                variable: k,
                tested: *range,
                from_s: from,
                peak,
                ratio,
                share,
                message: format!(
                    "{how} (tested {} to {}), from t = {} s; {} % of the run outside",
                    crate::text::num_sig(range[0], 3),
                    crate::text::num_sig(range[1], 3),
                    crate::text::fixed(from, 1),
                    crate::text::fixed(share * 100.0, 0)
                ),
            });
        }
        RunValidity {
            diverged,
            share_outside: self.any_outside as f64 / n,
            envelope_known: !self.ranges.is_empty(),
            envelope,
        }
    }
}

/// Whether a state crosses a divergence bound.
fn divergence(model: &ShipModel, s: &State) -> Option<Divergence> {
    let ratio = s.speed() / model.u0;
    if ratio > MAX_SPEED_RATIO {
        return Some(Divergence {
            kind: DivergenceKind::Speed,
            t_s: s.t,
            value: Some(ratio),
            bound: Some(MAX_SPEED_RATIO),
            message: format!(
                "U/U0 reaches {} at t = {} s, above the bound {MAX_SPEED_RATIO}: a ship under constant thrust does not gain speed in a turn; the model's X balance or its derivatives are wrong for this motion",
                crate::text::num_sig(ratio, 3),
                crate::text::fixed(s.t, 1)
            ),
        });
    }
    let drift = s.drift().to_degrees().abs();
    if drift > MAX_DRIFT_DEG {
        return Some(Divergence {
            kind: DivergenceKind::Drift,
            t_s: s.t,
            value: Some(drift),
            bound: Some(MAX_DRIFT_DEG),
            message: format!(
                "the drift angle reaches {}° at t = {} s, beyond the bound {MAX_DRIFT_DEG}°: the ship moves more sideways than ahead, which no captive test covered",
                crate::text::num_sig(drift, 3),
                crate::text::fixed(s.t, 1)
            ),
        });
    }
    None
}

fn check_maneuver(model: &ShipModel, maneuver: &Maneuver) -> Result<(), SimError> {
    let finite = |x: f64, what: &str| {
        if x.is_finite() {
            Ok(())
        } else {
            Err(SimError::Options(format!(
                "{what} is {}; fix: give a finite angle",
                crate::text::num(x)
            )))
        }
    };
    let steered = match maneuver {
        Maneuver::Turning { angle } => {
            finite(*angle, "the rudder angle")?;
            *angle != 0.0
        }
        Maneuver::ZigZag { angle, heading } => {
            finite(*angle, "the rudder angle")?;
            if !(heading.is_finite() && *heading > 0.0) {
                return Err(SimError::Options(format!(
                    "the zig-zag heading change is {}°; fix: give a positive angle",
                    crate::text::num(heading.to_degrees())
                )));
            }
            true
        }
        Maneuver::Schedule(cmds) => {
            for (t, d) in cmds {
                if !t.is_finite() || !d.is_finite() {
                    return Err(SimError::Options(format!(
                        "a command at t = {} s is δ = {}; fix: give finite times and angles",
                        crate::text::num(*t),
                        crate::text::num(*d)
                    )));
                }
            }
            cmds.iter().any(|(_, d)| *d != 0.0)
        }
    };
    if steered && !model.steers() {
        return Err(SimError::Options("the model has no δ term (Yd, Nd, ...) and no steered azimuth thruster, so a rudder command cannot turn it; fix: add the rudder's or the thrusters' coefficient file (e.g. fixtures/osv-sim/thrusters.coefficients.json), or simulate with --rudder 0".into()));
    }
    Ok(())
}

/// Simulates a maneuver from a straight approach.
///
/// Every state is checked: a run whose state becomes non-finite, whose U/U0 passes
/// [`MAX_SPEED_RATIO`] or whose drift passes [`MAX_DRIFT_DEG`] stops there with
/// [`RunValidity::diverged`] set (the states up to it are kept); the states are also
/// compared with the model's validity envelope ([`RunValidity::envelope`]).
pub fn simulate(
    model: &ShipModel,
    maneuver: &Maneuver,
    opts: &RunOptions,
) -> Result<Run, SimError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(opts.step) || !positive(opts.duration) {
        return Err(SimError::Options(format!(
            "step {} s and duration {} s must be positive and finite",
            crate::text::num(opts.step),
            crate::text::num(opts.duration)
        )));
    }
    let steps = opts.duration / opts.step;
    if steps > MAX_STEPS as f64 {
        return Err(SimError::Options(format!(
            "duration / step = {} steps, more than the {MAX_STEPS} a run may take; fix: a larger --step or a shorter --duration",
            crate::text::num(steps.round())
        )));
    }
    opts.rudder.check()?;
    let trim_state = if opts.trim { Some(trim(model)?) } else { None };
    check_maneuver(model, maneuver)?;
    let (u, v, d0) = trim_state.map_or((model.u0, 0.0, 0.0), |t| (t.u, t.v, t.delta));
    let mut s = State {
        t: 0.0,
        x0: 0.0,
        y0: 0.0,
        psi: 0.0,
        u,
        v,
        r: 0.0,
        delta: d0,
    };
    let n = steps.round() as usize;
    let mut states = Vec::with_capacity(n + 1);
    let mut commands = Vec::with_capacity(n + 1);
    let mut tracker = EnvelopeTracker::new(model.validity.as_ref());
    let mut diverged = None;
    let mut zz_sign = match maneuver {
        Maneuver::ZigZag { angle, .. } => angle.signum(),
        _ => 0.0,
    };
    let schedule_command = |cmds: &[(f64, f64)], t: f64| {
        let k = cmds.partition_point(|(tc, _)| *tc <= t);
        if k == 0 {
            d0
        } else {
            cmds[k - 1].1
        }
    };
    let h = opts.step;
    let adv = |s: &State, command: f64, dt: f64| {
        step(model, &opts.rudder, opts.integrator, s, command, dt)
    };
    for i in 0..=n {
        let command = match maneuver {
            Maneuver::Turning { angle } => *angle,
            Maneuver::ZigZag { angle, .. } => zz_sign * angle.abs(),
            Maneuver::Schedule(cmds) => schedule_command(cmds, s.t),
        };
        states.push(s);
        commands.push(command);
        tracker.observe(model, &s);
        if let Some(d) = divergence(model, &s) {
            diverged = Some(d);
            break;
        }
        if i == n {
            break;
        }
        let stepped = (|| -> Result<State, SimError> {
            let mut next = adv(&s, command, h)?;
            // A command that changes inside the step changes there: the step is split,
            // so that the maneuver does not depend on the step size.
            match maneuver {
                Maneuver::ZigZag { angle, heading } => {
                    // Positive δ turns to port (ψ decreases): the rudder is reversed when
                    // the heading has gone `heading` to the side the rudder turns to.
                    let turned = |st: &State| -zz_sign * st.psi;
                    let (a, b) = (turned(&s), turned(&next));
                    if a < *heading && b >= *heading {
                        let w = (heading - a) / (b - a);
                        let mid = adv(&s, command, w * h)?;
                        zz_sign = -zz_sign;
                        next = adv(&mid, zz_sign * angle.abs(), (1.0 - w) * h)?;
                    }
                }
                Maneuver::Schedule(cmds) => {
                    if let Some(&(tc, dc)) = cmds.iter().find(|(tc, _)| *tc > s.t && *tc < s.t + h)
                    {
                        let mid = adv(&s, command, tc - s.t)?;
                        next = adv(&mid, dc, s.t + h - tc)?;
                    }
                }
                Maneuver::Turning { .. } => {}
            }
            Ok(next)
        })();
        match stepped {
            Ok(mut next) => {
                next.t = (i + 1) as f64 * h;
                s = next;
            }
            Err(SimError::Diverged { t, what }) => {
                diverged = Some(Divergence {
                    kind: DivergenceKind::NonFinite,
                    t_s: t,
                    value: None,
                    bound: None,
                    message: format!(
                        "{what} is no longer a finite number at t = {} s: the model blew up",
                        crate::text::fixed(t, 1)
                    ),
                });
                break;
            }
            Err(e) => return Err(e),
        }
    }
    Ok(Run {
        states,
        commands,
        trim: trim_state,
        validity: tracker.finish(diverged),
    })
}

/// Interpolated time at which `f` (monotone near the crossing) reaches `level`.
fn crossing(states: &[State], f: impl Fn(&State) -> f64, level: f64) -> Option<(usize, f64)> {
    for i in 1..states.len() {
        let (a, b) = (f(&states[i - 1]), f(&states[i]));
        if (a - level) * (b - level) <= 0.0 && a != b {
            return Some((i, (level - a) / (b - a)));
        }
    }
    None
}

fn lerp(a: f64, b: f64, w: f64) -> f64 {
    a + w * (b - a)
}

/// Turning-circle measures (SI), from the execute point in the original-heading frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TurningMetrics {
    /// Advance at 90° heading change \[m\].
    pub advance_m: Option<f64>,
    /// Transfer at 90° \[m\].
    pub transfer_m: Option<f64>,
    /// Tactical diameter (transfer at 180°) \[m\].
    pub tactical_diameter_m: Option<f64>,
    /// Steady turning diameter 2U/|r| at the end \[m\].
    pub turning_diameter_m: f64,
    /// Steady drift angle β \[deg\].
    pub drift_deg: f64,
    /// Speed loss U/U0 at the end.
    pub speed_ratio: f64,
    /// Steady yaw rate \[rad/s\].
    pub r_steady_rad_s: f64,
    /// Steady r' = rL/U.
    pub r_prime: f64,
    /// Time to 90° \[s\].
    pub time_90_s: Option<f64>,
    /// Time to 180° \[s\].
    pub time_180_s: Option<f64>,
    /// Advance / L.
    pub advance_l: Option<f64>,
    /// Tactical diameter / L.
    pub tactical_diameter_l: Option<f64>,
    /// Turning diameter / L.
    pub turning_diameter_l: f64,
}

/// Measures of a turning circle.
pub fn turning_metrics(run: &Run, lpp: f64, u0: f64) -> TurningMetrics {
    let st = &run.states;
    let last = st.last().expect("a run has states");
    // Heading change towards the turn, positive.
    let side = if last.psi < 0.0 { -1.0 } else { 1.0 };
    let turned = |s: &State| side * s.psi;
    let at = |deg: f64| {
        crossing(st, turned, deg.to_radians()).map(|(i, w)| {
            let (a, b) = (&st[i - 1], &st[i]);
            (
                lerp(a.t, b.t, w),
                lerp(a.x0, b.x0, w),
                side * lerp(a.y0, b.y0, w),
            )
        })
    };
    let p90 = at(90.0);
    let p180 = at(180.0);
    let u = last.speed();
    let d = 2.0 * u / last.r.abs();
    TurningMetrics {
        advance_m: p90.map(|p| p.1),
        transfer_m: p90.map(|p| p.2),
        tactical_diameter_m: p180.map(|p| p.2),
        turning_diameter_m: d,
        drift_deg: last.drift().to_degrees(),
        speed_ratio: u / u0,
        r_steady_rad_s: last.r,
        r_prime: last.r * lpp / u,
        time_90_s: p90.map(|p| p.0),
        time_180_s: p180.map(|p| p.0),
        advance_l: p90.map(|p| p.1 / lpp),
        tactical_diameter_l: p180.map(|p| p.2 / lpp),
        turning_diameter_l: d / lpp,
    }
}

/// Zig-zag measures.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ZigZagMetrics {
    /// First overshoot angle \[deg\].
    pub overshoot1_deg: Option<f64>,
    /// Second overshoot angle \[deg\].
    pub overshoot2_deg: Option<f64>,
    /// Initial turning time: time to the first heading check \[s\].
    pub initial_turning_time_s: Option<f64>,
    /// Track reached along the initial course at the first check \[m\].
    pub track_at_first_check_m: Option<f64>,
    /// Track / L.
    pub track_at_first_check_l: Option<f64>,
}

/// Measures of a zig-zag with reversal heading `heading` \[rad\], first rudder `angle`.
pub fn zigzag_metrics(run: &Run, angle: f64, heading: f64, lpp: f64) -> ZigZagMetrics {
    let st = &run.states;
    let first = -angle.signum();
    let turned = |s: &State| first * s.psi; // positive towards the first turn
    let first_check = crossing(st, turned, heading).map(|(i, w)| {
        let (a, b) = (&st[i - 1], &st[i]);
        (i, lerp(a.t, b.t, w), lerp(a.x0, b.x0, w))
    });
    // Overshoots: the heading's extreme beyond ±heading after each check, until the
    // heading comes back through the check value on the other side.
    let mut overshoots = Vec::new();
    if let Some((i0, _, _)) = first_check {
        let mut sign = 1.0;
        let mut i = i0;
        while overshoots.len() < 2 {
            let mut peak = f64::NEG_INFINITY;
            let mut j = i;
            while j < st.len() && sign * turned(&st[j]) > -heading {
                peak = peak.max(sign * turned(&st[j]));
                j += 1;
            }
            if j >= st.len() {
                break;
            }
            overshoots.push((peak - heading).to_degrees());
            sign = -sign;
            i = j;
        }
    }
    ZigZagMetrics {
        overshoot1_deg: overshoots.first().copied(),
        overshoot2_deg: overshoots.get(1).copied(),
        initial_turning_time_s: first_check.map(|c| c.1),
        track_at_first_check_m: first_check.map(|c| c.2),
        track_at_first_check_l: first_check.map(|c| c.2 / lpp),
    }
}

/// IMO MSC.137(76) criteria that a run can be judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// What is judged.
    pub name: String,
    /// The measured value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// value ≤ limit.
    pub pass: bool,
}

/// The first-overshoot limit of the 10°/10° zig-zag for L/V \[s\] (MSC.137(76) 5.4).
pub fn imo_overshoot1_10(l_over_v: f64) -> f64 {
    if l_over_v < 10.0 {
        10.0
    } else if l_over_v < 30.0 {
        5.0 + 0.5 * l_over_v
    } else {
        20.0
    }
}

/// The second-overshoot limit of the 10°/10° zig-zag for L/V \[s\].
pub fn imo_overshoot2_10(l_over_v: f64) -> f64 {
    if l_over_v < 10.0 {
        25.0
    } else if l_over_v < 30.0 {
        17.5 + 0.75 * l_over_v
    } else {
        40.0
    }
}

/// The criteria that apply to a turning circle (advance ≤ 4.5 L, tactical ≤ 5 L; the
/// standard asks for the maximum rudder angle, 35° on most ships).
pub fn imo_turning(m: &TurningMetrics) -> Vec<Criterion> {
    let mut out = Vec::new();
    if let Some(a) = m.advance_l {
        out.push(Criterion {
            name: "advance / L ≤ 4.5".into(),
            value: a,
            limit: 4.5,
            pass: a <= 4.5,
        });
    }
    if let Some(t) = m.tactical_diameter_l {
        out.push(Criterion {
            name: "tactical diameter / L ≤ 5".into(),
            value: t,
            limit: 5.0,
            pass: t <= 5.0,
        });
    }
    out
}

/// The criteria that apply to a zig-zag of `angle_deg`/`heading_deg`.
pub fn imo_zigzag(
    m: &ZigZagMetrics,
    angle_deg: f64,
    heading_deg: f64,
    l_over_v: f64,
) -> Vec<Criterion> {
    let mut out = Vec::new();
    let is = |a: f64, b: f64| (a.abs() - b).abs() < 1e-9;
    if is(angle_deg, 10.0) && is(heading_deg, 10.0) {
        if let Some(o) = m.overshoot1_deg {
            let l = imo_overshoot1_10(l_over_v);
            out.push(Criterion {
                name: "10/10 first overshoot [deg]".into(),
                value: o,
                limit: l,
                pass: o <= l,
            });
        }
        if let Some(o) = m.overshoot2_deg {
            let l = imo_overshoot2_10(l_over_v);
            out.push(Criterion {
                name: "10/10 second overshoot [deg]".into(),
                value: o,
                limit: l,
                pass: o <= l,
            });
        }
        if let Some(t) = m.track_at_first_check_l {
            out.push(Criterion {
                name: "initial turning: track to 10° / L ≤ 2.5".into(),
                value: t,
                limit: 2.5,
                pass: t <= 2.5,
            });
        }
    }
    if is(angle_deg, 20.0) && is(heading_deg, 20.0) {
        if let Some(o) = m.overshoot1_deg {
            out.push(Criterion {
                name: "20/20 first overshoot [deg]".into(),
                value: o,
                limit: 25.0,
                pass: o <= 25.0,
            });
        }
    }
    out
}

pub mod output;
pub mod schedule;
