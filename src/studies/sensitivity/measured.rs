//! Ranking by one measure of any maneuver: Mucha's method with the turning circle's
//! three weighted parameters replaced by one measure the maneuver reports — the
//! spiral's loop width, the pull-out's residual gap or half time, a zig-zag's first
//! overshoot.
//!
//! Each target in turn is scaled by (1 + p), the maneuver is simulated again with the
//! same steering, and the error of the target is the relative change of the measure,
//! `|m − m₀| / |m₀| · 100` \[%\]. A measure that is 0 in the reference run (the loop
//! width of a course-stable ship) has no relative change, and is refused with the
//! measures that can rank instead.

use super::error::SensitivityError;
use super::format::{cell, percent, Entry, Ranked};
use super::options::{check_rank_options, RankOptions};
use super::targets::{ranked_rows, Target};
use crate::coefficients::{merge, CoefficientFile};
use crate::core::text::num;
use crate::simulate::{output, simulate, Maneuver, RunOptions, ShipModel};
use crate::studies::uncertainty::measures_of;
use serde::Serialize;

/// A measure smaller than this (in its own unit) counts as 0 in the reference run: the
/// residuals of a stable ship are rounding, not a scale to divide by.
const ZERO: f64 = 1e-9;

/// A run's measures (key, value) and the measure the maneuver itself ranks by.
type Read = (Vec<(String, f64)>, Option<&'static str>);

/// The maneuver and its measure that a [`rank_by_measure`] study simulates.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureScenario {
    /// Any maneuver.
    pub maneuver: Maneuver,
    /// Step, duration, integrator, trim, steering gear.
    pub options: RunOptions,
    /// The measure's key as `metrics.json` writes it (`loop_width_deg`,
    /// `first.half_time_s`); None: the maneuver's own choice for the reference run
    /// ([`crate::simulate::Maneuvering::ranked_by`]).
    pub measure: Option<String>,
}

impl MeasureScenario {
    /// The measures of one model's run (key, value) and the measure the maneuver
    /// itself ranks by, or why the run has none.
    fn measures(&self, model: &CoefficientFile) -> Result<Read, String> {
        let ship = ShipModel::from_file(model).map_err(|e| format!("cannot be simulated: {e}"))?;
        let run = simulate(&ship, &self.maneuver, &self.options)
            .map_err(|e| format!("cannot be simulated: {e}"))?;
        if let Some(d) = &run.validity.diverged {
            return Err(format!(
                "diverged: {d}; a diverged run is not a measure and is never ranked"
            ));
        }
        let m = output::measure(&ship, &self.maneuver, &self.options, &run);
        let own = m
            .set
            .as_ref()
            .and_then(|s| self.maneuver.logic().ranked_by(s));
        Ok((measures_of(&m), own))
    }
}

/// One perturbed run of a measure ranking.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureRow {
    /// Derivative or MMG parameter.
    pub name: String,
    /// Its relative perturbation p (scaled by 1 + p).
    pub perturbation: f64,
    /// Its unperturbed value (nondimensional).
    pub nd: f64,
    /// The measure of the perturbed model (absent: the run failed, see `failure`).
    pub value: Option<f64>,
    /// `value − original`, in the measure's unit.
    pub change: Option<f64>,
    /// `|change| / |original| · 100` \[%\].
    pub error_percent: Option<f64>,
    /// Error above the threshold (never for a failed run, which is not ranked).
    pub significant: bool,
    /// Why the perturbed run has no measure.
    pub failure: Option<String>,
}

/// A ranking by one measure, largest error first, ties in model order; failed runs
/// last, unranked, with why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureRanking {
    /// The maneuver's word (`spiral`, `pullout`).
    pub maneuver: String,
    /// The maneuver in words.
    pub description: String,
    /// The measure's key.
    pub measure: String,
    /// Its value in the unperturbed run.
    pub original: f64,
    /// Threshold used \[%\].
    pub threshold: f64,
    /// The rows, ranked.
    pub rows: Vec<MeasureRow>,
}

/// Ranks the targets `terms` (all of the model when empty) of the sum of `files` by
/// the relative change of one measure of `scenario`'s maneuver.
/// `progress(done, total)` is called after each run.
///
/// # Errors
/// [`SensitivityError::Options`] for perturbations or a threshold out of range;
/// [`SensitivityError::Model`] when the files do not merge;
/// [`SensitivityError::Selection`] for a measure the maneuver does not report or that is
/// 0 in the reference run (with the measures that can rank);
/// [`SensitivityError::Options`] when the reference run fails.
pub fn rank_by_measure(
    files: &[CoefficientFile],
    terms: &[Target],
    scenario: &MeasureScenario,
    opts: &RankOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MeasureRanking, SensitivityError> {
    check_rank_options(opts)?;
    let model = merge(files).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let reference = scenario.measures(&model).map_err(|e| {
        SensitivityError::Options(
            format!("the reference {} {e}", scenario.maneuver.logic().word()).into(),
        )
    })?;
    let (key, original) = chosen(scenario, &reference)?;
    let row = |name: String, p: f64, nd: f64, perturbed: &CoefficientFile| {
        let value = scenario.measures(perturbed).and_then(|(m, _)| {
            m.into_iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v)
                .ok_or_else(|| format!("gives no {key} (the run ended before the maneuver did?)"))
        });
        let (value, failure) = match value {
            Ok(v) => (Some(v), None),
            Err(e) => (None, Some(e)),
        };
        let change = value.map(|v| v - original);
        let error_percent = change.map(|c| c.abs() / original.abs() * 100.0);
        MeasureRow {
            name,
            perturbation: p,
            nd,
            value,
            change,
            error_percent,
            significant: error_percent.is_some_and(|e| e > opts.threshold),
            failure,
        }
    };
    let rows = ranked_rows(
        &model,
        terms,
        (&opts.perturbations, opts.threads),
        progress,
        &row,
        |r| r.error_percent,
    );
    Ok(MeasureRanking {
        maneuver: scenario.maneuver.logic().word().to_string(),
        description: scenario.maneuver.logic().describe(),
        measure: key,
        original,
        threshold: opts.threshold,
        rows,
    })
}

/// The measure to rank by and its reference value.
fn chosen(
    scenario: &MeasureScenario,
    (named, own): &Read,
) -> Result<(String, f64), SensitivityError> {
    let word = scenario.maneuver.logic().word();
    let can_rank = || {
        named
            .iter()
            .filter(|(_, v)| v.abs() > ZERO)
            .map(|(k, _)| k.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let key = match &scenario.measure {
        Some(k) => k.clone(),
        None => match own {
                Some(k) => k.to_string(),
                None => {
                    return Err(SensitivityError::Selection(format!(
                        "the {word} has no measure of its own to rank by for this model (a course-stable spiral has no loop; its course stability is the pull-out's half time, ⟨maneuver=pullout⟩); or name a measure with ⟨measure=KEY⟩: {}",
                        can_rank()
                    ).into()))
                }
            },
    };
    let Some((_, v)) = named.iter().find(|(k, _)| *k == key) else {
        return Err(SensitivityError::Selection(
            format!(
                "the {word} reports no measure `{key}`; it reports {}",
                named
                    .iter()
                    .map(|(k, _)| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
            .into(),
        ));
    };
    if v.abs() <= ZERO {
        return Err(SensitivityError::Selection(format!(
            "`{key}` is {} in the reference {word}, so it has no relative change (a course-stable ship has no loop and no residual); rank by a measure that is not 0: {}",
            num(*v),
            can_rank()
        ).into()));
    }
    Ok((key, *v))
}

impl MeasureRanking {
    /// `sensitivity.csv`: `name, value, change, error_percent, significant,
    /// perturbation, rank`, the value and change in the measure's unit (its key's
    /// suffix).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("name,value,change,error_percent,significant,perturbation,rank\n");
        for (k, r) in self.rows.iter().enumerate() {
            let c = self.cells(r, 6);
            s.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                r.name,
                c[2],
                c[3],
                cell(r.error_percent, 4),
                r.significant,
                r.perturbation,
                if r.error_percent.is_some() {
                    (k + 1).to_string()
                } else {
                    String::new()
                }
            ));
        }
        s
    }

    /// The cells of a row: name, p, value, change (to `digits` significant digits),
    /// error \[%\] (or why the run failed), significant.
    fn cells(&self, r: &MeasureRow, digits: usize) -> [String; 6] {
        let sig =
            |x: Option<f64>| x.map_or(String::new(), |v| crate::core::text::num_sig(v, digits));
        [
            r.name.clone(),
            percent(r.perturbation),
            sig(r.value),
            sig(r.change),
            r.error_percent.map_or_else(
                || format!("perturbed model {}", r.failure.clone().unwrap_or_default()),
                |e| crate::core::text::fixed(e, 3),
            ),
            if r.significant { "yes" } else { "" }.into(),
        ]
    }

    /// The heading line: the maneuver, the measure and its reference value.
    fn heading(&self) -> String {
        format!(
            "{}; ranked by {} (original {}); error = |change| / original · 100; significant above {} %",
            self.description,
            self.measure,
            crate::core::text::num_sig(self.original, 6),
            num(self.threshold)
        )
    }

    /// A Markdown table, the heading line above it.
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "{}\n\n| name | p | {} | change | Error [%] | significant |\n|---|---:|---:|---:|---:|:---:|\n",
            self.heading(),
            self.measure
        );
        for r in &self.rows {
            s.push_str(&format!("| {} |\n", self.cells(r, 4).join(" | ")));
        }
        s
    }

    /// A plain-text table for the terminal.
    pub fn to_table(&self) -> String {
        let mut s = format!("{}\n\n", self.heading());
        let first = self
            .rows
            .iter()
            .map(|r| r.name.chars().count())
            .max()
            .unwrap_or(0)
            .max(4);
        let line = |rank: &str, cells: &[String]| {
            let mut l = format!("{rank:<4} {:<first$}", cells[0]);
            for (c, w) in cells.iter().zip([0, 6, 12, 12, 9, 0]).skip(1) {
                l.push_str(&format!(" {c:>w$}"));
            }
            l.trim_end().to_string() + "\n"
        };
        let head = ["name", "p", "value", "change", "error %", "significant"];
        s.push_str(&line("rank", &head.map(String::from)));
        for (k, r) in self.rows.iter().enumerate() {
            let rank = if r.error_percent.is_some() {
                (k + 1).to_string()
            } else {
                "–".into()
            };
            s.push_str(&line(&rank, &self.cells(r, 4)));
        }
        s
    }
}

impl Ranked for MeasureRanking {
    fn to_table(&self) -> String {
        MeasureRanking::to_table(self)
    }

    fn to_csv(&self) -> String {
        MeasureRanking::to_csv(self)
    }

    fn to_markdown(&self) -> String {
        MeasureRanking::to_markdown(self)
    }

    fn entries(&self) -> Vec<Entry<'_>> {
        self.rows
            .iter()
            .map(|r| Entry {
                name: &r.name,
                perturbation: r.perturbation,
                error: r.error_percent,
                significant: r.significant,
                failure: r.failure.as_deref(),
            })
            .collect()
    }
}
