//! `pmm plan`: a campaign designed before it runs (`pmm::studies::plan`).

use crate::cli::{exit_status, CliError, Exit};
use pmm::coefficients::CoefficientFile;
use pmm::studies::plan::write::{write, write_check};
use pmm::studies::plan::{check, make_plan, PlanSpec, Prediction};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm plan`.
pub struct Args {
    /// The plan file (JSON: ship, prior, maneuvers, facility, noise; docs/plan.md).
    pub plan: PathBuf,
    /// Output folder: campaign.json, runs.csv, motions/, plan.json, plan.md.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
    /// Virtual campaigns of the Monte Carlo that predicts each derivative's se (0: none).
    #[arg(long, default_value_t = 20)]
    pub campaigns: usize,
    /// Seed of the first virtual campaign.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Draws of each maneuver's predicted band (0: none).
    #[arg(long, default_value_t = 200)]
    pub band_samples: usize,
    /// Threads of the Monte Carlo (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// An existing campaign manifest to check against the plan: which maneuvers it
    /// covers and which runs to add (check.md, check.json, add.csv).
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Runs `pmm plan`.
pub fn run(a: Args) -> ExitCode {
    let out = a.out.clone();
    exit_status(crate::cli::folder::with_dir(&out, a.force, |dir| {
        plan_cmd(&a, dir).map(|valid| if valid { Exit::Ok } else { Exit::Invalid })
    }))
}

/// Designs and writes the plan; false when a maneuver of the prior diverged (its
/// envelope is then only what the run reached).
fn plan_cmd(a: &Args, dir: &std::path::Path) -> Result<bool, CliError> {
    let spec = PlanSpec::read(&a.plan)?;
    let prior = CoefficientFile::read(&spec.prior)?;
    // The campaign to check is read before the Monte Carlo: a bad one fails at once.
    let checked = a
        .check
        .as_deref()
        .map(pmm::ingest::read_campaign)
        .transpose()?;
    let prediction = Prediction {
        campaigns: a.campaigns,
        seed: a.seed,
        band_samples: a.band_samples,
        threads: a.threads,
    };
    let plan = make_plan(&spec, &prior, &prediction)?;
    for r in &plan.reach {
        for m in &r.messages {
            eprintln!("{}: {m}", r.maneuver);
        }
    }
    println!("{}", plan.cost_line());
    if let Some(st) = &plan.statics {
        println!("{}", st.line());
    }
    if let Some(o) = &plan.optimised {
        for line in o.lines(a.campaigns) {
            println!("{line}");
        }
    }
    for b in &plan.bands {
        for m in &b.measures {
            println!(
                "{}: {} {} predicted 95 % band {} to {}",
                b.maneuver,
                m.measure,
                pmm::core::text::num_sig(m.nominal, 4),
                pmm::core::text::num_sig(m.band[0], 4),
                pmm::core::text::num_sig(m.band[1], 4)
            );
        }
    }
    for w in &plan.warnings {
        eprintln!("warning: {w}");
    }
    let mut written = write(&plan, dir)?;
    let mut tested = None;
    if let Some(campaign) = &checked {
        let c = check(&plan, campaign);
        for m in &c.maneuvers {
            println!("{}", m.line());
        }
        println!("{} planned runs to add (add.csv)", c.add.len());
        written.extend(write_check(&c, dir)?);
        tested = c.tested_box();
    }
    written.extend(pmm::present::plot::plan_plots(dir, &plan, tested)?);
    let is_motion = |p: &&PathBuf| p.components().any(|c| c.as_os_str() == "motions");
    for p in written.iter().filter(|p| !is_motion(p)) {
        println!("wrote {}", crate::cli::folder::shown(p).display());
    }
    println!(
        "wrote {} motion files under {}",
        written.iter().filter(is_motion).count(),
        crate::cli::folder::shown(&dir.join("motions")).display()
    );
    Ok(plan.reach.iter().all(|r| r.valid))
}
