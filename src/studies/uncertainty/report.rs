//! What a study writes: `uncertainty.json`, `samples.csv`, `variance.csv`, and the
//! lines printed for people.

use crate::core::text::num_sig;
use crate::studies::uncertainty::types::Study;
use crate::studies::uncertainty::types::BAND_VARIABLES;
use serde_json::{json, Map, Value};

/// The measure a ranking is shown for first: the tactical diameter of a turn, the first
/// overshoot of a zig-zag, else the first key.
pub fn headline(keys: &[String]) -> Option<&str> {
    [
        "tactical_diameter_m",
        "overshoot1_deg",
        "turning_diameter_m",
    ]
    .into_iter()
    .find(|k| keys.iter().any(|x| x == k))
    .or(keys.first().map(|s| s.as_str()))
}

impl Study {
    /// Count of samples with a status.
    pub fn count(&self, status: crate::studies::uncertainty::types::SampleStatus) -> usize {
        self.samples.iter().filter(|s| s.status == status).count()
    }

    /// `uncertainty.json`.
    pub fn to_json(&self) -> Value {
        use crate::studies::uncertainty::types::SampleStatus as S;
        let n = self.samples.len() as f64;
        let mut measures = Map::new();
        for (k, s) in &self.stats {
            measures.insert(k.clone(), serde_json::to_value(s).unwrap_or_default());
        }
        let mut variance = Map::new();
        for (k, rows) in &self.variance {
            variance.insert(k.clone(), serde_json::to_value(rows).unwrap_or_default());
        }
        let used = self.count(S::Used) + self.count(S::OutsideKept);
        json!({
            "model": self.distribution.model.name,
            "maneuver": self.nominal_measures.metrics.get("description").cloned().unwrap_or_default(),
            "method": self.method,
            "samples": self.samples.len(),
            "seed": self.options.seed,
            "sampled_derivatives": self.distribution.names,
            "distribution_notes": self.distribution.notes,
            "counts": {
                "used": used,
                "diverged": self.count(S::Diverged),
                "outside_excluded": self.count(S::Outside),
                "outside_kept": self.count(S::OutsideKept),
                "failed": self.count(S::Failed),
            },
            "share_diverged": self.count(S::Diverged) as f64 / n,
            "share_outside": (self.count(S::Outside) + self.count(S::OutsideKept)) as f64 / n,
            "measures": measures,
            "variance": variance,
            "band": {
                "variables": BAND_VARIABLES,
                "t_s": self.band.t,
                "p2.5": self.band.lower,
                "p50": self.band.median,
                "p97.5": self.band.upper,
            },
            "warnings": self.warnings,
        })
    }

    /// `samples.csv`: `sample, status`, then every measure (empty where a run does not
    /// reach it or was excluded), then the sampled derivatives' values.
    pub fn samples_csv(&self) -> String {
        let mut s = String::from("sample,status");
        for k in &self.keys {
            s.push(',');
            s.push_str(k);
        }
        for n in &self.distribution.names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for x in &self.samples {
            s.push_str(&format!("{},{}", x.index, x.status.word()));
            for v in &x.measures {
                s.push(',');
                if let Some(v) = v {
                    s.push_str(&v.to_string());
                }
            }
            if x.values.is_empty() {
                s.push_str(&",".repeat(self.distribution.names.len()));
            }
            for v in &x.values {
                s.push(',');
                s.push_str(&v.to_string());
            }
            s.push('\n');
        }
        s
    }

    /// `variance.csv`: `measure, name, sensitivity, share, alone`, largest share first
    /// within each measure.
    pub fn variance_csv(&self) -> String {
        let mut s = String::from("measure,name,sensitivity,share,alone\n");
        for (k, rows) in &self.variance {
            for r in rows {
                s.push_str(&format!(
                    "{k},{},{},{},{}\n",
                    r.name, r.sensitivity, r.share, r.alone
                ));
            }
        }
        s
    }

    /// Lines for people: the counts, warnings, each measure's band, the headline
    /// measure's largest variance shares.
    pub fn lines(&self, top: usize) -> Vec<String> {
        use crate::studies::uncertainty::types::SampleStatus as S;
        let mut out = vec![format!(
            "{} samples of {} derivatives (seed {}): {} used, {} diverged, {} outside the tested motion ({} excluded), {} failed",
            self.samples.len(),
            self.distribution.names.len(),
            self.options.seed,
            self.count(S::Used) + self.count(S::OutsideKept),
            self.count(S::Diverged),
            self.count(S::Outside) + self.count(S::OutsideKept),
            self.count(S::Outside),
            self.count(S::Failed)
        )];
        out.extend(self.distribution.notes.iter().map(|n| format!("note: {n}")));
        out.extend(self.warnings.iter().map(|w| format!("warning: {w}")));
        for (k, s) in &self.stats {
            let lin = s
                .linear_std
                .map(|l| format!(", first-order std {}", num_sig(l, 3)))
                .unwrap_or_default();
            out.push(format!(
                "{k}: nominal {}, mean {}, std {}, 95 % band {} to {} (median {}; {} samples{}{lin})",
                num_sig(s.nominal, 5),
                num_sig(s.mean, 5),
                num_sig(s.std, 3),
                num_sig(s.p2_5, 5),
                num_sig(s.p97_5, 5),
                num_sig(s.p50, 5),
                s.count,
                if s.missing > 0 {
                    format!(", {} do not reach it", s.missing)
                } else {
                    String::new()
                }
            ));
        }
        if let Some(h) = headline(&self.keys) {
            if let Some((_, rows)) = self.variance.iter().find(|(k, _)| k == h) {
                out.push(format!(
                    "which uncertainty matters for {h} (first-order share of its variance):"
                ));
                for r in rows.iter().take(top) {
                    out.push(format!(
                        "  {:<10} {:>6} %  (alone {} %)",
                        r.name,
                        crate::core::text::fixed(100.0 * r.share, 1),
                        crate::core::text::fixed(100.0 * r.alone, 1)
                    ));
                }
            }
        }
        out
    }
}
