//! Running a maneuver: its command law ([`Steering`]) stepped by the fixed-step
//! integrators here or the adaptive one (`run_adaptive`), from the trimmed approach.

use crate::simulate::course::Course;
use crate::simulate::crab::CrabHold;
use crate::simulate::error::SimError;
use crate::simulate::integrate::{step, Integrator};
use crate::simulate::maneuvers::{Maneuver, Steering};
use crate::simulate::model::{ShipModel, State};
use crate::simulate::run::{Run, RunOptions};
use crate::simulate::run_adaptive::simulate_adaptive;
use crate::simulate::trim::{trim, Trim};
use crate::simulate::validity::{
    divergence, Divergence, DivergenceKind, EnvelopeTracker, MAX_STEPS,
};

pub(super) fn check_maneuver(model: &ShipModel, maneuver: &Maneuver) -> Result<(), SimError> {
    let steered = maneuver.logic().check()?;
    if steered && !model.steers() {
        return Err(SimError::options(
            "the model has no δ term (Yd, Nd, ...) and no steered azimuth thruster, so a rudder command cannot turn it",
            "add the rudder's or the thrusters' coefficient file (e.g. fixtures/osv-sim/thrusters.coefficients.json), or simulate with a rudder angle of 0 (⟨rudder=0⟩)",
        ));
    }
    Ok(())
}

/// One step of the maneuver from `s` with `command`; a command that changes inside the
/// step (a zig-zag reversal, a scheduled command) changes there: the step is split, so
/// that the maneuver does not depend on the step size.
fn advance(
    model: &ShipModel,
    opts: &RunOptions,
    steering: Steering,
    s: &State,
    command: f64,
    zz_sign: &mut f64,
    evaluations: &mut usize,
) -> Result<State, SimError> {
    let h = opts.step;
    let mut adv = |s: &State, command: f64, dt: f64| {
        *evaluations += opts.integrator.stages();
        step(model, &opts.rudder, opts.integrator, s, command, dt)
    };
    let mut next = adv(s, command, h)?;
    // A command that changes inside the step changes there: the step is split,
    // so that the maneuver does not depend on the step size.
    match steering {
        Steering::Reversing { angle, heading } => {
            // Positive δ turns to port (ψ decreases): the rudder is reversed when
            // the heading has gone `heading` to the side the rudder turns to.
            let turned = |st: &State| -*zz_sign * st.psi;
            let (a, b) = (turned(s), turned(&next));
            if a < heading && b >= heading {
                let w = (heading - a) / (b - a);
                let mid = adv(s, command, w * h)?;
                *zz_sign = -*zz_sign;
                next = adv(&mid, *zz_sign * angle.abs(), (1.0 - w) * h)?;
            }
        }
        Steering::Table(cmds) => {
            if let Some(&(tc, dc)) = cmds.iter().find(|(tc, _)| *tc > s.t && *tc < s.t + h) {
                let mid = adv(s, command, tc - s.t)?;
                next = adv(&mid, dc, s.t + h - tc)?;
            }
        }
        Steering::Hold(_) | Steering::Crab { .. } => {}
    }
    Ok(next)
}

/// The state at execute: the trimmed approach (or u = U0), or `opts.initial`.
fn start(
    model: &ShipModel,
    steering: Steering,
    opts: &RunOptions,
    trim: Option<&Trim>,
) -> Result<State, SimError> {
    let (u, v, d0) = trim.map_or((model.u0, 0.0, 0.0), |t| (t.u, t.v, t.delta));
    let (u, v, r, delta) = match (opts.initial, steering) {
        (Some([u, v, r]), Steering::Table(c)) => (u, v, r, c.first().map_or(0.0, |x| x.1)),
        (Some([u, v, r]), _) => (u, v, r, d0),
        (None, Steering::Crab { .. }) => (0.0, 0.0, 0.0, 0.0),
        (None, _) => (u, v, 0.0, d0),
    };
    if [u, v, r].iter().any(|x| !x.is_finite()) {
        return Err(SimError::options(
            "the initial state is not finite",
            "give finite u, v, r",
        ));
    }
    Ok(State {
        t: 0.0,
        x0: 0.0,
        y0: 0.0,
        psi: 0.0,
        u,
        v,
        r,
        delta,
    })
}

/// The step, duration and steering gear checked; the number of steps.
fn check_options(opts: &RunOptions) -> Result<usize, SimError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(opts.step) || !positive(opts.duration) {
        return Err(SimError::options(
            format!(
                "step {} s and duration {} s must be positive and finite",
                crate::core::text::num(opts.step),
                crate::core::text::num(opts.duration)
            ),
            "give a positive, finite step and duration in seconds",
        ));
    }
    let steps = opts.duration / opts.step;
    if steps > MAX_STEPS as f64 {
        return Err(SimError::options(
            format!(
                "duration / step = {} steps, more than the {MAX_STEPS} a run may take",
                crate::core::text::num(steps.round())
            ),
            "a larger step or a shorter duration",
        ));
    }
    opts.rudder.check()?;
    Ok(steps.round() as usize)
}

/// Simulates a maneuver from a straight approach (a crab: from rest).
///
/// Every state is checked: a run whose state becomes non-finite, whose U/U0 passes
/// [`MAX_SPEED_RATIO`](crate::simulate::MAX_SPEED_RATIO) or whose drift passes
/// [`MAX_DRIFT_DEG`](crate::simulate::MAX_DRIFT_DEG) (where the identified terms carry
/// the force) stops there with
/// [`RunValidity::diverged`](crate::simulate::RunValidity::diverged) set (the states up
/// to it are kept); the states are also compared with the model's validity envelope
/// ([`RunValidity::envelope`](crate::simulate::RunValidity::envelope)).
///
/// # Errors
/// [`SimError`] for options or a maneuver that cannot be run, a model without mass or
/// with a term it cannot integrate, or no straight-course trim; a run that diverges is
/// returned, flagged, not an error.
pub fn simulate(
    model: &ShipModel,
    maneuver: &Maneuver,
    opts: &RunOptions,
) -> Result<Run, SimError> {
    let n = check_options(opts)?;
    let commanded;
    let model = if opts.tunnel_commands.is_empty() {
        model
    } else {
        let mut m = model.clone();
        for (name, steps) in &opts.tunnel_commands {
            m.command_tunnel(name, steps.clone())?;
        }
        commanded = m;
        &commanded
    };
    // A crab starts at rest, not from the straight course at U0.
    let steering = maneuver.logic().steering();
    let crab = match steering {
        Steering::Crab {
            side,
            heading_period_s,
        } => Some(super::crab::prepare(model, side, heading_period_s)?),
        _ => None,
    };
    let trim_state = if opts.trim && crab.is_none() {
        Some(trim(model)?)
    } else {
        None
    };
    check_maneuver(model, maneuver)?;
    let s = start(model, steering, opts, trim_state.as_ref())?;
    if opts.integrator == Integrator::Adaptive {
        return simulate_adaptive(model, crab.as_ref(), maneuver, opts, trim_state, s, n);
    }
    simulate_fixed(model, crab, maneuver, opts, trim_state, s, n)
}

/// [`simulate`] with a fixed-step integrator: a state at every step, a command that
/// changes inside a step splitting it there.
fn simulate_fixed(
    model: &ShipModel,
    mut crab: Option<(ShipModel, CrabHold)>,
    maneuver: &Maneuver,
    opts: &RunOptions,
    trim_state: Option<Trim>,
    mut s: State,
    n: usize,
) -> Result<Run, SimError> {
    let mut evaluations = 0;
    let mut states = Vec::with_capacity(n + 1);
    let mut commands = Vec::with_capacity(n + 1);
    let mut tracker = EnvelopeTracker::new(model.validity.as_ref(), model);
    let mut tunnel_settings: Vec<(String, Vec<f64>)> = model
        .tunnels
        .iter()
        .map(|(t, _)| (t.name.clone(), Vec::with_capacity(n + 1)))
        .collect();
    let mut diverged = None;
    let mut course = Course::new(maneuver, s.delta);
    let h = opts.step;
    for i in 0..=n {
        let command = course.command(s.t);
        if let Some((m, hold)) = &mut crab {
            let set = super::crab::setting(m, hold, &s);
            m.tunnel_commands[hold.device].push((s.t, set));
        }
        let model = crab.as_ref().map_or(model, |(m, _)| m);
        states.push(s);
        commands.push(command);
        for (k, (_, settings)) in tunnel_settings.iter_mut().enumerate() {
            settings.push(model.tunnel_setting(k, s.t));
        }
        tracker.observe(model, &s);
        if let Some(d) = divergence(model, &s) {
            diverged = Some(d);
            break;
        }
        if i == n {
            break;
        }
        let stepped = advance(
            model,
            opts,
            course.steering,
            &s,
            command,
            &mut course.zz_sign,
            &mut evaluations,
        );
        match stepped {
            Ok(mut next) => {
                next.t = (i + 1) as f64 * h;
                s = next;
            }
            Err(SimError::Diverged { t, what }) => {
                diverged = Some(Divergence {
                    kind: DivergenceKind::NonFinite,
                    t_s: t,
                    value: None,
                    bound: None,
                    message: format!(
                        "{what} is no longer a finite number at t = {} s: the model blew up",
                        crate::core::text::fixed(t, 1)
                    ),
                });
                break;
            }
            Err(e) => return Err(e),
        }
    }
    Ok(Run {
        states,
        commands,
        trim: trim_state,
        validity: tracker.finish(diverged),
        tunnel_settings,
        dense: None,
        evaluations,
    })
}
