//! `pmm compare`: two coefficient sets, or two configurations of one campaign.

use crate::cli::{exit_status, flag, CliError, Exit};
use pmm::coefficients::CoefficientFile;
use pmm::identify::IdentifyOptions;
use pmm::ingest::read_campaign;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm compare`.
pub struct Args {
    /// Set A (the reference, e.g. the bare hull), or a campaign manifest.
    pub a: PathBuf,
    /// Set B (omitted when A is a campaign).
    pub b: Option<PathBuf>,
    /// With a campaign: the configurations A,B (default: the first two).
    #[arg(long)]
    pub configs: Option<String>,
    /// Folder for comparison.csv and increment.coefficients.json.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// Force change (fraction of the channel's amplitude) above which a difference is significant.
    #[arg(long, default_value_t = 0.05)]
    pub threshold: f64,
    /// Rows printed.
    #[arg(long, default_value_t = 25)]
    pub top: usize,
}

/// Runs `pmm compare`.
pub fn run(a: Args) -> ExitCode {
    exit_status(crate::cli::folder::with_out(
        a.out.as_deref(),
        a.force,
        |dir| {
            compare_cmd(
                &a.a,
                a.b.as_deref(),
                a.configs.as_deref(),
                dir,
                a.threshold,
                a.top,
            )
            .map(|()| Exit::Ok)
        },
    ))
}

fn compare_cmd(
    a: &Path,
    b: Option<&Path>,
    configs: Option<&str>,
    out: Option<&Path>,
    threshold: f64,
    top: usize,
) -> Result<(), CliError> {
    use pmm::studies::compare::{compare, increment, TestAmplitudes};
    if let Some(why) = pmm::studies::compare::bad_threshold(threshold) {
        return Err(flag(why));
    }
    // Two coefficient files, or one campaign with two configurations.
    let (fa, fb, campaign) = match b {
        Some(b) => (CoefficientFile::read(a)?, CoefficientFile::read(b)?, None),
        None => {
            let c = read_campaign(a)?;
            let names: Vec<String> = match configs {
                Some(s) => s.split(',').map(|x| x.trim().to_string()).collect(),
                None => c.configs(),
            };
            if names.len() < 2 {
                return Err(flag(format!("{}: compare needs two configurations, the campaign has {}; give a second coefficient file or --configs A,B", a.display(), c.configs().iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", "))));
            }
            let report = pmm::identify::identify_campaign(&c, &IdentifyOptions::default())?;
            let mut files = report.coefficient_files(&c);
            let pick =
                |n: &str, files: &mut std::collections::BTreeMap<String, CoefficientFile>| {
                    files
                        .remove(n)
                        .ok_or_else(|| flag(format!("no configuration `{n}` in {}", a.display())))
                };
            let fa = pick(&names[0], &mut files)?;
            let fb = pick(&names[1], &mut files)?;
            (fa, fb, Some((c, report, names)))
        }
    };
    if let Some(why) = pmm::studies::compare::incomparable(&fa, &fb, threshold) {
        return Err(flag(why));
    }
    let c = compare(&fa, &fb, &TestAmplitudes::default(), threshold);
    println!("A = {}\nB = {}", fa.name, fb.name);
    print!("{}", c.to_table(top));
    if let Some(dir) = out {
        if fa.derivatives.is_empty() && fb.derivatives.is_empty() {
            // Two MMG models: no increment (the MMG model is not a sum of terms) and no
            // force–velocity polynomials to overlay.
            let p = c.write_csv(dir)?;
            eprintln!(
                "wrote {} (two MMG models: no increment file, and no polynomial plots)",
                crate::cli::folder::shown(&p).display()
            );
            return Ok(());
        }
        let [p, q] = c.write_files(dir, &increment(&fa, &fb))?;
        eprintln!(
            "wrote {} and {}",
            crate::cli::folder::shown(&p).display(),
            crate::cli::folder::shown(&q).display()
        );
        for w in
            pmm::present::plot::compare::set_plots(dir, &fa, &fb, &c, &TestAmplitudes::default())?
        {
            eprintln!("wrote {}", crate::cli::folder::shown(&w).display());
        }
        if let Some((camp, report, names)) = &campaign {
            for w in pmm::present::plot::compare::campaign_plots(
                dir, camp, report, &names[0], &names[1],
            )? {
                eprintln!("wrote {}", crate::cli::folder::shown(&w).display());
            }
        }
    }
    Ok(())
}
