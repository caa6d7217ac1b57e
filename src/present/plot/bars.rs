//! The bar chart of a ranking: one bar per derivative, largest first, the significant
//! ones red, and the threshold line.

use crate::present::plot::draw::{legend, register, svg_and_png, DrawError, PlotError};
use crate::present::plot::style;
use crate::present::plot::style::{Axis, FONT};
use plotters::coord::Shift;
use plotters::prelude::IntoSegmentedCoord;
use plotters::prelude::{
    ChartBuilder, DrawingArea, DrawingBackend, PathElement, Rectangle, SegmentValue,
    SeriesLabelPosition, BLACK, BLUE, RED, WHITE,
};
use plotters::style::Color;
use std::path::Path;

/// One bar of a ranking chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Label (derivative and perturbation).
    pub label: String,
    /// Length (error \[%\]).
    pub value: f64,
    /// Drawn red (significant) or blue.
    pub highlight: bool,
}

fn draw_bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    bars: &[Bar],
    threshold: Option<f64>,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let n = bars.len().max(1);
    let xmax = bars
        .iter()
        .map(|b| b.value)
        .filter(|v| v.is_finite())
        .fold(threshold.unwrap_or(0.0), f64::max)
        .max(f64::MIN_POSITIVE)
        * 1.1;
    let labels: Vec<String> = bars.iter().map(|b| b.label.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(title, style::title_font(area, title))
        .margin(20)
        .margin_right(40)
        .x_label_area_size(45)
        .y_label_area_size(120)
        .build_cartesian_2d(0.0..xmax, (0..n - 1).into_segmented())?;
    let ax = Axis::for_range(0.0, xmax, 10);
    let xfmt = |v: &f64| ax.tick(*v);
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc(xlabel)
        .x_labels(10)
        .x_label_formatter(&xfmt)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .y_labels(n)
        // Largest first at the top: segment i from the top holds bar i.
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) if *i < labels.len() => labels[labels.len() - 1 - i].clone(),
            _ => String::new(),
        })
        .draw()?;
    let m = bars.len();
    chart.draw_series(bars.iter().enumerate().map(|(i, b)| {
        let row = m - 1 - i;
        let c = if b.highlight { RED } else { BLUE };
        let len = if b.value.is_finite() { b.value } else { xmax };
        let mut r = Rectangle::new(
            [
                (0.0, SegmentValue::Exact(row)),
                (len, SegmentValue::Exact(row + 1)),
            ],
            c.mix(0.7).filled(),
        );
        r.set_margin(3, 3, 0, 0);
        r
    }))?;
    if let Some(threshold) = threshold {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![
                    (threshold, SegmentValue::Exact(0)),
                    (threshold, SegmentValue::Exact(n)),
                ],
                BLACK.stroke_width(2),
            )))?
            .label(format!("threshold {} %", crate::core::text::num(threshold)))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::LowerRight, 15, 0.8)?;
    }
    area.present()?;
    Ok(())
}

/// A horizontal bar chart (a sensitivity ranking, largest first at the top) with a
/// vertical threshold line where one is given: `<dir>/<stem>.svg` and `.png`,
/// 900 × (140 + 28·bars) px.
///
/// # Errors
/// [`PlotError`] when the chart cannot be drawn or written.
pub fn bar_chart(
    dir: &Path,
    stem: &str,
    title: &str,
    xlabel: &str,
    bars: &[Bar],
    threshold: Option<f64>,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let h = 140 + 28 * bars.len().max(1) as u32;
    Ok(svg_and_png!(dir, stem, (900, h), |area| draw_bars(
        &area, title, xlabel, bars, threshold
    )))
}
