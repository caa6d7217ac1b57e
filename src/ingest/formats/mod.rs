//! Record formats, one module each, and the list that makes [`RecordFormat`] of them.
//!
//! - [`reader`]: what a format owns ([`RecordReader`]: words, file names, extensions,
//!   magic bytes, header layouts, the force reader, the tank channels reader, the
//!   `pmm inspect` view, its fuzz entry);
//! - [`list`]: the one list; [`detection`]: a file's format, the list asked in order;
//! - [`csv`], [`parquet`], [`openfoam`], [`starccm`], [`cfx`], [`tdms`], [`mat`]: the
//!   formats; `text`, `cfd`, `binary`: what groups of them share;
//!   [`channel_table`]: a file's channels by name.
//!
//! Adding a format is a module implementing [`RecordReader`] and one line in
//! `list.rs`; nothing else names a format.

mod binary;
mod cfd;
pub mod cfx;
pub mod channel_table;
pub mod csv;
pub mod detection;
pub mod list;
pub mod mat;
pub mod openfoam;
pub mod parquet;
pub mod reader;
pub mod starccm;
pub mod tdms;
mod text;

pub use channel_table::{ChannelTable, TankFileError, Waveform};
pub use detection::{detect_format, FormatProblem};
pub use list::RecordFormat;
pub use reader::{Columns4, RecordReader, Source, TankChannels, View, Wanted};
