//! The plan of an MMG prior (a coefficient file with an `mmg` block, docs/mmg.md): the
//! static captive tests the component identification needs (straight and rudder runs
//! at six speeds, drift runs, drift-rudder runs) over the β and δ the maneuvers reach,
//! and the PMM runs at U0 for what static tests cannot give (sway for m′y; yaw and
//! sway-yaw at two ratios or more for the r terms and J′z). With a static campaign
//! (`static_campaign`: a manifest with a `static_table`, such as the HMRI tests), the
//! plan says which of its static tests the table already holds, and predicts the PMM
//! runs' quality on it: a Monte Carlo of the virtual PMM runs added to the measured
//! table, each identified.

use super::design::{Layout, PlannedRun, Target};
use super::error::PlanError;
use super::quality::Predicted;
use super::reach::Reach;
use super::spec::PlanSpec;
use crate::coefficients::CoefficientFile;
use crate::core::text::num_sig;
use crate::devices::mmg::MmgCovariance;
use crate::ingest::Campaign;
use serde::Serialize;
use std::path::Path;

/// Speeds of the straight and rudder runs (for t_P and the rudder's inflow ε, κ).
pub const STATIC_SPEEDS: usize = 6;

/// One planned static captive test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticTest {
    /// Run id.
    pub id: String,
    /// The test (`rudder`: β = 0, the straight runs at δ = 0 among them).
    pub kind: &'static str,
    /// Drift angle β \[deg\].
    pub beta_deg: f64,
    /// Rudder angle δ \[deg\], + to port.
    pub delta_deg: f64,
    /// Carriage speed \[m/s\].
    pub speed_ms: f64,
    /// Whether the static campaign already holds it.
    pub held: bool,
}

/// The static part of an MMG plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticPlan {
    /// |β| the drift runs reach \[deg\] (the maneuvers' largest, with the margin).
    pub beta_deg: f64,
    /// |δ| the rudder runs reach \[deg\].
    pub delta_deg: f64,
    /// The tests.
    pub tests: Vec<StaticTest>,
    /// The static campaign the plan builds on: its name and the β and δ it tested.
    pub campaign: Option<StaticCampaign>,
}

/// What a static campaign tested.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticCampaign {
    /// Its name.
    pub name: String,
    /// Its manifest.
    pub path: std::path::PathBuf,
    /// β range \[deg\].
    pub beta_deg: [f64; 2],
    /// δ range \[deg\].
    pub delta_deg: [f64; 2],
    /// Its propeller rate \[rev/s\] (the PMM runs' too).
    pub rps: Option<f64>,
}

/// Whether the plan's prior is an MMG model.
pub fn is_mmg(prior: &CoefficientFile) -> bool {
    prior.mmg.is_some()
}

/// The PMM runs an MMG identification needs: at U0 only (the MMG forces scale with U²
/// in their prime system), `amplitudes` sway and yaw runs and as many sway-yaw runs
/// (at least 2), no surge run.
pub fn layout(spec: &PlanSpec, u0: f64, t: &Target) -> Layout {
    Layout {
        speeds_ms: vec![u0],
        amplitudes: spec.amplitudes,
        combined: spec.amplitudes.max(2),
        surge: 0.0,
        sway: t.v,
        yaw: t.r,
        omega_prime: spec.omega_prime,
    }
}

fn round_to(x: f64, step: f64) -> f64 {
    (x / step).round() * step
}

/// The static tests over what the maneuvers reach: rudder runs at U0 every 5° to the
/// largest δ both ways and at five lower speeds at 0 and ± half of it; drift runs at six
/// steps to the largest β both ways; drift-rudder runs at ± half and the whole of both.
pub fn static_plan(spec: &PlanSpec, u0: f64, reach: &[Reach], t: &Target) -> StaticPlan {
    let grow = 1.0 + spec.margin;
    let beta_max = reach.iter().map(|r| r.beta_deg).fold(0.0, f64::max);
    let delta_max = reach.iter().map(|r| r.delta_deg).fold(0.0, f64::max);
    let beta = (grow * beta_max).ceil().clamp(2.0, 45.0);
    let delta = (5.0 * (grow * delta_max / 5.0).ceil()).clamp(5.0, 45.0);
    let half_d = round_to(delta / 2.0, 5.0).max(5.0);
    let half_b = round_to(beta / 2.0, 1.0).max(1.0);
    let low = (1.0 + t.du[0]).clamp(0.3, 1.0);
    let speeds: Vec<f64> = (0..STATIC_SPEEDS)
        .map(|i| {
            let f = low + (1.0 - low) * i as f64 / (STATIC_SPEEDS - 1) as f64;
            (u0 * f * 1e4).round() / 1e4
        })
        .collect();
    let mut tests = Vec::new();
    let mut add = |kind: &'static str, b: f64, d: f64, u: f64| {
        tests.push(StaticTest {
            id: format!("{}-{}", kind, tests.len() + 1),
            kind,
            beta_deg: b,
            delta_deg: d,
            speed_ms: u,
            held: false,
        });
    };
    for &u in &speeds {
        if (u - u0).abs() < 1e-9 {
            let n = (delta / 5.0).round() as i32;
            for k in -n..=n {
                add("rudder", 0.0, 5.0 * k as f64, u);
            }
        } else {
            for d in [-half_d, 0.0, half_d] {
                add("rudder", 0.0, d, u);
            }
        }
    }
    for k in 1..=6 {
        let b = round_to(beta * k as f64 / 6.0, 0.5);
        add("drift", -b, 0.0, u0);
        add("drift", b, 0.0, u0);
    }
    for b in [-beta, -half_b, half_b, beta] {
        for d in [-delta, -half_d, half_d, delta] {
            add("drift-rudder", b, d, u0);
        }
    }
    StaticPlan {
        beta_deg: beta,
        delta_deg: delta,
        tests,
        campaign: None,
    }
}

/// Marks the tests `campaign`'s static table holds and records what it tested. A test
/// is held when a run of the same kind and speed (within 3 % in its own prime system)
/// lies within half the plan's step of it (β/12 of drift, 2.5° of rudder, δ/8 of
/// drift-rudder runs, at least 1°), or when two such runs bracket it along the swept
/// angle (β of drift and drift-rudder runs, δ of rudder runs) no further apart than
/// twice the plan's step: the table samples the curve at least as densely.
pub fn hold(plan: &mut StaticPlan, campaign: &Campaign, u0: f64) {
    let runs = &campaign.static_runs;
    let u0c = campaign.reference_speed;
    let tol_beta = (plan.beta_deg / 12.0).max(1.0);
    for t in &mut plan.tests {
        let tol_delta = match t.kind {
            "drift-rudder" => (plan.delta_deg / 8.0).max(1.0),
            _ => 2.5,
        };
        // A straight run is a rudder run at 0° and a drift run at 0°.
        let like: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| {
                (r.kind.name() == t.kind
                    || (t.kind == "rudder"
                        && t.delta_deg == 0.0
                        && r.beta == 0.0
                        && r.delta == 0.0))
                    && (r.speed / u0c - t.speed_ms / u0).abs() <= 0.03
            })
            .map(|r| (r.beta.to_degrees(), r.delta.to_degrees()))
            .collect();
        let near = like.iter().any(|(b, d)| {
            (b - t.beta_deg).abs() <= tol_beta && (d - t.delta_deg).abs() <= tol_delta
        });
        // Along the swept angle: (swept, fixed) of the runs and of the test.
        let (swept, fixed, tol_fixed, gap) = if t.kind == "rudder" {
            (t.delta_deg, t.beta_deg, tol_beta, 2.0 * 2.0 * tol_delta)
        } else {
            (t.beta_deg, t.delta_deg, tol_delta, 2.0 * 2.0 * tol_beta)
        };
        let along: Vec<f64> = like
            .iter()
            .map(|&(b, d)| if t.kind == "rudder" { (d, b) } else { (b, d) })
            .filter(|(_, f)| (f - fixed).abs() <= tol_fixed)
            .map(|(s, _)| s)
            .collect();
        let below = along
            .iter()
            .filter(|s| **s <= swept)
            .fold(f64::NEG_INFINITY, |a, s| a.max(*s));
        let above = along
            .iter()
            .filter(|s| **s >= swept)
            .fold(f64::INFINITY, |a, s| a.min(*s));
        t.held = near || above - below <= gap;
    }
    let range = |f: &dyn Fn(&crate::ingest::StaticRun) -> f64| {
        runs.iter()
            .map(f)
            .fold([f64::INFINITY, f64::NEG_INFINITY], |a, x| {
                [a[0].min(x), a[1].max(x)]
            })
    };
    let mut rates: Vec<f64> = runs.iter().filter_map(|r| r.rps).collect();
    rates.sort_by(f64::total_cmp);
    plan.campaign = (!runs.is_empty()).then(|| StaticCampaign {
        name: campaign.name.clone(),
        path: campaign.path.clone(),
        beta_deg: range(&|r| r.beta.to_degrees()),
        delta_deg: range(&|r| r.delta.to_degrees()),
        rps: rates.get(rates.len() / 2).copied(),
    });
}

impl StaticPlan {
    /// The tests the static campaign does not hold.
    pub fn to_add(&self) -> impl Iterator<Item = &StaticTest> {
        self.tests.iter().filter(|t| !t.held)
    }

    /// One line for people on what the static campaign covers.
    pub fn line(&self) -> String {
        let n = self.tests.len();
        match &self.campaign {
            None => format!(
                "{n} static tests: β to ±{}°, δ to ±{}° (rudder runs at {STATIC_SPEEDS} speeds)",
                num_sig(self.beta_deg, 3),
                num_sig(self.delta_deg, 3)
            ),
            Some(c) => format!(
                "{n} static tests (β to ±{}°, δ to ±{}°); `{}` holds {} of them (β {} to {}°, δ {} to {}° tested): {} to add",
                num_sig(self.beta_deg, 3),
                num_sig(self.delta_deg, 3),
                c.name,
                n - self.to_add().count(),
                num_sig(c.beta_deg[0], 3),
                num_sig(c.beta_deg[1], 3),
                num_sig(c.delta_deg[0], 3),
                num_sig(c.delta_deg[1], 3),
                self.to_add().count()
            ),
        }
    }

    /// The tests as a run table in the HMRI table's layout (its words and columns), the
    /// force columns to fill: `add_only` keeps the tests to add.
    pub fn csv(&self, rps: f64, add_only: bool) -> String {
        let mut s = String::from("Run No.,test type,beta(deg),delta(deg),r,Speed(m/s),rps\n");
        for t in self.tests.iter().filter(|t| !add_only || !t.held) {
            let word = match t.kind {
                "drift" => "drift angle",
                "rudder" => "rudder angle",
                _ => "drift + rudder angle",
            };
            s.push_str(&format!(
                "{},{word},{},{},0,{},{}\n",
                t.id,
                num_sig(t.beta_deg, 6),
                num_sig(t.delta_deg, 6),
                num_sig(t.speed_ms, 6),
                num_sig(rps, 6)
            ));
        }
        s
    }
}

/// The static campaign as the plan's MC and campaign.json use it: its manifest with its
/// files made absolute, the PMM runs `runs` (each a JSON run) added.
///
/// # Errors
/// [`PlanError::Read`] when the manifest cannot be read.
pub fn with_runs(
    static_campaign: &Path,
    runs: Vec<serde_json::Value>,
) -> Result<serde_json::Value, PlanError> {
    let read = |message: String| PlanError::Read {
        path: static_campaign.into(),
        message,
    };
    let text = crate::core::strict::read_text(static_campaign)
        .map_err(|e| read(crate::core::strict::io_text(&e)))?;
    let mut c: serde_json::Value = serde_json::from_str(&text).map_err(|e| read(e.to_string()))?;
    let base = static_campaign
        .parent()
        .unwrap_or(Path::new("."))
        .canonicalize()
        .map_err(|e| read(crate::core::strict::io_text(&e)))?;
    let abs = |v: &mut serde_json::Value| {
        if let Some(s) = v.as_str() {
            *v = serde_json::json!(base.join(s));
        }
    };
    let st = &mut c["static_table"];
    abs(&mut st["file"]);
    abs(&mut st["mmg"]["propeller"]["open_water"]["file"]);
    abs(&mut st["mmg"]["borrow"]);
    c["allow_outside_paths"] = serde_json::json!(true);
    c["runs"] = serde_json::Value::Array(runs);
    Ok(c)
}

/// One virtual MMG campaign: the planned PMM runs of the `tested` prior (its propeller at
/// the static campaign's rate) with the stated noise, added to the static table
/// (`base`, the static campaign as [`with_runs`] gives it), and
/// identified; per MMG parameter its value and se, and the identification's joint
/// covariances (one block per step).
///
/// # Errors
/// [`PlanError::Virtual`] when the campaign cannot be written, read or identified.
pub fn one_mmg_campaign(
    spec: &PlanSpec,
    tested: &CoefficientFile,
    base: &serde_json::Value,
    runs: &[PlannedRun],
    seed: u64,
) -> Result<MmgCampaign, PlanError> {
    let fail = |message: String| PlanError::Virtual { seed, message };
    let dir = tempfile::tempdir().map_err(|e| fail(e.to_string()))?;
    let manifest = crate::identify::synth::synthesize(
        tested,
        &super::quality::synth_runs(runs),
        &super::quality::synth_options(spec, seed),
        dir.path(),
    )
    .map_err(|e| fail(e.to_string()))?;
    let synth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).map_err(|e| fail(e.to_string()))?)
            .map_err(|e| fail(e.to_string()))?;
    let mut pmm_runs = synth["runs"].as_array().cloned().unwrap_or_default();
    for r in &mut pmm_runs {
        let file = r["file"].as_str().unwrap_or_default().to_string();
        r["file"] = serde_json::json!(dir.path().join(file));
    }
    let mut c = base.clone();
    c["runs"] = serde_json::Value::Array(pmm_runs);
    let path = dir.path().join("with-static.json");
    std::fs::write(&path, c.to_string()).map_err(|e| fail(e.to_string()))?;
    let campaign =
        crate::ingest::read_campaign(&path).map_err(|e| fail(super::quality::joined(&e)))?;
    let report =
        crate::identify::identify_campaign(&campaign, &crate::identify::IdentifyOptions::default())
            .map_err(|e| fail(super::quality::joined(&e)))?;
    let fit = report
        .mmg
        .iter()
        .find(|m| m.config == spec.config)
        .ok_or_else(|| fail(format!("no MMG model of config `{}`", spec.config)))?;
    Ok(MmgCampaign {
        values: fit
            .values
            .iter()
            .filter_map(|v| v.se.map(|se| (v.name.clone(), v.value, se)))
            .collect(),
        covariance: fit.block.covariance.clone(),
    })
}

/// What one virtual MMG campaign identified.
#[derive(Debug, Clone, PartialEq)]
pub struct MmgCampaign {
    /// (covariance name, value, se) of every parameter with an se.
    pub values: Vec<(String, f64, f64)>,
    /// The joint covariances, one block per identification step.
    pub covariance: Vec<MmgCovariance>,
}

/// The mean of the campaigns' covariance blocks (the same steps in every campaign).
fn mean_blocks(results: &[MmgCampaign]) -> Vec<MmgCovariance> {
    let n = results.len() as f64;
    let Some(first) = results.first() else {
        return Vec::new();
    };
    first
        .covariance
        .iter()
        .enumerate()
        .map(|(b, block)| {
            let size = block.names.len();
            MmgCovariance {
                names: block.names.clone(),
                matrix: (0..size)
                    .map(|i| {
                        (0..size)
                            .map(|j| {
                                results
                                    .iter()
                                    .filter_map(|r| r.covariance.get(b))
                                    .map(|c| c.matrix[i][j])
                                    .sum::<f64>()
                                    / n
                            })
                            .collect()
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The prior as the plan's campaign would identify it: its MMG block in MMG's prime
/// system with each identified parameter's predicted se and the campaigns' mean joint
/// covariances, the plan's envelope as its validity.
pub fn predicted_mmg(
    prior: &CoefficientFile,
    predicted: &[Predicted],
    covariance: Vec<MmgCovariance>,
    target: &Target,
) -> Option<CoefficientFile> {
    let mut file = prior.clone();
    let draft = prior.ship.draft?;
    let mut block =
        file.mmg
            .as_ref()?
            .in_prime(crate::devices::mmg::Prime::Mmg, prior.ship.lpp, draft);
    for d in predicted {
        if let Some(p) = block.parameter_mut(&d.term) {
            *p = crate::devices::mmg::Param::full(
                p.value(),
                Some(d.se),
                "the plan's virtual campaigns",
                "plan",
            );
        }
    }
    block.covariance = covariance;
    file.mmg = Some(block);
    file.validity = Some(target.validity());
    Some(file)
}

/// The Monte Carlo of an MMG plan: per identified parameter its mean se, spread and
/// bias against the prior's value, and the campaigns' mean joint covariances.
///
/// # Errors
/// The first campaign's [`PlanError::Virtual`] that failed.
pub fn mmg_quality(
    spec: &PlanSpec,
    tested: &CoefficientFile,
    static_campaign: &Path,
    runs: &[PlannedRun],
    campaigns: usize,
    seed: u64,
    threads: usize,
) -> Result<(Vec<Predicted>, Vec<MmgCovariance>), PlanError> {
    // The static campaign is read once; each campaign adds its own runs to it.
    let base = with_runs(static_campaign, Vec::new())?;
    let results: Vec<MmgCampaign> = crate::core::parallel::map(
        campaigns,
        threads,
        &|i| one_mmg_campaign(spec, tested, &base, runs, seed + i as u64),
        &|_, _| {},
    )
    .into_iter()
    .collect::<Result<_, _>>()?;
    let Some(first) = results.first() else {
        return Ok((Vec::new(), Vec::new()));
    };
    let n = results.len() as f64;
    // The identification reports the MMG prime system; the prior's block in it.
    let block = tested.mmg.as_ref().map(|b| {
        b.in_prime(
            crate::devices::mmg::Prime::Mmg,
            tested.ship.lpp,
            tested.ship.draft.unwrap_or(f64::NAN),
        )
    });
    let predicted = first
        .values
        .iter()
        .enumerate()
        .filter_map(|(k, (name, _, _))| {
            let prior = block
                .as_ref()
                .and_then(|b| b.parameter(name))
                .map(|p| p.value())
                .filter(|v| v.is_finite())?;
            let values: Vec<f64> = results.iter().map(|r| r.values[k].1).collect();
            let mean = values.iter().sum::<f64>() / n;
            let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
            // The static steps fit the measured table, the same in every campaign: their
            // spread is rounding.
            let spread = var.sqrt();
            let spread = if spread <= 1e-9 * mean.abs().max(1e-12) {
                0.0
            } else {
                spread
            };
            Some(Predicted {
                term: name.clone(),
                prior,
                se: results.iter().map(|r| r.values[k].2).sum::<f64>() / n,
                spread,
                bias: mean - prior,
            })
        })
        .collect();
    Ok((predicted, mean_blocks(&results)))
}
