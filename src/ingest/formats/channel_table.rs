//! The channels of one record file, by name, as the file holds them (file units):
//! what the TDMS and MAT readers return, and what a CSV or Parquet record's mapped
//! columns become on a tank run.

/// TDMS waveform timing of a channel: sample `i` is at `start + i·increment` \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waveform {
    /// `wf_start_offset` \[s\].
    pub start: f64,
    /// `wf_increment` \[s\].
    pub increment: f64,
}

/// Named numeric channels of a record file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChannelTable {
    /// Channel names (`group/channel` in TDMS, `var` or `struct.field` in MAT).
    pub names: Vec<String>,
    /// Their values, one vector a channel.
    pub columns: Vec<Vec<f64>>,
    /// TDMS waveform timing, where the channel has it.
    pub waveform: Vec<Option<Waveform>>,
    /// The 1-based file line of sample 0 for text files (2 below a header); None for
    /// binary files, whose samples are named by number.
    pub first_line: Option<usize>,
    /// What the file holds that is not a numeric channel (text, a matrix whose
    /// columns are not named, a struct array), described for people.
    pub other: Vec<String>,
}

impl ChannelTable {
    /// The channel `name`.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.index(name).map(|i| self.columns[i].as_slice())
    }

    /// The position of channel `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Adds a channel (file order).
    pub fn push(&mut self, name: String, values: Vec<f64>, waveform: Option<Waveform>) {
        self.names.push(name);
        self.columns.push(values);
        self.waveform.push(waveform);
    }

    /// Where sample `i` is, for messages: `line 17` or `sample 16`.
    pub fn place(&self, i: usize) -> String {
        match self.first_line {
            Some(l) => format!("line {}", i + l),
            None => format!("sample {}", i + 1),
        }
    }
}

/// Why a record file of a tank format (TDMS, MAT) cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{problem}")]
pub struct TankFileError {
    /// The format's name (`TDMS`, `MAT`, or the record's format when it is not one).
    pub format: &'static str,
    /// What is wrong and where (byte offsets, variable and channel names), and the fix
    /// where there is one.
    pub problem: crate::core::problem::Problem,
}
