//! STAR-CCM+ monitor and XY-plot exports: CSV with headers like
//! `"Physical Time: Physical Time (s)"` and `"Fy Monitor: Force (N)"`, units in ( ).

use crate::ingest::error::IngestError;
use crate::ingest::formats::cfd::{forces, with_header, Export};
use crate::ingest::formats::reader::{Columns4, RecordReader, Source, View, ViewError};
use crate::ingest::formats::text::text_view;
use crate::ingest::headers::{header_unit, strip_unit};
use std::path::{Path, PathBuf};

/// STAR-CCM+ exports.
pub struct StarCcm;

impl RecordReader for StarCcm {
    const WORDS: &'static [&'static str] = &["starccm", "star-ccm+"];
    const LABEL: &'static str = "STAR-CCM+";
    const FUZZ: (&'static str, &'static str) = (
        "r.csv",
        r#""columns": {"X": "Fx Monitor", "Y": "Fy Monitor", "N": "Mz Monitor"}"#,
    );

    fn fuzz_seed(_root: &Path, sway: &str) -> Option<Vec<u8>> {
        Some(with_header("\"Physical Time: Physical Time (s)\",\"Fx Monitor: Force (N)\",\"Fy Monitor: Force (N)\",\"Mz Monitor: Moment (N-m)\"\n", sway))
    }

    fn by_header(headers: &[String]) -> u8 {
        let labelled = headers
            .iter()
            .any(|h| strip_unit(h).contains(": ") && header_unit(h).is_some());
        if labelled || headers.iter().any(|h| h.starts_with("Physical Time")) {
            2
        } else {
            0
        }
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        forces(run, Export::StarCcm)
    }

    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        text_view(&files[0], err)
    }
}
