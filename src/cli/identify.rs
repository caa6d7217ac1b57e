//! `pmm identify`: read a campaign, fit, identify, print the table and write one
//! coefficient file and one diagnostics file per configuration.

use crate::cli::args::Format;
use crate::cli::{exit_status, CliError, Exit};
use pmm::identify::{identify_campaign_with, IdentifyOptions};
use pmm::ingest::read_campaign;
use pmm::present::table::{render, TableFormat};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm identify`.
pub struct Args {
    /// The campaign manifest (campaign.json).
    pub campaign: PathBuf,
    /// Folder for `<config>.coefficients.json` and `<config>.diagnostics.json`.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// What to print on stdout.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Fourier order of the fit, 3 to 8.
    #[arg(long, default_value_t = 3)]
    pub order: usize,
    /// Whole periods analysed, overriding every run's `periods`.
    #[arg(long)]
    pub periods: Option<usize>,
    /// When runs fail, still write what the good runs determine (exit status 3).
    #[arg(long)]
    pub partial: bool,
}

/// Runs `pmm identify`.
pub fn run(a: Args) -> ExitCode {
    exit_status(crate::cli::folder::with_out(
        a.out.as_deref(),
        a.force,
        |out| identify(&a.campaign, out, a.format, a.order, a.periods, a.partial),
    ))
}

fn identify(
    path: &Path,
    out: Option<&Path>,
    format: Format,
    order: usize,
    periods: Option<usize>,
    partial: bool,
) -> Result<Exit, CliError> {
    if pmm::ingest::free::lists_free_running(path) {
        return crate::cli::free::identify_free(path, out);
    }
    let campaign = match read_campaign(path) {
        Ok(c) => c,
        Err(errors) => {
            for e in &errors {
                eprintln!("error: {}", crate::cli::people(&e.to_string()));
            }
            eprintln!(
                "{} problem(s) in {}; nothing written",
                errors.len(),
                path.display()
            );
            return Ok(Exit::BadInput);
        }
    };
    let opts = IdentifyOptions {
        order,
        periods,
        ..IdentifyOptions::default()
    };
    let bar = super::bar(campaign.runs.len() as u64, "reading and fitting runs");
    let outcome =
        identify_campaign_with(&campaign, &opts, &|done, _| bar.set_position(done as u64));
    bar.finish_and_clear();
    let report = outcome.report;
    for e in &outcome.errors {
        eprintln!("error: {}", crate::cli::people(&e.to_string()));
    }
    if !outcome.errors.is_empty() && !partial {
        eprintln!(
            "{} problem(s); nothing written (with --partial, what the good runs determine is written)",
            outcome.errors.len()
        );
        return Ok(Exit::BadInput);
    }
    for w in &report.warnings {
        eprintln!("{}", crate::cli::people(&w.to_string()));
    }
    let files = report.coefficient_files(&campaign);
    let fmt = match format {
        Format::Table => Some(TableFormat::Table),
        Format::Csv => Some(TableFormat::Csv),
        Format::Markdown => Some(TableFormat::Markdown),
        Format::Latex => Some(TableFormat::Latex),
        Format::Json => None,
    };
    if fmt == Some(TableFormat::Latex) {
        print!(
            "{}",
            pmm::present::latex::preamble(&format!("{}: identified derivatives", campaign.name))
        );
    }
    match fmt {
        Some(f) => {
            for config in campaign.configs() {
                print_config(&report, &campaign, &config, f);
            }
            if f == TableFormat::Latex {
                println!("\\end{{document}}");
            }
        }
        None => println!("{}", serde_json::to_string_pretty(&files).expect("json")),
    }
    if let Some(dir) = out {
        write(&report, dir, &campaign)?;
    }
    if outcome.errors.is_empty() {
        Ok(Exit::Ok)
    } else {
        eprintln!(
            "{} problem(s): partial results (exit status 3)",
            outcome.errors.len()
        );
        Ok(Exit::Partial)
    }
}

/// One configuration's tables in format `f`: the reference group's derivatives (with the
/// reconstruction and the MRM tables in the plain table), the static tests' and the MMG
/// block's.
fn print_config(
    report: &pmm::identify::IdentifyReport,
    campaign: &pmm::ingest::Campaign,
    config: &str,
    f: TableFormat,
) {
    if let Some(g) = report.reference_group(config, campaign.reference_speed) {
        let title = if campaign.name.is_empty() {
            format!("configuration `{config}`")
        } else {
            format!("{} — configuration `{config}`", campaign.name)
        };
        print!("{}", render(g, &title, f));
        if !matches!(f, TableFormat::Csv | TableFormat::Latex) {
            println!();
        }
        if f == TableFormat::Table {
            print!(
                "{}",
                pmm::present::table::render_reconstruction(&report.reconstruction, g)
            );
            println!();
            let mrm = pmm::present::table::render_mrm(g);
            if !mrm.is_empty() {
                println!("{mrm}");
            }
        }
    }
    if let Some(st) = report.statics.iter().find(|s| s.config == config) {
        let title = format!(
            "{} — configuration `{config}`, static captive tests",
            campaign.name
        );
        print!("{}", render(&st.as_group(), &title, f));
        if f == TableFormat::Table {
            println!("{}\n", st.summary());
        }
    }
    if let Some(m) = report.mmg.iter().find(|m| m.config == config) {
        if f == TableFormat::Table {
            println!("{}", pmm::present::table::render_mmg(m));
        }
    }
}

/// Each configuration's coefficient file and diagnostics into `dir`, named on stderr.
fn write(
    report: &pmm::identify::IdentifyReport,
    dir: &Path,
    campaign: &pmm::ingest::Campaign,
) -> Result<(), CliError> {
    for pair in report.write_files(dir, campaign)?.chunks(2) {
        if let [p, d] = pair {
            eprintln!(
                "wrote {} and {}",
                crate::cli::folder::shown(p).display(),
                crate::cli::folder::shown(d).display()
            );
        }
    }
    Ok(())
}
