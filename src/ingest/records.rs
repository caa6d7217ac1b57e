//! Force records: every part of a run's record read by its format (`formats`), the
//! parts joined in time, checked, and turned into ship axes, SI units, hydrodynamic.

use crate::ingest::campaign::{Record, RunSpec};
use crate::ingest::error::IngestError;
use crate::ingest::formats::reader::Columns4;
use crate::ingest::layout::Frame;
use crate::ingest::limits::{MAX_ABS_FORCE, MAX_ABS_TIME};
use std::path::PathBuf;

/// Reads one run's record and returns it in ship axes, SI units, hydrodynamic: every
/// part read and checked, the parts joined in time (a part that starts before the
/// previous one ends is a restart: its samples replace the earlier ones, with a
/// warning), then signs, axes, moment point, frame and totals applied.
///
/// # Errors
/// [`IngestError`] for a record that cannot be read: a missing column, a cell that is not a finite number, time that does not increase, or a format's own problem, each with its file, line and fix.
pub fn read_record(run: &RunSpec) -> Result<Record, IngestError> {
    if let Some(tank) = &run.tank {
        let t = crate::ingest::tank::read_tank(run, tank)?;
        let [x, y, n] = t.forces;
        let c = Columns4 {
            time: t.time,
            x,
            y,
            n,
            lines: t.lines,
            cofr: None,
            warnings: t.warnings,
        };
        check_values(run, &c)?;
        // The combinations carry the signs of `columns`; the conversions below use
        // the motion the channels measured.
        let mut eff = run.clone();
        eff.columns.signs = [1.0; 3];
        if let Some(m) = t.measured.as_ref().filter(|m| m.used) {
            eff.motion = m.motion.clone();
        }
        let mut rec = to_hydrodynamic(&eff, None, c.time, [c.x, c.y, c.n], c.warnings)?;
        rec.measured = t.measured;
        return Ok(rec);
    }
    let parts: Vec<PathBuf> = if run.parts.is_empty() {
        vec![run.file.clone()]
    } else {
        run.parts.clone()
    };
    let (mut all, part_of) = read_parts(run, &parts)?;
    let cofr = all.cofr;
    let read_warnings = std::mem::take(&mut all.warnings);
    let (time, x, y, n, mut warnings) = join_parts(run, &parts, all, &part_of)?;
    warnings.splice(0..0, read_warnings);
    to_hydrodynamic(run, cofr, time, [x, y, n], warnings)
}

/// Every part of a record read and checked, joined in file order, with the part each
/// sample comes from.
fn read_parts(run: &RunSpec, parts: &[PathBuf]) -> Result<(Columns4, Vec<usize>), IngestError> {
    let mut all = Columns4::default();
    let mut part_of: Vec<usize> = Vec::new();
    for (k, p) in parts.iter().enumerate() {
        let mut one = run.clone();
        one.file = p.clone();
        one.parts = vec![p.clone()];
        let c = one.format.forces(&one.source())?;
        check_values(&one, &c)?;
        if k > 0 && c.cofr != all.cofr {
            return Err(IngestError::RecordParse {
                path: p.clone(),
                run: run.id.clone(),
                format: "OpenFOAM forces",
                message: crate::core::problem::Problem::new(
                    format!("its CofR differs from that of {}", parts[0].display()),
                    "list only the parts of one case",
                ),
            });
        }
        if let (Some(&first), Some(&prev_first)) = (c.time.first(), all.time.first()) {
            let prev_start = all.time[part_of.iter().position(|&q| q == k - 1).unwrap_or(0)];
            if first <= prev_start {
                return Err(IngestError::RecordParse {
                    path: p.clone(),
                    run: run.id.clone(),
                    format: run.format.name(),
                    message: crate::core::problem::Problem::new(format!("it starts at t = {} s, not after the previous part {} (which starts at t = {} s, the record at {})",
                        crate::core::text::num(first),
                        parts[k - 1].display(),
                        crate::core::text::num(prev_start),
                        crate::core::text::num(prev_first)
                    ), "list the files in the order they were written"),
                });
            }
        }
        all.cofr = c.cofr;
        all.warnings.extend(c.warnings);
        part_of.extend(std::iter::repeat_n(k, c.time.len()));
        all.time.extend(c.time);
        all.x.extend(c.x);
        all.y.extend(c.y);
        all.n.extend(c.n);
        all.lines.extend(c.lines);
    }
    Ok((all, part_of))
}

/// The joined record in ship axes about the ship origin, hydrodynamic: signs, axes,
/// moment point, frame and totals applied; every value checked finite.
fn to_hydrodynamic(
    run: &RunSpec,
    cofr: Option<[f64; 3]>,
    time: Vec<f64>,
    [mut x, mut y, mut n]: [Vec<f64>; 3],
    mut warnings: Vec<String>,
) -> Result<Record, IngestError> {
    warnings.extend(crate::ingest::channels::to_ship(
        run,
        cofr,
        &time,
        (&mut x, &mut y, &mut n),
    )?);
    if run.frame == Frame::Solver {
        for i in 0..time.len() {
            (x[i], y[i], n[i]) = run.motion.solver_to_ship(time[i], x[i], y[i], n[i]);
        }
    }
    warnings.extend(crate::ingest::channels::totals_to_hydrodynamic(
        run,
        &time,
        (&mut x, &mut y, &mut n),
    ));
    if let Some(i) =
        (0..time.len()).find(|&i| !(x[i].is_finite() && y[i].is_finite() && n[i].is_finite()))
    {
        return Err(IngestError::RecordParse {
            path: run.file.clone(),
            run: run.id.clone(),
            format: run.format.name(),
            message: crate::core::problem::Problem::new(
                format!(
                    "the forces at t = {} s are not finite once moved to the ship origin and axes",
                    crate::core::text::num(time[i])
                ),
                "check moment_point (or the CofR) and axes",
            ),
        });
    }
    Ok(Record {
        time,
        x,
        y,
        n,
        warnings,
        measured: None,
    })
}

/// Every value of a part finite and within range, named by file, line and column.
fn check_values(run: &RunSpec, c: &Columns4) -> Result<(), IngestError> {
    for (v, column, unit, limit) in [
        (&c.time, &run.columns.time, "s", MAX_ABS_TIME),
        (&c.x, &run.columns.x, "N", MAX_ABS_FORCE),
        (&c.y, &run.columns.y, "N", MAX_ABS_FORCE),
        (&c.n, &run.columns.n, "N·m", MAX_ABS_FORCE),
    ] {
        // NaN too, which a reader may have parsed from "nan".
        if let Some(i) = v.iter().position(|x| !x.is_finite() || x.abs() > limit) {
            if !v[i].is_finite() {
                return Err(IngestError::BadCell {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    line: c.lines.get(i).copied().unwrap_or(0),
                    column: column.clone(),
                    value: v[i].to_string(),
                    unit: unit.into(),
                });
            }
            return Err(IngestError::OutOfRange {
                path: run.file.clone(),
                run: run.id.clone(),
                line: c.lines.get(i).copied().unwrap_or(0),
                column: column.clone(),
                value: crate::core::text::num(v[i]),
                unit: unit.into(),
                limit: crate::core::text::num(limit),
            });
        }
    }
    if let Some(p) = c
        .cofr
        .filter(|p| p.iter().any(|v| !v.is_finite() || v.abs() > 1e4))
    {
        return Err(IngestError::RecordParse {
            path: run.file.clone(),
            run: run.id.clone(),
            format: "OpenFOAM forces",
            message: crate::core::problem::Problem::new(
                format!(
                    "the header's CofR ({}) is not three finite numbers within ±10000 m",
                    p.map(|v| v.to_string()).join(" ")
                ),
                "correct the header",
            ),
        });
    }
    Ok(())
}

/// The joined samples in time order. CFD restarts write again from an earlier time: a
/// part that starts before the previous one ends, and in OpenFOAM output a time that
/// goes back, starts the restarted stretch, whose samples replace the earlier ones.
/// Elsewhere time must not decrease; a repeated stamp keeps the later sample.
#[allow(clippy::type_complexity)]
fn join_parts(
    run: &RunSpec,
    parts: &[PathBuf],
    c: Columns4,
    part_of: &[usize],
) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<String>), IngestError> {
    let Columns4 {
        time,
        x,
        y,
        n,
        lines,
        ..
    } = c;
    let restarts_allowed = run.format.restarts();
    let mut keep = vec![true; 0];
    let mut repeated = 0usize;
    let mut warnings = Vec::new();
    if let Some(i) = (1..time.len()).find(|&i| time[i] <= time[i - 1]) {
        // Slow path, from the first sample that does not advance.
        keep = vec![true; time.len()];
        let mut kept: Vec<usize> = (0..i).collect();
        for j in i..time.len() {
            let prev = time[*kept.last().expect("sample 0 is kept")];
            let part_start = part_of[j] != part_of[j - 1];
            if time[j] < prev && !restarts_allowed && !part_start {
                return Err(IngestError::TimeNotIncreasing {
                    path: parts[part_of[j]].clone(),
                    run: run.id.clone(),
                    line: lines[j],
                    column: run.columns.time.clone(),
                    value: time[j],
                    previous: prev,
                });
            }
            let mut dropped = 0usize;
            while kept.last().is_some_and(|&k| time[k] >= time[j]) {
                keep[kept.pop().expect("non-empty")] = false;
                dropped += 1;
            }
            if part_start && dropped > 0 {
                warnings.push(format!(
                    "{}: its last {dropped} sample(s), from t = {} s to {} s, are superseded by {} (a restart): the later samples were kept",
                    parts[part_of[j - 1]].display(),
                    crate::core::text::num(time[j]),
                    crate::core::text::num(prev),
                    parts[part_of[j]].display()
                ));
            } else {
                repeated += dropped;
            }
            kept.push(j);
        }
    }
    let select = |v: Vec<f64>| -> Vec<f64> {
        if keep.is_empty() {
            v
        } else {
            v.into_iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| x)
                .collect()
        }
    };
    if repeated > 0 {
        warnings.push(format!(
            "{}: {repeated} sample(s) superseded by later ones with the same or a later-written earlier time (a restart): the later samples were kept",
            run.file.display()
        ));
    }
    Ok((select(time), select(x), select(y), select(n), warnings))
}
