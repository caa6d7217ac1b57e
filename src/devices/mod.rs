//! The devices' physics, on the floor above [`crate::core`]: the azimuth thruster's
//! forces and data ([`thruster`], thesis Eq. 6.15–6.18, 6.25–6.28), its Bayesian-
//! regularized network models ([`network`], Eq. 4.10–4.24), the bow tunnel thruster
//! ([`tunnel`], Sec. 4.3.2, Eq. 4.31–4.34) and the low-speed hull that the simulator
//! hands over to at rest ([`low_speed`]: Hooft's cross-flow drag), and the MMG standard method's hull,
//! propeller and rudder ([`mmg`], Yasukawa & Yoshimura 2015).
//!
//! Devices know nothing of coefficient files, campaigns or the simulator: those floors
//! use them.

pub mod low_speed;
pub mod mmg;
pub mod network;
pub mod thruster;
pub mod tunnel;
