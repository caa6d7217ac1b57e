//! Time integration: the steering gear, Euler (Eq. 5.33–5.37) and RK4 steps.

use crate::simulate::error::SimError;
use crate::simulate::model::{ShipModel, State};
use serde::Serialize;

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
    /// The angle the gear moves to for `command` \[rad\]: the command within ±max.
    pub(super) fn target(&self, command: f64) -> f64 {
        // max/min rather than clamp: no panic on limits a caller left unchecked.
        let m = self.max_angle.abs();
        command.max(-m).min(m)
    }

    fn rate(&self, delta: f64, command: f64, h: f64) -> f64 {
        let target = self.target(command);
        let tau = if self.lag > 0.0 { self.lag } else { h };
        let r = self.max_rate.abs();
        ((target - delta) / tau).max(-r).min(r)
    }

    /// Checks the limits: finite, angle and lag not negative, rate positive.
    ///
    /// # Errors
    /// [`SimError::Options`] for a limit that is not finite, an angle or lag below 0, or a
    /// rate that is not positive, with the fix.
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |what: &str, v: f64, unit: &str, need: &str| {
            let value = if v.is_finite() {
                format!("{} {unit}", crate::core::text::num(v))
            } else {
                crate::core::text::num(v)
            };
            Err(SimError::options(
                format!("the steering gear's {what} is {value}"),
                format!("give a finite {need} value"),
            ))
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
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Explicit Euler (thesis Eq. 5.33–5.37).
    Euler,
    /// Classical fourth-order Runge–Kutta.
    Rk4,
    /// Dormand–Prince 5(4) with error control, dense output and events (the default;
    /// see [`crate::simulate::Tolerance`]).
    Adaptive,
}

impl Integrator {
    /// Right-hand-side evaluations of one fixed step (0 for the adaptive integrator,
    /// which counts its own).
    pub fn stages(self) -> usize {
        match self {
            Integrator::Euler => 1,
            Integrator::Rk4 => 4,
            Integrator::Adaptive => 0,
        }
    }
}

pub(super) use super::adaptive::Vec7;

pub(super) fn derivative(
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

pub(super) fn axpy(y: &Vec7, k: &Vec7, h: f64) -> Vec7 {
    std::array::from_fn(|i| y[i] + h * k[i])
}

/// One step of size h, the command held over the step.
///
/// # Errors
/// [`SimError::SingularMass`] when the mass matrix is singular at a stage of the step.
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
        // One Dormand–Prince step of size h, without error control (`simulate`
        // controls the adaptive runs' steps itself).
        Integrator::Adaptive => {
            let k1 = f(t, &y)?;
            let mut g = |tt: f64, yy: &Vec7| f(tt, yy);
            let tol = crate::simulate::adaptive::Tolerance::default();
            crate::simulate::adaptive::attempt(&mut g, t, &y, &k1, h, &tol, &[1.0; 7])?.y1
        }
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
