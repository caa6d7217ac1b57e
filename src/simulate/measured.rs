//! Free-running records beside simulated maneuvers (`pmm simulate` given a measured record): a
//! measured maneuver read into a [`Run`], so that its measures come from the same code
//! as the simulator's.
//!
//! Two layouts are read:
//! - pmm's own `trajectory.csv` (`t, x0, y0, psi, u, v, r, delta`: SI, radians, pmm's
//!   conventions), or any CSV with those columns;
//! - the SIMMAN/HSVA `.dat` layout (`hsva-free-zigzag-20-05.dat`): four header lines,
//!   then whitespace-separated time \[s\], x0, y0 \[m\], ψ, u, v \[m/s\], p, r, δ, ...
//!   In that file ψ and δ are in degrees (ψ reaches 13 and δ ±19.98 in the 20°/5°
//!   zig-zag), and the first rudder, δ = −20°, turns the ship to starboard (ψ and y0
//!   grow), as pmm's δ < 0 does; r is taken as dψ/dt (central differences), since the
//!   file's r column does not match the heading's rate in any unit.
//!
//! `scale` λ carries a model-scale record to the ship by Froude similarity: lengths × λ,
//! times and speeds × √λ, r / √λ. Execute is the last sample before δ starts to move
//! (the first that leaves its initial value by more than 0.5°, traced back to where it
//! leaves it by more than 0.05°); the run starts there, at the origin, heading 0.

use crate::simulate::error::SimError;
use crate::simulate::maneuver::simulate;
use crate::simulate::maneuvers::Maneuver;
use crate::simulate::model::{ShipModel, State};
use crate::simulate::output;
use crate::simulate::run::{Run, RunOptions};
use crate::simulate::validity::RunValidity;
use std::path::Path;

/// A measured maneuver as a run.
#[derive(Debug, Clone)]
pub struct Measured {
    /// From execute (t = 0), in the approach's frame; `commands` holds the measured δ.
    pub run: Run,
    /// Execute in the record's own time \[s\] (scaled).
    pub execute_s: f64,
    /// The δ of the first rudder order \[rad\] (sign: its side).
    pub first_rudder: f64,
}

impl Measured {
    /// A measured maneuver from a record's states (SI, radians, pmm's signs; `path`
    /// names it in messages): from execute on, in the approach's frame, as
    /// [`read_measured`] makes it.
    ///
    /// # Errors
    /// Time that does not increase, or a rudder that never moves.
    pub fn from_states(path: &Path, states: Vec<State>) -> Result<Measured, SimError> {
        if states.len() < 3 {
            return Err(bad(path, 1, "fewer than three samples"));
        }
        from_execute(path, states)
    }

    /// The maneuver the record is measured as: the one it shows ([`Measured::maneuver`]),
    /// or the `named` one by its definitions, a turn or a zig-zag on the record's first
    /// side.
    pub fn measured_as(&self, named: Option<Maneuver>) -> Maneuver {
        let side = self.first_rudder.signum();
        match named {
            None => self.maneuver(),
            Some(Maneuver::ZigZag(crate::simulate::maneuvers::ZigZag { angle, heading })) => {
                Maneuver::ZigZag(crate::simulate::maneuvers::ZigZag {
                    angle: side * angle.abs(),
                    heading,
                })
            }
            Some(Maneuver::Turning(crate::simulate::maneuvers::Turning { angle })) => {
                Maneuver::Turning(crate::simulate::maneuvers::Turning {
                    angle: side * angle.abs(),
                })
            }
            Some(s) => s,
        }
    }

    /// The maneuver the record shows: a zig-zag when δ changes side at least once (a
    /// turning circle never reverses its rudder)
    /// (its angle the largest |δ|, its heading the heading change when the helm first
    /// moved back: the nearest multiple of 5° within 1°, else the nearest whole degree
    /// within 0.35°, else to 0.1°), else a turning
    /// circle at the largest |δ|; the side is the first rudder's.
    pub fn maneuver(&self) -> Maneuver {
        let st = &self.run.states;
        let side = self.first_rudder.signum();
        let d0 = st.first().map_or(0.0, |s| s.delta);
        let mut reversals = Vec::new();
        let mut current = side;
        for (i, s) in st.iter().enumerate() {
            let d = s.delta - d0;
            if d.abs() > 2.0 * EXECUTE_DELTA && d.signum() != current {
                current = d.signum();
                reversals.push(i);
            }
        }
        let largest = st.iter().map(|s| (s.delta - d0).abs()).fold(0.0, f64::max);
        if !reversals.is_empty() {
            // The order was given when δ left the first side: where it was last at its
            // extreme before crossing.
            let i = reversals[0];
            let start = st[..i]
                .iter()
                .rposition(|s| ((s.delta - d0).abs() - largest).abs() < 0.5f64.to_radians())
                .unwrap_or(i);
            // The heading when the helm moved; a steering gear that answers late (the
            // HSVA record: 5.5° for a 5° check) is read as the standard check, a
            // multiple of 5° within 1°.
            let seen = st[start].psi.abs().to_degrees();
            let standard = (seen / 5.0).round() * 5.0;
            // A small check (the 1° of a 5°/1° test) as the nearest whole degree within
            // 0.35°.
            let whole = seen.round();
            let heading = if (seen - standard).abs() <= 1.0 && standard > 0.0 {
                standard
            } else if (seen - whole).abs() <= 0.35 && whole > 0.0 {
                whole
            } else {
                (seen * 10.0).round() / 10.0
            }
            .to_radians();
            Maneuver::ZigZag(crate::simulate::maneuvers::ZigZag {
                angle: side * largest,
                heading,
            })
        } else {
            Maneuver::Turning(crate::simulate::maneuvers::Turning {
                angle: side * largest,
            })
        }
    }
}

/// A model on a record's rudder history, and both measured the same way.
#[derive(Debug, Clone)]
pub struct Beside {
    /// The model's run on the record's δ(t), from the record's approach.
    pub run: Run,
    /// Its measures.
    pub simulated: output::Measures,
    /// The record's measures.
    pub measured: output::Measures,
}

impl Beside {
    /// The simulated measures with the record's as `measured` (and its file as
    /// `measured_file`): what `metrics.json` holds.
    pub fn metrics(&self, file: &str) -> output::Measures {
        let mut m = self.simulated.clone();
        if let serde_json::Value::Object(o) = &mut m.metrics {
            o.insert("measured".into(), output::measures_only(&self.measured));
            o.insert("measured_file".into(), serde_json::json!(file));
        }
        m
    }

    /// The maneuver's figures with the record's curves beside the model's: in each
    /// panel the model's curves (`simulated: …`) and the record's (`measured: …`), so
    /// that a zig-zag's overshoots are read on both; a curve the two share (the check
    /// angles, the rudder the model was steered by: one label, the same ends) is drawn
    /// once.
    pub fn figures(&self) -> Vec<crate::simulate::maneuvers::Figure> {
        use crate::simulate::maneuvers::Curve;
        let same = |a: &Curve, b: &Curve| {
            let ends = |c: &Curve| {
                c.points
                    .first()
                    .zip(c.points.last())
                    .map(|(p, q)| (p.1, q.1))
            };
            a.label == b.label
                && ends(a).zip(ends(b)).is_some_and(|(x, y)| {
                    (x.0 - y.0).abs() <= 1e-9 * (1.0 + x.0.abs())
                        && (x.1 - y.1).abs() <= 1e-9 * (1.0 + x.1.abs())
                })
        };
        let mut out = self.simulated.figures.clone();
        for f in &mut out {
            let theirs = self.measured.figures.iter().find(|m| m.stem == f.stem);
            for (k, (_, curves)) in f.panels.iter_mut().enumerate() {
                let shared: Vec<_> = theirs
                    .and_then(|m| m.panels.get(k))
                    .map(|(_, m)| m.clone())
                    .unwrap_or_default();
                for c in curves.iter_mut() {
                    if !shared.iter().any(|m| same(m, c)) {
                        c.label = format!("simulated: {}", c.label);
                    }
                }
                for m in shared {
                    if !curves.iter().any(|c| same(c, &m)) {
                        curves.push(Curve {
                            label: format!("measured: {}", m.label),
                            ..m
                        });
                    }
                }
            }
        }
        out
    }
}

impl Measured {
    /// Simulates `model` on the record's rudder history (a schedule of its δ samples)
    /// from its approach (u, v, r at execute, no trim) for the record's duration, and
    /// measures both runs as `measure_as` (the maneuver whose definitions apply).
    ///
    /// # Errors
    /// [`SimError`] when the model cannot be simulated on the record's rudder history.
    pub fn beside(
        &self,
        model: &ShipModel,
        measure_as: &Maneuver,
        opts: &RunOptions,
    ) -> Result<Beside, SimError> {
        let s0 = self.run.states[0];
        let schedule: Vec<(f64, f64)> = self.run.states.iter().map(|s| (s.t, s.delta)).collect();
        let mut opts = opts.clone();
        opts.duration = self.run.states.last().map_or(opts.duration, |s| s.t);
        opts.trim = false;
        opts.initial = Some([s0.u, s0.v, s0.r]);
        let run = simulate(
            model,
            &Maneuver::Schedule(crate::simulate::maneuvers::Schedule { commands: schedule }),
            &opts,
        )?;
        let mut measured = output::measure(model, measure_as, &opts, &self.run);
        // A record is not checked against the model's envelope: its lines are measures.
        let checks = self.run.validity.messages().len().min(measured.lines.len());
        measured.lines.drain(..checks);
        Ok(Beside {
            simulated: output::measure(model, measure_as, &opts, &run),
            measured,
            run,
        })
    }
}

/// δ must leave its initial value by this much for execute \[rad\].
const EXECUTE_DELTA: f64 = 0.5 * std::f64::consts::PI / 180.0;

fn bad(path: &Path, line: usize, what: &str) -> SimError {
    SimError::options(
        format!("{}:{line}: {what}", path.display()),
        "give a free-running record as pmm's trajectory.csv (t, x0, y0, psi, u, v, r, delta) or the SIMMAN .dat layout",
    )
}

/// How a plain CSV record names and measures its columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordColumns {
    /// (pmm name, the file's column) for any of `t, x0, y0, psi, u, v, r, delta` whose
    /// column has another name.
    pub names: Vec<(String, String)>,
    /// ψ, δ in degrees and r in degrees per second (else radians).
    pub degrees: bool,
}

/// Reads a free-running record (see the module docs) at scale `scale`.
///
/// # Errors
/// [`SimError::Options`] for a scale that is not positive and finite, or a record that
/// cannot be read (a missing column, a bad cell, time that does not increase), with the
/// line and fix.
pub fn read_measured(path: &Path, scale: f64) -> Result<Measured, SimError> {
    read_measured_with(path, scale, &RecordColumns::default())
}

/// [`read_measured`] with a CSV record's own column names and angle unit.
///
/// # Errors
/// As [`read_measured`], and for a column `columns` names that the file lacks.
pub fn read_measured_with(
    path: &Path,
    scale: f64,
    columns: &RecordColumns,
) -> Result<Measured, SimError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(SimError::options(
            crate::core::text::option_is("measured_scale", crate::core::text::num(scale)),
            "give the scale λ = ship Lpp / model Lpp (> 0)",
        ));
    }
    let io = |e: std::io::Error| {
        SimError::options(
            format!(
                "{}: cannot read: {}",
                path.display(),
                crate::core::strict::io_text(&e)
            ),
            "give the path of a free-running record that exists and can be read",
        )
    };
    // A regular file only: a pipe or a device would block the reader.
    crate::core::strict::regular_file(path).map_err(io)?;
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let mut states = if is_csv {
        csv_states(path, columns)?
    } else {
        // ISO-8859-1 (the HSVA header) and UTF-8 alike: bytes above 127 only in headers.
        let bytes = std::fs::read(path).map_err(io)?;
        let text: String = bytes.iter().map(|&b| b as char).collect();
        dat_states(path, &text)?
    };
    if states.len() < 3 {
        return Err(bad(path, 1, "fewer than three samples"));
    }
    let (ls, ts) = (scale, scale.sqrt());
    for s in states.iter_mut() {
        s.t *= ts;
        s.x0 *= ls;
        s.y0 *= ls;
        s.u *= ts;
        s.v *= ts;
        s.r /= ts;
    }
    from_execute(path, states)
}

fn numbers(path: &Path, line: usize, l: &str) -> Result<Vec<f64>, SimError> {
    l.split_whitespace()
        .map(|c| match c.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(bad(
                path,
                line,
                &format!("`{}` is not a finite number", c.trim()),
            )),
        })
        .collect()
}

fn dat_states(path: &Path, text: &str) -> Result<Vec<State>, SimError> {
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate().skip(4) {
        if l.trim().is_empty() {
            continue;
        }
        let v = numbers(path, i + 1, l)?;
        if v.len() < 9 {
            return Err(bad(
                path,
                i + 1,
                &format!("{} columns, the layout has at least 9", v.len()),
            ));
        }
        out.push(State {
            t: v[0],
            x0: v[1],
            y0: v[2],
            psi: v[3].to_radians(),
            u: v[4],
            v: v[5],
            r: 0.0,
            delta: v[8].to_radians(),
        });
    }
    // r = dψ/dt.
    let n = out.len();
    for k in 0..n {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        if b > a {
            out[k].r = (out[b].psi - out[a].psi) / (out[b].t - out[a].t);
        }
    }
    Ok(out)
}

/// A CSV record, read by pmm's one CSV table reader (`ingest::read_text_table`).
fn csv_states(path: &Path, columns: &RecordColumns) -> Result<Vec<State>, SimError> {
    let names = ["t", "x0", "y0", "psi", "u", "v", "r", "delta"];
    if let Some((n, _)) = columns
        .names
        .iter()
        .find(|(n, _)| !names.contains(&n.as_str()))
    {
        return Err(SimError::options(
            format!("⟨measured_columns⟩: `{n}` is not one of t, x0, y0, psi, u, v, r, delta"),
            "name each column by one of those channels",
        ));
    }
    let table = crate::ingest::read_text_table(path)?;
    let cols: Vec<&[Option<String>]> = names
        .iter()
        .map(|n| {
            let col = columns
                .names
                .iter()
                .find(|(m, _)| m == n)
                .map_or(*n, |(_, c)| c.as_str());
            table
                .column(col)
                .ok_or_else(|| bad(path, 1, &format!("no column `{col}` (for {n})")))
        })
        .collect::<Result<_, _>>()?;
    let a = if columns.degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    (0..table.rows())
        .map(|row| {
            let g = |k: usize| -> Result<f64, SimError> {
                let c = cols[k][row].as_deref().unwrap_or("").trim();
                match c.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(bad(path, row + 2, &format!("`{c}` is not a finite number"))),
                }
            };
            Ok(State {
                t: g(0)?,
                x0: g(1)?,
                y0: g(2)?,
                psi: a * g(3)?,
                u: g(4)?,
                v: g(5)?,
                r: a * g(6)?,
                delta: a * g(7)?,
            })
        })
        .collect()
}

/// The run from execute on, in the approach's frame.
fn from_execute(path: &Path, states: Vec<State>) -> Result<Measured, SimError> {
    if states.windows(2).any(|w| w[1].t <= w[0].t) {
        return Err(bad(path, 1, "time does not increase"));
    }
    let d0 = states[0].delta;
    let Some(k) = states
        .iter()
        .position(|s| (s.delta - d0).abs() > EXECUTE_DELTA)
    else {
        return Err(SimError::options(
            format!(
                "{}: δ never moves from {}° by more than 0.5°: the record holds no maneuver",
                path.display(),
                crate::core::text::num_sig(d0.to_degrees(), 3)
            ),
            "give the record of a zig-zag or turning circle",
        ));
    };
    // Back to where δ starts to move (within the record's noise, 0.05°).
    let mut k = k;
    while k > 0 && (states[k - 1].delta - d0).abs() > 0.1 * EXECUTE_DELTA {
        k -= 1;
    }
    let e = states[k.saturating_sub(1)];
    let first_rudder = states[k..]
        .iter()
        .map(|s| s.delta - d0)
        .find(|d| d.abs() > 2.0 * EXECUTE_DELTA)
        .unwrap_or(states[k].delta - d0);
    let (sn, cs) = e.psi.sin_cos();
    let run_states: Vec<State> = states[k.saturating_sub(1)..]
        .iter()
        .map(|s| {
            let (dx, dy) = (s.x0 - e.x0, s.y0 - e.y0);
            State {
                t: s.t - e.t,
                x0: cs * dx + sn * dy,
                y0: -sn * dx + cs * dy,
                psi: s.psi - e.psi,
                ..*s
            }
        })
        .collect();
    let commands = run_states.iter().map(|s| s.delta).collect();
    Ok(Measured {
        run: Run {
            states: run_states,
            commands,
            trim: None,
            validity: RunValidity::default(),
            tunnel_settings: Vec::new(),
            dense: None,
            evaluations: 0,
        },
        execute_s: e.t,
        first_rudder,
    })
}
