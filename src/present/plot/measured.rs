//! A measured maneuver beside the simulated one (`pmm simulate` given a measured record).

use crate::present::plot::{
    legend, panels_plot, register, track_chart, DrawError, Panel, Path, PlotError, Series, State,
    Style,
};
use plotters::coord::Shift;
use plotters::prelude::{
    DashedLineSeries, DrawingArea, DrawingBackend, LineSeries, PathElement, SeriesLabelPosition,
    BLACK, RED, WHITE,
};
use plotters::style::Color;
/// A measured run and a simulated one overlaid: `measured-track` (x₀ against y₀, equal
/// scales) and `measured-histories` (ψ, r, δ, U against t), .svg and .png.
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
    written.extend(svg_and_png!(dir, "measured-track", (900, 900), |area| {
        draw_overlay_track(&area, measured, simulated, title)
    }));
    Ok(written)
}

fn draw_overlay_track<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    measured: &crate::simulate::Run,
    simulated: &crate::simulate::Run,
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let pts = |r: &crate::simulate::Run| -> Vec<(f64, f64)> {
        r.states.iter().map(|s| (s.y0, s.x0)).collect()
    };
    let (m, s) = (pts(measured), pts(simulated));
    let all: Vec<(f64, f64)> = m.iter().chain(&s).copied().collect();
    let span = all
        .iter()
        .map(|p| p.0.abs().max(p.1.abs()))
        .fold(1.0, f64::max);
    let mut chart = track_chart(area, &all, 0.05 * span, title)?;
    chart
        .draw_series(LineSeries::new(m, BLACK.stroke_width(2)))?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(DashedLineSeries::new(s, 8, 5, RED.stroke_width(2)))?
        .label("simulated (the measured rudder)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 14, 0.85)?;
    area.present()?;
    Ok(())
}
