//! The drawing primitives every figure shares: panels, tracks, bars, legends, the embedded font.

use crate::simulate::{Run, State};
use plotters::coord::Shift;
use plotters::element::IntoDynElement;
use plotters::style::Color;
use std::path::Path;
use std::sync::Once;

use crate::present::plot::style;
use crate::present::plot::style::{Axis, Corner};

pub use crate::present::plot::style::FONT;

pub(in crate::present::plot) static FONT_BYTES: &[u8] =
    include_bytes!("../../../assets/DejaVuSans.ttf");

pub(in crate::present::plot) fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            if plotters::style::register_font(FONT, style, FONT_BYTES).is_err() {
                unreachable!("the embedded DejaVu Sans parses");
            }
        }
    });
}

pub use crate::present::plot::files::{DrawError, PlotError};

/// The ship's outline (a waterline of a pointed bow, parallel body and a transom) in
/// earth axes at a state: points (east y0, north x0) \[m\].
pub fn outline(s: &State, lpp: f64, beam: f64) -> Vec<(f64, f64)> {
    let (l, b) = (lpp / 2.0, beam / 2.0);
    // Body axes (x forward, y starboard), closed polygon.
    let body = [
        (l, 0.0),
        (0.6 * l, b),
        (-l, b),
        (-l, -b),
        (0.6 * l, -b),
        (l, 0.0),
    ];
    let (sn, cs) = s.psi.sin_cos();
    body.iter()
        .map(|&(x, y)| {
            let xn = s.x0 + x * cs - y * sn;
            let ye = s.y0 + x * sn + y * cs;
            (ye, xn)
        })
        .collect()
}

/// The outlines drawn along a track: one every `every` seconds from execute.
pub fn track_outlines(run: &Run, lpp: f64, beam: f64, every: f64) -> Vec<Vec<(f64, f64)>> {
    let mut next = 0.0;
    let mut out = Vec::new();
    for s in &run.states {
        if s.t + 1e-9 >= next {
            out.push(outline(s, lpp, beam));
            next += every;
        }
    }
    out
}

/// An earth-frame chart (y₀ across, x₀ up) with equal scales, around `pts` with a
/// margin of `pad` \[m\], its mesh drawn.
pub(in crate::present::plot) fn track_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    pts: &[(f64, f64)],
    pad: f64,
    title: &str,
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    DrawError,
>
where
    DB::ErrorType: 'static,
{
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    x0 -= pad;
    x1 += pad;
    y0 -= pad;
    y1 += pad;
    // Equal scales: widen the shorter span.
    let (w, h) = (x1 - x0, y1 - y0);
    let (pw, ph) = area.dim_in_pixel();
    let aspect = (pw as f64 - 90.0) / (ph as f64 - 90.0);
    if w / h < aspect {
        let extra = h * aspect - w;
        x0 -= extra / 2.0;
        x1 += extra / 2.0;
    } else {
        let extra = w / aspect - h;
        y0 -= extra / 2.0;
        y1 += extra / 2.0;
    }
    let (ax, ay) = (Axis::for_range(x0, x1, 10), Axis::for_range(y0, y1, 10));
    let mut chart = ChartBuilder::on(area)
        .caption(title, style::title_font(area, title))
        .margin(25)
        .x_label_area_size(45)
        .y_label_area_size(40 + 9 * tick_chars(&ay, y0, y1, 10) as u32)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xfmt, yfmt) = (|v: &f64| ax.tick(*v), |v: &f64| ay.tick(*v));
    chart
        .configure_mesh()
        .x_desc(ax.label("y₀ (transfer, to starboard) [m]"))
        .y_desc(ay.label("x₀ (advance) [m]"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .draw()?;
    Ok(chart)
}

pub(in crate::present::plot) fn draw_track<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    lpp: f64,
    beam: f64,
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let pts: Vec<(f64, f64)> = run.states.iter().map(|s| (s.y0, s.x0)).collect();
    let mut chart = track_chart(area, &pts, lpp, title)?;
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2)))?
        .label("track of the origin")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    // The outline to scale at six instants only.
    let every = (run.states.last().map_or(0.0, |s| s.t) / 5.0).max(1.0);
    for o in track_outlines(run, lpp, beam, every) {
        chart.draw_series(std::iter::once(PathElement::new(o, BLACK.stroke_width(1))))?;
    }
    // Advance and transfer at 90° of heading change, the tactical diameter at 180°:
    // a mark and its dimension lines from the approach course.
    // Located as the measures locate them, so that the legend gives metrics.json's values.
    let red = RGBColor(200, 0, 0);
    for (deg, what) in [(90.0, "advance, transfer"), (180.0, "tactical diameter")] {
        let Some((_, x0, y0)) = crate::simulate::turn_point(run, deg) else {
            continue;
        };
        let (px, py) = (y0, x0);
        chart.draw_series(DashedLineSeries::new(
            [(0.0, py), (px, py)],
            6,
            4,
            red.stroke_width(1),
        ))?;
        if deg == 90.0 {
            chart.draw_series(DashedLineSeries::new(
                [(0.0, 0.0), (0.0, py)],
                6,
                4,
                red.stroke_width(1),
            ))?;
        }
        let text = if deg == 90.0 {
            format!(
                "{what}: {} m, {} m",
                crate::core::text::num_sig(py, 4),
                crate::core::text::num_sig(px.abs(), 4)
            )
        } else {
            format!("{what}: {} m", crate::core::text::num_sig(px.abs(), 4))
        };
        chart
            .draw_series(std::iter::once(Cross::new(
                (px, py),
                6,
                red.stroke_width(2),
            )))?
            .label(text)
            .legend(move |(x, y)| Cross::new((x + 10, y), 5, red.stroke_width(2)));
    }
    // The steady circle: a least-squares circle (Kåsa) through the track once the
    // heading has changed by 270°.
    if let Some((cx, cy, radius)) = steady_circle(run) {
        let circle: Vec<(f64, f64)> = (0..=180)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 180.0;
                (cx + radius * a.cos(), cy + radius * a.sin())
            })
            .collect();
        chart
            .draw_series(DashedLineSeries::new(circle, 10, 6, BLACK.stroke_width(1)))?
            .label(format!(
                "steady circle: diameter {} m",
                crate::core::text::num_sig(2.0 * radius, 4)
            ))
            .legend(|(x, y)| style::dashed_sample(x, y, BLACK.stroke_width(1)));
    }
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (corner, _) = style::place_legend(
        &pts,
        (xr.start, xr.end),
        (yr.start, yr.end),
        style::legend_size(&["tactical diameter: 1000 m"; 3], 15.0, (800.0, 800.0)),
    );
    legend(&mut chart, style::position(corner), 15, 0.8)?;
    area.present()?;
    Ok(())
}

/// The circle (centre y₀, x₀ and radius \[m\]) the track settles on: a least-squares
/// fit (Kåsa) of x² + y² + a x + b y + c = 0 to the states after 270° of heading change;
/// None before that or for a straight track.
pub fn steady_circle(run: &Run) -> Option<(f64, f64, f64)> {
    let psi0 = run.states.first()?.psi;
    let pts: Vec<(f64, f64)> = run
        .states
        .iter()
        .filter(|s| (s.psi - psi0).abs() >= 270f64.to_radians())
        .map(|s| (s.y0, s.x0))
        .collect();
    if pts.len() < 10 {
        return None;
    }
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut rhs = nalgebra::Vector3::<f64>::zeros();
    for &(x, y) in &pts {
        let row = nalgebra::Vector3::new(x, y, 1.0);
        m += row * row.transpose();
        rhs += row * -(x * x + y * y);
    }
    let sol = m.lu().solve(&rhs)?;
    let (cx, cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    let r2 = cx * cx + cy * cy - sol[2];
    (r2 > 0.0 && r2.is_finite()).then(|| (cx, cy, r2.sqrt()))
}

/// Draws the legend of a chart's labelled series in a framed, half-transparent box.
pub(in crate::present::plot) fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
    mix: f64,
) -> Result<(), DrawError>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, size))
        .background_style(WHITE.mix(mix))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// One plotted time history: label, unit, (t, value) points.
pub type History = (&'static str, &'static str, Vec<(f64, f64)>);

/// The time histories plotted: u, v, r, β, δ; with tunnel thrusters also the heading
/// ψ and each device's setting.
pub fn histories(run: &Run) -> Vec<History> {
    let series =
        |f: &dyn Fn(&State) -> f64| run.states.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    let mut out = vec![
        ("u", "m/s", series(&|s| s.u)),
        ("v", "m/s", series(&|s| s.v)),
        ("r", "deg/s", series(&|s| s.r.to_degrees())),
        ("β", "deg", series(&|s| s.drift().to_degrees())),
        ("δ", "deg", series(&|s| s.delta.to_degrees())),
    ];
    if !run.tunnel_settings.is_empty() {
        out.push(("ψ", "deg", series(&|s| s.psi.to_degrees())));
    }
    for (_, settings) in &run.tunnel_settings {
        let points = run.states.iter().zip(settings).map(|(s, x)| (s.t, *x));
        out.push(("tunnel setting", "-", points.collect()));
    }
    out
}

/// Fills `area` white, writes `title` in a 40 px band at the top, returns the rest.
pub(in crate::present::plot) fn white_with_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE)?;
    let (top, rest) = area.split_vertically(40);
    top.titled(title, style::title_font(&top, title))?;
    Ok(rest)
}

pub(in crate::present::plot) fn draw_histories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    title: &str,
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let rest = white_with_title(area, title)?;
    let hs = histories(run);
    let panels = rest.split_evenly((hs.len(), 1));
    let t1 = run.states.last().map_or(1.0, |s| s.t).max(1e-9);
    for (i, ((name, unit, data), panel)) in hs.iter().zip(&panels).enumerate() {
        let (lo, hi) = data
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &(_, y)| (a.min(y), b.max(y)));
        let (lo, hi) = style::padded(lo, hi, 0.08);
        let (ay, ax) = (Axis::for_range(lo, hi, 4), Axis::for_range(0.0, t1, 10));
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .margin_right(30)
            .x_label_area_size(if i + 1 == hs.len() { 40 } else { 20 })
            .y_label_area_size(40 + 8 * tick_chars(&ay, lo, hi, 4) as u32)
            .build_cartesian_2d(0.0..t1, lo..hi)?;
        let (yfmt, xfmt) = (|v: &f64| ay.tick(*v), |v: &f64| ax.tick(*v));
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(ay.label(&format!("{name} [{unit}]")))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .y_labels(4)
            .x_labels(10)
            .y_label_formatter(&yfmt)
            .x_label_formatter(&xfmt);
        if i + 1 == hs.len() {
            // A run without a rudder order (a crab, a device switched on) has no execute.
            let ordered = run.commands.iter().any(|c| *c != 0.0);
            mesh.x_desc(ax.label(if ordered {
                "t after execute (rudder order at t = 0) [s]"
            } else {
                "t [s]"
            }));
        }
        mesh.draw()?;
        chart.draw_series(LineSeries::new(data.iter().copied(), BLUE.stroke_width(2)))?;
    }
    area.present()?;
    Ok(())
}

/// Draws the same plot into `<dir>/<stem>.svg` and `<dir>/<stem>.png` of `size` pixels:
/// `$draw` is called with the drawing area of each backend in turn.
macro_rules! svg_and_png {
    ($dir:expr, $stem:expr, $size:expr, |$area:ident| $draw:expr) => {{
        let svg = $dir.join(format!("{}.svg", $stem));
        {
            let $area = plotters::prelude::IntoDrawingArea::into_drawing_area(
                $crate::present::plot::files::svg_at(&svg, $size)?,
            );
            $draw.map_err(|e| $crate::present::plot::files::not_drawn(&svg, e))?;
        }
        let png = $dir.join(format!("{}.png", $stem));
        {
            let $area = plotters::prelude::IntoDrawingArea::into_drawing_area(
                $crate::present::plot::files::png_at(&png, $size)?,
            );
            $draw.map_err(|e| $crate::present::plot::files::not_drawn(&png, e))?;
        }
        vec![svg, png]
    }};
}
pub(crate) use svg_and_png;

/// Writes `track.svg`, `track.png`, `histories.svg`, `histories.png` into `dir`.
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn maneuver_plots(
    dir: &Path,
    run: &Run,
    lpp: f64,
    beam: f64,
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let mut written = svg_and_png!(dir, "track", (900, 900), |area| draw_track(
        &area, run, lpp, beam, title
    ));
    written.extend(svg_and_png!(dir, "histories", (900, 1100), |area| {
        draw_histories(&area, run, title)
    }));
    Ok(written)
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Small dots (data).
    Points,
    /// Thin line.
    Thin,
    /// Thick line.
    Thick,
    /// Dashed line, stays visible over a solid one.
    Dashed,
    /// A filled, light region: the points go along its lower edge and back along its
    /// upper edge (an uncertainty band).
    Band,
}

/// One curve of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Colour index (0 blue, 1 red, 2 black, 3 green).
    pub color: usize,
}

/// A panel of stacked plots.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y-axis label.
    pub ylabel: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// The widest tick label of an axis over a range \[characters\].
pub(in crate::present::plot) fn tick_chars(axis: &Axis, lo: f64, hi: f64, ticks: usize) -> usize {
    let step = style::nice_step(lo, hi, ticks);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.min(first + 50))
        .map(|k| axis.tick(k as f64 * step).chars().count())
        .max()
        .unwrap_or(1)
}

/// A panel's finite points within its robust y span, its padded x and y ranges, and
/// the number of points beyond the span (named on the axis, not drawn).
pub(in crate::present::plot) struct PanelRanges {
    pts: Vec<(f64, f64)>,
    xr: (f64, f64),
    yr: (f64, f64),
    beyond: usize,
}

pub(in crate::present::plot) fn panel_ranges(panel: &Panel) -> PanelRanges {
    let pts: Vec<(f64, f64)> = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let (x0, x1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &(x, _)| (a.min(x), b.max(x)));
    let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let ((y0, y1), beyond) = style::robust_span(&ys);
    let xr = style::padded(x0, x1, 0.02);
    let yr = style::padded(y0, y1, 0.1);
    let pts = pts
        .into_iter()
        .filter(|p| p.1 >= yr.0 && p.1 <= yr.1)
        .collect();
    PanelRanges {
        pts,
        xr,
        yr,
        beyond,
    }
}

/// A series' sample in the legend at (x, y), drawn as the series is.
pub(in crate::present::plot) fn legend_sample<DB: DrawingBackend>(
    style: Style,
    c: RGBColor,
    x: i32,
    y: i32,
) -> DynElement<'static, DB, (i32, i32)> {
    match style {
        Style::Points => Circle::new((x + 10, y), 3, c.filled()).into_dyn(),
        Style::Dashed => style::dashed_sample(x, y, c.stroke_width(2)).into_dyn(),
        Style::Thin => PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(1)).into_dyn(),
        Style::Thick => PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3)).into_dyn(),
        Style::Band => {
            Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.mix(0.2).filled()).into_dyn()
        }
    }
}

pub(in crate::present::plot) fn draw_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xlabel: &str,
    panels: &[Panel],
) -> Result<(), DrawError>
where
    DB::ErrorType: 'static,
{
    let rest = white_with_title(area, title)?;
    let areas = rest.split_evenly((panels.len(), 1));
    for (i, (panel, a)) in panels.iter().zip(&areas).enumerate() {
        let PanelRanges {
            pts,
            xr,
            yr,
            beyond,
        } = panel_ranges(panel);
        let last = i + 1 == panels.len();
        let labels: Vec<&str> = panel
            .series
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| s.label.as_str())
            .collect();
        let (pw, ph) = a.dim_in_pixel();
        let x_area = if last { 45 } else { 22 };
        let plot = (
            (pw as f64 - 130.0).max(50.0),
            (ph as f64 - 8.0 - x_area as f64).max(30.0),
        );
        let (corner, yr) = if labels.is_empty() {
            (Corner::UpperRight, yr)
        } else {
            style::place_legend(&pts, xr, yr, style::legend_size(&labels, 13.0, plot))
        };
        let ay = Axis::for_range(yr.0, yr.1, 5);
        let ax = Axis::for_range(xr.0, xr.1, 10);
        let y_area = 40 + 8 * tick_chars(&ay, yr.0, yr.1, 5) as u32;
        let mut chart = ChartBuilder::on(a)
            .margin(8)
            .margin_right(30)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        let mut ylabel = ay.label(&panel.ylabel);
        if beyond > 0 {
            ylabel.push_str(&format!(" ({beyond} beyond)"));
        }
        let xdesc = ax.label(xlabel);
        let (yfmt, xfmt) = (|v: &f64| ay.tick(*v), |v: &f64| ax.tick(*v));
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(ylabel.as_str())
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .y_labels(5)
            .x_labels(10)
            .y_label_formatter(&yfmt)
            .x_label_formatter(&xfmt);
        if last {
            mesh.x_desc(xdesc.as_str());
        }
        mesh.draw()?;
        for s in &panel.series {
            let c = style::color(s.color);
            let drawn = match s.style {
                Style::Points => {
                    chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 2, c.filled())))?
                }
                Style::Thin => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(1)))?,
                Style::Thick => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(3)))?,
                Style::Dashed => chart.draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    8,
                    5,
                    c.stroke_width(2),
                ))?,
                Style::Band => chart.draw_series(std::iter::once(Polygon::new(
                    s.points.clone(),
                    c.mix(0.2).filled(),
                )))?,
            };
            // An empty label keeps a series out of the legend; the legend's sample is
            // drawn as the series is.
            if !s.label.is_empty() {
                let style = s.style;
                drawn
                    .label(s.label.as_str())
                    .legend(move |(x, y)| legend_sample(style, c, x, y));
            }
        }
        if !labels.is_empty() {
            legend(&mut chart, style::position(corner), 13, 0.85)?;
        }
    }
    area.present()?;
    Ok(())
}

/// Writes `<stem>.svg` and `<stem>.png` of stacked panels.
///
/// # Errors
/// [`PlotError`] when the figure cannot be drawn or written.
pub fn panels_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    xlabel: &str,
    panels: &[Panel],
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let h = 120 + 300 * panels.len() as u32;
    Ok(svg_and_png!(dir, stem, (1000, h), |area| draw_panels(
        &area, title, xlabel, panels
    )))
}

use plotters::prelude::{
    Cartesian2d, ChartBuilder, ChartContext, Circle, Cross, DashedLineSeries, DrawingArea,
    DrawingBackend, DynElement, FontStyle, LineSeries, PathElement, Polygon, RGBColor, Rectangle,
    SeriesLabelPosition, BLACK, BLUE, WHITE,
};
