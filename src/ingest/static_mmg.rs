//! `static_table.mmg`: what an MMG identification from component captive tests needs
//! beside the run table (spec §2 extension). The table then maps the rudder
//! dynamometer's `RX`, `RY` and the propeller's thrust `T` (same units as X, Y):
//!
//! ```json
//! "mmg": {
//!   "propeller": {"diameter_m": 0.2124,
//!                 "open_water": {"file": "open-water.csv", "J": "J", "KT": "Kt"}},
//!   "rudder": {"area_m2": 0.0523, "height_m": 0.3397},
//!   "borrow": "mmg-published.coefficients.json"
//! }
//! ```
//!
//! `propeller.pmm_rps` (optional) is the rate of the configuration's PMM runs \[rev/s\],
//! by default the static runs' rate. `borrow` names a coefficient file with an `mmg` block: what captive tests without
//! circular motion cannot determine (the r-dependent hull terms, the added masses, x′_P,
//! x′_R, l′_R, and f_α, which only multiplies ε² in the rudder's force) is taken from
//! it, and says so in its `from`.

use crate::coefficients::CoefficientFile;
use crate::ingest::context::RunCtx;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The propeller, rudder and borrowed model an MMG identification needs.
#[derive(Debug, Clone, PartialEq)]
pub struct MmgTests {
    /// Propeller diameter \[m\].
    pub diameter_m: f64,
    /// Open-water rows \[J, K_T\], J increasing.
    pub open_water: Vec<[f64; 2]>,
    /// The open-water file.
    pub open_water_file: PathBuf,
    /// The propeller rate of the configuration's PMM runs \[rev/s\]
    /// (`propeller.pmm_rps`; None: the static runs' rate).
    pub pmm_rps: Option<f64>,
    /// Rudder movable area \[m²\].
    pub rudder_area_m2: f64,
    /// Rudder span \[m\].
    pub rudder_height_m: f64,
    /// The borrowed model (has an `mmg` block).
    pub borrow: CoefficientFile,
    /// Its file.
    pub borrow_file: PathBuf,
}

const KEYS: &[&str] = &["propeller", "rudder", "borrow"];

/// Parses `static_table.mmg`.
pub(super) fn parse_mmg_tests(
    top: &mut RunCtx,
    v: &Value,
    dir: &Path,
    outside_allowed: bool,
) -> Option<MmgTests> {
    let fix = "see docs/static-tests.md, \"MMG from component tests\"";
    let obj = top.object("static_table.mmg", v, KEYS, fix)?;
    let missing = |top: &mut RunCtx, key: &str, what: &str| {
        top.err(key, None, "missing", what);
        None::<()>
    };
    let positive = |top: &mut RunCtx,
                    o: &serde_json::Map<String, Value>,
                    key: &str,
                    prefix: &str| match top.number(o, key, prefix) {
        Some(x) if x > 0.0 => Some(x),
        Some(x) => {
            top.err(
                &format!("{prefix}{key}"),
                o.get(key),
                &format!("is {}", crate::core::text::num(x)),
                "give a positive value in SI units",
            );
            None
        }
        None => {
            if !o.contains_key(key) {
                top.err(
                    &format!("{prefix}{key}"),
                    None,
                    "missing",
                    "give it in SI units",
                );
            }
            None
        }
    };
    let prop = obj.get("propeller").and_then(|p| {
        top.object(
            "static_table.mmg.propeller",
            p,
            &["diameter_m", "open_water", "pmm_rps"],
            fix,
        )
    });
    let rud = obj
        .get("rudder")
        .and_then(|r| top.object("static_table.mmg.rudder", r, &["area_m2", "height_m"], fix));
    let (Some(prop), Some(rud)) = (prop, rud) else {
        missing(
            top,
            "static_table.mmg",
            "give `propeller` {diameter_m, open_water} and `rudder` {area_m2, height_m}",
        );
        return None;
    };
    let diameter = positive(top, prop, "diameter_m", "static_table.mmg.propeller.");
    let pmm_rps = prop
        .contains_key("pmm_rps")
        .then(|| positive(top, prop, "pmm_rps", "static_table.mmg.propeller."));
    let area = positive(top, rud, "area_m2", "static_table.mmg.rudder.");
    let height = positive(top, rud, "height_m", "static_table.mmg.rudder.");
    let ow = open_water(top, prop.get("open_water"), dir, outside_allowed);
    let borrow = borrowed(top, obj.get("borrow"), dir, outside_allowed);
    let ((open_water, open_water_file), (borrow, borrow_file)) = (ow?, borrow?);
    let pmm_rps = match pmm_rps {
        Some(x) => Some(x?),
        None => None,
    };
    Some(MmgTests {
        diameter_m: diameter?,
        pmm_rps,
        open_water,
        open_water_file,
        rudder_area_m2: area?,
        rudder_height_m: height?,
        borrow,
        borrow_file,
    })
}

/// `borrow`: a coefficient file with an `mmg` block, read.
fn borrowed(
    top: &mut RunCtx,
    v: Option<&Value>,
    dir: &Path,
    outside_allowed: bool,
) -> Option<(CoefficientFile, PathBuf)> {
    let key = "static_table.mmg.borrow";
    let Some(b) = v else {
        top.err(
            key,
            None,
            "missing",
            "name a coefficient file with an MMG model for the r terms, added masses, x′P, x′R, l′R and f_α",
        );
        return None;
    };
    let path = crate::ingest::context::resolve(top, key, b, dir, outside_allowed)?;
    match CoefficientFile::read(&path) {
        Ok(f) if f.mmg.is_some() => Some((f, path)),
        Ok(_) => {
            top.err(
                key,
                Some(b),
                "the file has no `mmg` block",
                "name a coefficient file with an MMG model (the published one, say)",
            );
            None
        }
        Err(e) => {
            top.err(key, Some(b), &e.to_string(), "repair or replace the file");
            None
        }
    }
}

/// `open_water`: {"file", "J", "KT"} read into rows.
fn open_water(
    top: &mut RunCtx,
    v: Option<&Value>,
    dir: &Path,
    outside_allowed: bool,
) -> Option<(Vec<[f64; 2]>, PathBuf)> {
    let key = "static_table.mmg.propeller.open_water";
    let Some(v) = v else {
        top.err(
            key,
            None,
            "missing",
            "give {\"file\": CSV, \"J\": column, \"KT\": column}",
        );
        return None;
    };
    let obj = top.object(
        key,
        v,
        &["file", "J", "KT"],
        "give {\"file\", \"J\", \"KT\"}",
    )?;
    let path = crate::ingest::context::resolve(
        top,
        &format!("{key}.file"),
        obj.get("file")?,
        dir,
        outside_allowed,
    )?;
    let table = top.text_table(&path)?;
    let col = |top: &mut RunCtx, name: &str| {
        let want = obj.get(name).and_then(Value::as_str).unwrap_or(name);
        crate::ingest::context::numeric_column(top, &table, want, &format!("{key}.{name}"), "table")
    };
    let (j, kt) = (col(top, "J")?, col(top, "KT")?);
    let rows: Vec<[f64; 2]> = j.into_iter().zip(kt).map(|(a, b)| [a, b]).collect();
    if rows.len() < 2 || rows.windows(2).any(|w| w[1][0] <= w[0][0]) {
        top.errors.push(crate::ingest::error::IngestError::Table {
            path: table.path.clone(),
            line: None,
            column: None,
            value: None,
            problem: "the open-water table needs two rows or more, J increasing".into(),
            fix: "sort the rows by J and drop repeated ones".into(),
        });
        return None;
    }
    Some((rows, path))
}
