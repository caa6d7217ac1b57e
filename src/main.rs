//! The `pmm` command line: parses, calls the library, prints.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use serde_json::json;

use pmm::coefficients::{write_atomic, CoefficientFile};
use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};
use pmm::identify::{identify_campaign_with, IdentifyOptions};
use pmm::ingest::read_campaign;
use pmm::synth::{read_plan, synthesize, SynthOptions};
use pmm::table::{render, TableFormat};

mod cli {
    pub mod study;
    pub mod thruster;
}

#[derive(Parser)]
#[command(name = "pmm", version, about = "Hydrodynamic derivatives from captive PMM tests", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ManeuverKind {
    Turning,
    Zigzag,
    Schedule,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Side {
    Port,
    Starboard,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum IntegratorArg {
    Rk4,
    Euler,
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
    /// The whole pipeline: identify every configuration, plot, compare, simulate the
    /// reference turning circle, rank (Mucha), reduce, and write report.html/.md/.tex.
    ///
    /// Example (the bundled OSV with and without the tunnel propeller, steered by two
    /// azimuth thrusters at −30°):
    /// pmm run fixtures/osv-both/campaign.json --with fixtures/osv-sim/thrusters.coefficients.json --rudder 30 --side starboard --no-trim --duration 300 --out out/
    Run {
        /// The campaign manifest.
        campaign: PathBuf,
        /// Output folder (stable names per stage; see the crate docs of `pipeline`).
        #[arg(long)]
        out: PathBuf,
        /// Coefficient files added to every configuration's model for the maneuvers
        /// (azimuth thrusters, ship mass); repeat for several.
        #[arg(long = "with")]
        with: Vec<PathBuf>,
        #[command(flatten)]
        args: SimArgs,
        /// Reduced structure: bare-hull, bow-thruster or integrated (default: integrated
        /// with azimuth thrusters, else bare-hull).
        #[arg(long)]
        preset: Option<String>,
        /// Relative perturbation of the sensitivity ranking.
        #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
        perturbation: f64,
        /// Error [%] above which a derivative is significant.
        #[arg(long, default_value_t = 5.0)]
        threshold: f64,
        /// The report whose path is printed at the end: html, markdown or latex (latex also
        /// prints the tables on stdout, for a paper). All three are always written.
        #[arg(long, default_value = "html")]
        format: String,
    },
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
    /// Simulate a maneuver with the 3-DOF model of one or more coefficient files.
    ///
    /// Example: pmm simulate fixtures/mariner/mariner.coefficients.json --maneuver turning --rudder 35 --out out/
    ///
    /// Example: pmm simulate hull.json increment.json --maneuver zigzag --rudder 20 --heading 20
    ///
    /// Example (azimuth thruster devices, one of them off):
    /// pmm simulate fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/thrusters.coefficients.json --rudder 60 --max-rudder 60 --side starboard --thruster starboard=off --crossflow 0.45,0.75 --no-trim --duration 300
    Simulate {
        /// Coefficient files; terms of the same name add up.
        #[arg(required = true)]
        models: Vec<PathBuf>,
        #[command(flatten)]
        args: SimArgs,
        /// Folder for trajectory.csv and metrics.json.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plot a campaign: per run the record, Fourier regression and identified model
    /// (Fig. 6.17), and per pure run the force–velocity polynomial (Fig. 6.13–6.16).
    ///
    /// Example: pmm plot fixtures/osv-bare/campaign.json --out plots/
    Plot {
        /// The campaign manifest.
        campaign: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare two coefficient sets (e.g. without and with a working tunnel propeller).
    ///
    /// Example: pmm compare out/bare.coefficients.json out/tunnel.coefficients.json --out cmp/
    ///
    /// Or from one campaign holding both configurations (with plots of the record
    /// differences and the overlaid polynomials):
    /// pmm compare fixtures/osv-both/campaign.json --out cmp/
    Compare {
        /// Set A (the reference, e.g. the bare hull), or a campaign manifest.
        a: PathBuf,
        /// Set B (omitted when A is a campaign).
        b: Option<PathBuf>,
        /// With a campaign: the configurations A,B (default: the first two).
        #[arg(long)]
        configs: Option<String>,
        /// Folder for comparison.csv and increment.coefficients.json.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Force change (fraction of the channel's amplitude) above which a difference is significant.
        #[arg(long, default_value_t = 0.05)]
        threshold: f64,
        /// Rows printed.
        #[arg(long, default_value_t = 25)]
        top: usize,
    },
    /// Rank derivatives by Mucha's method (Tab. 6.7): scale each by (1 + p), simulate the
    /// same turning circle, weigh the change of advance, tactical and turning diameter.
    ///
    /// Example (the thesis's turn: bow thruster working, thrusters amidships, 5 minutes):
    /// pmm sensitivity fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/azimuth.coefficients.json --terms Y-r --rudder 0 --no-trim --duration 300 --out sens/
    Sensitivity {
        /// Coefficient files; terms of the same name add up.
        #[arg(required = true)]
        models: Vec<PathBuf>,
        #[command(flatten)]
        args: SimArgs,
        /// Derivatives and groups to perturb, e.g. `Yr,Nrrr` or `Y-r` (every Y term with r
        /// or ṙ) or `N-vr`; default: all.
        #[arg(long)]
        terms: Option<String>,
        /// Relative perturbation p.
        #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
        perturbation: f64,
        /// Also run −p as a second pass.
        #[arg(long)]
        both_signs: bool,
        /// Weights of advance, tactical and turning diameter.
        #[arg(long, default_value = "0.4,0.4,0.2")]
        weights: String,
        /// Error [%] above which a derivative is significant.
        #[arg(long, default_value_t = 5.0)]
        threshold: f64,
        /// Threads (0: all cores). The ranking is the same whatever the count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// What to print on stdout.
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
        /// Folder for sensitivity.csv, .json, .md and the bar chart (.svg, .png).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Replacement study (Tab. 6.6): take a group of derivatives from another set and
    /// compare the turning circles.
    ///
    /// Example: pmm replace tunnel.json --with bare.json --terms Y-r --rudder 0 --no-trim --duration 300
    Replace {
        /// Coefficient files of the model; terms of the same name add up.
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// The set the values come from (repeat to add files up).
        #[arg(long = "with", required = true)]
        with: Vec<PathBuf>,
        /// Derivatives and groups replaced (as for sensitivity), e.g. `Y-r`.
        #[arg(long)]
        terms: String,
        #[command(flatten)]
        args: SimArgs,
        /// Weights of advance, tactical and turning diameter.
        #[arg(long, default_value = "0.4,0.4,0.2")]
        weights: String,
        /// Folder for replacement.json and replacement.csv.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a reduced coefficient set: a thesis structure (--preset) or what a
    /// sensitivity ranking marks significant (--from), and say how far it is from the full model.
    ///
    /// Example: pmm reduce fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/azimuth.coefficients.json --preset integrated --rudder 0 --no-trim --duration 300 --out red/
    Reduce {
        /// Coefficient files; terms of the same name add up.
        #[arg(required = true)]
        models: Vec<PathBuf>,
        /// sensitivity.csv of `pmm sensitivity`: keep what is significant.
        #[arg(long, conflicts_with = "preset")]
        from: Option<PathBuf>,
        /// bare-hull (Eq. 6.9–6.11), bow-thruster (Eq. 6.12–6.14) or integrated (Eq. 6.22–6.24).
        #[arg(long)]
        preset: Option<String>,
        /// Derivatives always kept, e.g. `Yvdot,Nrdot`.
        #[arg(long)]
        keep: Option<String>,
        /// A campaign whose records the reduced model reconstructs (NRMS per record).
        #[arg(long)]
        campaign: Option<PathBuf>,
        /// The campaign's configuration of the model (default: its only one).
        #[arg(long)]
        config: Option<String>,
        #[command(flatten)]
        args: SimArgs,
        /// Folder for reduced.coefficients.json and reduction.json.
        #[arg(long)]
        out: PathBuf,
    },
    /// Azimuth thruster models: propulsion points and Eq. 6.18 terms, Bayesian-regularized networks.
    #[command(subcommand)]
    Thruster(ThrusterCommand),
    /// Show what pmm reads from a record file before writing the manifest: format,
    /// columns and header units, sampling, duration, and the periods it holds for ω.
    ///
    /// Example: pmm inspect fixtures/osv-bare/bare-sway-U2.csv --omega 0.053763
    Inspect {
        /// A record file (CSV, Parquet, OpenFOAM force.dat/forces.dat or its folder, STAR-CCM+, CFX).
        file: PathBuf,
        /// Oscillation frequency ω [rad/s] of the run, to count whole periods.
        #[arg(long, conflicts_with = "period")]
        omega: Option<f64>,
        /// Or its period [s].
        #[arg(long)]
        period: Option<f64>,
        /// The time column (default: one called time, t, Physical Time or Time, else the first).
        #[arg(long)]
        time: Option<String>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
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

#[derive(Subcommand)]
enum ThrusterCommand {
    /// Propulsion points (Eq. 6.15–6.17, Tab. 6.10) and the Eq. 6.18 terms from
    /// thruster-fixed oblique-flow data (columns delta_deg, J, kFx, kFy, kQz).
    ///
    /// Example (Tab. 6.8/6.9, t and w calibrated on Tab. 6.10's δ = 0 row):
    /// pmm thruster points --data ../shared/reference/osv-azimuth-thruster.csv --resistance 11528 --calibrate 0.23,0.81,0.91 --out thr/
    Points(cli::thruster::PointsArgs),
    /// Train a Bayesian-regularized network (ensembles of groups, the best by the
    /// normalized validation and test MSE); writes network.json, metrics.json, predictions.csv, a plot.
    ///
    /// Example: pmm thruster train --data ../shared/reference/osv-azimuth-thruster.csv --inputs delta_deg,J --output kFy --layers 12 --test-rows J=0.6 --ensemble 10x10 --seed 1 --out net/
    Train(cli::thruster::TrainArgs),
    /// Predict with a trained network: its input columns of FILE.csv in, predictions out.
    ///
    /// Example: pmm thruster predict net/network.json --data ../shared/reference/osv-azimuth-thruster.csv --out predictions.csv
    Predict {
        /// network.json of `pmm thruster train`.
        network: PathBuf,
        /// CSV with the network's input columns (and its output column, for the MSE).
        #[arg(long)]
        data: PathBuf,
        /// Output CSV (default: stdout).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The exit statuses (README, "Exit statuses").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Exit {
    /// Everything ran and is valid.
    Ok = 0,
    /// An I/O or internal error.
    Internal = 1,
    /// The input is wrong (nothing written).
    BadInput = 2,
    /// Some runs or stages failed; what the others determine was written.
    Partial = 3,
    /// A result is not valid (a diverged maneuver): written, flagged, not used.
    Invalid = 4,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        ExitCode::from(e as u8)
    }
}

/// Exit status 0, or the error on stderr and status 2 (bad input).
fn exit_with(r: Result<(), String>) -> ExitCode {
    exit_status(r.map(|()| Exit::Ok))
}

/// The command's own status, or the error on stderr and status 2 (bad input).
fn exit_status(r: Result<Exit, String>) -> ExitCode {
    match r {
        Ok(e) => e.into(),
        Err(e) => {
            eprintln!("error: {}", pmm::strict::people(&e.to_string()));
            Exit::BadInput.into()
        }
    }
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
        Command::Run {
            campaign,
            out,
            with,
            args,
            preset,
            perturbation,
            threshold,
            format,
        } => run_cmd(
            &campaign,
            &out,
            &with,
            &args,
            preset.as_deref(),
            perturbation,
            threshold,
            &format,
        ),
        Command::Identify {
            campaign,
            out,
            format,
            order,
            periods,
            partial,
        } => identify(&campaign, out.as_deref(), format, order, periods, partial),
        Command::Simulate { models, args, out } => {
            exit_status(simulate_cmd(&models, &args, out.as_deref()))
        }
        Command::Plot { campaign, out } => exit_with(plot_cmd(&campaign, &out)),
        Command::Compare {
            a,
            b,
            configs,
            out,
            threshold,
            top,
        } => match compare_cmd(
            &a,
            b.as_deref(),
            configs.as_deref(),
            out.as_deref(),
            threshold,
            top,
        ) {
            Ok(()) => Exit::Ok.into(),
            Err(e) => {
                eprintln!("error: {}", pmm::strict::people(&e.to_string()));
                Exit::BadInput.into()
            }
        },
        Command::Sensitivity {
            models,
            args,
            terms,
            perturbation,
            both_signs,
            weights,
            threshold,
            threads,
            format,
            out,
        } => exit_with(cli::study::sensitivity(
            &models,
            &args,
            &cli::study::SensitivityCmd {
                terms: terms.as_deref(),
                perturbation,
                both_signs,
                weights: &weights,
                threshold,
                threads,
                format,
                out: out.as_deref(),
            },
        )),
        Command::Replace {
            models,
            with,
            terms,
            args,
            weights,
            out,
        } => exit_with(cli::study::replace(
            &models,
            &with,
            &terms,
            &args,
            &weights,
            out.as_deref(),
        )),
        Command::Reduce {
            models,
            from,
            preset,
            keep,
            campaign,
            config,
            args,
            out,
        } => exit_with(cli::study::reduce_cmd(
            &models,
            &args,
            &cli::study::ReduceCmd {
                from: from.as_deref(),
                preset: preset.as_deref(),
                keep: keep.as_deref(),
                campaign: campaign.as_deref(),
                config: config.as_deref(),
                out: &out,
            },
        )),
        Command::Inspect {
            file,
            omega,
            period,
            time,
            json,
        } => exit_with(inspect_cmd(
            &file,
            omega.or(period.map(|p| std::f64::consts::TAU / p)),
            time.as_deref(),
            json,
        )),
        Command::Thruster(t) => exit_with(match t {
            ThrusterCommand::Points(a) => cli::thruster::points(&a),
            ThrusterCommand::Train(a) => cli::thruster::train(&a),
            ThrusterCommand::Predict { network, data, out } => {
                cli::thruster::predict(&network, &data, out.as_deref())
            }
        }),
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
                return Exit::BadInput.into();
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
                    eprintln!("error: {}", pmm::strict::people(&e.to_string()));
                    return Exit::BadInput.into();
                }
            };
            let plan = match read_plan(&plan) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: {}", pmm::strict::people(&e.to_string()));
                    return Exit::BadInput.into();
                }
            };
            match synthesize(&coef, &plan, &opts, &out) {
                Ok(m) => {
                    println!("wrote {}", m.display());
                    Exit::Ok.into()
                }
                Err(e) => {
                    eprintln!("error: {}", pmm::strict::people(&e.to_string()));
                    Exit::BadInput.into()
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
                eprintln!("error: {}", pmm::strict::people(&e.to_string()));
            }
            eprintln!(
                "{} problem(s) in {}; nothing written",
                errors.len(),
                path.display()
            );
            return Exit::BadInput.into();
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
        eprintln!("error: {}", pmm::strict::people(&e.to_string()));
    }
    if !outcome.errors.is_empty() && !partial {
        eprintln!(
            "{} problem(s); nothing written (with --partial, what the good runs determine is written)",
            outcome.errors.len()
        );
        return Exit::BadInput.into();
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
            return Exit::Internal.into();
        }
        for (config, file) in &files {
            let p = dir.join(format!("{config}.coefficients.json"));
            if let Err(e) = file.write(&p) {
                eprintln!("error: {}: cannot write: {e}", p.display());
                return Exit::Internal.into();
            }
            let d = dir.join(format!("{config}.diagnostics.json"));
            let text =
                serde_json::to_string_pretty(&report.diagnostics(&campaign, config)).expect("json");
            if let Err(e) = write_atomic(&d, text.as_bytes()) {
                eprintln!("error: {}: cannot write: {e}", d.display());
                return Exit::Internal.into();
            }
            eprintln!("wrote {} and {}", p.display(), d.display());
        }
    }
    if outcome.errors.is_empty() {
        Exit::Ok.into()
    } else {
        eprintln!(
            "{} problem(s): partial results (exit status 3)",
            outcome.errors.len()
        );
        Exit::Partial.into()
    }
}

/// The maneuver and steering options of `pmm simulate`.
#[derive(clap::Args)]
struct SimArgs {
    /// turning, zigzag or schedule.
    #[arg(long, value_enum, default_value = "turning")]
    maneuver: ManeuverKind,
    /// Rudder angle [deg] of the turning circle or zig-zag, to the side of --side; a
    /// negative angle turns to the other side (δ > 0 is rudder to port).
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    rudder: f64,
    /// Heading change [deg] that reverses the zig-zag rudder.
    #[arg(long, allow_negative_numbers = true)]
    heading: Option<f64>,
    /// Side of the turn (of the first rudder of a zig-zag).
    #[arg(long, value_enum, default_value = "starboard")]
    side: Side,
    /// Schedule CSV with columns t [s], delta [deg] (positive to port).
    #[arg(long)]
    commands: Option<PathBuf>,
    /// Time step [s].
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    step: f64,
    /// Duration after execute [s] (at most 2,000,000 steps).
    #[arg(long, default_value_t = 900.0, allow_negative_numbers = true)]
    duration: f64,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    integrator: IntegratorArg,
    /// Start at u = U0, v = 0, δ = 0 instead of the straight-course equilibrium.
    #[arg(long)]
    no_trim: bool,
    /// Largest rudder angle [deg] (default: the model's, else 35).
    #[arg(long, allow_negative_numbers = true)]
    max_rudder: Option<f64>,
    /// Largest rudder rate [deg/s] (default: the model's, else 2.32, i.e. 65° in 28 s).
    #[arg(long, allow_negative_numbers = true)]
    rudder_rate: Option<f64>,
    /// Rudder lag time constant [s] (default: the model's, else none).
    #[arg(long, allow_negative_numbers = true)]
    rudder_lag: Option<f64>,
    /// Azimuth thrusters: leave out the azimuth-speed corrector of Eq. 6.25–6.26.
    #[arg(long)]
    no_corrector: bool,
    /// Azimuth thrusters: cross-flow reduction C1,C2 of Eq. 6.27 (e.g. 0.45,0.75; 1,1 for
    /// the full geometric cross-flow).
    #[arg(long, value_parser = pair)]
    crossflow: Option<(f64, f64)>,
    /// Azimuth thruster NAME runs as MODE: off, steered or fixed:DEG (repeatable), e.g.
    /// `--thruster starboard=off` for one thruster working.
    #[arg(long = "thruster")]
    thruster: Vec<String>,
}

fn inspect_cmd(
    file: &Path,
    omega: Option<f64>,
    time: Option<&str>,
    json: bool,
) -> Result<(), String> {
    if let Some(w) = omega.filter(|w| !(w.is_finite() && *w > 1e-9 && *w < 1e9)) {
        return Err(format!(
            "ω = {} rad/s: give --omega between 1e-9 and 1e9 rad/s (or --period in s)",
            pmm::text::num(w)
        ));
    }
    let i = pmm::ingest::inspect(file, time).map_err(|e| e.to_string())?;
    if json {
        let mut v = serde_json::to_value(&i).expect("json");
        if let Some(w) = omega {
            v["periods"] = json!(i.periods(w));
        }
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
        return Ok(());
    }
    use pmm::text::num_sig;
    println!("{}: format {}", i.path.display(), i.format);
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
    if let Some(w) = omega {
        let p = i.periods(w);
        let whole = (p + 1e-3).floor();
        println!(
            "ω = {} rad/s (period {} s in file time units): {} periods recorded, {} whole; {}",
            num_sig(w, 6),
            num_sig(std::f64::consts::TAU / w, 6),
            num_sig(p, 4),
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

#[allow(clippy::too_many_arguments)] // the flags of one command, passed through once
fn run_cmd(
    campaign: &Path,
    out: &Path,
    with: &[PathBuf],
    a: &SimArgs,
    preset: Option<&str>,
    perturbation: f64,
    threshold: f64,
    format: &str,
) -> ExitCode {
    let setup = (|| -> Result<pmm::pipeline::PipelineOptions, String> {
        if !["html", "markdown", "latex"].contains(&format) {
            return Err(format!(
                "--format `{format}`: write html, markdown or latex"
            ));
        }
        let extra = load_models(with, a)?;
        let (maneuver, options) = sim_setup(&extra, a)?;
        if a.maneuver == ManeuverKind::Zigzag {
            return Err(
                "the pipeline's reference maneuver is a turning circle: use --maneuver turning"
                    .into(),
            );
        }
        let preset = preset
            .map(|p| p.parse::<pmm::reduce::Preset>().map_err(|e| e.to_string()))
            .transpose()?;
        Ok(pmm::pipeline::PipelineOptions {
            extra,
            extra_paths: with.iter().map(|p| p.display().to_string()).collect(),
            scenario: pmm::sensitivity::Scenario {
                maneuver: maneuver.clone(),
                options,
            },
            scenario_text: format!(
                "{}, {} s, {}",
                pmm::simulate::output::describe(&maneuver),
                pmm::text::num(a.duration),
                if a.no_trim {
                    "from u = U0, v = 0"
                } else {
                    "from the trimmed approach"
                }
            ),
            preset,
            rank: pmm::sensitivity::RankOptions {
                perturbations: vec![perturbation],
                threshold,
                ..Default::default()
            },
            compare_threshold: 0.05,
            command: std::env::args().skip(1).collect::<Vec<_>>().join(" "),
        })
    })();
    let opts = match setup {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {}", pmm::strict::people(&e.to_string()));
            return Exit::BadInput.into();
        }
    };
    let outcome = pmm::pipeline::run(campaign, out, &opts, &|stage| eprintln!("stage {stage} …"));
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {}", pmm::strict::people(&e.to_string()));
            return Exit::Internal.into();
        }
    };
    for s in &outcome.stages {
        match &s.status {
            pmm::pipeline::Status::Ok => {
                eprintln!("  {:<9} ok, {} files", s.stage, s.outputs.len())
            }
            pmm::pipeline::Status::Failed(w) => eprintln!("  {:<9} FAILED: {w}", s.stage),
            pmm::pipeline::Status::Skipped(w) => eprintln!("  {:<9} skipped: {w}", s.stage),
            pmm::pipeline::Status::Invalid(w) => {
                eprintln!("  {:<9} ran, NOT VALID: {w}", s.stage)
            }
        }
    }
    let file = match format {
        "markdown" => "report.md",
        "latex" => "report.tex",
        _ => "report.html",
    };
    let path = out.join(file);
    if format == "latex" {
        if let Ok(t) = std::fs::read_to_string(&path) {
            print!("{t}");
        }
    }
    println!("report: {}", path.display());
    let identify_failed = outcome
        .stages
        .first()
        .is_some_and(|s| matches!(s.status, pmm::pipeline::Status::Failed(_)));
    let any = |f: fn(&pmm::pipeline::Status) -> bool| outcome.stages.iter().any(|s| f(&s.status));
    if identify_failed {
        Exit::BadInput.into()
    } else if any(|s| matches!(s, pmm::pipeline::Status::Failed(_))) {
        Exit::Partial.into()
    } else if any(|s| matches!(s, pmm::pipeline::Status::Invalid(_))) {
        Exit::Invalid.into()
    } else {
        Exit::Ok.into()
    }
}

/// Reads coefficient files, naming the file in the error.
fn read_models(models: &[PathBuf]) -> Result<Vec<CoefficientFile>, String> {
    models
        .iter()
        .map(|p| CoefficientFile::read(p).map_err(|e| e.to_string()))
        .collect()
}

/// Reads coefficient files and applies the azimuth thruster flags.
fn load_models(models: &[PathBuf], a: &SimArgs) -> Result<Vec<CoefficientFile>, String> {
    use pmm::coefficients::{AzimuthOptions, ThrusterMode};
    let mut files = read_models(models)?;
    let names: Vec<String> = files
        .iter()
        .flat_map(|f| f.azimuth_thrusters.iter().map(|t| t.name.clone()))
        .collect();
    if (a.no_corrector || a.crossflow.is_some() || !a.thruster.is_empty()) && names.is_empty() {
        return Err("--no-corrector, --crossflow and --thruster act on azimuth thruster devices, and no file has `azimuth_thrusters` (e.g. fixtures/osv-sim/thrusters.coefficients.json)".into());
    }
    for spec in &a.thruster {
        let (name, mode) = spec.split_once('=').ok_or_else(|| {
            format!("--thruster `{spec}`: write NAME=off, NAME=steered or NAME=fixed:DEG")
        })?;
        let mode = match mode {
            "off" => ThrusterMode::Off,
            "steered" => ThrusterMode::Steered,
            m => match m.strip_prefix("fixed:").map(str::parse::<f64>) {
                Some(Ok(d)) if d.is_finite() => ThrusterMode::Fixed(d),
                _ => {
                    return Err(format!(
                        "--thruster `{spec}`: write NAME=off, NAME=steered or NAME=fixed:DEG"
                    ))
                }
            },
        };
        let mut found = false;
        for t in files
            .iter_mut()
            .flat_map(|f| f.azimuth_thrusters.iter_mut())
            .filter(|t| t.name == name)
        {
            t.mode = mode;
            found = true;
        }
        if !found {
            return Err(format!(
                "--thruster `{spec}`: no thruster `{name}`; the model has {}",
                names.join(", ")
            ));
        }
    }
    for f in files.iter_mut().filter(|f| !f.azimuth_thrusters.is_empty()) {
        let o = f
            .azimuth_options
            .get_or_insert_with(AzimuthOptions::default);
        if a.no_corrector {
            o.corrector = false;
        }
        if let Some((c1, c2)) = a.crossflow {
            o.crossflow = Some([c1, c2]);
        }
    }
    Ok(files)
}

/// The maneuver and run options that the simulator flags give for these files.
fn sim_setup(
    files: &[CoefficientFile],
    a: &SimArgs,
) -> Result<(pmm::simulate::Maneuver, pmm::simulate::RunOptions), String> {
    use pmm::simulate::*;
    let spec = files.iter().find_map(|f| f.rudder.clone());
    let rudder = Rudder {
        max_angle: a
            .max_rudder
            .or(spec.as_ref().map(|r| r.max_deg))
            .unwrap_or(35.0)
            .to_radians(),
        max_rate: a
            .rudder_rate
            .or(spec.as_ref().map(|r| r.rate_max_degps))
            .unwrap_or(65.0 / 28.0)
            .to_radians(),
        lag: a
            .rudder_lag
            .or(spec.as_ref().map(|r| r.time_constant_s))
            .unwrap_or(0.0),
    };
    let angle = a.signed_angle();
    let maneuver = match a.maneuver {
        ManeuverKind::Turning => Maneuver::Turning { angle },
        ManeuverKind::Zigzag => Maneuver::ZigZag {
            angle,
            heading: a.heading.unwrap_or(a.rudder).to_radians(),
        },
        ManeuverKind::Schedule => {
            let p = a
                .commands
                .as_ref()
                .ok_or("--maneuver schedule needs --commands FILE.csv")?;
            Maneuver::Schedule(schedule::read_schedule(p).map_err(|e| e.to_string())?)
        }
    };
    let opts = RunOptions {
        step: a.step,
        duration: a.duration,
        integrator: match a.integrator {
            IntegratorArg::Rk4 => Integrator::Rk4,
            IntegratorArg::Euler => Integrator::Euler,
        },
        trim: !a.no_trim,
        rudder,
    };
    Ok((maneuver, opts))
}

impl SimArgs {
    /// Positive δ turns to port.
    fn side_sign(&self) -> f64 {
        match self.side {
            Side::Port => 1.0,
            Side::Starboard => -1.0,
        }
    }

    /// The rudder angle [rad] with the sign of the side.
    fn signed_angle(&self) -> f64 {
        self.side_sign() * self.rudder.to_radians()
    }
}

fn simulate_cmd(models: &[PathBuf], a: &SimArgs, out: Option<&Path>) -> Result<Exit, String> {
    use pmm::simulate::*;
    let files = load_models(models, a)?;
    let model = ShipModel::from_files(&files).map_err(|e| e.to_string())?;
    let (maneuver, opts) = sim_setup(&files, a)?;
    let run = simulate(&model, &maneuver, &opts).map_err(|e| e.to_string())?;
    let measures = output::measure(&model, &maneuver, &opts, &run);
    for l in &measures.lines {
        println!("{l}");
    }
    if let Some(dir) = out {
        for p in
            output::write(dir, &run, &measures).map_err(|e| format!("{}: {e}", dir.display()))?
        {
            eprintln!("wrote {}", p.display());
        }
        let beam = files
            .iter()
            .find_map(|f| f.ship.beam)
            .unwrap_or(model.lpp / 6.5);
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
        for p in pmm::plot::maneuver_plots(dir, &run, model.lpp, beam, &title)
            .map_err(|e| e.to_string())?
        {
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

fn compare_cmd(
    a: &Path,
    b: Option<&Path>,
    configs: Option<&str>,
    out: Option<&Path>,
    threshold: f64,
    top: usize,
) -> Result<(), String> {
    use pmm::compare::{compare, increment, TestAmplitudes};
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(format!(
            "--threshold {}: give a fraction of the channel amplitude, 0 or more",
            pmm::text::num(threshold)
        ));
    }
    let joined = |e: Vec<String>| e.join("\n");
    // Two coefficient files, or one campaign with two configurations.
    let (fa, fb, campaign) = match b {
        Some(b) => (
            CoefficientFile::read(a).map_err(|e| e.to_string())?,
            CoefficientFile::read(b).map_err(|e| e.to_string())?,
            None,
        ),
        None => {
            let c =
                read_campaign(a).map_err(|e| joined(e.iter().map(|x| x.to_string()).collect()))?;
            let names: Vec<String> = match configs {
                Some(s) => s.split(',').map(|x| x.trim().to_string()).collect(),
                None => c.configs(),
            };
            if names.len() < 2 {
                return Err(format!("{}: compare needs two configurations, the campaign has {}; give a second coefficient file or --configs A,B", a.display(), c.configs().iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")));
            }
            let report = pmm::identify::identify_campaign(&c, &IdentifyOptions::default())
                .map_err(|e| joined(e.iter().map(|x| x.to_string()).collect()))?;
            let mut files = report.coefficient_files(&c);
            let pick =
                |n: &str, files: &mut std::collections::BTreeMap<String, CoefficientFile>| {
                    files
                        .remove(n)
                        .ok_or_else(|| format!("no configuration `{n}` in {}", a.display()))
                };
            let fa = pick(&names[0], &mut files)?;
            let fb = pick(&names[1], &mut files)?;
            (fa, fb, Some((c, report, names)))
        }
    };
    if fa.speed_scaling != fb.speed_scaling
        || (fa.reference_speed - fb.reference_speed).abs() > 1e-9 * fa.reference_speed
    {
        return Err("the two sets differ in reference_speed or speed_scaling: compare sets of one prime system".into());
    }
    let c = compare(&fa, &fb, &TestAmplitudes::default(), threshold);
    println!("A = {}\nB = {}", fa.name, fb.name);
    print!("{}", c.to_table(top));
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let p = dir.join("comparison.csv");
        write_atomic(&p, c.to_csv().as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
        let q = dir.join("increment.coefficients.json");
        increment(&fa, &fb)
            .write(&q)
            .map_err(|e| format!("{}: {e}", q.display()))?;
        eprintln!("wrote {} and {}", p.display(), q.display());
        if let Some((camp, report, names)) = &campaign {
            let (lpp, rho) = (camp.ship.lpp, camp.ship.rho);
            let u0 = camp.reference_speed;
            // The first run of each test at U0 in each configuration.
            let run_of = |config: &str, test: pmm::motion::TestKind| {
                report.runs.iter().find(|r| {
                    r.spec.config == config
                        && r.spec.motion.kind == test
                        && (r.spec.motion.speed - u0).abs() < 1e-9 * u0
                })
            };
            for test in [
                pmm::motion::TestKind::Surge,
                pmm::motion::TestKind::Sway,
                pmm::motion::TestKind::Yaw,
                pmm::motion::TestKind::SwayYaw,
            ] {
                let (Some(ra), Some(rb)) = (run_of(&names[0], test), run_of(&names[1], test))
                else {
                    continue;
                };
                let title = format!(
                    "{test} test: {} − {} over the last period",
                    names[1], names[0]
                );
                let mut written = pmm::plot::panels_plot(
                    dir,
                    &format!("difference-{test}"),
                    &title,
                    "t/T [−]",
                    &pmm::plot::difference_panels(ra, rb, lpp, rho),
                )
                .map_err(|e| e.to_string())?;
                if let (Some(pa), Some(pb)) = (
                    pmm::polynomial::polynomial_route(ra, lpp, rho),
                    pmm::polynomial::polynomial_route(rb, lpp, rho),
                ) {
                    let x = match test {
                        pmm::motion::TestKind::Surge => "Δu′ [−]",
                        pmm::motion::TestKind::Sway => "v′ [−]",
                        _ => "r′ [−]",
                    };
                    let title = format!(
                        "{test} test: force against velocity, {} and {}",
                        names[0], names[1]
                    );
                    written.extend(
                        pmm::plot::panels_plot(
                            dir,
                            &format!("polynomials-{test}"),
                            &title,
                            x,
                            &pmm::plot::overlay_polynomial_panels(&pa, &pb, &names[0], &names[1]),
                        )
                        .map_err(|e| e.to_string())?,
                    );
                }
                for w in written {
                    eprintln!("wrote {}", w.display());
                }
            }
        }
    }
    Ok(())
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
