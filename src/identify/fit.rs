//! The Fourier stage of a run: the fit over the last whole periods, the convergence
//! check of the last period (Fig. 6.4) and the run's physics warnings.

use crate::core::fourier::{self, Convergence, FourierError, LsFit};
use crate::core::terms::Force;
use crate::identify::report::IdentifyError;
use crate::identify::report::IdentifyOptions;
use crate::identify::report::Warning;
use crate::identify::report::WarningKind;
use crate::identify::run_fit::RunFit;
use crate::ingest::{Record, RunSpec};

/// Fits one record.
///
/// # Errors
/// [`IdentifyError::Fit`] when the record holds too few whole periods or samples for the series, [`IdentifyError::OmegaFactor`] when its motion is not at the manifest's ω.
pub fn fit_run(
    spec: &RunSpec,
    rec: &Record,
    opts: &IdentifyOptions,
) -> Result<RunFit, IdentifyError> {
    let periods = opts.periods.unwrap_or(spec.periods);
    // A run whose channels measured its motion is fitted with that motion.
    let measured_spec;
    let spec = match rec.measured.as_ref().filter(|m| m.used) {
        Some(mm) => {
            measured_spec = RunSpec {
                motion: mm.motion.clone(),
                ..spec.clone()
            };
            &measured_spec
        }
        None => spec,
    };
    let m = &spec.motion;
    let fit_err = |channel: char, source: FourierError| IdentifyError::Fit {
        run: spec.id.clone(),
        file: spec.file.clone(),
        channel,
        source,
    };
    let w = fourier::window(&rec.time, m.omega, periods).map_err(|e| {
        match omega_factor(m.omega, rec) {
            Some((why, fix)) => IdentifyError::OmegaFactor {
                run: spec.id.clone(),
                file: spec.file.clone(),
                why: format!("{e}, and {why}"),
                fix,
            },
            None => fit_err('t', e),
        }
    })?;
    let t = &rec.time[w.clone()];
    // One basis over the window and the two periods the convergence check compares.
    let two = fourier::window(&rec.time, m.omega, 2).ok();
    let span = match &two {
        Some(two) if two.start < w.start => two.start..w.end,
        _ => w.clone(),
    };
    let basis = fourier::Basis::new(&rec.time[span.clone()], m.omega, m.phase_time, opts.order)
        .map_err(|e| fit_err('t', e))?;
    let local = |r: &std::ops::Range<usize>| r.start - span.start..r.end - span.start;
    let last = fourier::window(&rec.time, m.omega, 1).ok();
    let fits = basis
        .fit_channels(
            local(&w),
            &[&rec.x[w.clone()], &rec.y[w.clone()], &rec.n[w.clone()]],
            m.omega,
            m.phase_time,
        )
        .map_err(|e| fit_err('t', e))?;
    // The convergence check: the last period's fit (the window's own when the window is
    // that period) against the previous period's, the three channels at once.
    let mut convergence: [Option<Convergence>; 3] = [None, None, None];
    if let (Some(two), Some(last)) = (&two, &last) {
        let channels = |r: &std::ops::Range<usize>| Force::ALL.map(|f| &rec.channel(f)[r.clone()]);
        let prev = two.start..last.start;
        let f_last = if *last == w {
            Ok(fits.clone())
        } else {
            basis.fit_channels(local(last), &channels(last), m.omega, m.phase_time)
        };
        let f_prev = basis.fit_channels(local(&prev), &channels(&prev), m.omega, m.phase_time);
        if let (Ok(a), Ok(b)) = (f_last, f_prev) {
            for (k, (a, b)) in a.iter().zip(&b).enumerate() {
                convergence[k] = Some(Convergence::between(a, b));
            }
        }
    }
    let fits: [LsFit; 3] = fits.try_into().expect("three channels");
    Ok(RunFit {
        spec: spec.clone(),
        fits,
        convergence,
        window_time: t.to_vec(),
        window_values: [
            rec.x[w.clone()].to_vec(),
            rec.y[w.clone()].to_vec(),
            rec.n[w.clone()].to_vec(),
        ],
        measured: rec.measured.clone(),
    })
}

/// When `omega` matches the record's strongest oscillation only with a factor 2π: what
/// the record and ω say, and the ω to give (ω in Hz, or 2π applied twice).
pub(super) fn omega_factor(omega: f64, rec: &Record) -> Option<(String, String)> {
    use crate::core::text::{num, num_sig};
    let channel = Force::ALL
        .into_iter()
        .map(|f| rec.channel(f))
        .max_by(|a, b| spread(a).total_cmp(&spread(b)))?;
    let seen = fourier::dominant_period(&rec.time, channel)?;
    let stated = std::f64::consts::TAU / omega;
    let tau = std::f64::consts::TAU;
    let near = |r: f64| (r - 1.0).abs() < 0.15;
    let (how, meant) = if near(seen * tau / stated) {
        (
            "2π times shorter than 2π/ω",
            "ω looks given in Hz (cycles per second)",
        )
    } else if near(stated * tau / seen) {
        (
            "2π times longer than 2π/ω",
            "ω looks multiplied by 2π twice",
        )
    } else {
        return None;
    };
    Some((
        format!(
            "the record's forces repeat every {} s, {how} = {} s: {meant}",
            num_sig(seen, 4),
            num_sig(stated, 4)
        ),
        format!(
            "give the run's `omega` in rad/s: {} rad/s for a period of {} s (or its `period` in s)",
            num_sig(tau / seen, 4),
            num(seen)
        ),
    ))
}

/// The spread (max − min) of a channel.
fn spread(y: &[f64]) -> f64 {
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    hi - lo
}

pub(super) fn run_warnings(
    fit: &RunFit,
    rec: &Record,
    lpp: f64,
    opts: &IdentifyOptions,
    out: &mut Vec<Warning>,
) {
    let th = &opts.thresholds;
    let id = &fit.spec.id;
    let m = &fit.spec.motion;
    let wp = m.omega_prime(lpp);
    if wp < th.omega_prime.0 || wp > th.omega_prime.1 {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::OmegaPrime,
            message: format!(
                "ω' = ωL/U = {wp:.3} is outside the ITTC range {}–{}: memory effects of the wake make the derivatives frequency dependent; choose ω so that ω' lies in the range",
                th.omega_prime.0, th.omega_prime.1
            ),
        });
    }
    if let Some((why, fix)) = omega_factor(m.omega, rec) {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::OmegaPrime,
            message: format!("{why}; fix: {fix}"),
        });
    }
    for w in &rec.warnings {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::Record,
            message: w.clone(),
        });
    }
    for w in rec.measured.iter().flat_map(|m| &m.warnings) {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::Motion,
            message: w.clone(),
        });
    }
    let mut unconverged = Vec::new();
    let mut no_check = false;
    for f in Force::ALL {
        match &fit.convergence[f.index()] {
            Some(c) if c.max_relative_change > th.convergence => unconverged.push(format!(
                "{} {:.2} %",
                f.letter(),
                100.0 * c.max_relative_change
            )),
            Some(_) => {}
            None => no_check = true,
        }
        let lf = &fit.fits[f.index()];
        let rel = lf.residual_rms / lf.signal_rms.max(f64::MIN_POSITIVE);
        if rel > th.residual {
            out.push(Warning {
                run: Some(id.clone()),
                kind: WarningKind::Residual,
                message: format!(
                    "channel {}: the order-{} Fourier fit leaves {:.1} % RMS residual (threshold {:.1} %): the record holds content the series does not (noise, blade-rate ripple, higher harmonics, a transient); check the record or raise the order",
                    f.letter(),
                    opts.order,
                    100.0 * rel,
                    100.0 * th.residual
                ),
            });
        }
    }
    if no_check {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::TooFewPeriods,
            message: "the record holds fewer than two whole periods: convergence of the last period cannot be checked (Fig. 6.4); run longer".into(),
        });
    }
    if !unconverged.is_empty() {
        out.push(Warning {
            run: Some(id.clone()),
            kind: WarningKind::Unconverged,
            message: format!(
                "harmonics change between the last two periods by more than {:.1} % of the channel RMS ({}): the run has not reached a periodic state; run more periods",
                100.0 * th.convergence,
                unconverged.join(", ")
            ),
        });
    }
}
