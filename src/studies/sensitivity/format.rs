//! The cells the ranking tables share.

/// A value to `digits` decimals, or empty.
pub(super) fn cell(x: Option<f64>, digits: usize) -> String {
    x.map_or(String::new(), |v| crate::core::text::fixed(v, digits))
}

/// A perturbation p as people write it: `+10 %`.
pub(super) fn percent(p: f64) -> String {
    let s = crate::core::text::num(p * 100.0);
    if p >= 0.0 {
        format!("+{s}%")
    } else {
        format!("{s}%")
    }
}

/// One row of a ranking as a front end reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry<'a> {
    /// Derivative or MMG parameter.
    pub name: &'a str,
    /// Its relative perturbation p.
    pub perturbation: f64,
    /// Its error \[%\] (None: the run failed and is not ranked).
    pub error: Option<f64>,
    /// Error above the threshold.
    pub significant: bool,
    /// Why the run failed.
    pub failure: Option<&'a str>,
}

/// What a front end shows of either ranking (Mucha's, or by one measure): its tables,
/// and from its rows the failed and the significant runs.
pub trait Ranked: serde::Serialize {
    /// The terminal's table.
    fn to_table(&self) -> String;
    /// `sensitivity.csv`.
    fn to_csv(&self) -> String;
    /// The Markdown table.
    fn to_markdown(&self) -> String;
    /// The rows, in rank order.
    fn entries(&self) -> Vec<Entry<'_>>;

    /// The perturbed runs that failed, each with why: `Yv +10%: diverged: …`.
    fn failed(&self) -> Vec<String> {
        self.entries()
            .iter()
            .filter(|r| r.error.is_none())
            .map(|r| {
                format!(
                    "{} {}: {}",
                    r.name,
                    percent(r.perturbation),
                    r.failure.unwrap_or_default()
                )
            })
            .collect()
    }

    /// The names marked significant (in any pass), each once, in rank order.
    fn significant(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in self.entries().iter().filter(|r| r.significant) {
            if !out.iter().any(|n| n == r.name) {
                out.push(r.name.to_string());
            }
        }
        out
    }
}
