//! Ingest: the campaign manifest (`shared/spec/interfaces.md` §2) and the force records
//! it names, read through polars and turned, at this edge, into plain typed records in
//! ship axes and SI units.
//!
//! Every problem is an [`IngestError`] naming the file, and where it applies the run,
//! row (1-based line of the file), column and value, with what to fix. A manifest with
//! several bad runs reports all of them ([`read_campaign`] returns a list).

use std::collections::HashSet;
use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde_json::{Map, Value};

use crate::coefficients::Ship;
use crate::motion::{Motion, TestKind};

/// File formats of force records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordFormat {
    /// Delimited text with a header line.
    Csv,
    /// Apache Parquet.
    Parquet,
    /// OpenFOAM `forces` output (`force.dat` + `moment.dat`, or `forces.dat`).
    OpenFoam,
    /// STAR-CCM+ monitor export: CSV with headers like
    /// `"Physical Time: Physical Time (s)"`, `"Fy Monitor: Force (N)"`, units in ( ).
    StarCcm,
    /// ANSYS CFX `cfx5mondata` export: CSV with quoted headers like
    /// `"USER POINT,Force Y [ N ]"`, units in \[ \].
    Cfx,
}

impl RecordFormat {
    /// The manifest's name of the format.
    pub fn name(self) -> &'static str {
        match self {
            RecordFormat::Csv => "csv",
            RecordFormat::Parquet => "parquet",
            RecordFormat::OpenFoam => "openfoam",
            RecordFormat::StarCcm => "starccm",
            RecordFormat::Cfx => "cfx",
        }
    }
}

/// Opens a regular file (see [`crate::strict::regular_file`]): a folder, a pipe or a
/// device is refused before it is opened.
fn open_file(path: &Path) -> std::io::Result<File> {
    crate::strict::regular_file(path)?;
    File::open(path)
}

/// The first header name that occurs twice, with its two 1-based positions.
pub fn duplicate_header(headers: &[String]) -> Option<(String, usize, usize)> {
    for (j, h) in headers.iter().enumerate() {
        if let Some(i) = headers[..j].iter().position(|g| g == h) {
            return Some((h.clone(), i + 1, j + 1));
        }
    }
    None
}

/// The column names of a CSV file's header line (a regular file; duplicates refused).
pub fn read_headers(path: &Path) -> Result<Vec<String>, IngestError> {
    let table_err = |problem: String, fix: &str| IngestError::Table {
        path: path.into(),
        line: Some(1),
        column: None,
        value: None,
        problem,
        fix: fix.into(),
    };
    let h = first_line_headers(path).map_err(|e| {
        table_err(
            format!("cannot read: {}", crate::strict::io_text(&e)),
            "check the path",
        )
    })?;
    if let Some((n, i, j)) = duplicate_header(&h) {
        return Err(table_err(
            format!("the header names `{n}` twice (columns {i} and {j})"),
            "rename one of them",
        ));
    }
    Ok(h)
}

/// The header line of a text file, split into names (bounded: at most 1 MiB is read).
fn first_line_headers(path: &Path) -> std::io::Result<Vec<String>> {
    use std::io::{BufRead, BufReader, Read};
    let f = open_file(path)?;
    let mut line = Vec::new();
    BufReader::new(f.take(1 << 20)).read_until(b'\n', &mut line)?;
    Ok(split_header(&String::from_utf8_lossy(&line)))
}

/// Splits a CSV header line into its names; a double-quoted name may hold commas
/// (`""` is a quote inside one).
pub fn split_header(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches(['\r', '\n']).chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    out
}

/// The unit a CFD export writes at the end of a column header: STAR-CCM+ `Label (unit)`,
/// CFX `Label [ unit ]`.
pub fn header_unit(h: &str) -> Option<String> {
    let h = h.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let Some(rest) = h.strip_suffix(close) {
            if let Some(i) = rest.rfind(open) {
                return Some(rest[i + 1..].trim().to_string());
            }
        }
    }
    None
}

/// The header without its unit.
fn strip_unit(h: &str) -> &str {
    let h = h.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if h.ends_with(close) {
            if let Some(i) = h.rfind(open) {
                return h[..i].trim();
            }
        }
    }
    h
}

/// The names a manifest may give for a CFD header: the header itself, the header
/// without its unit, and the monitor's own name (STAR-CCM+: before `:`; CFX: after the
/// category and its `,`).
pub fn header_aliases(h: &str) -> Vec<String> {
    let bare = strip_unit(h);
    let mut out = vec![h.trim().to_string(), bare.to_string()];
    if let Some((monitor, _)) = bare.split_once(':') {
        out.push(monitor.trim().to_string());
    }
    if let Some((_, name)) = bare.split_once(',') {
        out.push(name.trim().to_string());
    }
    out.dedup();
    out
}

/// The header a mapped name means: an exact header, else the one header with that alias.
fn resolve_header(wanted: &str, headers: &[String]) -> Option<String> {
    if let Some(h) = headers.iter().find(|h| h.as_str() == wanted) {
        return Some(h.clone());
    }
    let hits: Vec<&String> = headers
        .iter()
        .filter(|h| header_aliases(h).iter().any(|a| a == wanted))
        .collect();
    (hits.len() == 1).then(|| hits[0].clone())
}

/// Tells a record's format from its name and first bytes: OpenFOAM (`force.dat`,
/// `forces.dat`, or `#` comment lines), Parquet (extension or `PAR1`), STAR-CCM+
/// (`Label: Name (unit)` headers), CFX (quoted `CATEGORY,Name [ unit ]` headers), CSV
/// (any other header line). Errors say why the file cannot be told.
pub fn detect_format(path: &Path) -> Result<RecordFormat, String> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if matches!(name, "force.dat" | "forces.dat") {
        return Ok(RecordFormat::OpenFoam);
    }
    if matches!(
        path.extension().and_then(|e| e.to_str()),
        Some("parquet" | "pq")
    ) {
        return Ok(RecordFormat::Parquet);
    }
    let mut head = vec![0u8; 4096];
    let n = {
        use std::io::Read;
        let mut f =
            open_file(path).map_err(|e| format!("cannot read: {}", crate::strict::io_text(&e)))?;
        f.read(&mut head).map_err(|e| format!("cannot read: {e}"))?
    };
    head.truncate(n);
    if head.starts_with(b"PAR1") {
        return Ok(RecordFormat::Parquet);
    }
    if head.is_empty() {
        return Err("the file is empty".into());
    }
    if head.contains(&0) {
        return Err("binary data that is not Parquet".into());
    }
    let text = String::from_utf8_lossy(&head);
    let first = text.lines().next().unwrap_or("");
    if first.trim_start().starts_with('#') {
        return Ok(RecordFormat::OpenFoam);
    }
    let headers = split_header(first);
    if headers.len() < 2 {
        return Err(format!(
            "the first line `{}` is not a header of comma-separated column names",
            first.chars().take(60).collect::<String>()
        ));
    }
    if headers.iter().all(|h| h.parse::<f64>().is_ok()) {
        return Err("the first line holds numbers, not a header line".into());
    }
    let quoted_comma = headers.iter().any(|h| strip_unit(h).contains(','));
    if quoted_comma && headers.iter().any(|h| h.trim_end().ends_with(']')) {
        return Ok(RecordFormat::Cfx);
    }
    if headers
        .iter()
        .any(|h| strip_unit(h).contains(": ") && header_unit(h).is_some())
        || headers.iter().any(|h| h.starts_with("Physical Time"))
    {
        return Ok(RecordFormat::StarCcm);
    }
    Ok(RecordFormat::Csv)
}

/// The frame the record's forces are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Ship axes, moment about the ship-fixed origin.
    Ship,
    /// Solver (earth, carriage-following) axes, moment about the solver origin.
    Solver,
}

/// Column names of a record file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// Time column.
    pub time: String,
    /// Surge force column.
    pub x: String,
    /// Sway force column.
    pub y: String,
    /// Yaw moment column.
    pub n: String,
}

/// Factors that turn file values into SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitScale {
    /// Seconds per time unit.
    pub time: f64,
    /// Newton per force unit.
    pub force: f64,
    /// N·m per moment unit.
    pub moment: f64,
    /// Whether the manifest gave the time, force and moment units (else SI, or the
    /// units a CFD header states).
    pub given: [bool; 3],
}

/// One run of a campaign, validated.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Unique id.
    pub id: String,
    /// Configuration label.
    pub config: String,
    /// The prescribed motion (SI).
    pub motion: Motion,
    /// Record file (resolved against the manifest folder).
    pub file: PathBuf,
    /// Its format.
    pub format: RecordFormat,
    /// OpenFOAM.com `moment.dat` when not beside `force.dat`.
    pub moment_file: Option<PathBuf>,
    /// Its columns.
    pub columns: Columns,
    /// Its units.
    pub units: UnitScale,
    /// Its frame.
    pub frame: Frame,
    /// Whole periods analysed, ending at the record's end.
    pub periods: usize,
}

/// A validated campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Manifest path.
    pub path: PathBuf,
    /// Name.
    pub name: String,
    /// Ship.
    pub ship: Ship,
    /// U0 \[m/s\].
    pub reference_speed: f64,
    /// Runs in manifest order.
    pub runs: Vec<RunSpec>,
}

impl Campaign {
    /// The configuration labels in order of first appearance.
    pub fn configs(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.runs {
            if !out.contains(&r.config) {
                out.push(r.config.clone());
            }
        }
        out
    }
}

/// A force record in ship axes, SI units, strictly increasing time.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time \[s\].
    pub time: Vec<f64>,
    /// X \[N\].
    pub x: Vec<f64>,
    /// Y \[N\].
    pub y: Vec<f64>,
    /// N \[N·m\].
    pub n: Vec<f64>,
    /// Notes made while reading (e.g. repeated time stamps dropped).
    pub warnings: Vec<String>,
}

impl Record {
    /// The channel of a force.
    pub fn channel(&self, f: crate::terms::Force) -> &[f64] {
        match f {
            crate::terms::Force::X => &self.x,
            crate::terms::Force::Y => &self.y,
            crate::terms::Force::N => &self.n,
        }
    }
}

/// Ingest errors.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// Manifest cannot be read.
    #[error(
        "{path}: cannot read the campaign manifest: {}",
        crate::strict::io_text(source)
    )]
    ManifestIo {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Manifest is not JSON.
    #[error("{path}:{line}:{column}: the manifest is not valid JSON: {message}")]
    ManifestJson {
        /// File.
        path: PathBuf,
        /// Line.
        line: usize,
        /// Column.
        column: usize,
        /// Parser message.
        message: String,
    },
    /// A manifest field is missing or wrong.
    #[error("{path}: {}`{field}`{}: {problem}; fix: {fix}", run.as_ref().map(|r| format!("run `{r}`, ")).unwrap_or_default(), value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default())]
    Manifest {
        /// File.
        path: PathBuf,
        /// Run id, when the field belongs to a run.
        run: Option<String>,
        /// Field path, e.g. `amplitude.v`.
        field: String,
        /// Offending value, if any.
        value: Option<String>,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// Record file cannot be opened.
    #[error(
        "{path} (run `{run}`): cannot read the record: {}; fix: check `file` in the manifest",
        crate::strict::io_text(source)
    )]
    RecordIo {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The reader rejected the file.
    #[error("{path} (run `{run}`): not a readable {format} file: {message}")]
    RecordParse {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Format name.
        format: &'static str,
        /// Reader message.
        message: String,
    },
    /// A mapped column is absent.
    #[error("{path} (run `{run}`): no column `{column}` (for {role}); the file has {available}; fix: set `columns.{role}` in the manifest to one of them")]
    MissingColumn {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Column name looked for.
        column: String,
        /// `time`, `X`, `Y` or `N`.
        role: String,
        /// Columns present.
        available: String,
    },
    /// A cell is not a finite number.
    #[error("{path}:{line} (run `{run}`), column `{column}`: `{value}` is not a finite number [{unit}]; fix: repair or remove that row")]
    BadCell {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// 1-based line in the file (header is line 1).
        line: usize,
        /// Column.
        column: String,
        /// The cell as text.
        value: String,
        /// Expected unit.
        unit: String,
    },
    /// A data table (thruster data, training data) that cannot be used.
    #[error("{path}{}{}{}: {problem}; fix: {fix}", line.map(|l| format!(":{l}")).unwrap_or_default(), column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default(), value.as_ref().map(|v| format!(", value `{v}`")).unwrap_or_default())]
    Table {
        /// File.
        path: PathBuf,
        /// 1-based line (header = 1), where one is concerned.
        line: Option<usize>,
        /// Column, where one is concerned.
        column: Option<String>,
        /// The offending cell.
        value: Option<String>,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// A value no model test can give (it would overflow the fits).
    #[error("{path}:{line} (run `{run}`), column `{column}`: {value} {unit} is beyond ±{limit} {unit}, more than any ship or model test gives; fix: check the column's unit (`units` in the manifest) or repair the row")]
    OutOfRange {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// 1-based line.
        line: usize,
        /// Column.
        column: String,
        /// The value in SI, as text for people.
        value: String,
        /// Its SI unit.
        unit: String,
        /// The bound, as text.
        limit: String,
    },
    /// Time goes backwards.
    #[error("{path}:{line} (run `{run}`), column `{column}`: time {value} s follows {previous} s; time must increase; fix: sort the record or remove the out-of-order rows")]
    TimeNotIncreasing {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Line.
        line: usize,
        /// Column.
        column: String,
        /// This time \[s\].
        value: f64,
        /// Previous time \[s\].
        previous: f64,
    },
}

fn default_columns() -> Columns {
    Columns {
        time: "time".into(),
        x: "X".into(),
        y: "Y".into(),
        n: "N".into(),
    }
}

struct RunCtx<'a> {
    path: &'a Path,
    id: Option<String>,
    errors: Vec<IngestError>,
}

impl RunCtx<'_> {
    fn err(&mut self, field: &str, value: Option<&Value>, problem: &str, fix: &str) {
        self.errors.push(IngestError::Manifest {
            path: self.path.into(),
            run: self.id.clone(),
            field: field.into(),
            value: value.map(|v| v.to_string()),
            problem: problem.into(),
            fix: fix.into(),
        });
    }

    fn number(&mut self, obj: &Map<String, Value>, field: &str, prefix: &str) -> Option<f64> {
        let v = obj.get(field)?;
        match v.as_f64() {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                self.err(
                    &format!("{prefix}{field}"),
                    Some(v),
                    "not a finite number",
                    "write a number",
                );
                None
            }
        }
    }

    fn string(&mut self, obj: &Map<String, Value>, field: &str) -> Option<String> {
        let v = obj.get(field)?;
        match v.as_str() {
            Some(s) => Some(s.to_string()),
            None => {
                self.err(field, Some(v), "not a string", "write a string in quotes");
                None
            }
        }
    }

    /// One error per key of `obj` that is not in `known` (`prefix` names the object).
    fn unknown_keys(&mut self, obj: &Map<String, Value>, known: &[&str], prefix: &str) {
        for k in obj.keys() {
            if known.contains(&k.as_str()) {
                continue;
            }
            let (problem, fix) = if NOT_YET.contains(&k.as_str()) {
                (
                    format!("`{k}` (spec §2) is not read by this version of pmm"),
                    "remove it; pmm would otherwise ignore what it says".to_string(),
                )
            } else {
                let msg = crate::text::unknown_key(k, known);
                let fix = match crate::text::nearest(k, known) {
                    Some(n) => format!("rename it `{n}`, or remove it"),
                    None => "remove it, or correct its spelling".into(),
                };
                (msg, fix)
            };
            self.errors.push(IngestError::Manifest {
                path: self.path.into(),
                run: self.id.clone(),
                field: format!("{prefix}{k}"),
                value: None,
                problem,
                fix,
            });
        }
    }
}

/// The keys of a manifest's top level.
const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "ship",
    "reference_speed",
    "periods",
    "runs",
    "allow_outside_paths",
];

/// The keys of `ship`.
const SHIP_KEYS: &[&str] = &["lpp", "rho", "mass", "izz", "xg", "beam", "draft"];

/// The keys of a run.
const RUN_KEYS: &[&str] = &[
    "id",
    "config",
    "test",
    "speed",
    "omega",
    "period",
    "phase_time",
    "amplitude",
    "file",
    "format",
    "moment_file",
    "columns",
    "units",
    "frame",
    "forces",
    "periods",
    "description",
];

/// Keys spec §2 names that this version does not read yet: refused rather than ignored.
const NOT_YET: &[&str] = &["moment_point", "axes", "model"];

/// The largest carriage speed read \[m/s\] (no towing tank or CFD ship case is faster).
pub const MAX_SPEED: f64 = 100.0;

/// The largest amplitude ratios read: |û|/U, |v̂|/U (β = 56°) and |r̂|L/U. Beyond them
/// the motion is not a captive test about forward motion.
pub const MAX_AMPLITUDE: [f64; 3] = [0.9, 1.5, 3.0];

/// The smallest amplitude ratio read (|û|/U, |v̂|/U or |r̂|L/U): below it the record
/// holds no measurable response.
pub const MIN_AMPLITUDE: f64 = 1e-6;

/// The largest force \[N\] or moment \[N·m\] a record may hold (a 400 m ship's yaw
/// moment is of order 1e10 N·m).
pub const MAX_ABS_FORCE: f64 = 1e15;

/// The largest time \[s\] a record may hold.
pub const MAX_ABS_TIME: f64 = 1e9;

/// The most periods a run may ask to analyse.
pub const MAX_PERIODS: u64 = 10_000;

fn unit_factor(kind: &str, s: &str) -> Option<f64> {
    let s = s.trim().replace(['·', ' ', '.', '-'], "*");
    match kind {
        "time" => match s.as_str() {
            "s" => Some(1.0),
            "ms" => Some(1e-3),
            _ => None,
        },
        "force" => match s.as_str() {
            "N" => Some(1.0),
            "kN" => Some(1e3),
            "MN" => Some(1e6),
            _ => None,
        },
        "moment" => match s.as_str() {
            "N*m" | "Nm" => Some(1.0),
            "kN*m" | "kNm" => Some(1e3),
            "MN*m" | "MNm" => Some(1e6),
            _ => None,
        },
        "rate" => match s.as_str() {
            "rad/s" => Some(1.0),
            "deg/s" => Some(std::f64::consts::PI / 180.0),
            _ => None,
        },
        "angle" => match s.as_str() {
            "rad" => Some(1.0),
            "deg" => Some(std::f64::consts::PI / 180.0),
            _ => None,
        },
        _ => None,
    }
}

/// Reads and validates a manifest. All problems found are returned together.
pub fn read_campaign(path: &Path) -> Result<Campaign, Vec<IngestError>> {
    let text = crate::strict::read_text(path).map_err(|source| {
        vec![IngestError::ManifestIo {
            path: path.into(),
            source,
        }]
    })?;
    if let Err(p) = crate::strict::no_duplicate_keys(&text) {
        return Err(vec![IngestError::ManifestJson {
            path: path.into(),
            line: p.line,
            column: p.column,
            message: p.message,
        }]);
    }
    let root: Value = serde_json::from_str(&text).map_err(|e| {
        vec![IngestError::ManifestJson {
            path: path.into(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        }]
    })?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut top = RunCtx {
        path,
        id: None,
        errors: Vec::new(),
    };
    let Some(root) = root.as_object() else {
        top.err(
            "(top level)",
            None,
            "the manifest must be a JSON object",
            "see spec §2",
        );
        return Err(top.errors);
    };
    top.unknown_keys(root, TOP_KEYS, "");
    let name = top.string(root, "name").unwrap_or_default();
    let ship = parse_ship(&mut top, root.get("ship"));
    let reference_speed = top.number(root, "reference_speed", "");
    let default_periods = match root.get("periods") {
        None => None,
        Some(v) => match v.as_u64() {
            Some(p) if (1..=MAX_PERIODS).contains(&p) => Some(p),
            _ => {
                top.err(
                    "periods",
                    Some(v),
                    &format!("must be a whole number from 1 to {MAX_PERIODS}"),
                    "give how many final periods to analyse",
                );
                None
            }
        },
    };
    let outside_allowed = match root.get("allow_outside_paths") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            top.err(
                "allow_outside_paths",
                Some(v),
                "not true or false",
                "write true to read record files outside the manifest's folder",
            );
            false
        }
    };
    let runs_v = root.get("runs").and_then(Value::as_array);
    let mut runs = Vec::new();
    match runs_v {
        None => top.err(
            "runs",
            root.get("runs"),
            "missing or not a list",
            "add \"runs\": [ ... ]",
        ),
        Some(list) if list.is_empty() => {
            top.err("runs", None, "the campaign has no runs", "add runs")
        }
        Some(list) => {
            let mut ids = HashSet::new();
            for (i, rv) in list.iter().enumerate() {
                let mut ctx = RunCtx {
                    path,
                    id: None,
                    errors: Vec::new(),
                };
                let run = parse_run(
                    &mut ctx,
                    rv,
                    i,
                    &dir,
                    default_periods,
                    outside_allowed,
                    ship.as_ref(),
                );
                if let Some(run) = &run {
                    if !ids.insert(run.id.clone()) {
                        ctx.err(
                            "id",
                            Some(&Value::String(run.id.clone())),
                            "duplicate run id",
                            "give every run its own id",
                        );
                    }
                }
                if ctx.errors.is_empty() {
                    runs.push(run.expect("no errors means a run"));
                } else {
                    top.errors.append(&mut ctx.errors);
                }
            }
        }
    }
    if let Some(u0) = reference_speed {
        if !(u0 > 0.0 && u0 <= MAX_SPEED) {
            top.err(
                "reference_speed",
                root.get("reference_speed"),
                &format!("must be positive and at most {MAX_SPEED} m/s"),
                "give U0 in m/s",
            );
        }
    }
    if !top.errors.is_empty() {
        return Err(top.errors);
    }
    let ship = ship.expect("no errors means a ship");
    let reference_speed = reference_speed.unwrap_or_else(|| {
        runs.iter()
            .map(|r: &RunSpec| r.motion.speed)
            .fold(f64::INFINITY, f64::min)
    });
    Ok(Campaign {
        path: path.into(),
        name,
        ship,
        reference_speed,
        runs,
    })
}

fn parse_ship(ctx: &mut RunCtx, v: Option<&Value>) -> Option<Ship> {
    let Some(obj) = v.and_then(Value::as_object) else {
        ctx.err(
            "ship",
            v,
            "missing or not an object",
            "add \"ship\": {\"lpp\": ..., \"rho\": ...}",
        );
        return None;
    };
    ctx.unknown_keys(obj, SHIP_KEYS, "ship.");
    let positive = |ctx: &mut RunCtx, f: &str, required: bool| -> Option<f64> {
        match ctx.number(obj, f, "ship.") {
            Some(x) if x > 0.0 => Some(x),
            Some(_) => {
                ctx.err(
                    &format!("ship.{f}"),
                    obj.get(f),
                    "must be positive",
                    "give it in SI units",
                );
                None
            }
            None => {
                if required && !obj.contains_key(f) {
                    ctx.err(
                        &format!("ship.{f}"),
                        None,
                        "missing",
                        "give lpp [m] and rho [kg/m³]",
                    );
                }
                None
            }
        }
    };
    let lpp = positive(ctx, "lpp", true);
    let rho = positive(ctx, "rho", true);
    if lpp.is_some_and(|l| l > 2000.0) {
        ctx.err(
            "ship.lpp",
            obj.get("lpp"),
            "longer than 2000 m",
            "give Lpp in m",
        );
    }
    if rho.is_some_and(|r| !(500.0..=2000.0).contains(&r)) {
        ctx.err(
            "ship.rho",
            obj.get("rho"),
            "outside 500–2000 kg/m³, which no water is",
            "give ρ in kg/m³ (fresh water 998, sea water 1025)",
        );
    }
    let mass = positive(ctx, "mass", false);
    let izz = positive(ctx, "izz", false);
    let beam = positive(ctx, "beam", false);
    let draft = positive(ctx, "draft", false);
    let xg = ctx.number(obj, "xg", "ship.");
    Some(Ship {
        lpp: lpp?,
        rho: rho?,
        mass,
        izz,
        xg,
        beam,
        draft,
    })
}

fn parse_run(
    ctx: &mut RunCtx,
    v: &Value,
    index: usize,
    dir: &Path,
    default_periods: Option<u64>,
    outside_allowed: bool,
    ship: Option<&Ship>,
) -> Option<RunSpec> {
    let Some(obj) = v.as_object() else {
        ctx.err(
            &format!("runs[{index}]"),
            Some(v),
            "a run must be an object",
            "see spec §2",
        );
        return None;
    };
    let id = match obj.get("id").and_then(Value::as_str) {
        Some(s) if !s.is_empty() => s.to_string(),
        _ => {
            ctx.id = Some(format!("#{}", index + 1));
            ctx.err(
                "id",
                obj.get("id"),
                "missing or empty",
                "give each run a unique \"id\"",
            );
            return None;
        }
    };
    ctx.id = Some(id.clone());
    ctx.unknown_keys(obj, RUN_KEYS, "");
    let config = ctx
        .string(obj, "config")
        .unwrap_or_else(|| "default".into());
    let test = match obj.get("test").and_then(Value::as_str).map(TestKind::parse) {
        Some(Some(t)) => Some(t),
        _ => {
            ctx.err(
                "test",
                obj.get("test"),
                "missing or unknown test",
                "write one of surge, sway, yaw, sway-yaw",
            );
            None
        }
    };
    let speed = match ctx.number(obj, "speed", "") {
        Some(u) if u > 0.0 && u <= MAX_SPEED => Some(u),
        Some(_) => {
            ctx.err(
                "speed",
                obj.get("speed"),
                &format!("the carriage speed must be positive and at most {MAX_SPEED} m/s"),
                "give U in m/s",
            );
            None
        }
        None => {
            if !obj.contains_key("speed") {
                ctx.err("speed", None, "missing", "give the carriage speed U in m/s");
            }
            None
        }
    };
    let omega_given = ctx.number(obj, "omega", "");
    let period_given = ctx.number(obj, "period", "");
    let omega = match (omega_given, period_given) {
        (Some(w), None) if w > 0.0 => Some(w),
        (None, Some(t)) if t > 0.0 => Some(2.0 * std::f64::consts::PI / t),
        (Some(w), Some(t)) if w > 0.0 && t > 0.0 => {
            if ((w * t) / (2.0 * std::f64::consts::PI) - 1.0).abs() > 1e-6 {
                ctx.err(
                    "period",
                    obj.get("period"),
                    &format!("contradicts omega = {w} rad/s"),
                    "give omega or period, not both",
                );
                None
            } else {
                Some(w)
            }
        }
        (None, None) => {
            if !obj.contains_key("omega") && !obj.contains_key("period") {
                ctx.err(
                    "omega",
                    None,
                    "missing",
                    "give \"omega\" [rad/s] or \"period\" [s]",
                );
            }
            None
        }
        (w, _) => {
            let (field, val) = if w.is_some() {
                ("omega", obj.get("omega"))
            } else {
                ("period", obj.get("period"))
            };
            ctx.err(
                field,
                val,
                "must be positive (ω > 0)",
                "give the oscillation frequency in rad/s (or the period in s)",
            );
            None
        }
    };
    let units = obj
        .get("units")
        .and_then(Value::as_object)
        .cloned()
        .unwrap_or_default();
    let scale_of = |ctx: &mut RunCtx, keys: &[&str], kind: &str, default: f64| -> f64 {
        for k in keys {
            if let Some(v) = units.get(*k) {
                match v.as_str().and_then(|s| unit_factor(kind, s)) {
                    Some(f) => return f,
                    None => {
                        let allowed = match kind {
                            "time" => "s, ms",
                            "force" => "N, kN, MN",
                            "moment" => "N*m, kN*m, MN*m",
                            "rate" => "rad/s, deg/s",
                            _ => "rad, deg",
                        };
                        ctx.err(
                            &format!("units.{k}"),
                            Some(v),
                            "unknown unit",
                            &format!("write one of {allowed}"),
                        );
                        return default;
                    }
                }
            }
        }
        default
    };
    let time_scale = scale_of(ctx, &["time"], "time", 1.0);
    let force_scale = scale_of(ctx, &["force"], "force", 1.0);
    let moment_scale = scale_of(ctx, &["moment"], "moment", 1.0);
    let rate_scale = scale_of(ctx, &["r", "rate", "yaw_rate"], "rate", 1.0);
    let angle_scale = scale_of(ctx, &["psi", "angle"], "angle", 1.0);
    for k in units.keys() {
        if ![
            "time", "force", "moment", "r", "rate", "yaw_rate", "psi", "angle",
        ]
        .contains(&k.as_str())
        {
            ctx.err(
                &format!("units.{k}"),
                units.get(k),
                "unknown unit key",
                "use time, force, moment, r (yaw rate) or psi (angle)",
            );
        }
    }
    let phase_time = ctx.number(obj, "phase_time", "").unwrap_or(0.0);
    let (u_amp, v_amp, r_amp) = match (test, omega) {
        (Some(t), Some(w)) => {
            let a = parse_amplitudes(ctx, obj.get("amplitude"), t, w, rate_scale, angle_scale)?;
            if let (Some(u), Some(ship)) = (speed, ship) {
                let ratios = [a.0.abs() / u, a.1.abs() / u, a.2.abs() * ship.lpp / u];
                for (k, (key, what)) in [("u", "|û|/U"), ("v", "|v̂|/U"), ("r", "|r̂|L/U")]
                    .iter()
                    .enumerate()
                {
                    let q = ratios[k];
                    let given = [a.0, a.1, a.2][k] != 0.0;
                    if given && !(MIN_AMPLITUDE..=MAX_AMPLITUDE[k]).contains(&q) {
                        ctx.err(
                            &format!("amplitude.{key}"),
                            obj.get("amplitude").and_then(|o| o.get(*key)),
                            &format!(
                                "{what} = {} is outside {MIN_AMPLITUDE} to {}, the range of a captive test about forward motion",
                                crate::text::num(q),
                                MAX_AMPLITUDE[k]
                            ),
                            "check the amplitude and its unit (m/s, rad/s; units.r for deg/s)",
                        );
                    }
                }
                if !ctx.errors.is_empty() {
                    return None;
                }
            }
            a
        }
        _ => {
            // Still report amplitude problems that do not need ω.
            if let Some(t) = test {
                let _ =
                    parse_amplitudes(ctx, obj.get("amplitude"), t, 1.0, rate_scale, angle_scale);
            }
            (0.0, 0.0, 0.0)
        }
    };
    let file = match obj.get("file").and_then(Value::as_str) {
        Some(f) if !f.is_empty() => match crate::strict::inside(dir, f) {
            Some(p) => Some(p),
            None if outside_allowed => Some(dir.join(f)),
            None => {
                ctx.err(
                    "file",
                    obj.get("file"),
                    "the record lies outside the manifest's folder",
                    "move it into the folder (or below), or set \"allow_outside_paths\": true at the top of the manifest",
                );
                None
            }
        },
        _ => {
            ctx.err(
                "file",
                obj.get("file"),
                "missing",
                "give the record file, relative to the manifest's folder",
            );
            None
        }
    };
    let format = match obj.get("format").and_then(Value::as_str) {
        Some("csv") => Some(RecordFormat::Csv),
        Some("parquet") => Some(RecordFormat::Parquet),
        Some("openfoam") => Some(RecordFormat::OpenFoam),
        Some("starccm" | "star-ccm+") => Some(RecordFormat::StarCcm),
        Some("cfx") => Some(RecordFormat::Cfx),
        Some(other) => {
            ctx.err(
                "format",
                obj.get("format"),
                &format!("format `{other}` is not read by this version"),
                "write csv, parquet, openfoam, starccm or cfx (or leave it out to detect it)",
            );
            None
        }
        None if file.as_ref().is_some_and(|f| f.is_file()) => {
            let f = file.as_ref().expect("checked");
            match detect_format(f) {
                Ok(fmt) => Some(fmt),
                Err(why) => {
                    ctx.err(
                        "format",
                        None,
                        &format!("not given, and {} cannot be told: {why}", f.display()),
                        "give \"format\": csv, parquet, openfoam, starccm or cfx",
                    );
                    None
                }
            }
        }
        None => {
            let ext = file
                .as_ref()
                .and_then(|f| f.extension())
                .and_then(|e| e.to_str());
            let name = file
                .as_ref()
                .and_then(|f| f.file_name())
                .and_then(|e| e.to_str());
            match (ext, name) {
                (Some("parquet") | Some("pq"), _) => Some(RecordFormat::Parquet),
                (_, Some("force.dat") | Some("forces.dat")) => Some(RecordFormat::OpenFoam),
                _ => Some(RecordFormat::Csv),
            }
        }
    };
    let moment_file = match obj.get("moment_file") {
        None => None,
        Some(Value::String(s)) => match crate::strict::inside(dir, s) {
            Some(p) => Some(p),
            None if outside_allowed => Some(dir.join(s)),
            None => {
                ctx.err(
                    "moment_file",
                    obj.get("moment_file"),
                    "the file lies outside the manifest's folder",
                    "move it into the folder, or set \"allow_outside_paths\": true",
                );
                None
            }
        },
        Some(v) => {
            ctx.err(
                "moment_file",
                Some(v),
                "not a string",
                "give the path of moment.dat, relative to the manifest",
            );
            None
        }
    };
    let mut columns = default_columns();
    if let Some(c) = obj.get("columns") {
        match c.as_object() {
            Some(c) => {
                for (k, v) in c {
                    let Some(s) = v.as_str() else {
                        ctx.err(
                            &format!("columns.{k}"),
                            Some(v),
                            "not a string",
                            "write the column name in quotes",
                        );
                        continue;
                    };
                    match k.as_str() {
                        "time" | "t" => columns.time = s.into(),
                        "X" => columns.x = s.into(),
                        "Y" => columns.y = s.into(),
                        "N" => columns.n = s.into(),
                        _ => ctx.err(
                            &format!("columns.{k}"),
                            Some(v),
                            "unknown role",
                            "map time, X, Y and N",
                        ),
                    }
                }
            }
            None => ctx.err(
                "columns",
                Some(c),
                "not an object",
                "write {\"time\": ..., \"X\": ..., \"Y\": ..., \"N\": ...}",
            ),
        }
    }
    let frame = match obj.get("frame").and_then(Value::as_str) {
        None => Frame::Ship,
        Some("ship") => Frame::Ship,
        Some("solver") => Frame::Solver,
        Some(_) => {
            ctx.err(
                "frame",
                obj.get("frame"),
                "unknown frame",
                "write ship or solver",
            );
            Frame::Ship
        }
    };
    match obj.get("forces").and_then(Value::as_str) {
        None | Some("hydrodynamic") => {}
        Some("total") => {
            let _ = ship;
            ctx.err(
                "forces",
                obj.get("forces"),
                "records with rigid-body inertia (`total`) are not read by this version",
                "subtract m·a of the prescribed motion and declare \"forces\": \"hydrodynamic\"",
            );
        }
        Some(_) => ctx.err(
            "forces",
            obj.get("forces"),
            "unknown value",
            "write hydrodynamic or total",
        ),
    }
    let periods = match obj.get("periods") {
        None => default_periods.unwrap_or(1) as usize,
        Some(v) => match v.as_u64() {
            Some(p) if (1..=MAX_PERIODS).contains(&p) => p as usize,
            _ => {
                ctx.err(
                    "periods",
                    Some(v),
                    &format!("must be a whole number from 1 to {MAX_PERIODS}"),
                    "give how many final periods to analyse",
                );
                1
            }
        },
    };
    if !ctx.errors.is_empty() {
        return None;
    }
    Some(RunSpec {
        id,
        config,
        motion: Motion::new(test?, speed?, omega?, phase_time, u_amp, v_amp, r_amp),
        file: file?,
        format: format?,
        moment_file,
        columns,
        units: UnitScale {
            time: time_scale,
            force: force_scale,
            moment: moment_scale,
            given: ["time", "force", "moment"].map(|k| units.contains_key(k)),
        },
        frame,
        periods,
    })
}

/// Velocity amplitudes (û, v̂, r̂) from `amplitude`: velocities, or displacements
/// (x̂ = û/ω, ŷ = v̂/ω, ψ̂ = r̂/ω) for the pure tests.
fn parse_amplitudes(
    ctx: &mut RunCtx,
    v: Option<&Value>,
    test: TestKind,
    omega: f64,
    rate_scale: f64,
    angle_scale: f64,
) -> Option<(f64, f64, f64)> {
    let Some(obj) = v.and_then(Value::as_object) else {
        ctx.err(
            "amplitude",
            v,
            "missing or not an object",
            "give e.g. \"amplitude\": {\"v\": 0.7} (m/s)",
        );
        return None;
    };
    let mut ok = true;
    let mut get = |ctx: &mut RunCtx, key: &str| -> Option<f64> {
        let x = ctx.number(obj, key, "amplitude.");
        if x.is_none() && obj.contains_key(key) {
            ok = false;
        }
        x
    };
    let u = get(ctx, "u");
    let vv = get(ctx, "v");
    let r = get(ctx, "r").map(|x| x * rate_scale);
    let x = get(ctx, "x");
    let y = get(ctx, "y");
    let psi = get(ctx, "psi").map(|x| x * angle_scale);
    for k in obj.keys() {
        if !["u", "v", "r", "x", "y", "psi"].contains(&k.as_str()) {
            ctx.err(
                &format!("amplitude.{k}"),
                obj.get(k),
                "unknown amplitude",
                "use u, v, r (velocities) or x, y, psi (displacements)",
            );
            ok = false;
        }
    }
    let pick = |ctx: &mut RunCtx,
                vel: Option<f64>,
                disp: Option<f64>,
                vname: &str,
                dname: Option<&str>,
                unit: &str|
     -> Option<f64> {
        let value = match (vel, disp) {
            (Some(a), _) => a,
            (None, Some(d)) => d * omega,
            (None, None) => {
                let alt = dname.map(|d| format!(" (or `{d}`)")).unwrap_or_default();
                ctx.err(
                    &format!("amplitude.{vname}"),
                    None,
                    &format!("missing for a {test} test"),
                    &format!("give `{vname}` [{unit}]{alt}"),
                );
                return None;
            }
        };
        if value == 0.0 {
            ctx.err(
                &format!("amplitude.{vname}"),
                Some(&Value::from(value)),
                "zero amplitude: the test identifies nothing",
                "give the motion amplitude",
            );
            return None;
        }
        Some(value)
    };
    let unused = |ctx: &mut RunCtx, key: &str, val: Option<f64>| {
        if let Some(a) = val {
            if a != 0.0 {
                ctx.err(
                    &format!("amplitude.{key}"),
                    Some(&Value::from(a)),
                    &format!("a {test} test has no such motion"),
                    "remove it or correct `test`",
                );
            }
        }
    };
    let out = match test {
        TestKind::Surge => {
            unused(ctx, "v", vv);
            unused(ctx, "r", r);
            (pick(ctx, u, x, "u", Some("x"), "m/s")?, 0.0, 0.0)
        }
        TestKind::Sway => {
            unused(ctx, "u", u);
            unused(ctx, "r", r);
            (0.0, pick(ctx, vv, y, "v", Some("y"), "m/s")?, 0.0)
        }
        TestKind::Yaw => {
            unused(ctx, "u", u);
            unused(ctx, "v", vv);
            (0.0, 0.0, pick(ctx, r, psi, "r", Some("psi"), "rad/s")?)
        }
        TestKind::SwayYaw => {
            unused(ctx, "u", u);
            if vv.is_none() && y.is_some() {
                ctx.err(
                    "amplitude.y",
                    obj.get("y"),
                    "the lateral amplitude of a combined run is not v̂/ω",
                    "give the sway velocity amplitude `v` [m/s]",
                );
                return None;
            }
            let v = pick(ctx, vv, None, "v", None, "m/s");
            let r = pick(ctx, r, psi, "r", Some("psi"), "rad/s");
            (0.0, v?, r?)
        }
    };
    if !ok {
        return None;
    }
    Some(out)
}

type Columns4 = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<usize>);

/// The four columns in SI, with each row's 1-based line in the file.
fn read_columns(run: &RunSpec) -> Result<Columns4, IngestError> {
    if run.format == RecordFormat::OpenFoam {
        let raw = crate::openfoam::read(&run.file, run.moment_file.as_deref()).map_err(|e| {
            IngestError::RecordParse {
                path: e.path.clone(),
                run: run.id.clone(),
                format: "OpenFOAM forces",
                message: if e.line > 0 {
                    format!("line {}: {}", e.line, e.message)
                } else {
                    e.message
                },
            }
        })?;
        let t = raw.time.iter().map(|v| v * run.units.time).collect();
        let f = |c: &[f64], k: f64| c.iter().map(|v| v * k).collect::<Vec<f64>>();
        return Ok((
            t,
            f(&raw.x, run.units.force),
            f(&raw.y, run.units.force),
            f(&raw.n, run.units.moment),
            raw.lines,
        ));
    }
    if matches!(run.format, RecordFormat::StarCcm | RecordFormat::Cfx) {
        return read_columns(&cfd_as_csv(run)?);
    }
    let df = match run.format {
        RecordFormat::StarCcm | RecordFormat::Cfx => unreachable!("read as CSV"),
        RecordFormat::Csv => {
            let parse = |e: PolarsError| IngestError::RecordParse {
                path: run.file.clone(),
                run: run.id.clone(),
                format: "CSV",
                message: e.to_string(),
            };
            if let Err(source) = open_file(&run.file) {
                return Err(IngestError::RecordIo {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    source,
                });
            }
            let headers =
                first_line_headers(&run.file).map_err(|source| IngestError::RecordIo {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    source,
                })?;
            if let Some((h, i, j)) = duplicate_header(&headers) {
                return Err(IngestError::RecordParse {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    format: "CSV",
                    message: format!("the header names column `{h}` twice (columns {i} and {j}), so which one is meant cannot be told; fix: rename one of them"),
                });
            }
            // The mapped columns are read as numbers straight away (no schema inference
            // over the file). A cell that is not a number makes polars fail; the file is
            // then read again with those columns as text, so that the bad cell can be
            // named by line and column.
            let read = |dtype: DataType| {
                let cols = [
                    &run.columns.time,
                    &run.columns.x,
                    &run.columns.y,
                    &run.columns.n,
                ];
                let schema: Schema = cols
                    .iter()
                    .map(|c| Field::new(c.as_str().into(), dtype.clone()))
                    .collect();
                CsvReadOptions::default()
                    .with_has_header(true)
                    .with_schema_overwrite(Some(Arc::new(schema)))
                    .try_into_reader_with_file_path(Some(run.file.clone()))
                    .and_then(|r| r.finish())
            };
            match read(DataType::Float64) {
                Ok(df) => df,
                Err(_) => read(DataType::String).map_err(parse)?,
            }
        }
        RecordFormat::OpenFoam => unreachable!("handled above"),
        RecordFormat::Parquet => {
            let f = open_file(&run.file).map_err(|source| IngestError::RecordIo {
                path: run.file.clone(),
                run: run.id.clone(),
                source,
            })?;
            ParquetReader::new(f)
                .finish()
                .map_err(|e| IngestError::RecordParse {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    format: "Parquet",
                    message: e.to_string(),
                })?
        }
    };
    let line_offset = if run.format == RecordFormat::Csv {
        2
    } else {
        1
    };
    let col = |name: &str, role: &str, unit: &str, scale: f64| -> Result<Vec<f64>, IngestError> {
        let c = df.column(name).map_err(|_| IngestError::MissingColumn {
            path: run.file.clone(),
            run: run.id.clone(),
            column: name.into(),
            role: role.into(),
            available: df
                .get_column_names()
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        numeric(c, run, name, unit, line_offset, scale)
    };
    let time = col(&run.columns.time, "time", "s", run.units.time)?;
    let x = col(&run.columns.x, "X", "N", run.units.force)?;
    let y = col(&run.columns.y, "Y", "N", run.units.force)?;
    let n = col(&run.columns.n, "N", "N·m", run.units.moment)?;
    let lines = (0..time.len()).map(|i| i + line_offset).collect();
    Ok((time, x, y, n, lines))
}

/// A STAR-CCM+ or CFX run as a CSV run: the mapped names resolved to the file's
/// headers, the units taken from them.
fn cfd_as_csv(run: &RunSpec) -> Result<RunSpec, IngestError> {
    let format = if run.format == RecordFormat::StarCcm {
        "STAR-CCM+"
    } else {
        "CFX"
    };
    let parse = |message: String| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format,
        message,
    };
    let text = {
        use std::io::{BufRead, BufReader};
        let f = open_file(&run.file).map_err(|source| IngestError::RecordIo {
            path: run.file.clone(),
            run: run.id.clone(),
            source,
        })?;
        let mut line = String::new();
        BufReader::new(f)
            .read_line(&mut line)
            .map_err(|e| parse(e.to_string()))?;
        line
    };
    let headers = split_header(&text);
    let available = headers
        .iter()
        .map(|h| format!("`{h}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let time_default = if run.format == RecordFormat::StarCcm {
        "Physical Time"
    } else {
        "Time"
    };
    let mut out = run.clone();
    out.format = RecordFormat::Csv;
    let roles: [(&str, &str, &str, usize); 4] = [
        ("time", &run.columns.time, "time", 0),
        ("X", &run.columns.x, "force", 1),
        ("Y", &run.columns.y, "force", 1),
        ("N", &run.columns.n, "moment", 2),
    ];
    let mut scales = [run.units.time, run.units.force, run.units.moment];
    let mut from_header: [Option<(String, f64)>; 3] = [None, None, None];
    for (role, wanted, kind, k) in roles {
        let wanted = if role == "time" && wanted == "time" {
            time_default
        } else {
            wanted
        };
        let h = resolve_header(wanted, &headers).ok_or_else(|| IngestError::MissingColumn {
            path: run.file.clone(),
            run: run.id.clone(),
            column: wanted.into(),
            role: role.into(),
            available: available.clone(),
        })?;
        if let Some(u) = header_unit(&h) {
            let f = unit_factor(kind, &u).ok_or_else(|| {
                parse(format!("the unit `{u}` of `{h}` is not known; fix: give `units.{kind}` in the manifest"))
            })?;
            if run.units.given[k] && (f - scales[k]).abs() > 1e-12 * f {
                return Err(parse(format!(
                    "`{h}` is in {u} but the manifest's units.{kind} says otherwise; fix: remove units.{kind} (the header's unit is used)"
                )));
            }
            if let Some((other, g)) = &from_header[k] {
                if (f - g).abs() > 1e-12 * f {
                    return Err(parse(format!(
                        "`{other}` and `{h}` are in different units; fix: export both forces in one unit"
                    )));
                }
            }
            from_header[k] = Some((h.clone(), f));
            scales[k] = f;
        }
        match role {
            "time" => out.columns.time = h,
            "X" => out.columns.x = h,
            "Y" => out.columns.y = h,
            _ => out.columns.n = h,
        }
    }
    out.units.time = scales[0];
    out.units.force = scales[1];
    out.units.moment = scales[2];
    Ok(out)
}

/// Reads one run's record and returns it in ship axes and SI units.
pub fn read_record(run: &RunSpec) -> Result<Record, IngestError> {
    let (time, x, y, n, lines) = read_columns(run)?;
    for (v, column, unit, limit) in [
        (&time, &run.columns.time, "s", MAX_ABS_TIME),
        (&x, &run.columns.x, "N", MAX_ABS_FORCE),
        (&y, &run.columns.y, "N", MAX_ABS_FORCE),
        (&n, &run.columns.n, "N·m", MAX_ABS_FORCE),
    ] {
        if let Some(i) = v.iter().position(|x| x.abs() > limit) {
            return Err(IngestError::OutOfRange {
                path: run.file.clone(),
                run: run.id.clone(),
                line: lines.get(i).copied().unwrap_or(0),
                column: column.clone(),
                value: crate::text::num(v[i]),
                unit: unit.into(),
                limit: crate::text::num(limit),
            });
        }
    }
    // CFD restarts write again from an earlier time: in OpenFOAM output a time that
    // goes back starts the restarted part, whose samples replace the earlier ones.
    // Elsewhere time must not decrease; a repeated stamp keeps the later sample.
    let restarts_allowed = run.format == RecordFormat::OpenFoam;
    let mut keep = vec![true; 0];
    let mut repeated = 0usize;
    if let Some(i) = (1..time.len()).find(|&i| time[i] <= time[i - 1]) {
        // Slow path, from the first sample that does not advance.
        keep = vec![true; time.len()];
        let mut kept: Vec<usize> = (0..i).collect();
        for j in i..time.len() {
            let prev = time[*kept.last().expect("sample 0 is kept")];
            if time[j] < prev && !restarts_allowed {
                return Err(IngestError::TimeNotIncreasing {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    line: lines[j],
                    column: run.columns.time.clone(),
                    value: time[j],
                    previous: prev,
                });
            }
            while kept.last().is_some_and(|&k| time[k] >= time[j]) {
                keep[kept.pop().expect("non-empty")] = false;
                repeated += 1;
            }
            kept.push(j);
        }
    }
    let select = |v: Vec<f64>| -> Vec<f64> {
        if keep.is_empty() {
            v
        } else {
            v.into_iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| x)
                .collect()
        }
    };
    let (time, mut x, mut y, mut n) = (select(time), select(x), select(y), select(n));
    if run.frame == Frame::Solver {
        for i in 0..time.len() {
            (x[i], y[i], n[i]) = run.motion.solver_to_ship(time[i], x[i], y[i], n[i]);
        }
    }
    let mut rec = Record {
        time,
        x,
        y,
        n,
        warnings: Vec::new(),
    };
    if repeated > 0 {
        rec.warnings.push(format!(
            "{}: {repeated} sample(s) superseded by later ones with the same or a later-written earlier time (a restart): the later samples were kept",
            run.file.display()
        ));
    }
    Ok(rec)
}

fn numeric(
    c: &Column,
    run: &RunSpec,
    name: &str,
    unit: &str,
    line_offset: usize,
    scale: f64,
) -> Result<Vec<f64>, IngestError> {
    let bad = |i: usize, value: String| IngestError::BadCell {
        path: run.file.clone(),
        run: run.id.clone(),
        line: i + line_offset,
        column: name.into(),
        value,
        unit: unit.into(),
    };
    if c.dtype().is_primitive_numeric() {
        let c = c
            .cast(&DataType::Float64)
            .map_err(|e| bad(0, e.to_string()))?;
        let ca = c.f64().map_err(|e| bad(0, e.to_string()))?;
        if ca.null_count() == 0 {
            // No nulls: scale chunk by chunk, then look for a non-finite value.
            let mut out = Vec::with_capacity(ca.len());
            for a in ca.downcast_iter() {
                out.extend(a.values().iter().map(|x| x * scale));
            }
            return match out.iter().position(|x| !x.is_finite()) {
                None => Ok(out),
                Some(i) => Err(bad(i, (out[i] / scale).to_string())),
            };
        }
        let mut out = Vec::with_capacity(ca.len());
        for (i, v) in ca.iter().enumerate() {
            match v {
                Some(x) if x.is_finite() => out.push(x * scale),
                Some(x) => return Err(bad(i, x.to_string())),
                None => return Err(bad(i, String::new())),
            }
        }
        Ok(out)
    } else if let Ok(ca) = c.str() {
        let mut out = Vec::with_capacity(ca.len());
        for (i, v) in ca.iter().enumerate() {
            let s = v.unwrap_or("");
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x * scale),
                _ => return Err(bad(i, s.to_string())),
            }
        }
        Ok(out)
    } else {
        Err(bad(0, format!("(column of type {})", c.dtype())))
    }
}

/// Numeric columns of a CSV table (thruster data, network training data).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File.
    pub path: PathBuf,
    /// The columns read, in the order asked.
    pub names: Vec<String>,
    /// One vector per column.
    pub columns: Vec<Vec<f64>>,
    /// Every column of the file (for messages and predictions).
    pub available: Vec<String>,
}

impl Table {
    /// Rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row i of the columns read.
    pub fn row(&self, i: usize) -> Vec<f64> {
        self.columns.iter().map(|c| c[i]).collect()
    }
}

/// Reads the named columns of a CSV file as finite numbers (polars, no inference over
/// the other columns). Errors name the file, the line and column of a bad cell, or the
/// columns the file has.
pub fn read_table(path: &Path, names: &[String]) -> Result<Table, IngestError> {
    let table_err = |line: Option<usize>,
                     column: Option<&str>,
                     value: Option<String>,
                     problem: String,
                     fix: &str| IngestError::Table {
        path: path.into(),
        line,
        column: column.map(String::from),
        value,
        problem,
        fix: fix.into(),
    };
    if let Err(e) = open_file(path) {
        return Err(table_err(
            None,
            None,
            None,
            format!("cannot read: {}", crate::strict::io_text(&e)),
            "check the path",
        ));
    }
    if let Ok(headers) = first_line_headers(path) {
        if let Some((h, i, j)) = duplicate_header(&headers) {
            return Err(table_err(
                Some(1),
                Some(&h),
                None,
                format!("the header names this column twice (columns {i} and {j})"),
                "rename one of them",
            ));
        }
    }
    let read = |dtype: Option<DataType>| {
        let mut o = CsvReadOptions::default().with_has_header(true);
        if let Some(dtype) = dtype {
            let schema: Schema = names
                .iter()
                .map(|c| Field::new(c.as_str().into(), dtype.clone()))
                .collect();
            o = o.with_schema_overwrite(Some(Arc::new(schema)));
        }
        o.try_into_reader_with_file_path(Some(path.into()))
            .and_then(|r| r.finish())
    };
    let df = match read(Some(DataType::Float64)) {
        Ok(df) => df,
        Err(_) => read(Some(DataType::String)).map_err(|e| {
            table_err(
                None,
                None,
                None,
                format!("not a readable CSV file: {e}"),
                "write a header line, then comma-separated rows",
            )
        })?,
    };
    let available: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    let mut columns = Vec::with_capacity(names.len());
    for name in names {
        let c = df.column(name).map_err(|_| {
            table_err(
                None,
                Some(name),
                None,
                format!(
                    "no such column; the file has {}",
                    available
                        .iter()
                        .map(|a| format!("`{a}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                "name one of those",
            )
        })?;
        let bad = |i: usize, v: String| {
            table_err(
                Some(i + 2),
                Some(name),
                Some(v),
                "not a finite number".into(),
                "repair or remove that row",
            )
        };
        let c = c
            .cast(&DataType::String)
            .map_err(|e| bad(0, e.to_string()))?;
        let ca = c.str().map_err(|e| bad(0, e.to_string()))?;
        let mut out = Vec::with_capacity(ca.len());
        for (i, v) in ca.iter().enumerate() {
            let s = v.unwrap_or("");
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x),
                _ => return Err(bad(i, s.to_string())),
            }
        }
        columns.push(out);
    }
    if columns.first().is_some_and(|c| c.is_empty()) {
        return Err(table_err(
            None,
            None,
            None,
            "no data rows".into(),
            "add rows below the header",
        ));
    }
    Ok(Table {
        path: path.into(),
        names: names.to_vec(),
        columns,
        available,
    })
}

/// One column of an inspected file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ColumnInfo {
    /// Name as pmm reads it (what `columns` in the manifest may give).
    pub name: String,
    /// Unit stated in the header (STAR-CCM+, CFX), if any.
    pub unit: Option<String>,
    /// Smallest value (None for a column that is not all numbers).
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

/// What pmm reads from a record file, before a manifest is written (`pmm inspect`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Inspection {
    /// File.
    pub path: PathBuf,
    /// Detected format.
    pub format: &'static str,
    /// The columns.
    pub columns: Vec<ColumnInfo>,
    /// The column taken as time.
    pub time_column: String,
    /// Samples.
    pub samples: usize,
    /// First and last time \[file units\].
    pub span: (f64, f64),
    /// Smallest, largest and mean step \[file units\].
    pub step: (f64, f64, f64),
    /// Whether time increases strictly.
    pub increasing: bool,
}

impl Inspection {
    /// Whole periods of 2π/ω the record holds (ω in rad per file time unit).
    pub fn periods(&self, omega: f64) -> f64 {
        (self.span.1 - self.span.0) * omega / std::f64::consts::TAU
    }
}

/// Reads a record file as pmm would and describes it: format, columns and header units,
/// sampling, duration. `time` names the time column (default: a column called time, t,
/// `Physical Time…` or `Time…`, else the first).
pub fn inspect(path: &Path, time: Option<&str>) -> Result<Inspection, IngestError> {
    let table_err = |problem: String, fix: &str| IngestError::Table {
        path: path.into(),
        line: None,
        column: None,
        value: None,
        problem,
        fix: fix.into(),
    };
    let is_dir = path.is_dir();
    let file = if is_dir {
        ["force.dat", "forces.dat"]
            .iter()
            .map(|n| path.join(n))
            .find(|p| p.is_file())
            .ok_or_else(|| {
                table_err(
                    "a folder without force.dat or forces.dat".into(),
                    "give a record file",
                )
            })?
    } else {
        path.to_path_buf()
    };
    let format = detect_format(&file).map_err(|w| {
        table_err(
            format!("the format cannot be told: {w}"),
            "give a CSV, Parquet, OpenFOAM, STAR-CCM+ or CFX file",
        )
    })?;
    let (names, values): (Vec<String>, Vec<Option<Vec<f64>>>) = match format {
        RecordFormat::OpenFoam => {
            let raw = crate::openfoam::read(&file, None).map_err(|e| {
                table_err(
                    format!("line {}: {}", e.line, e.message),
                    "check the OpenFOAM forces output",
                )
            })?;
            (
                vec!["time".into(), "Fx".into(), "Fy".into(), "Mz".into()],
                vec![Some(raw.time), Some(raw.x), Some(raw.y), Some(raw.n)],
            )
        }
        RecordFormat::Parquet => {
            let f = open_file(&file)
                .map_err(|e| table_err(format!("cannot read: {e}"), "check the path"))?;
            let df = ParquetReader::new(f)
                .finish()
                .map_err(|e| table_err(e.to_string(), "give a Parquet file"))?;
            let names: Vec<String> = df
                .get_column_names()
                .iter()
                .map(|n| n.to_string())
                .collect();
            let values = df
                .columns()
                .iter()
                .map(|c| {
                    c.cast(&DataType::Float64).ok().and_then(|c| {
                        c.f64()
                            .ok()
                            .and_then(|ca| ca.iter().collect::<Option<Vec<f64>>>())
                    })
                })
                .collect();
            (names, values)
        }
        _ => {
            let first = crate::strict::read_text(&file)
                .map_err(|e| table_err(format!("cannot read: {e}"), "check the path"))?;
            let names = split_header(first.lines().next().unwrap_or(""));
            let values = names
                .iter()
                .map(|n| {
                    read_table(&file, std::slice::from_ref(n))
                        .ok()
                        .map(|mut t| t.columns.remove(0))
                })
                .collect();
            (names, values)
        }
    };
    let is_time = |n: &str| {
        let b = strip_unit(n).to_ascii_lowercase();
        b == "time" || b == "t" || b.starts_with("physical time") || b.starts_with("time")
    };
    let ti = match time {
        Some(t) => names
            .iter()
            .position(|n| n == t || header_aliases(n).iter().any(|a| a == t))
            .ok_or_else(|| {
                table_err(
                    format!("no column `{t}`; the file has {}", names.join(", ")),
                    "name one of those with --time",
                )
            })?,
        None => names.iter().position(|n| is_time(n)).unwrap_or(0),
    };
    let t = values[ti].clone().ok_or_else(|| {
        table_err(
            format!("the time column `{}` is not all numbers", names[ti]),
            "name the time column with --time",
        )
    })?;
    if t.len() < 2 {
        return Err(table_err(
            "fewer than two samples".into(),
            "give a longer record",
        ));
    }
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = steps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| {
            (a.min(d), b.max(d))
        });
    let columns = names
        .iter()
        .zip(&values)
        .map(|(n, v)| {
            let (min, max) = v.as_ref().map_or((None, None), |v| {
                let (a, b) = v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                (Some(a), Some(b))
            });
            ColumnInfo {
                name: n.clone(),
                unit: header_unit(n),
                min,
                max,
            }
        })
        .collect();
    Ok(Inspection {
        path: path.into(),
        format: format.name(),
        columns,
        time_column: names[ti].clone(),
        samples: t.len(),
        span: (t[0], t[t.len() - 1]),
        step: (lo, hi, (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64),
        increasing: lo > 0.0,
    })
}
