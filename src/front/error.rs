//! The fields of pmm's errors as data, for front ends that carry them further than a
//! message: the Python package raises exceptions with these attributes.
//!
//! Every stage's error is a typed enum that answers [`Explain`]: its stage, and the
//! file, row, column, value, unit and fix it concerns, each a field of a variant (a
//! wrapping error such as [`crate::identify::IdentifyError::Ingest`] answers with the one it wraps).
//! [`fields`] reads them through that one trait: no message is parsed, no type is
//! guessed.
//!
//! ```
//! use pmm::coefficients::CoefficientFile;
//! let e = CoefficientFile::read(std::path::Path::new("no/such.coefficients.json")).unwrap_err();
//! let f = pmm::front::error::fields(&e);
//! assert_eq!(f.kind, "coefficients");
//! assert_eq!(f.facts.file.as_deref(), Some("no/such.coefficients.json"));
//! ```

pub use crate::core::problem::Explain;
#[cfg(test)]
use crate::identify::IdentifyError;

/// What an error says: its stage, its message, and its facts (each None where the
/// error does not concern one), serialized side by side.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct ErrorFields {
    /// The stage: `ingest`, `identify`, `coefficients`, `setup`, `simulate`,
    /// `uncertainty`, `merge`, `sensitivity`, `reduce`, `write`, `folder`, `plan`,
    /// `free` or `other`.
    pub kind: &'static str,
    /// The whole message, as the CLI prints it.
    pub message: String,
    /// The file, run, row, column, value, unit and fix.
    #[serde(flatten)]
    pub facts: crate::core::problem::Facts,
}

/// The fields of any error pmm's library returns.
pub fn fields(e: &dyn Explain) -> ErrorFields {
    ErrorFields {
        kind: e.kind(),
        message: e.to_string(),
        facts: e.facts(),
    }
}

#[cfg(test)]
mod tests {

    use crate::front::error::{fields, IdentifyError};
    use crate::ingest::IngestError;
    use crate::simulate::setup::SetupError;
    use crate::simulate::SimError;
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
        assert_eq!(f.facts.file.as_deref(), Some("runs/a.csv"));
        assert_eq!(f.facts.run.as_deref(), Some("sway1"));
        assert_eq!(f.facts.row, Some(12));
        assert_eq!(f.facts.column.as_deref(), Some("Y"));
        assert_eq!(f.facts.value.as_deref(), Some("abc"));
        assert_eq!(f.facts.unit.as_deref(), Some("N"));
        assert_eq!(f.facts.fix.as_deref(), Some("repair or remove that row"));
    }

    #[test]
    fn the_fix_is_a_field_of_the_variant() {
        let f = fields(&SimError::NoMass);
        assert_eq!(f.kind, "simulate");
        assert!(f.facts.fix.unwrap().starts_with("add them"));
        assert_eq!(fields(&SetupError::Options("x".into())).facts.fix, None);
    }
}
