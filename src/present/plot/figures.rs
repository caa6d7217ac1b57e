//! The figures a maneuver names beyond the track and the histories (its
//! [`crate::simulate::maneuvers::Figure`]s), drawn as stacked panels.

use crate::present::plot::draw::panels_plot;
use crate::present::plot::draw::Panel;
use crate::present::plot::draw::PlotError;
use crate::present::plot::draw::Series;
use crate::present::plot::draw::Style;
use std::path::Path;

/// Writes the figures a maneuver is read by (the spiral's r–δ curve, the pull-out's
/// decay of r), each as `<stem>.svg` and `<stem>.png` in `dir`; curves that share a
/// label share a colour and one legend entry.
///
/// # Errors
/// [`PlotError`] when a figure cannot be drawn or written.
pub fn maneuver_figures(
    dir: &Path,
    figures: &[crate::simulate::maneuvers::Figure],
    title: &str,
) -> Result<Vec<std::path::PathBuf>, PlotError> {
    use crate::simulate::maneuvers::Stroke;
    let mut written = Vec::new();
    for f in figures {
        let panels: Vec<Panel> = f
            .panels
            .iter()
            .map(|(ylabel, curves)| {
                // One colour and one legend entry per label: the runs of a curve that
                // share a label are one curve.
                let mut labels: Vec<&str> = Vec::new();
                let series = curves
                    .iter()
                    .map(|c| {
                        let seen = labels.iter().position(|l| *l == c.label);
                        let color = seen.unwrap_or(labels.len());
                        if seen.is_none() {
                            labels.push(&c.label);
                        }
                        Series {
                            label: if seen.is_some() {
                                String::new()
                            } else {
                                c.label.clone()
                            },
                            points: c.points.clone(),
                            style: match c.stroke {
                                Stroke::Points => Style::Points,
                                Stroke::Line => Style::Thin,
                                Stroke::Dashed => Style::Dashed,
                            },
                            color,
                        }
                    })
                    .collect();
                Panel {
                    ylabel: ylabel.clone(),
                    series,
                }
            })
            .collect();
        written.extend(panels_plot(dir, f.stem, title, &f.xlabel, &panels)?);
    }
    Ok(written)
}
