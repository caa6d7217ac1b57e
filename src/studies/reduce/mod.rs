//! Reduced coefficient sets (thesis Eq. 6.9–6.14, 6.22–6.24): a maneuvering model that
//! keeps the derivatives that matter, written as a coefficient file the simulator reads.
//!
//! A set is reduced either to one of the thesis's structures ([`Preset`]) or to what a
//! sensitivity ranking marks significant ([`from_ranking`]), plus a list the user always
//! keeps. Models given as several files are added up first
//! ([`crate::coefficients::merge`]), so `hull + increment + thrusters` reduces to one set.
//!
//! `mod.rs` declares the parts and re-exports their public names: the errors
//! (`error`) and the structures and the reduction (`structures`).

mod error;
mod structures;

pub use error::ReduceError;
pub use structures::{
    from_ranking, preset, preset_keeping, read_ranking, reconstruction, reduce, Dropped, Preset,
    RankedName, Reduction, RunNrms, Structure,
};

#[cfg(test)]
mod tests;
