//! The measures of the spiral and the pull-out, apart from their command logic so that
//! the maneuvers' shared law (`law`) can name them without importing the maneuvers.

use serde::Serialize;

/// One side of a pull-out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PullOutSide {
    /// The turn's rudder angle \[deg\].
    pub delta_deg: f64,
    /// Yaw rate of the turn when the rudder is released \[deg/s\].
    pub r_turn_deg_s: f64,
    /// Yaw rate at the end of the release \[deg/s\]: the residual.
    pub r_residual_deg_s: f64,
    /// The residual as r L/U0.
    pub r_residual_prime: f64,
    /// Time from the release until r is half the turn's \[s\] (absent: it never is).
    pub half_time_s: Option<f64>,
    /// r had settled by the end of the release (it changed by at most 2 % plus
    /// 0.002 U0/L over its last quarter).
    pub settled: bool,
}

/// A pull-out's measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PullOutMetrics {
    /// Both sides decay to the same r (within 0.002 U0/L): one equilibrium at
    /// midships, course-stable (zero r, or a steady turn where the neutral rudder is
    /// not midships).
    pub stable: bool,
    /// The gap between the residuals of the two sides \[deg/s\]: the spiral loop's
    /// height (0 for a stable ship).
    pub residual_gap_deg_s: f64,
    /// The first side.
    pub first: PullOutSide,
    /// The second side.
    pub second: PullOutSide,
}

/// One step of the direct spiral: the rudder and the turn it settled to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpiralPoint {
    /// Rudder angle \[deg\] (δ > 0 to port).
    pub delta_deg: f64,
    /// Yaw rate at the end of the hold \[deg/s\] (r > 0 to starboard).
    pub r_deg_s: f64,
    /// r L/U at the step's own speed U.
    pub r_prime: f64,
    /// U/U0 at the end of the hold.
    pub speed_ratio: f64,
    /// r changed by at most 2 % (plus 0.002 U0/L) over the last quarter of the hold.
    pub steady: bool,
}

/// One steady turn of the reverse spiral: the δ that holds the yaw rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyPoint {
    /// Yaw rate \[deg/s\].
    pub r_deg_s: f64,
    /// r L/U at the turn's speed U.
    pub r_prime: f64,
    /// The rudder angle that holds it \[deg\].
    pub delta_deg: f64,
    /// U/U0 of the turn.
    pub speed_ratio: f64,
    /// Drift angle β \[deg\].
    pub drift_deg: f64,
    /// The turn is stable (dδ/dr < 0): a direct spiral can reach it.
    pub stable: bool,
}

/// A spiral's measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpiralMetrics {
    /// The direct spiral's steps on the way from the first side to the other.
    pub descending: Vec<SpiralPoint>,
    /// Its steps on the way back.
    pub ascending: Vec<SpiralPoint>,
    /// The reverse spiral: the model's steady turns over the yaw rates the steps reach,
    /// in increasing r.
    pub reverse: Vec<SteadyPoint>,
    /// The steady turns have a loop (dδ/dr > 0 somewhere): the ship is course-unstable.
    pub unstable: bool,
    /// A stable turn closes the loop on each side within the turns reached (true with
    /// no loop); false: the width and height are lower bounds.
    pub loop_closed: bool,
    /// Width of the loop \[deg\]: the δ range with two stable turns (0: none).
    pub loop_width_deg: f64,
    /// Height of the loop \[deg/s\]: the jump of r between the two stable turns at the
    /// loop's centre angle (0: none).
    pub loop_height_deg_s: f64,
    /// The centre of the loop \[deg\] (the neutral rudder angle of a stable ship: the
    /// δ of the straight course).
    pub neutral_deg: f64,
    /// Steps whose r had not settled by the end of its hold.
    pub unsteady_steps: usize,
}
