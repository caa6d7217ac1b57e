//! `pmm simulate`: one maneuver of a model, measured and written by
//! `pmm::simulate::output`.

use crate::cli::args::{load_models, sim_setup, SimArgs};
use crate::cli::{exit_status, flag, write_error, CliError, Exit};
use pmm::simulate::{output, read_measured_with, simulate, RecordColumns, ShipModel};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm simulate`.
pub struct Args {
    /// Coefficient files; terms of the same name add up.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    #[command(flatten)]
    pub args: SimArgs,
    /// Folder for trajectory.csv and metrics.json.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// A free-running record (pmm's trajectory.csv columns, or the SIMMAN .dat layout):
    /// its measures beside those of the model simulated with the record's rudder
    /// history from its approach; metrics.json gains `measured`, and the plots overlay
    /// both.
    #[arg(long)]
    pub measured: Option<PathBuf>,
    /// Scale λ of the measured record (ship Lpp / model Lpp): lengths × λ, times and
    /// speeds × √λ.
    #[arg(long, default_value_t = 1.0)]
    pub measured_scale: f64,
    /// A CSV record's own column names: NAME=COLUMN,... for t, x0, y0, psi, u, v, r,
    /// delta (e.g. `t=time,psi=heading`).
    #[arg(long)]
    pub measured_columns: Option<String>,
    /// The CSV record's ψ, δ are in degrees and r in deg/s (else radians).
    #[arg(long)]
    pub measured_degrees: bool,
}

/// Runs `pmm simulate`.
pub fn run(mut a: Args) -> ExitCode {
    let force = a.force;
    exit_status(crate::cli::folder::staged(
        &mut a,
        |a| &mut a.out,
        force,
        |a| match &a.measured {
            Some(m) => measured_cmd(a, m),
            None => simulate_cmd(&a.models, &a.args, a.out.as_deref()),
        },
    ))
}

/// `--measured`: the record's measures and the model's on the record's rudder history.
fn measured_cmd(a: &Args, path: &Path) -> Result<Exit, CliError> {
    let files = load_models(&a.models, &a.args)?;
    let model = ShipModel::from_files(&files)?;
    let (maneuver, opts) = sim_setup(&files, &a.args)?;
    let mut columns = RecordColumns {
        degrees: a.measured_degrees,
        ..Default::default()
    };
    for item in a.measured_columns.iter().flat_map(|c| c.split(',')) {
        let (n, c) = item.split_once('=').ok_or_else(|| {
            flag(format!(
                "--measured-columns `{item}`: write NAME=COLUMN, e.g. psi=heading"
            ))
        })?;
        columns
            .names
            .push((n.trim().to_string(), c.trim().to_string()));
    }
    let m = read_measured_with(path, a.measured_scale, &columns)?;
    // Measured as the maneuver the record shows (as `pmm run` does), unless the flags
    // name one.
    let measure_as = m.measured_as(a.args.names_maneuver().then_some(maneuver));
    let b = m.beside(&model, &measure_as, &opts)?;
    println!(
        "measured ({}, execute at t = {} s), {}:",
        path.display(),
        pmm::core::text::fixed(m.execute_s, 2),
        output::describe(&measure_as)
    );
    for l in &b.measured.lines {
        println!("measured: {}", crate::cli::people(l));
    }
    for l in &b.simulated.lines {
        println!("simulated: {}", crate::cli::people(l));
    }
    if let Some(dir) = &a.out {
        let metrics = b.metrics(&path.display().to_string());
        for p in
            output::write(dir, &b.run, &metrics, crate::cli::flags).map_err(write_error(&dir))?
        {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
        let title = format!("measured and simulated — {}", output::describe(&measure_as));
        for p in pmm::present::plot::measured_plots(dir, &m.run, &b.run, &title)? {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
        for p in pmm::present::plot::maneuver_figures(dir, &b.figures(), &title)? {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
    }
    Ok(if b.simulated.valid {
        Exit::Ok
    } else {
        Exit::Invalid
    })
}

fn simulate_cmd(models: &[PathBuf], a: &SimArgs, out: Option<&Path>) -> Result<Exit, CliError> {
    let files = load_models(models, a)?;
    let model = ShipModel::from_files(&files)?;
    let (maneuver, opts) = sim_setup(&files, a)?;
    let run = simulate(&model, &maneuver, &opts)?;
    let measures = output::measure(&model, &maneuver, &opts, &run);
    for l in &measures.lines {
        println!("{}", crate::cli::people(l));
    }
    if let Some(dir) = out {
        for p in
            output::write(dir, &run, &measures, crate::cli::flags).map_err(write_error(&dir))?
        {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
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
        for p in pmm::present::plot::maneuver_plots(dir, &run, model.lpp, beam, &title)? {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
        for p in pmm::present::plot::maneuver_figures(dir, &measures.figures, &title)? {
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
    }
    if measures.valid {
        Ok(Exit::Ok)
    } else {
        eprintln!("error: the run diverged; its measures are not valid (exit status 4)");
        Ok(Exit::Invalid)
    }
}
