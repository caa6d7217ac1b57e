//! A maneuver on the adaptive integrator ([`super::adaptive`]): the steps follow the
//! error, the states are sampled at the output step from the dense output, and every
//! discontinuity of the right-hand side is a step boundary:
//!
//! - the steering gear's change of regime (from the rate limit to the lag, or to rest),
//!   computed from the gear's law, not found by trial;
//! - each scheduled command (rudder, tunnel thrusters, propeller rate);
//! - the zig-zag's reversals, located on the dense output as the root of the heading
//!   check and then stepped to exactly.
//!
//! The gear's law is the ideal one of [`Rudder`]: δ̇ = ±rate until δ is within
//! rate × lag of the command, then δ̇ = (command − δ)/lag (with no lag: at rest on the
//! command). The fixed-step integrators approach it as their step goes to 0.

use crate::simulate::adaptive::{attempt, factor, first_step, root_on, Dense, Segment, Tolerance};
use crate::simulate::course::Course;
use crate::simulate::crab::{continuous, held_accelerations, CrabHold};
use crate::simulate::error::SimError;
use crate::simulate::integrate::{Rudder, Vec7};
use crate::simulate::maneuvers::{Maneuver, Steering};
use crate::simulate::model::{ShipModel, State};
use crate::simulate::run::{Run, RunOptions};
use crate::simulate::trim::Trim;
use crate::simulate::validity::{
    divergence, Divergence, DivergenceKind, EnvelopeTracker, MAX_STEPS,
};

/// The steering gear's regime over a stretch of time, in closed form: δ and δ̇ are
/// functions of time from the regime's start (t0, d0), so δ is not integrated (the lag
/// would otherwise bound the step by the stability of an explicit method, about 3τ).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Gear {
    /// At the rate limit (signed \[rad/s\]) until `until` \[s\], where δ reaches `at`.
    Moving {
        t0: f64,
        d0: f64,
        rate: f64,
        until: f64,
        at: f64,
    },
    /// Following the command with the lag: δ = target + (d0 − target) e^(−(t − t0)/τ).
    Lag {
        t0: f64,
        d0: f64,
        target: f64,
        tau: f64,
    },
    /// At rest on the command.
    Held { at: f64 },
}

impl Gear {
    fn new(rudder: &Rudder, delta: f64, command: f64, t: f64) -> Gear {
        let target = rudder.target(command);
        let rate = rudder.max_rate.abs();
        let band = rate * rudder.lag;
        let d = target - delta;
        if d.abs() > band && d != 0.0 {
            Gear::Moving {
                t0: t,
                d0: delta,
                rate: rate * d.signum(),
                until: t + (d.abs() - band) / rate,
                at: target - band * d.signum(),
            }
        } else {
            Gear::settled(rudder, t, delta, target)
        }
    }

    /// The regime after the rate limit: from δ = `d0` at `t0` towards `target`.
    fn settled(rudder: &Rudder, t0: f64, d0: f64, target: f64) -> Gear {
        if rudder.lag > 0.0 {
            Gear::Lag {
                t0,
                d0,
                target,
                tau: rudder.lag,
            }
        } else {
            Gear::Held { at: target }
        }
    }

    /// (δ, δ̇) at time t.
    fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            Gear::Moving { t0, d0, rate, .. } => (d0 + rate * (t - t0), rate),
            Gear::Lag {
                t0,
                d0,
                target,
                tau,
            } => {
                let e = (d0 - target) * (-(t - t0) / tau).exp();
                (target + e, -e / tau)
            }
            Gear::Held { at } => (at, 0.0),
        }
    }
}

/// What the run integrates: the model (the crab's, with its hold) and the gear.
struct System<'a> {
    model: &'a ShipModel,
    hold: Option<&'a CrabHold>,
    /// Right-hand-side evaluations so far.
    evaluations: std::cell::Cell<usize>,
}

impl System<'_> {
    /// ẏ at (t, y) for the integrator, counted as one evaluation.
    fn f(&self, t_cmd: f64, t: f64, y: &Vec7, gear: &Gear) -> Result<Vec7, SimError> {
        self.evaluations.set(self.evaluations.get() + 1);
        self.rhs(t_cmd, t, y, gear).map(|r| r.0)
    }

    /// ẏ at (t, y), δ and δ̇ from the gear at t, the commands looked up at `t_cmd`
    /// (the step's start: they are constant over a step), and the holding device's
    /// setting.
    fn rhs(&self, t_cmd: f64, t: f64, y: &Vec7, gear: &Gear) -> Result<(Vec7, f64), SimError> {
        let [_, _, psi, u, v, r, _] = *y;
        let (delta, rate) = gear.at(t);
        let (a, set) = match self.hold {
            Some(h) => held_accelerations(self.model, h, t_cmd, [psi, u, v, r, delta, rate])?,
            None => (self.model.accelerations(t_cmd, u, v, r, delta, rate)?, 0.0),
        };
        let (s, c) = psi.sin_cos();
        Ok((
            [u * c - v * s, u * s + v * c, r, a[0], a[1], a[2], rate],
            set,
        ))
    }
}

/// The run's record: the sampled states and what is checked on them.
struct Record<'a> {
    run: Run,
    tracker: EnvelopeTracker,
    model: &'a ShipModel,
}

impl Record<'_> {
    /// Records the state at sample time t (returns the divergence, if it diverged).
    fn sample(&mut self, sys: &System, t: f64, y: &Vec7, command: f64, gear: &Gear) -> bool {
        let mut y = *y;
        y[6] = gear.at(t).0;
        let y = &y;
        let s = state(t, y);
        self.run.states.push(s);
        self.run.commands.push(command);
        // The holding device's setting at the sample (the crab's only; not counted as
        // an evaluation of the integration).
        let held = sys
            .hold
            .and_then(|h| Some((h.device, sys.rhs(t, t, y, gear).ok()?.1)));
        for (k, (_, settings)) in self.run.tunnel_settings.iter_mut().enumerate() {
            let set = match held {
                Some((d, set)) if d == k => set,
                _ => self.model.tunnel_setting(k, t),
            };
            settings.push(set);
        }
        self.tracker.observe(self.model, &s);
        if let Some(d) = divergence(self.model, &s) {
            self.run.validity.diverged = Some(d);
            return true;
        }
        false
    }

    fn push(&mut self, seg: Segment) {
        if let Some(d) = self.run.dense.as_mut() {
            d.segments.push(seg);
        }
    }
}

fn state(t: f64, y: &Vec7) -> State {
    State {
        t,
        x0: y[0],
        y0: y[1],
        psi: y[2],
        u: y[3],
        v: y[4],
        r: y[5],
        delta: y[6],
    }
}

/// The times, after 0 and before `end`, where a command changes (the schedule's
/// rudder, the tunnel thrusters', the propeller's), sorted.
fn breakpoints(model: &ShipModel, steering: Steering, end: f64) -> Vec<f64> {
    let mut out = model.command_times();
    match steering {
        Steering::Table(cmds) => out.extend(cmds.iter().map(|c| c.0)),
        Steering::Hold(_) | Steering::Reversing { .. } | Steering::Crab { .. } => {}
    }
    out.retain(|t| *t > 0.0 && *t < end);
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

/// The smallest step, in ship lengths travelled at U0 (× L/U0 \[s\]): a step the error
/// control asks to be shorter means the right-hand side is not smooth at that state.
pub const MIN_STEP: f64 = 1e-6;

/// [`SimError::Diverged`]'s `what` when the step fell below [`MIN_STEP`].
const STEP_COLLAPSE: &str = "step";

/// A run that stopped at time t: its values were no longer finite, or (`what` =
/// [`STEP_COLLAPSE`]) the error control could not follow it.
fn blew_up(t: f64, what: &str) -> Divergence {
    let at = crate::core::text::fixed(t, 1);
    if what == STEP_COLLAPSE {
        return Divergence {
            kind: DivergenceKind::StepCollapse,
            t_s: t,
            value: None,
            bound: None,
            message: format!(
                "the adaptive step fell below {MIN_STEP} ship lengths at t = {at} s: the forces jump with the state there (the accelerations change sign between states a millionth of a ship length apart), which no maneuver does; the model's terms are wrong for this motion (a fixed step steps over such a point without resolving it)"
            ),
        };
    }
    Divergence {
        kind: DivergenceKind::NonFinite,
        t_s: t,
        value: None,
        bound: None,
        message: format!("the state is no longer a finite number at t = {at} s: the model blew up"),
    }
}

/// Simulates `maneuver` from `start` on the adaptive integrator, `n` output steps.
pub(super) fn simulate_adaptive(
    model: &ShipModel,
    crab: Option<&(ShipModel, CrabHold)>,
    maneuver: &Maneuver,
    opts: &RunOptions,
    trim: Option<Trim>,
    start: State,
    n: usize,
) -> Result<Run, SimError> {
    opts.tolerance.check()?;
    let crab_model = crab.map(|(m, hold)| (continuous(m, hold), hold));
    let (model, hold) = match &crab_model {
        Some((m, h)) => (m, Some(*h)),
        None => (model, None),
    };
    let sys = System {
        model,
        hold,
        evaluations: std::cell::Cell::new(0),
    };
    let mut rec = Record {
        run: Run {
            states: Vec::with_capacity(n + 1),
            commands: Vec::with_capacity(n + 1),
            trim,
            validity: Default::default(),
            tunnel_settings: model
                .tunnels
                .iter()
                .map(|(t, _)| (t.name.clone(), Vec::with_capacity(n + 1)))
                .collect(),
            dense: Some(Dense::default()),
            evaluations: 0,
        },
        tracker: EnvelopeTracker::new(model.validity.as_ref(), model),
        model,
    };
    let mut course = Course::new(maneuver, start.delta);
    let out = integrate(&sys, &mut rec, &mut course, opts, &start, n);
    let mut run = rec.run;
    run.evaluations = sys.evaluations.get();
    match out {
        Ok(()) => {}
        Err(SimError::Diverged { t, what }) => run.validity.diverged = Some(blew_up(t, &what)),
        Err(e) => return Err(e),
    }
    let diverged = run.validity.diverged.take();
    run.validity = rec.tracker.finish(diverged);
    Ok(run)
}

/// The integrator's state between steps.
struct Stepper<'a> {
    sys: &'a System<'a>,
    tol: Tolerance,
    scale: Vec7,
    max_step: f64,
    t: f64,
    y: Vec7,
    k1: Vec7,
    h: f64,
    rejected: bool,
    attempts: usize,
    gear: Gear,
    command: f64,
}

/// An accepted step: its segment, its end, whether it ended on `stop` or on a reversal.
struct Accepted {
    segment: Segment,
    error: f64,
    t1: f64,
    at_stop: bool,
    reversal: bool,
}

impl Stepper<'_> {
    fn f(&self, y: &Vec7) -> Result<Vec7, SimError> {
        self.sys.f(self.t, self.t, y, &self.gear)
    }

    /// Why the step fell below [`MIN_STEP`]: a mass matrix that has become (nearly)
    /// singular, a state that is no longer finite, or a right-hand side that jumps.
    fn collapse(&self, error: f64) -> SimError {
        let [_, _, _, u, v, r, delta] = self.y;
        let model = self.sys.model;
        let det = |u: f64, v: f64, r: f64, d: f64| {
            model.system_at(self.t, u, v, r, d, 0.0).0.determinant()
        };
        let (now, start) = (det(u, v, r, delta), det(model.u0, 0.0, 0.0, 0.0));
        let ratio = now / start;
        if ratio.is_nan() || ratio < 1e-2 {
            return SimError::SingularMass { t: self.t };
        }
        SimError::Diverged {
            t: self.t,
            what: if error.is_finite() {
                STEP_COLLAPSE
            } else {
                "state"
            }
            .into(),
        }
    }

    /// Steps from t towards `stop` (never past it), rejecting until the error is within
    /// the tolerance; a zig-zag reversal inside the step ends it there.
    fn accept(&mut self, stop: f64, course: &Course) -> Result<Accepted, SimError> {
        let h_min = MIN_STEP * self.scale[0] / self.scale[3];
        loop {
            let mut hh = self.h.min(self.max_step);
            let at_stop = self.t + hh >= stop || stop - (self.t + hh) < 0.01 * hh;
            if at_stop {
                hh = stop - self.t;
            }
            self.attempts += 1;
            if self.attempts > MAX_STEPS {
                return Err(SimError::options(
                    format!("the adaptive integrator took more than {MAX_STEPS} steps by t = {} s: the model is stiff or blows up there", crate::core::text::fixed(self.t, 1)),
                    "check the derivatives, or integrate with RK4 at a small step",
                ));
            }
            let (t, y, k1, sys, gear) = (self.t, self.y, self.k1, self.sys, self.gear);
            let mut g = |ts: f64, yy: &Vec7| sys.f(t, ts, yy, &gear);
            let mut a = attempt(&mut g, t, &y, &k1, hh, &self.tol, &self.scale)?;
            if a.error > 1.0 {
                self.h = hh * factor(a.error, true);
                self.rejected = true;
                if self.h < h_min {
                    return Err(self.collapse(a.error));
                }
                continue;
            }
            // δ is the gear's, not the integral of its rate.
            a.y1[6] = gear.at(t + hh).0;
            let mut reversal = false;
            if let Some(check) = course.check() {
                if check(&y) < 0.0 && check(&a.y1) >= 0.0 {
                    let theta = root_on(&a.segment, &check);
                    if theta < 1.0 {
                        hh = (theta * hh).max(1e-12 * hh);
                        a = attempt(&mut g, t, &y, &k1, hh, &self.tol, &self.scale)?;
                        a.y1[6] = gear.at(t + hh).0;
                    }
                    reversal = true;
                }
            }
            let at_stop = at_stop && !reversal;
            self.y = a.y1;
            self.k1 = a.k7;
            return Ok(Accepted {
                t1: if at_stop { stop } else { t + hh },
                error: a.error,
                segment: a.segment,
                at_stop,
                reversal,
            });
        }
    }
}

/// The integration loop: steps, breakpoints, events and samples.
fn integrate(
    sys: &System,
    rec: &mut Record,
    course: &mut Course,
    opts: &RunOptions,
    start: &State,
    n: usize,
) -> Result<(), SimError> {
    let model = sys.model;
    let (l, u0) = (model.lpp, model.u0.abs().max(1e-9));
    let h_out = opts.step;
    let end = n as f64 * h_out;
    let breaks = breakpoints(model, course.steering, end);
    let y: Vec7 = [0.0, 0.0, 0.0, start.u, start.v, start.r, start.delta];
    let command = course.command(0.0);
    let mut st = Stepper {
        sys,
        tol: opts.tolerance,
        // δ is the gear's closed form (its integral is overwritten): no error to control.
        scale: [l, l, 1.0, u0, u0, u0 / l, f64::INFINITY],
        max_step: opts.tolerance.max_step * l / u0,
        t: 0.0,
        y,
        k1: [0.0; 7],
        h: 0.0,
        rejected: false,
        attempts: 0,
        gear: Gear::new(&opts.rudder, y[6], command, 0.0),
        command,
    };
    st.k1 = st.f(&y)?;
    let (k1, gear) = (st.k1, st.gear);
    let mut g = |ts: f64, yy: &Vec7| sys.f(0.0, ts, yy, &gear);
    st.h = first_step(&mut g, 0.0, &y, &k1, &st.tol, &st.scale, st.max_step)?;
    let mut next_out = 0usize;
    let sample_at = |k: usize| k as f64 * h_out;
    loop {
        // The samples at the current time, with the command that holds from it on.
        while next_out <= n && sample_at(next_out) <= st.t + 1e-9 * h_out {
            if rec.sample(sys, sample_at(next_out), &st.y, st.command, &st.gear) {
                return Ok(());
            }
            next_out += 1;
        }
        if next_out > n {
            return Ok(());
        }
        let gear_end = match st.gear {
            Gear::Moving { until, .. } => until,
            _ => f64::INFINITY,
        };
        let next_break = breaks.iter().find(|b| **b > st.t).copied().unwrap_or(end);
        let stop = next_break.min(end).min(gear_end);
        // The step leaves the command and the gear as they were over it.
        let step = st.accept(stop, course)?;
        let seg = step.segment;
        while next_out <= n && sample_at(next_out) < step.t1 - 1e-9 * h_out {
            let ts = sample_at(next_out);
            if rec.sample(sys, ts, &seg.at(ts), st.command, &st.gear) {
                rec.push(seg);
                return Ok(());
            }
            next_out += 1;
        }
        rec.push(seg);
        let hh = step.t1 - st.t;
        st.t = step.t1;
        let grown = hh * factor(step.error, st.rejected);
        st.rejected = false;
        st.h = if step.at_stop { st.h.max(grown) } else { grown };
        if step.at_stop && st.t == gear_end {
            if let Gear::Moving { at, .. } = st.gear {
                st.y[6] = at;
            }
            let target = opts.rudder.target(st.command);
            st.gear = Gear::settled(&opts.rudder, st.t, st.y[6], target);
        }
        if step.reversal {
            course.zz_sign = -course.zz_sign;
        }
        if step.at_stop || step.reversal {
            let c = course.command(st.t);
            if c != st.command || step.reversal {
                st.command = c;
                st.gear = Gear::new(&opts.rudder, st.y[6], c, st.t);
            }
            // The right-hand side changes here: its value from the left is not the one
            // the next step starts with.
            st.k1 = st.f(&st.y)?;
        }
    }
}
