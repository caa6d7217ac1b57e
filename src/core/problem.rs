//! Errors as data: a problem and its fix as two fields ([`Problem`]), and the one trait
//! every stage's error answers ([`Explain`]) so that a front end reads the file, the
//! row, the column, the value, the unit and the fix of any error without parsing its
//! message or knowing its type.
//!
//! A message for people still reads `…; fix: …`: the error's `Display` writes the fix
//! field there, in one place per error type.
//!
//! ```
//! use pmm::core::problem::{Explain, Problem};
//! let p = Problem::new("3 columns", "name 7");
//! assert_eq!(p.to_string(), "3 columns; fix: name 7");
//! assert_eq!(p.fix.as_deref(), Some("name 7"));
//! assert_eq!(Problem::from("unreadable").to_string(), "unreadable");
//! ```

use std::path::Path;

/// A problem in words and, where there is one, what to do about it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Problem {
    /// What is wrong.
    pub what: String,
    /// What to do (None: the problem carries no fix of its own; the error that wraps it
    /// may give one).
    pub fix: Option<String>,
}

impl Problem {
    /// A problem with its fix.
    pub fn new(what: impl Into<String>, fix: impl Into<String>) -> Self {
        Problem {
            what: what.into(),
            fix: Some(fix.into()),
        }
    }

    /// The problem with `fix` where it has none of its own.
    pub fn or_fix(self, fix: &str) -> Self {
        Problem {
            fix: self.fix.or_else(|| Some(fix.to_string())),
            ..self
        }
    }

    /// The problem and its fix, `fix` where it has none: the two fields of a
    /// variant that always gives one.
    pub fn split(self, fix: &str) -> (String, String) {
        let fix = self.fix.unwrap_or_else(|| fix.to_string());
        (self.what, fix)
    }

    /// The same problem with its words changed by `f` (a context put before them).
    pub fn map(self, f: impl FnOnce(String) -> String) -> Self {
        Problem {
            what: f(self.what),
            fix: self.fix,
        }
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.fix {
            Some(fix) => write!(f, "{}; fix: {fix}", self.what),
            None => f.write_str(&self.what),
        }
    }
}

impl std::error::Error for Problem {}

impl From<String> for Problem {
    fn from(what: String) -> Self {
        Problem { what, fix: None }
    }
}

impl From<&str> for Problem {
    fn from(what: &str) -> Self {
        Problem::from(what.to_string())
    }
}

/// What an error says, field by field (None where it does not concern one).
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct Facts {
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

impl Facts {
    /// Facts naming only the file.
    pub fn file(p: &Path) -> Self {
        Facts {
            file: Some(p.display().to_string()),
            ..Facts::default()
        }
    }

    /// Facts naming only the fix.
    pub fn fix(fix: Option<&str>) -> Self {
        Facts {
            fix: fix.map(str::to_string),
            ..Facts::default()
        }
    }

    /// These facts with `fix` where they have none.
    pub fn with_fix(self, fix: Option<&str>) -> Self {
        Facts {
            fix: self.fix.or_else(|| fix.map(str::to_string)),
            ..self
        }
    }
}

/// The one trait a front end reads every error of pmm's stages by.
pub trait Explain: std::error::Error {
    /// The stage: `ingest`, `identify`, `coefficients`, `setup`, `simulate`,
    /// `uncertainty`, `merge`, `sensitivity`, `reduce`, `write`, `plan`, `folder`…
    fn kind(&self) -> &'static str;

    /// The file, run, row, column, value, unit and fix the error concerns.
    fn facts(&self) -> Facts;
}

impl Explain for Problem {
    fn kind(&self) -> &'static str {
        "other"
    }

    fn facts(&self) -> Facts {
        Facts::fix(self.fix.as_deref())
    }
}
