//! Identification of hydrodynamic derivatives from fitted records (thesis Sec. 5.5.2,
//! Tab. 5.5, Eq. 5.20–5.29 with the corrections of `shared/seed/ERRATA.md`).
//!
//! For a pure test of variable x ∈ {Δu, v, r} with amplitude x̂ (x = x̂ cos θ,
//! ẋ = −x̂ω sin θ) the expansion `T0 + Tx x + Txx x² + Txxx x³ + Tẋ ẋ + Tẋx ẋx + Tẋxx ẋx²`
//! has the harmonics (Eq. 5.21, 5.22)
//!
//! ```text
//! A0 = T0 + ½x̂² Txx          A1 = x̂ Tx + ¾x̂³ Txxx       B1 = −x̂ω Tẋ − ¼x̂³ω Tẋxx
//! A2 = ½x̂² Txx               B2 = −½x̂²ω Tẋx
//! A3 = ¼x̂³ Txxx              B3 = −¼x̂³ω Tẋxx
//! ```
//!
//! and one run gives the 7 unknowns exactly (Tab. 5.5). Several runs of one test at one
//! speed (different amplitudes) stack their equations and are solved by least squares:
//! the multiple-run method (Eq. 5.23–5.25) in matrix form.
//!
//! A combined sway-yaw run (v = v̂ cos θ, r = r̂ cos θ) has the pure-sway and pure-yaw
//! model of the same speed and configuration (all v-only and r-only terms, without T0)
//! subtracted along its motion; the remainder `T0 + Trv rv + Trrv r²v + Tvvr v²r` has
//! `A0 = T0 + ½r̂v̂ Trv`, `A1 = ¾S`, `A2 = ½r̂v̂ Trv`, `A3 = ¼S` with
//! `S = r̂²v̂ Trrv + v̂²r̂ Tvvr`. T0 and Trv come from the first run (Tab. 5.5), Trrv and
//! Tvvr from the A3 equations of all runs (Eq. 5.29; exact for two runs, least squares
//! for more). Equal v̂/r̂ make that system singular.
//!
//! Everything above is linear in the harmonics, so the standard error of every
//! derivative follows from the least-squares covariance of the harmonics (white
//! residuals) through the Jacobian of the solve.

mod campaign;
mod checks;
mod fit;
mod report;
mod run_fit;
mod slips;
/// The Fourier stage's series and fits (they live in [`crate::core::fourier`], shared
/// with ingest's measured motion).
pub use crate::core::fourier;
mod groups;
pub mod mmg;
mod output;
pub mod polynomial;
mod speeds;
mod srm;
mod statics;
pub mod synth;
pub use campaign::{bootstrap_fits, identify_campaign, identify_campaign_with, identify_fitted};
pub use checks::{record_nrms, INCONSISTENT_NOISE, INCONSISTENT_SIGNAL};
pub use fit::fit_run;
pub use report::{
    GroupResult, Identified, IdentifyError, IdentifyOptions, IdentifyOutcome, IdentifyReport,
    Method, Reconstruction, SrmRun, StaticFit, Thresholds, Warning, WarningKind,
};
pub use run_fit::{FitColumns, RunFit, NH};
pub use srm::{solve_pure, solve_sway_yaw, srm_matrix, SwayYawSolution};
pub use statics::static_terms;
