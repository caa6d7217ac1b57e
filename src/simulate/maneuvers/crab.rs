//! The crab: sideways from rest, the azimuth thrusters abeam, the heading held by a
//! tunnel thruster (the physics is the simulator's `crab` module).

use super::law::{Maneuvering, MeasureSet, Measured, Steering};
use crate::core::text::{fixed, num, opt};
use crate::simulate::crab::{crab_metrics, CrabMetrics};
use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;

/// A crab from rest (or `RunOptions::initial`): the azimuth thrusters abeam, a tunnel
/// thruster holding the heading (see the `crab` module of the simulator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crab {
    /// +1 to starboard, −1 to port.
    pub side: f64,
    /// Period of the heading loop \[s\].
    pub heading_period_s: f64,
}

impl Maneuvering for Crab {
    fn example() -> Self {
        Crab {
            side: 1.0,
            heading_period_s: 60.0,
        }
    }

    fn word(&self) -> &'static str {
        "crab"
    }

    fn describe(&self) -> String {
        format!(
            "crab to {} from rest (heading held by the tunnel thruster, {} s loop)",
            if self.side > 0.0 { "starboard" } else { "port" },
            num(self.heading_period_s)
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        if self.side.abs() != 1.0 {
            return Err(SimError::options(
                format!("the crab's side is {}", num(self.side)),
                "+1 to starboard, -1 to port",
            ));
        }
        Ok(false)
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Crab {
            side: self.side,
            heading_period_s: self.heading_period_s,
        }
    }

    fn duration(&self) -> Option<f64> {
        None
    }

    fn measured_as_turn(&self) -> bool {
        false
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        let valid = run.validity.is_valid();
        match crab_metrics(model, run, self.side) {
            Some(c) => Measured {
                lines: vec![crab_line(&c, valid)],
                set: Some(MeasureSet::Crab(c)),
                ..Measured::default()
            },
            None => Measured::default(),
        }
    }

    /// The crab speed.
    fn ranked_by(&self, set: &MeasureSet) -> Option<&'static str> {
        matches!(set, MeasureSet::Crab(_)).then_some("crab_speed_m_s")
    }
}

/// A crab's measures, for people.
fn crab_line(c: &CrabMetrics, valid: bool) -> String {
    let mut line = format!(
        "crab: sway {} m/s at the end{} (90 % of it at {} s), {} m sideways and {} m ahead; heading within {}° ({}° at the end); {} at {} at the end, {} at most, at its limit {} % of the run",
        fixed(c.crab_speed_m_s, 3),
        if c.steady { ", steady" } else { ", not yet steady: run longer" },
        opt(c.rise_time_s, 1),
        fixed(c.sideways_m, 1),
        fixed(c.ahead_m, 1),
        fixed(c.heading_max_deg.abs(), 2),
        fixed(c.heading_end_deg, 2),
        c.hold_device,
        fixed(c.hold_setting_end, 3),
        fixed(c.hold_setting_max, 3),
        fixed(c.hold_saturated_share * 100.0, 0)
    );
    if c.hold_saturated_share > 0.0 {
        line.push_str(": there it could not hold the heading");
    }
    if !valid {
        line.push_str(" (not valid: the run diverged)");
    }
    line
}
