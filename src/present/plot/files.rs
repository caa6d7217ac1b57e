//! Where a figure is drawn: its two files (each passes `core::output::claim` before
//! plotters opens it) and the errors of drawing.

use std::path::Path;

/// Plot errors.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw the plot: {message}")]
pub struct PlotError {
    /// File.
    pub path: String,
    /// Cause.
    pub message: String,
}

/// Why plotters could not draw into a backend (its message, which names the cause: a
/// file that cannot be written, a coordinate the backend refuses).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct DrawError {
    /// The backend's message.
    pub message: String,
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for DrawError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        DrawError {
            message: e.to_string(),
        }
    }
}

pub(in crate::present::plot) fn perr(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The error of a figure that could not be drawn into `path`; the file counts as a
/// failed write (`core::output::failed`), so its folder is not published as complete.
pub fn not_drawn(path: &Path, e: impl std::fmt::Display) -> PlotError {
    let e = perr(path, e);
    crate::core::output::failed(path, &e.message);
    e
}

/// The SVG backend of `path`, once pmm may write it.
///
/// # Errors
/// [`PlotError`] when `path` is outside the output folder being staged.
pub fn svg_at(
    path: &Path,
    size: (u32, u32),
) -> Result<plotters::prelude::SVGBackend<'_>, PlotError> {
    crate::core::output::claim(path).map_err(|e| perr(path, crate::core::strict::io_text(&e)))?;
    Ok(plotters::prelude::SVGBackend::new(path, size))
}

/// The PNG backend of `path`, once pmm may write it.
///
/// # Errors
/// [`PlotError`] when `path` is outside the output folder being staged.
pub fn png_at(
    path: &Path,
    size: (u32, u32),
) -> Result<plotters::prelude::BitMapBackend<'_>, PlotError> {
    crate::core::output::claim(path).map_err(|e| perr(path, crate::core::strict::io_text(&e)))?;
    Ok(plotters::prelude::BitMapBackend::new(path, size))
}

impl crate::core::problem::Explain for PlotError {
    fn kind(&self) -> &'static str {
        "write"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        crate::core::problem::Facts {
            file: Some(self.path.clone()),
            ..crate::core::problem::Facts::default()
        }
    }
}
