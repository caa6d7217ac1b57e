//! The plots of a maneuver-uncertainty study (`pmm uncertainty`): the track with its
//! 95 % band, the histories with their bands, the histograms of the measures, and the
//! variance ranking.

use crate::present::plot::bars::bar_chart;
use crate::present::plot::bars::Bar;
use crate::present::plot::draw::legend;
use crate::present::plot::draw::panels_plot;
use crate::present::plot::draw::register;
use crate::present::plot::draw::svg_and_png;
use crate::present::plot::draw::track_chart;
use crate::present::plot::draw::white_with_title;
use crate::present::plot::draw::DrawError;
use crate::present::plot::draw::Panel;
use crate::present::plot::draw::PlotError;
use crate::present::plot::draw::Series;
use crate::present::plot::draw::Style;
use crate::present::plot::draw::FONT;
use crate::present::plot::style;
use crate::present::plot::style::Axis;
use crate::studies::uncertainty::{headline, Study};
use plotters::coord::Shift;
use plotters::prelude::{
    ChartBuilder, DashedLineSeries, DrawingArea, DrawingBackend, LineSeries, PathElement, Polygon,
    RGBColor, Rectangle, SeriesLabelPosition, BLACK, BLUE, RED, WHITE,
};
use plotters::style::Color;
use std::path::Path;

/// χ²₂ 95 % quantile: the 95 % ellipse of a bivariate normal is dᵀC⁻¹d ≤ 5.991.
const CHI2_2_95: f64 = 5.991_464_547_107_979;

/// The 95 % ellipse of a position with mean (mx, my) and covariance (cxx, cxy, cyy),
/// as (y₀, x₀) plot points.
fn ellipse(p: &[f64; 5]) -> Vec<(f64, f64)> {
    let [mx, my, cxx, cxy, cyy] = *p;
    let tr = cxx + cyy;
    let det = (cxx * cyy - cxy * cxy).max(0.0);
    let disc = (tr * tr / 4.0 - det).max(0.0).sqrt();
    let (l1, l2) = ((tr / 2.0 + disc).max(0.0), (tr / 2.0 - disc).max(0.0));
    let th = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
    let (a, b) = ((CHI2_2_95 * l1).sqrt(), (CHI2_2_95 * l2).sqrt());
    (0..=36)
        .map(|k| {
            let t = k as f64 / 36.0 * std::f64::consts::TAU;
            let (ex, ey) = (a * t.cos(), b * t.sin());
            let x = mx + ex * th.cos() - ey * th.sin();
            let y = my + ex * th.sin() + ey * th.cos();
            (y, x)
        })
        .collect()
}

/// The convex hull of points (Andrew's monotone chain), counter-clockwise.
fn convex_hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.retain(|q| q.0.is_finite() && q.1.is_finite());
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let pts: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in pts {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

fn draw_band_track<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    study: &Study,
    lpp: f64,
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let nominal: Vec<(f64, f64)> = study.nominal.states.iter().map(|s| (s.y0, s.x0)).collect();
    // Over the first full turn only: later, the samples' phase along the circle spreads
    // them around it and their mean and covariance no longer describe a region.
    let psi0 = study.nominal.states.first().map_or(0.0, |s| s.psi);
    let t360 = study
        .nominal
        .states
        .iter()
        .find(|s| (s.psi - psi0).abs() >= std::f64::consts::TAU)
        .map_or(f64::INFINITY, |s| s.t);
    let ellipses: Vec<Vec<(f64, f64)>> = study
        .band
        .position
        .iter()
        .zip(&study.band.t)
        .filter(|(_, &t)| t <= t360)
        .map(|(p, _)| ellipse(p))
        .collect();
    let region = if t360.is_finite() {
        "95 % region of the position (samples), first 360° of the turn"
    } else {
        "95 % region of the position (samples)"
    };
    let all: Vec<(f64, f64)> = nominal
        .iter()
        .chain(ellipses.iter().flatten())
        .copied()
        .collect();
    let mut chart = track_chart(area, &all, lpp, title)?;
    // Opaque light fills, so that the union of the ellipses is one even band.
    let light = RGBColor(180, 205, 240);
    let mut first = true;
    // Consecutive ellipses joined by their convex hull, so that the band has no gaps
    // where the ship moves further between two band times than the ellipses are wide.
    let joined: Vec<Vec<(f64, f64)>> = if ellipses.len() < 2 {
        ellipses.clone()
    } else {
        ellipses
            .windows(2)
            .map(|w| convex_hull(w[0].iter().chain(&w[1]).copied().collect()))
            .collect()
    };
    for e in &joined {
        let drawn = chart.draw_series(std::iter::once(Polygon::new(e.clone(), light.filled())))?;
        if first {
            drawn.label(region).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], light.filled())
            });
            first = false;
        }
    }
    let median: Vec<(f64, f64)> = study.band.median[1]
        .iter()
        .zip(&study.band.median[0])
        .map(|(&y, &x)| (y, x))
        .collect();
    chart
        .draw_series(DashedLineSeries::new(median, 8, 5, RED.stroke_width(2)))?
        .label("median of the samples")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(nominal, BLACK.stroke_width(2)))?
        .label("nominal model")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14, 0.85)?;
    area.present()?;
    Ok(())
}

/// The history panels: U, r, ψ and β with their 95 % bands, medians and the nominal run.
pub fn band_panels(study: &Study) -> Vec<Panel> {
    let b = &study.band;
    let nominal = |v: usize| -> Vec<(f64, f64)> {
        study
            .nominal
            .states
            .iter()
            .map(|s| {
                let y = match v {
                    2 => s.psi.to_degrees(),
                    3 => s.speed(),
                    4 => s.r.to_degrees(),
                    _ => s.drift().to_degrees(),
                };
                (s.t, y)
            })
            .collect()
    };
    [3usize, 4, 2, 5]
        .into_iter()
        .map(|v| {
            let mut band: Vec<(f64, f64)> =
                b.t.iter()
                    .copied()
                    .zip(b.lower[v].iter().copied())
                    .collect();
            band.extend(b.t.iter().copied().zip(b.upper[v].iter().copied()).rev());
            Panel {
                ylabel: crate::studies::uncertainty::BAND_VARIABLES[v].to_string(),
                series: vec![
                    Series {
                        label: "95 % band of the samples".into(),
                        points: band,
                        style: Style::Band,
                        color: 0,
                    },
                    Series {
                        label: "median".into(),
                        points: b
                            .t
                            .iter()
                            .copied()
                            .zip(b.median[v].iter().copied())
                            .collect(),
                        style: Style::Dashed,
                        color: 1,
                    },
                    Series {
                        label: "nominal".into(),
                        points: nominal(v),
                        style: Style::Thin,
                        color: 2,
                    },
                ],
            }
        })
        .collect()
}

fn draw_histograms<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    study: &Study,
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let rest = white_with_title(area, title)?;
    let keys = histogram_keys(study);
    let rows = keys.len().div_ceil(2).max(1);
    let cells = rest.split_evenly((rows, 2));
    for (key, cell) in keys.iter().zip(&cells) {
        let k = study.keys.iter().position(|x| x == *key).unwrap_or(0);
        let Some((_, st)) = study.stats.iter().find(|(x, _)| x == *key) else {
            continue;
        };
        let values: Vec<f64> = study
            .samples
            .iter()
            .filter(|s| {
                matches!(
                    s.status,
                    crate::studies::uncertainty::SampleStatus::Used
                        | crate::studies::uncertainty::SampleStatus::OutsideKept
                )
            })
            .filter_map(|s| s.measures[k])
            .collect();
        let lo = values.iter().copied().fold(st.nominal, f64::min);
        let hi = values.iter().copied().fold(st.nominal, f64::max);
        let (lo, hi) = style::padded(lo, hi.max(lo + 1e-12 * lo.abs().max(1.0)), 0.05);
        let bins = 30usize;
        let width = (hi - lo) / bins as f64;
        let mut counts = vec![0usize; bins];
        for v in &values {
            let i = (((v - lo) / width) as usize).min(bins - 1);
            counts[i] += 1;
        }
        let cmax = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.15;
        let ax = Axis::for_range(lo, hi, 5);
        let ay = Axis::for_range(0.0, cmax, 4);
        let mut chart = ChartBuilder::on(cell)
            .margin(10)
            .margin_right(20)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, 0.0..cmax)?;
        let (xfmt, yfmt) = (|v: &f64| ax.tick(*v), |v: &f64| ay.tick(*v));
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc(ax.label(&measure_label(key)))
            .y_desc("samples")
            .x_labels(5)
            .y_labels(4)
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 14))
            .draw()?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x = lo + i as f64 * width;
            Rectangle::new([(x, 0.0), (x + width, c as f64)], BLUE.mix(0.5).filled())
        }))?;
        for (x, c, w) in [
            (st.nominal, BLACK, 2),
            (st.p2_5, RED, 1),
            (st.p97_5, RED, 1),
        ] {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, 0.0), (x, cmax)],
                c.stroke_width(w),
            )))?;
        }
    }
    area.present()?;
    Ok(())
}

/// The measures with a histogram: the SI ones a user decides on (not the /L copies).
fn histogram_keys(study: &Study) -> Vec<&str> {
    study
        .keys
        .iter()
        .map(|s| s.as_str())
        .filter(|k| !k.ends_with("_l") && *k != "r_prime" && *k != "r_steady_rad_s")
        .collect()
}

/// `tactical_diameter_m` → `tactical diameter [m]`.
pub fn measure_label(key: &str) -> String {
    match key {
        "time_90_s" => return "time to 90° of heading change [s]".into(),
        "time_180_s" => return "time to 180° of heading change [s]".into(),
        "speed_ratio" => return "speed ratio U/U0 at the end".into(),
        "overshoot1_deg" => return "first overshoot [deg]".into(),
        "overshoot2_deg" => return "second overshoot [deg]".into(),
        _ => {}
    }
    for (suffix, unit) in [
        ("_m", "m"),
        ("_deg", "deg"),
        ("_s", "s"),
        ("_rad_s", "rad/s"),
    ] {
        if let Some(stem) = key.strip_suffix(suffix) {
            if suffix == "_s" && stem.ends_with("_rad") {
                continue;
            }
            return format!("{} [{unit}]", stem.replace('_', " "));
        }
    }
    key.replace('_', " ")
}

/// Writes the study's plots into `dir`: `uncertainty-track`, `uncertainty-histories`,
/// `uncertainty-histograms` and (where decomposed) `uncertainty-variance`, each as
/// .svg and .png. The histogram marks the nominal value (black) and the 2.5 and 97.5 %
/// percentiles (red).
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn uncertainty_plots(
    dir: &Path,
    study: &Study,
    lpp: f64,
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let mut written = svg_and_png!(dir, "uncertainty-track", (900, 900), |area| {
        draw_band_track(&area, study, lpp, title)
    });
    written.extend(panels_plot(
        dir,
        "uncertainty-histories",
        title,
        "t after execute (rudder order at t = 0) [s]",
        &band_panels(study),
    )?);
    let rows = histogram_keys(study).len().div_ceil(2).max(1) as u32;
    written.extend(svg_and_png!(
        dir,
        "uncertainty-histograms",
        (1000, 60 + 260 * rows),
        |area| draw_histograms(&area, study, title)
    ));
    if let Some(h) = headline(&study.keys) {
        if let Some((_, rows)) = study.variance.iter().find(|(k, _)| k == h) {
            let bars: Vec<Bar> = rows
                .iter()
                .take(20)
                .map(|r| Bar {
                    label: r.name.clone(),
                    value: 100.0 * r.share.max(0.0),
                    highlight: false,
                })
                .collect();
            written.extend(bar_chart(
                dir,
                "uncertainty-variance",
                &format!(
                    "Which uncertainty matters: shares of the variance of the {}",
                    measure_label(h)
                ),
                "share of the first-order variance [%]",
                &bars,
                None,
            )?);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {

    use crate::present::plot::bands::{convex_hull, ellipse, CHI2_2_95};
    #[test]
    fn convex_hull_keeps_the_corners_only() {
        let mut p = vec![
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (1.0, 1.0),
            (1.0, 0.0),
        ];
        p.push((0.5, 1.5));
        let h = convex_hull(p);
        assert_eq!(h, vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]);
    }

    #[test]
    fn the_95_ellipse_of_an_isotropic_position_is_a_circle_of_radius_2_45_sigma() {
        let e = ellipse(&[10.0, 20.0, 4.0, 0.0, 4.0]);
        for (y, x) in e {
            let r = ((x - 10.0).powi(2) + (y - 20.0).powi(2)).sqrt();
            assert!((r - 2.0 * CHI2_2_95.sqrt()).abs() < 1e-9, "{r}");
        }
    }
}
