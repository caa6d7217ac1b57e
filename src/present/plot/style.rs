//! The one plot style every figure uses: tick labels in engineering form (the axis
//! label carries the power of ten, `Y′ [×10⁻³]`; no `e0`, no `-0`), axis ranges that
//! survive near-constant channels, and legends placed where they cover no data.

/// The font family name registered for plots.
pub const FONT: &str = "pmm-sans";

/// The font of a figure's title: 20 px, or the largest size down to 11 px at which
/// `title` fits the width of `area` with 10 px to spare on each side (a long title is
/// never clipped at the canvas's edges).
pub fn title_font<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
) -> (&'static str, u32) {
    use plotters::style::IntoFont;
    let room = area.dim_in_pixel().0.saturating_sub(20);
    let fits = |size: u32| {
        area.estimate_text_size(title, &(FONT, size).into_font().into())
            .is_ok_and(|(w, _)| w <= room)
    };
    (FONT, (11..=20).rev().find(|&s| fits(s)).unwrap_or(11))
}

/// A dashed line's sample in a legend at (x, y): three dashes, as the curve is drawn.
pub fn dashed_sample(
    x: i32,
    y: i32,
    style: plotters::style::ShapeStyle,
) -> plotters::element::DashedPathElement<std::vec::IntoIter<(i32, i32)>, i32> {
    plotters::element::DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 4, style)
}

/// The colour of a figure's i-th curve (blue, red, black, green, orange, purple; then
/// again).
pub fn color(i: usize) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    const PALETTE: [RGBColor; 6] = [
        RGBColor(0, 0, 255),
        RGBColor(255, 0, 0),
        RGBColor(0, 0, 0),
        RGBColor(0, 140, 0),
        RGBColor(230, 120, 0),
        RGBColor(140, 0, 160),
    ];
    PALETTE[i % PALETTE.len()]
}

/// How an axis writes its ticks: values divided by 10^`exp` (a multiple of 3, or 0),
/// with `decimals` digits after the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axis {
    /// The power of ten taken into the axis label.
    pub exp: i32,
    /// Digits after the decimal point of every tick.
    pub decimals: usize,
}

/// Superscript digits for `×10⁻³`.
pub fn superscript(n: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(digits[c.to_digit(10).expect("a digit") as usize]);
    }
    s
}

/// The tick step plotters 0.3 takes for a range and at most `ticks` labels: the finest
/// of 10^k, 10^k/2, 10^k/5, ... that still gives no more than `ticks` points (the
/// algorithm of its `compute_f64_key_points`).
pub fn nice_step(lo: f64, hi: f64, ticks: usize) -> f64 {
    let (a, b) = (lo.min(hi), lo.max(hi));
    if !((b - a).is_finite() && b - a > f64::EPSILON) || ticks == 0 {
        return 1.0;
    }
    let rem = |x: f64, m: f64| {
        let r = x - (x / m).floor() * m;
        if (r - m).abs() < f64::EPSILON {
            0.0
        } else {
            r
        }
    };
    let mut scale = 10f64.powf((b - a).log10().floor());
    if 1 + ((b - a) / scale).floor() as usize > ticks {
        scale *= 10.0;
    }
    'outer: for _ in 0..40 {
        let old = scale;
        for nxt in [2.0, 5.0, 10.0] {
            let step = old / nxt;
            let mut left = a - rem(a, step);
            if left < a {
                left += step;
            }
            let right = b - rem(b, step);
            if (1.0 + (right - left) / step).round() as usize > ticks {
                break 'outer;
            }
            scale = step;
        }
    }
    scale
}

impl Axis {
    /// The axis for a range of values shown with at most `ticks` ticks: a power of ten
    /// (a multiple of 3) when the largest |value| is 10⁴ or more, or below 0.1, and
    /// enough decimals to tell neighbouring ticks apart.
    pub fn for_range(lo: f64, hi: f64, ticks: usize) -> Axis {
        let big = lo.abs().max(hi.abs());
        let exp = if big.is_finite() && big > 0.0 && !(0.1..1e4).contains(&big) {
            (big.log10().floor() as i32).div_euclid(3) * 3
        } else {
            0
        };
        let step = nice_step(lo, hi, ticks) / 10f64.powi(exp);
        // Enough decimals for the step: 0.05 → 2, 0.5 → 1 (the 1e-9 guards log10(0.1)).
        let decimals = if step >= 1.0 {
            0
        } else {
            (-step.log10() - 1e-9).ceil() as usize
        };
        Axis {
            exp,
            decimals: decimals.min(12),
        }
    }

    /// A tick label: no exponent, no `-0`, the decimals of the axis.
    pub fn tick(&self, v: f64) -> String {
        let x = v / 10f64.powi(self.exp);
        let s = format!("{:.*}", self.decimals, x);
        let zero = s
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.');
        if zero {
            s.trim_start_matches('-').to_string()
        } else {
            s.replace('-', "−")
        }
    }

    /// `name [unit]` with the power of ten: `Y′ [×10⁻³]`, `N [×10⁶ N·m]`, `u [m/s]`.
    /// A unit of `−` or none means nondimensional.
    pub fn label(&self, name_and_unit: &str) -> String {
        let (name, unit) = match name_and_unit.rsplit_once(" [") {
            Some((n, u)) => (n, u.trim_end_matches(']')),
            None => (name_and_unit, ""),
        };
        let unit = if unit == "−" || unit == "-" {
            ""
        } else {
            unit
        };
        match (self.exp, unit.is_empty()) {
            (0, true) => format!("{name} [−]"),
            (0, false) => format!("{name} [{unit}]"),
            (e, true) => format!("{name} [×10{}]", superscript(e)),
            (e, false) => format!("{name} [×10{} {unit}]", superscript(e)),
        }
    }
}

/// A displayed range for data from `lo` to `hi`: `pad` of the span on each side; a
/// near-constant channel (span below 1e-9 of its size) gets ±1 % of its size, or ±1
/// about zero.
pub fn padded(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let size = lo.abs().max(hi.abs());
    let span = hi - lo;
    if span <= 1e-9 * size || span == 0.0 {
        let half = if size > 0.0 { 0.01 * size } else { 1.0 };
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// The y span to show for values with outliers: when the full span is over 4 times that
/// of the 1st–99th percentiles, the percentile span widened by half of itself on each
/// side, and how many values then lie outside; else the full span.
pub fn robust_span(values: &[f64]) -> ((f64, f64), usize) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return ((-1.0, 1.0), 0);
    }
    v.sort_by(f64::total_cmp);
    let (lo, hi) = (v[0], v[v.len() - 1]);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    let (a, b) = (q(0.01), q(0.99));
    if v.len() < 50 || !(hi - lo > 4.0 * (b - a) && b > a) {
        return ((lo, hi), 0);
    }
    let (a, b) = (a - 0.5 * (b - a), b + 0.5 * (b - a));
    let outside = v.iter().filter(|x| **x < a || **x > b).count();
    ((a, b), outside)
}

/// A corner of the plot area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// Top right.
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

/// Where a legend of `w` × `h` (fractions of the plot area) goes so that it covers no
/// point of `points` in the ranges `x`, `y`: the first free corner, else the upper
/// right with the y range raised until the top band is free. Returns the corner and
/// the y range to draw.
pub fn place_legend(
    points: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    (w, h): (f64, f64),
) -> (Corner, (f64, f64)) {
    let fx = |v: f64| (v - x.0) / (x.1 - x.0);
    let fy = |v: f64| (v - y.0) / (y.1 - y.0);
    let free = |c: Corner| {
        let (x_lo, x_hi) = match c {
            Corner::UpperLeft | Corner::LowerLeft => (0.0, w),
            _ => (1.0 - w, 1.0),
        };
        let (y_lo, y_hi) = match c {
            Corner::LowerLeft | Corner::LowerRight => (0.0, h),
            _ => (1.0 - h, 1.0),
        };
        !points.iter().any(|&(px, py)| {
            let (a, b) = (fx(px), fy(py));
            a >= x_lo && a <= x_hi && b >= y_lo && b <= y_hi
        })
    };
    for c in [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ] {
        if free(c) {
            return (c, y);
        }
    }
    // Raise the top so the band of height h above every point is empty.
    let top = points.iter().fold(f64::MIN, |m, p| m.max(p.1)).max(y.0);
    let span_below = top - y.0;
    let y1 = y.0 + span_below / (1.0 - h).max(0.2) * 1.02;
    (Corner::UpperRight, (y.0, y1.max(y.1)))
}

/// The legend's size as fractions of a plot area of `pw` × `ph` pixels, for labels at
/// `font` px.
pub fn legend_size(labels: &[&str], font: f64, (pw, ph): (f64, f64)) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let w = 30.0 + 0.6 * font * chars + 20.0;
    let h = labels.len() as f64 * (font + 6.0) + 16.0;
    ((w / pw).min(1.0), (h / ph).min(1.0))
}

/// The legend position of a corner.
pub(super) fn position(c: Corner) -> plotters::prelude::SeriesLabelPosition {
    use plotters::prelude::SeriesLabelPosition;
    match c {
        Corner::UpperRight => SeriesLabelPosition::UpperRight,
        Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
        Corner::LowerRight => SeriesLabelPosition::LowerRight,
        Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
    }
}

#[cfg(test)]
mod tests {

    use crate::present::plot::style::{padded, place_legend, robust_span};
    use crate::present::plot::style::{Axis, Corner};

    /// The title of a figure never leaves the canvas: a long one is set smaller until
    /// its measured extent fits, a short one keeps 20 px.
    #[test]
    fn a_long_title_is_set_small_enough_to_fit_the_canvas() {
        use plotters::prelude::{IntoDrawingArea, SVGBackend};
        use plotters::style::IntoFont;
        crate::present::plot::draw::register();
        let mut svg = String::new();
        let area = SVGBackend::with_string(&mut svg, (900, 600)).into_drawing_area();
        let long = "OSV with working tunnel propeller, Fn 0.074 — 30° turning circle to starboard: 95 % band of 1000 samples";
        let (font, size) = super::title_font(&area, long);
        let (w, _) = area
            .estimate_text_size(long, &(font, size).into_font().into())
            .unwrap();
        assert!(size < 20 && w <= 880, "{size} px, {w} px wide");
        assert_eq!(super::title_font(&area, "Mariner — 35° turn").1, 20);
    }
    #[test]
    fn ticks_have_no_exponent_and_no_negative_zero() {
        for (lo, hi, ticks, exp, samples) in [
            (
                -2e-3,
                2e-3,
                5,
                -3,
                vec![(-2e-3, "−2"), (0.0, "0"), (-0.0, "0")],
            ),
            (0.0, 300.0, 6, 0, vec![(300.0, "300"), (50.0, "50")]),
            (-1.5e6, 2.5e6, 5, 6, vec![(1e6, "1"), (-1e6, "−1")]),
            (1e-9, 3e-9, 4, -9, vec![(2e-9, "2")]),
            (1e-9, 3e-9, 9, -9, vec![(2.5e-9, "2.5")]),
            (0.9, 1.1, 4, 0, vec![(1.0, "1.0")]),
            (0.9, 1.1, 6, 0, vec![(0.95, "0.95")]),
            (-1e9, 1e9, 4, 9, vec![(1e9, "1"), (0.0, "0")]),
            (-0.0144, 0.0144, 5, -3, vec![(-0.01, "−10"), (0.005, "5")]),
        ] {
            let a = Axis::for_range(lo, hi, ticks);
            assert_eq!(a.exp, exp, "{lo}..{hi}");
            for (v, want) in samples {
                let s = a.tick(v);
                assert_eq!(s, want, "{lo}..{hi}: {v}");
                assert!(!s.contains('e') && s != "-0" && !s.starts_with("-0"));
            }
        }
    }

    #[test]
    fn labels_carry_the_power_of_ten() {
        let a = Axis {
            exp: -3,
            decimals: 1,
        };
        assert_eq!(a.label("Y′ [−]"), "Y′ [×10⁻³]");
        assert_eq!(
            Axis {
                exp: 6,
                decimals: 0
            }
            .label("N [N·m]"),
            "N [×10⁶ N·m]"
        );
        assert_eq!(
            Axis {
                exp: 0,
                decimals: 0
            }
            .label("u [m/s]"),
            "u [m/s]"
        );
    }

    #[test]
    fn a_few_spikes_do_not_squash_the_plot() {
        let mut v: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.01).sin()).collect();
        v[10] = 1e6;
        v[500] = -1e6;
        let ((a, b), out) = robust_span(&v);
        assert!(a > -2.5 && b < 2.5 && out == 2, "{a} {b} {out}");
        let clean: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.01).sin()).collect();
        assert_eq!(robust_span(&clean).1, 0);
    }

    #[test]
    fn near_constant_ranges_open_up() {
        assert_eq!(padded(0.0, 0.0, 0.1), (-1.0, 1.0));
        let (a, b) = padded(5.0, 5.0, 0.1);
        assert!(a < 5.0 && b > 5.0 && (b - a - 0.1).abs() < 1e-12);
        assert_eq!(padded(0.0, 10.0, 0.1), (-1.0, 11.0));
    }

    #[test]
    fn the_legend_covers_no_point() {
        // A sine over the whole width covers the upper right and the lower left.
        let pts: Vec<(f64, f64)> = (0..200)
            .map(|i| {
                let x = i as f64 / 199.0;
                (x, (std::f64::consts::TAU * x).sin())
            })
            .collect();
        let (x, y) = ((0.0, 1.0), (-1.1, 1.1));
        let (w, h) = (0.3, 0.2);
        let (corner, yr) = place_legend(&pts, x, y, (w, h));
        let inside = |c: Corner, yr: (f64, f64)| {
            pts.iter().any(|&(px, py)| {
                let a = (px - x.0) / (x.1 - x.0);
                let b = (py - yr.0) / (yr.1 - yr.0);
                let in_x = match c {
                    Corner::UpperLeft | Corner::LowerLeft => a <= w,
                    _ => a >= 1.0 - w,
                };
                let in_y = match c {
                    Corner::LowerLeft | Corner::LowerRight => b <= h,
                    _ => b >= 1.0 - h,
                };
                in_x && in_y
            })
        };
        assert!(!inside(corner, yr), "{corner:?} {yr:?}");
        // A cloud everywhere: the range is raised.
        let cloud: Vec<(f64, f64)> = (0..100)
            .flat_map(|i| (0..100).map(move |j| (i as f64 / 99.0, j as f64 / 99.0)))
            .collect();
        let (c, yr) = place_legend(&cloud, (0.0, 1.0), (0.0, 1.0), (w, h));
        assert_eq!(c, Corner::UpperRight);
        assert!(cloud.iter().all(|p| (p.1 - yr.0) / (yr.1 - yr.0) < 1.0 - h));
    }
}
