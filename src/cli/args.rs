//! Flags shared by several commands: the simulator's (maneuver, steering gear, azimuth
//! thruster modes) and the output formats; and the model files they act on.

use crate::cli::{flag, CliError};
use clap::ValueEnum;
use pmm::coefficients::CoefficientFile;
use pmm::simulate::setup::Word;
pub use pmm::simulate::setup::{ManeuverKind, Side};
use pmm::simulate::Integrator;
use std::path::PathBuf;

/// The parser of a flag whose value is one of the library's words
/// ([`pmm::simulate::setup::Word`]): the package reads the same words.
pub fn word<T: Word + Send + Sync>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(T::WORDS.iter().map(|(w, _)| *w))
        .try_map(|w: String| T::from_word(&w).ok_or(format!("write {}", T::choices())))
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    Table,
    Csv,
    Markdown,
    Json,
    Latex,
}

/// The maneuver and steering options of `pmm simulate`.
#[derive(clap::Args)]
pub struct SimArgs {
    /// turning (default), zigzag, schedule, crab (from rest, sideways to --side: the
    /// azimuth thrusters abeam, the heading held by the tunnel thruster; needs a
    /// `low_speed` file, e.g. fixtures/osv-sim/low-speed.coefficients.json), spiral
    /// (Dieudonné's steps of δ and the reverse spiral's steady turns) or pullout. With
    /// --measured, the record's maneuver unless this, --rudder or --heading is given.
    #[arg(long, value_parser = word::<ManeuverKind>())]
    pub maneuver: Option<ManeuverKind>,
    /// Rudder angle [deg] of the turning circle or zig-zag (default 35), the spiral's
    /// largest step (default 25) or the pull-out's turn (default 20), to the side of
    /// --side; a negative angle turns to the other side (δ > 0 is rudder to port).
    #[arg(long, allow_negative_numbers = true)]
    pub rudder: Option<f64>,
    /// Heading change [deg] that reverses the zig-zag rudder.
    #[arg(long, allow_negative_numbers = true)]
    pub heading: Option<f64>,
    /// Side of the turn (of the first rudder of a zig-zag, of the crab).
    #[arg(long, value_parser = word::<Side>(), default_value = "starboard")]
    pub side: Side,
    /// Period [s] of the crab's heading loop (critically damped).
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub heading_period: f64,
    /// The spiral's rudder step [deg]; inside ±step it steps every degree.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub rudder_step: f64,
    /// How long the spiral holds each angle and the pull-out each phase [s] (default:
    /// 25 L/U0); the run lasts its steps × this, not --duration.
    #[arg(long, allow_negative_numbers = true)]
    pub hold: Option<f64>,
    /// Schedule CSV with columns t [s], delta [deg] (positive to port).
    #[arg(long)]
    pub commands: Option<PathBuf>,
    /// Time step [s] of rk4 or euler; with the adaptive integrator, the output step
    /// unless --output-step is given.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub step: f64,
    /// The adaptive integrator's output step [s]: trajectory.csv holds the states at
    /// its multiples, sampled from the dense output (default: --step).
    #[arg(long, allow_negative_numbers = true)]
    pub output_step: Option<f64>,
    /// Duration after execute [s] (at most 2,000,000 steps).
    #[arg(long, default_value_t = 900.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Integrator: adaptive (Dormand–Prince 5(4) with error control and events), rk4 or
    /// euler (fixed steps of --step).
    #[arg(long, value_parser = word::<Integrator>(), default_value = "adaptive")]
    pub integrator: Integrator,
    /// The adaptive integrator's relative tolerance.
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub rtol: f64,
    /// The adaptive integrator's absolute tolerance, dimensionless (× L for positions,
    /// × U0 for velocities, × U0/L for the yaw rate, × 1 for angles).
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub atol: f64,
    /// Start at u = U0, v = 0, δ = 0 instead of the straight-course equilibrium.
    #[arg(long)]
    pub no_trim: bool,
    /// Start from the state U,V,R instead: u and v [m/s], r [deg/s], e.g. `--initial
    /// 1.5,0,0` (the rudder starts at the trim's, or at the schedule's first command).
    #[arg(long, value_parser = triple, allow_hyphen_values = true)]
    pub initial: Option<[f64; 3]>,
    /// Largest rudder angle [deg] (default: the model's, else 35).
    #[arg(long, allow_negative_numbers = true)]
    pub max_rudder: Option<f64>,
    /// Largest rudder rate [deg/s] (default: the model's, else 2.32, i.e. 65° in 28 s).
    #[arg(long, allow_negative_numbers = true)]
    pub rudder_rate: Option<f64>,
    /// Rudder lag time constant [s] (default: the model's, else none).
    #[arg(long, allow_negative_numbers = true)]
    pub rudder_lag: Option<f64>,
    /// Azimuth thrusters: leave out the azimuth-speed corrector of Eq. 6.25–6.26.
    #[arg(long)]
    pub no_corrector: bool,
    /// Azimuth thrusters: cross-flow reduction C1,C2 of Eq. 6.27 (e.g. 0.45,0.75; 1,1 for
    /// the full geometric cross-flow).
    #[arg(long, value_parser = pair)]
    pub crossflow: Option<(f64, f64)>,
    /// Azimuth thruster NAME runs as MODE: off, steered or fixed:DEG (repeatable), e.g.
    /// `--thruster starboard=off` for one thruster working.
    #[arg(long = "thruster")]
    pub thruster: Vec<String>,
    /// Tunnel thruster NAME at SETTING from time T [s]: NAME=SETTING[@T] (repeatable),
    /// SETTING a fraction of the rate (1 full, -1 reversed, 0 or off), e.g. `--tunnel
    /// bow=0 --tunnel bow=1@120` switches the bow thruster on at 120 s.
    #[arg(long = "tunnel", allow_hyphen_values = true)]
    pub tunnel: Vec<String>,
    /// Ship data for the coefficient files given: a JSON object like a coefficient
    /// file's `ship` (lpp, rho, mass, izz, xg, beam, draft); its lpp and rho must be
    /// the sets' (`pmm scale` carries a set to another length).
    #[arg(long)]
    pub ship: Option<PathBuf>,
    #[command(flatten)]
    pub body: BodyArgs,
}

/// The body's mass, inertia and centre of gravity (`simulate`: where the files lack
/// them, or to replace them; `scale`: instead of the scaled ones).
#[derive(clap::Args)]
pub struct BodyArgs {
    /// Mass [kg].
    #[arg(long)]
    pub mass: Option<f64>,
    /// Yaw inertia about the origin [kg m²].
    #[arg(long)]
    pub izz: Option<f64>,
    /// x of the centre of gravity [m].
    #[arg(long, allow_negative_numbers = true)]
    pub xg: Option<f64>,
}

/// Reads coefficient files, naming the file in the error.
pub fn read_models(models: &[PathBuf]) -> Result<Vec<CoefficientFile>, CliError> {
    models
        .iter()
        .map(|p| CoefficientFile::read(p).map_err(CliError::from))
        .collect()
}

impl SimArgs {
    /// True when the flags name the maneuver (--maneuver, --rudder or --heading), so
    /// that a measured record's own maneuver is not taken instead.
    pub fn names_maneuver(&self) -> bool {
        self.maneuver.is_some() || self.rudder.is_some() || self.heading.is_some()
    }

    /// The library's set-up of these flags.
    pub fn setup(&self) -> pmm::simulate::setup::Setup {
        use pmm::simulate::setup::Setup;
        Setup {
            maneuver: self.maneuver.unwrap_or(ManeuverKind::Turning),
            rudder: self.rudder.unwrap_or(
                self.maneuver
                    .unwrap_or(ManeuverKind::Turning)
                    .default_rudder(),
            ),
            heading: self.heading,
            side: self.side,
            heading_period: self.heading_period,
            rudder_step: self.rudder_step,
            hold: self.hold,
            commands: self.commands.clone(),
            step: self.step,
            output_step: self.output_step,
            duration: self.duration,
            integrator: self.integrator,
            tolerance: pmm::simulate::Tolerance {
                rtol: self.rtol,
                atol: self.atol,
                ..Default::default()
            },
            no_trim: self.no_trim,
            initial: self.initial,
            max_rudder: self.max_rudder,
            rudder_rate: self.rudder_rate,
            rudder_lag: self.rudder_lag,
            no_corrector: self.no_corrector,
            crossflow: self.crossflow,
            thruster: self.thruster.clone(),
            tunnel: self.tunnel.clone(),
            ship: self.ship.clone(),
            mass: self.body.mass,
            izz: self.body.izz,
            xg: self.body.xg,
        }
    }
}

/// Reads coefficient files and applies the ship and azimuth thruster flags
/// ([`pmm::simulate::setup::Setup::load`]).
pub fn load_models(models: &[PathBuf], a: &SimArgs) -> Result<Vec<CoefficientFile>, CliError> {
    Ok(a.setup().load(models)?)
}

/// The maneuver and run options that the simulator flags give for these files
/// ([`pmm::simulate::setup::Setup::plan`]).
pub fn sim_setup(
    files: &[CoefficientFile],
    a: &SimArgs,
) -> Result<(pmm::simulate::Maneuver, pmm::simulate::RunOptions), CliError> {
    Ok(a.setup().plan(files)?)
}

/// The campaign's configuration a command works on ([`pmm::ingest::Campaign::pick_config`]).
pub fn pick_config(
    campaign: &pmm::ingest::Campaign,
    config: Option<&str>,
) -> Result<String, CliError> {
    campaign
        .pick_config(config)
        .map_err(|e| flag(e.to_string()))
}

/// Three numbers `A,B,C`, each finite.
pub fn triple(s: &str) -> Result<[f64; 3], CliError> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| flag(format!("`{s}`: write three numbers U,V,R")))?;
    match v[..] {
        [a, b, c] if v.iter().all(|x| x.is_finite()) => Ok([a, b, c]),
        _ => Err(flag(format!("`{s}`: write three finite numbers U,V,R"))),
    }
}

/// Two numbers `A,B`.
pub fn pair(s: &str) -> Result<(f64, f64), CliError> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| flag(format!("`{s}`: write two numbers A,B")))?;
    let a: f64 = a
        .trim()
        .parse()
        .map_err(|_| flag(format!("`{a}` is not a number")))?;
    let b: f64 = b
        .trim()
        .parse()
        .map_err(|_| flag(format!("`{b}` is not a number")))?;
    Ok((a, b))
}
