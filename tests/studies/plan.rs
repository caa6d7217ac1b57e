//! `pmm plan` (issue 41): the motion files read back against the manifest's motion, the
//! OSV worked example closed through synth, identify and simulate, the facility's
//! limits as errors that name what stops them, and the command line.

use crate::common::{pmm, root, stderr};
use pmm::coefficients::CoefficientFile;
use pmm::core::motion::{Motion, TestKind};
use pmm::studies::plan::motions::{self, Sampling};
use pmm::studies::plan::{make_plan, Facility, PlanError, PlanSpec, Prediction};

fn motions_under_test() -> Vec<Motion> {
    vec![
        Motion::new(TestKind::Surge, 2.0, 0.0538, 0.0, 0.2, 0.0, 0.0),
        Motion::new(TestKind::Sway, 2.0, 0.0538, 0.0, 0.0, 0.7, 0.0),
        Motion::new(TestKind::Yaw, 2.0, 0.0538, 0.0, 0.0, 0.0, 0.008),
        Motion::new(TestKind::SwayYaw, 1.5, 0.07, 0.0, 0.0, -0.4, 0.012),
    ]
}

const SAMPLING: Sampling = Sampling {
    per_period: 64,
    periods: 3,
    ramp_periods: 1,
};

/// The pose the manifest's motion gives at t, after the smooth start, in z-up axes.
fn expected(m: &Motion, t: f64) -> (f64, f64, f64) {
    let (x, y) = m.origin_in_solver(t);
    (x, -y, -m.psi(t))
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
        "{what}: {a} vs {b}"
    );
}

fn after_ramp(m: &Motion, t: f64) -> bool {
    t >= SAMPLING.ramp_periods as f64 * m.period() * (1.0 - 1e-12)
}

#[test]
fn the_openfoam_table_reads_back_to_the_motion() {
    for m in motions_under_test() {
        let text = motions::openfoam(&m, &SAMPLING, "run");
        let body: Vec<&str> = text.lines().filter(|l| !l.starts_with("//")).collect();
        let n: usize = body[0].parse().unwrap();
        assert_eq!(body[1], "(");
        assert_eq!(body.last(), Some(&")"));
        let rows = &body[2..body.len() - 1];
        assert_eq!(rows.len(), n);
        for row in rows {
            // (t ((x y z) (rx ry rz)))
            let nums: Vec<f64> = row
                .replace(['(', ')'], " ")
                .split_whitespace()
                .map(|w| w.parse().unwrap())
                .collect();
            let [t, x, y, z, rx, ry, rz] = nums[..] else {
                panic!("{row}")
            };
            assert_eq!((z, rx, ry), (0.0, 0.0, 0.0));
            if after_ramp(&m, t) {
                let (ex, ey, epsi) = expected(&m, t);
                close(x, ex, "x");
                close(y, ey, "y");
                close(rz.to_radians(), epsi, "rotation z");
            }
        }
        let first = rows[0];
        assert_eq!(
            first, "(0.0 ((0.0 0.0 0) (0 0 0.0)))",
            "the smooth start begins at rest"
        );
    }
}

#[test]
fn the_starccm_and_carriage_tables_read_back_to_the_motion() {
    for m in motions_under_test() {
        let star = motions::starccm(&m, &SAMPLING);
        let carriage = motions::carriage(&m, &SAMPLING);
        assert!(star.starts_with("Time [s],Translation X [m],Translation Y [m]"));
        assert!(carriage.starts_with("t_s,x_m,y_m,psi_deg\n"));
        for (s, c) in star.lines().skip(1).zip(carriage.lines().skip(1)) {
            let s: Vec<f64> = s.split(',').map(|w| w.parse().unwrap()).collect();
            let c: Vec<f64> = c.split(',').map(|w| w.parse().unwrap()).collect();
            assert_eq!(s[0], c[0]);
            let t = s[0];
            if !after_ramp(&m, t) {
                continue;
            }
            let (ex, ey, epsi) = expected(&m, t);
            close(s[1], ex, "star x");
            close(s[2], ey, "star y");
            close(s[6], epsi, "star rotation z");
            // The carriage in pmm's axes: y to starboard, ψ to starboard positive.
            close(c[1], ex, "carriage x");
            close(c[2], -ey, "carriage y");
            close(c[3].to_radians(), -epsi, "carriage ψ");
        }
    }
}

/// Evaluates `pmmRamp*(a*sin(k*pmmTheta) + b*cos(k*pmmTheta) + …)*1 [unit]` after the
/// ramp (pmmRamp = 1) at θ.
fn cel(expression: &str, theta: f64) -> f64 {
    let inner = expression
        .strip_prefix("pmmRamp*(")
        .and_then(|e| e.rsplit_once(")*1 ["))
        .map(|(e, _)| e)
        .unwrap_or_else(|| panic!("{expression}"));
    if inner == "0" {
        return 0.0;
    }
    inner
        .split(" + ")
        .map(|term| {
            let (coef, rest) = term.split_once('*').unwrap();
            let coef: f64 = coef.parse().unwrap();
            let (f, arg) = rest.split_once('(').unwrap();
            let k: f64 = arg
                .trim_end_matches(')')
                .strip_suffix("pmmTheta")
                .map(|k| k.trim_end_matches('*'))
                .map_or(1.0, |k| {
                    if k.is_empty() {
                        1.0
                    } else {
                        k.parse().unwrap()
                    }
                });
            match f {
                "sin" => coef * (k * theta).sin(),
                "cos" => coef * (k * theta).cos(),
                _ => panic!("{term}"),
            }
        })
        .sum()
}

#[test]
fn the_cfx_expressions_evaluate_to_the_motion() {
    for m in motions_under_test() {
        let text = motions::cfx(&m, &SAMPLING, "run");
        let get = |name: &str| {
            text.lines()
                .find_map(|l| l.trim().strip_prefix(&format!("{name} = ")))
                .unwrap_or_else(|| panic!("{name} in {text}"))
                .to_string()
        };
        let omega: f64 = get("pmmOmega").trim_end_matches(" [s^-1]").parse().unwrap();
        assert_eq!(omega, m.omega);
        assert_eq!(get("pmmTheta"), "pmmOmega*t");
        assert!(get("pmmRamp").starts_with("if(t < "));
        for i in 0..50 {
            let t = m.period() * (1.0 + 2.0 * i as f64 / 50.0);
            let theta = omega * t;
            let (ex, ey, epsi) = expected(&m, t);
            close(cel(&get("pmmX"), theta), ex, "pmmX");
            close(cel(&get("pmmY"), theta), ey, "pmmY");
            close(cel(&get("pmmPsi"), theta), epsi, "pmmPsi");
        }
    }
}

/// `campaigns` virtual campaigns from `seed`, no bands.
fn mc(campaigns: usize, seed: u64) -> Prediction {
    Prediction {
        campaigns,
        seed,
        band_samples: 0,
        threads: 0,
    }
}

fn osv_spec() -> PlanSpec {
    PlanSpec::read(&root().join("fixtures/plan/osv-tunnel.plan.json")).unwrap()
}

fn prior(spec: &PlanSpec) -> CoefficientFile {
    CoefficientFile::read(&spec.prior).unwrap()
}

/// Runs `pmm plan` on the OSV example (the tank at 1:15) without a Monte Carlo into
/// `dir`; its stdout.
fn plan_osv(dir: &std::path::Path) -> String {
    plan_fixture("fixtures/plan/osv-tunnel.plan.json", dir)
}

/// Runs `pmm plan` on `plan` without a Monte Carlo into `dir`; its stdout.
fn plan_fixture(plan: &str, dir: &std::path::Path) -> String {
    let out = pmm()
        .current_dir(root())
        .args(["plan", plan, "--campaigns", "0", "--out"])
        .arg(dir)
        .assert()
        .success();
    String::from_utf8_lossy(&out.get_output().stdout).into_owned()
}

/// `pmm synth` of the thesis's tunnel derivatives on the plan's runs.csv into `out`: the
/// prior the plan carried to the model's scale when it wrote one, else the thesis's set.
fn synth_plan(plan: &std::path::Path, out: &std::path::Path, extra: &[&str]) {
    let scaled = plan.join("prior-model.coefficients.json");
    let prior = if scaled.is_file() {
        scaled
    } else {
        root().join("fixtures/osv-tunnel/truth.coefficients.json")
    };
    pmm()
        .current_dir(root())
        .arg("synth")
        .arg(prior)
        .args(["--config", "tunnel"])
        .args(["--samples-per-period", "200", "--periods", "2"])
        .args(extra)
        .arg("--plan")
        .arg(plan.join("runs.csv"))
        .arg("--out")
        .arg(out)
        .assert()
        .success();
}

/// `pmm identify` of `manifest` into `id` gives every derivative of the thesis's
/// tunnel set to `rel` (relative; 1e-6 absolute floor × rel).
fn identifies_the_truth(manifest: &std::path::Path, id: &std::path::Path, rel: f64) {
    pmm()
        .arg("identify")
        .arg(manifest)
        .arg("--out")
        .arg(id)
        .assert()
        .success();
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let found = CoefficientFile::read(&id.join("tunnel.coefficients.json")).unwrap();
    for (term, d) in &truth.derivatives {
        let got = found.derivatives[term].nd;
        assert!(
            (got - d.nd).abs() <= rel * d.nd.abs().max(1e-6),
            "{term}: {got} vs {}",
            d.nd
        );
    }
}

/// Copies the virtual PMM's records of `virt` to the files the plan's campaign.json
/// names; `negate` flips Y and N (z-up axes).
fn fill_records(plan: &std::path::Path, virt: &std::path::Path, negate: bool) -> serde_json::Value {
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plan.join("campaign.json")).unwrap())
            .unwrap();
    std::fs::create_dir(plan.join("records")).unwrap();
    let sign = if negate { -1.0 } else { 1.0 };
    let synth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(virt.join("campaign.json")).unwrap())
            .unwrap();
    for run in manifest["runs"].as_array().unwrap() {
        let id = run["id"].as_str().unwrap();
        let Some(virtual_run) = synth["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["id"].as_str().unwrap().ends_with(id))
        else {
            continue;
        };
        let file = virt.join(virtual_run["file"].as_str().unwrap());
        let text = std::fs::read_to_string(file).unwrap();
        let mut out = String::new();
        for (k, line) in text.lines().enumerate() {
            if k == 0 {
                out.push_str(line);
            } else {
                let c: Vec<f64> = line.split(',').map(|w| w.parse().unwrap()).collect();
                let (y, n) = (sign * c[2], sign * c[3]);
                out.push_str(&format!("{:?},{:?},{:?},{:?}", c[0], c[1], y, n));
            }
            out.push('\n');
        }
        std::fs::write(plan.join(run["file"].as_str().unwrap()), out).unwrap();
    }
    manifest
}

/// The worked example closes: the plan designs a 1:15 tank campaign and carries the
/// prior to the model; `pmm synth` fills the plan's runs.csv from it, `pmm identify`
/// recovers the thesis's derivatives, `pmm scale` carries them to the ship, and the
/// 30° turn on the result stays inside the envelope the plan covered. The plan's own
/// campaign.json, its records filled, identifies the same set at model scale.
#[test]
fn the_osv_plan_covers_the_30_degree_turn() {
    let t = tempfile::tempdir().unwrap();
    let plan = t.path().join("plan");
    let text = plan_osv(&plan);
    assert!(
        text.contains("24 runs, 1945 m of carriage travel"),
        "{text}"
    );
    for f in [
        "campaign.json",
        "runs.csv",
        "prior-model.coefficients.json",
        "plan.json",
        "plan.md",
        "outputs.json",
    ] {
        assert!(plan.join(f).is_file(), "{f}");
    }
    for folder in ["openfoam", "starccm", "cfx", "carriage"] {
        assert_eq!(
            std::fs::read_dir(plan.join("motions").join(folder))
                .unwrap()
                .count(),
            24
        );
    }
    let campaign = t.path().join("virtual");
    synth_plan(&plan, &campaign, &[]);
    // The virtual campaign of the plan covers the turn and lacks no planned run.
    let o = pmm()
        .current_dir(root())
        .args([
            "plan",
            "fixtures/plan/osv-tunnel.plan.json",
            "--campaigns",
            "0",
            "--check",
        ])
        .arg(campaign.join("campaign.json"))
        .arg("--out")
        .arg(t.path().join("check"))
        .assert()
        .success();
    let text = String::from_utf8_lossy(&o.get_output().stdout).into_owned();
    assert!(text.contains("turn-30-starboard: covered\n"), "{text}");
    assert!(text.contains("0 planned runs to add"), "{text}");
    let id = t.path().join("id");
    identifies_the_truth(&campaign.join("campaign.json"), &id, 1e-9);
    let ship = t.path().join("ship.coefficients.json");
    pmm()
        .arg("scale")
        .arg(id.join("tunnel.coefficients.json"))
        .args(["--lpp", "74.4", "--rho", "1025", "--out"])
        .arg(&ship)
        .assert()
        .success();
    let sim = t.path().join("turn");
    let o = pmm()
        .current_dir(root())
        .arg("simulate")
        .arg(&ship)
        .args([
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--rudder",
            "30",
        ])
        .args([
            "--side",
            "starboard",
            "--no-trim",
            "--duration",
            "300",
            "--out",
        ])
        .arg(&sim)
        .assert()
        .success();
    let err = String::from_utf8_lossy(&o.get_output().stderr).into_owned();
    assert!(!err.contains("outside the tested motion"), "{err}");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["envelope_known"], true);
    assert_eq!(metrics["share_outside_envelope"], 0.0);
    // The plan's manifest: the ship, the model at 1:15 in fresh water, records in ship
    // axes; identified, the set is the model's with the note that says how to scale it.
    let manifest = fill_records(&plan, &campaign, false);
    assert_eq!(manifest["model"]["lpp"], 4.96);
    assert_eq!(manifest["model"]["rho"], 1000.0);
    assert_eq!(manifest["ship"]["lpp"], 74.4);
    assert_eq!(manifest["runs"][0]["frame"], "ship");
    let own = t.path().join("own");
    identifies_the_truth(&plan.join("campaign.json"), &own, 1e-8);
    let set = std::fs::read_to_string(own.join("tunnel.coefficients.json")).unwrap();
    assert!(set.contains("identified at model scale 1:15"), "{set}");
}

/// The Monte Carlo's predicted se (the mean se the identifications report) against the
/// spread of 20 other noisy campaigns of the plan: within a factor of 1.5.
#[test]
fn the_predicted_se_matches_the_spread_of_independent_campaigns() {
    let spec = osv_spec();
    let prior = prior(&spec);
    let plan = make_plan(&spec, &prior, &mc(20, 1)).unwrap();
    let predicted = plan.quality.as_ref().unwrap();
    let other = make_plan(&spec, &prior, &mc(20, 1001)).unwrap();
    let spread = other.quality.unwrap();
    let mut off = Vec::new();
    for (p, s) in predicted.derivatives.iter().zip(&spread.derivatives) {
        assert_eq!(p.term, s.term);
        let ratio = p.se / s.spread;
        if !(1.0 / 1.5..=1.5).contains(&ratio) {
            off.push(format!("{} {ratio:.2}", p.term));
        }
    }
    // A standard deviation of 20 values has a relative sd of 1/√38 = 16 %: over the 156
    // derivatives (66 and the 90 surge-coupled ones) about 1 % lie beyond a factor 1.5 by
    // chance alone (2.5 sd). Measured here: 3 of 156, from 1.51 to 1.62, all on the
    // conservative side. None may lie beyond 2, and at most 5 % beyond 1.5.
    let n = predicted.derivatives.len();
    assert_eq!(n, 156);
    assert!(
        off.len() * 20 <= n,
        "predicted se / spread beyond 1.5: {}",
        off.join(", ")
    );
    for (p, s) in predicted.derivatives.iter().zip(&spread.derivatives) {
        let ratio = p.se / s.spread;
        assert!(
            (0.5..=2.0).contains(&ratio),
            "{}: predicted se / spread {ratio}",
            p.term
        );
    }
}

/// A change to the roomy test tank.
type TankEdit = Box<dyn FnOnce(&mut pmm::studies::plan::spec::Tank)>;

fn with_tank(f: impl FnOnce(&mut pmm::studies::plan::spec::Tank)) -> PlanSpec {
    // The ship itself in a (very large) tank: the limits' messages in its numbers.
    let mut spec = osv_spec();
    spec.model = None;
    let mut tank = pmm::studies::plan::spec::Tank {
        length_m: 20_000.0,
        width_m: 400.0,
        depth_m: 40.0,
        carriage_speed_max_ms: 5.0,
        sway_amplitude_max_m: 100.0,
        yaw_amplitude_max_deg: 60.0,
        surge_amplitude_max_m: 50.0,
        frequency_max_hz: 1.0,
        acceleration_length_m: 200.0,
        stopping_length_m: 200.0,
        wait_s: 600.0,
    };
    f(&mut tank);
    spec.facility = Facility::Tank(tank);
    spec
}

fn plan_error(spec: &PlanSpec) -> String {
    match make_plan(spec, &prior(spec), &mc(0, 1)) {
        Err(e @ PlanError::Unreachable { .. }) => e.to_string(),
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("the plan was made"),
    }
}

#[test]
fn a_tank_that_fits_plans_inside_its_limits() {
    let spec = with_tank(|t| t.yaw_amplitude_max_deg = 25.0);
    let plan = make_plan(&spec, &prior(&spec), &mc(0, 1)).unwrap();
    for r in &plan.runs {
        assert!(
            r.displacement[2] <= 25.0 + 1e-9,
            "{}: ψ̂ {}",
            r.id,
            r.displacement[2]
        );
        assert!(
            (0.25..=4.0).contains(&r.omega_prime),
            "{}: ω′ {}",
            r.id,
            r.omega_prime
        );
        assert!(r.run_length_m.unwrap() <= 20_000.0);
    }
    // The yaw runs at the largest r′ had to go faster than the target ω′ 2.
    assert!(plan.runs.iter().any(|r| r.omega_prime > 2.0 + 1e-9));
}

#[test]
fn every_tank_limit_is_an_error_that_names_what_stops_it() {
    let cases: Vec<(TankEdit, &[&str])> = vec![
        (
            Box::new(|t| t.sway_amplitude_max_m = 0.5),
            &[
                "turn-30-starboard",
                "v′ = 0.141",
                "no sway run",
                "ω′ 10.5",
                "beyond the ITTC bound 4",
            ],
        ),
        (
            Box::new(|t| t.frequency_max_hz = 0.005),
            &["turn-30-starboard", "Hz beyond the PMM's 0.005 Hz"],
        ),
        (
            Box::new(|t| t.length_m = 600.0),
            &["turn-30-starboard", "m of tank", "more than its 600 m"],
        ),
        (
            Box::new(|t| t.width_m = 20.0),
            &["off the centreline, beyond the tank's half width 10 m"],
        ),
        (
            Box::new(|t| t.carriage_speed_max_ms = 1.8),
            &["the carriage speed 2 m/s is beyond the carriage's 1.8 m/s"],
        ),
        (
            Box::new(|t| t.surge_amplitude_max_m = 0.0),
            &["Δu′", "no surge oscillator"],
        ),
    ];
    for (edit, parts) in cases {
        let msg = plan_error(&with_tank(edit));
        for p in parts {
            assert!(msg.contains(p), "`{p}` not in: {msg}");
        }
    }
}

/// The model in a tank too shallow for its draft: planned, with a warning that says why
/// the forces will not be the deep-water ones.
#[test]
fn a_shallow_tank_is_warned_of() {
    let mut spec = with_tank(|t| t.depth_m = 1.0);
    spec.model = osv_spec().model;
    let plan = make_plan(&spec, &prior(&spec), &mc(0, 1)).unwrap();
    assert!(
        plan.warnings
            .iter()
            .any(|w| w.contains("the tank's depth is 3 times the tested draft 0.333 m: below 4")),
        "{:?}",
        plan.warnings
    );
    let deep = make_plan(&osv_spec(), &prior(&spec), &mc(0, 1)).unwrap();
    assert!(deep.warnings.is_empty(), "{:?}", deep.warnings);
}

#[test]
fn a_run_too_long_for_the_tank_first_gives_up_its_transient() {
    // A run of 3 periods needs about 700 m of travel and 400 m to accelerate and stop.
    let spec = with_tank(|t| t.length_m = 1000.0);
    let plan = make_plan(&spec, &prior(&spec), &mc(0, 1)).unwrap();
    let given_up: Vec<&str> = plan
        .runs
        .iter()
        .filter(|r| !r.compromises.is_empty())
        .map(|r| r.id.as_str())
        .collect();
    assert!(!given_up.is_empty());
    assert!(plan
        .warnings
        .iter()
        .any(|w| w.contains("the transient period dropped")));
}

#[test]
fn bad_plan_files_are_refused_with_the_key() {
    let t = tempfile::tempdir().unwrap();
    let base: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/plan/osv-tunnel.plan.json")).unwrap(),
    )
    .unwrap();
    let cases: Vec<(&str, serde_json::Value, &str)> = vec![
        (
            "noise_fraction",
            serde_json::json!(5),
            "`noise_fraction` = 5",
        ),
        (
            "omega_prime",
            serde_json::json!(9),
            "inside the ITTC range 0.25 to 4",
        ),
        (
            "amplitudes",
            serde_json::json!(1),
            "the multiple-run method needs 2",
        ),
        ("colour", serde_json::json!("red"), "`colour`: unknown key"),
        ("run_budget", serde_json::json!(4), "`run_budget` = 4"),
        (
            "max_amplitude_factor",
            serde_json::json!(0.5),
            "give 1 to 3",
        ),
        (
            "model",
            serde_json::json!({"rho": 1000}),
            "give the model's \"lpp\" [m] or its \"scale\"",
        ),
        (
            "model",
            serde_json::json!({"lpp": 4.96, "scale": 12}),
            "`model.scale` = 12",
        ),
        (
            "model",
            serde_json::json!({"scale": 15, "beam": 1}),
            "`beam`: unknown key",
        ),
    ];
    for (key, value, message) in cases {
        let mut v = base.clone();
        v[key] = value;
        let path = t.path().join("bad.plan.json");
        std::fs::write(&path, v.to_string()).unwrap();
        let o = pmm()
            .arg("plan")
            .arg(&path)
            .arg("--out")
            .arg(t.path().join("out"))
            .assert();
        let out = o.get_output();
        assert_eq!(out.status.code(), Some(2), "{key}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{key}: {err}");
        assert!(!t.path().join("out").exists());
    }
}

/// The README's first campaign lacks what the OSV's 30° turn needs, and says so.
#[test]
fn the_check_says_what_the_bundled_campaign_lacks() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("check");
    let o = pmm()
        .current_dir(root())
        .args([
            "plan",
            "fixtures/plan/osv-tunnel.plan.json",
            "--campaigns",
            "0",
        ])
        .args(["--check", "fixtures/osv-tunnel/campaign.json", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = String::from_utf8_lossy(&o.get_output().stdout).into_owned();
    assert!(
        text.contains(
            "turn-30-starboard: not covered: Δu′ reaches -0.295, 3× the tested -0.1; \
             r′ = rL/U0 reaches 1.18, 3.9× the tested 0.299"
        ),
        "{text}"
    );
    let add = std::fs::read_to_string(out.join("add.csv")).unwrap();
    // Of the 24 planned runs (the model's, 1:15) the campaign (the ship's) holds the
    // surge and sway runs at U0 (their prime amplitudes are below its own): 20 to add,
    // the first the smaller yaw run at the model's U0 = 2/√15 m/s.
    assert_eq!(add.lines().count(), 21, "{add}");
    assert!(add
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("yaw-1-U0.52,yaw,0.5163977794943222,"));
    assert!(out.join("check.md").is_file() && out.join("check.json").is_file());
    // The envelope figure; without a Monte Carlo (--campaigns 0) neither se nor ranking.
    for f in ["plan-envelope.svg", "plan-envelope.png"] {
        assert!(std::fs::metadata(out.join(f)).unwrap().len() > 1000, "{f}");
    }
    assert!(!out.join("plan-se.svg").exists());
    let svg = std::fs::read_to_string(out.join("plan-envelope.svg")).unwrap();
    for label in [
        "turn-30-starboard",
        "the plan covers",
        "the checked campaign tested",
    ] {
        assert!(svg.contains(label), "{label}");
    }
}

/// The predicted bands: the campaign's covariance carried into the 30° turn. The
/// planned campaign pins the tactical diameter far tighter than the bundled campaign
/// with the same noise does (docs/uncertainty.md: 95.4 to 113.2 m at 1 % noise).
#[test]
fn the_plan_predicts_each_measures_band_and_ranks_the_derivatives() {
    let spec = osv_spec();
    let prior = prior(&spec);
    let p = Prediction {
        campaigns: 10,
        seed: 1,
        band_samples: 100,
        threads: 0,
    };
    let plan = make_plan(&spec, &prior, &p).unwrap();
    let b = &plan.bands[0];
    assert_eq!(b.maneuver, "turn-30-starboard");
    assert_eq!(b.headline, "tactical_diameter_m");
    let td = b.of("tactical_diameter_m").unwrap();
    assert!(td.band[0] < td.nominal && td.nominal < td.band[1], "{td:?}");
    assert!(td.band[1] - td.band[0] < 0.5 * (113.2 - 95.4), "{td:?}");
    // The shares of the ranking are first-order variance shares: they add up to about
    // 1 over all derivatives, and the largest comes first.
    assert!(b.ranking.len() >= 5);
    assert!(b.ranking[0].1.abs() >= b.ranking[1].1.abs());
    let t = tempfile::tempdir().unwrap();
    pmm::studies::plan::write::write(&plan, t.path()).unwrap();
    let md = std::fs::read_to_string(t.path().join("plan.md")).unwrap();
    assert!(
        md.contains("| turn-30-starboard | tactical_diameter_m |"),
        "{md}"
    );
    assert!(
        md.contains("the derivatives with the largest share of the tactical_diameter_m variance")
    );
}

/// A CFD run's record as the plan's manifest names it: the solver's forces in the z-up
/// axes of the motion files, the moment about the solver origin. The virtual PMM's
/// solver-frame records (z down) with Y and N negated are such records, and the plan's
/// own campaign.json identifies them back to the thesis's derivatives.
#[test]
fn the_plans_cfd_manifest_reads_solver_records_in_z_up_axes() {
    let t = tempfile::tempdir().unwrap();
    let plan = t.path().join("plan");
    let text = plan_fixture("fixtures/plan/osv-tunnel-cfd.plan.json", &plan);
    assert!(text.contains("24 runs, 9575 s simulated"), "{text}");
    assert!(!plan.join("prior-model.coefficients.json").exists());
    let virt = t.path().join("virtual");
    synth_plan(&plan, &virt, &["--solver-frame"]);
    let manifest = fill_records(&plan, &virt, true);
    for run in manifest["runs"].as_array().unwrap() {
        assert_eq!(run["frame"], "solver");
        assert_eq!(run["axes"]["y"], "-y");
    }
    assert!(manifest.get("model").is_none());
    identifies_the_truth(&plan.join("campaign.json"), &t.path().join("id"), 1e-8);
}

/// A campaign to check that cannot be read is refused (exit 2, nothing written).
#[test]
fn a_bad_campaign_to_check_is_refused_and_nothing_written() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    let a = pmm()
        .current_dir(root())
        .args(["plan", "fixtures/plan/osv-tunnel.plan.json", "--check"])
        .arg(t.path().join("missing.json"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("missing.json"), "{err}");
    assert!(!out.exists());
}

/// A run budget: the search's design of 20 runs against the naive grid of 20 (one
/// amplitude per test at the tank's limits at four speeds). The chosen design's
/// predicted band on the tactical diameter is narrower, and a Monte Carlo of campaigns
/// of seeds the search did not use, each identified set simulated through the turn,
/// confirms it; the linear prediction agrees with the Monte Carlo for both designs.
#[test]
fn the_design_for_a_run_budget_beats_the_naive_grid_and_the_monte_carlo_confirms_it() {
    let spec = PlanSpec::read(&root().join("fixtures/plan/osv-tunnel-budget.plan.json")).unwrap();
    assert_eq!(spec.run_budget, Some(20));
    let prior = prior(&spec);
    let plan = make_plan(&spec, &prior, &mc(20, 1)).unwrap();
    let o = plan.optimised.as_ref().unwrap();
    assert_eq!((o.budget, o.runs, plan.runs.len()), (20, 20, 20));
    // The naive grid: the PMM's sway amplitude at the plan's ω′ = 2, v′ = 2 · 1 m / 4.96 m.
    assert!((o.naive.layout.sway - 2.0 / 4.96).abs() < 1e-12);
    assert_eq!((o.naive.layout.amplitudes, o.naive.layout.combined), (1, 2));
    assert_eq!(o.naive.layout.speeds_ms.len(), 4);
    let (n, c) = (&o.naive.measures[0], &o.chosen.measures[0]);
    assert_eq!(c.measure, "tactical_diameter_m");
    assert!(c.predicted_se < 0.5 * n.predicted_se, "{c:?} {n:?}");
    assert!(c.rms_error < 0.5 * n.rms_error, "{c:?} {n:?}");
    assert!(c.band[1] - c.band[0] < 0.5 * (n.band[1] - n.band[0]));
    for m in [n, c] {
        let ratio = m.predicted_se / m.rms_error;
        assert!((1.0 / 1.5..=1.5).contains(&ratio), "{m:?}");
        assert_eq!(m.failed, 0);
    }
    // The chosen runs are the plan's, each inside the tank's limits and the ITTC range.
    for r in &plan.runs {
        assert!(r.displacement[2] <= 30.0 + 1e-9 && r.displacement[1] <= 1.0 + 1e-9);
        assert!((0.25..=4.0).contains(&r.omega_prime), "{}", r.id);
    }
    let t = tempfile::tempdir().unwrap();
    pmm::studies::plan::write::write(&plan, t.path()).unwrap();
    let md = std::fs::read_to_string(t.path().join("plan.md")).unwrap();
    assert!(md.contains("## The design for a budget of 20 runs"), "{md}");
    assert!(md.contains("| naive grid | 4 speeds"), "{md}");
}

/// The KVLCC2 as an MMG plan: the static tests the component identification needs over
/// what its 35° turns and 20° zig-zag reach, which of them the HMRI table holds, and
/// the PMM runs it lacks. Their records, written by the virtual PMM from the prior at
/// the model's scale and the table's propeller rate, complete the plan's campaign.json
/// (the HMRI table plus the runs), which `pmm identify` turns back into the prior's r
/// terms and added masses.
#[test]
fn the_kvlcc2_plan_adds_the_pmm_runs_the_hmri_static_tests_lack() {
    let t = tempfile::tempdir().unwrap();
    let plan = t.path().join("plan");
    let text = plan_fixture("fixtures/plan/kvlcc2-mmg.plan.json", &plan);
    assert!(text.contains("6 runs, "), "{text}");
    assert!(
        text.contains("60 static tests (β to ±22°, δ to ±40°); `KVLCC2, HMRI static captive tests (model T530, 1:46.426)` holds 35 of them (β -30 to 30°, δ -25 to 25° tested): 25 to add"),
        "{text}"
    );
    let add = std::fs::read_to_string(plan.join("static-add.csv")).unwrap();
    assert_eq!(add.lines().count(), 26, "{add}");
    assert!(add.contains(",rudder angle,0,35,0,1.1702,9.9\n"), "{add}");
    let runs = std::fs::read_to_string(plan.join("runs.csv")).unwrap();
    assert!(!runs.contains("surge"), "{runs}");
    for test in ["sway", "yaw", "sway-yaw"] {
        assert!(runs.contains(&format!(",{test},1.1702,")), "{runs}");
    }
    let virt = t.path().join("virtual");
    pmm()
        .arg("synth")
        .arg(plan.join("prior-model.coefficients.json"))
        .args([
            "--config",
            "appended",
            "--samples-per-period",
            "400",
            "--periods",
            "3",
        ])
        .arg("--plan")
        .arg(plan.join("runs.csv"))
        .arg("--out")
        .arg(&virt)
        .assert()
        .success();
    let manifest = fill_records(&plan, &virt, false);
    assert!(manifest["static_table"]["file"]
        .as_str()
        .unwrap()
        .ends_with("hmri-static-captive.csv"));
    let id = t.path().join("id");
    pmm()
        .arg("identify")
        .arg(plan.join("campaign.json"))
        .arg("--out")
        .arg(&id)
        .assert()
        .success();
    let got: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(id.join("appended.mmg.coefficients.json")).unwrap(),
    )
    .unwrap();
    let prior: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(plan.join("prior-model.coefficients.json")).unwrap(),
    )
    .unwrap();
    let value = |p: &serde_json::Value| p.as_f64().or_else(|| p["value"].as_f64()).unwrap();
    for (group, key) in [
        ("hull", "Yr"),
        ("hull", "Nr"),
        ("hull", "Yvvr"),
        ("hull", "Nvrr"),
        ("hull", "Xrr"),
        ("added_mass", "my"),
        ("added_mass", "Jz"),
    ] {
        let (a, b) = (
            value(&got["mmg"][group][key]),
            value(&prior["mmg"][group][key]),
        );
        assert!((a - b).abs() <= 2e-3 * b.abs(), "{group}.{key}: {a} vs {b}");
        assert_eq!(got["mmg"][group][key]["method"], "pmm", "{group}.{key}");
    }
}

/// The MMG plan's Monte Carlo: the PMM runs' noise gives the r terms a spread; the
/// static steps fit the measured table, the same in every campaign.
#[test]
fn the_kvlcc2_plan_predicts_the_pmm_terms_quality_on_the_measured_table() {
    let spec = PlanSpec::read(&root().join("fixtures/plan/kvlcc2-mmg.plan.json")).unwrap();
    let p = Prediction {
        band_samples: 40,
        ..mc(6, 1)
    };
    let plan = make_plan(&spec, &prior(&spec), &p).unwrap();
    let q = plan.quality.as_ref().unwrap();
    let get = |n: &str| q.derivatives.iter().find(|d| d.term == n).unwrap();
    for n in [
        "mmg.hull.Yr",
        "mmg.hull.Nr",
        "mmg.hull.Nvvr",
        "mmg.added_mass.Jz",
    ] {
        let d = get(n);
        assert!(d.se > 0.0 && d.spread > 0.0, "{d:?}");
        assert!(d.se < 0.2 * d.prior.abs(), "{d:?}");
    }
    let w = get("mmg.propeller.wake_fraction_straight");
    assert_eq!(w.spread, 0.0);
    assert!(w.se > 0.0);
    // The bands: the prior's MMG block with the predicted se and the campaigns' joint
    // covariances, through each maneuver.
    assert_eq!(plan.bands.len(), 3);
    for b in &plan.bands[..2] {
        let td = b.of("tactical_diameter_m").unwrap();
        assert!(td.band[0] < td.nominal && td.nominal < td.band[1], "{td:?}");
        assert!(!b.ranking.is_empty());
        assert!(
            b.ranking.iter().all(|(n, _)| n.starts_with("mmg.")),
            "{:?}",
            b.ranking
        );
    }
    assert!(plan.bands[2].of("overshoot1_deg").is_some());
}

/// A CFD plan names the solver's own force output (`solver`): OpenFOAM's
/// `postProcessing/forces/<run>/`, STAR-CCM+ monitor exports, CFX `cfx5mondata` CSV. The
/// virtual PMM's solver-frame records, written in each solver's layout in the z-up axes
/// of the motion files, are identified from the plan's own manifest back to the
/// thesis's derivatives.
#[test]
fn a_cfd_plan_names_each_solvers_own_force_output() {
    let base: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/plan/osv-tunnel-cfd.plan.json")).unwrap(),
    )
    .unwrap();
    for solver in ["openfoam", "starccm", "cfx"] {
        let t = tempfile::tempdir().unwrap();
        let mut p = base.clone();
        p["facility"]["cfd"]["solver"] = serde_json::json!(solver);
        let fixtures = root().join("fixtures/plan");
        p["prior"] = serde_json::json!(fixtures.join("../osv-tunnel/truth.coefficients.json"));
        p["maneuvers"][0]["with"] =
            serde_json::json!([fixtures.join("../osv-sim/thrusters.coefficients.json")]);
        let file = t.path().join("cfd.plan.json");
        std::fs::write(&file, p.to_string()).unwrap();
        let plan = t.path().join("plan");
        plan_fixture(file.to_str().unwrap(), &plan);
        let virt = t.path().join("virtual");
        synth_plan(&plan, &virt, &["--solver-frame"]);
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(plan.join("campaign.json")).unwrap())
                .unwrap();
        for run in manifest["runs"].as_array().unwrap() {
            assert_eq!(run["format"], solver);
            let id = run["id"].as_str().unwrap();
            let text = std::fs::read_to_string(virt.join(format!("tunnel-{id}.csv"))).unwrap();
            let rows: Vec<Vec<f64>> = text
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|w| w.parse().unwrap()).collect())
                .collect();
            // z up, y to port: Y and N change sign.
            let (path, out) = match solver {
                "openfoam" => {
                    let mut s = String::from("# Forces\n# Time  forces(pressure viscous porous) moment(pressure viscous porous)\n");
                    for c in &rows {
                        s.push_str(&format!(
                            "{:?}\t(({:?} {:?} 0) (0 0 0) (0 0 0)) ((0 0 {:?}) (0 0 0) (0 0 0))\n",
                            c[0], c[1], -c[2], -c[3]
                        ));
                    }
                    (format!("postProcessing/forces/{id}/0/forces.dat"), s)
                }
                "starccm" => {
                    let mut s = String::from("\"Physical Time: Physical Time (s)\",\"Fx Monitor: Fx Monitor (N)\",\"Fy Monitor: Fy Monitor (N)\",\"Mz Monitor: Mz Monitor (N-m)\"\n");
                    for c in &rows {
                        s.push_str(&format!("{:?},{:?},{:?},{:?}\n", c[0], c[1], -c[2], -c[3]));
                    }
                    (run["file"].as_str().unwrap().to_string(), s)
                }
                _ => {
                    let mut s = String::from("\"Accumulated Time Step\",\"Time [ s ]\",\"USER POINT,Force X [ N ]\",\"USER POINT,Force Y [ N ]\",\"USER POINT,Torque Z [ N m ]\"\n");
                    for (k, c) in rows.iter().enumerate() {
                        s.push_str(&format!(
                            "{},{:?},{:?},{:?},{:?}\n",
                            k + 1,
                            c[0],
                            c[1],
                            -c[2],
                            -c[3]
                        ));
                    }
                    (run["file"].as_str().unwrap().to_string(), s)
                }
            };
            let path = plan.join(path);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, out).unwrap();
        }
        identifies_the_truth(&plan.join("campaign.json"), &t.path().join("id"), 1e-8);
    }
}

/// Absolute noise (`noise`: σ of X, Y, N at the tested scale): the virtual PMM adds
/// exactly that white noise, and as the whole identification is linear in the records,
/// twice the σ (the same seeds) gives twice every predicted se and spread.
#[test]
fn absolute_noise_is_what_the_virtual_pmm_adds_and_scales_the_prediction() {
    let t = tempfile::tempdir().unwrap();
    let plan = t.path().join("plan");
    plan_osv(&plan);
    let write = |dir: &std::path::Path, noise: &[&str]| {
        pmm()
            .arg("synth")
            .arg(plan.join("prior-model.coefficients.json"))
            .args(["--config", "tunnel", "--samples-per-period", "200"])
            .args(noise)
            .arg("--plan")
            .arg(plan.join("runs.csv"))
            .arg("--out")
            .arg(dir)
            .assert()
            .success();
        std::fs::read_to_string(dir.join("tunnel-sway-2-U0.52.csv")).unwrap()
    };
    let clean = write(&t.path().join("clean"), &[]);
    let noisy = write(
        &t.path().join("noisy"),
        &["--noise-abs", "0.5,2,3", "--seed", "7"],
    );
    let rows = |s: &str| -> Vec<Vec<f64>> {
        s.lines()
            .skip(1)
            .map(|l| l.split(',').map(|w| w.parse().unwrap()).collect())
            .collect()
    };
    let (a, b) = (rows(&clean), rows(&noisy));
    for (c, sigma) in [(1, 0.5), (2, 2.0), (3, 3.0)] {
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| y[c] - x[c]).collect();
        let n = d.len() as f64;
        let sd = (d.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
        // n ≈ 600 samples: the sd of a sample sd is σ/√(2n) ≈ 3 %.
        assert!(
            (sd / sigma - 1.0).abs() < 0.12,
            "channel {c}: sd {sd} for σ {sigma}"
        );
    }
    let bad = pmm()
        .arg("synth")
        .arg(plan.join("prior-model.coefficients.json"))
        .args(["--noise-abs", "1,-2,3", "--plan"])
        .arg(plan.join("runs.csv"))
        .arg("--out")
        .arg(t.path().join("bad"))
        .assert()
        .code(2);
    assert!(stderr(&bad).contains("each ≥ 0, in N, N and N·m"));
    // The plan with absolute noise only: twice the σ, twice the se and spread.
    let mut spec = osv_spec();
    spec.noise_fraction = 0.0;
    let quality = |k: f64| {
        let mut s = spec.clone();
        s.noise = Some(pmm::studies::plan::spec::Noise {
            x_n: 0.5 * k,
            y_n: 2.0 * k,
            n_nm: 3.0 * k,
        });
        make_plan(&s, &prior(&s), &mc(3, 1))
            .unwrap()
            .quality
            .unwrap()
    };
    let (one, two) = (quality(1.0), quality(2.0));
    for (p, q) in one.derivatives.iter().zip(&two.derivatives) {
        assert!(
            (q.se / p.se - 2.0).abs() < 1e-6,
            "{}: {} {}",
            p.term,
            p.se,
            q.se
        );
        assert!((q.spread / p.spread - 2.0).abs() < 1e-6, "{}", p.term);
    }
}
