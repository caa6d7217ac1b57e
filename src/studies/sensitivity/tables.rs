//! The ranking as tables: `sensitivity.csv`, the Markdown of Tab. 6.7's layout and the
//! terminal's table.

use super::format::{cell, percent, Entry, Ranked};
use super::ranking::{RankRow, Ranking};

impl Ranking {
    /// `sensitivity.csv`: the columns of `shared/reference/osv-turning-sensitivity.csv`
    /// with `name` for `case`, then `significant`, `perturbation` and `rank`.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("name,advance_over_lpp,tactical_diameter_over_lpp,turning_diameter_over_lpp,drift_deg,weighted_advance,weighted_tactical,weighted_turning,error_percent,significant,perturbation,rank\n");
        for (k, r) in self.rows.iter().enumerate() {
            let p = r.parameters;
            let d = r.deviation;
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{}\n",
                r.name,
                cell(p.map(|p| p.advance_l), 6),
                cell(p.map(|p| p.tactical_l), 6),
                cell(p.map(|p| p.turning_l), 6),
                cell(p.map(|p| p.drift_deg), 4),
                cell(d.map(|d| d.advance), 4),
                cell(d.map(|d| d.tactical), 4),
                cell(d.map(|d| d.turning), 4),
                cell(d.map(|d| d.error), 4),
                r.significant,
                r.perturbation,
                if r.deviation.is_some() {
                    (k + 1).to_string()
                } else {
                    String::new()
                }
            ));
        }
        s
    }

    /// What the ranking perturbs, for people: `derivative`, `MMG parameter`, or
    /// `derivative or MMG parameter` for a model with both.
    pub fn subject(&self) -> &'static str {
        let mmg = self
            .rows
            .iter()
            .filter(|r| r.name.starts_with("mmg."))
            .count();
        match mmg {
            0 => "derivative",
            n if n == self.rows.len() => "MMG parameter",
            _ => "derivative or MMG parameter",
        }
    }

    /// A Markdown table in the layout of Tab. 6.7, with the original row first.
    pub fn to_markdown(&self) -> String {
        let w = &self.weights;
        let o = &self.original;
        let mut s = format!(
            "| {} | p | Advance/L | w={} | Tactical D/L | w={} | Turning D/L | w={} | Error [%] | β [°] | significant |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|\n| original | | {:.3} | | {:.3} | | {:.3} | | | {:.3} | |\n",
            self.subject(), w.advance, w.tactical, w.turning, o.advance_l, o.tactical_l, o.turning_l, o.drift_deg
        );
        for r in &self.rows {
            s.push_str(&format!("| {} |\n", Self::cells(r, 3).join(" | ")));
        }
        s
    }

    /// The cells of a row: derivative, p, then advance, its weighted deviation,
    /// tactical, its deviation, turning, its deviation (parameters to `digits`), error
    /// (or why the turn failed), β, significant.
    fn cells(r: &RankRow, digits: usize) -> [String; 11] {
        let p = r.parameters;
        let d = r.deviation;
        [
            r.name.clone(),
            percent(r.perturbation),
            cell(p.map(|p| p.advance_l), digits),
            cell(d.map(|d| d.advance), 3),
            cell(p.map(|p| p.tactical_l), digits),
            cell(d.map(|d| d.tactical), 3),
            cell(p.map(|p| p.turning_l), digits),
            cell(d.map(|d| d.turning), 3),
            d.map_or_else(
                || format!("perturbed model {}", r.failure.clone().unwrap_or_default()),
                |d| crate::core::text::fixed(d.error, 3),
            ),
            cell(p.map(|p| p.drift_deg), 3),
            if r.significant { "yes" } else { "" }.into(),
        ]
    }

    /// A plain-text table for the terminal.
    pub fn to_table(&self) -> String {
        let o = &self.original;
        let mut s = format!(
            "original: advance/L {:.3}, tactical D/L {:.3}, turning D/L {:.3}, β {:.3}°\nerror = {}·Δadvance + {}·Δtactical + {}·Δturning (% of original); significant above {} %\n\n",
            o.advance_l, o.tactical_l, o.turning_l, o.drift_deg,
            self.weights.advance, self.weights.tactical, self.weights.turning, self.threshold
        );
        let head = [
            self.subject(),
            "p",
            "adv/L",
            "w·Δ",
            "tac/L",
            "w·Δ",
            "turn/L",
            "w·Δ",
            "error %",
            "β °",
            "significant",
        ];
        let widths = [10, 6, 9, 7, 9, 7, 9, 7, 9, 8, 0];
        // The names' column as wide as the longest (MMG parameters: `mmg.rudder.kappa`).
        let first = self
            .rows
            .iter()
            .map(|r| r.name.chars().count())
            .max()
            .unwrap_or(0)
            .max(self.subject().chars().count());
        let line = |rank: &str, cells: &[String]| {
            let mut l = format!("{rank:<4} {:<first$}", cells[0]);
            for (c, w) in cells.iter().zip(widths).skip(1) {
                l.push_str(&format!(" {c:>w$}"));
            }
            l.trim_end().to_string() + "\n"
        };
        s.push_str(&line("rank", &head.map(String::from)));
        for (k, r) in self.rows.iter().enumerate() {
            let rank = if r.deviation.is_some() {
                (k + 1).to_string()
            } else {
                "–".into()
            };
            s.push_str(&line(&rank, &Self::cells(r, 4)));
        }
        s
    }
}

impl Ranked for Ranking {
    fn to_table(&self) -> String {
        Ranking::to_table(self)
    }

    fn to_csv(&self) -> String {
        Ranking::to_csv(self)
    }

    fn to_markdown(&self) -> String {
        Ranking::to_markdown(self)
    }

    fn entries(&self) -> Vec<Entry<'_>> {
        self.rows
            .iter()
            .map(|r| Entry {
                name: &r.name,
                perturbation: r.perturbation,
                error: r.deviation.map(|d| d.error),
                significant: r.significant,
                failure: r.failure.as_deref(),
            })
            .collect()
    }
}
