//! The simulator's set-up as people give it (the flags of `pmm simulate`, the keywords
//! of the Python package's `pmm.simulate`): which maneuver, the steering gear, the
//! thruster modes and commands, the ship data. [`Setup::load`] reads the coefficient
//! files and applies the ship and thruster options; [`Setup::plan`] turns the rest into
//! the [`Maneuver`] and [`RunOptions`] the simulator runs. Both front ends call these
//! two, so a set-up means the same wherever it is written.

use super::adaptive::Tolerance;
pub use super::error::SetupError;
use super::integrate::{Integrator, Rudder};
use super::maneuvers::Maneuver;
use super::run::RunOptions;
use super::schedule;
use crate::coefficients::CoefficientFile;
use std::path::PathBuf;

/// The maneuver asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ManeuverKind {
    /// A turning circle at the set-up's rudder angle.
    Turning,
    /// A zig-zag: rudder reversed at the heading change.
    ZigZag,
    /// A rudder (and device) schedule read from `commands`.
    Schedule,
    /// A crab from rest to `side`, the heading held by a tunnel thruster (see
    /// [`super::crab`]).
    Crab,
    /// A spiral: Dieudonné's steps of δ from `rudder` on `side` to the other side and
    /// back, every `rudder_step`, each held `hold`; with the reverse spiral's steady
    /// turns.
    Spiral,
    /// A pull-out: the turn at `rudder` to `side`, then midships, then the same to the
    /// other side, each phase `hold` long.
    PullOut,
}

impl ManeuverKind {
    /// The rudder angle \[deg\] a set-up without one uses: 35° (the IMO turning
    /// circle's largest rudder), 25° for the spiral's largest step, 20° for the pull-out
    /// (MSC/Circ.1053's "about 20°").
    pub fn default_rudder(self) -> f64 {
        match self {
            ManeuverKind::Spiral => 25.0,
            ManeuverKind::PullOut => 20.0,
            ManeuverKind::Turning
            | ManeuverKind::ZigZag
            | ManeuverKind::Schedule
            | ManeuverKind::Crab => 35.0,
        }
    }
}

/// The side of a turn (of the first rudder of a zig-zag).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// To port (δ > 0).
    Port,
    /// To starboard (δ < 0).
    Starboard,
}

/// A set-up value named by a word, the same in both front ends: the option `maneuver`
/// given `zigzag`, on the command line or in the Python package.
///
/// ```
/// use pmm::simulate::setup::{ManeuverKind, Word};
/// assert_eq!(ManeuverKind::from_word("zigzag"), Some(ManeuverKind::ZigZag));
/// assert_eq!(ManeuverKind::Crab.word(), "crab");
/// assert_eq!(ManeuverKind::choices(), "turning, zigzag, schedule, crab, spiral or pullout");
/// ```
pub trait Word: Copy + PartialEq + 'static {
    /// Every value with its word.
    const WORDS: &'static [(&'static str, Self)];

    /// The value a word names (None for any other word).
    fn from_word(word: &str) -> Option<Self> {
        Self::WORDS
            .iter()
            .find(|(w, _)| *w == word)
            .map(|(_, v)| *v)
    }

    /// The word of this value.
    fn word(self) -> &'static str {
        Self::WORDS
            .iter()
            .find(|(_, v)| *v == self)
            .map_or("", |(w, _)| w)
    }

    /// The words as a choice for a message: `turning, zigzag, schedule or crab`.
    fn choices() -> String {
        let words: Vec<&str> = Self::WORDS.iter().map(|(w, _)| *w).collect();
        match words.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => words.join(""),
        }
    }
}

impl Word for ManeuverKind {
    const WORDS: &'static [(&'static str, Self)] = &[
        ("turning", ManeuverKind::Turning),
        ("zigzag", ManeuverKind::ZigZag),
        ("schedule", ManeuverKind::Schedule),
        ("crab", ManeuverKind::Crab),
        ("spiral", ManeuverKind::Spiral),
        ("pullout", ManeuverKind::PullOut),
    ];
}

impl Word for Side {
    const WORDS: &'static [(&'static str, Self)] =
        &[("port", Side::Port), ("starboard", Side::Starboard)];
}

impl Word for Integrator {
    const WORDS: &'static [(&'static str, Self)] = &[
        ("adaptive", Integrator::Adaptive),
        ("rk4", Integrator::Rk4),
        ("euler", Integrator::Euler),
    ];
}

/// The simulator's set-up; [`Default`] is what `pmm simulate` does without flags (a
/// 35° turning circle to starboard, the adaptive integrator sampled at 0.1 s, for 900 s
/// from the straight-course equilibrium, the files' steering gear).
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Turning circle, zig-zag or schedule.
    pub maneuver: ManeuverKind,
    /// Rudder angle \[deg\] of the turn or zig-zag, to the side of `side`; negative turns
    /// to the other side.
    pub rudder: f64,
    /// Heading change \[deg\] that reverses the zig-zag rudder (default: `rudder`).
    pub heading: Option<f64>,
    /// Side of the turn (of the crab).
    pub side: Side,
    /// Period of the crab's heading loop \[s\].
    pub heading_period: f64,
    /// The spiral's rudder step \[deg\] (default 5; every degree inside ±step).
    pub rudder_step: f64,
    /// How long the spiral holds each rudder angle and the pull-out each phase \[s\]
    /// (default: 25 L/U0, the time a ship takes to sail 25 of its lengths).
    pub hold: Option<f64>,
    /// Schedule CSV (columns t \[s\], delta \[deg\], and one per tunnel thruster).
    pub commands: Option<PathBuf>,
    /// Time step \[s\] of RK4 or Euler; the output step of the adaptive integrator
    /// unless `output_step` is given.
    pub step: f64,
    /// The adaptive integrator's output step \[s\]: the states are sampled from its
    /// dense output at the multiples of it (default: `step`).
    pub output_step: Option<f64>,
    /// Duration after execute \[s\].
    pub duration: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// The adaptive integrator's tolerances.
    pub tolerance: Tolerance,
    /// Start at u = U0, v = 0, δ = 0 instead of the straight-course equilibrium.
    pub no_trim: bool,
    /// Start from this state instead: u, v \[m/s\] and r \[deg/s\] (the rudder from
    /// the trim, or the schedule's first command).
    pub initial: Option<[f64; 3]>,
    /// Largest rudder angle \[deg\] (default: the files', else 35).
    pub max_rudder: Option<f64>,
    /// Largest rudder rate \[deg/s\] (default: the files', else 65° in 28 s).
    pub rudder_rate: Option<f64>,
    /// Rudder lag time constant \[s\] (default: the files', else none).
    pub rudder_lag: Option<f64>,
    /// Azimuth thrusters: leave out the azimuth-speed corrector (Eq. 6.25–6.26).
    pub no_corrector: bool,
    /// Azimuth thrusters: cross-flow reduction C1, C2 of Eq. 6.27.
    pub crossflow: Option<(f64, f64)>,
    /// Azimuth thruster modes, `NAME=off`, `NAME=steered` or `NAME=fixed:DEG`.
    pub thruster: Vec<String>,
    /// Tunnel thruster commands, `NAME=SETTING[@T]`.
    pub tunnel: Vec<String>,
    /// Ship data (a JSON object like a coefficient file's `ship`) for every file.
    pub ship: Option<PathBuf>,
    /// Mass \[kg\] for every file.
    pub mass: Option<f64>,
    /// Yaw inertia about the origin \[kg m²\] for every file.
    pub izz: Option<f64>,
    /// x of the centre of gravity \[m\] for every file.
    pub xg: Option<f64>,
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            maneuver: ManeuverKind::Turning,
            rudder: 35.0,
            heading: None,
            side: Side::Starboard,
            heading_period: 60.0,
            rudder_step: 5.0,
            hold: None,
            commands: None,
            step: 0.1,
            output_step: None,
            duration: 900.0,
            integrator: Integrator::Adaptive,
            tolerance: Tolerance::default(),
            no_trim: false,
            initial: None,
            max_rudder: None,
            rudder_rate: None,
            rudder_lag: None,
            no_corrector: false,
            crossflow: None,
            thruster: Vec::new(),
            tunnel: Vec::new(),
            ship: None,
            mass: None,
            izz: None,
            xg: None,
        }
    }
}

fn flag(message: impl Into<crate::core::problem::Problem>) -> SetupError {
    SetupError::Options(message.into())
}

impl Setup {
    /// Positive δ turns to port.
    pub fn side_sign(&self) -> f64 {
        match self.side {
            Side::Port => 1.0,
            Side::Starboard => -1.0,
        }
    }

    /// The rudder angle \[rad\] with the sign of the side.
    pub fn signed_angle(&self) -> f64 {
        self.side_sign() * self.rudder.to_radians()
    }

    /// Reads the coefficient files and applies the ship, mass and azimuth thruster
    /// options to them.
    ///
    /// # Errors
    /// [`SetupError::Coefficients`] for a file that cannot be read, [`SetupError::Options`] for ship data that cannot be applied.
    pub fn load(&self, models: &[PathBuf]) -> Result<Vec<CoefficientFile>, SetupError> {
        let files = models
            .iter()
            .map(|p| CoefficientFile::read(p))
            .collect::<Result<Vec<_>, _>>()?;
        self.apply(files)
    }
}

/// The ship, mass, yaw inertia and x_G options applied to every file.
fn apply_ship(files: &mut [CoefficientFile], a: &Setup) -> Result<(), SetupError> {
    if let Some(p) = &a.ship {
        let text = crate::core::strict::read_text(p).map_err(|e| {
            flag(format!(
                "{}: cannot read: {}",
                crate::core::text::option_text("ship", p.display()),
                crate::core::strict::io_text(&e)
            ))
        })?;
        let s: crate::coefficients::Ship = crate::core::strict::from_str(&text).map_err(|e| {
            flag(crate::core::problem::Problem::new(
                format!(
                    "{}: {e}",
                    crate::core::text::option_text("ship", p.display())
                ),
                "write a JSON object with lpp, rho and any of mass, izz, xg, beam, draft",
            ))
        })?;
        for f in files.iter_mut() {
            let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
            if !same(s.lpp, f.ship.lpp) || !same(s.rho, f.ship.rho) {
                return Err(flag(crate::core::problem::Problem::new(
                    format!(
                        "{}: Lpp {} m and ρ {} kg/m³, but `{}` is for Lpp {} m and ρ {} kg/m³",
                        crate::core::text::option_text("ship", p.display()),
                        crate::core::text::num(s.lpp),
                        crate::core::text::num(s.rho),
                        f.name,
                        crate::core::text::num(f.ship.lpp),
                        crate::core::text::num(f.ship.rho)
                    ),
                    "carry the set with `pmm scale` to its Lpp first",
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
    for (name, v, positive) in [
        ("mass", a.mass, true),
        ("izz", a.izz, true),
        ("xg", a.xg, false),
    ] {
        if let Some(v) = v.filter(|v| !v.is_finite() || (positive && *v <= 0.0)) {
            return Err(flag(format!(
                "{}: give a {}number in SI units",
                crate::core::text::option_is(name, crate::core::text::num(v)),
                if positive { "positive " } else { "finite " }
            )));
        }
    }
    for f in files.iter_mut() {
        f.ship.mass = a.mass.or(f.ship.mass);
        f.ship.izz = a.izz.or(f.ship.izz);
        f.ship.xg = a.xg.or(f.ship.xg);
        if let Some((key, why)) = crate::simulate::body::implausible_body(&f.ship) {
            let (given, unit) = match key {
                "mass" => (a.mass, "the mass in kg"),
                _ => (a.izz, "the yaw inertia in kg·m²"),
            };
            let source = match given {
                Some(v) => crate::core::text::option_is(key, crate::core::text::num(v)),
                None => format!("`{}`'s ship.{key}", f.name),
            };
            return Err(flag(crate::core::problem::Problem::new(
                format!(
                    "{source}, for Lpp {} m: {why}",
                    crate::core::text::num(f.ship.lpp)
                ),
                format!("give {unit} (in tonnes it is 1000 times too small)"),
            )));
        }
    }
    Ok(())
}

impl Setup {
    /// Applies the ship, mass and azimuth thruster options to files already read.
    ///
    /// # Errors
    /// [`SetupError::Options`] for a mass, inertia, centre of gravity or ship file that cannot be applied, with the fix.
    pub fn apply(
        &self,
        mut files: Vec<CoefficientFile>,
    ) -> Result<Vec<CoefficientFile>, SetupError> {
        use crate::coefficients::{AzimuthOptions, ThrusterMode};
        apply_ship(&mut files, self)?;
        let names: Vec<String> = files
            .iter()
            .flat_map(|f| f.azimuth_thrusters.iter().map(|t| t.name.clone()))
            .collect();
        if (self.no_corrector || self.crossflow.is_some() || !self.thruster.is_empty())
            && names.is_empty()
        {
            let [a, b, c] = [
                crate::core::text::option_is("corrector", "False"),
                crate::core::text::option("crossflow"),
                crate::core::text::option("thruster"),
            ];
            return Err(flag(format!("{a}, {b} and {c} act on azimuth thruster devices, and no file has `azimuth_thrusters` (e.g. fixtures/osv-sim/thrusters.coefficients.json)")));
        }
        for spec in &self.thruster {
            let (name, mode) = spec.split_once('=').ok_or_else(|| {
                flag(format!(
                    "{}: write NAME=off, NAME=steered or NAME=fixed:DEG",
                    crate::core::text::option_text("thruster", spec)
                ))
            })?;
            let mode = match mode {
                "off" => ThrusterMode::Off,
                "steered" => ThrusterMode::Steered,
                m => match m.strip_prefix("fixed:").map(str::parse::<f64>) {
                    Some(Ok(d)) if d.is_finite() => ThrusterMode::Fixed(d),
                    _ => {
                        return Err(flag(format!(
                            "{}: write NAME=off, NAME=steered or NAME=fixed:DEG",
                            crate::core::text::option_text("thruster", spec)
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
                    "{}: no thruster `{name}`; the model has {}",
                    crate::core::text::option_text("thruster", spec),
                    names.join(", ")
                )));
            }
        }
        for f in files.iter_mut().filter(|f| !f.azimuth_thrusters.is_empty()) {
            let o = f
                .azimuth_options
                .get_or_insert_with(AzimuthOptions::default);
            if self.no_corrector {
                o.corrector = false;
            }
            if let Some((c1, c2)) = self.crossflow {
                o.crossflow = Some([c1, c2]);
            }
        }
        Ok(files)
    }
}

impl Setup {
    /// The spiral's and the pull-out's hold \[s\]: the set-up's, else 25 L/U0 of the
    /// first file.
    fn hold_s(&self, files: &[CoefficientFile]) -> Result<f64, SetupError> {
        let hold = match (self.hold, files.first()) {
            (Some(h), _) => h,
            (None, Some(f)) => 25.0 * f.ship.lpp / f.reference_speed,
            (None, None) => 300.0,
        };
        if !(hold.is_finite() && hold > 0.0) {
            return Err(flag(format!(
                "{}: give a positive time in seconds",
                crate::core::text::option_is("hold", crate::core::text::num(hold))
            )));
        }
        Ok(hold)
    }

    /// The maneuver and run options that the set-up gives for these files (the steering
    /// gear from the files where the set-up leaves it open).
    ///
    /// # Errors
    /// [`SetupError`] for options that cannot be combined or are out of range, or a schedule that cannot be read.
    pub fn plan(&self, files: &[CoefficientFile]) -> Result<(Maneuver, RunOptions), SetupError> {
        let spec = files.iter().find_map(|f| f.rudder.clone());
        let rudder = Rudder {
            max_angle: self
                .max_rudder
                .or(spec.as_ref().map(|r| r.max_deg))
                .unwrap_or(35.0)
                .to_radians(),
            max_rate: self
                .rudder_rate
                .or(spec.as_ref().map(|r| r.rate_max_degps))
                .unwrap_or(65.0 / 28.0)
                .to_radians(),
            lag: self
                .rudder_lag
                .or(spec.as_ref().map(|r| r.time_constant_s))
                .unwrap_or(0.0),
        };
        let angle = self.signed_angle();
        let mut tunnel_commands = tunnel_flags(&self.tunnel)?;
        let maneuver = match self.maneuver {
            ManeuverKind::Turning => {
                Maneuver::Turning(crate::simulate::maneuvers::Turning { angle })
            }
            ManeuverKind::ZigZag => Maneuver::ZigZag(crate::simulate::maneuvers::ZigZag {
                angle,
                heading: self.heading.unwrap_or(self.rudder).to_radians(),
            }),
            ManeuverKind::Schedule => {
                let p = self.commands.as_ref().ok_or_else(|| {
                    flag(format!(
                        "{} needs {}",
                        crate::core::text::option_is("maneuver", "schedule"),
                        crate::core::text::option_is("commands", "FILE.csv")
                    ))
                })?;
                let devices: Vec<String> = files
                    .iter()
                    .flat_map(|f| f.tunnel_thrusters.iter().map(|t| t.name.clone()))
                    .collect();
                let (rudder, devices) = schedule::read_schedule_with(p, &devices)?;
                tunnel_commands.extend(devices);
                Maneuver::Schedule(super::maneuvers::Schedule { commands: rudder })
            }
            ManeuverKind::Spiral => Maneuver::Spiral(super::maneuvers::Spiral::dieudonne(
                angle,
                self.rudder_step.to_radians(),
                self.hold_s(files)?,
            )?),
            ManeuverKind::PullOut => {
                Maneuver::PullOut(super::maneuvers::PullOut::new(angle, self.hold_s(files)?))
            }
            ManeuverKind::Crab => Maneuver::Crab(crate::simulate::maneuvers::Crab {
                side: match self.side {
                    Side::Starboard => 1.0,
                    Side::Port => -1.0,
                },
                heading_period_s: self.heading_period,
            }),
        };
        let step = match (self.integrator, self.output_step) {
            (_, None) => self.step,
            (Integrator::Adaptive, Some(h)) => h,
            (_, Some(_)) => {
                return Err(flag(crate::core::problem::Problem::new(
                    format!(
                        "{} applies to the adaptive integrator; RK4 and Euler give a state at every step",
                        crate::core::text::option("output_step")
                    ),
                    format!("give {} alone", crate::core::text::option("step")),
                )))
            }
        };
        let opts = RunOptions {
            step,
            // The spiral's steps and the pull-out's phases fix its length.
            duration: maneuver.logic().duration().unwrap_or(self.duration),
            integrator: self.integrator,
            tolerance: self.tolerance,
            trim: !self.no_trim,
            initial: self.initial.map(|[u, v, r]| [u, v, r.to_radians()]),
            rudder,
            tunnel_commands,
        };
        Ok((maneuver, opts))
    }
}

/// The tunnel commands `NAME=SETTING[@T]`, grouped by device, in time order.
fn tunnel_flags(items: &[String]) -> Result<super::schedule::DeviceCommands, SetupError> {
    let mut out: super::schedule::DeviceCommands = Vec::new();
    for item in items {
        let bad = || {
            flag(format!(
                "{}: write NAME=SETTING or NAME=SETTING@T, e.g. bow=1@120 (SETTING from -1 to 1, or on, off; T in s)",
                crate::core::text::option_text("tunnel", item)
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
