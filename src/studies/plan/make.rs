//! The plan made: the maneuvers' reach, the target, the runs, their cost and the
//! predicted quality ([`make_plan`]).

use super::bands::{self, ManeuverBand};
use super::design::{self, PlannedRun, Target};
use super::error::PlanError;
use super::quality::{self, Quality};
use super::reach::{self, Reach};
use super::spec::{Facility, PlanSpec};
use crate::coefficients::CoefficientFile;
use crate::core::text::num_sig;
use serde::Serialize;

/// A designed plan.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// The plan file as read.
    #[serde(skip)]
    pub spec: PlanSpec,
    /// The prior's reference speed U0 \[m/s\].
    pub u0: f64,
    /// What each maneuver reaches.
    pub reach: Vec<Reach>,
    /// The envelope the runs cover.
    pub target: Target,
    /// The runs.
    pub runs: Vec<PlannedRun>,
    /// Tank: the carriage's total run length \[m\]; CFD: the simulated time \[s\].
    pub total: f64,
    /// CFD: the core-hours of all runs.
    pub core_hours: Option<f64>,
    /// The predicted quality (None when not asked, or noise-free).
    pub quality: Option<Quality>,
    /// Each maneuver's predicted bands (empty without the quality).
    pub bands: Vec<ManeuverBand>,
    /// What the plan could not do as asked, for people.
    pub warnings: Vec<String>,
}

impl Plan {
    /// One line on what the campaign costs.
    pub fn cost_line(&self) -> String {
        let n = self.runs.len();
        match (&self.spec.facility, self.core_hours) {
            (Facility::Cfd(c), Some(h)) => {
                let budget = c.budget_core_hours.map_or(String::new(), |b| {
                    format!(" (budget {} core-hours)", num_sig(b, 4))
                });
                format!(
                    "{n} runs, {} s simulated, {} core-hours{budget}",
                    num_sig(self.total, 4),
                    num_sig(h, 4)
                )
            }
            _ => format!("{n} runs, {} m of carriage travel", num_sig(self.total, 4)),
        }
    }
}

/// How the plan's quality is predicted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Prediction {
    /// Virtual campaigns of the Monte Carlo (0: no prediction).
    pub campaigns: usize,
    /// Seed of the first (campaign i has seed + i; the bands' draws use the seed).
    pub seed: u64,
    /// Draws of each maneuver's band (0: no bands).
    pub band_samples: usize,
    /// Threads (0: one per core); the numbers do not depend on it.
    pub threads: usize,
}

impl Default for Prediction {
    fn default() -> Self {
        Prediction {
            campaigns: 20,
            seed: 1,
            band_samples: 200,
            threads: 0,
        }
    }
}

/// Designs the plan of `spec` with the `prior` and predicts its quality.
///
/// # Errors
/// [`PlanError`] for a maneuver that cannot be simulated, a target no allowed run
/// reaches, or a virtual campaign that cannot be identified.
pub fn make_plan(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    prediction: &Prediction,
) -> Result<Plan, PlanError> {
    let Prediction {
        campaigns,
        seed,
        band_samples,
        threads,
    } = *prediction;
    let reach = spec
        .maneuvers
        .iter()
        .map(|m| reach::reach(spec, prior, m))
        .collect::<Result<Vec<_>, _>>()?;
    let mut warnings: Vec<String> = reach
        .iter()
        .filter(|r| !r.valid)
        .map(|r| {
            format!(
                "the prior's {} diverges: its envelope is what the run reached before it stopped",
                r.maneuver
            )
        })
        .collect();
    let target = design::target(&reach, spec.margin);
    let u0 = prior.reference_speed;
    let runs = design::design(spec, u0, &target)?;
    let (total, core_hours) = match &spec.facility {
        Facility::Tank(_) => (runs.iter().filter_map(|r| r.run_length_m).sum(), None),
        Facility::Cfd(c) => {
            let h: f64 = runs.iter().filter_map(|r| r.core_hours).sum();
            if let Some(b) = c.budget_core_hours.filter(|b| h > *b) {
                warnings.push(format!(
                    "the runs need {} core-hours, {} more than the budget: plan fewer amplitudes or speeds",
                    num_sig(h, 4),
                    num_sig(h - b, 3)
                ));
            }
            (runs.iter().map(|r| r.duration_s).sum(), Some(h))
        }
    };
    for r in runs.iter().filter(|r| !r.compromises.is_empty()) {
        warnings.push(format!("{}: {}", r.id, r.compromises.join("; ")));
    }
    let quality = if campaigns > 1 && spec.noise_fraction > 0.0 {
        Some(quality::quality(
            spec, prior, &runs, campaigns, seed, threads,
        )?)
    } else {
        None
    };
    let bands = match &quality {
        Some(q) if band_samples > 0 => {
            bands::bands(spec, prior, q, &target, band_samples, seed, threads)?
        }
        _ => Vec::new(),
    };
    Ok(Plan {
        spec: spec.clone(),
        u0,
        reach,
        target,
        runs,
        total,
        core_hours,
        quality,
        bands,
        warnings,
    })
}
