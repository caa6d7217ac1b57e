//! Plots (plotters, SVG and PNG). Text is drawn with DejaVu Sans embedded in the binary
//! (`assets/DejaVuSans.ttf`, Bitstream Vera licence), so plots render on a machine
//! without system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::simulate::{Run, State};

/// The font family name registered for plots.
pub const FONT: &str = "pmm-sans";

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            if plotters::style::register_font(FONT, style, FONT_BYTES).is_err() {
                unreachable!("the embedded DejaVu Sans parses");
            }
        }
    });
}

/// Plot errors.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw the plot: {message}")]
pub struct PlotError {
    /// File.
    pub path: String,
    /// Cause.
    pub message: String,
}

fn perr(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The ship's outline (a waterline of a pointed bow, parallel body and a transom) in
/// earth axes at a state: points (east y0, north x0) [m].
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

fn draw_track<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    lpp: f64,
    beam: f64,
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let pts: Vec<(f64, f64)> = run.states.iter().map(|s| (s.y0, s.x0)).collect();
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    let pad = lpp;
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
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(25)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("y₀ (transfer, to starboard) [m]")
        .y_desc("x₀ (advance) [m]")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), BLUE.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label("track of the origin")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    let every = (run.states.last().map_or(0.0, |s| s.t) / 12.0).max(1.0);
    for o in track_outlines(run, lpp, beam, every) {
        chart
            .draw_series(std::iter::once(PathElement::new(o, BLACK.stroke_width(1))))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

/// One plotted time history: label, unit, (t, value) points.
pub type History = (&'static str, &'static str, Vec<(f64, f64)>);

/// The time histories plotted.
pub fn histories(run: &Run) -> Vec<History> {
    let series =
        |f: &dyn Fn(&State) -> f64| run.states.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    vec![
        ("u", "m/s", series(&|s| s.u)),
        ("v", "m/s", series(&|s| s.v)),
        ("r", "deg/s", series(&|s| s.r.to_degrees())),
        ("β", "deg", series(&|s| s.drift().to_degrees())),
        ("δ", "deg", series(&|s| s.delta.to_degrees())),
    ]
}

fn draw_histories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    run: &Run,
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, rest) = area.split_vertically(40);
    top.titled(title, (FONT, 20)).map_err(|e| e.to_string())?;
    let hs = histories(run);
    let panels = rest.split_evenly((hs.len(), 1));
    let t1 = run.states.last().map_or(1.0, |s| s.t).max(1e-9);
    for (i, ((name, unit, data), panel)) in hs.iter().zip(&panels).enumerate() {
        let (lo, hi) = data
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &(_, y)| (a.min(y), b.max(y)));
        let span = (hi - lo).max(1e-6 * hi.abs().max(1.0));
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .margin_right(30)
            .x_label_area_size(if i + 1 == hs.len() { 40 } else { 20 })
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t1, (lo - 0.08 * span)..(hi + 0.08 * span))
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(format!("{name} [{unit}]"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .y_labels(4);
        if i + 1 == hs.len() {
            mesh.x_desc("t [s]");
        }
        mesh.draw().map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(data.iter().copied(), BLUE.stroke_width(2)))
            .map_err(|e| e.to_string())?;
    }
    area.present().map_err(|e| e.to_string())
}

/// Writes `track.svg`, `track.png`, `histories.svg`, `histories.png` into `dir`.
pub fn maneuver_plots(
    dir: &Path,
    run: &Run,
    lpp: f64,
    beam: f64,
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    register();
    let mut written = Vec::new();
    let track_svg = dir.join("track.svg");
    draw_track(
        &SVGBackend::new(&track_svg, (900, 900)).into_drawing_area(),
        run,
        lpp,
        beam,
        title,
    )
    .map_err(|e| perr(&track_svg, e))?;
    written.push(track_svg);
    let track_png = dir.join("track.png");
    draw_track(
        &BitMapBackend::new(&track_png, (900, 900)).into_drawing_area(),
        run,
        lpp,
        beam,
        title,
    )
    .map_err(|e| perr(&track_png, e))?;
    written.push(track_png);
    let h_svg = dir.join("histories.svg");
    draw_histories(
        &SVGBackend::new(&h_svg, (900, 1100)).into_drawing_area(),
        run,
        title,
    )
    .map_err(|e| perr(&h_svg, e))?;
    written.push(h_svg);
    let h_png = dir.join("histories.png");
    draw_histories(
        &BitMapBackend::new(&h_png, (900, 1100)).into_drawing_area(),
        run,
        title,
    )
    .map_err(|e| perr(&h_png, e))?;
    written.push(h_png);
    Ok(written)
}
