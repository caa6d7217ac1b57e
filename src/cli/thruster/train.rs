//! `pmm thruster train`: the Bayesian-regularized network of a thruster's data.

use super::list;
use crate::cli::{create_dir, flag, write_file, CliError};
use pmm::devices::network::{
    split_rows, train_ensemble, Damping, EnsembleOptions, Network, Role, SplitProblem, TrainOptions,
};
use pmm::ingest::read_table;
use std::path::PathBuf;

/// Options of `pmm thruster train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Training data CSV.
    #[arg(long)]
    pub data: PathBuf,
    /// Input columns COL,COL,...
    #[arg(long)]
    pub inputs: String,
    /// Output column.
    #[arg(long)]
    pub output: String,
    /// Hidden layer sizes, e.g. 12 or 12,3.
    #[arg(long, default_value = "12")]
    pub layers: String,
    /// Rows hidden from training, reported as the test set: COL=VALUE[,COL=VALUE] (all hold).
    #[arg(long)]
    pub test_rows: Option<String>,
    /// Fraction of the other rows held out for validation (seeded).
    #[arg(long, default_value_t = 1.0 / 3.0)]
    pub validation: f64,
    /// GROUPSxSIZE networks; the best of each group, then the best of the bests.
    #[arg(long, default_value = "1x1")]
    pub ensemble: String,
    /// Levenberg–Marquardt iterations per network.
    #[arg(long, default_value_t = 500)]
    pub iterations: usize,
    /// Seed of the validation split and the initial weights.
    #[arg(long)]
    pub seed: u64,
    /// Threads (0: all cores); the result does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output folder.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: PathBuf,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

/// Rows whose columns equal the given values: `COL=V[,COL=V...]` (all must hold).
fn conditions(s: &str) -> Result<Vec<(String, f64)>, CliError> {
    list(s)
        .iter()
        .map(|c| {
            let (k, v) = c.split_once('=').ok_or_else(|| {
                flag(format!("--test-rows `{c}`: write COLUMN=VALUE, e.g. J=0.6"))
            })?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| flag(format!("--test-rows `{c}`: `{v}` is not a number")))?;
            Ok((k.trim().to_string(), v))
        })
        .collect()
}

/// The network and ensemble the flags ask for, each checked.
struct TrainShape {
    inputs: Vec<String>,
    hidden: Vec<usize>,
    groups: usize,
    size: usize,
}

/// `--inputs`, `--layers` (one to eight layers of 1 to 1000), `--ensemble` (at most
/// 100000 networks), `--iterations` and `--validation`.
fn train_shape(c: &TrainArgs) -> Result<TrainShape, CliError> {
    let inputs = list(&c.inputs);
    if inputs.is_empty() {
        return Err(flag("--inputs: name at least one column"));
    }
    let hidden: Vec<usize> = list(&c.layers)
        .iter()
        .map(|x| x.parse::<usize>().ok().filter(|n| (1..=1000).contains(n)))
        .collect::<Option<_>>()
        .filter(|h: &Vec<usize>| (1..=8).contains(&h.len()))
        .ok_or_else(|| {
            flag(format!(
                "--layers `{}`: write one to eight hidden layer sizes from 1 to 1000, e.g. 12 or 12,3",
                c.layers
            ))
        })?;
    let (groups, size) = c
        .ensemble
        .split_once('x')
        .and_then(|(a, b)| {
            Some((
                a.trim().parse::<usize>().ok()?,
                b.trim().parse::<usize>().ok()?,
            ))
        })
        .filter(|(a, b)| *a > 0 && *b > 0 && a.saturating_mul(*b) <= 100_000)
        .ok_or_else(|| {
            flag(format!(
                "--ensemble `{}`: write GROUPSxSIZE with at most 100000 networks, e.g. 100x10",
                c.ensemble
            ))
        })?;
    if !(1..=1_000_000).contains(&c.iterations) {
        return Err(flag(format!(
            "--iterations {}: give 1 to 1000000",
            c.iterations
        )));
    }
    if !(0.0..1.0).contains(&c.validation) {
        return Err(flag(format!(
            "--validation {}: give a fraction from 0 up to (not including) 1",
            pmm::core::text::num(c.validation)
        )));
    }
    Ok(TrainShape {
        inputs,
        hidden,
        groups,
        size,
    })
}

pub fn train(c: &TrainArgs) -> Result<(), CliError> {
    let TrainShape {
        inputs,
        hidden,
        groups,
        size,
    } = train_shape(c)?;
    let conds = c
        .test_rows
        .as_deref()
        .map(conditions)
        .transpose()?
        .unwrap_or_default();
    let mut names = inputs.clone();
    names.push(c.output.clone());
    for (k, _) in &conds {
        if !names.contains(k) {
            names.push(k.clone());
        }
    }
    let t = read_table(&c.data, &names)?;
    let idx = |n: &str| names.iter().position(|x| x == n).expect("asked for");
    let n = t.len();
    let roles = roles_of(c, &conds, |i, k| t.columns[idx(k)][i], n)?;
    let x: Vec<Vec<f64>> = (0..n)
        .map(|i| inputs.iter().map(|k| t.columns[idx(k)][i]).collect())
        .collect();
    let y: Vec<f64> = t.columns[idx(&c.output)].clone();
    let mut sizes = vec![inputs.len()];
    sizes.extend(&hidden);
    sizes.push(1);
    let opts = EnsembleOptions {
        sizes: sizes.clone(),
        groups,
        size,
        seed: c.seed,
        train: TrainOptions {
            iterations: c.iterations,
            damping: Damping::Adaptive {
                initial: 0.005,
                max: 1e10,
            },
            tolerance: 1e-10,
        },
        threads: c.threads,
    };
    let pb = crate::cli::bar((groups * size) as u64, "training");
    let ens = train_ensemble(&inputs, &c.output, &x, &y, &roles, &opts, &|d, _| {
        pb.set_position(d as u64)
    })?;
    pb.finish_and_clear();
    let best = &ens.group_best[ens.chosen];
    let net = &best.network;
    let metrics = train_metrics(c, &ens, (&sizes, groups, size), &roles);
    print_training(best, &sizes, groups * size, &roles);
    create_dir(&c.out)?;
    let p1 = write_file(
        &c.out,
        "network.json",
        &serde_json::to_string_pretty(net).expect("json"),
    )?;
    let p2 = write_file(
        &c.out,
        "metrics.json",
        &serde_json::to_string_pretty(&metrics).expect("json"),
    )?;
    let csv = predictions_csv(&inputs, &c.output, net, (&x, &y), &roles);
    let p3 = write_file(&c.out, "predictions.csv", &csv)?;
    let plots = pmm::present::plot::network_plot(&c.out, net, &x, &y, &roles)?;
    eprintln!(
        "wrote {}, {}, {}",
        crate::cli::folder::shown(&p1).display(),
        crate::cli::folder::shown(&p2).display(),
        crate::cli::folder::shown(&p3).display()
    );
    for p in plots {
        eprintln!("wrote {}", crate::cli::folder::shown(&p).display());
    }
    Ok(())
}

/// `metrics.json` of a training: the chosen network's errors, hyperparameters and
/// stop, the ensemble's group bests, and the data lines (1-based, header = line 1) of
/// each role.
fn train_metrics(
    c: &TrainArgs,
    ens: &pmm::devices::network::Ensemble,
    (sizes, groups, size): (&[usize], usize, usize),
    roles: &[Role],
) -> serde_json::Value {
    let best = &ens.group_best[ens.chosen];
    let net = &best.network;
    let rows_of = |r: Role| -> Vec<usize> {
        (0..roles.len())
            .filter(|&i| roles[i] == r)
            .map(|i| i + 2)
            .collect()
    };
    serde_json::json!({
        "mse_train": best.mse.train,
        "mse_validation": best.mse.validation,
        "mse_test": best.mse.test,
        "gamma": net.gamma,
        "alpha": net.alpha,
        "beta": net.beta,
        "parameters": net.mlp.len(),
        "layers": sizes,
        "iterations": best.iterations,
        "stop": best.stop,
        "seed": c.seed,
        "member": best.index,
        "ensemble": {"groups": groups, "size": size, "group_best": ens.group_best.iter().map(|m| serde_json::json!({"member": m.index, "mse": m.mse, "gamma": m.network.gamma})).collect::<Vec<_>>()},
        "lines": {"train": rows_of(Role::Train), "validation": rows_of(Role::Validation), "test": rows_of(Role::Test)},
        "data": c.data.display().to_string(),
    })
}

/// The chosen network and its mean squared errors, one line each.
fn print_training(
    best: &pmm::devices::network::Member,
    sizes: &[usize],
    members: usize,
    roles: &[Role],
) {
    let net = &best.network;
    let count = |r: Role| roles.iter().filter(|x| **x == r).count();
    let layers: Vec<String> = sizes.iter().map(|h| h.to_string()).collect();
    println!(
        "{} network ({} parameters), member {} of {members}: γ = {:.3}, α = {:.4}, β = {:.4}",
        layers.join("-"),
        net.mlp.len(),
        best.index,
        net.gamma,
        net.alpha,
        net.beta
    );
    let mse = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4e}"));
    println!(
        "MSE: train {:.4e} ({} rows), validation {} ({} rows), test {} ({} rows)",
        best.mse.train,
        count(Role::Train),
        mse(best.mse.validation),
        count(Role::Validation),
        mse(best.mse.test),
        count(Role::Test)
    );
}

/// Each row's role ([`split_rows`]), the problems named with the flags.
fn roles_of(
    c: &TrainArgs,
    conds: &[(String, f64)],
    value: impl Fn(usize, &str) -> f64,
    n: usize,
) -> Result<Vec<Role>, CliError> {
    split_rows(conds, value, n, c.validation, c.seed).map_err(|e| match e {
        SplitProblem::NoTestRow => flag(format!(
            "--test-rows `{}` matches no row of {}",
            c.test_rows.as_deref().unwrap_or(""),
            c.data.display()
        )),
        SplitProblem::NoTrainingRow => {
            flag("no training rows are left: lower --validation or narrow --test-rows")
        }
    })
}

/// `predictions.csv`: the inputs, the output, the network's prediction and each row's role.
fn predictions_csv(
    inputs: &[String],
    output: &str,
    net: &Network,
    (x, y): (&[Vec<f64>], &[f64]),
    roles: &[Role],
) -> String {
    let mut csv = format!("{},{output},{output}_predicted,role\n", inputs.join(","));
    for i in 0..y.len() {
        let xs: Vec<String> = x[i].iter().map(|v| v.to_string()).collect();
        csv.push_str(&format!(
            "{},{},{},{}\n",
            xs.join(","),
            y[i],
            net.predict(&x[i]),
            match roles[i] {
                Role::Train => "train",
                Role::Validation => "validation",
                Role::Test => "test",
            }
        ));
    }
    csv
}
