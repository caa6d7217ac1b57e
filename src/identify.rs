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

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::coefficients::{CoefficientFile, Derivative, Model, FORMAT};
use crate::fourier::{self, Convergence, FourierError, LsFit};
use crate::ingest::{self, Campaign, IngestError, Record, RunSpec};
use crate::motion::{Motion, TestKind};
use crate::terms::{Force, Term, Var};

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

/// A physics or data warning returned with the results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// Run concerned, if one.
    pub run: Option<String>,
    /// Short kind: `unconverged`, `too-few-periods`, `omega-prime`, `residual`,
    /// `ill-conditioned`, `incomplete`, `record`.
    pub kind: &'static str,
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
}

impl RunFit {
    /// `[A0, A1, B1, A2, B2, A3, B3]` of a channel.
    pub fn harmonics(&self, f: Force) -> [f64; NH] {
        let v = self.fits[f.index()].series.to_vector();
        let mut h = [0.0; NH];
        h.copy_from_slice(&v[..NH]);
        h
    }
}

/// Fits one record.
pub fn fit_run(
    spec: &RunSpec,
    rec: &Record,
    opts: &IdentifyOptions,
) -> Result<RunFit, IdentifyError> {
    let periods = opts.periods.unwrap_or(spec.periods);
    let m = &spec.motion;
    let fit_err = |channel: char, source: FourierError| IdentifyError::Fit {
        run: spec.id.clone(),
        file: spec.file.clone(),
        channel,
        source,
    };
    let w = fourier::window(&rec.time, m.omega, periods).map_err(|e| fit_err('t', e))?;
    let t = &rec.time[w.clone()];
    // One basis over the window and the two periods the convergence check compares.
    let two = fourier::window(&rec.time, m.omega, 2).ok();
    let span = match &two {
        Some(two) if two.start < w.start => two.start..w.end,
        _ => w.clone(),
    };
    let basis = fourier::Basis::new(&rec.time[span.clone()], m.omega, m.phase_time, opts.order)
        .map_err(|e| fit_err('t', e))?;
    let local = |r: &std::ops::Range<usize>| r.start - span.start..r.end - span.start;
    let last = fourier::window(&rec.time, m.omega, 1).ok();
    let fits = basis
        .fit_channels(
            local(&w),
            &[&rec.x[w.clone()], &rec.y[w.clone()], &rec.n[w.clone()]],
            m.omega,
            m.phase_time,
        )
        .map_err(|e| fit_err('t', e))?;
    let mut conv = Vec::with_capacity(3);
    for f in Force::ALL {
        let y = rec.channel(f);
        conv.push(match (&two, &last) {
            (Some(two), Some(last)) => basis.convergence(
                local(last),
                local(&(two.start..last.start)),
                &y[last.clone()],
                &y[two.start..last.start],
            ),
            _ => None,
        });
    }
    let fits: [LsFit; 3] = fits.try_into().expect("three channels");
    let convergence: [Option<Convergence>; 3] = conv.try_into().expect("three channels");
    Ok(RunFit {
        spec: spec.clone(),
        fits,
        convergence,
        window_time: t.to_vec(),
        window_values: [
            rec.x[w.clone()].to_vec(),
            rec.y[w.clone()].to_vec(),
            rec.n[w.clone()].to_vec(),
        ],
    })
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
    pub method: &'static str,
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
}

/// The pure-test unknowns for variable x: `[T0, Tx, Txdot, Txx, Txdotx, Txxx, Txdotxx]`.
fn pure_terms(force: Force, x: Var, xdot: Var) -> [Term; 7] {
    [
        Term::constant(force),
        Term::of(force, &[x]),
        Term::of(force, &[xdot]),
        Term::of(force, &[x, x]),
        Term::of(force, &[xdot, x]),
        Term::of(force, &[x, x, x]),
        Term::of(force, &[xdot, x, x]),
    ]
}

fn test_vars(kind: TestKind) -> (Var, Var) {
    match kind {
        TestKind::Surge => (Var::U, Var::Udot),
        TestKind::Sway => (Var::V, Var::Vdot),
        TestKind::Yaw => (Var::R, Var::Rdot),
        TestKind::SwayYaw => unreachable!("combined runs have no single variable"),
    }
}

fn amplitude(m: &Motion) -> f64 {
    match m.kind {
        TestKind::Surge => m.u_amp,
        TestKind::Sway => m.v_amp,
        TestKind::Yaw => m.r_amp,
        TestKind::SwayYaw => f64::NAN,
    }
}

/// The 7×7 matrix of Eq. 5.22 for amplitude `a` and frequency `w`.
pub fn srm_matrix(a: f64, w: f64) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(NH, 7);
    m[(0, 0)] = 1.0;
    m[(0, 3)] = 0.5 * a * a;
    m[(1, 1)] = a;
    m[(1, 5)] = 0.75 * a.powi(3);
    m[(2, 2)] = -a * w;
    m[(2, 6)] = -0.25 * w * a.powi(3);
    m[(3, 3)] = 0.5 * a * a;
    m[(4, 4)] = -0.5 * w * a * a;
    m[(5, 5)] = 0.25 * a.powi(3);
    m[(6, 6)] = -0.25 * w * a.powi(3);
    m
}

/// Least squares with column equilibration (the columns differ by orders of magnitude).
fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, f64) {
    let norms: Vec<f64> = (0..a.ncols())
        .map(|j| a.column(j).norm().max(f64::MIN_POSITIVE))
        .collect();
    let mut s = a.clone();
    for (j, n) in norms.iter().enumerate() {
        s.column_mut(j).scale_mut(1.0 / n);
    }
    let svd = s.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let x = svd.solve(b, 1e-14 * smax).expect("u and v computed");
    let x = DVector::from_iterator(x.len(), x.iter().zip(&norms).map(|(v, n)| v / n));
    (
        x,
        if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
    )
}

/// The structure of one (config, speed) group: which runs feed which solve.
struct Group<'a> {
    config: String,
    speed: f64,
    pure: Vec<(TestKind, Vec<&'a RunFit>)>,
    sway_yaw: Vec<&'a RunFit>,
    /// Harmonics of the v-only and r-only monomials along each sway-yaw run.
    tk_basis: Vec<Vec<(Term, [f64; NH])>>,
}

/// Flat harmonic inputs of a group: run-major, channel, harmonic.
fn group_runs<'a>(g: &Group<'a>) -> Vec<&'a RunFit> {
    let mut v: Vec<&RunFit> = g.pure.iter().flat_map(|(_, r)| r.iter().copied()).collect();
    v.extend(g.sway_yaw.iter().copied());
    v
}

struct Solved {
    values: Vec<(Term, f64, String, &'static str)>,
    t0_by_run: Vec<(String, [f64; 3])>,
    trv_by_run: Vec<(String, [f64; 3])>,
    t0_source: String,
}

/// Solves the stacked Eq. 5.22 systems of one pure test: `runs` holds (amplitude x̂,
/// ω, `[A0, A1, B1, A2, B2, A3, B3]`) of each run of one channel. Returns
/// `[T0, Tx, Tẋ, Txx, Tẋx, Txxx, Tẋxx]`: exactly Tab. 5.5 for one run, the
/// least-squares multiple-run solution for several.
pub fn solve_pure(runs: &[(f64, f64, [f64; NH])]) -> [f64; 7] {
    let mut a = DMatrix::zeros(NH * runs.len(), 7);
    let mut b = DVector::zeros(NH * runs.len());
    for (i, (amp, w, h)) in runs.iter().enumerate() {
        a.view_mut((NH * i, 0), (NH, 7))
            .copy_from(&srm_matrix(*amp, *w));
        for k in 0..NH {
            b[NH * i + k] = h[k];
        }
    }
    let (sol, _) = lstsq(&a, &b);
    let mut out = [0.0; 7];
    out.copy_from_slice(sol.as_slice());
    out
}

/// The combined sway-yaw solution of one channel (Eq. 5.27–5.29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwayYawSolution {
    /// T0 of the first run: A0(1) − A2(1).
    pub t0: f64,
    /// Trv: 2 A2(1)/(r̂1 v̂1) of the first run for one or two runs (Tab. 5.5), the least
    /// squares over every run's A2 for more.
    pub trv: f64,
    /// Trrv and Tvvr from the A3 equations of all runs (None with one run).
    pub trrv_tvvr: Option<(f64, f64)>,
}

/// Solves Eq. 5.29 for one channel. `runs` holds (v̂, r̂, harmonics of the remainder
/// T − T_k) of each combined run, the first being run (1) of Tab. 5.5.
pub fn solve_sway_yaw(runs: &[(f64, f64, [f64; NH])]) -> SwayYawSolution {
    let (v1, r1, h1) = runs[0];
    let n = runs.len();
    // Two runs: Eq. 5.29 exactly (A3 rows). More: the multiple-run least squares over
    // the A1 and A3 rows of every run, which both carry r̂²v̂ Trrv + v̂²r̂ Tvvr.
    let trrv_tvvr = (n >= 2).then(|| {
        let rows: Vec<(f64, usize)> = if n == 2 {
            vec![(0.25, 5)]
        } else {
            vec![(0.75, 1), (0.25, 5)]
        };
        let mut a = DMatrix::zeros(n * rows.len(), 2);
        let mut b = DVector::zeros(n * rows.len());
        for (i, (v, r, h)) in runs.iter().enumerate() {
            for (j, &(c, k)) in rows.iter().enumerate() {
                let row = i * rows.len() + j;
                a[(row, 0)] = c * r * r * v;
                a[(row, 1)] = c * v * v * r;
                b[row] = h[k];
            }
        }
        let (sol, _) = lstsq(&a, &b);
        (sol[0], sol[1])
    });
    let trv = if n > 2 {
        let (num, den) = runs.iter().fold((0.0, 0.0), |(p, q), (v, r, h)| {
            let c = 0.5 * r * v;
            (p + c * h[3], q + c * c)
        });
        num / den
    } else {
        2.0 * h1[3] / (r1 * v1)
    };
    SwayYawSolution {
        t0: h1[0] - h1[3],
        trv,
        trrv_tvvr,
    }
}

/// Sets channel `f` of `id`'s entry in a by-run list.
fn set_by_run(list: &mut Vec<(String, [f64; 3])>, id: &str, f: Force, value: f64) {
    match list.iter_mut().find(|(i, _)| i == id) {
        Some((_, v)) => v[f.index()] = value,
        None => {
            let mut v = [0.0; 3];
            v[f.index()] = value;
            list.push((id.to_string(), v));
        }
    }
}

fn joined_ids(rs: &[&RunFit]) -> String {
    rs.iter()
        .map(|r| r.spec.id.as_str())
        .collect::<Vec<_>>()
        .join("+")
}

/// Solves a group for harmonics `h[run][channel]` (runs in [`group_runs`] order).
fn solve_group(g: &Group, h: &[[[f64; NH]; 3]]) -> Solved {
    let runs = group_runs(g);
    let harm = |rf: &RunFit, f: Force| {
        let i = runs
            .iter()
            .position(|r| std::ptr::eq(*r, rf))
            .expect("run in group");
        h[i][f.index()]
    };
    let mut values: Vec<(Term, f64, String, &'static str)> = Vec::new();
    let mut t0_by_run = Vec::new();
    let mut trv_by_run = Vec::new();
    // The pure-sway and pure-yaw model T_k that the combined runs subtract.
    let mut pure_model = Model::default();
    for (kind, rs) in &g.pure {
        let (x, xdot) = test_vars(*kind);
        let from = joined_ids(rs);
        let method = if rs.len() > 1 { "mrm" } else { "srm" };
        for force in Force::ALL {
            let input: Vec<(f64, f64, [f64; NH])> = rs
                .iter()
                .map(|r| {
                    (
                        amplitude(&r.spec.motion),
                        r.spec.motion.omega,
                        harm(r, force),
                    )
                })
                .collect();
            for (r, (_, _, hr)) in rs.iter().zip(&input) {
                // Each run's own T0 = A0 − A2 (Tab. 5.5), kept for the diagnostics.
                set_by_run(&mut t0_by_run, &r.spec.id, force, hr[0] - hr[3]);
            }
            let sol = solve_pure(&input);
            for (term, value) in pure_terms(force, x, xdot).into_iter().zip(sol).skip(1) {
                if *kind != TestKind::Surge {
                    pure_model.add(term.clone(), value);
                }
                values.push((term, value, from.clone(), method));
            }
        }
    }
    // T0 shown: the first sway-yaw run's (as Tab. 6.3), else the first pure run's.
    let mut t0_source = g
        .pure
        .first()
        .map(|(_, rs)| rs[0].spec.id.clone())
        .unwrap_or_default();
    let mut t0 = t0_by_run
        .iter()
        .find(|(i, _)| *i == t0_source)
        .map(|(_, v)| *v)
        .unwrap_or_default();
    if let Some(first) = g.sway_yaw.first() {
        let from_all = joined_ids(&g.sway_yaw);
        let method = if g.sway_yaw.len() > 2 { "mrm" } else { "srm" };
        for force in Force::ALL {
            let remainders: Vec<(f64, f64, [f64; NH])> = g
                .sway_yaw
                .iter()
                .zip(&g.tk_basis)
                .map(|(r, basis)| {
                    let mut rem = harm(r, force);
                    for (term, bh) in basis {
                        let d = pure_model.get(&term.with_force(force));
                        for k in 0..NH {
                            rem[k] -= d * bh[k];
                        }
                    }
                    (r.spec.motion.v_amp, r.spec.motion.r_amp, rem)
                })
                .collect();
            for (i, r) in g.sway_yaw.iter().enumerate() {
                let own = solve_sway_yaw(&remainders[i..=i]);
                set_by_run(&mut t0_by_run, &r.spec.id, force, own.t0);
                set_by_run(&mut trv_by_run, &r.spec.id, force, own.trv);
            }
            let sol = solve_sway_yaw(&remainders);
            t0[force.index()] = sol.t0;
            let trv_from = if g.sway_yaw.len() > 2 {
                from_all.clone()
            } else {
                first.spec.id.clone()
            };
            values.push((
                Term::of(force, &[Var::R, Var::V]),
                sol.trv,
                trv_from,
                method,
            ));
            if let Some((trrv, tvvr)) = sol.trrv_tvvr {
                values.push((
                    Term::of(force, &[Var::R, Var::R, Var::V]),
                    trrv,
                    from_all.clone(),
                    method,
                ));
                values.push((
                    Term::of(force, &[Var::V, Var::V, Var::R]),
                    tvvr,
                    from_all.clone(),
                    method,
                ));
            }
        }
        t0_source = first.spec.id.clone();
    }
    for force in Force::ALL {
        values.push((
            Term::constant(force),
            t0[force.index()],
            t0_source.clone(),
            "srm",
        ));
    }
    Solved {
        values,
        t0_by_run,
        trv_by_run,
        t0_source,
    }
}

/// Harmonics of a pure-test monomial (degree ≤ 3 in v, r and their rates) along a
/// combined motion. Such a monomial is a trigonometric polynomial of degree ≤ 3, which
/// the least-squares fit of order ≥ 3 on the record's samples reproduces exactly, so a
/// 64-point projection over one period gives the same harmonics as fitting the monomial
/// on the record's samples.
fn monomial_harmonics(term: &Term, motion: &Motion) -> [f64; NH] {
    let n = 64;
    let mut h = [0.0; NH];
    for i in 0..n {
        let th = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        let t = motion.phase_time + th / motion.omega;
        let y = term.monomial(&motion.state(t));
        h[0] += y / n as f64;
        for k in 1..=3 {
            let (s, c) = (k as f64 * th).sin_cos();
            h[2 * k - 1] += 2.0 / n as f64 * y * c;
            h[2 * k] += 2.0 / n as f64 * y * s;
        }
    }
    h
}

fn same_speed(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Builds groups, checks that sway-yaw runs have their pure runs.
fn build_groups<'a>(
    fits: &'a [RunFit],
    failed: &[String],
    errors: &mut Vec<IdentifyError>,
) -> Vec<Group<'a>> {
    let mut keys: Vec<(String, f64)> = Vec::new();
    for f in fits {
        let k = (f.spec.config.clone(), f.spec.motion.speed);
        if !keys.iter().any(|(c, s)| *c == k.0 && same_speed(*s, k.1)) {
            keys.push(k);
        }
    }
    // Configs in order of appearance, speeds ascending within each.
    let order: Vec<String> = {
        let mut o: Vec<String> = Vec::new();
        for (c, _) in &keys {
            if !o.contains(c) {
                o.push(c.clone());
            }
        }
        o
    };
    keys.sort_by(|a, b| {
        let ia = order.iter().position(|c| *c == a.0);
        let ib = order.iter().position(|c| *c == b.0);
        ia.cmp(&ib).then(a.1.total_cmp(&b.1))
    });
    let mut groups = Vec::new();
    for (config, speed) in keys {
        let members: Vec<&RunFit> = fits
            .iter()
            .filter(|f| f.spec.config == config && same_speed(f.spec.motion.speed, speed))
            .collect();
        let mut pure = Vec::new();
        for kind in [TestKind::Surge, TestKind::Sway, TestKind::Yaw] {
            let rs: Vec<&RunFit> = members
                .iter()
                .copied()
                .filter(|f| f.spec.motion.kind == kind)
                .collect();
            if !rs.is_empty() {
                pure.push((kind, rs));
            }
        }
        let mut sway_yaw: Vec<&RunFit> = members
            .iter()
            .copied()
            .filter(|f| f.spec.motion.kind == TestKind::SwayYaw)
            .collect();
        if let Some(first) = sway_yaw.first() {
            let has = |k: TestKind| pure.iter().any(|(kk, _)| *kk == k);
            let missing = match (has(TestKind::Sway), has(TestKind::Yaw)) {
                (true, true) => None,
                (false, true) => Some("sway"),
                (true, false) => Some("yaw"),
                (false, false) => Some("sway and yaw"),
            };
            if let Some(missing) = missing {
                let note = if failed.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (failed above: {})",
                        failed
                            .iter()
                            .map(|f| format!("`{f}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                errors.push(IdentifyError::MissingPureRuns {
                    run: first.spec.id.clone(),
                    config: config.clone(),
                    speed,
                    missing: missing.into(),
                    note,
                });
                // The pure tests are still identified; the combined ones cannot be.
                sway_yaw.clear();
            }
        }
        let mut tk_basis = Vec::new();
        for r in &sway_yaw {
            let mut basis = Vec::new();
            for (x, xdot) in [(Var::V, Var::Vdot), (Var::R, Var::Rdot)] {
                for term in pure_terms(Force::X, x, xdot).iter().skip(1) {
                    basis.push((term.clone(), monomial_harmonics(term, &r.spec.motion)));
                }
            }
            tk_basis.push(basis);
        }
        groups.push(Group {
            config,
            speed,
            pure,
            sway_yaw,
            tk_basis,
        });
    }
    groups
}

fn row_order(term: &Term) -> (usize, usize) {
    let monos = crate::terms::table_6_2_monomials();
    let row = monos
        .iter()
        .position(|m| term.with_force(Force::X) == format!("X{m}").parse::<Term>().expect("parses"))
        .unwrap_or(usize::MAX);
    (row, term.force().index())
}

fn identify_group(
    g: &Group,
    lpp: f64,
    rho: f64,
    thresholds: &Thresholds,
    warnings: &mut Vec<Warning>,
) -> Result<GroupResult, IdentifyError> {
    let runs = group_runs(g);
    // Sway-yaw conditioning, in the prime system.
    if g.sway_yaw.len() >= 2 {
        let n = g.sway_yaw.len();
        let mut a = DMatrix::zeros(n, 2);
        for (i, r) in g.sway_yaw.iter().enumerate() {
            let m = &r.spec.motion;
            let (v, rr) = (m.v_amp / m.speed, m.r_amp * lpp / m.speed);
            a[(i, 0)] = rr * rr * v;
            a[(i, 1)] = v * v * rr;
        }
        let sv = a.singular_values();
        let cond = if sv.min() > 0.0 {
            sv.max() / sv.min()
        } else {
            f64::INFINITY
        };
        let ratios: Vec<(String, f64)> = g
            .sway_yaw
            .iter()
            .map(|r| (r.spec.id.clone(), r.spec.motion.v_amp / r.spec.motion.r_amp))
            .collect();
        if cond.is_nan() || cond > thresholds.condition_error {
            return Err(IdentifyError::SingularSwayYaw {
                runs: ratios,
                condition: cond,
            });
        }
        if cond > thresholds.condition_warn {
            warnings.push(Warning {
                run: Some(ratios.iter().map(|(r, _)| r.as_str()).collect::<Vec<_>>().join("+")),
                kind: "ill-conditioned",
                message: format!("the sway-yaw system has condition number {cond:.1}: Trrv and Tvvr are sensitive to noise; use v̂/r̂ ratios further apart"),
            });
        }
    } else if g.sway_yaw.len() == 1 {
        warnings.push(Warning {
            run: Some(g.sway_yaw[0].spec.id.clone()),
            kind: "incomplete",
            message: "one sway-yaw run gives T0 and Trv only: Trrv and Tvvr need a second run with another ratio v̂/r̂ (Eq. 5.29)".into(),
        });
    }
    let h: Vec<[[f64; NH]; 3]> = runs
        .iter()
        .map(|r| {
            [
                r.harmonics(Force::X),
                r.harmonics(Force::Y),
                r.harmonics(Force::N),
            ]
        })
        .collect();
    let base = solve_group(g, &h);
    // Jacobian of the (affine) solve with respect to every harmonic.
    let nd = base.values.len();
    let mut var = vec![0.0; nd];
    for (ri, r) in runs.iter().enumerate() {
        for f in Force::ALL {
            let fit = &r.fits[f.index()];
            let step = fit.signal_rms.max(1.0);
            let mut jac = vec![[0.0; NH]; nd];
            for k in 0..NH {
                let mut hp = h.clone();
                hp[ri][f.index()][k] += step;
                let p = solve_group(g, &hp);
                for (d, row) in jac.iter_mut().enumerate() {
                    row[k] = (p.values[d].1 - base.values[d].1) / step;
                }
            }
            for (d, row) in jac.iter().enumerate() {
                let mut s = 0.0;
                for i in 0..NH {
                    for j in 0..NH {
                        s += row[i] * fit.unscaled_covariance[(i, j)] * row[j];
                    }
                }
                var[d] += fit.sigma2 * s;
            }
        }
    }
    let mut derivatives: Vec<Identified> = base
        .values
        .iter()
        .zip(&var)
        .map(|((term, si, from, method), v)| {
            let scale = term.prime_scale(rho, lpp, g.speed);
            Identified {
                term: term.clone(),
                si: *si,
                nd: si / scale,
                se: v.max(0.0).sqrt() / scale,
                from: from.clone(),
                method,
                spread: None,
            }
        })
        .collect();
    derivatives.sort_by_key(|d| row_order(&d.term));
    // Multiple-run groups: every run's own single-run solution, and their spread.
    let mut srm_by_run = Vec::new();
    for (kind, rs) in g.pure.iter().filter(|(_, rs)| rs.len() > 1) {
        let (x, xdot) = test_vars(*kind);
        let mut per_term: Vec<(Term, Vec<f64>)> = Vec::new();
        for r in rs {
            let mut values = Vec::new();
            for force in Force::ALL {
                let m = &r.spec.motion;
                let sol = solve_pure(&[(amplitude(m), m.omega, r.harmonics(force))]);
                for (term, si) in pure_terms(force, x, xdot).into_iter().zip(sol).skip(1) {
                    let nd = si / term.prime_scale(rho, lpp, g.speed);
                    match per_term.iter_mut().find(|(t, _)| *t == term) {
                        Some((_, v)) => v.push(nd),
                        None => per_term.push((term.clone(), vec![nd])),
                    }
                    values.push((term.name(), nd));
                }
            }
            srm_by_run.push(SrmRun {
                run: r.spec.id.clone(),
                amplitude: amplitude(&r.spec.motion),
                values,
            });
        }
        let amps: Vec<f64> = rs.iter().map(|r| amplitude(&r.spec.motion)).collect();
        let repeats = amps
            .iter()
            .all(|a| (a - amps[0]).abs() <= 1e-9 * amps[0].abs());
        for (term, vals) in per_term {
            let n = vals.len() as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let sd = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            if let Some(d) = derivatives.iter_mut().find(|d| d.term == term) {
                d.spread = Some(sd);
                if repeats {
                    // Repeated runs: their scatter is a direct measure of the error.
                    d.se = d.se.max(sd / n.sqrt());
                }
            }
        }
    }
    let to_nd = |v: [f64; 3]| {
        let mut o = [0.0; 3];
        for f in Force::ALL {
            o[f.index()] = v[f.index()] / Term::constant(f).prime_scale(rho, lpp, g.speed);
        }
        o
    };
    let trv_nd = |v: [f64; 3]| {
        let mut o = [0.0; 3];
        for f in Force::ALL {
            o[f.index()] =
                v[f.index()] / Term::of(f, &[Var::R, Var::V]).prime_scale(rho, lpp, g.speed);
        }
        o
    };
    Ok(GroupResult {
        config: g.config.clone(),
        speed: g.speed,
        derivatives,
        t0_source: base.t0_source,
        t0_by_run: base
            .t0_by_run
            .into_iter()
            .map(|(r, v)| (r, to_nd(v)))
            .collect(),
        runs: runs.iter().map(|r| r.spec.id.clone()).collect(),
        srm_by_run,
        trv_by_run: base
            .trv_by_run
            .into_iter()
            .map(|(r, v)| (r, trv_nd(v)))
            .collect(),
    })
}

fn run_warnings(
    fit: &RunFit,
    rec: &Record,
    lpp: f64,
    opts: &IdentifyOptions,
    out: &mut Vec<Warning>,
) {
    let th = &opts.thresholds;
    let id = &fit.spec.id;
    let m = &fit.spec.motion;
    let wp = m.omega_prime(lpp);
    if wp < th.omega_prime.0 || wp > th.omega_prime.1 {
        out.push(Warning {
            run: Some(id.clone()),
            kind: "omega-prime",
            message: format!(
                "ω' = ωL/U = {wp:.3} is outside the ITTC range {}–{}: memory effects of the wake make the derivatives frequency dependent; choose ω so that ω' lies in the range",
                th.omega_prime.0, th.omega_prime.1
            ),
        });
    }
    for w in &rec.warnings {
        out.push(Warning {
            run: Some(id.clone()),
            kind: "record",
            message: w.clone(),
        });
    }
    let mut unconverged = Vec::new();
    let mut no_check = false;
    for f in Force::ALL {
        match &fit.convergence[f.index()] {
            Some(c) if c.max_relative_change > th.convergence => unconverged.push(format!(
                "{} {:.2} %",
                f.letter(),
                100.0 * c.max_relative_change
            )),
            Some(_) => {}
            None => no_check = true,
        }
        let lf = &fit.fits[f.index()];
        let rel = lf.residual_rms / lf.signal_rms.max(f64::MIN_POSITIVE);
        if rel > th.residual {
            out.push(Warning {
                run: Some(id.clone()),
                kind: "residual",
                message: format!(
                    "channel {}: the order-{} Fourier fit leaves {:.1} % RMS residual (threshold {:.1} %): the record holds content the series does not (noise, blade-rate ripple, higher harmonics, a transient); check the record or raise the order",
                    f.letter(),
                    opts.order,
                    100.0 * rel,
                    100.0 * th.residual
                ),
            });
        }
    }
    if no_check {
        out.push(Warning {
            run: Some(id.clone()),
            kind: "too-few-periods",
            message: "the record holds fewer than two whole periods: convergence of the last period cannot be checked (Fig. 6.4); run longer".into(),
        });
    }
    if !unconverged.is_empty() {
        out.push(Warning {
            run: Some(id.clone()),
            kind: "unconverged",
            message: format!(
                "harmonics change between the last two periods by more than {:.1} % of the channel RMS ({}): the run has not reached a periodic state; run more periods",
                100.0 * th.convergence,
                unconverged.join(", ")
            ),
        });
    }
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

/// Reads, fits and identifies a whole campaign; strict: any error fails the whole.
pub fn identify_campaign(
    campaign: &Campaign,
    opts: &IdentifyOptions,
) -> Result<IdentifyReport, Vec<IdentifyError>> {
    let out = identify_campaign_with(campaign, opts, &|_, _| {});
    if out.errors.is_empty() {
        Ok(out.report)
    } else {
        Err(out.errors)
    }
}

/// Reads, fits and identifies a campaign, keeping going past bad runs. Runs are read
/// and fitted in parallel (one record in memory per thread); `progress(done, total)` is
/// called as each run finishes. Results are in manifest order whatever the threads.
pub fn identify_campaign_with(
    campaign: &Campaign,
    opts: &IdentifyOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> IdentifyOutcome {
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let periods_ok = opts
        .periods
        .is_none_or(|p| (1..=crate::ingest::MAX_PERIODS as usize).contains(&p));
    if !(3..=8).contains(&opts.order) || !periods_ok {
        errors.push(IdentifyError::Options(if periods_ok {
            format!(
                "Fourier order {} is outside 3 to 8 (the method needs harmonics up to 3)",
                opts.order
            )
        } else {
            format!(
                "--periods {}: analyse 1 to {} whole periods",
                opts.periods.unwrap_or(0),
                crate::ingest::MAX_PERIODS
            )
        }));
        return IdentifyOutcome {
            report: IdentifyReport {
                groups: Vec::new(),
                runs: Vec::new(),
                warnings,
                reconstruction: Vec::new(),
            },
            errors,
        };
    }
    let total = campaign.runs.len();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::with_capacity(total));
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(total.max(1));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(spec) = campaign.runs.get(i) else {
                    break;
                };
                let r = ingest::read_record(spec)
                    .map_err(IdentifyError::from)
                    .and_then(|rec| {
                        let fit = fit_run(spec, &rec, opts)?;
                        let mut w = Vec::new();
                        run_warnings(&fit, &rec, campaign.ship.lpp, opts, &mut w);
                        Ok((fit, w))
                    });
                results
                    .lock()
                    .expect("no thread panics holding the lock")
                    .push((i, r));
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d, total);
            });
        }
    });
    let mut results = results.into_inner().expect("threads joined");
    results.sort_by_key(|(i, _)| *i);
    let mut fits = Vec::new();
    let mut failed = Vec::new();
    for (i, r) in results {
        match r {
            Ok((fit, mut w)) => {
                warnings.append(&mut w);
                fits.push(fit);
            }
            Err(e) => {
                failed.push(campaign.runs[i].id.clone());
                errors.push(e);
            }
        }
    }
    let groups = build_groups(&fits, &failed, &mut errors);
    let mut results = Vec::new();
    let mut reconstruction = Vec::new();
    for g in &groups {
        match identify_group(
            g,
            campaign.ship.lpp,
            campaign.ship.rho,
            &opts.thresholds,
            &mut warnings,
        ) {
            Ok(r) => {
                reconstruction.extend(reconstruct(g, &r));
                results.push(r);
            }
            Err(e) => errors.push(e),
        }
    }
    couple_speeds(&mut results, campaign, &mut warnings);
    results.retain(|g| {
        let bad: Vec<String> = g
            .derivatives
            .iter()
            .filter(|d| !(d.nd.is_finite() && d.si.is_finite() && d.se.is_finite()))
            .map(|d| d.term.name())
            .collect();
        if bad.is_empty() {
            return true;
        }
        errors.push(IdentifyError::NonFinite {
            config: g.config.clone(),
            speed: g.speed,
            runs: g.runs.join(", "),
            names: bad.join(", "),
        });
        false
    });
    consistency_warnings(&fits, &reconstruction, &results, &mut warnings);
    IdentifyOutcome {
        report: IdentifyReport {
            groups: results,
            runs: fits,
            warnings,
            reconstruction,
        },
        errors,
    }
}

/// Surge-coupled derivatives from runs at several speeds (Sec. 5.5.2, last paragraph).
///
/// Each dimensional derivative T_m identified at carriage speed U (m without Δu or u̇
/// factors) is the Taylor series of the fixed-speed model (Eq. 5.4) at Δu = U − U0:
/// `T_m(U) = T_m + T_mu Δu + T_muu Δu²`. A polynomial in Δu through the speeds (linear
/// with 2, quadratic with 3, least squares with more) gives T_mu and T_muu, written with
/// the fixed U0 prime system like every other term of the set. A derivative whose
/// per-speed nondimensional value T'_m(U) = T_m(U)/(½ρU^p L^q) is the same at every speed
/// still has a coupling in this convention: T'_mu = p·T'_m, T'_muu = p(p−1)/2·T'_m to
/// second order (e.g. Y'_vu = Y'_v, i.e. Y_vu = Y_v/U0).
fn couple_speeds(results: &mut [GroupResult], campaign: &Campaign, warnings: &mut Vec<Warning>) {
    let (lpp, rho, u0) = (
        campaign.ship.lpp,
        campaign.ship.rho,
        campaign.reference_speed,
    );
    for config in campaign.configs() {
        let idx: Vec<usize> = (0..results.len())
            .filter(|&i| results[i].config == config)
            .collect();
        if idx.len() < 2 {
            continue;
        }
        let Some(&ri) = idx.iter().find(|&&i| same_speed(results[i].speed, u0)) else {
            warnings.push(Warning {
                run: None,
                kind: "incomplete",
                message: format!("config `{config}`: no runs at the reference speed {u0} m/s, so the surge-coupled derivatives are not fitted; set `reference_speed` to a speed of the campaign"),
            });
            continue;
        };
        let speeds: Vec<f64> = idx.iter().map(|&i| results[i].speed).collect();
        let deg = (speeds.len() - 1).min(2);
        let p = DMatrix::from_fn(speeds.len(), deg + 1, |i, k| {
            (speeds[i] - u0).powi(k as i32)
        });
        let pinv = (p.transpose() * &p).try_inverse().expect("distinct speeds") * p.transpose();
        let from = format!(
            "speeds {} m/s",
            speeds
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let mut added = Vec::new();
        for d in &results[ri].derivatives {
            let t = &d.term;
            if t.is_constant() || t.power(Var::U) > 0 || t.power(Var::Udot) > 0 {
                continue;
            }
            let mut si = Vec::new();
            let mut se = Vec::new();
            for &j in &idx {
                let g = &results[j];
                let Some(dj) = g.derivatives.iter().find(|x| x.term == *t) else {
                    break;
                };
                si.push(dj.si);
                se.push(dj.se * t.prime_scale(rho, lpp, g.speed));
            }
            if si.len() != idx.len() {
                continue;
            }
            for k in 1..=deg {
                let c: f64 = (0..si.len()).map(|i| pinv[(k, i)] * si[i]).sum();
                let var: f64 = (0..si.len()).map(|i| (pinv[(k, i)] * se[i]).powi(2)).sum();
                let mut factors = t.factors().to_vec();
                factors.extend(std::iter::repeat_n(crate::terms::Factor::plain(Var::U), k));
                let term = Term::new(t.force(), factors);
                let scale = term.prime_scale(rho, lpp, u0);
                added.push(Identified {
                    term,
                    si: c,
                    nd: c / scale,
                    se: var.sqrt() / scale,
                    from: from.clone(),
                    method: "speeds",
                    spread: None,
                });
            }
        }
        results[ri].derivatives.extend(added);
    }
}

/// The window's range and its RMS about the mean, per channel.
fn window_stats(run: &RunFit) -> [(f64, f64); 3] {
    std::array::from_fn(|c| {
        let y = &run.window_values[c];
        let n = y.len().max(1) as f64;
        let mean = y.iter().sum::<f64>() / n;
        let ac = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        ((hi - lo).max(0.0), ac)
    })
}

/// Consistency of each run with the model identified from its group: a run the model
/// reproduces far worse than the run's own noise allows contradicts the other runs; a
/// channel that is constant holds no measured force; a damping derivative of the wrong
/// sign, or runs of one test whose single-run values disagree in sign, point at a
/// flipped amplitude or channel.
fn consistency_warnings(
    fits: &[RunFit],
    reconstruction: &[Reconstruction],
    results: &[GroupResult],
    warnings: &mut Vec<Warning>,
) {
    for rc in reconstruction {
        let Some(run) = fits.iter().find(|f| f.spec.id == rc.run) else {
            continue;
        };
        let stats = window_stats(run);
        for f in Force::ALL {
            let c = f.index();
            let (range, ac) = stats[c];
            if range == 0.0 || ac == 0.0 {
                warnings.push(Warning {
                    run: Some(rc.run.clone()),
                    kind: "constant-channel",
                    message: format!(
                        "channel {} is constant over the analysed window: the record holds no measured {} response, so every derivative of {} from this run is meaningless; check the column mapping and the record",
                        f.letter(),
                        f.letter(),
                        f.letter()
                    ),
                });
                continue;
            }
            let abs = rc.nrms_shape[c] * range;
            let noise = run.fits[c].residual_rms;
            if std::env::var_os("PMM_DEBUG_CONSISTENCY").is_some() {
                eprintln!(
                    "{} {}: recon/noise {:.3} recon/ac {:.3}",
                    rc.run,
                    f.letter(),
                    abs / noise.max(f64::MIN_POSITIVE),
                    abs / ac
                );
            }
            if abs > INCONSISTENT_NOISE * noise && abs > INCONSISTENT_SIGNAL * ac {
                warnings.push(Warning {
                    run: Some(rc.run.clone()),
                    kind: "inconsistent",
                    message: format!(
                        "channel {}: the model identified from the run's group misses this record by {} % of its oscillation (RMS), {}: the run contradicts the other runs; likely causes: the amplitude's sign or unit, `phase_time`, the channel's sign or unit, or the run's `test`",
                        f.letter(),
                        crate::text::num_sig(100.0 * abs / ac, 2),
                        if abs > 1e6 * noise {
                            "while the fit itself leaves only round-off".to_string()
                        } else {
                            format!("{}× the fit's own residual", crate::text::num_sig(abs / noise, 2))
                        }
                    ),
                });
            }
        }
    }
    for g in results {
        for (name, what) in [("Yv", "sway damping Y′v"), ("Nr", "yaw damping N′r")] {
            let Some(d) = g.derivatives.iter().find(|d| d.term.name() == name) else {
                continue;
            };
            if d.nd > 0.0 && d.nd > 2.0 * d.se {
                warnings.push(Warning {
                    run: Some(d.from.clone()),
                    kind: "sign",
                    message: format!(
                        "config `{}`, U = {} m/s: the {what} is positive ({} × 1e5), where every ship's is negative in these axes; likely a flipped amplitude or channel sign in run(s) {}",
                        g.config,
                        crate::text::num(g.speed),
                        crate::text::num_sig(d.nd * 1e5, 4),
                        d.from
                    ),
                });
            }
        }
        let mut names: Vec<&str> = Vec::new();
        for r in &g.srm_by_run {
            for (n, _) in &r.values {
                if !names.contains(&n.as_str()) {
                    names.push(n);
                }
            }
        }
        for n in names {
            let t: Option<Term> = n.parse().ok();
            // The linear damping terms, whose sign does not depend on the amplitude.
            if !t.is_some_and(|t| t.factors().len() == 1 && !t.is_constant()) {
                continue;
            }
            let vals: Vec<(&str, f64)> = g
                .srm_by_run
                .iter()
                .filter_map(|r| {
                    r.values
                        .iter()
                        .find(|(m, _)| m == n)
                        .map(|(_, v)| (r.run.as_str(), *v))
                })
                .collect();
            let pos: Vec<&str> = vals.iter().filter(|(_, v)| *v > 0.0).map(|x| x.0).collect();
            let neg: Vec<&str> = vals.iter().filter(|(_, v)| *v < 0.0).map(|x| x.0).collect();
            if !pos.is_empty() && !neg.is_empty() {
                warnings.push(Warning {
                    run: None,
                    kind: "sign",
                    message: format!(
                        "config `{}`, U = {} m/s: {n} is positive from run(s) {} and negative from {}: the runs of one test contradict each other; likely a flipped amplitude or channel sign",
                        g.config,
                        crate::text::num(g.speed),
                        pos.join(", "),
                        neg.join(", ")
                    ),
                });
            }
        }
    }
}

/// A run is called inconsistent when the model of its group misses it by more than
/// this many times the fit's residual RMS…
pub const INCONSISTENT_NOISE: f64 = 5.0;
/// …and by more than this share of the record's oscillation (RMS about the mean).
pub const INCONSISTENT_SIGNAL: f64 = 0.25;

fn reconstruct(g: &Group, r: &GroupResult) -> Vec<Reconstruction> {
    let mut model = Model::default();
    for d in &r.derivatives {
        model.add(d.term.clone(), d.si);
    }
    group_runs(g)
        .iter()
        .map(|run| Reconstruction {
            run: run.spec.id.clone(),
            nrms: record_nrms(&model, run, false),
            nrms_shape: record_nrms(&model, run, true),
        })
        .collect()
}

/// The reconstruction error of Fig. 6.17: the RMS of record − model along the run's
/// motion over the analysed window, relative to the record's range there (X, Y, N).
/// A channel that is constant over the window is measured by the plain RMS. With
/// `about_mean` both record and model lose their window means first (the curves of
/// Fig. 6.18, which leave out X'0, Y'0, N'0): a model whose X0 is a propulsion balance
/// rather than the captive resistance is then judged by the shape it gives.
pub fn record_nrms(model: &Model, run: &RunFit, about_mean: bool) -> [f64; 3] {
    let m = &run.spec.motion;
    let n = run.window_time.len().max(1) as f64;
    let f: Vec<[f64; 3]> = run
        .window_time
        .iter()
        .map(|&t| model.forces(&m.state(t)))
        .collect();
    let mut shift = [0.0; 3];
    if about_mean {
        for c in 0..3 {
            let rec: f64 = run.window_values[c].iter().sum::<f64>() / n;
            let mdl: f64 = f.iter().map(|x| x[c]).sum::<f64>() / n;
            shift[c] = rec - mdl;
        }
    }
    let mut ss = [0.0; 3];
    for (i, fi) in f.iter().enumerate() {
        for c in 0..3 {
            ss[c] += (run.window_values[c][i] - fi[c] - shift[c]).powi(2);
        }
    }
    let mut nrms = [0.0; 3];
    for c in 0..3 {
        let y = &run.window_values[c];
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let rms = (ss[c] / n).sqrt();
        nrms[c] = if hi > lo { rms / (hi - lo) } else { rms };
    }
    nrms
}

impl IdentifyReport {
    /// The `<config>.diagnostics.json` of a configuration: each run's fits (series,
    /// standard errors, residuals, convergence), the groups, the reconstruction, the
    /// polynomial route and the warnings.
    pub fn diagnostics(
        &self,
        campaign: &crate::ingest::Campaign,
        config: &str,
    ) -> serde_json::Value {
        let report = self;
        let runs: Vec<serde_json::Value> = report
        .runs
        .iter()
        .filter(|r| r.spec.config == config)
        .map(|r| {
            let channels: serde_json::Map<String, serde_json::Value> = Force::ALL
                .iter()
                .map(|f| {
                    let fit = &r.fits[f.index()];
                    (
                        f.letter().to_string(),
                        serde_json::json!({
                            "series": fit.series,
                            "standard_errors": fit.standard_errors(),
                            "residual_rms": fit.residual_rms,
                            "signal_rms": fit.signal_rms,
                            "samples": fit.samples,
                            "convergence": r.convergence[f.index()],
                        }),
                    )
                })
                .collect();
            serde_json::json!({
                "id": r.spec.id,
                "test": r.spec.motion.kind,
                "speed": r.spec.motion.speed,
                "omega": r.spec.motion.omega,
                "omega_prime": r.spec.motion.omega_prime(campaign.ship.lpp),
                "amplitude": {"u": r.spec.motion.u_amp, "v": r.spec.motion.v_amp, "r": r.spec.motion.r_amp},
                "channels": channels,
            })
        })
        .collect();
        let polynomials: Vec<serde_json::Value> = report
        .runs
        .iter()
        .filter(|r| r.spec.config == config)
        .filter_map(|r| crate::polynomial::polynomial_route(r, campaign.ship.lpp, campaign.ship.rho))
        .flatten()
        .map(|p| serde_json::json!({"run": p.run, "test": p.test, "channel": p.force.letter().to_string(), "a_b_c_d": p.coef}))
        .collect();
        let groups: Vec<&crate::identify::GroupResult> = report
            .groups
            .iter()
            .filter(|g| g.config == config)
            .collect();
        let warnings: Vec<&crate::identify::Warning> = report.warnings.iter().collect();
        serde_json::json!({
            "campaign": campaign.path,
            "config": config,
            "reference_speed": campaign.reference_speed,
            "groups": groups,
            "runs": runs,
            "reconstruction": report.reconstruction,
            "polynomials": polynomials,
            "warnings": warnings,
        })
    }

    /// The group of a config at the reference speed (or its lowest speed).
    pub fn reference_group(&self, config: &str, reference_speed: f64) -> Option<&GroupResult> {
        let mine: Vec<&GroupResult> = self.groups.iter().filter(|g| g.config == config).collect();
        mine.iter()
            .find(|g| same_speed(g.speed, reference_speed))
            .or_else(|| mine.first())
            .copied()
    }

    /// The envelope of the motion the runs of `config` covered, in the prime system of
    /// the reference speed `u0` (spec §3 `validity`): Δu′ from the carriage speeds and
    /// the surge amplitudes, v′ and r′ from the sway and yaw amplitudes (±, whatever the
    /// amplitude's sign). PMM runs hold δ at zero, so no δ range is given.
    pub fn validity(&self, config: &str, lpp: f64, u0: f64) -> crate::coefficients::Validity {
        let mut u = [0.0f64; 2];
        let mut v = [0.0f64; 2];
        let mut r = [0.0f64; 2];
        let widen = |range: &mut [f64; 2], lo: f64, hi: f64| {
            range[0] = range[0].min(lo);
            range[1] = range[1].max(hi);
        };
        for run in self.runs.iter().filter(|r| r.spec.config == config) {
            let m = &run.spec.motion;
            let du = (m.speed - u0) / u0;
            let ua = m.u_amp.abs() / u0;
            widen(&mut u, du - ua, du + ua);
            let va = m.v_amp.abs() / u0;
            widen(&mut v, -va, va);
            let ra = m.r_amp.abs() * lpp / u0;
            widen(&mut r, -ra, ra);
        }
        crate::coefficients::Validity {
            u: Some(u),
            v: Some(v),
            r: Some(r),
            d: None,
        }
    }

    /// Coefficient files, one per configuration, at the reference speed.
    pub fn coefficient_files(&self, campaign: &Campaign) -> BTreeMap<String, CoefficientFile> {
        let mut out = BTreeMap::new();
        for config in campaign.configs() {
            let Some(g) = self.reference_group(&config, campaign.reference_speed) else {
                continue;
            };
            let derivatives = g
                .derivatives
                .iter()
                .map(|d| {
                    (
                        d.term.name(),
                        Derivative {
                            nd: d.nd,
                            si: Some(d.si),
                            se: Some(d.se),
                            from: Some(d.from.clone()),
                            method: Some(d.method.into()),
                        },
                    )
                })
                .collect();
            let name = if campaign.name.is_empty() {
                config.clone()
            } else {
                format!("{} — {config}", campaign.name)
            };
            out.insert(
                config.clone(),
                CoefficientFile {
                    format: FORMAT.into(),
                    name,
                    source: None,
                    notes: None,
                    ship: campaign.ship.clone(),
                    reference_speed: g.speed,
                    speed_scaling: "fixed".into(),
                    rigid_body: "separate".into(),
                    rudder: None,
                    derivatives,
                    azimuth_thrusters: Vec::new(),
                    azimuth_options: None,
                    validity: Some(self.validity(&config, campaign.ship.lpp, g.speed)),
                    covariance: None,
                },
            );
        }
        out
    }
}
