//! What the front ends share, on the top library floor: every error's file, row,
//! column, value, unit and fix as data ([`error`]), and the entry points of the fuzz
//! harness ([`robustness`]). The command line (`src/cli/`) and the Python package
//! (`python/`) sit on it.

pub mod error;
pub mod robustness;
