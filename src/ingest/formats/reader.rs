//! What every record format owns: the manifest's words for it, how a file is told to
//! be of it (its names, extensions, magic bytes and header lines), its reader of the
//! four mapped columns, its reader of a tank run's channels, and its `pmm inspect`
//! view. One module per format implements [`RecordReader`]; the list in
//! `formats/mod.rs` makes [`crate::ingest::formats::RecordFormat`] of them.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::layout::{Columns, UnitScale};
use std::path::{Path, PathBuf};

/// What a reader is given: the run's record as the manifest describes it.
#[derive(Debug, Clone)]
pub struct Source {
    /// The run's id (for messages).
    pub id: String,
    /// The record file.
    pub file: PathBuf,
    /// OpenFOAM.com `moment.dat` when not beside `force.dat`.
    pub moment_file: Option<PathBuf>,
    /// The mapped columns.
    pub columns: Columns,
    /// The factors to SI.
    pub units: UnitScale,
}

impl Source {
    /// The error of a reader that refuses the record (`format` names it for people).
    pub fn parse_error(
        &self,
        format: &'static str,
        message: impl Into<crate::core::problem::Problem>,
    ) -> IngestError {
        self.parse_error_at(&self.file, format, message)
    }

    /// The error of a reader that refuses the run's file at `path` (the record, or a
    /// tank run's zero reading).
    pub fn parse_error_at(
        &self,
        path: &Path,
        format: &'static str,
        message: impl Into<crate::core::problem::Problem>,
    ) -> IngestError {
        IngestError::RecordParse {
            path: path.to_path_buf(),
            run: self.id.clone(),
            format,
            message: message.into(),
        }
    }

    /// The error of a record that cannot be opened or read.
    pub fn io_error(&self, source: std::io::Error) -> IngestError {
        self.io_error_at(&self.file, source)
    }

    /// The error of the run's file at `path` that cannot be opened or read.
    pub fn io_error_at(&self, path: &Path, source: std::io::Error) -> IngestError {
        IngestError::RecordIo {
            path: path.to_path_buf(),
            run: self.id.clone(),
            source,
        }
    }
}

/// The four mapped columns of a record in SI units, with each row's 1-based file line.
#[derive(Debug, Clone, Default)]
pub struct Columns4 {
    /// Time \[s\].
    pub time: Vec<f64>,
    /// X \[N\].
    pub x: Vec<f64>,
    /// Y \[N\].
    pub y: Vec<f64>,
    /// N \[N·m\].
    pub n: Vec<f64>,
    /// Where each row is in the file (1-based line for text).
    pub lines: Vec<usize>,
    /// The record's own moment point (OpenFOAM's CofR, record axes).
    pub cofr: Option<[f64; 3]>,
    /// What reading noticed (series resampled onto one time base).
    pub warnings: Vec<String>,
}

/// Every column of a record file as `pmm inspect` shows it.
#[derive(Debug, Clone, Default)]
pub struct View {
    /// Column names as pmm reads them.
    pub names: Vec<String>,
    /// Their values (None for a column that is not all finite numbers).
    pub values: Vec<Option<Vec<f64>>>,
    /// The record's own moment point (OpenFOAM's CofR).
    pub cofr: Option<[f64; 3]>,
    /// The `moment.dat` read beside the force file.
    pub moment_file: Option<PathBuf>,
    /// What the manifest needs to know of this file.
    pub notes: Vec<String>,
}

/// The error `pmm inspect` gives for a file: what is wrong, and the fix.
pub type ViewError<'a> = &'a dyn Fn(String, &str) -> IngestError;

/// How a format carries a towing tank's channels (spec §2 extensions).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TankChannels {
    /// It holds no channels beyond its forces (the CFD exports).
    None,
    /// Named columns, read as channels when the run has tank keys.
    Columns,
    /// Named channels only: every run of it is a tank run.
    Only,
}

/// The channels a tank run asks of a file.
#[derive(Debug, Clone, Copy)]
pub struct Wanted<'a> {
    /// The file (the record, or its zero reading).
    pub path: &'a Path,
    /// The names a MAT file's matrix columns get (`mat_columns`).
    pub mat_columns: &'a [(String, Vec<String>)],
    /// The channel names wanted.
    pub names: &'a [&'a str],
}

/// A record format: its words, how a file is told to be of it, and its readers.
pub trait RecordReader {
    /// The manifest's word for the format (the first) and the other words it takes.
    const WORDS: &'static [&'static str];
    /// Its name for people (`STAR-CCM+`).
    const LABEL: &'static str;
    /// File names that are of this format whatever they hold (`forces.dat`).
    const FILE_NAMES: &'static [&'static str] = &[];
    /// Extensions that are of this format (without the dot).
    const EXTENSIONS: &'static [&'static str] = &[];
    /// How the format carries a tank's channels.
    const TANK: TankChannels = TankChannels::None;
    /// Whether the record may restart (later samples replacing earlier ones).
    const RESTARTS: bool = false;
    /// Whether its record states the point its moment is about (else pmm warns when
    /// the manifest gives none).
    const STATES_MOMENT_POINT: bool = false;
    /// Whether a tank run's time may come from the channels' own timing.
    const OWN_TIMING: bool = false;
    /// The fuzz harness's record of it: the file name, and the run's keys beside `id`,
    /// `test`, `file` and `format` as JSON members (`"columns": {…}`, or empty).
    const FUZZ: (&'static str, &'static str);

    /// A valid record of this format for the fuzz harness to start from (`root`: the
    /// repository; `sway`: a plain CSV sway record with columns time, X, Y, N), when
    /// the harness has one.
    fn fuzz_seed(_root: &Path, _sway: &str) -> Option<Vec<u8>> {
        None
    }

    /// Whether the file's first bytes are this format's (magic).
    fn by_magic(_head: &[u8]) -> bool {
        false
    }

    /// Whether a text file's first line is this format's whatever it holds (a
    /// comment line).
    fn by_first_line(_first: &str) -> bool {
        false
    }

    /// How surely a header line of names is this format's (0: not; a more specific
    /// layout gives a larger number). The list's fallback takes any header.
    fn by_header(_headers: &[String]) -> u8 {
        0
    }

    /// The four mapped columns in SI.
    ///
    /// # Errors
    /// [`IngestError`]: the file cannot be read, a mapped column is missing, or a cell
    /// is not a finite number.
    fn forces(source: &Source) -> Result<Columns4, IngestError>;

    /// A tank run's channels `wanted` in file units (names the file lacks are left out;
    /// the caller names them).
    ///
    /// # Errors
    /// [`IngestError`]: the format holds no channels, or the file cannot be read.
    fn channels(source: &Source, _wanted: Wanted) -> Result<ChannelTable, IngestError> {
        Err(source.parse_error(
            Self::WORDS[0],
            format!("{} records have no tank channels", Self::WORDS[0]),
        ))
    }

    /// Every column of the record's files (`files`: the parts of a record folder, in
    /// order) for `pmm inspect`.
    ///
    /// # Errors
    /// [`IngestError`] made by `err`: the file cannot be read as this format.
    /// `matrices` names a MAT file's matrix columns, as a run's `mat_columns` does.
    fn view(
        files: &[PathBuf],
        matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError>;
}
