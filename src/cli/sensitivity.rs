//! `pmm sensitivity`: Mucha's ranking (`pmm::studies::sensitivity::rank`), or the
//! ranking by one measure of any maneuver (`rank_by_measure`).

use crate::cli::args::{Format, SimArgs};
use crate::cli::{exit_status, study, Exit};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
/// The flags of `pmm sensitivity`.
pub struct Args {
    /// Coefficient files; terms of the same name add up.
    #[arg(required = true)]
    pub models: Vec<PathBuf>,
    #[command(flatten)]
    pub args: SimArgs,
    /// Derivatives and groups to perturb, e.g. `Yr,Nrrr` or `Y-r` (every Y term with r
    /// or ṙ) or `N-vr`; default: all.
    #[arg(long)]
    pub terms: Option<String>,
    /// Relative perturbation p.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub perturbation: f64,
    /// Also run −p as a second pass.
    #[arg(long)]
    pub both_signs: bool,
    /// Weights of advance, tactical and turning diameter.
    #[arg(long, default_value = "0.4,0.4,0.2")]
    pub weights: String,
    /// Rank by this measure of the maneuver (a key of its metrics.json, e.g.
    /// loop_width_deg, first.half_time_s): the relative change of that one measure
    /// instead of Mucha's turning parameters. Default: Mucha's for a turn, the
    /// maneuver's own measure (the spiral's loop width, the pull-out's residual gap or
    /// half time, the zig-zag's first overshoot) for any other.
    #[arg(long)]
    pub measure: Option<String>,
    /// Error [%] above which a derivative is significant.
    #[arg(long, default_value_t = 5.0)]
    pub threshold: f64,
    /// Threads (0: all cores). The ranking is the same whatever the count.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// What to print on stdout.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Folder for sensitivity.csv, .json, .md and the bar chart (.svg, .png).
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Runs `pmm sensitivity`.
pub fn run(a: Args) -> ExitCode {
    let out = a.out.as_deref();
    exit_status(crate::cli::folder::with_out(out, a.force, |dir| {
        study::sensitivity(
            &a.models,
            &a.args,
            &study::SensitivityCmd {
                terms: a.terms.as_deref(),
                perturbation: a.perturbation,
                both_signs: a.both_signs,
                weights: &a.weights,
                threshold: a.threshold,
                measure: a.measure.as_deref(),
                threads: a.threads,
                format: a.format,
                out: dir,
            },
        )
        .map(|()| Exit::Ok)
    }))
}
