//! The sum of coefficient files ([`merge`]): the model that `pmm simulate A B ...`
//! integrates, and the checks that the files describe one ship.

use crate::coefficients::derivatives::Derivative;
use crate::coefficients::derivatives::Derivatives;
use crate::coefficients::file::CoefficientFile;
use crate::coefficients::file::Ship;
use crate::coefficients::joint::merged_covariance;
use crate::core::terms::Term;
use indexmap::IndexMap;

/// Two coefficient files that cannot be added up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// No file given.
    #[error("no coefficient file given")]
    Empty,
    /// The files describe different ships or conventions.
    #[error("`{first}` and `{other}` differ in {what}: sets that add up must share lpp, rho, reference_speed, speed_scaling and rigid_body; fix: {fix}", fix = self.fix_text())]
    Incompatible {
        /// Name of the first file.
        first: String,
        /// Name of the file that differs.
        other: String,
        /// What differs.
        what: String,
    },
    /// Two files give different values of a ship datum (mass, izz, xg, beam, draft).
    #[error("`{first}` gives {field} {a} and `{other}` gives {b}: the files describe one ship; fix: {fix}", fix = self.fix_text())]
    ShipConflict {
        /// The datum.
        field: &'static str,
        /// The first file that gives it.
        first: String,
        /// Its value there.
        a: String,
        /// The file that differs.
        other: String,
        /// Its value there.
        b: String,
    },
    /// More than one file holds an MMG model.
    #[error("`{first}` and `{other}` both carry an `mmg` model: a ship has one hull, propeller and rudder; fix: {fix}", fix = self.fix_text())]
    TwoMmg {
        /// The first file with one.
        first: String,
        /// The next.
        other: String,
    },
    /// More than one file describes the low-speed hull.
    #[error("`{first}` and `{other}` both carry `low_speed`: a ship has one hull; fix: {fix}", fix = self.fix_text())]
    TwoLowSpeed {
        /// The first file with one.
        first: String,
        /// The next.
        other: String,
    },
}

/// Two files can be added up: the same Lpp, ρ, U0, speed scaling and rigid-body
/// convention.
fn check_compatible(first: &CoefficientFile, f: &CoefficientFile) -> Result<(), MergeError> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
    let mut what = Vec::new();
    if !same(f.ship.lpp, first.ship.lpp) {
        what.push(format!(
            "lpp ({} vs {} m)",
            crate::core::text::num(first.ship.lpp),
            crate::core::text::num(f.ship.lpp)
        ));
    }
    if !same(f.ship.rho, first.ship.rho) {
        what.push(format!(
            "rho ({} vs {} kg/m³)",
            crate::core::text::num(first.ship.rho),
            crate::core::text::num(f.ship.rho)
        ));
    }
    if !same(f.reference_speed, first.reference_speed) {
        what.push(format!(
            "reference_speed ({} vs {} m/s)",
            crate::core::text::num(first.reference_speed),
            crate::core::text::num(f.reference_speed)
        ));
    }
    if f.speed_scaling != first.speed_scaling {
        what.push(format!(
            "speed_scaling ({} vs {})",
            first.speed_scaling, f.speed_scaling
        ));
    }
    if f.rigid_body != first.rigid_body {
        what.push(format!(
            "rigid_body ({} vs {})",
            first.rigid_body, f.rigid_body
        ));
    }
    if !what.is_empty() {
        return Err(MergeError::Incompatible {
            first: first.name.clone(),
            other: f.name.clone(),
            what: what.join(", "),
        });
    }
    Ok(())
}

/// A ship datum of the files: from any file that gives it, and every file that gives it
/// must give the same (to 1e-9 of the larger, or of Lpp for x_G near zero).
fn agreed(
    files: &[CoefficientFile],
    field: &'static str,
    unit: &str,
    get: fn(&Ship) -> Option<f64>,
) -> Result<Option<f64>, MergeError> {
    let mut given = files.iter().filter_map(|f| get(&f.ship).map(|v| (f, v)));
    let Some((first, a)) = given.next() else {
        return Ok(None);
    };
    for (f, b) in given {
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()).max(first.ship.lpp) {
            // As many digits as tell the two apart.
            let sig = (4..12)
                .find(|&n| crate::core::text::num_sig(a, n) != crate::core::text::num_sig(b, n))
                .unwrap_or(12);
            let show = |v: f64| format!("{} {unit}", crate::core::text::num_sig(v, sig));
            return Err(MergeError::ShipConflict {
                field,
                first: first.name.clone(),
                a: show(a),
                other: f.name.clone(),
                b: show(b),
            });
        }
    }
    Ok(Some(a))
}

/// Adds coefficient files up into one: terms of the same derivative (whatever the
/// spelling) add, with standard errors combined in quadrature where every part has one;
/// where a part carries a covariance, the sum carries the covariance of the sum
/// ([`merged_covariance`]: parts independent unless a cross block says otherwise) and
/// its se is the root of that diagonal.
/// Lpp and ρ come from the first file (every file must share them); mass, inertia,
/// x_G, beam and draft from any file that gives them (the files that give one must
/// agree: [`MergeError::ShipConflict`]); the steering gear from the first file that has
/// one. This is the model that `pmm simulate A B ...` integrates.
///
/// # Errors
/// [`MergeError::Empty`] for no file; [`MergeError::Incompatible`] for files of another
/// Lpp or ρ; [`MergeError::ShipConflict`] for two files that give different masses (or
/// inertias, x_G, beams, drafts); [`MergeError::TwoMmg`] and [`MergeError::TwoLowSpeed`]
/// for two files that each carry an MMG block or a low-speed hull.
pub fn merge(files: &[CoefficientFile]) -> Result<CoefficientFile, MergeError> {
    let first = files.first().ok_or(MergeError::Empty)?;
    for f in &files[1..] {
        check_compatible(first, f)?;
    }
    let low = at_most_one(files, |f| f.low_speed.is_some())
        .map_err(|(first, other)| MergeError::TwoLowSpeed { first, other })?;
    let mmg = at_most_one(files, |f| f.mmg.is_some())
        .map_err(|(first, other)| MergeError::TwoMmg { first, other })?;
    let mut ship = first.ship.clone();
    ship.mass = agreed(files, "mass", "kg", |s| s.mass)?;
    ship.izz = agreed(files, "izz", "kg m²", |s| s.izz)?;
    ship.xg = agreed(files, "xg", "m", |s| s.xg)?;
    ship.beam = agreed(files, "beam", "m", |s| s.beam)?;
    ship.draft = agreed(files, "draft", "m", |s| s.draft)?;
    // (nd, Σse², every part has an se)
    let mut sum: IndexMap<Term, (f64, f64, bool)> = IndexMap::new();
    for f in files {
        for (t, d) in &f.derivatives {
            let e = sum.entry(t.clone()).or_insert((0.0, 0.0, true));
            e.0 += d.nd;
            match d.se {
                Some(se) => e.1 += se * se,
                None => e.2 = false,
            }
        }
    }
    let known: Vec<Term> = sum
        .iter()
        .filter(|(_, (_, _, all))| *all)
        .map(|(t, _)| t.clone())
        .collect();
    let covariance = merged_covariance(files, &known);
    let mut derivatives: Derivatives = sum
        .into_iter()
        .map(|(t, (nd, se2, all))| {
            let si = t.prime_scale(ship.rho, ship.lpp, first.reference_speed) * nd;
            (
                t,
                Derivative {
                    prior: None,
                    nd,
                    si: Some(si),
                    se: all.then(|| se2.sqrt()),
                    from: None,
                    method: None,
                },
            )
        })
        .collect();
    // With a joint covariance, se is the square root of its diagonal (cross blocks
    // included: an increment's se alone does not add in quadrature to its parent's).
    if let Some(c) = &covariance {
        c.set_se(&mut derivatives);
    }
    Ok(CoefficientFile {
        speed_scaling: first.speed_scaling,
        rigid_body: first.rigid_body,
        rudder: files.iter().find_map(|f| f.rudder.clone()),
        azimuth_thrusters: files
            .iter()
            .flat_map(|f| f.azimuth_thrusters.iter().cloned())
            .collect(),
        azimuth_options: files.iter().find_map(|f| f.azimuth_options),
        tunnel_thrusters: files
            .iter()
            .flat_map(|f| f.tunnel_thrusters.iter().cloned())
            .collect(),
        low_speed: low.and_then(|f| f.low_speed.clone()),
        mmg: mmg.and_then(|f| f.mmg.clone()),
        validity: files
            .iter()
            .filter_map(|f| f.validity)
            .reduce(|a, b| a.intersect(&b)),
        // Parts are independent unless a cross block says otherwise (an increment and
        // its parent): see `merged_covariance`.
        covariance,
        ..CoefficientFile::new(
            files
                .iter()
                .map(|f| f.name.as_str())
                .collect::<Vec<_>>()
                .join(" + "),
            ship,
            first.reference_speed,
            derivatives,
        )
    })
}

/// The one file that `has` something a ship has once (a low-speed hull, an MMG model),
/// if any; two are an error naming both.
fn at_most_one(
    files: &[CoefficientFile],
    has: impl Fn(&CoefficientFile) -> bool,
) -> Result<Option<&CoefficientFile>, (String, String)> {
    let with: Vec<&CoefficientFile> = files.iter().filter(|f| has(f)).collect();
    match with[..] {
        [a, b, ..] => Err((a.name.clone(), b.name.clone())),
        _ => Ok(with.first().copied()),
    }
}

impl MergeError {
    /// What to do, as data (None: no file was given, there is nothing to fix in one).
    pub fn fix(&self) -> Option<String> {
        let fix = match self {
            MergeError::Empty => return None,
            MergeError::Incompatible { .. } => "re-export one of them at the other's values",
            MergeError::ShipConflict { .. } => {
                "make them agree, or set it on every file with ⟨ship='SHIP.json'⟩ or ⟨mass⟩, ⟨izz⟩, ⟨xg⟩"
            }
            MergeError::TwoMmg { .. } => "keep the MMG block in one of the files",
            MergeError::TwoLowSpeed { .. } => "keep the low-speed model in one of the files",
        };
        Some(fix.into())
    }

    /// The fix of a variant that has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

impl crate::core::problem::Explain for MergeError {
    fn kind(&self) -> &'static str {
        "merge"
    }

    fn facts(&self) -> crate::core::problem::Facts {
        crate::core::problem::Facts::fix(self.fix().as_deref())
    }
}
