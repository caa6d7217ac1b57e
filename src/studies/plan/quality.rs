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
    /// The mean of the campaigns' joint covariances (what the maneuver bands draw from).
    #[serde(skip)]
    pub covariance: Option<crate::coefficients::Covariance>,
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
        noise_abs: spec.noise_abs(),
        seed,
        samples_per_period: Some(200),
        periods: spec.periods[1] + spec.periods[2],
        analysed_periods: spec.periods[2],
        config: spec.config.clone(),
        name: spec.name.clone(),
        ..SynthOptions::default()
    }
}

/// The derivatives of one virtual campaign of the plan.
///
/// # Errors
/// [`PlanError::Virtual`] when the campaign cannot be written, read or identified.
pub fn one_campaign(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    runs: &[PlannedRun],
    seed: u64,
) -> Result<Campaign, PlanError> {
    let fail = |message: String| PlanError::Virtual { seed, message };
    let dir = tempfile::tempdir().map_err(|e| fail(e.to_string()))?;
    let manifest = synthesize(
        prior,
        &synth_runs(runs),
        &synth_options(spec, seed),
        dir.path(),
    )
    .map_err(|e| fail(e.to_string()))?;
    let campaign = crate::ingest::read_campaign(&manifest).map_err(|e| fail(joined(&e)))?;
    let report =
        identify_campaign(&campaign, &IdentifyOptions::default()).map_err(|e| fail(joined(&e)))?;
    let group = report
        .reference_group(&spec.config, campaign.reference_speed)
        .ok_or_else(|| fail("no group at the reference speed".into()))?;
    Ok(Campaign {
        terms: group.derivatives.iter().map(|d| d.term.clone()).collect(),
        nd: group.derivatives.iter().map(|d| d.nd).collect(),
        se: group.derivatives.iter().map(|d| d.se).collect(),
        covariance: group.covariance.clone(),
    })
}

/// A batch of errors as one message.
pub(super) fn joined<E: std::fmt::Display>(errors: &[E]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// What one virtual campaign identified.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// The derivatives, in the identification's order.
    pub terms: Vec<crate::core::terms::Term>,
    /// Their nd values.
    pub nd: Vec<f64>,
    /// Their standard errors.
    pub se: Vec<f64>,
    /// Their joint covariance.
    pub covariance: Vec<Vec<f64>>,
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
    let results: Vec<Campaign> = results.into_iter().collect::<Result<_, _>>()?;
    let Some(first) = results.first() else {
        return Ok(Quality {
            campaigns: 0,
            seed,
            derivatives: Vec::new(),
            covariance: None,
        });
    };
    let n = results.len() as f64;
    let derivatives = first
        .terms
        .iter()
        .enumerate()
        .map(|(k, term)| {
            let nd: Vec<f64> = results.iter().map(|r| r.nd[k]).collect();
            let mean = nd.iter().sum::<f64>() / n;
            let var = nd.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            let prior_nd = prior.derivatives.nd_or_zero(term);
            Predicted {
                term: term.to_string(),
                prior: prior_nd,
                se: results.iter().map(|r| r.se[k]).sum::<f64>() / n,
                spread: var.sqrt(),
                bias: mean - prior_nd,
            }
        })
        .collect();
    let (names, matrix) = mean_covariance(&results);
    Ok(Quality {
        campaigns: results.len(),
        seed,
        derivatives,
        covariance: Some(crate::coefficients::Covariance {
            names,
            matrix,
            cross: Vec::new(),
        }),
    })
}

/// Terms and their covariance.
pub type Covariance = (Vec<crate::core::terms::Term>, Vec<Vec<f64>>);

/// The mean covariance of campaigns that identified the same terms.
///
/// # Panics
/// On no campaign.
pub fn mean_covariance(c: &[Campaign]) -> Covariance {
    let terms = c[0].terms.clone();
    let n = terms.len();
    let m = c.len() as f64;
    let cov = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| c.iter().map(|x| x.covariance[i][j]).sum::<f64>() / m)
                .collect()
        })
        .collect();
    (terms, cov)
}

/// The prior as the plan's campaign would identify it: its values, the mean covariance
/// of the virtual campaigns (every identified term, the ones the prior lacks at 0) and
/// the plan's envelope as its validity.
pub fn predicted_model(
    prior: &CoefficientFile,
    q: &Quality,
    target: &super::design::Target,
) -> Option<CoefficientFile> {
    let cov = q.covariance.clone()?;
    let mut file = prior.clone();
    let mut all: Vec<(crate::core::terms::Term, crate::coefficients::Derivative)> = file
        .derivatives
        .into_iter()
        .map(|(t, d)| (t.clone(), d.clone()))
        .collect();
    for (k, term) in cov.names.iter().enumerate() {
        let se = cov.matrix[k][k].max(0.0).sqrt();
        match all.iter_mut().find(|(t, _)| t == term) {
            Some((_, d)) => d.se = Some(se),
            None => {
                let mut d = crate::coefficients::Derivative::value(0.0);
                d.se = Some(se);
                all.push((term.clone(), d));
            }
        }
    }
    file.derivatives = all.into_iter().collect();
    file.covariance = Some(cov);
    file.validity = Some(target.validity());
    Some(file)
}
