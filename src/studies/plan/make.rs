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
    /// The prior's reference speed U0 at the tested scale \[m/s\].
    pub u0: f64,
    /// The prior at the tested scale (the model's length, Froude-similar U0, the tank's
    /// density): what the virtual campaigns synthesize.
    #[serde(skip)]
    pub tested_prior: CoefficientFile,
    /// What each maneuver reaches.
    pub reach: Vec<Reach>,
    /// The envelope the runs cover.
    pub target: Target,
    /// The runs.
    pub runs: Vec<PlannedRun>,
    /// With a run budget: the naive grid against the chosen design (whose runs these
    /// are).
    pub optimised: Option<super::optimise::Optimised>,
    /// Tank: the carriage's total run length \[m\]; CFD: the simulated time \[s\].
    pub total: f64,
    /// CFD: the core-hours of all runs.
    pub core_hours: Option<f64>,
    /// An MMG prior: the static tests its identification needs, and what the static
    /// campaign holds.
    pub statics: Option<super::mmg::StaticPlan>,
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
            (Facility::Tank(t), _) => {
                let hours: f64 =
                    self.runs.iter().filter_map(|r| r.tank_time_s).sum::<f64>() / 3600.0;
                format!(
                    "{n} runs, {} m of carriage travel, {} h of tank time ({} min between runs)",
                    num_sig(self.total, 4),
                    num_sig(hours, 3),
                    num_sig(t.wait_s / 60.0, 3)
                )
            }
            (Facility::Cfd(_), None) => format!("{n} runs"),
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
        .map(|m| reach::reach(prior, m))
        .collect::<Result<Vec<_>, _>>()?;
    let mut warnings = diverged(&reach);
    let target = design::target(&reach, spec.margin);
    let tested_prior = tested(spec, prior)?;
    let u0 = tested_prior.reference_speed;
    if super::mmg::is_mmg(prior) {
        return make_mmg_plan(
            spec,
            prior,
            prediction,
            reach,
            target,
            tested_prior,
            warnings,
        );
    }
    if spec.static_campaign.is_some() {
        warnings.push("`static_campaign` is read for an MMG prior only; this prior has no `mmg` block, so it is not used".into());
    }
    let (runs, optimised) = match spec.run_budget {
        Some(budget) if campaigns > 1 && spec.has_noise() => {
            let (o, runs) = super::optimise::optimise(
                spec,
                prior,
                &tested_prior,
                u0,
                &target,
                budget,
                campaigns,
                seed,
                threads,
            )?;
            (runs, Some(o))
        }
        Some(_) => {
            warnings.push(
                "the run budget is searched only with a Monte Carlo and noise: the standard design is planned"
                    .into(),
            );
            (design::design(spec, u0, &target)?, None)
        }
        None => (design::design(spec, u0, &target)?, None),
    };
    let (total, core_hours) = totals(spec, &runs, &mut warnings);
    let quality = if campaigns > 1 && spec.has_noise() {
        Some(quality::quality(
            spec,
            &tested_prior,
            &runs,
            campaigns,
            seed,
            threads,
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
        tested_prior,
        reach,
        target,
        runs,
        optimised,
        statics: None,
        total,
        core_hours,
        quality,
        bands,
        warnings,
    })
}

/// A warning per maneuver the prior's run diverged in.
fn diverged(reach: &[Reach]) -> Vec<String> {
    reach
        .iter()
        .filter(|r| !r.valid)
        .map(|r| {
            format!(
                "the prior's {} diverges: its envelope is what the run reached before it stopped",
                r.maneuver
            )
        })
        .collect()
}

/// The prior carried to the tested scale (`pmm scale`: the nondimensional values kept).
///
/// # Errors
/// [`PlanError::Value`] when the model's values cannot scale the prior.
pub fn tested(spec: &PlanSpec, prior: &CoefficientFile) -> Result<CoefficientFile, PlanError> {
    let Some(m) = &spec.model else {
        return Ok(prior.clone());
    };
    let options = crate::studies::scale::ScaleOptions {
        lpp: prior.ship.lpp / spec.scale(),
        rho: m.rho,
        mass: m.mass,
        izz: m.izz,
        xg: m.xg,
        ..Default::default()
    };
    crate::studies::scale::scale(prior, &options)
        .map(|s| s.file)
        .map_err(|e| PlanError::Value {
            path: spec.prior.clone(),
            key: "model".into(),
            value: num_sig(spec.scale(), 6),
            fix: e.to_string(),
        })
}

/// A warning when the tank's water is shallow for the tested draft: below h/T = 4 the
/// forces carry the bottom's effect, which the deep-water model does not have.
fn shallow_water(spec: &PlanSpec) -> Option<String> {
    let Facility::Tank(t) = &spec.facility else {
        return None;
    };
    let draft = spec.ship.get("draft").and_then(|d| d.as_f64())? / spec.scale();
    let ratio = t.depth_m / draft;
    (ratio < 4.0).then(|| {
        format!(
            "the tank's depth is {} times the tested draft {} m: below 4 the forces carry shallow-water effects the model will hold; test a smaller model or a deeper tank",
            num_sig(ratio, 3),
            num_sig(draft, 3)
        )
    })
}

/// The facility's totals of `runs`: (travel \[m\] or simulated time \[s\], core-hours),
/// with a warning per run that gave something up, and one when a CFD budget is exceeded
/// or a tank is shallow for the tested draft.
fn totals(spec: &PlanSpec, runs: &[PlannedRun], warnings: &mut Vec<String>) -> (f64, Option<f64>) {
    for r in runs.iter().filter(|r| !r.compromises.is_empty()) {
        warnings.push(format!("{}: {}", r.id, r.compromises.join("; ")));
    }
    match &spec.facility {
        Facility::Tank(_) => {
            warnings.extend(shallow_water(spec));
            (runs.iter().filter_map(|r| r.run_length_m).sum(), None)
        }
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
    }
}

/// The plan of an MMG prior ([`super::mmg`]): the static tests and the PMM runs at U0;
/// with a static campaign, what it holds and the PMM runs' predicted quality on it.
fn make_mmg_plan(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    prediction: &Prediction,
    reach: Vec<Reach>,
    target: Target,
    mut tested_prior: CoefficientFile,
    mut warnings: Vec<String>,
) -> Result<Plan, PlanError> {
    use super::mmg;
    let u0 = tested_prior.reference_speed;
    let runs = design::design_layout(spec, u0, &target, &mmg::layout(spec, u0, &target))?;
    let (total, core_hours) = totals(spec, &runs, &mut warnings);
    let mut statics = mmg::static_plan(spec, u0, &reach, &target);
    if let Some(path) = &spec.static_campaign {
        let campaign = crate::ingest::read_campaign(path).map_err(|e| PlanError::Read {
            path: path.clone(),
            message: e
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        })?;
        mmg::hold(&mut statics, &campaign, u0);
    }
    // The PMM runs are identified at the static tests' propeller rate.
    if let (Some(rate), Some(block)) = (
        statics.campaign.as_ref().and_then(|c| c.rps),
        tested_prior.mmg.as_mut(),
    ) {
        block.propeller.rps = rate;
        block.propeller.rps_commands.clear();
    }
    if spec.run_budget.is_some() {
        warnings.push("the run budget is searched for Abkowitz priors only: an MMG prior gets the standard PMM runs".into());
    }
    let Prediction {
        campaigns,
        seed,
        threads,
        ..
    } = *prediction;
    let (quality, bands) = match &spec.static_campaign {
        Some(path) if campaigns > 1 && spec.has_noise() => {
            let (derivatives, covariance) =
                mmg::mmg_quality(spec, &tested_prior, path, &runs, campaigns, seed, threads)?;
            let bands = match mmg::predicted_mmg(prior, &derivatives, covariance, &target) {
                Some(model) if prediction.band_samples > 0 => {
                    super::bands::bands_of(spec, &model, prediction.band_samples, seed, threads)?
                }
                _ => Vec::new(),
            };
            let q = Quality {
                campaigns,
                seed,
                derivatives,
                covariance: None,
            };
            (Some(q), bands)
        }
        None if campaigns > 1 => {
            warnings.push(
                "an MMG prior's quality is predicted on its static tests: give `static_campaign`"
                    .into(),
            );
            (None, Vec::new())
        }
        _ => (None, Vec::new()),
    };
    Ok(Plan {
        spec: spec.clone(),
        u0,
        tested_prior,
        reach,
        target,
        runs,
        optimised: None,
        statics: Some(statics),
        total,
        core_hours,
        quality,
        bands,
        warnings,
    })
}
