//! The figures of a plan (`pmm plan`): the envelope each maneuver reaches in the v′–r′
//! plane against what the plan covers, each derivative's predicted se relative to its
//! value, and per maneuver the derivatives' shares of the headline measure's variance.

use super::bars::{bar_chart, Bar};
use super::draw::{panels_plot, Panel, PlotError, Series, Style};
use crate::studies::plan::Plan;
use std::path::{Path, PathBuf};

/// A rectangle ±v, ±r as a closed path.
fn boxed(v: f64, r: f64) -> Vec<(f64, f64)> {
    vec![(-v, -r), (v, -r), (v, r), (-v, r), (-v, -r)]
}

/// Writes `plan-envelope`, `plan-se` (with a Monte Carlo) and `plan-ranking-<maneuver>`
/// (with bands), each as SVG and PNG; `tested` adds a checked campaign's box (v′, r′).
///
/// # Errors
/// [`PlotError`] for a figure that cannot be drawn or written.
pub fn plan_plots(
    dir: &Path,
    plan: &Plan,
    tested: Option<(f64, f64)>,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut series: Vec<Series> = plan
        .reach
        .iter()
        .enumerate()
        .map(|(k, r)| Series {
            label: r.maneuver.clone(),
            points: r.path.iter().map(|p| (p[0], p[1])).collect(),
            style: Style::Thick,
            color: if k == 0 { 0 } else { 3 + k % 3 },
        })
        .collect();
    series.push(Series {
        label: "the plan covers".into(),
        points: boxed(plan.target.v, plan.target.r),
        style: Style::Dashed,
        color: 1,
    });
    if let Some((v, r)) = tested {
        series.push(Series {
            label: "the checked campaign tested".into(),
            points: boxed(v, r),
            style: Style::Dashed,
            color: 2,
        });
    }
    let mut out = panels_plot(
        dir,
        "plan-envelope",
        "What the maneuvers reach and what the plan covers",
        "v′ = v/U0",
        &[Panel {
            ylabel: "r′ = rL/U0".into(),
            series,
        }],
    )?;
    if let Some(q) = &plan.quality {
        let mut bars: Vec<Bar> = q
            .derivatives
            .iter()
            .filter(|d| d.prior != 0.0)
            .map(|d| Bar {
                label: d.term.clone(),
                value: 100.0 * d.se / d.prior.abs(),
                highlight: d.se > 1.5 * d.spread || d.spread > 1.5 * d.se,
            })
            .collect();
        bars.sort_by(|a, b| b.value.total_cmp(&a.value));
        bars.truncate(25);
        out.extend(bar_chart(
            dir,
            "plan-se",
            "Predicted standard error of the prior's derivatives (red: se and spread differ by over 1.5×)",
            "se / |value| [%]",
            &bars,
            None,
        )?);
    }
    for b in &plan.bands {
        let bars: Vec<Bar> = b
            .ranking
            .iter()
            .map(|(name, share)| Bar {
                label: name.clone(),
                value: 100.0 * share.abs(),
                highlight: *share < 0.0,
            })
            .collect();
        out.extend(bar_chart(
            dir,
            &format!("plan-ranking-{}", b.maneuver),
            &format!(
                "{}: shares of the {} variance (red: negative share)",
                b.maneuver, b.headline
            ),
            "|share| [%]",
            &bars,
            None,
        )?);
    }
    Ok(out)
}
