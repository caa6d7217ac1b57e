//! `pmm uncertainty`: derivative sets drawn from the identification's covariance,
//! simulated, and the maneuver's measures summarized (`pmm::studies::uncertainty`).

use crate::cli::args::{read_models, sim_setup, SimArgs};
use crate::cli::{bar, create_dir, exit_status, flag, write_file, CliError, Exit};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm uncertainty`.
pub struct Args {
    /// Coefficient files; terms of the same name add up (covariances too, with the
    /// cross blocks an increment carries). With --method bootstrap, the files added to
    /// the configuration identified from --campaign (thrusters, mass).
    pub models: Vec<PathBuf>,
    /// covariance: draw from the files' joint covariance; bootstrap: identify
    /// --campaign again from each run's resampled residuals for every sample.
    #[arg(long, value_enum, default_value = "covariance")]
    pub method: MethodArg,
    /// The campaign manifest of --method bootstrap.
    #[arg(long)]
    pub campaign: Option<PathBuf>,
    /// Its configuration (needed when it has several).
    #[arg(long)]
    pub config: Option<String>,
    /// --method bootstrap: draw the residuals in circular blocks of this many samples
    /// (1: one by one, white residuals).
    #[arg(long, default_value_t = 1)]
    pub block: usize,
    #[command(flatten)]
    pub args: SimArgs,
    /// Number of derivative sets to draw.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Seed of the draws: the same seed gives the same results, whatever --threads.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Use the nearest positive semi-definite covariance where the file's is not.
    #[arg(long)]
    pub nearest_psd: bool,
    /// Relative standard error assumed (independent) for derivatives without one, e.g.
    /// 0.05 for a published set that gives none; without it they are held fixed.
    #[arg(long, allow_negative_numbers = true)]
    pub assume_se: Option<f64>,
    /// Keep samples that leave the tested motion (by default they are excluded, unless
    /// the nominal run leaves it too).
    #[arg(long)]
    pub keep_outside: bool,
    /// Leave out the first-order variance split (2 runs per sampled derivative).
    #[arg(long)]
    pub no_ranking: bool,
    /// Derivatives listed in the printed variance ranking.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    /// Folder for uncertainty.json, samples.csv, variance.csv and the plots.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Where the samples come from.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The multivariate normal of the joint covariance.
    Covariance,
    /// The residual bootstrap of the campaign's records.
    Bootstrap,
}

/// Runs `pmm uncertainty`.
pub fn run(mut a: Args) -> ExitCode {
    let force = a.force;
    exit_status(crate::cli::folder::staged(
        &mut a,
        |a| &mut a.out,
        force,
        uncertainty_cmd,
    ))
}

fn uncertainty_cmd(a: &Args) -> Result<Exit, CliError> {
    use pmm::studies::uncertainty::{study, BootstrapBase, Options, Source};
    if a.method == MethodArg::Covariance && (a.block != 1 || a.config.is_some()) {
        return Err(flag(
            "--block and --config are for --method bootstrap (with --campaign)",
        ));
    }
    if a.method == MethodArg::Bootstrap && (a.assume_se.is_some() || a.nearest_psd) {
        return Err(flag(
            "--assume-se and --nearest-psd shape the covariance's draws; --method bootstrap resamples the records instead",
        ));
    }
    if a.block == 0 {
        return Err(flag("--block 0: give a block length of 1 sample or more"));
    }
    let mut files = read_models(&a.models)?;
    let identified = match (a.method, &a.campaign) {
        (MethodArg::Covariance, Some(_)) => {
            return Err(flag(
                "--campaign is for --method bootstrap; with the covariance, give the coefficient files",
            ))
        }
        (MethodArg::Covariance, None) if files.is_empty() => {
            return Err(flag("give the model's coefficient files (e.g. out/tunnel.coefficients.json fixtures/osv-sim/thrusters.coefficients.json)"))
        }
        (MethodArg::Covariance, None) => None,
        (MethodArg::Bootstrap, None) => {
            return Err(flag(
                "--method bootstrap needs --campaign CAMPAIGN.json (the records it resamples)",
            ))
        }
        (MethodArg::Bootstrap, Some(p)) => Some(BootstrapBase::read(p, a.config.as_deref())?),
    };
    if let Some(base) = &identified {
        files.insert(0, base.file()?);
    }
    // After the identified file is in: --ship, --mass, --izz and --xg act on it too, as
    // in the package's uncertainty(). Else a campaign's own mass would stand beside the
    // flag's, a conflict in the merge.
    let files = a.args.setup().apply(files)?;
    let source = match &identified {
        Some(base) => base.source(a.block),
        None => Source::Covariance {
            assume_se: a.assume_se,
            nearest_psd: a.nearest_psd,
        },
    };
    let (maneuver, run_opts) = sim_setup(&files, &a.args)?;
    let opts = Options {
        samples: a.samples,
        seed: a.seed,
        threads: a.threads,
        keep_outside: a.keep_outside,
        decompose: !a.no_ranking,
        ..Options::default()
    };
    if let Some(dir) = &a.out {
        create_dir(dir)?;
    }
    let pb = bar(a.samples as u64, "samples");
    let started = std::time::Instant::now();
    let s = study(&files, &maneuver, &run_opts, &source, &opts, &|done, _| {
        pb.set_position(done as u64)
    })?;
    let seconds = started.elapsed().as_secs_f64().max(1e-9);
    pb.finish_and_clear();
    eprintln!(
        "{} samples in {} s: {} samples per second",
        a.samples,
        pmm::core::text::num(seconds),
        pmm::core::text::num(a.samples as f64 / seconds)
    );
    for l in s.lines(a.top) {
        println!("{}", crate::cli::people(&l));
    }
    if let Some(dir) = &a.out {
        write_outputs(dir, &s, &files)?;
    }
    Ok(Exit::Ok)
}

fn write_outputs(
    dir: &Path,
    s: &pmm::studies::uncertainty::Study,
    files: &[pmm::coefficients::CoefficientFile],
) -> Result<(), CliError> {
    let json = serde_json::to_string_pretty(&s.to_json()).expect("serializes") + "\n";
    let mut written = vec![
        write_file(dir, "uncertainty.json", &json)?,
        write_file(dir, "samples.csv", &s.samples_csv())?,
    ];
    if !s.variance.is_empty() {
        written.push(write_file(dir, "variance.csv", &s.variance_csv())?);
    }
    let lpp = files[0].ship.lpp;
    let description = s
        .nominal_measures
        .metrics
        .get("description")
        .and_then(|d| d.as_str())
        .unwrap_or_default()
        .to_string();
    let title = format!("{} samples — {description}", s.samples.len());
    written.extend(pmm::present::plot::uncertainty_plots(dir, s, lpp, &title)?);
    for p in written {
        eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
    }
    Ok(())
}
