//! `pmm inspect`: what a record file holds before a manifest is written.

use crate::ingest::error::IngestError;
use crate::ingest::formats::detection::detect_format;
use crate::ingest::formats::list::RecordFormat;
use crate::ingest::formats::reader::View;
use crate::ingest::headers::{header_aliases, header_unit, strip_unit};
use std::path::{Path, PathBuf};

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
    /// The files read, in order (several for an OpenFOAM folder with restarts).
    pub files: Vec<PathBuf>,
    /// OpenFOAM: the header's CofR \[m, record axes\], the point the moment is about.
    pub cofr: Option<[f64; 3]>,
    /// OpenFOAM.com: the `moment.dat` read beside `force.dat`.
    pub moment_file: Option<PathBuf>,
    /// What a manifest for this record should say, for people.
    pub notes: Vec<String>,
}

impl Inspection {
    /// Whole periods of 2π/ω the record holds (ω in rad per file time unit).
    pub fn periods(&self, omega: f64) -> f64 {
        (self.span.1 - self.span.0) * omega / std::f64::consts::TAU
    }
}

/// Why a run's ω cannot be used to count a record's periods; `None` when it can.
pub fn bad_omega(omega: f64) -> Option<String> {
    (!(omega.is_finite() && omega > 1e-9 && omega < 1e9)).then(|| {
        format!(
            "ω = {} rad/s: give ⟨omega⟩ between 1e-9 and 1e9 rad/s (or ⟨period⟩ in s)",
            crate::core::text::num(omega)
        )
    })
}

/// What `pmm inspect` prints as JSON: the [`Inspection`], and with `omega` the number
/// of whole periods of that ω the record holds (`periods`).
///
/// # Errors
/// As [`inspect`].
pub fn inspect_json(
    path: &Path,
    time: Option<&str>,
    omega: Option<f64>,
) -> Result<serde_json::Value, IngestError> {
    inspect_json_with(path, time, omega, &[])
}

/// [`inspect_json`] with a MAT file's matrix columns named ([`inspect_with`]).
///
/// # Errors
/// As [`inspect_with`].
pub fn inspect_json_with(
    path: &Path,
    time: Option<&str>,
    omega: Option<f64>,
    matrices: &[(String, Vec<String>)],
) -> Result<serde_json::Value, IngestError> {
    let i = inspect_with(path, time, matrices)?;
    let mut v = serde_json::to_value(&i).expect("inspections serialize");
    if let Some(w) = omega {
        v["periods"] = serde_json::json!(i.periods(w));
    }
    Ok(v)
}

/// Each column's name, header unit and range (None for a column that is not all numbers).
fn column_infos(names: &[String], values: &[Option<Vec<f64>>]) -> Vec<ColumnInfo> {
    names
        .iter()
        .zip(values)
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
        .collect()
}

/// Reads a record file as pmm would and describes it: format, columns and header units,
/// sampling, duration. `time` names the time column (default: a column called time, t,
/// `Physical Time…` or `Time…`, else the first).
///
/// # Errors
/// [`IngestError`] for a file whose format cannot be told or that cannot be read.
pub fn inspect(path: &Path, time: Option<&str>) -> Result<Inspection, IngestError> {
    inspect_with(path, time, &[])
}

/// [`inspect`] with the names of a MAT file's matrix columns (`pmm inspect
/// --mat-columns`, a run's `mat_columns`).
///
/// # Errors
/// As [`inspect`]; a name list whose length is not its matrix's column count.
pub fn inspect_with(
    path: &Path,
    time: Option<&str>,
    matrices: &[(String, Vec<String>)],
) -> Result<Inspection, IngestError> {
    let table_err = |problem: String, fix: &str| IngestError::Table {
        path: path.into(),
        line: None,
        column: None,
        value: None,
        problem,
        fix: fix.into(),
    };
    let files = if path.is_dir() {
        crate::ingest::formats::openfoam::openfoam_folder(path).map_err(|p| {
            table_err(
                p.to_string(),
                "give a record file or an OpenFOAM postProcessing/<name>/ folder",
            )
        })?
    } else {
        vec![path.to_path_buf()]
    };
    let file = files[0].clone();
    let format = detect_format(&file).map_err(|w| {
        table_err(
            format!("the format cannot be told: {w}"),
            &format!("give a {} file", RecordFormat::list(true, "or", &|_| true)),
        )
    })?;
    let View {
        names,
        values,
        cofr,
        moment_file,
        notes,
    } = format.view(&files, matrices, &table_err)?;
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
                    "name one of those with ⟨time⟩",
                )
            })?,
        None => names.iter().position(|n| is_time(n)).unwrap_or(0),
    };
    let t = values[ti].clone().ok_or_else(|| {
        table_err(
            format!("the time column `{}` is not all numbers", names[ti]),
            "name the time column with ⟨time⟩",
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
    let columns = column_infos(&names, &values);
    Ok(Inspection {
        path: path.into(),
        format: format.name(),
        columns,
        time_column: names[ti].clone(),
        samples: t.len(),
        span: (t[0], t[t.len() - 1]),
        step: (lo, hi, (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64),
        increasing: lo > 0.0,
        files,
        cofr,
        moment_file,
        notes,
    })
}
