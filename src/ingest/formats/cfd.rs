//! What the STAR-CCM+ and CFX monitor exports share: CSV whose headers carry each
//! series' unit, read as a CSV record once the mapped names are resolved to the
//! headers and the units taken from them.

use crate::ingest::context::unit_factor;
use crate::ingest::error::IngestError;
use crate::ingest::formats::csv::Csv;
use crate::ingest::formats::reader::{Columns4, RecordReader, Source};
use crate::ingest::formats::text::header_line;
use crate::ingest::headers::{header_unit, resolve_header, split_header, strip_unit};

/// Which export: its name in messages and the time column it names by default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Export {
    /// STAR-CCM+ (`Physical Time`; a time column per series in XY-plot exports).
    StarCcm,
    /// CFX (`Time`).
    Cfx,
}

/// The rows of a CSV record (`csv`, its header line left out) under another `header`
/// line (ending in a newline): the fuzz harness's seed of an export.
pub(super) fn with_header(header: &str, csv: &str) -> Vec<u8> {
    let mut s = String::from(header);
    for r in csv.lines().skip(1) {
        s.push_str(r);
        s.push('\n');
    }
    s.into_bytes()
}

/// The four mapped columns of an export in SI.
pub(super) fn forces(run: &Source, export: Export) -> Result<Columns4, IngestError> {
    let (csv, series_time) = cfd_as_csv(run, export)?;
    match series_time {
        None => Csv::forces(&csv),
        Some(times) => per_series(&csv, &times),
    }
}

/// A STAR-CCM+ or CFX run as a CSV run: the mapped names resolved to the file's
/// headers, the units taken from them. For a STAR-CCM+ export with a time column per
/// series, the time header of each of X, Y, N (the nearest time column to its left).
fn cfd_as_csv(run: &Source, export: Export) -> Result<(Source, Option<[String; 3]>), IngestError> {
    let format = if export == Export::StarCcm {
        "STAR-CCM+"
    } else {
        "CFX"
    };
    let parse = |message: crate::core::problem::Problem| run.parse_error(format, message);
    let headers = split_header(&header_line(run, &parse)?);
    let star_times: Vec<usize> = (0..headers.len())
        .filter(|&i| export == Export::StarCcm && is_star_time(&headers[i]))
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
    let time_default = if export == Export::StarCcm {
        "Physical Time"
    } else {
        "Time"
    };
    let mut out = run.clone();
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
                    return Err(parse(crate::core::problem::Problem::new(
                        format!("`{other}` and `{t}` are in different units"),
                        "export the times in one unit",
                    )));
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
                parse(crate::core::problem::Problem::new(
                    format!("the unit `{u}` of `{h}` is not known"),
                    format!("give `units.{kind}` in the manifest"),
                ))
            })?;
            if run.units.given[k] && (f - scales[k]).abs() > 1e-12 * f {
                return Err(parse(crate::core::problem::Problem::new(
                    format!("`{h}` is in {u} but the manifest's units.{kind} says otherwise"),
                    format!("remove units.{kind} (the header's unit is used)"),
                )));
            }
            if let Some((other, g)) = &from_header[k] {
                if (f - g).abs() > 1e-12 * f {
                    return Err(parse(crate::core::problem::Problem::new(
                        format!("`{other}` and `{h}` are in different units"),
                        "export both forces in one unit",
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

/// A STAR-CCM+ XY-plot export with a time column per series: X, Y and N each read
/// with its own time; where the three time bases differ, Y and N are interpolated
/// linearly onto X's (within their common span), with a warning.
fn per_series(run: &Source, times: &[String; 3]) -> Result<Columns4, IngestError> {
    let with_time = |t: &str| {
        let mut r = run.clone();
        r.columns.time = t.to_string();
        Csv::forces(&r)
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
            return Err(run.parse_error("STAR-CCM+", crate::core::problem::Problem::new(format!("the time column of `{what}` does not increase, so it cannot be resampled onto the other series' times"), "export the series on one time base")));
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
        return Err(run.parse_error(
            "STAR-CCM+",
            crate::core::problem::Problem::new(
                "the series' time columns do not overlap",
                "export the series over one stretch of time",
            ),
        ));
    }
    Ok(out)
}

/// The header a mapped name means (see [`resolve_header`]), or the error: several
/// columns match (all named), or none does (the available ones named).
fn resolve_role(
    run: &Source,
    wanted: &str,
    role: &str,
    values: &[String],
    available: &str,
    parse: &dyn Fn(crate::core::problem::Problem) -> IngestError,
) -> Result<String, IngestError> {
    match resolve_header(wanted, values) {
        Ok(h) => Ok(h),
        Err(several) if !several.is_empty() => Err(parse(crate::core::problem::Problem::new(
            format!(
                "`{wanted}` (for {role}) matches several columns: {}",
                several
                    .iter()
                    .map(|h| format!("`{h}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            format!("give the whole header in `columns.{role}`"),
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

/// The time column of the series `h` in a STAR-CCM+ export with a time column per
/// series (the nearest time column to its left), and its unit's factor to seconds.
fn series_time_of(
    headers: &[String],
    star_times: &[usize],
    h: &str,
    parse: &dyn Fn(crate::core::problem::Problem) -> IngestError,
) -> Result<(String, Option<f64>), IngestError> {
    let at = headers.iter().position(|x| x == h).expect("a header");
    let Some(&t) = star_times.iter().rev().find(|&&t| t < at) else {
        return Err(parse(crate::core::problem::Problem::new(format!("`{h}` has no time column before it, as a STAR-CCM+ export with a time column per series has"), "export the plot with its time columns")));
    };
    let factor = match header_unit(&headers[t]) {
        Some(u) => Some(unit_factor("time", &u).ok_or_else(|| {
            parse(crate::core::problem::Problem::new(
                format!("the unit `{u}` of `{}` is not known", headers[t]),
                "give `units.time` in the manifest",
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
