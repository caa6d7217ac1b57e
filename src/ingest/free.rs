//! Free-running model tests as data (spec §2 `free_running`): the records, read strictly
//! into plain channels, and the manifest that lists them with the `prior` they update.
//!
//! A record gives time, the rudder angle δ and the ship's earth-fixed track (x0, y0 of
//! the ship origin, heading ψ), with u, v, r and the propeller rate n where measured.
//! Everything is SI and radians once read, in pmm's conventions (x0 north, y0 east,
//! ψ clockwise from x0, positive δ turning the ship to port); `columns` maps each
//! channel to the file's column (a leading `-` flips its sign) and `units` names a
//! channel's unit where it is not SI.
//!
//! Layouts:
//! - `hsva`: the SIMMAN HSVA free-running layout (`hsva-free-zigzag-20-05.dat`): four
//!   header lines (ISO-8859-1), then 12 whitespace-separated columns: time \[s\], x0,
//!   y0 \[m\], ψ \[deg\], u, v \[m/s\], p \[deg/s\], r \[deg/s\], δ \[deg\], n \[rps\],
//!   thrust \[N\], torque \[N m\]. Only t, x0, y0, ψ, u, δ and n are taken: the file's v
//!   and r columns disagree with the rates of its own track (v′ of the other sign and
//!   r a third of dψ/dt), so the track is trusted and they are left out.
//! - `csv`: a CSV file with a header; `columns` names the file's columns (default: the
//!   channel names `t, x0, y0, psi, u, v, r, delta, n`).
//! - `table`: whitespace-separated numbers, lines starting with `#` skipped; a first
//!   line that is not all numbers is the header. `columns` gives names of that header
//!   or 1-based column numbers (`"4"`).

use super::manifest::RunCtx;
use super::IngestError;
use serde_json::{Map, Value};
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

fn median_step(t: &[f64]) -> f64 {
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
    pub tested: super::Ship,
    /// The full-scale ship, where the manifest gives a `model`.
    pub full_scale: Option<super::FullScale>,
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

const FREE_KEYS: &[&str] = &["id", "file", "format", "columns", "units", "scale", "use"];

fn unit_kind(channel: &str) -> &'static str {
    match channel {
        "t" => "time",
        "x0" | "y0" => "length",
        "psi" | "delta" => "angle",
        "u" | "v" => "speed",
        "r" => "rate",
        _ => "rps",
    }
}

fn unit_factor(channel: &str, unit: &str) -> Option<f64> {
    match unit_kind(channel) {
        "rps" => match unit.trim() {
            "rps" | "1/s" | "Hz" => Some(1.0),
            "rpm" => Some(1.0 / 60.0),
            _ => None,
        },
        kind => super::manifest::unit_factor(kind, unit),
    }
}

/// The units a channel may be given in, for messages.
fn unit_words(channel: &str) -> &'static str {
    match unit_kind(channel) {
        "time" => "s or ms",
        "length" => "m, cm or mm",
        "angle" => "rad or deg",
        "speed" => "m/s, cm/s or mm/s",
        "rate" => "rad/s or deg/s",
        _ => "rps or rpm",
    }
}

/// Parses a record's `columns` and `units` objects (spec §2).
pub(super) fn parse_layout(ctx: &mut RunCtx, obj: &Map<String, Value>) -> FreeLayout {
    let mut layout = FreeLayout::default();
    if let Some(v) = obj.get("columns") {
        if let Some(c) = ctx.object(
            "columns",
            v,
            CHANNELS,
            "give {\"psi\": \"heading\", ...} with the channels t, x0, y0, psi, u, v, r, delta, n",
        ) {
            for (k, v) in c {
                let text = match v {
                    Value::String(s) => s.trim().to_string(),
                    Value::Number(n) => n.to_string(),
                    _ => String::new(),
                };
                let (sign, name) = match text.strip_prefix('-') {
                    Some(rest) => (-1.0, rest.trim().to_string()),
                    None => (1.0, text),
                };
                if name.is_empty() {
                    ctx.err(
                        &format!("columns.{k}"),
                        Some(v),
                        "not a column name",
                        "give the file's column name (or a 1-based number for a table), `-` first to flip the sign",
                    );
                    continue;
                }
                layout.columns.push((k.clone(), name, sign));
            }
        }
    }
    if let Some(v) = obj.get("units") {
        if let Some(u) = ctx.object(
            "units",
            v,
            CHANNELS,
            "give {\"psi\": \"deg\", \"r\": \"deg/s\", \"delta\": \"deg\"}",
        ) {
            for (k, v) in u {
                match v.as_str() {
                    Some(w) if unit_factor(k, w).is_some() => {
                        layout.units.push((k.clone(), w.to_string()))
                    }
                    _ => ctx.err(
                        &format!("units.{k}"),
                        Some(v),
                        "not a unit pmm knows for this channel",
                        &format!("give one of {}", unit_words(k)),
                    ),
                }
            }
        }
    }
    layout
}

/// Parses `free_running`, `prior` and `estimate` of a manifest.
pub(super) fn parse_free(
    ctx: &mut RunCtx,
    root: &Map<String, Value>,
    dir: &Path,
    outside_allowed: bool,
    tested_lpp: Option<f64>,
) -> (Vec<FreeRecord>, Option<PathBuf>, Option<Vec<String>>) {
    let mut records = Vec::new();
    let list = match root.get("free_running") {
        None => &Vec::new(),
        Some(Value::Array(l)) => l,
        Some(v) => {
            ctx.err(
                "free_running",
                Some(v),
                "not a list",
                "give a list of records: [{\"id\": ..., \"file\": ..., \"format\": ...}]",
            );
            &Vec::new()
        }
    };
    let mut ids: Vec<String> = Vec::new();
    for (i, item) in list.iter().enumerate() {
        let field = format!("free_running[{i}]");
        let Some(obj) = ctx.object(
            &field,
            item,
            FREE_KEYS,
            "give {\"id\": ..., \"file\": ..., \"format\": \"hsva\" | \"csv\" | \"table\"}",
        ) else {
            continue;
        };
        let before = ctx.errors.len();
        let id = match obj.get("id").and_then(Value::as_str) {
            Some(s) if id_ok(s) => s.to_string(),
            other => {
                ctx.err(
                    &format!("{field}.id"),
                    other.map(|_| &obj["id"]),
                    "missing, or not a plain name",
                    "give each record an id of letters, digits, `-`, `_` or `.` (not first), unique in the manifest",
                );
                continue;
            }
        };
        if ids.contains(&id) {
            ctx.err(
                &format!("{field}.id"),
                obj.get("id"),
                "given to two records",
                "give each record its own id",
            );
        }
        ids.push(id.clone());
        let saved = ctx.id.replace(id.clone());
        let path = match obj.get("file") {
            Some(v) => super::run::resolve(ctx, "file", v, dir, outside_allowed),
            None => {
                ctx.err(
                    "file",
                    None,
                    "missing",
                    "name the record's file, relative to the manifest",
                );
                None
            }
        };
        let format = match obj.get("format") {
            None => path.as_deref().map(FreeFormat::guess),
            Some(v) => match v.as_str().and_then(FreeFormat::from_word) {
                Some(f) => Some(f),
                None => {
                    ctx.err(
                        "format",
                        Some(v),
                        "not a free-running layout",
                        "give \"hsva\", \"csv\" or \"table\"",
                    );
                    None
                }
            },
        };
        let use_ = match obj.get("use").map(|v| (v, v.as_str())) {
            None | Some((_, Some("train"))) => FreeUse::Train,
            Some((_, Some("validate"))) => FreeUse::Validate,
            Some((v, _)) => {
                ctx.err(
                    "use",
                    Some(v),
                    "neither `train` nor `validate`",
                    "give \"train\" (the update learns from it) or \"validate\" (kept out of it)",
                );
                FreeUse::Train
            }
        };
        let scale = match ctx.number(obj, "scale", "") {
            Some(s) if s > 0.0 => Some(s),
            Some(_) => {
                ctx.err(
                    "scale",
                    obj.get("scale"),
                    "must be positive",
                    "give the record's scale λ = ship Lpp / model Lpp",
                );
                None
            }
            None => None,
        };
        let layout = parse_layout(ctx, obj);
        let lpp = match (scale, tested_lpp) {
            (Some(s), Some(_)) => ctx_ship_lpp(root).map(|l| l / s),
            (None, l) => l,
            _ => None,
        };
        if ctx.errors.len() == before {
            if let (Some(p), Some(f), Some(l)) = (path, format, lpp) {
                match read_free_record(&p, f, &layout, &id, l) {
                    Ok(mut r) => {
                        r.use_ = use_;
                        records.push(r);
                    }
                    Err(e) => ctx.errors.push(e),
                }
            }
        }
        ctx.id = saved;
    }
    let prior = root
        .get("prior")
        .and_then(|v| super::run::resolve(ctx, "prior", v, dir, outside_allowed));
    let estimate = match root.get("estimate") {
        None => None,
        Some(Value::Array(l)) if l.iter().all(Value::is_string) && !l.is_empty() => Some(
            l.iter()
                .filter_map(Value::as_str)
                .map(str::to_string)
                .collect(),
        ),
        Some(v) => {
            ctx.err(
                "estimate",
                Some(v),
                "not a list of parameter names",
                "give [\"Yv\", \"mmg.rudder.delta_0\", ...], or leave it out (the records' informed parameters)",
            );
            None
        }
    };
    if estimate.is_some() && !root.contains_key("prior") {
        ctx.err(
            "estimate",
            root.get("estimate"),
            "given without a prior",
            "name the coefficient file to update in `prior`",
        );
    }
    (records, prior, estimate)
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

fn ctx_ship_lpp(root: &Map<String, Value>) -> Option<f64> {
    root.get("ship")?.get("lpp")?.as_f64()
}

/// Reads one free-running record of Lpp `lpp` (the id names it in messages).
///
/// # Errors
/// An unreadable file, a missing channel (t, x0, y0, ψ, δ are required), a cell that is
/// not a finite number, time that does not increase, a gap of more than
/// [`MAX_GAP_STEPS`] samples, fewer than ten samples: each with its file, line, column
/// and the fix.
pub fn read_free_record(
    path: &Path,
    format: FreeFormat,
    layout: &FreeLayout,
    id: &str,
    lpp: f64,
) -> Result<FreeRecord, IngestError> {
    let cols = match format {
        FreeFormat::Hsva => hsva_columns(path, id)?,
        FreeFormat::Csv => csv_columns(path, id)?,
        FreeFormat::Table => table_columns(path, id)?,
    };
    let get = |ch: &str| -> Result<Option<Vec<f64>>, IngestError> {
        let (name, sign) = layout
            .columns
            .iter()
            .find(|(c, _, _)| c == ch)
            .map_or((ch.to_string(), 1.0), |(_, n, s)| (n.clone(), *s));
        let default_unit = if format == FreeFormat::Hsva && ["psi", "delta"].contains(&ch) {
            "deg"
        } else {
            ""
        };
        let unit = layout
            .units
            .iter()
            .find(|(c, _)| c == ch)
            .map_or(default_unit, |(_, u)| u.as_str());
        let k = if unit.is_empty() {
            1.0
        } else {
            unit_factor(ch, unit).unwrap_or(1.0)
        };
        let explicit = layout.columns.iter().any(|(c, _, _)| c == ch);
        match cols.find(&name) {
            Some(c) => c
                .iter()
                .enumerate()
                .map(|(row, cell)| match cell {
                    Ok(x) => Ok(sign * k * x),
                    Err(text) => Err(IngestError::BadCell {
                        path: path.into(),
                        run: id.into(),
                        line: cols.first_line + row,
                        column: name.clone(),
                        value: text.clone(),
                        unit: if unit.is_empty() {
                            si_unit(ch).into()
                        } else {
                            unit.into()
                        },
                    }),
                })
                .collect::<Result<Vec<f64>, _>>()
                .map(Some),
            None if explicit || ["t", "x0", "y0", "psi", "delta"].contains(&ch) => {
                Err(IngestError::Table {
                    path: path.into(),
                    line: None,
                    column: Some(name.clone()),
                    value: None,
                    problem: format!(
                        "record `{id}` has no column `{name}` for {}; the file has {}",
                        channel_text(ch),
                        cols.available()
                    ),
                    fix: format!(
                        "map `columns.{ch}` in the manifest to one of the file's columns{}",
                        if ch == "t" || ch == "delta" {
                            " (a free-running record needs time and the rudder angle)"
                        } else {
                            ""
                        }
                    ),
                })
            }
            None => Ok(None),
        }
    };
    let t = get("t")?.unwrap_or_default();
    let mut rec = FreeRecord {
        id: id.into(),
        path: path.into(),
        format,
        use_: FreeUse::Train,
        lpp,
        x0: get("x0")?.unwrap_or_default(),
        y0: get("y0")?.unwrap_or_default(),
        psi: get("psi")?.unwrap_or_default(),
        delta: get("delta")?.unwrap_or_default(),
        u: get("u")?,
        v: if format == FreeFormat::Hsva && !has(layout, "v") {
            None
        } else {
            get("v")?
        },
        r: if format == FreeFormat::Hsva && !has(layout, "r") {
            None
        } else {
            get("r")?
        },
        n: get("n")?,
        t,
    };
    check_time(&rec, cols.first_line)?;
    unwrap_heading(&mut rec.psi);
    Ok(rec)
}

fn has(layout: &FreeLayout, ch: &str) -> bool {
    layout.columns.iter().any(|(c, _, _)| c == ch)
}

fn si_unit(ch: &str) -> &'static str {
    match unit_kind(ch) {
        "time" => "s",
        "length" => "m",
        "angle" => "rad",
        "speed" => "m/s",
        "rate" => "rad/s",
        _ => "rps",
    }
}

fn channel_text(ch: &str) -> &'static str {
    match ch {
        "t" => "time",
        "x0" => "the earth x0 of the track",
        "y0" => "the earth y0 of the track",
        "psi" => "the heading ψ",
        "delta" => "the rudder angle δ",
        "u" => "the surge velocity u",
        "v" => "the sway velocity v",
        "r" => "the yaw rate r",
        _ => "the propeller rate n",
    }
}

/// Time strictly increasing, no gap over [`MAX_GAP_STEPS`] median steps, ten samples.
fn check_time(rec: &FreeRecord, first_line: usize) -> Result<(), IngestError> {
    let t = &rec.t;
    let fail = |row: usize, value: Option<String>, problem: String, fix: &str| {
        Err(IngestError::Table {
            path: rec.path.clone(),
            line: Some(first_line + row),
            column: Some("t".into()),
            value,
            problem: format!("record `{}`: {problem}", rec.id),
            fix: fix.into(),
        })
    };
    if t.len() < 10 {
        return fail(
            0,
            None,
            format!("{} samples; a maneuver needs at least ten", t.len()),
            "give the whole record",
        );
    }
    if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
        return fail(
            k + 1,
            Some(crate::core::text::num(t[k + 1])),
            format!(
                "time does not increase ({} s after {} s)",
                crate::core::text::num(t[k + 1]),
                crate::core::text::num(t[k])
            ),
            "sort the record by time and remove repeated samples",
        );
    }
    let h = median_step(t);
    if let Some(k) = t.windows(2).position(|w| w[1] - w[0] > MAX_GAP_STEPS * h) {
        return fail(
            k + 1,
            Some(crate::core::text::num(t[k + 1])),
            format!(
                "a gap of {} s between {} s and {} s, more than {} samples of {} s",
                crate::core::text::num_sig(t[k + 1] - t[k], 3),
                crate::core::text::num(t[k]),
                crate::core::text::num(t[k + 1]),
                MAX_GAP_STEPS,
                crate::core::text::num_sig(h, 3)
            ),
            "give the record without the gap (split it into two records, or fill the gap from the logger's backup)",
        );
    }
    Ok(())
}

/// The heading made continuous: a jump of more than π between samples taken as a wrap.
fn unwrap_heading(psi: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    let mut offset = 0.0;
    for k in 1..psi.len() {
        let raw = psi[k] + offset;
        let d = raw - psi[k - 1];
        if d > std::f64::consts::PI {
            offset -= tau * ((d + std::f64::consts::PI) / tau).floor();
        } else if d < -std::f64::consts::PI {
            offset += tau * ((-d + std::f64::consts::PI) / tau).floor();
        }
        psi[k] += offset;
    }
}

/// A record's columns as read: names and each column's cells (a number, or the text
/// that is not one).
struct Columns {
    names: Vec<String>,
    cells: Vec<Vec<Result<f64, String>>>,
    /// The file line of the first sample.
    first_line: usize,
}

impl Columns {
    fn find(&self, name: &str) -> Option<&[Result<f64, String>]> {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return Some(&self.cells[i]);
        }
        // A 1-based column number.
        let k: usize = name.parse().ok()?;
        (k >= 1 && k <= self.cells.len()).then(|| self.cells[k - 1].as_slice())
    }

    fn available(&self) -> String {
        if self.names.is_empty() {
            format!(
                "{} unnamed columns (name them 1 to {})",
                self.cells.len(),
                self.cells.len()
            )
        } else {
            self.names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    }
}

fn cell(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(text.trim().to_string()),
    }
}

fn read_bytes_text(path: &Path, id: &str) -> Result<String, IngestError> {
    let io = |source| IngestError::RecordIo {
        path: path.into(),
        run: id.into(),
        source,
    };
    crate::core::strict::regular_file(path).map_err(io)?;
    // ISO-8859-1 (the HSVA header) and UTF-8 alike: bytes above 127 only in headers.
    let bytes = std::fs::read(path).map_err(io)?;
    if bytes.contains(&0) {
        return Err(IngestError::RecordParse {
            path: path.into(),
            run: id.into(),
            format: "free-running text",
            message: "the file holds NUL bytes: it is binary, not a text record; fix: give the record as text (hsva, csv or table)".into(),
        });
    }
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => e.into_bytes().iter().map(|&b| b as char).collect(),
    })
}

/// The HSVA layout's column names, in order.
const HSVA_NAMES: [&str; 12] = [
    "t", "x0", "y0", "psi", "u", "v", "p", "r", "delta", "n", "thrust", "torque",
];

fn hsva_columns(path: &Path, id: &str) -> Result<Columns, IngestError> {
    let text = read_bytes_text(path, id)?;
    let mut cells: Vec<Vec<Result<f64, String>>> = vec![Vec::new(); 12];
    for (i, l) in text.lines().enumerate().skip(4) {
        if l.trim().is_empty() {
            continue;
        }
        let parts: Vec<&str> = l.split_whitespace().collect();
        if parts.len() != 12 {
            return Err(IngestError::Table {
                path: path.into(),
                line: Some(i + 1),
                column: None,
                value: None,
                problem: format!(
                    "record `{id}`: {} columns; the HSVA layout has 12 (time, x0, y0, ψ, u, v, p, r, δ, n, thrust, torque)",
                    parts.len()
                ),
                fix: "repair the line, or give the record as `table` with its own `columns`".into(),
            });
        }
        for (k, p) in parts.iter().enumerate() {
            cells[k].push(cell(p));
        }
    }
    Ok(Columns {
        names: HSVA_NAMES.iter().map(|s| s.to_string()).collect(),
        cells,
        first_line: 5,
    })
}

fn csv_columns(path: &Path, id: &str) -> Result<Columns, IngestError> {
    let table = super::read_text_table(path).map_err(|e| IngestError::RecordParse {
        path: path.into(),
        run: id.into(),
        format: "CSV",
        message: e.to_string(),
    })?;
    let cells = table
        .columns
        .iter()
        .map(|c| c.iter().map(|x| cell(x.as_deref().unwrap_or(""))).collect())
        .collect();
    Ok(Columns {
        names: table.names.clone(),
        cells,
        first_line: 2,
    })
}

fn table_columns(path: &Path, id: &str) -> Result<Columns, IngestError> {
    let text = read_bytes_text(path, id)?;
    let mut names = Vec::new();
    let mut cells: Vec<Vec<Result<f64, String>>> = Vec::new();
    let mut first_line = 0;
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let parts: Vec<&str> = l.split_whitespace().collect();
        if cells.is_empty() && names.is_empty() && parts.iter().any(|p| cell(p).is_err()) {
            names = parts.iter().map(|s| s.to_string()).collect();
            continue;
        }
        if cells.is_empty() {
            first_line = i + 1;
            cells = vec![Vec::new(); parts.len()];
            if !names.is_empty() && names.len() != parts.len() {
                return Err(table_width(path, id, i + 1, parts.len(), names.len()));
            }
        }
        if parts.len() != cells.len() {
            return Err(table_width(path, id, i + 1, parts.len(), cells.len()));
        }
        for (k, p) in parts.iter().enumerate() {
            cells[k].push(cell(p));
        }
    }
    Ok(Columns {
        names,
        cells,
        first_line,
    })
}

fn table_width(path: &Path, id: &str, line: usize, got: usize, want: usize) -> IngestError {
    IngestError::Table {
        path: path.into(),
        line: Some(line),
        column: None,
        value: None,
        problem: format!("record `{id}`: {got} columns where the table has {want}"),
        fix: "give every line the same columns".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_heading_removes_wraps() {
        let mut p = vec![3.0, 3.1, -3.1, -3.0, 3.1];
        unwrap_heading(&mut p);
        assert!((p[2] - (-3.1 + std::f64::consts::TAU)).abs() < 1e-12);
        assert!((p[4] - 3.1).abs() < 1e-12);
    }

    #[test]
    fn formats_round_trip_their_words() {
        for f in [FreeFormat::Hsva, FreeFormat::Csv, FreeFormat::Table] {
            assert_eq!(FreeFormat::from_word(f.word()), Some(f));
        }
        assert_eq!(FreeFormat::from_word("hvsa"), None);
    }
}
