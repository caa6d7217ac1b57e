//! `pmm inspect`: what a record file holds before a manifest is written.

use crate::ingest::detect::{detect_format, header_aliases, header_unit, open_file, strip_unit};
use crate::ingest::table::read_text_table;
use crate::ingest::{IngestError, RecordFormat};
use polars::prelude::{DataType, ParquetReader, SerReader};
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
pub fn inspect_json(
    path: &Path,
    time: Option<&str>,
    omega: Option<f64>,
) -> Result<serde_json::Value, IngestError> {
    let i = inspect(path, time)?;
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
pub fn inspect(path: &Path, time: Option<&str>) -> Result<Inspection, IngestError> {
    let table_err = |problem: String, fix: &str| IngestError::Table {
        path: path.into(),
        line: None,
        column: None,
        value: None,
        problem,
        fix: fix.into(),
    };
    let files = if path.is_dir() {
        super::openfoam::openfoam_folder(path).map_err(|p| {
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
            "give a CSV, Parquet, OpenFOAM, STAR-CCM+, CFX, TDMS or MAT file",
        )
    })?;
    let (names, values, cofr, moment_file, notes) = if format == RecordFormat::OpenFoam {
        openfoam_columns(&files, &table_err)?
    } else if matches!(format, RecordFormat::Tdms | RecordFormat::Mat) {
        let (n, v, notes) = binary_columns(&file, format, &table_err)?;
        (n, v, None, None, notes)
    } else {
        let (n, v) = all_columns(&file, format, &table_err)?;
        (n, v, None, None, Vec::new())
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

/// Every column of a record file with its values (None for a column that is not all
/// finite numbers).
#[allow(clippy::type_complexity)]
fn all_columns(
    file: &Path,
    format: RecordFormat,
    table_err: &dyn Fn(String, &str) -> IngestError,
) -> Result<(Vec<String>, Vec<Option<Vec<f64>>>), IngestError> {
    Ok(match format {
        RecordFormat::OpenFoam => unreachable!("read by inspect"),
        RecordFormat::Parquet => {
            let f = open_file(file)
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
            let t =
                read_text_table(file).map_err(|e| table_err(e.to_string(), "check the file"))?;
            let values = t
                .columns
                .iter()
                .map(|c| {
                    c.iter()
                        .map(|v| v.as_deref().and_then(|s| s.trim().parse::<f64>().ok()))
                        .map(|x| x.filter(|x| x.is_finite()))
                        .collect::<Option<Vec<f64>>>()
                })
                .collect();
            (t.names, values)
        }
    })
}

/// The channels of a TDMS or MAT file, a TDMS file's waveform timing as a first
/// column `time (waveform)` when its channels share one, and notes for the manifest.
#[allow(clippy::type_complexity)]
fn binary_columns(
    file: &Path,
    format: RecordFormat,
    table_err: &dyn Fn(String, &str) -> IngestError,
) -> Result<(Vec<String>, Vec<Option<Vec<f64>>>, Vec<String>), IngestError> {
    let t = crate::ingest::tank::read_channels(file, format, &[])
        .map_err(|e| table_err(e.problem, "check the file"))?;
    let mut names = Vec::new();
    let mut values = Vec::new();
    let mut notes = Vec::new();
    let timings: Vec<_> = t.waveform.iter().flatten().collect();
    if let Some(w) = timings.first().filter(|w| timings.iter().all(|x| x == *w)) {
        let len = t.columns[t.waveform.iter().position(Option::is_some).unwrap_or(0)].len();
        names.push("time (waveform)".to_string());
        values.push(Some(
            (0..len).map(|i| w.start + i as f64 * w.increment).collect(),
        ));
        notes.push(format!(
            "the channels carry waveform timing (start {} s, step {} s): leave `columns.time` out and pmm takes the time from it",
            crate::core::text::num(w.start),
            crate::core::text::num(w.increment)
        ));
    } else if !timings.is_empty() {
        notes.push("the channels carry different waveform timings: map channels of one acquisition, or a time channel in `columns.time`".into());
    }
    if format == RecordFormat::Tdms {
        notes.push("name channels as `group/channel` in `columns`, `motion` and `channels`".into());
    } else {
        notes.push("name variables as they are, struct fields as `struct.field`; a matrix's columns get names in `mat_columns`".into());
    }
    if !t.other.is_empty() {
        notes.push(format!(
            "also in the file, not read as channels: {}",
            t.other.join(", ")
        ));
    }
    names.extend(t.names);
    values.extend(t.columns.into_iter().map(Some));
    if names.is_empty() {
        let held = if t.other.is_empty() {
            String::new()
        } else {
            format!(" (it holds {})", t.other.join(", "))
        };
        return Err(table_err(format!("the file holds no numeric channel{held}"), "give a file with the record's channels (a matrix's columns are named in the manifest's `mat_columns`)"));
    }
    Ok((names, values, notes))
}

/// What the OpenFOAM parts of an inspected record hold.
type OpenFoamColumns = (
    Vec<String>,
    Vec<Option<Vec<f64>>>,
    Option<[f64; 3]>,
    Option<PathBuf>,
    Vec<String>,
);

/// The parts of an OpenFOAM record joined: time, forces and moment with their units
/// and files, the header's CofR, the `moment.dat` read, and notes for the manifest.
fn openfoam_columns(
    files: &[PathBuf],
    table_err: &dyn Fn(String, &str) -> IngestError,
) -> Result<OpenFoamColumns, IngestError> {
    let mut cofr = None;
    let mut moment_file = None;
    let mut notes = Vec::new();
    let mut joined: Vec<Vec<f64>> = vec![Vec::new(); 4];
    for f in files {
        let raw = crate::ingest::openfoam::read(f, None).map_err(|e| {
            table_err(
                format!("{}: line {}: {}", e.path.display(), e.line, e.message),
                "check the OpenFOAM forces output",
            )
        })?;
        cofr = raw.cofr;
        let m = f.with_file_name("moment.dat");
        if m.is_file() {
            moment_file = Some(m);
        }
        for (k, v) in [raw.time, raw.x, raw.y, raw.n].into_iter().enumerate() {
            joined[k].extend(v);
        }
    }
    notes.push(match cofr {
        Some(c) => format!(
            "the moment is about the header's CofR ({}) m; pmm moves it to the ship origin (give moment_point only to confirm it)",
            c.map(crate::core::text::num).join(", ")
        ),
        None => "no CofR line: give \"moment_point\": [x, y, z] (m, ship axes) of the point the moment is about, else pmm takes the ship origin and warns".into(),
    });
    if files.len() > 1 {
        notes.push(format!(
            "{} parts (restarts) are joined in time, later samples replacing earlier ones; give the folder as `file`",
            files.len()
        ));
    }
    let forces = if moment_file.is_some() {
        "force.dat"
    } else {
        "forces.dat"
    };
    let moments = if moment_file.is_some() {
        "moment.dat"
    } else {
        "forces.dat"
    };
    Ok((
        vec![
            "Time [s]".into(),
            format!("total_x of {forces} [N]"),
            format!("total_y of {forces} [N]"),
            format!("total_z of {moments}, about the CofR [N m]"),
        ],
        joined.into_iter().map(Some).collect(),
        cofr,
        moment_file,
        notes,
    ))
}
