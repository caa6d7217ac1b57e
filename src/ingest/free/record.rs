//! A free-running record and campaign as data: the channels, the layouts a record is
//! read in, what a record is used for, and the units its channels are given in.

use serde_json::Value;
use std::path::{Path, PathBuf};

/// The channels a free-running record may carry, in pmm's names.
pub const CHANNELS: &[&str] = &["t", "x0", "y0", "psi", "u", "v", "r", "delta", "n"];

/// A record's samples may be at most this many median steps apart.
pub const MAX_GAP_STEPS: f64 = 5.0;

/// How a free-running record is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreeFormat {
    /// The SIMMAN HSVA layout.
    Hsva,
    /// CSV with a header.
    Csv,
    /// Whitespace-separated numbers.
    Table,
}

impl FreeFormat {
    /// The manifest's word for it.
    pub fn word(self) -> &'static str {
        match self {
            FreeFormat::Hsva => "hsva",
            FreeFormat::Csv => "csv",
            FreeFormat::Table => "table",
        }
    }

    /// The format a word names.
    pub fn from_word(w: &str) -> Option<Self> {
        [FreeFormat::Hsva, FreeFormat::Csv, FreeFormat::Table]
            .into_iter()
            .find(|f| f.word() == w)
    }

    /// The format a file's name suggests: `.csv` CSV, `.dat` HSVA, else a table.
    pub fn guess(path: &Path) -> Self {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("csv") => FreeFormat::Csv,
            Some("dat") => FreeFormat::Hsva,
            _ => FreeFormat::Table,
        }
    }
}

/// What a record is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreeUse {
    /// The update learns from it (and validation scores it).
    Train,
    /// Validation only: kept out of the update.
    Validate,
}

/// How to read one record's columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FreeLayout {
    /// (channel, the file's column, sign) where the column is not the channel's name.
    pub columns: Vec<(String, String, f64)>,
    /// (channel, unit word) where the unit is not SI.
    pub units: Vec<(String, String)>,
}

/// One free-running record, SI and radians, pmm's signs.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeRecord {
    /// The record's id.
    pub id: String,
    /// Its file.
    pub path: PathBuf,
    /// Its layout.
    pub format: FreeFormat,
    /// Train or validate.
    pub use_: FreeUse,
    /// Lpp of the body it was measured on \[m\].
    pub lpp: f64,
    /// Time \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// Earth x0 of the ship origin \[m\].
    pub x0: Vec<f64>,
    /// Earth y0 \[m\].
    pub y0: Vec<f64>,
    /// Heading ψ \[rad\], unwrapped.
    pub psi: Vec<f64>,
    /// Rudder angle δ \[rad\].
    pub delta: Vec<f64>,
    /// Surge velocity \[m/s\], where measured.
    pub u: Option<Vec<f64>>,
    /// Sway velocity \[m/s\], where measured.
    pub v: Option<Vec<f64>>,
    /// Yaw rate \[rad/s\], where measured.
    pub r: Option<Vec<f64>>,
    /// Propeller rate \[rev/s\], where measured.
    pub n: Option<Vec<f64>>,
}

impl FreeRecord {
    /// Samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The median sampling step \[s\].
    pub fn step(&self) -> f64 {
        median_step(&self.t)
    }

    /// The approach speed \[m/s\]: the track's mean speed over the first second (or
    /// the first tenth of the record, whichever is shorter), from the positions.
    pub fn approach_speed(&self) -> f64 {
        let t0 = self.t[0];
        let span = 1.0f64.min(0.1 * (self.t[self.len() - 1] - t0));
        let k = self
            .t
            .iter()
            .position(|&t| t - t0 >= span)
            .unwrap_or(self.len() - 1)
            .max(1);
        let (dx, dy) = (self.x0[k] - self.x0[0], self.y0[k] - self.y0[0]);
        dx.hypot(dy) / (self.t[k] - t0)
    }

    /// The record carried by Froude similarity to a body `factor` times as long:
    /// lengths × λ, times and speeds × √λ, rates (r, n) / √λ.
    pub fn froude_scaled(&self, factor: f64) -> FreeRecord {
        let (l, s) = (factor, factor.sqrt());
        let map = |v: &[f64], k: f64| v.iter().map(|x| x * k).collect::<Vec<_>>();
        FreeRecord {
            lpp: self.lpp * l,
            t: map(&self.t, s),
            x0: map(&self.x0, l),
            y0: map(&self.y0, l),
            u: self.u.as_ref().map(|v| map(v, s)),
            v: self.v.as_ref().map(|v| map(v, s)),
            r: self.r.as_ref().map(|v| map(v, 1.0 / s)),
            n: self.n.as_ref().map(|v| map(v, 1.0 / s)),
            ..self.clone()
        }
    }
}

pub(in crate::ingest) fn median_step(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return 0.0;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// A free-running campaign: the records, the body they were measured on, the prior.
#[derive(Debug, Clone)]
pub struct FreeCampaign {
    /// The manifest.
    pub path: PathBuf,
    /// Its `name`.
    pub name: String,
    /// The body the records were measured on (the manifest's `model` where it gives
    /// one, else its `ship`).
    pub tested: crate::coefficients::Ship,
    /// The full-scale ship, where the manifest gives a `model`.
    pub full_scale: Option<crate::ingest::campaign::FullScale>,
    /// The records, in manifest order.
    pub records: Vec<FreeRecord>,
    /// The coefficient file the records update (`prior`).
    pub prior: Option<PathBuf>,
    /// The parameter names to update (`estimate`; None: those the records inform).
    pub estimate: Option<Vec<String>>,
    /// The relative se assumed for the prior's parameters without one (`assume_se`).
    pub assume_se: Option<f64>,
    /// (name, se) replacing the prior's se of those parameters (`prior_se`): where
    /// the captive se holds only the statistics of one set of tests, not the doubt
    /// about the set-up.
    pub prior_se: Vec<(String, f64)>,
    /// `refine: "output-error"`: the update refined by output error.
    pub output_error: bool,
}

/// True when the manifest at `path` lists free-running records (a top-level
/// `free_running`): `pmm identify` then updates its `prior` from them. False for a
/// file that cannot be read or parsed (the captive reader reports why).
pub fn lists_free_running(path: &Path) -> bool {
    crate::core::strict::read_text(path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|v| v.get("free_running").is_some())
}

/// A record id pmm may name files after: letters, digits, `-`, `_`, `.` (not first),
/// at most 64 characters.
pub fn id_ok(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 64
        && !s.starts_with('.')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// The kind of unit a channel is given in (`rps` for the propeller rate).
pub(in crate::ingest) fn unit_kind(channel: &str) -> &'static str {
    match channel {
        "t" => "time",
        "x0" | "y0" => "length",
        "psi" | "delta" => "angle",
        "u" | "v" => "speed",
        "r" => "rate",
        _ => "rps",
    }
}

/// The factor to SI of a channel's unit word, when the word is known.
pub(in crate::ingest) fn unit_factor(channel: &str, unit: &str) -> Option<f64> {
    match unit_kind(channel) {
        "rps" => match unit.trim() {
            "rps" | "1/s" | "Hz" => Some(1.0),
            "rpm" => Some(1.0 / 60.0),
            _ => None,
        },
        kind => crate::ingest::context::unit_factor(kind, unit),
    }
}
