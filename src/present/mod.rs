//! What people read, above [`crate::studies`]: figures ([`plot`]), Tab. 6.2-style
//! tables ([`table`]), documents ([`report`]: HTML, Markdown, LaTeX) and the text and
//! names pdflatex takes ([`latex`]).

pub mod latex;
pub mod plot;
pub mod report;
pub mod table;
