//! The posterior written out: the prior's se replaced where the manifest says so,
//! the conditioning of the posterior, and the updated coefficient file.

use super::error::FreeError;
use super::fit::Problem;
use crate::coefficients::{CoefficientFile, Prior};
use crate::core::terms::Term;
use crate::studies::uncertainty::Distribution;
use nalgebra::{DMatrix, DVector};

/// One parameter's update.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterUpdate {
    /// Its name (a derivative's, or an MMG covariance name).
    pub name: String,
    /// Prior value and se.
    pub prior: f64,
    /// Prior se.
    pub prior_se: f64,
    /// Posterior value (the prior where not estimated).
    pub posterior: f64,
    /// Posterior se (the prior's where not estimated).
    pub posterior_se: f64,
    /// Whether it was estimated.
    pub estimated: bool,
}

impl ParameterUpdate {
    /// The shift in prior σ.
    pub fn shift_sigma(&self) -> f64 {
        (self.posterior - self.prior) / self.prior_se
    }

    /// How much the records informed it: posterior se over prior se (1: not at all).
    pub fn information(&self) -> f64 {
        self.posterior_se / self.prior_se
    }
}

/// The MMG block's joint covariances without the parameters `names` (blocks left
/// empty dropped).
fn without_in_blocks(b: &mut crate::devices::mmg::MmgBlock, names: &[String]) {
    b.covariance = b
        .covariance
        .iter()
        .map(|c| c.without(names))
        .filter(|c| !c.names.is_empty())
        .collect();
}

pub(super) fn canonical(name: &str) -> String {
    name.parse::<crate::core::terms::Term>()
        .map(|t| t.name())
        .unwrap_or_else(|_| name.to_string())
}

/// The prior with the se of `replaced` (name, se), those parameters out of its joint
/// covariances.
pub(super) fn with_prior_se(
    prior: &CoefficientFile,
    replaced: &[(String, f64)],
) -> Result<CoefficientFile, FreeError> {
    let mut f = prior.clone();
    let names: Vec<String> = replaced.iter().map(|(n, _)| canonical(n)).collect();
    for ((given, se), name) in replaced.iter().zip(&names) {
        if let Some((_, d)) = f.derivatives.iter_mut().find(|(t, _)| t.name() == *name) {
            d.se = Some(*se);
        } else if let Some(p) = f.mmg.as_mut().and_then(|b| b.parameter_mut(name)) {
            *p = crate::devices::mmg::Param::Full(crate::devices::mmg::ParamEntry {
                value: p.value(),
                se: Some(*se),
                from: match p {
                    crate::devices::mmg::Param::Full(e) => e.from.clone(),
                    _ => None,
                },
                method: match p {
                    crate::devices::mmg::Param::Full(e) => e.method.clone(),
                    _ => None,
                },
                prior: None,
            });
        } else {
            return Err(FreeError::input(
                format!("`prior_se` names `{given}`, which the prior lacks"),
                "name the prior's parameters: derivatives as in spec §1, MMG parameters by their covariance names (mmg.rudder.neutral_deg)",
            ));
        }
    }
    if let Some(c) = &f.covariance {
        f.covariance = c.restrict(&|n: &Term| !names.contains(&n.name()));
    }
    if let Some(b) = f.mmg.as_mut() {
        without_in_blocks(b, &names);
    }
    Ok(f)
}

/// The condition number of the correlation matrix and the pairs beyond ±0.9.
pub(super) fn conditioning(
    cov: &DMatrix<f64>,
    names: &[String],
) -> (f64, Vec<(String, String, f64)>) {
    let p = cov.nrows();
    let sd: Vec<f64> = (0..p)
        .map(|i| cov[(i, i)].max(f64::MIN_POSITIVE).sqrt())
        .collect();
    let r = DMatrix::from_fn(p, p, |i, j| cov[(i, j)] / (sd[i] * sd[j]));
    let eig = r.clone().symmetric_eigen();
    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    let condition = if lo > 0.0 { hi / lo } else { f64::INFINITY };
    let mut pairs = Vec::new();
    for i in 0..p {
        for j in i + 1..p {
            if r[(i, j)].abs() > 0.9 {
                pairs.push((names[i].clone(), names[j].clone(), r[(i, j)]));
            }
        }
    }
    (condition, pairs)
}

/// The prior with the posterior written in: values, se, `method: free-running`, `from`
/// the records, `prior`; the covariance of the estimated parameters.
pub(super) fn updated_file(
    prior: &CoefficientFile,
    dist: &Distribution,
    pb: &Problem,
    theta: &DVector<f64>,
    cov: &DMatrix<f64>,
    params: &[ParameterUpdate],
    from: &str,
) -> CoefficientFile {
    let mut f = dist.with_values(&pb.values(theta));
    // `with_values` drops the covariance: the prior's, without the estimated names,
    // then the posterior's block.
    f.covariance = prior.covariance.clone();
    let names: Vec<String> = pb.free.iter().map(|&i| dist.names[i].clone()).collect();
    let matrix: Vec<Vec<f64>> = (0..names.len())
        .map(|i| (0..names.len()).map(|j| cov[(i, j)]).collect())
        .collect();
    for p in params.iter().filter(|p| p.estimated) {
        let prior_of = Some(Prior {
            value: p.prior,
            se: p.prior_se,
        });
        if let Some((_, d)) = f.derivatives.iter_mut().find(|(t, _)| t.name() == p.name) {
            d.se = Some(p.posterior_se);
            d.method = Some("free-running".into());
            d.from = Some(from.into());
            d.prior = prior_of;
        } else if let Some(m) = f.mmg.as_mut().and_then(|b| b.parameter_mut(&p.name)) {
            *m = crate::devices::mmg::Param::Full(crate::devices::mmg::ParamEntry {
                value: p.posterior,
                se: Some(p.posterior_se),
                from: Some(from.into()),
                method: Some("free-running".into()),
                prior: prior_of,
            });
        }
    }
    let derivative_names: Vec<usize> = (0..names.len())
        .filter(|&i| !names[i].starts_with("mmg."))
        .collect();
    if let Some(b) = f.mmg.as_mut() {
        without_in_blocks(b, &names);
        let mmg: Vec<usize> = (0..names.len())
            .filter(|&i| names[i].starts_with("mmg."))
            .collect();
        if !mmg.is_empty() {
            b.covariance.push(crate::devices::mmg::MmgCovariance {
                names: mmg.iter().map(|&i| names[i].clone()).collect(),
                matrix: mmg
                    .iter()
                    .map(|&i| mmg.iter().map(|&j| matrix[i][j]).collect())
                    .collect(),
            });
        }
    }
    if !derivative_names.is_empty() {
        // One joint covariance for the derivatives: the estimated block, and the
        // prior's other derivatives independent of it.
        let kept = prior
            .covariance
            .as_ref()
            .and_then(|c| c.restrict(&|n: &Term| !names.contains(&n.name())));
        let mut all_names: Vec<String> =
            derivative_names.iter().map(|&i| names[i].clone()).collect();
        let k = all_names.len();
        let (other_names, other) = kept.map_or((Vec::new(), Vec::new()), |c| (c.names, c.matrix));
        all_names.extend(other_names.iter().map(Term::name));
        let n = all_names.len();
        let m: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| match (i < k, j < k) {
                        (true, true) => matrix[derivative_names[i]][derivative_names[j]],
                        (false, false) => other[i - k][j - k],
                        _ => 0.0,
                    })
                    .collect()
            })
            .collect();
        // Every name is a derivative's here (the MMG parameters went to the block).
        let terms: Option<Vec<Term>> = all_names.iter().map(|n| n.parse().ok()).collect();
        f.covariance = terms.map(|t| crate::coefficients::Covariance::new(t, m));
    }
    f.name = format!("{} (updated from free-running records)", prior.name);
    f
}
