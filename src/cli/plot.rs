//! `pmm plot`: the fit and polynomial plots of a campaign.

use crate::cli::{create_dir, exit_status, CliError, Exit};
use pmm::identify::IdentifyOptions;
use pmm::ingest::read_campaign;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm plot`.
pub struct Args {
    /// The campaign manifest.
    pub campaign: PathBuf,
    /// Output folder.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Runs `pmm plot`.
pub fn run(a: Args) -> ExitCode {
    exit_status(crate::cli::folder::with_dir(&a.out, a.force, |dir| {
        plot_cmd(&a.campaign, dir).map(|()| Exit::Ok)
    }))
}

fn plot_cmd(path: &Path, out: &Path) -> Result<(), CliError> {
    let campaign = read_campaign(path)?;
    let report = pmm::identify::identify_campaign(&campaign, &IdentifyOptions::default())?;
    create_dir(out)?;
    for w in pmm::present::plot::campaign_plots(out, &report, &campaign)? {
        eprintln!("wrote {}", crate::cli::folder::shown(&w).display());
    }
    Ok(())
}
