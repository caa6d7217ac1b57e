//! `pmm thruster points|train|predict|tunnel`: parse, call the library, print (`points`
//! and `train` in files of their own).

mod points;
mod train;
pub use points::{points, PointsArgs};
pub use train::{train, TrainArgs};

use crate::cli::{write_error, CliError};
use clap::Subcommand;
use pmm::coefficients::write_atomic;
use pmm::devices::network::Network;
use pmm::ingest::read_table;
use std::path::{Path, PathBuf};

/// The items of a comma-separated list, trimmed, the empty ones left out.
pub(super) fn list(s: &str) -> Vec<String> {
    s.split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// `pmm thruster predict`: the network's prediction of each row of `data`, with the
/// target when the file has its column.
pub fn predict(network: &Path, data: &Path, out: Option<&Path>) -> Result<(), CliError> {
    let net = Network::read(network)?;
    let t = read_table(data, &net.inputs)?;
    let target = read_table(data, std::slice::from_ref(&net.output)).ok();
    let mut csv = format!(
        "{},{}_predicted{}\n",
        net.inputs.join(","),
        net.output,
        if target.is_some() {
            format!(",{}", net.output)
        } else {
            String::new()
        }
    );
    let mut se = 0.0;
    for i in 0..t.len() {
        let x = t.row(i);
        let p = net.predict(&x);
        let xs: Vec<String> = x.iter().map(|v| v.to_string()).collect();
        match &target {
            Some(tt) => {
                se += (tt.columns[0][i] - p).powi(2);
                csv.push_str(&format!("{},{p},{}\n", xs.join(","), tt.columns[0][i]));
            }
            None => csv.push_str(&format!("{},{p}\n", xs.join(","))),
        }
    }
    match out {
        Some(p) => {
            write_atomic(p, csv.as_bytes()).map_err(write_error(&p))?;
            eprintln!("wrote {}", crate::cli::folder::shown(p).display());
        }
        None => print!("{csv}"),
    }
    if target.is_some() {
        eprintln!(
            "MSE against `{}` over {} rows: {:.4e}",
            net.output,
            t.len(),
            se / t.len() as f64
        );
    }
    Ok(())
}

/// `pmm thruster` subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Propulsion points (Eq. 6.15–6.17, Tab. 6.10) and the Eq. 6.18 terms from
    /// thruster-fixed oblique-flow data (columns delta_deg, J, kFx, kFy, kQz).
    ///
    /// Example (Tab. 6.8/6.9, t and w calibrated on Tab. 6.10's δ = 0 row):
    /// pmm thruster points --data ../shared/reference/osv-azimuth-thruster.csv --resistance 11528 --calibrate 0.23,0.81,0.91 --out thr/
    Points(PointsArgs),
    /// Train a Bayesian-regularized network (ensembles of groups, the best by the
    /// normalized validation and test MSE); writes network.json, metrics.json, predictions.csv, a plot.
    ///
    /// Example: pmm thruster train --data ../shared/reference/osv-azimuth-thruster.csv --inputs delta_deg,J --output kFy --layers 12 --test-rows J=0.6 --ensemble 10x10 --seed 1 --out net/
    Train(TrainArgs),
    /// The bow tunnel thruster's bollard operating point (Eq. 4.31–4.34); with --out, a
    /// coefficient file holding it as a simulator device.
    ///
    /// Example (the thesis's thruster, λ = 0.68): pmm thruster tunnel --diameter 1.93 --rate 5.2917 --lambda 0.68 --kt-line -0.6,0.98826 --json
    Tunnel(super::tunnel::Args),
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

/// Runs a `pmm thruster` subcommand.
pub fn run(c: Command) -> std::process::ExitCode {
    super::exit_with(match c {
        Command::Points(mut a) => {
            let force = a.force;
            return super::exit_status(super::folder::staged(
                &mut a,
                |a| &mut a.out,
                force,
                |a| points(a).map(|()| super::Exit::Ok),
            ));
        }
        Command::Train(mut a) => {
            let out = a.out.clone();
            return super::exit_status(super::folder::with_dir(&out, a.force, |dir| {
                a.out = dir.to_path_buf();
                train(&a).map(|()| super::Exit::Ok)
            }));
        }
        Command::Tunnel(a) => super::tunnel::tunnel(&a),
        Command::Predict { network, data, out } => predict(&network, &data, out.as_deref()),
    })
}
