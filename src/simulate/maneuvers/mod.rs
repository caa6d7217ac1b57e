//! The maneuvers, one module each: what it commands ([`Steering`], the few command
//! laws the integrators run), its events, its measures ([`MeasureSet`]), its figures.
//! `list.rs` is the one list of them.

mod crab;
mod law;
mod list;
mod metrics;
mod pullout;
mod schedule;
mod spiral;
mod turning;
mod zigzag;

pub use crab::Crab;
pub use law::{Curve, Figure, Maneuvering, MeasureSet, Measured, Steering, Stroke};
pub use list::Maneuver;
pub use metrics::{PullOutMetrics, PullOutSide, SpiralMetrics, SpiralPoint, SteadyPoint};
pub use pullout::PullOut;
pub use schedule::Schedule;
pub use spiral::Spiral;
pub use turning::Turning;
pub use zigzag::ZigZag;
