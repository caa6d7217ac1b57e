//! The one list of record formats: [`RecordFormat`] has a variant per format module,
//! and every question about a format (its words, how a file is told to be of it, its
//! readers) goes through the methods the list makes, so adding a format is its module
//! and one line here (the compiler checks that it implements every part of
//! [`RecordReader`]). Detection asks the formats in list order.

use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::formats::reader::{
    Columns4, RecordReader, Source, TankChannels, View, ViewError, Wanted,
};
use std::path::{Path, PathBuf};

macro_rules! formats {
    (fallback: $fallback:ident; $($(#[$doc:meta])* $variant:ident($kind:path),)*) => {
        /// File formats of force records.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum RecordFormat {
            $($(#[$doc])* $variant,)*
        }

        impl RecordFormat {
            /// Every format, in the list's order.
            pub const ALL: &'static [RecordFormat] = &[$(RecordFormat::$variant,)*];

            /// The format a text file with a header line is when no other claims it.
            pub const FALLBACK: RecordFormat = RecordFormat::$fallback;

            /// The manifest's words for the format (the first is its name).
            pub fn words(self) -> &'static [&'static str] {
                match self {
                    $(RecordFormat::$variant => <$kind>::WORDS,)*
                }
            }

            /// Its name for people (`STAR-CCM+`).
            pub fn label(self) -> &'static str {
                match self {
                    $(RecordFormat::$variant => <$kind>::LABEL,)*
                }
            }

            /// File names that are of this format whatever they hold.
            pub fn file_names(self) -> &'static [&'static str] {
                match self {
                    $(RecordFormat::$variant => <$kind>::FILE_NAMES,)*
                }
            }

            /// Extensions that are of this format.
            pub fn extensions(self) -> &'static [&'static str] {
                match self {
                    $(RecordFormat::$variant => <$kind>::EXTENSIONS,)*
                }
            }

            /// How it carries a tank's channels.
            pub fn tank(self) -> TankChannels {
                match self {
                    $(RecordFormat::$variant => <$kind>::TANK,)*
                }
            }

            /// Whether its record may restart (later samples replacing earlier ones).
            pub fn restarts(self) -> bool {
                match self {
                    $(RecordFormat::$variant => <$kind>::RESTARTS,)*
                }
            }

            /// Whether its record states the point its moment is about.
            pub fn states_moment_point(self) -> bool {
                match self {
                    $(RecordFormat::$variant => <$kind>::STATES_MOMENT_POINT,)*
                }
            }

            /// Whether a tank run's time may come from its channels' own timing.
            pub fn own_timing(self) -> bool {
                match self {
                    $(RecordFormat::$variant => <$kind>::OWN_TIMING,)*
                }
            }

            /// The fuzz harness's record file name and run keys for it.
            pub fn fuzz(self) -> (&'static str, &'static str) {
                match self {
                    $(RecordFormat::$variant => <$kind>::FUZZ,)*
                }
            }

            /// A valid record of this format for the fuzz harness, when it has one.
            pub fn fuzz_seed(self, root: &Path, sway: &str) -> Option<Vec<u8>> {
                match self {
                    $(RecordFormat::$variant => <$kind>::fuzz_seed(root, sway),)*
                }
            }

            /// Whether the file's first bytes are this format's.
            pub fn by_magic(self, head: &[u8]) -> bool {
                match self {
                    $(RecordFormat::$variant => <$kind>::by_magic(head),)*
                }
            }

            /// Whether a text file's first line is this format's whatever it holds.
            pub fn by_first_line(self, first: &str) -> bool {
                match self {
                    $(RecordFormat::$variant => <$kind>::by_first_line(first),)*
                }
            }

            /// How surely a header line of names is this format's (0: not).
            pub fn by_header(self, headers: &[String]) -> u8 {
                match self {
                    $(RecordFormat::$variant => <$kind>::by_header(headers),)*
                }
            }

            /// The four mapped columns of a record in SI.
            ///
            /// # Errors
            /// [`IngestError`]: see [`RecordReader::forces`].
            pub fn forces(self, source: &Source) -> Result<Columns4, IngestError> {
                match self {
                    $(RecordFormat::$variant => <$kind>::forces(source),)*
                }
            }

            /// A tank run's channels in file units.
            ///
            /// # Errors
            /// [`IngestError`]: see [`RecordReader::channels`].
            pub fn channels(self, source: &Source, wanted: Wanted) -> Result<ChannelTable, IngestError> {
                match self {
                    $(RecordFormat::$variant => <$kind>::channels(source, wanted),)*
                }
            }

            /// Every column of a record's files, for `pmm inspect`.
            ///
            /// # Errors
            /// [`IngestError`] made by `err`: see [`RecordReader::view`].
            pub fn view(
                self,
                files: &[PathBuf],
                matrices: &[(String, Vec<String>)],
                err: ViewError,
            ) -> Result<View, IngestError> {
                match self {
                    $(RecordFormat::$variant => <$kind>::view(files, matrices, err),)*
                }
            }
        }
    };
}

formats! {
    fallback: Csv;
    /// Delimited text with a header line.
    Csv(crate::ingest::formats::csv::Csv),
    /// Apache Parquet.
    Parquet(crate::ingest::formats::parquet::Parquet),
    /// OpenFOAM `forces` output (`force.dat` + `moment.dat`, or `forces.dat`).
    OpenFoam(crate::ingest::formats::openfoam::OpenFoam),
    /// STAR-CCM+ monitor export: CSV with headers like
    /// `"Physical Time: Physical Time (s)"`, `"Fy Monitor: Force (N)"`, units in ( ).
    StarCcm(crate::ingest::formats::starccm::StarCcm),
    /// ANSYS CFX `cfx5mondata` export: CSV with quoted headers like
    /// `"USER POINT,Force Y [ N ]"`, units in \[ \].
    Cfx(crate::ingest::formats::cfx::Cfx),
    /// NI TDMS (LabVIEW): channels named `group/channel`.
    Tdms(crate::ingest::formats::tdms::Tdms),
    /// MATLAB `.mat`, versions 5, 6 and 7 (compressed): variables, struct fields
    /// (`data.Fy`) and the named columns of matrices.
    Mat(crate::ingest::formats::mat::Mat),
}

impl RecordFormat {
    /// The manifest's name of the format.
    pub fn name(self) -> &'static str {
        self.words()[0]
    }

    /// The format a manifest's word names (any of its words).
    pub fn from_word(word: &str) -> Option<RecordFormat> {
        Self::ALL
            .iter()
            .copied()
            .find(|f| f.words().contains(&word))
    }

    /// The formats' names (or their labels, `people`) for a message: `csv, parquet
    /// or mat` (`last`: the word before the last one), those `which` keeps.
    pub fn list(people: bool, last: &str, which: &dyn Fn(RecordFormat) -> bool) -> String {
        let names: Vec<&str> = Self::ALL
            .iter()
            .copied()
            .filter(|f| which(*f))
            .map(|f| if people { f.label() } else { f.name() })
            .collect();
        match names.split_last() {
            None => String::new(),
            Some((l, [])) => l.to_string(),
            Some((l, rest)) => format!("{} {last} {l}", rest.join(", ")),
        }
    }

    /// The format a file's name names (its file name, else its extension), when one
    /// does.
    pub fn by_name(name: Option<&str>, extension: Option<&str>) -> Option<RecordFormat> {
        Self::ALL.iter().copied().find(|f| {
            name.is_some_and(|n| f.file_names().contains(&n))
                || extension.is_some_and(|e| f.extensions().contains(&e))
        })
    }
}
