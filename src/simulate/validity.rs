//! What every run is checked against: the divergence bounds and the validity envelope
//! of the coefficient files (spec §3 `validity`).

use crate::coefficients::Validity;
use crate::simulate::model::{ShipModel, State};
use serde::Serialize;

/// A run is called diverged when U/U0 exceeds this: under constant thrust a ship loses
/// speed in a turn, and even from an unbalanced approach (an untrimmed start) reaching 1.5 U0
/// would need the thrust to exceed the resistance at U0 by 125 % (resistance ∝ U²).
pub const MAX_SPEED_RATIO: f64 = 1.5;

/// A run is called diverged when the drift angle |β| exceeds this \[deg\]: the ship
/// then moves more sideways than ahead (v′ > 0.87), far outside any captive test and
/// outside what an Abkowitz expansion about straight-ahead motion describes. With a
/// low-speed hull ([`crate::devices::low_speed`]) the bound holds where the identified terms
/// carry more than half the force (w > ½).
pub const MAX_DRIFT_DEG: f64 = 60.0;

/// tan² of [`MAX_DRIFT_DEG`] (a unit test holds the two together): |β| is below the
/// bound where u > 0 and v² < tan²·u².
const TAN2_MAX_DRIFT: f64 = 3.0;

/// The most steps one run may take (duration / step); the states take 64 bytes each.
pub const MAX_STEPS: usize = 2_000_000;

/// Why a run stopped as diverged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DivergenceKind {
    /// A state became infinite or not a number.
    NonFinite,
    /// U/U0 exceeded [`MAX_SPEED_RATIO`].
    Speed,
    /// |β| exceeded [`MAX_DRIFT_DEG`].
    Drift,
    /// The adaptive integrator's step fell below its floor: the forces jump with the
    /// state (`step-collapse`).
    StepCollapse,
}

/// A diverged run: where and why it stopped. Its measures are not valid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Why.
    pub kind: DivergenceKind,
    /// Time of the state that crossed the bound \[s\].
    pub t_s: f64,
    /// The value that crossed it (U/U0, |β| in degrees; not a number for `non-finite`).
    pub value: Option<f64>,
    /// The bound.
    pub bound: Option<f64>,
    /// What it means, for people.
    pub message: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// A run's excursion outside the validity envelope of one variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Excursion {
    /// `u` (Δu′), `v` (v′), `r` (r′) or `d` (δ \[rad\]), as in spec §3 `validity`, or
    /// `U` (ship speed \[m/s\]) against the tunnel thrusters' speed tables, `J` against
    /// the azimuth thrusters' open-water tables, `bR` (β_R \[deg\]) against the MMG
    /// rudder's flow-straightening tests.
    pub variable: &'static str,
    /// The range the tests covered.
    pub tested: [f64; 2],
    /// First time outside it \[s\].
    pub from_s: f64,
    /// The value furthest outside.
    pub peak: f64,
    /// |peak| over the tested limit on its side (None when the tests held it at zero).
    pub ratio: Option<f64>,
    /// Share of the run's states outside the range (0–1).
    pub share: f64,
    /// What it means, for people.
    pub message: String,
}

/// What the simulator checks a run against, and what it found.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunValidity {
    /// The run stopped as diverged (None: it did not).
    pub diverged: Option<Divergence>,
    /// Excursions outside the identification's envelope, per variable.
    pub envelope: Vec<Excursion>,
    /// Share of the run's states outside the envelope in any variable (0–1).
    pub share_outside: f64,
    /// Whether the model carried an envelope to check against.
    pub envelope_known: bool,
    /// Where a low-speed hull carried the forces (None: the model has none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub low_speed: Option<LowSpeedUse>,
}

/// How much of a run the low-speed hull carried ([`crate::devices::low_speed`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LowSpeedUse {
    /// Share of the states on the low-speed model alone (u ≤ u_a) (0–1).
    pub share_low_speed: f64,
    /// Share in the handover band (u_a < u < u_b) (0–1).
    pub share_handover: f64,
    /// Share of the states with a tunnel thruster working while the ship moves more
    /// sideways than ahead (|v| > |u|): the sway's inflow into the tunnel is not
    /// modelled there (0–1).
    pub share_tunnel_sideways: f64,
    /// What it means, for people.
    pub message: String,
}

impl RunValidity {
    /// True when the run did not diverge (its measures may be used).
    pub fn is_valid(&self) -> bool {
        self.diverged.is_none()
    }

    /// One line per finding, for people (empty when there is none).
    pub fn messages(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(d) = &self.diverged {
            out.push(format!(
                "DIVERGED: {d}; the run stops there and its measures are not valid"
            ));
        }
        for e in &self.envelope {
            out.push(format!("outside the tested motion: {}", e.message));
        }
        if let Some(l) = &self.low_speed {
            out.push(l.message.clone());
        }
        if !self.envelope_known {
            out.push("no validity envelope in the coefficient files: the run is not checked against the motion the derivatives were identified from".into());
        }
        out
    }
}

/// What an envelope range bounds, decided once from its key (the per-sample check
/// then compares no strings).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Bound {
    /// Δu′, v′, r′, δ: the identified terms' envelope.
    U,
    V,
    R,
    D,
    /// The tunnel thrusters' ship speed.
    Speed,
    /// The azimuth thrusters' advance ratio.
    J,
    /// The MMG rudder's β_R.
    BetaR,
}

impl Bound {
    fn of(key: &str) -> Bound {
        match key {
            "u" => Bound::U,
            "v" => Bound::V,
            "r" => Bound::R,
            "U" => Bound::Speed,
            "J" => Bound::J,
            "bR" => Bound::BetaR,
            _ => Bound::D,
        }
    }
}

/// How far y lies outside [lo, hi] (where it is outside; the side it lies on).
fn dist(y: f64, [lo, hi]: [f64; 2]) -> f64 {
    if y < lo {
        lo - y
    } else {
        y - hi
    }
}

/// One range of the envelope: its key, the tested range, what it bounds, and the range
/// widened by its tolerance (a value inside is inside the envelope).
struct Range {
    key: &'static str,
    tested: [f64; 2],
    bound: Bound,
    accept: [f64; 2],
}

impl Range {
    fn new((key, [lo, hi]): (&'static str, [f64; 2])) -> Range {
        // A step past a bound by 1e-4 of the range (a rudder's brief push ahead at
        // execute) is not a motion the tests missed.
        let tol = 1e-9 * lo.abs().max(hi.abs()).max(1e-12) + 1e-4 * (hi - lo);
        Range {
            key,
            tested: [lo, hi],
            bound: Bound::of(key),
            accept: [lo - tol, hi + tol],
        }
    }
}

/// Tracks a run against the envelope.
pub(super) struct EnvelopeTracker {
    ranges: Vec<Range>,
    first: Vec<Option<f64>>,
    peak: Vec<f64>,
    outside: Vec<usize>,
    any_outside: usize,
    states: usize,
    /// States on the low-speed model alone, in the handover, with a tunnel thruster
    /// working sideways (None without a low-speed hull).
    low: Option<[usize; 3]>,
    /// The speed the primes are made with: "U0" (the file's fixed speed) or "U" (the
    /// instantaneous √(u² + v²)), for Δu′ and for v′ and r′.
    basis: [&'static str; 2],
}

impl EnvelopeTracker {
    pub(super) fn new(v: Option<&Validity>, model: &ShipModel) -> Self {
        let mut ranges: Vec<(&'static str, [f64; 2])> = v
            .map(|v| {
                v.ranges()
                    .into_iter()
                    .filter_map(|(k, r)| r.map(|r| (k, r)))
                    .collect()
            })
            .unwrap_or_default();
        // The ship speeds the tunnel thrusters' tables cover (all of them).
        if let Some(r) = common_range(model.tunnels.iter().filter_map(|(t, _)| t.speed_range())) {
            ranges.push(("U", r));
        }
        // The advance ratios the azimuth thrusters' open-water tables cover.
        if model.low_speed.is_some() {
            let tables = model
                .thrusters
                .iter()
                .filter_map(|t| Some([t.open_water.first()?[0], t.open_water.last()?[0]]));
            if let Some(r) = common_range(tables) {
                ranges.push(("J", r));
            }
        }
        // The β_R the MMG rudder's flow straightening was identified over.
        if let Some(r) = model
            .mmg
            .as_ref()
            .and_then(|m| m.block.rudder.beta_r_range_deg)
        {
            ranges.push(("bR", r));
        }
        let n = ranges.len();
        EnvelopeTracker {
            ranges: ranges.into_iter().map(Range::new).collect(),
            first: vec![None; n],
            peak: vec![0.0; n],
            outside: vec![0; n],
            any_outside: 0,
            states: 0,
            low: model.low_speed.as_ref().map(|_| [0; 3]),
            basis: {
                let du = match model.scaling {
                    crate::coefficients::SpeedScaling::Fixed => "U0",
                    crate::coefficients::SpeedScaling::Instantaneous => "U",
                };
                [du, if model.mmg.is_some() { "U" } else { du }]
            },
        }
    }

    pub(super) fn observe(&mut self, model: &ShipModel, s: &State) {
        self.states += 1;
        let us = model.prime_speed(s.u, s.v);
        // The MMG hull's v′ and r′ (and so its tested ranges) use the instantaneous
        // speed U = √(u² + v²), whatever the file's speed scaling says of its (empty)
        // Abkowitz part, and so does its β_R; Δu′ stays the tested speeds' range,
        // (U − U0)/U0.
        let us_vr = if model.mmg.is_some() {
            (s.u * s.u + s.v * s.v).sqrt()
        } else {
            us
        };
        let w = model.hull_weight(s.u);
        if let Some(low) = &mut self.low {
            if w == 0.0 {
                low[0] += 1;
            } else if w < 1.0 {
                low[1] += 1;
            }
            let working = (0..model.tunnels.len()).any(|k| model.tunnel_setting(k, s.t) != 0.0);
            if working && s.v.abs() > s.u.abs() {
                low[2] += 1;
            }
        }
        let mut any = false;
        for (i, range) in self.ranges.iter().enumerate() {
            let (tested, [a_lo, a_hi]) = (range.tested, range.accept);
            let x = match range.bound {
                // The identified terms' envelope, where they carry any force.
                Bound::U | Bound::V | Bound::R | Bound::D if w == 0.0 => continue,
                Bound::U => (s.u - model.u0) / us,
                Bound::V => s.v / us_vr,
                Bound::R => s.r * model.lpp / us_vr,
                Bound::Speed => s.u.hypot(s.v),
                Bound::J => match open_water_j(model, s, tested) {
                    Some(j) => j,
                    None => continue,
                },
                Bound::BetaR => match &model.mmg {
                    Some(m) => {
                        let bounds = m.beta_r_bounds(s.u, s.v, s.r, us_vr);
                        match bounds.map(|b| b.map(f64::to_degrees)) {
                            // Inside for certain, without the arc tangent.
                            Some([l, h]) if l >= a_lo && h <= a_hi => continue,
                            // Outside for certain, and not past the peak so far: either
                            // end of the bracket is counted as the exact value would be
                            // (outside, the peak unmoved).
                            Some([l, h])
                                if (l > a_hi || h < a_lo)
                                    && self.outside[i] > 0
                                    && dist(l, tested).max(dist(h, tested))
                                        <= dist(self.peak[i], tested) =>
                            {
                                h
                            }
                            _ => m.beta_r(s.u, s.v, s.r, us_vr).to_degrees(),
                        }
                    }
                    None => continue,
                },
                Bound::D => s.delta,
            };
            if x < a_lo || x > a_hi {
                any = true;
                self.outside[i] += 1;
                self.first[i].get_or_insert(s.t);
                if self.outside[i] == 1 || dist(x, tested) > dist(self.peak[i], tested) {
                    self.peak[i] = x;
                }
            }
        }
        if any {
            self.any_outside += 1;
        }
    }

    pub(super) fn finish(self, diverged: Option<Divergence>) -> RunValidity {
        let n = self.states.max(1) as f64;
        let mut envelope = Vec::new();
        for (
            i,
            Range {
                key: k,
                tested: range,
                ..
            },
        ) in self.ranges.iter().enumerate()
        {
            let Some(from) = self.first[i] else { continue };
            let peak = self.peak[i];
            let limit = if peak < range[0] { range[0] } else { range[1] };
            let ratio = (limit != 0.0).then(|| (peak / limit).abs());
            let share = self.outside[i] as f64 / n;
            let [du, vr] = self.basis;
            let primes = [
                format!("Δu′ = (u − U0)/{du}"),
                format!("v′ = v/{vr}"),
                format!("r′ = rL/{vr}"),
            ];
            let label = match *k {
                "u" => primes[0].as_str(),
                "v" => primes[1].as_str(),
                "r" => primes[2].as_str(),
                "U" => "U [m/s] (the tunnel thruster's speed table)",
                "J" => "J (the azimuth thrusters' open-water table)",
                "bR" => "β_R [deg] (the MMG rudder's flow straightening, γ_R)",
                _ => "δ [rad]",
            };
            let how = match ratio {
                Some(q) => format!(
                    "{label} reaches {}, {}× the tested bound {}",
                    crate::core::text::num_sig(peak, 3),
                    crate::core::text::num_sig(q, 2),
                    crate::core::text::num_sig(limit, 3)
                ),
                None => format!(
                    "{label} reaches {}, where the tests held it at 0",
                    crate::core::text::num_sig(peak, 3)
                ),
            };
            envelope.push(Excursion {
                variable: k,
                tested: *range,
                from_s: from,
                peak,
                ratio,
                share,
                message: format!(
                    "{how} (tested {} to {}), from t = {} s; {} % of the run outside",
                    crate::core::text::num_sig(range[0], 3),
                    crate::core::text::num_sig(range[1], 3),
                    crate::core::text::fixed(from, 1),
                    crate::core::text::fixed(share * 100.0, 0)
                ),
            });
        }
        RunValidity {
            diverged,
            share_outside: self.any_outside as f64 / n,
            envelope_known: self.ranges.iter().any(|r| r.key != "U" && r.key != "J"),
            envelope,
            low_speed: self
                .low
                .map(|[low, band, side]| low_speed_use(low, band, side, n)),
        }
    }
}

/// The range that all of `tables`' ranges cover (their intersection; None without a
/// table).
fn common_range(tables: impl Iterator<Item = [f64; 2]>) -> Option<[f64; 2]> {
    tables.reduce(|a, b| [a[0].max(b[0]), a[1].min(b[1])])
}

/// The advance ratio of the working azimuth thruster furthest outside `range` (the
/// first inside it when none is outside), where the open-water thrust carries force.
fn open_water_j(model: &ShipModel, s: &State, [lo, hi]: [f64; 2]) -> Option<f64> {
    let out = |j: f64| (lo - j).max(j - hi);
    (0..model.thrusters.len())
        .filter_map(|k| {
            let st = model.thruster_state(k, s.u, s.v, s.r, s.delta, 0.0);
            let working = model.thrusters[k].mode != crate::coefficients::ThrusterMode::Off;
            st.open_water.filter(|_| working).map(|o| o.advance_ratio)
        })
        .max_by(|a, b| out(*a).total_cmp(&out(*b)))
}

fn low_speed_use(low: usize, band: usize, side: usize, n: f64) -> LowSpeedUse {
    let pct = |k: usize| crate::core::text::fixed(k as f64 / n * 100.0, 0);
    let mut message = format!(
        "low-speed hull: {} % of the run on the cross-flow model alone, {} % in the handover to the identified derivatives; its drag coefficient and resistance are the file's, not identified here",
        pct(low),
        pct(band)
    );
    if band > 0 {
        message.push_str(
            "; in the handover the forces blend two models, neither tested at those speeds",
        );
    }
    if side > 0 {
        message.push_str(&format!(
            "; for {} % of the run a tunnel thruster works while the ship moves more sideways than ahead: the sway's inflow into its tunnel is not modelled (its force is the bollard force times its speed table's factor at the ship's speed)",
            pct(side)
        ));
    }
    LowSpeedUse {
        share_low_speed: low as f64 / n,
        share_handover: band as f64 / n,
        share_tunnel_sideways: side as f64 / n,
        message,
    }
}

/// Whether a state crosses a divergence bound.
pub(super) fn divergence(model: &ShipModel, s: &State) -> Option<Divergence> {
    // Most states are far inside both bounds: U/U0 well below 1.5 and |β| below 60°
    // (u > 0 and v² < tan² u²), which needs no root or arctangent to tell.
    let (u2, v2) = (s.u * s.u, s.v * s.v);
    let bound = MAX_SPEED_RATIO * model.u0;
    if u2 + v2 < 0.99 * bound * bound && s.u > 0.0 && TAN2_MAX_DRIFT * u2 > 1.01 * v2 {
        return None;
    }
    let ratio = s.speed() / model.u0;
    if ratio > MAX_SPEED_RATIO {
        return Some(Divergence {
            kind: DivergenceKind::Speed,
            t_s: s.t,
            value: Some(ratio),
            bound: Some(MAX_SPEED_RATIO),
            message: format!(
                "U/U0 reaches {} at t = {} s, above the bound {MAX_SPEED_RATIO}: a ship under constant thrust does not gain speed in a turn; the model's X balance or its derivatives are wrong for this motion",
                crate::core::text::num_sig(ratio, 3),
                crate::core::text::fixed(s.t, 1)
            ),
        });
    }
    let drift = s.drift().to_degrees().abs();
    // The bound is the identified terms' (an expansion about straight-ahead motion);
    // where a low-speed hull carries most of the force, large drift is its domain.
    if drift > MAX_DRIFT_DEG && model.hull_weight(s.u) > 0.5 {
        return Some(Divergence {
            kind: DivergenceKind::Drift,
            t_s: s.t,
            value: Some(drift),
            bound: Some(MAX_DRIFT_DEG),
            message: format!(
                "the drift angle reaches {}° at t = {} s, beyond the bound {MAX_DRIFT_DEG}°: the ship moves more sideways than ahead, which no captive test covered",
                crate::core::text::num_sig(drift, 3),
                crate::core::text::fixed(s.t, 1)
            ),
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::{MAX_DRIFT_DEG, TAN2_MAX_DRIFT};

    #[test]
    fn the_drift_prefilter_is_the_bound() {
        let t = MAX_DRIFT_DEG.to_radians().tan();
        assert!((t * t - TAN2_MAX_DRIFT).abs() < 1e-12);
    }
}
