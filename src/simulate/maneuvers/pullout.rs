//! The pull-out: a turn held until steady, the rudder then returned to midships and r
//! followed as it decays, to one side and then the other. A course-stable ship's r
//! decays to zero both ways; a course-unstable one keeps a residual r, and the two
//! residuals are the height of its spiral loop (explanatory notes to IMO MSC.137(76),
//! MSC/Circ.1053, 4.3).

use super::law::{
    not_valid, settled_at, state_at, Curve, Figure, Maneuvering, MeasureSet, Measured, Steering,
    Stroke,
};
use super::metrics::{PullOutMetrics, PullOutSide};
use crate::core::text::{fixed, num};
use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;

/// The pull-out: `angle` \[rad\] held `hold_s`, midships for `hold_s`, then −`angle`
/// held and midships again: four holds.
#[derive(Debug, Clone, PartialEq)]
pub struct PullOut {
    angle: f64,
    hold_s: f64,
    commands: Vec<(f64, f64)>,
}

impl PullOut {
    /// The pull-out with the first turn at `angle` \[rad\] (δ > 0 to port), each of the
    /// four phases (turn, release, turn the other way, release) `hold_s` \[s\] long.
    pub fn new(angle: f64, hold_s: f64) -> Self {
        let commands = vec![
            (0.0, angle),
            (hold_s, 0.0),
            (2.0 * hold_s, -angle),
            (3.0 * hold_s, 0.0),
        ];
        PullOut {
            angle,
            hold_s,
            commands,
        }
    }

    /// The first turn's rudder angle \[rad\].
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// Each phase's length \[s\].
    pub fn hold_s(&self) -> f64 {
        self.hold_s
    }
}

/// One side: the turn from `t0` to `t0 + hold`, the release to `t0 + 2 hold`.
fn side(model: &ShipModel, run: &Run, angle: f64, t0: f64, hold: f64) -> Option<PullOutSide> {
    let r_turn = state_at(run, t0 + hold)?[5];
    let (end, settled) = settled_at(run, model, t0 + 2.0 * hold, hold)?;
    let r_res = end[5];
    // The first time after the release that |r| is half the turn's, interpolated
    // linearly between the samples that bracket it (a sensitivity study divides its
    // changes, so it must not move in whole output steps).
    let release = t0 + hold;
    let target = 0.5 * r_turn.abs();
    let k = run
        .states
        .iter()
        .position(|s| s.t > release && s.r.abs() <= target);
    let half = k
        .map(|k| {
            let b = &run.states[k];
            match k.checked_sub(1).map(|j| &run.states[j]) {
                Some(a) if a.t >= release && a.r.abs() > target => {
                    let w = (a.r.abs() - target) / (a.r.abs() - b.r.abs());
                    a.t + w * (b.t - a.t) - release
                }
                _ => b.t - release,
            }
        })
        .filter(|t| *t <= hold);
    Some(PullOutSide {
        delta_deg: angle.to_degrees(),
        r_turn_deg_s: r_turn.to_degrees(),
        r_residual_deg_s: r_res.to_degrees(),
        r_residual_prime: r_res * model.lpp / model.u0,
        half_time_s: half,
        settled,
    })
}

impl Maneuvering for PullOut {
    fn example() -> Self {
        PullOut::new(0.3, 5.0)
    }

    fn word(&self) -> &'static str {
        "pullout"
    }

    fn describe(&self) -> String {
        format!(
            "pull-out from δ = {}° then {}°, each turn and release {} s (δ > 0 is rudder to port)",
            num(self.angle.to_degrees()),
            num(-self.angle.to_degrees()),
            num(self.hold_s)
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        super::law::finite_angle(self.angle, "the pull-out's rudder angle")?;
        if self.angle == 0.0 {
            return Err(SimError::options(
                "the pull-out's rudder angle is 0°: there is no turn to pull out of",
                "give the turn's angle (⟨rudder=20⟩)",
            ));
        }
        if !(self.hold_s.is_finite() && self.hold_s > 0.0) {
            return Err(SimError::options(
                format!("the pull-out's hold is {} s", num(self.hold_s)),
                "give a positive time for each turn and release (⟨hold=300⟩)",
            ));
        }
        Ok(true)
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Table(&self.commands)
    }

    fn duration(&self) -> Option<f64> {
        Some(4.0 * self.hold_s)
    }

    fn measured_as_turn(&self) -> bool {
        false
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        let h = self.hold_s;
        let (Some(first), Some(second)) = (
            side(model, run, self.angle, 0.0, h),
            side(model, run, -self.angle, 2.0 * h, h),
        ) else {
            return Measured {
                lines: vec![format!(
                    "pull-out: not measured, the run ended before both releases{}",
                    not_valid(run)
                )],
                ..Measured::default()
            };
        };
        let floor = (0.002 * model.u0 / model.lpp).to_degrees();
        // One equilibrium at midships (both sides decay to the same r: zero, or a
        // steady turn where the neutral rudder is not midships) is course stability;
        // two (a residual to each side) are the spiral loop.
        let gap = (first.r_residual_deg_s - second.r_residual_deg_s).abs();
        let stable = gap <= floor;
        let gap = if stable { 0.0 } else { gap };
        let mut warnings = Vec::new();
        for s in [&first, &second].into_iter().filter(|s| !s.settled) {
            let what = format!(
                "the pull-out from δ = {}°: r was still changing at the end of the release ({}°/s), so its residual is not final",
                num(s.delta_deg),
                fixed(s.r_residual_deg_s, 4),
            );
            let fix = format!("hold longer (⟨hold={}⟩)", num((2.0 * h).round()));
            warnings.push(crate::core::problem::Problem::new(what, fix).to_string());
        }
        // The loop sits around the neutral rudder (the straight course's); midships far
        // from it tests the equilibrium of a steady turn instead.
        if let Some(t) = &run.trim {
            let neutral = t.delta.to_degrees();
            if stable && neutral.abs() >= 0.5 {
                warnings.push(format!(
                    "the neutral rudder angle is {}° (the straight course's), so released to midships the ship settles to the steady turn of δ = 0° ({}°/s) both ways: this pull-out cannot show a loop around the neutral angle; the spiral does (⟨maneuver=spiral⟩)",
                    fixed(neutral, 2),
                    fixed(0.5 * (first.r_residual_deg_s + second.r_residual_deg_s), 3)
                ));
            }
        }
        let line = format!(
            "pull-out: {}; r from {}°/s to a residual {}°/s, and from {}°/s to {}°/s{}",
            if stable {
                "course-stable (r decays to the same value both ways)".to_string()
            } else {
                format!(
                    "course-unstable, residuals {}°/s apart (the spiral loop's height)",
                    fixed(gap, 3)
                )
            },
            fixed(first.r_turn_deg_s, 3),
            fixed(first.r_residual_deg_s, 3),
            fixed(second.r_turn_deg_s, 3),
            fixed(second.r_residual_deg_s, 3),
            not_valid(run)
        );
        Measured {
            set: Some(MeasureSet::PullOut(PullOutMetrics {
                first,
                second,
                stable,
                residual_gap_deg_s: gap,
            })),
            lines: vec![line],
            criteria: Vec::new(),
            warnings,
        }
    }

    /// The gap between the residuals of an unstable ship; the first side's half time
    /// of a stable one (how fast the turn dies out).
    fn ranked_by(&self, set: &MeasureSet) -> Option<&'static str> {
        match set {
            MeasureSet::PullOut(m) if !m.stable => Some("residual_gap_deg_s"),
            MeasureSet::PullOut(m) if m.first.half_time_s.is_some() => Some("first.half_time_s"),
            _ => None,
        }
    }

    fn figures(&self, set: &MeasureSet, run: &Run) -> Vec<Figure> {
        let MeasureSet::PullOut(m) = set else {
            return Vec::new();
        };
        let h = self.hold_s;
        let release = |t0: f64| -> Vec<(f64, f64)> {
            run.states
                .iter()
                .filter(|s| s.t >= t0 && s.t <= t0 + h)
                .map(|s| (s.t - t0, s.r.to_degrees()))
                .collect()
        };
        let label = |s: &PullOutSide| format!("after δ = {}°", num(s.delta_deg));
        vec![Figure {
            stem: "pull-out",
            xlabel: "time since the rudder went midships [s]".into(),
            panels: vec![(
                "yaw rate r [deg/s] (r > 0 to starboard)".into(),
                vec![
                    Curve {
                        label: label(&m.first),
                        points: release(h),
                        stroke: Stroke::Line,
                    },
                    Curve {
                        label: label(&m.second),
                        points: release(3.0 * h),
                        stroke: Stroke::Dashed,
                    },
                ],
            )],
        }]
    }
}
