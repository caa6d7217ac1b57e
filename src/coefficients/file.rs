//! The coefficient file (spec §3): its sections, reading, validating and writing it.

use crate::coefficients::covariance::Covariance;
use crate::coefficients::derivatives::Derivatives;
use crate::coefficients::devices::AzimuthOptions;
use crate::coefficients::devices::AzimuthThruster;
use crate::coefficients::devices::RudderSpec;
use crate::coefficients::devices::ThrusterMode;
use crate::coefficients::error::{invalid_in, write_atomic, CoefficientError};

use crate::core::terms::{Force, MotionState, Term};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag written and accepted.
pub const FORMAT: &str = "pmm-coefficients/1";

/// Ship data of a campaign or coefficient file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ship {
    /// Length between perpendiculars \[m\].
    pub lpp: f64,
    /// Water density \[kg/m³\].
    pub rho: f64,
    /// Mass \[kg\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Yaw moment of inertia \[kg m²\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub izz: Option<f64>,
    /// Longitudinal centre of gravity \[m\], from the ship-fixed origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xg: Option<f64>,
    /// Beam \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beam: Option<f64>,
    /// Draft \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub draft: Option<f64>,
}

/// A coefficient file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoefficientFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Human-readable name.
    #[serde(default)]
    pub name: String,
    /// Where the values come from (a reference, a campaign), for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Remarks for people (free JSON, kept as it is and never read by pmm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<serde_json::Value>,
    /// Ship data.
    pub ship: Ship,
    /// U0 \[m/s\] of the prime system and of Δu.
    pub reference_speed: f64,
    /// `fixed` or `instantaneous`.
    #[serde(default)]
    pub speed_scaling: SpeedScaling,
    /// `separate` or `in-derivatives`.
    #[serde(default)]
    pub rigid_body: RigidBody,
    /// Steering gear, where the set carries it (extension of spec §3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rudder: Option<RudderSpec>,
    /// Derivatives by term, in table order.
    pub derivatives: Derivatives,
    /// Azimuth thrusters simulated as devices (extension of spec §3).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub azimuth_thrusters: Vec<AzimuthThruster>,
    /// How the devices are simulated (extension of spec §3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub azimuth_options: Option<AzimuthOptions>,
    /// Bow tunnel thrusters simulated as devices (extension of spec §3).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tunnel_thrusters: Vec<crate::devices::tunnel::TunnelThruster>,
    /// The low-speed hull model and its handover (extension of spec §3; see
    /// [`crate::devices::low_speed`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_speed: Option<crate::devices::low_speed::LowSpeed>,
    /// An MMG model, hull, propeller and rudder (extension of spec §3; see
    /// [`crate::devices::mmg`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mmg: Option<crate::devices::mmg::MmgBlock>,
    /// The envelope of the motion the set was identified from (spec §3 `validity`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validity: Option<Validity>,
    /// The joint covariance of the `nd` values (spec §3 `covariance`), checked on read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<Covariance>,
}

/// The envelope of the motion a coefficient set was identified from (spec §3
/// `validity`): the range of Δu′ = Δu/U0, v′ = v/U0, r′ = rL/U0 and δ \[rad\] the runs
/// covered. A variable that the tests did not cover is absent (no δ in a PMM campaign);
/// a variable held at zero has the range \[0, 0\].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Validity {
    /// Δu′ range \[min, max\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<[f64; 2]>,
    /// v′ range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<[f64; 2]>,
    /// r′ range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r: Option<[f64; 2]>,
    /// δ range \[rad\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<[f64; 2]>,
}

impl Validity {
    /// The ranges as `(key, range)` in the order u, v, r, d.
    pub fn ranges(&self) -> [(&'static str, Option<[f64; 2]>); 4] {
        [("u", self.u), ("v", self.v), ("r", self.r), ("d", self.d)]
    }

    /// The envelope where both sets are valid: each range the overlap of the two (a
    /// range only one set has is kept). An empty overlap is the point nearest both.
    pub fn intersect(&self, other: &Validity) -> Validity {
        let both = |a: Option<[f64; 2]>, b: Option<[f64; 2]>| match (a, b) {
            (Some(a), Some(b)) => {
                let lo = a[0].max(b[0]);
                let hi = a[1].min(b[1]);
                Some(if lo <= hi { [lo, hi] } else { [hi, hi] })
            }
            (a, None) => a,
            (None, b) => b,
        };
        Validity {
            u: both(self.u, other.u),
            v: both(self.v, other.v),
            r: both(self.r, other.r),
            d: both(self.d, other.d),
        }
    }

    /// The smallest envelope holding both (a range only one set has is kept).
    pub fn union(&self, other: &Validity) -> Validity {
        let either = |a: Option<[f64; 2]>, b: Option<[f64; 2]>| match (a, b) {
            (Some(a), Some(b)) => Some([a[0].min(b[0]), a[1].max(b[1])]),
            (a, None) => a,
            (None, b) => b,
        };
        Validity {
            u: either(self.u, other.u),
            v: either(self.v, other.v),
            r: either(self.r, other.r),
            d: either(self.d, other.d),
        }
    }
}

/// How the prime system's speed is taken (spec §3 `speed_scaling`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpeedScaling {
    /// U0, the reference speed (the thesis, Eq. 5.4).
    #[default]
    Fixed,
    /// √(u² + v²), the instantaneous speed.
    Instantaneous,
}

impl std::fmt::Display for SpeedScaling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SpeedScaling::Fixed => "fixed",
            SpeedScaling::Instantaneous => "instantaneous",
        })
    }
}

/// Whether the rigid-body terms are in the derivatives (spec §3 `rigid_body`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RigidBody {
    /// The derivatives are hydrodynamic; the simulator adds Eq. 5.3's rigid-body terms.
    #[default]
    Separate,
    /// The set folds them in (Xrv = m′ for the Mariner).
    InDerivatives,
}

impl std::fmt::Display for RigidBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RigidBody::Separate => "separate",
            RigidBody::InDerivatives => "in-derivatives",
        })
    }
}

impl CoefficientFile {
    /// A file of `derivatives` (keyed by term) for `ship` at `reference_speed` \[m/s\],
    /// in today's format, with the default speed scaling and rigid body and no
    /// steering gear, devices, validity envelope or covariance: the base that every
    /// file pmm writes starts from (`CoefficientFile { covariance, ..CoefficientFile::new(…) }`).
    pub fn new(name: String, ship: Ship, reference_speed: f64, derivatives: Derivatives) -> Self {
        CoefficientFile {
            format: FORMAT.into(),
            name,
            source: None,
            notes: None,
            ship,
            reference_speed,
            speed_scaling: SpeedScaling::default(),
            rigid_body: RigidBody::default(),
            rudder: None,
            derivatives,
            azimuth_thrusters: Vec::new(),
            azimuth_options: None,
            tunnel_thrusters: Vec::new(),
            low_speed: None,
            mmg: None,
            validity: None,
            covariance: None,
        }
    }

    /// Reads and validates a file.
    ///
    /// # Errors
    /// [`CoefficientError::Io`], or as [`CoefficientFile::parse`].
    pub fn read(path: &Path) -> Result<Self, CoefficientError> {
        let text = crate::core::strict::read_text(path).map_err(|source| CoefficientError::Io {
            path: path.into(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates the text of a coefficient file (as [`CoefficientFile::read`]
    /// does a file's); `path` names it in the errors.
    ///
    /// # Errors
    /// [`CoefficientError`]: not JSON of this shape, or a value the checks refuse.
    pub fn parse(text: &str, path: &Path) -> Result<Self, CoefficientError> {
        if let Ok(serde_json::Value::Object(o)) = serde_json::from_str::<serde_json::Value>(text) {
            if o.contains_key("cells") && o.contains_key("nbformat") {
                return Err(invalid_in(path)(
                    "this is a Jupyter notebook, not a coefficient file".into(),
                    "give a coefficient file (spec §3: pmm identify writes one per configuration); a notebook runs in Jupyter",
                ));
            }
            if o.contains_key("runs") && !o.contains_key("derivatives") {
                return Err(invalid_in(path)(
                    "this is a campaign manifest (spec §2), not a coefficient file".into(),
                    "identify its runs first and give the coefficient file that writes, or run the whole pipeline on it",
                ));
            }
        }
        let file: CoefficientFile =
            crate::core::strict::from_str(text).map_err(|source| CoefficientError::Json {
                path: path.into(),
                source,
            })?;
        file.check_format(path)?;
        file.check_ship(path)?;
        file.check_derivatives(path)?;
        file.check_devices(path)?;
        Ok(file)
    }

    /// The format tag, the ship's length and density, the reference speed.
    fn check_format(&self, path: &Path) -> Result<(), CoefficientError> {
        let file = self;
        let invalid = invalid_in(path);
        if file.format != FORMAT {
            return Err(invalid(
                format!("format is `{}`", file.format),
                "write \"format\": \"pmm-coefficients/1\"",
            ));
        }
        if !(file.ship.lpp > 0.0 && file.ship.rho > 0.0 && file.reference_speed > 0.0) {
            return Err(invalid(
                "ship.lpp, ship.rho and reference_speed must be positive".into(),
                "give them in m, kg/m³ and m/s",
            ));
        }
        Ok(())
    }

    /// Mass, inertia, beam, draft positive; x_G finite; the steering gear's limits.
    fn check_ship(&self, path: &Path) -> Result<(), CoefficientError> {
        let file = self;
        let invalid = invalid_in(path);
        let ship = &file.ship;
        for (what, v) in [
            ("ship.mass", ship.mass),
            ("ship.izz", ship.izz),
            ("ship.beam", ship.beam),
            ("ship.draft", ship.draft),
        ] {
            if let Some(x) = v {
                if !(x.is_finite() && x > 0.0) {
                    return Err(invalid(
                        format!("{what} is {}", crate::core::text::num(x)),
                        "give a positive SI value (kg, kg m², m)",
                    ));
                }
            }
        }
        if ship.xg.is_some_and(|x| !x.is_finite()) {
            return Err(invalid("ship.xg is not finite".into(), "give x_G in m"));
        }
        if let Some(r) = &file.rudder {
            for (what, v, positive) in [
                ("rudder.max_deg", r.max_deg, false),
                ("rudder.rate_max_degps", r.rate_max_degps, true),
                ("rudder.time_constant_s", r.time_constant_s, false),
            ] {
                if !(v.is_finite() && (v > 0.0 || (!positive && v == 0.0))) {
                    return Err(invalid(
                        format!("{what} is {}", crate::core::text::num(v)),
                        if positive {
                            "give a positive value"
                        } else {
                            "give a value of zero or more"
                        },
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every name parses, every value is finite, every se is not negative, the covariance is consistent.
    fn check_derivatives(&self, path: &Path) -> Result<(), CoefficientError> {
        let file = self;
        let invalid = invalid_in(path);
        for (name, d) in &file.derivatives {
            for (what, v) in [("nd", Some(d.nd)), ("si", d.si), ("se", d.se)] {
                if v.is_some_and(|x| !x.is_finite()) {
                    return Err(invalid(
                        format!("{name}.{what} is not finite"),
                        "give a number",
                    ));
                }
            }
            if d.se.is_some_and(|x| x < 0.0) {
                return Err(invalid(
                    format!("{name}.se is negative"),
                    "a standard error is zero or more",
                ));
            }
        }
        if let Some(c) = &file.covariance {
            if let Some(p) = c.problem(&file.derivatives) {
                return Err(invalid(p, "write the covariance as spec §3 describes"));
            }
        }
        Ok(())
    }

    /// Azimuth thrusters finite, tunnel thrusters with an operating point, the validity
    /// ranges ordered.
    fn check_devices(&self, path: &Path) -> Result<(), CoefficientError> {
        let file = self;
        let invalid = invalid_in(path);
        for t in &file.tunnel_thrusters {
            t.check()
                .map_err(|e| invalid(e.to_string(), "see `tunnel_thrusters` in the README"))?;
        }
        for t in &file.azimuth_thrusters {
            let values = [
                t.x_m,
                t.y_m,
                t.diameter_m,
                t.rate_hz,
                t.wake,
                t.x0,
                t.y0,
                t.yd,
                t.yddd,
                t.n0,
                t.nd,
                t.nddd,
            ];
            if values.iter().any(|x| !x.is_finite()) {
                return Err(invalid(
                    format!(
                        "azimuth thruster `{}` has a value that is not finite",
                        t.name
                    ),
                    "give numbers",
                ));
            }
            if !t.open_water.is_empty() {
                crate::devices::low_speed::check_table(
                    &t.open_water,
                    &format!("azimuth thruster `{}`: open_water", t.name),
                    "give rows [J, K_T] of the thruster's open-water thrust, J increasing",
                )
                .map_err(|e| invalid(e.what, &e.fix))?;
            }
            if let ThrusterMode::Fixed(a) = t.mode {
                if !a.is_finite() {
                    return Err(invalid(
                        format!(
                            "azimuth thruster `{}`: its fixed angle is not finite",
                            t.name
                        ),
                        "give an angle in degrees",
                    ));
                }
            }
        }
        if let Some(m) = &file.mmg {
            m.check(file.ship.draft)
                .map_err(|e| invalid(format!("mmg.{}", e.what), &e.fix))?;
        }
        if let Some(l) = &file.low_speed {
            l.check(file.reference_speed)
                .map_err(|e| invalid(format!("low_speed: {}", e.what), &e.fix))?;
        }
        if let Some(v) = &file.validity {
            for (k, r) in v.ranges() {
                if let Some([lo, hi]) = r {
                    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                        return Err(invalid(
                            format!("validity.{k} is not a range [min, max] of finite numbers"),
                            "write [min, max] with min ≤ max",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Writes the file atomically (temporary file in the same folder, then rename).
    /// # Errors
    /// As [`write_atomic`].
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).expect("coefficient files serialize");
        write_atomic(path, text.as_bytes())
    }

    /// The derivatives as a model: terms with SI values at the reference speed.
    pub fn model(&self) -> Model {
        let mut model = Model::default();
        for (term, d) in &self.derivatives {
            let si = term.prime_scale(self.ship.rho, self.ship.lpp, self.reference_speed) * d.nd;
            model.add(term.clone(), si);
        }
        model
    }
}

/// A set of terms with SI values: `F = Σ value · monomial`. Terms of the same name add.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Model {
    terms: IndexMap<Term, f64>,
}

impl Model {
    /// Adds `value` to a term (creating it at zero).
    pub fn add(&mut self, term: Term, value: f64) {
        *self.terms.entry(term).or_insert(0.0) += value;
    }

    /// The value of a term (0 when absent).
    pub fn get(&self, term: &Term) -> f64 {
        self.terms.get(term).copied().unwrap_or(0.0)
    }

    /// Iterates the terms.
    pub fn iter(&self) -> impl Iterator<Item = (&Term, f64)> {
        self.terms.iter().map(|(t, &v)| (t, v))
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Forces `[X, Y, N]` at a state.
    pub fn forces(&self, s: &MotionState) -> [f64; 3] {
        let mut f = [0.0; 3];
        for (term, &v) in &self.terms {
            f[term.force().index()] += v * term.monomial(s);
        }
        f
    }

    /// The force of one channel at a state.
    pub fn force(&self, force: Force, s: &MotionState) -> f64 {
        self.terms
            .iter()
            .filter(|(t, _)| t.force() == force)
            .map(|(t, &v)| v * t.monomial(s))
            .sum()
    }
}
