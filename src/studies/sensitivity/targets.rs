//! What a study perturbs or replaces: derivatives and MMG parameters by name or group,
//! and the model with one of them scaled.

use super::error::SensitivityError;
use crate::coefficients::CoefficientFile;
use crate::core::terms::{Force, Term, Var};

/// Which derivatives a study takes: names (any spelling) and groups `F-vars`, e.g.
/// `Y-r` = every Y term with r or ṙ in it, `N-vr` = every N term with v, v̇, r or ṙ.
///
/// # Errors
/// [`SensitivityError::Selection`] for a name or group that matches no derivative of the model.
pub fn select(model: &CoefficientFile, items: &[String]) -> Result<Vec<Target>, SensitivityError> {
    let terms: Vec<Term> = model.derivatives.terms().cloned().collect();
    let mmg: Vec<String> = model.mmg.as_ref().map_or(Vec::new(), |b| {
        b.parameters()
            .into_iter()
            .map(|(n, _)| n)
            .filter(|n| !crate::devices::mmg::is_dimension(n))
            .collect()
    });
    let mut out: Vec<Target> = Vec::new();
    let push = |out: &mut Vec<Target>, t: Target| {
        if !out.contains(&t) {
            out.push(t);
        }
    };
    for item in items {
        let item = item.trim();
        if item.starts_with("mmg.") {
            let group = format!("{item}.");
            let found: Vec<&String> = mmg
                .iter()
                .filter(|n| *n == item || n.starts_with(&group))
                .collect();
            if found.is_empty() {
                return Err(SensitivityError::Selection(if mmg.is_empty() {
                    format!("`{item}`: the model has no MMG block").into()
                } else {
                    format!(
                        "`{item}` is neither an MMG parameter of the model nor a group of them (mmg.hull, mmg.added_mass, mmg.propeller, mmg.rudder); the model has {}",
                        mmg.join(", ")
                    ).into()
                }));
            }
            for n in found {
                push(&mut out, Target::Mmg(n.clone()));
            }
        } else if let Some((f, vars)) = item.split_once('-') {
            let before = out.len();
            for t in group(&terms, item, f, vars)? {
                push(&mut out, Target::Term(t));
            }
            // The MMG hull's terms of that force in those variables (Y-r: Y′r, Y′vvr, …).
            for n in mmg.iter().filter(|n| {
                n.strip_prefix("mmg.hull.")
                    .and_then(|k| k.strip_prefix(f))
                    .is_some_and(|rest| rest.chars().any(|c| vars.contains(c)))
            }) {
                push(&mut out, Target::Mmg(n.clone()));
            }
            if out.len() == before {
                return Err(SensitivityError::Selection(
                    format!("group `{item}` matches no derivative of the model").into(),
                ));
            }
        } else {
            let t: Term = item.parse().map_err(|e| {
                SensitivityError::Selection(
                    format!(
                        "`{item}`: {e}; use a name of spec §1{}",
                        if mmg.is_empty() {
                            ""
                        } else {
                            ", or an MMG parameter such as mmg.hull.Yr"
                        }
                    )
                    .into(),
                )
            })?;
            if !terms.contains(&t) {
                return Err(SensitivityError::Selection(
                    format!(
                        "`{item}` is not a derivative of the model; the model has {}",
                        model
                            .derivatives
                            .terms()
                            .map(Term::name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                    .into(),
                ));
            }
            push(&mut out, Target::Term(t));
        }
    }
    Ok(out)
}

/// The derivatives of a group `F-vars` (`Y-r`: Y's derivatives in r and ṙ).
fn group(terms: &[Term], item: &str, f: &str, vars: &str) -> Result<Vec<Term>, SensitivityError> {
    let force = match f {
        "X" => Force::X,
        "Y" => Force::Y,
        "N" => Force::N,
        _ => {
            return Err(SensitivityError::Selection(
                format!("group `{item}`: the force must be X, Y or N, e.g. Y-r").into(),
            ))
        }
    };
    let mut want = Vec::new();
    for c in vars.chars() {
        match c {
            'u' => want.extend([Var::U, Var::Udot]),
            'v' => want.extend([Var::V, Var::Vdot]),
            'r' => want.extend([Var::R, Var::Rdot]),
            'd' => want.push(Var::D),
            _ => {
                return Err(SensitivityError::Selection(
                    format!("group `{item}`: variables are letters of u, v, r, d (δ), e.g. Y-r")
                        .into(),
                ))
            }
        }
    }
    Ok(terms
        .iter()
        .filter(|t| t.force() == force && t.factors().iter().any(|f| want.contains(&f.var)))
        .cloned()
        .collect())
}

/// What a ranking perturbs or a replacement takes: a derivative, or an MMG parameter by
/// its covariance name (`mmg.hull.Yr`).
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A derivative of the Abkowitz family.
    Term(Term),
    /// An MMG parameter.
    Mmg(String),
}

impl Target {
    /// Its name as files write it.
    pub fn name(&self) -> String {
        match self {
            Target::Term(t) => t.name(),
            Target::Mmg(n) => n.clone(),
        }
    }

    /// Its value in `model` (0 where the model lacks it).
    pub fn value_in(&self, model: &CoefficientFile) -> f64 {
        match self {
            Target::Term(t) => model.derivatives.nd_or_zero(t),
            Target::Mmg(n) => model
                .mmg
                .as_ref()
                .and_then(|b| b.parameter(n))
                .map_or(0.0, |p| p.value()),
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl From<Term> for Target {
    fn from(t: Term) -> Self {
        Target::Term(t)
    }
}

/// What `rank` perturbs: `terms`, or all of the model when empty (every derivative, and
/// every MMG parameter but the given dimensions, a diameter, an area, a span, and those
/// at zero).
fn targets(model: &CoefficientFile, terms: &[Target]) -> Vec<Target> {
    if !terms.is_empty() {
        return terms.to_vec();
    }
    let mut t: Vec<Target> = model
        .derivatives
        .terms()
        .cloned()
        .map(Target::Term)
        .collect();
    if let Some(b) = &model.mmg {
        t.extend(
            b.parameters()
                .into_iter()
                .filter(|(n, p)| !crate::devices::mmg::is_dimension(n) && p.value() != 0.0)
                .map(|(n, _)| Target::Mmg(n)),
        );
    }
    t
}

/// The model with one target scaled by `factor`: (its name, its unperturbed value, the
/// model).
fn perturbed(model: &CoefficientFile, t: &Target, factor: f64) -> (String, f64, CoefficientFile) {
    match t {
        Target::Term(t) => {
            let nd = model.derivatives.nd_or_zero(t);
            (t.name(), nd, scaled(model, t, factor))
        }
        Target::Mmg(n) => {
            let mut m = model.clone();
            let q = m
                .mmg
                .as_mut()
                .and_then(|b| b.parameter_mut(n))
                .expect("listed from the block");
            let nd = q.value();
            *q = q.with_value(nd * factor);
            (n.clone(), nd, m)
        }
    }
}

/// The model with one derivative scaled by `factor`.
pub fn scaled(model: &CoefficientFile, term: &Term, factor: f64) -> CoefficientFile {
    let mut m = model.clone();
    if let Some(d) = m.derivatives.get_mut(term) {
        d.nd *= factor;
        d.si = d.si.map(|s| s * factor);
    }
    m
}

/// One ranking pass: `row(name, p, nd, model)` for the model with each target scaled by
/// (1 + p), for each perturbation p, on `threads` threads, then ranked by `error`
/// (largest first; a row without one last). The sort is stable, so ties keep model
/// order and the ranking is the same whatever the thread count.
pub(super) fn ranked_rows<R: Send>(
    model: &CoefficientFile,
    terms: &[Target],
    (perturbations, threads): (&[f64], usize),
    progress: &(dyn Fn(usize, usize) + Sync),
    row: &(dyn Fn(String, f64, f64, &CoefficientFile) -> R + Sync),
    error: impl Fn(&R) -> Option<f64>,
) -> Vec<R> {
    let targets = targets(model, terms);
    let jobs: Vec<(&Target, f64)> = perturbations
        .iter()
        .flat_map(|&p| targets.iter().map(move |t| (t, p)))
        .collect();
    let run = |i: usize| {
        let (t, p) = jobs[i];
        let (name, nd, perturbed) = perturbed(model, t, 1.0 + p);
        row(name, p, nd, &perturbed)
    };
    let mut rows = crate::core::parallel::map(jobs.len(), threads, &run, progress);
    rows.sort_by(|a, b| {
        let key = |r: &R| error(r).unwrap_or(f64::NEG_INFINITY);
        key(b).total_cmp(&key(a))
    });
    rows
}
