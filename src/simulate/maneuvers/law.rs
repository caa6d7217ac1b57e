//! What every maneuver answers ([`Maneuvering`]): its word, its description, the
//! check of its values, the command law it steers by, its duration, its measures and
//! its figures. The integrators know only the few command laws of [`Steering`]; a
//! maneuver is one of them plus its measures, so a new maneuver that steers by time
//! (the spiral, the pull-out) adds no line to the integrators.

use crate::simulate::error::SimError;
use crate::simulate::measures::Criterion;
use crate::simulate::model::ShipModel;
use crate::simulate::run::Run;
use serde::Serialize;

/// The command laws the integrators run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Steering<'a> {
    /// One rudder command \[rad\] from execute on.
    Hold(f64),
    /// Commands (t \[s\], δ \[rad\]), each held until the next; before the first, the
    /// rudder at execute.
    Table(&'a [(f64, f64)]),
    /// `angle` \[rad\] first, reversed whenever the heading is `heading` \[rad\] off the
    /// initial course on the side the rudder turns to (the zig-zag).
    Reversing {
        /// Rudder angle \[rad\] (sign gives the first side).
        angle: f64,
        /// Heading change that triggers each reversal \[rad\].
        heading: f64,
    },
    /// From rest, rudder midships, the azimuth thrusters abeam and a tunnel thruster
    /// holding the heading (the `crab` module of the simulator).
    Crab {
        /// +1 to starboard, −1 to port.
        side: f64,
        /// Period of the heading loop \[s\].
        heading_period_s: f64,
    },
}

/// The measures of one run, one variant per maneuver that measures; serialized as
/// the variant's own keys (the measure keys of `metrics.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum MeasureSet {
    /// A turning circle's (and a schedule's, measured as one).
    Turning(crate::simulate::measures::TurningMetrics),
    /// A zig-zag's.
    ZigZag(crate::simulate::measures::ZigZagMetrics),
    /// A crab's.
    Crab(crate::simulate::crab::CrabMetrics),
    /// A spiral's.
    Spiral(super::metrics::SpiralMetrics),
    /// A pull-out's.
    PullOut(super::metrics::PullOutMetrics),
}

/// What a maneuver measures on a run.
#[derive(Debug, Clone, Default)]
pub struct Measured {
    /// The measures (None when the run gives none: a crab without a holding device).
    pub set: Option<MeasureSet>,
    /// The lines for people.
    pub lines: Vec<String>,
    /// The IMO MSC.137(76) criteria the measures are judged by.
    pub criteria: Vec<Criterion>,
    /// Physics warnings about the measures (a step that did not settle, say).
    pub warnings: Vec<String>,
}

/// How a curve of a [`Figure`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// Dots (points measured at the steps).
    Points,
    /// A line.
    Line,
    /// A dashed line.
    Dashed,
}

/// One curve of a figure panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub stroke: Stroke,
}

/// A figure a maneuver is read by (beyond the track and the histories every run has):
/// its file stem, x label and panels (y label, curves).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem (`spiral` writes `spiral.svg` and `spiral.png`).
    pub stem: &'static str,
    /// x-axis label.
    pub xlabel: String,
    /// Panels, top to bottom: (y label, curves).
    pub panels: Vec<(String, Vec<Curve>)>,
}

/// A maneuver: the one place that says what it commands and how it is measured.
pub trait Maneuvering {
    /// Its word in `metrics.json` (`maneuver`) and in the options (`turning`).
    fn word(&self) -> &'static str;

    /// A short run of it, for the robustness checks that run every maneuver on every
    /// model they are fed (each phase a few seconds: a fuzzed ship's L/U0 can be
    /// anything).
    fn example() -> Self
    where
        Self: Sized;

    /// The maneuver in words, with the sign convention.
    fn describe(&self) -> String;

    /// Its values checked; whether it commands the rudder away from midships.
    ///
    /// # Errors
    /// [`SimError::Options`] for a value that cannot be run (not finite, out of range),
    /// with the fix.
    fn check(&self) -> Result<bool, SimError>;

    /// The command law it steers by.
    fn steering(&self) -> Steering<'_>;

    /// The run's duration \[s\] when the maneuver fixes it (the spiral's steps, the
    /// pull-out's holds); None: the run options' duration.
    fn duration(&self) -> Option<f64>;

    /// Whether the run is measured as a turning circle (advance, tactical and turning
    /// diameter): what Mucha's ranking and `pmm run`'s reference maneuver need.
    fn measured_as_turn(&self) -> bool;

    /// Its measures of a run.
    fn measure(&self, model: &ShipModel, run: &Run) -> Measured;

    /// The measure (its `metrics.json` key) a sensitivity study ranks this maneuver's
    /// runs by when none is named, given the reference run's measures; None: it has
    /// none of its own (a turn is ranked by Mucha's three turning parameters, a
    /// course-stable spiral has no loop to measure).
    fn ranked_by(&self, _set: &MeasureSet) -> Option<&'static str> {
        None
    }

    /// The figures it is read by, from its measures (none beyond the track and the
    /// histories for most maneuvers).
    fn figures(&self, _set: &MeasureSet, _run: &Run) -> Vec<Figure> {
        Vec::new()
    }
}

/// " (not valid: the run diverged)" for a run that diverged, else "".
pub(crate) fn not_valid(run: &Run) -> &'static str {
    if run.validity.is_valid() {
        ""
    } else {
        " (not valid: the run diverged)"
    }
}

/// A finite angle or the [`SimError::Options`] naming it.
pub(crate) fn finite_angle(x: f64, what: &str) -> Result<(), SimError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(SimError::options(
            format!("{what} is {}", crate::core::text::num(x)),
            "give a finite angle",
        ))
    }
}

/// The state (x0, y0, ψ, u, v, r, δ) at time `t` of a run: its dense output where it
/// has one, else the states interpolated linearly; None outside the run.
///
/// A time within one sample after the last state reads the last state: a run lasts a
/// whole number of output steps, so a maneuver's own end can fall just after it.
pub(crate) fn state_at(run: &Run, t: f64) -> Option<[f64; 7]> {
    let st = &run.states;
    let t = match st.as_slice() {
        [.., a, b] if t > b.t && t - b.t <= b.t - a.t => b.t,
        _ => t,
    };
    if let Some(d) = &run.dense {
        return d.at(t);
    }
    let k = st.partition_point(|s| s.t < t);
    let row = |s: &crate::simulate::model::State| [s.x0, s.y0, s.psi, s.u, s.v, s.r, s.delta];
    match k {
        0 => st.first().filter(|s| s.t == t).map(row),
        k if k >= st.len() => None,
        k => {
            let (a, b) = (row(&st[k - 1]), row(&st[k]));
            let w = (t - st[k - 1].t) / (st[k].t - st[k - 1].t);
            Some(std::array::from_fn(|i| a[i] + w * (b[i] - a[i])))
        }
    }
}

/// The state at the end `end` \[s\] of a hold of `hold` \[s\] and whether r had
/// settled by then: it changed by at most 2 % of itself plus 0.002 U0/L over the
/// hold's last quarter.
pub(crate) fn settled_at(
    run: &Run,
    model: &ShipModel,
    end: f64,
    hold: f64,
) -> Option<([f64; 7], bool)> {
    let at_end = state_at(run, end)?;
    let before = state_at(run, end - 0.25 * hold)?;
    let (r, r0) = (at_end[5], before[5]);
    let floor = 0.002 * model.u0 / model.lpp;
    Some((at_end, (r - r0).abs() <= 0.02 * r.abs() + floor))
}
