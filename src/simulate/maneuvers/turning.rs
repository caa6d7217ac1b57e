//! The turning circle: the rudder to one angle at execute and held (IMO MSC.137(76)
//! 5.3.1: advance, tactical diameter).

use super::law::{finite_angle, not_valid, Maneuvering, MeasureSet, Measured, Steering};
use crate::core::text::{fixed, num, opt};
use crate::simulate::error::SimError;
use crate::simulate::measures::{imo_turning, turning_metrics};
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;

/// Step to `angle` \[rad\] at t = 0 and hold (sign as the convention: + to port).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turning {
    /// Rudder angle \[rad\].
    pub angle: f64,
}

/// "to port" for δ > 0, else "to starboard".
pub(crate) fn side(angle: f64) -> &'static str {
    if angle > 0.0 {
        "to port"
    } else {
        "to starboard"
    }
}

/// A run measured as a turning circle, judged by the IMO turning criteria or not.
pub(super) fn measured_as_turn(model: &ShipModel, run: &Run, judged: bool) -> Measured {
    let t = turning_metrics(run, model.lpp, model.u0);
    let line = format!(
        "advance {} m, transfer {} m, tactical diameter {} m, steady turning diameter {} m, drift {}°, U/U0 {}{}",
        opt(t.advance_m, 1),
        opt(t.transfer_m, 1),
        opt(t.tactical_diameter_m, 1),
        opt(Some(t.turning_diameter_m).filter(|x| x.is_finite()), 1),
        fixed(t.drift_deg, 2),
        fixed(t.speed_ratio, 3),
        not_valid(run)
    );
    let mut warnings = Vec::new();
    if t.tactical_diameter_m.is_none() {
        let psi = |s: Option<&crate::simulate::model::State>| s.map_or(0.0, |s| s.psi);
        let turned = (psi(run.states.last()) - psi(run.states.first()))
            .abs()
            .to_degrees();
        let (needed, what) = if t.advance_m.is_none() {
            (90, "the advance, the transfer and the tactical diameter")
        } else {
            (180, "the tactical diameter")
        };
        warnings.push(format!(
            "the heading changed by {}° over the run, less than the {needed}° that {what} need: no value for them; simulate longer ({})",
            fixed(turned, 1),
            crate::core::text::option("duration")
        ));
    }
    Measured {
        criteria: if judged { imo_turning(&t) } else { Vec::new() },
        set: Some(MeasureSet::Turning(t)),
        lines: vec![line],
        warnings,
    }
}

impl Maneuvering for Turning {
    fn example() -> Self {
        Turning { angle: 0.3 }
    }

    fn word(&self) -> &'static str {
        "turning"
    }

    fn describe(&self) -> String {
        format!(
            "turning circle, δ = {}° ({}; δ > 0 is rudder to port)",
            num(self.angle.to_degrees()),
            side(self.angle)
        )
    }

    fn check(&self) -> Result<bool, SimError> {
        finite_angle(self.angle, "the rudder angle")?;
        Ok(self.angle != 0.0)
    }

    fn steering(&self) -> Steering<'_> {
        Steering::Hold(self.angle)
    }

    fn duration(&self) -> Option<f64> {
        None
    }

    fn measured_as_turn(&self) -> bool {
        true
    }

    fn measure(&self, model: &ShipModel, run: &Run) -> Measured {
        let mut m = measured_as_turn(model, run, true);
        // 0° is no slip (it is 0 in radians too): a turn made by steered azimuth
        // thrusters holds the rudder at 0.
        let deg = self.angle.abs().to_degrees();
        if deg > 0.0 && deg < 1.0 {
            m.warnings.push(format!(
                "a rudder angle of {}° is below 1°: the angle is in degrees (a {} meant in radians is {}°)",
                num(deg),
                num(deg),
                num(deg.to_degrees())
            ));
        }
        m
    }
}
