//! Data tables (thruster data, training data, schedules): named numeric columns.

use crate::ingest::error::IngestError;
use crate::ingest::headers::{check_csv_text, duplicate_header, open_file};
use polars::prelude::{CsvReadOptions, DataType, SerReader};
use std::path::{Path, PathBuf};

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

/// A CSV file read as text: its header names and each column's cells (None for an
/// empty cell). The one CSV table reader of pmm: numeric tables ([`read_table`]),
/// rankings and test plans are read through it.
#[derive(Debug, Clone, PartialEq)]
pub struct TextTable {
    /// The file.
    pub path: PathBuf,
    /// The header names, in file order.
    pub names: Vec<String>,
    /// The cells of each column, in the order of `names`.
    pub columns: Vec<Vec<Option<String>>>,
}

impl TextTable {
    /// The cells of a column (None when the file has no such column).
    pub fn column(&self, name: &str) -> Option<&[Option<String>]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Rows below the header.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The header names as `a`, `b`, ... for messages.
    pub fn names_text(&self) -> String {
        self.names
            .iter()
            .map(|a| format!("`{a}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn table_err(
    path: &Path,
    line: Option<usize>,
    column: Option<&str>,
    value: Option<String>,
    problem: String,
    fix: &str,
) -> IngestError {
    IngestError::Table {
        path: path.into(),
        line,
        column: column.map(String::from),
        value,
        problem,
        fix: fix.into(),
    }
}

/// Reads a CSV file with a header line, every column as text (a regular file; a name
/// given twice in the header is an error).
///
/// # Errors
/// [`IngestError::Table`] for a file that cannot be read or is not CSV text, with the line and fix.
pub fn read_text_table(path: &Path) -> Result<TextTable, IngestError> {
    if let Err(e) = open_file(path) {
        return Err(table_err(
            path,
            None,
            None,
            None,
            format!("cannot read: {}", crate::core::strict::io_text(&e)),
            "check the path",
        ));
    }
    let headers = check_csv_text(path).map_err(|e| {
        let (problem, fix) = e.problem.split("write a CSV text file");
        table_err(path, None, None, None, problem, &fix)
    })?;
    if let Some((h, i, j)) = duplicate_header(&headers) {
        return Err(table_err(
            path,
            Some(1),
            Some(&h),
            None,
            format!("the header names this column twice (columns {i} and {j})"),
            "rename one of them",
        ));
    }
    let df = CsvReadOptions::default()
        .with_has_header(true)
        .with_infer_schema_length(Some(0))
        .try_into_reader_with_file_path(Some(path.into()))
        .and_then(|r| r.finish())
        .map_err(|e| {
            table_err(
                path,
                None,
                None,
                None,
                format!("not a readable CSV file: {e}"),
                "write a header line, then comma-separated rows",
            )
        })?;
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for c in df.columns() {
        names.push(c.name().to_string());
        let c = c.cast(&DataType::String).map_err(|e| {
            table_err(
                path,
                None,
                Some(c.name()),
                None,
                e.to_string(),
                "write text cells",
            )
        })?;
        let ca = c
            .str()
            .map_err(|e| table_err(path, None, None, None, e.to_string(), "write text cells"))?;
        columns.push(ca.iter().map(|v| v.map(str::to_string)).collect());
    }
    Ok(TextTable {
        path: path.into(),
        names,
        columns,
    })
}

/// Reads the named columns of a CSV file as finite numbers. Errors name the file, the
/// line and column of a bad cell, or the columns the file has.
///
/// # Errors
/// [`IngestError::Table`] for a missing column or a cell that is not a finite number, with the line and fix.
pub fn read_table(path: &Path, names: &[String]) -> Result<DataTable, IngestError> {
    let t = read_text_table(path)?;
    let mut columns = Vec::with_capacity(names.len());
    for name in names {
        let cells = t.column(name).ok_or_else(|| {
            table_err(
                path,
                None,
                Some(name),
                None,
                format!("no such column; the file has {}", t.names_text()),
                "name one of those",
            )
        })?;
        let mut out = Vec::with_capacity(cells.len());
        for (i, v) in cells.iter().enumerate() {
            let s = v.as_deref().unwrap_or("");
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x),
                _ => {
                    return Err(table_err(
                        path,
                        Some(i + 2),
                        Some(name),
                        Some(s.to_string()),
                        "not a finite number".into(),
                        "repair or remove that row",
                    ))
                }
            }
        }
        columns.push(out);
    }
    if t.rows() == 0 {
        return Err(table_err(
            path,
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
        available: t.names,
    })
}
