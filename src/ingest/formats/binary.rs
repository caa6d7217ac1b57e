//! What the tank's binary formats (TDMS, MAT) share: the file read whole into named
//! channels, every run of them a tank run, and their `pmm inspect` view.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::{ChannelTable, TankFileError};
use crate::ingest::formats::reader::{Source, View, ViewError, Wanted};
use std::path::Path;

/// A binary file's parser: its bytes and the names of MAT matrices' columns to its
/// channels.
pub(super) type Parse = fn(&[u8], &[(String, Vec<String>)]) -> Result<ChannelTable, TankFileError>;

/// The numeric channels of the file at `path` (`word`: the format's word).
pub(super) fn read_channels(
    path: &Path,
    word: &'static str,
    parse: Parse,
    mat_columns: &[(String, Vec<String>)],
) -> Result<ChannelTable, TankFileError> {
    let bytes = crate::core::strict::regular_file(path)
        .and_then(|_| std::fs::read(path))
        .map_err(|e| TankFileError {
            format: word,
            problem: format!("cannot read: {}", crate::core::strict::io_text(&e)).into(),
        })?;
    parse(&bytes, mat_columns)
}

/// A tank run's channels, as the file holds them.
pub(super) fn channels(
    run: &Source,
    wanted: Wanted,
    word: &'static str,
    parse: Parse,
) -> Result<ChannelTable, IngestError> {
    read_channels(wanted.path, word, parse, wanted.mat_columns)
        .map_err(|e| run.parse_error_at(wanted.path, word, e.problem))
}

/// A record of a binary format outside a tank run (a `RunSpec` made by hand).
pub(super) fn without_tank(run: &Source, word: &'static str) -> IngestError {
    run.parse_error(
        word,
        "a TDMS or MAT record is read through its run's tank part (`RunSpec::tank`, which the manifest reader sets)",
    )
}

/// The channels of a binary file for `pmm inspect`: its waveform timing as a first
/// column `time (waveform)` when its channels share one, and notes for the manifest
/// (`naming`: how the format's channels are named in it).
pub(super) fn view(
    file: &Path,
    word: &'static str,
    parse: Parse,
    matrices: &[(String, Vec<String>)],
    naming: &str,
    err: ViewError,
) -> Result<View, IngestError> {
    let t = read_channels(file, word, parse, matrices).map_err(|e| {
        let (problem, fix) = e.problem.split("check the file");
        err(problem, &fix)
    })?;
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
    notes.push(naming.into());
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
        return Err(err(format!("the file holds no numeric channel{held}"), "give a file with the record's channels (a matrix's columns are named in the manifest's `mat_columns`; for pmm inspect, --mat-columns NAME=COL,COL,…)"));
    }
    Ok(View {
        names,
        values,
        notes,
        ..View::default()
    })
}
