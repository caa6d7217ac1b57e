//! `pmm thruster points|train|predict`: parse, call the library, print.

use crate::cli::{create_dir, flag, write_error, write_file, CliError};
use clap::Subcommand;
use pmm::coefficients::{azimuth_set, write_atomic, CoefficientFile, Derivatives, Ship};
use pmm::devices::network::{
    split_rows, train_ensemble, Damping, EnsembleOptions, Network, Role, SplitProblem, TrainOptions,
};
use pmm::devices::thruster::{
    azimuth_terms, operating_point, ship_fixed, yaw_coefficient, AzimuthCurve, Propulsion,
    TablePoint,
};
use pmm::ingest::read_table;
use std::path::{Path, PathBuf};

fn list(s: &str) -> Vec<String> {
    s.split(',')
        .map(|x| x.trim().to_string())
        .filter(|x| !x.is_empty())
        .collect()
}

/// Options of `pmm thruster points`.
#[derive(clap::Args)]
pub struct PointsArgs {
    /// CSV with delta_deg, J, kFx, kFy, kQz.
    #[arg(long)]
    pub data: PathBuf,
    /// Ship resistance R_t at U0 [N].
    #[arg(long)]
    pub resistance: f64,
    /// A known propulsion point K_X,J,N (k_x, advance ratio, rate [Hz]) that fixes t and w.
    #[arg(long)]
    pub calibrate: Option<String>,
    /// Thrust deduction t (with --wake, instead of --calibrate).
    #[arg(long)]
    pub thrust_deduction: Option<f64>,
    /// Wake fraction w.
    #[arg(long)]
    pub wake: Option<f64>,
    /// Propeller diameter [m].
    #[arg(long, default_value_t = 2.4)]
    pub diameter: f64,
    /// Ship speed U0 [m/s].
    #[arg(long, default_value_t = 2.0)]
    pub speed: f64,
    /// Water density [kg/m³].
    #[arg(long, default_value_t = 1025.0)]
    pub rho: f64,
    /// Ship length Lpp [m] of the prime system.
    #[arg(long, default_value_t = 74.4)]
    pub lpp: f64,
    /// Share of the total thrust one thruster gives.
    #[arg(long, default_value_t = 0.5)]
    pub share: f64,
    /// Longitudinal position of the thruster from G, in diameters (aft negative).
    #[arg(long, default_value_t = -14.34, allow_negative_numbers = true)]
    pub lever: f64,
    /// Thrusters steered together (the coefficient file holds count × the terms).
    #[arg(long, default_value_t = 2)]
    pub count: usize,
    /// A hull coefficient file whose ship data and U0 the thruster file takes.
    #[arg(long)]
    pub ship: Option<PathBuf>,
    /// Folder for propulsion-points.csv and azimuth.coefficients.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn points(c: &PointsArgs) -> Result<(), CliError> {
    let curves = azimuth_curves(c)?;
    let (prop, td, w) = propulsion(c)?;
    let demand = prop.demand(td, w);
    println!(
        "demand k_t = {:.4} j², v_a = {:.3} m/s",
        demand.c, demand.va
    );
    let mut pts = Vec::new();
    let mut csv = String::from("delta_deg,k_x,J,n_hz,k_y,k_n\n");
    println!(
        "{:>8} {:>7} {:>7} {:>7} {:>8} {:>8}",
        "δ [°]", "k_x", "j", "n [Hz]", "k_y", "k_n"
    );
    for cv in &curves {
        let p = operating_point(cv, &demand).ok_or_else(|| {
            flag(format!(
                "δ = {:.1}°: k_x(j) never meets the demand {:.4} j² for 0 < j ≤ 1.5; the thruster cannot push this resistance",
                cv.delta.to_degrees(),
                demand.c
            ))
        })?;
        let v = [p.delta.to_degrees(), p.kx, p.j, p.n, p.ky, p.kn];
        println!(
            "{:>8.1} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.3}",
            v[0], v[1], v[2], v[3], v[4], v[5]
        );
        let cells: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        csv.push_str(&(cells.join(",") + "\n"));
        pts.push(p);
    }
    let a = azimuth_terms(&pts, c.diameter, c.speed, c.lpp)
        .ok_or_else(|| flag("Eq. 6.18 needs propulsion points at three or more azimuth angles"))?;
    println!("Eq. 6.18 per thruster (× 1e5): X0 {:.2}, Y0 {:.2}, Yd {:.2}, Yddd {:.2}, N0 {:.2}, Nd {:.2}, Nddd {:.2}; fit RMS Y' {:.2e}, N' {:.2e}",
        a.x0 * 1e5, a.y0 * 1e5, a.yd * 1e5, a.yddd * 1e5, a.n0 * 1e5, a.nd * 1e5, a.nddd * 1e5, a.y_rms, a.n_rms);
    if let Some(dir) = c.out.as_deref() {
        create_dir(dir)?;
        let p1 = write_file(dir, "propulsion-points.csv", &csv)?;
        let file = azimuth_file(c, &a)?;
        let p2 = dir.join("azimuth.coefficients.json");
        file.write(&p2).map_err(write_error(&p2))?;
        eprintln!("wrote {} and {}", p1.display(), p2.display());
        eprintln!("note: X0 is the thrust ({} × X0P); `pmm reduce --preset integrated` balances it against the hull's resistance", c.count);
    }
    Ok(())
}

/// The k_x(j) curve of each azimuth angle of `--data`, the forces turned into ship axes
/// and the moment about G (rows grouped by angle; the δ = 0 rows of both tables
/// coincide, a repeated advance ratio is kept once).
fn azimuth_curves(c: &PointsArgs) -> Result<Vec<AzimuthCurve>, CliError> {
    let cols = list("delta_deg,J,kFx,kFy,kQz");
    let t = read_table(&c.data, &cols)?;
    let mut groups: Vec<(f64, Vec<TablePoint>)> = Vec::new();
    for i in 0..t.len() {
        let r = t.row(i);
        let delta = r[0].to_radians();
        let (kx, ky) = ship_fixed(r[2], r[3], delta);
        let p = TablePoint {
            delta,
            j: r[1],
            kx,
            ky,
            kn: yaw_coefficient(kx, ky, r[4], c.lever, 0.0),
        };
        match groups.iter_mut().find(|(d, _)| (*d - r[0]).abs() < 1e-9) {
            Some((_, v)) => {
                if !v.iter().any(|q| (q.j - p.j).abs() < 1e-12) {
                    v.push(p);
                }
            }
            None => groups.push((r[0], vec![p])),
        }
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    groups
        .iter()
        .map(|(d, pts)| {
            AzimuthCurve::fit(pts).ok_or_else(|| {
                flag(format!(
                    "{}: δ = {d}° has {} advance ratios; a cubic k_x(j) needs at least 4",
                    c.data.display(),
                    pts.len()
                ))
            })
        })
        .collect()
}

/// The propulsion data of the flags, each checked, with the thrust deduction t and wake
/// fraction w: given, or calibrated on a known propulsion point.
fn propulsion(c: &PointsArgs) -> Result<(Propulsion, f64, f64), CliError> {
    for (name, v) in [
        ("--resistance", c.resistance),
        ("--speed", c.speed),
        ("--rho", c.rho),
        ("--diameter", c.diameter),
        ("--share", c.share),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(flag(format!(
                "{name} {}: give a positive number (SI units)",
                pmm::core::text::num(v)
            )));
        }
    }
    let prop = Propulsion {
        resistance: c.resistance,
        speed: c.speed,
        rho: c.rho,
        diameter: c.diameter,
        share: c.share,
    };
    let (td, w) = match (c.calibrate.as_deref(), c.thrust_deduction, c.wake) {
        (Some(s), None, None) => {
            let bad = || {
                flag(format!(
                    "--calibrate `{s}`: write K_X,J,N of a known propulsion point"
                ))
            };
            let v: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad())?;
            let [kx, j, n] = v[..] else {
                return Err(bad());
            };
            let (td, w) = prop.calibrate(kx, j, n);
            println!("calibrated on k_x = {kx}, j = {j}, n = {n} Hz: thrust deduction t = {td:.4}, wake fraction w = {w:.4}");
            (td, w)
        }
        (None, Some(td), Some(w)) => (td, w),
        _ => {
            return Err(flag(
                "give --calibrate K_X,J,N, or both --thrust-deduction and --wake",
            ))
        }
    };
    if !(0.0..1.0).contains(&td) || !(0.0..1.0).contains(&w) {
        return Err(flag(format!("t = {td:.4} and w = {w:.4} must lie in [0, 1): check the resistance and the calibration point")));
    }
    Ok((prop, td, w))
}

/// The coefficient file of `--count` thrusters ([`azimuth_set`]), on the hull of
/// `--ship` or the flags' ship and speed.
fn azimuth_file(
    c: &PointsArgs,
    a: &pmm::devices::thruster::AzimuthTerms,
) -> Result<CoefficientFile, CliError> {
    let like = match c.ship.as_deref() {
        Some(p) => CoefficientFile::read(p)?,
        None => CoefficientFile::new(
            String::new(),
            Ship {
                lpp: c.lpp,
                rho: c.rho,
                mass: None,
                izz: None,
                xg: None,
                beam: None,
                draft: None,
            },
            c.speed,
            Derivatives::default(),
        ),
    };
    Ok(azimuth_set(
        a,
        c.count,
        &like,
        &c.data.display().to_string(),
    ))
}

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
    #[arg(long)]
    pub out: PathBuf,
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
    let pb = super::bar((groups * size) as u64, "training");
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
    eprintln!("wrote {}, {}, {}", p1.display(), p2.display(), p3.display());
    for p in plots {
        eprintln!("wrote {}", p.display());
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
            eprintln!("wrote {}", p.display());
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
        Command::Points(a) => points(&a),
        Command::Train(a) => train(&a),
        Command::Tunnel(a) => super::tunnel::tunnel(&a),
        Command::Predict { network, data, out } => predict(&network, &data, out.as_deref()),
    })
}
