//! Ensembles (Sec. 4.2.2.2): many networks from seeded initial weights, the best of
//! each group by validation (and test) error, then the best of the bests.

use crate::devices::network::file::Network;
use crate::devices::network::file::NETWORK_FORMAT;
use crate::devices::network::model::train;
use crate::devices::network::model::Mlp;
use crate::devices::network::model::NetworkError;
use crate::devices::network::model::Scaling;
use crate::devices::network::model::TrainOptions;
use rand::SeedableRng;
use serde::Serialize;
/// Where each row goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Trained on.
    Train,
    /// Held out, used to choose among networks.
    Validation,
    /// Hidden from training, used to choose among networks and reported.
    Test,
}

/// Options of an ensemble (Sec. 4.2.2.2: 1000 groups of 10 networks).
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleOptions {
    /// Layer sizes, input and output included.
    pub sizes: Vec<usize>,
    /// Groups.
    pub groups: usize,
    /// Networks per group.
    pub size: usize,
    /// Seed; network k of the ensemble uses seed + k.
    pub seed: u64,
    /// Training options.
    pub train: TrainOptions,
    /// Threads (0: all cores). Results do not depend on it.
    pub threads: usize,
}

/// Mean squared errors of a network on each role (raw units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mse {
    /// Training rows.
    pub train: f64,
    /// Validation rows (NaN-free: None when there are none).
    pub validation: Option<f64>,
    /// Test rows.
    pub test: Option<f64>,
}

/// One trained member of an ensemble.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Member {
    /// Index in the ensemble (its seed is seed + index).
    pub index: usize,
    /// The network.
    pub network: Network,
    /// Its errors.
    pub mse: Mse,
    /// Iterations run.
    pub iterations: usize,
    /// Why it stopped.
    pub stop: &'static str,
}

/// The result of an ensemble: the best of each group and the chosen network.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ensemble {
    /// The best of each group (by the mean of validation and test MSE).
    pub group_best: Vec<Member>,
    /// Index into `group_best` of the chosen network: the least mean of the validation
    /// and test MSEs each normalized to \[−1, 1\] over the group bests.
    pub chosen: usize,
}

fn selection_score(m: &Mse) -> f64 {
    match (m.validation, m.test) {
        (Some(v), Some(t)) => 0.5 * (v + t),
        (Some(v), None) => v,
        (None, Some(t)) => t,
        (None, None) => m.train,
    }
}

/// The ensemble of trained `members` (in groups of `opts.size`): each group's best by
/// its selection score, and of those the one with the least normalized validation plus
/// test error.
fn best_of_groups(members: &[Member], opts: &EnsembleOptions) -> Ensemble {
    let mut group_best = Vec::with_capacity(opts.groups);
    for g in members.chunks(opts.size) {
        let best = g
            .iter()
            .min_by(|a, b| selection_score(&a.mse).total_cmp(&selection_score(&b.mse)))
            .expect("groups are not empty");
        group_best.push(best.clone());
    }
    let norm = |vals: Vec<Option<f64>>| -> Vec<f64> {
        let v: Vec<f64> = vals.iter().map(|x| x.unwrap_or(0.0)).collect();
        let s = Scaling::of(&v);
        v.iter().map(|x| s.forward(*x)).collect()
    };
    let nv = norm(group_best.iter().map(|m| m.mse.validation).collect());
    let nt = norm(group_best.iter().map(|m| m.mse.test).collect());
    let chosen = (0..group_best.len())
        .min_by(|&a, &b| (nv[a] + nt[a]).total_cmp(&(nv[b] + nt[b])))
        .expect("at least one group");
    Ensemble { group_best, chosen }
}

/// The layer sizes against `nin` inputs and one output, the ensemble's size, and the
/// rows, targets and roles against each other.
fn check_shape(
    nin: usize,
    x: &[Vec<f64>],
    t: &[f64],
    roles: &[Role],
    opts: &EnsembleOptions,
) -> Result<(), NetworkError> {
    if opts.sizes.first() != Some(&nin) || opts.sizes.last() != Some(&1) {
        return Err(NetworkError::Layers(opts.sizes.clone()));
    }
    if opts.groups == 0 || opts.size == 0 {
        return Err(NetworkError::Data(
            "an ensemble needs at least one group of one network".into(),
        ));
    }
    if x.len() != t.len() || roles.len() != t.len() {
        return Err(NetworkError::Data(
            "rows, targets and roles differ in number".into(),
        ));
    }
    Ok(())
}

/// Trains an ensemble on raw data: `x[i]` the inputs of row i, `t[i]` its target,
/// `roles[i]` where it goes. Inputs and output are normalized to \[−1, 1\] over the
/// training rows only (held-out rows do not shape the model).
///
/// # Errors
/// [`NetworkError`] for no training rows, or data of the wrong shape.
pub fn train_ensemble(
    inputs: &[String],
    output: &str,
    x: &[Vec<f64>],
    t: &[f64],
    roles: &[Role],
    opts: &EnsembleOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Ensemble, NetworkError> {
    let nin = inputs.len();
    check_shape(nin, x, t, roles, opts)?;
    // Normalization from the training rows only: held-out rows must not shape the model.
    let train_rows: Vec<usize> = (0..t.len()).filter(|&i| roles[i] == Role::Train).collect();
    let input_scaling: Vec<Scaling> = (0..nin)
        .map(|c| Scaling::of(&train_rows.iter().map(|&i| x[i][c]).collect::<Vec<_>>()))
        .collect();
    let output_scaling = Scaling::of(&train_rows.iter().map(|&i| t[i]).collect::<Vec<_>>());
    let z: Vec<Vec<f64>> = x
        .iter()
        .map(|r| {
            r.iter()
                .zip(&input_scaling)
                .map(|(v, s)| s.forward(*v))
                .collect()
        })
        .collect();
    let zt: Vec<f64> = t.iter().map(|v| output_scaling.forward(*v)).collect();
    let pick = |role: Role| -> (Vec<Vec<f64>>, Vec<f64>) {
        roles
            .iter()
            .enumerate()
            .filter(|(_, r)| **r == role)
            .map(|(i, _)| (z[i].clone(), zt[i]))
            .unzip()
    };
    let (xtr, ttr) = pick(Role::Train);
    if xtr.is_empty() {
        return Err(NetworkError::Data("no training rows".into()));
    }
    let total = opts.groups * opts.size;
    let member = |k: usize| -> Result<Member, NetworkError> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(opts.seed.wrapping_add(k as u64));
        let init = Mlp::random(&opts.sizes, &mut rng)?;
        let tr = train(&init, &xtr, &ttr, &opts.train)?;
        let last = tr.trace.last().expect("a trace has the initial state");
        let network = Network {
            format: NETWORK_FORMAT.into(),
            inputs: inputs.to_vec(),
            output: output.into(),
            input_scaling: input_scaling.clone(),
            output_scaling,
            mlp: tr.net.clone(),
            alpha: last.alpha,
            beta: last.beta,
            gamma: last.gamma,
        };
        let mse_of = |role: Role| {
            let rows: Vec<usize> = (0..t.len()).filter(|&i| roles[i] == role).collect();
            (!rows.is_empty()).then(|| {
                rows.iter()
                    .map(|&i| (t[i] - network.predict(&x[i])).powi(2))
                    .sum::<f64>()
                    / rows.len() as f64
            })
        };
        let mse = Mse {
            train: mse_of(Role::Train).expect("training rows exist"),
            validation: mse_of(Role::Validation),
            test: mse_of(Role::Test),
        };
        Ok(Member {
            index: k,
            network,
            mse,
            iterations: tr.trace.len(),
            stop: tr.stop,
        })
    };
    let members: Vec<Result<Member, NetworkError>> =
        crate::core::parallel::map(total, opts.threads, &member, progress);
    let members: Vec<Member> = members.into_iter().collect::<Result<_, _>>()?;
    Ok(best_of_groups(&members, opts))
}

/// Why rows cannot be split ([`split_rows`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SplitProblem {
    /// Test conditions were given and no row meets them all.
    #[error("the test conditions match no row")]
    NoTestRow,
    /// The test rows and the validation share leave no row to train on.
    #[error("no training rows are left")]
    NoTrainingRow,
}

/// Each of `n` rows' role: test where every condition `(column, value)` holds
/// (`value(i, column)` is row i's value, equal to 1e-9 relative), then a seeded share
/// `validation` of the others held out for validation (shuffled with `seed`, the share
/// rounded to whole rows), the rest trained on.
///
/// # Errors
/// [`SplitProblem`] when the rows cannot be split into training and validation sets.
pub fn split_rows(
    conditions: &[(String, f64)],
    value: impl Fn(usize, &str) -> f64,
    n: usize,
    validation: f64,
    seed: u64,
) -> Result<Vec<Role>, SplitProblem> {
    use rand::seq::SliceRandom;
    let is_test = |i: usize| {
        !conditions.is_empty()
            && conditions
                .iter()
                .all(|(k, v)| (value(i, k) - v).abs() <= 1e-9 * v.abs().max(1.0))
    };
    let mut roles: Vec<Role> = (0..n)
        .map(|i| if is_test(i) { Role::Test } else { Role::Train })
        .collect();
    if !conditions.is_empty() && !roles.contains(&Role::Test) {
        return Err(SplitProblem::NoTestRow);
    }
    let mut rest: Vec<usize> = (0..n).filter(|&i| roles[i] == Role::Train).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    rest.shuffle(&mut rng);
    let nv = ((validation * rest.len() as f64).round() as usize).min(rest.len());
    for &i in &rest[..nv] {
        roles[i] = Role::Validation;
    }
    if !roles.contains(&Role::Train) {
        return Err(SplitProblem::NoTrainingRow);
    }
    Ok(roles)
}
