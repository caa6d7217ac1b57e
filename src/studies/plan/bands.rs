//! The 95 % band each maneuver measure would have after the planned campaign: the
//! maneuver uncertainty study ([`crate::studies::uncertainty`]) of the prior with the
//! Monte Carlo's covariance, and the derivatives ranked by their first-order share of
//! the headline measure's variance (the tactical diameter of a turn, the first
//! overshoot of a zig-zag).

use super::error::PlanError;
use super::quality::{predicted_model, Quality};
use super::reach::{maneuver_error, maneuver_files};
use super::spec::PlanSpec;
use crate::coefficients::CoefficientFile;
use crate::studies::uncertainty::{study, Options, Source};
use serde::Serialize;

/// One measure's predicted band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureBand {
    /// The measure's key in `metrics.json`.
    pub measure: String,
    /// Its value on the prior.
    pub nominal: f64,
    /// 2.5 and 97.5 percentiles of the samples.
    pub band: [f64; 2],
}

/// A maneuver's predicted bands.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManeuverBand {
    /// The maneuver.
    pub maneuver: String,
    /// The headline measure (whose variance the ranking splits).
    pub headline: String,
    /// Per measure.
    pub measures: Vec<MeasureBand>,
    /// Derivatives by their share of the headline measure's variance, largest first
    /// (the first ten).
    pub ranking: Vec<(String, f64)>,
    /// What the study said.
    pub warnings: Vec<String>,
}

impl ManeuverBand {
    /// The band of one measure.
    pub fn of(&self, measure: &str) -> Option<&MeasureBand> {
        self.measures.iter().find(|m| m.measure == measure)
    }
}

/// The bands of every maneuver: `samples` draws from `seed` on `threads` threads.
///
/// # Errors
/// [`PlanError::Maneuver`] when a maneuver's study cannot run.
pub fn bands(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    quality: &Quality,
    target: &super::design::Target,
    samples: usize,
    seed: u64,
    threads: usize,
) -> Result<Vec<ManeuverBand>, PlanError> {
    let Some(model) = predicted_model(prior, quality, target) else {
        return Ok(Vec::new());
    };
    bands_of(spec, &model, samples, seed, threads)
}

/// The bands of every maneuver of `model` (the prior with its predicted covariance).
///
/// # Errors
/// [`PlanError::Maneuver`] when a maneuver's study cannot run.
pub fn bands_of(
    spec: &PlanSpec,
    model: &CoefficientFile,
    samples: usize,
    seed: u64,
    threads: usize,
) -> Result<Vec<ManeuverBand>, PlanError> {
    spec.maneuvers
        .iter()
        .map(|m| {
            let bad = maneuver_error(m);
            let (files, maneuver, opts) = maneuver_files(m, model)?;
            let s = study(
                &files,
                &maneuver,
                &opts,
                &Source::Covariance {
                    assume_se: None,
                    nearest_psd: true,
                },
                &Options {
                    samples,
                    seed,
                    threads,
                    decompose: true,
                    ..Options::default()
                },
                &|_, _| {},
            )
            .map_err(|e| bad(e.to_string()))?;
            let measures = super::reach::measures(m)
                .iter()
                .filter_map(|k| {
                    s.stats
                        .iter()
                        .find(|(key, _)| key == k)
                        .map(|(key, st)| MeasureBand {
                            measure: key.clone(),
                            nominal: st.nominal,
                            band: [st.p2_5, st.p97_5],
                        })
                })
                .collect();
            let headline = super::reach::headline(m).to_string();
            let mut ranking: Vec<(String, f64)> = s
                .variance
                .iter()
                .find(|(k, _)| *k == headline)
                .map(|(_, v)| v.iter().map(|x| (x.name.clone(), x.share)).collect())
                .unwrap_or_default();
            ranking.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            ranking.truncate(10);
            Ok(ManeuverBand {
                maneuver: m.name.clone(),
                headline,
                measures,
                ranking,
                warnings: s.warnings.clone(),
            })
        })
        .collect()
}
