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
pub mod crab;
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

/// Simulation errors.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Coefficient files that do not belong together.
    #[error(transparent)]
    Merge(#[from] crate::coefficients::MergeError),
    /// No file gives the ship's mass and yaw inertia.
    #[error("no file gives ship.mass and ship.izz, which the simulator needs; fix: add them (kg, kg m²) to the hull's coefficient file")]
    NoMass,
    /// A term the simulator cannot integrate.
    #[error("{0}: terms nonlinear in the accelerations are not simulated")]
    NonlinearAcceleration(String),
    /// The mass matrix became singular.
    #[error("the mass matrix is singular at t = {t:.3} s (added-mass terms cancel the rigid-body mass); check Xudot, Yvdot, Nrdot and the ship's mass and inertia")]
    SingularMass {
        /// Time \[s\].
        t: f64,
    },
    /// The straight-course equilibrium was not found.
    #[error("no straight-course equilibrium found: {0}; fix: give the set the thrust that balances its resistance (an X0 or thruster term), or start without it, at u = U0, v = 0 (⟨trim=False⟩)")]
    NoTrim(String),
    /// The motion blew up.
    #[error("the simulation diverged at t = {t:.3} s ({what}); reduce the step or check the derivatives")]
    Diverged {
        /// Time \[s\].
        t: f64,
        /// Which quantity.
        what: String,
    },
    /// An option or a value the simulator cannot run, and what to do.
    #[error("{problem}; fix: {fix}")]
    Options {
        /// What is wrong (names the value).
        problem: String,
        /// What to do.
        fix: String,
    },
    /// A record or schedule file that cannot be read as a table.
    #[error(transparent)]
    Table(Box<crate::ingest::IngestError>),
    /// A coefficient file's MMG block that cannot be simulated.
    #[error("{file}: {source}")]
    Mmg {
        /// The coefficient file's name.
        file: String,
        /// The problem, with its fix.
        source: crate::devices::mmg::MmgProblem,
    },
    /// A coefficient file's tunnel thruster that cannot be simulated.
    #[error("{file}: {source}")]
    Tunnel {
        /// The coefficient file's name.
        file: String,
        /// The problem, with its fix.
        source: crate::devices::tunnel::TunnelError,
    },
}

impl From<crate::ingest::IngestError> for SimError {
    fn from(e: crate::ingest::IngestError) -> Self {
        SimError::Table(Box::new(e))
    }
}

impl SimError {
    /// [`SimError::Options`]: what is wrong and what to do.
    pub fn options(problem: impl Into<String>, fix: impl Into<String>) -> Self {
        SimError::Options {
            problem: problem.into(),
            fix: fix.into(),
        }
    }
}

pub use crate::coefficients::SpeedScaling;
