//! A validated campaign: its runs ([`RunSpec`]) and the force records read from them
//! ([`Record`]).

use crate::coefficients::Ship;
use crate::core::motion::Motion;
use crate::ingest::formats::list::RecordFormat;
use crate::ingest::formats::reader::Source;
use crate::ingest::layout::{AxisMap, Columns, Forces, Frame, UnitScale};
use crate::ingest::statics::{StaticOptions, StaticRun};
use crate::ingest::tank::measured::MeasuredMotion;
use crate::ingest::tank::spec::TankSpec;
use std::path::PathBuf;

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
    pub tank: Option<TankSpec>,
}

impl RunSpec {
    /// What the run's format reader is given.
    pub fn source(&self) -> Source {
        Source {
            id: self.id.clone(),
            file: self.file.clone(),
            moment_file: self.moment_file.clone(),
            columns: self.columns.clone(),
            units: self.units,
        }
    }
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
    ///
    /// # Errors
    /// [`ConfigError`] when `config` names no configuration of the campaign, or none is named and it has several.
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
    pub measured: Option<MeasuredMotion>,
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
