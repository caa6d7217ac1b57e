//! Maneuver uncertainty: the identification's uncertainty carried into the maneuver.
//!
//! Derivative sets are drawn from the multivariate normal N(θ̂, Σ) of the model's joint
//! covariance (spec §3 `covariance`, see [`crate::coefficients::Covariance`]), each is
//! simulated, and the maneuver's measures (the keys of `metrics.json`) are summarized:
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
//! use pmm::uncertainty::Distribution;
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//! let hull = CoefficientFile::read(&root.join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
//! // The thesis's set has no standard errors; assume 5 % of each value, independent.
//! let d = Distribution::of(&hull, Some(0.05), false).unwrap();
//! assert_eq!(d.names.len(), hull.derivatives.len());
//! let draw = d.draw(7, 0);
//! assert_eq!(draw, d.draw(7, 0));
//! ```

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution as _, StandardNormal};
use serde::Serialize;

use crate::coefficients::{merge, CoefficientFile, MergeError};
use crate::simulate::{output, simulate, Maneuver, Run, RunOptions, ShipModel, SimError};
use crate::terms::Term;

mod report;
pub use report::*;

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
    #[error("the model carries no covariance and no standard error (se), so there is nothing to sample; fix: use coefficient files written by `pmm identify` (they carry the covariance), or assume a relative standard error with --assume-se (e.g. 0.05)")]
    NothingToSample,
    /// The covariance is not positive semi-definite.
    #[error("the covariance is not positive semi-definite: its smallest eigenvalue is {smallest} (largest {largest}); fix: correct the file's covariance, or run with --nearest-psd to use the nearest positive semi-definite matrix (negative eigenvalues set to zero)")]
    NotPositiveSemiDefinite {
        /// Smallest eigenvalue.
        smallest: String,
        /// Largest eigenvalue.
        largest: String,
    },
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// The nominal run diverged: nothing to compare the samples with.
    #[error("the nominal run diverged ({0}): its measures are not valid, so neither are their bands; fix: simulate a maneuver the model can do (see `pmm simulate`)")]
    NominalDiverged(String),
    /// Every sample was excluded.
    #[error("no sample is usable: {diverged} diverged, {outside} left the tested motion, {failed} could not be simulated, of {samples}; fix: check the covariance (a huge one draws models that cannot turn), or keep the samples outside the tested motion with --keep-outside")]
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

/// The distribution derivative sets are drawn from: N(mean, F Fᵀ) over `names`.
#[derive(Debug, Clone)]
pub struct Distribution {
    /// The merged model the draws replace derivatives of.
    pub model: CoefficientFile,
    /// Sampled derivatives (canonical names).
    pub names: Vec<String>,
    /// Their nominal values (nondimensional).
    pub mean: Vec<f64>,
    /// The covariance over `names`.
    pub covariance: DMatrix<f64>,
    /// F with F Fᵀ = covariance (V √Λ of its eigendecomposition).
    factor: DMatrix<f64>,
    /// For each derivative of `model` (in its order), its index in `names`.
    slots: Vec<Option<usize>>,
    /// What was assumed or corrected, for people.
    pub notes: Vec<String>,
}

impl Distribution {
    /// The distribution of a (merged) model's derivatives: its joint covariance where it
    /// has one, its `se` (independent) for derivatives it covers only that way, and with
    /// `assume_se = Some(f)` a relative standard error f·|nd| (independent) for the
    /// derivatives that have neither; the others are held at their values. With
    /// `nearest_psd`, a covariance that is not positive semi-definite is replaced by the
    /// nearest one (negative eigenvalues set to zero) and a note says so.
    pub fn of(
        model: &CoefficientFile,
        assume_se: Option<f64>,
        nearest_psd: bool,
    ) -> Result<Self, UncertaintyError> {
        if let Some(f) = assume_se.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return Err(UncertaintyError::Options(format!(
                "--assume-se {}: give a positive fraction, e.g. 0.05 for 5 %",
                crate::text::num(f)
            )));
        }
        let mut notes = Vec::new();
        let (mut names, mut blocks): (Vec<String>, Vec<Vec<f64>>) = match &model.covariance {
            Some(c) => (
                c.names.iter().map(|n| canonical(n)).collect(),
                c.matrix.clone(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let mut from_se = Vec::new();
        let mut assumed = Vec::new();
        let mut fixed = Vec::new();
        for (name, d) in &model.derivatives {
            let n = canonical(name);
            if names.contains(&n) {
                continue;
            }
            let var = match (d.se, assume_se) {
                (Some(se), _) => {
                    from_se.push(n.clone());
                    se * se
                }
                (None, Some(f)) => {
                    assumed.push(n.clone());
                    (f * d.nd).powi(2)
                }
                (None, None) => {
                    fixed.push(n.clone());
                    continue;
                }
            };
            for row in blocks.iter_mut() {
                row.push(0.0);
            }
            let mut row = vec![0.0; names.len() + 1];
            row[names.len()] = var;
            blocks.push(row);
            names.push(n);
        }
        if names.is_empty() {
            return Err(UncertaintyError::NothingToSample);
        }
        if model.covariance.is_none() && !from_se.is_empty() {
            notes.push(format!(
                "the model has no joint covariance: {} derivatives are drawn independently from their se",
                from_se.len()
            ));
        } else if !from_se.is_empty() {
            notes.push(format!(
                "{} derivatives outside the covariance are drawn independently from their se: {}",
                from_se.len(),
                from_se.join(", ")
            ));
        }
        if let Some(f) = assume_se.filter(|_| !assumed.is_empty()) {
            notes.push(format!(
                "assumed: a standard error of {} % of the value, independent, for the {} derivatives without one",
                crate::text::num_sig(100.0 * f, 3),
                assumed.len()
            ));
        }
        if !fixed.is_empty() {
            notes.push(format!(
                "held at their values (no se; --assume-se samples them): {}",
                fixed.join(", ")
            ));
        }
        let mean: Vec<f64> = names
            .iter()
            .map(|n| nominal(model, n).unwrap_or(0.0))
            .collect();
        let n = names.len();
        let covariance = DMatrix::from_fn(n, n, |i, j| 0.5 * (blocks[i][j] + blocks[j][i]));
        let factor = psd_factor(&covariance, nearest_psd, &mut notes)?;
        let slots = model
            .derivatives
            .keys()
            .map(|n| {
                let c = canonical(n);
                names.iter().position(|x| *x == c)
            })
            .collect();
        Ok(Distribution {
            slots,
            model: model.clone(),
            names,
            mean,
            covariance,
            factor,
            notes,
        })
    }

    /// Draw `index` of the stream `seed`: θ̂ + F z, z standard normal.
    pub fn draw(&self, seed: u64, index: usize) -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(stream_seed(seed, index as u64));
        let z = DVector::from_fn(self.names.len(), |_, _| StandardNormal.sample(&mut rng));
        let x = &self.factor * z;
        self.mean.iter().zip(x.iter()).map(|(m, d)| m + d).collect()
    }

    /// The model with the sampled derivatives set to `values` (nd, and si where the
    /// file gives one).
    pub fn with_values(&self, values: &[f64]) -> CoefficientFile {
        let mut f = self.model.clone();
        f.covariance = None;
        let (rho, lpp, u0) = (f.ship.rho, f.ship.lpp, f.reference_speed);
        for ((name, d), slot) in f.derivatives.iter_mut().zip(&self.slots) {
            if let Some(k) = *slot {
                d.nd = values[k];
                if d.si.is_some() {
                    d.si = name
                        .parse::<Term>()
                        .ok()
                        .map(|t| values[k] * t.prime_scale(rho, lpp, u0));
                }
            }
        }
        f
    }

    /// Standard deviations of the sampled derivatives.
    pub fn std(&self) -> Vec<f64> {
        (0..self.names.len())
            .map(|i| self.covariance[(i, i)].max(0.0).sqrt())
            .collect()
    }
}

fn canonical(name: &str) -> String {
    name.parse::<Term>()
        .map(|t| t.name())
        .unwrap_or_else(|_| name.to_string())
}

fn nominal(model: &CoefficientFile, canonical_name: &str) -> Option<f64> {
    model
        .derivatives
        .iter()
        .find(|(n, _)| canonical(n) == canonical_name)
        .map(|(_, d)| d.nd)
}

/// SplitMix64 of (seed, index): independent streams for the samples.
fn stream_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// F = V √Λ with Λ the eigenvalues of `c`: negative ones beyond rounding are an error
/// (or, with `nearest`, set to zero with a note).
fn psd_factor(
    c: &DMatrix<f64>,
    nearest: bool,
    notes: &mut Vec<String>,
) -> Result<DMatrix<f64>, UncertaintyError> {
    // Eigen-decompose the correlation-scaled matrix (entries of very different sizes).
    let n = c.nrows();
    let sd: Vec<f64> = (0..n).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
    let scale = |i: usize| if sd[i] > 0.0 { sd[i] } else { 1.0 };
    let r = DMatrix::from_fn(n, n, |i, j| c[(i, j)] / (scale(i) * scale(j)));
    let eig = r.symmetric_eigen();
    let largest = eig.eigenvalues.max().max(0.0);
    let smallest = eig.eigenvalues.min();
    let tol = 1e-10 * largest.max(1.0);
    if smallest < -tol {
        if !nearest {
            return Err(UncertaintyError::NotPositiveSemiDefinite {
                smallest: crate::text::num_sig(smallest, 3),
                largest: crate::text::num_sig(largest, 3),
            });
        }
        notes.push(format!(
            "the covariance was not positive semi-definite (smallest eigenvalue of the correlation matrix {}): the nearest positive semi-definite matrix is used (--nearest-psd)",
            crate::text::num_sig(smallest, 3)
        ));
    }
    let mut f = eig.eigenvectors.clone();
    for k in 0..n {
        let l = eig.eigenvalues[k].max(0.0).sqrt();
        f.column_mut(k).scale_mut(l);
    }
    for i in 0..n {
        f.row_mut(i).scale_mut(scale(i));
    }
    Ok(f)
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
}

/// The numeric measures of a run, keyed as in metrics.json.
fn measures_of(m: &output::Measures) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let mut add = |v: serde_json::Value| {
        if let serde_json::Value::Object(o) = v {
            for (k, v) in o {
                if let Some(x) = v.as_f64().filter(|x| x.is_finite()) {
                    out.push((k, x));
                }
            }
        }
    };
    if let Some(t) = &m.turning {
        add(serde_json::to_value(t).unwrap_or_default());
    }
    if let Some(z) = &m.zigzag {
        add(serde_json::to_value(z).unwrap_or_default());
    }
    out
}

/// Simulates one model: (status, measures, band states).
fn run_one(
    file: &CoefficientFile,
    maneuver: &Maneuver,
    opts: &RunOptions,
    keys: &[String],
    band_t: &[f64],
) -> (SampleStatus, Vec<Option<f64>>, Vec<[f64; 7]>, bool) {
    let none = || vec![None; keys.len()];
    let Ok(model) = ShipModel::from_file(file) else {
        return (SampleStatus::Failed, none(), Vec::new(), false);
    };
    let Ok(run) = simulate(&model, maneuver, opts) else {
        return (SampleStatus::Failed, none(), Vec::new(), false);
    };
    if !run.validity.is_valid() {
        return (SampleStatus::Diverged, none(), Vec::new(), false);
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
    (status, values, band_states(&run, band_t), outside)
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

/// Runs a study of `files` (added up) for one maneuver. `progress(done, total)` is
/// called as samples finish.
pub fn study(
    files: &[CoefficientFile],
    maneuver: &Maneuver,
    run_opts: &RunOptions,
    dist_opts: (Option<f64>, bool),
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Study, UncertaintyError> {
    if opts.samples == 0 {
        return Err(UncertaintyError::Options(
            "--samples 0: give the number of derivative sets to draw, e.g. 1000".into(),
        ));
    }
    let merged = merge(files)?;
    let distribution = Distribution::of(&merged, dist_opts.0, dist_opts.1)?;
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
    let mut samples: Vec<Sample> = crate::parallel::map(
        opts.samples,
        opts.threads,
        &|i| {
            let values = distribution.draw(opts.seed, i);
            let file = distribution.with_values(&values);
            let (mut status, measures, band, _) =
                run_one(&file, maneuver, run_opts, &keys, &band_t);
            if status == SampleStatus::Outside && keep_outside {
                status = SampleStatus::OutsideKept;
            }
            let band = if status.used() { band } else { Vec::new() };
            Sample {
                index: i,
                status,
                measures,
                band,
            }
        },
        progress,
    );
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
    let mut warnings = Vec::new();
    let pct = |k: usize| crate::text::num_sig(100.0 * k as f64 / opts.samples as f64, 3);
    if nominal_outside {
        warnings.push(format!(
            "the nominal run itself leaves the tested motion ({}): every statistic is an extrapolation of the identified derivatives beyond the tests; the {kept} samples ({} %) outside it are kept",
            nominal.validity.messages().first().cloned().unwrap_or_default(),
            pct(kept)
        ));
    } else if kept > 0 {
        warnings.push(format!(
            "{kept} samples ({} %) leave the tested motion and are kept (--keep-outside)",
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
            "{failed} samples ({} %) could not be simulated (no straight-course trim or a singular mass matrix) and are excluded",
            pct(failed)
        ));
    }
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
    let stats = keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let linear = variance
                .iter()
                .find(|(n, _)| n == key)
                .map(|(_, (_, s))| *s);
            (
                key.clone(),
                stats_of(&samples, k, nominal_values[k].1, linear),
            )
        })
        .collect();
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
    })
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

/// Per key: (shares largest first, first-order std).
type Decomposition = Vec<(String, (Vec<VarianceShare>, f64))>;

/// The first-order variance of every measure split by derivative: g by central
/// differences of ± one standard deviation of each sampled derivative.
fn decompose(
    d: &Distribution,
    maneuver: &Maneuver,
    run_opts: &RunOptions,
    keys: &[String],
    opts: &Options,
    warnings: &mut Vec<String>,
) -> Decomposition {
    let sd = d.std();
    let n = d.names.len();
    let runs: Vec<Vec<Option<f64>>> = crate::parallel::map(
        2 * n,
        opts.threads,
        &|i| {
            let (j, sign) = (i / 2, if i % 2 == 0 { 1.0 } else { -1.0 });
            if sd[j] == 0.0 {
                return vec![None; keys.len()];
            }
            let mut values = d.mean.clone();
            values[j] += sign * sd[j];
            let (status, m, _, _) = run_one(&d.with_values(&values), maneuver, run_opts, keys, &[]);
            if status == SampleStatus::Diverged || status == SampleStatus::Failed {
                vec![None; keys.len()]
            } else {
                m
            }
        },
        &|_, _| {},
    );
    let mut skipped = Vec::new();
    let mut out = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        let g: Vec<f64> = (0..n)
            .map(|j| match (runs[2 * j][k], runs[2 * j + 1][k]) {
                (Some(p), Some(m)) if sd[j] > 0.0 => (p - m) / (2.0 * sd[j]),
                _ => {
                    if sd[j] > 0.0 && !skipped.contains(&d.names[j]) {
                        skipped.push(d.names[j].clone());
                    }
                    0.0
                }
            })
            .collect();
        let gv = DVector::from_vec(g.clone());
        let sg = &d.covariance * &gv;
        let total = gv.dot(&sg);
        let mut shares: Vec<VarianceShare> = (0..n)
            .map(|j| VarianceShare {
                name: d.names[j].clone(),
                sensitivity: g[j],
                share: if total > 0.0 {
                    g[j] * sg[j] / total
                } else {
                    0.0
                },
                alone: if total > 0.0 {
                    g[j] * g[j] * d.covariance[(j, j)] / total
                } else {
                    0.0
                },
            })
            .collect();
        shares.sort_by(|a, b| b.share.total_cmp(&a.share).then(a.name.cmp(&b.name)));
        out.push((key.clone(), (shares, total.max(0.0).sqrt())));
    }
    if !skipped.is_empty() {
        warnings.push(format!(
            "the variance split leaves out {} (a ± one-se change stops the run or loses the measure): {}",
            if skipped.len() == 1 { "one derivative" } else { "some derivatives" },
            skipped.join(", ")
        ));
    }
    out
}
