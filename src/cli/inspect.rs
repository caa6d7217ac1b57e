//! `pmm inspect`: what pmm reads from a record file.

use crate::cli::{exit_with, flag, CliError};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The help of `pmm inspect FILE`, naming every record format pmm reads.
fn file_help() -> String {
    let formats = pmm::ingest::RecordFormat::list(true, "or", &|_| true);
    format!("A record file ({formats}; an OpenFOAM record as force.dat, forces.dat or its postProcessing folder), or a manifest with `free_running` records (each record's maneuver and measures)")
}

/// The flags of `pmm inspect`.
#[derive(clap::Args)]
pub struct Args {
    #[arg(help = file_help())]
    pub file: PathBuf,
    /// Oscillation frequency ω [rad/s] of the run, to count whole periods.
    #[arg(long, conflicts_with = "period")]
    pub omega: Option<f64>,
    /// Or its period [s].
    #[arg(long)]
    pub period: Option<f64>,
    /// The time column (default: one called time, t, Physical Time or Time, else the first).
    #[arg(long)]
    pub time: Option<String>,
    /// Names for a MAT file's matrix columns, as a run's `mat_columns` gives them:
    /// NAME=COL,COL,… (e.g. raw=t,ch1,ch2,ch3); repeat for more matrices.
    #[arg(long, value_name = "NAME=COL,...")]
    pub mat_columns: Vec<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--mat-columns` as (matrix, column names).
fn matrices(given: &[String]) -> Result<Vec<(String, Vec<String>)>, CliError> {
    given
        .iter()
        .map(|g| {
            let (name, cols) = g.split_once('=').ok_or_else(|| {
                flag(format!(
                    "--mat-columns `{g}`: write the matrix's name, `=`, and one name per column, e.g. raw=t,ch1,ch2,ch3"
                ))
            })?;
            let cols: Vec<String> = cols.split(',').map(|c| c.trim().to_string()).collect();
            if name.trim().is_empty() || cols.iter().any(String::is_empty) {
                return Err(flag(format!(
                    "--mat-columns `{g}`: a matrix name and a name for every column, none empty (e.g. raw=t,ch1,ch2,ch3)"
                )));
            }
            Ok((name.trim().to_string(), cols))
        })
        .collect()
}

/// Runs `pmm inspect`.
pub fn run(a: Args) -> ExitCode {
    if pmm::ingest::free::lists_free_running(&a.file) {
        return crate::cli::exit_status(inspect_free(&a.file));
    }
    exit_with(matrices(&a.mat_columns).and_then(|m| {
        inspect_cmd(
            &a.file,
            a.omega.or(a.period.map(|p| std::f64::consts::TAU / p)),
            a.time.as_deref(),
            &m,
            a.json,
        )
    }))
}

/// A manifest with `free_running` records: what each record shows.
fn inspect_free(path: &Path) -> Result<crate::cli::Exit, CliError> {
    let c = pmm::ingest::read_free_campaign(path)?;
    for r in &c.records {
        let lines = pmm::studies::free::describe(r).map_err(|e| crate::cli::flag(e.to_string()))?;
        for l in lines {
            println!("{}", crate::cli::people(&l));
        }
    }
    Ok(crate::cli::Exit::Ok)
}

fn inspect_cmd(
    file: &Path,
    omega: Option<f64>,
    time: Option<&str>,
    matrices: &[(String, Vec<String>)],
    json: bool,
) -> Result<(), CliError> {
    if let Some(why) = omega.and_then(pmm::ingest::bad_omega) {
        return Err(flag(why));
    }
    if json {
        let v = pmm::ingest::inspect_json_with(file, time, omega, matrices)?;
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
        return Ok(());
    }
    let i = pmm::ingest::inspect_with(file, time, matrices)?;
    use pmm::core::text::num_sig;
    println!("{}: format {}", i.path.display(), i.format);
    if i.files.len() > 1 || i.files.first() != Some(&i.path) {
        println!("files read, in order:");
        for f in &i.files {
            println!("  {}", f.display());
        }
    }
    if let Some(m) = &i.moment_file {
        println!("moment from {}", m.display());
    }
    println!("columns (name as `columns` may give it, unit from the header, range):");
    for c in &i.columns {
        println!(
            "  {:<40} {:>8}  {}",
            format!("`{}`", c.name),
            c.unit
                .as_deref()
                .map(|u| format!("[{u}]"))
                .unwrap_or_default(),
            match (c.min, c.max) {
                (Some(a), Some(b)) => format!("{} … {}", num_sig(a, 6), num_sig(b, 6)),
                _ => "(not all numbers)".into(),
            }
        );
    }
    println!(
        "time `{}`: {} samples from {} to {} ({} long), step {} … {} (mean {}){}",
        i.time_column,
        i.samples,
        num_sig(i.span.0, 7),
        num_sig(i.span.1, 7),
        num_sig(i.span.1 - i.span.0, 7),
        num_sig(i.step.0, 6),
        num_sig(i.step.1, 6),
        num_sig(i.step.2, 6),
        if i.increasing {
            ""
        } else {
            "; time does not increase everywhere (restarts?)"
        }
    );
    for n in &i.notes {
        println!("note: {}", crate::cli::people(n));
    }
    if let Some(w) = omega {
        let p = i.periods(w);
        let whole = (p + 1e-3).floor();
        println!(
            "ω = {} rad/s (period {} s in file time units): {} periods recorded, {} whole; {}",
            num_sig(w, 6),
            num_sig(std::f64::consts::TAU / w, 6),
            pmm::core::text::fixed(p, 3),
            num_sig(whole, 12),
            if whole >= 2.0 {
                "enough for the convergence check of the last period"
            } else {
                "fewer than two: the last period's convergence cannot be checked"
            }
        );
    }
    Ok(())
}
