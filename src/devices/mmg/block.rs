//! The MMG block of a coefficient file: its parameters, their names and prime systems.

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
    /// The value and se it was updated from (`method: free-running`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<Prior>,
}

/// The value and standard error a parameter was updated from (spec §3, `free-running`):
/// a derivative's or an MMG parameter's `prior`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Prior {
    /// The prior value.
    pub value: f64,
    /// The prior standard error.
    pub se: f64,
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
            prior: None,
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
    /// Joint covariances of parameters fitted together (one block per identification
    /// step; parameters in different blocks, or in none, are independent).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub covariance: Vec<MmgCovariance>,
}

/// The joint covariance of some of a block's parameters, by their covariance names
/// (`mmg.rudder.epsilon`), the matrix in the order of `names` (symmetric).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MmgCovariance {
    /// The parameters' covariance names.
    pub names: Vec<String>,
    /// The covariance, in the parameters' units.
    pub matrix: Vec<Vec<f64>>,
}

impl MmgCovariance {
    /// The block without the parameters `gone` (their rows and columns): the marginal
    /// of the others.
    pub fn without(&self, gone: &[String]) -> MmgCovariance {
        let keep: Vec<usize> = (0..self.names.len())
            .filter(|&i| !gone.contains(&self.names[i]))
            .collect();
        MmgCovariance {
            names: keep.iter().map(|&i| self.names[i].clone()).collect(),
            matrix: keep
                .iter()
                .map(|&i| keep.iter().map(|&j| self.matrix[i][j]).collect())
                .collect(),
        }
    }
}

/// True for an MMG parameter that is a given dimension of the ship (a diameter, an
/// area, a span, by its covariance name `…_m`, `…_m2`): not identified, so neither
/// sampled with an assumed standard error nor ranked.
pub fn is_dimension(name: &str) -> bool {
    name.ends_with("_m") || name.ends_with("_m2")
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

    /// The parameter of a covariance name (`mmg.hull.Yv`), as [`MmgBlock::parameters`]
    /// lists it.
    pub fn parameter(&self, name: &str) -> Option<&Param> {
        self.parameters()
            .into_iter()
            .find(|(n, _)| n == name)
            .map(|(_, p)| p)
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
        // The covariance of the scaled values scales with both factors.
        let factor = |n: &str| {
            if n.starts_with("mmg.hull.") || n.starts_with("mmg.added_mass.") {
                k
            } else {
                1.0
            }
        };
        for c in &mut out.covariance {
            let f: Vec<f64> = c.names.iter().map(|n| factor(n)).collect();
            for (i, row) in c.matrix.iter_mut().enumerate() {
                for (j, x) in row.iter_mut().enumerate() {
                    *x *= f[i] * f[j];
                }
            }
        }
        out
    }
}
