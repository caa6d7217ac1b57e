//! Identification of hydrodynamic derivatives from fitted records (thesis Sec. 5.5.2,
//! Tab. 5.5, Eq. 5.20–5.29 with the corrections of `shared/seed/ERRATA.md`).
//!
//! For a pure test of variable x ∈ {Δu, v, r} with amplitude x̂ (x = x̂ cos θ,
//! ẋ = −x̂ω sin θ) the expansion `T0 + Tx x + Txx x² + Txxx x³ + Tẋ ẋ + Tẋx ẋx + Tẋxx ẋx²`
//! has the harmonics (Eq. 5.21, 5.22)
//!
//! ```text
//! A0 = T0 + ½x̂² Txx          A1 = x̂ Tx + ¾x̂³ Txxx       B1 = −x̂ω Tẋ − ¼x̂³ω Tẋxx
//! A2 = ½x̂² Txx               B2 = −½x̂²ω Tẋx
//! A3 = ¼x̂³ Txxx              B3 = −¼x̂³ω Tẋxx
//! ```
//!
//! and one run gives the 7 unknowns exactly (Tab. 5.5). Several runs of one test at one
//! speed (different amplitudes) stack their equations and are solved by least squares:
//! the multiple-run method (Eq. 5.23–5.25) in matrix form.
//!
//! A combined sway-yaw run (v = v̂ cos θ, r = r̂ cos θ) has the pure-sway and pure-yaw
//! model of the same speed and configuration (all v-only and r-only terms, without T0)
//! subtracted along its motion; the remainder `T0 + Trv rv + Trrv r²v + Tvvr v²r` has
//! `A0 = T0 + ½r̂v̂ Trv`, `A1 = ¾S`, `A2 = ½r̂v̂ Trv`, `A3 = ¼S` with
//! `S = r̂²v̂ Trrv + v̂²r̂ Tvvr`. T0 and Trv come from the first run (Tab. 5.5), Trrv and
//! Tvvr from the A3 equations of all runs (Eq. 5.29; exact for two runs, least squares
//! for more). Equal v̂/r̂ make that system singular.
//!
//! Everything above is linear in the harmonics, so the standard error of every
//! derivative follows from the least-squares covariance of the harmonics (white
//! residuals) through the Jacobian of the solve.

use crate::core::fourier::{Convergence, FourierError, LsFit};
use crate::core::terms::{Force, Term};
use crate::ingest::{IngestError, RunSpec};
use serde::Serialize;
use std::path::PathBuf;

mod campaign;
mod checks;
mod fit;
/// The Fourier stage's series and fits (they live in [`crate::core::fourier`], shared
/// with ingest's measured motion).
pub use crate::core::fourier;
mod groups;
pub mod mmg;
mod output;
pub mod polynomial;
mod speeds;
mod srm;
mod statics;
pub mod synth;

pub use campaign::{bootstrap_fits, identify_campaign, identify_campaign_with, identify_fitted};
pub use checks::{record_nrms, INCONSISTENT_NOISE, INCONSISTENT_SIGNAL};
pub use fit::fit_run;
pub use srm::{solve_pure, solve_sway_yaw, srm_matrix, SwayYawSolution};
pub use statics::{static_terms, StaticFit};

/// Harmonics used by the method: `[A0, A1, B1, A2, B2, A3, B3]`.
pub const NH: usize = 7;

/// Thresholds of the physics warnings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Largest change of a harmonic between the last two periods, relative to the RMS of
    /// the channel over the last period, before the run is called unconverged.
    pub convergence: f64,
    /// Largest fit residual RMS relative to the channel's RMS.
    pub residual: f64,
    /// ITTC range of ω' = ωL/U outside which memory effects matter.
    pub omega_prime: (f64, f64),
    /// Condition number of the sway-yaw system above which a warning is given.
    pub condition_warn: f64,
    /// Condition number above which the sway-yaw system is an error.
    pub condition_error: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            convergence: 0.01,
            residual: 0.05,
            omega_prime: (0.25, 4.0),
            condition_warn: 100.0,
            condition_error: 1e6,
        }
    }
}

/// Options of an identification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IdentifyOptions {
    /// Fourier order (3 to 8; the method uses harmonics 0–3).
    pub order: usize,
    /// Overrides every run's `periods` when set.
    pub periods: Option<usize>,
    /// Warning thresholds.
    pub thresholds: Thresholds,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            order: 3,
            periods: None,
            thresholds: Thresholds::default(),
        }
    }
}

/// How a derivative was identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The single-run method (Tab. 5.5).
    Srm,
    /// The multiple-run method (Eq. 5.23–5.25).
    Mrm,
    /// The fit across speeds (Sec. 5.5.2).
    Speeds,
    /// The regression of static captive tests.
    Static,
}

impl Method {
    /// The name written in coefficient files (`srm`, `mrm`, `speeds`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Srm => "srm",
            Method::Mrm => "mrm",
            Method::Speeds => "speeds",
            Method::Static => "static",
        }
    }
}

/// What a warning is about (its `kind` in files and on stderr).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WarningKind {
    /// A harmonic changes between the last two periods (Fig. 6.4).
    Unconverged,
    /// Fewer than two whole periods: convergence cannot be checked.
    TooFewPeriods,
    /// ω′ outside the ITTC range.
    OmegaPrime,
    /// The Fourier fit leaves a large residual.
    Residual,
    /// The sway-yaw system is ill-conditioned.
    IllConditioned,
    /// Some derivatives cannot be identified from the runs given.
    Incomplete,
    /// Something noticed while reading the record (a restart).
    Record,
    /// A run contradicts its group's model.
    Inconsistent,
    /// A damping derivative of the wrong sign, or runs disagreeing in sign.
    Sign,
    /// A channel holds no measured force.
    ConstantChannel,
    /// The measured motion differs from the manifest's, or is not harmonic.
    Motion,
}

impl WarningKind {
    /// Every kind, in declaration order.
    pub const ALL: [WarningKind; 11] = [
        WarningKind::Unconverged,
        WarningKind::TooFewPeriods,
        WarningKind::OmegaPrime,
        WarningKind::Residual,
        WarningKind::IllConditioned,
        WarningKind::Incomplete,
        WarningKind::Record,
        WarningKind::Inconsistent,
        WarningKind::Sign,
        WarningKind::ConstantChannel,
        WarningKind::Motion,
    ];

    /// The name written in files and on stderr (`omega-prime`).
    pub fn name(self) -> &'static str {
        match self {
            WarningKind::Unconverged => "unconverged",
            WarningKind::TooFewPeriods => "too-few-periods",
            WarningKind::OmegaPrime => "omega-prime",
            WarningKind::Residual => "residual",
            WarningKind::IllConditioned => "ill-conditioned",
            WarningKind::Incomplete => "incomplete",
            WarningKind::Record => "record",
            WarningKind::Inconsistent => "inconsistent",
            WarningKind::Sign => "sign",
            WarningKind::ConstantChannel => "constant-channel",
            WarningKind::Motion => "motion",
        }
    }
}

impl std::fmt::Display for WarningKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A physics or data warning returned with the results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// Run concerned, if one.
    pub run: Option<String>,
    /// What it is about.
    pub kind: WarningKind,
    /// What it means and what to do.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.run {
            Some(r) => write!(f, "warning [{}] run `{r}`: {}", self.kind, self.message),
            None => write!(f, "warning [{}]: {}", self.kind, self.message),
        }
    }
}

/// Identification errors.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// Reading failed.
    #[error(transparent)]
    Ingest(#[from] IngestError),
    /// A channel could not be fitted.
    #[error("{file} (run `{run}`), channel {channel}: {source}")]
    Fit {
        /// Run.
        run: String,
        /// Its file.
        file: PathBuf,
        /// X, Y or N.
        channel: char,
        /// Cause.
        source: FourierError,
    },
    /// Sway-yaw runs without the pure runs they need.
    #[error("sway-yaw run `{run}` (config `{config}`, U = {speed} m/s) needs a pure {missing} run of the same configuration and speed, which the campaign lacks{note}; fix: add (or repair) the {missing} run, or remove the sway-yaw runs")]
    MissingPureRuns {
        /// The sway-yaw run.
        run: String,
        /// Config.
        config: String,
        /// Speed.
        speed: f64,
        /// `sway`, `yaw` or `sway and yaw`.
        missing: String,
        /// Runs of the campaign that failed, if any.
        note: String,
    },
    /// Sway-yaw system singular or ill-conditioned.
    #[error("sway-yaw runs {} do not separate Trrv from Tvvr (condition number {condition:.3e}): their ratios v̂/r̂ are {}; fix: run the second combined test with a different ratio v̂/r̂ (Tab. 6.1 uses v' = −0.35 and −0.2 at r' = 0.3)", runs.iter().map(|(r, _)| format!("`{r}`")).collect::<Vec<_>>().join(" and "), runs.iter().map(|(r, q)| format!("{q:.6} m/rad ({r})")).collect::<Vec<_>>().join(", "))]
    SingularSwayYaw {
        /// (run, v̂/r̂) of each run.
        runs: Vec<(String, f64)>,
        /// Condition number (prime system).
        condition: f64,
    },
    /// A derivative (or its standard error) is not a finite number.
    #[error("config `{config}`, U = {speed} m/s: {names} came out infinite or not a number (runs {runs}); the records' values overflow or an amplitude is too small for the forces; fix: check the units and amplitudes of those runs")]
    NonFinite {
        /// Configuration.
        config: String,
        /// Speed \[m/s\].
        speed: f64,
        /// Its runs.
        runs: String,
        /// The derivatives concerned.
        names: String,
    },
    /// The MMG identification failed.
    #[error(transparent)]
    Mmg(#[from] mmg::MmgIdentifyError),
    /// Bad option.
    #[error("{0}")]
    Options(String),
}

/// Per-run results of the Fourier stage.
#[derive(Debug, Clone)]
pub struct RunFit {
    /// The run.
    pub spec: RunSpec,
    /// Fits of X, Y, N over the analysed window.
    pub fits: [LsFit; 3],
    /// Convergence checks of X, Y, N (None: fewer than two periods recorded).
    pub convergence: [Option<Convergence>; 3],
    /// Window sample times.
    pub window_time: Vec<f64>,
    /// The record's X, Y, N over the window (for the reconstruction check).
    pub window_values: [Vec<f64>; 3],
    /// The motion the run's channels measured, when it logs them; `spec.motion` is
    /// this motion when `motion_source` is measured.
    pub measured: Option<crate::ingest::tank::MeasuredMotion>,
}

/// A run's analysed window as columns, SI (N, N m): the record, its Fourier regression
/// and the identified model evaluated along the run's motion, per force X, Y, N
/// (Fig. 6.17 before the nondimensionalization).
#[derive(Debug, Clone, PartialEq)]
pub struct FitColumns {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The record's X, Y, N.
    pub record: [Vec<f64>; 3],
    /// The Fourier series fitted to X, Y, N.
    pub regression: [Vec<f64>; 3],
    /// The identified model's X, Y, N along the motion.
    pub model: [Vec<f64>; 3],
}

impl RunFit {
    /// The analysed window's record, regression and `model` (e.g.
    /// [`IdentifyReport::model_of_run`]) as columns.
    pub fn columns(&self, model: &crate::coefficients::Model) -> FitColumns {
        let t = &self.window_time;
        let m = &self.spec.motion;
        let per = |f: &dyn Fn(usize) -> Vec<f64>| [f(0), f(1), f(2)];
        FitColumns {
            time: t.clone(),
            record: self.window_values.clone(),
            regression: per(&|i| t.iter().map(|&ti| self.fits[i].series.eval(ti)).collect()),
            model: per(&|i| {
                let f = Force::ALL[i];
                t.iter().map(|&ti| model.force(f, &m.state(ti))).collect()
            }),
        }
    }

    /// `[A0, A1, B1, A2, B2, A3, B3]` of a channel.
    pub fn harmonics(&self, f: Force) -> [f64; NH] {
        let v = self.fits[f.index()].series.to_vector();
        let mut h = [0.0; NH];
        h.copy_from_slice(&v[..NH]);
        h
    }
}

/// One identified derivative.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identified {
    /// The term.
    pub term: Term,
    /// SI value.
    pub si: f64,
    /// Nondimensional value.
    pub nd: f64,
    /// Standard error of `nd` (white residuals).
    pub se: f64,
    /// Run ids it came from, `+`-joined.
    pub from: String,
    /// `srm`, `mrm` or `speeds`.
    pub method: Method,
    /// Sample standard deviation of the single-run values where the multiple-run
    /// method combined several runs (nondimensional).
    pub spread: Option<f64>,
}

/// Results of one configuration at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct GroupResult {
    /// Configuration.
    pub config: String,
    /// Speed U \[m/s\].
    pub speed: f64,
    /// Derivatives in Tab. 6.2 row order.
    pub derivatives: Vec<Identified>,
    /// Which run's T0 is shown.
    pub t0_source: String,
    /// T0 (nondimensional X0', Y0', N0') of every run.
    pub t0_by_run: Vec<(String, [f64; 3])>,
    /// Trv (nondimensional X, Y, N) of every sway-yaw run.
    pub trv_by_run: Vec<(String, [f64; 3])>,
    /// The runs of the group, in manifest order.
    pub runs: Vec<String>,
    /// Single-run solutions of the runs that the multiple-run method combined.
    pub srm_by_run: Vec<SrmRun>,
    /// The joint covariance of the nondimensional derivatives, in the order of
    /// `derivatives` (its diagonal is their `se`²): the harmonics' covariance through
    /// the solve's Jacobian, across runs and through the sway-yaw subtraction and the
    /// speed fits. Written to coefficient files as spec §3 `covariance`.
    #[serde(skip)]
    pub covariance: Vec<Vec<f64>>,
}

impl GroupResult {
    /// The group's derivatives as a model (SI values at the group's speed): what the
    /// reconstruction and the fit plots evaluate along a run.
    pub fn model(&self) -> crate::coefficients::Model {
        let mut model = crate::coefficients::Model::default();
        for d in &self.derivatives {
            model.add(d.term.clone(), d.si);
        }
        model
    }

    /// The spec §3 `covariance` block of the group's derivatives (None when the
    /// propagation gave no matrix of the derivatives' size or a value that is not finite).
    pub fn covariance_block(&self) -> Option<crate::coefficients::Covariance> {
        let n = self.derivatives.len();
        let ok = self.covariance.len() == n
            && self
                .covariance
                .iter()
                .all(|r| r.len() == n && r.iter().all(|x| x.is_finite()));
        ok.then(|| {
            crate::coefficients::Covariance::new(
                self.derivatives.iter().map(|d| d.term.name()).collect(),
                self.covariance.clone(),
            )
        })
    }
}

/// One run's own single-run solution inside a multiple-run group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SrmRun {
    /// Run id.
    pub run: String,
    /// Its amplitude (û, v̂ or r̂, SI).
    pub amplitude: f64,
    /// (name, nondimensional value) of each derivative.
    pub values: Vec<(String, f64)>,
}

/// Everything an identification returns.
#[derive(Debug, Clone)]
pub struct IdentifyReport {
    /// Per config and speed, configs in order of appearance, speeds ascending.
    pub groups: Vec<GroupResult>,
    /// Fits of every run.
    pub runs: Vec<RunFit>,
    /// Warnings.
    pub warnings: Vec<Warning>,
    /// Reconstruction check of every identified run.
    pub reconstruction: Vec<Reconstruction>,
    /// The regression of each configuration's static runs.
    pub statics: Vec<StaticFit>,
    /// The MMG model of each configuration whose static table carries `mmg`.
    pub mmg: Vec<mmg::MmgFit>,
}

/// The reconstruction check of Fig. 6.17: the identified model of the run's
/// configuration and speed, evaluated along the run's motion over the analysed window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reconstruction {
    /// Run id.
    pub run: String,
    /// RMS of record − model over the window, relative to the record's range there,
    /// for X, Y, N.
    pub nrms: [f64; 3],
    /// The same with the window means of record and model removed (the shape only, as
    /// Fig. 6.18): what the consistency check judges, so that a run's own zero offset
    /// does not count against it.
    pub nrms_shape: [f64; 3],
}

/// Everything an identification returns, bad runs included: the groups that the good
/// runs determine are identified, each failed run or group is an error.
#[derive(Debug)]
pub struct IdentifyOutcome {
    /// What could be identified.
    pub report: IdentifyReport,
    /// What failed (run errors, then group errors).
    pub errors: Vec<IdentifyError>,
}
