//! What an uncertainty study is given (its sources and options) and returns (samples, statistics, variance shares, bands).

use crate::coefficients::{merge, CoefficientFile};
use crate::simulate::{output, Run};
use crate::studies::uncertainty::distribution::Distribution;
use crate::studies::uncertainty::error::UncertaintyError;
use serde::Serialize;

/// Where the derivative sets of a study come from.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// Draws from N(θ̂, Σ), Σ the model's joint covariance; `assume_se` a relative
    /// standard error for derivatives without one, `nearest_psd` to use the nearest
    /// positive semi-definite matrix where Σ is not.
    Covariance {
        /// Relative standard error assumed where a derivative has none.
        assume_se: Option<f64>,
        /// Replace a covariance that is not positive semi-definite.
        nearest_psd: bool,
    },
    /// The residual bootstrap: the first file of the model is identified again from
    /// resampled records of `config` ([`crate::identify::bootstrap_fits`]) for every
    /// sample; the other files stay.
    Bootstrap {
        /// The campaign.
        campaign: &'a crate::ingest::Campaign,
        /// Its identification (the fitted runs are resampled).
        report: &'a crate::identify::IdentifyReport,
        /// How it was identified.
        identify: &'a crate::identify::IdentifyOptions,
        /// The configuration whose file is the model's first.
        config: &'a str,
        /// Residuals drawn in circular blocks of this many samples (1: one by one).
        block: usize,
    },
}

/// The campaign a bootstrap resamples, identified as `pmm identify` identifies it, and
/// the configuration whose model is sampled.
#[derive(Debug)]
pub struct BootstrapBase {
    /// The campaign.
    pub campaign: crate::ingest::Campaign,
    /// Its identification.
    pub report: crate::identify::IdentifyReport,
    /// The configuration sampled.
    pub config: String,
    /// How it was identified.
    pub identify: crate::identify::IdentifyOptions,
}

impl BootstrapBase {
    /// Reads and identifies the campaign at `path`; `config` names the configuration
    /// (needed when the campaign has several).
    ///
    /// # Errors
    /// [`UncertaintyError`] when the campaign cannot be read or identified, or names no such configuration.
    pub fn read(path: &std::path::Path, config: Option<&str>) -> Result<Self, UncertaintyError> {
        use crate::identify::IdentifyError;
        let campaign = crate::ingest::read_campaign(path).map_err(|v| {
            UncertaintyError::Campaign(v.into_iter().map(IdentifyError::Ingest).collect())
        })?;
        // The configuration first: a wrong name is known before the identification runs.
        let config = campaign.pick_config(config)?;
        let identify = crate::identify::IdentifyOptions::default();
        let report = crate::identify::identify_campaign(&campaign, &identify)
            .map_err(UncertaintyError::Campaign)?;
        Ok(BootstrapBase {
            campaign,
            report,
            config,
            identify,
        })
    }

    /// The identified coefficient file of the configuration: the model's first file.
    ///
    /// # Errors
    /// [`UncertaintyError::Options`] when the base's configuration was not identified.
    pub fn file(&self) -> Result<crate::coefficients::CoefficientFile, UncertaintyError> {
        self.report
            .coefficient_files(&self.campaign)
            .remove(&self.config)
            .ok_or_else(|| {
                UncertaintyError::Options(
                    format!("configuration `{}` was not identified", self.config).into(),
                )
            })
    }

    /// The [`Source::Bootstrap`] of this campaign, residuals in blocks of `block`.
    pub fn source(&self, block: usize) -> Source<'_> {
        Source::Bootstrap {
            campaign: &self.campaign,
            report: &self.report,
            identify: &self.identify,
            config: &self.config,
            block,
        }
    }
}

/// Replicate `index` of a bootstrap: the model's files with the first re-identified
/// (None when the replicate cannot be identified, e.g. an ill-conditioned resample).
pub(in crate::studies::uncertainty) fn replicate(
    source: &Source,
    files: &[CoefficientFile],
    seed: u64,
    index: usize,
) -> Option<CoefficientFile> {
    let Source::Bootstrap {
        campaign,
        report,
        identify,
        config,
        block,
    } = source
    else {
        return None;
    };
    let fits = crate::identify::bootstrap_fits(&report.runs, seed, index as u64, *block).ok()?;
    let out =
        crate::identify::identify_fitted(campaign, identify, fits, &[], Vec::new(), Vec::new());
    if !out.errors.is_empty() {
        return None;
    }
    let mut first = out.report.coefficient_files(campaign).remove(*config)?;
    // The nominal file's name and any mass it was given: merge keys on them.
    first.name = files[0].name.clone();
    first.ship = files[0].ship.clone();
    let mut all = vec![first];
    all.extend(files[1..].iter().cloned());
    merge(&all).ok()
}

/// Options of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Number of samples (≥ 1).
    pub samples: usize,
    /// Seed of the sample streams.
    pub seed: u64,
    /// Threads (0: all cores); the result does not depend on it.
    pub threads: usize,
    /// Keep samples that leave the tested motion even when the nominal run stays in it.
    pub keep_outside: bool,
    /// Time points of the bands (the histories and the track).
    pub band_points: usize,
    /// Compute the first-order variance decomposition (2 runs per sampled derivative).
    pub decompose: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            samples: 1000,
            seed: 1,
            threads: 0,
            keep_outside: false,
            band_points: 150,
            decompose: true,
        }
    }
}

/// How a sample ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SampleStatus {
    /// Used in the statistics.
    Used,
    /// Left the tested motion (and excluded, see [`Options::keep_outside`]).
    Outside,
    /// Left the tested motion and kept.
    OutsideKept,
    /// Diverged (excluded).
    Diverged,
    /// Could not be simulated: no trim, a singular mass matrix (excluded).
    Failed,
}

impl SampleStatus {
    /// The word in `samples.csv`.
    pub fn word(self) -> &'static str {
        match self {
            SampleStatus::Used => "used",
            SampleStatus::Outside => "outside",
            SampleStatus::OutsideKept => "outside-kept",
            SampleStatus::Diverged => "diverged",
            SampleStatus::Failed => "failed",
        }
    }

    pub(in crate::studies::uncertainty) fn used(self) -> bool {
        matches!(self, SampleStatus::Used | SampleStatus::OutsideKept)
    }
}

/// One sample: its status and measures (None where the run does not reach one).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Index in the stream.
    pub index: usize,
    /// How it ended.
    pub status: SampleStatus,
    /// Values of [`Study::keys`].
    pub measures: Vec<Option<f64>>,
    /// The sample's values of the sampled derivatives (in the order of
    /// [`Distribution::names`]; empty where the sample could not be made).
    pub values: Vec<f64>,
    /// States at the band times (t, x0, y0, ψ, U, r, β), for used samples.
    pub(in crate::studies::uncertainty) band: Vec<[f64; 7]>,
}

/// The statistics of one measure over the used samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureStats {
    /// The nominal model's value.
    pub nominal: f64,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// 2.5 % percentile.
    #[serde(rename = "p2.5")]
    pub p2_5: f64,
    /// Median.
    pub p50: f64,
    /// 97.5 % percentile.
    #[serde(rename = "p97.5")]
    pub p97_5: f64,
    /// Used samples that reach the measure.
    pub count: usize,
    /// Used samples that do not reach it (no 180° turn, say).
    pub missing: usize,
    /// First-order standard deviation √(gᵀΣg), where decomposed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_std: Option<f64>,
}

/// One derivative's part of a measure's first-order variance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VarianceShare {
    /// Derivative.
    pub name: String,
    /// ∂measure/∂nd.
    pub sensitivity: f64,
    /// g_j (Σg)_j / gᵀΣg: the share of the variance (the shares add up to 1).
    pub share: f64,
    /// g_j² Σ_jj / gᵀΣg: its own uncertainty alone.
    pub alone: f64,
}

/// Pointwise percentiles of a history over the used samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// Times \[s\].
    pub t: Vec<f64>,
    /// Per variable (x0, y0, ψ, U, r, β): p2.5, p50, p97.5 at each time.
    pub lower: Vec<Vec<f64>>,
    /// Median.
    pub median: Vec<Vec<f64>>,
    /// 97.5 %.
    pub upper: Vec<Vec<f64>>,
    /// Mean and covariance of the position (x0, y0) at each time: \[mx, my, cxx, cxy, cyy\].
    pub position: Vec<[f64; 5]>,
}

/// Band variable names with units, in the order of [`Band`].
pub const BAND_VARIABLES: [&str; 6] = [
    "x₀ [m]",
    "y₀ [m]",
    "ψ [deg]",
    "U [m/s]",
    "r [deg/s]",
    "β drift [deg]",
];

/// The result of a study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The distribution sampled.
    pub distribution: Distribution,
    /// The nominal run.
    pub nominal: Run,
    /// Its measures.
    pub nominal_measures: output::Measures,
    /// Measure keys (those of metrics.json the nominal run reaches).
    pub keys: Vec<String>,
    /// Every sample.
    pub samples: Vec<Sample>,
    /// Statistics per key.
    pub stats: Vec<(String, MeasureStats)>,
    /// First-order variance decomposition per key, largest share first.
    pub variance: Vec<(String, Vec<VarianceShare>)>,
    /// Bands of the histories and the track.
    pub band: Band,
    /// Warnings for people (the nominal run outside the envelope, excluded samples).
    pub warnings: Vec<String>,
    /// Options used.
    pub options: Options,
    /// `covariance` or `bootstrap`.
    pub method: &'static str,
}
