//! Simulate: the 3-DOF model, its integrators and maneuvers, the MMG model, the azimuth thrusters and the low-speed hull.
//!
//! One test crate per stage (issue 39): each links pmm and polars once, not once per file.

#[path = "../common/mod.rs"]
mod common;

mod accuracy;
mod azimuth;
mod low_speed;
mod mmg;
mod simulate;
