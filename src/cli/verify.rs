//! `pmm verify DIR`: checks an output folder against its `outputs.json` (every file
//! there with its size and SHA-256, none other).

use crate::cli::{exit_status, CliError, Exit};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm verify`.
pub struct Args {
    /// A folder a pmm command wrote (with --out).
    pub dir: PathBuf,
}

/// Runs `pmm verify`.
pub fn run(a: Args) -> ExitCode {
    exit_status(verify(&a))
}

fn verify(a: &Args) -> Result<Exit, CliError> {
    let v = pmm::front::folder::verify(&a.dir)?;
    let r = &v.record;
    let command = r
        .command
        .iter()
        .skip(1)
        .cloned()
        .collect::<Vec<_>>()
        .join(" ");
    println!(
        "{}: written by `pmm {command}` (pmm {}, commit {}), {} to {}",
        a.dir.display(),
        r.pmm.version,
        r.pmm.commit,
        r.started_utc,
        r.finished_utc
    );
    for i in &v.inputs_changed {
        println!(
            "note: input {i} has changed or is gone since (the folder still holds what it gave)"
        );
    }
    if v.differences.is_empty() {
        println!("{} files, all as written", r.outputs.len());
        return Ok(Exit::Ok);
    }
    for d in &v.differences {
        println!("{d}");
    }
    println!(
        "{} {} from outputs.json; run the command again for a complete result",
        v.differences.len(),
        if v.differences.len() == 1 {
            "difference"
        } else {
            "differences"
        }
    );
    Ok(Exit::BadInput)
}
