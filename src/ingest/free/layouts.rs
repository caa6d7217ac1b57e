//! The record layouts (`hsva`, `csv`, `table`) read into channels, and the checks
//! every record passes (time, gaps, length).

use crate::ingest::error::IngestError;
use crate::ingest::free::record::{
    median_step, FreeFormat, FreeLayout, FreeRecord, FreeUse, MAX_GAP_STEPS,
};
use crate::ingest::free::record::{unit_factor, unit_kind};
use std::path::Path;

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
    let get = |ch: &str| channel(&cols, layout, format, ch, (path, id));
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

/// One channel of a record: its column (the layout's name or the channel's own), sign
/// and unit applied; None for an optional channel the file lacks.
fn channel(
    cols: &Columns,
    layout: &FreeLayout,
    format: FreeFormat,
    ch: &str,
    (path, id): (&Path, &str),
) -> Result<Option<Vec<f64>>, IngestError> {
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
            message: crate::core::problem::Problem::new(
                "the file holds NUL bytes: it is binary, not a text record",
                "give the record as text (hsva, csv or table)",
            ),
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
    let table =
        crate::ingest::table::read_text_table(path).map_err(|e| IngestError::RecordParse {
            path: path.into(),
            run: id.into(),
            format: "CSV",
            message: e.to_string().into(),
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
    use super::{unwrap_heading, FreeFormat};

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
