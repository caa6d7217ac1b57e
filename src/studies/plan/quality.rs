//! The plan's predicted quality: a Monte Carlo of the virtual PMM ([`synthesize`]) on the
//! prior with the stated noise, each campaign identified; per derivative the mean of
//! the standard errors the identification reports (the se a real campaign of this plan
//! would print) and the spread of the estimates over the campaigns (what the se should
//! be). Seeded: the same plan and seeds give the same numbers.

use super::design::PlannedRun;
use super::error::PlanError;
use super::spec::PlanSpec;
use crate::coefficients::CoefficientFile;
use crate::identify::synth::{synthesize, PlannedRun as SynthRun, SynthOptions};
use crate::identify::{identify_campaign, IdentifyOptions};
use serde::Serialize;

/// One derivative's predicted quality.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Predicted {
    /// The term's name.
    pub term: String,
    /// The prior's value (nondimensional).
    pub prior: f64,
    /// Mean of the identified se over the campaigns.
    pub se: f64,
    /// Standard deviation of the estimates over the campaigns.
    pub spread: f64,
    /// Mean of the estimates less the prior's value.
    pub bias: f64,
}

/// The Monte Carlo's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quality {
    /// Campaigns simulated and identified.
    pub campaigns: usize,
    /// First seed (campaign i has seed `seed + i`).
    pub seed: u64,
    /// Per derivative, in the identification's order.
    pub derivatives: Vec<Predicted>,
}

/// The planned runs as the virtual PMM takes them.
pub fn synth_runs(runs: &[PlannedRun]) -> Vec<SynthRun> {
    runs.iter()
        .map(|r| SynthRun {
            id: r.id.clone(),
            kind: r.test,
            speed: r.speed_ms,
            u_amp: r.amplitude[0],
            v_amp: r.amplitude[1],
            r_amp: r.amplitude[2],
            omega: Some(r.omega_rads),
        })
        .collect()
}

/// The virtual PMM's options for campaign `seed` of this plan.
pub fn synth_options(spec: &PlanSpec, seed: u64) -> SynthOptions {
    SynthOptions {
        noise: spec.noise_fraction,
        seed,
        samples_per_period: Some(200),
        periods: spec.periods[1] + spec.periods[2],
        analysed_periods: spec.periods[2],
        config: spec.config.clone(),
        name: spec.name.clone(),
        ..SynthOptions::default()
    }
}

/// The derivatives (term, nd, se) of one virtual campaign of the plan.
///
/// # Errors
/// [`PlanError::Virtual`] when the campaign cannot be written, read or identified.
pub fn one_campaign(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    runs: &[PlannedRun],
    seed: u64,
) -> Result<Vec<(String, f64, f64)>, PlanError> {
    let fail = |message: String| PlanError::Virtual { seed, message };
    let dir = tempfile::tempdir().map_err(|e| fail(e.to_string()))?;
    let manifest = synthesize(
        prior,
        &synth_runs(runs),
        &synth_options(spec, seed),
        dir.path(),
    )
    .map_err(|e| fail(e.to_string()))?;
    let campaign = crate::ingest::read_campaign(&manifest).map_err(|e| {
        fail(
            e.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    let report = identify_campaign(&campaign, &IdentifyOptions::default()).map_err(|e| {
        fail(
            e.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; "),
        )
    })?;
    let group = report
        .reference_group(&spec.config, campaign.reference_speed)
        .ok_or_else(|| fail("no group at the reference speed".into()))?;
    Ok(group
        .derivatives
        .iter()
        .map(|d| (d.term.to_string(), d.nd, d.se))
        .collect())
}

/// The Monte Carlo over `campaigns` seeded campaigns, on `threads` threads.
///
/// # Errors
/// The first campaign's [`PlanError::Virtual`] that failed.
pub fn quality(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    runs: &[PlannedRun],
    campaigns: usize,
    seed: u64,
    threads: usize,
) -> Result<Quality, PlanError> {
    let results = crate::core::parallel::map(
        campaigns,
        threads,
        &|i| one_campaign(spec, prior, runs, seed + i as u64),
        &|_, _| {},
    );
    let results: Vec<Vec<(String, f64, f64)>> = results.into_iter().collect::<Result<_, _>>()?;
    let Some(first) = results.first() else {
        return Ok(Quality {
            campaigns: 0,
            seed,
            derivatives: Vec::new(),
        });
    };
    let n = results.len() as f64;
    let derivatives = first
        .iter()
        .enumerate()
        .map(|(k, (term, _, _))| {
            let nd: Vec<f64> = results.iter().map(|r| r[k].1).collect();
            let mean = nd.iter().sum::<f64>() / n;
            let var = nd.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            let prior_nd = prior.derivatives.by_name(term).map_or(0.0, |d| d.nd);
            Predicted {
                term: term.clone(),
                prior: prior_nd,
                se: results.iter().map(|r| r[k].2).sum::<f64>() / n,
                spread: var.sqrt(),
                bias: mean - prior_nd,
            }
        })
        .collect();
    Ok(Quality {
        campaigns: results.len(),
        seed,
        derivatives,
    })
}
