//! The maneuver's command logic, shared by the fixed-step runs (`maneuver`) and the
//! adaptive one (`run_adaptive`).

use crate::simulate::adaptive::Vec7;
use crate::simulate::maneuvers::{Maneuver, Steering};

/// The maneuver's command logic, shared by the fixed-step and the adaptive runs.
pub(super) struct Course<'a> {
    pub(super) steering: Steering<'a>,
    /// The rudder angle at execute: a schedule's command before its first time.
    d0: f64,
    /// The side of the zig-zag's current rudder (+1, −1; 0 for other maneuvers).
    pub(super) zz_sign: f64,
}

impl<'a> Course<'a> {
    pub(super) fn new(maneuver: &'a Maneuver, d0: f64) -> Self {
        let steering = maneuver.logic().steering();
        let zz_sign = match steering {
            Steering::Reversing { angle, .. } => angle.signum(),
            _ => 0.0,
        };
        Course {
            steering,
            d0,
            zz_sign,
        }
    }

    /// The command that holds from time t on.
    pub(super) fn command(&self, t: f64) -> f64 {
        match self.steering {
            Steering::Hold(angle) => angle,
            Steering::Reversing { angle, .. } => self.zz_sign * angle.abs(),
            Steering::Table(cmds) => {
                let k = cmds.partition_point(|(tc, _)| *tc <= t);
                if k == 0 {
                    self.d0
                } else {
                    cmds[k - 1].1
                }
            }
            Steering::Crab { .. } => 0.0,
        }
    }

    /// The zig-zag's check g = heading turned − reversal heading (the rudder reverses
    /// where it rises through 0); None for other maneuvers.
    pub(super) fn check(&self) -> Option<impl Fn(&Vec7) -> f64> {
        match self.steering {
            Steering::Reversing { heading, .. } => {
                let sign = self.zz_sign;
                Some(move |y: &Vec7| -sign * y[2] - heading)
            }
            _ => None,
        }
    }
}
