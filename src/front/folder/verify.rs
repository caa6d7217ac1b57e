//! `pmm verify`: a folder checked against its `outputs.json`.

use crate::front::folder::error::{io_at, FolderError};
use crate::front::folder::record::{digest, entries_below, Outputs, RECORD};
use std::path::Path;

/// One difference between a folder and its `outputs.json`.
#[derive(Debug, Clone, PartialEq)]
pub enum Difference {
    /// A listed file is missing.
    Missing(String),
    /// A listed file's content differs.
    Changed {
        /// The file.
        path: String,
        /// Its size now and as recorded \[bytes\].
        bytes: (u64, u64),
    },
    /// A file the record does not list (not written by the command that wrote it).
    Unlisted(String),
    /// A listed folder that a later command published anew (it holds its own
    /// `outputs.json`, which `pmm verify` checks on its own).
    Replaced(String),
}

/// The folder of `rel` (a listed output path) that holds its own record, if any.
fn nested_record(dir: &Path, rel: &str) -> Option<String> {
    let parts: Vec<&str> = rel.split('/').collect();
    (1..parts.len()).find_map(|k| {
        let folder = parts[..k].join("/");
        dir.join(&folder).join(RECORD).is_file().then_some(folder)
    })
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Difference::Missing(p) => write!(f, "{p}: missing"),
            Difference::Changed { path, bytes } if bytes.0 == bytes.1 => {
                write!(f, "{path}: changed ({} bytes, other content)", bytes.0)
            }
            Difference::Changed { path, bytes } => write!(
                f,
                "{path}: changed ({} bytes, {} recorded)",
                bytes.0, bytes.1
            ),
            Difference::Unlisted(p) => {
                write!(f, "{p}: not written by the command that wrote the folder")
            }
            Difference::Replaced(p) => write!(
                f,
                "{p}/: replaced by a later command (check it with pmm verify on it)"
            ),
        }
    }
}

/// A folder checked against its `outputs.json`.
#[derive(Debug, Clone)]
pub struct Verified {
    /// The record.
    pub record: Outputs,
    /// Every output that differs, is missing or is not listed; empty when the folder
    /// is as published.
    pub differences: Vec<Difference>,
    /// The inputs that changed or are gone since (for information: a result stays what
    /// its inputs were).
    pub inputs_changed: Vec<String>,
}

/// Checks the folder `dir` against its `outputs.json`: every listed file present with
/// its size and SHA-256, no other file (folders with their own `outputs.json` are
/// another command's result and are left out).
///
/// # Errors
/// [`FolderError::Record`] when `outputs.json` is missing or is not pmm's record;
/// [`FolderError::Io`] when a file cannot be read.
pub fn verify(dir: &Path) -> Result<Verified, FolderError> {
    let rec = dir.join(RECORD);
    let text = match std::fs::read_to_string(&rec) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(FolderError::Record {
                path: rec,
                message: "no such file, so this is not a folder pmm published".into(),
                fix: "give a folder a pmm command wrote with its --out (or out=)".into(),
            })
        }
        Err(e) => return Err(io_at(&rec, "read the record")(e)),
    };
    let record: Outputs =
        crate::core::strict::from_str(&text).map_err(|e| FolderError::Record {
            path: rec.clone(),
            message: format!("not pmm's record of an output folder: {e}"),
            fix: "restore the file the command wrote, or run the command again".into(),
        })?;
    let found = entries_below(dir, false)?;
    let mut differences = Vec::new();
    let mut replaced: Vec<String> = Vec::new();
    for want in &record.outputs {
        // A listed file under a folder that now holds its own record: a later command
        // replaced that folder (`pmm identify --out out/identify` after `pmm run`).
        let nested = nested_record(dir, &want.path);
        if let Some(folder) = nested {
            if !replaced.contains(&folder) {
                differences.push(Difference::Replaced(folder.clone()));
                replaced.push(folder);
            }
            continue;
        }
        match found.iter().find(|f| f.path == want.path) {
            None => differences.push(Difference::Missing(want.path.clone())),
            Some(f) if f.sha256 != want.sha256 || f.bytes != want.bytes => {
                differences.push(Difference::Changed {
                    path: want.path.clone(),
                    bytes: (f.bytes, want.bytes),
                })
            }
            Some(_) => {}
        }
    }
    for f in &found {
        if !record.outputs.iter().any(|w| w.path == f.path) {
            differences.push(Difference::Unlisted(f.path.clone()));
        }
    }
    let mut inputs_changed = Vec::new();
    for i in &record.inputs {
        let now = digest(Path::new(&i.path), false).ok();
        if now
            .as_ref()
            .is_none_or(|(b, h)| *b != i.bytes || *h != i.sha256)
        {
            inputs_changed.push(i.path.clone());
        }
    }
    Ok(Verified {
        record,
        differences,
        inputs_changed,
    })
}
