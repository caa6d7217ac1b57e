//! Free-running tests as data: models scored on a set of free-running records
//! ([`validate()`]), and models updated from them with the captive model as the prior
//! ([`update`]: an extended Kalman filter and Rauch–Tung–Striebel smoother per record,
//! inverse dynamics, and a maximum a posteriori Gauss–Newton fit; ITTC 7.5-02-06-03,
//! Åström & Källström 1976, Alexandersson, Mao & Ringsberg 2022).

mod error;
mod fit;
mod output_error;
mod posterior;
mod report;
pub mod smoother;
mod summary;
pub mod update;
mod validate;

pub use error::{approach_warning, check_particulars, FreeError};
pub use report::smoothed_csv;
pub use validate::maneuver_text;

pub use validate::{
    describe, record_states, validate, FreeModel, RecordValidation, Score, Validation,
    ValidationOptions,
};
