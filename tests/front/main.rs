//! Front ends: the command line, the pipeline, the README and the notebooks, and the architecture rules.
//!
//! One test crate per stage (issue 39): each links pmm and polars once, not once per file.

#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod cli;
#[cfg(unix)]
mod folders;
mod notebooks;
mod pipeline;
mod readme;
