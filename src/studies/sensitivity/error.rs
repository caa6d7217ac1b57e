//! Why a sensitivity study or one of its runs fails.

/// Errors of a sensitivity study.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// The model files cannot be combined or simulated.
    #[error("model: {0}")]
    Model(String),
    /// The unperturbed (reference) maneuver gives no turning parameters.
    #[error("the reference maneuver {0}")]
    Reference(#[source] TurnFailure),
    /// The model with a group replaced gives no turning parameters.
    #[error("model: the model with the group replaced {0}")]
    Replaced(#[source] TurnFailure),
    /// A selection names a derivative or group that is not there.
    #[error("{0}")]
    Selection(crate::core::problem::Problem),
    /// Options out of range.
    #[error("{0}")]
    Options(crate::core::problem::Problem),
}

/// Why a model gives no turning parameters; each message reads after "the model …".
#[derive(Debug, thiserror::Error)]
pub enum TurnFailure {
    /// The model cannot be assembled or simulated.
    #[error("cannot be simulated: {0}")]
    Simulation(#[from] crate::simulate::SimError),
    /// The turn diverged: not a measure, never ranked.
    #[error("diverged: {0}; a diverged turn is not a measure and is never ranked; fix: {fix}", fix = self.fix_text())]
    Diverged(crate::simulate::Divergence),
    /// The heading did not change by 90° (advance) or 180° (tactical diameter).
    #[error("does not turn through {degrees}° in {} s; fix: {fix}", crate::core::text::num(*.duration_s), fix = self.fix_text())]
    NoTurn {
        /// 90 or 180.
        degrees: u32,
        /// The simulated time \[s\].
        duration_s: f64,
    },
    /// A turning parameter is not finite.
    #[error("gives non-finite turning parameters (the ship stopped turning?)")]
    NonFinite,
}

impl TurnFailure {
    /// What to do, as data.
    pub fn fix(&self) -> Option<String> {
        match self {
            TurnFailure::Simulation(e) => e.fix(),
            TurnFailure::Diverged(_) => Some(
                "a model valid for this maneuver (see its envelope), or a gentler maneuver".into(),
            ),
            TurnFailure::NoTurn { .. } => Some("lengthen ⟨duration⟩, or steer harder".into()),
            TurnFailure::NonFinite => None,
        }
    }

    /// The fix of a variant that has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for SensitivityError {
    fn kind(&self) -> &'static str {
        "sensitivity"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        let fix = match self {
            SensitivityError::Model(_) => None,
            SensitivityError::Reference(t) | SensitivityError::Replaced(t) => t.fix(),
            SensitivityError::Selection(p) | SensitivityError::Options(p) => p.fix.clone(),
        };
        crate::core::problem::Facts::fix(fix.as_deref())
    }
}
