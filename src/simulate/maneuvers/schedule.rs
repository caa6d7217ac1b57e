//! A rudder schedule: commands at times, each held until the next, measured as a turn
//! (not judged by the IMO turning criteria: it is not their maneuver).

use super::law::{Maneuvering, Measured, Steering};
use crate::core::text::num;
use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;

/// Commands (t \[s\], δ \[rad\]), each held until the next.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// The commands, in time order.
    pub commands: Vec<(f64, f64)>,
}

impl Maneuvering for Schedule {
    fn example() -> Self {
        Schedule {
            commands: vec![(0.0, 0.3), (5.0, -0.3), (10.0, 0.0)],
        }
    }

    fn word(&self) -> &'static str {
        "schedule"
    }

    fn describe(&self) -> String {
        format!(
            "rudder schedule of {} commands (δ > 0 is to port)",
            self.commands.len()
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        for (t, d) in &self.commands {
            if !t.is_finite() || !d.is_finite() {
                return Err(SimError::options(
                    format!("a command at t = {} s is δ = {}", num(*t), num(*d)),
                    "give finite times and angles",
                ));
            }
        }
        Ok(self.commands.iter().any(|(_, d)| *d != 0.0))
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Table(&self.commands)
    }

    fn duration(&self) -> Option<f64> {
        None
    }

    fn measured_as_turn(&self) -> bool {
        true
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        super::turning::measured_as_turn(model, run, false)
    }
}
