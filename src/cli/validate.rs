//! `pmm validate`: models scored on a set of free-running records.

use crate::cli::{create_dir, exit_status, flag, people, write_file, CliError, Exit, SimArgs};
use pmm::studies::free::{validate, FreeModel, ValidationOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `pmm validate` flags.
#[derive(clap::Args)]
pub struct Args {
    /// Coefficient files, one model each (`A.json+B.json` sums two files into one model).
    #[arg(required = true)]
    pub models: Vec<String>,
    /// The manifest that lists the free-running records (spec §2 `free_running`).
    #[arg(long)]
    pub free: PathBuf,
    /// Folder for summary.json, summary.csv, summary.md and the figures.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub args: SimArgs,
}

/// Runs `pmm validate`.
pub fn run(a: Args) -> ExitCode {
    exit_status(validate_cmd(&a))
}

/// A model's label: its file's stem (several files joined by `+`).
fn label(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("model")
                .trim_end_matches(".json")
                .trim_end_matches(".coefficients")
                .to_string()
        })
        .collect::<Vec<_>>()
        .join("+")
}

fn validate_cmd(a: &Args) -> Result<Exit, CliError> {
    let campaign = pmm::ingest::read_free_campaign(&a.free)?;
    let mut models = Vec::new();
    for m in &a.models {
        let paths: Vec<PathBuf> = m.split('+').map(PathBuf::from).collect();
        let files = crate::cli::load_models(&paths, &a.args)?;
        models.push(FreeModel {
            label: label(&paths),
            files,
        });
    }
    let mut labels: Vec<&str> = Vec::new();
    for m in &models {
        if labels.contains(&m.label.as_str()) {
            return Err(flag(format!(
                "two models are labelled `{}`: give each model once",
                m.label
            )));
        }
        labels.push(&m.label);
    }
    let (_, run) = crate::cli::sim_setup(&models[0].files, &a.args)?;
    let v = validate(&models, &campaign, &ValidationOptions { run })
        .map_err(|e| flag(e.to_string()))?;
    print_summary(&v);
    for w in &v.warnings {
        eprintln!("warning: {}", people(w));
    }
    if let Some(dir) = &a.out {
        write_outputs(dir, &v, &a.free)?;
    }
    let all_valid = v.records.iter().all(|r| r.scores.iter().all(|s| s.valid));
    Ok(if all_valid { Exit::Ok } else { Exit::Invalid })
}

fn print_summary(v: &pmm::studies::free::Validation) {
    for l in v.lines() {
        println!("{l}");
    }
}

fn write_outputs(
    dir: &Path,
    v: &pmm::studies::free::Validation,
    manifest: &Path,
) -> Result<(), CliError> {
    create_dir(dir)?;
    let mut json = v.to_json();
    json["manifest"] = serde_json::json!(manifest.display().to_string());
    let text = serde_json::to_string_pretty(&json).map_err(|e| flag(e.to_string()))? + "\n";
    for (name, body) in [
        ("summary.json", text),
        ("summary.csv", v.to_csv()),
        ("summary.md", v.to_markdown()),
    ] {
        eprintln!("wrote {}", write_file(dir, name, &body)?.display());
    }
    let mut parity = Vec::new();
    for r in &v.records {
        let runs: Vec<(&str, &pmm::simulate::Run)> = r
            .scores
            .iter()
            .map(|s| (s.model.as_str(), &s.run))
            .collect();
        let title = format!(
            "{} — {}",
            r.id,
            pmm::studies::free::maneuver_text(&r.maneuver)
        );
        for p in pmm::present::plot::validation_plots(dir, &r.id, &r.measured, &runs, &title)? {
            eprintln!("wrote {}", p.display());
        }
        for s in &r.scores {
            for (k, group) in ["first overshoot", "second overshoot"]
                .into_iter()
                .enumerate()
            {
                let m = r.measured_overshoots.get(k).map(|o| o.0);
                let p = s.overshoots.get(k).map(|o| o.0);
                if let (Some(m), Some(p)) = (m, p) {
                    parity.push(pmm::present::plot::ParityPoint {
                        model: s.model.clone(),
                        group: group.into(),
                        measured: m,
                        predicted: p,
                    });
                }
            }
        }
    }
    if !parity.is_empty() {
        for p in pmm::present::plot::parity_plot(
            dir,
            "overshoots-parity",
            "zig-zag overshoots: measured and predicted",
            "deg",
            &parity,
        )? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
