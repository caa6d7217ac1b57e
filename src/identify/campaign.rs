//! A whole campaign: read and fit in parallel, group, solve, couple the speeds, check.

use crate::ingest::{self, Campaign};

use super::*;
#[allow(unused_imports)]
use super::{checks::*, fit::*, groups::*, speeds::*, srm::*};

/// Reads, fits and identifies a whole campaign; strict: any error fails the whole.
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
        } else {
            format!(
                "--periods {}: analyse 1 to {} whole periods",
                opts.periods.unwrap_or(0),
                crate::ingest::MAX_PERIODS
            )
        }));
        return IdentifyOutcome {
            report: IdentifyReport {
                groups: Vec::new(),
                runs: Vec::new(),
                warnings,
                reconstruction: Vec::new(),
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
    let results = crate::parallel::map(total, 0, &job, progress);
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
    let groups = build_groups(&fits, &failed, &mut errors);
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
    IdentifyOutcome {
        report: IdentifyReport {
            groups: results,
            runs: fits,
            warnings,
            reconstruction,
        },
        errors,
    }
}
