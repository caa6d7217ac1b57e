//! One run of a manifest: its motion (test, speed, ω, amplitudes in range), its files
//! (inside the manifest's folder), columns, units, frame and periods.

use crate::coefficients::Ship;
use crate::core::motion::{Motion, TestKind};
use crate::ingest::campaign::RunSpec;
use crate::ingest::context::{default_columns, resolve, unit_factor, RunCtx, RUN_KEYS};
use crate::ingest::formats::detection::detect_format;
use crate::ingest::formats::list::RecordFormat;
use crate::ingest::layout::{Body, Columns, Frame, UnitScale};
use crate::ingest::limits::{MAX_AMPLITUDE, MAX_PERIODS, MAX_SPEED, MIN_AMPLITUDE};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

pub(super) fn parse_run(
    ctx: &mut RunCtx,
    v: &Value,
    index: usize,
    dir: &Path,
    default_periods: Option<u64>,
    outside_allowed: bool,
    ship: Option<&Ship>,
) -> Option<RunSpec> {
    let Some(obj) = v.as_object() else {
        ctx.err(
            &format!("runs[{index}]"),
            Some(v),
            "a run must be an object",
            "see spec §2",
        );
        return None;
    };
    let id = match obj.get("id").and_then(Value::as_str) {
        Some(s) if !s.is_empty() => s.to_string(),
        _ => {
            ctx.id = Some(format!("#{}", index + 1));
            ctx.err(
                "id",
                obj.get("id"),
                "missing or empty",
                "give each run a unique \"id\"",
            );
            return None;
        }
    };
    ctx.id = Some(crate::core::strict::visible(&id));
    crate::ingest::context::run_keys(ctx, obj, RUN_KEYS);
    let config = ctx
        .string(obj, "config")
        .unwrap_or_else(|| "default".into());
    let test = match obj.get("test").and_then(Value::as_str).map(TestKind::parse) {
        Some(Some(t)) => Some(t),
        _ => {
            ctx.err(
                "test",
                obj.get("test"),
                "missing or unknown test",
                "write one of surge, sway, yaw, sway-yaw",
            );
            None
        }
    };
    let speed = parse_speed(ctx, obj);
    let omega = parse_omega(ctx, obj);
    let units = parse_units(ctx, obj);
    let phase_time = ctx.number(obj, "phase_time", "").unwrap_or(0.0);
    let (u_amp, v_amp, r_amp) =
        parse_motion_amplitudes(ctx, obj, test, omega, speed, ship, &units)?;
    let (file, parts, format, moment_file) = parse_files(ctx, obj, dir, outside_allowed);
    let columns = parse_columns(ctx, obj);
    let axes = crate::ingest::channels::parse_axes(ctx, obj);
    let moment_point = crate::ingest::channels::parse_moment_point(ctx, obj);
    let body = ship.and_then(|s| {
        Some(Body {
            mass: s.mass?,
            izz: s.izz?,
            xg: s.xg.unwrap_or(0.0),
        })
    });
    let forces = crate::ingest::channels::parse_forces(ctx, obj, body);
    let (frame, periods) = parse_frame_and_periods(ctx, obj, default_periods);
    if !ctx.errors.is_empty() {
        return None;
    }
    Some(RunSpec {
        id,
        config,
        motion: Motion::new(test?, speed?, omega?, phase_time, u_amp, v_amp, r_amp),
        file: file?,
        parts,
        format: format?,
        moment_file,
        axes,
        moment_point,
        forces,
        columns,
        units: units.scale,
        frame,
        periods,
        tank: None,
    })
}

/// The carriage speed U \[m/s\]: positive and at most [`MAX_SPEED`].
fn parse_speed(ctx: &mut RunCtx, obj: &Map<String, Value>) -> Option<f64> {
    match ctx.number(obj, "speed", "") {
        Some(u) if u > 0.0 && u <= MAX_SPEED => Some(u),
        Some(_) => {
            ctx.err(
                "speed",
                obj.get("speed"),
                &format!("the carriage speed must be positive and at most {MAX_SPEED} m/s"),
                "give U in m/s",
            );
            None
        }
        None => {
            if !obj.contains_key("speed") {
                ctx.err("speed", None, "missing", "give the carriage speed U in m/s");
            }
            None
        }
    }
}

/// ω \[rad/s\] from `omega` or `period` (both given: they must agree).
fn parse_omega(ctx: &mut RunCtx, obj: &Map<String, Value>) -> Option<f64> {
    let omega_given = ctx.number(obj, "omega", "");
    let period_given = ctx.number(obj, "period", "");
    match (omega_given, period_given) {
        (Some(w), None) if w > 0.0 => Some(w),
        (None, Some(t)) if t > 0.0 => Some(2.0 * std::f64::consts::PI / t),
        (Some(w), Some(t)) if w > 0.0 && t > 0.0 => {
            if ((w * t) / (2.0 * std::f64::consts::PI) - 1.0).abs() > 1e-6 {
                ctx.err(
                    "period",
                    obj.get("period"),
                    &format!("contradicts omega = {w} rad/s"),
                    "give omega or period, not both",
                );
                None
            } else {
                Some(w)
            }
        }
        (None, None) => {
            if !obj.contains_key("omega") && !obj.contains_key("period") {
                ctx.err(
                    "omega",
                    None,
                    "missing",
                    "give \"omega\" [rad/s] or \"period\" [s]",
                );
            }
            None
        }
        (w, _) => {
            let (field, val) = if w.is_some() {
                ("omega", obj.get("omega"))
            } else {
                ("period", obj.get("period"))
            };
            ctx.err(
                field,
                val,
                "must be positive (ω > 0)",
                "give the oscillation frequency in rad/s (or the period in s)",
            );
            None
        }
    }
}

/// A run's `units`: the record's scales and those of the amplitudes.
struct RunUnits {
    scale: UnitScale,
    rate: f64,
    angle: f64,
}

/// `units`: every key known, every unit known.
fn parse_units(ctx: &mut RunCtx, obj: &Map<String, Value>) -> RunUnits {
    let units = obj
        .get("units")
        .and_then(Value::as_object)
        .cloned()
        .unwrap_or_default();
    let scale_of = |ctx: &mut RunCtx, keys: &[&str], kind: &str, default: f64| -> f64 {
        for k in keys {
            if let Some(v) = units.get(*k) {
                match v.as_str().and_then(|s| unit_factor(kind, s)) {
                    Some(f) => return f,
                    None => {
                        let allowed = match kind {
                            "time" => "s, ms",
                            "force" => "N, kN, MN",
                            "moment" => "N*m, kN*m, MN*m",
                            "rate" => "rad/s, deg/s",
                            _ => "rad, deg",
                        };
                        ctx.err(
                            &format!("units.{k}"),
                            Some(v),
                            "unknown unit",
                            &format!("write one of {allowed}"),
                        );
                        return default;
                    }
                }
            }
        }
        default
    };
    let time_scale = scale_of(ctx, &["time"], "time", 1.0);
    let force_scale = scale_of(ctx, &["force"], "force", 1.0);
    let moment_scale = scale_of(ctx, &["moment"], "moment", 1.0);
    let rate_scale = scale_of(ctx, &["r", "rate", "yaw_rate"], "rate", 1.0);
    let angle_scale = scale_of(ctx, &["psi", "angle"], "angle", 1.0);
    for k in units.keys() {
        if ![
            "time", "force", "moment", "r", "rate", "yaw_rate", "psi", "angle", "y", "u", "v",
        ]
        .contains(&k.as_str())
        {
            ctx.err(
                &format!("units.{k}"),
                units.get(k),
                "unknown unit key",
                "use time, force, moment, r (yaw rate), psi (angle), or y, u, v (measured motion)",
            );
        }
    }
    RunUnits {
        scale: UnitScale {
            time: time_scale,
            force: force_scale,
            moment: moment_scale,
            given: ["time", "force", "moment"].map(|k| units.contains_key(k)),
        },
        rate: rate_scale,
        angle: angle_scale,
    }
}

/// The velocity amplitudes (û, v̂, r̂) of the run's test, each within the ratios of a
/// captive test ([`MIN_AMPLITUDE`], [`MAX_AMPLITUDE`]). None when they are unusable.
fn parse_motion_amplitudes(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    test: Option<TestKind>,
    omega: Option<f64>,
    speed: Option<f64>,
    ship: Option<&Ship>,
    units: &RunUnits,
) -> Option<(f64, f64, f64)> {
    let (rate_scale, angle_scale) = (units.rate, units.angle);
    Some(match (test, omega) {
        (Some(t), Some(w)) => {
            let a = parse_amplitudes(ctx, obj.get("amplitude"), t, w, rate_scale, angle_scale)?;
            if let (Some(u), Some(ship)) = (speed, ship) {
                let ratios = [a.0.abs() / u, a.1.abs() / u, a.2.abs() * ship.lpp / u];
                for (k, (key, what)) in [("u", "|û|/U"), ("v", "|v̂|/U"), ("r", "|r̂|L/U")]
                    .iter()
                    .enumerate()
                {
                    let q = ratios[k];
                    let given = [a.0, a.1, a.2][k] != 0.0;
                    if given && !(MIN_AMPLITUDE..=MAX_AMPLITUDE[k]).contains(&q) {
                        ctx.err(
                            &format!("amplitude.{key}"),
                            obj.get("amplitude").and_then(|o| o.get(*key)),
                            &format!(
                                "{what} = {} is outside {MIN_AMPLITUDE} to {}, the range of a captive test about forward motion",
                                crate::core::text::num(q),
                                MAX_AMPLITUDE[k]
                            ),
                            "check the amplitude and its unit (m/s, rad/s; units.r for deg/s)",
                        );
                    }
                }
                if !ctx.errors.is_empty() {
                    return None;
                }
            }
            a
        }
        _ => {
            // Still report amplitude problems that do not need ω.
            if let Some(t) = test {
                let _ =
                    parse_amplitudes(ctx, obj.get("amplitude"), t, 1.0, rate_scale, angle_scale);
            }
            (0.0, 0.0, 0.0)
        }
    })
}

/// What `parse_files` finds: `file` as given (a file, a folder, or a list's first),
/// the files to read in order, the format (given or detected), an OpenFOAM
/// `moment_file`.
type Files = (
    Option<PathBuf>,
    Vec<PathBuf>,
    Option<RecordFormat>,
    Option<PathBuf>,
);

/// The record files of an OpenFOAM `postProcessing/<name>/` folder, reported in `ctx`.
fn folder_parts(ctx: &mut RunCtx, folder: &Path, v: &Value) -> Vec<PathBuf> {
    match crate::ingest::formats::openfoam::openfoam_folder(folder) {
        Ok(p) => p,
        Err(problem) => {
            ctx.err(
                "file",
                Some(v),
                &problem.to_string(),
                "give a record file, a list of files, or an OpenFOAM postProcessing/<name>/ folder",
            );
            Vec::new()
        }
    }
}

/// The record file(s), the format (given or detected) and an OpenFOAM `moment_file`;
/// the paths inside the manifest's folder unless `allow_outside_paths`. `file` is one
/// file, a list of files (restarts, in the order written) or an OpenFOAM folder.
fn parse_files(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    dir: &Path,
    outside_allowed: bool,
) -> Files {
    let (file, parts) = match obj.get("file") {
        Some(v @ Value::String(_)) => match resolve(ctx, "file", v, dir, outside_allowed) {
            Some(p) if p.is_dir() => {
                let parts = folder_parts(ctx, &p, v);
                (Some(p), parts)
            }
            Some(p) => (Some(p.clone()), vec![p]),
            None => (None, Vec::new()),
        },
        Some(v @ Value::Array(list)) if !list.is_empty() => {
            let mut parts = Vec::new();
            for (i, item) in list.iter().enumerate() {
                let key = format!("file[{i}]");
                if let Some(p) = resolve(ctx, &key, item, dir, outside_allowed) {
                    if p.is_dir() {
                        ctx.err(
                            &key,
                            Some(item),
                            "a folder inside a list",
                            "list record files, or give the folder alone as `file`",
                        );
                    } else if parts.contains(&p) {
                        ctx.err(&key, Some(item), "listed twice", "list each file once");
                    } else {
                        parts.push(p);
                    }
                }
            }
            let _ = v;
            (parts.first().cloned(), parts)
        }
        v => {
            ctx.err(
                "file",
                v,
                "missing",
                "give the record file (or a list of files, or an OpenFOAM folder), relative to the manifest's folder",
            );
            (None, Vec::new())
        }
    };
    let format = parse_format(ctx, obj, file.as_ref(), &parts);
    let moment_file = match obj.get("moment_file") {
        None => None,
        Some(v) if parts.len() > 1 => {
            ctx.err(
                "moment_file",
                Some(v),
                "one moment file for a record of several files",
                "remove it: each part's moment.dat is read beside its force.dat",
            );
            None
        }
        Some(v) => resolve(ctx, "moment_file", v, dir, outside_allowed),
    };
    (file, parts, format, moment_file)
}

/// `format`: given, else detected from the first file's content, else told by its name
/// (a folder or a missing file).
fn parse_format(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    file: Option<&PathBuf>,
    parts: &[PathBuf],
) -> Option<RecordFormat> {
    let all = || RecordFormat::list(false, "or", &|_| true);
    match obj.get("format").and_then(Value::as_str) {
        Some(word) if RecordFormat::from_word(word).is_some() => RecordFormat::from_word(word),
        Some(other) => {
            ctx.err(
                "format",
                obj.get("format"),
                &format!("format `{other}` is not read by this version"),
                &format!("write {} (or leave it out to detect it)", all()),
            );
            None
        }
        None if parts.first().is_some_and(|f| f.is_file()) => {
            let f = &parts[0];
            match detect_format(f) {
                Ok(fmt) => Some(fmt),
                Err(why) => {
                    ctx.err(
                        "format",
                        None,
                        &format!("not given, and {} cannot be told: {why}", f.display()),
                        &format!("give \"format\": {}", all()),
                    );
                    None
                }
            }
        }
        None => {
            let first = parts.first().or(file);
            let ext = first.and_then(|f| f.extension()).and_then(|e| e.to_str());
            let name = first.and_then(|f| f.file_name()).and_then(|e| e.to_str());
            Some(RecordFormat::by_name(name, ext).unwrap_or(RecordFormat::FALLBACK))
        }
    }
}

/// `columns`: time, X, Y, N mapped to the file's names.
fn parse_columns(ctx: &mut RunCtx, obj: &Map<String, Value>) -> Columns {
    let mut columns = default_columns();
    if let Some(c) = obj.get("columns") {
        match c.as_object() {
            Some(c) => {
                for (k, v) in c {
                    let Some(s) = v.as_str() else {
                        ctx.err(
                            &format!("columns.{k}"),
                            Some(v),
                            "not a string",
                            "write the column name in quotes",
                        );
                        continue;
                    };
                    let (name, sign) = crate::ingest::channels::signed_name(s);
                    let channel = match k.as_str() {
                        "X" => Some(0),
                        "Y" => Some(1),
                        "N" => Some(2),
                        _ => None,
                    };
                    if let Some(c) = channel {
                        columns.signs[c] = sign;
                    } else if sign < 0.0 && matches!(k.as_str(), "time" | "t") {
                        ctx.err(
                            &format!("columns.{k}"),
                            Some(v),
                            "time cannot be flipped",
                            "name the time column without a sign",
                        );
                    }
                    match k.as_str() {
                        "time" | "t" => columns.time = name.into(),
                        "X" => columns.x = name.into(),
                        "Y" => columns.y = name.into(),
                        "N" => columns.n = name.into(),
                        _ => ctx.err(
                            &format!("columns.{k}"),
                            Some(v),
                            "unknown role",
                            "map time, X, Y and N",
                        ),
                    }
                }
            }
            None => ctx.err(
                "columns",
                Some(c),
                "not an object",
                "write {\"time\": ..., \"X\": ..., \"Y\": ..., \"N\": ...}",
            ),
        }
    }
    columns
}

/// `frame` and `periods`.
fn parse_frame_and_periods(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    default_periods: Option<u64>,
) -> (Frame, usize) {
    let frame = match obj.get("frame").and_then(Value::as_str) {
        None => Frame::Ship,
        Some("ship") => Frame::Ship,
        Some("solver") => Frame::Solver,
        Some(_) => {
            ctx.err(
                "frame",
                obj.get("frame"),
                "unknown frame",
                "write ship or solver",
            );
            Frame::Ship
        }
    };
    let periods = match obj.get("periods") {
        None => default_periods.unwrap_or(1) as usize,
        Some(v) => match v.as_u64() {
            Some(p) if (1..=MAX_PERIODS).contains(&p) => p as usize,
            _ => {
                ctx.err(
                    "periods",
                    Some(v),
                    &format!("must be a whole number from 1 to {MAX_PERIODS}"),
                    "give how many final periods to analyse",
                );
                1
            }
        },
    };
    (frame, periods)
}

/// Velocity amplitudes (û, v̂, r̂) from `amplitude`: velocities, or displacements
/// (x̂ = û/ω, ŷ = v̂/ω, ψ̂ = r̂/ω) for the pure tests.
fn parse_amplitudes(
    ctx: &mut RunCtx,
    v: Option<&Value>,
    test: TestKind,
    omega: f64,
    rate_scale: f64,
    angle_scale: f64,
) -> Option<(f64, f64, f64)> {
    let Some(obj) = v.and_then(Value::as_object) else {
        ctx.err(
            "amplitude",
            v,
            "missing or not an object",
            "give e.g. \"amplitude\": {\"v\": 0.7} (m/s)",
        );
        return None;
    };
    let (a, ok) = AmplitudeKeys::read(ctx, obj, rate_scale, angle_scale);
    let pick = |ctx: &mut RunCtx, vel, disp, vname, dname, unit| {
        pick_amplitude(ctx, test, omega, vel, disp, (vname, dname, unit))
    };
    let unused = |ctx: &mut RunCtx, key: &str, val: Option<f64>| refuse_unused(ctx, test, key, val);
    let out = match test {
        TestKind::Surge => {
            unused(ctx, "v", a.v);
            unused(ctx, "r", a.r);
            (pick(ctx, a.u, a.x, "u", Some("x"), "m/s")?, 0.0, 0.0)
        }
        TestKind::Sway => {
            unused(ctx, "u", a.u);
            unused(ctx, "r", a.r);
            (0.0, pick(ctx, a.v, a.y, "v", Some("y"), "m/s")?, 0.0)
        }
        TestKind::Yaw => {
            unused(ctx, "u", a.u);
            unused(ctx, "v", a.v);
            (0.0, 0.0, pick(ctx, a.r, a.psi, "r", Some("psi"), "rad/s")?)
        }
        TestKind::SwayYaw => {
            unused(ctx, "u", a.u);
            if a.v.is_none() && a.y.is_some() {
                ctx.err(
                    "amplitude.y",
                    obj.get("y"),
                    "the lateral amplitude of a combined run is not v̂/ω",
                    "give the sway velocity amplitude `v` [m/s]",
                );
                return None;
            }
            let v = pick(ctx, a.v, None, "v", None, "m/s");
            let r = pick(ctx, a.r, a.psi, "r", Some("psi"), "rad/s");
            (0.0, v?, r?)
        }
    };
    if !ok {
        return None;
    }
    Some(out)
}

/// The keys of an `amplitude` object, rates and angles already in rad/s and rad.
struct AmplitudeKeys {
    u: Option<f64>,
    v: Option<f64>,
    r: Option<f64>,
    x: Option<f64>,
    y: Option<f64>,
    psi: Option<f64>,
}

impl AmplitudeKeys {
    /// Reads the six keys; `false` beside them when a key is present but not a valid
    /// number, or an unknown key is there (each reported in `ctx`).
    fn read(
        ctx: &mut RunCtx,
        obj: &serde_json::Map<String, Value>,
        rate_scale: f64,
        angle_scale: f64,
    ) -> (Self, bool) {
        let mut ok = true;
        let mut get = |ctx: &mut RunCtx, key: &str| -> Option<f64> {
            let x = ctx.number(obj, key, "amplitude.");
            if x.is_none() && obj.contains_key(key) {
                ok = false;
            }
            x
        };
        let keys = AmplitudeKeys {
            u: get(ctx, "u"),
            v: get(ctx, "v"),
            r: get(ctx, "r").map(|x| x * rate_scale),
            x: get(ctx, "x"),
            y: get(ctx, "y"),
            psi: get(ctx, "psi").map(|x| x * angle_scale),
        };
        for k in obj.keys() {
            if !["u", "v", "r", "x", "y", "psi"].contains(&k.as_str()) {
                ctx.err(
                    &format!("amplitude.{k}"),
                    obj.get(k),
                    "unknown amplitude",
                    "use u, v, r (velocities) or x, y, psi (displacements)",
                );
                ok = false;
            }
        }
        (keys, ok)
    }
}

/// The velocity amplitude a test needs: given as a velocity, or as a displacement times
/// ω; missing or zero is reported. `names` = (velocity key, displacement key, unit).
fn pick_amplitude(
    ctx: &mut RunCtx,
    test: TestKind,
    omega: f64,
    vel: Option<f64>,
    disp: Option<f64>,
    (vname, dname, unit): (&str, Option<&str>, &str),
) -> Option<f64> {
    let value = match (vel, disp) {
        (Some(a), _) => a,
        (None, Some(d)) => d * omega,
        (None, None) => {
            let alt = dname.map(|d| format!(" (or `{d}`)")).unwrap_or_default();
            ctx.err(
                &format!("amplitude.{vname}"),
                None,
                &format!("missing for a {test} test"),
                &format!("give `{vname}` [{unit}]{alt}"),
            );
            return None;
        }
    };
    if value == 0.0 {
        ctx.err(
            &format!("amplitude.{vname}"),
            Some(&Value::from(value)),
            "zero amplitude: the test identifies nothing",
            "give the motion amplitude",
        );
        return None;
    }
    Some(value)
}

/// A nonzero amplitude of a motion the test does not have is an error.
fn refuse_unused(ctx: &mut RunCtx, test: TestKind, key: &str, val: Option<f64>) {
    if let Some(a) = val.filter(|a| *a != 0.0) {
        ctx.err(
            &format!("amplitude.{key}"),
            Some(&Value::from(a)),
            &format!("a {test} test has no such motion"),
            "remove it or correct `test`",
        );
    }
}
