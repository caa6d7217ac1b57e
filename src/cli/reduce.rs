//! `pmm reduce`: reduced coefficient sets (`pmm::studies::reduce`).

use crate::cli::args::SimArgs;
use crate::cli::{exit_status, study, Exit};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm reduce`.
pub struct Args {
    /// Coefficient files; terms of the same name add up.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    /// sensitivity.csv of `pmm sensitivity`: keep what is significant.
    #[arg(long, conflicts_with = "preset")]
    pub from: Option<PathBuf>,
    /// bare-hull (Eq. 6.9–6.11), bow-thruster (Eq. 6.12–6.14) or integrated (Eq. 6.22–6.24).
    #[arg(long)]
    pub preset: Option<String>,
    /// Derivatives always kept, e.g. `Yvdot,Nrdot`.
    #[arg(long)]
    pub keep: Option<String>,
    /// A campaign whose records the reduced model reconstructs (NRMS per record).
    #[arg(long)]
    pub campaign: Option<PathBuf>,
    /// The campaign's configuration of the model (default: its only one).
    #[arg(long)]
    pub config: Option<String>,
    #[command(flatten)]
    pub args: SimArgs,
    /// Folder for reduced.coefficients.json and reduction.json.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Runs `pmm reduce`.
pub fn run(a: Args) -> ExitCode {
    exit_status(crate::cli::folder::with_dir(&a.out, a.force, |dir| {
        study::reduce_cmd(
            &a.models,
            &a.args,
            &study::ReduceCmd {
                from: a.from.as_deref(),
                preset: a.preset.as_deref(),
                keep: a.keep.as_deref(),
                campaign: a.campaign.as_deref(),
                config: a.config.as_deref(),
                out: dir,
            },
        )
        .map(|()| Exit::Ok)
    }))
}
