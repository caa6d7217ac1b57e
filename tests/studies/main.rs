//! Studies: compare, sensitivity and reduce, uncertainty, the MMG studies, free-running records, and the results a person trusts.
//!
//! One test crate per stage (issue 39): each links pmm and polars once, not once per file.

#[path = "../common/mod.rs"]
mod common;

mod compare;
mod course;
mod figures;
mod free_running;
mod mmg_studies;
mod plan;
mod study;
mod trust;
mod uncertainty;
