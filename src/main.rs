//! The `pmm` command line: parses, calls the library, prints.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use serde_json::json;

use pmm::coefficients::{write_atomic, CoefficientFile};
use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};
use pmm::identify::{identify_campaign_with, IdentifyOptions, IdentifyReport};
use pmm::ingest::{read_campaign, Campaign};
use pmm::synth::{read_plan, synthesize, SynthOptions};
use pmm::table::{render, TableFormat};
use pmm::terms::Force;

#[derive(Parser)]
#[command(name = "pmm", version, about = "Hydrodynamic derivatives from captive PMM tests", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Table,
    Csv,
    Markdown,
    Json,
}

#[derive(Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once; boxing would only obscure the fields
enum Command {
    /// Identify derivatives from a campaign manifest; write one coefficient file per configuration.
    ///
    /// Example: pmm identify fixtures/osv-bare/campaign.json --out out/
    Identify {
        /// The campaign manifest (campaign.json).
        campaign: PathBuf,
        /// Folder for `<config>.coefficients.json` and `<config>.diagnostics.json`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// What to print on stdout.
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
        /// Fourier order of the fit (3..=8).
        #[arg(long, default_value_t = 3)]
        order: usize,
        /// Whole periods analysed, overriding every run's `periods`.
        #[arg(long)]
        periods: Option<usize>,
        /// When runs fail, still write what the good runs determine (exit status 3).
        #[arg(long)]
        partial: bool,
    },
    /// Virtual PMM: evaluate a coefficient set along a test plan and write a campaign.
    ///
    /// Example: pmm synth truth.coefficients.json --plan plan.csv --out campaign/ --noise 0.01
    Synth {
        /// The coefficient file to evaluate.
        coefficients: PathBuf,
        /// Plan CSV (columns of shared/reference/osv-pmm-motions.csv).
        #[arg(long)]
        plan: PathBuf,
        /// Output folder (campaign.json and one CSV per run).
        #[arg(long)]
        out: PathBuf,
        /// Sampling step [s].
        #[arg(long, default_value_t = 0.1)]
        step: f64,
        /// Samples per period instead of a step (makes the FFT route applicable).
        #[arg(long)]
        samples_per_period: Option<usize>,
        /// Periods recorded.
        #[arg(long, default_value_t = 3)]
        periods: usize,
        /// Periods the manifest asks to analyse.
        #[arg(long, default_value_t = 1)]
        analysed_periods: usize,
        /// ω' = ωL/U for plan rows that give no ω.
        #[arg(long, default_value_t = 2.0)]
        omega_prime: f64,
        /// White-noise standard deviation relative to each channel's RMS.
        #[arg(long, default_value_t = 0.0)]
        noise: f64,
        /// Noise seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Start-up transient REL,TAU: REL·rms·exp(−t/TAU).
        #[arg(long, value_parser = pair)]
        transient: Option<(f64, f64)>,
        /// Blade-rate ripple HZ,REL: REL·rms·sin(2π·HZ·t + phase).
        #[arg(long, value_parser = pair)]
        ripple: Option<(f64, f64)>,
        /// Write kN and kN·m.
        #[arg(long)]
        kn: bool,
        /// Write forces in the solver frame and the moment about the solver origin.
        #[arg(long)]
        solver_frame: bool,
        /// Configuration label of the runs.
        #[arg(long, default_value = "default")]
        config: String,
        /// Campaign name (default: the coefficient set's).
        #[arg(long, default_value = "")]
        name: String,
        /// Column names TIME,X,Y,N.
        #[arg(long, default_value = "time,X,Y,N")]
        columns: String,
        /// Significant digits written (default: exact shortest representation).
        #[arg(long)]
        digits: Option<usize>,
        /// Keep only plan rows at this speed [m/s].
        #[arg(long)]
        speed: Option<f64>,
    },
}

fn pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}`: write two numbers A,B"))?;
    let a: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not a number"))?;
    let b: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not a number"))?;
    Ok((a, b))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Identify {
            campaign,
            out,
            format,
            order,
            periods,
            partial,
        } => identify(&campaign, out.as_deref(), format, order, periods, partial),
        Command::Synth {
            coefficients,
            plan,
            out,
            step,
            samples_per_period,
            periods,
            analysed_periods,
            omega_prime,
            noise,
            seed,
            transient,
            ripple,
            kn,
            solver_frame,
            config,
            name,
            columns,
            digits,
            speed,
        } => {
            let cols: Vec<String> = columns.split(',').map(|s| s.trim().to_string()).collect();
            let Ok(columns) = <[String; 4]>::try_from(cols) else {
                eprintln!("error: --columns takes four names TIME,X,Y,N");
                return ExitCode::from(2);
            };
            let opts = SynthOptions {
                step,
                samples_per_period,
                periods,
                analysed_periods,
                omega_prime,
                noise,
                seed,
                transient,
                ripple,
                kilo: kn,
                solver_frame,
                config,
                name,
                columns,
                digits,
                speed,
            };
            let coef = match CoefficientFile::read(&coefficients) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let plan = match read_plan(&plan) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            match synthesize(&coef, &plan, &opts, &out) {
                Ok(m) => {
                    println!("wrote {}", m.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
    }
}

fn identify(
    path: &Path,
    out: Option<&Path>,
    format: Format,
    order: usize,
    periods: Option<usize>,
    partial: bool,
) -> ExitCode {
    let campaign = match read_campaign(path) {
        Ok(c) => c,
        Err(errors) => {
            for e in &errors {
                eprintln!("error: {e}");
            }
            eprintln!(
                "{} problem(s) in {}; nothing written",
                errors.len(),
                path.display()
            );
            return ExitCode::from(2);
        }
    };
    let opts = IdentifyOptions {
        order,
        periods,
        ..IdentifyOptions::default()
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(campaign.runs.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} reading and fitting runs {pos}/{len} {wide_bar} {elapsed}",
            )
            .expect("template"),
        );
        Some(b)
    } else {
        None
    };
    let outcome = identify_campaign_with(&campaign, &opts, &|done, _| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = outcome.report;
    for e in &outcome.errors {
        eprintln!("error: {e}");
    }
    if !outcome.errors.is_empty() && !partial {
        eprintln!(
            "{} problem(s); nothing written (with --partial, what the good runs determine is written)",
            outcome.errors.len()
        );
        return ExitCode::from(2);
    }
    for w in &report.warnings {
        eprintln!("{w}");
    }
    let files = report.coefficient_files(&campaign);
    let fmt = match format {
        Format::Table => Some(TableFormat::Table),
        Format::Csv => Some(TableFormat::Csv),
        Format::Markdown => Some(TableFormat::Markdown),
        Format::Json => None,
    };
    match fmt {
        Some(f) => {
            for config in campaign.configs() {
                if let Some(g) = report.reference_group(&config, campaign.reference_speed) {
                    let title = if campaign.name.is_empty() {
                        format!("configuration `{config}`")
                    } else {
                        format!("{} — configuration `{config}`", campaign.name)
                    };
                    print!("{}", render(g, &title, f));
                    if f != TableFormat::Csv {
                        println!();
                    }
                    if f == TableFormat::Table {
                        print!(
                            "{}",
                            pmm::table::render_reconstruction(&report.reconstruction, g)
                        );
                        println!();
                        let mrm = pmm::table::render_mrm(g);
                        if !mrm.is_empty() {
                            println!("{mrm}");
                        }
                    }
                }
            }
        }
        None => println!("{}", serde_json::to_string_pretty(&files).expect("json")),
    }
    if let Some(dir) = out {
        if let Err(e) = std::fs::create_dir_all(dir) {
            eprintln!(
                "error: {}: cannot create the output folder: {e}",
                dir.display()
            );
            return ExitCode::from(1);
        }
        for (config, file) in &files {
            let p = dir.join(format!("{config}.coefficients.json"));
            if let Err(e) = file.write(&p) {
                eprintln!("error: {}: cannot write: {e}", p.display());
                return ExitCode::from(1);
            }
            let d = dir.join(format!("{config}.diagnostics.json"));
            let text = serde_json::to_string_pretty(&diagnostics(&report, &campaign, config))
                .expect("json");
            if let Err(e) = write_atomic(&d, text.as_bytes()) {
                eprintln!("error: {}: cannot write: {e}", d.display());
                return ExitCode::from(1);
            }
            eprintln!("wrote {} and {}", p.display(), d.display());
        }
    }
    if outcome.errors.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "{} problem(s): partial results (exit status 3)",
            outcome.errors.len()
        );
        ExitCode::from(3)
    }
}

fn diagnostics(report: &IdentifyReport, campaign: &Campaign, config: &str) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = report
        .runs
        .iter()
        .filter(|r| r.spec.config == config)
        .map(|r| {
            let channels: serde_json::Map<String, serde_json::Value> = Force::ALL
                .iter()
                .map(|f| {
                    let fit = &r.fits[f.index()];
                    (
                        f.letter().to_string(),
                        json!({
                            "series": fit.series,
                            "standard_errors": fit.standard_errors(),
                            "residual_rms": fit.residual_rms,
                            "signal_rms": fit.signal_rms,
                            "samples": fit.samples,
                            "convergence": r.convergence[f.index()],
                        }),
                    )
                })
                .collect();
            json!({
                "id": r.spec.id,
                "test": r.spec.motion.kind,
                "speed": r.spec.motion.speed,
                "omega": r.spec.motion.omega,
                "omega_prime": r.spec.motion.omega_prime(campaign.ship.lpp),
                "amplitude": {"u": r.spec.motion.u_amp, "v": r.spec.motion.v_amp, "r": r.spec.motion.r_amp},
                "channels": channels,
            })
        })
        .collect();
    let groups: Vec<&pmm::identify::GroupResult> = report
        .groups
        .iter()
        .filter(|g| g.config == config)
        .collect();
    let warnings: Vec<&pmm::identify::Warning> = report.warnings.iter().collect();
    json!({
        "campaign": campaign.path,
        "config": config,
        "reference_speed": campaign.reference_speed,
        "groups": groups,
        "runs": runs,
        "reconstruction": report.reconstruction,
        "warnings": warnings,
    })
}
