//! Towing-tank records (spec §2 extensions): `fixtures/tank-pmm` (TDMS and MAT files,
//! raw strut channels through a calibration, zero readings with a drift, the motion
//! logged with a clock offset and no `phase_time`) identifies to its CSV twin
//! `fixtures/formats/tank-totals`; a phase error moves the acceleration derivatives
//! as the rotation of the harmonics predicts; each warning fires on the case it
//! names; every bad case is a clear error.

use crate::common::{assert_has, pmm, root, stderr, stdout, Scratch};

use pmm::core::motion::{Motion, TestKind};
use pmm::identify::{identify_campaign, solve_pure, IdentifyOptions, IdentifyReport, WarningKind};
use pmm::ingest::read_campaign;
use serde_json::{json, Value};
use std::f64::consts::PI;
use std::path::Path;

fn identify(path: &Path) -> IdentifyReport {
    let c = read_campaign(path).unwrap_or_else(|e| panic!("{e:?}"));
    identify_campaign(&c, &IdentifyOptions::default()).unwrap_or_else(|e| panic!("{e:?}"))
}

fn derivative(r: &IdentifyReport, name: &str) -> (f64, f64) {
    let d = r.groups[0]
        .derivatives
        .iter()
        .find(|d| d.term.name() == name)
        .unwrap_or_else(|| panic!("no {name}"));
    (d.nd, d.si)
}

#[test]
fn tank_campaign_reproduces_its_csv_twin_without_phase_time() {
    let manifest = root().join("fixtures/tank-pmm/campaign.json");
    assert!(!std::fs::read_to_string(&manifest)
        .unwrap()
        .contains("phase_time"));
    let tank = identify(&manifest);
    let twin = identify(&root().join("fixtures/formats/tank-totals/campaign.json"));
    assert_eq!(
        tank.groups[0].derivatives.len(),
        twin.groups[0].derivatives.len()
    );
    let mut worst = 0.0f64;
    for d in &twin.groups[0].derivatives {
        let (nd, _) = derivative(&tank, &d.term.name());
        let rel = (nd - d.nd).abs() / d.nd.abs().max(1e-12);
        worst = worst.max(rel);
    }
    assert!(worst < 1e-6, "worst relative difference {worst:e}");
    // The clock offsets the script wrote (13.7 s + 2.9 s per run) are phase zero.
    for (k, run) in tank.runs.iter().enumerate() {
        let m = run.measured.as_ref().expect("measured");
        assert!(m.used);
        let period = 2.0 * PI / m.omega.value;
        let off = (m.phase_time.value - (13.7 + 2.9 * k as f64)) / period;
        assert!((off - off.round()).abs() < 1e-9, "{} {off}", run.spec.id);
        assert!((m.omega.value / run.spec.motion.omega - 1.0).abs() < 1e-12);
    }
    assert!(
        tank.warnings.iter().all(|w| w.kind != WarningKind::Motion),
        "{:?}",
        tank.warnings
    );
}

#[test]
fn a_one_degree_phase_error_moves_the_acceleration_derivatives_as_predicted() {
    let s = Scratch::of("fixtures/tank-pmm");
    let omega = 0.20822491108642024;
    let t0 = 13.7 + 2.9; // the sway run's clock offset
    let delta = 1f64.to_radians();
    let run_with = |phase: f64| {
        s.edit_run("bare-sway-U2", |r| {
            r["motion_source"] = json!("nominal");
            r["phase_time"] = json!(phase);
        });
        identify(&s.path("campaign.json"))
    };
    let exact = run_with(t0);
    let shifted = run_with(t0 + delta / omega);
    // The shifted run names the phase error.
    assert!(shifted
        .warnings
        .iter()
        .any(|w| w.kind == WarningKind::Motion && w.message.contains("phase zero")));
    // Theory: θ' = θ − δ turns harmonic k by kδ; Tab. 5.5 on the turned harmonics.
    let fit = exact
        .runs
        .iter()
        .find(|r| r.spec.id == "bare-sway-U2")
        .unwrap();
    let y = &fit.fits[1].series;
    let mut h = [y.a0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 1..=3 {
        let (a, b) = (y.cos_coef(k), y.sin_coef(k));
        let (s, c) = (k as f64 * delta).sin_cos();
        h[2 * k - 1] = a * c + b * s;
        h[2 * k] = b * c - a * s;
    }
    // The dynamometer's totals get the rigid-body force of the motion back, m·v̇ =
    // −m v̂ ω sin θ' with the phase the run is given: it does not turn with the rest.
    let rigid_b1 = -1358.0 * fit.spec.motion.v_amp * omega;
    let (sd, cd) = delta.sin_cos();
    let (a1, b1) = (y.cos_coef(1), y.sin_coef(1) - rigid_b1);
    h[1] = a1 * cd + b1 * sd;
    h[2] = b1 * cd - a1 * sd + rigid_b1;
    let predicted = solve_pure(&[(fit.spec.motion.v_amp, omega, h)]);
    let (_, before) = derivative(&exact, "Yvdot");
    let (_, after) = derivative(&shifted, "Yvdot");
    assert!(
        ((after - predicted[2]) / predicted[2]).abs() < 1e-9,
        "{after} against {}",
        predicted[2]
    );
    let moved = (after / before - 1.0).abs();
    assert!(moved > 0.005, "a 1° phase error moves Y'vdot by {moved}");
    // Measured (the default), the same record gives the exact derivative back.
    s.edit_run("bare-sway-U2", |r| {
        r.as_object_mut().unwrap().remove("motion_source");
    });
    let measured = identify(&s.path("campaign.json"));
    let (_, m) = derivative(&measured, "Yvdot");
    assert!(((m - before) / before).abs() < 1e-9);
}

#[test]
fn measured_against_manifest_checks_name_the_runs() {
    let s = Scratch::of("fixtures/tank-pmm");
    s.edit_run("bare-sway-U2", |r| {
        r["amplitude"]["v"] = json!(0.18073922282301277 * 1.03)
    });
    s.edit_run("bare-yaw-U2", |r| {
        r["omega"] = json!(0.20822491108642024 * 1.01)
    });
    s.edit_run("bare-surge-U2", |r| {
        r["phase_time"] = json!(13.7 + 1f64.to_radians() / 0.20822491108642024)
    });
    let out = s.identify(&[], 0);
    assert_has(
        &out,
        &[
            "bare-sway-U2",
            "the measured amplitude v = 0.180739 m/s differs from the manifest's",
            "bare-yaw-U2",
            "the measured ω = 0.208225 rad/s differs from the manifest's 0.210307 rad/s by -0.99 %",
            "bare-surge-U2",
            "1° from the manifest's phase_time",
        ],
    );
    // Within the limits, nothing is said.
    let t = Scratch::of("fixtures/tank-pmm");
    t.edit_run("bare-sway-U2", |r| {
        r["amplitude"]["v"] = json!(0.18073922282301277 * 1.01)
    });
    assert!(!t.identify(&[], 0).contains("differs from the manifest"));
}

/// A CSV tank campaign of the twin's sway and sway-yaw runs: the dynamometer's
/// columns as they are, and the motion logged as `sway_mm` and `yaw_deg` (to port,
/// record axes), made by `motion(run, t)` = (y [m], ψ [rad]) in ship axes.
fn csv_campaign(dir: &Path, motion: &dyn Fn(&Motion, f64) -> (f64, f64)) {
    let src = root().join("fixtures/formats/tank-totals");
    let mut m: Value =
        serde_json::from_str(&std::fs::read_to_string(src.join("campaign.json")).unwrap()).unwrap();
    let runs: Vec<Value> = m["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["test"] != "surge")
        .cloned()
        .collect();
    let mut out = Vec::new();
    for mut r in runs {
        let kind = TestKind::parse(r["test"].as_str().unwrap()).unwrap();
        let a = &r["amplitude"];
        let nominal = Motion::new(
            kind,
            r["speed"].as_f64().unwrap(),
            r["omega"].as_f64().unwrap(),
            0.0,
            0.0,
            a["v"].as_f64().unwrap_or(0.0),
            a["r"].as_f64().unwrap_or(0.0),
        );
        let file = r["file"].as_str().unwrap().to_string();
        let text = std::fs::read_to_string(src.join(&file)).unwrap();
        let mut csv = String::new();
        for (i, line) in text.lines().enumerate() {
            if i == 0 {
                csv += &format!("{line},sway_mm,yaw_deg\n");
                continue;
            }
            let t: f64 = line.split(',').next().unwrap().parse().unwrap();
            let (y, psi) = motion(&nominal, t);
            csv += &format!("{line},{},{}\n", -1000.0 * y, -psi.to_degrees());
        }
        std::fs::write(dir.join(&file), csv).unwrap();
        r["motion"] = match kind {
            TestKind::Sway => json!({"y": "-sway_mm"}),
            TestKind::Yaw => json!({"psi": "-yaw_deg"}),
            _ => json!({"y": "-sway_mm", "psi": "-yaw_deg"}),
        };
        r["units"] = json!({"y": "mm", "psi": "deg"});
        out.push(r);
    }
    m["runs"] = Value::Array(out);
    std::fs::write(
        dir.join("campaign.json"),
        serde_json::to_string_pretty(&m).unwrap(),
    )
    .unwrap();
}

fn exact(m: &Motion, t: f64) -> (f64, f64) {
    (m.origin_in_solver(t).1, m.psi(t))
}

#[test]
fn a_motion_that_is_not_harmonic_or_out_of_phase_is_named() {
    let d = tempfile::tempdir().unwrap();
    csv_campaign(d.path(), &exact);
    let ok = identify(&d.path().join("campaign.json"));
    assert!(
        ok.warnings.iter().all(|w| w.kind != WarningKind::Motion),
        "{:?}",
        ok.warnings
    );
    // A 3 % third harmonic in the sway position: v = ẏ holds 9 % of it.
    csv_campaign(d.path(), &|m, t| {
        let (y, psi) = exact(m, t);
        let th = m.theta(t);
        (y + 0.03 * m.v_amp / m.omega * (3.0 * th).sin(), psi)
    });
    let r = identify(&d.path().join("campaign.json"));
    let w: Vec<_> = r
        .warnings
        .iter()
        .filter(|w| w.kind == WarningKind::Motion)
        .collect();
    assert!(
        w.iter().any(|w| w.run.as_deref() == Some("bare-sway-U2")
            && w.message.contains("not moving harmonically")),
        "{w:?}"
    );
    // The sway of the combined runs 2° late against the yaw.
    csv_campaign(d.path(), &|m, t| {
        let lag = 2f64.to_radians() / m.omega;
        let yaw_only = Motion::new(m.kind, m.speed, m.omega, 0.0, 0.0, 0.0, m.r_amp);
        let sway = m.origin_in_solver(t).1 - yaw_only.origin_in_solver(t).1;
        let sway_late = m.origin_in_solver(t - lag).1 - yaw_only.origin_in_solver(t - lag).1;
        (m.origin_in_solver(t).1 - sway + sway_late, m.psi(t))
    });
    let r = identify(&d.path().join("campaign.json"));
    assert!(
        r.warnings.iter().any(|w| w.kind == WarningKind::Motion
            && w.run.as_deref() == Some("bare-sway-yaw-1-U2")
            && w.message.contains("where Tab. 5.3 has them in phase")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn a_noisy_zero_reading_is_named() {
    let s = Scratch::of("fixtures/tank-pmm");
    // A zero stretch of the record itself: the first second, where the model moves.
    s.edit_run("bare-sway-U2", |r| {
        r["tare"] = json!({"window": [16.6, 26.6]});
    });
    let out = s.identify(&[], 0);
    assert_has(&out, &["bare-sway-U2", "the zero reading of Y spreads by"]);
}

/// A scratch tank campaign with one run edited, expected to fail with exit 2.
fn fails_with(edit: impl FnOnce(&mut Value, &Path), parts: &[&str]) {
    let s = Scratch::of("fixtures/tank-pmm");
    let mut m = s.manifest();
    edit(&mut m, s.dir.path());
    s.set_manifest(&m);
    let err = s.fails();
    assert_has(&err, parts);
}

fn run_mut<'a>(m: &'a mut Value, id: &str) -> &'a mut Value {
    m["runs"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|r| r["id"] == id)
        .unwrap()
}

#[test]
fn bad_tank_manifests_and_files_are_clear_errors() {
    fails_with(
        |m, _| run_mut(m, "bare-sway-U2")["channels"]["pmm/Fx"] = json!("1.0005*pmm/chl"),
        &["no channel `pmm/chl` (in `columns.X`); the nearest is `pmm/ch1`; the file has `pmm/ch1`"],
    );
    fails_with(
        |m, _| {
            let r = run_mut(m, "bare-sway-U2");
            r["channels"]["a"] = json!("2*b");
            r["channels"]["b"] = json!("pmm/ch1 - a");
        },
        &["channel `a` is defined in terms of itself (a → b → a)"],
    );
    fails_with(
        |m, _| m["channels"] = json!({"pmm/Fx": "pmm/ch1"}),
        &["`channels.pmm/Fx`", "defined twice"],
    );
    fails_with(
        |m, _| run_mut(m, "bare-sway-U2")["tare"]["after"] = json!("gone.tdms"),
        &["`tare.after`", "the zero file does not exist"],
    );
    fails_with(
        |m, _| run_mut(m, "bare-sway-U2")["columns"]["Y"] = json!("pmm/Fy_fwd + * pmm/Fy_aft"),
        &["`columns.Y`", "cannot be read", "expected a channel name"],
    );
    fails_with(
        |m, d| {
            let mut h = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Thu Dec 17 2026 HDF5 schema 1.00 .".to_vec();
            h.resize(512, b' ');
            h.extend(b"\x89HDF\r\n\x1a\n");
            h.resize(2048, 0);
            std::fs::write(d.join("v73.mat"), h).unwrap();
            run_mut(m, "bare-sway-yaw-1-U2")["file"] = json!("v73.mat");
        },
        &["MATLAB 7.3 (HDF5)", "save it with `save(file, '-v7')`"],
    );
    fails_with(
        |m, d| {
            std::fs::copy(
                root().join("fixtures/tank-pmm/bad/mismatched-waveform.tdms"),
                d.join("w.tdms"),
            )
            .unwrap();
            let r = run_mut(m, "bare-sway-U2");
            r["file"] = json!("w.tdms");
            r["columns"] = json!({"X": "pmm/ch1", "Y": "pmm/ch2", "N": "pmm/ch1"});
            r.as_object_mut().unwrap().remove("motion");
            r.as_object_mut().unwrap().remove("tare");
            r.as_object_mut().unwrap().remove("channels");
        },
        &[
            "do not share one waveform timing",
            "`pmm/ch2` (start 0 s, step 0.2 s, 10 samples)",
        ],
    );
    fails_with(
        |m, _| run_mut(m, "bare-sway-U2")["motion"]["y"] = json!("pmm/carriage_mps"),
        &["the measured motion cannot be used", "motion channel `y`"],
    );
}

#[test]
fn two_tone_motion_is_refused() {
    let d = tempfile::tempdir().unwrap();
    csv_campaign(d.path(), &|m, t| {
        let (y, psi) = exact(m, t);
        (y + 0.4 * m.v_amp / m.omega * (1.37 * m.theta(t)).sin(), psi)
    });
    let a = pmm()
        .arg("identify")
        .arg(d.path().join("campaign.json"))
        .arg("--out")
        .arg(d.path().join("out"))
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["bare-sway-U2", "does not oscillate at one frequency"],
    );
}

#[test]
fn inspect_reads_tdms_and_mat() {
    let a = pmm()
        .args(["inspect", "fixtures/tank-pmm/bare-yaw-U2.tdms"])
        .current_dir(root())
        .assert()
        .success();
    assert_has(
        &stdout(&a),
        &[
            "format tdms",
            "`pmm/ch2`",
            "`pmm/yaw_deg`",
            "waveform timing",
            "257 samples",
        ],
    );
    let a = pmm()
        .args([
            "inspect",
            "fixtures/tank-pmm/bare-sway-yaw-1-U2.mat",
            "--json",
        ])
        .current_dir(root())
        .assert()
        .success();
    let v: Value = serde_json::from_str(&stdout(&a)).unwrap();
    assert_eq!(v["format"], "mat");
    assert_eq!(v["time_column"], "data.t");
    assert_eq!(v["samples"], 257);
    let a = pmm()
        .args(["inspect", "fixtures/tank-pmm/bare-sway-yaw-2-U2.mat"])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &[
            "raw (257×7 matrix: name its columns in mat_columns)",
            "--mat-columns NAME=COL,COL,",
        ],
    );
    // Named as the manifest names them, the matrix's columns read.
    let cols = "raw=t,ch1,ch2,ch3,sway_mm,yaw_deg,carriage_mps";
    let a = pmm()
        .args([
            "inspect",
            "fixtures/tank-pmm/bare-sway-yaw-2-U2.mat",
            "--mat-columns",
            cols,
        ])
        .current_dir(root())
        .assert()
        .success();
    assert_has(
        &stdout(&a),
        &["`ch2`", "`yaw_deg`", "time `t`: 257 samples"],
    );
    // A list of the wrong length says how many columns the matrix has.
    let a = pmm()
        .args([
            "inspect",
            "fixtures/tank-pmm/bare-sway-yaw-2-U2.mat",
            "--mat-columns",
            "raw=t,ch1",
        ])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["mat_columns names 2 columns of `raw`, which is 257×7; fix: name each of its 7 columns"],
    );
    let a = pmm()
        .args([
            "inspect",
            "fixtures/tank-pmm/bare-sway-yaw-2-U2.mat",
            "--mat-columns",
            "raw",
        ])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["--mat-columns `raw`: write the matrix's name, `=`"],
    );
}

#[test]
fn a_tank_run_reads_one_file() {
    fails_with(
        |m, _| {
            let r = run_mut(m, "bare-sway-U2");
            r["file"] = json!(["bare-sway-U2.tdms", "bare-yaw-U2.tdms"]);
        },
        &["`file`", "read from one file"],
    );
}
