//! Ingest: manifests, record formats, tank files, static tables, and the fuzz harness on stable.
//!
//! One test crate per stage (issue 39): each links pmm and polars once, not once per file.

#[path = "../common/mod.rs"]
mod common;

mod formats;
mod records;
mod robustness;
mod statics;
mod tank;
