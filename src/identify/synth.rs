//! Virtual PMM: evaluates a coefficient set along the Tab. 5.3 motions of a test plan
//! and writes a campaign (manifest + records), with the imperfections of real records
//! on request: seeded white noise, a start-up transient, blade-rate ripple, kN units and
//! solver-frame moments.
//!
//! Forces are hydrodynamic (what CFD reports): `F = Σ T_si · monomial(Δu, v, r, u̇, v̇, ṙ)`
//! with `Δu = (U − U0) + û cos θ` (the set's fixed-speed expansion about U0). A set with
//! an `mmg` block is evaluated as the MMG model instead: hull, propeller at the block's
//! rate, rudder at 0°, less the added masses' inertia
//! ([`crate::devices::mmg::Mmg::hydrodynamic`]).
//! Imperfections are added to the ship-frame forces, per channel, scaled by that
//! channel's RMS over the record: noise `N(0, (noise·rms)²)`, transient
//! `transient·rms·e^(−t/τ)`, ripple `ripple·rms·sin(2πf t + cπ/3)` for channel c = 0, 1, 2;
//! then the record is converted to the solver frame and to kN where asked.

use crate::coefficients::{write_atomic, CoefficientFile};
use crate::core::motion::{Motion, TestKind};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The most samples one virtual record may hold (`pmm synth`).
pub const MAX_SAMPLES: usize = 10_000_000;

/// One planned run.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    /// Run id.
    pub id: String,
    /// Test kind.
    pub kind: TestKind,
    /// Carriage speed \[m/s\].
    pub speed: f64,
    /// û \[m/s\].
    pub u_amp: f64,
    /// v̂ \[m/s\].
    pub v_amp: f64,
    /// r̂ \[rad/s\].
    pub r_amp: f64,
    /// ω \[rad/s\], when the plan gives it.
    pub omega: Option<f64>,
}

/// Options of the virtual PMM.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    /// Sampling step \[s\]; ignored when `samples_per_period` is set.
    pub step: f64,
    /// Samples per period (makes the FFT route applicable).
    pub samples_per_period: Option<usize>,
    /// Periods recorded.
    pub periods: usize,
    /// Periods the manifest asks to analyse.
    pub analysed_periods: usize,
    /// ω' = ωL/U for plan rows without ω.
    pub omega_prime: f64,
    /// Relative white-noise standard deviation.
    pub noise: f64,
    /// Absolute white-noise standard deviation of X, Y, N \[N, N, N·m\] (adds to
    /// `noise`).
    pub noise_abs: [f64; 3],
    /// Noise seed.
    pub seed: u64,
    /// Start-up transient (relative amplitude, time constant \[s\]).
    pub transient: Option<(f64, f64)>,
    /// Ripple (frequency \[Hz\], relative amplitude).
    pub ripple: Option<(f64, f64)>,
    /// Write kN and kN·m.
    pub kilo: bool,
    /// Write solver-frame forces and moment.
    pub solver_frame: bool,
    /// Configuration label.
    pub config: String,
    /// Campaign name.
    pub name: String,
    /// Column names (time, X, Y, N).
    pub columns: [String; 4],
    /// Significant digits written (None: shortest exact representation).
    pub digits: Option<usize>,
    /// Keep only plan rows at this speed.
    pub speed: Option<f64>,
    /// Write dynamometer totals (`forces: total`): the hydrodynamic force minus the
    /// body's rigid-body inertial force, with the set's ship mass, izz and xg.
    pub forces_total: bool,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            step: 0.1,
            samples_per_period: None,
            periods: 3,
            analysed_periods: 1,
            omega_prime: 2.0,
            noise: 0.0,
            noise_abs: [0.0; 3],
            seed: 1,
            transient: None,
            ripple: None,
            kilo: false,
            solver_frame: false,
            config: "default".into(),
            name: String::new(),
            columns: ["time".into(), "X".into(), "Y".into(), "N".into()],
            digits: None,
            speed: None,
            forces_total: false,
        }
    }
}

/// Synth errors.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// Plan unreadable.
    #[error("{path}: cannot read the plan: {message}")]
    Plan {
        /// File.
        path: PathBuf,
        /// Message.
        message: String,
    },
    /// Plan cell wrong.
    #[error("{path}:{line}, column `{column}`: {problem}; fix: {fix}")]
    PlanCell {
        /// File.
        path: PathBuf,
        /// Line (header = 1).
        line: usize,
        /// Column.
        column: String,
        /// What.
        problem: String,
        /// Fix.
        fix: String,
    },
    /// Bad option.
    #[error("{0}")]
    Options(crate::core::problem::Problem),
    /// The set's MMG block cannot be evaluated.
    #[error("{name}: {source}")]
    Mmg {
        /// The set's name.
        name: String,
        /// What is wrong with the block.
        source: crate::devices::mmg::MmgProblem,
    },
    /// Output.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// Why a plan's run id cannot name the run's record file, for its error.
fn id_problem(id: &str) -> Option<String> {
    crate::core::strict::name_problem(id)
        .map(|why| format!("`{}` {why}", crate::core::strict::visible(id)))
}

/// Reads a plan CSV with the columns of `shared/reference/osv-pmm-motions.csv`
/// (`test, speed_ms, u_amp_ms, v_amp_ms, r_amp_degps`; optional `id`, `omega_rads`,
/// `period_s`; `test` may carry a suffix such as `sway-yaw-1`).
///
/// # Errors
/// [`SynthError`] for a plan that cannot be read, or a row out of range (with its line and fix).
pub fn read_plan(path: &Path) -> Result<Vec<PlannedRun>, SynthError> {
    let plan_err = |message: String| SynthError::Plan {
        path: path.into(),
        message,
    };
    let table = crate::ingest::read_text_table(path).map_err(|e| plan_err(e.to_string()))?;
    let text =
        |name: &str| -> Option<Vec<Option<String>>> { table.column(name).map(<[_]>::to_vec) };
    let cell = |line: usize, column: &str, problem: String, fix: &str| SynthError::PlanCell {
        path: path.into(),
        line,
        column: column.into(),
        problem,
        fix: fix.into(),
    };
    let num = |name: &str, required: bool| -> Result<Option<Vec<f64>>, SynthError> {
        let Some(col) = text(name) else {
            if required {
                return Err(plan_err(format!("missing column `{name}`")));
            }
            return Ok(None);
        };
        col.iter()
            .enumerate()
            .map(|(i, v)| {
                let s = v.clone().unwrap_or_default();
                match s.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ if !required && s.trim().is_empty() => Ok(f64::NAN),
                    _ => Err(cell(
                        i + 2,
                        name,
                        format!("`{s}` is not a number"),
                        "write a number",
                    )),
                }
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    };
    let tests = text("test").ok_or_else(|| plan_err("missing column `test`".into()))?;
    let speed = num("speed_ms", true)?.expect("required");
    let zeros = vec![0.0; tests.len()];
    let u = num("u_amp_ms", false)?.unwrap_or_else(|| zeros.clone());
    let v = num("v_amp_ms", false)?.unwrap_or_else(|| zeros.clone());
    let r = num("r_amp_degps", false)?.unwrap_or_else(|| zeros.clone());
    let omega = num("omega_rads", false)?;
    let period = num("period_s", false)?;
    let ids = text("id");
    let mut out = Vec::new();
    for (i, t) in tests.iter().enumerate() {
        let label = t.clone().unwrap_or_default();
        let kind = ["sway-yaw", "surge", "sway", "yaw"]
            .iter()
            .find(|k| label == **k || label.strip_prefix(*k).is_some_and(|s| s.starts_with('-')))
            .and_then(|k| TestKind::parse(k))
            .ok_or_else(|| cell(i + 2, "test", format!("unknown test `{label}`"), "write surge, sway, yaw or sway-yaw (optionally with a suffix, e.g. sway-yaw-2)"))?;
        let w = match (&omega, &period) {
            (Some(o), _) if o[i].is_finite() => Some(o[i]),
            (_, Some(p)) if p[i].is_finite() => Some(2.0 * std::f64::consts::PI / p[i]),
            _ => None,
        };
        if let Some(w) = w {
            if w <= 0.0 {
                return Err(cell(
                    i + 2,
                    "omega_rads",
                    "ω must be positive".into(),
                    "give ω > 0",
                ));
            }
        }
        if speed[i] <= 0.0 {
            return Err(cell(
                i + 2,
                "speed_ms",
                "speed must be positive".into(),
                "give U > 0",
            ));
        }
        let id = ids
            .as_ref()
            .and_then(|c| c[i].clone())
            .unwrap_or_else(|| format!("{label}-U{}", fmt_speed(speed[i])));
        if let Some(why) = id_problem(&id) {
            return Err(cell(i + 2, "id", why, crate::core::strict::NAME_FIX));
        }
        out.push(PlannedRun {
            id,
            kind,
            speed: speed[i],
            u_amp: u[i],
            v_amp: v[i],
            r_amp: r[i].to_radians(),
            omega: w,
        });
    }
    Ok(out)
}

fn fmt_speed(u: f64) -> String {
    let s = format!("{u}");
    s.replace('.', "p")
}

fn format_value(x: f64, digits: Option<usize>) -> String {
    match digits {
        None => format!("{x}"),
        Some(d) => format!("{:.*e}", d.saturating_sub(1), x),
    }
}

/// The options and the plan a virtual campaign can be made of: fixed speed scaling,
/// periods covering the analysed ones, a positive step, a finite noise level, and every
/// run's sample count within 8 to [`MAX_SAMPLES`], all checked before anything is
/// written.
fn check_options(
    coefficients: &CoefficientFile,
    plan: &[PlannedRun],
    opts: &SynthOptions,
) -> Result<(), SynthError> {
    if coefficients.speed_scaling != crate::coefficients::SpeedScaling::Fixed {
        return Err(SynthError::Options(
            format!(
                "the virtual PMM evaluates fixed-speed sets; this one has speed_scaling = `{}`",
                coefficients.speed_scaling
            )
            .into(),
        ));
    }
    if opts.forces_total && (coefficients.ship.mass.is_none() || coefficients.ship.izz.is_none()) {
        return Err(SynthError::Options(
            "⟨forces=total⟩ subtracts the body's rigid-body inertial force: the set's ship needs mass and izz".into(),
        ));
    }
    if opts.periods == 0 || opts.analysed_periods == 0 || opts.analysed_periods > opts.periods {
        return Err(SynthError::Options(
            "periods must be ≥ 1 and cover the analysed periods".into(),
        ));
    }
    if opts.samples_per_period.is_none() && !(opts.step.is_finite() && opts.step > 0.0) {
        return Err(SynthError::Options(
            "the sampling step must be positive".into(),
        ));
    }
    if !(opts.noise.is_finite() && opts.noise >= 0.0) {
        return Err(SynthError::Options("the noise level must be ≥ 0".into()));
    }
    if !opts.noise_abs.iter().all(|x| x.is_finite() && *x >= 0.0) {
        return Err(SynthError::Options(
            "the absolute noise of X, Y and N must each be ≥ 0 (N, N, N·m)".into(),
        ));
    }
    // Every run's sample count is checked before anything is written.
    for p in plan {
        let omega = p
            .omega
            .unwrap_or(opts.omega_prime * p.speed / coefficients.ship.lpp);
        let period = std::f64::consts::TAU / omega;
        let samples = match opts.samples_per_period {
            Some(k) => k as f64 * opts.periods as f64,
            None => (opts.periods as f64 * period / opts.step).floor(),
        };
        if !(samples.is_finite() && (8.0..=MAX_SAMPLES as f64).contains(&samples)) {
            return Err(SynthError::Options(crate::core::problem::Problem::new(
                format!(
                    "run `{}` would hold {} samples; a virtual record holds 8 to {MAX_SAMPLES}",
                    p.id,
                    crate::core::text::num(samples)
                ),
                "change ⟨step⟩, ⟨samples_per_period⟩, ⟨periods⟩ or ⟨omega_prime⟩",
            )));
        }
    }
    Ok(())
}

/// Adds the requested disturbances to the three channels: white noise (relative to the
/// channel's RMS, and absolute), a start-up transient, blade-rate ripple (each relative
/// to the channel's RMS).
fn disturb(
    ch: &mut [Vec<f64>; 3],
    times: &[f64],
    opts: &SynthOptions,
    rng: &mut rand::rngs::StdRng,
) {
    let normal = Normal::new(0.0, 1.0).expect("unit normal");
    for (c, series) in ch.iter_mut().enumerate() {
        let rms = (series.iter().map(|x| x * x).sum::<f64>() / series.len() as f64).sqrt();
        for (i, x) in series.iter_mut().enumerate() {
            let t = times[i];
            if opts.noise > 0.0 {
                *x += opts.noise * rms * normal.sample(rng);
            }
            if opts.noise_abs[c] > 0.0 {
                *x += opts.noise_abs[c] * normal.sample(rng);
            }
            if let Some((a, tau)) = opts.transient {
                *x += a * rms * (-t / tau).exp();
            }
            if let Some((hz, a)) = opts.ripple {
                *x += a
                    * rms
                    * (2.0 * std::f64::consts::PI * hz * t + c as f64 * std::f64::consts::PI / 3.0)
                        .sin();
            }
        }
    }
}

/// Writes a campaign for `plan` from `coefficients` into `out`. Returns the manifest path.
///
/// # Errors
/// [`SynthError`] for options out of range, a run that would hold too many samples, or a record that cannot be written.
pub fn synthesize(
    coefficients: &CoefficientFile,
    plan: &[PlannedRun],
    opts: &SynthOptions,
    out: &Path,
) -> Result<PathBuf, SynthError> {
    check_options(coefficients, plan, opts)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SynthError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let model = coefficients.model();
    let mmg = coefficients
        .mmg
        .as_ref()
        .map(|b| {
            let s = &coefficients.ship;
            crate::devices::mmg::Mmg::new(b, s.lpp, s.rho, s.draft)
        })
        .transpose()
        .map_err(|source| SynthError::Mmg {
            name: coefficients.name.clone(),
            source,
        })?;
    let lpp = coefficients.ship.lpp;
    let u0 = coefficients.reference_speed;
    let mut rng = rand::rngs::StdRng::seed_from_u64(opts.seed);
    let (fscale, mscale) = if opts.kilo { (1e-3, 1e-3) } else { (1.0, 1.0) };
    let mut runs_json = Vec::new();
    for p in plan.iter().filter(|p| {
        opts.speed
            .is_none_or(|u| crate::core::motion::same_speed(p.speed, u))
    }) {
        let omega = p.omega.unwrap_or(opts.omega_prime * p.speed / lpp);
        let motion = Motion::new(p.kind, p.speed, omega, 0.0, p.u_amp, p.v_amp, p.r_amp);
        let period = motion.period();
        let (n, dt) = match opts.samples_per_period {
            Some(k) => (k * opts.periods, period / k as f64),
            None => (
                (opts.periods as f64 * period / opts.step).floor() as usize,
                opts.step,
            ),
        };
        let times: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
        let mut ch: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for &t in &times {
            let mut s = motion.state(t);
            let f = match &mmg {
                Some(m) => m.hydrodynamic(
                    (p.speed + s.du, s.v, s.r),
                    0.0,
                    m.rps(t),
                    [s.udot, s.vdot, s.rdot],
                ),
                None => {
                    s.du += p.speed - u0;
                    model.forces(&s)
                }
            };
            for c in 0..3 {
                ch[c].push(f[c]);
            }
        }
        disturb(&mut ch, &times, opts, &mut rng);
        if opts.forces_total {
            let s = &coefficients.ship;
            let (m, iz) = (s.mass.unwrap_or(0.0), s.izz.unwrap_or(0.0));
            for (i, &t) in times.iter().enumerate() {
                let f = motion.rigid_body_force(t, m, iz, s.xg.unwrap_or(0.0));
                for c in 0..3 {
                    ch[c][i] -= f[c];
                }
            }
        }
        let csv = record_csv(&motion, &times, &ch, opts, (fscale, mscale));
        let id = format!("{}-{}", opts.config, p.id);
        let file = format!("{}.csv", crate::core::strict::file_stem(&id));
        let fpath = out.join(&file);
        write_atomic(&fpath, csv.as_bytes()).map_err(io(&fpath))?;
        let run = run_entry(p, &id, &file, omega, opts);
        runs_json.push(run);
    }
    if runs_json.is_empty() {
        return Err(SynthError::Options(
            "no plan row matches the chosen speed".into(),
        ));
    }
    let manifest = json!({
        "name": if opts.name.is_empty() { coefficients.name.clone() } else { opts.name.clone() },
        "ship": coefficients.ship,
        "reference_speed": u0,
        "runs": runs_json,
    });
    let mpath = out.join("campaign.json");
    let text = serde_json::to_string_pretty(&manifest).expect("json");
    write_atomic(&mpath, text.as_bytes()).map_err(io(&mpath))?;
    Ok(mpath)
}

/// One virtual record as CSV text: time and the three channels, in the solver frame
/// and scaled to kN where asked.
fn record_csv(
    motion: &Motion,
    times: &[f64],
    ch: &[Vec<f64>; 3],
    opts: &SynthOptions,
    (fscale, mscale): (f64, f64),
) -> String {
    let mut csv = String::new();
    let cols = &opts.columns;
    let _ = writeln!(csv, "{},{},{},{}", cols[0], cols[1], cols[2], cols[3]);
    for (i, &t) in times.iter().enumerate() {
        let (x, y, nn) = if opts.solver_frame {
            motion.ship_to_solver(t, ch[0][i], ch[1][i], ch[2][i])
        } else {
            (ch[0][i], ch[1][i], ch[2][i])
        };
        let _ = writeln!(
            csv,
            "{},{},{},{}",
            t,
            format_value(x * fscale, opts.digits),
            format_value(y * fscale, opts.digits),
            format_value(nn * mscale, opts.digits)
        );
    }
    csv
}

/// The manifest entry of one virtual run.
fn run_entry(
    p: &PlannedRun,
    id: &str,
    file: &str,
    omega: f64,
    opts: &SynthOptions,
) -> serde_json::Value {
    let cols = &opts.columns;
    let mut amp = serde_json::Map::new();
    match p.kind {
        TestKind::Surge => {
            amp.insert("u".into(), json!(p.u_amp));
        }
        TestKind::Sway => {
            amp.insert("v".into(), json!(p.v_amp));
        }
        TestKind::Yaw => {
            amp.insert("r".into(), json!(p.r_amp));
        }
        TestKind::SwayYaw => {
            amp.insert("v".into(), json!(p.v_amp));
            amp.insert("r".into(), json!(p.r_amp));
        }
    }
    let mut run = json!({
        "id": id,
        "config": opts.config,
        "test": p.kind.as_str(),
        "speed": p.speed,
        "omega": omega,
        "amplitude": amp,
        "file": file,
        "format": "csv",
        "columns": {"time": cols[0], "X": cols[1], "Y": cols[2], "N": cols[3]},
        "frame": if opts.solver_frame { "solver" } else { "ship" },
        "periods": opts.analysed_periods,
    });
    if opts.forces_total {
        run["forces"] = json!("total");
    }
    if opts.kilo {
        run["units"] = json!({"force": "kN", "moment": "kN*m"});
    }
    run
}
