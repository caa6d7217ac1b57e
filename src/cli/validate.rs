//! `pmm validate`: models scored on a set of free-running records.

use crate::cli::{exit_status, flag, people, CliError, Exit, SimArgs};
use pmm::studies::free::{validate, FreeModel, ValidationOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `pmm validate` flags.
#[derive(clap::Args)]
pub struct Args {
    /// Coefficient files, one model each (`A.json+B.json` sums two files into one model).
    #[arg(required = true)]
    pub models: Vec<String>,
    /// The manifest that lists the free-running records (spec §2 `free_running`).
    #[arg(long)]
    pub free: PathBuf,
    /// Folder for summary.json, summary.csv, summary.md and the figures.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub args: SimArgs,
}

/// Runs `pmm validate`.
pub fn run(mut a: Args) -> ExitCode {
    let force = a.force;
    exit_status(crate::cli::folder::staged(
        &mut a,
        |a| &mut a.out,
        force,
        validate_cmd,
    ))
}

/// A model's label: its file's stem (several files joined by `+`).
fn label(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("model")
                .trim_end_matches(".json")
                .trim_end_matches(".coefficients")
                .to_string()
        })
        .collect::<Vec<_>>()
        .join("+")
}

fn validate_cmd(a: &Args) -> Result<Exit, CliError> {
    let campaign = pmm::ingest::read_free_campaign(&a.free)?;
    let mut models = Vec::new();
    for m in &a.models {
        let paths: Vec<PathBuf> = m.split('+').map(PathBuf::from).collect();
        let files = crate::cli::load_models(&paths, &a.args)?;
        models.push(FreeModel {
            label: label(&paths),
            files,
        });
    }
    let mut labels: Vec<&str> = Vec::new();
    for m in &models {
        if labels.contains(&m.label.as_str()) {
            return Err(flag(format!(
                "two models are labelled `{}`: give each model once",
                m.label
            )));
        }
        labels.push(&m.label);
    }
    let (_, run) = crate::cli::sim_setup(&models[0].files, &a.args)?;
    let v = validate(&models, &campaign, &ValidationOptions { run })
        .map_err(|e| flag(e.to_string()))?;
    print_summary(&v);
    for w in &v.warnings {
        eprintln!("warning: {}", people(w));
    }
    if let Some(dir) = &a.out {
        write_outputs(dir, &v, &a.free)?;
    }
    let all_valid = v.records.iter().all(|r| r.scores.iter().all(|s| s.valid));
    Ok(if all_valid { Exit::Ok } else { Exit::Invalid })
}

fn print_summary(v: &pmm::studies::free::Validation) {
    for l in v.lines() {
        println!("{l}");
    }
}

fn write_outputs(
    dir: &Path,
    v: &pmm::studies::free::Validation,
    manifest: &Path,
) -> Result<(), CliError> {
    let written = pmm::present::validation::write(dir, v, manifest, &crate::cli::flags).map_err(
        |e| match e {
            pmm::present::validation::WriteError::Io { path, source } => {
                CliError::Write { path, source }
            }
            pmm::present::validation::WriteError::Plot(p) => CliError::from(p),
        },
    )?;
    for p in written {
        eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
    }
    Ok(())
}
