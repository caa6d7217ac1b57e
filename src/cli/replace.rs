//! `pmm replace`: the replacement study of Tab. 6.6.

use crate::cli::args::SimArgs;
use crate::cli::{exit_status, study, Exit};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm replace`.
pub struct Args {
    /// Coefficient files of the model; terms of the same name add up.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    /// The set the values come from (repeat to add files up).
    #[arg(long = "with", required = true)]
    pub with: Vec<PathBuf>,
    /// Derivatives and groups replaced (as for sensitivity), e.g. `Y-r`.
    #[arg(long)]
    pub terms: String,
    #[command(flatten)]
    pub args: SimArgs,
    /// Weights of advance, tactical and turning diameter.
    #[arg(long, default_value = "0.4,0.4,0.2")]
    pub weights: String,
    /// Folder for replacement.json and replacement.csv.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Runs `pmm replace`.
pub fn run(a: Args) -> ExitCode {
    exit_status(crate::cli::folder::with_out(
        a.out.as_deref(),
        a.force,
        |dir| {
            study::replace(&a.models, &a.with, &a.terms, &a.args, &a.weights, dir)
                .map(|()| Exit::Ok)
        },
    ))
}
