//! What stops a simulation: files that do not belong together, no mass, a term the
//! simulator cannot integrate, a singular mass matrix, no trim, a divergence, an option
//! it cannot run.

/// Simulation errors.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Coefficient files that do not belong together.
    #[error(transparent)]
    Merge(#[from] crate::coefficients::MergeError),
    /// No file gives the ship's mass and yaw inertia.
    #[error("no file gives ship.mass and ship.izz, which the simulator needs; fix: {fix}", fix = self.fix_text())]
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
    #[error("no straight-course equilibrium found: {0}; fix: {fix}", fix = self.fix_text())]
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

impl SimError {
    /// What to do, as data (None: the error has no fix of its own to offer).
    pub fn fix(&self) -> Option<String> {
        match self {
            SimError::Merge(e) => e.fix(),
            SimError::NoMass => Some("add them (kg, kg m²) to the hull's coefficient file".into()),
            SimError::NoTrim(_) => Some(
                "give the set the thrust that balances its resistance (an X0 or thruster term), or start without it, at u = U0, v = 0 (⟨trim=False⟩)".into(),
            ),
            SimError::NonlinearAcceleration(_)
            | SimError::SingularMass { .. }
            | SimError::Diverged { .. } => None,
            SimError::Options { fix, .. } => Some(fix.clone()),
            SimError::Table(e) => e.fix(),
            SimError::Mmg { source, .. } => Some(source.fix.clone()),
            SimError::Tunnel { source, .. } => source.fix(),
        }
    }

    /// The fix of a variant that always has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for SimError {
    fn kind(&self) -> &'static str {
        "simulate"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        let f = match self {
            SimError::Table(e) => crate::core::problem::Explain::facts(e.as_ref()),
            SimError::Mmg { file, .. } | SimError::Tunnel { file, .. } => {
                crate::core::problem::Facts {
                    file: Some(file.clone()),
                    ..crate::core::problem::Facts::default()
                }
            }
            _ => crate::core::problem::Facts::default(),
        };
        f.with_fix(self.fix().as_deref())
    }
}

/// A set-up that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A coefficient file that cannot be read.
    #[error(transparent)]
    Coefficients(#[from] crate::coefficients::CoefficientError),
    /// A schedule that cannot be read.
    #[error(transparent)]
    Schedule(#[from] SimError),
    /// An option, or a combination of options, that cannot be used; says what to write.
    #[error("{0}")]
    Options(crate::core::problem::Problem),
}

impl crate::core::problem::Explain for SetupError {
    fn kind(&self) -> &'static str {
        "setup"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            SetupError::Coefficients(e) => crate::core::problem::Explain::facts(e),
            SetupError::Schedule(e) => crate::core::problem::Explain::facts(e),
            SetupError::Options(p) => crate::core::problem::Facts::fix(p.fix.as_deref()),
        }
    }
}

#[cfg(test)]
mod tests {

    use crate::simulate::integrate::Integrator;
    use crate::simulate::setup::{ManeuverKind, Side, Word};
    #[test]
    fn every_value_has_one_word() {
        // Each value has one word, and the integrator's is its name in metrics.json.
        fn one_word_each<T: Word + std::fmt::Debug>() {
            for (w, v) in T::WORDS {
                assert_eq!(T::from_word(w), Some(*v));
                assert_eq!(v.word(), *w, "{v:?}");
            }
            assert_eq!(T::from_word("nosuch"), None);
        }
        one_word_each::<ManeuverKind>();
        one_word_each::<Side>();
        one_word_each::<Integrator>();
        for (w, v) in Integrator::WORDS {
            assert_eq!(serde_json::to_value(v).unwrap(), *w);
        }
        assert_eq!(Side::choices(), "port or starboard");
    }
}
