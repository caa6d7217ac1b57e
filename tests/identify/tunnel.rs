//! The bow tunnel thruster as a device (issue 17, thesis Sec. 4.3.2): the bollard
//! operating point by hand, bad input, commands during a maneuver, and consistency with
//! the captive-test route (bare hull + the measured increment).

use std::path::{Path, PathBuf};

use crate::common::*;
use pmm::coefficients::{merge, CoefficientFile};
use pmm::simulate::ShipModel;
use serde_json::Value;

/// The thesis's thruster (Tab. 4.11: D = 1.93 m, 317.5 rpm) at its bollard point
/// λ = 0.68, j = 0.91, on the k_t line of slope −0.6 through that point.
const BOLLARD: [&str; 8] = [
    "--diameter",
    "1.93",
    "--rate",
    "5.291666666666667",
    "--lambda",
    "0.68",
    "--kt-line",
    "-0.6,0.9882639889944105",
];

#[test]
fn the_bollard_point_is_the_one_computed_by_hand() {
    // By hand: k_t = λπj²/4 = 0.68 · π · 0.8281 / 4 = 0.442264; the line through it
    // has n₀ = 0.442264 + 0.6 · 0.91 = 0.988264.
    // Y_p = k_t ρ n² D⁴ = 0.442264 · 1025 · 28.00174 · 13.87488 = 176 124 N;
    // Y_r = Y_p / λ = 259 007 N.
    let out = pmm_ok(
        ["thruster", "tunnel"]
            .into_iter()
            .chain(BOLLARD)
            .chain(["--json"]),
    );
    let v: Value = serde_json::from_str(&out).unwrap();
    let get = |k: &str| v[k].as_f64().unwrap();
    assert!((get("j") - 0.91).abs() < 1e-12, "{out}");
    assert!((get("kt") - 0.442264).abs() < 1e-6);
    assert!((get("propeller_force_n") - 176_124.4).abs() < 0.5);
    assert!((get("total_force_n") - 259_006.5).abs() < 0.5);
    assert!((get("propeller_force_n") / get("total_force_n") - 0.68).abs() < 1e-12);
}

#[test]
fn bad_thruster_data_are_errors() {
    let with = |k: usize, v: &str| {
        let mut a: Vec<String> = BOLLARD.iter().map(|s| s.to_string()).collect();
        a[k] = v.into();
        a
    };
    for (args, needle) in [
        (with(5, "0"), "thrust_ratio λ = 0 is outside (0, 1]"),
        (with(1, "-1"), "diameter_m = -1 is not positive"),
        (with(3, "0"), "rate_hz = 0 is not positive"),
        (with(7, "0.6,-0.9"), "never meets λπj²/4"),
    ] {
        let a = pmm()
            .args(["thruster", "tunnel"])
            .args(&args)
            .current_dir(root())
            .assert()
            .code(2);
        assert_has(&stderr(&a), &[needle]);
    }
}

/// Bare hull, the increment to the tunnel-propeller hull, and a device calibrated to
/// that increment, all with the OSV's mass (Tab. 4.1, the fixture's).
struct Route {
    _dir: tempfile::TempDir,
    bare: PathBuf,
    increment: PathBuf,
    device: PathBuf,
}

fn route() -> Route {
    let dir = tempfile::tempdir().unwrap();
    let ship = CoefficientFile::read(&root().join("fixtures/osv-sim/hull.coefficients.json"))
        .unwrap()
        .ship;
    let with_mass = |src: &str, name: &str| {
        let mut f = CoefficientFile::read(&root().join(src)).unwrap();
        f.ship = ship.clone();
        let p = dir.path().join(name);
        f.write(&p).unwrap();
        p
    };
    let bare = with_mass("fixtures/osv-bare/truth.coefficients.json", "bare.json");
    let tunnel = with_mass("fixtures/osv-tunnel/truth.coefficients.json", "tunnel.json");
    let cmp = dir.path().join("cmp");
    pmm()
        .args(["compare"])
        .arg(&bare)
        .arg(&tunnel)
        .arg("--out")
        .arg(&cmp)
        .assert()
        .success();
    let increment = cmp.join("increment.coefficients.json");
    let device = dir.path().join("bow.json");
    pmm()
        .args(["thruster", "tunnel"])
        .args(BOLLARD)
        .args(["--x", "30", "--ship"])
        .arg(&bare)
        .arg("--increment")
        .arg(&increment)
        .arg("--out")
        .arg(&device)
        .current_dir(root())
        .assert()
        .success();
    Route {
        _dir: dir,
        bare,
        increment,
        device,
    }
}

fn model(files: &[&Path]) -> ShipModel {
    let f: Vec<CoefficientFile> = files
        .iter()
        .map(|p| CoefficientFile::read(p).unwrap())
        .collect();
    ShipModel::from_file(&merge(&f).unwrap()).unwrap()
}

/// At the campaign's speed, hull + device gives the Y0 and N0 of hull + increment,
/// which is the tunnel-propeller hull, to rounding.
#[test]
fn the_calibrated_device_gives_the_increments_y0_and_n0_at_the_campaign_speed() {
    let r = route();
    let a = model(&[&r.bare, &r.device]);
    let b = model(&[&r.bare, &r.increment]);
    let (_, fa) = a.system(a.u0, 0.0, 0.0, 0.0);
    let (_, fb) = b.system(b.u0, 0.0, 0.0, 0.0);
    for k in 1..3 {
        assert!(
            (fa[k] - fb[k]).abs() <= 1e-9 * fb[k].abs(),
            "channel {k}: {} vs {}",
            fa[k],
            fb[k]
        );
    }
    // Without a speed table the device gives its bollard force at its own position.
    let plain = r._dir.path().join("plain.json");
    pmm()
        .args(["thruster", "tunnel"])
        .args(BOLLARD)
        .args(["--x", "30", "--ship"])
        .arg(&r.bare)
        .arg("--out")
        .arg(&plain)
        .assert()
        .success();
    let (_, f0) = model(&[&r.bare, &plain]).system(1.0, 0.0, 0.0, 0.0);
    let (_, h0) = model(&[&r.bare]).system(1.0, 0.0, 0.0, 0.0);
    assert!((f0[1] - h0[1] - 259_006.5).abs() < 0.5);
    assert!((f0[2] - h0[2] - 30.0 * 259_006.5).abs() < 20.0);
}

/// The thesis's turn (thrusters amidships, 5 minutes) of hull + device file against
/// hull + increment: the file keeps the increment's other terms (ΔYv, ΔNr, ...) and the
/// device gives Y0 and N0, constant as the identified route's at the one speed
/// measured; the two turns agree to the integration's rounding (1e-9 relative).
#[test]
fn hull_and_device_turn_like_hull_and_increment() {
    let r = route();
    let thrusters = root().join("fixtures/osv-sim/thrusters.coefficients.json");
    let turn = |second: &Path| -> Value {
        let out = r._dir.path().join(format!(
            "turn-{}",
            second.file_stem().unwrap().to_str().unwrap()
        ));
        pmm()
            .arg("simulate")
            .arg(&r.bare)
            .arg(second)
            .arg(&thrusters)
            .args(["--rudder", "0", "--no-trim", "--duration", "300", "--out"])
            .arg(&out)
            .assert()
            .success();
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
    };
    let (a, b) = (turn(&r.device), turn(&r.increment));
    for (key, bound) in [
        ("advance_m", 1e-9),
        ("turning_diameter_m", 1e-9),
        ("drift_deg", 1e-9),
    ] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        println!("{key}: device {x:.1}, increment {y:.1}");
        assert!((x - y).abs() <= bound * y.abs(), "{key}: {x} vs {y}");
    }
}

#[test]
fn the_bow_thruster_switched_on_mid_way_turns_the_ship_from_then_on() {
    let r = route();
    let thrusters = root().join("fixtures/osv-sim/thrusters.coefficients.json");
    let out = r._dir.path().join("switch");
    pmm()
        .arg("simulate")
        .arg(&r.bare)
        .arg(&r.device)
        .arg(&thrusters)
        .args(["--rudder", "0", "--no-trim", "--duration", "300"])
        .args(["--tunnel", "bow=off", "--tunnel", "bow=1@120", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (ti, ri) = (
        head.iter().position(|h| *h == "t").unwrap(),
        head.iter().position(|h| *h == "r").unwrap(),
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[ti], v[ri])
        })
        .collect();
    let max_r = |from: f64, to: f64| {
        rows.iter()
            .filter(|(t, _)| *t >= from && *t < to)
            .fold(0.0f64, |m, (_, r)| m.max(r.abs()))
    };
    // The bare hull's own Y0, N0 turn it a little; the thruster many times more.
    assert!(
        max_r(200.0, 300.0) > 10.0 * max_r(0.0, 120.0),
        "{} vs {}",
        max_r(200.0, 300.0),
        max_r(0.0, 120.0)
    );
}

#[test]
fn commands_for_devices_the_model_lacks_and_bad_tables_are_errors() {
    let r = route();
    let a = pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--tunnel",
            "bow=1",
        ])
        .args(["--duration", "10"])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["no tunnel thruster `bow`", "none"]);
    let a = pmm()
        .arg("simulate")
        .arg(&r.bare)
        .arg(&r.device)
        .args(["--tunnel", "bow=2", "--duration", "10"])
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["--tunnel `bow=2`"]);
    // A speed table whose speeds do not increase.
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&r.device).unwrap()).unwrap();
    let t = v["tunnel_thrusters"][0]["speed_table"]
        .as_array_mut()
        .unwrap();
    let mut slower = t[0].clone();
    slower["speed_mps"] = Value::from(1.0);
    t.push(slower);
    std::fs::write(&r.device, v.to_string()).unwrap();
    let a = pmm()
        .arg("simulate")
        .arg(&r.bare)
        .arg(&r.device)
        .args(["--duration", "10"])
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["speed_table speeds do not increase"]);
}

#[test]
fn a_schedule_commands_the_bow_thruster_by_its_name() {
    let r = route();
    let plan = r._dir.path().join("plan.csv");
    std::fs::write(&plan, "t,delta_deg,bow\n0,0,0\n60,0,-1\n").unwrap();
    let thrusters = root().join("fixtures/osv-sim/thrusters.coefficients.json");
    let run = |extra: &[&str]| {
        let out = r._dir.path().join(format!("sched-{}", extra.len()));
        pmm()
            .arg("simulate")
            .arg(&r.bare)
            .arg(&r.device)
            .arg(&thrusters)
            .args(["--maneuver", "schedule", "--commands"])
            .arg(&plan)
            .args(["--no-trim", "--duration", "200", "--out"])
            .arg(&out)
            .args(extra)
            .assert()
            .success();
        std::fs::read_to_string(out.join("trajectory.csv")).unwrap()
    };
    // Reversed from 60 s: the same as the flags saying so.
    assert_eq!(
        run(&[]),
        run(&["--tunnel", "bow=0", "--tunnel", "bow=-1@60"])
    );
    std::fs::write(&plan, "t,delta_deg,stern\n0,0,1\n").unwrap();
    let a = pmm()
        .arg("simulate")
        .arg(&r.bare)
        .arg(&r.device)
        .args(["--maneuver", "schedule", "--commands"])
        .arg(&plan)
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["column `stern`", "bow"]);
}
