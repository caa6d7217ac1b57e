//! `pmm scale`: a coefficient set carried to another ship length (`pmm::studies::scale`).

use crate::cli::args::BodyArgs;
use crate::cli::{create_dir, exit_with, write_error, CliError};
use pmm::coefficients::CoefficientFile;
use pmm::studies::scale::{scale, ScaleOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// The flags of `pmm scale`.
#[derive(clap::Args)]
pub struct Args {
    /// The coefficient file to scale (e.g. one identified at model scale).
    pub model: PathBuf,
    /// The new Lpp [m].
    #[arg(long)]
    pub lpp: f64,
    /// U0 [m/s] (default: Froude-similar, U0 √λ).
    #[arg(long, conflicts_with = "froude")]
    pub speed: Option<f64>,
    /// Keep the Froude number (the default; stated for clarity).
    #[arg(long)]
    pub froude: bool,
    /// Water density [kg/m³] (default: the set's).
    #[arg(long)]
    pub rho: Option<f64>,
    /// Mass, inertia, x_G (default: m′, I′z, x′G kept).
    #[command(flatten)]
    pub body: BodyArgs,
    /// Where to write the scaled set.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `pmm scale`.
pub fn run(a: Args) -> ExitCode {
    exit_with(scale_cmd(&a))
}

fn scale_cmd(a: &Args) -> Result<(), CliError> {
    let set = CoefficientFile::read(&a.model)?;
    let s = scale(
        &set,
        &ScaleOptions {
            lpp: a.lpp,
            speed: a.speed,
            rho: a.rho,
            mass: a.body.mass,
            izz: a.body.izz,
            xg: a.body.xg,
        },
    )?;
    for n in &s.notes {
        println!("{}", crate::cli::people(n));
    }
    let f = &s.file;
    println!(
        "Lpp {} m, U0 {} m/s, mass {}, izz {}, xg {}",
        pmm::core::text::num_sig(f.ship.lpp, 6),
        pmm::core::text::num_sig(f.reference_speed, 6),
        f.ship.mass.map_or("not given".into(), |m| format!(
            "{} kg",
            pmm::core::text::num_sig(m, 6)
        )),
        f.ship.izz.map_or("not given".into(), |m| format!(
            "{} kg m²",
            pmm::core::text::num_sig(m, 6)
        )),
        f.ship.xg.map_or("not given".into(), |m| format!(
            "{} m",
            pmm::core::text::num_sig(m, 6)
        )),
    );
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir(dir)?;
    }
    f.write(&a.out).map_err(write_error(&a.out))?;
    eprintln!("wrote {}", crate::cli::folder::shown(&a.out).display());
    Ok(())
}
