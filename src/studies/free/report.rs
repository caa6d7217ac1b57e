//! An update for people and files: the parameter table (prior ± se, posterior ± se,
//! the shift in prior σ, how much the records informed it), the leave-one-record-out
//! predictions, `<name>.diagnostics.json` and the smoothed states as CSV.

use super::update::Update;
use crate::core::text::{fixed, num_sig};
use serde_json::{json, Value};

fn pm(v: f64, se: f64) -> String {
    format!("{} ± {}", num_sig(v, 4), num_sig(se, 2))
}

impl Update {
    /// The table and the findings, one line each, for a terminal.
    pub fn lines(&self) -> Vec<String> {
        let mut rows = vec![[
            "parameter".to_string(),
            "prior ± se".into(),
            "posterior ± se".into(),
            "shift [prior σ]".into(),
            "posterior se / prior se".into(),
        ]];
        for p in &self.parameters {
            rows.push([
                p.name.clone(),
                pm(p.prior, p.prior_se),
                if p.estimated {
                    pm(p.posterior, p.posterior_se)
                } else {
                    "held at the prior".into()
                },
                if p.estimated {
                    fixed(p.shift_sigma(), 2)
                } else {
                    String::new()
                },
                if p.estimated {
                    fixed(p.information(), 3)
                } else {
                    String::new()
                },
            ]);
        }
        let widths: Vec<usize> = (0..5)
            .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
            .collect();
        let mut out: Vec<String> = rows
            .iter()
            .map(|r| {
                (0..5)
                    .map(|c| format!("{:<w$}", r[c], w = widths[c]))
                    .collect::<Vec<_>>()
                    .join("  ")
                    .trim_end()
                    .to_string()
            })
            .collect();
        out.push(format!(
            "{} samples of {} records; effective independent samples X {}, Y {}, N {}; residual sd X′ {}, Y′ {}, N′ {}; condition number {}",
            self.samples.0,
            self.smoothed.len(),
            fixed(self.samples.1[0], 0),
            fixed(self.samples.1[1], 0),
            fixed(self.samples.1[2], 0),
            num_sig(self.residual_sd[0], 2),
            num_sig(self.residual_sd[1], 2),
            num_sig(self.residual_sd[2], 2),
            num_sig(self.condition, 3)
        ));
        for (a, b, r) in &self.correlated {
            out.push(format!("correlated: {a} and {b}, ρ = {}", fixed(*r, 3)));
        }
        if !self.left_out.is_empty() {
            out.push(
                "leave one record out (each record predicted by the model updated without it):"
                    .into(),
            );
            for l in &self.left_out {
                let os = |x: Option<f64>| x.map_or_else(|| "–".into(), |v| fixed(v, 2));
                out.push(format!(
                    "  {}: RMS ψ error {} ° with the prior, {} ° updated without it; 1st overshoot measured {}°, prior {}°, updated {}°",
                    l.id,
                    fixed(l.prior_rms_psi_deg, 2),
                    fixed(l.updated_rms_psi_deg, 2),
                    os(l.overshoot1_deg[0]),
                    os(l.overshoot1_deg[1]),
                    os(l.overshoot1_deg[2])
                ));
            }
        }
        out.extend(self.notes.iter().map(|n| format!("note: {n}")));
        out
    }

    /// `<name>.diagnostics.json`.
    pub fn diagnostics(&self) -> Value {
        let params: Vec<Value> = self
            .parameters
            .iter()
            .map(|p| {
                let mut o = json!({
                    "name": p.name,
                    "estimated": p.estimated,
                    "prior": p.prior,
                    "prior_se": p.prior_se,
                    "posterior": p.posterior,
                    "posterior_se": p.posterior_se,
                });
                if p.estimated {
                    o["shift_prior_sigma"] = json!(p.shift_sigma());
                    o["posterior_over_prior_se"] = json!(p.information());
                }
                o
            })
            .collect();
        let loo: Vec<Value> = self
            .left_out
            .iter()
            .map(|l| {
                let mut o = json!({
                    "record": l.id,
                    "prior_rms_psi_deg": l.prior_rms_psi_deg,
                    "updated_rms_psi_deg": l.updated_rms_psi_deg,
                });
                for (k, key) in ["measured", "prior", "updated"].iter().enumerate() {
                    if let Some(v) = l.overshoot1_deg[k] {
                        o[format!("overshoot1_deg_{key}")] = json!(v);
                    }
                }
                o
            })
            .collect();
        let condition = if self.condition.is_finite() {
            json!(self.condition)
        } else {
            json!("infinite")
        };
        json!({
            "method": "free-running",
            "records": self.smoothed.iter().map(|s| s.id.clone()).collect::<Vec<_>>(),
            "parameters": params,
            "samples": self.samples.0,
            "effective_samples": self.samples.1,
            "residual_sd": self.residual_sd,
            "condition_number": condition,
            "correlated": self.correlated.iter().map(|(a, b, r)| json!({"a": a, "b": b, "rho": r})).collect::<Vec<_>>(),
            "leave_one_out": loo,
            "notes": self.notes,
            "warnings": self.warnings,
        })
    }
}

/// A smoothed record as CSV: t, the state, its sd, the rates and their sd, δ (SI,
/// radians).
pub fn smoothed_csv(s: &super::smoother::Smoothed) -> String {
    let mut out = String::from(
        "t,x0,y0,psi,u,v,r,x0_sd,y0_sd,psi_sd,u_sd,v_sd,r_sd,udot,vdot,rdot,udot_sd,vdot_sd,rdot_sd,delta\n",
    );
    for k in 0..s.t.len() {
        let mut cells = vec![s.t[k]];
        cells.extend(s.state[k]);
        cells.extend(s.state_sd[k]);
        cells.extend(s.rates[k]);
        cells.extend(s.rates_sd[k]);
        cells.push(s.delta[k]);
        out += &cells
            .iter()
            .map(|v| format!("{v:e}"))
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
    }
    out
}
