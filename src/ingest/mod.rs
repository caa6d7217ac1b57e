//! Ingest: the campaign manifest (`shared/spec/interfaces.md` §2) and the force records
//! it names, read through polars and turned, at this edge, into plain typed records in
//! ship axes and SI units.
//!
//! Every problem is an [`IngestError`] naming the file, and where it applies the run,
//! row (1-based line of the file), column and value, with what to fix. A manifest with
//! several bad runs reports all of them ([`read_campaign`] returns a list).

use crate::coefficients::Ship;
use crate::core::motion::{Motion, TestKind};
use std::path::PathBuf;

/// File formats of force records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordFormat {
    /// Delimited text with a header line.
    Csv,
    /// Apache Parquet.
    Parquet,
    /// OpenFOAM `forces` output (`force.dat` + `moment.dat`, or `forces.dat`).
    OpenFoam,
    /// STAR-CCM+ monitor export: CSV with headers like
    /// `"Physical Time: Physical Time (s)"`, `"Fy Monitor: Force (N)"`, units in ( ).
    StarCcm,
    /// ANSYS CFX `cfx5mondata` export: CSV with quoted headers like
    /// `"USER POINT,Force Y [ N ]"`, units in \[ \].
    Cfx,
    /// NI TDMS (LabVIEW): channels named `group/channel`.
    Tdms,
    /// MATLAB `.mat`, versions 5, 6 and 7 (compressed): variables, struct fields
    /// (`data.Fy`) and the named columns of matrices.
    Mat,
}

impl RecordFormat {
    /// The manifest's name of the format.
    pub fn name(self) -> &'static str {
        match self {
            RecordFormat::Csv => "csv",
            RecordFormat::Parquet => "parquet",
            RecordFormat::OpenFoam => "openfoam",
            RecordFormat::StarCcm => "starccm",
            RecordFormat::Cfx => "cfx",
            RecordFormat::Tdms => "tdms",
            RecordFormat::Mat => "mat",
        }
    }
}

mod channels;
mod detect;
pub mod free;
mod inspect;
mod manifest;
mod mmg_tests;
pub mod openfoam;
mod records;
mod run;
mod statics;
mod table;
pub mod tank;

pub use channels::{AxisMap, Body, Forces};
pub use detect::{
    detect_format, duplicate_header, header_aliases, header_unit, read_headers, split_header,
    FormatProblem,
};
pub use free::read_free_campaign;
pub use inspect::{bad_omega, inspect, inspect_json, ColumnInfo, Inspection};
pub use manifest::read_campaign;
pub use mmg_tests::MmgTests;
pub use records::read_record;
pub use statics::{StaticKind, StaticOptions, StaticRun};
pub use table::{read_table, read_text_table, DataTable, TextTable};

/// The largest carriage speed read \[m/s\] (no towing tank or CFD ship case is faster).
pub const MAX_SPEED: f64 = 100.0;

/// The largest amplitude ratios read: |û|/U, |v̂|/U (β = 56°) and |r̂|L/U. Beyond them
/// the motion is not a captive test about forward motion.
pub const MAX_AMPLITUDE: [f64; 3] = [0.9, 1.5, 3.0];

/// The smallest amplitude ratio read (|û|/U, |v̂|/U or |r̂|L/U): below it the record
/// holds no measurable response.
pub const MIN_AMPLITUDE: f64 = 1e-6;

/// The largest force \[N\] or moment \[N·m\] a record may hold (a 400 m ship's yaw
/// moment is of order 1e10 N·m).
pub const MAX_ABS_FORCE: f64 = 1e15;

/// The largest time \[s\] a record may hold.
pub const MAX_ABS_TIME: f64 = 1e9;

/// The most periods a run may ask to analyse.
pub const MAX_PERIODS: u64 = 10_000;

/// The frame the record's forces are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Ship axes, moment about the ship-fixed origin.
    Ship,
    /// Solver (earth, carriage-following) axes, moment about the solver origin.
    Solver,
}

/// Column names of a record file.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// Time column.
    pub time: String,
    /// Surge force column.
    pub x: String,
    /// Sway force column.
    pub y: String,
    /// Yaw moment column.
    pub n: String,
    /// The sign each of X, Y, N is read with (−1 where `columns` says `-Fy`).
    pub signs: [f64; 3],
}

/// Factors that turn file values into SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitScale {
    /// Seconds per time unit.
    pub time: f64,
    /// Newton per force unit.
    pub force: f64,
    /// N·m per moment unit.
    pub moment: f64,
    /// Whether the manifest gave the time, force and moment units (else SI, or the
    /// units a CFD header states).
    pub given: [bool; 3],
}

/// One run of a campaign, validated.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Unique id.
    pub id: String,
    /// Configuration label.
    pub config: String,
    /// The prescribed motion (SI).
    pub motion: Motion,
    /// Record file (resolved against the manifest folder).
    pub file: PathBuf,
    /// Its format.
    pub format: RecordFormat,
    /// Every file of the record in the order read: `file` itself, the files of a
    /// list, or the time folders of an OpenFOAM `postProcessing/<name>/` folder in
    /// numeric order.
    pub parts: Vec<PathBuf>,
    /// Ship axes from the record's axes (`axes`).
    pub axes: AxisMap,
    /// The point the record's moment is about \[m, ship axes\] (`moment_point`).
    pub moment_point: Option<[f64; 3]>,
    /// Hydrodynamic forces or dynamometer totals (`forces`).
    pub forces: Forces,
    /// OpenFOAM.com `moment.dat` when not beside `force.dat`.
    pub moment_file: Option<PathBuf>,
    /// Its columns.
    pub columns: Columns,
    /// Its units.
    pub units: UnitScale,
    /// Its frame.
    pub frame: Frame,
    /// Whole periods analysed, ending at the record's end.
    pub periods: usize,
    /// A towing tank's channels, measured motion and zero reading (spec §2
    /// extensions), when the run has them or its file is TDMS or MAT.
    pub tank: Option<tank::TankSpec>,
}

/// A validated campaign.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// Manifest path.
    pub path: PathBuf,
    /// Name.
    pub name: String,
    /// The tested body: the ship, or at model scale (`model`) the model — its Lpp,
    /// mass, inertia, x_G and the tank water's ρ.
    pub ship: Ship,
    /// At model scale: the scale λ and the ship the manifest's `ship` describes.
    pub full_scale: Option<FullScale>,
    /// `rigid_body`, when the manifest asks for one.
    pub rigid_body: Option<crate::coefficients::RigidBody>,
    /// U0 \[m/s\].
    pub reference_speed: f64,
    /// Runs in manifest order.
    pub runs: Vec<RunSpec>,
    /// Static captive runs (`static_table`), in table order.
    pub static_runs: Vec<StaticRun>,
    /// What `static_table` asks of their regression.
    pub static_options: StaticOptions,
}

/// The ship a model-scale campaign stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct FullScale {
    /// λ = Lpp of the ship / Lpp of the model.
    pub scale: f64,
    /// The ship (the manifest's `ship`).
    pub ship: Ship,
}

impl Campaign {
    /// The configuration labels in order of first appearance.
    pub fn configs(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        let all = self.runs.iter().map(|r| &r.config);
        for c in all.chain(self.static_runs.iter().map(|r| &r.config)) {
            if !out.contains(c) {
                out.push(c.clone());
            }
        }
        out
    }

    /// The configuration a command works on: `config` if the campaign has it, else its
    /// only one; the error says which there are and what to give.
    pub fn pick_config(&self, config: Option<&str>) -> Result<String, ConfigError> {
        let configs = self.configs();
        match config {
            Some(c) if configs.iter().any(|x| x == c) => Ok(c.to_string()),
            Some(c) => Err(ConfigError::Unknown {
                config: c.to_string(),
                given: crate::core::text::option_text("config", c),
                configs,
            }),
            None if configs.len() == 1 => Ok(configs[0].clone()),
            None => Err(ConfigError::Unnamed {
                configs,
                option: crate::core::text::option("config"),
            }),
        }
    }
}

/// Why [`Campaign::pick_config`] could not choose a configuration.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// A configuration the campaign does not hold.
    #[error("{given} is not in the campaign; it has {}", .configs.join(", "))]
    Unknown {
        /// The name given.
        config: String,
        /// The option as the front end writes it (`⟨config='NAME'⟩`, rendered by the front end).
        given: String,
        /// The campaign's configurations.
        configs: Vec<String>,
    },
    /// The campaign holds several configurations and none was named.
    #[error("the campaign holds configurations {}: say which the model is with {option}", .configs.join(", "))]
    Unnamed {
        /// The campaign's configurations.
        configs: Vec<String>,
        /// The option that names one, as the front end writes it.
        option: String,
    },
}

/// A force record in ship axes, SI units, strictly increasing time.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time \[s\].
    pub time: Vec<f64>,
    /// X \[N\].
    pub x: Vec<f64>,
    /// Y \[N\].
    pub y: Vec<f64>,
    /// N \[N·m\].
    pub n: Vec<f64>,
    /// Notes made while reading (e.g. repeated time stamps dropped).
    pub warnings: Vec<String>,
    /// The motion the run's motion channels measured (`motion`), with its checks.
    pub measured: Option<tank::MeasuredMotion>,
}

impl Record {
    /// The channel of a force.
    pub fn channel(&self, f: crate::core::terms::Force) -> &[f64] {
        match f {
            crate::core::terms::Force::X => &self.x,
            crate::core::terms::Force::Y => &self.y,
            crate::core::terms::Force::N => &self.n,
        }
    }
}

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
        "{path} (run `{run}`): cannot read the record: {}; fix: check `file` in the manifest",
        crate::core::strict::io_text(source)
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
        /// Reader message.
        message: String,
    },
    /// A mapped column is absent.
    #[error("{path} (run `{run}`): no column `{column}` (for {role}); the file has {available}; fix: set `columns.{role}` in the manifest to one of them")]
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
    #[error("{path}:{line} (run `{run}`), column `{column}`: `{value}` is not a finite number [{unit}]; fix: repair or remove that row")]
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
    #[error("{path} (run `{run}`): no channel `{name}` (in `{role}`){nearest}; the file has {available}; fix: name one of them (a name with spaces or operators in backticks), or define `{name}` in `channels`")]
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
        message: String,
    },
    /// A value no model test can give (it would overflow the fits).
    #[error("{path}:{line} (run `{run}`), column `{column}`: {value} {unit} is beyond ±{limit} {unit}, more than any ship or model test gives; fix: check the column's unit (`units` in the manifest) or repair the row")]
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
    #[error("{path}:{line} (run `{run}`), column `{column}`: time {value} s follows {previous} s; time must increase; fix: sort the record or remove the out-of-order rows")]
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
