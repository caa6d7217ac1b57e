//! ANSYS CFX `cfx5mondata` exports: CSV with quoted headers like
//! `"USER POINT,Force Y [ N ]"`, units in \[ \].

use crate::ingest::error::IngestError;
use crate::ingest::formats::cfd::{forces, with_header, Export};
use crate::ingest::formats::reader::{Columns4, RecordReader, Source, View, ViewError};
use crate::ingest::formats::text::text_view;
use crate::ingest::headers::strip_unit;
use std::path::{Path, PathBuf};

/// CFX exports.
pub struct Cfx;

impl RecordReader for Cfx {
    const WORDS: &'static [&'static str] = &["cfx"];
    const LABEL: &'static str = "CFX";
    const FUZZ: (&'static str, &'static str) =
        ("r.csv", r#""columns": {"X": "Fx", "Y": "Fy", "N": "Mz"}"#);

    fn fuzz_seed(_root: &Path, sway: &str) -> Option<Vec<u8>> {
        Some(with_header("\"Time [ s ]\",\"USER POINT,Fx [ N ]\",\"USER POINT,Fy [ N ]\",\"USER POINT,Mz [ N m ]\"\n", sway))
    }

    /// A quoted `CATEGORY,Name [ unit ]` header: more specific than STAR-CCM+'s.
    fn by_header(headers: &[String]) -> u8 {
        let quoted_comma = headers.iter().any(|h| strip_unit(h).contains(','));
        if quoted_comma && headers.iter().any(|h| h.trim_end().ends_with(']')) {
            3
        } else {
            0
        }
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        forces(run, Export::Cfx)
    }

    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        text_view(&files[0], err)
    }
}
