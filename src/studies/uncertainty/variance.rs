//! Which uncertainty matters: the first-order variance of each measure split by
//! derivative.

use crate::simulate::{Maneuver, RunOptions};
use crate::studies::uncertainty::distribution::Distribution;
use crate::studies::uncertainty::sample::run_one;
use crate::studies::uncertainty::types::Options;
use crate::studies::uncertainty::types::SampleStatus;
use crate::studies::uncertainty::types::VarianceShare;
use nalgebra::DVector;

/// Per key: (shares largest first, first-order std).
pub(super) type Decomposition = Vec<(String, (Vec<VarianceShare>, f64))>;

/// The first-order variance of every measure split by derivative: g by central
/// differences of ± one standard deviation of each sampled derivative.
pub(super) fn decompose(
    d: &Distribution,
    maneuver: &Maneuver,
    run_opts: &RunOptions,
    keys: &[String],
    opts: &Options,
    warnings: &mut Vec<String>,
) -> Decomposition {
    let sd = d.std();
    let n = d.names.len();
    let runs: Vec<Vec<Option<f64>>> = crate::core::parallel::map(
        2 * n,
        opts.threads,
        &|i| {
            let (j, sign) = (i / 2, if i % 2 == 0 { 1.0 } else { -1.0 });
            if sd[j] == 0.0 {
                return vec![None; keys.len()];
            }
            let mut values = d.mean.clone();
            values[j] += sign * sd[j];
            let (status, m, _) = run_one(&d.with_values(&values), maneuver, run_opts, keys, &[]);
            if status == SampleStatus::Diverged || status == SampleStatus::Failed {
                vec![None; keys.len()]
            } else {
                m
            }
        },
        &|_, _| {},
    );
    let mut skipped = Vec::new();
    let mut out = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        let g: Vec<f64> = (0..n)
            .map(|j| match (runs[2 * j][k], runs[2 * j + 1][k]) {
                (Some(p), Some(m)) if sd[j] > 0.0 => (p - m) / (2.0 * sd[j]),
                _ => {
                    if sd[j] > 0.0 && !skipped.contains(&d.names[j]) {
                        skipped.push(d.names[j].clone());
                    }
                    0.0
                }
            })
            .collect();
        let gv = DVector::from_vec(g.clone());
        let sg = &d.covariance * &gv;
        let total = gv.dot(&sg);
        let mut shares: Vec<VarianceShare> = (0..n)
            .map(|j| VarianceShare {
                name: d.names[j].clone(),
                sensitivity: g[j],
                share: if total > 0.0 {
                    g[j] * sg[j] / total
                } else {
                    0.0
                },
                alone: if total > 0.0 {
                    g[j] * g[j] * d.covariance[(j, j)] / total
                } else {
                    0.0
                },
            })
            .collect();
        shares.sort_by(|a, b| b.share.total_cmp(&a.share).then(a.name.cmp(&b.name)));
        out.push((key.clone(), (shares, total.max(0.0).sqrt())));
    }
    if !skipped.is_empty() {
        warnings.push(format!(
            "the variance split leaves out {} (a ± one-se change stops the run or loses the measure): {}",
            if skipped.len() == 1 { "one derivative" } else { "some derivatives" },
            skipped.join(", ")
        ));
    }
    out
}
