//! The `pmm` binary's commands, one file each; `main.rs` holds the command line and the
//! dispatch. Every command parses its flags, calls the library and prints; no physics
//! lives here.

pub mod args;
pub mod compare;
pub mod identify;
pub mod inspect;
pub mod plot;
pub mod reduce;
pub mod replace;
pub mod run;
pub mod sensitivity;
pub mod simulate;
pub mod study;
pub mod synth;
pub mod thruster;

use std::io::IsTerminal;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};

pub use args::*;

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
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        ExitCode::from(e as u8)
    }
}

/// Exit status 0, or the error on stderr and status 2 (bad input).
pub fn exit_with(r: Result<(), String>) -> ExitCode {
    exit_status(r.map(|()| Exit::Ok))
}

/// The command's own status, or the error on stderr and status 2 (bad input).
pub fn exit_status(r: Result<Exit, String>) -> ExitCode {
    match r {
        Ok(e) => e.into(),
        Err(e) => {
            eprintln!("error: {}", pmm::strict::people(&e.to_string()));
            Exit::BadInput.into()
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
