//! Identify: Fourier fits, SRM/MRM, speeds, the thesis tables, the MMG identification, covariance, the devices.
//!
//! One test crate per stage (issue 39): each links pmm and polars once, not once per file.

#[path = "../common/mod.rs"]
mod common;

mod covariance;
mod fourier;
mod golden;
mod mmg_identify;
mod mmg_pmm;
mod network;
mod slips;
mod speeds;
mod srm;
mod terms;
mod thruster;
mod tunnel;
