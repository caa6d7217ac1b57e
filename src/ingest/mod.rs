//! Ingest: the campaign manifest (`shared/spec/interfaces.md` §2) and the force records
//! it names, read through polars and turned, at this edge, into plain typed records in
//! ship axes and SI units.
//!
//! Every problem is an [`IngestError`] naming the file, and where it applies the run,
//! row (1-based line of the file), column and value, with what to fix. A manifest with
//! several bad runs reports all of them ([`read_campaign`] returns a list).

mod campaign;
mod channels;
mod context;
mod error;
pub mod formats;
pub mod free;
mod headers;
mod inspect;
mod layout;
mod limits;
mod manifest;
mod records;
mod run;
mod static_mmg;
mod statics;
mod table;
pub mod tank;

pub use campaign::{Campaign, ConfigError, FullScale, Record, RunSpec};
pub use error::IngestError;
pub use formats::openfoam;
pub use formats::{detect_format, FormatProblem, RecordFormat};
pub use free::read_free_campaign;
pub use headers::{duplicate_header, header_aliases, header_unit, read_headers, split_header};
pub use inspect::{
    bad_omega, inspect, inspect_json, inspect_json_with, inspect_with, ColumnInfo, Inspection,
};
pub use layout::{AxisMap, Body, Columns, Forces, Frame, UnitScale};
pub use limits::{
    MAX_ABS_FORCE, MAX_ABS_TIME, MAX_AMPLITUDE, MAX_PERIODS, MAX_SPEED, MIN_AMPLITUDE,
};
pub use manifest::read_campaign;
pub use records::read_record;
pub use static_mmg::MmgTests;
pub use statics::{StaticKind, StaticOptions, StaticRun};
pub use table::{read_table, read_text_table, DataTable, TextTable};
