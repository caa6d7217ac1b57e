//! The crab: a ship at rest pushed sideways by its azimuth thrusters turned abeam and a
//! tunnel thruster that holds the heading, as a ship's joystick does.
//!
//! The azimuth thrusters that follow the steering are turned to 90° toward the side
//! and held there (those given a fixed angle or switched off keep it). The tunnel
//! thruster with the longest lever holds the heading: at every step its setting s is
//! chosen so that the yaw moment of the whole model at the state is the one of a
//! critically damped heading loop of period T,
//!
//! `N = −I (ω² ψ + 2ω r)`, ω = 2π/T, I the yaw entry of the mass matrix at rest,
//!
//! which is linear in s|s| (the thruster's force is s|s| Y_r f(U)); s is held over the
//! step and limited to ±1 (the run reports the share of it at the limit). The hull is
//! the low-speed model ([`crate::devices::low_speed`]), which a crab needs: the identified
//! derivatives are an expansion about U0.

use super::error::SimError;
use super::model::ShipModel;
use super::model::State;
use crate::coefficients::ThrusterMode;
use serde::Serialize;

/// A crab's heading hold.
#[derive(Debug, Clone)]
pub(super) struct CrabHold {
    /// The tunnel thruster that holds the heading.
    pub(super) device: usize,
    /// ω = 2π/T \[rad/s\].
    omega: f64,
    /// The yaw entry of the mass matrix at rest \[kg m²\].
    inertia: f64,
}

/// The model a crab runs on (azimuth thrusters abeam) and its heading hold; `side` +1
/// to starboard, −1 to port; `period` the heading loop's period \[s\].
pub(super) fn prepare(
    model: &ShipModel,
    side: f64,
    period: f64,
) -> Result<(ShipModel, CrabHold), SimError> {
    let need = |what: &str, fix: &str| SimError::options(format!("a crab needs {what}"), fix);
    if !(period.is_finite() && period > 0.0) {
        return Err(SimError::options(
            format!(
                "the crab's heading period is {} s",
                crate::core::text::num(period)
            ),
            "give a positive period (60 s, say)",
        ));
    }
    if model.low_speed.is_none() {
        return Err(need("a low-speed hull (`low_speed`): the identified derivatives are an expansion about U0 and do not hold at rest", "add a file with one, e.g. fixtures/osv-sim/low-speed.coefficients.json"));
    }
    if !model.thrusters.iter().any(|t| t.mode != ThrusterMode::Off) {
        return Err(need("a working azimuth thruster to push the ship sideways", "add `azimuth_thrusters` (e.g. fixtures/osv-sim/thrusters.coefficients.json) and leave at least one on"));
    }
    let device = holding_device(model).ok_or_else(|| {
        need(
            "a tunnel thruster away from the origin to hold the heading",
            "add `tunnel_thrusters` (`pmm thruster tunnel` writes them)",
        )
    })?;
    if !model.tunnel_commands[device].is_empty() {
        return Err(SimError::options(
            format!(
                "the crab sets tunnel thruster `{}` itself to hold the heading",
                model.tunnels[device].0.name
            ),
            "leave out its commands",
        ));
    }
    let m = abeam(model, side);
    let (mass, _) = m.system(0.0, 0.0, 0.0, 0.0);
    let inertia = mass[(2, 2)];
    if !(inertia.is_finite() && inertia > 0.0) {
        return Err(SimError::SingularMass { t: 0.0 });
    }
    let omega = std::f64::consts::TAU / period;
    Ok((
        m,
        CrabHold {
            device,
            omega,
            inertia,
        },
    ))
}

/// The model with its steered azimuth thrusters turned abeam toward `side` (+1
/// starboard), as a crab runs it.
pub fn abeam(model: &ShipModel, side: f64) -> ShipModel {
    let mut m = model.clone();
    for t in &mut m.thrusters {
        if t.mode == ThrusterMode::Steered {
            t.mode = ThrusterMode::Fixed(90.0 * side);
        }
    }
    m
}

/// The tunnel thruster a crab holds the heading with: the one with the longest lever
/// at rest (None: no tunnel thruster away from the origin).
pub fn holding_device(model: &ShipModel) -> Option<usize> {
    let lever = |k: usize| model.tunnels[k].0.at_speed(0.0).1.abs();
    (0..model.tunnels.len())
        .max_by(|a, b| lever(*a).total_cmp(&lever(*b)))
        .filter(|k| lever(*k) > 0.0)
}

/// The measures of a crab.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrabMetrics {
    /// Sway velocity toward the side at the end \[m/s\].
    pub crab_speed_m_s: f64,
    /// Time to 90 % of it \[s\].
    pub rise_time_s: Option<f64>,
    /// The sway velocity changed by less than 1 % over the last tenth of the run.
    pub steady: bool,
    /// Largest heading change \[deg\].
    pub heading_max_deg: f64,
    /// Heading change at the end \[deg\].
    pub heading_end_deg: f64,
    /// Distance made toward the side, earth axes \[m\].
    pub sideways_m: f64,
    /// Distance made ahead, earth axes \[m\].
    pub ahead_m: f64,
    /// The tunnel thruster holding the heading.
    pub hold_device: String,
    /// Its setting at the end.
    pub hold_setting_end: f64,
    /// Its largest |setting|.
    pub hold_setting_max: f64,
    /// Share of the run at its limit ±1 (0–1): the heading was not held there.
    pub hold_saturated_share: f64,
}

/// The measures of a crab run toward `side` (+1 starboard).
pub fn crab_metrics(
    model: &ShipModel,
    run: &crate::simulate::run::Run,
    side: f64,
) -> Option<CrabMetrics> {
    let last = run.states.last()?;
    let k = holding_device(model)?;
    let (name, settings) = run.tunnel_settings.get(k)?;
    let speed = side * last.v;
    let rise = match &run.dense {
        Some(d) => d.crossing(|y| side * y[4], 0.9 * speed, 0.0).map(|c| c.0),
        None => run
            .states
            .iter()
            .find(|s| side * s.v >= 0.9 * speed)
            .map(|s| s.t),
    }
    .filter(|_| speed > 0.0);
    let tail = &run.states[run.states.len() * 9 / 10..];
    let change = tail
        .iter()
        .map(|s| (side * s.v - speed).abs())
        .fold(0.0, f64::max);
    let n = settings.len().max(1) as f64;
    Some(CrabMetrics {
        crab_speed_m_s: speed,
        rise_time_s: rise,
        steady: change <= 0.01 * speed.abs(),
        heading_max_deg: run
            .states
            .iter()
            .map(|s| s.psi.to_degrees())
            .fold(0.0, |a: f64, b| if b.abs() > a.abs() { b } else { a }),
        heading_end_deg: last.psi.to_degrees(),
        sideways_m: side * last.y0,
        ahead_m: last.x0,
        hold_device: name.clone(),
        hold_setting_end: settings.last().copied().unwrap_or(0.0),
        hold_setting_max: settings.iter().fold(0.0, |a: f64, b| a.max(b.abs())),
        hold_saturated_share: settings.iter().filter(|s| s.abs() >= 1.0 - 1e-12).count() as f64 / n,
    })
}

/// The holding device's setting at state `s`.
pub(super) fn setting(model: &ShipModel, hold: &CrabHold, s: &State) -> f64 {
    let k = hold.device;
    let (tunnel, yr0) = &model.tunnels[k];
    let full = tunnel.force(*yr0, s.u.hypot(s.v), 1.0)[2];
    if full == 0.0 {
        return 0.0;
    }
    let now = model.tunnel_setting(k, s.t);
    let (_, f) = model.system_at(s.t, s.u, s.v, s.r, s.delta, 0.0);
    let others = f[2] - now * now.abs() * full;
    let target = -hold.inertia * hold.omega * (hold.omega * s.psi + 2.0 * s.r);
    let q = ((target - others) / full).clamp(-1.0, 1.0);
    if q.is_finite() {
        q.signum() * q.abs().sqrt()
    } else {
        0.0
    }
}

/// The crab's model for the adaptive integrator: the holding device's own commands set
/// to 0, because its setting follows the state continuously
/// ([`held_accelerations`]), the limit of the hold of [`setting`] as the step goes to 0.
pub(super) fn continuous(model: &ShipModel, hold: &CrabHold) -> ShipModel {
    let mut m = model.clone();
    m.tunnel_commands[hold.device] = vec![(f64::NEG_INFINITY, 0.0)];
    m
}

/// The accelerations (u̇, v̇, ṙ) at (ψ, u, v, r, δ) with the steering moving at
/// `delta_rate`, the holding device at the setting of [`setting`] for this state, on a
/// model from [`continuous`]; and that setting.
pub(super) fn held_accelerations(
    model: &ShipModel,
    hold: &CrabHold,
    t: f64,
    x: [f64; 6],
) -> Result<(nalgebra::Vector3<f64>, f64), SimError> {
    let [psi, u, v, r, delta, delta_rate] = x;
    let (tunnel, yr0) = &model.tunnels[hold.device];
    let speed = u.hypot(v);
    let (mass, mut f) = model.system_at(t, u, v, r, delta, delta_rate);
    let full = tunnel.force(*yr0, speed, 1.0)[2];
    let mut set = 0.0;
    if full != 0.0 {
        let target = -hold.inertia * hold.omega * (hold.omega * psi + 2.0 * r);
        let q = ((target - f[2]) / full).clamp(-1.0, 1.0);
        if q.is_finite() {
            set = q.signum() * q.abs().sqrt();
            let g = tunnel.force(*yr0, speed, set);
            for c in 0..3 {
                f[c] += g[c];
            }
        }
    }
    let a = mass.lu().solve(&f).ok_or(SimError::SingularMass { t })?;
    Ok((a, set))
}
