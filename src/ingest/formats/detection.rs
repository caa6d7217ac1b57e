//! Telling a record's format from its file: the formats of the list asked in order.

use crate::ingest::formats::list::RecordFormat;
use crate::ingest::headers::{open_file, split_header};
use std::io::Read;
use std::path::Path;

/// Why a record's format cannot be told.
#[derive(Debug, thiserror::Error)]
pub enum FormatProblem {
    /// The file cannot be opened or read.
    #[error("cannot read: {}", crate::core::strict::io_text(.0))]
    Io(std::io::Error),
    /// The file has no bytes.
    #[error("the file is empty")]
    Empty,
    /// NUL bytes, and no Parquet magic.
    #[error("binary data that is not Parquet")]
    Binary,
    /// The first line (its first 60 characters) is not a list of column names.
    #[error("the first line `{0}` is not a header of comma-separated column names")]
    NoHeader(String),
    /// The first line holds only numbers.
    #[error("the first line holds numbers, not a header line")]
    Numbers,
}

/// Tells a record's format from its name and first bytes, asking the formats of the
/// list in order: a file name or extension that names one (OpenFOAM's `force.dat`,
/// `.parquet`), then magic bytes (`PAR1`, `TDSm`, `MATLAB `), then a text file's first
/// line (OpenFOAM's `#` comments) and its header of names (the most specific layout
/// wins: CFX's quoted `CATEGORY,Name [ unit ]`, STAR-CCM+'s `Label: Name (unit)`), else
/// the list's fallback (CSV). Errors say why the file cannot be told.
///
/// # Errors
/// [`FormatProblem`]: the file cannot be read, is empty, is binary of no known format,
/// or its first line is not a header of names.
pub fn detect_format(path: &Path) -> Result<RecordFormat, FormatProblem> {
    let name = path.file_name().and_then(|n| n.to_str());
    let extension = path.extension().and_then(|e| e.to_str());
    if let Some(f) = RecordFormat::by_name(name, extension) {
        return Ok(f);
    }
    let mut head = vec![0u8; 4096];
    let n = {
        let mut f = open_file(path).map_err(FormatProblem::Io)?;
        f.read(&mut head).map_err(FormatProblem::Io)?
    };
    head.truncate(n);
    if let Some(&f) = RecordFormat::ALL.iter().find(|f| f.by_magic(&head)) {
        return Ok(f);
    }
    if head.is_empty() {
        return Err(FormatProblem::Empty);
    }
    if head.contains(&0) {
        return Err(FormatProblem::Binary);
    }
    let text = String::from_utf8_lossy(&head);
    let first = text.lines().next().unwrap_or("");
    if let Some(&f) = RecordFormat::ALL.iter().find(|f| f.by_first_line(first)) {
        return Ok(f);
    }
    let headers = split_header(first);
    if headers.len() < 2 {
        return Err(FormatProblem::NoHeader(first.chars().take(60).collect()));
    }
    if headers.iter().all(|h| h.parse::<f64>().is_ok()) {
        return Err(FormatProblem::Numbers);
    }
    let best = RecordFormat::ALL
        .iter()
        .copied()
        .map(|f| (f.by_header(&headers), f))
        .filter(|(sure, _)| *sure > 0)
        .max_by_key(|(sure, _)| *sure);
    Ok(best.map_or(RecordFormat::FALLBACK, |(_, f)| f))
}
