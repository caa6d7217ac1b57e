//! Tables for people: derivatives laid out as thesis Tab. 6.2 (rows of monomials,
//! X | Y | N columns, nondimensional × 1e5), as aligned text, CSV or Markdown.

use std::fmt::Write as _;

use crate::core::terms::{table_6_2_monomials, Force, Term};
use crate::identify::{GroupResult, Identified, Reconstruction};

/// Output formats of `pmm identify`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableFormat {
    /// Aligned text.
    Table,
    /// Comma separated.
    Csv,
    /// GitHub Markdown.
    Markdown,
    /// A LaTeX table (booktabs, names typeset), for a document with
    /// [`crate::present::latex::preamble`].
    Latex,
}

/// Rows of the table: each a monomial with the X, Y, N derivatives (None where absent).
/// Tab. 6.2's 22 rows first, then any other monomial of the set.
pub fn rows(g: &GroupResult) -> Vec<[Option<&Identified>; 3]> {
    let find = |t: &Term| g.derivatives.iter().find(|d| d.term == *t);
    let mut rows = Vec::new();
    let mut used: Vec<Term> = Vec::new();
    for x in table_6_2_monomials() {
        let row = [
            find(&x),
            find(&x.with_force(Force::Y)),
            find(&x.with_force(Force::N)),
        ];
        if row.iter().any(Option::is_some) {
            rows.push(row);
        }
        used.push(x);
    }
    for d in &g.derivatives {
        let x = d.term.with_force(Force::X);
        if !used.contains(&x) {
            rows.push([
                find(&x),
                find(&x.with_force(Force::Y)),
                find(&x.with_force(Force::N)),
            ]);
            used.push(x);
        }
    }
    rows
}

fn cell(d: Option<&Identified>, with_se: bool) -> (String, String) {
    match d {
        None => (String::new(), String::new()),
        Some(d) => {
            let v = format!("{:.3}", d.nd * 1e5);
            let v = if with_se {
                format!("{v} ± {:.3}", d.se * 1e5)
            } else {
                v
            };
            (d.term.name(), v)
        }
    }
}

/// The cells of one group's table: per row the (name, value) of X, Y, N, values × 1e5
/// with "± se" when the group has standard errors (the bool).
pub fn cells(g: &GroupResult) -> (bool, Vec<[(String, String); 3]>) {
    let with_se = g.derivatives.iter().any(|d| d.se * 1e5 >= 0.0005);
    let rows = rows(g)
        .iter()
        .map(|r| {
            [
                cell(r[0], with_se),
                cell(r[1], with_se),
                cell(r[2], with_se),
            ]
        })
        .collect();
    (with_se, rows)
}

/// The plain-text table: title, units, the T0 run, and the derivatives in three
/// aligned columns (X, Y, N).
fn plain(
    out: &mut String,
    g: &GroupResult,
    title: &str,
    rows: &[[Option<&Identified>; 3]],
    with_se: bool,
) {
    let _ = writeln!(out, "{title}");
    let _ = writeln!(
        out,
        "nondimensional derivatives × 1e5 (prime system, U = {} m/s){}",
        crate::core::text::num(g.speed),
        if with_se {
            ", ± one standard error"
        } else {
            ""
        }
    );
    if !g.t0_source.is_empty() {
        let _ = writeln!(out, "T0 (X0, Y0, N0) shown from run `{}`", g.t0_source);
    }
    let cells: Vec<Vec<(String, String)>> = rows
        .iter()
        .map(|r| r.iter().map(|d| cell(*d, with_se)).collect())
        .collect();
    let wn = cells
        .iter()
        .flatten()
        .map(|c| c.0.chars().count())
        .max()
        .unwrap_or(0);
    let wv = cells
        .iter()
        .flatten()
        .map(|c| c.1.chars().count())
        .max()
        .unwrap_or(0);
    for r in &cells {
        let line: Vec<String> = r
            .iter()
            .map(|(n, v)| format!("{n:<wn$} {v:>wv$}"))
            .collect();
        let _ = writeln!(out, "  {}", line.join("   |   ").trim_end());
    }
}

/// Renders one group's table.
pub fn render(g: &GroupResult, title: &str, format: TableFormat) -> String {
    let rows = rows(g);
    let with_se = g.derivatives.iter().any(|d| d.se * 1e5 >= 0.0005);
    let mut out = String::new();
    match format {
        TableFormat::Table => plain(&mut out, g, title, &rows, with_se),
        TableFormat::Csv => {
            let _ = writeln!(
                out,
                "X,X_x1e5,X_se_x1e5,Y,Y_x1e5,Y_se_x1e5,N,N_x1e5,N_se_x1e5"
            );
            for r in &rows {
                let parts: Vec<String> = r
                    .iter()
                    .map(|d| match d {
                        Some(d) => format!("{},{:.6},{:.6}", d.term.name(), d.nd * 1e5, d.se * 1e5),
                        None => ",,".into(),
                    })
                    .collect();
                let _ = writeln!(out, "{}", parts.join(","));
            }
        }
        TableFormat::Latex => {
            let (_, cells) = cells(g);
            let table = crate::present::report::Table {
                caption: format!(
                    "{title}: nondimensional derivatives × 10⁵ (prime system, U = {} m/s){}; T0 from run {}",
                    crate::core::text::num(g.speed),
                    if with_se { ", ± one standard error" } else { "" },
                    g.t0_source
                ),
                header: ["X", "× 10⁵", "Y", "× 10⁵", "N", "× 10⁵"]
                    .map(String::from)
                    .to_vec(),
                rows: cells
                    .into_iter()
                    .map(|r| r.into_iter().flat_map(|(n, v)| [n, v]).collect())
                    .collect(),
            };
            out.push_str(&table.to_latex());
        }
        TableFormat::Markdown => {
            let _ = writeln!(
                out,
                "**{title}** — nondimensional × 10⁵, U = {} m/s; T0 from run `{}`\n",
                crate::core::text::num(g.speed),
                g.t0_source
            );
            let _ = writeln!(out, "| X | × 10⁵ | Y | × 10⁵ | N | × 10⁵ |");
            let _ = writeln!(out, "|---|---:|---|---:|---|---:|");
            for r in &rows {
                let parts: Vec<String> = r
                    .iter()
                    .map(|d| {
                        let (n, v) = cell(*d, with_se);
                        format!("{} | {v}", if n.is_empty() { n } else { format!("`{n}`") })
                    })
                    .collect();
                let _ = writeln!(out, "| {} |", parts.join(" | "));
            }
        }
    }
    out
}

/// The reconstruction check (Fig. 6.17) of the runs of one group: RMS of record − model
/// in % of the record's range, per channel.
pub fn render_reconstruction(all: &[Reconstruction], g: &GroupResult) -> String {
    let mut out = String::new();
    let runs: Vec<&Reconstruction> = all.iter().filter(|r| g.runs.contains(&r.run)).collect();
    if runs.is_empty() {
        return out;
    }
    let w = runs
        .iter()
        .map(|r| r.run.chars().count())
        .max()
        .unwrap_or(0);
    let _ = writeln!(out, "reconstruction: RMS(record − identified model) over the analysed window, % of the record's range");
    let _ = writeln!(out, "  {:<w$}  {:>8} {:>8} {:>8}", "run", "X", "Y", "N");
    for r in runs {
        let _ = writeln!(
            out,
            "  {:<w$}  {:>8.3} {:>8.3} {:>8.3}",
            r.run,
            100.0 * r.nrms[0],
            100.0 * r.nrms[1],
            100.0 * r.nrms[2]
        );
    }
    out
}

/// The multiple-run method's inputs: each run's single-run value beside the combined
/// (MRM) value and the spread, for the terms of multiple-run groups (nondimensional × 1e5).
pub fn render_mrm(g: &GroupResult) -> String {
    let mut out = String::new();
    if g.srm_by_run.is_empty() {
        return out;
    }
    let names: Vec<&String> = {
        let mut v: Vec<&String> = Vec::new();
        for s in &g.srm_by_run {
            for (n, _) in &s.values {
                if !v.contains(&n) {
                    v.push(n);
                }
            }
        }
        v
    };
    let _ = writeln!(
        out,
        "multiple-run method: single-run values of each run, × 1e5"
    );
    let mut header = format!("  {:<10} {:>12}", "term", "MRM");
    for s in &g.srm_by_run {
        header.push_str(&format!(
            " {:>14}",
            format!("{} {:.3}", "SRM @", s.amplitude)
        ));
    }
    header.push_str(&format!(" {:>10}", "spread"));
    let _ = writeln!(out, "{header}");
    for n in names {
        let Some(d) = g.derivatives.iter().find(|d| d.term.name() == *n) else {
            continue;
        };
        let mut line = format!("  {:<10} {:>12.3}", n, d.nd * 1e5);
        for s in &g.srm_by_run {
            match s.values.iter().find(|(m, _)| m == n) {
                Some((_, v)) => line.push_str(&format!(" {:>14.3}", v * 1e5)),
                None => line.push_str(&format!(" {:>14}", "")),
            }
        }
        line.push_str(&format!(" {:>10.3}", d.spread.unwrap_or(0.0) * 1e5));
        let _ = writeln!(out, "{line}");
    }
    out
}

/// An MMG identification: every parameter with its standard error and origin, the
/// rates, each step's residual and the notes.
pub fn render_mmg(m: &crate::identify::mmg::MmgFit) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "MMG model of configuration `{}` (Yasukawa & Yoshimura 2015; hull in the MMG prime system, L·d)",
        m.config
    );
    let _ = writeln!(s, "{:<38} {:>12} {:>10}  from", "parameter", "value", "se");
    for v in &m.values {
        let _ = writeln!(
            s,
            "{:<38} {:>12} {:>10}  {}",
            v.name,
            crate::core::text::num_sig(v.value, 5),
            v.se.map_or("–".to_string(), |e| crate::core::text::num_sig(e, 2)),
            v.from
        );
    }
    for (what, r) in &m.residual_rms {
        let _ = writeln!(
            s,
            "residual RMS, {what}: {}",
            crate::core::text::num_sig(*r, 3)
        );
    }
    for n in &m.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}
