//! Static captive tests (spec §2 "Static tests"): drift, rudder, drift-and-rudder and
//! circular-motion runs, each one steady state, read from one run table named by the
//! manifest's `static_table`.
//!
//! ```json
//! "static_table": {
//!   "file": "hmri-static-captive.csv",
//!   "config": "appended",
//!   "columns": {"run": "Run No.", "beta": "beta(deg)", "delta": "delta(deg)", "r": "r",
//!               "speed": "Speed(m/s)", "rps": "rps", "X": "X'", "Y": "Y'", "N": "N'",
//!               "test": "test type"},
//!   "angles": "deg", "forces": "prime",
//!   "signs": {"beta": 1, "delta": 1, "X": 1, "Y": 1, "N": 1},
//!   "terms": {"Y": ["Y0", "Yv", "Yvvv", "Yd"]}
//! }
//! ```
//!
//! pmm's conventions, which `signs` maps the table's onto: v = −U sin β (so β > 0 is
//! the flow from port, v < 0), δ > 0 is rudder to port (it turns the ship to port), X, Y,
//! N in ship axes (x forward, y starboard, z down). `forces`: `prime` — forces /
//! (½ρU²L²) and moment / (½ρU²L³) with U the run's carriage speed; `si` — N and N·m.
//! `r` is r′ = rL/U with `prime` forces, rad/s with `si`. `angles`: `deg` (default) or
//! `rad`. A run listed twice with the same values (under two test types, say) is one
//! run, with a note; the same id with other values is an error. `terms` optionally
//! chooses the regression's terms per force (default: see
//! `crate::identify::static_terms`).
//!
//! A row may instead name a time record in a `file` column: with `"records": {"time":
//! ..., "X": ..., "Y": ..., "N": ..., "window_s": [t0, t1]}` its forces are the record's
//! means over the steady window (default: its second half), with standard errors from
//! batch means ([`steady_mean`]); a record that drifts is noted.

use crate::core::terms::{Force, Term};
use crate::ingest::context::{numeric_column, RunCtx};
use crate::ingest::error::IngestError;
use crate::ingest::limits::MAX_SPEED;
use crate::ingest::table::TextTable;
use serde_json::{Map, Value};
use std::path::Path;

/// The kind of a static run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StaticKind {
    /// Steady drift β.
    Drift,
    /// Rudder angle δ.
    Rudder,
    /// Drift and rudder.
    DriftRudder,
    /// Steady turn r (β, δ optional).
    Circular,
}

impl StaticKind {
    /// The manifest's word.
    pub fn name(self) -> &'static str {
        match self {
            StaticKind::Drift => "drift",
            StaticKind::Rudder => "rudder",
            StaticKind::DriftRudder => "drift-rudder",
            StaticKind::Circular => "circular",
        }
    }

    /// From the manifest's word or the HMRI table's (`drift angle`, `rudder angle`,
    /// `drift + rudder angle`).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "drift" | "drift angle" => Some(StaticKind::Drift),
            "rudder" | "rudder angle" => Some(StaticKind::Rudder),
            "drift-rudder" | "drift + rudder angle" | "drift and rudder angle" => {
                Some(StaticKind::DriftRudder)
            }
            "circular" | "circular motion" => Some(StaticKind::Circular),
            _ => None,
        }
    }

    /// The kind a run's values show.
    fn of(beta: f64, delta: f64, r: f64) -> Self {
        match (beta != 0.0, delta != 0.0, r != 0.0) {
            (_, _, true) => StaticKind::Circular,
            (true, true, _) => StaticKind::DriftRudder,
            (false, true, _) => StaticKind::Rudder,
            _ => StaticKind::Drift,
        }
    }
}

/// One static run, in pmm's conventions.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticRun {
    /// Run id.
    pub id: String,
    /// Configuration.
    pub config: String,
    /// Kind (as the table says, else as its values show).
    pub kind: StaticKind,
    /// Drift angle β \[rad\] (v = −U sin β).
    pub beta: f64,
    /// Rudder angle δ \[rad\], + to port.
    pub delta: f64,
    /// Yaw rate r \[rad/s\].
    pub r: f64,
    /// Carriage speed U \[m/s\].
    pub speed: f64,
    /// Propeller rate \[rev/s\], where the table gives it.
    pub rps: Option<f64>,
    /// X, Y, N \[N, N, N·m\].
    pub forces: [f64; 3],
    /// Their standard errors where they are a time record's mean (batch means over the
    /// steady window) \[N, N, N·m\].
    pub se: Option<[f64; 3]>,
    /// The rudder's own forces X_R0, Y_R0 \[N\] (ship axes, `signs` of X and Y), where the
    /// table gives them (a rudder dynamometer).
    pub rudder_forces: Option<[f64; 2]>,
    /// The propeller's thrust \[N\] (positive ahead), where the table gives it.
    pub thrust: Option<f64>,
    /// Its line in the table (header = 1).
    pub line: usize,
}

/// What the manifest's `static_table` asks for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StaticOptions {
    /// The regression's terms per force (X, Y, N), where the manifest chooses them.
    pub terms: [Option<Vec<Term>>; 3],
    /// Notes for people (runs listed twice).
    pub notes: Vec<String>,
    /// What an MMG identification needs beside the table (`static_table.mmg`).
    pub mmg: Option<crate::ingest::static_mmg::MmgTests>,
}

const KEYS: &[&str] = &[
    "file", "config", "columns", "angles", "forces", "signs", "terms", "records", "mmg",
];
const RECORD_KEYS: &[&str] = &["time", "X", "Y", "N", "window_s"];
const SIGN_KEYS: &[&str] = &["beta", "delta", "X", "Y", "N"];

/// Parses `static_table` and reads its runs. `lpp` and `rho` are the tested body's.
pub(super) fn parse_static_table(
    top: &mut RunCtx,
    v: &Value,
    dir: &Path,
    outside_allowed: bool,
    (lpp, rho): (f64, f64),
) -> Option<(Vec<StaticRun>, StaticOptions)> {
    let obj = top.object(
        "static_table",
        v,
        KEYS,
        "see the README, \"Static captive tests\"",
    )?;
    let Some(file) = obj.get("file") else {
        // Without a table, `static_table` carries the options of the static runs of
        // `runs` (their terms) only.
        if obj.keys().any(|k| k != "terms") {
            top.err(
                "static_table.file",
                None,
                "missing",
                "name the run table (CSV), or give only `terms` for the static runs of `runs`",
            );
            return None;
        }
        let terms = parse_terms(top, obj.get("terms"));
        return Some((
            Vec::new(),
            StaticOptions {
                terms,
                notes: Vec::new(),
                mmg: None,
            },
        ));
    };
    let path =
        crate::ingest::context::resolve(top, "static_table.file", file, dir, outside_allowed)?;
    let config = top
        .string(obj, "config")
        .unwrap_or_else(|| "default".into());
    let words = |top: &mut RunCtx, key: &str, allowed: &[&str], default: &str| -> Option<String> {
        let s = top.string(obj, key).unwrap_or_else(|| default.into());
        if allowed.contains(&s.as_str()) {
            Some(s)
        } else {
            top.err(
                &format!("static_table.{key}"),
                obj.get(key),
                "unknown value",
                &format!("write {}", allowed.join(" or ")),
            );
            None
        }
    };
    let angles = words(top, "angles", &["deg", "rad"], "deg")?;
    let forces = words(top, "forces", &["prime", "si"], "prime")?;
    let columns = obj.get("columns").and_then(Value::as_object);
    let Some(columns) = columns else {
        top.err(
            "static_table.columns",
            obj.get("columns"),
            "missing or not an object",
            "map run, beta, delta, speed, X, Y, N (and r, rps, test) to the table's column names",
        );
        return None;
    };
    let keys: Vec<&str> = COLUMNS.iter().map(|(k, _)| *k).collect();
    top.unknown_keys(columns, &keys, "static_table.columns.");
    let records = parse_records(top, obj.get("records"), dir, outside_allowed);
    let signs = parse_signs(top, obj.get("signs"))?;
    let terms = parse_terms(top, obj.get("terms"));
    let mmg = obj
        .get("mmg")
        .and_then(|m| crate::ingest::static_mmg::parse_mmg_tests(top, m, dir, outside_allowed));
    if !top.errors.is_empty() {
        return None;
    }
    let table = top.text_table(&path)?;
    let spec = TableSpec {
        columns,
        records,
        config,
        deg: angles == "deg",
        prime: forces == "prime",
        signs,
        lpp,
        rho,
    };
    let (runs, notes) = spec.runs(top, &table)?;
    Some((runs, StaticOptions { terms, notes, mmg }))
}

/// `records`: the columns of the time records that rows name in their `file` column,
/// and the steady window (default: the record's second half).
fn parse_records(
    top: &mut RunCtx,
    v: Option<&Value>,
    dir: &Path,
    outside_allowed: bool,
) -> Option<RecordSpec> {
    let obj = top.object(
        "static_table.records",
        v?,
        RECORD_KEYS,
        "write {\"time\": \"t\", \"X\": \"Fx\", \"Y\": \"Fy\", \"N\": \"Mz\"}",
    )?;
    let names = record_names(top, Some(obj), "static_table.records.");
    let window = parse_window(top, obj.get("window_s"), "static_table.records.window_s");
    Some(RecordSpec {
        names,
        window,
        dir: dir.to_path_buf(),
        outside_allowed,
    })
}

/// Mean and standard error of `y` over the samples of `t` in the window, by batch
/// means (ten batches, so that correlated samples within a batch count once), and how
/// unsteady it is: the spread of the quarters' means over their own standard error,
/// that from the scatter of five batches within each quarter (a slow drift, which the
/// quarters show, hardly enters it).
pub fn steady_mean(t: &[f64], y: &[f64], window: [f64; 2]) -> Option<(f64, f64, f64)> {
    let w: Vec<f64> = t
        .iter()
        .zip(y)
        .filter(|(ti, _)| **ti >= window[0] && **ti <= window[1])
        .map(|(_, yi)| *yi)
        .collect();
    if w.len() < 40 {
        return None;
    }
    let n = w.len() as f64;
    let mean = w.iter().sum::<f64>() / n;
    let means = |parts: usize| -> Vec<f64> {
        (0..parts)
            .map(|b| {
                let (lo, hi) = (b * w.len() / parts, (b + 1) * w.len() / parts);
                w[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
            })
            .collect()
    };
    let batches = means(10);
    let sd = (batches.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 9.0).sqrt();
    let fine = means(20);
    let quarters: Vec<f64> = fine
        .chunks(5)
        .map(|c| c.iter().sum::<f64>() / 5.0)
        .collect();
    let within = fine
        .chunks(5)
        .zip(&quarters)
        .map(|(c, q)| c.iter().map(|m| (m - q).powi(2)).sum::<f64>())
        .sum::<f64>()
        / 16.0;
    let se_quarter = (within / 5.0).sqrt().max(f64::MIN_POSITIVE);
    let spread = quarters.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - quarters.iter().cloned().fold(f64::INFINITY, f64::min);
    Some((mean, sd / 10f64.sqrt(), spread / se_quarter))
}

fn parse_signs(top: &mut RunCtx, v: Option<&Value>) -> Option<[f64; 5]> {
    let mut out = [1.0; 5];
    let Some(v) = v else { return Some(out) };
    let obj = top.object(
        "static_table.signs",
        v,
        SIGN_KEYS,
        "write e.g. {\"beta\": -1}",
    )?;
    for (i, k) in SIGN_KEYS.iter().enumerate() {
        if let Some(x) = obj.get(*k) {
            match x.as_f64() {
                Some(s) if s == 1.0 || s == -1.0 => out[i] = s,
                _ => top.err(
                    &format!("static_table.signs.{k}"),
                    Some(x),
                    "not 1 or -1",
                    "write -1 where the table's sign is the opposite of pmm's",
                ),
            }
        }
    }
    Some(out)
}

fn parse_terms(top: &mut RunCtx, v: Option<&Value>) -> [Option<Vec<Term>>; 3] {
    let mut out: [Option<Vec<Term>>; 3] = [None, None, None];
    let Some(v) = v else { return out };
    let Some(obj) = top.object(
        "static_table.terms",
        v,
        &["X", "Y", "N"],
        "write {\"Y\": [\"Y0\", \"Yv\", ...]}",
    ) else {
        return out;
    };
    for f in Force::ALL {
        let key = ["X", "Y", "N"][f.index()];
        let Some(list) = obj.get(key) else { continue };
        let mut terms = Vec::new();
        for name in list.as_array().into_iter().flatten() {
            match name.as_str().map(str::parse::<Term>) {
                Some(Ok(t)) if t.force() == f => terms.push(t),
                _ => top.err(
                    &format!("static_table.terms.{key}"),
                    Some(name),
                    &format!("not a {key} derivative name of spec §1"),
                    "write names such as Y0, Yv, Yvvv, Yd",
                ),
            }
        }
        out[f.index()] = Some(terms);
    }
    out
}

/// Where a row's forces are a time record's mean: the record's columns and window.
#[derive(Debug, Clone)]
struct RecordSpec {
    names: [String; 4],
    window: Option<[f64; 2]>,
    dir: std::path::PathBuf,
    outside_allowed: bool,
}

struct TableSpec<'a> {
    columns: &'a Map<String, Value>,
    records: Option<RecordSpec>,
    config: String,
    deg: bool,
    prime: bool,
    /// β, δ, X, Y, N.
    signs: [f64; 5],
    lpp: f64,
    rho: f64,
}

/// A table error at a cell.
/// A row without a record file in a table that maps no X, Y, N columns.
fn no_forces(t: &TextTable, line: usize) -> IngestError {
    IngestError::Table {
        path: t.path.clone(),
        line: Some(line),
        column: None,
        value: None,
        problem: "the row names no record file and the table maps no X, Y, N columns".into(),
        fix: "give the row's record in the `file` column, or map X, Y, N".into(),
    }
}

fn cell_err(
    t: &TextTable,
    line: usize,
    col: usize,
    value: &str,
    problem: String,
    fix: &str,
) -> IngestError {
    IngestError::Table {
        path: t.path.clone(),
        line: Some(line),
        column: Some(t.names[col].clone()),
        value: Some(value.to_string()),
        problem,
        fix: fix.into(),
    }
}

/// The row's test type: the table's word, else what its values show.
fn kind_of(
    top: &mut RunCtx,
    t: &TextTable,
    (line, col): (usize, Option<usize>),
    word: Option<&str>,
    (beta, delta, r): (f64, f64, f64),
) -> Option<StaticKind> {
    let Some(w) = word else {
        return Some(StaticKind::of(beta, delta, r));
    };
    let k = StaticKind::parse(w);
    if k.is_none() {
        top.errors.push(cell_err(
            t,
            line,
            col.expect("a word comes from a column"),
            w,
            "not a static test type".into(),
            "write drift, rudder, drift-rudder or circular",
        ));
    }
    k
}

/// The manifest's column keys in the order of [`TableSpec::row`]'s indices, and
/// whether each is required.
const COLUMNS: [(&str, bool); 14] = [
    ("run", true),
    ("beta", true),
    ("delta", true),
    ("r", false),
    ("speed", true),
    ("rps", false),
    ("X", true),
    ("Y", true),
    ("N", true),
    ("test", false),
    ("file", false),
    ("RX", false),
    ("RY", false),
    ("T", false),
];

impl TableSpec<'_> {
    /// The table's column of each of [`COLUMNS`] (None: not mapped).
    fn column_indices(&self, top: &mut RunCtx, t: &TextTable) -> Option<Vec<Option<usize>>> {
        let mut out = Vec::new();
        for (key, required) in COLUMNS {
            // With time records, a row's forces may come from its record instead.
            let required = required && !(self.records.is_some() && ["X", "Y", "N"].contains(&key));
            out.push(match self.columns.get(key) {
                None if required => {
                    top.err(
                        &format!("static_table.columns.{key}"),
                        None,
                        "missing",
                        "name the table's column",
                    );
                    None
                }
                None => Some(None),
                Some(v) => match v
                    .as_str()
                    .and_then(|n| t.names.iter().position(|x| x.trim() == n.trim()))
                {
                    Some(i) => Some(Some(i)),
                    None => {
                        top.errors.push(IngestError::Table {
                            path: t.path.clone(),
                            line: Some(1),
                            column: v.as_str().map(String::from),
                            value: None,
                            problem: format!("no such column (static_table.columns.{key})"),
                            fix: format!("the table has {}", t.names_text()),
                        });
                        None
                    }
                },
            });
        }
        out.into_iter().collect()
    }

    /// Row `row` as a run in pmm's conventions (None, with the errors in `top`, when a
    /// cell cannot be used).
    fn row(
        &self,
        top: &mut RunCtx,
        t: &TextTable,
        idx: &[Option<usize>],
        row: usize,
        notes: &mut Vec<String>,
    ) -> Option<StaticRun> {
        let line = row + 2;
        let cell = |i: usize| t.columns[i][row].as_deref().map(str::trim).unwrap_or("");
        let mut num = |k: usize, name: &str| -> Option<f64> {
            let i = idx[k]?;
            match cell(i).parse::<f64>() {
                Ok(x) if x.is_finite() => Some(x),
                _ => {
                    top.errors.push(cell_err(
                        t,
                        line,
                        i,
                        cell(i),
                        format!("{name} is not a finite number"),
                        "repair the cell",
                    ));
                    None
                }
            }
        };
        let id = cell(idx[0].expect("required")).to_string();
        let (b, d, u) = (num(1, "β"), num(2, "δ"), num(4, "the speed"));
        let file = idx[10]
            .map(cell)
            .filter(|f| !f.is_empty())
            .map(String::from);
        let from_table = file.is_none() || self.records.is_none();
        let (x, y, n) = if from_table {
            (num(6, "X"), num(7, "Y"), num(8, "N"))
        } else {
            (Some(0.0), Some(0.0), Some(0.0))
        };
        if from_table && (idx[6].is_none() || idx[7].is_none() || idx[8].is_none()) {
            top.errors.push(no_forces(t, line));
            return None;
        }
        let r_in = idx[3].map_or(Some(0.0), |_| num(3, "r"));
        let rps = idx[5].and_then(|_| num(5, "rps"));
        let mut optional = |k: usize, name: &str| idx[k].map(|_| num(k, name));
        let (rx, ry, thrust) = (
            optional(11, "the rudder's X"),
            optional(12, "the rudder's Y"),
            optional(13, "the thrust"),
        );
        let (b, d, u, x, y, n, r_in) = (b?, d?, u?, x?, y?, n?, r_in?);
        if !(u > 0.0 && u <= MAX_SPEED) {
            let i = idx[4].expect("required");
            let problem = format!("a carriage speed must be positive and at most {MAX_SPEED} m/s");
            top.errors
                .push(cell_err(t, line, i, cell(i), problem, "repair the cell"));
            return None;
        }
        let ang = |a: f64| if self.deg { a.to_radians() } else { a };
        let (beta, delta) = (self.signs[0] * ang(b), self.signs[1] * ang(d));
        let q = 0.5 * self.rho * u * u * self.lpp * self.lpp;
        let scale = if self.prime {
            [q, q, q * self.lpp]
        } else {
            [1.0; 3]
        };
        let (raw, se) = match (&file, &self.records) {
            (Some(f), Some(spec)) => {
                let (m, se) = record_mean(top, spec, (f, "static_table.file"), &id, notes)?;
                (m, Some(se))
            }
            _ => ([x * scale[0], y * scale[1], n * scale[2]], None),
        };
        let forces = std::array::from_fn(|c| self.signs[2 + c] * raw[c]);
        let r = if self.prime {
            r_in * u / self.lpp
        } else {
            r_in
        };
        let word = idx[9].map(cell).filter(|w| !w.is_empty());
        let kind = kind_of(top, t, (line, idx[9]), word, (beta, delta, r))?;
        let (rudder_forces, thrust) = self.components(top, [rx, ry, thrust], scale)?;
        Some(StaticRun {
            id,
            config: self.config.clone(),
            kind,
            beta,
            delta,
            r,
            speed: u,
            rps,
            forces,
            se,
            rudder_forces,
            thrust,
            line,
        })
    }

    /// The rudder dynamometer's (RX, RY) and the thrust TX of a row, read (None: the
    /// cell was not a number, reported) and scaled as the totals (`scale`), with the
    /// totals' signs; RX without RY (or the other way round) is refused.
    #[allow(clippy::type_complexity)]
    fn components(
        &self,
        top: &mut RunCtx,
        [rx, ry, thrust]: [Option<Option<f64>>; 3],
        scale: [f64; 3],
    ) -> Option<(Option<[f64; 2]>, Option<f64>)> {
        let rudder_forces = match (rx, ry) {
            (Some(x), Some(y)) => {
                Some([self.signs[2] * x? * scale[0], self.signs[3] * y? * scale[1]])
            }
            (None, None) => None,
            _ => {
                top.err(
                    "static_table.columns",
                    None,
                    "maps only one of RX and RY",
                    "map both of the rudder dynamometer's columns, or neither",
                );
                return None;
            }
        };
        let thrust = match thrust {
            Some(x) => Some(x? * scale[0]),
            None => None,
        };
        Some((rudder_forces, thrust))
    }

    /// Every row as a run; rows listed twice with the same values are one run.
    fn runs(&self, top: &mut RunCtx, t: &TextTable) -> Option<(Vec<StaticRun>, Vec<String>)> {
        let idx = self.column_indices(top, t)?;
        let mut runs: Vec<StaticRun> = Vec::new();
        let mut notes = Vec::new();
        let mut twice: Vec<String> = Vec::new();
        for row in 0..t.rows() {
            let Some(run) = self.row(top, t, &idx, row, &mut notes) else {
                continue;
            };
            let same = |a: &StaticRun| {
                a.beta == run.beta
                    && a.delta == run.delta
                    && a.r == run.r
                    && a.speed == run.speed
                    && a.forces == run.forces
            };
            match runs.iter().find(|x| x.id == run.id) {
                Some(first) if same(first) => twice.push(format!(
                    "{} (lines {} and {})",
                    run.id, first.line, run.line
                )),
                Some(first) => top.errors.push(cell_err(
                    t,
                    run.line,
                    idx[0].expect("required"),
                    &run.id,
                    format!(
                        "run {} is also on line {} with other values",
                        run.id, first.line
                    ),
                    "give every run its own id",
                )),
                None => runs.push(run),
            }
        }
        if !twice.is_empty() {
            notes.push(format!(
                "{} runs are listed twice with the same values (under two test types): each is one run: {}",
                twice.len(),
                twice.join(", ")
            ));
        }
        if runs.is_empty() && top.errors.is_empty() {
            top.err(
                "static_table.file",
                None,
                "the table has no runs",
                "add rows below the header",
            );
        }
        top.errors.is_empty().then_some((runs, notes))
    }
}

/// The steady-window means of a run's time record (SI, ship axes) and their standard
/// errors; a record whose quarters' means spread beyond what its noise explains is
/// noted as not steady.
fn record_mean(
    top: &mut RunCtx,
    spec: &RecordSpec,
    (file, field): (&str, &str),
    id: &str,
    notes: &mut Vec<String>,
) -> Option<([f64; 3], [f64; 3])> {
    let key = format!("{field} (run {id})");
    let path = crate::ingest::context::resolve(
        top,
        &key,
        &Value::String(file.into()),
        &spec.dir,
        spec.outside_allowed,
    )?;
    let table = top.text_table(&path)?;
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for name in &spec.names {
        cols.push(numeric_column(
            top,
            &table,
            name,
            "static_table.records",
            "record",
        )?);
    }
    let t = &cols[0];
    if t.windows(2).any(|w| w[1] <= w[0]) || t.len() < 2 {
        top.err(
            &key,
            None,
            "the record's time does not increase",
            "give a record sorted in time",
        );
        return None;
    }
    let window = spec
        .window
        .unwrap_or([0.5 * (t[0] + t[t.len() - 1]), t[t.len() - 1]]);
    let mut mean = [0.0; 3];
    let mut se = [0.0; 3];
    for c in 0..3 {
        let Some((m, e, spread)) = steady_mean(t, &cols[c + 1], window) else {
            top.err(
                &key,
                None,
                &format!(
                    "fewer than 40 samples in the steady window {} to {} s",
                    crate::core::text::num(window[0]),
                    crate::core::text::num(window[1])
                ),
                "give a longer record or static_table.records.window_s",
            );
            return None;
        };
        // The range of four normal values passes 6σ in about 0.1 % of steady records.
        if spread > 6.0 {
            notes.push(format!(
                "run {id} ({file}): {} is not steady over {} to {} s (its quarters' means spread {}× their standard error); the mean is used",
                ["X", "Y", "N"][c],
                crate::core::text::num(window[0]),
                crate::core::text::num(window[1]),
                crate::core::text::num_sig(spread, 3)
            ));
        }
        mean[c] = m;
        se[c] = e;
    }
    Some((mean, se))
}

/// The time, X, Y, N column names of a force record in `obj` (each defaults to its
/// key), a value that is not a string reported under `prefix`.
fn record_names(ctx: &mut RunCtx, obj: Option<&Map<String, Value>>, prefix: &str) -> [String; 4] {
    ["time", "X", "Y", "N"].map(|k| match obj.and_then(|o| o.get(k)) {
        None => k.to_string(),
        Some(v) => match v.as_str() {
            Some(s) => s.to_string(),
            None => {
                ctx.err(
                    &format!("{prefix}{k}"),
                    Some(v),
                    "not a string",
                    "write the column's name",
                );
                k.to_string()
            }
        },
    })
}

/// `window_s`: two increasing times \[s\] (None where absent or wrong, reported).
fn parse_window(ctx: &mut RunCtx, v: Option<&Value>, field: &str) -> Option<[f64; 2]> {
    let w = v?;
    match w
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect::<Vec<_>>())
    {
        Some(a) if a.len() == 2 && a[0].is_finite() && a[1].is_finite() && a[0] < a[1] => {
            Some([a[0], a[1]])
        }
        _ => {
            ctx.err(
                field,
                Some(w),
                "not two increasing times",
                "write [t0, t1] in s",
            );
            None
        }
    }
}

/// `units` of a static run's record: the factors to N, N, N·m.
fn parse_units(ctx: &mut RunCtx, v: Option<&Value>) -> [f64; 3] {
    let mut factor = [1.0; 3];
    if let Some(u) = v.and_then(Value::as_object) {
        ctx.unknown_keys(u, &["force", "moment"], "units.");
        for (k, idx) in [
            ("force", [0usize, 1].as_slice()),
            ("moment", [2usize].as_slice()),
        ] {
            if let Some(w) = u.get(k) {
                match w
                    .as_str()
                    .and_then(|s| crate::ingest::context::unit_factor(k, s))
                {
                    Some(f) => idx.iter().for_each(|&i| factor[i] = f),
                    None => ctx.err(
                        &format!("units.{k}"),
                        Some(w),
                        "unknown unit",
                        "write N, kN or MN (moment: N*m, kN*m, MN*m)",
                    ),
                }
            }
        }
    }
    factor
}

/// The keys of a static run of `runs` (a time record).
const RUN_KEYS: &[&str] = &[
    "id", "config", "test", "speed", "beta", "delta", "r", "file", "columns", "window_s", "units",
];

/// A static run given in `runs` (spec §2): `test` drift, rudder, drift-rudder or
/// circular, `speed` U \[m/s\], `beta`, `delta` \[rad\] and `r` \[rad/s\] (default 0), and
/// a force record `file` (CSV; `columns` time, X, Y, N; `units` force, moment) whose
/// steady window (`window_s`, default its second half) gives the forces, as a
/// run-table row's record does.
pub(super) fn parse_static_run(
    ctx: &mut RunCtx,
    v: &Value,
    dir: &Path,
    outside_allowed: bool,
    notes: &mut Vec<String>,
) -> Option<StaticRun> {
    let obj = v.as_object()?;
    crate::ingest::context::run_keys(ctx, obj, RUN_KEYS);
    let id = ctx.string(obj, "id");
    ctx.id = id.clone();
    let id = id.or_else(|| {
        ctx.err("id", None, "missing", "give the run an id");
        None
    })?;
    let config = ctx
        .string(obj, "config")
        .unwrap_or_else(|| "default".into());
    let kind = ctx
        .string(obj, "test")
        .and_then(|t| StaticKind::parse(&t))?;
    let num = |ctx: &mut RunCtx, k: &str| ctx.number(obj, k, "").unwrap_or(0.0);
    let (beta, delta, r) = (num(ctx, "beta"), num(ctx, "delta"), num(ctx, "r"));
    let speed = ctx.number(obj, "speed", "");
    let Some(speed) = speed.filter(|u| *u > 0.0 && *u <= MAX_SPEED) else {
        ctx.err(
            "speed",
            obj.get("speed"),
            &format!("missing, or not from 0 to {MAX_SPEED} m/s"),
            "give the carriage speed U in m/s",
        );
        return None;
    };
    let cols = obj.get("columns").and_then(Value::as_object);
    if let Some(c) = cols {
        ctx.unknown_keys(c, &["time", "X", "Y", "N"], "columns.");
    }
    let names = record_names(ctx, cols, "columns.");
    let factor = parse_units(ctx, obj.get("units"));
    let window = parse_window(ctx, obj.get("window_s"), "window_s");
    let Some(file) = obj.get("file").and_then(Value::as_str) else {
        ctx.err(
            "file",
            obj.get("file"),
            "missing",
            "name the run's force record (CSV)",
        );
        return None;
    };
    if !ctx.errors.is_empty() {
        return None;
    }
    let spec = RecordSpec {
        names,
        window,
        dir: dir.to_path_buf(),
        outside_allowed,
    };
    let (m, se) = record_mean(ctx, &spec, (file, "file"), &id, notes)?;
    Some(StaticRun {
        id,
        config,
        kind,
        beta,
        delta,
        r,
        speed,
        rps: None,
        forces: [m[0] * factor[0], m[1] * factor[1], m[2] * factor[2]],
        se: Some([se[0] * factor[0], se[1] * factor[1], se[2] * factor[2]]),
        rudder_forces: None,
        thrust: None,
        line: 0,
    })
}
