//! The `pmm` binary's commands, one file each; `main.rs` holds the command line and the
//! dispatch. Every command parses its flags, calls the library and prints; no physics
//! lives here.

pub mod args;
pub mod command;
pub mod compare;
pub mod folder;
pub mod free;
pub mod identify;
pub mod inspect;
pub mod plan;
pub mod plot;
pub mod reduce;
pub mod replace;
pub mod run;
pub mod scale;
pub mod sensitivity;
pub mod simulate;
pub mod study;
pub mod synth;
pub mod thruster;
pub mod tunnel;
pub mod uncertainty;
pub mod validate;
pub mod verify;

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub use args::{load_models, read_models, sim_setup, Format, SimArgs};

/// The exit statuses (README, "Exit statuses").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Everything ran and is valid.
    Ok = 0,
    /// An I/O or internal error.
    Internal = 1,
    /// The input is wrong (nothing written).
    BadInput = 2,
    /// Some runs or stages failed; what the others determine was written.
    Partial = 3,
    /// A result is not valid (a diverged maneuver): written, flagged, not used.
    Invalid = 4,
    /// Interrupted (Ctrl-C): nothing written.
    Interrupted = 130,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        ExitCode::from(e as u8)
    }
}

/// What a command fails with. The library's typed errors pass through unchanged (with
/// their file, row, value and fix); `Flag` is a flag or flag combination that is wrong;
/// `Write` an output that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A flag's value, or a combination of flags, that cannot be used; says what to write.
    #[error("{0}")]
    Flag(pmm::core::problem::Problem),
    /// An output file or folder that could not be written.
    #[error("{}: {source}", path.display())]
    Write {
        /// File or folder.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Several errors (e.g. every bad run of a campaign), one per line.
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
    Many(Vec<CliError>),
    #[error(transparent)]
    Ingest(Box<pmm::ingest::IngestError>),
    #[error(transparent)]
    Identify(Box<pmm::identify::IdentifyError>),
    #[error(transparent)]
    Coefficients(Box<pmm::coefficients::CoefficientError>),
    #[error(transparent)]
    Merge(Box<pmm::coefficients::MergeError>),
    #[error(transparent)]
    Simulate(Box<pmm::simulate::SimError>),
    #[error(transparent)]
    Sensitivity(Box<pmm::studies::sensitivity::SensitivityError>),
    #[error(transparent)]
    Reduce(Box<pmm::studies::reduce::ReduceError>),
    #[error(transparent)]
    Synth(Box<pmm::identify::synth::SynthError>),
    #[error(transparent)]
    Network(Box<pmm::devices::network::NetworkError>),
    #[error(transparent)]
    Plot(Box<pmm::present::plot::PlotError>),
    #[error(transparent)]
    Pipeline(Box<pmm::pipeline::PipelineError>),
    #[error(transparent)]
    Scale(Box<pmm::studies::scale::ScaleError>),
    #[error(transparent)]
    Uncertainty(Box<pmm::studies::uncertainty::UncertaintyError>),
    #[error(transparent)]
    Setup(Box<pmm::simulate::setup::SetupError>),
    #[error(transparent)]
    Calibration(Box<pmm::coefficients::CalibrationError>),
    #[error(transparent)]
    Folder(Box<pmm::front::folder::FolderError>),
    #[error(transparent)]
    Plan(Box<pmm::studies::plan::PlanError>),
}

/// `From` each library error (boxed: the errors carry file, row and value, and a
/// command's `Result` stays small).
macro_rules! boxed_from {
    ($($variant:ident: $t:ty),* $(,)?) => {
        $(impl From<$t> for CliError {
            fn from(e: $t) -> Self {
                CliError::$variant(Box::new(e))
            }
        })*
    };
}

boxed_from!(
    Ingest: pmm::ingest::IngestError,
    Identify: pmm::identify::IdentifyError,
    Coefficients: pmm::coefficients::CoefficientError,
    Merge: pmm::coefficients::MergeError,
    Simulate: pmm::simulate::SimError,
    Sensitivity: pmm::studies::sensitivity::SensitivityError,
    Reduce: pmm::studies::reduce::ReduceError,
    Synth: pmm::identify::synth::SynthError,
    Network: pmm::devices::network::NetworkError,
    Plot: pmm::present::plot::PlotError,
    Pipeline: pmm::pipeline::PipelineError,
    Scale: pmm::studies::scale::ScaleError,
    Uncertainty: pmm::studies::uncertainty::UncertaintyError,
    Setup: pmm::simulate::setup::SetupError,
    Calibration: pmm::coefficients::CalibrationError,
    Folder: pmm::front::folder::FolderError,
    Plan: pmm::studies::plan::PlanError,
);

impl From<pmm::coefficients::WriteError> for CliError {
    fn from(e: pmm::coefficients::WriteError) -> Self {
        CliError::Write {
            path: e.path,
            source: e.source,
        }
    }
}

impl From<Vec<pmm::ingest::IngestError>> for CliError {
    fn from(v: Vec<pmm::ingest::IngestError>) -> Self {
        CliError::Many(v.into_iter().map(CliError::from).collect())
    }
}

impl From<Vec<pmm::identify::IdentifyError>> for CliError {
    fn from(v: Vec<pmm::identify::IdentifyError>) -> Self {
        CliError::Many(v.into_iter().map(CliError::from).collect())
    }
}

impl CliError {
    /// The exit status: 1 when an output could not be written, 4 when a study has no
    /// valid result, 130 when interrupted, else 2 (bad input).
    pub fn exit(&self) -> Exit {
        match self {
            CliError::Write { .. } => Exit::Internal,
            CliError::Folder(e) => match **e {
                pmm::front::folder::FolderError::Io { .. }
                | pmm::front::folder::FolderError::Incomplete { .. } => Exit::Internal,
                pmm::front::folder::FolderError::Interrupted { .. } => Exit::Interrupted,
                _ => Exit::BadInput,
            },
            CliError::Many(v) if v.iter().all(|e| matches!(e, CliError::Write { .. })) => {
                Exit::Internal
            }
            // The input was fine; the maneuver it asks for has no valid result.
            CliError::Uncertainty(e)
                if matches!(
                    **e,
                    pmm::studies::uncertainty::UncertaintyError::NominalDiverged(_)
                        | pmm::studies::uncertainty::UncertaintyError::NoUsableSample { .. }
                ) =>
            {
                Exit::Invalid
            }
            _ => Exit::BadInput,
        }
    }
}

/// A flag error: the text says what is wrong and what to write.
pub fn flag(message: impl Into<pmm::core::problem::Problem>) -> CliError {
    CliError::Flag(message.into())
}

/// The `Write` error of `path`, for `map_err`.
pub fn write_error<P: AsRef<Path> + ?Sized>(path: &P) -> impl FnOnce(std::io::Error) -> CliError {
    let path = path.as_ref().to_path_buf();
    move |source| CliError::Write { path, source }
}

/// Creates the folder `dir` (and its parents).
pub fn create_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(write_error(&dir))
}

/// The value of an `--out` that names a folder: refused when it names a file, so that
/// nothing is computed for results that could not be written (clap exits with 2).
pub fn out_folder(s: &str) -> Result<PathBuf, String> {
    let p = PathBuf::from(s);
    if p.exists() && !p.is_dir() {
        return Err(format!(
            "{s} is a file, and the results are a folder of files; give a folder (a new one, or one pmm wrote)"
        ));
    }
    Ok(p)
}

/// Writes `text` to `dir/name` atomically; returns the path.
pub fn write_file(dir: &Path, name: &str, text: &str) -> Result<PathBuf, CliError> {
    let p = dir.join(name);
    pmm::coefficients::write_atomic(&p, flags(text).as_bytes()).map_err(write_error(&p))?;
    Ok(p)
}

/// Exit status 0, or the error on stderr and its status.
pub fn exit_with(r: Result<(), CliError>) -> ExitCode {
    exit_status(r.map(|()| Exit::Ok))
}

/// The command's own status, or the error on stderr and its status (2: bad input; 1: an
/// output could not be written).
pub fn exit_status(r: Result<Exit, CliError>) -> ExitCode {
    match r {
        Ok(e) => e.into(),
        Err(e) => {
            eprintln!("error: {}", crate::cli::people(&e.to_string()));
            e.exit().into()
        }
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal): `what [===>  ] k/n (eta)`.
pub fn bar(n: u64, what: &str) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(n);
        b.set_style(
            ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({eta})")
                .expect("template")
                .progress_chars("=> "),
        );
        b.set_message(what.to_string());
        b
    } else {
        ProgressBar::hidden()
    }
}

/// A library message for the command line's reader: the options it names spelled as
/// flags (`⟨trim=False⟩` as `--no-trim`), no OS error codes.
pub fn people(message: &str) -> String {
    let message = folder::shown_text(message);
    pmm::front::options::for_people(&message, pmm::front::options::Front::Flags)
}

/// `text` with the options that library messages name spelled as flags.
pub fn flags(text: &str) -> String {
    pmm::front::options::render(text, pmm::front::options::Front::Flags)
}
