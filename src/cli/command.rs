//! The commands of `pmm` and their dispatch: the flags of each command live in
//! `cli/<command>.rs`; the work is done by the library (`pmm`).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "pmm", version, about = "Hydrodynamic derivatives from captive PMM tests", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once; boxing would only obscure the fields
enum Command {
    /// The whole pipeline: identify every configuration, plot, compare, simulate the
    /// reference turning circle, rank (Mucha), study its uncertainty, reduce, and write
    /// report.html/.md/.tex.
    ///
    /// Example (the bundled OSV with and without the tunnel propeller, steered by two
    /// azimuth thrusters at −30°):
    /// pmm run fixtures/osv-both/campaign.json --with fixtures/osv-sim/thrusters.coefficients.json --rudder 30 --side starboard --no-trim --duration 300 --out out/
    Run(crate::cli::run::Args),
    /// Identify derivatives from a campaign manifest; write one coefficient file per configuration.
    ///
    /// Example: pmm identify fixtures/osv-bare/campaign.json --out out/
    Identify(crate::cli::identify::Args),
    /// Simulate a maneuver with the 3-DOF model of one or more coefficient files.
    ///
    /// Example: pmm simulate fixtures/mariner/mariner.coefficients.json --maneuver turning --rudder 35 --out out/
    ///
    /// Example: pmm simulate hull.json increment.json --maneuver zigzag --rudder 20 --heading 20
    ///
    /// Example (azimuth thruster devices, one of them off):
    /// pmm simulate fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/thrusters.coefficients.json --rudder 60 --max-rudder 60 --side starboard --thruster starboard=off --crossflow 0.45,0.75 --no-trim --duration 300
    Simulate(crate::cli::simulate::Args),
    /// Score models on a set of free-running records: each record simulated on its own
    /// rudder and propeller history from its approach, the ITTC measures measured and
    /// predicted, RMS heading and yaw-rate errors, the end position error.
    ///
    /// Example: pmm validate fixtures/kvlcc2/mmg.coefficients.json fixtures/kvlcc2/mmg-published.coefficients.json --free fixtures/kvlcc2/free-running.json --out out/validate
    Validate(crate::cli::validate::Args),
    /// Plot a campaign: per run the record, Fourier regression and identified model
    /// (Fig. 6.17), and per pure run the force–velocity polynomial (Fig. 6.13–6.16).
    ///
    /// Example: pmm plot fixtures/osv-bare/campaign.json --out plots/
    Plot(crate::cli::plot::Args),
    /// Compare two coefficient sets (e.g. without and with a working tunnel propeller).
    ///
    /// Example: pmm compare out/bare.coefficients.json out/tunnel.coefficients.json --out cmp/
    ///
    /// Or from one campaign holding both configurations (with plots of the record
    /// differences and the overlaid polynomials):
    /// pmm compare fixtures/osv-both/campaign.json --out cmp/
    Compare(crate::cli::compare::Args),
    /// Rank derivatives by Mucha's method (Tab. 6.7): scale each by (1 + p), simulate the
    /// same turning circle, weigh the change of advance, tactical and turning diameter.
    ///
    /// Example (the thesis's turn: bow thruster working, thrusters amidships, 5 minutes):
    /// pmm sensitivity fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/azimuth.coefficients.json --terms Y-r --rudder 0 --no-trim --duration 300 --out sens/
    Sensitivity(crate::cli::sensitivity::Args),
    /// Replacement study (Tab. 6.6): take a group of derivatives from another set and
    /// compare the turning circles.
    ///
    /// Example: pmm replace tunnel.json --with bare.json --terms Y-r --rudder 0 --no-trim --duration 300
    Replace(crate::cli::replace::Args),
    /// Write a reduced coefficient set: a thesis structure (--preset) or what a
    /// sensitivity ranking marks significant (--from), and say how far it is from the full model.
    ///
    /// Example: pmm reduce fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/azimuth.coefficients.json --preset integrated --rudder 0 --no-trim --duration 300 --out red/
    Reduce(crate::cli::reduce::Args),
    /// Azimuth thruster models: propulsion points and Eq. 6.18 terms, Bayesian-regularized networks.
    #[command(subcommand)]
    Thruster(crate::cli::thruster::Command),
    /// Carry a coefficient set to another ship length: the same nondimensional
    /// derivatives, the speed Froude-similar (unless --speed), m′, I′z and x′G kept
    /// (unless given).
    ///
    /// Example (a model-scale set to the ship): pmm scale model.coefficients.json --lpp 320 --out ship.coefficients.json
    Scale(crate::cli::scale::Args),
    /// Show what pmm reads from a record file before writing the manifest: format,
    /// columns and header units, sampling, duration, and the periods it holds for ω.
    ///
    /// Example: pmm inspect fixtures/osv-bare/bare-sway-U2.csv --omega 0.053763
    Inspect(crate::cli::inspect::Args),
    /// Maneuver uncertainty: draw derivative sets from the covariance, simulate each,
    /// and give every measure's mean, spread and 95 % band, with the derivatives whose
    /// uncertainty matters most.
    ///
    /// Example: pmm uncertainty out/tunnel.coefficients.json fixtures/osv-sim/thrusters.coefficients.json --rudder 30 --no-trim --duration 300 --samples 1000 --seed 1 --out unc/
    Uncertainty(crate::cli::uncertainty::Args),
    /// Check an output folder against its outputs.json: every file a command wrote
    /// there, unchanged, and no other (exit 0, or 2 naming each difference).
    ///
    /// Example: pmm verify out/
    Verify(crate::cli::verify::Args),
    /// Virtual PMM: evaluate a coefficient set along a test plan and write a campaign.
    ///
    /// Example: pmm synth truth.coefficients.json --plan plan.csv --out campaign/ --noise 0.01
    Synth(crate::cli::synth::Args),
    /// Plan a campaign before it runs: the runs that cover the maneuvers a prior model
    /// reaches, their motions for CFD and the carriage, and each derivative's predicted
    /// standard error.
    ///
    /// Example: pmm plan fixtures/plan/osv-tunnel.plan.json --out plan/
    Plan(crate::cli::plan::Args),
}

/// Parses the command line and runs the command.
pub fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run(a) => crate::cli::run::run(a),
        Command::Identify(a) => crate::cli::identify::run(a),
        Command::Simulate(a) => crate::cli::simulate::run(a),
        Command::Validate(a) => crate::cli::validate::run(a),
        Command::Plot(a) => crate::cli::plot::run(a),
        Command::Compare(a) => crate::cli::compare::run(a),
        Command::Sensitivity(a) => crate::cli::sensitivity::run(a),
        Command::Replace(a) => crate::cli::replace::run(a),
        Command::Reduce(a) => crate::cli::reduce::run(a),
        Command::Inspect(a) => crate::cli::inspect::run(a),
        Command::Scale(a) => crate::cli::scale::run(a),
        Command::Thruster(t) => crate::cli::thruster::run(t),
        Command::Synth(a) => crate::cli::synth::run(a),
        Command::Plan(a) => crate::cli::plan::run(a),
        Command::Uncertainty(a) => crate::cli::uncertainty::run(a),
        Command::Verify(a) => crate::cli::verify::run(a),
    }
}
