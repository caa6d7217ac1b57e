//! CSV: delimited text with a header line of column names. The list's fallback: a
//! text record that no other format claims is read as CSV.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::formats::reader::{
    Columns4, RecordReader, Source, TankChannels, View, ViewError, Wanted,
};
use crate::ingest::formats::text::{frame_channels, frame_columns, read_csv_frame, text_view};
use std::path::{Path, PathBuf};

/// CSV records.
pub struct Csv;

impl RecordReader for Csv {
    const WORDS: &'static [&'static str] = &["csv"];
    const LABEL: &'static str = "CSV";
    const TANK: TankChannels = TankChannels::Columns;
    const FUZZ: (&'static str, &'static str) = (
        "r.csv",
        r#""columns": {"time": "time", "X": "X", "Y": "Y", "N": "N"}"#,
    );

    fn fuzz_seed(_root: &Path, sway: &str) -> Option<Vec<u8>> {
        Some(sway.as_bytes().to_vec())
    }

    fn by_header(_headers: &[String]) -> u8 {
        1
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        let c = &run.columns;
        let df = read_csv_frame(run, &run.file, &[&c.time, &c.x, &c.y, &c.n])?;
        frame_columns(run, &df, 2)
    }

    fn channels(run: &Source, wanted: Wanted) -> Result<ChannelTable, IngestError> {
        let headers = crate::ingest::headers::read_headers(wanted.path)
            .map_err(|e| run.parse_error_at(wanted.path, Self::WORDS[0], e.to_string()))?;
        let present: Vec<&str> = wanted
            .names
            .iter()
            .copied()
            .filter(|w| headers.iter().any(|h| h == w))
            .collect();
        let df = read_csv_frame(run, wanted.path, &present)?;
        frame_channels(run, wanted.path, &df, 2, wanted.names)
    }

    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        text_view(&files[0], err)
    }
}
