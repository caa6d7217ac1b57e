//! Force records: the four mapped columns of a CSV, Parquet, OpenFOAM, STAR-CCM+ or
//! CFX file, in SI units and ship axes, with their file lines.

use polars::prelude::*;

use super::detect::*;
use super::manifest::unit_factor;
use super::*;

/// The four mapped columns of a record in SI units, with each row's 1-based file line.
struct Columns4 {
    time: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    n: Vec<f64>,
    lines: Vec<usize>,
}

/// The four columns in SI, with each row's 1-based line in the file.
fn read_columns(run: &RunSpec) -> Result<Columns4, IngestError> {
    if run.format == RecordFormat::OpenFoam {
        let raw = crate::openfoam::read(&run.file, run.moment_file.as_deref()).map_err(|e| {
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
        });
    }
    if matches!(run.format, RecordFormat::StarCcm | RecordFormat::Cfx) {
        return read_columns(&cfd_as_csv(run)?);
    }
    let df = match run.format {
        RecordFormat::StarCcm | RecordFormat::Cfx => unreachable!("read as CSV"),
        RecordFormat::Csv => read_csv_frame(run)?,
        RecordFormat::OpenFoam => unreachable!("handled above"),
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
    })
}

/// A CSV record's mapped columns as a frame: the file checked as CSV text with no name
/// given twice, the four columns read as numbers (or as text, so that a bad cell can
/// then be named by line and column).
fn read_csv_frame(run: &RunSpec) -> Result<DataFrame, IngestError> {
    let parse = |e: PolarsError| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format: "CSV",
        message: e.to_string(),
    };
    if let Err(source) = open_file(&run.file) {
        return Err(IngestError::RecordIo {
            path: run.file.clone(),
            run: run.id.clone(),
            source,
        });
    }
    let headers = check_csv_text(&run.file).map_err(|message| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format: "CSV",
        message,
    })?;
    if let Some((h, i, j)) = duplicate_header(&headers) {
        return Err(IngestError::RecordParse {
            path: run.file.clone(),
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
        let cols = [
            &run.columns.time,
            &run.columns.x,
            &run.columns.y,
            &run.columns.n,
        ];
        let schema: Schema = cols
            .iter()
            .map(|c| Field::new(c.as_str().into(), dtype.clone()))
            .collect();
        CsvReadOptions::default()
            .with_has_header(true)
            .with_schema_overwrite(Some(Arc::new(schema)))
            .try_into_reader_with_file_path(Some(run.file.clone()))
            .and_then(|r| r.finish())
    };
    match read(DataType::Float64) {
        Ok(df) => Ok(df),
        Err(_) => read(DataType::String).map_err(parse),
    }
}

/// A STAR-CCM+ or CFX run as a CSV run: the mapped names resolved to the file's
/// headers, the units taken from them.
fn cfd_as_csv(run: &RunSpec) -> Result<RunSpec, IngestError> {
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
    let text = {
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
        line
    };
    let headers = split_header(&text);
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
    for (role, wanted, kind, k) in roles {
        let wanted = if role == "time" && wanted == "time" {
            time_default
        } else {
            wanted
        };
        let h = resolve_header(wanted, &headers).ok_or_else(|| IngestError::MissingColumn {
            path: run.file.clone(),
            run: run.id.clone(),
            column: wanted.into(),
            role: role.into(),
            available: available.clone(),
        })?;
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
    Ok(out)
}

/// Reads one run's record and returns it in ship axes and SI units.
pub fn read_record(run: &RunSpec) -> Result<Record, IngestError> {
    let Columns4 {
        time,
        x,
        y,
        n,
        lines,
    } = read_columns(run)?;
    for (v, column, unit, limit) in [
        (&time, &run.columns.time, "s", MAX_ABS_TIME),
        (&x, &run.columns.x, "N", MAX_ABS_FORCE),
        (&y, &run.columns.y, "N", MAX_ABS_FORCE),
        (&n, &run.columns.n, "N·m", MAX_ABS_FORCE),
    ] {
        // NaN too, which a reader may have parsed from "nan".
        if let Some(i) = v.iter().position(|x| !x.is_finite() || x.abs() > limit) {
            if !v[i].is_finite() {
                return Err(IngestError::BadCell {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    line: lines.get(i).copied().unwrap_or(0),
                    column: column.clone(),
                    value: v[i].to_string(),
                    unit: unit.into(),
                });
            }
            return Err(IngestError::OutOfRange {
                path: run.file.clone(),
                run: run.id.clone(),
                line: lines.get(i).copied().unwrap_or(0),
                column: column.clone(),
                value: crate::text::num(v[i]),
                unit: unit.into(),
                limit: crate::text::num(limit),
            });
        }
    }
    // CFD restarts write again from an earlier time: in OpenFOAM output a time that
    // goes back starts the restarted part, whose samples replace the earlier ones.
    // Elsewhere time must not decrease; a repeated stamp keeps the later sample.
    let restarts_allowed = run.format == RecordFormat::OpenFoam;
    let mut keep = vec![true; 0];
    let mut repeated = 0usize;
    if let Some(i) = (1..time.len()).find(|&i| time[i] <= time[i - 1]) {
        // Slow path, from the first sample that does not advance.
        keep = vec![true; time.len()];
        let mut kept: Vec<usize> = (0..i).collect();
        for j in i..time.len() {
            let prev = time[*kept.last().expect("sample 0 is kept")];
            if time[j] < prev && !restarts_allowed {
                return Err(IngestError::TimeNotIncreasing {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    line: lines[j],
                    column: run.columns.time.clone(),
                    value: time[j],
                    previous: prev,
                });
            }
            while kept.last().is_some_and(|&k| time[k] >= time[j]) {
                keep[kept.pop().expect("non-empty")] = false;
                repeated += 1;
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
    let (time, mut x, mut y, mut n) = (select(time), select(x), select(y), select(n));
    if run.frame == Frame::Solver {
        for i in 0..time.len() {
            (x[i], y[i], n[i]) = run.motion.solver_to_ship(time[i], x[i], y[i], n[i]);
        }
    }
    let mut rec = Record {
        time,
        x,
        y,
        n,
        warnings: Vec::new(),
    };
    if repeated > 0 {
        rec.warnings.push(format!(
            "{}: {repeated} sample(s) superseded by later ones with the same or a later-written earlier time (a restart): the later samples were kept",
            run.file.display()
        ));
    }
    Ok(rec)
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
