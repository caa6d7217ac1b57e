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

use super::smoother::{smooth, Smoothed, SmootherOptions};
use super::validate::with_rate_history;
use super::FreeError;
use crate::coefficients::{CoefficientFile, Prior};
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
            threads: 0,
        }
    }
}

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

/// A sample of the inverse dynamics: the smoothed motion and the rudder.
#[derive(Debug, Clone, Copy)]
struct Sample {
    record: usize,
    t: f64,
    x: [f64; 3],
    a: [f64; 3],
    delta: f64,
    delta_rate: f64,
}

/// The problem: parameters, prior, samples.
struct Problem<'a> {
    dist: &'a Distribution,
    /// Indices in `dist.names` of the estimated parameters.
    free: Vec<usize>,
    theta0: DVector<f64>,
    prior_precision: DMatrix<f64>,
    samples: Vec<Sample>,
    /// Per record: its scaled record (for its rate history).
    records: Vec<FreeRecord>,
    scale: [f64; 3],
    threads: usize,
}

impl Problem<'_> {
    fn values(&self, theta: &DVector<f64>) -> Vec<f64> {
        let mut v = self.dist.mean.clone();
        for (k, &i) in self.free.iter().enumerate() {
            v[i] = theta[k];
        }
        v
    }

    fn models(&self, theta: &DVector<f64>) -> Result<Vec<ShipModel>, FreeError> {
        let file = self.dist.with_values(&self.values(theta));
        let base = ShipModel::from_file(&file)?;
        Ok(self
            .records
            .iter()
            .map(|r| with_rate_history(&base, r, r.t[0]))
            .collect())
    }

    /// The residuals (3 per sample, nondimensional) at θ, the samples in `keep`.
    fn residuals(&self, theta: &DVector<f64>, keep: &[usize]) -> Result<Vec<f64>, FreeError> {
        let models = self.models(theta)?;
        let mut out = Vec::with_capacity(3 * keep.len());
        for &i in keep {
            let s = &self.samples[i];
            let m = &models[s.record];
            let (mm, f) = m.system_at(s.t, s.x[0], s.x[1], s.x[2], s.delta, s.delta_rate);
            let a = nalgebra::Vector3::new(s.a[0], s.a[1], s.a[2]);
            let e = mm * a - f;
            for c in 0..3 {
                out.push(e[c] / self.scale[c]);
            }
        }
        Ok(out)
    }

    /// The Jacobian of the residuals (forward differences, one parameter a column).
    fn jacobian(
        &self,
        theta: &DVector<f64>,
        e0: &[f64],
        keep: &[usize],
        steps: &[f64],
    ) -> Result<DMatrix<f64>, FreeError> {
        let p = theta.len();
        let cols = crate::core::parallel::map(
            p,
            self.threads,
            &|j| -> Result<Vec<f64>, FreeError> {
                // Forward, or backward where the forward step leaves the parameter's range.
                let mut th = theta.clone();
                th[j] += steps[j];
                let (e, h) = match self.residuals(&th, keep) {
                    Ok(e) => (e, steps[j]),
                    Err(_) => {
                        th[j] = theta[j] - steps[j];
                        (self.residuals(&th, keep)?, -steps[j])
                    }
                };
                Ok(e.iter().zip(e0).map(|(a, b)| (a - b) / h).collect())
            },
            &|_, _| {},
        );
        let mut jac = DMatrix::zeros(e0.len(), p);
        for (j, c) in cols.into_iter().enumerate() {
            let c = c?;
            for (i, v) in c.into_iter().enumerate() {
                jac[(i, j)] = v;
            }
        }
        Ok(jac)
    }
}

/// The residuals' weight per axis: 1/σ² reduced by the integrated autocorrelation time
/// of each axis's residual sequence (per record), and the effective sample numbers.
fn weights(e: &[f64], keep: &[usize], samples: &[Sample]) -> ([f64; 3], [f64; 3]) {
    let n = keep.len();
    let mut w = [0.0; 3];
    let mut eff = [0.0; 3];
    for c in 0..3 {
        let x: Vec<f64> = (0..n).map(|i| e[3 * i + c]).collect();
        let var = x.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
        // Autocorrelation within records, summed up to its first non-positive lag.
        let mut tau = 1.0;
        for lag in 1..n.min(400) {
            let mut num = 0.0;
            let mut cnt = 0usize;
            for i in lag..n {
                if samples[keep[i]].record == samples[keep[i - lag]].record {
                    num += x[i] * x[i - lag];
                    cnt += 1;
                }
            }
            if cnt == 0 || var <= 0.0 {
                break;
            }
            let rho = num / cnt as f64 / var;
            if rho <= 0.0 {
                break;
            }
            tau += 2.0 * rho;
        }
        eff[c] = n as f64 / tau;
        w[c] = if var > 0.0 { 1.0 / (var * tau) } else { 0.0 };
    }
    (w, eff)
}

/// The prior over the parameters to estimate: their indices in the distribution and the
/// prior precision.
fn prior_block(dist: &Distribution, free: &[usize]) -> Result<DMatrix<f64>, FreeError> {
    let p = free.len();
    let c = DMatrix::from_fn(p, p, |i, j| dist.covariance[(free[i], free[j])]);
    let sd: Vec<f64> = (0..p).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
    if let Some(i) = (0..p).find(|&i| !(sd[i] > 0.0)) {
        return Err(FreeError::input(
            format!("the prior's se of `{}` is zero", dist.names[free[i]]),
            "give every estimated parameter a positive se in the prior (or leave it out of `estimate`)",
        ));
    }
    let r = DMatrix::from_fn(p, p, |i, j| c[(i, j)] / (sd[i] * sd[j]));
    let eig = r.clone().symmetric_eigen();
    let smallest = eig.eigenvalues.min();
    if !(smallest > 1e-12 * eig.eigenvalues.max().max(1.0)) {
        return Err(FreeError::input(
            format!(
                "the prior covariance of the estimated parameters is not positive definite (smallest eigenvalue of its correlation matrix {})",
                crate::core::text::num_sig(smallest, 3)
            ),
            "correct the prior's `covariance` (a symmetric matrix with positive eigenvalues), or estimate fewer parameters",
        ));
    }
    let rinv = r.try_inverse().ok_or_else(|| {
        FreeError::input(
            "the prior covariance cannot be inverted",
            "correct the prior's `covariance`",
        )
    })?;
    Ok(DMatrix::from_fn(p, p, |i, j| {
        rinv[(i, j)] / (sd[i] * sd[j])
    }))
}

fn canonical(name: &str) -> String {
    name.parse::<crate::core::terms::Term>()
        .map(|t| t.name())
        .unwrap_or_else(|_| name.to_string())
}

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

/// The samples of the inverse dynamics from the smoothed records: every `stride`-th,
/// the first and last seconds (the smoother's ends) left out.
fn samples_of(smoothed: &[Smoothed], stride: usize) -> Vec<Sample> {
    let mut out = Vec::new();
    for (r, s) in smoothed.iter().enumerate() {
        let n = s.t.len();
        let edge = (n / 50).max(2);
        for k in (edge..n.saturating_sub(edge)).step_by(stride.max(1)) {
            let x = s.state[k];
            out.push(Sample {
                record: r,
                t: s.t[k],
                x: [x[3], x[4], x[5]],
                a: s.rates[k],
                delta: s.delta[k],
                delta_rate: s.delta_rate[k],
            });
        }
    }
    out
}

struct Fit {
    theta: DVector<f64>,
    hessian: DMatrix<f64>,
    residual_sd: [f64; 3],
    effective: [f64; 3],
    iterations: usize,
}

/// Levenberg–Marquardt on the MAP cost over the samples `keep`, from θ.
fn solve(
    pb: &Problem,
    keep: &[usize],
    start: &DVector<f64>,
    max_iterations: usize,
) -> Result<Fit, FreeError> {
    let p = pb.free.len();
    let prior_sd: Vec<f64> = (0..p)
        .map(|i| pb.dist.covariance[(pb.free[i], pb.free[i])].sqrt())
        .collect();
    let steps: Vec<f64> = prior_sd.iter().map(|s| 1e-3 * s).collect();
    let mut theta = start.clone();
    let mut e = pb.residuals(&theta, keep)?;
    let (mut w, mut eff) = weights(&e, keep, &pb.samples);
    let cost = |e: &[f64], th: &DVector<f64>, w: &[f64; 3]| -> f64 {
        let data: f64 = e.iter().enumerate().map(|(i, v)| w[i % 3] * v * v).sum();
        let d = th - &pb.theta0;
        data + (d.transpose() * &pb.prior_precision * &d)[(0, 0)]
    };
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut hessian = pb.prior_precision.clone();
    for outer in 0..3 {
        let mut c0 = cost(&e, &theta, &w);
        for _ in 0..max_iterations {
            iterations += 1;
            let jac = pb.jacobian(&theta, &e, keep, &steps)?;
            let mut jtw = jac.transpose();
            for i in 0..jtw.ncols() {
                jtw.column_mut(i).scale_mut(w[i % 3]);
            }
            let h = &jtw * &jac + &pb.prior_precision;
            let g =
                &jtw * DVector::from_column_slice(&e) + &pb.prior_precision * (&theta - &pb.theta0);
            hessian = h.clone();
            let mut improved = false;
            for _ in 0..12 {
                let mut a = h.clone();
                for i in 0..p {
                    a[(i, i)] *= 1.0 + lambda;
                }
                let Some(step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                    lambda *= 10.0;
                    continue;
                };
                let trial = &theta + &step;
                // A step to a model the simulator refuses (a parameter out of its
                // range) is refused like one that raises the cost.
                let Ok(et) = pb.residuals(&trial, keep) else {
                    lambda *= 10.0;
                    continue;
                };
                let ct = cost(&et, &trial, &w);
                if ct.is_finite() && ct < c0 {
                    let small = (0..p).all(|i| step[i].abs() < 1e-4 * prior_sd[i]);
                    let rel = (c0 - ct) / c0.max(f64::MIN_POSITIVE);
                    theta = trial;
                    e = et;
                    c0 = ct;
                    lambda = (lambda / 3.0).max(1e-9);
                    improved = !(small || rel < 1e-10);
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        // Re-weigh with the residuals at the new θ; stop when the weights settle.
        let (w2, eff2) = weights(&e, keep, &pb.samples);
        let settled = (0..3).all(|c| (w2[c] / w[c] - 1.0).abs() < 0.05);
        w = w2;
        eff = eff2;
        if settled && outer > 0 {
            break;
        }
    }
    // The Hessian at the final weights.
    let jac = pb.jacobian(&theta, &e, keep, &steps)?;
    let mut jtw = jac.transpose();
    for i in 0..jtw.ncols() {
        jtw.column_mut(i).scale_mut(w[i % 3]);
    }
    hessian = &jtw * &jac + &pb.prior_precision + 0.0 * hessian;
    let n = keep.len().max(1) as f64;
    let residual_sd = std::array::from_fn(|c| {
        ((0..keep.len()).map(|i| e[3 * i + c].powi(2)).sum::<f64>() / n).sqrt()
    });
    Ok(Fit {
        theta,
        hessian,
        residual_sd,
        effective: eff,
        iterations,
    })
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
    super::check_particulars(tested, &prior.ship, "the prior")?;
    let widened = with_prior_se(prior, &opts.prior_se)?;
    let prior = &widened;
    let dist = Distribution::of(prior, opts.assume_se, false).map_err(|e| {
        use crate::studies::uncertainty::UncertaintyError as U;
        match e {
            U::NothingToSample => FreeError::input(
                "the prior gives no parameter an se: nothing weighs it against the records",
                "give the prior's parameters their se (an identified file has them), or set `assume_se` in the manifest",
            ),
            U::NotPositiveSemiDefinite { smallest, .. } => FreeError::input(
                format!("the prior covariance is not positive definite (smallest eigenvalue of its correlation matrix {smallest})"),
                "correct the prior's `covariance`",
            ),
            other => FreeError::input(other.to_string(), "check the prior"),
        }
    })?;
    let base = ShipModel::from_file(prior)?;
    let lambda = base.lpp / tested.lpp;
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
    let mut warnings: Vec<String> = records
        .iter()
        .filter_map(|r| super::approach_warning(r, lambda, base.u0, "the prior"))
        .collect();
    let smooth_all = |model: &ShipModel| -> Result<Vec<Smoothed>, FreeError> {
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
    };
    let mut smoothed = smooth_all(&base)?;
    let u0 = base.u0;
    let stride = opts.stride.unwrap_or_else(|| {
        let h = train[0].step().max(1e-9);
        ((0.05 * base.lpp / u0 / h).round() as usize).max(1)
    });
    let samples = samples_of(&smoothed, stride);
    let q = 0.5 * base.rho * u0 * u0 * base.lpp * base.lpp;
    let all = chosen(prior, &dist, opts.estimate.as_deref())?;
    let mut notes = dist.notes.clone();
    let mut pb = Problem {
        dist: &dist,
        free: all.clone(),
        theta0: DVector::zeros(0),
        prior_precision: DMatrix::zeros(0, 0),
        samples,
        records: train.clone(),
        scale: [q, q, q * base.lpp],
        threads: opts.threads,
    };
    let set_free = |pb: &mut Problem, free: Vec<usize>| -> Result<(), FreeError> {
        pb.theta0 = DVector::from_iterator(free.len(), free.iter().map(|&i| dist.mean[i]));
        pb.prior_precision = prior_block(&dist, &free)?;
        pb.free = free;
        Ok(())
    };
    set_free(&mut pb, all.clone())?;
    let keep: Vec<usize> = (0..pb.samples.len()).collect();
    // Which the records inform: one linearisation at the prior.
    if opts.estimate.is_none() {
        let probe = solve(&pb, &keep, &pb.theta0.clone(), 1)?;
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
        set_free(&mut pb, informed)?;
    }
    // The smoother's process model pulls the rates towards it: smooth again with the
    // updated model and fit again (the prior term stays the captive model's), until θ
    // moves by less than a twentieth of its posterior σ.
    let mut fit = solve(&pb, &keep, &pb.theta0.clone(), opts.max_iterations)?;
    let mut passes = 1;
    while passes < MAX_PASSES {
        let current = ShipModel::from_file(&dist.with_values(&pb.values(&fit.theta)))?;
        smoothed = smooth_all(&current)?;
        pb.samples = samples_of(&smoothed, stride);
        let next = solve(&pb, &keep, &fit.theta, opts.max_iterations)?;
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
    let cov = fit.hessian.clone().try_inverse().ok_or_else(|| {
        FreeError::input(
            "the posterior's information matrix is singular",
            "estimate fewer parameters (`estimate`)",
        )
    })?;
    let names: Vec<String> = pb.free.iter().map(|&i| dist.names[i].clone()).collect();
    let (condition, correlated) = conditioning(&cov, &names);
    if condition > 1e6 {
        warnings.push(format!(
            "the update is ill-conditioned (condition number {} of the posterior correlation): some combinations of parameters are not told apart by these records",
            crate::core::text::num_sig(condition, 2)
        ));
    }
    let parameters: Vec<ParameterUpdate> = (0..dist.names.len())
        .map(|i| {
            let prior_se = dist.covariance[(i, i)].sqrt();
            match pb.free.iter().position(|&f| f == i) {
                Some(k) => ParameterUpdate {
                    name: dist.names[i].clone(),
                    prior: dist.mean[i],
                    prior_se,
                    posterior: fit.theta[k],
                    posterior_se: cov[(k, k)].max(0.0).sqrt(),
                    estimated: true,
                },
                None => ParameterUpdate {
                    name: dist.names[i].clone(),
                    prior: dist.mean[i],
                    prior_se,
                    posterior: dist.mean[i],
                    posterior_se: prior_se,
                    estimated: false,
                },
            }
        })
        .collect();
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

/// The prior with the se of `replaced` (name, se), those parameters out of its joint
/// covariances.
fn with_prior_se(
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
        f.covariance = c.restrict(&|n: &str| !names.contains(&canonical(n)));
    }
    if let Some(b) = f.mmg.as_mut() {
        b.covariance = b
            .covariance
            .iter()
            .map(|c| c.without(&names))
            .filter(|c| !c.names.is_empty())
            .collect();
    }
    Ok(f)
}

/// The condition number of the correlation matrix and the pairs beyond ±0.9.
fn conditioning(cov: &DMatrix<f64>, names: &[String]) -> (f64, Vec<(String, String, f64)>) {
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
fn updated_file(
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
        b.covariance = b
            .covariance
            .iter()
            .map(|c| c.without(&names))
            .filter(|c| !c.names.is_empty())
            .collect();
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
            .and_then(|c| c.restrict(&|n: &str| !names.contains(&canonical(n))));
        let mut all_names: Vec<String> =
            derivative_names.iter().map(|&i| names[i].clone()).collect();
        let k = all_names.len();
        let (other_names, other) = kept.map_or((Vec::new(), Vec::new()), |c| (c.names, c.matrix));
        all_names.extend(other_names);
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
        f.covariance = Some(crate::coefficients::Covariance::new(all_names, m));
    }
    f.name = format!("{} (updated from free-running records)", prior.name);
    f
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
            crate::simulate::Measured::from_states(&rec.path, super::record_states(rec))?;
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
