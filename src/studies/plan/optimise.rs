//! A better design for a run budget: the runs (speeds, amplitudes, ω′) that make the
//! maneuvers' headline measures (the tactical diameter of a turn, the first overshoot of
//! a zig-zag) most certain, against the naive grid of the same number of runs (one
//! amplitude per test at the facility's limits, two sway-yaw ratios, at evenly spread
//! speeds).
//!
//! **Score.** A design's predicted error of a measure m is linear: its variance
//! gᵀ Σ g, with Σ the mean covariance the identification reports over
//! [`SEARCH_CAMPAIGNS`] virtual campaigns of the design and g = ∂m/∂θ of the prior
//! (central differences), and, for each term of the prior the design cannot identify
//! (the surge-coupled terms of a single speed), the bias g θ its absence leaves. The
//! score is the sum over maneuvers of √(variance + bias²) relative to the measure.
//!
//! **Search.** Every shape of exactly the naive grid's number of runs (speeds ×
//! (3 × amplitudes + sway-yaw runs)), and in each a coordinate search over û′, v′, r′
//! and ω′ from the plan's standard values; v′ and r′ stay inside
//! `max_amplitude_factor` × the envelope (the polynomial is fitted where it is used),
//! and every run inside the facility's limits.
//!
//! **Confirmation.** Both designs are then identified over `campaigns` virtual campaigns
//! of seeds the search did not use, each identified set simulated through every
//! maneuver: the measure's root-mean-square error against the prior's, and its 95 %
//! range, are what the designs really give.

use super::design::{design_layout, Layout, PlannedRun, Target, SURGE_AMPLITUDE};
use super::error::PlanError;
use super::quality::{mean_covariance, one_campaign, Campaign, Covariance};
use super::reach::{maneuver_error, maneuver_files};
use super::spec::{Facility, PlanSpec, OMEGA_PRIME_RANGE};
use crate::coefficients::{CoefficientFile, Derivative};
use crate::core::terms::Term;
use crate::simulate::{output, simulate, ShipModel};
use serde::Serialize;

/// Virtual campaigns behind each design's score in the search.
pub const SEARCH_CAMPAIGNS: usize = 4;

/// Seeds of the confirmation start here past the plan's seed: none the search used.
pub const CONFIRM_SEED_OFFSET: u64 = 100_000;

/// One maneuver measure under one design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureError {
    /// The maneuver.
    pub maneuver: String,
    /// The measure's key in `metrics.json`.
    pub measure: String,
    /// Its value on the prior.
    pub nominal: f64,
    /// Predicted (linear) standard error, the bias included.
    pub predicted_se: f64,
    /// The part of it that is bias: terms the design cannot identify.
    pub predicted_bias: f64,
    /// Monte Carlo: root-mean-square error of the identified sets' measure.
    pub rms_error: f64,
    /// Monte Carlo: 2.5 and 97.5 percentiles of the identified sets' measure.
    pub band: [f64; 2],
    /// Campaigns whose identified set could not be simulated through the maneuver.
    pub failed: usize,
}

/// A design and what it gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Its shape.
    pub layout: Layout,
    /// The score the search minimised.
    pub score: f64,
    /// Per maneuver, the headline measure.
    pub measures: Vec<MeasureError>,
}

/// The naive grid against the chosen design, for the same number of runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimised {
    /// The budget the plan gave.
    pub budget: usize,
    /// Runs of both designs.
    pub runs: usize,
    /// Designs the search scored.
    pub tried: usize,
    /// One amplitude per test at the facility's limits.
    pub naive: Design,
    /// The design of smallest score.
    pub chosen: Design,
}

/// ∂m/∂θ of each maneuver's headline measure, per term of the prior.
struct Sensitivity {
    maneuver: String,
    measure: String,
    nominal: f64,
    g: Vec<(Term, f64)>,
}

/// The headline measure of `files` (the hull first) through a planned maneuver, or
/// None when the run diverges or does not reach it.
fn measure_of(
    files: &[CoefficientFile],
    maneuver: &crate::simulate::Maneuver,
    opts: &crate::simulate::RunOptions,
    key: &str,
) -> Option<f64> {
    let model = ShipModel::from_files(files).ok()?;
    let run = simulate(&model, maneuver, opts).ok()?;
    if run.validity.diverged.is_some() {
        return None;
    }
    let m = output::measure(&model, maneuver, opts, &run);
    crate::studies::uncertainty::measures_of(&m)
        .into_iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v)
}

/// ∂m/∂θ of each maneuver's headline measure by central differences, over the prior's
/// terms and `also` (what a design identifies, the prior's 0 included); the step is the
/// term's sd in `steps`, else 5 % of its value.
fn sensitivities(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    also: &[(Term, f64)],
    threads: usize,
) -> Result<Vec<Sensitivity>, PlanError> {
    spec.maneuvers
        .iter()
        .map(|m| {
            let bad = maneuver_error(m);
            let key = super::reach::headline(m);
            let (files, maneuver, opts) = maneuver_files(m, prior)?;
            let nominal = measure_of(&files, &maneuver, &opts, key)
                .ok_or_else(|| bad(format!("the prior's run gives no {key}")))?;
            let mut terms: Vec<(Term, f64, f64)> = files[0]
                .derivatives
                .iter()
                .map(|(t, d)| (t.clone(), d.nd, 0.05 * d.nd.abs()))
                .collect();
            for (t, sd) in also {
                match terms.iter_mut().find(|(x, _, _)| x == t) {
                    Some(x) if *sd > 0.0 => x.2 = *sd,
                    Some(_) => {}
                    None => terms.push((t.clone(), 0.0, *sd)),
                }
            }
            terms.retain(|(_, _, h)| *h > 0.0);
            let g = crate::core::parallel::map(
                terms.len(),
                threads,
                &|i| {
                    let (term, nd, h) = (&terms[i].0, terms[i].1, terms[i].2);
                    let at = |x: f64| {
                        let mut f = files.clone();
                        f[0].derivatives.insert(term.clone(), Derivative::value(x));
                        measure_of(&f, &maneuver, &opts, key)
                    };
                    match (at(nd + h), at(nd - h)) {
                        (Some(p), Some(q)) => (p - q) / (2.0 * h),
                        _ => 0.0,
                    }
                },
                &|_, _| {},
            );
            Ok(Sensitivity {
                maneuver: m.name.clone(),
                measure: key.into(),
                nominal,
                g: terms.into_iter().map(|(t, _, _)| t).zip(g).collect(),
            })
        })
        .collect()
}

/// The naive grid of a budget: as many speeds as five runs each fit, one amplitude of
/// surge, sway and yaw at the facility's limits at the plan's ω′ (at least the
/// envelope), two sway-yaw ratios.
pub fn naive(spec: &PlanSpec, u0: f64, t: &Target, budget: usize) -> Layout {
    let l = spec.tested_lpp();
    let w = spec.omega_prime;
    let (surge, sway, yaw) = match &spec.facility {
        Facility::Tank(tank) => (
            (w * tank.surge_amplitude_max_m / l).max(SURGE_AMPLITUDE * 0.5),
            (w * tank.sway_amplitude_max_m / l).max(t.v),
            // ψ̂ at its limit, and the yaw path's excursion U r̂/ω² at the sway limit.
            (w * tank.yaw_amplitude_max_deg.to_radians())
                .min(w * w * tank.sway_amplitude_max_m / l)
                .max(t.r),
        ),
        Facility::Cfd(_) => (SURGE_AMPLITUDE, t.v, t.r),
    };
    let speeds = (budget / 5).max(1);
    Layout {
        speeds_ms: super::design::speeds(spec, u0, t, surge, speeds),
        amplitudes: 1,
        combined: 2,
        surge,
        sway,
        yaw,
        omega_prime: w,
    }
}

/// The shapes of exactly `runs` runs: (speeds, amplitudes, sway-yaw runs).
fn shapes(runs: usize, fixed_speeds: Option<usize>) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    for k in 1..=6 {
        if fixed_speeds.is_some_and(|f| f != k) {
            continue;
        }
        for n in 1..=4 {
            for c in 2..=6 {
                if k * (3 * n + c) == runs {
                    out.push((k, n, c));
                }
            }
        }
    }
    out
}

/// What one design is scored with: the runs, and the mean covariance of its virtual
/// campaigns.
struct Scored {
    score: f64,
    per: Vec<(f64, f64)>,
}

/// The linear score of a design's covariance (terms, matrix) against the sensitivities.
fn score(
    sens: &[Sensitivity],
    prior: &CoefficientFile,
    terms: &[Term],
    cov: &[Vec<f64>],
) -> Scored {
    let mut total = 0.0;
    let mut per = Vec::new();
    for s in sens {
        let g: Vec<f64> = terms
            .iter()
            .map(|t| s.g.iter().find(|(x, _)| x == t).map_or(0.0, |(_, v)| *v))
            .collect();
        let mut var = 0.0;
        for (i, gi) in g.iter().enumerate() {
            for (j, gj) in g.iter().enumerate() {
                var += gi * gj * cov[i][j];
            }
        }
        let bias: f64 =
            s.g.iter()
                .filter(|(t, _)| !terms.contains(t))
                .map(|(t, v)| v * prior.derivatives.nd_or_zero(t))
                .sum();
        let se = (var.max(0.0) + bias * bias).sqrt();
        total += se / s.nominal.abs().max(1e-9);
        per.push((se, bias));
    }
    Scored { score: total, per }
}

/// The campaigns of `runs` from `seed`, on `threads` threads.
fn campaigns(
    spec: &PlanSpec,
    tested: &CoefficientFile,
    runs: &[PlannedRun],
    count: usize,
    seed: u64,
    threads: usize,
) -> Result<Vec<Campaign>, PlanError> {
    crate::core::parallel::map(
        count,
        threads,
        &|i| one_campaign(spec, tested, runs, seed + i as u64),
        &|_, _| {},
    )
    .into_iter()
    .collect()
}

/// The search's evaluation of one layout, or None when the facility does not allow it.
struct Search<'a> {
    spec: &'a PlanSpec,
    prior: &'a CoefficientFile,
    tested: &'a CoefficientFile,
    u0: f64,
    target: &'a Target,
    sens: Vec<Sensitivity>,
    seed: u64,
    threads: usize,
    tried: usize,
}

impl Search<'_> {
    fn evaluate(&mut self, layout: &Layout) -> Result<Option<Scored>, PlanError> {
        let Some((terms, cov)) = self.covariance(layout)? else {
            return Ok(None);
        };
        Ok(Some(score(&self.sens, self.prior, &terms, &cov)))
    }

    /// The mean covariance of a layout's search campaigns, or None when the facility
    /// does not allow it.
    fn covariance(&mut self, layout: &Layout) -> Result<Option<Covariance>, PlanError> {
        let Ok(runs) = design_layout(self.spec, self.u0, self.target, layout) else {
            return Ok(None);
        };
        self.tried += 1;
        let c = campaigns(
            self.spec,
            self.tested,
            &runs,
            SEARCH_CAMPAIGNS,
            self.seed,
            self.threads,
        )?;
        Ok(Some(mean_covariance(&c)))
    }

    /// A coordinate search from `start`: each of û′, v′, r′ and ω′ in turn set to the
    /// best of its levels.
    fn descend(&mut self, start: Layout) -> Result<Option<(Layout, f64)>, PlanError> {
        let Some(s) = self.evaluate(&start)? else {
            return Ok(None);
        };
        let (mut best, mut best_score) = (start, s.score);
        let t = self.target;
        let cap = self.spec.max_amplitude_factor;
        let (lo, hi) = OMEGA_PRIME_RANGE;
        for axis in 0..4 {
            let levels: Vec<f64> = match axis {
                0 => vec![0.05, 0.1, 0.2, 0.3],
                1 => [1.0, 1.25, 1.5, 2.0]
                    .iter()
                    .filter(|f| **f <= cap)
                    .map(|f| f * t.v)
                    .collect(),
                2 => [1.0, 1.25, 1.5, 2.0]
                    .iter()
                    .filter(|f| **f <= cap)
                    .map(|f| f * t.r)
                    .collect(),
                _ => [1.0, 2.0, 3.0]
                    .into_iter()
                    .filter(|w| (lo..=hi).contains(w))
                    .collect(),
            };
            for x in levels {
                let mut l = best.clone();
                match axis {
                    0 => {
                        l.surge = x;
                        let k = l.speeds_ms.len();
                        l.speeds_ms = super::design::speeds(self.spec, self.u0, t, x, k);
                        if l.speeds_ms.len() != k {
                            continue;
                        }
                    }
                    1 => l.sway = x,
                    2 => l.yaw = x,
                    _ => l.omega_prime = x,
                }
                if l == best {
                    continue;
                }
                if let Some(s) = self.evaluate(&l)? {
                    if s.score < best_score {
                        (best, best_score) = (l, s.score);
                    }
                }
            }
        }
        Ok(Some((best, best_score)))
    }
}

/// The naive grid and the best design of the same number of runs, each confirmed by a
/// Monte Carlo of `confirm` campaigns; returns them with the chosen design's runs.
///
/// # Errors
/// [`PlanError::Value`] for a budget below one naive speed (5 runs);
/// [`PlanError::Unreachable`] when the facility allows no naive grid; a virtual
/// campaign's or a maneuver's error.
#[allow(clippy::too_many_arguments)]
pub fn optimise(
    spec: &PlanSpec,
    prior: &CoefficientFile,
    tested: &CoefficientFile,
    u0: f64,
    target: &Target,
    budget: usize,
    confirm: usize,
    seed: u64,
    threads: usize,
) -> Result<(Optimised, Vec<PlannedRun>), PlanError> {
    if budget < 5 {
        return Err(PlanError::Value {
            path: spec.prior.clone(),
            key: "run_budget".into(),
            value: budget.to_string(),
            fix: "give at least 5 runs: one surge, sway and yaw run and two sway-yaw runs".into(),
        });
    }
    let naive_layout = naive(spec, u0, target, budget);
    let naive_runs = design_layout(spec, u0, target, &naive_layout)?;
    let n = naive_runs.len();
    let mut search = Search {
        spec,
        prior,
        tested,
        u0,
        target,
        sens: Vec::new(),
        seed,
        threads,
        tried: 0,
    };
    // The sensitivities over what the naive grid identifies (every surge-coupled term
    // where it spans speeds), each stepped by its sd there.
    let (terms, cov) = search
        .covariance(&naive_layout)?
        .ok_or_else(|| PlanError::Virtual {
            seed,
            message: "the naive grid's runs cannot be planned".into(),
        })?;
    let steps: Vec<(Term, f64)> = terms
        .iter()
        .enumerate()
        .map(|(i, t)| (t.clone(), cov[i][i].max(0.0).sqrt()))
        .collect();
    search.sens = sensitivities(spec, prior, &steps, threads)?;
    let naive_score = score(&search.sens, prior, &terms, &cov).score;
    let fixed = (!spec.speeds_ms.is_empty()).then_some(naive_layout.speeds_ms.len());
    let (mut best, mut best_score) = (naive_layout.clone(), naive_score);
    for (k, a, c) in shapes(n, fixed) {
        let start = Layout {
            speeds_ms: super::design::speeds(spec, u0, target, SURGE_AMPLITUDE, k),
            amplitudes: a,
            combined: c,
            surge: SURGE_AMPLITUDE,
            sway: target.v,
            yaw: target.r,
            omega_prime: spec.omega_prime,
        };
        if start.runs() != n {
            continue;
        }
        if let Some((l, s)) = search.descend(start)? {
            if s < best_score {
                (best, best_score) = (l, s);
            }
        }
    }
    let chosen_runs = design_layout(spec, u0, target, &best)?;
    let confirm_seed = seed + CONFIRM_SEED_OFFSET;
    let naive_design = confirmed(
        &search,
        naive_layout,
        naive_score,
        &naive_runs,
        confirm,
        confirm_seed,
    )?;
    let chosen = confirmed(
        &search,
        best,
        best_score,
        &chosen_runs,
        confirm,
        confirm_seed,
    )?;
    Ok((
        Optimised {
            budget,
            runs: n,
            tried: search.tried,
            naive: naive_design,
            chosen,
        },
        chosen_runs,
    ))
}

/// The prior with the identified values of one campaign: its terms, and none the
/// campaign did not identify.
fn identified(prior: &CoefficientFile, c: &Campaign) -> CoefficientFile {
    let mut f = prior.clone();
    f.covariance = None;
    f.derivatives = c
        .terms
        .iter()
        .zip(&c.nd)
        .map(|(t, nd)| (t.clone(), Derivative::value(*nd)))
        .collect();
    f
}

fn confirmed(
    search: &Search,
    layout: Layout,
    score: f64,
    runs: &[PlannedRun],
    count: usize,
    seed: u64,
) -> Result<Design, PlanError> {
    let spec = search.spec;
    let c = campaigns(spec, search.tested, runs, count, seed, search.threads)?;
    let (terms, cov) = mean_covariance(&c);
    let predicted = score_parts(search, &terms, &cov);
    let measures = spec
        .maneuvers
        .iter()
        .zip(&search.sens)
        .zip(predicted)
        .map(|((m, s), (se, bias))| {
            let values: Vec<Option<f64>> = crate::core::parallel::map(
                c.len(),
                search.threads,
                &|i| {
                    let (files, maneuver, opts) =
                        maneuver_files(m, &identified(search.prior, &c[i])).ok()?;
                    measure_of(&files, &maneuver, &opts, &s.measure)
                },
                &|_, _| {},
            );
            let mut ok: Vec<f64> = values.iter().flatten().copied().collect();
            if ok.is_empty() {
                return Err(maneuver_error(m)(format!(
                    "none of the {} identified sets of the design could be simulated through it",
                    values.len()
                )));
            }
            ok.sort_by(f64::total_cmp);
            let rms =
                (ok.iter().map(|x| (x - s.nominal).powi(2)).sum::<f64>() / ok.len() as f64).sqrt();
            let pct = |p: f64| crate::studies::uncertainty::percentile(&ok, p);
            Ok(MeasureError {
                maneuver: s.maneuver.clone(),
                measure: s.measure.clone(),
                nominal: s.nominal,
                predicted_se: se,
                predicted_bias: bias,
                rms_error: rms,
                band: [pct(2.5), pct(97.5)],
                failed: values.len() - ok.len(),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Design {
        layout,
        score,
        measures,
    })
}

fn score_parts(search: &Search, terms: &[Term], cov: &[Vec<f64>]) -> Vec<(f64, f64)> {
    score(&search.sens, search.prior, terms, cov).per
}
