//! The runs that cover what the maneuvers reach: surge, sway, yaw and sway-yaw at
//! `amplitudes` amplitudes each (the multiple-run method) and at every carriage speed
//! (the surge-coupled terms), ω′ inside the ITTC range and raised where the PMM's
//! displacement limits ask, each run checked against the facility: the PMM's amplitude
//! and frequency, the tank's length and width, the carriage's speed; for CFD the time
//! step and the cost. A limit that no allowed run can meet is an error that names the
//! maneuver, the variable and how far; a limit met by giving something up (a transient
//! period dropped) is a named compromise.

use super::error::PlanError;
use super::reach::Reach;
use super::spec::{Facility, PlanSpec, Tank, OMEGA_PRIME_RANGE};
use crate::core::motion::{Motion, TestKind};
use crate::core::text::num_sig;
use serde::Serialize;
use std::f64::consts::PI;

/// The surge amplitude û′ = û/U0 of the surge runs at the largest amplitude.
pub const SURGE_AMPLITUDE: f64 = 0.1;

/// The smallest amplitudes planned (v′, r′): below them the forces are lost in the noise
/// of a real record.
pub const MIN_AMPLITUDE: (f64, f64) = (0.05, 0.1);

/// The envelope the runs must cover, in the prime system of U0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    /// Δu′ range.
    pub du: [f64; 2],
    /// Largest |v′|.
    pub v: f64,
    /// Largest |r′|.
    pub r: f64,
    /// v′/r′ of the sway-yaw runs: the turn's own sway at its largest yaw rate.
    pub v_per_r: f64,
    /// Which maneuver sets each of Δu′, v′ and r′.
    pub set_by: [String; 3],
}

impl Target {
    /// The envelope as a coefficient file's validity (spec §3): Δu′, ±v′, ±r′.
    pub fn validity(&self) -> crate::coefficients::Validity {
        crate::coefficients::Validity {
            u: Some(self.du),
            v: Some([-self.v, self.v]),
            r: Some([-self.r, self.r]),
            d: None,
        }
    }
}

/// One planned run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedRun {
    /// Run id (also the stem of its files).
    pub id: String,
    /// Test.
    pub test: TestKind,
    /// Carriage speed \[m/s\].
    pub speed_ms: f64,
    /// ω \[rad/s\].
    pub omega_rads: f64,
    /// ω′ = ωL/U.
    pub omega_prime: f64,
    /// û, v̂ \[m/s\], r̂ \[rad/s\].
    pub amplitude: [f64; 3],
    /// The PMM's displacement amplitudes: x̂, ŷ \[m\] (the path's largest |y| for yaw),
    /// ψ̂ \[deg\].
    pub displacement: [f64; 3],
    /// Whole periods: smooth start, transient, analysed.
    pub periods: [usize; 3],
    /// Duration of the motion \[s\].
    pub duration_s: f64,
    /// Tank: the carriage's run, acceleration and stop included \[m\].
    pub run_length_m: Option<f64>,
    /// Tank: the run's time, accelerating and stopping at an even rate included, and
    /// the wait before the next \[s\].
    pub tank_time_s: Option<f64>,
    /// CFD: core-hours of the run.
    pub core_hours: Option<f64>,
    /// What was given up to fit the facility.
    pub compromises: Vec<String>,
}

impl PlannedRun {
    /// The run's motion (phase zero at t = 0).
    pub fn motion(&self) -> Motion {
        let [u, v, r] = self.amplitude;
        Motion::new(self.test, self.speed_ms, self.omega_rads, 0.0, u, v, r)
    }
}

/// The envelope to cover: what the maneuvers reach, with the margin.
pub fn target(reach: &[Reach], margin: f64) -> Target {
    let grow = 1.0 + margin;
    let pick = |f: &dyn Fn(&Reach) -> f64| {
        reach
            .iter()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .map_or((0.0, String::new()), |r| (f(r), r.maneuver.clone()))
    };
    let (du_lo, by_u) = pick(&|r: &Reach| -r.du[0]);
    let (du_hi, _) = pick(&|r: &Reach| r.du[1]);
    let (v, by_v) = pick(&|r: &Reach| r.v);
    let (r, by_r) = pick(&|r: &Reach| r.r);
    let at_r = reach.iter().find(|x| x.maneuver == by_r);
    let v_per_r = at_r.map_or(0.0, |x| if x.r > 0.0 { x.v_at_r / x.r } else { 0.0 });
    Target {
        du: [-grow * du_lo.max(0.0), grow * du_hi.max(0.0)],
        v: (grow * v).max(MIN_AMPLITUDE.0),
        r: (grow * r).max(MIN_AMPLITUDE.1),
        v_per_r,
        set_by: [by_u, by_v, by_r],
    }
}

/// The shape of a campaign: how many speeds, amplitudes and combined runs, the largest
/// amplitude of each test in the prime system of U0, and ω′. The plan's standard design
/// is [`Layout::standard`]; the run budget's search ([`super::optimise`]) varies it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Layout {
    /// Carriage speeds \[m/s\], U0 first.
    pub speeds_ms: Vec<f64>,
    /// Amplitudes of each surge, sway and yaw test per speed (1: the single-run method).
    pub amplitudes: usize,
    /// Sway-yaw runs per speed, each its own v̂/r̂ (at least 2 to separate T_rrv from
    /// T_vvr).
    pub combined: usize,
    /// û′ = û/U0 of the largest surge run.
    pub surge: f64,
    /// v′ of the largest sway run.
    pub sway: f64,
    /// r′ = r̂L/U0 of the largest yaw run and of every sway-yaw run.
    pub yaw: f64,
    /// Target ω′ (raised where a PMM limit asks).
    pub omega_prime: f64,
}

impl Layout {
    /// The plan's own design: `amplitudes` amplitudes of every test up to the envelope's
    /// edge, û′ = [`SURGE_AMPLITUDE`], at the plan's speeds.
    pub fn standard(spec: &PlanSpec, u0: f64, t: &Target) -> Layout {
        Layout {
            speeds_ms: speeds(spec, u0, t, SURGE_AMPLITUDE, 3),
            amplitudes: spec.amplitudes,
            combined: spec.amplitudes,
            surge: SURGE_AMPLITUDE,
            sway: t.v,
            yaw: t.r,
            omega_prime: spec.omega_prime,
        }
    }

    /// The runs of the layout.
    pub fn runs(&self) -> usize {
        self.speeds_ms.len() * (3 * self.amplitudes + self.combined)
    }
}

/// The carriage speeds: the plan's, or U0 and, where the maneuvers slow the ship
/// beyond what surge runs of û′ = `surge` cover, `count − 1` more evenly down to the
/// lowest speed they reach (rounded to 0.01 m/s).
pub fn speeds(spec: &PlanSpec, u0: f64, t: &Target, surge: f64, count: usize) -> Vec<f64> {
    if !spec.speeds_ms.is_empty() {
        let mut s = spec.speeds_ms.clone();
        if !s.iter().any(|&x| crate::core::motion::same_speed(x, u0)) {
            s.push(u0);
        }
        s.sort_by(|a, b| b.total_cmp(a));
        return s;
    }
    let low = 1.0 + t.du[0] + surge;
    if low >= 1.0 - 1e-9 || count < 2 {
        return vec![u0];
    }
    let round = |x: f64| (x * 100.0).round() / 100.0;
    let mut s = vec![u0];
    for i in 1..count {
        let x = round(u0 * (1.0 - (1.0 - low) * i as f64 / (count - 1) as f64));
        if !s.iter().any(|&y| crate::core::motion::same_speed(x, y)) {
            s.push(x);
        }
    }
    s
}

/// The runs of the plan's standard design ([`Layout::standard`]).
///
/// # Errors
/// [`PlanError::Unreachable`] where no run the facility allows covers the target.
pub fn design(spec: &PlanSpec, u0: f64, t: &Target) -> Result<Vec<PlannedRun>, PlanError> {
    design_layout(spec, u0, t, &Layout::standard(spec, u0, t))
}

/// The runs of `layout`: at each speed, the surge, sway and yaw tests at `amplitudes`
/// even steps up to their largest amplitude, and `combined` sway-yaw runs.
///
/// # Errors
/// [`PlanError::Unreachable`] where no run the facility allows gets there.
pub fn design_layout(
    spec: &PlanSpec,
    u0: f64,
    t: &Target,
    layout: &Layout,
) -> Result<Vec<PlannedRun>, PlanError> {
    let l = spec.tested_lpp();
    let (n, c) = (layout.amplitudes, layout.combined);
    let r_top = layout.yaw * u0 / l;
    // The combined runs hold the largest r′ and step v′ along the turn's own v′/r′ (at
    // least the largest v′): each a different ratio v̂/r̂, which the sway-yaw
    // subtraction needs to separate T_rrv from T_vvr (Tab. 6.1).
    let combined = t.v_per_r.signum() * (t.v_per_r.abs() * layout.yaw).max(layout.sway);
    let mut runs = Vec::new();
    for &speed in &layout.speeds_ms {
        for k in 1..=n.max(c) {
            let f = k as f64 / n as f64;
            let g = k as f64 / c as f64;
            for (test, amp, planned) in [
                (
                    TestKind::Surge,
                    [f * layout.surge * u0, 0.0, 0.0],
                    k <= n && layout.surge > 0.0,
                ),
                (TestKind::Sway, [0.0, f * layout.sway * u0, 0.0], k <= n),
                (TestKind::Yaw, [0.0, 0.0, f * r_top], k <= n),
                (
                    TestKind::SwayYaw,
                    [0.0, g * combined * u0, r_top],
                    k <= c && t.v_per_r != 0.0,
                ),
            ] {
                if !planned {
                    continue;
                }
                let id = format!("{test}-{k}-U{}", fmt_speed(speed));
                runs.push(plan_run(spec, t, id, test, speed, amp, layout.omega_prime)?);
            }
        }
    }
    Ok(runs)
}

fn fmt_speed(u: f64) -> String {
    let s = format!("{u:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The displacement amplitudes of a motion: x̂, the largest |y_s|, ψ̂ \[deg\].
fn displacement(m: &Motion) -> [f64; 3] {
    let n = 256;
    let y = (0..n)
        .map(|i| m.origin_in_solver(m.period() * i as f64 / n as f64).1.abs())
        .fold(0.0, f64::max);
    [m.u_amp / m.omega, y, (m.r_amp / m.omega).to_degrees()]
}

fn plan_run(
    spec: &PlanSpec,
    t: &Target,
    id: String,
    test: TestKind,
    speed: f64,
    amp: [f64; 3],
    omega_prime: f64,
) -> Result<PlannedRun, PlanError> {
    let l = spec.tested_lpp();
    let mut omega = omega_prime * speed / l;
    let mut compromises = Vec::new();
    if let Facility::Tank(tank) = &spec.facility {
        if speed > tank.carriage_speed_max_ms {
            return Err(unreachable(
                t,
                test,
                format!(
                    "the carriage speed {} m/s is beyond the carriage's {} m/s",
                    num_sig(speed, 3),
                    num_sig(tank.carriage_speed_max_ms, 3)
                ),
            ));
        }
        omega = pmm_omega(spec, tank, t, test, speed, amp, omega)?;
    }
    let motion = Motion::new(test, speed, omega, 0.0, amp[0], amp[1], amp[2]);
    let period = motion.period();
    let displacement = displacement(&motion);
    let duration = |p: &[usize; 3]| period * p.iter().sum::<usize>() as f64;
    let mut periods = spec.periods;
    let (mut run_length_m, mut core_hours, mut tank_time_s) = (None, None, None);
    match &spec.facility {
        Facility::Tank(tank) => {
            let fixed = tank.acceleration_length_m + tank.stopping_length_m;
            let length = |p: &[usize; 3]| fixed + speed * duration(p);
            for (k, what) in [(1, "the transient period"), (0, "the smooth start")] {
                if length(&periods) > tank.length_m && periods[k] > 0 {
                    periods[k] = 0;
                    compromises.push(format!("{what} dropped to fit the tank's length"));
                }
            }
            if length(&periods) > tank.length_m {
                return Err(unreachable(t, test, format!(
                    "a run at {} m/s with {} analysed period(s) of {} s needs {} m of tank, {} m more than its {} m",
                    num_sig(speed, 3),
                    periods[2],
                    num_sig(period, 3),
                    num_sig(length(&periods), 4),
                    num_sig(length(&periods) - tank.length_m, 3),
                    num_sig(tank.length_m, 4)
                )));
            }
            let lateral = displacement[1] + 0.5 * spec.tested_beam();
            if lateral > 0.5 * tank.width_m {
                return Err(unreachable(t, test, format!(
                    "the ship's side moves {} m off the centreline, beyond the tank's half width {} m",
                    num_sig(lateral, 3),
                    num_sig(0.5 * tank.width_m, 3)
                )));
            }
            run_length_m = Some(length(&periods));
            tank_time_s = Some(
                2.0 * (tank.acceleration_length_m + tank.stopping_length_m) / speed
                    + duration(&periods)
                    + tank.wait_s,
            );
        }
        Facility::Cfd(c) => {
            core_hours = Some(duration(&periods) * c.core_hours_per_simulated_s);
        }
    }
    Ok(PlannedRun {
        id,
        test,
        speed_ms: speed,
        omega_rads: omega,
        omega_prime: omega * l / speed,
        amplitude: amp,
        displacement,
        periods,
        duration_s: duration(&periods),
        run_length_m,
        tank_time_s,
        core_hours,
        compromises,
    })
}

/// ω of a PMM run: the target, raised where a displacement would exceed the PMM's
/// amplitude, checked against its frequency and the ITTC range.
fn pmm_omega(
    spec: &PlanSpec,
    tank: &Tank,
    t: &Target,
    test: TestKind,
    speed: f64,
    amp: [f64; 3],
    target: f64,
) -> Result<f64, PlanError> {
    let l = spec.tested_lpp();
    let psi_max = tank.yaw_amplitude_max_deg.to_radians();
    let mut omega = target;
    if amp[0] > 0.0 {
        if tank.surge_amplitude_max_m <= 0.0 {
            return Err(unreachable(
                t,
                test,
                "the PMM has no surge oscillator (surge_amplitude_max_m is 0)".into(),
            ));
        }
        omega = omega.max(amp[0] / tank.surge_amplitude_max_m);
    }
    omega = omega.max(amp[2] / psi_max);
    // The lateral path (sway, or the yaw path) scales as 1/ω at fixed velocity
    // amplitudes: raise ω until it fits, a few times as the yaw path is not linear.
    for _ in 0..8 {
        let y = displacement(&Motion::new(
            test, speed, omega, 0.0, amp[0], amp[1], amp[2],
        ))[1];
        if y <= tank.sway_amplitude_max_m * (1.0 + 1e-12) {
            break;
        }
        omega *= y / tank.sway_amplitude_max_m * (1.0 + 1e-9);
    }
    let prime = omega * l / speed;
    let hz = omega / (2.0 * PI);
    if prime > OMEGA_PRIME_RANGE.1 || hz > tank.frequency_max_hz {
        let limit = if prime > OMEGA_PRIME_RANGE.1 {
            format!("ω′ {} beyond the ITTC bound 4", num_sig(prime, 3))
        } else {
            format!(
                "{} Hz beyond the PMM's {} Hz",
                num_sig(hz, 3),
                num_sig(tank.frequency_max_hz, 3)
            )
        };
        return Err(unreachable(
            t,
            test,
            format!(
                "to keep the motion inside the PMM's amplitudes at {} m/s it needs {limit}",
                num_sig(speed, 3)
            ),
        ));
    }
    Ok(omega)
}

fn unreachable(t: &Target, test: TestKind, why: String) -> PlanError {
    let (variable, needed, by) = match test {
        TestKind::Surge => ("Δu′", t.du[0], &t.set_by[0]),
        TestKind::Sway => ("v′", t.v, &t.set_by[1]),
        TestKind::Yaw | TestKind::SwayYaw => ("r′ = rL/U0", t.r, &t.set_by[2]),
    };
    PlanError::Unreachable {
        maneuver: by.clone(),
        variable: variable.into(),
        needed: num_sig(needed, 3),
        test: test.to_string(),
        why,
    }
}
