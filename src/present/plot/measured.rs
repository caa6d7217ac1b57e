//! A measured maneuver beside the simulated one (`pmm simulate` given a measured record).

use crate::present::plot::draw::legend;
use crate::present::plot::draw::panels_plot;
use crate::present::plot::draw::register;
use crate::present::plot::draw::svg_and_png;
use crate::present::plot::draw::track_chart;
use crate::present::plot::draw::DrawError;
use crate::present::plot::draw::Panel;
use crate::present::plot::draw::PlotError;
use crate::present::plot::draw::Series;
use crate::present::plot::draw::Style;
use crate::simulate::State;
use plotters::coord::Shift;
use plotters::prelude::{
    DashedLineSeries, DrawingArea, DrawingBackend, LineSeries, PathElement, SeriesLabelPosition,
    BLACK, WHITE,
};
use plotters::style::Color;
use std::path::Path;
/// A measured run and a simulated one overlaid: `measured-track` (x₀ against y₀, equal
/// scales) and `measured-histories` (ψ, r, δ, U against t), .svg and .png.
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn measured_plots(
    dir: &Path,
    measured: &crate::simulate::Run,
    simulated: &crate::simulate::Run,
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let series = |run: &crate::simulate::Run, f: &dyn Fn(&State) -> f64| -> Vec<(f64, f64)> {
        run.states.iter().map(|s| (s.t, f(s))).collect()
    };
    let pair = |label: &str, f: &dyn Fn(&State) -> f64| Panel {
        ylabel: label.to_string(),
        series: vec![
            Series {
                label: "measured".into(),
                points: series(measured, f),
                style: Style::Thin,
                color: 2,
            },
            Series {
                label: "simulated".into(),
                points: series(simulated, f),
                style: Style::Dashed,
                color: 1,
            },
        ],
    };
    let panels = vec![
        pair("ψ [deg]", &|s| s.psi.to_degrees()),
        pair("r [deg/s]", &|s| s.r.to_degrees()),
        pair("δ [deg] (> 0 to port)", &|s| s.delta.to_degrees()),
        pair("U [m/s]", &|s| s.speed()),
    ];
    let mut written = panels_plot(
        dir,
        "measured-histories",
        title,
        "t after execute [s]",
        &panels,
    )?;
    let model = [("simulated (the measured rudder)", simulated)];
    written.extend(svg_and_png!(dir, "measured-track", (900, 900), |area| {
        draw_models_track(&area, measured, &model, title)
    }));
    Ok(written)
}

/// A measured run beside several models' runs on its rudder history (`pmm validate`):
/// `<stem>-histories` (ψ, r, U, δ against t: the record in black, each model in its
/// colour) and `<stem>-track` (x₀ against y₀, equal scales), .svg and .png.
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn validation_plots(
    dir: &Path,
    stem: &str,
    measured: &crate::simulate::Run,
    models: &[(&str, &crate::simulate::Run)],
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let series = |run: &crate::simulate::Run, f: &dyn Fn(&State) -> f64| -> Vec<(f64, f64)> {
        run.states.iter().map(|s| (s.t, f(s))).collect()
    };
    let panel = |label: &str, f: &dyn Fn(&State) -> f64| {
        let mut s = vec![Series {
            label: "measured".into(),
            points: series(measured, f),
            style: Style::Thin,
            color: 2,
        }];
        for (k, (name, run)) in models.iter().enumerate() {
            s.push(Series {
                label: (*name).to_string(),
                points: series(run, f),
                style: Style::Dashed,
                color: model_color(k),
            });
        }
        Panel {
            ylabel: label.to_string(),
            series: s,
        }
    };
    let panels = vec![
        panel("ψ [deg]", &|s| s.psi.to_degrees()),
        panel("r [deg/s]", &|s| s.r.to_degrees()),
        panel("U [m/s]", &|s| s.speed()),
        panel("δ [deg] (> 0 to port)", &|s| s.delta.to_degrees()),
    ];
    let mut written = panels_plot(
        dir,
        &format!("{stem}-histories"),
        title,
        "t after execute [s]",
        &panels,
    )?;
    written.extend(svg_and_png!(
        dir,
        format!("{stem}-track"),
        (900, 900),
        |area| { draw_models_track(&area, measured, models, title) }
    ));
    Ok(written)
}

/// The colour index of the k-th model (black is the record's).
fn model_color(k: usize) -> usize {
    [1, 0, 3][k % 3]
}

fn draw_models_track<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    measured: &crate::simulate::Run,
    models: &[(&str, &crate::simulate::Run)],
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let pts = |r: &crate::simulate::Run| -> Vec<(f64, f64)> {
        r.states.iter().map(|s| (s.y0, s.x0)).collect()
    };
    let m = pts(measured);
    let runs: Vec<Vec<(f64, f64)>> = models.iter().map(|(_, r)| pts(r)).collect();
    let all: Vec<(f64, f64)> = m.iter().chain(runs.iter().flatten()).copied().collect();
    let span = all
        .iter()
        .map(|p| p.0.abs().max(p.1.abs()))
        .fold(1.0, f64::max);
    let mut chart = track_chart(area, &all, 0.05 * span, title)?;
    chart
        .draw_series(LineSeries::new(m, BLACK.stroke_width(2)))?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for (k, ((name, _), p)) in models.iter().zip(runs).enumerate() {
        let c = crate::present::plot::style::color(model_color(k));
        chart
            .draw_series(DashedLineSeries::new(p, 8, 5, c.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14, 0.85)?;
    area.present()?;
    Ok(())
}

/// One point of a parity plot: a model's prediction of a measured value.
#[derive(Debug, Clone, PartialEq)]
pub struct ParityPoint {
    /// The model (legend).
    pub model: String,
    /// The quantity's group (legend: "first overshoot", "second overshoot").
    pub group: String,
    /// Measured.
    pub measured: f64,
    /// Predicted.
    pub predicted: f64,
}

/// Measured against predicted (`<stem>.svg`, `.png`): one marker shape per group, one
/// colour per model, the line of equality.
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn parity_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    unit: &str,
    points: &[ParityPoint],
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    Ok(svg_and_png!(dir, stem, (900, 900), |area| draw_parity(
        &area, title, unit, points
    )))
}

fn draw_parity<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    points: &[ParityPoint],
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::{ChartBuilder, Circle, Cross, TriangleMarker};
    area.fill(&WHITE)?;
    let hi = points
        .iter()
        .flat_map(|p| [p.measured, p.predicted])
        .filter(|v| v.is_finite())
        .fold(1.0, f64::max)
        * 1.1;
    let ax = crate::present::plot::style::Axis::for_range(0.0, hi, 10);
    let fmt = |v: &f64| ax.tick(*v);
    let mut chart = ChartBuilder::on(area)
        .caption(title, crate::present::plot::style::title_font(area, title))
        .margin(25)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..hi, 0.0..hi)?;
    chart
        .configure_mesh()
        .x_desc(format!("measured [{unit}]"))
        .y_desc(format!("predicted [{unit}]"))
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style((crate::present::plot::draw::FONT, 14))
        .axis_desc_style((crate::present::plot::draw::FONT, 16))
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 0.0), (hi, hi)],
            BLACK.stroke_width(1),
        ))?
        .label("predicted = measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    let mut models: Vec<&str> = Vec::new();
    let mut groups: Vec<&str> = Vec::new();
    for p in points {
        if !models.contains(&p.model.as_str()) {
            models.push(&p.model);
        }
        if !groups.contains(&p.group.as_str()) {
            groups.push(&p.group);
        }
    }
    for (k, m) in models.iter().enumerate() {
        for (g, group) in groups.iter().enumerate() {
            let c = crate::present::plot::style::color(model_color(k));
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.model == *m && p.group == *group)
                .filter(|p| p.measured.is_finite() && p.predicted.is_finite())
                .map(|p| (p.measured, p.predicted))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let label = format!("{m}, {group}");
            match g % 3 {
                0 => {
                    chart
                        .draw_series(pts.into_iter().map(|xy| Circle::new(xy, 5, c.filled())))?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
                }
                1 => {
                    chart
                        .draw_series(
                            pts.into_iter()
                                .map(|xy| TriangleMarker::new(xy, 6, c.filled())),
                        )?
                        .label(label)
                        .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, c.filled()));
                }
                _ => {
                    chart
                        .draw_series(
                            pts.into_iter()
                                .map(|xy| Cross::new(xy, 5, c.stroke_width(2))),
                        )?
                        .label(label)
                        .legend(move |(x, y)| Cross::new((x + 10, y), 5, c.stroke_width(2)));
                }
            }
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14, 0.85)?;
    area.present()?;
    Ok(())
}
