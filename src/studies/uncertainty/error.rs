//! The errors of an uncertainty study, and the fix of a bad assume_se.

use crate::coefficients::MergeError;
use crate::simulate::SimError;

/// What to write for a bad `assume_se`.
pub(in crate::studies::uncertainty) const ASSUME_SE_FIX: &str =
    "give a positive fraction, e.g. 0.05 for 5 %";

/// Errors of an uncertainty study.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// The files cannot be added up.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// The nominal model cannot be simulated.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Nothing to sample.
    #[error("the model carries no covariance and no standard error (se), so there is nothing to sample; fix: {fix}", fix = self.fix_text())]
    NothingToSample,
    /// The covariance is not positive semi-definite.
    #[error("the covariance is not positive semi-definite: its smallest eigenvalue is {smallest} (largest {largest}); fix: {fix}", fix = self.fix_text())]
    NotPositiveSemiDefinite {
        /// Smallest eigenvalue.
        smallest: String,
        /// Largest eigenvalue.
        largest: String,
    },
    /// A bad option.
    #[error("{0}")]
    Options(crate::core::problem::Problem),
    /// The bootstrap's configuration is not the campaign's, or not named.
    #[error(transparent)]
    Config(#[from] crate::ingest::ConfigError),
    /// The campaign of a bootstrap cannot be read or identified (every problem).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Campaign(Vec<crate::identify::IdentifyError>),
    /// The nominal run diverged: nothing to compare the samples with.
    #[error("the nominal run diverged ({0}): its measures are not valid, so neither are their bands; fix: {fix}", fix = self.fix_text())]
    NominalDiverged(String),
    /// Every sample was excluded.
    #[error("no sample is usable: {diverged} diverged, {outside} left the tested motion, {failed} could not be simulated, of {samples}; fix: {fix}", fix = self.fix_text())]
    NoUsableSample {
        /// Samples drawn.
        samples: usize,
        /// Diverged.
        diverged: usize,
        /// Outside the envelope (and excluded).
        outside: usize,
        /// Failed to simulate (no trim, singular mass).
        failed: usize,
    },
}

impl UncertaintyError {
    /// What to do, as data (None: the error has no fix of its own to offer).
    pub fn fix(&self) -> Option<String> {
        let fix = match self {
            UncertaintyError::Merge(e) => return e.fix(),
            UncertaintyError::Sim(e) => return e.fix(),
            UncertaintyError::Options(p) => return p.fix.clone(),
            UncertaintyError::Config(_) => return None,
            UncertaintyError::Campaign(v) => return v.first().and_then(|e| e.fix()),
            UncertaintyError::NothingToSample => "use coefficient files written by `pmm identify` (they carry the covariance), or assume a relative standard error with ⟨assume_se=0.05⟩, for instance",
            UncertaintyError::NotPositiveSemiDefinite { .. } => "correct the file's covariance, or run with ⟨nearest_psd=True⟩ to use the nearest positive semi-definite matrix (negative eigenvalues set to zero)",
            UncertaintyError::NominalDiverged(_) => "simulate a maneuver the model can do (see `pmm simulate`)",
            UncertaintyError::NoUsableSample { .. } => "check the covariance (a huge one draws models that cannot turn), or keep the samples outside the tested motion with ⟨keep_outside=True⟩",
        };
        Some(fix.into())
    }

    /// The fix of a variant that always has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for UncertaintyError {
    fn kind(&self) -> &'static str {
        "uncertainty"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        let f = match self {
            UncertaintyError::Sim(e) => crate::core::problem::Explain::facts(e),
            UncertaintyError::Config(crate::ingest::ConfigError::Unknown { config, .. }) => {
                crate::core::problem::Facts {
                    value: Some(config.clone()),
                    ..crate::core::problem::Facts::default()
                }
            }
            UncertaintyError::Campaign(v) => v
                .first()
                .map(crate::core::problem::Explain::facts)
                .unwrap_or_default(),
            _ => crate::core::problem::Facts::default(),
        };
        f.with_fix(self.fix().as_deref())
    }
}
