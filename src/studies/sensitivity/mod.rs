//! Which derivatives matter: Mucha's sensitivity ranking and replacement studies
//! (thesis Sec. 6.4.2, Tab. 6.6 and 6.7; Mucha \[13\]).
//!
//! **Ranking.** Each derivative of a model in turn is scaled by (1 + p), all others left
//! as they are, and the reference maneuver (a turning circle, the same steering for
//! every run) is simulated again. Each turning parameter P (advance, tactical diameter,
//! turning diameter, all over L) deviates from the unperturbed run P₀ by the weighted
//! percentage `w · |P − P₀| / P₀ · 100`, and the error of the derivative is the sum of
//! the three (weights 0.4, 0.4, 0.2 in the thesis). Derivatives whose error exceeds a
//! threshold (5 %) are significant. See `shared/seed/ERRATA.md` on Tab. 6.7.
//!
//! **Replacement.** A group of derivatives of one set takes the values of another set
//! (Tab. 6.6: the Y–r terms), and the change of the turning parameters and drift angle
//! is reported.
//!
//! Runs are independent and run on a pool of threads; every run is computed by the same
//! sequential code, so the result is bit for bit the same whatever the thread count.

use crate::coefficients::{merge, CoefficientFile, Derivative};
use crate::core::terms::{Force, Term, Var};
use crate::simulate::{simulate, turning_metrics, Maneuver, RunOptions, ShipModel};
use serde::Serialize;

mod measured;
mod tables;

pub use measured::{rank_by_measure, MeasureRanking, MeasureRow, MeasureScenario};

/// Errors of a sensitivity study.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// The model files cannot be combined or simulated.
    #[error("model: {0}")]
    Model(String),
    /// The unperturbed (reference) maneuver gives no turning parameters.
    #[error("the reference maneuver {0}")]
    Reference(#[source] TurnFailure),
    /// The model with a group replaced gives no turning parameters.
    #[error("model: the model with the group replaced {0}")]
    Replaced(#[source] TurnFailure),
    /// A selection names a derivative or group that is not there.
    #[error("{0}")]
    Selection(String),
    /// Options out of range.
    #[error("{0}")]
    Options(String),
}

/// Why a model gives no turning parameters; each message reads after "the model …".
#[derive(Debug, thiserror::Error)]
pub enum TurnFailure {
    /// The model cannot be assembled or simulated.
    #[error("cannot be simulated: {0}")]
    Simulation(#[from] crate::simulate::SimError),
    /// The turn diverged: not a measure, never ranked.
    #[error("diverged: {0}; a diverged turn is not a measure and is never ranked; fix: a model valid for this maneuver (see its envelope), or a gentler maneuver")]
    Diverged(crate::simulate::Divergence),
    /// The heading did not change by 90° (advance) or 180° (tactical diameter).
    #[error("does not turn through {degrees}° in {} s; fix: lengthen ⟨duration⟩, or steer harder", crate::core::text::num(*.duration_s))]
    NoTurn {
        /// 90 or 180.
        degrees: u32,
        /// The simulated time \[s\].
        duration_s: f64,
    },
    /// A turning parameter is not finite.
    #[error("gives non-finite turning parameters (the ship stopped turning?)")]
    NonFinite,
}

/// Weights of the three turning parameters in the error (thesis: 0.4, 0.4, 0.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weights {
    /// Weight of the advance.
    pub advance: f64,
    /// Weight of the tactical diameter.
    pub tactical: f64,
    /// Weight of the turning diameter.
    pub turning: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            advance: 0.4,
            tactical: 0.4,
            turning: 0.2,
        }
    }
}

/// The turning parameters compared (Tab. 6.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurningParameters {
    /// Advance at 90° / L.
    pub advance_l: f64,
    /// Tactical diameter (transfer at 180°) / L.
    pub tactical_l: f64,
    /// Steady turning diameter / L.
    pub turning_l: f64,
    /// Drift angle at the end of the run \[deg\].
    pub drift_deg: f64,
}

/// The weighted percentage deviations of Tab. 6.7 (`w · |P − P₀| / P₀ · 100` for
/// advance, tactical and turning diameter) and their sum, the error \[%\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Deviation {
    /// Weighted deviation of the advance \[%\].
    pub advance: f64,
    /// Weighted deviation of the tactical diameter \[%\].
    pub tactical: f64,
    /// Weighted deviation of the turning diameter \[%\].
    pub turning: f64,
    /// The sum of the three \[%\].
    pub error: f64,
}

impl Deviation {
    /// Deviations of `p` from `original`.
    pub fn between(p: &TurningParameters, original: &TurningParameters, w: &Weights) -> Self {
        let dev = |a: f64, b: f64, w: f64| w * (a - b).abs() / b.abs() * 100.0;
        let advance = dev(p.advance_l, original.advance_l, w.advance);
        let tactical = dev(p.tactical_l, original.tactical_l, w.tactical);
        let turning = dev(p.turning_l, original.turning_l, w.turning);
        Deviation {
            advance,
            tactical,
            turning,
            error: advance + tactical + turning,
        }
    }
}

/// The reference maneuver: what is simulated for every variant.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Turning circle (or a schedule measured as one).
    pub maneuver: Maneuver,
    /// Step, duration, integrator, trim, steering gear.
    pub options: RunOptions,
}

impl Scenario {
    /// The scenario of a maneuver that turns: a turning circle, or a schedule measured
    /// as one (a zig-zag has no turning circle to measure).
    ///
    /// # Errors
    /// [`SensitivityError::Options`] when the maneuver is not measured as a turning circle.
    pub fn new(maneuver: Maneuver, options: RunOptions) -> Result<Self, SensitivityError> {
        if !maneuver.logic().measured_as_turn() {
            return Err(SensitivityError::Options("the study measures a turning circle: use ⟨maneuver=turning⟩ (or a schedule that turns)".into()));
        }
        Ok(Scenario { maneuver, options })
    }

    /// Simulates a (merged) model and measures its turn.
    ///
    /// # Errors
    /// [`TurnFailure`] when the model cannot be simulated, diverges, does not turn far enough in the duration, or gives non-finite parameters.
    pub fn turning_parameters(
        &self,
        model: &CoefficientFile,
    ) -> Result<TurningParameters, TurnFailure> {
        let ship = ShipModel::from_file(model)?;
        let run = simulate(&ship, &self.maneuver, &self.options)?;
        if let Some(d) = &run.validity.diverged {
            return Err(TurnFailure::Diverged(d.clone()));
        }
        let m = turning_metrics(&run, ship.lpp, ship.u0);
        let (Some(advance_l), Some(tactical_l)) = (m.advance_l, m.tactical_diameter_l) else {
            return Err(TurnFailure::NoTurn {
                degrees: if m.advance_l.is_none() { 90 } else { 180 },
                duration_s: self.options.duration,
            });
        };
        let finite = [advance_l, tactical_l, m.turning_diameter_l, m.drift_deg];
        if finite.iter().any(|x| !x.is_finite()) {
            return Err(TurnFailure::NonFinite);
        }
        Ok(TurningParameters {
            advance_l,
            tactical_l,
            turning_l: m.turning_diameter_l,
            drift_deg: m.drift_deg,
        })
    }
}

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
                    format!("`{item}`: the model has no MMG block")
                } else {
                    format!(
                        "`{item}` is neither an MMG parameter of the model nor a group of them (mmg.hull, mmg.added_mass, mmg.propeller, mmg.rudder); the model has {}",
                        mmg.join(", ")
                    )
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
                return Err(SensitivityError::Selection(format!(
                    "group `{item}` matches no derivative of the model"
                )));
            }
        } else {
            let t: Term = item.parse().map_err(|e| {
                SensitivityError::Selection(format!(
                    "`{item}`: {e}; use a name of spec §1{}",
                    if mmg.is_empty() {
                        ""
                    } else {
                        ", or an MMG parameter such as mmg.hull.Yr"
                    }
                ))
            })?;
            if !terms.contains(&t) {
                return Err(SensitivityError::Selection(format!(
                    "`{item}` is not a derivative of the model; the model has {}",
                    model
                        .derivatives
                        .terms()
                        .map(Term::name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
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
            return Err(SensitivityError::Selection(format!(
                "group `{item}`: the force must be X, Y or N, e.g. Y-r"
            )))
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
                return Err(SensitivityError::Selection(format!(
                    "group `{item}`: variables are letters of u, v, r, d (δ), e.g. Y-r"
                )))
            }
        }
    }
    Ok(terms
        .iter()
        .filter(|t| t.force() == force && t.factors().iter().any(|f| want.contains(&f.var)))
        .cloned()
        .collect())
}

/// Options of a ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct RankOptions {
    /// Relative perturbations, each a pass (thesis: +0.1).
    pub perturbations: Vec<f64>,
    /// Weights of the error.
    pub weights: Weights,
    /// Error above which a derivative is significant \[%\] (thesis: 5).
    pub threshold: f64,
    /// Threads (0: as many as the machine has).
    pub threads: usize,
}

impl Default for RankOptions {
    fn default() -> Self {
        RankOptions {
            perturbations: vec![0.1],
            weights: Weights::default(),
            threshold: 5.0,
            threads: 0,
        }
    }
}

/// The options' perturbations, threshold and weights checked.
fn check_rank_options(opts: &RankOptions) -> Result<(), SensitivityError> {
    if opts.perturbations.is_empty()
        || opts
            .perturbations
            .iter()
            .any(|p| !p.is_finite() || *p == 0.0 || *p <= -1.0)
    {
        return Err(SensitivityError::Options(
            "perturbations must be finite, non-zero and above −100 %".into(),
        ));
    }
    if !(opts.threshold.is_finite() && opts.threshold >= 0.0) {
        return Err(SensitivityError::Options(format!(
            "the threshold {} % must be finite and not negative",
            crate::core::text::num(opts.threshold)
        )));
    }
    let w = &opts.weights;
    if [w.advance, w.tactical, w.turning]
        .iter()
        .any(|x| !x.is_finite() || *x < 0.0)
    {
        return Err(SensitivityError::Options(
            "weights must be finite and not negative".into(),
        ));
    }
    Ok(())
}

/// One perturbed run of a ranking.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankRow {
    /// Derivative (thesis spelling).
    pub name: String,
    /// Its relative perturbation p (scaled by 1 + p).
    pub perturbation: f64,
    /// Its unperturbed nondimensional value.
    pub nd: f64,
    /// Turning parameters of the perturbed model (None: the turn failed, see `failure`).
    pub parameters: Option<TurningParameters>,
    /// Weighted deviations and error (None with a failed turn).
    pub deviation: Option<Deviation>,
    /// Error above the threshold (never for a failed turn, which is not ranked).
    pub significant: bool,
    /// Why the perturbed run has no turning parameters.
    pub failure: Option<String>,
}

/// A ranking: the reference run and the perturbed runs, largest error first, ties in
/// model order; the perturbed runs whose turn failed (diverged, or did not turn
/// through 180°) come last, unranked, with why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranking {
    /// The unperturbed run (Tab. 6.6 "original").
    pub original: TurningParameters,
    /// Weights used.
    pub weights: Weights,
    /// Threshold used \[%\].
    pub threshold: f64,
    /// The rows, ranked.
    pub rows: Vec<RankRow>,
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

/// Ranks the derivatives `terms` (all of the model when empty) of the sum of `files` by
/// Mucha's method. `progress(done, total)` is called after each run.
///
/// # Errors
/// [`SensitivityError`] when the model cannot be built, the reference maneuver fails, or the options are out of range.
pub fn rank(
    files: &[CoefficientFile],
    terms: &[Target],
    scenario: &Scenario,
    opts: &RankOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Ranking, SensitivityError> {
    check_rank_options(opts)?;
    let w = &opts.weights;
    let model = merge(files).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let original = scenario
        .turning_parameters(&model)
        .map_err(SensitivityError::Reference)?;
    let targets = targets(&model, terms);
    let jobs: Vec<(&Target, f64)> = opts
        .perturbations
        .iter()
        .flat_map(|&p| targets.iter().map(move |t| (t, p)))
        .collect();
    let run = |i: usize| {
        let (t, p) = jobs[i];
        let (name, nd, perturbed) = perturbed(&model, t, 1.0 + p);
        let result = scenario.turning_parameters(&perturbed);
        let (parameters, failure) = match result {
            Ok(x) => (Some(x), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let deviation = parameters.map(|x| Deviation::between(&x, &original, w));
        RankRow {
            name,
            perturbation: p,
            nd,
            parameters,
            deviation,
            // A perturbed turn that fails (diverges) is named, never ranked.
            significant: deviation.is_some_and(|d| d.error > opts.threshold),
            failure,
        }
    };
    let mut rows = crate::core::parallel::map(jobs.len(), opts.threads, &run, progress);
    // Stable sort: ties keep model order, so the ranking is fully determined.
    rows.sort_by(|a, b| {
        let key = |r: &RankRow| r.deviation.map_or(f64::NEG_INFINITY, |d| d.error);
        key(b).total_cmp(&key(a))
    });
    Ok(Ranking {
        original,
        weights: *w,
        threshold: opts.threshold,
        rows,
    })
}

/// One replaced derivative.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replaced {
    /// Derivative.
    pub name: String,
    /// Value in the model \[nd\].
    pub before: f64,
    /// Value taken from the donor \[nd\] (0 where the donor lacks the term).
    pub after: f64,
}

/// A replacement study (Tab. 6.6).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replacement {
    /// The model as it is.
    pub original: TurningParameters,
    /// The model with the group replaced.
    pub replaced: TurningParameters,
    /// Deviations of the replaced from the original.
    pub deviation: Deviation,
    /// Change of the drift angle \[deg\].
    pub drift_change_deg: f64,
    /// What was replaced.
    pub terms: Vec<Replaced>,
}

/// The model with `terms` taken from `donor` (absent there: 0; an MMG parameter the
/// donor lacks keeps the model's value).
pub fn replaced(
    model: &CoefficientFile,
    donor: &CoefficientFile,
    terms: &[Target],
) -> (CoefficientFile, Vec<Replaced>) {
    let mut m = model.clone();
    let mut log = Vec::new();
    // The donor's MMG block in the model's prime system (MMG's L·d or pmm's L²).
    let donor_block = donor.mmg.as_ref().map(|b| match &m.mmg {
        Some(own) => b.in_prime(
            own.prime,
            donor.ship.lpp,
            donor.ship.draft.unwrap_or(donor.ship.lpp),
        ),
        None => b.clone(),
    });
    for t in terms {
        let name = t.name();
        let before = t.value_in(&m);
        let after = match t {
            Target::Term(term) => {
                let after = t.value_in(donor);
                let scale = term.prime_scale(m.ship.rho, m.ship.lpp, m.reference_speed);
                m.derivatives.insert(
                    term.clone(),
                    Derivative {
                        si: Some(after * scale),
                        from: Some(donor.name.clone()),
                        method: Some("replaced".into()),
                        ..Derivative::value(after)
                    },
                );
                after
            }
            Target::Mmg(n) => {
                let from_donor = donor_block.as_ref().and_then(|b| b.parameter(n)).cloned();
                let own = m.mmg.as_mut().and_then(|b| b.parameter_mut(n));
                match (own, from_donor) {
                    (Some(p), Some(d)) => {
                        let v = d.value();
                        *p = crate::devices::mmg::Param::full(v, d.se(), &donor.name, "replaced");
                        v
                    }
                    _ => before,
                }
            }
        };
        log.push(Replaced {
            name,
            before,
            after,
        });
    }
    (m, log)
}

/// Replaces `terms` of the sum of `files` by the values of the sum of `donor` and
/// compares the turns.
///
/// # Errors
/// [`SensitivityError`] when the model cannot be built, or the reference maneuver or the model with the group replaced fails.
pub fn replacement_study(
    files: &[CoefficientFile],
    donor: &[CoefficientFile],
    terms: &[Target],
    scenario: &Scenario,
    weights: &Weights,
) -> Result<Replacement, SensitivityError> {
    let model = merge(files).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let donor = merge(donor).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let (m, log) = replaced(&model, &donor, terms);
    // The two turns side by side.
    let (original, replaced) = std::thread::scope(|s| {
        let other = s.spawn(|| scenario.turning_parameters(&m));
        let original = scenario.turning_parameters(&model);
        let replaced = other
            .join()
            .unwrap_or_else(|e| std::panic::resume_unwind(e));
        (original, replaced)
    });
    let original = original.map_err(SensitivityError::Reference)?;
    let replaced = replaced.map_err(SensitivityError::Replaced)?;
    Ok(Replacement {
        original,
        replaced,
        deviation: Deviation::between(&replaced, &original, weights),
        drift_change_deg: replaced.drift_deg - original.drift_deg,
        terms: log,
    })
}

#[cfg(test)]
mod tests;
