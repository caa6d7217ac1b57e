//! The zig-zag: the rudder reversed whenever the heading has turned the check angle
//! (IMO MSC.137(76) 5.3.3: overshoots, initial turning time).

use super::law::{
    finite_angle, not_valid, Curve, Figure, Maneuvering, MeasureSet, Measured, Steering, Stroke,
};
use super::turning::side;
use crate::core::text::{num, opt};
use crate::simulate::error::SimError;
use crate::simulate::measures::{imo_zigzag, zigzag_metrics};
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;

/// Zig-zag: `angle` \[rad\] first, reversed whenever the heading is `heading` \[rad\] off
/// the initial course on the side the rudder turns to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZigZag {
    /// Rudder angle \[rad\] (sign gives the first side).
    pub angle: f64,
    /// Heading change that triggers each reversal \[rad\].
    pub heading: f64,
}

impl Maneuvering for ZigZag {
    fn example() -> Self {
        ZigZag {
            angle: 0.3,
            heading: 0.3,
        }
    }

    fn word(&self) -> &'static str {
        "zigzag"
    }

    fn describe(&self) -> String {
        format!(
            "{}°/{}° zig-zag, first rudder {} (δ = {}°; δ > 0 is to port)",
            num(self.angle.abs().to_degrees()),
            num(self.heading.to_degrees()),
            side(self.angle),
            num(self.angle.to_degrees())
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        finite_angle(self.angle, "the rudder angle")?;
        let heading = self.heading;
        if !(heading.is_finite() && heading > 0.0) {
            let value = if heading.is_finite() {
                format!("{}°", num(heading.to_degrees()))
            } else {
                num(heading)
            };
            return Err(SimError::options(
                format!("the zig-zag heading change is {value}"),
                "give a positive angle",
            ));
        }
        Ok(true)
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Reversing {
            angle: self.angle,
            heading: self.heading,
        }
    }

    fn duration(&self) -> Option<f64> {
        None
    }

    fn measured_as_turn(&self) -> bool {
        false
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        let z = zigzag_metrics(run, self.angle, self.heading, model.lpp);
        let line = format!(
            "first overshoot {}°, second overshoot {}°, initial turning time {} s{}",
            opt(z.overshoot1_deg, 2),
            opt(z.overshoot2_deg, 2),
            opt(z.initial_turning_time_s, 1),
            not_valid(run)
        );
        let l_over_v = model.lpp / model.u0;
        let criteria = imo_zigzag(
            &z,
            self.angle.abs().to_degrees(),
            self.heading.to_degrees(),
            l_over_v,
        );
        Measured {
            set: Some(MeasureSet::ZigZag(z)),
            lines: vec![line],
            criteria,
            warnings: Vec::new(),
        }
    }

    /// The curves a zig-zag is read by: the heading and the rudder against time, the
    /// check angles ±ψ_c, and each overshoot marked at its peak (the heading's extreme
    /// between two checks, where r changes sign).
    /// The first overshoot.
    fn ranked_by(&self, set: &MeasureSet) -> Option<&'static str> {
        matches!(set, MeasureSet::ZigZag(z) if z.overshoot1_deg.is_some())
            .then_some("overshoot1_deg")
    }

    fn figures(&self, set: &MeasureSet, run: &Run) -> Vec<Figure> {
        let MeasureSet::ZigZag(z) = set else {
            return Vec::new();
        };
        let series = |f: &dyn Fn(&crate::simulate::model::State) -> f64| {
            run.states.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>()
        };
        let t1 = run.states.last().map_or(0.0, |s| s.t);
        let check = self.heading.to_degrees();
        let peaks: Vec<(f64, f64)> = run
            .states
            .windows(2)
            .filter(|w| w[0].r.signum() != w[1].r.signum() && w[0].r != 0.0)
            .map(|w| (w[1].t, w[1].psi.to_degrees()))
            .filter(|(_, psi)| psi.abs() > check)
            .collect();
        let over = |o: Option<f64>| o.map_or("–".to_string(), |o| format!("{}°", num(o)));
        vec![Figure {
            stem: "zigzag",
            xlabel: "t after execute [s]".into(),
            panels: vec![
                (
                    "ψ, δ [deg]".into(),
                    vec![
                        Curve {
                            label: "heading ψ (> 0 to starboard)".into(),
                            points: series(&|s| s.psi.to_degrees()),
                            stroke: Stroke::Line,
                        },
                        Curve {
                            label: "rudder δ (> 0 to port)".into(),
                            points: series(&|s| s.delta.to_degrees()),
                            stroke: Stroke::Dashed,
                        },
                        Curve {
                            label: format!("check angles ±{}°", num(check)),
                            points: vec![(0.0, check), (t1, check)],
                            stroke: Stroke::Dashed,
                        },
                        Curve {
                            label: format!("check angles ±{}°", num(check)),
                            points: vec![(0.0, -check), (t1, -check)],
                            stroke: Stroke::Dashed,
                        },
                        Curve {
                            label: format!(
                                "overshoot peaks (1st {}, 2nd {})",
                                over(z.overshoot1_deg),
                                over(z.overshoot2_deg)
                            ),
                            points: peaks,
                            stroke: Stroke::Points,
                        },
                    ],
                ),
                (
                    "r [deg/s]".into(),
                    vec![Curve {
                        label: "yaw rate r".into(),
                        points: series(&|s| s.r.to_degrees()),
                        stroke: Stroke::Line,
                    }],
                ),
            ],
        }]
    }
}
