//! A whole campaign: read and fit in parallel, group, solve, couple the speeds, check.

use crate::identify::checks::{consistency_warnings, reconstruct};
use crate::identify::fit::{fit_run, run_warnings};
use crate::identify::groups::{build_groups, identify_group};
use crate::identify::report::IdentifyError;
use crate::identify::report::IdentifyOptions;
use crate::identify::report::IdentifyOutcome;
use crate::identify::report::IdentifyReport;
use crate::identify::report::Warning;
use crate::identify::run_fit::RunFit;
use crate::identify::speeds::couple_speeds;
use crate::ingest::{self, Campaign};

/// Reads, fits and identifies a whole campaign; strict: any error fails the whole.
///
/// # Errors
/// Every run that cannot be fitted or identified, each an [`IdentifyError`] (the good runs are still fitted: see [`identify_campaign_with`] for the partial result).
pub fn identify_campaign(
    campaign: &Campaign,
    opts: &IdentifyOptions,
) -> Result<IdentifyReport, Vec<IdentifyError>> {
    let out = identify_campaign_with(campaign, opts, &|_, _| {});
    if out.errors.is_empty() {
        Ok(out.report)
    } else {
        Err(out.errors)
    }
}

/// Reads, fits and identifies a campaign, keeping going past bad runs. Runs are read
/// and fitted in parallel (one record in memory per thread); `progress(done, total)` is
/// called as each run finishes. Results are in manifest order whatever the threads.
pub fn identify_campaign_with(
    campaign: &Campaign,
    opts: &IdentifyOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> IdentifyOutcome {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let periods_ok = opts
        .periods
        .is_none_or(|p| (1..=crate::ingest::MAX_PERIODS as usize).contains(&p));
    if !(3..=8).contains(&opts.order) || !periods_ok {
        errors.push(IdentifyError::Options(if periods_ok {
            format!(
                "Fourier order {} is outside 3 to 8 (the method needs harmonics up to 3)",
                opts.order
            )
            .into()
        } else {
            format!(
                "{}: analyse 1 to {} whole periods",
                crate::core::text::option_is("periods", opts.periods.unwrap_or(0)),
                crate::ingest::MAX_PERIODS
            )
            .into()
        }));
        return IdentifyOutcome {
            report: IdentifyReport {
                groups: Vec::new(),
                runs: Vec::new(),
                warnings,
                reconstruction: Vec::new(),
                statics: Vec::new(),
                mmg: Vec::new(),
            },
            errors,
        };
    }
    let total = campaign.runs.len();
    // One record in memory per thread: each job reads, fits and drops its record.
    let job = |i: usize| {
        let spec = &campaign.runs[i];
        ingest::read_record(spec)
            .map_err(IdentifyError::from)
            .and_then(|rec| {
                let fit = fit_run(spec, &rec, opts)?;
                let mut w = Vec::new();
                run_warnings(&fit, &rec, campaign.ship.lpp, opts, &mut w);
                Ok((fit, w))
            })
    };
    let results = crate::core::parallel::map(total, 0, &job, progress);
    let mut fits = Vec::new();
    let mut failed = Vec::new();
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok((fit, mut w)) => {
                warnings.append(&mut w);
                fits.push(fit);
            }
            Err(e) => {
                failed.push(campaign.runs[i].id.clone());
                errors.push(e);
            }
        }
    }
    identify_fitted(campaign, opts, fits, &failed, errors, warnings)
}

/// Identifies a campaign from runs already fitted (the records read and fitted, or
/// resampled as [`bootstrap_fits`] does): groups, solves, couples the speeds, checks.
/// `failed` names runs that could not be fitted, `errors` and `warnings` are those so far.
pub fn identify_fitted(
    campaign: &Campaign,
    opts: &IdentifyOptions,
    fits: Vec<RunFit>,
    failed: &[String],
    mut errors: Vec<IdentifyError>,
    mut warnings: Vec<Warning>,
) -> IdentifyOutcome {
    let groups = build_groups(&fits, failed, &mut errors);
    let mut results = Vec::new();
    let mut reconstruction = Vec::new();
    for g in &groups {
        match identify_group(
            g,
            campaign.ship.lpp,
            campaign.ship.rho,
            &opts.thresholds,
            &mut warnings,
        ) {
            Ok(r) => {
                reconstruction.extend(reconstruct(g, &r));
                results.push(r);
            }
            Err(e) => errors.push(e),
        }
    }
    couple_speeds(&mut results, campaign, &mut warnings);
    results.retain(|g| {
        let bad: Vec<String> = g
            .derivatives
            .iter()
            .enumerate()
            .filter(|(i, d)| {
                let row_ok = g
                    .covariance
                    .get(*i)
                    .is_some_and(|row| row.iter().all(|x| x.is_finite()));
                !(d.nd.is_finite() && d.si.is_finite() && d.se.is_finite() && row_ok)
            })
            .map(|(_, d)| d.term.name())
            .collect();
        if bad.is_empty() {
            return true;
        }
        errors.push(IdentifyError::NonFinite {
            config: g.config.clone(),
            speed: g.speed,
            runs: g.runs.join(", "),
            names: bad.join(", "),
        });
        false
    });
    consistency_warnings(&fits, &reconstruction, &results, &mut warnings);
    crate::identify::slips::slip_warnings(
        &fits,
        campaign.ship.lpp,
        campaign.ship.rho,
        opts,
        &mut warnings,
    );
    let statics = crate::identify::statics::identify_statics(campaign, &mut warnings, &mut errors);
    let mmg = identify_mmg_models(campaign, &statics, &fits, &mut errors);
    IdentifyOutcome {
        report: IdentifyReport {
            groups: results,
            runs: fits,
            warnings,
            reconstruction,
            statics,
            mmg,
        },
        errors,
    }
}

/// One residual-bootstrap replicate of fitted runs: each channel's record over the
/// analysed window is rebuilt as the fitted series plus the fit's residuals resampled
/// with replacement, and fitted again with the same basis. With `block` = 1 the
/// residuals are drawn one by one (the classic residual bootstrap, white residuals as
/// the covariance assumes); a longer block draws them in circular runs of that many
/// samples, which keeps a short correlation (ripple) but whose variance estimate scatters
/// more on short records (one period of 200 samples: ±30 % with blocks of 6). The three
/// channels share the draws, so their residuals stay paired. Replicate `index` of stream
/// `seed` is the same on every call.
///
/// # Errors
/// [`IdentifyError::Fit`] when a resampled record cannot be fitted again (its window
/// too short for the series).
pub fn bootstrap_fits(
    fits: &[RunFit],
    seed: u64,
    index: u64,
    block: usize,
) -> Result<Vec<RunFit>, IdentifyError> {
    use rand::{Rng, SeedableRng};
    fits.iter()
        .enumerate()
        .map(|(ri, f)| {
            let m = &f.spec.motion;
            let order = f.fits[0].series.order();
            let fit_err = |source| IdentifyError::Fit {
                run: f.spec.id.clone(),
                file: f.spec.file.clone(),
                channel: 't',
                source,
            };
            let basis =
                crate::core::fourier::Basis::new(&f.window_time, m.omega, m.phase_time, order)
                    .map_err(fit_err)?;
            let n = f.window_time.len();
            let block = block.clamp(1, n.max(1));
            let mut rng = rand::rngs::StdRng::seed_from_u64(
                seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ (ri as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
            );
            // One set of block starts for the three channels: their residuals stay paired.
            let mut starts = Vec::with_capacity(n / block + 1);
            while starts.len() * block < n {
                starts.push(rng.random_range(0..n));
            }
            let resampled: Vec<Vec<f64>> = (0..3)
                .map(|c| {
                    let series = &f.fits[c].series;
                    let y = &f.window_values[c];
                    let fitted: Vec<f64> = f.window_time.iter().map(|&t| series.eval(t)).collect();
                    (0..n)
                        .map(|i| {
                            let j = (starts[i / block] + i % block) % n;
                            fitted[i] + (y[j] - fitted[j])
                        })
                        .collect()
                })
                .collect();
            let ys: Vec<&[f64]> = resampled.iter().map(|v| v.as_slice()).collect();
            let new = basis
                .fit_channels(0..n, &ys, m.omega, m.phase_time)
                .map_err(fit_err)?;
            let mut out = f.clone();
            out.fits = new.try_into().expect("three channels");
            out.window_values = resampled.try_into().expect("three channels");
            Ok(out)
        })
        .collect()
}

/// The MMG model of every configuration with static runs, where `static_table.mmg` asks
/// for one ([`crate::identify::mmg`]), with the configuration's PMM runs where it has them.
fn identify_mmg_models(
    campaign: &Campaign,
    statics: &[crate::identify::report::StaticFit],
    fits: &[RunFit],
    errors: &mut Vec<IdentifyError>,
) -> Vec<crate::identify::mmg::MmgFit> {
    let Some(tests) = &campaign.static_options.mmg else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for fit in statics {
        let runs: Vec<&crate::ingest::StaticRun> = campaign
            .static_runs
            .iter()
            .filter(|r| r.config == fit.config)
            .collect();
        let pmm: Vec<&RunFit> = fits
            .iter()
            .filter(|f| f.spec.config == fit.config)
            .collect();
        match crate::identify::mmg::identify_mmg(
            &fit.config,
            &runs,
            &pmm,
            tests,
            &campaign.ship,
            campaign.reference_speed,
            fit.validity,
        ) {
            Ok(m) => out.push(m),
            Err(e) => errors.push(e.into()),
        }
    }
    out
}
