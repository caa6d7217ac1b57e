//! The options of a ranking: the perturbations, Mucha's weights, the threshold.

use super::error::SensitivityError;
use serde::Serialize;

/// Weights of the three turning parameters in the error (thesis: 0.4, 0.4, 0.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weights {
    /// Weight of the advance.
    pub advance: f64,
    /// Weight of the tactical diameter.
    pub tactical: f64,
    /// Weight of the turning diameter.
    pub turning: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            advance: 0.4,
            tactical: 0.4,
            turning: 0.2,
        }
    }
}

/// Options of a ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct RankOptions {
    /// Relative perturbations, each a pass (thesis: +0.1).
    pub perturbations: Vec<f64>,
    /// Weights of the error.
    pub weights: Weights,
    /// Error above which a derivative is significant \[%\] (thesis: 5).
    pub threshold: f64,
    /// Threads (0: as many as the machine has).
    pub threads: usize,
}

impl Default for RankOptions {
    fn default() -> Self {
        RankOptions {
            perturbations: vec![0.1],
            weights: Weights::default(),
            threshold: 5.0,
            threads: 0,
        }
    }
}

/// The options' perturbations, threshold and weights checked.
pub(super) fn check_rank_options(opts: &RankOptions) -> Result<(), SensitivityError> {
    if opts.perturbations.is_empty()
        || opts
            .perturbations
            .iter()
            .any(|p| !p.is_finite() || *p == 0.0 || *p <= -1.0)
    {
        return Err(SensitivityError::Options(
            "perturbations must be finite, non-zero and above −100 %".into(),
        ));
    }
    if !(opts.threshold.is_finite() && opts.threshold >= 0.0) {
        return Err(SensitivityError::Options(
            format!(
                "the threshold {} % must be finite and not negative",
                crate::core::text::num(opts.threshold)
            )
            .into(),
        ));
    }
    let w = &opts.weights;
    if [w.advance, w.tactical, w.turning]
        .iter()
        .any(|x| !x.is_finite() || *x < 0.0)
    {
        return Err(SensitivityError::Options(
            "weights must be finite and not negative".into(),
        ));
    }
    Ok(())
}
