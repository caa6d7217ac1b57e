//! The free-running studies' errors and the checks they share: the ship particulars
//! of a record's body against a model's, the approach speed against U0.

use crate::ingest::free::FreeRecord;

/// Errors of the free-running studies.
#[derive(Debug, thiserror::Error)]
pub enum FreeError {
    /// The simulator refused a model or a run.
    #[error(transparent)]
    Sim(#[from] crate::simulate::SimError),
    /// A model, a record or an option that cannot be used.
    #[error("{problem}; fix: {fix}")]
    Input {
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
}

impl FreeError {
    pub(crate) fn input(problem: impl Into<String>, fix: impl Into<String>) -> Self {
        FreeError::Input {
            problem: problem.into(),
            fix: fix.into(),
        }
    }
}

/// The displacement volume ∇ = m/ρ \[m³\] where a body gives its mass.
fn volume(mass: Option<f64>, rho: f64) -> Option<f64> {
    mass.map(|m| m / rho)
}

/// Checks that a record's body and a model's are one ship at two scales: ∇ within 5 %
/// after λ³ (and beam and draught within 5 % after λ, where both give them).
///
/// # Errors
/// [`FreeError::Input`] when ∇, the beam or the draught differ by more than 5 % after
/// scaling, with the fix.
pub fn check_particulars(
    record_body: &crate::coefficients::Ship,
    model: &crate::coefficients::Ship,
    model_label: &str,
) -> Result<(), FreeError> {
    let lambda = model.lpp / record_body.lpp;
    let close = |a: f64, b: f64| (a / b - 1.0).abs() <= 0.05;
    let mut bad = Vec::new();
    if let (Some(vr), Some(vm)) = (
        volume(record_body.mass, record_body.rho),
        volume(model.mass, model.rho),
    ) {
        if !close(vr * lambda.powi(3), vm) {
            bad.push(format!(
                "displacement ∇ = m/ρ: the records' body {} m³ is {} m³ at λ = {}, the model's {} m³",
                crate::core::text::num_sig(vr, 4),
                crate::core::text::num_sig(vr * lambda.powi(3), 4),
                crate::core::text::num_sig(lambda, 5),
                crate::core::text::num_sig(vm, 4)
            ));
        }
    }
    for (what, a, b) in [
        ("beam", record_body.beam, model.beam),
        ("draught", record_body.draft, model.draft),
    ] {
        if let (Some(a), Some(b)) = (a, b) {
            if !close(a * lambda, b) {
                bad.push(format!(
                    "{what}: {} m at λ = {} against the model's {} m",
                    crate::core::text::num_sig(a * lambda, 4),
                    crate::core::text::num_sig(lambda, 5),
                    crate::core::text::num_sig(b, 4)
                ));
            }
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(FreeError::input(
            format!(
                "the free-running records' ship and the model {model_label} disagree by more than 5 %: {}",
                bad.join("; ")
            ),
            "check the manifest's `ship` (and `model`) against the model's `ship`: the records and the model must be one hull at two scales",
        ))
    }
}

/// The record's approach speed against the model's U0 (both at the model's scale): a
/// warning when they differ by more than 10 %.
pub fn approach_warning(rec: &FreeRecord, lambda: f64, u0: f64, label: &str) -> Option<String> {
    let u = rec.approach_speed() * lambda.sqrt();
    ((u / u0 - 1.0).abs() > 0.10).then(|| {
        format!(
            "record `{}`: its approach speed {} m/s (at the model's scale) is {} % off the U0 {} m/s of {label}: the model is used outside the speed it was made for",
            rec.id,
            crate::core::text::num_sig(u, 3),
            crate::core::text::num_sig(100.0 * (u / u0 - 1.0), 2),
            crate::core::text::num_sig(u0, 3)
        )
    })
}

impl crate::core::problem::Explain for FreeError {
    fn kind(&self) -> &'static str {
        "free"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            FreeError::Sim(e) => crate::core::problem::Explain::facts(e),
            FreeError::Input { fix, .. } => crate::core::problem::Facts::fix(Some(fix)),
        }
    }
}
