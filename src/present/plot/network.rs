//! The thruster network's fit: its data by role and its curves (`pmm thruster train`).

use crate::devices::network::{Network, Role};
use crate::present::plot::draw::panels_plot;
use crate::present::plot::draw::Panel;
use crate::present::plot::draw::PlotError;
use crate::present::plot::draw::Series;
use crate::present::plot::draw::Style;
use std::path::{Path, PathBuf};

/// `network.svg`/`.png` in `dir`, Fig. 4.20-style: the output against the first input,
/// data by role and the network's curve through each distinct combination of the
/// other inputs (at most 12 curves).
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn network_plot(
    dir: &Path,
    net: &Network,
    x: &[Vec<f64>],
    y: &[f64],
    roles: &[Role],
) -> Result<Vec<PathBuf>, PlotError> {
    let pts = |r: Role| -> Vec<(f64, f64)> {
        (0..y.len())
            .filter(|&i| roles[i] == r)
            .map(|i| (x[i][0], y[i]))
            .collect()
    };
    let mut series = Vec::new();
    // One curve per distinct combination of the other inputs.
    let mut combos: Vec<Vec<f64>> = Vec::new();
    for r in x {
        if !combos
            .iter()
            .any(|c| c.iter().zip(&r[1..]).all(|(a, b)| (a - b).abs() < 1e-12))
        {
            combos.push(r[1..].to_vec());
        }
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r[0]), b.max(r[0]))
        });
    for (k, combo) in combos.iter().take(12).enumerate() {
        let curve: Vec<(f64, f64)> = (0..=100)
            .map(|i| {
                let v = lo + (hi - lo) * i as f64 / 100.0;
                let mut row = vec![v];
                row.extend(combo);
                (v, net.predict(&row))
            })
            .collect();
        // One legend entry for the family of curves.
        let label = if k == 0 {
            if combo.is_empty() {
                "network".to_string()
            } else {
                format!("network, one curve per {}", net.inputs[1..].join(", "))
            }
        } else {
            String::new()
        };
        series.push(Series {
            label,
            points: curve,
            style: Style::Thin,
            color: 0,
        });
    }
    for (r, label, color) in [
        (Role::Train, "training data", 2),
        (Role::Validation, "validation data", 3),
        (Role::Test, "test data (hidden)", 1),
    ] {
        let p = pts(r);
        if !p.is_empty() {
            series.push(Series {
                label: label.into(),
                points: p,
                style: Style::Points,
                color,
            });
        }
    }
    panels_plot(
        dir,
        "network",
        &format!("{} by the Bayesian-regularized network", net.output),
        &net.inputs[0],
        &[Panel {
            ylabel: net.output.clone(),
            series,
        }],
    )
}
