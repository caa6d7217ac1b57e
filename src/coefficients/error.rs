//! Why a coefficient file cannot be read, and why an output file cannot be written
//! (the writer that never leaves a half-written file is here too).

use std::io::Write;
use std::path::{Path, PathBuf};

/// A coefficient file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CoefficientError {
    /// I/O.
    #[error("{path}: cannot read: {}", crate::core::strict::io_text(source))]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// JSON syntax or shape, a duplicated or unknown key.
    #[error("{path}: not a coefficient file: {source}")]
    Json {
        /// File.
        path: PathBuf,
        /// Where and why.
        source: crate::core::strict::JsonProblem,
    },
    /// Something wrong inside.
    #[error("{path}: {what}; fix: {fix}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong.
        what: String,
        /// How to fix it.
        fix: String,
    },
}

/// The [`CoefficientError::Invalid`] maker of one file.
pub(in crate::coefficients) fn invalid_in(
    path: &Path,
) -> impl Fn(String, &str) -> CoefficientError + '_ {
    move |what, fix| CoefficientError::Invalid {
        path: path.into(),
        what,
        fix: fix.into(),
    }
}

/// An output file or folder that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot write: {}", path.display(), crate::core::strict::io_text(source))]
pub struct WriteError {
    /// File or folder.
    pub path: PathBuf,
    /// Cause.
    pub source: std::io::Error,
}

impl WriteError {
    /// The `map_err` of writing `path`.
    pub fn at(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
        move |source| WriteError {
            path: path.into(),
            source,
        }
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename, so that a reader
/// never sees a half-written file and a failure leaves none behind.
///
/// # Errors
/// The file system's, and [`crate::core::output::claim`]'s refusal of a path outside
/// the output folder being staged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::core::output::claim(path)?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = &result {
        let _ = std::fs::remove_file(&tmp);
        crate::core::output::failed(path, &crate::core::strict::io_text(e));
    }
    result
}

impl crate::core::problem::Explain for CoefficientError {
    fn kind(&self) -> &'static str {
        "coefficients"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        match self {
            CoefficientError::Io { path, .. } | CoefficientError::Json { path, .. } => {
                crate::core::problem::Facts::file(path)
            }
            CoefficientError::Invalid { path, fix, .. } => crate::core::problem::Facts {
                fix: Some(fix.clone()),
                ..crate::core::problem::Facts::file(path)
            },
        }
    }
}

impl crate::core::problem::Explain for WriteError {
    fn kind(&self) -> &'static str {
        "write"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        crate::core::problem::Facts::file(&self.path)
    }
}
