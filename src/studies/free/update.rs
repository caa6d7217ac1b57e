//! A model updated from free-running records, the captive model as the prior.
//!
//! 1. **State estimation** ([`super::smoother`]): per record an extended Kalman filter
//!    with the prior as the process model and the track as the measurements, then the
//!    Rauch–Tung–Striebel smoother: u, v, r, u̇, v̇, ṙ at every sample.
//! 2. **Inverse dynamics**: at each (thinned) sample the model's equation of motion
//!    M(θ, x) ẋ = F(θ, x, δ) (rigid-body, added-mass and Coriolis terms included, as the
//!    simulator integrates it) leaves the force residual e(θ) = M ẋ − F, per axis
//!    over ½ρU0²L² (N: ½ρU0²L³).
//! 3. **The update**: the maximum a posteriori θ, minimising
//!    Σ eᵀ W e + (θ − θ0)ᵀ Σ0⁻¹ (θ − θ0) by Levenberg–Marquardt (Marquardt 1963) with a
//!    finite-difference Jacobian. W is the residuals' own precision per axis, reduced
//!    by their integrated autocorrelation time (the smoothed residuals of neighbouring
//!    samples are not independent: N_eff = N / (1 + 2 Σ ρ_k)), so that the posterior
//!    covariance (JᵀWJ + Σ0⁻¹)⁻¹ is honest about how much the records hold.
//!
//! The parameters are those of [`crate::studies::uncertainty::Distribution`] (derivatives
//! by their names, MMG parameters by their covariance names, `mmg.rudder.neutral_deg`),
//! so both model families update the same way. By default only the parameters the
//! records inform (posterior se under 0.9 of the prior's at the prior) are estimated;
//! the others stay at the prior, and say so.

use super::error::FreeError;
use super::fit::{prior_block, samples_of, solve, Fit, Problem};
pub use super::posterior::ParameterUpdate;
use super::posterior::{canonical, conditioning, updated_file, with_prior_se};
use super::smoother::{smooth, Smoothed, SmootherOptions};
use super::validate::with_rate_history;
use crate::coefficients::CoefficientFile;
use crate::ingest::free::{FreeRecord, FreeUse};
use crate::simulate::ShipModel;
use crate::studies::uncertainty::Distribution;
use nalgebra::{DMatrix, DVector};

/// Options of an update.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateOptions {
    /// The parameters to estimate (None: those the records inform).
    pub estimate: Option<Vec<String>>,
    /// A relative se assumed for prior parameters without one (None: they are held).
    pub assume_se: Option<f64>,
    /// (name, se) replacing the prior's se of those parameters (and taking them out
    /// of the prior's joint covariances).
    pub prior_se: Vec<(String, f64)>,
    /// The smoother's options.
    pub smoother: SmootherOptions,
    /// Use every `stride`-th sample (None: about twenty per L/U).
    pub stride: Option<usize>,
    /// Levenberg–Marquardt iterations at most.
    pub max_iterations: usize,
    /// A parameter counts as informed when its posterior se is below this share of its
    /// prior se.
    pub informed: f64,
    /// Leave-one-record-out validation: each train record predicted by the model
    /// updated without it.
    pub leave_one_out: bool,
    /// Refine the equation-error posterior by output error (the simulated ψ, r, u, v
    /// against the measured, over every train record; the same prior).
    pub output_error: bool,
    /// Threads (0: every core).
    pub threads: usize,
}

impl Default for UpdateOptions {
    fn default() -> Self {
        UpdateOptions {
            estimate: None,
            assume_se: None,
            prior_se: Vec::new(),
            smoother: SmootherOptions::default(),
            stride: None,
            max_iterations: 40,
            informed: 0.9,
            leave_one_out: true,
            output_error: false,
            threads: 0,
        }
    }
}

/// A leave-one-record-out prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct LeftOut {
    /// The record left out.
    pub id: String,
    /// RMS heading error of the prior on it \[deg\].
    pub prior_rms_psi_deg: f64,
    /// RMS heading error of the model updated without it \[deg\].
    pub updated_rms_psi_deg: f64,
    /// Its first overshoot: measured, the prior's, the left-out update's \[deg\].
    pub overshoot1_deg: [Option<f64>; 3],
}

/// An update from free-running records.
#[derive(Debug, Clone)]
pub struct Update {
    /// The updated model (`method: free-running`, se, covariance, each parameter's
    /// `prior`).
    pub file: CoefficientFile,
    /// Every parameter of the prior with an se, estimated or held.
    pub parameters: Vec<ParameterUpdate>,
    /// The estimated parameters' names, in the order of `covariance`.
    pub names: Vec<String>,
    /// Their posterior covariance.
    pub covariance: DMatrix<f64>,
    /// The condition number of the posterior's correlation matrix.
    pub condition: f64,
    /// Pairs correlated beyond ±0.9: (a, b, ρ).
    pub correlated: Vec<(String, String, f64)>,
    /// The smoothed records (train records only).
    pub smoothed: Vec<Smoothed>,
    /// The residuals' standard deviation per axis, nondimensional, at the posterior.
    pub residual_sd: [f64; 3],
    /// The samples used, and their effective number per axis.
    pub samples: (usize, [f64; 3]),
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// Leave-one-record-out predictions.
    pub left_out: Vec<LeftOut>,
    /// What was held, assumed or found, for people.
    pub notes: Vec<String>,
    /// Physics warnings.
    pub warnings: Vec<String>,
}

/// Smoothing and fitting alternate at most this many times.
const MAX_PASSES: usize = 10;

/// Which prior parameters to estimate, by `estimate` (every name checked), or all
/// with an se but the ship's given dimensions.
fn chosen(
    prior: &CoefficientFile,
    dist: &Distribution,
    estimate: Option<&[String]>,
) -> Result<Vec<usize>, FreeError> {
    let Some(names) = estimate else {
        return Ok((0..dist.names.len())
            .filter(|&i| !crate::devices::mmg::is_dimension(&dist.names[i]))
            .collect());
    };
    let mut out = Vec::new();
    for n in names {
        let c = canonical(n);
        match dist.names.iter().position(|x| *x == c) {
            Some(i) if !out.contains(&i) => out.push(i),
            Some(_) => {}
            None => {
                let in_file = prior.derivatives.terms().any(|t| t.name() == c)
                    || prior
                        .mmg
                        .as_ref()
                        .is_some_and(|b| b.parameter(&c).is_some());
                let (problem, fix) = if in_file {
                    (
                        format!("`estimate` names `{n}`, which the prior gives without an se"),
                        "give it an se in the prior, or set `assume_se` in the manifest (a relative se for the prior's parameters without one)",
                    )
                } else {
                    let known: Vec<&str> = dist.names.iter().map(String::as_str).collect();
                    let near = crate::core::text::nearest(n, &known)
                        .map(|s| format!(" (did you mean `{s}`?)"))
                        .unwrap_or_default();
                    (
                        format!("`estimate` names `{n}`, which the prior lacks{near}"),
                        "name the prior's parameters: derivatives as in spec §1, MMG parameters by their covariance names (mmg.rudder.neutral_deg)",
                    )
                };
                return Err(FreeError::input(problem, fix));
            }
        }
    }
    Ok(out)
}

/// The prior's distribution ([`Distribution::of`]), its refusals said for an update.
fn distribution(
    prior: &CoefficientFile,
    assume_se: Option<f64>,
) -> Result<Distribution, FreeError> {
    use crate::studies::uncertainty::UncertaintyError as U;
    Distribution::of(prior, assume_se, false).map_err(|e| match e {
        U::NothingToSample => FreeError::input(
            "the prior gives no parameter an se: nothing weighs it against the records",
            "give the prior's parameters their se (an identified file has them), or set `assume_se` in the manifest",
        ),
        U::NotPositiveSemiDefinite { smallest, .. } => FreeError::input(
            format!("the prior covariance is not positive definite (smallest eigenvalue of its correlation matrix {smallest})"),
            "correct the prior's `covariance`",
        ),
        other => FreeError::input(other.to_string(), "check the prior"),
    })
}

/// The train records, carried by λ to the prior's scale.
fn train_records(records: &[FreeRecord], lambda: f64) -> Result<Vec<FreeRecord>, FreeError> {
    let train: Vec<FreeRecord> = records
        .iter()
        .filter(|r| r.use_ == FreeUse::Train)
        .map(|r| r.froude_scaled(lambda))
        .collect();
    if train.is_empty() {
        return Err(FreeError::input(
            "no free-running record is marked for training",
            "mark at least one record \"use\": \"train\" (the default)",
        ));
    }
    Ok(train)
}

/// Every train record smoothed with a model (on the record's rate history).
fn smooth_all(
    model: &ShipModel,
    train: &[FreeRecord],
    opts: &UpdateOptions,
) -> Result<Vec<Smoothed>, FreeError> {
    crate::core::parallel::map(
        train.len(),
        opts.threads,
        &|i| {
            let m = with_rate_history(model, &train[i], train[i].t[0]);
            smooth(&m, &train[i], &opts.smoother)
        },
        &|_, _| {},
    )
    .into_iter()
    .collect()
}

/// The problem estimates `free` (indices in the distribution): θ0 and the prior's
/// precision over them.
fn set_free(pb: &mut Problem, free: Vec<usize>) -> Result<(), FreeError> {
    let dist = pb.dist;
    pb.theta0 = DVector::from_iterator(free.len(), free.iter().map(|&i| dist.mean[i]));
    pb.prior_precision = prior_block(dist, &free)?;
    pb.free = free;
    Ok(())
}

/// Of `all`, those the records inform (one linearisation at the prior: posterior se
/// under `opts.informed` of the prior's); the others are named in a note.
fn informed(
    pb: &Problem,
    keep: &[usize],
    all: &[usize],
    opts: &UpdateOptions,
    notes: &mut Vec<String>,
) -> Result<Vec<usize>, FreeError> {
    let dist = pb.dist;
    let probe = solve(pb, keep, &pb.theta0.clone(), 1)?;
    let post = probe
        .hessian
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(all.len(), all.len()));
    let mut informed = Vec::new();
    let mut held = Vec::new();
    for (k, &i) in all.iter().enumerate() {
        let ratio = post[(k, k)].max(0.0).sqrt() / dist.covariance[(i, i)].sqrt();
        if ratio < opts.informed {
            informed.push(i);
        } else {
            held.push(dist.names[i].clone());
        }
    }
    if !held.is_empty() {
        notes.push(format!(
            "held at the prior, the records do not inform them (posterior se above {} of the prior's): {}",
            crate::core::text::num(opts.informed),
            held.join(", ")
        ));
    }
    if informed.is_empty() {
        return Err(FreeError::input(
            "the records inform none of the prior's parameters",
            "give records that excite the model (zig-zags, turns), or a prior with wider se",
        ));
    }
    Ok(informed)
}

/// The fit, then smoothing with the updated model and fitting again (the prior term
/// stays the captive model's: the smoother's process model would otherwise pull the
/// rates towards the prior), until θ moves by less than a twentieth of its posterior
/// σ. Returns the fit and the last smoothing.
fn alternate(
    pb: &mut Problem,
    keep: &[usize],
    train: &[FreeRecord],
    stride: usize,
    opts: &UpdateOptions,
    notes: &mut Vec<String>,
) -> Result<(Fit, Vec<Smoothed>), FreeError> {
    let mut fit = solve(pb, keep, &pb.theta0.clone(), opts.max_iterations)?;
    let mut smoothed = Vec::new();
    let mut passes = 1;
    while passes < MAX_PASSES {
        let current = ShipModel::from_file(&pb.dist.with_values(&pb.values(&fit.theta)))?;
        smoothed = smooth_all(&current, train, opts)?;
        pb.samples = samples_of(&smoothed, stride);
        let next = solve(pb, keep, &fit.theta, opts.max_iterations)?;
        passes += 1;
        let sd = next
            .hessian
            .clone()
            .try_inverse()
            .map(|c| c.diagonal().map(|v| v.max(0.0).sqrt()));
        let moved = sd.map_or(f64::INFINITY, |sd| {
            (0..sd.len())
                .map(|i| (next.theta[i] - fit.theta[i]).abs() / sd[i].max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        });
        fit = next;
        if moved < 0.05 {
            break;
        }
    }
    if passes == MAX_PASSES {
        notes.push(format!(
            "the smoothing and the fit were alternated {MAX_PASSES} times and θ still moved by more than a twentieth of its σ in the last: the model cannot follow the records closely (a structural difference), and the posterior is where it stopped"
        ));
    }
    Ok((fit, smoothed))
}

/// Every parameter of the distribution: estimated (the posterior) or held.
fn table(pb: &Problem, theta: &DVector<f64>, cov: &DMatrix<f64>) -> Vec<ParameterUpdate> {
    let dist = pb.dist;
    (0..dist.names.len())
        .map(|i| {
            let prior_se = dist.covariance[(i, i)].sqrt();
            let (posterior, posterior_se, estimated) = match pb.free.iter().position(|&f| f == i) {
                Some(k) => (theta[k], cov[(k, k)].max(0.0).sqrt(), true),
                None => (dist.mean[i], prior_se, false),
            };
            ParameterUpdate {
                name: dist.names[i].clone(),
                prior: dist.mean[i],
                prior_se,
                posterior,
                posterior_se,
                estimated,
            }
        })
        .collect()
}

/// Warnings of an ill-conditioned posterior and of parameters moved beyond 3 prior σ.
fn findings(condition: f64, parameters: &[ParameterUpdate], warnings: &mut Vec<String>) {
    if condition > 1e6 {
        warnings.push(format!(
            "the update is ill-conditioned (condition number {} of the posterior correlation): some combinations of parameters are not told apart by these records",
            crate::core::text::num_sig(condition, 2)
        ));
    }
    for p in parameters
        .iter()
        .filter(|p| p.estimated && p.shift_sigma().abs() > 3.0)
    {
        warnings.push(format!(
            "{} moved {} prior σ ({} → {}): the records and the captive tests disagree on it",
            p.name,
            crate::core::text::num_sig(p.shift_sigma(), 2),
            crate::core::text::num_sig(p.prior, 4),
            crate::core::text::num_sig(p.posterior, 4)
        ));
    }
}

/// The output-error refinement of `theta` (from each record's smoothed first state,
/// the prior's steering gear): the refined θ and covariance, and a note.
fn by_output_error(
    pb: &Problem,
    train: &[FreeRecord],
    smoothed: &[Smoothed],
    prior: &CoefficientFile,
    (stride, opts): (usize, &UpdateOptions),
    theta: &DVector<f64>,
    notes: &mut Vec<String>,
) -> Result<(DVector<f64>, DMatrix<f64>), FreeError> {
    let (_, run) = crate::simulate::setup::Setup::default()
        .plan(std::slice::from_ref(prior))
        .map_err(|e| FreeError::input(e.to_string(), "check the prior's steering gear"))?;
    let initial: Vec<[f64; 3]> = smoothed
        .iter()
        .map(|s| [s.state[0][3], s.state[0][4], s.state[0][5]])
        .collect();
    let r = super::output_error::refine(
        pb,
        train,
        &initial,
        &run,
        (stride, opts.max_iterations),
        theta,
    )?;
    notes.push(format!(
        "refined by output error (the simulated ψ, r, u, v against the measured, {} iterations): the posterior is the refinement's",
        r.iterations
    ));
    Ok((r.theta, r.covariance))
}

/// Updates `prior` from the train records of `records` (carried to the prior's scale).
///
/// # Errors
/// A prior without se, an `estimate` name the prior lacks or gives without an se, a
/// prior covariance that is not positive definite, ship particulars that disagree, a
/// record the prior model cannot follow, no train record.
pub fn update(
    prior: &CoefficientFile,
    tested: &crate::coefficients::Ship,
    records: &[FreeRecord],
    opts: &UpdateOptions,
) -> Result<Update, FreeError> {
    super::error::check_particulars(tested, &prior.ship, "the prior")?;
    let prior = &with_prior_se(prior, &opts.prior_se)?;
    let dist = distribution(prior, opts.assume_se)?;
    let base = ShipModel::from_file(prior)?;
    let lambda = base.lpp / tested.lpp;
    let train = train_records(records, lambda)?;
    let mut warnings: Vec<String> = records
        .iter()
        .filter_map(|r| super::error::approach_warning(r, lambda, base.u0, "the prior"))
        .collect();
    let (u0, lpp) = (base.u0, base.lpp);
    let stride = opts.stride.unwrap_or_else(|| {
        let h = train[0].step().max(1e-9);
        ((0.05 * lpp / u0 / h).round() as usize).max(1)
    });
    let q = 0.5 * base.rho * u0 * u0 * lpp * lpp;
    let all = chosen(prior, &dist, opts.estimate.as_deref())?;
    let mut notes = dist.notes.clone();
    let mut pb = Problem {
        dist: &dist,
        free: Vec::new(),
        theta0: DVector::zeros(0),
        prior_precision: DMatrix::zeros(0, 0),
        samples: samples_of(&smooth_all(&base, &train, opts)?, stride),
        records: train.clone(),
        scale: [q, q, q * lpp],
        threads: opts.threads,
    };
    set_free(&mut pb, all.clone())?;
    let keep: Vec<usize> = (0..pb.samples.len()).collect();
    if opts.estimate.is_none() {
        let chosen = informed(&pb, &keep, &all, opts, &mut notes)?;
        set_free(&mut pb, chosen)?;
    }
    let (mut fit, smoothed) = alternate(&mut pb, &keep, &train, stride, opts, &mut notes)?;
    let mut cov = fit.hessian.clone().try_inverse().ok_or_else(|| {
        FreeError::input(
            "the posterior's information matrix is singular",
            "estimate fewer parameters (`estimate`)",
        )
    })?;
    if opts.output_error {
        (fit.theta, cov) = by_output_error(
            &pb,
            &train,
            &smoothed,
            prior,
            (stride, opts),
            &fit.theta,
            &mut notes,
        )?;
    }
    let names: Vec<String> = pb.free.iter().map(|&i| dist.names[i].clone()).collect();
    let (condition, correlated) = conditioning(&cov, &names);
    let parameters = table(&pb, &fit.theta, &cov);
    findings(condition, &parameters, &mut warnings);
    let ids: Vec<&str> = train.iter().map(|r| r.id.as_str()).collect();
    let file = updated_file(
        prior,
        &dist,
        &pb,
        &fit.theta,
        &cov,
        &parameters,
        &ids.join(", "),
    );
    let left_out = if opts.leave_one_out && train.len() > 1 {
        leave_one_out(&pb, &fit.theta, &train, prior, opts)?
    } else {
        Vec::new()
    };
    Ok(Update {
        file,
        parameters,
        names,
        covariance: cov,
        condition,
        correlated,
        smoothed,
        residual_sd: fit.residual_sd,
        samples: (keep.len(), fit.effective),
        iterations: fit.iterations,
        left_out,
        notes,
        warnings,
    })
}

/// Each train record predicted by the model updated without it.
fn leave_one_out(
    pb: &Problem,
    theta: &DVector<f64>,
    train: &[FreeRecord],
    prior: &CoefficientFile,
    opts: &UpdateOptions,
) -> Result<Vec<LeftOut>, FreeError> {
    let base = ShipModel::from_file(prior)?;
    let setup = crate::simulate::setup::Setup::default();
    let (_, run) = setup
        .plan(std::slice::from_ref(prior))
        .map_err(|e| FreeError::input(e.to_string(), "check the prior's steering gear"))?;
    let mut out = Vec::new();
    for (r, rec) in train.iter().enumerate() {
        let keep: Vec<usize> = (0..pb.samples.len())
            .filter(|&i| pb.samples[i].record != r)
            .collect();
        let fit = solve(pb, &keep, theta, opts.max_iterations.min(10))?;
        let file = pb.dist.with_values(&pb.values(&fit.theta));
        let updated = ShipModel::from_file(&file)?;
        let measured =
            crate::simulate::Measured::from_states(&rec.path, super::validate::record_states(rec))?;
        let maneuver = measured.maneuver();
        let mut o = run.clone();
        o.step = rec.step();
        let score = |m: &ShipModel| -> Result<(f64, Option<f64>), FreeError> {
            let m = with_rate_history(m, rec, measured.execute_s);
            let b = measured.beside(&m, &maneuver, &o)?;
            let rms = super::validate::rms_psi(&measured.run.states, &b.run.states);
            let os = super::validate::overshoots(&b.run.states, &maneuver)
                .first()
                .map(|x| x.0);
            Ok((rms, os))
        };
        let (p_rms, p_os) = score(&base)?;
        let (u_rms, u_os) = score(&updated)?;
        let m_os = super::validate::overshoots(&measured.run.states, &maneuver)
            .first()
            .map(|x| x.0);
        out.push(LeftOut {
            id: rec.id.clone(),
            prior_rms_psi_deg: p_rms,
            updated_rms_psi_deg: u_rms,
            overshoot1_deg: [m_os, p_os, u_os],
        });
    }
    Ok(out)
}
