//! What can stop a plan: a file that cannot be read, a value out of range, a prior that
//! cannot be simulated, a limit no allowed run can meet.

use std::path::PathBuf;

/// Plan errors.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The plan file cannot be read or is not a plan.
    #[error("{path}: cannot read the plan: {message}")]
    Read {
        /// File.
        path: PathBuf,
        /// What.
        message: String,
    },
    /// A value out of range.
    #[error("{path}: `{key}` = {value}: {fix}")]
    Value {
        /// File.
        path: PathBuf,
        /// The key.
        key: String,
        /// The value as written.
        value: String,
        /// What to write.
        fix: String,
    },
    /// The prior or a maneuver's files cannot be read or simulated.
    #[error("maneuver `{maneuver}`: {message}")]
    Maneuver {
        /// The maneuver's name.
        maneuver: String,
        /// What.
        message: String,
    },
    /// No run the facility allows reaches what a maneuver needs.
    #[error("maneuver `{maneuver}` reaches {variable} = {needed}, and no {test} run the facility allows gets there: {why}")]
    Unreachable {
        /// The maneuver that needs it.
        maneuver: String,
        /// The variable (v′, r′, Δu′).
        variable: String,
        /// What the maneuver reaches, with the margin.
        needed: String,
        /// The test that would cover it.
        test: String,
        /// Which limit stops it, and by how much.
        why: String,
    },
    /// The identification of a virtual campaign failed.
    #[error("the virtual campaign of seed {seed} cannot be identified: {message}")]
    Virtual {
        /// Seed.
        seed: u64,
        /// What.
        message: String,
    },
    /// Output.
    #[error("{path}: cannot write: {message}")]
    Write {
        /// File.
        path: PathBuf,
        /// What.
        message: String,
    },
}

impl crate::core::problem::Explain for PlanError {
    fn kind(&self) -> &'static str {
        "plan"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            PlanError::Read { path, .. } | PlanError::Write { path, .. } => {
                crate::core::problem::Facts::file(path)
            }
            PlanError::Value {
                path,
                key,
                value,
                fix,
            } => crate::core::problem::Facts {
                column: Some(key.clone()),
                value: Some(value.clone()),
                fix: Some(fix.clone()),
                ..crate::core::problem::Facts::file(path)
            },
            PlanError::Maneuver { .. }
            | PlanError::Unreachable { .. }
            | PlanError::Virtual { .. } => crate::core::problem::Facts::default(),
        }
    }
}
