//! The coefficient file (`shared/spec/interfaces.md` §3): what identification writes
//! and the simulator reads, and the evaluation of a coefficient set along a motion.

mod covariance;
mod derivatives;
mod devices;
mod error;
mod file;
mod installation;
mod joint;
mod merge;
pub use covariance::{Covariance, CrossCovariance};
pub use derivatives::{Derivative, Derivatives, Prior};
pub use devices::{AzimuthOptions, AzimuthThruster, RudderSpec, ThrusterMode};
pub use error::{write_atomic, CoefficientError, WriteError};
pub use file::{CoefficientFile, Model, RigidBody, Ship, SpeedScaling, Validity, FORMAT};
pub use installation::{azimuth_set, tunnel_row, CalibrationError};
pub use joint::{increment_covariance, merged_covariance};
pub use merge::{merge, MergeError};
