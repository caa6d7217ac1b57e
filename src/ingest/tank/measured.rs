//! The motion a PMM actually made, from its logged channels (sway position `y`, yaw
//! angle `psi`, carriage speed `u`, or the velocities `v`, `r`).
//!
//! ω is the least-squares frequency of the test's reference channel (`u` for surge,
//! `y`/`v` for sway, `psi`/`r` for yaw and sway-yaw): Gauss–Newton on ω with the
//! Fourier coefficients projected out (variable projection), over the same window
//! as the forces (the last whole periods at the record's end), starting from the
//! manifest's ω. Every channel is then fitted by the same order-3 series over that
//! window, and the velocities of Tab. 5.3 follow from the fitted series on a uniform
//! grid of one period: `r = ψ̇`, and `v = ẏ cos ψ − U sin ψ` (the inverse of
//! Eq. 5.18; `v = ẏ` in pure sway). Phase zero is where the reference velocity's
//! fundamental peaks (`q = q̂ cos θ`; with the sign of the manifest's amplitude).
//!
//! Standard errors are linearized for white residuals: ω's from the Gauss–Newton
//! normal equation, the amplitudes' and phase's from the fundamental's coefficients.

use crate::core::fourier::{self, Basis, FourierSeries};
use crate::core::motion::{Motion, TestKind};
use crate::ingest::tank::spec::{MotionKey, MotionSource};
use std::f64::consts::PI;

/// The order of the series the motion channels are fitted with.
pub const ORDER: usize = 3;

/// The checks of spec §2 on measured motion: ω within 0.5 %, amplitudes within 2 %,
/// phase within 0.5°, harmonics 2 and 3 within 2 % of the fundamental, the sway-yaw
/// phase of v against r within 1° of Tab. 5.3.
pub const LIMITS: MotionLimits = MotionLimits {
    omega: 0.005,
    amplitude: 0.02,
    phase_deg: 0.5,
    harmonic: 0.02,
    relative_phase_deg: 1.0,
};

/// Above this residual (a fraction of the fundamental's RMS) a motion channel is not
/// one oscillation at ω, and is refused.
pub const MAX_RESIDUAL: f64 = 0.05;

/// Tolerances of the measured-against-nominal checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Relative ω difference.
    pub omega: f64,
    /// Relative amplitude difference.
    pub amplitude: f64,
    /// Phase difference \[deg\].
    pub phase_deg: f64,
    /// 2nd or 3rd harmonic over the fundamental.
    pub harmonic: f64,
    /// Sway-yaw: phase of v against r, off Tab. 5.3 \[deg\].
    pub relative_phase_deg: f64,
}

/// A measured value with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The value (SI).
    pub value: f64,
    /// Its standard error.
    pub se: f64,
}

/// What the motion channels say.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredMotion {
    /// The motion of Tab. 5.3 with the measured ω, amplitudes and phase zero.
    pub motion: Motion,
    /// Whether the identification uses it (`motion_source` measured).
    pub used: bool,
    /// ω \[rad/s\].
    pub omega: Estimate,
    /// Phase zero \[s, the record's clock\].
    pub phase_time: Estimate,
    /// Velocity amplitudes by name (`u` \[m/s\], `v` \[m/s\], `r` \[rad/s\]).
    pub amplitudes: Vec<(&'static str, Estimate)>,
    /// The mean carriage speed \[m/s\], when `u` is logged.
    pub speed: Option<Estimate>,
    /// Per velocity: harmonics 2 and 3 over the fundamental.
    pub harmonics: Vec<(&'static str, [f64; 2])>,
    /// Sway-yaw: phase of v against r, off Tab. 5.3 \[deg\].
    pub relative_phase_deg: Option<f64>,
    /// The checks that failed, for people.
    pub warnings: Vec<String>,
}

impl MeasuredMotion {
    /// The values used and their standard errors, for the diagnostics file.
    pub fn to_json(&self) -> serde_json::Value {
        let amplitudes: serde_json::Map<String, serde_json::Value> = self
            .amplitudes
            .iter()
            .map(|(k, e)| (k.to_string(), serde_json::json!(e)))
            .collect();
        let harmonics: serde_json::Map<String, serde_json::Value> = self
            .harmonics
            .iter()
            .map(|(k, h)| {
                (
                    k.to_string(),
                    serde_json::json!({"second": h[0], "third": h[1]}),
                )
            })
            .collect();
        serde_json::json!({
            "used": self.used,
            "omega": self.omega,
            "phase_time": self.phase_time,
            "amplitude": amplitudes,
            "speed": self.speed,
            "harmonics": harmonics,
            "relative_phase_deg": self.relative_phase_deg,
        })
    }
}

/// Fitted channels of one window.
struct Fitted {
    omega: f64,
    se_omega: f64,
    t_end: f64,
    /// Per channel: its series and the standard error of its fundamental's amplitude.
    series: Vec<(MotionKey, FourierSeries, f64)>,
}

/// Why a run's motion cannot be measured from its motion channels.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{problem}")]
pub struct MotionProblem {
    /// What is wrong (the channel, and why its fit fails), with the fix.
    pub problem: crate::core::problem::Problem,
}

/// A problem found on the way, its fix kept.
impl From<crate::core::problem::Problem> for MotionProblem {
    fn from(problem: crate::core::problem::Problem) -> Self {
        MotionProblem { problem }
    }
}

/// The readers' helpers say what is wrong as text.
impl From<String> for MotionProblem {
    fn from(problem: String) -> Self {
        MotionProblem {
            problem: problem.into(),
        }
    }
}

/// Measures the motion of a run from its motion channels (SI, sampled at `time`).
///
/// # Errors
/// [`MotionProblem`] when a motion channel does not oscillate at one frequency near the manifest's ω, or is too short for the periods.
pub fn measure(
    time: &[f64],
    channels: &[(MotionKey, Vec<f64>)],
    nominal: &Motion,
    periods: usize,
    phase_given: bool,
    source: MotionSource,
) -> Result<MeasuredMotion, MotionProblem> {
    let kind = nominal.kind;
    let reference = match kind {
        TestKind::Surge => [MotionKey::U, MotionKey::U],
        TestKind::Sway => [MotionKey::Y, MotionKey::V],
        TestKind::Yaw | TestKind::SwayYaw => [MotionKey::Psi, MotionKey::R],
    };
    let primary = channels
        .iter()
        .find(|(k, _)| reference.contains(k))
        .ok_or_else(|| String::from("the test's reference motion channel is not mapped"))?;
    let fitted = fit_all(time, channels, primary, nominal.omega, periods)?;
    let w = fitted.omega;
    let grid = 256usize;
    let period = 2.0 * PI / w;
    let ts: Vec<f64> = (0..grid)
        .map(|j| fitted.t_end - period + (j as f64 + 0.5) * period / grid as f64)
        .collect();
    let get = |k: MotionKey| fitted.series.iter().find(|s| s.0 == k);
    let value = |s: &FourierSeries, t: f64| s.eval(t);
    let rate = |s: &FourierSeries, t: f64| derivative(s, t);
    let psi: Vec<f64> = ts
        .iter()
        .map(|&t| match (get(MotionKey::Psi), get(MotionKey::R)) {
            (Some(s), _) => value(&s.1, t) - s.1.a0,
            (None, Some(s)) => integral(&s.1, t),
            _ => 0.0,
        })
        .collect();
    let r: Vec<f64> = ts
        .iter()
        .map(|&t| match (get(MotionKey::Psi), get(MotionKey::R)) {
            (Some(s), _) => rate(&s.1, t),
            (None, Some(s)) => value(&s.1, t),
            _ => 0.0,
        })
        .collect();
    let u0 = nominal.speed;
    let v: Vec<f64> = ts
        .iter()
        .zip(&psi)
        .map(|(&t, &p)| match (get(MotionKey::Y), get(MotionKey::V)) {
            (Some(s), _) => rate(&s.1, t) * p.cos() - u0 * p.sin(),
            (None, Some(s)) => value(&s.1, t),
            _ => 0.0,
        })
        .collect();
    let du: Vec<f64> = match get(MotionKey::U) {
        Some(s) => ts.iter().map(|&t| value(&s.1, t) - s.1.a0).collect(),
        None => vec![0.0; grid],
    };
    let q = match kind {
        TestKind::Surge => &du,
        TestKind::Sway => &v,
        _ => &r,
    };
    let h = harmonics(&ts, q, w);
    let amp = h[0].0.hypot(h[0].1);
    let nominal_amp = match kind {
        TestKind::Surge => nominal.u_amp,
        TestKind::Sway => nominal.v_amp,
        _ => nominal.r_amp,
    };
    let phi = h[0].1.atan2(h[0].0) + if nominal_amp < 0.0 { PI } else { 0.0 };
    let signed = amp * nominal_amp.signum();
    let t0 = nominal.phase_time + wrap(phi / w - nominal.phase_time, period);
    let key_se = reference_se(&fitted, primary.0);
    let mut out = Assembly {
        kind,
        w,
        t0,
        ts: &ts,
        nominal,
        phase_given,
        warnings: Vec::new(),
    };
    Ok(out.finish(&fitted, signed, amp, key_se, (&v, &r, &du), source)?)
}

/// The checks and the measured motion, once ω, phase zero and the reference
/// amplitude are known.
struct Assembly<'a> {
    kind: TestKind,
    w: f64,
    t0: f64,
    ts: &'a [f64],
    nominal: &'a Motion,
    phase_given: bool,
    warnings: Vec<String>,
}

impl Assembly<'_> {
    fn finish(
        &mut self,
        fitted: &Fitted,
        signed: f64,
        amp: f64,
        (se_coef, position): (f64, bool),
        (v, r, du): (&[f64], &[f64], &[f64]),
        source: MotionSource,
    ) -> Result<MeasuredMotion, String> {
        let (w, t0, n) = (self.w, self.t0, self.nominal);
        // q̂ = ω·(position amplitude) for a position channel, so ω's error adds.
        let (se_amp, se_ratio) = if position {
            ((se_coef * w).hypot(amp / w * fitted.se_omega), w)
        } else {
            (se_coef, 1.0)
        };
        let se_phase = se_coef * se_ratio / amp.max(f64::MIN_POSITIVE) / w;
        let est = |value, se| Estimate { value, se };
        let mut rel = None;
        let (mut amplitudes, mut harm) = (Vec::new(), Vec::new());
        if self.kind == TestKind::SwayYaw {
            let (cin, sin) = project(self.ts, v, w, t0);
            let lateral = fitted
                .series
                .iter()
                .find(|s| matches!(s.0, MotionKey::Y | MotionKey::V))
                .expect("a sway-yaw run maps y or v");
            let scale = if lateral.0 == MotionKey::Y { w } else { 1.0 };
            let expected = if n.v_amp < 0.0 { PI } else { 0.0 };
            let off = wrap(sin.atan2(cin) - expected, 2.0 * PI).to_degrees();
            rel = Some(off);
            amplitudes.push(("v", est(cin.signum() * cin.hypot(sin), lateral.2 * scale)));
            harm.push(("v", ratios(self.ts, v, w)));
            if off.abs() > LIMITS.relative_phase_deg {
                self.warnings.push(format!(
                    "the measured sway velocity leads the yaw rate by {}° where Tab. 5.3 has them in phase (more than {}°): the combined motion is not the one the sway-yaw analysis assumes",
                    sig3(off),
                    LIMITS.relative_phase_deg
                ));
            }
        }
        // The reference velocity: Δu in surge, v in sway, r in yaw and sway-yaw.
        let (name, q) = match self.kind {
            TestKind::Surge => ("u", du),
            TestKind::Sway => ("v", v),
            _ => ("r", r),
        };
        amplitudes.push((name, est(signed, se_amp)));
        harm.push((name, ratios(self.ts, q, w)));
        let amplitude = |k: &str| {
            amplitudes
                .iter()
                .find(|a| a.0 == k)
                .map_or(0.0, |a| a.1.value)
        };
        let (ua, va, ra) = (amplitude("u"), amplitude("v"), amplitude("r"));
        self.check(&amplitudes, &harm);
        let speed = fitted
            .series
            .iter()
            .find(|s| s.0 == MotionKey::U)
            .map(|s| est(s.1.a0, s.2 / 2f64.sqrt()));
        if let Some(s) = speed.filter(|s| (s.value / n.speed - 1.0).abs() > LIMITS.omega) {
            self.warnings.push(format!(
                "the logged carriage speed averages {} m/s against the manifest's {} m/s (more than {} % apart)",
                sig6(s.value),
                crate::core::text::num(n.speed),
                100.0 * LIMITS.omega
            ));
        }
        Ok(MeasuredMotion {
            motion: Motion::new(self.kind, n.speed, w, t0, ua, va, ra),
            used: source == MotionSource::Measured,
            omega: est(w, fitted.se_omega),
            phase_time: est(t0, se_phase),
            amplitudes,
            speed,
            harmonics: harm,
            relative_phase_deg: rel,
            warnings: std::mem::take(&mut self.warnings),
        })
    }

    /// The measured-against-manifest checks and the harmonic check.
    fn check(
        &mut self,
        amplitudes: &[(&'static str, Estimate)],
        harm: &[(&'static str, [f64; 2])],
    ) {
        let (w, n) = (self.w, self.nominal);
        if (w / n.omega - 1.0).abs() > LIMITS.omega {
            self.warnings.push(format!(
                "the measured ω = {} rad/s differs from the manifest's {} rad/s by {} % (more than {} %)",
                sig6(w),
                sig6(n.omega),
                sig3(100.0 * (w / n.omega - 1.0)),
                100.0 * LIMITS.omega
            ));
        }
        for (name, e) in amplitudes {
            let given = match *name {
                "u" => n.u_amp,
                "v" => n.v_amp,
                _ => n.r_amp,
            };
            if given != 0.0 && (e.value / given - 1.0).abs() > LIMITS.amplitude {
                let unit = if *name == "r" { "rad/s" } else { "m/s" };
                self.warnings.push(format!(
                    "the measured amplitude {name} = {} {unit} differs from the manifest's {} {unit} by {} % (more than {} %)",
                    sig6(e.value),
                    sig6(given),
                    sig3(100.0 * (e.value / given - 1.0)),
                    100.0 * LIMITS.amplitude
                ));
            }
        }
        if self.phase_given {
            let off = wrap(w * (self.t0 - n.phase_time), 2.0 * PI).to_degrees();
            if off.abs() > LIMITS.phase_deg {
                self.warnings.push(format!(
                    "the measured phase zero is at t = {} s, {}° from the manifest's phase_time {} s (more than {}°)",
                    sig6(self.t0),
                    sig3(off),
                    sig6(n.phase_time),
                    LIMITS.phase_deg
                ));
            }
        }
        for (name, [h2, h3]) in harm {
            if h2.max(*h3) > LIMITS.harmonic {
                self.warnings.push(format!(
                    "the measured {name} holds a 2nd harmonic of {} % and a 3rd of {} % of its fundamental (more than {} %): the mechanism is not moving harmonically, and Tab. 5.5 assumes it is",
                    sig3(100.0 * h2),
                    sig3(100.0 * h3),
                    100.0 * LIMITS.harmonic
                ));
            }
        }
    }
}

/// ω from the reference channel, then every channel's series at that ω.
fn fit_all(
    time: &[f64],
    channels: &[(MotionKey, Vec<f64>)],
    primary: &(MotionKey, Vec<f64>),
    omega0: f64,
    periods: usize,
) -> Result<Fitted, crate::core::problem::Problem> {
    let (w, se_omega) = frequency(time, &primary.1, omega0, periods)
        .map_err(|e| e.map(|what| format!("motion channel `{}`: {what}", primary.0.name())))?;
    let win = fourier::window(time, w, periods).map_err(|e| e.to_string())?;
    let t = &time[win.clone()];
    let basis = Basis::new(t, w, 0.0, ORDER).map_err(|e| e.to_string())?;
    // One oscillation is checked over the last two periods, or the whole record when
    // shorter (a pure oscillation fits any stretch): over one period a series of
    // order 3 absorbs much of a second tone.
    let end = time[time.len() - 1];
    let span = (2.0f64.max(periods as f64) * 2.0 * PI / w).min(end - time[0]);
    let long = time.partition_point(|&x| x < end - span * (1.0 + 1e-9))..time.len();
    let long_basis = Basis::new(&time[long.clone()], w, 0.0, ORDER).map_err(|e| e.to_string())?;
    let mut series = Vec::new();
    for (k, y) in channels {
        let fit = basis
            .fit(0..t.len(), &y[win.clone()], w, 0.0)
            .map_err(|e| e.to_string())?;
        let amp = fit.series.cos_coef(1).hypot(fit.series.sin_coef(1));
        let wide = long_basis
            .fit(0..long.len(), &y[long.clone()], w, 0.0)
            .map_err(|e| e.to_string())?;
        let rel =
            fit.residual_rms.max(wide.residual_rms) / (amp / 2f64.sqrt()).max(f64::MIN_POSITIVE);
        // The carriage speed of a run that does not surge is only its mean.
        let oscillates = *k != MotionKey::U || primary.0 == MotionKey::U;
        if oscillates && rel > MAX_RESIDUAL {
            return Err(crate::core::problem::Problem::new(format!("motion channel `{}` does not oscillate at one frequency: at the best ω = {} rad/s an order-{ORDER} series leaves {} % of its oscillation (more than {} %)",
                k.name(),
                sig6(w),
                sig3(100.0 * rel),
                100.0 * MAX_RESIDUAL
            ), "check the channel and its mapping in `motion`"));
        }
        let se = fit.standard_errors();
        series.push((*k, fit.series, se[1].hypot(se[2]) / 2f64.sqrt()));
    }
    Ok(Fitted {
        omega: w,
        se_omega,
        t_end: *t.last().expect("a window holds samples"),
        series,
    })
}

/// The least-squares frequency of `y` near `omega0` and its standard error.
fn frequency(
    time: &[f64],
    y: &[f64],
    omega0: f64,
    periods: usize,
) -> Result<(f64, f64), crate::core::problem::Problem> {
    let mut w = omega0;
    let mut last_window = None;
    for _ in 0..60 {
        let win = fourier::window(time, w, periods).map_err(|e| e.to_string())?;
        let t = &time[win.clone()];
        let ys = &y[win.clone()];
        let tc = 0.5 * (t[0] + t[t.len() - 1]);
        let basis = Basis::new(t, w, tc, ORDER).map_err(|e| e.to_string())?;
        let fit = basis
            .fit(0..t.len(), ys, w, tc)
            .map_err(|e| e.to_string())?;
        let s = &fit.series;
        let g: Vec<f64> = t
            .iter()
            .map(|&ti| {
                let th = w * (ti - tc);
                (1..=ORDER)
                    .map(|k| {
                        let kf = k as f64;
                        let (sn, cs) = (kf * th).sin_cos();
                        kf * (ti - tc) * (-s.cos_coef(k) * sn + s.sin_coef(k) * cs)
                    })
                    .sum()
            })
            .collect();
        let gfit = basis
            .fit(0..t.len(), &g, w, tc)
            .map_err(|e| e.to_string())?;
        let (mut num, mut den) = (0.0, 0.0);
        for (i, &ti) in t.iter().enumerate() {
            let gp = g[i] - gfit.series.eval(ti);
            num += gp * (ys[i] - s.eval(ti));
            den += gp * gp;
        }
        if den.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err("it does not oscillate (no frequency can be fitted)".into());
        }
        let step = num / den;
        w += step;
        if !(w.is_finite() && (w / omega0 - 1.0).abs() < 0.25) {
            return Err(crate::core::problem::Problem::new(
                format!(
                    "it does not oscillate near the manifest's ω = {} rad/s (the fit leaves ±25 %)",
                    crate::core::text::num(omega0)
                ),
                "check the channel, or ω",
            ));
        }
        let same = last_window.as_ref() == Some(&win);
        last_window = Some(win);
        if step.abs() <= 1e-13 * w && same {
            return Ok((w, (fit.sigma2 / den).sqrt()));
        }
    }
    Err("the frequency fit does not settle (the channel holds more than one oscillation)".into())
}

/// The standard error of the reference's fundamental coefficient, and whether the
/// channel is a position (its velocity amplitude is then ω times its own).
fn reference_se(f: &Fitted, key: MotionKey) -> (f64, bool) {
    let s = f
        .series
        .iter()
        .find(|s| s.0 == key)
        .expect("the reference is fitted");
    (s.2, matches!(key, MotionKey::Y | MotionKey::Psi))
}

/// dS/dt of a series.
fn derivative(s: &FourierSeries, t: f64) -> f64 {
    let th = s.omega * (t - s.phase_time);
    (1..=s.order())
        .map(|k| {
            let kw = k as f64 * s.omega;
            let (sn, cs) = (k as f64 * th).sin_cos();
            kw * (-s.cos_coef(k) * sn + s.sin_coef(k) * cs)
        })
        .sum()
}

/// The zero-mean integral of a series' oscillating part.
fn integral(s: &FourierSeries, t: f64) -> f64 {
    let th = s.omega * (t - s.phase_time);
    (1..=s.order())
        .map(|k| {
            let kw = k as f64 * s.omega;
            let (sn, cs) = (k as f64 * th).sin_cos();
            (s.cos_coef(k) * sn - s.sin_coef(k) * cs) / kw
        })
        .sum()
}

/// Harmonics 1..3 `(a_k, b_k)` of samples on a uniform grid of one period (θ = ωt).
fn harmonics(ts: &[f64], q: &[f64], w: f64) -> [(f64, f64); 3] {
    [1.0, 2.0, 3.0].map(|k| project(ts, q, k * w, 0.0))
}

/// `(2/N Σ q cos ω(t − t0), 2/N Σ q sin ω(t − t0))`.
fn project(ts: &[f64], q: &[f64], w: f64, t0: f64) -> (f64, f64) {
    let n = ts.len() as f64;
    ts.iter().zip(q).fold((0.0, 0.0), |(a, b), (&t, &x)| {
        let (s, c) = (w * (t - t0)).sin_cos();
        (a + 2.0 / n * x * c, b + 2.0 / n * x * s)
    })
}

/// Harmonics 2 and 3 over the fundamental.
fn ratios(ts: &[f64], q: &[f64], w: f64) -> [f64; 2] {
    let h = harmonics(ts, q, w);
    let f = h[0].0.hypot(h[0].1).max(f64::MIN_POSITIVE);
    [h[1].0.hypot(h[1].1) / f, h[2].0.hypot(h[2].1) / f]
}

/// `x` wrapped into (−p/2, p/2].
fn wrap(x: f64, p: f64) -> f64 {
    x - p * (x / p).round()
}

fn sig3(x: f64) -> String {
    crate::core::text::num_sig(x, 3)
}

fn sig6(x: f64) -> String {
    crate::core::text::num_sig(x, 6)
}
