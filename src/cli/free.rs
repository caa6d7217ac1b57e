//! `pmm identify` on a manifest with `free_running` records: the `prior` updated from
//! them (the library's `studies::free::update`), the table printed, the updated file,
//! its diagnostics and the smoothed records written.

use crate::cli::{create_dir, flag, people, write_file, CliError, Exit};
use pmm::coefficients::CoefficientFile;
use pmm::studies::free::update::{update, UpdateOptions};
use std::path::Path;

/// Updates the manifest's prior from its free-running records.
pub fn identify_free(path: &Path, out: Option<&Path>) -> Result<Exit, CliError> {
    let campaign = pmm::ingest::read_free_campaign(path)?;
    let Some(prior_path) = &campaign.prior else {
        return Err(flag(pmm::core::problem::Problem::new(format!("{}: `free_running` records to identify from, but no `prior`",
            path.display()
        ), "name the coefficient file the records update in `prior` (the captive model), or score models on the records with pmm validate")));
    };
    let prior = CoefficientFile::read(prior_path)?;
    let opts = UpdateOptions {
        estimate: campaign.estimate.clone(),
        assume_se: campaign.assume_se,
        prior_se: campaign.prior_se.clone(),
        output_error: campaign.output_error,
        ..UpdateOptions::default()
    };
    let up = update(&prior, &campaign.tested, &campaign.records, &opts)
        .map_err(|e| flag(format!("{}: {e}", path.display())))?;
    for l in up.lines() {
        println!("{}", people(&l));
    }
    for w in &up.warnings {
        eprintln!("warning: {}", people(w));
    }
    if let Some(dir) = out {
        create_dir(dir)?;
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|s| pmm::ingest::free::id_ok(s))
            .unwrap_or("free-running");
        let text = serde_json::to_string_pretty(&up.file).map_err(|e| flag(e.to_string()))? + "\n";
        eprintln!(
            "wrote {}",
            crate::cli::folder::shown(&write_file(
                dir,
                &format!("{stem}.coefficients.json"),
                &text
            )?)
            .display()
        );
        let diag = serde_json::to_string_pretty(&up.diagnostics())
            .map_err(|e| flag(e.to_string()))?
            + "\n";
        eprintln!(
            "wrote {}",
            crate::cli::folder::shown(&write_file(
                dir,
                &format!("{stem}.diagnostics.json"),
                &diag
            )?)
            .display()
        );
        let smoothed = dir.join("smoothed");
        create_dir(&smoothed)?;
        for s in &up.smoothed {
            let p = write_file(
                &smoothed,
                &format!("{}.csv", s.id),
                &pmm::studies::free::smoothed_csv(s),
            )?;
            eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
        }
    }
    Ok(Exit::Ok)
}
