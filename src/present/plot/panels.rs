//! The data of the campaign figures: per run the record, Fourier regression and
//! identified model over the last period (Fig. 6.17), the force–velocity polynomials
//! (Fig. 6.13–6.16), the with/without record differences (Fig. 6.18), and the files
//! they are drawn into.

use crate::present::plot::draw::panels_plot;
use crate::present::plot::draw::Panel;
use crate::present::plot::draw::PlotError;
use crate::present::plot::draw::Series;
use crate::present::plot::draw::Style;
use std::path::Path;

/// The last analysed period of a run, as the fit plots draw it.
struct LastPeriod {
    /// Its first sample.
    start: usize,
    /// The time it ends \[s\].
    t_end: f64,
    /// Its length T \[s\].
    period: f64,
    /// The force scale ½ρU²L² of the prime system (the moment scale is this × L).
    q: f64,
}

impl LastPeriod {
    fn of(fit: &crate::identify::RunFit, lpp: f64, rho: f64) -> Self {
        let m = &fit.spec.motion;
        let t = &fit.window_time;
        let period = m.period();
        let t_end = t.last().copied().unwrap_or(0.0);
        let start = t.partition_point(|&x| x <= t_end - period + 1e-9 * period);
        LastPeriod {
            start,
            t_end,
            period,
            q: 0.5 * rho * m.speed * m.speed * lpp * lpp,
        }
    }

    /// t/T from the period's start.
    fn x(&self, t: f64) -> f64 {
        (t - (self.t_end - self.period)) / self.period
    }
}

/// Fig. 6.17's data for one run: per channel, the record, the Fourier regression and
/// the reconstruction from the identified model, nondimensional, against t/T over the
/// last period.
pub fn fit_panels(
    fit: &crate::identify::RunFit,
    model: &crate::coefficients::Model,
    lpp: f64,
    rho: f64,
) -> Vec<Panel> {
    let w = LastPeriod::of(fit, lpp, rho);
    let (start, q) = (w.start, w.q);
    let c = fit.columns(model);
    let t = &c.time;
    crate::core::terms::Force::ALL
        .iter()
        .map(|&f| {
            let scale = if f == crate::core::terms::Force::N {
                q * lpp
            } else {
                q
            };
            let i = f.index();
            let last = |y: &[f64]| {
                (start..t.len())
                    .map(|k| (w.x(t[k]), y[k] / scale))
                    .collect::<Vec<_>>()
            };
            let record = last(&c.record[i]);
            let regression = last(&c.regression[i]);
            let reconstruction = last(&c.model[i]);
            Panel {
                ylabel: format!("{}′ [−]", f.letter()),
                series: vec![
                    Series {
                        label: "record".into(),
                        points: record,
                        style: Style::Points,
                        color: 2,
                    },
                    // The model solid underneath, the regression dashed on top: both
                    // stay visible where they coincide.
                    Series {
                        label: "identified model".into(),
                        points: reconstruction,
                        style: Style::Thick,
                        color: 1,
                    },
                    Series {
                        label: "Fourier regression".into(),
                        points: regression,
                        style: Style::Dashed,
                        color: 0,
                    },
                ],
            }
        })
        .collect()
}

/// Fig. 6.13–6.16's data for one pure run: the mirrored points and the cubic per channel.
pub fn polynomial_panels(polys: &[crate::identify::polynomial::PolynomialFit]) -> Vec<Panel> {
    polys
        .iter()
        .map(|p| {
            let (lo, hi) = p
                .points
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &(x, _)| (a.min(x), b.max(x)));
            let curve = (0..=100)
                .map(|i| {
                    let x = lo + (hi - lo) * i as f64 / 100.0;
                    (
                        x,
                        p.coef[0] + p.coef[1] * x + p.coef[2] * x * x + p.coef[3] * x * x * x,
                    )
                })
                .collect();
            Panel {
                ylabel: format!("{}′ [−]", p.force.letter()),
                series: vec![
                    Series {
                        label: "mirrored pairs (mean)".into(),
                        points: p.points.clone(),
                        style: Style::Points,
                        color: 2,
                    },
                    Series {
                        label: {
                            let x = match p.test {
                                crate::core::motion::TestKind::Surge => "Δu′",
                                crate::core::motion::TestKind::Sway => "v′",
                                _ => "r′",
                            };
                            format!("cubic a + b{x} + c{x}² + d{x}³")
                        },
                        points: curve,
                        style: Style::Thick,
                        color: 1,
                    },
                    Series {
                        label: "acceleration part (half-difference)".into(),
                        points: p.acceleration.clone(),
                        style: Style::Points,
                        color: 3,
                    },
                ],
            }
        })
        .collect()
}

/// Fig. 6.18's data: the record difference B − A over the last period of one test of two
/// configurations (same motion), per channel, with the samples where the two differ most
/// (|B − A| ≥ 80 % of its largest value) as a second series.
pub fn difference_panels(
    a: &crate::identify::RunFit,
    b: &crate::identify::RunFit,
    lpp: f64,
    rho: f64,
) -> Vec<Panel> {
    let t = &a.window_time;
    let w = LastPeriod::of(a, lpp, rho);
    let (start, q, period, t_end) = (w.start, w.q, w.period, w.t_end);
    // B at A's times (by phase within the last period), linear interpolation.
    let tb = &b.window_time;
    let tb_end = tb.last().copied().unwrap_or(0.0);
    crate::core::terms::Force::ALL
        .iter()
        .map(|&f| {
            let scale = if f == crate::core::terms::Force::N {
                q * lpp
            } else {
                q
            };
            let (ya, yb) = (&a.window_values[f.index()], &b.window_values[f.index()]);
            let diff: Vec<(f64, f64)> = (start..t.len())
                .filter_map(|i| {
                    let at = tb_end - (t_end - t[i]);
                    let j = tb.partition_point(|&x| x < at);
                    let vb = if j < tb.len() && (tb[j] - at).abs() < 1e-9 * period {
                        yb[j]
                    } else if j > 0 && j < tb.len() {
                        let frac = (at - tb[j - 1]) / (tb[j] - tb[j - 1]);
                        yb[j - 1] + frac * (yb[j] - yb[j - 1])
                    } else {
                        return None;
                    };
                    Some((w.x(t[i]), (vb - ya[i]) / scale))
                })
                .collect();
            let peak = diff.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
            let marked = diff
                .iter()
                .copied()
                .filter(|p| p.1.abs() >= 0.8 * peak)
                .collect();
            Panel {
                ylabel: format!("Δ{}′ [−]", f.letter()),
                series: vec![
                    Series {
                        label: "B − A".into(),
                        points: diff,
                        style: Style::Thick,
                        color: 0,
                    },
                    Series {
                        label: "where they differ most".into(),
                        points: marked,
                        style: Style::Points,
                        color: 1,
                    },
                ],
            }
        })
        .collect()
}

/// Fig. 6.19–6.21's data: both configurations' mirrored points and cubics on one panel
/// per channel.
pub fn overlay_polynomial_panels(
    a: &[crate::identify::polynomial::PolynomialFit],
    b: &[crate::identify::polynomial::PolynomialFit],
    label_a: &str,
    label_b: &str,
) -> Vec<Panel> {
    polynomial_panels(a)
        .into_iter()
        .zip(polynomial_panels(b))
        .map(|(pa, pb)| {
            let mut series = Vec::new();
            for (p, label, c) in [(&pa, label_a, 0usize), (&pb, label_b, 1usize)] {
                series.push(Series {
                    label: format!("{label}: mirrored pairs"),
                    points: p.series[0].points.clone(),
                    style: Style::Points,
                    color: c,
                });
                series.push(Series {
                    label: format!("{label}: cubic"),
                    points: p.series[1].points.clone(),
                    style: Style::Thick,
                    color: c,
                });
            }
            Panel {
                ylabel: pa.ylabel,
                series,
            }
        })
        .collect()
}

/// The plots of `pmm plot` for a whole identified campaign, into `dir`: per run
/// `<id>-fit.svg/.png` (record, Fourier regression, identified model; Fig. 6.17) and per
/// pure run `<id>-polynomial.svg/.png` (Fig. 6.13–6.16).
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn campaign_plots(
    dir: &Path,
    report: &crate::identify::IdentifyReport,
    campaign: &crate::ingest::Campaign,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    let (lpp, rho) = (campaign.ship.lpp, campaign.ship.rho);
    let mut written = Vec::new();
    for fit in &report.runs {
        let Some(model) = report.model_of_run(&fit.spec.id) else {
            continue;
        };
        let title = format!(
            "run {} ({} test, configuration {}, U = {} m/s): last period, ship axes (y to starboard)",
            fit.spec.id,
            fit.spec.motion.kind,
            fit.spec.config,
            crate::core::text::num(fit.spec.motion.speed)
        );
        let panels = fit_panels(fit, &model, lpp, rho);
        written.extend(panels_plot(
            dir,
            &format!("{}-fit", crate::core::strict::file_stem(&fit.spec.id)),
            &title,
            "t/T [−]",
            &panels,
        )?);
        if let Some(polys) = crate::identify::polynomial::polynomial_route(fit, lpp, rho) {
            let x = match fit.spec.motion.kind {
                crate::core::motion::TestKind::Surge => "Δu′ [−]",
                crate::core::motion::TestKind::Sway => "v′ [−]",
                _ => "r′ [−]",
            };
            let title = format!(
                "run {}: force against velocity, mirrored pairs (Sec. 6.4.1)",
                fit.spec.id
            );
            written.extend(panels_plot(
                dir,
                &format!(
                    "{}-polynomial",
                    crate::core::strict::file_stem(&fit.spec.id)
                ),
                &title,
                x,
                &polynomial_panels(&polys),
            )?);
        }
    }
    Ok(written)
}
