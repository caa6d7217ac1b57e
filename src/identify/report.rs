//! What identification returns: derivatives with their standard errors, the groups,
//! the warnings, and the stage's errors.

use crate::identify::mmg;
use crate::identify::run_fit::RunFit;

use crate::core::fourier::FourierError;
use crate::core::terms::Term;
use crate::ingest::IngestError;
use serde::Serialize;
use std::path::PathBuf;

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
    /// A run whose ω matches the period of its record only with a factor 2π.
    #[error("{} (run `{run}`): {why}; fix: {fix}", file.display())]
    OmegaFactor {
        /// Run.
        run: String,
        /// Its file.
        file: PathBuf,
        /// What the record and ω say.
        why: String,
        /// The ω to give.
        fix: String,
    },
    /// Sway-yaw runs without the pure runs they need.
    #[error("sway-yaw run `{run}` (config `{config}`, U = {} m/s) needs a pure {missing} run of the same configuration and speed, which the campaign lacks{note}; fix: {fix}", crate::core::text::num(*.speed), fix = self.fix_text())]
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
    #[error("sway-yaw runs {} do not separate Trrv from Tvvr (condition number {condition:.3e}): their ratios v̂/r̂ are {}; fix: {fix}", runs.iter().map(|(r, _)| format!("`{r}`")).collect::<Vec<_>>().join(" and "), runs.iter().map(|(r, q)| format!("{q:.6} m/rad ({r})")).collect::<Vec<_>>().join(", "), fix = self.fix_text())]
    SingularSwayYaw {
        /// (run, v̂/r̂) of each run.
        runs: Vec<(String, f64)>,
        /// Condition number (prime system).
        condition: f64,
    },
    /// A derivative (or its standard error) is not a finite number.
    #[error("config `{config}`, U = {} m/s: {names} came out infinite or not a number (runs {runs}); the records' values overflow or an amplitude is too small for the forces; fix: {fix}", crate::core::text::num(*.speed), fix = self.fix_text())]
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
    Options(crate::core::problem::Problem),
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
                self.derivatives.iter().map(|d| d.term.clone()).collect(),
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

/// The regression of one configuration's static runs.
#[derive(Debug, Clone, Serialize)]
pub struct StaticFit {
    /// Configuration.
    pub config: String,
    /// The reference speed U0 of the prime system \[m/s\].
    pub speed: f64,
    /// Derivatives (method `static`), X terms, then Y, then N.
    pub derivatives: Vec<Identified>,
    /// Joint covariance of the nondimensional derivatives, in the order of
    /// `derivatives` (block-diagonal by force: the channels are regressed separately).
    #[serde(skip)]
    pub covariance: Vec<Vec<f64>>,
    /// RMS of the residual per force, nondimensional (½ρU0²L², N: L³).
    pub residual_rms: [f64; 3],
    /// Condition number of each force's (column-equilibrated) regression.
    pub condition: [f64; 3],
    /// The runs.
    pub runs: Vec<String>,
    /// The ranges of Δu′, v′, r′ and δ the runs covered.
    pub validity: crate::coefficients::Validity,
}

impl IdentifyError {
    /// What to do, as data (None: the error has no fix of its own to offer).
    pub fn fix(&self) -> Option<String> {
        match self {
            IdentifyError::Ingest(e) => e.fix(),
            IdentifyError::Fit { .. } => None,
            IdentifyError::OmegaFactor { fix, .. } => Some(fix.clone()),
            IdentifyError::MissingPureRuns { missing, .. } => Some(format!(
                "add (or repair) the {missing} run, or remove the sway-yaw runs"
            )),
            IdentifyError::SingularSwayYaw { .. } => Some(
                "run the second combined test with a different ratio v̂/r̂ (Tab. 6.1 uses v' = −0.35 and −0.2 at r' = 0.3)".into(),
            ),
            IdentifyError::NonFinite { .. } => {
                Some("check the units and amplitudes of those runs".into())
            }
            IdentifyError::Mmg(e) => Some(e.fix.clone()),
            IdentifyError::Options(p) => p.fix.clone(),
        }
    }

    /// The fix of a variant that always has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for IdentifyError {
    fn kind(&self) -> &'static str {
        "identify"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        use crate::core::problem::Facts;
        let run = |r: &str| Some(r.to_string());
        let f = match self {
            IdentifyError::Ingest(e) => crate::core::problem::Explain::facts(e),
            IdentifyError::Fit { run: r, file, .. }
            | IdentifyError::OmegaFactor { run: r, file, .. } => Facts {
                run: run(r),
                ..Facts::file(file)
            },
            IdentifyError::MissingPureRuns { run: r, .. } => Facts {
                run: run(r),
                ..Facts::default()
            },
            IdentifyError::SingularSwayYaw { .. }
            | IdentifyError::NonFinite { .. }
            | IdentifyError::Mmg(_)
            | IdentifyError::Options(_) => Facts::default(),
        };
        f.with_fix(self.fix().as_deref())
    }
}
