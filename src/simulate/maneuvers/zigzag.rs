//! The zig-zag: the rudder reversed whenever the heading has turned the check angle
//! (IMO MSC.137(76) 5.3.3: overshoots, initial turning time).

use super::law::{finite_angle, not_valid, Maneuvering, MeasureSet, Measured, Steering};
use super::turning::side;
use crate::core::text::{num, opt};
use crate::simulate::measures::{imo_zigzag, zigzag_metrics};
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;
use crate::simulate::SimError;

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
}
