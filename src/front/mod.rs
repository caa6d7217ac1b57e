//! What the front ends share: how they spell the options that library messages name
//! ([`options`]: `⟨mass⟩` as `--mass` or `mass`), every error's file, row, column,
//! value, unit and fix as data ([`error`]), output folders published whole ([`folder`]), and the entry points of the fuzz harness
//! ([`robustness`]). The command line (`src/cli/`), the Python package (`python/`) and
//! `pmm run`'s report (`pipeline/`) sit on it.

pub mod error;
pub mod folder;
pub mod options;
pub mod robustness;
