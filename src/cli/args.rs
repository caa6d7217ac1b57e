//! Flags shared by several commands: the simulator's (maneuver, steering gear, azimuth
//! thruster modes) and the output formats; and the model files they act on.

use crate::cli::{flag, CliError};
use std::path::PathBuf;

use clap::ValueEnum;
use pmm::coefficients::CoefficientFile;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ManeuverKind {
    Turning,
    Zigzag,
    Schedule,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Side {
    Port,
    Starboard,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    Rk4,
    Euler,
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
    /// turning, zigzag or schedule.
    #[arg(long, value_enum, default_value = "turning")]
    pub maneuver: ManeuverKind,
    /// Rudder angle [deg] of the turning circle or zig-zag, to the side of --side; a
    /// negative angle turns to the other side (δ > 0 is rudder to port).
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    pub rudder: f64,
    /// Heading change [deg] that reverses the zig-zag rudder.
    #[arg(long, allow_negative_numbers = true)]
    pub heading: Option<f64>,
    /// Side of the turn (of the first rudder of a zig-zag).
    #[arg(long, value_enum, default_value = "starboard")]
    pub side: Side,
    /// Schedule CSV with columns t [s], delta [deg] (positive to port).
    #[arg(long)]
    pub commands: Option<PathBuf>,
    /// Time step [s].
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub step: f64,
    /// Duration after execute [s] (at most 2,000,000 steps).
    #[arg(long, default_value_t = 900.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    pub integrator: IntegratorArg,
    /// Start at u = U0, v = 0, δ = 0 instead of the straight-course equilibrium.
    #[arg(long)]
    pub no_trim: bool,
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

impl SimArgs {
    /// Positive δ turns to port.
    pub fn side_sign(&self) -> f64 {
        match self.side {
            Side::Port => 1.0,
            Side::Starboard => -1.0,
        }
    }

    /// The rudder angle [rad] with the sign of the side.
    pub fn signed_angle(&self) -> f64 {
        self.side_sign() * self.rudder.to_radians()
    }
}

/// Reads coefficient files, naming the file in the error.
pub fn read_models(models: &[PathBuf]) -> Result<Vec<CoefficientFile>, CliError> {
    models
        .iter()
        .map(|p| CoefficientFile::read(p).map_err(CliError::from))
        .collect()
}

/// `--ship`, `--mass`, `--izz`, `--xg` applied to every file.
fn apply_ship(files: &mut [CoefficientFile], a: &SimArgs) -> Result<(), CliError> {
    if let Some(p) = &a.ship {
        let text = pmm::strict::read_text(p).map_err(|e| {
            flag(format!(
                "--ship {}: cannot read: {}",
                p.display(),
                pmm::strict::io_text(&e)
            ))
        })?;
        let s: pmm::coefficients::Ship = pmm::strict::from_str(&text).map_err(|e| {
            flag(format!(
                "--ship {}: {e}; fix: write a JSON object with lpp, rho and any of mass, izz, xg, beam, draft",
                p.display()
            ))
        })?;
        for f in files.iter_mut() {
            let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
            if !same(s.lpp, f.ship.lpp) || !same(s.rho, f.ship.rho) {
                return Err(flag(format!(
                    "--ship {}: Lpp {} m and ρ {} kg/m³, but `{}` is for Lpp {} m and ρ {} kg/m³; fix: carry the set with `pmm scale --lpp` first",
                    p.display(),
                    pmm::text::num(s.lpp),
                    pmm::text::num(s.rho),
                    f.name,
                    pmm::text::num(f.ship.lpp),
                    pmm::text::num(f.ship.rho)
                )));
            }
            let t = &mut f.ship;
            t.mass = s.mass.or(t.mass);
            t.izz = s.izz.or(t.izz);
            t.xg = s.xg.or(t.xg);
            t.beam = s.beam.or(t.beam);
            t.draft = s.draft.or(t.draft);
        }
    }
    let b = &a.body;
    for (name, v, positive) in [
        ("--mass", b.mass, true),
        ("--izz", b.izz, true),
        ("--xg", b.xg, false),
    ] {
        if let Some(v) = v.filter(|v| !v.is_finite() || (positive && *v <= 0.0)) {
            return Err(flag(format!(
                "{name} {}: give a {}number in SI units",
                pmm::text::num(v),
                if positive { "positive " } else { "finite " }
            )));
        }
    }
    for f in files.iter_mut() {
        f.ship.mass = b.mass.or(f.ship.mass);
        f.ship.izz = b.izz.or(f.ship.izz);
        f.ship.xg = b.xg.or(f.ship.xg);
    }
    Ok(())
}

/// Reads coefficient files and applies the ship and azimuth thruster flags.
pub fn load_models(models: &[PathBuf], a: &SimArgs) -> Result<Vec<CoefficientFile>, CliError> {
    use pmm::coefficients::{AzimuthOptions, ThrusterMode};
    let mut files = read_models(models)?;
    apply_ship(&mut files, a)?;
    let names: Vec<String> = files
        .iter()
        .flat_map(|f| f.azimuth_thrusters.iter().map(|t| t.name.clone()))
        .collect();
    if (a.no_corrector || a.crossflow.is_some() || !a.thruster.is_empty()) && names.is_empty() {
        return Err(flag("--no-corrector, --crossflow and --thruster act on azimuth thruster devices, and no file has `azimuth_thrusters` (e.g. fixtures/osv-sim/thrusters.coefficients.json)"));
    }
    for spec in &a.thruster {
        let (name, mode) = spec.split_once('=').ok_or_else(|| {
            flag(format!(
                "--thruster `{spec}`: write NAME=off, NAME=steered or NAME=fixed:DEG"
            ))
        })?;
        let mode = match mode {
            "off" => ThrusterMode::Off,
            "steered" => ThrusterMode::Steered,
            m => match m.strip_prefix("fixed:").map(str::parse::<f64>) {
                Some(Ok(d)) if d.is_finite() => ThrusterMode::Fixed(d),
                _ => {
                    return Err(flag(format!(
                        "--thruster `{spec}`: write NAME=off, NAME=steered or NAME=fixed:DEG"
                    )))
                }
            },
        };
        let mut found = false;
        for t in files
            .iter_mut()
            .flat_map(|f| f.azimuth_thrusters.iter_mut())
            .filter(|t| t.name == name)
        {
            t.mode = mode;
            found = true;
        }
        if !found {
            return Err(flag(format!(
                "--thruster `{spec}`: no thruster `{name}`; the model has {}",
                names.join(", ")
            )));
        }
    }
    for f in files.iter_mut().filter(|f| !f.azimuth_thrusters.is_empty()) {
        let o = f
            .azimuth_options
            .get_or_insert_with(AzimuthOptions::default);
        if a.no_corrector {
            o.corrector = false;
        }
        if let Some((c1, c2)) = a.crossflow {
            o.crossflow = Some([c1, c2]);
        }
    }
    Ok(files)
}

/// The maneuver and run options that the simulator flags give for these files.
pub fn sim_setup(
    files: &[CoefficientFile],
    a: &SimArgs,
) -> Result<(pmm::simulate::Maneuver, pmm::simulate::RunOptions), CliError> {
    use pmm::simulate::*;
    let spec = files.iter().find_map(|f| f.rudder.clone());
    let rudder = Rudder {
        max_angle: a
            .max_rudder
            .or(spec.as_ref().map(|r| r.max_deg))
            .unwrap_or(35.0)
            .to_radians(),
        max_rate: a
            .rudder_rate
            .or(spec.as_ref().map(|r| r.rate_max_degps))
            .unwrap_or(65.0 / 28.0)
            .to_radians(),
        lag: a
            .rudder_lag
            .or(spec.as_ref().map(|r| r.time_constant_s))
            .unwrap_or(0.0),
    };
    let angle = a.signed_angle();
    let mut tunnel_commands = tunnel_flags(&a.tunnel)?;
    let maneuver = match a.maneuver {
        ManeuverKind::Turning => Maneuver::Turning { angle },
        ManeuverKind::Zigzag => Maneuver::ZigZag {
            angle,
            heading: a.heading.unwrap_or(a.rudder).to_radians(),
        },
        ManeuverKind::Schedule => {
            let p = a
                .commands
                .as_ref()
                .ok_or_else(|| flag("--maneuver schedule needs --commands FILE.csv"))?;
            let devices: Vec<String> = files
                .iter()
                .flat_map(|f| f.tunnel_thrusters.iter().map(|t| t.name.clone()))
                .collect();
            let (rudder, devices) = schedule::read_schedule_with(p, &devices)?;
            tunnel_commands.extend(devices);
            Maneuver::Schedule(rudder)
        }
    };
    let opts = RunOptions {
        step: a.step,
        duration: a.duration,
        integrator: match a.integrator {
            IntegratorArg::Rk4 => Integrator::Rk4,
            IntegratorArg::Euler => Integrator::Euler,
        },
        trim: !a.no_trim,
        rudder,
        tunnel_commands,
        initial: None,
    };
    Ok((maneuver, opts))
}

/// `--tunnel NAME=SETTING[@T]` flags, grouped by device, in time order.
fn tunnel_flags(items: &[String]) -> Result<pmm::simulate::schedule::DeviceCommands, CliError> {
    let mut out: pmm::simulate::schedule::DeviceCommands = Vec::new();
    for item in items {
        let bad = || {
            flag(format!(
                "--tunnel `{item}`: write NAME=SETTING or NAME=SETTING@T, e.g. bow=1@120 (SETTING from -1 to 1, or on, off; T in s)"
            ))
        };
        let (name, rest) = item.split_once('=').ok_or_else(bad)?;
        let (setting, at) = match rest.split_once('@') {
            Some((s, t)) => (s, t.trim().parse::<f64>().map_err(|_| bad())?),
            None => (rest, 0.0),
        };
        let setting = match setting.trim() {
            "on" => 1.0,
            "off" => 0.0,
            s => s.parse::<f64>().map_err(|_| bad())?,
        };
        if !(setting.is_finite() && setting.abs() <= 1.0 && at.is_finite() && at >= 0.0) {
            return Err(bad());
        }
        match out.iter_mut().find(|(n, _)| n == name.trim()) {
            Some((_, steps)) => steps.push((at, setting)),
            None => out.push((name.trim().to_string(), vec![(at, setting)])),
        }
    }
    for (_, steps) in &mut out {
        steps.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    Ok(out)
}

/// The campaign's configuration a command works on: `config` if the campaign has it,
/// else its only one.
pub fn pick_config(
    campaign: &pmm::ingest::Campaign,
    config: Option<&str>,
) -> Result<String, CliError> {
    let configs = campaign.configs();
    match config {
        Some(c) if configs.iter().any(|x| x == c) => Ok(c.to_string()),
        Some(c) => Err(flag(format!(
            "--config `{c}` is not in the campaign; it has {}",
            configs.join(", ")
        ))),
        None if configs.len() == 1 => Ok(configs[0].clone()),
        None => Err(flag(format!(
            "the campaign holds configurations {}: say which the model is with --config",
            configs.join(", ")
        ))),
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
