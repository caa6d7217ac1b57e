//! A command's `--out` folder, staged and published whole (`pmm::front::folder`): the
//! command writes into the staging folder, its messages name the target, Ctrl-C
//! abandons the staging folder and exits 130, and the folder is published only when
//! the command ends with a status (not an error).

use crate::cli::{CliError, Exit};
use pmm::front::folder::{Interrupt, Shown, Staging};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

/// The folder being staged now: for messages (staging path → target) and for the
/// interrupt handler.
static CURRENT: Mutex<Option<(Shown, Interrupt)>> = Mutex::new(None);

fn current() -> std::sync::MutexGuard<'static, Option<(Shown, Interrupt)>> {
    CURRENT.lock().unwrap_or_else(|e| e.into_inner())
}

/// `path` as it will be once published: a path under the staging folder is shown
/// under the target.
pub fn shown(path: &Path) -> PathBuf {
    match &*current() {
        Some((names, _)) => names.path(path),
        None => path.to_path_buf(),
    }
}

/// `text` with the staging folder written as the target.
pub fn shown_text(text: &str) -> String {
    match &*current() {
        Some((names, _)) => names.text(text),
        None => text.to_string(),
    }
}

/// Installs, once, the handler of SIGINT and SIGTERM: it abandons the folder being
/// staged, says so and exits 130 (143 for SIGTERM).
fn install_interrupt() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
                return;
            };
            std::thread::spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    let handle = current().as_ref().map(|(_, i)| i.clone());
                    match handle {
                        Some(i) if i.abandon() => {
                            eprintln!("interrupted: nothing written to {}", i.target().display())
                        }
                        Some(i) => eprintln!(
                            "interrupted: {} was already published in full",
                            i.target().display()
                        ),
                        None => eprintln!("interrupted"),
                    }
                    std::process::exit(if sig == SIGTERM { 143 } else { 130 });
                }
            });
        }
    });
}

/// The paths on the command line (not the subcommands, not the output folder), for
/// `outputs.json`'s inputs.
fn command_paths(args: &[String]) -> Vec<PathBuf> {
    let skip = if args.get(1).map(String::as_str) == Some("thruster") {
        3
    } else {
        2
    };
    args.iter()
        .skip(skip)
        .filter(|a| !a.starts_with('-'))
        .map(PathBuf::from)
        .filter(|p| p.exists())
        .collect()
}

/// Runs `body` with the folder it writes into: none without `--out`; with one, a
/// staging folder published as `out` when `body` returns a result's status (0, 3 or
/// 4: a partial or flagged result is still a result; 2 with a report of why), and
/// removed when it fails, returns 1, or returns 2 having written nothing, so that
/// `out` is then as it was. Refuses a file, and a folder pmm did not write unless
/// `force`, before `body` runs.
pub fn with_out(
    out: Option<&Path>,
    force: bool,
    body: impl FnOnce(Option<&Path>) -> Result<Exit, CliError>,
) -> Result<Exit, CliError> {
    let Some(target) = out else {
        return body(None);
    };
    let staging = Staging::begin(target, force)?;
    for p in staging.stale_removed() {
        eprintln!(
            "removed {}, left by a run into {} that was killed",
            p.display(),
            target.display()
        );
    }
    install_interrupt();
    *current() = Some((staging.names(), staging.interrupt()));
    // The folder stays current after this returns: the error message printed next
    // names the target, not the staging folder that is then gone. Status 1 says that
    // nothing was written, and so does 2 unless the command wrote a report of why
    // (`pmm run` whose campaign cannot be identified).
    body(Some(staging.dir())).and_then(|status| {
        let empty = std::fs::read_dir(staging.dir()).map_or(true, |mut d| d.next().is_none());
        if matches!(status, Exit::Internal | Exit::Interrupted)
            || (status == Exit::BadInput && empty)
        {
            return Ok(status);
        }
        let args: Vec<String> = std::env::args().collect();
        let inputs = pmm::front::folder::inputs_of(&command_paths(&args), target);
        match staging.publish(&args, &inputs) {
            // The interrupt handler abandoned the folder and is ending the process with
            // its own message: leave it the last word.
            Err(pmm::front::folder::FolderError::Interrupted { .. }) => {
                std::thread::sleep(std::time::Duration::from_secs(5));
                Ok(Exit::Interrupted)
            }
            r => r.map(|_| status).map_err(CliError::from),
        }
    })
}

/// [`with_out`] for a command whose flags hold `--out` (`out(args)`): `body` sees the
/// staging folder in its place.
pub fn staged<A>(
    args: &mut A,
    out: impl Fn(&mut A) -> &mut Option<PathBuf>,
    force: bool,
    body: impl FnOnce(&A) -> Result<Exit, CliError>,
) -> Result<Exit, CliError> {
    let target = out(args).take();
    with_out(target.as_deref(), force, |dir| {
        *out(args) = dir.map(Path::to_path_buf);
        body(args)
    })
}

/// [`with_out`] for a command that always writes a folder.
pub fn with_dir(
    out: &Path,
    force: bool,
    body: impl FnOnce(&Path) -> Result<Exit, CliError>,
) -> Result<Exit, CliError> {
    with_out(Some(out), force, |d| body(d.unwrap_or(out)))
}
