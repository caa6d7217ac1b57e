//! The devices and the steering gear a coefficient file may carry (extensions of
//! spec §3): azimuth thrusters with their mode and options, and the rudder.

use serde::{Deserialize, Serialize};

/// An azimuth thruster simulated as a device (thesis Sec. 6.4.3, 6.5): its Eq. 6.18
/// terms (prime system at U0, per thruster), where it sits and how it runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AzimuthThruster {
    /// Name (`port`, `starboard`).
    pub name: String,
    /// Position from G, forward \[m\] (aft negative).
    pub x_m: f64,
    /// Position from G, to starboard \[m\].
    pub y_m: f64,
    /// Propeller diameter \[m\].
    pub diameter_m: f64,
    /// Propeller rate n at the propulsion point \[rev/s\].
    pub rate_hz: f64,
    /// Wake fraction w: the advance speed is (1 − w) u.
    pub wake: f64,
    /// X'0 (thrust at δ = 0).
    pub x0: f64,
    /// Y'0.
    #[serde(default)]
    pub y0: f64,
    /// Y'_δ \[1/rad\].
    pub yd: f64,
    /// Y'_δδδ \[1/rad³\].
    pub yddd: f64,
    /// N'0.
    #[serde(default)]
    pub n0: f64,
    /// N'_δ.
    pub nd: f64,
    /// N'_δδδ.
    pub nddd: f64,
    /// How it runs.
    #[serde(default)]
    pub mode: ThrusterMode,
    /// Open-water thrust coefficient rows \[J, K_T\] (thrust / ρn²D⁴ along the azimuth
    /// angle), J increasing: the thruster's force where a `low_speed` hull takes over
    /// from Eq. 6.18 (see [`crate::devices::low_speed`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub open_water: Vec<[f64; 2]>,
}

/// How an azimuth thruster runs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrusterMode {
    /// Follows the steering command (the simulator's δ).
    #[default]
    Steered,
    /// Held at this azimuth angle \[deg\], thrusting.
    Fixed(f64),
    /// Not working: no force.
    Off,
}

/// Options of the azimuth thruster devices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AzimuthOptions {
    /// The azimuth-speed corrector of Eq. 6.25–6.26, `2.5 (f + r)` in k_y (f and r in
    /// rev/s).
    #[serde(default = "yes")]
    pub corrector: bool,
    /// Cross-flow reduction factors (c1, c2) of Eq. 6.27 (None: no cross-flow).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crossflow: Option<[f64; 2]>,
}

fn yes() -> bool {
    true
}

impl Default for AzimuthOptions {
    fn default() -> Self {
        AzimuthOptions {
            corrector: true,
            crossflow: None,
        }
    }
}

/// Steering gear data of a coefficient file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RudderSpec {
    /// Largest angle \[deg\].
    pub max_deg: f64,
    /// Largest rate \[deg/s\].
    pub rate_max_degps: f64,
    /// First-order lag \[s\].
    #[serde(default)]
    pub time_constant_s: f64,
}
