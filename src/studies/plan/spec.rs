//! The plan file (`pmm plan PLAN.json`): the ship, the prior model, the maneuvers to
//! predict, the facility and the expected noise. Every key is known; every number is
//! finite and in range where it is read.

use super::error::PlanError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A maneuver to predict, as `pmm simulate` takes it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManeuverSpec {
    /// A name for the tables (`turn-30-starboard`).
    pub name: String,
    /// `turning` or `zigzag`.
    #[serde(default = "turning")]
    pub maneuver: String,
    /// Rudder angle \[deg\].
    pub rudder: f64,
    /// `starboard` or `port`.
    #[serde(default = "starboard")]
    pub side: String,
    /// Zig-zag heading check angle \[deg\] (default: the rudder angle).
    #[serde(default)]
    pub heading: Option<f64>,
    /// Simulated time \[s\].
    #[serde(default = "duration")]
    pub duration: f64,
    /// Start from a straight run at U0 instead of the trimmed approach.
    #[serde(default)]
    pub no_trim: bool,
    /// Further coefficient files added to the prior (thrusters), relative to the plan.
    #[serde(default)]
    pub with: Vec<PathBuf>,
}

fn turning() -> String {
    "turning".into()
}
fn starboard() -> String {
    "starboard".into()
}
fn duration() -> f64 {
    900.0
}

/// The planar motion mechanism of a towing tank, and the tank.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Tank length \[m\].
    pub length_m: f64,
    /// Tank width \[m\].
    pub width_m: f64,
    /// Water depth \[m\].
    pub depth_m: f64,
    /// Largest carriage speed \[m/s\].
    pub carriage_speed_max_ms: f64,
    /// Largest lateral (sway) amplitude of the PMM \[m\].
    pub sway_amplitude_max_m: f64,
    /// Largest yaw amplitude of the PMM \[deg\].
    pub yaw_amplitude_max_deg: f64,
    /// Largest surge amplitude of the PMM \[m\] (0: no surge oscillator).
    #[serde(default)]
    pub surge_amplitude_max_m: f64,
    /// Largest PMM frequency \[Hz\].
    pub frequency_max_hz: f64,
    /// Length the carriage needs to reach its speed \[m\].
    pub acceleration_length_m: f64,
    /// Length the carriage needs to stop \[m\].
    pub stopping_length_m: f64,
    /// Time between two runs: the carriage's return and the water settling \[s\].
    #[serde(default = "wait")]
    pub wait_s: f64,
}

fn wait() -> f64 {
    600.0
}

/// A CFD campaign: the time step rule and the cost.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cfd {
    /// Time steps per motion period.
    pub steps_per_period: usize,
    /// Cost of one simulated second \[core-hours\].
    pub core_hours_per_simulated_s: f64,
    /// Budget \[core-hours\] (None: no budget).
    #[serde(default)]
    pub budget_core_hours: Option<f64>,
    /// The solver whose own force output the manifest names (None: CSV records of
    /// time, X, Y, N).
    #[serde(default)]
    pub solver: Option<Solver>,
}

/// A CFD solver and the force output of it that pmm reads (spec §2 `format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// OpenFOAM's `forces` function object: `postProcessing/forces/<run>/` (every time
    /// folder, restarts in order).
    OpenFoam,
    /// STAR-CCM+ monitors exported as CSV: `Fx Monitor`, `Fy Monitor`, `Mz Monitor`.
    StarCcm,
    /// ANSYS CFX `cfx5mondata` CSV of a user point's `Force X`, `Force Y`, `Torque Z`.
    Cfx,
}

/// Where the runs happen.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum Facility {
    /// A towing tank with a PMM.
    Tank(Tank),
    /// A CFD solver.
    Cfd(Cfd),
}

/// The scale model a towing tank tests (spec §2 `model`): the campaign is planned,
/// synthesized and written at its length, Froude-similar speeds and density.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Model length \[m\] (or `scale`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lpp: Option<f64>,
    /// λ = ship Lpp / model Lpp (or `lpp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// The tank's water density \[kg/m³\] (default: the ship's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rho: Option<f64>,
    /// Model mass \[kg\] (default: the prior's m′ kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Model yaw inertia \[kg m²\] (default: I′z kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub izz: Option<f64>,
    /// Model x_G \[m\] (default: x′G kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xg: Option<f64>,
}

/// Absolute white noise of the force channels, at the tested body's scale.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Standard deviation of X \[N\].
    #[serde(default, rename = "X_N")]
    pub x_n: f64,
    /// Standard deviation of Y \[N\].
    #[serde(default, rename = "Y_N")]
    pub y_n: f64,
    /// Standard deviation of N \[N·m\].
    #[serde(default, rename = "N_Nm")]
    pub n_nm: f64,
}

/// The plan file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Campaign name.
    pub name: String,
    /// The ship, as a manifest gives it (spec §2 `ship`).
    pub ship: serde_json::Map<String, serde_json::Value>,
    /// The prior coefficient file, relative to the plan.
    pub prior: PathBuf,
    /// The scale model a towing tank tests (None: the ship itself, as CFD runs it).
    #[serde(default)]
    pub model: Option<ModelSpec>,
    /// An MMG prior's static captive campaign (a manifest with a `static_table`, relative
    /// to the plan): the plan says which static tests it holds and adds the PMM runs to
    /// it.
    #[serde(default)]
    pub static_campaign: Option<PathBuf>,
    /// Configuration label of the runs.
    #[serde(default = "config")]
    pub config: String,
    /// The maneuvers the model must predict.
    pub maneuvers: Vec<ManeuverSpec>,
    /// Where the runs happen.
    pub facility: Facility,
    /// Expected white noise on X, Y and N, a fraction of each channel's RMS.
    #[serde(default)]
    pub noise_fraction: f64,
    /// Expected white noise on X, Y and N as standard deviations at the tested scale
    /// (adds to `noise_fraction`).
    #[serde(default)]
    pub noise: Option<Noise>,
    /// Carriage speeds \[m/s\] (default: from the prior's U0 down to what the maneuvers'
    /// speed loss needs).
    #[serde(default)]
    pub speeds_ms: Vec<f64>,
    /// Margin on the envelope (0.1: 10 % beyond what the maneuvers reach).
    #[serde(default = "margin")]
    pub margin: f64,
    /// Amplitudes per test and speed (≥ 2 for the multiple-run method).
    #[serde(default = "amplitudes")]
    pub amplitudes: usize,
    /// Target ω′ = ωL/U (raised where a PMM limit asks, inside 0.25–4).
    #[serde(default = "omega_prime")]
    pub omega_prime: f64,
    /// Whole periods: smooth start, transient, analysed.
    #[serde(default = "periods")]
    pub periods: [usize; 3],
    /// A run budget: the plan searches the design of the naive grid's number of runs
    /// within it that makes the maneuvers' measures most certain (None: the standard
    /// design of `amplitudes` amplitudes).
    #[serde(default)]
    pub run_budget: Option<usize>,
    /// How far beyond the envelope the search may take v′ and r′ (1.5: 50 %).
    #[serde(default = "max_amplitude_factor")]
    pub max_amplitude_factor: f64,
}

fn max_amplitude_factor() -> f64 {
    1.5
}

fn config() -> String {
    "default".into()
}
fn margin() -> f64 {
    0.1
}
fn amplitudes() -> usize {
    2
}
fn omega_prime() -> f64 {
    2.0
}
fn periods() -> [usize; 3] {
    [1, 1, 1]
}

/// The ITTC range of ω′ (7.5-02-06-02): outside it memory effects or too few periods.
pub const OMEGA_PRIME_RANGE: (f64, f64) = (0.25, 4.0);

impl PlanSpec {
    /// Reads and checks a plan file; paths in it become relative to its folder.
    ///
    /// # Errors
    /// [`PlanError::Read`] for an unreadable file or a key or value the plan does not
    /// take; [`PlanError::Value`] for a number out of range.
    pub fn read(path: &Path) -> Result<PlanSpec, PlanError> {
        let read = |message: String| PlanError::Read {
            path: path.into(),
            message,
        };
        let text = crate::core::strict::read_text(path)
            .map_err(|e| read(crate::core::strict::io_text(&e)))?;
        let mut spec: PlanSpec =
            crate::core::strict::from_str(&text).map_err(|e| read(e.to_string()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        spec.prior = base.join(&spec.prior);
        spec.static_campaign = spec.static_campaign.map(|c| base.join(c));
        for m in &mut spec.maneuvers {
            m.with = m.with.iter().map(|w| base.join(w)).collect();
        }
        spec.check(path)?;
        Ok(spec)
    }

    /// Whether the plan expects any noise (relative or absolute).
    pub fn has_noise(&self) -> bool {
        self.noise_fraction > 0.0 || self.noise_abs().iter().any(|x| *x > 0.0)
    }

    /// The absolute noise of X, Y, N \[N, N, N·m\] (0 when not given).
    pub fn noise_abs(&self) -> [f64; 3] {
        self.noise.map_or([0.0; 3], |n| [n.x_n, n.y_n, n.n_nm])
    }

    /// The expected noise for people.
    pub fn noise_text(&self) -> String {
        let mut parts = Vec::new();
        if self.noise_fraction > 0.0 {
            parts.push(format!(
                "{} % of each channel's RMS",
                crate::core::text::num_sig(100.0 * self.noise_fraction, 3)
            ));
        }
        if let Some(n) = self
            .noise
            .filter(|_| self.noise_abs().iter().any(|x| *x > 0.0))
        {
            parts.push(format!(
                "σ = {} N, {} N, {} N·m on X, Y, N",
                crate::core::text::num_sig(n.x_n, 3),
                crate::core::text::num_sig(n.y_n, 3),
                crate::core::text::num_sig(n.n_nm, 3)
            ));
        }
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(" and ")
        }
    }

    /// The ship's length \[m\] (spec §2: required).
    pub fn lpp(&self) -> f64 {
        self.ship
            .get("lpp")
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN)
    }

    /// λ = ship Lpp / tested Lpp (1 without a `model`).
    pub fn scale(&self) -> f64 {
        match &self.model {
            Some(ModelSpec { scale: Some(s), .. }) => *s,
            Some(ModelSpec { lpp: Some(l), .. }) => self.lpp() / l,
            _ => 1.0,
        }
    }

    /// The tested body's length \[m\]: the model's, or the ship's.
    pub fn tested_lpp(&self) -> f64 {
        self.lpp() / self.scale()
    }

    /// The tested body's beam \[m\] (0 when the ship gives none).
    pub fn tested_beam(&self) -> f64 {
        self.ship
            .get("beam")
            .and_then(|b| b.as_f64())
            .unwrap_or(0.0)
            / self.scale()
    }

    fn check(&self, path: &Path) -> Result<(), PlanError> {
        let bad = |key: &str, value: String, fix: &str| PlanError::Value {
            path: path.into(),
            key: key.into(),
            value,
            fix: fix.into(),
        };
        let positive = |key: &str, x: f64| positive(&bad, key, x);
        positive("ship.lpp", self.lpp())?;
        self.check_model(&bad)?;
        for (k, s) in self.speeds_ms.iter().enumerate() {
            positive(&format!("speeds_ms[{k}]"), *s)?;
        }
        if !(0.0..0.5).contains(&self.noise_fraction) {
            return Err(bad(
                "noise_fraction",
                self.noise_fraction.to_string(),
                "give the noise as a fraction of the force level, 0 to 0.5 (0.01 is 1 %)",
            ));
        }
        if !(0.0..=1.0).contains(&self.margin) {
            return Err(bad(
                "margin",
                self.margin.to_string(),
                "give 0 to 1 (0.1 is 10 %)",
            ));
        }
        if !(2..=6).contains(&self.amplitudes) {
            return Err(bad(
                "amplitudes",
                self.amplitudes.to_string(),
                "give 2 to 6 amplitudes per test (the multiple-run method needs 2)",
            ));
        }
        let (lo, hi) = OMEGA_PRIME_RANGE;
        if !(lo..=hi).contains(&self.omega_prime) {
            return Err(bad(
                "omega_prime",
                self.omega_prime.to_string(),
                "give ω′ = ωL/U inside the ITTC range 0.25 to 4",
            ));
        }
        for (key, x) in ["noise.X_N", "noise.Y_N", "noise.N_Nm"]
            .iter()
            .zip(self.noise_abs())
        {
            if !(x.is_finite() && x >= 0.0) {
                return Err(bad(key, x.to_string(), "give a standard deviation ≥ 0"));
            }
        }
        if !(1.0..=3.0).contains(&self.max_amplitude_factor) {
            return Err(bad(
                "max_amplitude_factor",
                self.max_amplitude_factor.to_string(),
                "give 1 to 3 (1.5: the runs may reach 50 % beyond the envelope)",
            ));
        }
        if let Some(b) = self.run_budget.filter(|b| !(5..=200).contains(b)) {
            return Err(bad(
                "run_budget",
                b.to_string(),
                "give 5 to 200 runs (5: one surge, sway and yaw run and two sway-yaw runs)",
            ));
        }
        if self.periods[2] == 0 {
            return Err(bad(
                "periods",
                "0 analysed".into(),
                "analyse at least 1 period",
            ));
        }
        if self.maneuvers.is_empty() {
            return Err(bad("maneuvers", "[]".into(), "name at least one maneuver"));
        }
        for (k, m) in self.maneuvers.iter().enumerate() {
            crate::core::strict::name_problem(&m.name).map_or(Ok(()), |why| {
                Err(bad(&format!("maneuvers[{k}].name"), m.name.clone(), why))
            })?;
            positive(&format!("maneuvers[{k}].duration"), m.duration)?;
        }
        self.check_facility(&bad)
    }

    fn check_model(&self, bad: &dyn Fn(&str, String, &str) -> PlanError) -> Result<(), PlanError> {
        let Some(m) = &self.model else {
            return Ok(());
        };
        let positive = |key: &str, x: f64| positive(bad, key, x);
        for (key, x) in [
            ("lpp", m.lpp),
            ("scale", m.scale),
            ("rho", m.rho),
            ("mass", m.mass),
            ("izz", m.izz),
        ] {
            if let Some(x) = x {
                positive(&format!("model.{key}"), x)?;
            }
        }
        if let Some(x) = m.xg.filter(|x| !x.is_finite()) {
            return Err(bad("model.xg", x.to_string(), "give x_G in metres"));
        }
        match (m.lpp, m.scale) {
            (None, None) => {
                return Err(bad(
                    "model",
                    "no lpp or scale".into(),
                    "give the model's \"lpp\" [m] or its \"scale\" (15 for 1:15)",
                ))
            }
            (Some(l), Some(s)) if ((self.lpp() / l) / s - 1.0).abs() > 1e-6 => {
                return Err(bad(
                    "model.scale",
                    s.to_string(),
                    "give model.lpp or model.scale, not both that disagree with ship.lpp",
                ))
            }
            _ => {}
        }
        Ok(())
    }

    fn check_facility(
        &self,
        bad: &dyn Fn(&str, String, &str) -> PlanError,
    ) -> Result<(), PlanError> {
        let positive = |key: &str, x: f64| positive(bad, key, x);
        match &self.facility {
            Facility::Tank(t) => {
                for (key, x) in [
                    ("length_m", t.length_m),
                    ("width_m", t.width_m),
                    ("depth_m", t.depth_m),
                    ("carriage_speed_max_ms", t.carriage_speed_max_ms),
                    ("sway_amplitude_max_m", t.sway_amplitude_max_m),
                    ("yaw_amplitude_max_deg", t.yaw_amplitude_max_deg),
                    ("frequency_max_hz", t.frequency_max_hz),
                ] {
                    positive(&format!("facility.tank.{key}"), x)?;
                }
                for (key, x) in [
                    ("surge_amplitude_max_m", t.surge_amplitude_max_m),
                    ("acceleration_length_m", t.acceleration_length_m),
                    ("stopping_length_m", t.stopping_length_m),
                    ("wait_s", t.wait_s),
                ] {
                    if !(x.is_finite() && x >= 0.0) {
                        return Err(bad(
                            &format!("facility.tank.{key}"),
                            x.to_string(),
                            "give 0 or more",
                        ));
                    }
                }
            }
            Facility::Cfd(c) => {
                if c.steps_per_period < 20 {
                    return Err(bad(
                        "facility.cfd.steps_per_period",
                        c.steps_per_period.to_string(),
                        "give at least 20 time steps per period",
                    ));
                }
                positive(
                    "facility.cfd.core_hours_per_simulated_s",
                    c.core_hours_per_simulated_s,
                )?;
                if let Some(b) = c.budget_core_hours {
                    positive("facility.cfd.budget_core_hours", b)?;
                }
            }
        }
        Ok(())
    }
}

/// A positive finite number, or the error of `key`.
fn positive(
    bad: &dyn Fn(&str, String, &str) -> PlanError,
    key: &str,
    x: f64,
) -> Result<(), PlanError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(bad(key, x.to_string(), "give a positive number"))
    }
}
