//! What the manifest's readers share, and use nothing of the readers: the context a
//! run's problems go to ([`RunCtx`]), the key tables of the top level and of a run,
//! the unit words, the columns a record maps by default, paths inside the manifest's
//! folder, and a table's column read as numbers.

use crate::ingest::error::IngestError;
use crate::ingest::layout::Columns;
use crate::ingest::table::{read_text_table, TextTable};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

/// The columns a record maps when the manifest names none.
pub(in crate::ingest) fn default_columns() -> Columns {
    Columns {
        time: "time".into(),
        x: "X".into(),
        y: "Y".into(),
        n: "N".into(),
        signs: [1.0; 3],
    }
}

/// Where a manifest's problems go: its file, the run being read, the errors so far.
pub(in crate::ingest) struct RunCtx<'a> {
    pub(in crate::ingest) path: &'a Path,
    pub(in crate::ingest) id: Option<String>,
    pub(in crate::ingest) errors: Vec<IngestError>,
}

impl RunCtx<'_> {
    pub(in crate::ingest) fn err(
        &mut self,
        field: &str,
        value: Option<&Value>,
        problem: &str,
        fix: &str,
    ) {
        self.errors.push(IngestError::Manifest {
            path: self.path.into(),
            run: self.id.clone(),
            field: field.into(),
            value: value.map(|v| v.to_string()),
            problem: problem.into(),
            fix: fix.into(),
        });
    }

    pub(in crate::ingest) fn number(
        &mut self,
        obj: &Map<String, Value>,
        field: &str,
        prefix: &str,
    ) -> Option<f64> {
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

    pub(in crate::ingest) fn string(
        &mut self,
        obj: &Map<String, Value>,
        field: &str,
    ) -> Option<String> {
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
    /// The text table at `path` (None, with the error reported, when it cannot be read).
    pub(in crate::ingest) fn text_table(&mut self, path: &Path) -> Option<TextTable> {
        match read_text_table(path) {
            Ok(t) => Some(t),
            Err(e) => {
                self.errors.push(e);
                None
            }
        }
    }

    /// `v` as an object whose keys are all `known` (others reported as `field.KEY`);
    /// None, with the error reported, when `v` is not an object.
    pub(in crate::ingest) fn object<'v>(
        &mut self,
        field: &str,
        v: &'v Value,
        known: &[&str],
        fix: &str,
    ) -> Option<&'v Map<String, Value>> {
        let Some(obj) = v.as_object() else {
            self.err(field, Some(v), "not an object", fix);
            return None;
        };
        self.unknown_keys(obj, known, &format!("{field}."));
        Some(obj)
    }

    pub(in crate::ingest) fn unknown_keys(
        &mut self,
        obj: &Map<String, Value>,
        known: &[&str],
        prefix: &str,
    ) {
        for k in obj.keys() {
            if known.contains(&k.as_str()) {
                continue;
            }
            let problem = crate::core::text::unknown_key(k, known);
            let fix = match crate::core::text::nearest(k, known) {
                Some(n) => format!("rename it `{n}`, or remove it"),
                None => "remove it, or correct its spelling".into(),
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
#[rustfmt::skip]
pub(in crate::ingest) const TOP_KEYS: &[&str] = &[
    "name", "description", "ship", "reference_speed", "periods", "runs",
    "allow_outside_paths", "model", "rigid_body", "static_table", "channels", "mat_columns",
    // Free-running records and the update's keys (`ingest::free`).
    "free_running", "prior", "estimate", "assume_se", "prior_se", "refine",
];

/// The keys of a run.
pub(in crate::ingest) const RUN_KEYS: &[&str] = &[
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
    "moment_point",
    "axes",
    "channels",
    "motion",
    "tare",
    "motion_source",
    "mat_columns",
];

/// The factor to SI of a unit word of `kind` (`time`, `force`, `moment`, `rate`,
/// `angle`, `length`, `speed`), when the word is known.
pub(in crate::ingest) fn unit_factor(kind: &str, s: &str) -> Option<f64> {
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
        "length" => match s.as_str() {
            "m" => Some(1.0),
            "cm" => Some(1e-2),
            "mm" => Some(1e-3),
            _ => None,
        },
        "speed" => match s.as_str() {
            "m/s" => Some(1.0),
            "cm/s" => Some(1e-2),
            "mm/s" => Some(1e-3),
            _ => None,
        },
        _ => None,
    }
}

/// A path of the manifest, inside its folder unless `allow_outside_paths`.
pub(in crate::ingest) fn resolve(
    ctx: &mut RunCtx,
    key: &str,
    v: &Value,
    dir: &Path,
    outside_allowed: bool,
) -> Option<PathBuf> {
    let Some(f) = v.as_str().filter(|f| !f.is_empty()) else {
        ctx.err(
            key,
            Some(v),
            "not a file name",
            "give the path relative to the manifest's folder, in quotes",
        );
        return None;
    };
    match crate::core::strict::inside(dir, f) {
        Some(p) => Some(p),
        None if outside_allowed => Some(dir.join(f)),
        None => {
            ctx.err(
                key,
                Some(v),
                "the path lies outside the manifest's folder",
                "move it into the folder (or below), or set \"allow_outside_paths\": true at the top of the manifest",
            );
            None
        }
    }
}

/// The column `name` of a table as numbers: a missing column (`key` names the manifest
/// field that asks for it; `what` the file, "record" or "table") or a cell that is not a
/// finite number is an error in `top`.
pub(in crate::ingest) fn numeric_column(
    top: &mut RunCtx,
    table: &TextTable,
    name: &str,
    key: &str,
    what: &str,
) -> Option<Vec<f64>> {
    let Some(c) = table.column(name) else {
        top.errors.push(IngestError::Table {
            path: table.path.clone(),
            line: Some(1),
            column: Some(name.into()),
            value: None,
            problem: format!("no such column ({key})"),
            fix: format!("the {what} has {}", table.names_text()),
        });
        return None;
    };
    let mut v = Vec::with_capacity(c.len());
    for (i, cell) in c.iter().enumerate() {
        let text = cell.as_deref().unwrap_or("").trim();
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => v.push(x),
            _ => {
                top.errors.push(IngestError::Table {
                    path: table.path.clone(),
                    line: Some(i + 2),
                    column: Some(name.into()),
                    value: Some(text.to_string()),
                    problem: "not a finite number".into(),
                    fix: "repair the cell".into(),
                });
                return None;
            }
        }
    }
    Some(v)
}

/// Checks a run object's keys: each one of `known`, and its `id` and `config` usable as
/// file names ([`crate::core::strict::name_problem`]; a refusal names the key).
pub(in crate::ingest) fn run_keys(ctx: &mut RunCtx, obj: &Map<String, Value>, known: &[&str]) {
    ctx.unknown_keys(obj, known, "");
    for key in ["id", "config"] {
        let Some(v) = obj.get(key) else { continue };
        let Some(why) = v.as_str().and_then(crate::core::strict::name_problem) else {
            continue;
        };
        ctx.err(key, Some(v), why, crate::core::strict::NAME_FIX);
    }
}
