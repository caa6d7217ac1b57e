//! What the delimited formats share (CSV, and the STAR-CCM+ and CFX exports read as
//! CSV) and what Parquet shares with them once read: a record's columns as a polars
//! frame, its mapped columns as numbers in SI, and a tank run's channels.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::formats::reader::{Columns4, Source, View, ViewError};
use crate::ingest::headers::{check_csv_text, duplicate_header, open_file};
use crate::ingest::table::read_text_table;
use polars::prelude::{
    Column, CsvReadOptions, DataFrame, DataType, Field, PolarsError, Schema, SerReader,
};
use std::path::Path;
use std::sync::Arc;

/// A CSV record's columns `cols` as a frame: the file checked as CSV text with no name
/// given twice, those columns read as numbers (or as text, so that a bad cell can
/// then be named by line and column).
pub(super) fn read_csv_frame(
    run: &Source,
    path: &Path,
    cols: &[&str],
) -> Result<DataFrame, IngestError> {
    let parse = |e: PolarsError| run.parse_error_at(path, "CSV", e.to_string());
    if let Err(source) = open_file(path) {
        return Err(run.io_error_at(path, source));
    }
    let headers = check_csv_text(path).map_err(|e| run.parse_error_at(path, "CSV", e.problem))?;
    if let Some((h, i, j)) = duplicate_header(&headers) {
        return Err(run.parse_error_at(path, "CSV", crate::core::problem::Problem::new(format!("the header names column `{h}` twice (columns {i} and {j}), so which one is meant cannot be told"), "rename one of them")));
    }
    // The mapped columns are read as numbers straight away (no schema inference
    // over the file). A cell that is not a number makes polars fail; the file is
    // then read again with those columns as text, so that the bad cell can be
    // named by line and column.
    let read = |dtype: DataType| {
        let mut seen: Vec<&str> = Vec::new();
        let schema: Schema = cols
            .iter()
            .filter(|c| {
                !seen.contains(c) && {
                    seen.push(c);
                    true
                }
            })
            .map(|c| Field::new((*c).into(), dtype.clone()))
            .collect();
        CsvReadOptions::default()
            .with_has_header(true)
            .with_schema_overwrite(Some(Arc::new(schema)))
            .try_into_reader_with_file_path(Some(path.to_path_buf()))
            .and_then(|r| r.finish())
    };
    match read(DataType::Float64) {
        Ok(df) => Ok(df),
        Err(_) => read(DataType::String).map_err(parse),
    }
}

/// The mapped columns of a record's frame in SI (`line_offset`: the file line of row
/// 0, 2 below a header line).
pub(super) fn frame_columns(
    run: &Source,
    df: &DataFrame,
    line_offset: usize,
) -> Result<Columns4, IngestError> {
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
    Ok(Columns4 {
        time,
        x,
        y,
        n,
        lines,
        cofr: None,
        warnings: Vec::new(),
    })
}

/// A tank run's channels `wanted` from a record's frame read from `path` (file units;
/// `first_line`: the file line of row 0). The frame's other columns go to `other`.
pub(super) fn frame_channels(
    run: &Source,
    path: &Path,
    df: &DataFrame,
    first_line: usize,
    wanted: &[&str],
) -> Result<ChannelTable, IngestError> {
    let mut one = run.clone();
    one.file = path.to_path_buf();
    let mut table = ChannelTable {
        first_line: Some(first_line),
        ..ChannelTable::default()
    };
    for c in df.columns() {
        let name = c.name().to_string();
        if wanted.contains(&name.as_str()) && table.get(&name).is_none() {
            table.push(
                name.clone(),
                numeric(c, &one, &name, "file units", first_line, 1.0)?,
                None,
            );
        } else {
            table.other.push(name);
        }
    }
    Ok(table)
}

/// Every column of a delimited text record, as `pmm inspect` shows it.
pub(super) fn text_view(file: &Path, err: ViewError) -> Result<View, IngestError> {
    let t = read_text_table(file).map_err(|e| err(e.to_string(), "check the file"))?;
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
    Ok(View {
        names: t.names,
        values,
        ..View::default()
    })
}

/// The first line of a record file (its header).
pub(super) fn header_line(
    run: &Source,
    parse: &dyn Fn(crate::core::problem::Problem) -> IngestError,
) -> Result<String, IngestError> {
    use std::io::{BufRead, BufReader};
    let f = open_file(&run.file).map_err(|source| run.io_error(source))?;
    let mut line = String::new();
    BufReader::new(f)
        .read_line(&mut line)
        .map_err(|e| parse(e.to_string().into()))?;
    Ok(line)
}

/// A frame's column as finite numbers times `scale`; a bad cell is named by its file
/// line (`line_offset`: the line of row 0).
pub(super) fn numeric(
    c: &Column,
    run: &Source,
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
