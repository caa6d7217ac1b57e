//! The figures of a comparison of two configurations (thesis Fig. 6.18–6.21): paired
//! records and their difference, both force–velocity polynomials on one plot, the
//! ranked changes of the force contributions and the steady force curves of both sets.

use crate::coefficients::CoefficientFile;
use crate::core::terms::{Force, MotionState};
use crate::studies::compare::{Comparison, TestAmplitudes};

/// The with/without plots of one campaign (Fig. 6.18–6.21): for each test, the first run
/// at U0 of configurations `a` and `b` paired, their record difference B − A over the
/// last period, and for the pure tests both force–velocity polynomials on one plot.
///
/// # Errors
/// [`crate::present::plot::PlotError`] when a figure cannot be drawn or written.
pub fn campaign_plots(
    dir: &std::path::Path,
    camp: &crate::ingest::Campaign,
    report: &crate::identify::IdentifyReport,
    a: &str,
    b: &str,
) -> Result<Vec<std::path::PathBuf>, crate::present::plot::draw::PlotError> {
    let mut out = Vec::new();
    let (lpp, rho) = (camp.ship.lpp, camp.ship.rho);
    let u0 = camp.reference_speed;
    // The first run of each test at U0 in each configuration.
    let run_of = |config: &str, test: crate::core::motion::TestKind| {
        report.runs.iter().find(|r| {
            r.spec.config == config
                && r.spec.motion.kind == test
                && crate::core::motion::same_speed(r.spec.motion.speed, u0)
        })
    };
    for test in [
        crate::core::motion::TestKind::Surge,
        crate::core::motion::TestKind::Sway,
        crate::core::motion::TestKind::Yaw,
        crate::core::motion::TestKind::SwayYaw,
    ] {
        let (Some(ra), Some(rb)) = (run_of(a, test), run_of(b, test)) else {
            continue;
        };
        let title = format!("{test} test: {} − {} over the last period", b, a);
        let mut written = crate::present::plot::draw::panels_plot(
            dir,
            &format!("difference-{test}"),
            &title,
            "t/T [−]",
            &crate::present::plot::panels::difference_panels(ra, rb, lpp, rho),
        )?;
        if let (Some(pa), Some(pb)) = (
            crate::identify::polynomial::polynomial_route(ra, lpp, rho),
            crate::identify::polynomial::polynomial_route(rb, lpp, rho),
        ) {
            let x = match test {
                crate::core::motion::TestKind::Surge => "Δu′ [−]",
                crate::core::motion::TestKind::Sway => "v′ [−]",
                _ => "r′ [−]",
            };
            let title = format!("{test} test: force against velocity, {} and {}", a, b);
            written.extend(crate::present::plot::draw::panels_plot(
                dir,
                &format!("polynomials-{test}"),
                &title,
                x,
                &crate::present::plot::panels::overlay_polynomial_panels(&pa, &pb, a, b),
            )?);
        }
        out.extend(written);
    }
    Ok(out)
}

/// Figures from two coefficient sets alone (no records): the ranked changes of the
/// force contributions with the significance threshold (`force-changes`), and the
/// steady force–velocity curves X′, Y′, N′ of both sets against Δu′, v′ and r′
/// (`curves-u`, `curves-v`, `curves-r`) over the tested range (the wider of the sets'
/// validity envelopes, else ± the default test amplitudes).
///
/// # Errors
/// [`crate::present::plot::PlotError`] when a figure cannot be drawn or written.
pub fn set_plots(
    dir: &std::path::Path,
    a: &CoefficientFile,
    b: &CoefficientFile,
    cmp: &Comparison,
    amp: &TestAmplitudes,
) -> Result<Vec<std::path::PathBuf>, crate::present::plot::draw::PlotError> {
    use crate::present::plot::bars::Bar;
    use crate::present::plot::draw::Panel;
    use crate::present::plot::draw::Series;
    use crate::present::plot::draw::Style;
    let bars: Vec<Bar> = cmp
        .rows
        .iter()
        .filter(|r| r.force_change > 0.0)
        .take(25)
        .map(|r| Bar {
            label: r.name.clone(),
            value: 100.0 * r.force_change,
            highlight: r.significant,
        })
        .collect();
    let mut out = crate::present::plot::bars::bar_chart(
        dir,
        "force-changes",
        &format!("{} against {}: the largest changes", b.name, a.name),
        "change of the force contribution [% of the channel amplitude]",
        &bars,
        Some(100.0 * cmp.threshold),
    )?;
    let range = |pick: fn(&crate::coefficients::Validity) -> Option<[f64; 2]>, half: f64| {
        [a, b]
            .iter()
            .filter_map(|f| f.validity.as_ref().and_then(pick))
            .reduce(|p, q| [p[0].min(q[0]), p[1].max(q[1])])
            .filter(|r| r[1] > r[0])
            .unwrap_or([-half, half])
    };
    let (u0, l) = (a.reference_speed, a.ship.lpp);
    let q = 0.5 * a.ship.rho * u0 * u0 * l * l;
    let (ma, mb) = (a.model(), b.model());
    for (var, xlabel, r) in [
        ("u", "Δu′ [−]", range(|v| v.u, amp.u)),
        ("v", "v′ [−]", range(|v| v.v, amp.v)),
        ("r", "r′ [−]", range(|v| v.r, amp.r)),
    ] {
        let state = |x: f64| {
            let mut s = MotionState::default();
            match var {
                "u" => s.du = x * u0,
                "v" => s.v = x * u0,
                _ => s.r = x * u0 / l,
            }
            s
        };
        let panels: Vec<Panel> = Force::ALL
            .iter()
            .map(|&f| {
                let scale = if f == Force::N { q * l } else { q };
                let curve = |m: &crate::coefficients::Model| -> Vec<(f64, f64)> {
                    (0..=CURVE_POINTS)
                        .map(|i| {
                            let x = r[0] + (r[1] - r[0]) * i as f64 / CURVE_POINTS as f64;
                            (x, m.force(f, &state(x)) / scale)
                        })
                        .collect()
                };
                Panel {
                    ylabel: format!("{}′ [−]", f.letter()),
                    series: vec![
                        Series {
                            label: format!("A: {}", a.name),
                            points: curve(&ma),
                            style: Style::Thick,
                            color: 0,
                        },
                        Series {
                            label: format!("B: {}", b.name),
                            points: curve(&mb),
                            style: Style::Dashed,
                            color: 1,
                        },
                    ],
                }
            })
            .collect();
        out.extend(crate::present::plot::draw::panels_plot(
            dir,
            &format!("curves-{var}"),
            &format!(
                "steady forces against {}, from the derivatives (other velocities zero)",
                xlabel.split(" [").next().unwrap_or(xlabel)
            ),
            xlabel,
            &panels,
        )?);
    }
    Ok(out)
}

/// Intervals each force–velocity curve of the comparison is sampled at: one point
/// about every two pixels of the 880 px plot width, so that a curve is smooth, not a
/// chain of chords.
const CURVE_POINTS: usize = 400;
