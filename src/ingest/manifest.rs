//! The campaign manifest (spec §2): every key checked, every number checked for
//! finiteness and range, all problems of all runs reported together.

use crate::coefficients::RigidBody;
use crate::coefficients::Ship;
use crate::ingest::campaign::{Campaign, FullScale, RunSpec};
use crate::ingest::context::{RunCtx, TOP_KEYS};
use crate::ingest::error::IngestError;
use crate::ingest::formats::list::RecordFormat;
use crate::ingest::layout::Forces;
use crate::ingest::limits::{MAX_PERIODS, MAX_SPEED};
use crate::ingest::run::parse_run;
use serde_json::{Map, Value};
use std::collections::HashSet;
use std::path::Path;

/// The keys of `model`.
const MODEL_KEYS: &[&str] = &["lpp", "mass", "izz", "xg", "scale", "rho"];

/// The keys of `ship`.
const SHIP_KEYS: &[&str] = &["lpp", "rho", "mass", "izz", "xg", "beam", "draft"];

/// A manifest's top-level object, read and parsed strictly (a key given twice is an
/// error), and the context its problems go to, every top-level key already checked.
pub(super) fn manifest_top(
    path: &Path,
) -> Result<(Map<String, Value>, RunCtx<'_>), Vec<IngestError>> {
    let json = |line, column, message| {
        vec![IngestError::ManifestJson {
            path: path.into(),
            line,
            column,
            message,
        }]
    };
    let mut top = RunCtx {
        path,
        id: None,
        errors: Vec::new(),
    };
    let text = match crate::core::strict::read_text(path) {
        Ok(t) => t,
        Err(source) => {
            if let Some((problem, fix)) = another_kind(path, "", None) {
                top.err("(top level)", None, &problem, fix);
                return Err(top.errors);
            }
            return Err(vec![IngestError::ManifestIo {
                path: path.into(),
                source,
            }]);
        }
    };
    let parsed = serde_json::from_str::<Value>(&text);
    if let Some((problem, fix)) = another_kind(path, &text, parsed.as_ref().ok()) {
        top.err("(top level)", None, &problem, fix);
        return Err(top.errors);
    }
    if let Err(p) = crate::core::strict::no_duplicate_keys(&text) {
        return Err(json(p.line, p.column, p.message));
    }
    let root = parsed.map_err(|e| json(e.line(), e.column(), e.to_string()))?;
    let Value::Object(root) = root else {
        top.err(
            "(top level)",
            None,
            "the manifest must be a JSON object",
            "see spec §2",
        );
        return Err(top.errors);
    };
    top.unknown_keys(&root, TOP_KEYS, "");
    Ok((root, top))
}

/// What a file given as a manifest is instead, when it is another kind of file pmm
/// reads (a coefficient file, a record) or a notebook, with what to give: the problem and the fix.
/// A text whose first line alone would name a record format (a `#` line) is not
/// called a record: a Markdown file starts so too.
fn another_kind(path: &Path, text: &str, json: Option<&Value>) -> Option<(String, &'static str)> {
    match json {
        Some(Value::Object(o)) if o.contains_key("cells") && o.contains_key("nbformat") => Some((
            "this is a Jupyter notebook, not a campaign manifest".into(),
            "give the campaign manifest, the JSON file that lists the runs (docs/manifest.md); a notebook runs in Jupyter (notebooks/, docs/python.md)",
        )),
        Some(Value::Object(o)) => {
            let format = o.get("format").and_then(Value::as_str).unwrap_or("");
            (format.starts_with("pmm-coefficients") || o.contains_key("derivatives")).then(|| {
                (
                    "this is a coefficient file (spec §3), not a campaign manifest".into(),
                    "give the campaign manifest, the JSON file that lists the runs (docs/manifest.md); a coefficient file goes to simulate, compare, sensitivity or uncertainty",
                )
            })
        }
        Some(_) => None,
        None => {
            let f = crate::ingest::formats::detection::detect_format(path).ok()?;
            let name = path.file_name().and_then(|n| n.to_str());
            let named = RecordFormat::by_name(name, path.extension().and_then(|e| e.to_str()));
            if named != Some(f) && f.by_first_line(text.lines().next().unwrap_or("")) {
                return None;
            }
            Some((
                format!("this is a record file ({}), not a campaign manifest (JSON)", f.label()),
                "give the campaign manifest that lists this record's run (docs/manifest.md); inspecting the record shows its columns",
            ))
        }
    }
}

/// Reads and validates a manifest. All problems found are returned together.
///
/// # Errors
/// Every problem of the manifest and its runs, each an [`IngestError`] with the field, the value and the fix.
pub fn read_campaign(path: &Path) -> Result<Campaign, Vec<IngestError>> {
    let (root, mut top) = manifest_top(path)?;
    let root = &root;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let name = top.string(root, "name").unwrap_or_default();
    let ship = parse_ship(&mut top, root.get("ship"));
    let (tested, full_scale) = parse_model(&mut top, root.get("model"), ship.as_ref());
    let rigid_body = parse_rigid_body(&mut top, root.get("rigid_body"));
    let reference_speed = top.number(root, "reference_speed", "");
    let (default_periods, outside_allowed) = parse_top_options(&mut top, root);
    let (mut static_runs, mut static_options) = match (root.get("static_table"), tested.as_ref()) {
        (Some(v), Some(body)) => crate::ingest::statics::parse_static_table(
            &mut top,
            v,
            &dir,
            outside_allowed,
            (body.lpp, body.rho),
        )
        .unwrap_or_default(),
        _ => Default::default(),
    };
    let static_only = root.contains_key("static_table")
        && root
            .get("runs")
            .and_then(Value::as_array)
            .is_none_or(|l| l.is_empty());
    let mut from_runs = (Vec::new(), Vec::new());
    let mut runs = if static_only {
        Vec::new()
    } else {
        parse_runs(
            &mut top,
            root,
            &dir,
            default_periods,
            outside_allowed,
            tested.as_ref(),
            &mut from_runs,
        )
    };
    static_runs.extend(from_runs.0);
    static_options.notes.extend(from_runs.1);
    check_totals(&mut top, &mut runs, rigid_body);
    if let Some(u0) = reference_speed {
        if !(u0 > 0.0 && u0 <= MAX_SPEED) {
            top.err(
                "reference_speed",
                root.get("reference_speed"),
                &format!("must be positive and at most {MAX_SPEED} m/s"),
                "give U0 in m/s",
            );
        }
    }
    if !top.errors.is_empty() {
        return Err(top.errors);
    }
    let ship = tested.expect("no errors means a ship");
    let reference_speed = reference_speed.unwrap_or_else(|| {
        runs.iter()
            .map(|r: &RunSpec| r.motion.speed)
            .chain(static_runs.iter().map(|r| r.speed))
            .fold(f64::INFINITY, f64::min)
    });
    Ok(Campaign {
        path: path.into(),
        name,
        ship,
        full_scale,
        rigid_body,
        reference_speed,
        runs,
        static_runs,
        static_options,
    })
}

/// `model`: the scale model a campaign was run with. Returns the tested body (the
/// model's Lpp, mass, izz, xg and the tank water's ρ, default the ship's; the ship
/// itself without `model`) and the full-scale ship.
pub(super) fn parse_model(
    top: &mut RunCtx,
    v: Option<&Value>,
    ship: Option<&Ship>,
) -> (Option<Ship>, Option<FullScale>) {
    let Some(v) = v else {
        return (ship.cloned(), None);
    };
    let Some(obj) = top.object(
        "model",
        v,
        MODEL_KEYS,
        "give \"model\": {\"lpp\": ..., \"mass\": ..., \"izz\": ..., \"xg\": ...}",
    ) else {
        return (None, None);
    };
    let positive = |top: &mut RunCtx, k: &str| match top.number(obj, k, "model.") {
        Some(x) if x > 0.0 => Some(x),
        Some(_) => {
            top.err(
                &format!("model.{k}"),
                obj.get(k),
                "must be positive",
                "give it in SI units",
            );
            None
        }
        None => None,
    };
    let lpp = positive(top, "lpp");
    let scale = positive(top, "scale");
    let mass = positive(top, "mass");
    let izz = positive(top, "izz");
    let rho = positive(top, "rho");
    let xg = top.number(obj, "xg", "model.");
    let Some(ship) = ship else {
        return (None, None);
    };
    let (lpp, scale) = match (lpp, scale) {
        (Some(l), Some(s)) => {
            if ((ship.lpp / l) / s - 1.0).abs() > 1e-6 {
                top.err(
                    "model.scale",
                    obj.get("scale"),
                    &format!(
                        "contradicts ship.lpp / model.lpp = {}",
                        crate::core::text::num_sig(ship.lpp / l, 6)
                    ),
                    "give model.lpp or model.scale, not both",
                );
                return (None, None);
            }
            (l, s)
        }
        (Some(l), None) => (l, ship.lpp / l),
        (None, Some(s)) => (ship.lpp / s, s),
        (None, None) => {
            top.err(
                "model.lpp",
                None,
                "missing",
                "give the model's Lpp [m] (or the scale λ = ship Lpp / model Lpp)",
            );
            return (None, None);
        }
    };
    let tested = Ship {
        lpp,
        rho: rho.unwrap_or(ship.rho),
        mass,
        izz,
        xg,
        beam: ship.beam.map(|b| b / scale),
        draft: ship.draft.map(|d| d / scale),
    };
    (
        Some(tested),
        Some(FullScale {
            scale,
            ship: ship.clone(),
        }),
    )
}

/// `rigid_body`: `separate` or `in-derivatives` (the convention of the identified sets).
fn parse_rigid_body(top: &mut RunCtx, v: Option<&Value>) -> Option<crate::coefficients::RigidBody> {
    match v?.as_str() {
        Some("separate") => Some(RigidBody::Separate),
        Some("in-derivatives") => Some(RigidBody::InDerivatives),
        _ => {
            top.err(
                "rigid_body",
                v,
                "unknown value",
                "write separate or in-derivatives",
            );
            None
        }
    }
}

/// Dynamometer totals against `rigid_body` and the tested body: `separate` needs the
/// body's mass and inertia; `in-derivatives` keeps the totals as they are and takes no
/// hydrodynamic record; a configuration does not mix hydrodynamic records with totals
/// that stay totals.
fn check_totals(
    top: &mut RunCtx,
    runs: &mut [RunSpec],
    rigid_body: Option<crate::coefficients::RigidBody>,
) {
    for r in runs.iter_mut() {
        let id = Some(r.id.clone());
        match (r.forces, rigid_body) {
            (Forces::Total { body: None }, Some(RigidBody::Separate)) => {
                top.id = id;
                top.err(
                    "forces",
                    Some(&Value::from("total")),
                    "rigid_body: separate asks for hydrodynamic derivatives, and turning dynamometer totals into hydrodynamic forces needs the tested body's mass and izz",
                    "give mass, izz and xg in `model` (model scale) or `ship`, or remove rigid_body",
                );
            }
            (Forces::Total { body: Some(_) }, Some(RigidBody::InDerivatives)) => {
                r.forces = Forces::Total { body: None };
            }
            (Forces::Hydrodynamic, Some(RigidBody::InDerivatives)) => {
                top.id = id;
                top.err(
                    "forces",
                    None,
                    "a hydrodynamic record identifies hydrodynamic derivatives, not a set with the rigid body folded in",
                    "remove rigid_body: in-derivatives, or give dynamometer totals (\"forces\": \"total\")",
                );
            }
            _ => {}
        }
    }
    top.id = None;
    let folds = |r: &RunSpec| matches!(r.forces, Forces::Total { body: None });
    for r in runs.iter() {
        let mixed = runs
            .iter()
            .any(|o| o.config == r.config && folds(o) != folds(r));
        if mixed && folds(r) {
            top.id = Some(r.id.clone());
            top.err(
                "forces",
                Some(&Value::from("total")),
                &format!("configuration `{}` mixes totals that keep the rigid body (no mass given) with hydrodynamic records", r.config),
                "give the tested body's mass, izz and xg so that pmm adds the inertial force back",
            );
            top.id = None;
        }
    }
}

/// The top-level `periods` (default for every run) and `allow_outside_paths`.
pub(super) fn parse_top_options(
    top: &mut RunCtx,
    root: &Map<String, Value>,
) -> (Option<u64>, bool) {
    let default_periods = match root.get("periods") {
        None => None,
        Some(v) => match v.as_u64() {
            Some(p) if (1..=MAX_PERIODS).contains(&p) => Some(p),
            _ => {
                top.err(
                    "periods",
                    Some(v),
                    &format!("must be a whole number from 1 to {MAX_PERIODS}"),
                    "give how many final periods to analyse",
                );
                None
            }
        },
    };
    let outside_allowed = match root.get("allow_outside_paths") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            top.err(
                "allow_outside_paths",
                Some(v),
                "not true or false",
                "write true to read record files outside the manifest's folder",
            );
            false
        }
    };
    (default_periods, outside_allowed)
}

/// Every run of `runs`; the problems of all of them are collected in `top`.
fn parse_runs(
    top: &mut RunCtx,
    root: &Map<String, Value>,
    dir: &Path,
    default_periods: Option<u64>,
    outside_allowed: bool,
    ship: Option<&Ship>,
    statics: &mut (Vec<crate::ingest::statics::StaticRun>, Vec<String>),
) -> Vec<RunSpec> {
    let path = top.path;
    let runs_v = root.get("runs").and_then(Value::as_array);
    let mut runs = Vec::new();
    match runs_v {
        None => top.err(
            "runs",
            root.get("runs"),
            "missing or not a list",
            "add \"runs\": [ ... ]",
        ),
        Some(list) if list.is_empty() => {
            top.err("runs", None, "the campaign has no runs", "add runs")
        }
        Some(list) => {
            let mut ids = HashSet::new();
            for (i, rv) in list.iter().enumerate() {
                let mut ctx = RunCtx {
                    path,
                    id: None,
                    errors: Vec::new(),
                };
                let kind = rv
                    .get("test")
                    .and_then(Value::as_str)
                    .and_then(crate::ingest::statics::StaticKind::parse);
                if kind.is_some() {
                    let st = crate::ingest::statics::parse_static_run(
                        &mut ctx,
                        rv,
                        dir,
                        outside_allowed,
                        &mut statics.1,
                    );
                    match st {
                        Some(r) if ctx.errors.is_empty() && ids.insert(r.id.clone()) => {
                            statics.0.push(r)
                        }
                        Some(r) if ctx.errors.is_empty() => ctx.err(
                            "id",
                            Some(&Value::String(r.id)),
                            "duplicate run id",
                            "give every run its own id",
                        ),
                        _ => {}
                    }
                    top.errors.append(&mut ctx.errors);
                    continue;
                }
                let mut run =
                    parse_run(&mut ctx, rv, i, dir, default_periods, outside_allowed, ship);
                if let (Some(r), Some(obj)) = (run.as_mut(), rv.as_object()) {
                    r.tank = crate::ingest::tank::parse_tank(
                        &mut ctx,
                        obj,
                        root,
                        r,
                        dir,
                        outside_allowed,
                    );
                }
                if let Some(run) = &run {
                    if !ids.insert(run.id.clone()) {
                        ctx.err(
                            "id",
                            Some(&Value::String(run.id.clone())),
                            "duplicate run id",
                            "give every run its own id",
                        );
                    }
                }
                if ctx.errors.is_empty() {
                    runs.push(run.expect("no errors means a run"));
                } else {
                    top.errors.append(&mut ctx.errors);
                }
            }
        }
    }
    runs
}

pub(super) fn parse_ship(ctx: &mut RunCtx, v: Option<&Value>) -> Option<Ship> {
    let Some(obj) = v.and_then(Value::as_object) else {
        ctx.err(
            "ship",
            v,
            "missing or not an object",
            "add \"ship\": {\"lpp\": ..., \"rho\": ...}",
        );
        return None;
    };
    ctx.unknown_keys(obj, SHIP_KEYS, "ship.");
    let positive = |ctx: &mut RunCtx, f: &str, required: bool| -> Option<f64> {
        match ctx.number(obj, f, "ship.") {
            Some(x) if x > 0.0 => Some(x),
            Some(_) => {
                ctx.err(
                    &format!("ship.{f}"),
                    obj.get(f),
                    "must be positive",
                    "give it in SI units",
                );
                None
            }
            None => {
                if required && !obj.contains_key(f) {
                    ctx.err(
                        &format!("ship.{f}"),
                        None,
                        "missing",
                        "give lpp [m] and rho [kg/m³]",
                    );
                }
                None
            }
        }
    };
    let lpp = positive(ctx, "lpp", true);
    let rho = positive(ctx, "rho", true);
    if lpp.is_some_and(|l| l > 2000.0) {
        ctx.err(
            "ship.lpp",
            obj.get("lpp"),
            "longer than 2000 m",
            "give Lpp in m",
        );
    }
    if rho.is_some_and(|r| !(500.0..=2000.0).contains(&r)) {
        ctx.err(
            "ship.rho",
            obj.get("rho"),
            "outside 500–2000 kg/m³, which no water is",
            "give ρ in kg/m³ (fresh water 998, sea water 1025)",
        );
    }
    let mass = positive(ctx, "mass", false);
    let izz = positive(ctx, "izz", false);
    let beam = positive(ctx, "beam", false);
    let draft = positive(ctx, "draft", false);
    let xg = ctx.number(obj, "xg", "ship.");
    Some(Ship {
        lpp: lpp?,
        rho: rho?,
        mass,
        izz,
        xg,
        beam,
        draft,
    })
}
