//! Replacement studies (Tab. 6.6): a group of one set takes the values of another, and
//! the turns are compared.

use super::error::SensitivityError;
use super::options::Weights;
use super::ranking::{Deviation, Scenario, TurningParameters};
use super::targets::Target;
use crate::coefficients::{merge, CoefficientFile, Derivative};
use serde::Serialize;

/// One replaced derivative.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replaced {
    /// Derivative.
    pub name: String,
    /// Value in the model \[nd\].
    pub before: f64,
    /// Value taken from the donor \[nd\] (0 where the donor lacks the term).
    pub after: f64,
}

/// A replacement study (Tab. 6.6).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replacement {
    /// The model as it is.
    pub original: TurningParameters,
    /// The model with the group replaced.
    pub replaced: TurningParameters,
    /// Deviations of the replaced from the original.
    pub deviation: Deviation,
    /// Change of the drift angle \[deg\].
    pub drift_change_deg: f64,
    /// What was replaced.
    pub terms: Vec<Replaced>,
}

/// The model with `terms` taken from `donor` (absent there: 0; an MMG parameter the
/// donor lacks keeps the model's value).
pub fn replaced(
    model: &CoefficientFile,
    donor: &CoefficientFile,
    terms: &[Target],
) -> (CoefficientFile, Vec<Replaced>) {
    let mut m = model.clone();
    let mut log = Vec::new();
    // The donor's MMG block in the model's prime system (MMG's L·d or pmm's L²).
    let donor_block = donor.mmg.as_ref().map(|b| match &m.mmg {
        Some(own) => b.in_prime(
            own.prime,
            donor.ship.lpp,
            donor.ship.draft.unwrap_or(donor.ship.lpp),
        ),
        None => b.clone(),
    });
    for t in terms {
        let name = t.name();
        let before = t.value_in(&m);
        let after = match t {
            Target::Term(term) => {
                let after = t.value_in(donor);
                let scale = term.prime_scale(m.ship.rho, m.ship.lpp, m.reference_speed);
                m.derivatives.insert(
                    term.clone(),
                    Derivative {
                        si: Some(after * scale),
                        from: Some(donor.name.clone()),
                        method: Some("replaced".into()),
                        ..Derivative::value(after)
                    },
                );
                after
            }
            Target::Mmg(n) => {
                let from_donor = donor_block.as_ref().and_then(|b| b.parameter(n)).cloned();
                let own = m.mmg.as_mut().and_then(|b| b.parameter_mut(n));
                match (own, from_donor) {
                    (Some(p), Some(d)) => {
                        let v = d.value();
                        *p = crate::devices::mmg::Param::full(v, d.se(), &donor.name, "replaced");
                        v
                    }
                    _ => before,
                }
            }
        };
        log.push(Replaced {
            name,
            before,
            after,
        });
    }
    (m, log)
}

/// Replaces `terms` of the sum of `files` by the values of the sum of `donor` and
/// compares the turns.
///
/// # Errors
/// [`SensitivityError`] when the model cannot be built, or the reference maneuver or the model with the group replaced fails.
pub fn replacement_study(
    files: &[CoefficientFile],
    donor: &[CoefficientFile],
    terms: &[Target],
    scenario: &Scenario,
    weights: &Weights,
) -> Result<Replacement, SensitivityError> {
    let model = merge(files).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let donor = merge(donor).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let (m, log) = replaced(&model, &donor, terms);
    // The two turns side by side.
    let (original, replaced) = std::thread::scope(|s| {
        let other = s.spawn(|| scenario.turning_parameters(&m));
        let original = scenario.turning_parameters(&model);
        let replaced = other
            .join()
            .unwrap_or_else(|e| std::panic::resume_unwind(e));
        (original, replaced)
    });
    let original = original.map_err(SensitivityError::Reference)?;
    let replaced = replaced.map_err(SensitivityError::Replaced)?;
    Ok(Replacement {
        original,
        replaced,
        deviation: Deviation::between(&replaced, &original, weights),
        drift_change_deg: replaced.drift_deg - original.drift_deg,
        terms: log,
    })
}
