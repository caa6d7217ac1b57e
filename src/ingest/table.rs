//! Data tables (thruster data, training data, schedules): named numeric columns.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::detect::*;
use super::*;

/// Numeric columns of a CSV table (thruster data, network training data).
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    /// File.
    pub path: PathBuf,
    /// The columns read, in the order asked.
    pub names: Vec<String>,
    /// One vector per column.
    pub columns: Vec<Vec<f64>>,
    /// Every column of the file (for messages and predictions).
    pub available: Vec<String>,
}

impl DataTable {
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
pub fn read_table(path: &Path, names: &[String]) -> Result<DataTable, IngestError> {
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
    Ok(DataTable {
        path: path.into(),
        names: names.to_vec(),
        columns,
        available,
    })
}
