//! The fields of pmm's errors as data, for front ends that carry them further than a
//! message: the Python package raises exceptions with these attributes.
//!
//! Every stage's error is a typed enum whose message already names the file, the row,
//! the column, the value and the fix. [`fields`] reads those out of the variants that
//! hold them (looking through wrapping errors such as [`IdentifyError::Ingest`]); the
//! fix of a variant that keeps it only in its message is the text after `; fix: `, the
//! one way every pmm message writes it.
//!
//! ```
//! use pmm::coefficients::CoefficientFile;
//! let e = CoefficientFile::read(std::path::Path::new("no/such.coefficients.json")).unwrap_err();
//! let f = pmm::front::error::fields(&e);
//! assert_eq!(f.kind, "coefficients");
//! assert_eq!(f.file.as_deref(), Some("no/such.coefficients.json"));
//! ```

use crate::coefficients::CoefficientError;
use crate::identify::IdentifyError;
use crate::ingest::IngestError;
use crate::simulate::setup::SetupError;
use crate::simulate::SimError;
use crate::studies::uncertainty::UncertaintyError;
use std::path::Path;

/// What an error says, field by field (None where the error does not concern one).
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct ErrorFields {
    /// The stage: `ingest`, `identify`, `coefficients`, `setup`, `simulate`,
    /// `uncertainty`, `merge`, `sensitivity`, `reduce`, `write` or `other`.
    pub kind: &'static str,
    /// The whole message, as the CLI prints it.
    pub message: String,
    /// The file concerned.
    pub file: Option<String>,
    /// The run id.
    pub run: Option<String>,
    /// The 1-based line of the file (header = 1).
    pub row: Option<usize>,
    /// The column (or manifest field).
    pub column: Option<String>,
    /// The offending value, as text.
    pub value: Option<String>,
    /// The value's unit.
    pub unit: Option<String>,
    /// What to do.
    pub fix: Option<String>,
}

fn path(p: &Path) -> Option<String> {
    Some(p.display().to_string())
}

/// The fix a message gives after `; fix: ` (or at its start after `fix: `).
fn fix_of(message: &str) -> Option<String> {
    message
        .split_once("; fix: ")
        .map(|(_, f)| f)
        .or_else(|| message.strip_prefix("fix: "))
        .map(|f| f.trim().to_string())
}

/// The fields of an error about one cell of a record.
fn cell(
    f: &mut ErrorFields,
    p: &Path,
    run: &str,
    line: usize,
    column: &str,
    value: String,
    unit: &str,
) {
    f.file = path(p);
    f.run = Some(run.to_string());
    f.row = Some(line);
    f.column = Some(column.to_string());
    f.value = Some(value);
    f.unit = Some(unit.to_string());
}

/// The fields of an ingest error.
fn ingest(e: &IngestError, f: &mut ErrorFields) {
    f.kind = "ingest";
    match e {
        IngestError::ManifestIo { path: p, .. } => f.file = path(p),
        IngestError::ManifestJson {
            path: p,
            line,
            column,
            ..
        } => {
            f.file = path(p);
            f.row = Some(*line);
            f.column = Some(column.to_string());
        }
        IngestError::Manifest {
            path: p,
            run,
            field,
            value,
            fix,
            ..
        } => {
            f.file = path(p);
            f.run.clone_from(run);
            f.column = Some(field.clone());
            f.value.clone_from(value);
            f.fix = Some(fix.clone());
        }
        _ => record(e, f),
    }
}

/// The fields of an ingest error about a record.
fn record(e: &IngestError, f: &mut ErrorFields) {
    match e {
        IngestError::RecordIo { path: p, run, .. }
        | IngestError::RecordParse { path: p, run, .. }
        | IngestError::Motion { path: p, run, .. } => {
            f.file = path(p);
            f.run = Some(run.clone());
        }
        IngestError::MissingColumn {
            path: p,
            run,
            column,
            ..
        }
        | IngestError::UnknownChannel {
            path: p,
            run,
            name: column,
            ..
        } => {
            f.file = path(p);
            f.run = Some(run.clone());
            f.column = Some(column.clone());
        }
        IngestError::BadCell {
            path: p,
            run,
            line,
            column,
            value,
            unit,
        }
        | IngestError::OutOfRange {
            path: p,
            run,
            line,
            column,
            value,
            unit,
            ..
        } => cell(f, p, run, *line, column, value.clone(), unit),
        IngestError::Table {
            path: p,
            line,
            column,
            value,
            fix,
            ..
        } => {
            f.file = path(p);
            f.row = *line;
            f.column.clone_from(column);
            f.value.clone_from(value);
            f.fix = Some(fix.clone());
        }
        IngestError::TimeNotIncreasing {
            path: p,
            run,
            line,
            column,
            value,
            ..
        } => cell(
            f,
            p,
            run,
            *line,
            column,
            crate::core::text::num(*value),
            "s",
        ),
        #[allow(unreachable_patterns)]
        _ => {}
    }
}

fn coefficients(e: &CoefficientError, f: &mut ErrorFields) {
    f.kind = "coefficients";
    match e {
        CoefficientError::Io { path: p, .. } | CoefficientError::Json { path: p, .. } => {
            f.file = path(p)
        }
        CoefficientError::Invalid { path: p, fix, .. } => {
            f.file = path(p);
            f.fix = Some(fix.clone());
        }
    }
}

/// The fields of a simulation error: its fix a field of the variant, not a part of the
/// text.
fn simulate(e: &SimError, f: &mut ErrorFields) {
    f.kind = "simulate";
    match e {
        SimError::Options { fix, .. } => f.fix = Some(fix.clone()),
        SimError::Table(inner) => ingest(inner, f),
        SimError::Mmg { file, source } => {
            f.file = Some(file.clone());
            f.fix = Some(source.fix.clone());
        }
        SimError::Tunnel { file, source } => {
            f.file = Some(file.clone());
            if let crate::devices::tunnel::TunnelError::Value { fix, .. } = source {
                f.fix = Some(fix.clone());
            }
        }
        SimError::Merge(_)
        | SimError::NoMass
        | SimError::NonlinearAcceleration(_)
        | SimError::SingularMass { .. }
        | SimError::NoTrim(_)
        | SimError::Diverged { .. } => {}
    }
    f.kind = "simulate";
}

/// The fields of any error pmm's library returns; other errors give their message
/// and `kind` `other`.
pub fn fields(e: &(dyn std::error::Error + 'static)) -> ErrorFields {
    let mut f = ErrorFields {
        kind: "other",
        message: e.to_string(),
        ..ErrorFields::default()
    };
    if let Some(e) = e.downcast_ref::<IngestError>() {
        ingest(e, &mut f);
    } else if let Some(e) = e.downcast_ref::<IdentifyError>() {
        f.kind = "identify";
        match e {
            IdentifyError::Ingest(inner) => ingest(inner, &mut f),
            IdentifyError::Fit { run, file, .. } => {
                f.file = path(file);
                f.run = Some(run.clone());
            }
            IdentifyError::MissingPureRuns { run, .. } => f.run = Some(run.clone()),
            _ => {}
        }
        f.kind = "identify";
    } else if let Some(e) = e.downcast_ref::<CoefficientError>() {
        coefficients(e, &mut f);
    } else if let Some(e) = e.downcast_ref::<SetupError>() {
        f.kind = "setup";
        match e {
            SetupError::Coefficients(inner) => coefficients(inner, &mut f),
            SetupError::Schedule(inner) => simulate(inner, &mut f),
            SetupError::Options(_) => {}
        }
        f.kind = "setup";
    } else if let Some(e) = e.downcast_ref::<SimError>() {
        simulate(e, &mut f);
    } else if let Some(e) = e.downcast_ref::<UncertaintyError>() {
        match e {
            UncertaintyError::Sim(inner) => simulate(inner, &mut f),
            UncertaintyError::Config(crate::ingest::ConfigError::Unknown { config, .. }) => {
                f.value = Some(config.clone());
            }
            UncertaintyError::Campaign(v) => {
                if let Some(IdentifyError::Ingest(inner)) = v.first() {
                    ingest(inner, &mut f);
                }
            }
            _ => {}
        }
        f.kind = "uncertainty";
    } else if e.is::<crate::coefficients::MergeError>() {
        f.kind = "merge";
    } else if e.is::<crate::studies::sensitivity::SensitivityError>() {
        f.kind = "sensitivity";
    } else if e.is::<crate::studies::reduce::ReduceError>() {
        f.kind = "reduce";
    } else if let Some(w) = e.downcast_ref::<crate::coefficients::WriteError>() {
        f.kind = "write";
        f.file = path(&w.path);
    }
    if f.fix.is_none() {
        f.fix = fix_of(&f.message);
    }
    f
}

#[cfg(test)]
mod tests {

    use crate::front::error::{fields, IdentifyError, IngestError, SetupError, SimError};
    #[test]
    fn a_bad_cell_gives_every_field() {
        let e = IngestError::BadCell {
            path: "runs/a.csv".into(),
            run: "sway1".into(),
            line: 12,
            column: "Y".into(),
            value: "abc".into(),
            unit: "N".into(),
        };
        let f = fields(&IdentifyError::Ingest(e));
        assert_eq!(f.kind, "identify");
        assert_eq!(f.file.as_deref(), Some("runs/a.csv"));
        assert_eq!(f.run.as_deref(), Some("sway1"));
        assert_eq!(f.row, Some(12));
        assert_eq!(f.column.as_deref(), Some("Y"));
        assert_eq!(f.value.as_deref(), Some("abc"));
        assert_eq!(f.unit.as_deref(), Some("N"));
        assert_eq!(f.fix.as_deref(), Some("repair or remove that row"));
    }

    #[test]
    fn the_fix_is_read_from_the_message_where_no_field_holds_it() {
        let f = fields(&SimError::NoMass);
        assert_eq!(f.kind, "simulate");
        assert!(f.fix.unwrap().starts_with("add them"));
        assert_eq!(fields(&SetupError::Options("x".into())).fix, None);
    }
}
