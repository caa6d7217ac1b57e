//! The validation's summary: one row per record and model, as text, Markdown, CSV and
//! JSON (`summary.json`), with the measured value beside each predicted one.

use super::validate::{maneuver_text, RecordValidation, Score, Validation};
use crate::simulate::output::Measures;
use crate::simulate::Maneuver;
use serde_json::{json, Value};

/// A measure of the summary: its key, its header and its decimals.
struct Column {
    key: &'static str,
    header: &'static str,
    decimals: usize,
}

const ZIGZAG: &[Column] = &[
    Column {
        key: "overshoot1_deg",
        header: "1st overshoot [deg]",
        decimals: 2,
    },
    Column {
        key: "overshoot1_time_s",
        header: "t 1st overshoot [s]",
        decimals: 1,
    },
    Column {
        key: "overshoot2_deg",
        header: "2nd overshoot [deg]",
        decimals: 2,
    },
    Column {
        key: "overshoot2_time_s",
        header: "t 2nd overshoot [s]",
        decimals: 1,
    },
];

const TURN: &[Column] = &[
    Column {
        key: "advance_m",
        header: "advance [m]",
        decimals: 1,
    },
    Column {
        key: "transfer_m",
        header: "transfer [m]",
        decimals: 1,
    },
    Column {
        key: "tactical_diameter_m",
        header: "tactical diameter [m]",
        decimals: 1,
    },
    Column {
        key: "turning_diameter_m",
        header: "steady diameter [m]",
        decimals: 1,
    },
    Column {
        key: "speed_ratio",
        header: "U/U0 steady",
        decimals: 3,
    },
];

const ERRORS: &[Column] = &[
    Column {
        key: "rms_psi_deg",
        header: "RMS ψ error [deg]",
        decimals: 2,
    },
    Column {
        key: "rms_r_deg_s",
        header: "RMS r error [deg/s]",
        decimals: 3,
    },
    Column {
        key: "position_error_l",
        header: "end position error [L]",
        decimals: 2,
    },
];

fn measure(m: &Measures, os: &[(f64, f64)], key: &str) -> Option<f64> {
    match key {
        "overshoot1_deg" => os.first().map(|o| o.0),
        "overshoot1_time_s" => os.first().map(|o| o.1),
        "overshoot2_deg" => os.get(1).map(|o| o.0),
        "overshoot2_time_s" => os.get(1).map(|o| o.1),
        "advance_m" => m.turning()?.advance_m,
        "transfer_m" => m.turning()?.transfer_m,
        "tactical_diameter_m" => m.turning()?.tactical_diameter_m,
        "turning_diameter_m" => m.turning().map(|t| t.turning_diameter_m),
        "speed_ratio" => m.turning().map(|t| t.speed_ratio),
        _ => None,
    }
    .filter(|x| x.is_finite())
}

fn error(s: &Score, key: &str) -> f64 {
    match key {
        "rms_psi_deg" => s.rms_psi_deg,
        "rms_r_deg_s" => s.rms_r_deg_s,
        _ => s.position_error_l,
    }
}

fn columns(m: &Maneuver) -> &'static [Column] {
    match m {
        Maneuver::ZigZag(_) => ZIGZAG,
        _ => TURN,
    }
}

fn cell(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "–".into(), |v| crate::core::text::fixed(v, decimals))
}

impl Validation {
    /// `summary.json`: per record its maneuver and measured measures, per model its
    /// predicted measures and errors.
    pub fn to_json(&self) -> Value {
        let records: Vec<Value> = self.records.iter().map(record_json).collect();
        json!({
            "format": "pmm-validation/1",
            "lpp_m": self.lpp,
            "models": self.models,
            "records": records,
            "warnings": self.warnings,
        })
    }

    /// One line per record and model: the measured and the predicted measures and the
    /// errors, columns separated by two spaces or more (for a terminal).
    pub fn table_rows(&self) -> (Vec<String>, Vec<Vec<String>>) {
        let mut header = vec!["record".to_string(), "maneuver".into(), "model".into()];
        let all: Vec<&Column> = ZIGZAG.iter().chain(TURN).collect();
        for c in &all {
            header.push(format!("{} measured", c.header));
            header.push(format!("{} predicted", c.header));
        }
        header.extend(ERRORS.iter().map(|c| c.header.to_string()));
        header.push("valid".into());
        let mut rows = Vec::new();
        for r in &self.records {
            for s in &r.scores {
                let mut row = vec![r.id.clone(), maneuver_text(&r.maneuver), s.model.clone()];
                let own = columns(&r.maneuver);
                for c in &all {
                    let shown = own.iter().any(|o| o.key == c.key);
                    let (m, p) = if shown {
                        (
                            measure(&r.measured_measures, &r.measured_overshoots, c.key),
                            measure(&s.measures, &s.overshoots, c.key),
                        )
                    } else {
                        (None, None)
                    };
                    row.push(cell(m, c.decimals));
                    row.push(cell(p, c.decimals));
                }
                for c in ERRORS {
                    row.push(cell(Some(error(s, c.key)), c.decimals));
                }
                row.push(if s.valid { "yes" } else { "no" }.into());
                rows.push(row);
            }
        }
        (header, rows)
    }

    /// The summary for a terminal: per record and model the first and second
    /// overshoots (zig-zags) or the tactical diameter (turns), measured / predicted,
    /// and the errors; aligned columns.
    pub fn lines(&self) -> Vec<String> {
        let mut rows = vec![vec![
            "record".to_string(),
            "maneuver".into(),
            "model".into(),
            "1st overshoot [deg]".into(),
            "2nd overshoot [deg]".into(),
            "tactical diameter [m]".into(),
            "RMS ψ [deg]".into(),
            "RMS r [deg/s]".into(),
            "end error [L]".into(),
            "valid".into(),
        ]];
        for r in &self.records {
            for s in &r.scores {
                let pair = |key: &str, d: usize| -> String {
                    let m = measure(&r.measured_measures, &r.measured_overshoots, key);
                    let p = measure(&s.measures, &s.overshoots, key);
                    if m.is_none() && p.is_none() {
                        return String::new();
                    }
                    format!("{} / {}", cell(m, d), cell(p, d))
                };
                rows.push(vec![
                    r.id.clone(),
                    maneuver_text(&r.maneuver),
                    s.model.clone(),
                    pair("overshoot1_deg", 2),
                    pair("overshoot2_deg", 2),
                    pair("tactical_diameter_m", 1),
                    cell(Some(s.rms_psi_deg), 2),
                    cell(Some(s.rms_r_deg_s), 3),
                    cell(Some(s.position_error_l), 2),
                    if s.valid { "yes" } else { "no" }.into(),
                ]);
            }
        }
        // Columns empty below the header are left out.
        let keep: Vec<usize> = (0..rows[0].len())
            .filter(|&c| rows[1..].iter().any(|r| !r[c].is_empty()))
            .collect();
        let widths: Vec<usize> = keep
            .iter()
            .map(|&c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
            .collect();
        let mut out: Vec<String> = rows
            .iter()
            .map(|r| {
                keep.iter()
                    .zip(&widths)
                    .map(|(&c, &w)| format!("{:<w$}", r[c]))
                    .collect::<Vec<_>>()
                    .join("  ")
                    .trim_end()
                    .to_string()
            })
            .collect();
        out.insert(1, "(measured / predicted)".into());
        out
    }

    /// `summary.csv`: [`Self::table_rows`] with machine-readable headers.
    pub fn to_csv(&self) -> String {
        let mut keys = vec!["record".to_string(), "maneuver".into(), "model".into()];
        for c in ZIGZAG.iter().chain(TURN) {
            keys.push(format!("{}_measured", c.key));
            keys.push(format!("{}_predicted", c.key));
        }
        keys.extend(ERRORS.iter().map(|c| c.key.to_string()));
        keys.push("valid".into());
        let (_, rows) = self.table_rows();
        let mut out = keys.join(",") + "\n";
        for row in rows {
            let cells: Vec<String> = row
                .iter()
                .map(|c| {
                    if c == "–" {
                        String::new()
                    } else {
                        csv_cell(c)
                    }
                })
                .collect();
            out += &(cells.join(",") + "\n");
        }
        out
    }

    /// `summary.md`: per maneuver kind a Markdown table of the measures it has.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        for (kind, cols, zigzag) in [("Zig-zags", ZIGZAG, true), ("Turns", TURN, false)] {
            let recs: Vec<&RecordValidation> = self
                .records
                .iter()
                .filter(|r| matches!(r.maneuver, Maneuver::ZigZag(_)) == zigzag)
                .collect();
            if recs.is_empty() {
                continue;
            }
            out += &format!("### {kind}\n\nmeasured / predicted\n\n| record | maneuver | model |");
            for c in cols.iter().chain(ERRORS) {
                out += &format!(" {} |", c.header);
            }
            out += "\n|---|---|---|";
            out += &"---:|".repeat(cols.len() + ERRORS.len());
            out += "\n";
            for r in recs {
                for s in &r.scores {
                    out += &format!(
                        "| {} | {} | {}{} |",
                        r.id,
                        maneuver_text(&r.maneuver),
                        s.model,
                        if s.valid { "" } else { " (not valid)" }
                    );
                    for c in cols {
                        let m = measure(&r.measured_measures, &r.measured_overshoots, c.key);
                        let p = measure(&s.measures, &s.overshoots, c.key);
                        out += &format!(" {} / {} |", cell(m, c.decimals), cell(p, c.decimals));
                    }
                    for c in ERRORS {
                        out += &format!(" {} |", cell(Some(error(s, c.key)), c.decimals));
                    }
                    out += "\n";
                }
            }
            out += "\n";
        }
        out += &self.means_markdown();
        out
    }

    /// Per model, the mean errors over all records, and of the first and second
    /// overshoots the mean absolute error (Markdown).
    fn means_markdown(&self) -> String {
        let mut out = String::from("### Over all records\n\n| model | mean |1st overshoot error| [deg] | mean |2nd overshoot error| [deg] |");
        for c in ERRORS {
            out += &format!(" mean {} |", c.header);
        }
        out += "\n|---|---:|---:|";
        out += &"---:|".repeat(ERRORS.len());
        out += "\n";
        for (k, m) in self.models.iter().enumerate() {
            let os = |key: &str| -> Option<f64> {
                let e: Vec<f64> = self
                    .records
                    .iter()
                    .filter_map(|r| {
                        let a = measure(&r.measured_measures, &r.measured_overshoots, key)?;
                        let s = &r.scores[k];
                        let b = measure(&s.measures, &s.overshoots, key)?;
                        Some((a - b).abs())
                    })
                    .collect();
                (!e.is_empty()).then(|| e.iter().sum::<f64>() / e.len() as f64)
            };
            out += &format!(
                "| {m} | {} | {} |",
                cell(os("overshoot1_deg"), 2),
                cell(os("overshoot2_deg"), 2)
            );
            for c in ERRORS {
                let n = self.records.len().max(1) as f64;
                let mean = self
                    .records
                    .iter()
                    .map(|r| error(&r.scores[k], c.key))
                    .sum::<f64>()
                    / n;
                out += &format!(" {} |", cell(Some(mean), c.decimals));
            }
            out += "\n";
        }
        out
    }
}

fn csv_cell(c: &str) -> String {
    if c.contains([',', '"', '\n']) {
        format!("\"{}\"", c.replace('"', "\"\""))
    } else {
        c.to_string()
    }
}

fn measures_json(m: &Measures, times: &[(f64, f64)], cols: &[Column]) -> Value {
    let mut o = serde_json::Map::new();
    for c in cols {
        // A measure the run cannot form is left out (never null).
        if let Some(x) = measure(m, times, c.key) {
            o.insert(c.key.into(), json!(x));
        }
    }
    Value::Object(o)
}

fn record_json(r: &RecordValidation) -> Value {
    let cols = columns(&r.maneuver);
    let models: Vec<Value> = r
        .scores
        .iter()
        .map(|s| {
            let mut o = serde_json::Map::new();
            o.insert("model".into(), json!(s.model));
            o.insert("valid".into(), json!(s.valid));
            o.insert(
                "predicted".into(),
                measures_json(&s.measures, &s.overshoots, cols),
            );
            for c in ERRORS {
                o.insert(c.key.into(), json!(error(s, c.key)));
            }
            Value::Object(o)
        })
        .collect();
    json!({
        "id": r.id,
        "use": match r.use_ { crate::ingest::free::FreeUse::Train => "train", crate::ingest::free::FreeUse::Validate => "validate" },
        "maneuver": maneuver_text(&r.maneuver),
        "scale": r.scale,
        "duration_s": r.measured.states.last().map_or(0.0, |s| s.t),
        "measured": measures_json(&r.measured_measures, &r.measured_overshoots, cols),
        "models": models,
    })
}
