//! The errors of ingest: every one names the file and, where it applies, the run, the
//! line, the column and the value, with what to fix.

use crate::core::problem::{Explain, Facts, Problem};
use std::path::PathBuf;

/// Ingest errors.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// Manifest cannot be read.
    #[error(
        "{path}: cannot read the campaign manifest: {}",
        crate::core::strict::io_text(source)
    )]
    ManifestIo {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Manifest is not JSON.
    #[error("{path}:{line}:{column}: the manifest is not valid JSON: {message}")]
    ManifestJson {
        /// File.
        path: PathBuf,
        /// Line.
        line: usize,
        /// Column.
        column: usize,
        /// Parser message.
        message: String,
    },
    /// A manifest field is missing or wrong.
    #[error("{path}: {}`{field}`{}: {problem}; fix: {fix}", run.as_ref().map(|r| format!("run `{r}`, ")).unwrap_or_default(), value.as_ref().map(|v| format!(" = {v}")).unwrap_or_default())]
    Manifest {
        /// File.
        path: PathBuf,
        /// Run id, when the field belongs to a run.
        run: Option<String>,
        /// Field path, e.g. `amplitude.v`.
        field: String,
        /// Offending value, if any.
        value: Option<String>,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// Record file cannot be opened.
    #[error(
        "{path} (run `{run}`): cannot read the record: {}; fix: {fix}",
        crate::core::strict::io_text(source),
        fix = self.fix_text()
    )]
    RecordIo {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The reader rejected the file.
    #[error("{path} (run `{run}`): not a readable {format} file: {message}")]
    RecordParse {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Format name.
        format: &'static str,
        /// What the reader found, and its fix where it has one.
        message: Problem,
    },
    /// A mapped column is absent.
    #[error("{path} (run `{run}`): no column `{column}` (for {role}); the file has {available}; fix: {fix}", fix = self.fix_text())]
    MissingColumn {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Column name looked for.
        column: String,
        /// `time`, `X`, `Y` or `N`.
        role: String,
        /// Columns present.
        available: String,
    },
    /// A cell is not a finite number.
    #[error("{path}:{line} (run `{run}`), column `{column}`: `{value}` is not a finite number [{unit}]; fix: {fix}", fix = self.fix_text())]
    BadCell {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// 1-based line in the file (header is line 1).
        line: usize,
        /// Column.
        column: String,
        /// The cell as text.
        value: String,
        /// Expected unit.
        unit: String,
    },
    /// A data table (thruster data, training data) that cannot be used.
    #[error("{path}{}{}{}: {problem}; fix: {fix}", line.map(|l| format!(":{l}")).unwrap_or_default(), column.as_ref().map(|c| format!(", column `{c}`")).unwrap_or_default(), value.as_ref().map(|v| format!(", value `{v}`")).unwrap_or_default())]
    Table {
        /// File.
        path: PathBuf,
        /// 1-based line (header = 1), where one is concerned.
        line: Option<usize>,
        /// Column, where one is concerned.
        column: Option<String>,
        /// The offending cell.
        value: Option<String>,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// A name in `columns`, `motion` or `channels` that the file does not hold.
    #[error("{path} (run `{run}`): no channel `{name}` (in `{role}`){nearest}; the file has {available}; fix: {fix}", fix = self.fix_text())]
    UnknownChannel {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// The name looked for.
        name: String,
        /// The manifest field that uses it (`columns.Y`, `motion.psi`).
        role: String,
        /// The file's channels.
        available: String,
        /// `; the nearest is `ch2``, when one is near.
        nearest: String,
    },
    /// The motion channels do not give a usable motion.
    #[error("{path} (run `{run}`): the measured motion cannot be used: {message}")]
    Motion {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// What is wrong, and the fix.
        message: Problem,
    },
    /// A value no model test can give (it would overflow the fits).
    #[error("{path}:{line} (run `{run}`), column `{column}`: {value} {unit} is beyond ±{limit} {unit}, more than any ship or model test gives; fix: {fix}", fix = self.fix_text())]
    OutOfRange {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// 1-based line.
        line: usize,
        /// Column.
        column: String,
        /// The value in SI, as text for people.
        value: String,
        /// Its SI unit.
        unit: String,
        /// The bound, as text.
        limit: String,
    },
    /// Time goes backwards.
    #[error("{path}:{line} (run `{run}`), column `{column}`: time {value} s follows {previous} s; time must increase; fix: {fix}", fix = self.fix_text())]
    TimeNotIncreasing {
        /// File.
        path: PathBuf,
        /// Run.
        run: String,
        /// Line.
        line: usize,
        /// Column.
        column: String,
        /// This time \[s\].
        value: f64,
        /// Previous time \[s\].
        previous: f64,
    },
}

impl IngestError {
    /// What to do, as data (None: the error has no fix to offer, an unreadable or
    /// malformed manifest says where it failed and the cause).
    pub fn fix(&self) -> Option<String> {
        match self {
            IngestError::ManifestIo { .. } | IngestError::ManifestJson { .. } => None,
            IngestError::Manifest { fix, .. } | IngestError::Table { fix, .. } => Some(fix.clone()),
            IngestError::RecordIo { .. } => Some("check `file` in the manifest".into()),
            IngestError::RecordParse { message, .. } | IngestError::Motion { message, .. } => {
                message.fix.clone()
            }
            IngestError::MissingColumn { role, .. } => {
                Some(format!("set `columns.{role}` in the manifest to one of them"))
            }
            IngestError::BadCell { .. } => Some("repair or remove that row".into()),
            IngestError::UnknownChannel { name, .. } => Some(format!(
                "name one of them (a name with spaces or operators in backticks), or define `{name}` in `channels`"
            )),
            IngestError::OutOfRange { .. } => Some(
                "check the column's unit (`units` in the manifest) or repair the row".into(),
            ),
            IngestError::TimeNotIncreasing { .. } => {
                Some("sort the record or remove the out-of-order rows".into())
            }
        }
    }

    /// The fix of a variant that always has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl Explain for IngestError {
    fn kind(&self) -> &'static str {
        "ingest"
    }

    fn facts(&self) -> Facts {
        let file = |p: &std::path::Path| Some(p.display().to_string());
        let mut f = Facts {
            fix: self.fix(),
            ..Facts::default()
        };
        match self {
            IngestError::ManifestIo { path, .. } => f.file = file(path),
            IngestError::ManifestJson {
                path, line, column, ..
            } => {
                f.file = file(path);
                f.row = Some(*line);
                f.column = Some(column.to_string());
            }
            IngestError::Manifest {
                path,
                run,
                field,
                value,
                ..
            } => {
                f.file = file(path);
                f.run.clone_from(run);
                f.column = Some(field.clone());
                f.value.clone_from(value);
            }
            IngestError::RecordIo { path, run, .. }
            | IngestError::RecordParse { path, run, .. }
            | IngestError::Motion { path, run, .. } => {
                f.file = file(path);
                f.run = Some(run.clone());
            }
            IngestError::MissingColumn {
                path, run, column, ..
            }
            | IngestError::UnknownChannel {
                path,
                run,
                name: column,
                ..
            } => {
                f.file = file(path);
                f.run = Some(run.clone());
                f.column = Some(column.clone());
            }
            IngestError::BadCell {
                path,
                run,
                line,
                column,
                value,
                unit,
            }
            | IngestError::OutOfRange {
                path,
                run,
                line,
                column,
                value,
                unit,
                ..
            } => cell(&mut f, path, run, *line, column, value.clone(), unit),
            IngestError::Table {
                path,
                line,
                column,
                value,
                ..
            } => {
                f.file = file(path);
                f.row = *line;
                f.column.clone_from(column);
                f.value.clone_from(value);
            }
            IngestError::TimeNotIncreasing {
                path,
                run,
                line,
                column,
                value,
                ..
            } => {
                let v = crate::core::text::num(*value);
                cell(&mut f, path, run, *line, column, v, "s");
            }
        }
        f
    }
}

/// The facts of an error about one cell of a record.
fn cell(
    f: &mut Facts,
    path: &std::path::Path,
    run: &str,
    line: usize,
    column: &str,
    value: String,
    unit: &str,
) {
    f.file = Some(path.display().to_string());
    f.run = Some(run.to_string());
    f.row = Some(line);
    f.column = Some(column.to_string());
    f.value = Some(value);
    f.unit = Some(unit.to_string());
}
