//! `pmm run`: the whole pipeline (`pmm::pipeline`) with its report.

use crate::cli::args::{load_models, sim_setup, SimArgs};
use crate::cli::{flag, write_error, CliError, Exit};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm run`.
pub struct Args {
    /// The campaign manifest.
    pub campaign: PathBuf,
    /// Output folder, published whole: identify/, plots/, compare/, simulate/<config>/,
    /// rank/<config>/, uncertainty/<config>/, reduce/<config>/, report.html, .md, .tex,
    /// report-tables.tex, run.json and outputs.json (docs/pipeline.md lists each file).
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// Coefficient files added to every configuration's model for the maneuvers
    /// (azimuth thrusters, ship mass); repeat for several.
    #[arg(long = "with")]
    pub with: Vec<PathBuf>,
    #[command(flatten)]
    pub args: SimArgs,
    /// Reduced structure: bare-hull, bow-thruster or integrated (default: integrated
    /// with azimuth thrusters, else bare-hull).
    #[arg(long)]
    pub preset: Option<String>,
    /// Relative perturbation of the sensitivity ranking.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub perturbation: f64,
    /// Error [%] above which a derivative is significant.
    #[arg(long, default_value_t = 5.0)]
    pub threshold: f64,
    /// The report whose path is printed at the end: html, markdown or latex (latex also
    /// prints the document on stdout). All three are always written.
    #[arg(long, default_value = "html")]
    pub format: String,
    /// Also write report.pdf, report.html printed by headless Chromium (`chromium` on
    /// the PATH): the first page holds the validity verdict and the headline numbers.
    #[arg(long)]
    pub pdf: bool,
    /// Samples of the reference turn's uncertainty study (derivative sets drawn from the
    /// identification's covariance); 0 leaves the study out.
    #[arg(long, default_value_t = 200)]
    pub uncertainty_samples: usize,
    /// Seed of the uncertainty study's draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A free-running record (as `pmm simulate --measured`): each valid configuration's
    /// model on its rudder history, measured by the maneuver the record shows.
    #[arg(long)]
    pub measured: Option<PathBuf>,
    /// Also run each valid configuration's spiral and pull-out (course stability, IMO
    /// MSC.137(76)): stability/<config>/spiral/ and pullout/, and a report section. Each
    /// takes its own default rudder (25° largest spiral step, 20° pull-out), --hold and
    /// --rudder-step.
    #[arg(long)]
    pub stability: bool,
    /// Scale λ of the measured record.
    #[arg(long, default_value_t = 1.0)]
    pub measured_scale: f64,
}

/// Runs `pmm run`.
pub fn run(a: Args) -> ExitCode {
    crate::cli::exit_status(crate::cli::folder::with_dir(&a.out, a.force, |dir| {
        run_cmd(&a, dir)
    }))
}

/// Prints `dir/report.html` to `dir/report.pdf` with headless Chromium.
fn print_pdf(dir: &Path) -> Result<PathBuf, CliError> {
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| {
            std::process::Command::new(b)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .ok_or_else(|| {
            flag(pmm::core::problem::Problem::new(
                "--pdf prints the report with headless Chromium, and none was found",
                "install it (Debian: apt-get install chromium) or leave out --pdf",
            ))
        })?;
    let html = std::fs::canonicalize(dir.join("report.html")).map_err(write_error(dir))?;
    let pdf = dir.join("report.pdf");
    let profile = dir.join(".chromium-profile");
    let out = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-pdf-header-footer",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", pdf.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .map_err(write_error(&pdf))?;
    let _ = std::fs::remove_dir_all(&profile);
    let ok = std::fs::read(&pdf).is_ok_and(|b| b.starts_with(b"%PDF"));
    if !out.status.success() || !ok {
        return Err(CliError::Write {
            path: pdf,
            source: std::io::Error::other(format!(
                "{browser} did not print the report: {}",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            )),
        });
    }
    Ok(pdf)
}

use pmm::simulate::setup::ManeuverKind;

/// The pipeline's options from the flags.
fn setup(args: &Args) -> Result<pmm::pipeline::PipelineOptions, CliError> {
    let (with, a) = (&args.with, &args.args);
    let (preset, perturbation, threshold) =
        (args.preset.as_deref(), args.perturbation, args.threshold);
    let format = args.format.as_str();

    if !["html", "markdown", "latex"].contains(&format) {
        return Err(flag(format!(
            "--format `{format}`: write html, markdown or latex"
        )));
    }
    let extra = load_models(with, a)?;
    let (maneuver, options) = sim_setup(&extra, a)?;
    if !maneuver.logic().measured_as_turn() {
        return Err(flag(
            "the pipeline's reference maneuver is a turning circle: use --maneuver turning",
        ));
    }
    let preset = preset
        .map(|p| p.parse::<pmm::studies::reduce::Preset>())
        .transpose()?;
    Ok(pmm::pipeline::PipelineOptions {
        extra,
        extra_paths: with.iter().map(|p| p.display().to_string()).collect(),
        setup: a.setup(),
        scenario: pmm::studies::sensitivity::Scenario {
            maneuver: maneuver.clone(),
            options,
        },
        scenario_text: format!(
            "{}, {} s, {}",
            pmm::simulate::output::describe(&maneuver),
            pmm::core::text::num(a.duration),
            if a.no_trim {
                "from u = U0, v = 0"
            } else {
                "from the trimmed approach"
            }
        ),
        preset,
        rank: pmm::studies::sensitivity::RankOptions {
            perturbations: vec![perturbation],
            threshold,
            ..Default::default()
        },
        compare_threshold: 0.05,
        command: std::env::args().skip(1).collect::<Vec<_>>().join(" "),
        measured: match &args.measured {
            Some(p) => Some(pmm::pipeline::MeasuredInput {
                record: pmm::simulate::read_measured(p, args.measured_scale)?,
                path: p.display().to_string(),
            }),
            None => None,
        },
        stability: if args.stability {
            [ManeuverKind::Spiral, ManeuverKind::PullOut]
                .into_iter()
                .map(|kind| pmm::simulate::setup::Setup {
                    maneuver: kind,
                    rudder: kind.default_rudder(),
                    ..a.setup()
                })
                .collect()
        } else {
            Vec::new()
        },
        uncertainty: (args.uncertainty_samples > 0).then(|| pmm::studies::uncertainty::Options {
            samples: args.uncertainty_samples,
            seed: args.seed,
            ..Default::default()
        }),
    })
}

fn run_cmd(args: &Args, out: &Path) -> Result<Exit, CliError> {
    let campaign = &args.campaign;
    let (format, pdf) = (args.format.as_str(), args.pdf);
    let setup = setup(args);
    let opts = match setup {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {}", crate::cli::people(&e.to_string()));
            return Ok(Exit::BadInput);
        }
    };
    let outcome = pmm::pipeline::run(campaign, out, &opts, &|stage| eprintln!("stage {stage} …"));
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {}", crate::cli::people(&e.to_string()));
            return Ok(Exit::Internal);
        }
    };
    for s in &outcome.stages {
        match &s.status {
            pmm::pipeline::Status::Ok => {
                eprintln!("  {:<11} ok, {} files", s.stage, s.outputs.len())
            }
            pmm::pipeline::Status::Failed(w) => {
                eprintln!(
                    "  {:<11} FAILED: {}",
                    s.stage,
                    crate::cli::folder::shown_text(w)
                )
            }
            pmm::pipeline::Status::Skipped(w) => {
                eprintln!(
                    "  {:<11} skipped: {}",
                    s.stage,
                    crate::cli::folder::shown_text(w)
                )
            }
            pmm::pipeline::Status::Invalid(w) => {
                eprintln!(
                    "  {:<11} ran, NOT VALID: {}",
                    s.stage,
                    crate::cli::folder::shown_text(w)
                )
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
    println!("report: {}", crate::cli::folder::shown(&path).display());
    if pdf {
        match print_pdf(out) {
            Ok(p) => println!("report: {}", crate::cli::folder::shown(&p).display()),
            Err(e) => return Err(e),
        }
    }
    let identify_failed = outcome
        .stages
        .first()
        .is_some_and(|s| matches!(s.status, pmm::pipeline::Status::Failed(_)));
    let any = |f: fn(&pmm::pipeline::Status) -> bool| outcome.stages.iter().any(|s| f(&s.status));
    Ok(if identify_failed {
        Exit::BadInput
    } else if any(|s| matches!(s, pmm::pipeline::Status::Failed(_))) {
        Exit::Partial
    } else if any(|s| matches!(s, pmm::pipeline::Status::Invalid(_))) {
        Exit::Invalid
    } else {
        Exit::Ok
    })
}
