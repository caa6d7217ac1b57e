//! How a record's channels become hydrodynamic forces in ship axes (spec §2): sign
//! flips (`-` before a name in `columns`), the axis map (`axes`), the moment's
//! reference point (`moment_point`, or OpenFOAM's `CofR`), and dynamometer totals
//! (`forces: total`), to which the tested body's rigid-body inertial force of the
//! prescribed motion is added back.

use crate::ingest::campaign::RunSpec;
use crate::ingest::context::RunCtx;
use crate::ingest::error::IngestError;
use crate::ingest::layout::{AxisMap, Body, Forces};
use serde_json::{Map, Value};

/// `columns` values: a leading `-` flips that channel (`"Y": "-Fy"`); returns the name
/// without it and the sign.
pub(super) fn signed_name(s: &str) -> (&str, f64) {
    match s.strip_prefix('-') {
        Some(rest) => (rest.trim_start(), -1.0),
        None => (s.strip_prefix('+').unwrap_or(s).trim_start(), 1.0),
    }
}

/// A run's `axes`: `{"x": "x", "y": "-y", "z": "-z"}` (every key optional, each value
/// `x`, `y` or `z` with an optional sign). Ship z must be the record's ±z and the two
/// frames right-handed.
pub(super) fn parse_axes(ctx: &mut RunCtx, obj: &Map<String, Value>) -> AxisMap {
    let Some(v) = obj.get("axes") else {
        return AxisMap::SHIP;
    };
    let fix =
        "write e.g. {\"x\": \"x\", \"y\": \"-y\", \"z\": \"-z\"} for a z-up frame with y to port";
    let Some(a) = ctx.object("axes", v, &["x", "y", "z"], fix) else {
        return AxisMap::SHIP;
    };
    let mut map = AxisMap::SHIP;
    let mut ok = true;
    for (i, key) in ["x", "y", "z"].iter().enumerate() {
        let Some(val) = a.get(*key) else { continue };
        let parsed = val.as_str().and_then(|s| {
            let (name, sign) = signed_name(s.trim());
            let from = ["x", "y", "z"].iter().position(|n| *n == name)?;
            Some((from, sign))
        });
        match parsed {
            Some((from, sign)) => {
                map.from[i] = from;
                map.sign[i] = sign;
            }
            None => {
                ctx.err(
                    &format!("axes.{key}"),
                    Some(val),
                    "not a record axis",
                    "write x, y or z, with - for the opposite direction",
                );
                ok = false;
            }
        }
    }
    if !ok {
        return AxisMap::SHIP;
    }
    let mut seen = map.from;
    seen.sort_unstable();
    if seen != [0, 1, 2] {
        ctx.err(
            "axes",
            Some(v),
            "two ship axes come from the same record axis",
            fix,
        );
        return AxisMap::SHIP;
    }
    if map.from[2] != 2 {
        ctx.err(
            "axes.z",
            a.get("z"),
            "ship z must be the record's z or -z: pmm reads the record's Fx, Fy and Mz",
            "export the forces and moment in a frame whose vertical axis is z",
        );
        return AxisMap::SHIP;
    }
    // The determinant: the permutation's parity times the signs' product.
    let parity = if map.from[0] == 0 { 1.0 } else { -1.0 };
    if parity * map.sign.iter().product::<f64>() < 0.0 {
        ctx.err(
            "axes",
            Some(v),
            "the map turns a right-handed frame into a left-handed one",
            "check the signs: a z-up frame with y to port is {\"y\": \"-y\", \"z\": \"-z\"}",
        );
        return AxisMap::SHIP;
    }
    map
}

/// The largest |coordinate| of a moment point \[m\].
const MAX_POINT: f64 = 1e4;

/// A run's `moment_point` `[x, y, z]` \[m, ship axes\].
pub(super) fn parse_moment_point(ctx: &mut RunCtx, obj: &Map<String, Value>) -> Option<[f64; 3]> {
    let v = obj.get("moment_point")?;
    let p: Option<Vec<f64>> = v
        .as_array()
        .filter(|a| a.len() == 3)
        .and_then(|a| a.iter().map(Value::as_f64).collect());
    match p {
        Some(p) if p.iter().all(|x| x.is_finite() && x.abs() <= MAX_POINT) => {
            Some([p[0], p[1], p[2]])
        }
        _ => {
            ctx.err(
                "moment_point",
                Some(v),
                &format!("not three finite numbers within ±{MAX_POINT} m"),
                "give [x, y, z] in metres, ship axes, of the point the record's moment is about",
            );
            None
        }
    }
}

/// A run's `forces`: `hydrodynamic` (default) or `total`, with the tested body's mass,
/// inertia and x_G when known.
pub(super) fn parse_forces(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    body: Option<Body>,
) -> Forces {
    let Some(v) = obj.get("forces") else {
        return Forces::Hydrodynamic;
    };
    match v.as_str() {
        Some("hydrodynamic") => Forces::Hydrodynamic,
        Some("total") => Forces::Total { body },
        _ => {
            ctx.err(
                "forces",
                Some(v),
                "unknown value",
                "write hydrodynamic or total",
            );
            Forces::Hydrodynamic
        }
    }
}

/// The record's channels in the record frame's ship-like axes about its origin: signs,
/// axis map, moment point (`cofr` is the record's own reference point, record axes, if
/// its format states one). Returns the warnings.
pub(super) fn to_ship(
    run: &RunSpec,
    cofr: Option<[f64; 3]>,
    time: &[f64],
    (x, y, n): (&mut [f64], &mut [f64], &mut [f64]),
) -> Result<Vec<String>, IngestError> {
    let mut warnings = Vec::new();
    let s = run.columns.signs;
    let map = run.axes;
    let cofr_ship = cofr.map(|c| map.vector(c));
    let point = match (run.moment_point, cofr_ship) {
        (Some(p), Some(c)) => {
            let far =
                (0..3).any(|i| (p[i] - c[i]).abs() > 1e-6 * p[i].abs().max(c[i].abs()).max(1.0));
            if far {
                return Err(IngestError::RecordParse {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    format: "OpenFOAM forces",
                    message: crate::core::problem::Problem::new(format!("the header's CofR is ({}) m in ship axes but the manifest's moment_point is ({}) m",
                        fmt_point(c),
                        fmt_point(p)
                    ), "remove moment_point (the CofR is used) or correct it"),
                });
            }
            p
        }
        (Some(p), None) => p,
        (None, Some(c)) => c,
        (None, None) => {
            if run.format.states_moment_point() {
                warnings.push(format!(
                    "{}: the header has no CofR line and the manifest no moment_point: the moment is taken as about the ship origin; give \"moment_point\": [x, y, z] (m, ship axes) if it is about another point",
                    run.file.display()
                ));
            }
            [0.0; 3]
        }
    };
    for i in 0..time.len() {
        let f = [s[0] * x[i], s[1] * y[i], 0.0];
        let fs = map.vector(f);
        let nz = map.sign[2] * s[2] * n[i];
        x[i] = fs[0];
        y[i] = fs[1];
        // N about the origin = N about the point + x_p Y − y_p X.
        n[i] = nz + point[0] * fs[1] - point[1] * fs[0];
    }
    Ok(warnings)
}

/// Dynamometer totals made hydrodynamic, on forces already in ship axes about the ship
/// origin (after the solver-frame conversion): the body's rigid-body inertial force of
/// the prescribed motion added back, or a warning that it stays in.
pub(super) fn totals_to_hydrodynamic(
    run: &RunSpec,
    time: &[f64],
    (x, y, n): (&mut [f64], &mut [f64], &mut [f64]),
) -> Option<String> {
    let Forces::Total { body } = run.forces else {
        return None;
    };
    match body {
        Some(b) => {
            add_rigid_body(run, &b, time, x, y, n);
            None
        }
        None => Some(format!(
            "{}: dynamometer totals without the tested body's mass and inertia (model or ship: mass, izz, xg): the rigid-body inertial force is not added back, so the identified set folds it in (rigid_body: in-derivatives; its acceleration derivatives hold −m′, −m′x′G and −I′z too)",
            run.file.display()
        )),
    }
}

/// Adds the rigid-body inertial force of the prescribed motion back (spec §2,
/// [`crate::core::motion::Motion::rigid_body_force`]).
fn add_rigid_body(
    run: &RunSpec,
    b: &Body,
    time: &[f64],
    x: &mut [f64],
    y: &mut [f64],
    n: &mut [f64],
) {
    for i in 0..time.len() {
        let f = run.motion.rigid_body_force(time[i], b.mass, b.izz, b.xg);
        x[i] += f[0];
        y[i] += f[1];
        n[i] += f[2];
    }
}

fn fmt_point(p: [f64; 3]) -> String {
    p.map(crate::core::text::num).join(", ")
}
