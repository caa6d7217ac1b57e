//! Staging a folder beside its target and publishing it with one rename.

use crate::core::text::option_is;
use crate::front::folder::error::{io_at, FolderError};
use crate::front::folder::record::{
    entries_below, input_entries, sync_dir, utc, Build, Outputs, COMMIT, RECORD,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

/// Where a staged folder is. An interrupt waits while the folder is being published
/// (the lock is held from the last check to the rename).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Being written (or published).
    Writing,
    /// In the target's place.
    Published,
    /// Removed: the command failed or was interrupted.
    Abandoned,
}

/// A folder being written aside, published whole by [`Staging::publish`]; dropped
/// unpublished, it is removed and the target stays as it was.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
    started: SystemTime,
    removed: Vec<PathBuf>,
    phase: Arc<Mutex<Phase>>,
}

/// The folders one process has staged, for unique staging names.
static STAGED: AtomicUsize = AtomicUsize::new(0);

/// The hidden name's prefix of every staging folder of `name`.
fn staging_prefix(name: &str) -> String {
    format!(".{name}.pmm-")
}

/// Whether the process `pid` is running (a staging folder of a live run is its own).
#[cfg(unix)]
fn alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: signal 0 sends nothing; it only asks whether the process exists.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Whether the process `pid` is running: elsewhere pmm cannot tell, and keeps the folder.
#[cfg(not(unix))]
fn alive(_pid: u32) -> bool {
    true
}

/// The target's parent folder and its name; `.` and a path ending in `..` are made
/// absolute first, so that the staging folder is beside the folder they name.
fn parent_and_name(target: &Path) -> Result<(PathBuf, String), FolderError> {
    let named = target.file_name().is_some()
        && !matches!(
            target.components().next_back(),
            Some(std::path::Component::ParentDir)
        );
    let full = if named {
        target.to_path_buf()
    } else {
        std::fs::canonicalize(target).map_err(io_at(target, "find the folder"))?
    };
    match (full.parent(), full.file_name()) {
        (Some(p), Some(n)) => {
            let parent = if p.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                p.to_path_buf()
            };
            Ok((parent, n.to_string_lossy().into_owned()))
        }
        _ => Err(FolderError::NotAFolder {
            path: target.to_path_buf(),
            fix: "give a folder below the file system's root".into(),
        }),
    }
}

/// What the target holds that pmm did not write: None when it is absent, empty or a
/// folder pmm published (it has `outputs.json`); else its entry count and one name.
fn foreign(target: &Path) -> Result<Option<(usize, String)>, FolderError> {
    let entries = match std::fs::read_dir(target) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_at(target, "read the folder")(e)),
    };
    let mut names: Vec<String> = entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if names.is_empty() || names.iter().any(|n| n == RECORD) {
        return Ok(None);
    }
    names.sort();
    if published_within(target, &names) {
        return Ok(None);
    }
    Ok(Some((names.len(), names[0].clone())))
}

/// Whether the folder `target`, holding `names`, is part of a folder pmm published
/// (`pmm run`'s `identify/`): an enclosing folder's `outputs.json` lists a file under
/// each of its entries.
fn published_within(target: &Path, names: &[String]) -> bool {
    let Ok(full) = std::fs::canonicalize(target) else {
        return false;
    };
    let mut rel: Vec<String> = Vec::new();
    let mut at = full.as_path();
    while let (Some(parent), Some(name)) = (at.parent(), at.file_name()) {
        rel.insert(0, name.to_string_lossy().into_owned());
        let Ok(text) = std::fs::read_to_string(parent.join(RECORD)) else {
            at = parent;
            continue;
        };
        let Ok(record) = crate::core::strict::from_str::<Outputs>(&text) else {
            return false;
        };
        let prefix = rel.join("/");
        return names.iter().all(|n| {
            let under = format!("{prefix}/{n}");
            record
                .outputs
                .iter()
                .any(|o| o.path == under || o.path.starts_with(&format!("{under}/")))
        });
    }
    false
}

impl Staging {
    /// Stages the folder `target`: checks it (a file is refused; so is a folder holding
    /// files pmm did not write, unless `force`), removes staging folders that killed
    /// runs left beside it, and creates this one. Call it before any computation.
    ///
    /// # Errors
    /// [`FolderError::NotAFolder`], [`FolderError::Foreign`], and
    /// [`FolderError::Io`] when the parent folder or the staging folder cannot be
    /// created.
    pub fn begin(target: &Path, force: bool) -> Result<Staging, FolderError> {
        if target.exists() && !target.is_dir() {
            return Err(FolderError::NotAFolder {
                path: target.to_path_buf(),
                fix: "give a folder (a new one, or one pmm wrote)".into(),
            });
        }
        if !force {
            if let Some((count, example)) = foreign(target)? {
                return Err(FolderError::Foreign {
                    path: target.to_path_buf(),
                    count,
                    example,
                    fix: format!(
                        "give a new folder, or {} to replace the folder and everything in it",
                        option_is("force", "True")
                    ),
                });
            }
        }
        let (parent, name) = parent_and_name(target)?;
        std::fs::create_dir_all(&parent).map_err(io_at(&parent, "create the folder"))?;
        let removed = remove_stale(&parent, &name);
        let n = STAGED.fetch_add(1, Ordering::SeqCst);
        let dir = parent.join(format!(
            "{}{}-{n}",
            staging_prefix(&name),
            std::process::id()
        ));
        std::fs::create_dir(&dir).map_err(io_at(&dir, "create the staging folder"))?;
        crate::core::output::enter(&dir);
        Ok(Staging {
            target: target.to_path_buf(),
            dir,
            started: SystemTime::now(),
            removed,
            phase: Arc::new(Mutex::new(Phase::Writing)),
        })
    }

    /// The folder to write into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The folder the results will be published as.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The staging folders of killed runs into the same target that [`Staging::begin`]
    /// removed.
    pub fn stale_removed(&self) -> &[PathBuf] {
        &self.removed
    }

    /// How messages name the staging folder's paths: as the target's ([`Shown`]).
    pub fn names(&self) -> Shown {
        Shown {
            dir: self.dir.clone(),
            target: self.target.clone(),
        }
    }

    /// A handle an interrupt handler can call from another thread.
    pub fn interrupt(&self) -> Interrupt {
        Interrupt {
            dir: self.dir.clone(),
            target: self.target.clone(),
            phase: Arc::clone(&self.phase),
        }
    }

    /// Writes `outputs.json` (the `command`, and each of `inputs` with every file
    /// below a folder), flushes every file to disk and puts the folder in the target's
    /// place; the previous content of the target is removed. Returns the record.
    ///
    /// # Errors
    /// [`FolderError::Incomplete`] when a file of the folder could not be written (even
    /// if the command went on); [`FolderError::Io`] when a file cannot be read back,
    /// flushed or renamed; [`FolderError::Interrupted`] after an interrupt. The target
    /// is then as it was.
    pub fn publish(self, command: &[String], inputs: &[PathBuf]) -> Result<Outputs, FolderError> {
        if let Some((file, why)) = crate::core::output::failures_in(&self.dir)
            .into_iter()
            .next()
        {
            return Err(FolderError::Incomplete {
                path: self.target.clone(),
                file: self.names().path(&file),
                why,
            });
        }
        let outputs = entries_below(&self.dir, true)?;
        let mut read = Vec::new();
        for p in inputs {
            read.extend(input_entries(p)?);
        }
        let record = Outputs {
            pmm: Build {
                version: env!("CARGO_PKG_VERSION").to_string(),
                commit: COMMIT.to_string(),
            },
            command: command.to_vec(),
            started_utc: utc(self.started),
            finished_utc: utc(SystemTime::now()),
            inputs: read,
            outputs,
        };
        let text = serde_json::to_string_pretty(&record).map_err(|e| FolderError::Io {
            path: self.dir.join(RECORD),
            action: "write the record",
            source: std::io::Error::other(e),
        })? + "\n";
        let rec = self.dir.join(RECORD);
        crate::coefficients::write_atomic(&rec, text.as_bytes())
            .map_err(io_at(&rec, "write the record"))?;
        sync_dir(&self.dir);
        let mut phase = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        if *phase == Phase::Abandoned {
            return Err(FolderError::Interrupted {
                path: self.target.clone(),
            });
        }
        let old = swap(&self.dir, &self.target)?;
        *phase = Phase::Published;
        drop(phase);
        if let Some(old) = old {
            // The previous result, now aside: a failure to remove it leaves a stale
            // folder the next run removes, never a mix in the target.
            let _ = std::fs::remove_dir_all(old);
        }
        if let Ok((parent, _)) = parent_and_name(&self.target) {
            sync_dir(&parent);
        }
        Ok(record)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        crate::core::output::leave(&self.dir);
        let mut phase = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        if *phase == Phase::Writing {
            *phase = Phase::Abandoned;
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// A staging folder's paths as messages name them: under the target they will be
/// published as. The one mapping the command line, the Python package and
/// [`Staging::publish`]'s errors use.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shown {
    dir: PathBuf,
    target: PathBuf,
}

impl Shown {
    /// `path` under the staging folder as it will be once published (under the
    /// target); any other path unchanged. For messages that name written files.
    pub fn path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.dir) {
            Ok(rest) if rest.as_os_str().is_empty() => self.target.clone(),
            Ok(rest) => self.target.join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    /// `text` with the staging folder's path written as the target's.
    pub fn text(&self, text: &str) -> String {
        text.replace(
            &self.dir.display().to_string(),
            &self.target.display().to_string(),
        )
    }
}

/// What an interrupt handler calls: [`Interrupt::abandon`].
#[derive(Debug, Clone)]
pub struct Interrupt {
    dir: PathBuf,
    target: PathBuf,
    phase: Arc<Mutex<Phase>>,
}

impl Interrupt {
    /// Abandons the staged folder unless it is already published (waits while it is
    /// being published): true when nothing was written to the target.
    pub fn abandon(&self) -> bool {
        let mut phase = self.phase.lock().unwrap_or_else(|e| e.into_inner());
        if *phase == Phase::Writing {
            *phase = Phase::Abandoned;
            let _ = std::fs::remove_dir_all(&self.dir);
        }
        *phase == Phase::Abandoned
    }

    /// The folder the results would have been published as.
    pub fn target(&self) -> &Path {
        &self.target
    }
}

/// Removes the staging folders beside `parent/name` whose process is gone.
fn remove_stale(parent: &Path, name: &str) -> Vec<PathBuf> {
    let prefix = staging_prefix(name);
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for e in entries.filter_map(Result::ok) {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&prefix) else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let Some(pid) = pid else { continue };
        if pid == std::process::id() || alive(pid) {
            continue;
        }
        let p = e.path();
        if std::fs::remove_dir_all(&p).is_ok() {
            removed.push(p);
        }
    }
    removed.sort();
    removed
}

/// Puts `staged` at `target`: a plain rename when the target is absent (or an empty
/// folder), else an exchange; returns where the previous result now is.
fn swap(staged: &Path, target: &Path) -> Result<Option<PathBuf>, FolderError> {
    match std::fs::rename(staged, target) {
        Ok(()) => return Ok(None),
        Err(e) if !target.exists() => return Err(io_at(target, "publish the folder")(e)),
        Err(_) => {}
    }
    if exchange(staged, target).is_ok() {
        return Ok(Some(staged.to_path_buf()));
    }
    // No atomic exchange here: the previous result aside, then the new one in place
    // (a kill between the two leaves the target absent, never mixed).
    let aside = PathBuf::from(format!("{}-old", staged.display()));
    std::fs::rename(target, &aside).map_err(io_at(target, "move the previous result aside"))?;
    if let Err(e) = std::fs::rename(staged, target) {
        let _ = std::fs::rename(&aside, target);
        return Err(io_at(target, "publish the folder")(e));
    }
    Ok(Some(aside))
}

/// Exchanges two paths atomically (Linux `renameat2` with `RENAME_EXCHANGE`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let ca = std::ffi::CString::new(a.as_os_str().as_bytes())?;
    let cb = std::ffi::CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: two valid NUL-terminated paths relative to the working directory.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// No atomic exchange on this system.
#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}
