//! What can go wrong with an output folder.

use crate::core::strict::io_text;
use std::path::{Path, PathBuf};

/// Why an output folder cannot be staged, published or verified.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// The target is a file.
    #[error("{}: is a file, and the results are a folder of files; fix: {fix}", path.display())]
    NotAFolder {
        /// The target.
        path: PathBuf,
        /// What to do.
        fix: String,
    },
    /// The target holds files pmm did not write.
    #[error("{}: holds {count} {} pmm did not write ({}{example}), and publishing would delete {}; fix: {fix}", path.display(), if *count == 1 { "entry" } else { "entries" }, if *count == 1 { "" } else { "among them " }, if *count == 1 { "it" } else { "them" })]
    Foreign {
        /// The target.
        path: PathBuf,
        /// Its entries.
        count: usize,
        /// One of them.
        example: String,
        /// What to do.
        fix: String,
    },
    /// A file-system operation failed.
    #[error("{}: cannot {action}: {}", path.display(), io_text(source))]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What pmm was doing.
        action: &'static str,
        /// The cause.
        source: std::io::Error,
    },
    /// A file of the folder could not be written.
    #[error("{}: not written, because {} could not be written: {why}; fix: {fix}", path.display(), file.display(), fix = self.fix_text())]
    Incomplete {
        /// The target.
        path: PathBuf,
        /// The first file that failed.
        file: PathBuf,
        /// Why.
        why: String,
    },
    /// The command was interrupted before the folder was published.
    #[error("interrupted: nothing written to {}", path.display())]
    Interrupted {
        /// The target.
        path: PathBuf,
    },
    /// A folder to verify has no readable `outputs.json`.
    #[error("{}: {message}; fix: {fix}", path.display())]
    Record {
        /// The record's path.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
        /// What to do.
        fix: String,
    },
}

pub(in crate::front::folder) fn io_at<'a>(
    path: &'a Path,
    action: &'static str,
) -> impl FnOnce(std::io::Error) -> FolderError + 'a {
    move |source| FolderError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

impl FolderError {
    /// What to do, as data (None: an error of the file system, or an interruption).
    pub fn fix(&self) -> Option<String> {
        match self {
            FolderError::NotAFolder { fix, .. }
            | FolderError::Foreign { fix, .. }
            | FolderError::Record { fix, .. } => Some(fix.clone()),
            FolderError::Incomplete { .. } => Some(
                "free space or permissions there and run the command again (the folder is as it was)".into(),
            ),
            FolderError::Io { .. } | FolderError::Interrupted { .. } => None,
        }
    }

    /// The fix of a variant that has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for FolderError {
    fn kind(&self) -> &'static str {
        "folder"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        let path = match self {
            FolderError::NotAFolder { path, .. }
            | FolderError::Foreign { path, .. }
            | FolderError::Io { path, .. }
            | FolderError::Incomplete { path, .. }
            | FolderError::Interrupted { path }
            | FolderError::Record { path, .. } => path,
        };
        crate::core::problem::Facts {
            fix: self.fix(),
            ..crate::core::problem::Facts::file(path)
        }
    }
}
