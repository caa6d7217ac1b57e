//! Planning a captive campaign before the tank or the CFD runs (`pmm plan`).
//!
//! From a prior model and the maneuvers the model must predict, the plan:
//! 1. simulates the prior through each maneuver and takes the Δu′, v′, r′, β and δ its
//!    states reach ([`reach`]); with the margin, that is the envelope the runs must
//!    cover ([`design::target`]);
//! 2. designs the runs that cover it ([`design::design`]): surge, sway, yaw and sway-yaw
//!    at several amplitudes (the multiple-run method) and speeds (the surge-coupled
//!    terms), ω′ inside the ITTC range (0.25–4, ITTC 7.5-02-06-02) and every facility
//!    limit enforced with an error or a named compromise;
//! 3. predicts the quality ([`quality`]): a seeded Monte Carlo of the virtual PMM on
//!    the prior with the stated noise, each virtual campaign identified, and the 95 %
//!    band of each maneuver's measures with the derivatives ranked by their share
//!    ([`bands`]);
//! 4. writes the campaign, the virtual PMM's plan and the prescribed motions for
//!    OpenFOAM, STAR-CCM+, CFX and the carriage ([`mod@write`], [`motions`]);
//! 5. checks an existing campaign against the plan: which maneuvers it covers, which
//!    runs it lacks ([`mod@check`]).

pub mod bands;
pub mod check;
pub mod design;
pub mod error;
pub mod make;
pub mod mmg;
pub mod motions;
pub mod optimise;
pub mod quality;
pub mod reach;
pub mod spec;
pub mod write;

pub use bands::{ManeuverBand, MeasureBand};
pub use check::{check, Check, ManeuverCoverage};
pub use design::{PlannedRun, Target};
pub use error::PlanError;
pub use make::{make_plan, Plan, Prediction};
pub use optimise::{Design, MeasureError, Optimised};
pub use quality::{Predicted, Quality};
pub use reach::Reach;
pub use spec::{Facility, ManeuverSpec, PlanSpec};
