//! A free-running validation written whole: `summary.json`, `summary.csv`,
//! `summary.md`, each record's histories and track against every model, and the
//! overshoot parity plot (`pmm validate --out`, `pmm.validate(out=...)`).

use crate::present::plot::{parity_plot, validation_plots, ParityPoint, PlotError};
use crate::studies::free::{maneuver_text, Validation};
use std::path::{Path, PathBuf};

/// Why a validation could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// A file or the folder.
    #[error("{}: cannot write: {}", path.display(), crate::core::strict::io_text(source))]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Writes the validation into `dir` (created); `manifest` names the records' manifest
/// in `summary.json`; `render` turns library text into the front end's (its options
/// spelled). Returns the files written, in order.
///
/// # Errors
/// A file or a figure that cannot be written.
pub fn write(
    dir: &Path,
    v: &Validation,
    manifest: &Path,
    render: &dyn Fn(&str) -> String,
) -> Result<Vec<PathBuf>, WriteError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| WriteError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut json = v.to_json();
    json["manifest"] = serde_json::json!(manifest.display().to_string());
    let text = serde_json::to_string_pretty(&json).expect("a validation serializes") + "\n";
    let mut written = Vec::new();
    for (name, body) in [
        ("summary.json", text),
        ("summary.csv", v.to_csv()),
        ("summary.md", v.to_markdown()),
    ] {
        let p = dir.join(name);
        crate::coefficients::write_atomic(&p, render(&body).as_bytes()).map_err(io(&p))?;
        written.push(p);
    }
    let mut parity = Vec::new();
    for r in &v.records {
        let runs: Vec<(&str, &crate::simulate::Run)> = r
            .scores
            .iter()
            .map(|s| (s.model.as_str(), &s.run))
            .collect();
        let title = format!("{} — {}", r.id, maneuver_text(&r.maneuver));
        written.extend(validation_plots(dir, &r.id, &r.measured, &runs, &title)?);
        for s in &r.scores {
            for (k, group) in ["first overshoot", "second overshoot"]
                .into_iter()
                .enumerate()
            {
                let m = r.measured_overshoots.get(k).map(|o| o.0);
                let p = s.overshoots.get(k).map(|o| o.0);
                if let (Some(m), Some(p)) = (m, p) {
                    parity.push(ParityPoint {
                        model: s.model.clone(),
                        group: group.into(),
                        measured: m,
                        predicted: p,
                    });
                }
            }
        }
    }
    if !parity.is_empty() {
        written.extend(parity_plot(
            dir,
            "overshoots-parity",
            "zig-zag overshoots: measured and predicted",
            "deg",
            &parity,
        )?);
    }
    Ok(written)
}

impl crate::core::problem::Explain for WriteError {
    fn kind(&self) -> &'static str {
        "write"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            WriteError::Io { path, .. } => crate::core::problem::Facts::file(path),
            WriteError::Plot(e) => crate::core::problem::Explain::facts(e),
        }
    }
}
