//! The MMG standard method's hull, propeller and rudder (Yasukawa & Yoshimura 2015,
//! "Introduction of MMG standard method for ship maneuvering predictions", J Mar Sci
//! Technol 20:37–52, Eq. 4–17): the second model family beside the Abkowitz terms.
//!
//! Axes are pmm's (x forward, y starboard, origin at midship, where the MMG equations
//! are written). The one difference of sign is the rudder: MMG's δ is positive to
//! starboard (trailing edge to starboard, turning the ship to starboard), pmm's δ is
//! positive to port, so the module evaluates at δ_MMG = −δ. Every parameter of the
//! block is Yasukawa's own, under his symbol and sign:
//!
//! - hull: `X_H = ½ρ L d U² (−R′0 + X′vv v′² + X′vr v′r′ + X′rr r′² + X′vvvv v′⁴)`,
//!   `Y_H = ½ρ L d U² (Y′v v′ + Y′r r′ + Y′vvv v′³ + Y′vvr v′²r′ + Y′vrr v′r′² + Y′rrr r′³)`,
//!   `N_H = ½ρ L² d U² (N′v v′ + …)` with U = √(u² + v²), v′ = v/U, r′ = rL/U (the MMG
//!   prime system, `"prime": "mmg"`); with `"prime": "pmm"` the same values are
//!   divided by ½ρL²U² (N: L³) instead, and masses by ½ρL³ (inertia ½ρL⁵). The two
//!   convert exactly: pmm = mmg · d/L ([`MmgBlock::in_prime`]);
//! - added masses m_x, m_y, J_z in the same prime system, entering the mass matrix and
//!   the Coriolis terms of Eq. 4: `(m + m_x) u̇ − (m + m_y) v r − x_G m r² = X`,
//!   `(m + m_y) v̇ + (m + m_x) u r + x_G m ṙ = Y`;
//! - propeller: `X_P = (1 − t_P) ρ n² D⁴ K_T(J_P)`, `J_P = u (1 − w_P)/(n D)`,
//!   `1 − w_P = (1 − w_P0)(1 + (1 − exp(−C1 |β_P|))(C2 − 1))`, `β_P = β − x′_P r′`, C2
//!   for β_P > 0 and < 0 (Eq. 15–16); β = atan(−v/u);
//! - rudder: `F_N = ½ρ A_R U_R² f_α sin α_R`, `α_R = δ_MMG − δ_0 − atan(v_R/u_R)`,
//!   `u_R = ε u (1 − w_P) √(η {1 + κ (√(1 + 8K_T/(πJ_P²)) − 1)}² + 1 − η)` with
//!   η = D/H_R, `v_R = U γ_R β_R`, `β_R = β − l′_R r′`, γ_R for β_R < 0 and > 0;
//!   `X_R = −(1 − t_R) F_N sin δ`, `Y_R = −(1 + a_H) F_N cos δ`,
//!   `N_R = −(x_R + a_H x_H) F_N cos δ` (Eq. 7–13). δ_0 (`neutral_deg`, default 0) is
//!   pmm's extension: the rudder angle of zero normal force straight ahead, where a
//!   single propeller's swirl shifts it.

use serde::{Deserialize, Serialize};

/// One MMG parameter: a number, or the number with its standard error and origin.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Param {
    /// The value alone.
    Value(f64),
    /// The value with what is known of it.
    Full(ParamEntry),
}

/// A parameter with its standard error and origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamEntry {
    /// The value (unit: the field's).
    pub value: f64,
    /// Its standard error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub se: Option<f64>,
    /// Where it comes from (runs, a publication).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// `static`, `published`, `fit`, ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
}

impl<'de> Deserialize<'de> for Param {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = serde_json::Value::deserialize(d)?;
        match v {
            serde_json::Value::Number(n) => n
                .as_f64()
                .map(Param::Value)
                .ok_or_else(|| serde::de::Error::custom("a parameter must be a finite number")),
            serde_json::Value::Object(_) => serde_json::from_value(v)
                .map(Param::Full)
                .map_err(serde::de::Error::custom),
            other => Err(serde::de::Error::custom(format!(
                "a parameter is a number or {{\"value\": number, \"se\": number, \"from\": text, \"method\": text}}, not {other}"
            ))),
        }
    }
}

impl Param {
    /// The value.
    pub fn value(&self) -> f64 {
        match self {
            Param::Value(v) => *v,
            Param::Full(e) => e.value,
        }
    }

    /// The standard error, where known.
    pub fn se(&self) -> Option<f64> {
        match self {
            Param::Value(_) => None,
            Param::Full(e) => e.se,
        }
    }

    /// A parameter with a value, se, origin and method.
    pub fn full(value: f64, se: Option<f64>, from: &str, method: &str) -> Param {
        Param::Full(ParamEntry {
            value,
            se,
            from: Some(from.into()),
            method: Some(method.into()),
        })
    }

    /// The same parameter with another value (se, origin kept).
    pub fn with_value(&self, value: f64) -> Param {
        match self {
            Param::Value(_) => Param::Value(value),
            Param::Full(e) => Param::Full(ParamEntry { value, ..e.clone() }),
        }
    }

    /// The same parameter scaled by `k` (its se too).
    pub fn scaled(&self, k: f64) -> Param {
        match self {
            Param::Value(v) => Param::Value(v * k),
            Param::Full(e) => Param::Full(ParamEntry {
                value: e.value * k,
                se: e.se.map(|s| s * k.abs()),
                ..e.clone()
            }),
        }
    }
}

/// The prime system of the hull and added-mass values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Prime {
    /// MMG's: forces / ½ρU²Ld, moment / ½ρU²L²d, masses / ½ρL²d, inertia / ½ρL⁴d.
    Mmg,
    /// pmm's (the thesis's): forces / ½ρU²L², moment / ½ρU²L³, masses / ½ρL³, inertia / ½ρL⁵.
    Pmm,
}

/// The hull's resistance and maneuvering coefficients (Yasukawa's symbols).
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hull {
    /// Straight-ahead resistance R′0 (positive: X_H = −R′0 at v = r = 0).
    pub R0: Param,
    /// X′vv.
    pub Xvv: Param,
    /// X′vr.
    pub Xvr: Param,
    /// X′rr.
    pub Xrr: Param,
    /// X′vvvv.
    pub Xvvvv: Param,
    /// Y′v.
    pub Yv: Param,
    /// Y′r.
    pub Yr: Param,
    /// Y′vvv.
    pub Yvvv: Param,
    /// Y′vvr.
    pub Yvvr: Param,
    /// Y′vrr.
    pub Yvrr: Param,
    /// Y′rrr.
    pub Yrrr: Param,
    /// N′v.
    pub Nv: Param,
    /// N′r.
    pub Nr: Param,
    /// N′vvv.
    pub Nvvv: Param,
    /// N′vvr.
    pub Nvvr: Param,
    /// N′vrr.
    pub Nvrr: Param,
    /// N′rrr.
    pub Nrrr: Param,
}

/// Added masses (Yasukawa's m′x, m′y, J′z).
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddedMass {
    /// m′x.
    pub mx: Param,
    /// m′y.
    pub my: Param,
    /// J′z.
    pub Jz: Param,
}

/// The propeller: open water, wake, thrust deduction, rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Propeller {
    /// Diameter D_P \[m\].
    pub diameter_m: Param,
    /// Position x′_P = x_P/L (negative aft of midship).
    pub xp_over_lpp: Param,
    /// Thrust deduction t_P.
    pub thrust_deduction: Param,
    /// Wake fraction straight ahead w_P0.
    pub wake_fraction_straight: Param,
    /// C1 of the wake's change with β_P \[1/rad\].
    pub c1: Param,
    /// C2 for β_P > 0.
    pub c2_plus: Param,
    /// C2 for β_P < 0.
    pub c2_minus: Param,
    /// K_T(J) = k0 + k1 J + k2 J² (give this or `kt_table`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt_polynomial: Option<Vec<f64>>,
    /// Open-water rows \[J, K_T\], J increasing, interpolated linearly and extended
    /// along the end segments (give this or `kt_polynomial`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt_table: Option<Vec<[f64; 2]>>,
    /// Rate n \[rev/s\] before any command.
    pub rps: f64,
    /// Rate commands \[t s, n rev/s\] in time order: from each time on, that rate.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rps_commands: Vec<[f64; 2]>,
}

/// The rudder and its interaction with the hull.
#[allow(non_snake_case)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rudder {
    /// Movable area A_R \[m²\].
    pub area_m2: Param,
    /// Span H_R \[m\].
    pub height_m: Param,
    /// Position x′_R (≈ −0.5).
    pub xR_over_lpp: Param,
    /// Steering resistance deduction t_R.
    pub tR: Param,
    /// Rudder force increase factor a_H.
    pub aH: Param,
    /// Position of the additional lateral force x′_H.
    pub xH_over_lpp: Param,
    /// Lift gradient f_α \[1/rad\].
    pub f_alpha: Param,
    /// ε = (1 − w_R)/(1 − w_P).
    pub epsilon: Param,
    /// κ of the propeller's acceleration of the inflow.
    pub kappa: Param,
    /// Flow straightening γ_R for β_R < 0.
    pub gammaR_minus: Param,
    /// Flow straightening γ_R for β_R > 0.
    pub gammaR_plus: Param,
    /// Effective longitudinal position l′_R.
    pub lR_over_lpp: Param,
    /// δ_0 \[deg\], MMG sign (positive to starboard): the rudder angle of zero normal
    /// force straight ahead (pmm's extension; 0 in the standard method).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutral_deg: Option<Param>,
    /// The β_R range \[deg\] of the captive tests γ_R comes from (the simulator warns
    /// outside it; absent: not known).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_r_range_deg: Option<[f64; 2]>,
}

/// An MMG model (coefficient file `mmg`, spec §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MmgBlock {
    /// Where the values come from, for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The prime system of `hull` and `added_mass`.
    pub prime: Prime,
    /// Hull coefficients.
    pub hull: Hull,
    /// Added masses.
    pub added_mass: AddedMass,
    /// Propeller.
    pub propeller: Propeller,
    /// Rudder.
    pub rudder: Rudder,
}

/// What is wrong with an MMG block, and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mmg.{what}; fix: {fix}")]
pub struct MmgProblem {
    /// What is wrong (names the parameter).
    pub what: String,
    /// How to fix it.
    pub fix: String,
}

fn problem(what: String, fix: &str) -> MmgProblem {
    MmgProblem {
        what,
        fix: fix.into(),
    }
}

impl Hull {
    /// The parameters by name, in the paper's order.
    pub fn named(&self) -> [(&'static str, &Param); 17] {
        [
            ("R0", &self.R0),
            ("Xvv", &self.Xvv),
            ("Xvr", &self.Xvr),
            ("Xrr", &self.Xrr),
            ("Xvvvv", &self.Xvvvv),
            ("Yv", &self.Yv),
            ("Yr", &self.Yr),
            ("Yvvv", &self.Yvvv),
            ("Yvvr", &self.Yvvr),
            ("Yvrr", &self.Yvrr),
            ("Yrrr", &self.Yrrr),
            ("Nv", &self.Nv),
            ("Nr", &self.Nr),
            ("Nvvv", &self.Nvvv),
            ("Nvvr", &self.Nvvr),
            ("Nvrr", &self.Nvrr),
            ("Nrrr", &self.Nrrr),
        ]
    }

    fn named_mut(&mut self) -> [&mut Param; 17] {
        [
            &mut self.R0,
            &mut self.Xvv,
            &mut self.Xvr,
            &mut self.Xrr,
            &mut self.Xvvvv,
            &mut self.Yv,
            &mut self.Yr,
            &mut self.Yvvv,
            &mut self.Yvvr,
            &mut self.Yvrr,
            &mut self.Yrrr,
            &mut self.Nv,
            &mut self.Nr,
            &mut self.Nvvv,
            &mut self.Nvvr,
            &mut self.Nvrr,
            &mut self.Nrrr,
        ]
    }
}

impl MmgBlock {
    /// Every parameter by its covariance name (`mmg.hull.Yv`, `mmg.rudder.f_alpha`),
    /// the propeller rate and open-water curve left out (commands and tables).
    pub fn parameters(&self) -> Vec<(String, &Param)> {
        let mut out: Vec<(String, &Param)> = self
            .hull
            .named()
            .into_iter()
            .map(|(n, p)| (format!("mmg.hull.{n}"), p))
            .collect();
        let a = &self.added_mass;
        for (n, p) in [("mx", &a.mx), ("my", &a.my), ("Jz", &a.Jz)] {
            out.push((format!("mmg.added_mass.{n}"), p));
        }
        let p = &self.propeller;
        for (n, q) in [
            ("diameter_m", &p.diameter_m),
            ("xp_over_lpp", &p.xp_over_lpp),
            ("thrust_deduction", &p.thrust_deduction),
            ("wake_fraction_straight", &p.wake_fraction_straight),
            ("c1", &p.c1),
            ("c2_plus", &p.c2_plus),
            ("c2_minus", &p.c2_minus),
        ] {
            out.push((format!("mmg.propeller.{n}"), q));
        }
        let r = &self.rudder;
        for (n, q) in [
            ("area_m2", &r.area_m2),
            ("height_m", &r.height_m),
            ("xR_over_lpp", &r.xR_over_lpp),
            ("tR", &r.tR),
            ("aH", &r.aH),
            ("xH_over_lpp", &r.xH_over_lpp),
            ("f_alpha", &r.f_alpha),
            ("epsilon", &r.epsilon),
            ("kappa", &r.kappa),
            ("gammaR_minus", &r.gammaR_minus),
            ("gammaR_plus", &r.gammaR_plus),
            ("lR_over_lpp", &r.lR_over_lpp),
        ] {
            out.push((format!("mmg.rudder.{n}"), q));
        }
        if let Some(q) = &r.neutral_deg {
            out.push(("mmg.rudder.neutral_deg".into(), q));
        }
        out
    }

    /// The parameter of a covariance name, to change it.
    pub fn parameter_mut(&mut self, name: &str) -> Option<&mut Param> {
        let rest = name.strip_prefix("mmg.")?;
        let (group, key) = rest.split_once('.')?;
        match group {
            "hull" => {
                let i = self.hull.named().iter().position(|(n, _)| *n == key)?;
                self.hull.named_mut().into_iter().nth(i)
            }
            "added_mass" => {
                let a = &mut self.added_mass;
                match key {
                    "mx" => Some(&mut a.mx),
                    "my" => Some(&mut a.my),
                    "Jz" => Some(&mut a.Jz),
                    _ => None,
                }
            }
            "propeller" => {
                let p = &mut self.propeller;
                match key {
                    "diameter_m" => Some(&mut p.diameter_m),
                    "xp_over_lpp" => Some(&mut p.xp_over_lpp),
                    "thrust_deduction" => Some(&mut p.thrust_deduction),
                    "wake_fraction_straight" => Some(&mut p.wake_fraction_straight),
                    "c1" => Some(&mut p.c1),
                    "c2_plus" => Some(&mut p.c2_plus),
                    "c2_minus" => Some(&mut p.c2_minus),
                    _ => None,
                }
            }
            "rudder" => {
                let r = &mut self.rudder;
                match key {
                    "area_m2" => Some(&mut r.area_m2),
                    "height_m" => Some(&mut r.height_m),
                    "xR_over_lpp" => Some(&mut r.xR_over_lpp),
                    "tR" => Some(&mut r.tR),
                    "aH" => Some(&mut r.aH),
                    "xH_over_lpp" => Some(&mut r.xH_over_lpp),
                    "f_alpha" => Some(&mut r.f_alpha),
                    "epsilon" => Some(&mut r.epsilon),
                    "kappa" => Some(&mut r.kappa),
                    "gammaR_minus" => Some(&mut r.gammaR_minus),
                    "gammaR_plus" => Some(&mut r.gammaR_plus),
                    "lR_over_lpp" => Some(&mut r.lR_over_lpp),
                    "neutral_deg" => r.neutral_deg.as_mut(),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// The block with its hull and added masses in the prime system `to` (the draft
    /// d and length L \[m\] of the ship): pmm = mmg · d/L, exactly, se included.
    pub fn in_prime(&self, to: Prime, lpp: f64, draft: f64) -> MmgBlock {
        if to == self.prime {
            return self.clone();
        }
        let k = match to {
            Prime::Pmm => draft / lpp,
            Prime::Mmg => lpp / draft,
        };
        let mut out = self.clone();
        out.prime = to;
        for p in out.hull.named_mut() {
            *p = p.scaled(k);
        }
        let a = &mut out.added_mass;
        for p in [&mut a.mx, &mut a.my, &mut a.Jz] {
            *p = p.scaled(k);
        }
        out
    }

    /// Checks every value: finite, in its physical range; the K_T curve reaching zero
    /// thrust at some J > 0; a positive rate; the draft where the prime system needs it.
    pub fn check(&self, draft: Option<f64>) -> Result<(), MmgProblem> {
        for (name, p) in self.parameters() {
            let v = p.value();
            if !v.is_finite() || p.se().is_some_and(|s| !(s.is_finite() && s >= 0.0)) {
                return Err(problem(
                    format!(
                        "{} is not a finite value with a standard error of zero or more",
                        &name[4..]
                    ),
                    "give a number (and an se ≥ 0)",
                ));
            }
        }
        if self.prime == Prime::Mmg && draft.is_none() {
            return Err(problem(
                "prime is mmg, which divides by L·d, but the file gives no ship.draft".into(),
                "give ship.draft in m, or the values in pmm's prime system (\"prime\": \"pmm\")",
            ));
        }
        let p = &self.propeller;
        let r = &self.rudder;
        let positive = [
            ("propeller.diameter_m", p.diameter_m.value()),
            ("rudder.area_m2", r.area_m2.value()),
            ("rudder.height_m", r.height_m.value()),
            ("rudder.f_alpha", r.f_alpha.value()),
            ("rudder.epsilon", r.epsilon.value()),
            ("propeller.c2_plus", p.c2_plus.value()),
            ("propeller.c2_minus", p.c2_minus.value()),
        ];
        for (name, v) in positive {
            if v <= 0.0 {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "give a positive value",
                ));
            }
        }
        let fractions = [
            ("propeller.thrust_deduction", p.thrust_deduction.value()),
            (
                "propeller.wake_fraction_straight",
                p.wake_fraction_straight.value(),
            ),
            ("rudder.tR", r.tR.value()),
        ];
        for (name, v) in fractions {
            if !(0.0..1.0).contains(&v) {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "a deduction or wake fraction lies in [0, 1)",
                ));
            }
        }
        for (name, v) in [
            ("propeller.c1", p.c1.value()),
            ("rudder.kappa", r.kappa.value()),
            ("rudder.gammaR_minus", r.gammaR_minus.value()),
            ("rudder.gammaR_plus", r.gammaR_plus.value()),
        ] {
            if v < 0.0 {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "give a value of zero or more",
                ));
            }
        }
        self.check_rate()?;
        KtCurve::from_block(p)?;
        if let Some([lo, hi]) = r.beta_r_range_deg {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(problem(
                    "rudder.beta_r_range_deg is not a range [low, high] in degrees".into(),
                    "give two finite angles, the lower first",
                ));
            }
        }
        Ok(())
    }

    fn check_rate(&self) -> Result<(), MmgProblem> {
        let p = &self.propeller;
        if !(p.rps.is_finite() && p.rps > 0.0) {
            return Err(problem(
                format!("propeller.rps is {}", crate::core::text::num(p.rps)),
                "give the rate ahead in rev/s, above zero (the MMG propeller model holds ahead only)",
            ));
        }
        let mut last = f64::NEG_INFINITY;
        for [t, n] in &p.rps_commands {
            if !(t.is_finite() && *t >= last && n.is_finite() && *n > 0.0) {
                return Err(problem(
                    format!(
                        "propeller.rps_commands has [{}, {}]",
                        crate::core::text::num(*t),
                        crate::core::text::num(*n)
                    ),
                    "give [time s, rate rev/s] rows in time order, each rate above zero",
                ));
            }
            last = *t;
        }
        Ok(())
    }
}

/// The open-water curve K_T(J).
#[derive(Debug, Clone, PartialEq)]
pub enum KtCurve {
    /// k0 + k1 J + k2 J² + …
    Polynomial(Vec<f64>),
    /// Rows \[J, K_T\].
    Table(Vec<[f64; 2]>),
}

impl KtCurve {
    /// The block's curve, checked: exactly one of the two forms, K_T(0) > 0, and a J > 0
    /// where the thrust reaches zero.
    pub fn from_block(p: &Propeller) -> Result<KtCurve, MmgProblem> {
        let curve = match (&p.kt_polynomial, &p.kt_table) {
            (Some(k), None) if !k.is_empty() && k.iter().all(|c| c.is_finite()) => {
                KtCurve::Polynomial(k.clone())
            }
            (None, Some(t))
                if t.len() >= 2
                    && t.iter().flatten().all(|x| x.is_finite())
                    && t.windows(2).all(|w| w[1][0] > w[0][0]) =>
            {
                KtCurve::Table(t.clone())
            }
            _ => {
                return Err(problem(
                    "propeller needs one open-water curve: kt_polynomial [k0, k1, k2] or kt_table [[J, K_T], ...] with J increasing (both finite)".into(),
                    "give exactly one of the two",
                ))
            }
        };
        if curve.kt(0.0) <= 0.0 {
            return Err(problem(
                format!(
                    "propeller's K_T at J = 0 is {}",
                    crate::core::text::num(curve.kt(0.0))
                ),
                "give the open-water curve of a propeller ahead (K_T > 0 at bollard)",
            ));
        }
        if curve.zero_thrust_j().is_none() {
            return Err(problem(
                "propeller's K_T curve never reaches zero thrust at an advance ratio J > 0 (up to J = 3)".into(),
                "give the open-water curve up to and past its zero-thrust J (measured rows, or a polynomial fitted to them)",
            ));
        }
        Ok(curve)
    }

    /// K_T at J.
    pub fn kt(&self, j: f64) -> f64 {
        match self {
            KtCurve::Polynomial(k) => k.iter().rev().fold(0.0, |acc, c| acc * j + c),
            KtCurve::Table(t) => {
                let i = t
                    .windows(2)
                    .position(|w| j <= w[1][0])
                    .unwrap_or(t.len() - 2);
                let ([j0, k0], [j1, k1]) = (t[i], t[i + 1]);
                k0 + (j - j0) * (k1 - k0) / (j1 - j0)
            }
        }
    }

    /// The first J > 0 (up to 3) where K_T reaches zero.
    pub fn zero_thrust_j(&self) -> Option<f64> {
        let n = 3000;
        let mut prev = self.kt(0.0);
        for i in 1..=n {
            let j = 3.0 * i as f64 / n as f64;
            let k = self.kt(j);
            if prev > 0.0 && k <= 0.0 {
                return Some(j);
            }
            prev = k;
        }
        None
    }
}

/// The MMG model prepared for evaluation: dimensional factors, pmm's prime system.
#[derive(Debug, Clone)]
pub struct Mmg {
    /// The block as given (reported, perturbed by studies).
    pub block: MmgBlock,
    rho: f64,
    lpp: f64,
    /// Hull coefficients in pmm's prime system, the paper's order.
    hull: [f64; 17],
    /// Added masses m_x, m_y \[kg\], J_z \[kg m²\].
    pub added: [f64; 3],
    kt: KtCurve,
    d: f64,
    xp: f64,
    tp: f64,
    wp0: f64,
    c1: f64,
    c2: [f64; 2],
    area: f64,
    eta: f64,
    xr: f64,
    tr: f64,
    ah: f64,
    xh: f64,
    f_alpha: f64,
    eps: f64,
    kappa: f64,
    gamma: [f64; 2],
    lr: f64,
    neutral: f64,
}

/// What the MMG model sees and gives at a state (forces \[N\], moment \[N m\]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MmgState {
    /// Hull X, Y, N.
    pub hull: [f64; 3],
    /// Propeller X, Y, N (Y = N = 0).
    pub propeller: [f64; 3],
    /// Rudder X, Y, N (with the hull's interaction t_R, a_H, x_H).
    pub rudder: [f64; 3],
    /// The added masses' Coriolis terms m_y v r, −m_x u r, 0.
    pub added_coriolis: [f64; 3],
    /// β_P \[rad\].
    pub beta_p: f64,
    /// w_P.
    pub wake: f64,
    /// J_P.
    pub advance_ratio: f64,
    /// K_T(J_P).
    pub kt: f64,
    /// Thrust T \[N\].
    pub thrust_n: f64,
    /// u_R, v_R \[m/s\].
    pub u_r: f64,
    /// v_R \[m/s\].
    pub v_r: f64,
    /// β_R \[rad\].
    pub beta_r: f64,
    /// α_R \[rad\] (MMG sign).
    pub alpha_r: f64,
    /// Rudder normal force F_N \[N\].
    pub normal_force_n: f64,
}

impl MmgState {
    /// The sum of every part \[X, Y, N\].
    pub fn total(&self) -> [f64; 3] {
        let mut f = [0.0; 3];
        for part in [self.hull, self.propeller, self.rudder, self.added_coriolis] {
            for c in 0..3 {
                f[c] += part[c];
            }
        }
        f
    }
}

impl Mmg {
    /// Prepares a checked block for a ship of length `lpp` \[m\], density ρ, draft d \[m\]
    /// (needed for the MMG prime system).
    pub fn new(
        block: &MmgBlock,
        lpp: f64,
        rho: f64,
        draft: Option<f64>,
    ) -> Result<Mmg, MmgProblem> {
        block.check(draft)?;
        let pmm = block.in_prime(Prime::Pmm, lpp, draft.unwrap_or(lpp));
        let hull: Vec<f64> = pmm.hull.named().iter().map(|(_, p)| p.value()).collect();
        let q3 = 0.5 * rho * lpp.powi(3);
        let a = &pmm.added_mass;
        let p = &block.propeller;
        let r = &block.rudder;
        let d = p.diameter_m.value();
        Ok(Mmg {
            rho,
            lpp,
            hull: hull.try_into().expect("17 hull parameters"),
            added: [
                a.mx.value() * q3,
                a.my.value() * q3,
                a.Jz.value() * q3 * lpp * lpp,
            ],
            kt: KtCurve::from_block(p)?,
            d,
            xp: p.xp_over_lpp.value(),
            tp: p.thrust_deduction.value(),
            wp0: p.wake_fraction_straight.value(),
            c1: p.c1.value(),
            c2: [p.c2_minus.value(), p.c2_plus.value()],
            area: r.area_m2.value(),
            eta: d / r.height_m.value(),
            xr: r.xR_over_lpp.value() * lpp,
            tr: r.tR.value(),
            ah: r.aH.value(),
            xh: r.xH_over_lpp.value() * lpp,
            f_alpha: r.f_alpha.value(),
            eps: r.epsilon.value(),
            kappa: r.kappa.value(),
            gamma: [r.gammaR_minus.value(), r.gammaR_plus.value()],
            lr: r.lR_over_lpp.value(),
            neutral: r
                .neutral_deg
                .as_ref()
                .map_or(0.0, |p| p.value().to_radians()),
            block: block.clone(),
        })
    }

    /// The propeller rate \[rev/s\] at time t (the block's commands, else its rate).
    pub fn rps(&self, t: f64) -> f64 {
        let p = &self.block.propeller;
        p.rps_commands
            .iter()
            .rev()
            .find(|[from, _]| *from <= t)
            .map_or(p.rps, |[_, n]| *n)
    }

    /// The forces at body velocities (u, v, r) \[m/s, rad/s\], pmm's rudder angle δ
    /// \[rad\] (positive to port) and the rate n \[rev/s\].
    pub fn state(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> MmgState {
        let (rho, l) = (self.rho, self.lpp);
        let speed2 = u * u + v * v;
        let speed = speed2.sqrt();
        let mut s = MmgState {
            added_coriolis: [self.added[1] * v * r, -self.added[0] * u * r, 0.0],
            ..MmgState::default()
        };
        let (vp, rp, beta) = if speed > 1e-9 {
            (v / speed, r * l / speed, (-v).atan2(u))
        } else {
            (0.0, 0.0, 0.0)
        };
        let h = &self.hull;
        let q = 0.5 * rho * l * l * speed2;
        s.hull = [
            q * (-h[0] + h[1] * vp * vp + h[2] * vp * rp + h[3] * rp * rp + h[4] * vp.powi(4)),
            q * (h[5] * vp
                + h[6] * rp
                + h[7] * vp.powi(3)
                + h[8] * vp * vp * rp
                + h[9] * vp * rp * rp
                + h[10] * rp.powi(3)),
            q * l
                * (h[11] * vp
                    + h[12] * rp
                    + h[13] * vp.powi(3)
                    + h[14] * vp * vp * rp
                    + h[15] * vp * rp * rp
                    + h[16] * rp.powi(3)),
        ];
        // Propeller.
        let beta_p = beta - self.xp * rp;
        let c2 = if beta_p > 0.0 { self.c2[1] } else { self.c2[0] };
        let one_minus_w =
            (1.0 - self.wp0) * (1.0 + (1.0 - (-self.c1 * beta_p.abs()).exp()) * (c2 - 1.0));
        let ua = u * one_minus_w;
        let j = ua / (n * self.d);
        let kt = self.kt.kt(j);
        let thrust = rho * n * n * self.d.powi(4) * kt;
        s.propeller = [(1.0 - self.tp) * thrust, 0.0, 0.0];
        // Rudder: u(1 − w_P)·√(1 + 8K_T/(πJ²)) written as √(u_a² + 8K_T n²D²/π), finite at J = 0.
        let slip = (ua * ua + 8.0 * kt * n * n * self.d * self.d / std::f64::consts::PI)
            .max(0.0)
            .sqrt();
        let accelerated = ua + self.kappa * (slip - ua);
        let u_r = self.eps
            * (self.eta * accelerated * accelerated + (1.0 - self.eta) * ua * ua)
                .max(0.0)
                .sqrt();
        let beta_r = beta - self.lr * rp;
        let gamma = if beta_r < 0.0 {
            self.gamma[0]
        } else {
            self.gamma[1]
        };
        let v_r = speed * gamma * beta_r;
        let delta_mmg = -delta;
        let alpha_r = delta_mmg - self.neutral - v_r.atan2(u_r);
        let f_n = 0.5 * rho * self.area * (u_r * u_r + v_r * v_r) * self.f_alpha * alpha_r.sin();
        let (sd, cd) = delta_mmg.sin_cos();
        s.rudder = [
            -(1.0 - self.tr) * f_n * sd,
            -(1.0 + self.ah) * f_n * cd,
            -(self.xr + self.ah * self.xh) * f_n * cd,
        ];
        s.beta_p = beta_p;
        s.wake = 1.0 - one_minus_w;
        s.advance_ratio = j;
        s.kt = kt;
        s.thrust_n = thrust;
        s.u_r = u_r;
        s.v_r = v_r;
        s.beta_r = beta_r;
        s.alpha_r = alpha_r;
        s.normal_force_n = f_n;
        s
    }

    /// The self-propulsion rate \[rev/s\]: where the propeller's X balances the hull's
    /// resistance straight ahead at speed u \[m/s\] (δ = δ_0's trim aside).
    pub fn self_propulsion_rps(&self, u: f64) -> Option<f64> {
        let resist = -self.state(u, 0.0, 0.0, 0.0, 1.0).hull[0];
        if resist <= 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (1e-6, 1.0);
        let x = |n: f64| self.state(u, 0.0, 0.0, 0.0, n).propeller[0] - resist;
        while x(hi) < 0.0 {
            hi *= 2.0;
            if hi > 1e6 {
                return None;
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if x(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}
