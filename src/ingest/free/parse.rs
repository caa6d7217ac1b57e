//! The manifest's `free_running` entries, `prior` and `estimate`: every key checked.

use crate::ingest::context::RunCtx;
use crate::ingest::free::layouts::read_free_record;
use crate::ingest::free::record::{
    unit_factor, unit_kind, FreeFormat, FreeLayout, FreeRecord, FreeUse, CHANNELS,
};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

const FREE_KEYS: &[&str] = &["id", "file", "format", "columns", "units", "scale", "use"];

/// The units a channel may be given in, for messages.
fn unit_words(channel: &str) -> &'static str {
    match unit_kind(channel) {
        "time" => "s or ms",
        "length" => "m, cm or mm",
        "angle" => "rad or deg",
        "speed" => "m/s, cm/s or mm/s",
        "rate" => "rad/s or deg/s",
        _ => "rps or rpm",
    }
}

/// Parses a record's `columns` and `units` objects (spec §2).
pub(in crate::ingest) fn parse_layout(ctx: &mut RunCtx, obj: &Map<String, Value>) -> FreeLayout {
    let mut layout = FreeLayout::default();
    if let Some(v) = obj.get("columns") {
        if let Some(c) = ctx.object(
            "columns",
            v,
            CHANNELS,
            "give {\"psi\": \"heading\", ...} with the channels t, x0, y0, psi, u, v, r, delta, n",
        ) {
            for (k, v) in c {
                let text = match v {
                    Value::String(s) => s.trim().to_string(),
                    Value::Number(n) => n.to_string(),
                    _ => String::new(),
                };
                let (sign, name) = match text.strip_prefix('-') {
                    Some(rest) => (-1.0, rest.trim().to_string()),
                    None => (1.0, text),
                };
                if name.is_empty() {
                    ctx.err(
                        &format!("columns.{k}"),
                        Some(v),
                        "not a column name",
                        "give the file's column name (or a 1-based number for a table), `-` first to flip the sign",
                    );
                    continue;
                }
                layout.columns.push((k.clone(), name, sign));
            }
        }
    }
    if let Some(v) = obj.get("units") {
        if let Some(u) = ctx.object(
            "units",
            v,
            CHANNELS,
            "give {\"psi\": \"deg\", \"r\": \"deg/s\", \"delta\": \"deg\"}",
        ) {
            for (k, v) in u {
                match v.as_str() {
                    Some(w) if unit_factor(k, w).is_some() => {
                        layout.units.push((k.clone(), w.to_string()))
                    }
                    _ => ctx.err(
                        &format!("units.{k}"),
                        Some(v),
                        "not a unit pmm knows for this channel",
                        &format!("give one of {}", unit_words(k)),
                    ),
                }
            }
        }
    }
    layout
}

/// Parses `free_running`, `prior` and `estimate` of a manifest.
pub(in crate::ingest) fn parse_free(
    ctx: &mut RunCtx,
    root: &Map<String, Value>,
    dir: &Path,
    outside_allowed: bool,
    tested_lpp: Option<f64>,
) -> (Vec<FreeRecord>, Option<PathBuf>, Option<Vec<String>>) {
    let mut records = Vec::new();
    let list = match root.get("free_running") {
        None => &Vec::new(),
        Some(Value::Array(l)) => l,
        Some(v) => {
            ctx.err(
                "free_running",
                Some(v),
                "not a list",
                "give a list of records: [{\"id\": ..., \"file\": ..., \"format\": ...}]",
            );
            &Vec::new()
        }
    };
    let mut ids: Vec<String> = Vec::new();
    for (i, item) in list.iter().enumerate() {
        let field = format!("free_running[{i}]");
        let Some(obj) = ctx.object(
            &field,
            item,
            FREE_KEYS,
            "give {\"id\": ..., \"file\": ..., \"format\": \"hsva\" | \"csv\" | \"table\"}",
        ) else {
            continue;
        };
        let Some(id) = record_id(ctx, obj, &field, &mut ids) else {
            continue;
        };
        let saved = ctx.id.replace(id.clone());
        let place = Place {
            root,
            dir,
            outside_allowed,
            tested_lpp,
        };
        if let Some(r) = parse_record(ctx, obj, &id, &place) {
            records.push(r);
        }
        ctx.id = saved;
    }
    let (prior, estimate) = parse_prior(ctx, root, dir, outside_allowed);
    (records, prior, estimate)
}

/// A record's `id`: a plain name, unique among `ids` (pushed there).
fn record_id(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    field: &str,
    ids: &mut Vec<String>,
) -> Option<String> {
    let id = match obj.get("id").and_then(Value::as_str) {
        Some(s) if crate::ingest::free::record::id_ok(s) => s.to_string(),
        other => {
            ctx.err(
                &format!("{field}.id"),
                other.map(|_| &obj["id"]),
                "missing, or not a plain name",
                "give each record an id of letters, digits, `-`, `_` or `.` (not first), unique in the manifest",
            );
            return None;
        }
    };
    if ids.contains(&id) {
        ctx.err(
            &format!("{field}.id"),
            obj.get("id"),
            "given to two records",
            "give each record its own id",
        );
    }
    ids.push(id.clone());
    Some(id)
}

/// Where a manifest's records are: its top level, folder and the tested body's Lpp.
struct Place<'a> {
    root: &'a Map<String, Value>,
    dir: &'a Path,
    outside_allowed: bool,
    tested_lpp: Option<f64>,
}

/// One `free_running` entry, read (None, with its errors reported, when it cannot be).
fn parse_record(
    ctx: &mut RunCtx,
    obj: &Map<String, Value>,
    id: &str,
    place: &Place,
) -> Option<FreeRecord> {
    let Place {
        root,
        dir,
        outside_allowed,
        tested_lpp,
    } = *place;
    let mut records = Vec::new();
    let before = ctx.errors.len();
    let path = match obj.get("file") {
        Some(v) => crate::ingest::context::resolve(ctx, "file", v, dir, outside_allowed),
        None => {
            ctx.err(
                "file",
                None,
                "missing",
                "name the record's file, relative to the manifest",
            );
            None
        }
    };
    let format = match obj.get("format") {
        None => path.as_deref().map(FreeFormat::guess),
        Some(v) => match v.as_str().and_then(FreeFormat::from_word) {
            Some(f) => Some(f),
            None => {
                ctx.err(
                    "format",
                    Some(v),
                    "not a free-running layout",
                    "give \"hsva\", \"csv\" or \"table\"",
                );
                None
            }
        },
    };
    let use_ = match obj.get("use").map(|v| (v, v.as_str())) {
        None | Some((_, Some("train"))) => FreeUse::Train,
        Some((_, Some("validate"))) => FreeUse::Validate,
        Some((v, _)) => {
            ctx.err(
                "use",
                Some(v),
                "neither `train` nor `validate`",
                "give \"train\" (the update learns from it) or \"validate\" (kept out of it)",
            );
            FreeUse::Train
        }
    };
    let scale = match ctx.number(obj, "scale", "") {
        Some(s) if s > 0.0 => Some(s),
        Some(_) => {
            ctx.err(
                "scale",
                obj.get("scale"),
                "must be positive",
                "give the record's scale λ = ship Lpp / model Lpp",
            );
            None
        }
        None => None,
    };
    let layout = parse_layout(ctx, obj);
    let lpp = match (scale, tested_lpp) {
        (Some(s), Some(_)) => ctx_ship_lpp(root).map(|l| l / s),
        (None, l) => l,
        _ => None,
    };
    if ctx.errors.len() == before {
        if let (Some(p), Some(f), Some(l)) = (path, format, lpp) {
            match read_free_record(&p, f, &layout, id, l) {
                Ok(mut r) => {
                    r.use_ = use_;
                    records.push(r);
                }
                Err(e) => ctx.errors.push(e),
            }
        }
    }
    records.pop()
}

/// `prior` and `estimate`.
fn parse_prior(
    ctx: &mut RunCtx,
    root: &Map<String, Value>,
    dir: &Path,
    outside_allowed: bool,
) -> (Option<PathBuf>, Option<Vec<String>>) {
    let prior = root
        .get("prior")
        .and_then(|v| crate::ingest::context::resolve(ctx, "prior", v, dir, outside_allowed));
    let estimate = match root.get("estimate") {
        None => None,
        Some(Value::Array(l)) if l.iter().all(Value::is_string) && !l.is_empty() => Some(
            l.iter()
                .filter_map(Value::as_str)
                .map(str::to_string)
                .collect(),
        ),
        Some(v) => {
            ctx.err(
                "estimate",
                Some(v),
                "not a list of parameter names",
                "give [\"Yv\", \"mmg.rudder.delta_0\", ...], or leave it out (the records' informed parameters)",
            );
            None
        }
    };
    if estimate.is_some() && !root.contains_key("prior") {
        ctx.err(
            "estimate",
            root.get("estimate"),
            "given without a prior",
            "name the coefficient file to update in `prior`",
        );
    }
    (prior, estimate)
}

fn ctx_ship_lpp(root: &Map<String, Value>) -> Option<f64> {
    root.get("ship")?.get("lpp")?.as_f64()
}
