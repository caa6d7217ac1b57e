//! Reading a tank run: the file's channels, the combinations of `columns` and
//! `motion`, the zero subtracted from every force channel, the measured motion.

use crate::ingest::campaign::RunSpec;
use crate::ingest::error::IngestError;
use crate::ingest::formats::channel_table::ChannelTable;
use crate::ingest::formats::reader::Wanted;
use crate::ingest::tank::expr::Combination;
use crate::ingest::tank::measured::{measure, MeasuredMotion};
use crate::ingest::tank::spec::{MotionKey, TankSpec, Tare};
use std::path::Path;

/// A tank run's record before the frame and totals conversions: SI, file axes.
pub struct TankRecord {
    /// Time \[s\], strictly increasing.
    pub time: Vec<f64>,
    /// X \[N\], Y \[N\], N \[N·m\], the zero subtracted.
    pub forces: [Vec<f64>; 3],
    /// Where each sample is in the file (1-based line for text, sample number else).
    pub lines: Vec<usize>,
    /// What reading noticed.
    pub warnings: Vec<String>,
    /// The motion the channels measure, when `motion` maps them.
    pub measured: Option<MeasuredMotion>,
}

/// Reads a tank run's record (see the module).
///
/// # Errors
/// [`IngestError`] for a channel the file lacks, channels of different lengths or timings, a tare window without samples, or a motion that cannot be measured.
pub fn read_tank(run: &RunSpec, tank: &TankSpec) -> Result<TankRecord, IngestError> {
    let parse = |message: crate::core::problem::Problem| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format: run.format.name(),
        message,
    };
    let wanted = names(
        tank.forces
            .iter()
            .chain(tank.time.iter())
            .chain(tank.motion.iter().map(|m| &m.combination)),
    );
    let table = run.format.channels(
        &run.source(),
        Wanted {
            path: &run.file,
            mat_columns: &tank.mat_columns,
            names: &wanted,
        },
    )?;
    for (role, c) in roles(tank) {
        check_names(run, &table, &role, c)?;
    }
    let time = record_time(run, tank, &table)?;
    let place = |i: usize| match table.first_line {
        Some(l) => i + l,
        None => i + 1,
    };
    let scales = [run.units.force, run.units.force, run.units.moment];
    let mut forces = [0, 1, 2].map(|k| column(&table, &tank.forces[k], scales[k]));
    let mut warnings = Vec::new();
    if let Some(tare) = &tank.tare {
        subtract_zero(run, tank, tare, &time, &mut forces, &mut warnings)?;
    }
    let motion: Vec<(MotionKey, Vec<f64>)> = tank
        .motion
        .iter()
        .map(|m| (m.key, column(&table, &m.combination, m.scale)))
        .collect();
    for (k, v) in &motion {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(parse(crate::core::problem::Problem::new(
                format!(
                    "motion channel `{}` is not finite at {}",
                    k.name(),
                    table.place(i)
                ),
                "repair or remove that sample",
            )));
        }
    }
    let measured = if motion.is_empty() {
        None
    } else {
        let m = measure(
            &time,
            &motion,
            &run.motion,
            run.periods,
            tank.phase_given,
            tank.source,
        );
        Some(m.map_err(|e| IngestError::Motion {
            path: run.file.clone(),
            run: run.id.clone(),
            message: e.problem,
        })?)
    };
    Ok(TankRecord {
        lines: (0..time.len()).map(place).collect(),
        time,
        forces,
        warnings,
        measured,
    })
}

/// The record's time (a column, or the TDMS waveform timing), as long as every used
/// channel and strictly increasing.
fn record_time(
    run: &RunSpec,
    tank: &TankSpec,
    table: &ChannelTable,
) -> Result<Vec<f64>, IngestError> {
    let parse = |message: crate::core::problem::Problem| IngestError::RecordParse {
        path: run.file.clone(),
        run: run.id.clone(),
        format: run.format.name(),
        message,
    };
    let used = names(
        tank.forces
            .iter()
            .chain(tank.motion.iter().map(|m| &m.combination)),
    );
    let time = match &tank.time {
        Some(t) => column(table, t, run.units.time),
        None => waveform_time(table, &used).map_err(parse)?,
    };
    for n in &used {
        let len = table.get(n).map_or(0, <[f64]>::len);
        if len != time.len() {
            return Err(parse(crate::core::problem::Problem::new(
                format!(
                    "channel `{n}` holds {len} samples but the time has {}",
                    time.len()
                ),
                "map channels of one acquisition",
            )));
        }
    }
    if time.len() < 2 {
        return Err(parse("the record holds fewer than two samples".into()));
    }
    let place = |i: usize| match table.first_line {
        Some(l) => i + l,
        None => i + 1,
    };
    if let Some(i) = (1..time.len())
        .find(|&i| time[i].partial_cmp(&time[i - 1]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(IngestError::TimeNotIncreasing {
            path: run.file.clone(),
            run: run.id.clone(),
            line: place(i),
            column: tank.texts[0].clone(),
            value: time[i],
            previous: time[i - 1],
        });
    }
    Ok(time)
}

/// The names the combinations read, each once, in first use.
fn names<'a>(combos: impl Iterator<Item = &'a Combination>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in combos.flat_map(Combination::names) {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// Every combination of the run by the field that gives it.
fn roles(tank: &TankSpec) -> Vec<(String, &Combination)> {
    let mut out: Vec<(String, &Combination)> = ["X", "Y", "N"]
        .iter()
        .zip(&tank.forces)
        .map(|(r, c)| (format!("columns.{r}"), c))
        .collect();
    if let Some(t) = &tank.time {
        out.push(("columns.time".into(), t));
    }
    out.extend(
        tank.motion
            .iter()
            .map(|m| (format!("motion.{}", m.key.name()), &m.combination)),
    );
    out
}

/// Every name of `c` is a channel of the file, or the error lists them and the nearest.
fn check_names(
    run: &RunSpec,
    table: &ChannelTable,
    role: &str,
    c: &Combination,
) -> Result<(), IngestError> {
    for n in c.names() {
        if table.get(n).is_none() {
            let known: Vec<&str> = table.names.iter().map(String::as_str).collect();
            return Err(IngestError::UnknownChannel {
                path: run.file.clone(),
                run: run.id.clone(),
                name: n.to_string(),
                role: role.to_string(),
                available: known
                    .iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
                nearest: crate::core::text::nearest(n, &known)
                    .map(|s| format!("; the nearest is `{s}`"))
                    .unwrap_or_default(),
            });
        }
    }
    Ok(())
}

/// `Σ c·column`, times `scale`.
fn column(table: &ChannelTable, c: &Combination, scale: f64) -> Vec<f64> {
    let n = c
        .names()
        .filter_map(|n| table.get(n))
        .map(<[f64]>::len)
        .min()
        .unwrap_or(0);
    let mut out = vec![0.0; n];
    for (k, name) in &c.terms {
        if let Some(col) = table.get(name) {
            for (o, v) in out.iter_mut().zip(col) {
                *o += k * v;
            }
        }
    }
    for o in &mut out {
        *o *= scale;
    }
    out
}

/// The time of a TDMS record from its channels' waveform properties: every used
/// channel must have them, and the same ones.
fn waveform_time(
    table: &ChannelTable,
    used: &[&str],
) -> Result<Vec<f64>, crate::core::problem::Problem> {
    let mut first: Option<(&str, crate::ingest::formats::channel_table::Waveform, usize)> = None;
    let mut differ = Vec::new();
    for n in used {
        let i = table.index(n).expect("names checked");
        let Some(w) = table.waveform[i] else {
            return Err(crate::core::problem::Problem::new(format!("channel `{n}` has no waveform timing (wf_increment) and `columns.time` names no time channel"), "map the time channel in `columns.time`"));
        };
        match first {
            None => first = Some((n, w, table.columns[i].len())),
            Some((_, f, len)) if f == w && len == table.columns[i].len() => {}
            Some(_) => differ.push(format!(
                "`{n}` (start {} s, step {} s, {} samples)",
                w.start,
                w.increment,
                table.columns[i].len()
            )),
        }
    }
    let (name, w, len) = first.ok_or("no channel is mapped")?;
    if !differ.is_empty() {
        return Err(crate::core::problem::Problem::new(format!("the channels do not share one waveform timing: `{name}` starts at {} s with step {} s over {len} samples, but {}",
            w.start, w.increment, differ.join(", ")
        ), "map channels of one acquisition, or map a time channel in `columns.time`"));
    }
    if !(w.increment > 0.0 && w.increment.is_finite() && w.start.is_finite()) {
        return Err(format!(
            "the waveform step of `{name}` is {} s; it must be a positive number",
            w.increment
        )
        .into());
    }
    Ok((0..len).map(|i| w.start + i as f64 * w.increment).collect())
}

/// Subtracts the zero reading from X, Y and N (see [`Tare`]); a zero whose spread
/// exceeds 5 % of the run's force amplitude is noted.
fn subtract_zero(
    run: &RunSpec,
    tank: &TankSpec,
    tare: &Tare,
    time: &[f64],
    forces: &mut [Vec<f64>; 3],
    warnings: &mut Vec<String>,
) -> Result<(), IngestError> {
    let zeros = match tare {
        Tare::Window(a, b) => {
            let idx: Vec<usize> = (0..time.len())
                .filter(|&i| time[i] >= *a && time[i] <= *b)
                .collect();
            if idx.len() < 2 {
                return Err(IngestError::RecordParse {
                    path: run.file.clone(),
                    run: run.id.clone(),
                    format: run.format.name(),
                    message: crate::core::problem::Problem::new(
                        format!(
                            "the tare window [{a}, {b}] s holds {} samples of the record",
                            idx.len()
                        ),
                        "give a stretch at rest inside the record",
                    ),
                });
            }
            let z =
                [0, 1, 2].map(|k| stats(&idx.iter().map(|&i| forces[k][i]).collect::<Vec<_>>()));
            vec![(0.5 * (a + b), z)]
        }
        Tare::Files { before, after } => {
            let mut out = vec![zero_file(run, tank, before)?];
            if let Some(a) = after {
                out.push(zero_file(run, tank, a)?);
            }
            out
        }
    };
    // The forces the test excites at first order: X in surge, Y and N otherwise.
    let excited = match run.motion.kind {
        crate::core::motion::TestKind::Surge => [true, false, false],
        _ => [false, true, true],
    };
    for k in 0..3 {
        let (lo, hi) = forces[k]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        for (i, f) in forces[k].iter_mut().enumerate() {
            *f -= match zeros.as_slice() {
                [(_, z)] => z[k].0,
                [(t0, z0), (t1, z1), ..] => {
                    z0[k].0 + (z1[k].0 - z0[k].0) * (time[i] - t0) / (t1 - t0)
                }
                [] => 0.0,
            };
        }
        let amplitude = 0.5 * (hi - lo);
        let spread = zeros.iter().map(|(_, z)| z[k].1).fold(0.0, f64::max);
        if excited[k] && amplitude > 0.0 && spread > 0.05 * amplitude {
            warnings.push(format!(
                "the zero reading of {} spreads by {} (standard deviation, SI) against a force amplitude of {} in the run (more than 5 %): the model was not at rest, or the channel is noisy",
                ["X", "Y", "N"][k],
                crate::core::text::num(spread),
                crate::core::text::num(amplitude)
            ));
        }
    }
    Ok(())
}

/// Mean and standard deviation.
fn stats(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// A zero file's time midpoint and each force's mean and spread (SI): read with the
/// run's columns, or else with the names its `columns` map.
fn zero_file(
    run: &RunSpec,
    tank: &TankSpec,
    path: &Path,
) -> Result<(f64, [(f64, f64); 3]), IngestError> {
    let err = |message: crate::core::problem::Problem| IngestError::RecordParse {
        path: path.to_path_buf(),
        run: run.id.clone(),
        format: "zero reading",
        message,
    };
    let format = crate::ingest::formats::detection::detect_format(path)
        .map_err(|w| err(format!("the format cannot be told: {w}").into()))?;
    let mapped = &tank.mapped;
    let wanted = names(tank.forces.iter().chain(mapped).chain(tank.time.iter()));
    let wanted = Wanted {
        path,
        mat_columns: &tank.mat_columns,
        names: &wanted,
    };
    let table = format
        .channels(&run.source(), wanted)
        .map_err(|e| err(e.to_string().into()))?;
    let has = |c: &Combination| c.names().all(|n| table.get(n).is_some());
    let scales = [run.units.force, run.units.force, run.units.moment];
    let mut z = [(0.0, 0.0); 3];
    for k in 0..3 {
        let c = if has(&tank.forces[k]) {
            &tank.forces[k]
        } else if has(&mapped[k]) {
            &mapped[k]
        } else {
            let list = |c: &Combination| {
                c.names()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(err(crate::core::problem::Problem::new(format!("it has neither the run's columns for {} ({}) nor the names `columns` maps ({}); it has {}",
                ["X", "Y", "N"][k], list(&tank.forces[k]), list(&mapped[k]),
                table.names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
            ), "give a zero file with the same columns as the run")));
        };
        let v = column(&table, c, scales[k]);
        if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
            return Err(err(format!(
                "its {} values are missing or not finite",
                ["X", "Y", "N"][k]
            )
            .into()));
        }
        z[k] = stats(&v);
    }
    let mid = match &tank.time {
        Some(t) if has(t) => {
            let v = column(&table, t, run.units.time);
            0.5 * (v[0] + v[v.len() - 1])
        }
        _ if matches!(tank.tare, Some(Tare::Files { after: Some(_), .. })) => {
            let names: Vec<&str> = tank.forces.iter().flat_map(|c| c.names()).collect();
            let t = waveform_time(&table, &names).map_err(|e| err(format!("its time cannot be told ({e}), and a zero after the run is interpolated in time").into()))?;
            0.5 * (t[0] + t[t.len() - 1])
        }
        _ => 0.0,
    };
    Ok((mid, z))
}
