//! What `pmm plan` writes: `campaign.json` (the manifest of the planned runs, ready for
//! `pmm identify` once the records exist), `runs.csv` (the layout `pmm synth --plan`
//! reads), `motions/{openfoam,starccm,cfx,carriage}/<run>.*`, `plan.json` and `plan.md`.

use super::design::PlannedRun;
use super::error::PlanError;
use super::make::Plan;
use super::motions::{self, Sampling};
use super::spec::{Facility, PlanSpec, Solver};
use crate::core::text::num_sig;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn put(path: &Path, text: &str) -> Result<(), PlanError> {
    let err = |e: std::io::Error| PlanError::Write {
        path: path.into(),
        message: crate::core::strict::io_text(&e),
    };
    crate::core::output::claim(path).map_err(err)?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    std::fs::write(path, text).map_err(|e| {
        crate::core::output::failed(path, &e.to_string());
        err(e)
    })
}

/// The manifest of the planned runs (spec §2): CSV records `records/<run>.csv` with the
/// columns time, X, Y, N, phase zero at t = 0, the analysed periods last. A tank's
/// records are in ship axes; a CFD run's are the solver's forces in the z-up axes of its
/// motion file (x forward, y to port) with the moment about the solver origin, which
/// `frame: solver` and `axes` convert (spec §2).
pub fn campaign(spec: &PlanSpec, u0: f64, runs: &[PlannedRun]) -> serde_json::Value {
    let runs = run_entries(spec, runs);
    let mut manifest = json!({
        "name": spec.name,
        "ship": spec.ship,
        "reference_speed": u0,
        "runs": runs,
    });
    if let Some(m) = &spec.model {
        let mut model = serde_json::to_value(m).unwrap_or_default();
        model["lpp"] = json!(spec.tested_lpp());
        if let Some(o) = model.as_object_mut() {
            o.remove("scale");
        }
        manifest["model"] = model;
    }
    manifest
}

/// The plan's `campaign.json`: [`campaign`], or for an MMG prior with a static campaign
/// that campaign's table with the planned runs added.
///
/// # Errors
/// [`PlanError::Read`] when the static campaign cannot be read.
pub fn manifest(plan: &Plan) -> Result<serde_json::Value, PlanError> {
    match (&plan.statics, &plan.spec.static_campaign) {
        (Some(_), Some(path)) => super::mmg::with_runs(path, run_entries(&plan.spec, &plan.runs)),
        _ => Ok(campaign(&plan.spec, plan.u0, &plan.runs)),
    }
}

/// The manifest's entries of the planned runs (spec §2).
pub fn run_entries(spec: &PlanSpec, runs: &[PlannedRun]) -> Vec<serde_json::Value> {
    let cfd = matches!(spec.facility, Facility::Cfd(_));
    let solver = match &spec.facility {
        Facility::Cfd(c) => c.solver,
        Facility::Tank(_) => None,
    };
    runs.iter()
        .map(|r| {
            let mut amp = serde_json::Map::new();
            for (k, name) in ["u", "v", "r"].iter().enumerate() {
                if r.amplitude[k] != 0.0 {
                    amp.insert((*name).into(), json!(r.amplitude[k]));
                }
            }
            let mut run = json!({
                "id": r.id,
                "config": spec.config,
                "test": r.test.as_str(),
                "speed": r.speed_ms,
                "omega": r.omega_rads,
                "amplitude": amp,
                "file": format!("records/{}.csv", r.id),
                "format": "csv",
                "columns": {"time": "time", "X": "X", "Y": "Y", "N": "N"},
                "frame": if cfd { "solver" } else { "ship" },
                "periods": r.periods[2],
            });
            match solver {
                Some(Solver::OpenFoam) => {
                    run["file"] = json!(format!("postProcessing/forces/{}", r.id));
                    run["format"] = json!("openfoam");
                    if let Some(o) = run.as_object_mut() {
                        o.remove("columns");
                    }
                }
                Some(Solver::StarCcm) => {
                    run["format"] = json!("starccm");
                    run["columns"] =
                        json!({"X": "Fx Monitor", "Y": "Fy Monitor", "N": "Mz Monitor"});
                }
                Some(Solver::Cfx) => {
                    run["file"] = json!(format!("records/{}-mon.csv", r.id));
                    run["format"] = json!("cfx");
                    run["columns"] =
                        json!({"time": "Time", "X": "Force X", "Y": "Force Y", "N": "Torque Z"});
                }
                None => {}
            }
            if cfd {
                run["axes"] = json!({"x": "x", "y": "-y", "z": "-z"});
            }
            run
        })
        .collect()
}

/// The plan as `pmm synth --plan` reads it.
pub fn runs_csv(runs: &[PlannedRun]) -> String {
    let mut out = String::from("id,test,speed_ms,u_amp_ms,v_amp_ms,r_amp_degps,omega_rads\n");
    for r in runs {
        let _ = writeln!(
            out,
            "{},{},{:?},{:?},{:?},{:?},{:?}",
            r.id,
            r.test,
            r.speed_ms,
            r.amplitude[0],
            r.amplitude[1],
            r.amplitude[2].to_degrees(),
            r.omega_rads
        );
    }
    out
}

/// The motion tables' sampling of a run: the facility's steps per period for CFD, 200
/// otherwise.
pub fn sampling(spec: &PlanSpec, r: &PlannedRun) -> Sampling {
    let per_period = match &spec.facility {
        Facility::Cfd(c) => c.steps_per_period,
        Facility::Tank(_) => 200,
    };
    Sampling {
        per_period,
        periods: r.periods.iter().sum(),
        ramp_periods: r.periods[0],
    }
}

/// The plan's summary for people (Markdown).
pub fn markdown(plan: &Plan) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Plan: {}\n", plan.spec.name);
    let t = &plan.target;
    let _ = writeln!(
        s,
        "The envelope to cover (prime system of U0 = {} m/s, with a {} % margin): Δu′ {} to {}, |v′| ≤ {}, |r′| = |r|L/U0 ≤ {}.\n",
        num_sig(plan.u0, 4),
        num_sig(100.0 * plan.spec.margin, 3),
        num_sig(t.du[0], 3),
        num_sig(t.du[1], 3),
        num_sig(t.v, 3),
        num_sig(t.r, 3)
    );
    s.push_str("| maneuver | Δu′ | v′ | r′ = rL/U0 | β [deg] | δ [deg] | prior's run |\n|---|---:|---:|---:|---:|---:|---|\n");
    for r in &plan.reach {
        let _ = writeln!(
            s,
            "| {} | {} to {} | {} | {} | {} | {} | {} |",
            r.maneuver,
            num_sig(r.du[0], 3),
            num_sig(r.du[1], 3),
            num_sig(r.v, 3),
            num_sig(r.r, 3),
            num_sig(r.beta_deg, 3),
            num_sig(r.delta_deg, 3),
            if r.valid { "valid" } else { "diverged" }
        );
    }
    s.push_str("\n| run | test | U [m/s] | ω′ | û [m/s] | v̂ [m/s] | r̂ [deg/s] | ŷ [m] | ψ̂ [deg] | periods | duration [s] | note |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---|\n");
    for r in &plan.runs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {}+{}+{} | {} | {} |",
            r.id,
            r.test,
            num_sig(r.speed_ms, 3),
            num_sig(r.omega_prime, 3),
            num_sig(r.amplitude[0], 3),
            num_sig(r.amplitude[1], 3),
            num_sig(r.amplitude[2].to_degrees(), 3),
            num_sig(r.displacement[1], 3),
            num_sig(r.displacement[2], 3),
            r.periods[0],
            r.periods[1],
            r.periods[2],
            num_sig(r.duration_s, 4),
            r.compromises.join("; ")
        );
    }
    let _ = writeln!(s, "\n{}", plan.cost_line());
    if let Some(st) = &plan.statics {
        static_markdown(&mut s, st);
    }
    if let (Some(o), Some(q)) = (&plan.optimised, &plan.quality) {
        s.push_str(&o.markdown(q.campaigns));
    }
    if let Some(q) = &plan.quality {
        let _ = writeln!(
            s,
            "\nPredicted quality ({} virtual campaigns, seeds {} to {}, noise {}):\n",
            q.campaigns,
            q.seed,
            q.seed + q.campaigns.saturating_sub(1) as u64,
            plan.spec.noise_text()
        );
        s.push_str("| derivative | prior | predicted se | spread over the campaigns |\n|---|---:|---:|---:|\n");
        for d in &q.derivatives {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                d.term,
                num_sig(d.prior, 4),
                num_sig(d.se, 3),
                num_sig(d.spread, 3)
            );
        }
    }
    bands_markdown(&mut s, plan);
    for w in &plan.warnings {
        let _ = writeln!(s, "\nwarning: {w}");
    }
    s
}

fn bands_markdown(s: &mut String, plan: &Plan) {
    if plan.bands.is_empty() {
        return;
    }
    s.push_str("\nPredicted 95 % bands after the campaign (the prior drawn from the virtual campaigns' covariance):\n\n| maneuver | measure | nominal | 95 % band |\n|---|---|---:|---|\n");
    for b in &plan.bands {
        for m in &b.measures {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} to {} |",
                b.maneuver,
                m.measure,
                num_sig(m.nominal, 4),
                num_sig(m.band[0], 4),
                num_sig(m.band[1], 4)
            );
        }
    }
    for b in &plan.bands {
        let top: Vec<String> = b
            .ranking
            .iter()
            .take(5)
            .map(|(name, share)| format!("{name} {} %", num_sig(100.0 * share, 2)))
            .collect();
        let _ = writeln!(
            s,
            "\n{}: the derivatives with the largest share of the {} variance: {}.",
            b.maneuver,
            b.headline,
            top.join(", ")
        );
    }
}

/// Writes every file of the plan into `dir`; returns the paths written.
///
/// # Errors
/// [`PlanError::Write`] for a file that cannot be written.
pub fn write(plan: &Plan, dir: &Path) -> Result<Vec<PathBuf>, PlanError> {
    let mut written = Vec::new();
    let mut emit = |rel: String, text: String| -> Result<(), PlanError> {
        let path = dir.join(rel);
        put(&path, &text)?;
        written.push(path);
        Ok(())
    };
    let c = match (&plan.statics, &plan.spec.static_campaign) {
        (Some(_), Some(path)) => super::mmg::with_runs(path, run_entries(&plan.spec, &plan.runs))?,
        _ => campaign(&plan.spec, plan.u0, &plan.runs),
    };
    emit("campaign.json".into(), format!("{:#}\n", c))?;
    if let Some(st) = &plan.statics {
        let rps = st
            .campaign
            .as_ref()
            .and_then(|c| c.rps)
            .or(plan.tested_prior.mmg.as_ref().map(|m| m.propeller.rps))
            .unwrap_or(0.0);
        emit("static-runs.csv".into(), st.csv(rps, false))?;
        if st.campaign.is_some() {
            emit("static-add.csv".into(), st.csv(rps, true))?;
        }
    }
    emit("runs.csv".into(), runs_csv(&plan.runs))?;
    if plan.spec.model.is_some() {
        let prior = serde_json::to_string_pretty(&plan.tested_prior).unwrap_or_default();
        emit("prior-model.coefficients.json".into(), prior + "\n")?;
    }
    for r in &plan.runs {
        let m = r.motion();
        for (folder, ext, text) in motions::all(&m, &sampling(&plan.spec, r), &r.id) {
            emit(format!("motions/{folder}/{}.{ext}", r.id), text)?;
        }
    }
    let json = serde_json::to_string_pretty(plan).unwrap_or_default();
    emit("plan.json".into(), json + "\n")?;
    emit("plan.md".into(), markdown(plan))?;
    Ok(written)
}

/// The check of a campaign for people (Markdown), and its runs to add.
pub fn check_markdown(c: &super::check::Check) -> String {
    let mut s = format!("# Campaign `{}` against the plan\n\n", c.campaign);
    for m in &c.maneuvers {
        let _ = writeln!(s, "- {}", m.line());
    }
    if c.add.is_empty() {
        s.push_str("\nNo run to add: the campaign holds every planned amplitude.\n");
    } else {
        let _ = writeln!(
            s,
            "\n{} runs to add (`add.csv`, the layout `pmm synth --plan` reads):\n",
            c.add.len()
        );
        s.push_str("| run | test | U [m/s] | û [m/s] | v̂ [m/s] | r̂ [deg/s] | ω′ |\n|---|---|---:|---:|---:|---:|---:|\n");
        for r in &c.add {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.id,
                r.test,
                num_sig(r.speed_ms, 3),
                num_sig(r.amplitude[0], 3),
                num_sig(r.amplitude[1], 3),
                num_sig(r.amplitude[2].to_degrees(), 3),
                num_sig(r.omega_prime, 3)
            );
        }
    }
    s
}

/// Writes the check (`check.json`, `check.md`, `add.csv`) into `dir`.
///
/// # Errors
/// [`PlanError::Write`] for a file that cannot be written.
pub fn write_check(c: &super::check::Check, dir: &Path) -> Result<Vec<PathBuf>, PlanError> {
    let files = [
        (
            "check.json",
            serde_json::to_string_pretty(c).unwrap_or_default() + "\n",
        ),
        ("check.md", check_markdown(c)),
        ("add.csv", runs_csv(&c.add)),
    ];
    let mut out = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        put(&path, &text)?;
        out.push(path);
    }
    Ok(out)
}

/// The static tests of an MMG plan: the line, and every test, held or to add.
fn static_markdown(s: &mut String, st: &super::mmg::StaticPlan) {
    let _ = writeln!(
        s,
        "\n## Static captive tests\n\n{}.\n\n| run | test | β [deg] | δ [deg] | U [m/s] | held |\n|---|---|---:|---:|---:|---|",
        st.line()
    );
    for t in &st.tests {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            t.id,
            t.kind,
            num_sig(t.beta_deg, 3),
            num_sig(t.delta_deg, 3),
            num_sig(t.speed_ms, 4),
            if t.held { "yes" } else { "to add" }
        );
    }
}

impl super::design::Layout {
    /// The layout for people: speeds, amplitudes, combined runs, the largest amplitudes
    /// and ω′.
    pub fn describe(&self) -> String {
        let speeds: Vec<String> = self.speeds_ms.iter().map(|u| num_sig(*u, 3)).collect();
        format!(
            "{} speed{} ({} m/s), {} amplitude{} per test, {} sway-yaw runs per speed, û′ {}, v′ {}, r′ {}, ω′ {}",
            speeds.len(),
            if speeds.len() == 1 { "" } else { "s" },
            speeds.join(", "),
            self.amplitudes,
            if self.amplitudes == 1 { "" } else { "s" },
            self.combined,
            num_sig(self.surge, 3),
            num_sig(self.sway, 3),
            num_sig(self.yaw, 3),
            num_sig(self.omega_prime, 3)
        )
    }
}

impl super::optimise::Optimised {
    /// What the search found, for people: one line on the search, one per maneuver.
    pub fn lines(&self, campaigns: usize) -> Vec<String> {
        let mut out = vec![format!(
            "run budget {}: the chosen design of {} runs ({} designs scored): {}",
            self.budget,
            self.runs,
            self.tried,
            self.chosen.layout.describe()
        )];
        for (c, n) in self.chosen.measures.iter().zip(&self.naive.measures) {
            out.push(format!(
                "{}: {} RMS error {} (95 % range {} to {}) against the naive grid's {} ({} to {}), over {campaigns} campaigns",
                c.maneuver,
                c.measure,
                num_sig(c.rms_error, 3),
                num_sig(c.band[0], 4),
                num_sig(c.band[1], 4),
                num_sig(n.rms_error, 3),
                num_sig(n.band[0], 4),
                num_sig(n.band[1], 4)
            ));
        }
        out
    }

    /// The comparison as a Markdown section.
    pub fn markdown(&self, campaigns: usize) -> String {
        let mut s = format!(
            "\n## The design for a budget of {} runs\n\nBoth designs have {} runs; the chosen one is the best of {} scored (its runs are the plan's). The predicted se is linear (the design's covariance and the prior's sensitivities, the bias of terms it cannot identify included); the Monte Carlo identifies {campaigns} virtual campaigns of other seeds and simulates each set through the maneuver.\n\n| design | shape | maneuver | measure | predicted se | of it bias | RMS error | 95 % range |\n|---|---|---|---|---:|---:|---:|---|\n",
            self.budget, self.runs, self.tried
        );
        for (name, d) in [("naive grid", &self.naive), ("chosen", &self.chosen)] {
            for m in &d.measures {
                let _ = writeln!(
                    s,
                    "| {name} | {} | {} | {} | {} | {} | {} | {} to {} |",
                    d.layout.describe(),
                    m.maneuver,
                    m.measure,
                    num_sig(m.predicted_se, 3),
                    num_sig(m.predicted_bias.abs(), 3),
                    num_sig(m.rms_error, 3),
                    num_sig(m.band[0], 4),
                    num_sig(m.band[1], 4)
                );
            }
        }
        s
    }
}
