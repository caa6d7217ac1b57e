//! Maneuver uncertainty: the identification's uncertainty carried into the maneuver.
//!
//! Derivative sets are drawn from the multivariate normal N(θ̂, Σ) of the model's joint
//! covariance (spec §3 `covariance`, see [`crate::coefficients::Covariance`]), or made by
//! the residual bootstrap (each identified again from the campaign's records with their
//! fit residuals resampled, [`crate::identify::bootstrap_fits`]); each is simulated, and the maneuver's measures (the keys of `metrics.json`) are summarized:
//! mean, standard deviation, the 2.5, 50 and 97.5 percentiles, the counts. Samples that
//! diverge are excluded and counted; samples that leave the identification's envelope
//! are excluded too when the nominal run stays inside it (when the nominal run itself
//! leaves it, the whole study is an extrapolation, said as a warning, and they are kept).
//!
//! **Which uncertainty matters** ([`VarianceShare`]): the first-order variance of each
//! measure, `Var m ≈ gᵀ Σ g` with g = ∂m/∂θ by central differences of ± one standard
//! error, split by derivative as `c_j = g_j (Σ g)_j` (the shares add up to one; a
//! negative share is a derivative whose correlation with others reduces the variance),
//! beside `g_j² Σ_jj`, what the derivative's own uncertainty alone would give.
//!
//! **Determinism**: sample i is drawn from a generator seeded with (seed, i), and the
//! samples are simulated in parallel with the results kept in index order, so the same
//! seed gives the same bytes whatever the thread count.
//!
//! ```
//! use pmm::coefficients::CoefficientFile;
//! use pmm::studies::uncertainty::Distribution;
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//! let hull = CoefficientFile::read(&root.join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
//! // The thesis's set has no standard errors; assume 5 % of each value, independent.
//! let d = Distribution::of(&hull, Some(0.05), false).unwrap();
//! assert_eq!(d.names.len(), hull.derivatives.len());
//! let draw = d.draw(7, 0);
//! assert_eq!(draw, d.draw(7, 0));
//! ```

use crate::coefficients::{merge, CoefficientFile, MergeError};
use crate::simulate::{output, simulate, Maneuver, Run, RunOptions, ShipModel, SimError};
use serde::Serialize;

mod distribution;
mod report;
mod variance;
pub use distribution::Distribution;
pub use report::headline;
use variance::decompose;

/// What to write for a bad `assume_se`.
const ASSUME_SE_FIX: &str = "give a positive fraction, e.g. 0.05 for 5 %";

/// Errors of an uncertainty study.
#[derive(Debug, thiserror::Error)]
pub enum UncertaintyError {
    /// The files cannot be added up.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// The nominal model cannot be simulated.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Nothing to sample.
    #[error("the model carries no covariance and no standard error (se), so there is nothing to sample; fix: use coefficient files written by `pmm identify` (they carry the covariance), or assume a relative standard error with ⟨assume_se=0.05⟩, for instance")]
    NothingToSample,
    /// The covariance is not positive semi-definite.
    #[error("the covariance is not positive semi-definite: its smallest eigenvalue is {smallest} (largest {largest}); fix: correct the file's covariance, or run with ⟨nearest_psd=True⟩ to use the nearest positive semi-definite matrix (negative eigenvalues set to zero)")]
    NotPositiveSemiDefinite {
        /// Smallest eigenvalue.
        smallest: String,
        /// Largest eigenvalue.
        largest: String,
    },
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// The bootstrap's configuration is not the campaign's, or not named.
    #[error(transparent)]
    Config(#[from] crate::ingest::ConfigError),
    /// The campaign of a bootstrap cannot be read or identified (every problem).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Campaign(Vec<crate::identify::IdentifyError>),
    /// The nominal run diverged: nothing to compare the samples with.
    #[error("the nominal run diverged ({0}): its measures are not valid, so neither are their bands; fix: simulate a maneuver the model can do (see `pmm simulate`)")]
    NominalDiverged(String),
    /// Every sample was excluded.
    #[error("no sample is usable: {diverged} diverged, {outside} left the tested motion, {failed} could not be simulated, of {samples}; fix: check the covariance (a huge one draws models that cannot turn), or keep the samples outside the tested motion with ⟨keep_outside=True⟩")]
    NoUsableSample {
        /// Samples drawn.
        samples: usize,
        /// Diverged.
        diverged: usize,
        /// Outside the envelope (and excluded).
        outside: usize,
        /// Failed to simulate (no trim, singular mass).
        failed: usize,
    },
}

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
    pub fn file(&self) -> Result<crate::coefficients::CoefficientFile, UncertaintyError> {
        self.report
            .coefficient_files(&self.campaign)
            .remove(&self.config)
            .ok_or_else(|| {
                UncertaintyError::Options(format!(
                    "configuration `{}` was not identified",
                    self.config
                ))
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
fn replicate(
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

    fn used(self) -> bool {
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
    band: Vec<[f64; 7]>,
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

/// The numeric measures of a run, keyed as in metrics.json (whatever the maneuver:
/// its [`crate::simulate::MeasureSet`]'s scalar keys; a nested object's as
/// `object.key`, a pull-out's `first.r_residual_deg_s`; arrays are curves, not
/// measures).
fn measures_of(m: &output::Measures) -> Vec<(String, f64)> {
    fn scalars(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
        if let serde_json::Value::Object(o) = v {
            for (k, v) in o {
                let key = [prefix, k].join(if prefix.is_empty() { "" } else { "." });
                match v.as_f64().filter(|x| x.is_finite()) {
                    Some(x) => out.push((key, x)),
                    None => scalars(&key, v, out),
                }
            }
        }
    }
    let mut out = Vec::new();
    scalars("", &output::measures_only(m), &mut out);
    out
}

/// Simulates one model: (status, measures, band states).
pub(super) fn run_one(
    file: &CoefficientFile,
    maneuver: &Maneuver,
    opts: &RunOptions,
    keys: &[String],
    band_t: &[f64],
) -> (SampleStatus, Vec<Option<f64>>, Vec<[f64; 7]>) {
    let none = || vec![None; keys.len()];
    let Ok(model) = ShipModel::from_file(file) else {
        return (SampleStatus::Failed, none(), Vec::new());
    };
    let Ok(run) = simulate(&model, maneuver, opts) else {
        return (SampleStatus::Failed, none(), Vec::new());
    };
    if !run.validity.is_valid() {
        return (SampleStatus::Diverged, none(), Vec::new());
    }
    let m = output::measure(&model, maneuver, opts, &run);
    let got = measures_of(&m);
    let values = keys
        .iter()
        .map(|k| got.iter().find(|(g, _)| g == k).map(|(_, v)| *v))
        .collect();
    let outside = !run.validity.envelope.is_empty();
    let status = if outside {
        SampleStatus::Outside
    } else {
        SampleStatus::Used
    };
    (status, values, band_states(&run, band_t))
}

/// States at the band times (nearest state at or before each).
fn band_states(run: &Run, band_t: &[f64]) -> Vec<[f64; 7]> {
    let st = &run.states;
    band_t
        .iter()
        .filter_map(|&t| {
            let k = st.partition_point(|s| s.t <= t + 1e-9).checked_sub(1)?;
            let s = &st[k];
            Some([
                s.t,
                s.x0,
                s.y0,
                s.psi.to_degrees(),
                s.speed(),
                s.r.to_degrees(),
                s.drift().to_degrees(),
            ])
        })
        .collect()
}

/// The linear-interpolation percentile `p` (0–100) of sorted values.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = p / 100.0 * (sorted.len() - 1) as f64;
    let (i, w) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + w * (sorted[j] - sorted[i])
}

/// The study's own options.
fn check_options(opts: &Options, source: &Source) -> Result<(), UncertaintyError> {
    if opts.samples == 0 {
        return Err(UncertaintyError::Options(format!(
            "{}: give the number of derivative sets to draw, e.g. 1000",
            crate::core::text::option_is("samples", 0)
        )));
    }
    if let Source::Covariance {
        assume_se: Some(f), ..
    } = source
    {
        if !(f.is_finite() && *f > 0.0) {
            return Err(UncertaintyError::Options(format!(
                "{}: {ASSUME_SE_FIX}",
                crate::core::text::option_is("assume_se", crate::core::text::num(*f))
            )));
        }
    }
    Ok(())
}

/// Runs a study of `files` (added up) for one maneuver. `progress(done, total)` is
/// called as samples finish.
pub fn study(
    files: &[CoefficientFile],
    maneuver: &Maneuver,
    run_opts: &RunOptions,
    source: &Source,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Study, UncertaintyError> {
    check_options(opts, source)?;
    let merged = merge(files)?;
    let distribution = match source {
        Source::Covariance {
            assume_se,
            nearest_psd,
        } => Distribution::of(&merged, *assume_se, *nearest_psd)?,
        // The linearization (variance split) uses the identification's covariance.
        Source::Bootstrap { .. } => Distribution::of(&merged, None, true)?,
    };
    let model = ShipModel::from_file(&merged)?;
    let nominal = simulate(&model, maneuver, run_opts)?;
    if let Some(d) = &nominal.validity.diverged {
        return Err(UncertaintyError::NominalDiverged(d.message.clone()));
    }
    let nominal_measures = output::measure(&model, maneuver, run_opts, &nominal);
    let nominal_values = measures_of(&nominal_measures);
    let keys: Vec<String> = nominal_values.iter().map(|(k, _)| k.clone()).collect();
    let end = nominal.states.last().map_or(0.0, |s| s.t);
    let nb = opts.band_points.max(2);
    let band_t: Vec<f64> = (0..nb).map(|i| end * i as f64 / (nb - 1) as f64).collect();
    let nominal_outside = !nominal.validity.envelope.is_empty();
    let keep_outside = opts.keep_outside || nominal_outside;
    let job = Job {
        source,
        files,
        distribution: &distribution,
        seed: opts.seed,
        run: (maneuver, run_opts),
        keys: &keys,
        band_t: &band_t,
        keep_outside,
    };
    let mut samples: Vec<Sample> =
        crate::core::parallel::map(opts.samples, opts.threads, &|i| job.sample(i), progress);
    let count = |s: SampleStatus| samples.iter().filter(|x| x.status == s).count();
    let (diverged, failed) = (count(SampleStatus::Diverged), count(SampleStatus::Failed));
    let (outside, kept) = (
        count(SampleStatus::Outside),
        count(SampleStatus::OutsideKept),
    );
    if samples.iter().all(|s| !s.status.used()) {
        return Err(UncertaintyError::NoUsableSample {
            samples: opts.samples,
            diverged,
            outside,
            failed,
        });
    }
    let mut warnings =
        exclusion_warnings(&nominal, opts.samples, [kept, outside, diverged, failed]);
    let variance = if opts.decompose {
        decompose(
            &distribution,
            maneuver,
            run_opts,
            &keys,
            opts,
            &mut warnings,
        )
    } else {
        Vec::new()
    };
    let stats = stats_by_key(&samples, &nominal_values, &variance);
    let band = bands(&samples, &band_t);
    for s in samples.iter_mut() {
        s.band = Vec::new();
    }
    Ok(Study {
        distribution,
        nominal,
        nominal_measures,
        keys,
        samples,
        stats,
        variance: variance.into_iter().map(|(k, (v, _))| (k, v)).collect(),
        band,
        warnings,
        options: opts.clone(),
        method: match source {
            Source::Covariance { .. } => "covariance",
            Source::Bootstrap { .. } => "bootstrap",
        },
    })
}

/// What one sample needs.
struct Job<'a> {
    source: &'a Source<'a>,
    files: &'a [CoefficientFile],
    distribution: &'a Distribution,
    seed: u64,
    run: (&'a Maneuver, &'a RunOptions),
    keys: &'a [String],
    band_t: &'a [f64],
    keep_outside: bool,
}

impl Job<'_> {
    /// Sample `i`: its derivative set (drawn, or identified from resampled records),
    /// simulated and measured.
    fn sample(&self, i: usize) -> Sample {
        let drawn = match self.source {
            Source::Covariance { .. } => {
                let values = self.distribution.draw(self.seed, i);
                Some((self.distribution.with_values(&values), values))
            }
            Source::Bootstrap { .. } => replicate(self.source, self.files, self.seed, i).map(|f| {
                let values = self.distribution.values_of(&f);
                (f, values)
            }),
        };
        let Some((file, values)) = drawn else {
            return Sample {
                index: i,
                status: SampleStatus::Failed,
                measures: vec![None; self.keys.len()],
                values: Vec::new(),
                band: Vec::new(),
            };
        };
        let (mut status, measures, band) =
            run_one(&file, self.run.0, self.run.1, self.keys, self.band_t);
        if status == SampleStatus::Outside && self.keep_outside {
            status = SampleStatus::OutsideKept;
        }
        let band = if status.used() { band } else { Vec::new() };
        Sample {
            index: i,
            status,
            measures,
            values,
            band,
        }
    }
}

/// What the excluded and kept samples mean, for people: `counts` are the samples
/// outside the tested motion and kept, outside and excluded, diverged, failed.
fn exclusion_warnings(nominal: &Run, samples: usize, counts: [usize; 4]) -> Vec<String> {
    let [kept, outside, diverged, failed] = counts;
    let nominal_outside = !nominal.validity.envelope.is_empty();
    let mut warnings = Vec::new();
    let pct = |k: usize| crate::core::text::num_sig(100.0 * k as f64 / samples as f64, 3);
    if nominal_outside {
        warnings.push(format!(
            "the nominal run itself leaves the tested motion ({}): every statistic is an extrapolation of the identified derivatives beyond the tests; the {kept} samples ({} %) outside it are kept",
            nominal.validity.messages().first().cloned().unwrap_or_default(),
            pct(kept)
        ));
    } else if kept > 0 {
        warnings.push(format!(
            "{kept} samples ({} %) leave the tested motion and are kept (⟨keep_outside=True⟩)",
            pct(kept)
        ));
    }
    if outside > 0 {
        warnings.push(format!(
            "{outside} samples ({} %) leave the tested motion and are excluded",
            pct(outside)
        ));
    }
    if diverged > 0 {
        warnings.push(format!(
            "{diverged} samples ({} %) diverged and are excluded: the statistics are those of the drawn models that can do the maneuver, and a large share means the data do not determine whether the ship can",
            pct(diverged)
        ));
    }
    if failed > 0 {
        warnings.push(format!(
            "{failed} samples ({} %) could not be simulated (no straight-course trim, a singular mass matrix, or a drawn MMG parameter outside its physical range) and are excluded",
            pct(failed)
        ));
    }
    if let Some(l) = nominal
        .validity
        .low_speed
        .as_ref()
        .filter(|l| l.share_low_speed + l.share_handover > 0.0)
    {
        warnings.push(format!(
            "the low-speed hull carries {} % of the nominal run alone and {} % in the handover: its drag coefficient and resistance are the file's, not drawn, so the bands leave their uncertainty out (where it carries the run alone, the bands are those of the added masses only)",
            crate::core::text::fixed(l.share_low_speed * 100.0, 0),
            crate::core::text::fixed(l.share_handover * 100.0, 0)
        ));
    }
    warnings
}

/// Each measure's statistics over the used samples, beside its nominal value and (where
/// the variance was split) its first-order standard deviation.
fn stats_by_key(
    samples: &[Sample],
    nominal_values: &[(String, f64)],
    variance: &[(String, (Vec<VarianceShare>, f64))],
) -> Vec<(String, MeasureStats)> {
    nominal_values
        .iter()
        .enumerate()
        .map(|(k, (key, nominal))| {
            let linear = variance
                .iter()
                .find(|(n, _)| n == key)
                .map(|(_, (_, s))| *s);
            (key.clone(), stats_of(samples, k, *nominal, linear))
        })
        .collect()
}

fn stats_of(samples: &[Sample], k: usize, nominal: f64, linear_std: Option<f64>) -> MeasureStats {
    let used: Vec<&Sample> = samples.iter().filter(|s| s.status.used()).collect();
    let mut v: Vec<f64> = used.iter().filter_map(|s| s.measures[k]).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let mean = if n > 0 {
        v.iter().sum::<f64>() / n as f64
    } else {
        f64::NAN
    };
    let std = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    MeasureStats {
        nominal,
        mean,
        std,
        p2_5: percentile(&v, 2.5),
        p50: percentile(&v, 50.0),
        p97_5: percentile(&v, 97.5),
        count: n,
        missing: used.len() - n,
        linear_std,
    }
}

/// Pointwise percentiles of the used samples' band states, and the position's mean
/// and covariance.
fn bands(samples: &[Sample], band_t: &[f64]) -> Band {
    let used: Vec<&Sample> = samples.iter().filter(|s| s.status.used()).collect();
    let mut b = Band {
        t: Vec::new(),
        lower: vec![Vec::new(); 6],
        median: vec![Vec::new(); 6],
        upper: vec![Vec::new(); 6],
        position: Vec::new(),
    };
    for (i, &t) in band_t.iter().enumerate() {
        let at: Vec<&[f64; 7]> = used.iter().filter_map(|s| s.band.get(i)).collect();
        if at.is_empty() {
            continue;
        }
        b.t.push(t);
        for v in 0..6 {
            let mut xs: Vec<f64> = at.iter().map(|s| s[v + 1]).collect();
            xs.sort_by(f64::total_cmp);
            b.lower[v].push(percentile(&xs, 2.5));
            b.median[v].push(percentile(&xs, 50.0));
            b.upper[v].push(percentile(&xs, 97.5));
        }
        let n = at.len() as f64;
        let mx = at.iter().map(|s| s[1]).sum::<f64>() / n;
        let my = at.iter().map(|s| s[2]).sum::<f64>() / n;
        let d = (n - 1.0).max(1.0);
        let cxx = at.iter().map(|s| (s[1] - mx).powi(2)).sum::<f64>() / d;
        let cyy = at.iter().map(|s| (s[2] - my).powi(2)).sum::<f64>() / d;
        let cxy = at.iter().map(|s| (s[1] - mx) * (s[2] - my)).sum::<f64>() / d;
        b.position.push([mx, my, cxx, cxy, cyy]);
    }
    b
}
