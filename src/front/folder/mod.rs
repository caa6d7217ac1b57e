//! Output folders published whole, or not at all. A command that writes a folder
//! stages it first ([`Staging::begin`]): its files go into a hidden folder beside the
//! target (`.<name>.pmm-<pid>-<n>`, on the same file system), and [`Staging::publish`]
//! records them in `outputs.json` (the command, pmm's version and commit, every input
//! and output with its SHA-256 and size, start and end), flushes them to disk and puts
//! the folder in the target's place with one rename (on Linux an atomic exchange with
//! the previous result, which is then removed). Until then the target is untouched: a
//! failed, interrupted or killed command leaves it absent or holding the previous
//! complete result, and no file of an earlier run survives a new one.
//!
//! A target holding files pmm did not write (no `outputs.json`) is refused before any
//! computation unless `⟨force=True⟩`; a staging folder left by a killed run is removed
//! by the next run into that target ([`Staging::stale_removed`]). [`verify()`] checks a
//! folder against its `outputs.json`, as `pmm verify` does.
//!
//! This is the guard the readers of a result rely on (cargo's target directory and
//! git's object store work the same way: write aside, then rename).

pub mod error;
pub mod record;
pub mod stage;
pub mod verify;

pub use error::FolderError;
pub use record::{inputs_of, utc, Build, Entry, Outputs, COMMIT, RECORD};
pub use stage::{Interrupt, Shown, Staging};
pub use verify::{verify, Difference, Verified};
