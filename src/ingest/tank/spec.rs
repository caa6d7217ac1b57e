//! What a towing tank's run adds to a run (spec §2 extensions), as checked data:
//! derived channels, the measured motion's channels, zero readings (`tare`), where the
//! motion is taken from, and the named columns of a MATLAB matrix. `tank/keys.rs`
//! reads them from the manifest once, so that reading a record only evaluates.

use crate::ingest::tank::expr::Combination;
use std::path::PathBuf;

/// A measured motion channel (`motion` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MotionKey {
    /// Sway position of the ship origin in the carriage frame \[m\].
    Y,
    /// Yaw angle \[rad\].
    Psi,
    /// Carriage speed \[m/s\].
    U,
    /// Sway velocity \[m/s\].
    V,
    /// Yaw rate \[rad/s\].
    R,
}

impl MotionKey {
    /// Every key, in manifest order.
    pub const ALL: [MotionKey; 5] = [
        MotionKey::Y,
        MotionKey::Psi,
        MotionKey::U,
        MotionKey::V,
        MotionKey::R,
    ];

    /// The manifest's name.
    pub fn name(self) -> &'static str {
        match self {
            MotionKey::Y => "y",
            MotionKey::Psi => "psi",
            MotionKey::U => "u",
            MotionKey::V => "v",
            MotionKey::R => "r",
        }
    }

    /// The kind of unit its `units` entry gives, and the SI unit.
    pub(in crate::ingest) fn unit_kind(self) -> (&'static str, &'static str) {
        match self {
            MotionKey::Y => ("length", "m"),
            MotionKey::Psi => ("angle", "rad"),
            MotionKey::U | MotionKey::V => ("speed", "m/s"),
            MotionKey::R => ("rate", "rad/s"),
        }
    }
}

/// One measured motion channel: the combination of file columns, as written, and
/// the factor to SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionChannel {
    /// Which motion.
    pub key: MotionKey,
    /// The file columns it sums.
    pub combination: Combination,
    /// As the manifest writes it.
    pub text: String,
    /// SI per file unit.
    pub scale: f64,
}

/// The zero reading of a run (`tare`).
#[derive(Debug, Clone, PartialEq)]
pub enum Tare {
    /// Zero files with the model at rest: before the run, and optionally after it
    /// (each channel's mean, interpolated linearly in time between the two files'
    /// midpoints).
    Files {
        /// The zero before the run.
        before: PathBuf,
        /// The zero after it.
        after: Option<PathBuf>,
    },
    /// A stretch `[t0, t1]` \[s, the record's clock\] of the record itself at rest.
    Window(f64, f64),
}

/// Which motion the identification uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionSource {
    /// ω, the amplitudes and phase zero from the motion channels.
    Measured,
    /// The manifest's (the channels only checked against them).
    Nominal,
}

/// A tank run's channels, motion and zero, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct TankSpec {
    /// The time as a combination of file columns; None: a TDMS record's waveform
    /// timing (`wf_start_offset`, `wf_increment`).
    pub time: Option<Combination>,
    /// X, Y, N as combinations of file columns (the signs of `columns` included).
    pub forces: [Combination; 3],
    /// X, Y, N as `columns` writes them, before `channels` are expanded: the names a
    /// zero file may hold instead of the run's columns.
    pub mapped: [Combination; 3],
    /// time, X, Y, N as the manifest writes them.
    pub texts: [String; 4],
    /// Measured motion channels.
    pub motion: Vec<MotionChannel>,
    /// The zero reading.
    pub tare: Option<Tare>,
    /// Measured or nominal motion.
    pub source: MotionSource,
    /// Whether the manifest gives `phase_time` (then checked against the measured).
    pub phase_given: bool,
    /// Names for the columns of MATLAB matrices: variable → one name a column.
    pub mat_columns: Vec<(String, Vec<String>)>,
}
