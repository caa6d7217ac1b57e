//! What people read, above [`crate::studies`]: figures ([`plot`]), Tab. 6.2-style
//! tables ([`table`]), documents ([`report`]: HTML, Markdown, LaTeX) and the text and
//! names pdflatex takes ([`latex`]); a free-running validation written whole
//! ([`validation`]).

pub mod latex;
pub mod plot;
pub mod report;
pub mod table;
pub mod validation;
