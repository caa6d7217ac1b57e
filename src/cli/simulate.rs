//! `pmm simulate`: one maneuver of a model, measured and written by
//! `pmm::simulate::output`.

use crate::cli::{write_error, CliError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::*;

#[derive(clap::Args)]
/// The flags of `pmm simulate`.
pub struct Args {
    /// Coefficient files; terms of the same name add up.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    #[command(flatten)]
    pub args: SimArgs,
    /// Folder for trajectory.csv and metrics.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `pmm simulate`.
pub fn run(a: Args) -> ExitCode {
    exit_status(simulate_cmd(&a.models, &a.args, a.out.as_deref()))
}

fn simulate_cmd(models: &[PathBuf], a: &SimArgs, out: Option<&Path>) -> Result<Exit, CliError> {
    use pmm::simulate::*;
    let files = load_models(models, a)?;
    let model = ShipModel::from_files(&files)?;
    let (maneuver, opts) = sim_setup(&files, a)?;
    let run = simulate(&model, &maneuver, &opts)?;
    let measures = output::measure(&model, &maneuver, &opts, &run);
    for l in &measures.lines {
        println!("{l}");
    }
    if let Some(dir) = out {
        for p in output::write(dir, &run, &measures).map_err(write_error(&dir))? {
            eprintln!("wrote {}", p.display());
        }
        let beam = output::outline_beam(&files, model.lpp);
        let short: String = files[0]
            .name
            .split(['(', ','])
            .next()
            .unwrap_or("")
            .trim()
            .chars()
            .take(40)
            .collect();
        let title = format!("{short} — {}", output::describe(&maneuver));
        for p in pmm::plot::maneuver_plots(dir, &run, model.lpp, beam, &title)? {
            eprintln!("wrote {}", p.display());
        }
    }
    if measures.valid {
        Ok(Exit::Ok)
    } else {
        eprintln!("error: the run diverged; its measures are not valid (exit status 4)");
        Ok(Exit::Invalid)
    }
}
