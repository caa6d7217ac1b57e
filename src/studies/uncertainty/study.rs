//! The maneuver uncertainty study: its options, its sample job and its statistics.

use crate::studies::uncertainty::distribution::Distribution;
use crate::studies::uncertainty::error::UncertaintyError;
use crate::studies::uncertainty::error::ASSUME_SE_FIX;
use crate::studies::uncertainty::sample::measures_of;
use crate::studies::uncertainty::sample::run_one;
use crate::studies::uncertainty::types::replicate;
use crate::studies::uncertainty::types::Band;
use crate::studies::uncertainty::types::MeasureStats;
use crate::studies::uncertainty::types::Options;
use crate::studies::uncertainty::types::Sample;
use crate::studies::uncertainty::types::SampleStatus;
use crate::studies::uncertainty::types::Source;
use crate::studies::uncertainty::types::Study;
use crate::studies::uncertainty::types::VarianceShare;

use crate::coefficients::{merge, CoefficientFile};
use crate::simulate::{output, simulate, Maneuver, Run, RunOptions, ShipModel};

use crate::studies::uncertainty::variance::decompose;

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
pub(in crate::studies::uncertainty) fn check_options(
    opts: &Options,
    source: &Source,
) -> Result<(), UncertaintyError> {
    if opts.samples == 0 {
        return Err(UncertaintyError::Options(
            format!(
                "{}: give the number of derivative sets to draw, e.g. 1000",
                crate::core::text::option_is("samples", 0)
            )
            .into(),
        ));
    }
    if let Source::Covariance {
        assume_se: Some(f), ..
    } = source
    {
        if !(f.is_finite() && *f > 0.0) {
            return Err(UncertaintyError::Options(
                format!(
                    "{}: {ASSUME_SE_FIX}",
                    crate::core::text::option_is("assume_se", crate::core::text::num(*f))
                )
                .into(),
            ));
        }
    }
    Ok(())
}

/// Runs a study of `files` (added up) for one maneuver. `progress(done, total)` is
/// called as samples finish.
///
/// # Errors
/// [`UncertaintyError`] for options out of range, files that do not merge, a model that cannot be simulated, a nominal run that diverges, nothing to sample, or no usable sample.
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
pub(in crate::studies::uncertainty) struct Job<'a> {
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
pub(in crate::studies::uncertainty) fn exclusion_warnings(
    nominal: &Run,
    samples: usize,
    counts: [usize; 4],
) -> Vec<String> {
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
pub(in crate::studies::uncertainty) fn stats_by_key(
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

pub(in crate::studies::uncertainty) fn stats_of(
    samples: &[Sample],
    k: usize,
    nominal: f64,
    linear_std: Option<f64>,
) -> MeasureStats {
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
pub(in crate::studies::uncertainty) fn bands(samples: &[Sample], band_t: &[f64]) -> Band {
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
