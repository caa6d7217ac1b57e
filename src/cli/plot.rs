//! `pmm plot`: the fit and polynomial plots of a campaign.

use pmm::identify::IdentifyOptions;
use pmm::ingest::read_campaign;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::*;

#[derive(clap::Args)]
/// The flags of `pmm plot`.
pub struct Args {
    /// The campaign manifest.
    pub campaign: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `pmm plot`.
pub fn run(a: Args) -> ExitCode {
    exit_with(plot_cmd(&a.campaign, &a.out))
}

fn plot_cmd(path: &Path, out: &Path) -> Result<(), String> {
    let campaign = read_campaign(path).map_err(|e| {
        e.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    })?;
    let report =
        pmm::identify::identify_campaign(&campaign, &IdentifyOptions::default()).map_err(|e| {
            e.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    for w in pmm::plot::campaign_plots(out, &report, &campaign).map_err(|e| e.to_string())? {
        eprintln!("wrote {}", w.display());
    }
    Ok(())
}
