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

pub mod adaptive;
mod body;
mod commands;
mod compiled;
mod course;
pub mod crab;
mod error;
mod integrate;
mod maneuver;
pub mod maneuvers;
mod measured;
mod measures;
mod model;
pub mod output;
mod run;
mod run_adaptive;
pub mod schedule;
pub mod setup;
mod trim;
mod validity;

pub use adaptive::{Dense, Tolerance};
pub use crab::{crab_metrics, CrabMetrics};
pub use error::SimError;
pub use integrate::{step, Integrator, Rudder};
pub use maneuver::simulate;
pub use maneuvers::{
    Crab, Maneuver, Maneuvering, MeasureSet, PullOut, Schedule, Spiral, Turning, ZigZag,
};
pub use measured::{read_measured, read_measured_with, Beside, Measured, RecordColumns};
pub use measures::{
    imo_overshoot1_10, imo_overshoot2_10, imo_turning, imo_zigzag, turn_point, turning_metrics,
    zigzag_metrics, Criterion, TurningMetrics, ZigZagMetrics,
};
pub use model::{ShipModel, State, ThrusterState};
pub use run::{Run, RunOptions};
pub use trim::{steady, trim, Trim};
pub use validity::{
    Divergence, DivergenceKind, Excursion, RunValidity, MAX_DRIFT_DEG, MAX_SPEED_RATIO, MAX_STEPS,
};

pub use crate::coefficients::SpeedScaling;
