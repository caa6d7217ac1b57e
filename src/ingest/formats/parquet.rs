//! Apache Parquet: named columns, read whole.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::formats::reader::{
    Columns4, RecordReader, Source, TankChannels, View, ViewError, Wanted,
};
use crate::ingest::formats::text::{frame_channels, frame_columns};
use crate::ingest::headers::open_file;
use polars::prelude::{DataFrame, DataType, ParquetReader, SerReader};
use std::path::{Path, PathBuf};

/// Parquet records.
pub struct Parquet;

/// The file at `path` as a frame; `err` makes the reader's message an error.
fn frame(
    run: &Source,
    path: &Path,
    err: &dyn Fn(crate::core::problem::Problem) -> IngestError,
) -> Result<DataFrame, IngestError> {
    let f = open_file(path).map_err(|source| run.io_error_at(path, source))?;
    checked_frame(f).map_err(err)
}

/// The file `f` as a frame, its footer checked first: polars reads the column chunks
/// where the footer says they are and panics on a chunk that lies beyond the file (a
/// truncated or damaged file, found by the fuzz harness), so such a file is refused
/// here with where its footer points; a page polars cannot decode is an error too.
fn checked_frame(f: std::fs::File) -> Result<DataFrame, crate::core::problem::Problem> {
    let len = f.metadata().map_err(|e| e.to_string())?.len();
    let mut reader = ParquetReader::new(f);
    let metadata = reader.get_metadata().map_err(|e| e.to_string())?;
    for (g, group) in metadata.row_groups.iter().enumerate() {
        let whole = group.full_byte_range();
        for r in group.byte_ranges_iter().chain(std::iter::once(whole)) {
            if r.start > r.end || r.end > len {
                return Err(crate::core::problem::Problem::new(format!("its footer places row group {} at bytes {} to {}, but the file has {len} bytes (a truncated or damaged file)",
                    g + 1,
                    r.start,
                    r.end
                ), "write the file again"));
            }
        }
    }
    // Inside a page, polars 0.55 asserts what a damaged file breaks (the fuzz harness
    // found `start + length <= self.bytes.len()`): its panic, raised again on this
    // thread by its pool, is this file's error. The default panic hook still prints
    // polars's message on its thread before it.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| reader.finish())) {
        Ok(read) => read.map_err(|e| e.to_string().into()),
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            Err(crate::core::problem::Problem::new(format!("the Parquet decoder cannot read its pages ({why}): a damaged or truncated file"), "write the file again"))
        }
    }
}

impl RecordReader for Parquet {
    const WORDS: &'static [&'static str] = &["parquet"];
    const LABEL: &'static str = "Parquet";
    const EXTENSIONS: &'static [&'static str] = &["parquet", "pq"];
    const TANK: TankChannels = TankChannels::Columns;
    const FUZZ: (&'static str, &'static str) = (
        "r.parquet",
        r#""columns": {"time": "time", "X": "X", "Y": "Y", "N": "N"}"#,
    );

    /// The sway record written as Parquet.
    fn fuzz_seed(_root: &Path, sway: &str) -> Option<Vec<u8>> {
        use polars::prelude::{CsvReadOptions, ParquetWriter};
        let mut df = CsvReadOptions::default()
            .with_has_header(true)
            .into_reader_with_file_handle(std::io::Cursor::new(sway.as_bytes().to_vec()))
            .finish()
            .ok()?;
        let mut out = Vec::new();
        ParquetWriter::new(&mut out).finish(&mut df).ok()?;
        Some(out)
    }

    fn by_magic(head: &[u8]) -> bool {
        head.starts_with(b"PAR1")
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        let df = frame(run, &run.file, &|m| run.parse_error("Parquet", m))?;
        frame_columns(run, &df, 1)
    }

    fn channels(run: &Source, wanted: Wanted) -> Result<ChannelTable, IngestError> {
        let err = |message: crate::core::problem::Problem| {
            run.parse_error_at(wanted.path, Self::WORDS[0], message)
        };
        let df = frame(run, wanted.path, &err)?;
        frame_channels(run, wanted.path, &df, 1, wanted.names)
    }

    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        let f =
            open_file(&files[0]).map_err(|e| err(format!("cannot read: {e}"), "check the path"))?;
        let df = checked_frame(f).map_err(|e| {
            let (problem, fix) = e.split("give a Parquet file");
            err(problem, &fix)
        })?;
        let names = df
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
        Ok(View {
            names,
            values,
            ..View::default()
        })
    }
}
