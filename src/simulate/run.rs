//! A run's options and its result, shared by the maneuvers (which build commands and
//! measure runs) and the integrators (which make them).

use crate::simulate::adaptive::{Dense, Tolerance};
use crate::simulate::integrate::{Integrator, Rudder};
use crate::simulate::model::State;
use crate::simulate::trim::Trim;
use crate::simulate::validity::RunValidity;

/// Options of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Step \[s\].
    pub step: f64,
    /// Duration after execute \[s\].
    pub duration: f64,
    /// Integrator. With [`Integrator::Adaptive`], `step` is the output step: the
    /// states are sampled from the dense output at its multiples.
    pub integrator: Integrator,
    /// The adaptive integrator's tolerances (unused by the fixed-step ones).
    pub tolerance: Tolerance,
    /// Start from the trimmed approach (else u = U0, v = 0, δ = 0).
    pub trim: bool,
    /// Steering gear.
    pub rudder: Rudder,
    /// Tunnel thruster commands by device name: from each time \[s\] on, its setting
    /// (fraction of the rate, negative to reverse, 0 off).
    pub tunnel_commands: Vec<(String, Vec<(f64, f64)>)>,
    /// The approach (u, v \[m/s\], r \[rad/s\]) to start from instead of the trim or
    /// u = U0 (a measured record's, say); δ starts at the schedule's first command.
    pub initial: Option<[f64; 3]>,
}

/// A simulated maneuver.
#[derive(Debug, Clone)]
pub struct Run {
    /// The states, from execute (t = 0).
    pub states: Vec<State>,
    /// The commanded δ at each state.
    pub commands: Vec<f64>,
    /// The trim used (None when the run starts untrimmed, `trim: false`).
    pub trim: Option<Trim>,
    /// Divergence and envelope checks.
    pub validity: RunValidity,
    /// Each tunnel thruster's setting at each state, by device name.
    pub tunnel_settings: Vec<(String, Vec<f64>)>,
    /// The adaptive integrator's continuous output (None for the fixed-step ones): the
    /// measures locate their events on it.
    pub dense: Option<Dense>,
    /// Right-hand-side evaluations the run took.
    pub evaluations: usize,
}
