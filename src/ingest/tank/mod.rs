//! Towing-tank records as the carriage writes them (spec §2 extensions): channels
//! derived as linear combinations of the file's columns (two-strut dynamometers and
//! calibration matrices), the measured PMM motion (ω, amplitudes and phase zero from
//! the logged sway, yaw and carriage channels), zero readings subtracted before
//! anything else, and the NI TDMS and MATLAB MAT formats.
//!
//! - [`expr`]: the grammar of combinations and their expansion over `channels`;
//! - [`spec`]: what the tank keys say, as checked data ([`TankSpec`]); `keys`: the
//!   manifest keys, read and checked once;
//! - the TDMS and MAT readers are record formats (`ingest::formats`), into a
//!   [`ChannelTable`];
//! - [`measured`]: the motion fit ([`MeasuredMotion`]);
//! - [`read`]: a tank run's record, zero subtracted, motion measured.

pub mod expr;
mod keys;
pub mod measured;
pub mod read;
pub mod spec;

pub use crate::ingest::formats::channel_table::{ChannelTable, TankFileError, Waveform};
pub use expr::Combination;
pub use expr::ExprError;
pub(in crate::ingest) use keys::parse_tank;
pub use measured::{Estimate, MeasuredMotion};
pub use read::{read_tank, TankRecord};
pub use spec::{MotionChannel, MotionKey, MotionSource, TankSpec, Tare};
