//! `pmm plan --check CAMPAIGN.json`: which of the plan's maneuvers an existing campaign
//! covers, variable by variable, and which of the planned runs it lacks.

use super::design::PlannedRun;
use super::make::Plan;
use crate::core::motion::{same_speed, TestKind};
use crate::core::text::num_sig;
use crate::ingest::Campaign;
use serde::Serialize;

/// One variable of one maneuver against the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coverage {
    /// `Δu′`, `v′` or `r′` (prime system of the campaign's reference speed).
    pub variable: &'static str,
    /// What the maneuver reaches (Δu′: its lowest).
    pub reached: f64,
    /// What the campaign's runs tested.
    pub tested: [f64; 2],
    /// Inside.
    pub covered: bool,
}

/// One maneuver against the campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManeuverCoverage {
    /// The maneuver.
    pub maneuver: String,
    /// Per variable.
    pub variables: Vec<Coverage>,
}

impl ManeuverCoverage {
    /// Whether every variable is inside what the campaign tested.
    pub fn covered(&self) -> bool {
        self.variables.iter().all(|v| v.covered)
    }

    /// One line for people.
    pub fn line(&self) -> String {
        let gaps: Vec<String> = self
            .variables
            .iter()
            .filter(|v| !v.covered)
            .map(|v| {
                let edge = if v.reached < 0.0 {
                    v.tested[0]
                } else {
                    v.tested[1]
                };
                let times = if edge != 0.0 {
                    format!(
                        ", {}× the tested {}",
                        num_sig(v.reached / edge, 2),
                        num_sig(edge, 3)
                    )
                } else {
                    ", where the campaign held it at 0".into()
                };
                format!("{} reaches {}{times}", v.variable, num_sig(v.reached, 3))
            })
            .collect();
        if gaps.is_empty() {
            format!("{}: covered", self.maneuver)
        } else {
            format!("{}: not covered: {}", self.maneuver, gaps.join("; "))
        }
    }
}

/// The check of a campaign against a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The campaign's name.
    pub campaign: String,
    /// Per maneuver.
    pub maneuvers: Vec<ManeuverCoverage>,
    /// The planned runs whose amplitude the campaign lacks at their speed.
    pub add: Vec<PlannedRun>,
}

impl Check {
    /// The largest v′ and r′ the campaign tested (the box of the envelope figure).
    pub fn tested_box(&self) -> Option<(f64, f64)> {
        let vars = &self.maneuvers.first()?.variables;
        let edge = |name: &str| {
            vars.iter()
                .find(|v| v.variable == name)
                .map(|v| v.tested[1])
        };
        Some((edge("v′")?, edge("r′ = rL/U0")?))
    }
}

/// The runs of `campaign` that `plan` speaks of: its configuration's, or all.
fn runs_of<'a>(plan: &Plan, campaign: &'a Campaign) -> Vec<&'a crate::ingest::RunSpec> {
    let mine: Vec<_> = campaign
        .runs
        .iter()
        .filter(|r| r.config == plan.spec.config)
        .collect();
    if mine.is_empty() {
        campaign.runs.iter().collect()
    } else {
        mine
    }
}

/// The amplitude of a run in the prime system of U0: û′ for surge, v̂′ for sway, r̂′
/// for yaw and sway-yaw.
fn prime_amplitude(test: TestKind, amp: [f64; 3], u0: f64, l: f64) -> f64 {
    match test {
        TestKind::Surge => amp[0].abs() / u0,
        TestKind::Sway => amp[1].abs() / u0,
        TestKind::Yaw | TestKind::SwayYaw => amp[2].abs() * l / u0,
    }
}

/// Checks `campaign` against `plan`.
pub fn check(plan: &Plan, campaign: &Campaign) -> Check {
    // The campaign in its own prime system (its tested body and U0), the plan in its.
    let u0 = campaign.reference_speed;
    let l = campaign.ship.lpp;
    let (pu0, pl) = (plan.u0, plan.spec.tested_lpp());
    let runs = runs_of(plan, campaign);
    let (mut du, mut v, mut r) = ([0.0f64; 2], 0.0f64, 0.0f64);
    for run in &runs {
        let m = &run.motion;
        let d = (m.speed - u0) / u0;
        let a = m.u_amp.abs() / u0;
        du = [du[0].min(d - a), du[1].max(d + a)];
        v = v.max(m.v_amp.abs() / u0);
        r = r.max(m.r_amp.abs() * l / u0);
    }
    let maneuvers = plan
        .reach
        .iter()
        .map(|x| ManeuverCoverage {
            maneuver: x.maneuver.clone(),
            variables: vec![
                Coverage {
                    variable: "Δu′",
                    reached: x.du[0],
                    tested: du,
                    covered: x.du[0] >= du[0] - 1e-12,
                },
                Coverage {
                    variable: "v′",
                    reached: x.v,
                    tested: [-v, v],
                    covered: x.v <= v + 1e-12,
                },
                Coverage {
                    variable: "r′ = rL/U0",
                    reached: x.r,
                    tested: [-r, r],
                    covered: x.r <= r + 1e-12,
                },
            ],
        })
        .collect();
    let add = plan
        .runs
        .iter()
        .filter(|p| {
            let want = prime_amplitude(p.test, p.amplitude, pu0, pl);
            !runs.iter().any(|c| {
                let m = &c.motion;
                m.kind == p.test
                    && same_speed(m.speed / u0, p.speed_ms / pu0)
                    && prime_amplitude(m.kind, [m.u_amp, m.v_amp, m.r_amp], u0, l)
                        >= want * (1.0 - 1e-9)
            })
        })
        .cloned()
        .collect();
    Check {
        campaign: campaign.name.clone(),
        maneuvers,
        add,
    }
}
