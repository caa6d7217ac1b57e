//! # pmm — maneuvering models from captive PMM tests
//!
//! pmm turns force records of captive Planar Motion Mechanism tests (towing tank or
//! CFD) into the hydrodynamic derivatives of an Abkowitz-type model, following the
//! thesis "Performance of Azimuth and Bow Thrusters during Ship Maneuvers" (Ch. 5–6)
//! with the corrections of `shared/seed/ERRATA.md`.
//!
//! ## Conventions (stated once, used everywhere)
//! - **Axes**: body axes with x forward, y to starboard, z down; the yaw moment N is
//!   about z, positive turning the bow to starboard. Earth axes x0, y0 likewise.
//! - **Units**: SI inside (m, s, kg, N, N·m) and radians for angles and rates; files
//!   may use kN, kN·m, ms, deg/s, deg, converted at ingest.
//! - **Prime system**: forces over ½ρU²L², moments over ½ρU²L³, v' = v/U, r' = rL/U,
//!   u̇' = u̇L/U², ṙ' = ṙL²/U², ω' = ωL/U; derivative scales by the one rule of
//!   [`core::terms::Term::prime_scale`]. U is the run's carriage speed, L = Lpp.
//! - **Fourier form**: `A0 + Σ_{k=1..n} (Ak cos kθ + Bk sin kθ)`, θ = ω (t − t_phase).
//! - **Phase zero**: at θ = 0 every motion velocity is at its positive maximum
//!   (u = û cos θ, v = v̂ cos θ, r = r̂ cos θ, Tab. 5.3); `phase_time` in the manifest
//!   says when θ = 0 in record time.
//!
//! ## Floors, from the ground up (`docs/architecture.md` draws the picture)
//! Each floor uses only itself and the floors below it (`tests/front/architecture.rs`).
//!
//! - [`core`]: [`core::terms`] (derivative names, units, the prime system),
//!   [`core::motion`] (Tab. 5.3 motions, the solver frame, the one same-speed rule),
//!   [`core::text`] (numbers for people, "did you mean"), [`core::strict`]
//!   (duplicate-free JSON, regular files inside their folder), [`core::parallel`] (the
//!   one index-ordered thread pool);
//! - [`devices`]: the azimuth thruster ([`devices::thruster`]) and its network models
//!   ([`devices::network`]), the bow tunnel thruster ([`devices::tunnel`]) and the
//!   low-speed hull ([`devices::low_speed`]: cross-flow drag, for the crab);
//! - [`coefficients`]: the coefficient files (spec §3), their validity envelope,
//!   covariance and sums;
//! - [`ingest`]: manifest and records, polars at the edge only ([`ingest::openfoam`]
//!   reads OpenFOAM's forces output) → [`ingest::Campaign`], [`ingest::Record`];
//! - [`identify`]: the fits ([`identify::fourier`]: least-squares, FFT and naive, the
//!   convergence check), SRM/MRM, the sway-yaw subtraction, the speed fits, consistency
//!   checks, the polynomial route, the static-test regression →
//!   [`identify::IdentifyReport`]; [`identify::synth`] is the virtual PMM that writes
//!   campaigns from a coefficient set;
//! - [`simulate`]: the 3-DOF simulator with its devices, divergence and envelope
//!   checks, the maneuvers ([`simulate::maneuvers`], one module each: turning circle,
//!   zig-zag, schedule, crab, spiral, pull-out) and their measures, the one writer of
//!   `trajectory.csv`/`metrics.json`, and free-running records read to be measured
//!   beside it;
//! - [`studies`]: two configurations compared ([`studies::compare`]), Mucha's ranking
//!   and the replacement study ([`studies::sensitivity`]), reduced sets
//!   ([`studies::reduce`]), Froude scaling ([`studies::scale`]) and maneuver
//!   uncertainty ([`studies::uncertainty`]);
//! - [`present`]: figures, Tab. 6.2-style tables, documents;
//! - [`front`]: what the front ends share: every error's fields ([`front::error`]),
//!   the options as flags or keywords ([`front::options`]) and the fuzz harness's
//!   entry points ([`front::robustness`]);
//! - [`pipeline`]: everything above in one run (`pmm run`, the command line's own job,
//!   so it renders its files with [`front::options`]).
//!
//! ## Two front ends, one library
//! The `pmm` binary (`src/cli/`) and the Python package (`python/`, PyO3) parse their
//! arguments and call the same functions: [`simulate::setup::Setup`] is the simulator's
//! set-up of both, [`identify::IdentifyReport::write_files`] what `identify` writes,
//! [`front::error::fields`] every error's file, row, column, value, unit and fix as data.
//!
//! ## Example
//! ```
//! use pmm::core::terms::{Force, Term, Var};
//! let t: Term = "Yvdotvv".parse().unwrap();
//! assert_eq!(t, Term::of(Force::Y, &[Var::V, Var::V, Var::Vdot]));
//! // Y'_v̇vv = Y_v̇vv / (½ ρ U⁻² L³)
//! let si = -2.0e-3 * t.prime_scale(1025.0, 74.4, 2.0);
//! assert!((si / (-2.0e-3 * 0.5 * 1025.0 * 74.4f64.powi(3) / 4.0) - 1.0).abs() < 1e-12);
//! ```
#![warn(missing_docs)]
// Errors carry file, run, row, column, value and fix by design; they travel the cold path.
#![allow(clippy::result_large_err)]

pub mod coefficients;
pub mod core;
pub mod devices;
pub mod front;
pub mod identify;
pub mod ingest;
pub mod pipeline;
pub mod present;
pub mod simulate;
pub mod studies;
