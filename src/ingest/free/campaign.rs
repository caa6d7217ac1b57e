//! A manifest's free-running part read whole: its ship (and `model`), its records, the
//! `prior` they update and the update's keys (`estimate`, `assume_se`, `prior_se`).

use crate::ingest::context::RunCtx;
use crate::ingest::error::IngestError;
use crate::ingest::manifest::{manifest_top, parse_model, parse_ship, parse_top_options};
use std::path::Path;

/// Reads a manifest's free-running records (spec §2 `free_running`), with its `prior`
/// and `estimate`: every key checked, every record read, all problems together.
///
/// # Errors
/// Every problem of the manifest and of its records, together.
pub fn read_free_campaign(
    path: &Path,
) -> Result<crate::ingest::free::record::FreeCampaign, Vec<IngestError>> {
    let (root, mut top) = manifest_top(path)?;
    let root = &root;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let name = top.string(root, "name").unwrap_or_default();
    let ship = parse_ship(&mut top, root.get("ship"));
    let (tested, full_scale) = parse_model(&mut top, root.get("model"), ship.as_ref());
    let (_, outside_allowed) = parse_top_options(&mut top, root);
    if !root.contains_key("free_running") {
        top.err(
            "free_running",
            None,
            "missing: the manifest lists no free-running record",
            "list the records in `free_running` (spec §2)",
        );
    }
    let (records, prior, estimate) = crate::ingest::free::parse::parse_free(
        &mut top,
        root,
        &dir,
        outside_allowed,
        tested.as_ref().map(|s| s.lpp),
    );
    if top.errors.is_empty() && records.is_empty() {
        top.err(
            "free_running",
            root.get("free_running"),
            "empty",
            "list at least one record",
        );
    }
    if !top.errors.is_empty() {
        return Err(top.errors);
    }
    let (assume_se, prior_se, output_error) = update_keys(&mut top, root);
    if !top.errors.is_empty() {
        return Err(top.errors);
    }
    Ok(crate::ingest::free::record::FreeCampaign {
        output_error,
        path: path.into(),
        name,
        assume_se,
        prior_se,
        tested: tested.expect("no errors means a ship"),
        full_scale,
        records,
        prior,
        estimate,
    })
}

/// The update's keys: `assume_se`, `prior_se`, `refine` (as output error).
fn update_keys(
    top: &mut RunCtx,
    root: &serde_json::Map<String, serde_json::Value>,
) -> (Option<f64>, Vec<(String, f64)>, bool) {
    let assume_se = match top.number(root, "assume_se", "") {
        Some(f) if f > 0.0 && f <= 10.0 => Some(f),
        Some(_) => {
            top.err(
                "assume_se",
                root.get("assume_se"),
                "must be a relative se above 0 and at most 10",
                "give the relative se assumed for the prior's parameters without one (0.3 for 30 %)",
            );
            None
        }
        None => None,
    };
    let mut prior_se = Vec::new();
    if let Some(v) = root.get("prior_se") {
        match v.as_object() {
            Some(o) => {
                for (k, x) in o {
                    match x.as_f64() {
                        Some(se) if se.is_finite() && se > 0.0 => prior_se.push((k.clone(), se)),
                        _ => top.err(
                            &format!("prior_se.{k}"),
                            Some(x),
                            "not a positive number",
                            "give the se (in the parameter's unit) that replaces the prior's",
                        ),
                    }
                }
            }
            None => top.err(
                "prior_se",
                Some(v),
                "not an object",
                "give {\"mmg.rudder.neutral_deg\": 1.5, ...}: the se that replace the prior's",
            ),
        }
    }
    let output_error = match root.get("refine") {
        None => false,
        Some(v) if v.as_str() == Some("output-error") => true,
        Some(v) if v.as_str() == Some("equation-error") => false,
        Some(v) => {
            top.err(
                "refine",
                Some(v),
                "neither `output-error` nor `equation-error`",
                "give \"output-error\" to refine the update by the misfit of the simulated records, or leave it out",
            );
            false
        }
    };
    (assume_se, prior_se, output_error)
}
