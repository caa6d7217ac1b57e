//! Towing-tank records as the carriage writes them (spec §2 extensions): channels
//! derived as linear combinations of the file's columns (two-strut dynamometers and
//! calibration matrices), the measured PMM motion (ω, amplitudes and phase zero from
//! the logged sway, yaw and carriage channels), zero readings subtracted before
//! anything else, and the NI TDMS and MATLAB MAT formats.
//!
//! - [`expr`]: the grammar of combinations and their expansion over `channels`;
//! - [`spec`]: the manifest keys, checked once ([`TankSpec`]);
//! - [`tdms`], [`mat`]: the readers, into a [`ChannelTable`];
//! - [`measured`]: the motion fit ([`MeasuredMotion`]);
//! - [`read`]: a tank run's record, zero subtracted, motion measured.

pub mod expr;
pub mod mat;
pub mod measured;
pub mod read;
pub mod spec;
pub mod table;
pub mod tdms;

pub use expr::Combination;
pub use expr::ExprError;
pub use measured::{Estimate, MeasuredMotion};
pub use read::{read_channels, read_tank, TankRecord};
pub(in crate::ingest) use spec::parse_tank;
pub use spec::{MotionChannel, MotionKey, MotionSource, TankSpec, Tare};
pub use table::{ChannelTable, TankFileError, Waveform};
