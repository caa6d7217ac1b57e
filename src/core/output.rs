//! Where pmm's files go. Every file pmm writes passes [`claim`] first: while a thread
//! stages an output folder ([`enter`]), a path that thread writes outside every folder it
//! stages, or one that climbs out of it with `..`, is refused, so that no name formed from an input can put
//! a file beside the folder the user named. The publishing itself (staging, rename,
//! `outputs.json`) is `front::folder`'s.
//!
//! For the fault tests, the environment variable `PMM_FAIL_AT_WRITE=k` makes the k-th
//! claim of the process fail as a full disk would (k counts from 1); unset, it costs
//! one comparison per file.

use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

thread_local! {
    /// The folders this thread is staging now (the writes happen on the thread that
    /// stages; the thread pool only computes). Another thread's files are its own.
    static ROOTS: std::cell::RefCell<Vec<PathBuf>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The writes that failed on this thread: (file, why).
    static FAILED: std::cell::RefCell<Vec<(PathBuf, String)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Notes that writing `path` failed, so that a folder holding it is never published
/// as complete (a stage of `pmm run` that reports the failure and goes on still
/// leaves its folder incomplete).
pub fn failed(path: &Path, why: &str) {
    FAILED.with(|f| f.borrow_mut().push((path.to_path_buf(), why.to_string())));
}

/// The failed writes of this thread below `dir`, in the order they failed.
pub fn failures_in(dir: &Path) -> Vec<(PathBuf, String)> {
    FAILED.with(|f| {
        f.borrow()
            .iter()
            .filter(|(p, _)| p.starts_with(dir))
            .cloned()
            .collect()
    })
}
/// Files claimed so far by this process.
static CLAIMS: AtomicUsize = AtomicUsize::new(0);

/// The write that `PMM_FAIL_AT_WRITE` makes fail, read once.
fn fail_at() -> Option<usize> {
    static AT: OnceLock<Option<usize>> = OnceLock::new();
    *AT.get_or_init(|| {
        std::env::var("PMM_FAIL_AT_WRITE")
            .ok()
            .and_then(|v| v.trim().parse().ok())
    })
}

/// Marks `dir` as a folder this thread stages: from now on [`claim`] on this thread
/// accepts only paths inside it (or inside another folder it stages).
pub fn enter(dir: &Path) {
    ROOTS.with(|r| r.borrow_mut().push(dir.to_path_buf()));
}

/// Ends [`enter`] for `dir`.
pub fn leave(dir: &Path) {
    ROOTS.with(|r| r.borrow_mut().retain(|d| d != dir));
}

/// Checks that pmm may write the file `path`.
///
/// # Errors
/// `PermissionDenied` when this thread stages an output folder and `path` is not
/// inside it (judged on the names: a `..` after the folder counts as outside); the injected
/// failure of `PMM_FAIL_AT_WRITE`.
///
/// ```
/// use std::path::Path;
/// use pmm::core::output::{claim, enter, leave};
/// let dir = Path::new("/tmp/pmm-doc-claim");
/// enter(dir);
/// assert!(claim(&dir.join("tunnel.coefficients.json")).is_ok());
/// assert!(claim(&dir.join("../escaped.json")).is_err());
/// assert!(claim(Path::new("/tmp/elsewhere.json")).is_err());
/// leave(dir);
/// ```
pub fn claim(path: &Path) -> std::io::Result<()> {
    let inside = |root: &PathBuf| {
        path.strip_prefix(root).is_ok_and(|rest| {
            rest.components()
                .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
        })
    };
    let refused = ROOTS.with(|r| {
        let roots = r.borrow();
        !roots.is_empty() && !roots.iter().any(inside)
    });
    if refused {
        return Err(std::io::Error::new(
            std::io::ErrorKind::PermissionDenied,
            format!(
                "{} is outside the output folder, and pmm writes only inside it",
                path.display()
            ),
        ));
    }
    let k = CLAIMS.fetch_add(1, Ordering::SeqCst) + 1;
    if fail_at() == Some(k) {
        let why = format!("write {k} failed (PMM_FAIL_AT_WRITE={k}, a test's injected fault)");
        failed(path, &why);
        return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, why));
    }
    Ok(())
}
