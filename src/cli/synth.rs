//! `pmm synth`: the virtual PMM (`pmm::identify::synth`).

use crate::cli::args::pair;
use crate::cli::{exit_status, flag, CliError, Exit};
use pmm::coefficients::CoefficientFile;
use pmm::identify::synth::{read_plan, synthesize, SynthOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm synth`.
pub struct Args {
    /// The coefficient file to evaluate.
    pub coefficients: PathBuf,
    /// Plan CSV (columns of shared/reference/osv-pmm-motions.csv).
    #[arg(long)]
    pub plan: PathBuf,
    /// Output folder (campaign.json and one CSV per run).
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// Sampling step [s].
    #[arg(long, default_value_t = 0.1)]
    pub step: f64,
    /// Samples per period instead of a step (makes the FFT route applicable).
    #[arg(long)]
    pub samples_per_period: Option<usize>,
    /// Periods recorded.
    #[arg(long, default_value_t = 3)]
    pub periods: usize,
    /// Periods the manifest asks to analyse.
    #[arg(long, default_value_t = 1)]
    pub analysed_periods: usize,
    /// ω' = ωL/U for plan rows that give no ω.
    #[arg(long, default_value_t = 2.0)]
    pub omega_prime: f64,
    /// White-noise standard deviation relative to each channel's RMS.
    #[arg(long, default_value_t = 0.0)]
    pub noise: f64,
    /// Absolute white-noise standard deviations X,Y,N [N, N, N·m] (adds to --noise).
    #[arg(long, value_parser = noise_abs)]
    pub noise_abs: Option<[f64; 3]>,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Start-up transient REL,TAU: REL·rms·exp(−t/TAU).
    #[arg(long, value_parser = pair)]
    pub transient: Option<(f64, f64)>,
    /// Blade-rate ripple HZ,REL: REL·rms·sin(2π·HZ·t + phase).
    #[arg(long, value_parser = pair)]
    pub ripple: Option<(f64, f64)>,
    /// Write kN and kN·m.
    #[arg(long)]
    pub kn: bool,
    /// Write forces in the solver frame and the moment about the solver origin.
    #[arg(long)]
    pub solver_frame: bool,
    /// Configuration label of the runs.
    #[arg(long, default_value = "default")]
    pub config: String,
    /// Campaign name (default: the coefficient set's).
    #[arg(long, default_value = "")]
    pub name: String,
    /// Column names TIME,X,Y,N.
    #[arg(long, default_value = "time,X,Y,N")]
    pub columns: String,
    /// Significant digits written (default: exact shortest representation).
    #[arg(long)]
    pub digits: Option<usize>,
    /// Keep only plan rows at this speed [m/s].
    #[arg(long)]
    pub speed: Option<f64>,
    /// What the records hold: hydrodynamic (the force on the hull) or total (what a
    /// dynamometer reports: minus the body's rigid-body inertial force, with the set's
    /// ship mass, izz and xg).
    #[arg(long, value_enum, default_value = "hydrodynamic")]
    pub forces: ForcesArg,
}

/// `--forces`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ForcesArg {
    Hydrodynamic,
    Total,
}

/// Runs `pmm synth`.
pub fn run(mut a: Args) -> ExitCode {
    let out = a.out.clone();
    exit_status(crate::cli::folder::with_dir(&out, a.force, |dir| {
        a.out = dir.to_path_buf();
        synth_cmd(a).map(|()| Exit::Ok)
    }))
}

fn synth_cmd(a: Args) -> Result<(), CliError> {
    let cols: Vec<String> = a.columns.split(',').map(|s| s.trim().to_string()).collect();
    let columns =
        <[String; 4]>::try_from(cols).map_err(|_| flag("--columns takes four names TIME,X,Y,N"))?;
    let opts = SynthOptions {
        step: a.step,
        samples_per_period: a.samples_per_period,
        periods: a.periods,
        analysed_periods: a.analysed_periods,
        omega_prime: a.omega_prime,
        noise: a.noise,
        noise_abs: a.noise_abs.unwrap_or([0.0; 3]),
        seed: a.seed,
        transient: a.transient,
        ripple: a.ripple,
        kilo: a.kn,
        solver_frame: a.solver_frame,
        config: a.config,
        name: a.name,
        columns,
        digits: a.digits,
        speed: a.speed,
        forces_total: a.forces == ForcesArg::Total,
    };
    let coef = CoefficientFile::read(&a.coefficients)?;
    let plan = read_plan(&a.plan)?;
    let m = synthesize(&coef, &plan, &opts, &a.out)?;
    println!("wrote {}", crate::cli::folder::shown(&m).display());
    Ok(())
}

/// `--noise-abs X,Y,N`: three standard deviations, each ≥ 0.
fn noise_abs(s: &str) -> Result<[f64; 3], CliError> {
    let bad = || {
        crate::cli::flag(format!(
            "`{s}`: write three standard deviations X,Y,N, each ≥ 0, in N, N and N·m"
        ))
    };
    let v = crate::cli::args::triple(s).map_err(|_| bad())?;
    if v.iter().all(|x| *x >= 0.0) {
        Ok(v)
    } else {
        Err(bad())
    }
}
