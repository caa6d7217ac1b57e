//! The reduced structures and the reduction itself.

use super::error::ReduceError;
use crate::coefficients::{merge, CoefficientFile, Derivative};
use crate::core::terms::{Force, Term, Var};
use serde::Serialize;
use std::path::Path;

/// The thesis's reduced structures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Bare hull, Eq. 6.9–6.11.
    BareHull,
    /// Hull with a working bow tunnel thruster, Eq. 6.12–6.14.
    BowThruster,
    /// Hull + bow-thruster increment + azimuth thrusters, balanced in X at U0,
    /// Eq. 6.22–6.24.
    Integrated,
}

impl std::str::FromStr for Preset {
    type Err = ReduceError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "bare-hull" => Ok(Preset::BareHull),
            "bow-thruster" => Ok(Preset::BowThruster),
            "integrated" => Ok(Preset::Integrated),
            _ => Err(ReduceError::UnknownPreset(s.into())),
        }
    }
}

impl Preset {
    /// The preset's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::BareHull => "bare-hull",
            Preset::BowThruster => "bow-thruster",
            Preset::Integrated => "integrated",
        }
    }

    /// The equations it follows.
    pub fn equations(self) -> &'static str {
        match self {
            Preset::BareHull => "Eq. 6.9–6.11",
            Preset::BowThruster => "Eq. 6.12–6.14",
            Preset::Integrated => "Eq. 6.22–6.24",
        }
    }

    /// The derivatives kept, read with `shared/seed/ERRATA.md` (e.g. `Y_v̇v v̇v²` is
    /// `Y_v̇vv`, `N_rrv r²` is `N_rrv r²v`).
    pub fn terms(self) -> Vec<Term> {
        let names: &[&str] = match self {
            Preset::BareHull => &[
                "X0", "Xu", "Xuuu", "Xudot", "Xvv", "Xrdotr", "Xrrr", "Xrv", //
                "Y0", "Yv", "Yvvv", "Yvdot", "Yvdotvv", "Yr", "Yrrr", "Yrdot", "Yrdotrr", "Yrrv",
                "Yvvr", //
                "N0", "Nv", "Nvvv", "Nvdot", "Nvdotvv", "Nr", "Nrrr", "Nrdot", "Nrdotrr", "Nrrv",
                "Nvvr",
            ],
            Preset::BowThruster => &[
                "X0", "Xu", "Xudot", "Xvv", "Xrdotr", "Xrrr", "Xrv", //
                "Y0", "Yu", "Yv", "Yvvv", "Yvdot", "Yvdotvv", "Yr", "Yvvr", "Yrdot", "Yrdotrr",
                "Yrrr", "Yrrv", //
                "N0", "Nu", "Nv", "Nvvv", "Nvdot", "Nvdotvv", "Nr", "Nrrr", "Nrdot", "Nrdotrr",
                "Nrrv", "Nvvr",
            ],
            Preset::Integrated => &[
                "X0", "Xu", "Xudot", "Xvv", "Xrrr", "Xrv", //
                "Y0", "Yu", "Yv", "Yvvv", "Yvdot", "Yr", "Yvvr", "Yrdot", "Yrrr", "Yrrv", "Yd",
                "Yddd", //
                "N0", "Nu", "Nv", "Nvvv", "Nvdot", "Nr", "Nrrr", "Nrdot", "Nrrv", "Nvvr", "Nd",
                "Nddd",
            ],
        };
        // Every name is one of spec §1 (a unit test holds each preset's count).
        names.iter().filter_map(|n| n.parse().ok()).collect()
    }
}

/// A derivative left out of a reduced set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dropped {
    /// Name.
    pub name: String,
    /// Its value \[nd\].
    pub nd: f64,
}

/// A reduced set and what was done to get it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reduction {
    /// The reduced coefficient file.
    pub file: CoefficientFile,
    /// Kept derivatives, in the model's order.
    pub kept: Vec<String>,
    /// Dropped derivatives.
    pub dropped: Vec<Dropped>,
    /// Derivatives the structure asks for that the model does not have.
    pub absent: Vec<String>,
    /// What else was done (balances, kept-unranked terms).
    pub notes: Vec<String>,
}

fn keep_only(model: &CoefficientFile, keep: &dyn Fn(&Term) -> bool, label: &str) -> Reduction {
    let mut file = model.clone();
    file.name = format!("{} — reduced ({label})", model.name);
    file.derivatives.clear();
    let mut kept = Vec::new();
    let mut dropped = Vec::new();
    for (t, d) in &model.derivatives {
        if keep(t) {
            file.derivatives.insert(t.clone(), d.clone());
            kept.push(t.name());
        } else {
            dropped.push(Dropped {
                name: t.name(),
                nd: d.nd,
            });
        }
    }
    // The kept terms' joint distribution is the marginal: their rows and columns.
    file.covariance = model
        .covariance
        .as_ref()
        .and_then(|c| c.restrict(&|n| kept.iter().any(|k| *k == n.name())));
    Reduction {
        file,
        kept,
        dropped,
        absent: Vec::new(),
        notes: Vec::new(),
    }
}

fn has(model: &CoefficientFile, t: &Term) -> bool {
    model.derivatives.contains_key(t)
}

/// The structure a set is reduced to.
#[derive(Debug, Clone, Copy)]
pub enum Structure<'a> {
    /// What the ranking in this `sensitivity.csv` marks significant ([`from_ranking`]).
    Ranking(&'a Path),
    /// A thesis preset by name ([`preset_keeping`]).
    Preset(&'a str),
}

/// Reduces the sum of `files` to `structure`, keeping `keep` as well: what
/// `pmm reduce` does with a ranking or a preset and a list to keep.
///
/// # Errors
/// [`ReduceError`] when the files do not merge or a term the structure needs is missing.
pub fn reduce(
    files: &[CoefficientFile],
    structure: Structure<'_>,
    keep: &[Term],
) -> Result<Reduction, ReduceError> {
    match structure {
        Structure::Ranking(p) => from_ranking(files, &read_ranking(p)?, keep),
        Structure::Preset(name) => preset_keeping(files, name.parse()?, keep),
    }
}

/// [`preset`], and then every derivative of `keep` that the model has and the preset
/// dropped, kept too (the always-keep list of `pmm reduce`).
///
/// # Errors
/// [`ReduceError`] when the files do not merge or a term the preset needs is missing.
pub fn preset_keeping(
    files: &[CoefficientFile],
    structure: Preset,
    keep: &[Term],
) -> Result<Reduction, ReduceError> {
    let full = merge(files)?;
    let mut r = preset(files, structure)?;
    for t in keep {
        let name = t.name();
        if let Some(d) = full.derivatives.get(t) {
            if !r.kept.contains(&name) {
                r.file.derivatives.insert(t.clone(), d.clone());
                r.kept.push(name.clone());
                r.dropped.retain(|x| x.name != name);
            }
        }
    }
    Ok(r)
}

/// Reduces the sum of `files` to a preset structure.
///
/// `integrated` needs the azimuth thrusters, as terms (`Yd`, `Nd`) or as devices, and
/// sets X0 so that X = 0 at U0, the longitudinal balance of Eq. 6.22: zero with thruster
/// terms, minus the devices' thrust with devices; what the inputs' X0 added up to is
/// noted. Devices are kept as they are.
///
/// # Errors
/// [`ReduceError`] when the files do not merge or a term the preset needs is missing.
pub fn preset(files: &[CoefficientFile], preset: Preset) -> Result<Reduction, ReduceError> {
    let model = merge(files)?;
    if model.derivatives.is_empty() && model.mmg.is_some() {
        return Err(ReduceError::Missing {
            what: format!(
                "the model is an MMG model without derivatives, and the {} preset is an Abkowitz structure",
                preset.name()
            ),
            fix: "reduce an MMG model by its sensitivity ranking (⟨from='DIR/sensitivity.csv'⟩ of `pmm sensitivity`)".into(),
        });
    }
    let terms = preset.terms();
    let device_thrust: f64 = model.azimuth_thrusters.iter().map(|t| t.x0).sum();
    if preset == Preset::Integrated && model.azimuth_thrusters.is_empty() {
        let missing: Vec<String> = [Force::Y, Force::N]
            .map(|f| Term::of(f, &[Var::D]))
            .iter()
            .filter(|t| !has(&model, t))
            .map(Term::name)
            .collect();
        if !missing.is_empty() {
            return Err(ReduceError::Missing {
                what: format!(
                    "the integrated model (Eq. 6.22–6.24) includes the azimuth thrusters, but the model has no {}",
                    missing.join(", ")
                ),
                fix: "give the thrusters' coefficient file too, e.g. fixtures/osv-sim/azimuth.coefficients.json".into(),
            });
        }
    }
    let mut r = keep_only(
        &model,
        &|t| terms.contains(t),
        &format!("preset {}, {}", preset.name(), preset.equations()),
    );
    r.absent = terms
        .iter()
        .filter(|t| !has(&model, t))
        .map(|t| t.name())
        .collect();
    if preset == Preset::Integrated {
        let x0 = Term::constant(Force::X);
        let before = model.derivatives.nd_or_zero(&x0);
        // With thruster devices, their thrust is part of the balance.
        let balance = -device_thrust;
        let scale = x0.prime_scale(model.ship.rho, model.ship.lpp, model.reference_speed);
        r.file.derivatives.insert(
            x0.clone(),
            Derivative {
                prior: None,
                nd: balance,
                si: Some(balance * scale),
                se: None,
                from: None,
                method: Some("balance".into()),
            },
        );
        if !r.kept.contains(&x0.name()) {
            r.kept.insert(0, x0.name());
        }
        // The balanced X0 is set, not estimated: it leaves the covariance.
        r.file.covariance = r
            .file
            .covariance
            .as_ref()
            .and_then(|c| c.restrict(&|n| *n != x0));
        r.absent.retain(|n| *n != x0.name());
        r.notes.push(format!(
            "X0 set to {balance:.6e} so that X = 0 at U0, the longitudinal balance of Eq. 6.22 (the thruster devices give {device_thrust:.6e}): the inputs' X0 added up to {:.6e} ({:.3} kN)",
            before,
            before * scale / 1e3
        ));
    }
    Ok(r)
}

/// One row of a `sensitivity.csv`: name and whether it is significant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankedName {
    /// Derivative.
    pub name: String,
    /// The `significant` column.
    pub significant: bool,
}

impl RankedName {
    /// Adds a ranking's row to `out`; of several passes (±p), significant in any counts.
    pub fn add(out: &mut Vec<RankedName>, name: &str, significant: bool) {
        match out.iter_mut().find(|r| r.name == name) {
            Some(r) => r.significant |= significant,
            None => out.push(RankedName {
                name: name.into(),
                significant,
            }),
        }
    }
}

/// Reads the `name` and `significant` columns of a `sensitivity.csv` written by
/// `pmm sensitivity` (other columns are ignored).
///
/// # Errors
/// [`ReduceError::Ranking`] for a file that cannot be read or a row that is not a ranking's (with its line and the fix).
pub fn read_ranking(path: &Path) -> Result<Vec<RankedName>, ReduceError> {
    let err = |line: usize, what: String, fix: &str| ReduceError::Ranking {
        path: path.display().to_string(),
        line,
        what,
        fix: fix.into(),
    };
    let t = crate::ingest::read_text_table(path).map_err(|e| {
        err(
            0,
            e.to_string(),
            "give the sensitivity.csv that `pmm sensitivity` writes",
        )
    })?;
    let (Some(names), Some(sig)) = (t.column("name"), t.column("significant")) else {
        return Err(err(
            1,
            "the header has no `name` and `significant` columns".into(),
            "give the sensitivity.csv that `pmm sensitivity` writes",
        ));
    };
    let mut out: Vec<RankedName> = Vec::new();
    for (i, (name, s)) in names.iter().zip(sig).enumerate() {
        let line = i + 1;
        let name = name.as_deref().unwrap_or("").trim();
        if name.parse::<Term>().is_err() && !name.starts_with("mmg.") {
            return Err(err(
                line + 1,
                format!(
                    "`{name}` in column `name` is neither a derivative nor an MMG parameter name"
                ),
                "use a name of spec §1, or an MMG parameter such as mmg.hull.Yr",
            ));
        }
        let significant = match s.as_deref().map(str::trim) {
            Some("true") => true,
            Some("false") => false,
            other => {
                return Err(err(
                    line + 1,
                    format!("`{}` in column `significant`", other.unwrap_or("")),
                    "write true or false",
                ))
            }
        };
        RankedName::add(&mut out, name, significant);
    }
    if out.is_empty() {
        return Err(err(0, "no rows".into(), "run `pmm sensitivity` first"));
    }
    Ok(out)
}

/// Reduces the sum of `files` to what a ranking marks significant, plus `always`.
/// Derivatives the ranking does not list were not studied and are kept (noted).
///
/// # Errors
/// [`ReduceError`] when the files do not merge or a ranked term is missing from them.
pub fn from_ranking(
    files: &[CoefficientFile],
    ranking: &[RankedName],
    always: &[Term],
) -> Result<Reduction, ReduceError> {
    let model = merge(files)?;
    let ranked: Vec<(Term, bool)> = ranking
        .iter()
        .filter_map(|r| Some((r.name.parse().ok()?, r.significant)))
        .collect();
    let keep = |t: &Term| {
        always.contains(t)
            || ranked
                .iter()
                .find(|(rt, _)| rt == t)
                .is_none_or(|(_, s)| *s)
    };
    let mut r = keep_only(&model, &keep, "significant in the sensitivity ranking");
    let unranked: Vec<String> = r
        .file
        .derivatives
        .terms()
        .filter(|t| !ranked.iter().any(|(rt, _)| rt == *t))
        .map(Term::name)
        .collect();
    if !unranked.is_empty() {
        r.notes.push(format!(
            "kept without a ranking (not in the sensitivity file): {}",
            unranked.join(", ")
        ));
    }
    r.absent = ranked
        .iter()
        .filter(|(t, _)| !has(&model, t))
        .map(|(t, _)| t.name())
        .collect();
    reduce_mmg(&mut r, ranking);
    Ok(r)
}

/// The MMG part of a reduction by ranking: each hull term ranked not significant is set
/// to zero (and leaves the block's covariance). R′0, Y′v, Y′r, N′v, N′r, the added
/// masses, the propeller and the rudder stay whatever their rank: without them there is
/// no self-propulsion balance, course stability or rudder force (a ±10 % ranking finds
/// Y′v insignificant, yet the KVLCC2 without it diverges).
fn reduce_mmg(r: &mut Reduction, ranking: &[RankedName]) {
    let Some(block) = r.file.mmg.as_mut() else {
        return;
    };
    let mut zeroed = Vec::new();
    let mut held = Vec::new();
    let structural = ["R0", "Yv", "Yr", "Nv", "Nr"].map(|k| format!("mmg.hull.{k}"));
    for rn in ranking
        .iter()
        .filter(|rn| rn.name.starts_with("mmg.") && !rn.significant)
    {
        let droppable = rn.name.starts_with("mmg.hull.") && !structural.contains(&rn.name);
        let Some(p) = block.parameter_mut(&rn.name) else {
            r.absent.push(rn.name.clone());
            continue;
        };
        if !droppable {
            held.push(rn.name.clone());
        } else if p.value() != 0.0 {
            r.dropped.push(Dropped {
                name: rn.name.clone(),
                nd: p.value(),
            });
            *p = crate::devices::mmg::Param::full(
                0.0,
                None,
                "not significant in the sensitivity ranking",
                "dropped",
            );
            zeroed.push(rn.name.clone());
        }
    }
    block.covariance = block
        .covariance
        .iter()
        .map(|c| c.without(&zeroed))
        .filter(|c| !c.names.is_empty())
        .collect();
    if !held.is_empty() {
        r.notes.push(format!(
            "kept although not significant (an MMG model has no structure without them): {}",
            held.join(", ")
        ));
    }
}

/// How well the full and the reduced model reconstruct one record (Fig. 6.17):
/// [`crate::identify::record_nrms`] of X, Y, N, means removed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunNrms {
    /// Run id.
    pub run: String,
    /// NRMS of X, Y, N by the full model.
    pub full: [f64; 3],
    /// NRMS of X, Y, N by the reduced model.
    pub reduced: [f64; 3],
}

/// The reconstruction of every run in `runs` (already fitted) by the `full` and the
/// `reduced` set, means removed (so a propulsion-balance X0 does not count).
pub fn reconstruction<'a>(
    runs: impl IntoIterator<Item = &'a crate::identify::RunFit>,
    full: &CoefficientFile,
    reduced: &CoefficientFile,
) -> Vec<RunNrms> {
    let (mf, mr) = (full.model(), reduced.model());
    runs.into_iter()
        .map(|r| RunNrms {
            run: r.spec.id.clone(),
            full: crate::identify::record_nrms(&mf, r, true),
            reduced: crate::identify::record_nrms(&mr, r, true),
        })
        .collect()
}
