//! Why a reduction fails.

use crate::coefficients::MergeError;

/// Errors of a reduction.
#[derive(Debug, thiserror::Error)]
pub enum ReduceError {
    /// The files cannot be added up.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// A preset name that is not known.
    #[error("preset `{0}`: write bare-hull (Eq. 6.9–6.11), bow-thruster (Eq. 6.12–6.14) or integrated (Eq. 6.22–6.24)")]
    UnknownPreset(String),
    /// The model lacks what a preset needs.
    #[error("{what}; fix: {fix}")]
    Missing {
        /// What is missing.
        what: String,
        /// How to fix it.
        fix: String,
    },
    /// A ranking file that cannot be used.
    #[error("{path}:{line}: {what}; fix: {fix}")]
    Ranking {
        /// File.
        path: String,
        /// Line (1-based; 0 for the file as a whole).
        line: usize,
        /// What is wrong.
        what: String,
        /// How to fix it.
        fix: String,
    },
}

impl crate::core::problem::Explain for ReduceError {
    fn kind(&self) -> &'static str {
        "reduce"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            ReduceError::Merge(e) => crate::core::problem::Facts::fix(e.fix().as_deref()),
            ReduceError::UnknownPreset(p) => crate::core::problem::Facts {
                value: Some(p.clone()),
                ..crate::core::problem::Facts::default()
            },
            ReduceError::Missing { fix, .. } => crate::core::problem::Facts::fix(Some(fix)),
            ReduceError::Ranking {
                path, line, fix, ..
            } => crate::core::problem::Facts {
                file: Some(path.clone()),
                row: (*line > 0).then_some(*line),
                fix: Some(fix.clone()),
                ..crate::core::problem::Facts::default()
            },
        }
    }
}
