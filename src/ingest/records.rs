//! Force records: the four mapped columns of a CSV, Parquet, OpenFOAM, STAR-CCM+ or
//! CFX file, in SI units and ship axes, with their file lines.

use super::manifest::unit_factor;
use crate::ingest::detect::{
    check_csv_text, duplicate_header, header_unit, open_file, resolve_header, split_header,
    strip_unit,
};
use crate::ingest::tank::ChannelTable;
use crate::ingest::{
    Frame, IngestError, PathBuf, Record, RecordFormat, RunSpec, MAX_ABS_FORCE, MAX_ABS_TIME,
};
use polars::prelude::{
    Column, CsvReadOptions, DataFrame, DataType, Field, ParquetReader, PolarsError, Schema,
    SerReader,
};
use std::path::Path;
use std::sync::Arc;

/// The four mapped columns of a record in SI units, with each row's 1-based file line.
struct Columns4 {
    time: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    n: Vec<f64>,
    lines: Vec<usize>,
    /// The record's own moment point (OpenFOAM's CofR, record axes).
    cofr: Option<[f64; 3]>,
    /// What reading it noticed (series resampled onto one time base).
    warnings: Vec<String>,
}

/// The four columns in SI, with each row's 1-based line in the file.
fn read_columns(run: &RunSpec) -> Result<Columns4, IngestError> {
    if run.format == RecordFormat::OpenFoam {
        let raw =
            crate::ingest::openfoam::read(&run.file, run.moment_file.as_deref()).map_err(|e| {
                IngestError::RecordParse {
                    path: e.path.clone(),
                    run: run.id.clone(),
                    format: "OpenFOAM forces",
                    message: if e.line > 0 {
                        format!("line {}: {}", e.line, e.message)
                    } else {
                        e.message
                    },
                }
            })?;
        let t = raw.time.iter().map(|v| v * run.units.time).collect();
        let f = |c: &[f64], k: f64| c.iter().map(|v| v * k).collect::<Vec<f64>>();
        return Ok(Columns4 {
            time: t,
            x: f(&raw.x, run.units.force),
            y: f(&raw.y, run.units.force),
            n: f(&raw.n, run.units.moment),
            lines: raw.lines,
            cofr: raw.cofr,
            warnings: Vec::new(),
        });
    }
    if matches!(run.format, RecordFormat::StarCcm | RecordFormat::Cfx) {
        let (csv, series_time) = cfd_as_csv(run)?;
        return match series_time {
            None => read_columns(&csv),
            Some(times) => per_series(&csv, &times),
        };
    }
    let df = match run.format {
        RecordFormat::StarCcm | RecordFormat::Cfx => unreachable!("read as CSV"),
        RecordFormat::Csv => read_csv_frame(
            run,
            &run.file,
            &[
                &run.columns.time,
                &run.columns.x,
                &run.columns.y,
                &run.columns.n,
            ],
        )?,
        RecordFormat::OpenFoam | RecordFormat::Tdms | RecordFormat::Mat => {
            return Err(without_tank(run))
        }
        RecordFormat::Parquet => {
            let f = open_file(&run.file).map_err(|source| IngestError::RecordIo {
                path: run.file.clone(),
                run: run.id.clone(),
                source,
            })?;
            ParquetReader::new(f)
                .finish()
                .map_err(|e| IngestError::RecordParse {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    format: "Parquet",
                    message: e.to_string(),
                })?
        }
    };
    let line_offset = if run.format == RecordFormat::Csv {
        2
    } else {
        1
    };
    let col = |name: &str, role: &str, unit: &str, scale: f64| -> Result<Vec<f64>, IngestError> {
        let c = df.column(name).map_err(|_| IngestError::MissingColumn {
            path: run.file.clone(),
            run: run.id.clone(),
            column: name.into(),
            role: role.into(),
            available: df
                .get_column_names()
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        numeric(c, run, name, unit, line_offset, scale)
    };
    let time = col(&run.columns.time, "time", "s", run.units.time)?;
    let x = col(&run.columns.x, "X", "N", run.units.force)?;
    let y = col(&run.columns.y, "Y", "N", run.units.force)?;
    let n = col(&run.columns.n, "N", "N·m", run.units.moment)?;
    let lines = (0..time.len()).map(|i| i + line_offset).collect();
    Ok(Columns4 {
        time,
        x,
        y,
        n,
        lines,
        cofr: None,
        warnings: Vec::new(),
    })
}

/// A TDMS or MAT run without its tank part (a `RunSpec` made by hand).
fn without_tank(run: &RunSpec) -> IngestError {
    IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format: run.format.name(),
        message: "a TDMS or MAT record is read through its run's tank part (`RunSpec::tank`, which the manifest reader sets)".into(),
    }
}

/// A CSV record's columns `cols` as a frame: the file checked as CSV text with no name
/// given twice, those columns read as numbers (or as text, so that a bad cell can
/// then be named by line and column).
fn read_csv_frame(run: &RunSpec, path: &Path, cols: &[&str]) -> Result<DataFrame, IngestError> {
    let parse = |e: PolarsError| IngestError::RecordParse {
        path: path.to_path_buf(),
        run: run.id.clone(),
        format: "CSV",
        message: e.to_string(),
    };
    if let Err(source) = open_file(path) {
        return Err(IngestError::RecordIo {
            path: path.to_path_buf(),
            run: run.id.clone(),
            source,
        });
    }
    let headers = check_csv_text(path).map_err(|e| IngestError::RecordParse {
        path: path.to_path_buf(),
        run: run.id.clone(),
        format: "CSV",
        message: e.problem,
    })?;
    if let Some((h, i, j)) = duplicate_header(&headers) {
        return Err(IngestError::RecordParse {
            path: path.to_path_buf(),
            run: run.id.clone(),
            format: "CSV",
            message: format!("the header names column `{h}` twice (columns {i} and {j}), so which one is meant cannot be told; fix: rename one of them"),
        });
    }
    // The mapped columns are read as numbers straight away (no schema inference
    // over the file). A cell that is not a number makes polars fail; the file is
    // then read again with those columns as text, so that the bad cell can be
    // named by line and column.
    let read = |dtype: DataType| {
        let mut seen: Vec<&str> = Vec::new();
        let schema: Schema = cols
            .iter()
            .filter(|c| {
                !seen.contains(c) && {
                    seen.push(c);
                    true
                }
            })
            .map(|c| Field::new((*c).into(), dtype.clone()))
            .collect();
        CsvReadOptions::default()
            .with_has_header(true)
            .with_schema_overwrite(Some(Arc::new(schema)))
            .try_into_reader_with_file_path(Some(path.to_path_buf()))
            .and_then(|r| r.finish())
    };
    match read(DataType::Float64) {
        Ok(df) => Ok(df),
        Err(_) => read(DataType::String).map_err(parse),
    }
}

/// The channels `wanted` of a tank run's file at `path` (a record or a zero reading)
/// in file units: CSV and Parquet columns by header, TDMS and MAT channels by name.
/// Names the file does not have are left out (the caller names them); the file's
/// other columns are listed in `other`.
pub(super) fn channel_table(
    run: &RunSpec,
    path: &Path,
    format: RecordFormat,
    mat_columns: &[(String, Vec<String>)],
    wanted: &[&str],
) -> Result<ChannelTable, IngestError> {
    let err = |message: String| IngestError::RecordParse {
        path: path.to_path_buf(),
        run: run.id.clone(),
        format: format.name(),
        message,
    };
    let (df, first_line) = match format {
        RecordFormat::Tdms | RecordFormat::Mat => {
            return crate::ingest::tank::read_channels(path, format, mat_columns)
                .map_err(|e| err(e.problem))
        }
        RecordFormat::Csv => {
            let headers =
                crate::ingest::detect::read_headers(path).map_err(|e| err(e.to_string()))?;
            let present: Vec<&str> = wanted
                .iter()
                .copied()
                .filter(|w| headers.iter().any(|h| h == w))
                .collect();
            (read_csv_frame(run, path, &present)?, 2)
        }
        RecordFormat::Parquet => {
            let f = open_file(path).map_err(|source| IngestError::RecordIo {
                path: path.to_path_buf(),
                run: run.id.clone(),
                source,
            })?;
            (
                ParquetReader::new(f)
                    .finish()
                    .map_err(|e| err(e.to_string()))?,
                1,
            )
        }
        other => {
            return Err(err(format!(
                "{} records have no tank channels",
                other.name()
            )))
        }
    };
    let mut one = run.clone();
    one.file = path.to_path_buf();
    let mut table = ChannelTable {
        first_line: Some(first_line),
        ..ChannelTable::default()
    };
    for c in df.columns() {
        let name = c.name().to_string();
        if wanted.contains(&name.as_str()) && table.get(&name).is_none() {
            table.push(
                name.clone(),
                numeric(c, &one, &name, "file units", first_line, 1.0)?,
                None,
            );
        } else {
            table.other.push(name);
        }
    }
    Ok(table)
}

/// A STAR-CCM+ XY-plot export with a time column per series: X, Y and N each read
/// with its own time; where the three time bases differ, Y and N are interpolated
/// linearly onto X's (within their common span), with a warning.
fn per_series(run: &RunSpec, times: &[String; 3]) -> Result<Columns4, IngestError> {
    let with_time = |t: &str| {
        let mut r = run.clone();
        r.columns.time = t.to_string();
        read_columns(&r)
    };
    let mut cx = with_time(&times[0])?;
    let cy = with_time(&times[1])?;
    let cn = with_time(&times[2])?;
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(p, q)| (p - q).abs() <= 1e-9 * p.abs().max(q.abs()).max(1.0))
    };
    if same(&cx.time, &cy.time) && same(&cx.time, &cn.time) {
        cx.y = cy.y;
        cx.n = cn.n;
        return Ok(cx);
    }
    for (c, what) in [(&cy, &run.columns.y), (&cn, &run.columns.n)] {
        if c.time.windows(2).any(|w| w[1] <= w[0]) {
            return Err(IngestError::RecordParse {
                path: run.file.clone(),
                run: run.id.clone(),
                format: "STAR-CCM+",
                message: format!("the time column of `{what}` does not increase, so it cannot be resampled onto the other series' times; fix: export the series on one time base"),
            });
        }
    }
    let lo = cy.time[0].max(cn.time[0]);
    let hi = cy.time[cy.time.len() - 1].min(cn.time[cn.time.len() - 1]);
    let keep: Vec<usize> = (0..cx.time.len())
        .filter(|&i| cx.time[i] >= lo && cx.time[i] <= hi)
        .collect();
    let interp = |t: &[f64], v: &[f64], at: f64| {
        let j = t.partition_point(|&s| s < at).clamp(1, t.len() - 1);
        let w = (at - t[j - 1]) / (t[j] - t[j - 1]);
        v[j - 1] + w * (v[j] - v[j - 1])
    };
    let out = Columns4 {
        time: keep.iter().map(|&i| cx.time[i]).collect(),
        x: keep.iter().map(|&i| cx.x[i]).collect(),
        y: keep.iter().map(|&i| interp(&cy.time, &cy.y, cx.time[i])).collect(),
        n: keep.iter().map(|&i| interp(&cn.time, &cn.n, cx.time[i])).collect(),
        lines: keep.iter().map(|&i| cx.lines[i]).collect(),
        cofr: None,
        warnings: vec![format!(
            "{}: the series `{}`, `{}` and `{}` have different time columns; `{}` and `{}` were interpolated linearly onto the times of `{}` ({} of its {} samples lie in their common span)",
            run.file.display(),
            run.columns.x, run.columns.y, run.columns.n,
            run.columns.y, run.columns.n, run.columns.x,
            keep.len(), cx.time.len()
        )],
    };
    if out.time.len() < 2 {
        return Err(IngestError::RecordParse {
            path: run.file.clone(),
            run: run.id.clone(),
            format: "STAR-CCM+",
            message: "the series' time columns do not overlap; fix: export the series over one stretch of time".into(),
        });
    }
    Ok(out)
}

/// The header a mapped name means (see [`resolve_header`]), or the error: several
/// columns match (all named), or none does (the available ones named).
fn resolve_role(
    run: &RunSpec,
    wanted: &str,
    role: &str,
    values: &[String],
    available: &str,
    parse: &dyn Fn(String) -> IngestError,
) -> Result<String, IngestError> {
    match resolve_header(wanted, values) {
        Ok(h) => Ok(h),
        Err(several) if !several.is_empty() => Err(parse(format!(
            "`{wanted}` (for {role}) matches several columns: {}; fix: give the whole header in `columns.{role}`",
            several.iter().map(|h| format!("`{h}`")).collect::<Vec<_>>().join(", ")
        ))),
        Err(_) => Err(IngestError::MissingColumn {
            path: run.file.clone(),
            run: run.id.clone(),
            column: wanted.into(),
            role: role.into(),
            available: available.to_string(),
        }),
    }
}

/// The first line of a record file (its header).
fn header_line(
    run: &RunSpec,
    parse: &dyn Fn(String) -> IngestError,
) -> Result<String, IngestError> {
    use std::io::{BufRead, BufReader};
    let f = open_file(&run.file).map_err(|source| IngestError::RecordIo {
        path: run.file.clone(),
        run: run.id.clone(),
        source,
    })?;
    let mut line = String::new();
    BufReader::new(f)
        .read_line(&mut line)
        .map_err(|e| parse(e.to_string()))?;
    Ok(line)
}

/// The time column of the series `h` in a STAR-CCM+ export with a time column per
/// series (the nearest time column to its left), and its unit's factor to seconds.
fn series_time_of(
    headers: &[String],
    star_times: &[usize],
    h: &str,
    parse: &dyn Fn(String) -> IngestError,
) -> Result<(String, Option<f64>), IngestError> {
    let at = headers.iter().position(|x| x == h).expect("a header");
    let Some(&t) = star_times.iter().rev().find(|&&t| t < at) else {
        return Err(parse(format!("`{h}` has no time column before it, as a STAR-CCM+ export with a time column per series has; fix: export the plot with its time columns")));
    };
    let factor = match header_unit(&headers[t]) {
        Some(u) => Some(unit_factor("time", &u).ok_or_else(|| {
            parse(format!(
                "the unit `{u}` of `{}` is not known; fix: give `units.time` in the manifest",
                headers[t]
            ))
        })?),
        None => None,
    };
    Ok((headers[t].clone(), factor))
}

/// A STAR-CCM+ time header: its name (after the series' `Name:`) is `Physical Time`.
fn is_star_time(h: &str) -> bool {
    let bare = strip_unit(h);
    let name = bare.split_once(':').map_or(bare, |(_, n)| n.trim());
    name.starts_with("Physical Time")
}

/// A STAR-CCM+ or CFX run as a CSV run: the mapped names resolved to the file's
/// headers, the units taken from them. For a STAR-CCM+ export with a time column per
/// series, the time header of each of X, Y, N (the nearest time column to its left).
fn cfd_as_csv(run: &RunSpec) -> Result<(RunSpec, Option<[String; 3]>), IngestError> {
    let format = if run.format == RecordFormat::StarCcm {
        "STAR-CCM+"
    } else {
        "CFX"
    };
    let parse = |message: String| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format,
        message,
    };
    let headers = split_header(&header_line(run, &parse)?);
    let star_times: Vec<usize> = (0..headers.len())
        .filter(|&i| run.format == RecordFormat::StarCcm && is_star_time(&headers[i]))
        .collect();
    let per_series = star_times.len() >= 2;
    let values: Vec<String> = if per_series {
        (0..headers.len())
            .filter(|i| !star_times.contains(i))
            .map(|i| headers[i].clone())
            .collect()
    } else {
        headers.clone()
    };
    let available = headers
        .iter()
        .map(|h| format!("`{h}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let time_default = if run.format == RecordFormat::StarCcm {
        "Physical Time"
    } else {
        "Time"
    };
    let mut out = run.clone();
    out.format = RecordFormat::Csv;
    let roles: [(&str, &str, &str, usize); 4] = [
        ("time", &run.columns.time, "time", 0),
        ("X", &run.columns.x, "force", 1),
        ("Y", &run.columns.y, "force", 1),
        ("N", &run.columns.n, "moment", 2),
    ];
    let mut scales = [run.units.time, run.units.force, run.units.moment];
    let mut from_header: [Option<(String, f64)>; 3] = [None, None, None];
    let mut series_time: [String; 3] = Default::default();
    for (role, wanted, kind, k) in roles {
        if per_series && role == "time" {
            continue;
        }
        let wanted = if role == "time" && wanted == "time" {
            time_default
        } else {
            wanted
        };
        let h = resolve_role(run, wanted, role, &values, &available, &parse)?;
        if per_series {
            let channel = match role {
                "X" => 0,
                "Y" => 1,
                _ => 2,
            };
            let (t, f) = series_time_of(&headers, &star_times, &h, &parse)?;
            if let (Some(f), Some((other, g))) = (f, &from_header[0]) {
                if (f - g).abs() > 1e-12 * f {
                    return Err(parse(format!("`{other}` and `{t}` are in different units; fix: export the times in one unit")));
                }
            }
            if let Some(f) = f {
                from_header[0] = Some((t.clone(), f));
                scales[0] = f;
            }
            series_time[channel] = t;
        }
        if let Some(u) = header_unit(&h) {
            let f = unit_factor(kind, &u).ok_or_else(|| {
                parse(format!("the unit `{u}` of `{h}` is not known; fix: give `units.{kind}` in the manifest"))
            })?;
            if run.units.given[k] && (f - scales[k]).abs() > 1e-12 * f {
                return Err(parse(format!(
                    "`{h}` is in {u} but the manifest's units.{kind} says otherwise; fix: remove units.{kind} (the header's unit is used)"
                )));
            }
            if let Some((other, g)) = &from_header[k] {
                if (f - g).abs() > 1e-12 * f {
                    return Err(parse(format!(
                        "`{other}` and `{h}` are in different units; fix: export both forces in one unit"
                    )));
                }
            }
            from_header[k] = Some((h.clone(), f));
            scales[k] = f;
        }
        match role {
            "time" => out.columns.time = h,
            "X" => out.columns.x = h,
            "Y" => out.columns.y = h,
            _ => out.columns.n = h,
        }
    }
    out.units.time = scales[0];
    out.units.force = scales[1];
    out.units.moment = scales[2];
    if per_series {
        out.columns.time = series_time[0].clone();
        return Ok((out, Some(series_time)));
    }
    Ok((out, None))
}

/// Reads one run's record and returns it in ship axes, SI units, hydrodynamic: every
/// part read and checked, the parts joined in time (a part that starts before the
/// previous one ends is a restart: its samples replace the earlier ones, with a
/// warning), then signs, axes, moment point, frame and totals applied.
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
    let mut all = Columns4 {
        time: Vec::new(),
        x: Vec::new(),
        y: Vec::new(),
        n: Vec::new(),
        lines: Vec::new(),
        cofr: None,
        warnings: Vec::new(),
    };
    let mut part_of: Vec<usize> = Vec::new();
    for (k, p) in parts.iter().enumerate() {
        let mut one = run.clone();
        one.file = p.clone();
        one.parts = vec![p.clone()];
        let c = read_columns(&one)?;
        check_values(&one, &c)?;
        if k > 0 && c.cofr != all.cofr {
            return Err(IngestError::RecordParse {
                path: p.clone(),
                run: run.id.clone(),
                format: "OpenFOAM forces",
                message: format!(
                    "its CofR differs from that of {}; fix: list only the parts of one case",
                    parts[0].display()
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
                    message: format!(
                        "it starts at t = {} s, not after the previous part {} (which starts at t = {} s, the record at {}); fix: list the files in the order they were written",
                        crate::core::text::num(first),
                        parts[k - 1].display(),
                        crate::core::text::num(prev_start),
                        crate::core::text::num(prev_first)
                    ),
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
    warnings.extend(super::channels::to_ship(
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
    warnings.extend(super::channels::totals_to_hydrodynamic(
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
            message: format!(
                "the forces at t = {} s are not finite once moved to the ship origin and axes; fix: check moment_point (or the CofR) and axes",
                crate::core::text::num(time[i])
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
            message: format!(
                "the header's CofR ({}) is not three finite numbers within ±10000 m; fix: correct the header",
                p.map(|v| v.to_string()).join(" ")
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
    let restarts_allowed = run.format == RecordFormat::OpenFoam;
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

fn numeric(
    c: &Column,
    run: &RunSpec,
    name: &str,
    unit: &str,
    line_offset: usize,
    scale: f64,
) -> Result<Vec<f64>, IngestError> {
    let bad = |i: usize, value: String| IngestError::BadCell {
        path: run.file.clone(),
        run: run.id.clone(),
        line: i + line_offset,
        column: name.into(),
        value,
        unit: unit.into(),
    };
    if c.dtype().is_primitive_numeric() {
        let c = c
            .cast(&DataType::Float64)
            .map_err(|e| bad(0, e.to_string()))?;
        let ca = c.f64().map_err(|e| bad(0, e.to_string()))?;
        if ca.null_count() == 0 {
            // No nulls: scale chunk by chunk, then look for a non-finite value.
            let mut out = Vec::with_capacity(ca.len());
            for a in ca.downcast_iter() {
                out.extend(a.values().iter().map(|x| x * scale));
            }
            return match out.iter().position(|x| !x.is_finite()) {
                None => Ok(out),
                Some(i) => Err(bad(i, (out[i] / scale).to_string())),
            };
        }
        let mut out = Vec::with_capacity(ca.len());
        for (i, v) in ca.iter().enumerate() {
            match v {
                Some(x) if x.is_finite() => out.push(x * scale),
                Some(x) => return Err(bad(i, x.to_string())),
                None => return Err(bad(i, String::new())),
            }
        }
        Ok(out)
    } else if let Ok(ca) = c.str() {
        let mut out = Vec::with_capacity(ca.len());
        for (i, v) in ca.iter().enumerate() {
            let s = v.unwrap_or("");
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x * scale),
                _ => return Err(bad(i, s.to_string())),
            }
        }
        Ok(out)
    } else {
        Err(bad(0, format!("(column of type {})", c.dtype())))
    }
}
