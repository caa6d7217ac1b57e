//! The limits a campaign's values are read within: beyond them a number is no model
//! test's (and would overflow the fits), so the reader refuses it and says why.

/// The largest force \[N\] or moment \[N·m\] a record may hold (a 400 m ship's yaw
/// moment is of order 1e10 N·m).
pub const MAX_ABS_FORCE: f64 = 1e15;

/// The largest time \[s\] a record may hold.
pub const MAX_ABS_TIME: f64 = 1e9;

/// The largest carriage speed read \[m/s\] (no towing tank or CFD ship case is faster).
pub const MAX_SPEED: f64 = 100.0;

/// The largest amplitude ratios read: |û|/U, |v̂|/U (β = 56°) and |r̂|L/U. Beyond them
/// the motion is not a captive test about forward motion.
pub const MAX_AMPLITUDE: [f64; 3] = [0.9, 1.5, 3.0];

/// The smallest amplitude ratio read (|û|/U, |v̂|/U or |r̂|L/U): below it the record
/// holds no measurable response.
pub const MIN_AMPLITUDE: f64 = 1e-6;

/// The most periods a run may ask to analyse.
pub const MAX_PERIODS: u64 = 10_000;
