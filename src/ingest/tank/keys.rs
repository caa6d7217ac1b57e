//! The manifest keys a towing tank's run adds (spec §2 extensions): derived
//! `channels`, measured `motion`, zero readings (`tare`), `motion_source`, and the
//! named columns of a MATLAB matrix (`mat_columns`), parsed and checked once into a
//! [`TankSpec`].

use crate::core::motion::TestKind;
use crate::ingest::campaign::RunSpec;
use crate::ingest::context::{unit_factor, RunCtx};
use crate::ingest::formats::list::RecordFormat;
use crate::ingest::formats::reader::TankChannels;
use crate::ingest::tank::expr::{self, Combination};
use crate::ingest::tank::spec::{MotionChannel, MotionKey, MotionSource, TankSpec, Tare};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The keys a tank run may add.
pub const TANK_KEYS: &[&str] = &["channels", "motion", "tare", "motion_source", "mat_columns"];

/// The tank part of a run, when it has one (a tank key, a TDMS or MAT file, or a
/// `columns` value that combines channels); errors go to `ctx`.
pub(in crate::ingest) fn parse_tank(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    top: &Map<String, Value>,
    run: &RunSpec,
    dir: &Path,
    outside_allowed: bool,
) -> Option<TankSpec> {
    let columns = obj.get("columns").and_then(Value::as_object);
    let combined = columns.is_some_and(|c| {
        c.values()
            .filter_map(Value::as_str)
            .any(expr::looks_combined)
    });
    let binary = run.format.tank() == TankChannels::Only;
    let keyed = TANK_KEYS.iter().any(|k| obj.contains_key(*k))
        || top.contains_key("channels")
        || top.contains_key("mat_columns");
    if !(keyed || combined || binary) {
        return None;
    }
    if run.format.tank() == TankChannels::None {
        if keyed || combined {
            ctx.err(
                "format",
                obj.get("format"),
                &format!(
                    "channels, motion and zero readings are read from {} records, not {}",
                    RecordFormat::list(false, "and", &|f| f.tank() != TankChannels::None),
                    run.format.name()
                ),
                "remove channels, motion and tare from this run, or give the record as one of those formats",
            );
        }
        return None;
    }
    one_file(ctx, obj, run);
    let defs = parse_channels(ctx, obj.get("channels"), top.get("channels"));
    // A role as written, and expanded over `channels`.
    let role = |ctx: &mut RunCtx, key: &str, text: &str| -> Option<(Combination, Combination)> {
        let c = expr::parse(text)
            .map_err(|why| ctx.err(&format!("columns.{key}"), Some(&Value::from(text)), &format!("cannot be read: {why}"), "write terms `[+|-] [number *] name`, names with spaces or operators in backticks"))
            .ok()?;
        let e = expr::expand(&c, &defs)
            .map_err(|why| ctx.err(&format!("columns.{key}"), Some(&Value::from(text)), &why.problem, "define each channel in terms of the file's columns or of other channels, without a circle"))
            .ok()?;
        Some((c, e))
    };
    let given = |keys: &[&str]| {
        columns.and_then(|c| keys.iter().find_map(|k| c.get(*k).and_then(Value::as_str)))
    };
    let time_text = given(&["time", "t"]);
    let time = match time_text {
        Some(t) => role(ctx, "time", t).map(|(_, e)| e),
        None if run.format.own_timing() => None,
        None => role(ctx, "time", "time").map(|(_, e)| e),
    };
    let texts = [
        time_text.unwrap_or("waveform timing").to_string(),
        given(&["X"]).unwrap_or("X").to_string(),
        given(&["Y"]).unwrap_or("Y").to_string(),
        given(&["N"]).unwrap_or("N").to_string(),
    ];
    let forces =
        [("X", &texts[1]), ("Y", &texts[2]), ("N", &texts[3])].map(|(k, t)| role(ctx, k, t));
    let motion = parse_motion(ctx, obj, run.motion.kind, &defs);
    let tare = parse_tare(ctx, obj.get("tare"), dir, outside_allowed);
    let source = parse_source(ctx, obj, motion.is_empty());
    let mat_columns = parse_mat_columns(ctx, obj.get("mat_columns").or(top.get("mat_columns")));
    if time
        .as_ref()
        .is_some_and(|t| t.terms.len() != 1 || t.terms[0].0 != 1.0)
    {
        ctx.err(
            "columns.time",
            time_text.map(Value::from).as_ref(),
            "time must be one column",
            "name the time column alone",
        );
    }
    let [Some((mx, x)), Some((my, y)), Some((mn, n))] = forces else {
        return None;
    };
    Some(TankSpec {
        time,
        forces: [x, y, n],
        mapped: [mx, my, mn],
        texts,
        motion,
        tare,
        source,
        phase_given: obj.contains_key("phase_time"),
        mat_columns,
    })
}

/// A tank run reads one file (its channels, zero and motion belong to one acquisition).
fn one_file(ctx: &mut RunCtx, obj: &Map<String, Value>, run: &RunSpec) {
    if run.parts.len() > 1 {
        ctx.err(
            "file",
            obj.get("file"),
            "a run with channels, motion or a zero reading is read from one file",
            "give the record as one file",
        );
    }
}

/// `motion_source`: measured (the default) or nominal; it needs motion channels.
fn parse_source(ctx: &mut RunCtx, obj: &Map<String, Value>, no_motion: bool) -> MotionSource {
    let source = match obj.get("motion_source").map(|v| (v, v.as_str())) {
        None => MotionSource::Measured,
        Some((_, Some("measured"))) => MotionSource::Measured,
        Some((_, Some("nominal"))) => MotionSource::Nominal,
        Some((v, _)) => {
            ctx.err(
                "motion_source",
                Some(v),
                "unknown motion source",
                "write measured or nominal",
            );
            MotionSource::Measured
        }
    };
    if obj.contains_key("motion_source") && no_motion {
        ctx.err(
            "motion_source",
            obj.get("motion_source"),
            "there are no motion channels to measure the motion by",
            "map the measured motion in `motion`, or remove motion_source",
        );
    }
    source
}

/// `channels` of the run and of the top level, by name; a name defined in both, or a
/// definition that cannot be read, is an error.
fn parse_channels(
    ctx: &mut RunCtx,
    own: Option<&Value>,
    top: Option<&Value>,
) -> BTreeMap<String, Combination> {
    let mut defs = BTreeMap::new();
    for (scope, v) in [("channels", top), ("channels", own)] {
        let Some(v) = v else { continue };
        let Some(map) = v.as_object() else {
            ctx.err(
                scope,
                Some(v),
                "not an object",
                "write {\"name\": \"0.998*ch2 + 0.004*ch3\", ...}",
            );
            continue;
        };
        for (name, d) in map {
            let field = format!("channels.{name}");
            let Some(text) = d.as_str() else {
                ctx.err(
                    &field,
                    Some(d),
                    "not a string",
                    "write the combination in quotes",
                );
                continue;
            };
            if name.trim().is_empty() || name.contains('`') {
                ctx.err(
                    &field,
                    Some(d),
                    "a channel needs a name without backticks",
                    "name the channel",
                );
                continue;
            }
            match expr::parse(text) {
                Ok(c) => {
                    if defs.insert(name.clone(), c).is_some() {
                        ctx.err(
                            &field,
                            Some(d),
                            "the channel is defined twice (at the top of the manifest and in the run)",
                            "give it one definition, or another name",
                        );
                    }
                }
                Err(why) => ctx.err(&field, Some(d), &format!("cannot be read: {why}"), "write terms `[+|-] [number *] name`, names with spaces or operators in backticks"),
            }
        }
    }
    for name in defs.keys() {
        if let Err(why) = expr::expand(&Combination::single(name), &defs) {
            ctx.err(&format!("channels.{name}"), None, &why.problem, "define each channel in terms of the file's columns or of other channels, without a circle");
            break;
        }
    }
    defs
}

/// `motion`: the measured motion channels the test needs, each with its unit.
fn parse_motion(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    test: TestKind,
    defs: &BTreeMap<String, Combination>,
) -> Vec<MotionChannel> {
    let Some(v) = obj.get("motion") else {
        return Vec::new();
    };
    let keys: Vec<&str> = MotionKey::ALL.iter().map(|k| k.name()).collect();
    let Some(m) = ctx.object(
        "motion",
        v,
        &keys,
        "write {\"y\": \"sway_mm\", \"psi\": \"yaw_deg\"}",
    ) else {
        return Vec::new();
    };
    let units = obj.get("units").and_then(Value::as_object);
    let mut out = Vec::new();
    for key in MotionKey::ALL {
        let Some(d) = m.get(key.name()) else { continue };
        let field = format!("motion.{}", key.name());
        let Some(text) = d.as_str() else {
            ctx.err(
                &field,
                Some(d),
                "not a string",
                "name the channel in quotes",
            );
            continue;
        };
        let (kind, si) = key.unit_kind();
        let scale = match units.and_then(|u| u.get(key.name())) {
            None => 1.0,
            Some(u) => match u.as_str().and_then(|s| unit_factor(kind, s)) {
                Some(f) => f,
                None => {
                    ctx.err(
                        &format!("units.{}", key.name()),
                        Some(u),
                        "unknown unit",
                        &format!(
                            "write a {kind} unit ({si}, {})",
                            match kind {
                                "length" => "mm, cm",
                                "angle" => "deg",
                                "speed" => "mm/s, cm/s",
                                _ => "deg/s",
                            }
                        ),
                    );
                    continue;
                }
            },
        };
        let combination = expr::parse(text)
            .and_then(|c| expr::expand(&c, defs))
            .map_err(|why| ctx.err(&field, Some(d), &format!("cannot be read: {why}"), "write terms `[+|-] [number *] name`, names with spaces or operators in backticks"));
        if let Ok(combination) = combination {
            out.push(MotionChannel {
                key,
                combination,
                text: text.to_string(),
                scale,
            });
        }
    }
    check_motion(ctx, v, m.is_empty(), test, &out);
    out
}

/// The motion channels a test needs, and none it does not have.
fn check_motion(ctx: &mut RunCtx, v: &Value, empty: bool, test: TestKind, out: &[MotionChannel]) {
    let has = |k: MotionKey| out.iter().any(|c| c.key == k);
    let pairs = [(MotionKey::Y, MotionKey::V), (MotionKey::Psi, MotionKey::R)];
    for (a, b) in pairs {
        if has(a) && has(b) {
            ctx.err(
                "motion",
                Some(v),
                &format!("both `{}` and `{}` are mapped", a.name(), b.name()),
                "map the position or the velocity, not both",
            );
        }
    }
    let lateral = has(MotionKey::Y) || has(MotionKey::V);
    let yaw = has(MotionKey::Psi) || has(MotionKey::R);
    let missing = match test {
        TestKind::Surge if !has(MotionKey::U) => Some("`u` (the carriage speed)"),
        TestKind::Sway if !lateral => Some("`y` (sway position) or `v`"),
        TestKind::Yaw if !yaw => Some("`psi` (yaw angle) or `r`"),
        TestKind::SwayYaw if !(lateral && yaw) => Some("`y` or `v`, and `psi` or `r`"),
        _ => None,
    };
    if let Some(what) = missing.filter(|_| !out.is_empty() || empty) {
        ctx.err(
            "motion",
            Some(v),
            &format!("a {test} run's motion is measured by {what}"),
            "map those channels, or remove `motion`",
        );
    }
    if (test == TestKind::Sway && yaw)
        || (test == TestKind::Yaw && lateral)
        || (test == TestKind::Surge && (lateral || yaw))
    {
        ctx.err(
            "motion",
            Some(v),
            &format!("a {test} run has no such motion"),
            "map only the channels of the test's motion (and `u`)",
        );
    }
}

/// `tare`: zero files (before, and optionally after) or a window of the record.
fn parse_tare(
    ctx: &mut RunCtx,
    v: Option<&Value>,
    dir: &Path,
    outside_allowed: bool,
) -> Option<Tare> {
    let v = v?;
    let fix = "write {\"file\": \"zero-before.csv\"}, {\"file\": ..., \"after\": \"zero-after.csv\"} or {\"window\": [t0, t1]}";
    let obj = ctx.object("tare", v, &["file", "after", "window"], fix)?;
    match (obj.get("file"), obj.get("window")) {
        (Some(f), None) => {
            let before =
                crate::ingest::context::resolve(ctx, "tare.file", f, dir, outside_allowed)?;
            let after = match obj.get("after") {
                Some(a) => Some(crate::ingest::context::resolve(
                    ctx,
                    "tare.after",
                    a,
                    dir,
                    outside_allowed,
                )?),
                None => None,
            };
            for (key, p) in [("tare.file", Some(&before)), ("tare.after", after.as_ref())] {
                if let Some(p) = p.filter(|p| !p.is_file()) {
                    ctx.err(
                        key,
                        Some(&Value::from(p.display().to_string())),
                        "the zero file does not exist",
                        "give the zero reading's file, relative to the manifest's folder",
                    );
                }
            }
            Some(Tare::Files { before, after })
        }
        (None, Some(w)) => {
            let pair = w
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
            match pair {
                Some((a, b))
                    if a.is_finite() && b.is_finite() && a < b && !obj.contains_key("after") =>
                {
                    Some(Tare::Window(a, b))
                }
                _ => {
                    ctx.err(
                        "tare.window",
                        Some(w),
                        "not two increasing times [s] (and no `after` beside it)",
                        fix,
                    );
                    None
                }
            }
        }
        _ => {
            ctx.err("tare", Some(v), "give either `file` or `window`", fix);
            None
        }
    }
}

/// `mat_columns`: a MATLAB matrix variable → a name for each of its columns.
fn parse_mat_columns(ctx: &mut RunCtx, v: Option<&Value>) -> Vec<(String, Vec<String>)> {
    let Some(v) = v else { return Vec::new() };
    let fix = "write {\"raw\": [\"t\", \"ch1\", \"ch2\"]}: the names of the matrix's columns";
    let Some(map) = v.as_object() else {
        ctx.err("mat_columns", Some(v), "not an object", fix);
        return Vec::new();
    };
    let mut out = Vec::new();
    for (var, names) in map {
        let list: Option<Vec<String>> = names.as_array().and_then(|a| {
            a.iter()
                .map(|n| n.as_str().filter(|s| !s.is_empty()).map(String::from))
                .collect()
        });
        match list {
            Some(l) if !l.is_empty() => out.push((var.clone(), l)),
            _ => ctx.err(
                &format!("mat_columns.{var}"),
                Some(names),
                "not a list of names",
                fix,
            ),
        }
    }
    out
}
