//! Which derivatives matter: Mucha's sensitivity ranking and replacement studies
//! (thesis Sec. 6.4.2, Tab. 6.6 and 6.7; Mucha \[13\]).
//!
//! **Ranking.** Each derivative of a model in turn is scaled by (1 + p), all others left
//! as they are, and the reference maneuver (a turning circle, the same steering for
//! every run) is simulated again. Each turning parameter P (advance, tactical diameter,
//! turning diameter, all over L) deviates from the unperturbed run P₀ by the weighted
//! percentage `w · |P − P₀| / P₀ · 100`, and the error of the derivative is the sum of
//! the three (weights 0.4, 0.4, 0.2 in the thesis). Derivatives whose error exceeds a
//! threshold (5 %) are significant. See `shared/seed/ERRATA.md` on Tab. 6.7.
//!
//! **Replacement.** A group of derivatives of one set takes the values of another set
//! (Tab. 6.6: the Y–r terms), and the change of the turning parameters and drift angle
//! is reported.
//!
//! Runs are independent and run on a pool of threads; every run is computed by the same
//! sequential code, so the result is bit for bit the same whatever the thread count.

//!
//! `mod.rs` declares the parts and re-exports their public names: the errors
//! (`error`), the options (`options`), what is perturbed (`targets`), Mucha's ranking
//! (`ranking`), the ranking by one measure of any maneuver (`measured`), replacement
//! studies (`replacement`) and the tables (`tables`, `format`).

mod error;
mod format;
mod measured;
mod options;
mod ranking;
mod replacement;
mod tables;
mod targets;

pub use error::{SensitivityError, TurnFailure};
pub use format::{Entry, Ranked};
pub use measured::{rank_by_measure, MeasureRanking, MeasureRow, MeasureScenario};
pub use options::{RankOptions, Weights};
pub use ranking::{rank, Deviation, RankRow, Ranking, Scenario, TurningParameters};
pub use replacement::{replaced, replacement_study, Replaced, Replacement};
pub use targets::{scaled, select, Target};

#[cfg(test)]
mod tests;
