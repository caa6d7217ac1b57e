//! The tunnel thrusters' commands of a model: each device's setting from each time on.

use crate::simulate::error::SimError;
use crate::simulate::model::ShipModel;

impl ShipModel {
    /// Commands for the tunnel thruster `name`: from each time \[s\] on, its setting
    /// (fraction of the rate, negative to reverse, 0 off), in time order.
    ///
    /// # Errors
    /// [`SimError::Options`] for a device the model lacks or a setting out of range.
    pub fn command_tunnel(&mut self, name: &str, steps: Vec<(f64, f64)>) -> Result<(), SimError> {
        let Some(k) = self.tunnels.iter().position(|(t, _)| t.name == name) else {
            let have: Vec<String> = self
                .tunnels
                .iter()
                .map(|(t, _)| format!("`{}`", t.name))
                .collect();
            return Err(SimError::options(
                format!("no tunnel thruster `{name}`"),
                if have.is_empty() {
                    "the model has none: add `tunnel_thrusters` to a coefficient file".into()
                } else {
                    format!("name one the model has: {}", have.join(", "))
                },
            ));
        };
        if let Some((t, s)) = steps
            .iter()
            .find(|(t, s)| !(t.is_finite() && s.is_finite() && s.abs() <= 1.0))
        {
            return Err(SimError::options(
                format!(
                    "tunnel thruster `{name}`: setting {} at t = {} s",
                    crate::core::text::num(*s),
                    crate::core::text::num(*t)
                ),
                "a finite time and a setting within ±1 (fraction of the rate)",
            ));
        }
        if steps.windows(2).any(|w| w[1].0 < w[0].0) {
            return Err(SimError::options(
                format!("tunnel thruster `{name}`: the commands' times go back"),
                "give them in time order",
            ));
        }
        self.tunnel_commands[k] = steps;
        Ok(())
    }
}
