//! The spiral: Dieudonné's direct spiral (steps of δ from one side to the other and
//! back, the steady r at each) and Bech's reverse spiral (steps of r, the δ that holds
//! each: here the model's steady turns, solved directly, the unstable branch with
//! them). Read as the r–δ curve: a course-unstable ship has a loop, a range of δ with
//! two stable turns (explanatory notes to IMO MSC.137(76), MSC/Circ.1053, 4.2).

use super::law::{
    not_valid, settled_at, Curve, Figure, Maneuvering, MeasureSet, Measured, Steering, Stroke,
};
use super::metrics::{SpiralMetrics, SpiralPoint, SteadyPoint};
use crate::core::text::{fixed, num};
use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;
use crate::simulate::trim::{steady, trim};

/// A spiral: the rudder held at each angle of `angles` for `hold_s`, in turn.
#[derive(Debug, Clone, PartialEq)]
pub struct Spiral {
    angles: Vec<f64>,
    hold_s: f64,
    commands: Vec<(f64, f64)>,
}

impl Spiral {
    /// The spiral through these rudder angles \[rad\], each held `hold_s` \[s\].
    pub fn new(angles: Vec<f64>, hold_s: f64) -> Self {
        let commands = angles
            .iter()
            .enumerate()
            .map(|(i, a)| (i as f64 * hold_s, *a))
            .collect();
        Spiral {
            angles,
            hold_s,
            commands,
        }
    }

    /// Dieudonné's ladder: from `first` \[rad\] (its sign the first side, δ > 0 to
    /// port) to the other side and back, every `step` \[rad\] and within ±`step` every
    /// degree (the loop of a course-unstable ship is a few degrees wide), each angle
    /// held `hold_s` \[s\].
    ///
    /// # Errors
    /// [`SimError::Options`] when `first` is zero or above 45°, or `step` is not
    /// positive and at most |`first`|.
    pub fn dieudonne(first: f64, step: f64, hold_s: f64) -> Result<Self, SimError> {
        let max = first.abs();
        if !(max > 0.0 && max <= 45f64.to_radians()) {
            return Err(SimError::options(
                format!(
                    "the spiral's largest rudder angle is {}°",
                    num(max.to_degrees())
                ),
                "give one between 0 and 45° (⟨rudder=25⟩)",
            ));
        }
        if !(step.is_finite() && step > 0.0 && step <= max * (1.0 + 1e-12)) {
            return Err(SimError::options(
                format!("the spiral's rudder step is {}°", num(step.to_degrees())),
                format!(
                    "give a positive step no larger than the largest angle, {}° (⟨rudder_step=5⟩)",
                    num(max.to_degrees())
                ),
            ));
        }
        // In degrees, so that the steps are the round angles a trial uses: the coarse
        // steps from the largest angle, then every degree inside ±step.
        let (max_deg, step_deg) = (max.to_degrees(), step.to_degrees());
        let mut down = Vec::new();
        let mut k = 0;
        while max_deg - k as f64 * step_deg >= step_deg * (1.0 - 1e-9) {
            down.push(max_deg - k as f64 * step_deg);
            k += 1;
        }
        let fine = step_deg.ceil() as i64 - 1;
        down.extend((-fine..=fine).rev().map(|k| k as f64));
        let coarse: Vec<f64> = down
            .iter()
            .filter(|x| **x >= step_deg * (1.0 - 1e-9))
            .map(|x| -x)
            .rev()
            .collect();
        down.extend(coarse);
        let sign = first.signum();
        let mut angles: Vec<f64> = down.iter().map(|x| (sign * x).to_radians()).collect();
        let back: Vec<f64> = angles.iter().rev().skip(1).copied().collect();
        angles.extend(back);
        Ok(Spiral::new(angles, hold_s))
    }

    /// The rudder angles \[rad\], in the order held.
    pub fn angles(&self) -> &[f64] {
        &self.angles
    }

    /// The warnings of a spiral: a loop no stable turn closes, steps that did not settle.
    fn warnings(
        &self,
        reverse: &[SteadyPoint],
        closed: bool,
        reached: f64,
        unsteady: &[String],
    ) -> Vec<String> {
        let delta_max = self.largest_angle();
        let mut warnings = Vec::new();
        if !closed {
            let straight = reverse.iter().find(|p| p.r_deg_s == 0.0);
            warnings.push(format!(
                "the model's steady turns are unstable out to the end of the curve (r to ±{}°/s, |δ| to {}°), so no stable turn closes the loop: its width and height are lower bounds, not measures (the straight course it was continued from drifts {}° at U/U0 {}: check that the model holds the motion the spiral reaches)",
                fixed(reached.to_degrees(), 3),
                num(delta_max.to_degrees()),
                fixed(straight.map_or(0.0, |p| p.drift_deg), 2),
                fixed(straight.map_or(1.0, |p| p.speed_ratio), 3),
            ));
        }
        if !unsteady.is_empty() {
            let what = format!(
                "the spiral's r had not settled by the end of the hold at {} of its {} steps (δ = {}): those points are not steady turns",
                unsteady.len(),
                self.angles.len(),
                unsteady.join(", "),
            );
            let fix = format!(
                "hold each step longer (⟨hold={}⟩)",
                num((2.0 * self.hold_s).round())
            );
            warnings.push(crate::core::problem::Problem::new(what, fix).to_string());
        }
        warnings
    }

    /// The largest |δ| of the steps \[rad\].
    pub fn largest_angle(&self) -> f64 {
        self.angles.iter().fold(0.0, |a: f64, b| a.max(b.abs()))
    }

    /// The time each angle is held \[s\].
    pub fn hold_s(&self) -> f64 {
        self.hold_s
    }
}

/// The model's steady turns from r = 0 out to ±`r_max` \[rad/s\], continued from the
/// straight course; each side stops where Newton fails or |δ| passes `delta_max`.
pub(crate) fn steady_curve(model: &ShipModel, r_max: f64, delta_max: f64) -> Vec<SteadyPoint> {
    let Ok(t0) = trim(model) else {
        return Vec::new();
    };
    let n = 120;
    let mut sides: [Vec<(f64, [f64; 3])>; 2] = [Vec::new(), Vec::new()];
    for (side, out) in [-1.0, 1.0].iter().zip(sides.iter_mut()) {
        let mut x = [t0.u, t0.v, t0.delta];
        for k in 1..=n {
            let r = side * r_max * k as f64 / n as f64;
            match steady(model, r, x) {
                Ok(s) if s.delta.abs() <= delta_max => {
                    x = [s.u, s.v, s.delta];
                    out.push((r, x));
                }
                _ => break,
            }
        }
    }
    let [port, starboard] = sides;
    let mut all: Vec<(f64, [f64; 3])> = port.into_iter().rev().collect();
    all.push((0.0, [t0.u, t0.v, t0.delta]));
    all.extend(starboard);
    let slope = |i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(all.len() - 1));
        (all[b].1[2] - all[a].1[2]) / (all[b].0 - all[a].0)
    };
    (0..all.len())
        .map(|i| {
            let (r, [u, v, d]) = all[i];
            let speed = u.hypot(v);
            SteadyPoint {
                r_deg_s: r.to_degrees(),
                r_prime: r * model.lpp / speed,
                delta_deg: d.to_degrees(),
                speed_ratio: speed / model.u0,
                drift_deg: (-v).atan2(u).to_degrees(),
                stable: all.len() < 2 || slope(i) < 0.0,
            }
        })
        .collect()
}

/// The loop of the steady curve: (width \[deg\], height \[deg/s\], centre \[deg\]); zeros
/// and the straight course's δ when δ falls with r everywhere.
fn loop_of(curve: &[SteadyPoint], neutral: f64) -> (f64, f64, f64) {
    let unstable: Vec<&SteadyPoint> = curve.iter().filter(|p| !p.stable).collect();
    if unstable.is_empty() {
        return (0.0, 0.0, neutral);
    }
    let lo = unstable
        .iter()
        .map(|p| p.delta_deg)
        .fold(f64::INFINITY, f64::min);
    let hi = unstable
        .iter()
        .map(|p| p.delta_deg)
        .fold(f64::NEG_INFINITY, f64::max);
    let centre = 0.5 * (lo + hi);
    // r on each outer stable branch where δ crosses the centre.
    let cross = |branch: &[SteadyPoint]| {
        branch
            .windows(2)
            .filter(|w| w[0].stable && w[1].stable)
            .find(|w| {
                (w[0].delta_deg - centre) * (w[1].delta_deg - centre) <= 0.0
                    && w[0].delta_deg != w[1].delta_deg
            })
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let t = (centre - a.delta_deg) / (b.delta_deg - a.delta_deg);
                a.r_deg_s + t * (b.r_deg_s - a.r_deg_s)
            })
    };
    let first_unstable = curve.iter().position(|p| !p.stable).unwrap_or(0);
    let last_unstable = curve.iter().rposition(|p| !p.stable).unwrap_or(0);
    let left = cross(&curve[..=first_unstable]);
    let right = cross(&curve[last_unstable..]);
    let height = match (left, right) {
        (Some(a), Some(b)) => (b - a).abs(),
        _ => 0.0,
    };
    (hi - lo, height, centre)
}

impl Maneuvering for Spiral {
    fn example() -> Self {
        Spiral::new(vec![0.3, 0.0, -0.3, 0.0, 0.3], 5.0)
    }

    fn word(&self) -> &'static str {
        "spiral"
    }

    fn describe(&self) -> String {
        let max = self.largest_angle();
        format!(
            "spiral, δ from {}° to {}° and back in {} steps of {} s (δ > 0 is rudder to port)",
            num(self.angles.first().copied().unwrap_or(0.0).to_degrees()),
            num(-max
                .copysign(self.angles.first().copied().unwrap_or(1.0))
                .to_degrees()),
            self.angles.len(),
            num(self.hold_s)
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        if !(self.hold_s.is_finite() && self.hold_s > 0.0) {
            return Err(SimError::options(
                format!("the spiral's hold is {} s", num(self.hold_s)),
                "give a positive time for each step (⟨hold=300⟩)",
            ));
        }
        if self.angles.is_empty() || self.angles.iter().any(|a| !a.is_finite()) {
            return Err(SimError::options(
                "the spiral has no finite rudder angles",
                "give its largest angle and step (⟨rudder=25⟩, ⟨rudder_step=5⟩)",
            ));
        }
        Ok(self.angles.iter().any(|a| *a != 0.0))
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Table(&self.commands)
    }

    fn duration(&self) -> Option<f64> {
        Some(self.angles.len() as f64 * self.hold_s)
    }

    fn measured_as_turn(&self) -> bool {
        false
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        let mut points = Vec::new();
        for (i, a) in self.angles.iter().enumerate() {
            let end = (i + 1) as f64 * self.hold_s;
            let Some((y, settled)) = settled_at(run, model, end, self.hold_s) else {
                break;
            };
            let (r, speed) = (y[5], y[3].hypot(y[4]));
            points.push(SpiralPoint {
                // The step's round angle, not its round trip through radians.
                delta_deg: (a.to_degrees() * 1e9).round() / 1e9,
                r_deg_s: r.to_degrees(),
                r_prime: r * model.lpp / speed,
                speed_ratio: speed / model.u0,
                steady: settled,
            });
        }
        let turn_at = self.angles.len() / 2 + 1;
        let ascending = points.split_off(turn_at.min(points.len()));
        let descending = points;
        let reached = descending
            .iter()
            .chain(&ascending)
            .fold(0.0, |m: f64, p| m.max(p.r_deg_s.abs()))
            .to_radians();
        let delta_max = self.largest_angle();
        let r_max = if reached > 0.0 {
            reached
        } else {
            0.5 * model.u0 / model.lpp
        };
        let reverse = steady_curve(model, r_max, delta_max);
        // The straight course's δ: the steady curve's point at r = 0 (none when there
        // is no trim).
        let neutral = reverse
            .iter()
            .find(|p| p.r_deg_s == 0.0)
            .map_or(0.0, |p| p.delta_deg);
        let (width, height, centre) = loop_of(&reverse, neutral);
        let unsteady: Vec<String> = descending
            .iter()
            .chain(&ascending)
            .filter(|p| !p.steady)
            .map(|p| format!("{}°", num(p.delta_deg)))
            .collect();
        let closed = width == 0.0
            || (reverse.first().is_some_and(|p| p.stable)
                && reverse.last().is_some_and(|p| p.stable));
        let warnings = self.warnings(&reverse, closed, reached, &unsteady);
        let line = if width > 0.0 {
            format!(
                "spiral: course-unstable, loop {}° wide (δ {}° to {}°) and {}°/s high; {} steps, r from {}°/s to {}°/s{}",
                fixed(width, 2),
                fixed(centre - 0.5 * width, 2),
                fixed(centre + 0.5 * width, 2),
                fixed(height, 3),
                self.angles.len(),
                fixed(-reached.to_degrees(), 3),
                fixed(reached.to_degrees(), 3),
                not_valid(run)
            )
        } else {
            format!(
                "spiral: course-stable, no loop (neutral rudder {}°); {} steps, r from {}°/s to {}°/s{}",
                fixed(neutral, 2),
                self.angles.len(),
                fixed(-reached.to_degrees(), 3),
                fixed(reached.to_degrees(), 3),
                not_valid(run)
            )
        };
        let metrics = SpiralMetrics {
            unstable: width > 0.0,
            loop_closed: closed,
            loop_width_deg: width,
            loop_height_deg_s: height,
            neutral_deg: centre,
            unsteady_steps: unsteady.len(),
            descending,
            ascending,
            reverse,
        };
        Measured {
            set: Some(MeasureSet::Spiral(metrics)),
            lines: vec![line],
            criteria: Vec::new(),
            warnings,
        }
    }

    /// The loop's width when there is one (a course-stable spiral has none).
    fn ranked_by(&self, set: &MeasureSet) -> Option<&'static str> {
        matches!(set, MeasureSet::Spiral(m) if m.unstable && m.loop_closed && m.loop_width_deg > 0.0)
            .then_some("loop_width_deg")
    }

    fn figures(&self, set: &MeasureSet, _run: &Run) -> Vec<Figure> {
        let MeasureSet::Spiral(m) = set else {
            return Vec::new();
        };
        let pts = |p: &[SpiralPoint]| p.iter().map(|p| (p.delta_deg, p.r_deg_s)).collect();
        let mut curves = vec![
            Curve {
                label: "direct spiral, δ decreasing".into(),
                points: pts(&m.descending),
                stroke: Stroke::Points,
            },
            Curve {
                label: "direct spiral, δ increasing".into(),
                points: pts(&m.ascending),
                stroke: Stroke::Points,
            },
        ];
        // The steady curve in runs of one stability, each run its own curve (a line
        // never joins the two stable branches across the loop) under its label.
        for run in m.reverse.chunk_by(|a, b| a.stable == b.stable) {
            let stable = run[0].stable;
            curves.push(Curve {
                label: if stable {
                    "steady turns (reverse spiral)".into()
                } else {
                    "unstable steady turns (the loop)".into()
                },
                points: run.iter().map(|p| (p.delta_deg, p.r_deg_s)).collect(),
                stroke: if stable { Stroke::Line } else { Stroke::Dashed },
            });
        }
        vec![Figure {
            stem: "spiral",
            xlabel: "rudder angle δ [deg] (δ > 0 to port)".into(),
            panels: vec![("yaw rate r [deg/s] (r > 0 to starboard)".into(), curves)],
        }]
    }
}
