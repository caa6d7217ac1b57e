//! Mucha's ranking: the turning parameters, their weighted deviations, the reference
//! scenario, and `rank`.

use super::error::{SensitivityError, TurnFailure};
use super::options::{check_rank_options, RankOptions, Weights};
use super::targets::{ranked_rows, Target};
use crate::coefficients::{merge, CoefficientFile};
use crate::simulate::{simulate, turning_metrics, Maneuver, RunOptions, ShipModel};
use serde::Serialize;

/// The turning parameters compared (Tab. 6.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurningParameters {
    /// Advance at 90° / L.
    pub advance_l: f64,
    /// Tactical diameter (transfer at 180°) / L.
    pub tactical_l: f64,
    /// Steady turning diameter / L.
    pub turning_l: f64,
    /// Drift angle at the end of the run \[deg\].
    pub drift_deg: f64,
}

/// The weighted percentage deviations of Tab. 6.7 (`w · |P − P₀| / P₀ · 100` for
/// advance, tactical and turning diameter) and their sum, the error \[%\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Deviation {
    /// Weighted deviation of the advance \[%\].
    pub advance: f64,
    /// Weighted deviation of the tactical diameter \[%\].
    pub tactical: f64,
    /// Weighted deviation of the turning diameter \[%\].
    pub turning: f64,
    /// The sum of the three \[%\].
    pub error: f64,
}

impl Deviation {
    /// Deviations of `p` from `original`.
    pub fn between(p: &TurningParameters, original: &TurningParameters, w: &Weights) -> Self {
        let dev = |a: f64, b: f64, w: f64| w * (a - b).abs() / b.abs() * 100.0;
        let advance = dev(p.advance_l, original.advance_l, w.advance);
        let tactical = dev(p.tactical_l, original.tactical_l, w.tactical);
        let turning = dev(p.turning_l, original.turning_l, w.turning);
        Deviation {
            advance,
            tactical,
            turning,
            error: advance + tactical + turning,
        }
    }
}

/// The reference maneuver: what is simulated for every variant.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Turning circle (or a schedule measured as one).
    pub maneuver: Maneuver,
    /// Step, duration, integrator, trim, steering gear.
    pub options: RunOptions,
}

impl Scenario {
    /// The scenario of a maneuver that turns: a turning circle, or a schedule measured
    /// as one (a zig-zag has no turning circle to measure).
    ///
    /// # Errors
    /// [`SensitivityError::Options`] when the maneuver is not measured as a turning circle.
    pub fn new(maneuver: Maneuver, options: RunOptions) -> Result<Self, SensitivityError> {
        if !maneuver.logic().measured_as_turn() {
            return Err(SensitivityError::Options("the study measures a turning circle: use ⟨maneuver=turning⟩ (or a schedule that turns)".into()));
        }
        Ok(Scenario { maneuver, options })
    }

    /// Simulates a (merged) model and measures its turn.
    ///
    /// # Errors
    /// [`TurnFailure`] when the model cannot be simulated, diverges, does not turn far enough in the duration, or gives non-finite parameters.
    pub fn turning_parameters(
        &self,
        model: &CoefficientFile,
    ) -> Result<TurningParameters, TurnFailure> {
        let ship = ShipModel::from_file(model)?;
        let run = simulate(&ship, &self.maneuver, &self.options)?;
        if let Some(d) = &run.validity.diverged {
            return Err(TurnFailure::Diverged(d.clone()));
        }
        let m = turning_metrics(&run, ship.lpp, ship.u0);
        let (Some(advance_l), Some(tactical_l)) = (m.advance_l, m.tactical_diameter_l) else {
            return Err(TurnFailure::NoTurn {
                degrees: if m.advance_l.is_none() { 90 } else { 180 },
                duration_s: self.options.duration,
            });
        };
        let finite = [advance_l, tactical_l, m.turning_diameter_l, m.drift_deg];
        if finite.iter().any(|x| !x.is_finite()) {
            return Err(TurnFailure::NonFinite);
        }
        Ok(TurningParameters {
            advance_l,
            tactical_l,
            turning_l: m.turning_diameter_l,
            drift_deg: m.drift_deg,
        })
    }
}

/// One perturbed run of a ranking.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankRow {
    /// Derivative (thesis spelling).
    pub name: String,
    /// Its relative perturbation p (scaled by 1 + p).
    pub perturbation: f64,
    /// Its unperturbed nondimensional value.
    pub nd: f64,
    /// Turning parameters of the perturbed model (None: the turn failed, see `failure`).
    pub parameters: Option<TurningParameters>,
    /// Weighted deviations and error (None with a failed turn).
    pub deviation: Option<Deviation>,
    /// Error above the threshold (never for a failed turn, which is not ranked).
    pub significant: bool,
    /// Why the perturbed run has no turning parameters.
    pub failure: Option<String>,
}

/// A ranking: the reference run and the perturbed runs, largest error first, ties in
/// model order; the perturbed runs whose turn failed (diverged, or did not turn
/// through 180°) come last, unranked, with why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranking {
    /// The unperturbed run (Tab. 6.6 "original").
    pub original: TurningParameters,
    /// Weights used.
    pub weights: Weights,
    /// Threshold used \[%\].
    pub threshold: f64,
    /// The rows, ranked.
    pub rows: Vec<RankRow>,
}

/// Ranks the derivatives `terms` (all of the model when empty) of the sum of `files` by
/// Mucha's method. `progress(done, total)` is called after each run.
///
/// # Errors
/// [`SensitivityError`] when the model cannot be built, the reference maneuver fails, or the options are out of range.
pub fn rank(
    files: &[CoefficientFile],
    terms: &[Target],
    scenario: &Scenario,
    opts: &RankOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Ranking, SensitivityError> {
    check_rank_options(opts)?;
    let w = &opts.weights;
    let model = merge(files).map_err(|e| SensitivityError::Model(e.to_string()))?;
    let original = scenario
        .turning_parameters(&model)
        .map_err(SensitivityError::Reference)?;
    let row = |name: String, p: f64, nd: f64, perturbed: &CoefficientFile| {
        let (parameters, failure) = match scenario.turning_parameters(perturbed) {
            Ok(x) => (Some(x), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let deviation = parameters.map(|x| Deviation::between(&x, &original, w));
        RankRow {
            name,
            perturbation: p,
            nd,
            parameters,
            deviation,
            // A perturbed turn that fails (diverges) is named, never ranked.
            significant: deviation.is_some_and(|d| d.error > opts.threshold),
            failure,
        }
    };
    let rows = ranked_rows(
        &model,
        terms,
        (&opts.perturbations, opts.threads),
        progress,
        &row,
        |r| r.deviation.map(|d| d.error),
    );
    Ok(Ranking {
        original,
        weights: *w,
        threshold: opts.threshold,
        rows,
    })
}
