//! No silent wrong answer (issue 12): every case a new user and a mutation fuzzer found
//! gives a clear error (exit 2, nothing written) or a flagged result (exit 4), and text
//! for people shows no Rust formatting.

use std::time::Duration;

use crate::common::*;
use serde_json::Value;

/// The thrusters at 35°, 5 minutes from u = U0: the turn the identified bare hull
/// cannot make.
const BARE_AT_35: [&str; 6] = [
    "fixtures/osv-sim/thrusters.coefficients.json",
    "--rudder",
    "35",
    "--no-trim",
    "--duration",
    "300",
];

/// The noise-free bare-hull fixture identified into a temporary folder.
fn identified_bare() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    pmm()
        .args(["identify", "fixtures/osv-bare/campaign.json", "--out"])
        .arg(dir.path())
        .current_dir(root())
        .assert()
        .success();
    dir
}

fn text(b: &[u8]) -> String {
    crate::common::rendered(String::from_utf8_lossy(b).into_owned())
}

/// Text meant for people: no Debug formatting, no OS error codes, no `-0`, no
/// 17-digit floats.
fn assert_for_people(s: &str) {
    let digits = s
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.split_once('.').map(|(_, f)| f.len()))
        .max()
        .unwrap_or(0);
    assert!(digits < 12, "a number with {digits} decimals in:\n{s}");
    for bad in [
        "Some(",
        "None",
        "..=",
        "os error",
        "(Steered)",
        "(Off)",
        "Rk4",
        "-0.000",
    ] {
        assert!(!s.contains(bad), "`{bad}` in:\n{s}");
    }
}

#[test]
fn readme_first_command_names_the_diverged_configuration_and_ranks_only_the_valid_one() {
    let out = tempfile::tempdir().unwrap();
    let a = pmm()
        .args(["run", "fixtures/osv-both/campaign.json"])
        .args(README_RUN)
        .arg("--out")
        .arg(out.path())
        .current_dir(root())
        .assert()
        .code(4);
    let err = text(&a.get_output().stderr);
    assert_has(
        &err,
        &[
            "simulate    ran, NOT VALID: bare",
            "rank        ran, NOT VALID: bare",
            "uncertainty ran, NOT VALID: bare",
            "diverged",
        ],
    );
    assert_for_people(&err);
    assert_for_people(&text(&a.get_output().stdout));
    let m: Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("simulate/bare/metrics.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["valid"], false);
    assert_eq!(m["diverged"]["kind"], "drift");
    assert!(
        m["imo"].as_array().unwrap().is_empty(),
        "no IMO verdict on a diverged turn"
    );
    let t: Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("simulate/tunnel/metrics.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(t["valid"], true);
    assert!(
        !out.path().join("rank/bare").exists(),
        "a diverged turn is not ranked"
    );
    assert!(out.path().join("rank/tunnel/sensitivity.csv").exists());
    assert!(!out.path().join("reduce/bare").exists());
    let html = std::fs::read_to_string(out.path().join("report.html")).unwrap();
    let first = html
        .find("Validity of the results")
        .expect("validity section");
    assert!(first < html.find("Inputs").unwrap(), "validity comes first");
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("run.json")).unwrap())
            .unwrap();
    let stages = run.as_array().unwrap();
    assert!(stages
        .iter()
        .any(|s| s["stage"] == "simulate" && s["status"] == "invalid"));
}

#[test]
fn an_identified_bare_hull_with_thrusters_at_35_degrees_diverges_with_status_4() {
    let dir = identified_bare();
    let a = pmm()
        .arg("simulate")
        .arg(dir.path().join("bare.coefficients.json"))
        .args(BARE_AT_35)
        .arg("--out")
        .arg(dir.path().join("sim"))
        .current_dir(root())
        .assert()
        .code(4);
    let out = text(&a.get_output().stdout);
    assert_has(
        &out,
        &[
            "DIVERGED",
            "not valid",
            "outside the tested motion: r′ = rL/U0 reaches",
        ],
    );
    assert!(!out.contains("pass"), "no IMO verdict: {out}");
    assert_for_people(&out);
    let csv = std::fs::read_to_string(dir.path().join("sim/trajectory.csv")).unwrap();
    assert!(csv.lines().count() > 2, "what was simulated is written");
    let m: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("sim/metrics.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["valid"], false);
    assert!(m["envelope"]
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e["variable"] == "r"));
    assert!(
        !std::fs::read_to_string(dir.path().join("sim/metrics.json"))
            .unwrap()
            .contains("null")
    );
}

#[test]
fn a_model_without_delta_terms_cannot_be_steered() {
    let a = pmm()
        .args([
            "simulate",
            "fixtures/osv-sim/hull.coefficients.json",
            "--rudder",
            "35",
            "--no-trim",
        ])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(&text(&a.get_output().stderr), &["no δ term", "--rudder 0"]);
}

#[test]
fn negative_numbers_parse_after_a_flag() {
    let a = pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--rudder",
            "-35",
            "--duration",
            "200",
        ])
        .current_dir(root())
        .assert()
        .success();
    let out = text(&a.get_output().stdout);
    assert_for_people(&out);
    assert_has(&out, &["advance"]);
}

#[test]
fn steering_limits_and_step_counts_are_checked() {
    for (flags, want) in [
        (vec!["--max-rudder", "-5"], "largest angle"),
        (vec!["--rudder-rate", "-1"], "largest rate"),
        (vec!["--rudder-lag", "-1"], "time constant"),
        (vec!["--duration", "1e12"], "2000000"),
        (vec!["--step", "1e-9", "--duration", "100"], "2000000"),
        (vec!["--step", "-0.1"], "must be positive"),
    ] {
        let a = pmm()
            .args(["simulate", "fixtures/mariner/mariner.coefficients.json"])
            .args(&flags)
            .current_dir(root())
            .timeout(Duration::from_secs(60))
            .assert()
            .code(2);
        let err = text(&a.get_output().stderr);
        assert_has(&err, &[want]);
        assert_for_people(&err);
    }
    // The same limits in a coefficient file.
    let dir = tempfile::tempdir().unwrap();
    let mut m: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/mariner/mariner.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    m["rudder"]["max_deg"] = Value::from(-40.0);
    let p = dir.path().join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    let a = pmm().arg("simulate").arg(&p).assert().code(2);
    assert_has(&text(&a.get_output().stderr), &["rudder.max_deg is -40"]);
}

#[test]
fn unknown_and_duplicated_manifest_keys_are_errors() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| {
        let u = r.as_object_mut().unwrap().remove("frame").unwrap();
        r["unit"] = serde_json::json!({"force": "kN"});
        let _ = u;
    });
    let err = s.fails();
    assert_has(
        &err,
        &["`unit`: unknown key; did you mean `units`?", "bare-sway-U2"],
    );
    assert!(!s.path("out").exists());
    // Top level and ship.
    let s = Scratch::new();
    let mut m = s.manifest();
    m["reference_sped"] = Value::from(2.0);
    m["ship"]["lp"] = Value::from(1.0);
    s.set_manifest(&m);
    assert_has(
        &s.fails(),
        &["did you mean `reference_speed`", "did you mean `lpp`"],
    );
    // An axis map that turns the frame left-handed, and one with an unknown axis.
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| {
        r["axes"] = serde_json::json!({"x": "x", "y": "-y", "z": "z"})
    });
    assert_has(&s.fails(), &["left-handed", "axes"]);
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| {
        r["axes"] = serde_json::json!({"x": "forward"})
    });
    assert_has(&s.fails(), &["`axes.x`", "not a record axis"]);
    // A duplicated key: the text is written by hand.
    let s = Scratch::new();
    let t = std::fs::read_to_string(s.path("campaign.json")).unwrap();
    let t = t.replacen(
        "\"reference_speed\": 2.0",
        "\"reference_speed\": 2.0, \"reference_speed\": 3.0",
        1,
    );
    std::fs::write(s.path("campaign.json"), t).unwrap();
    assert_has(&s.fails(), &["`reference_speed` is given twice"]);
}

#[test]
fn duplicated_columns_are_errors() {
    let s = Scratch::new();
    s.edit_csv("bare-sway-U2.csv", |l| l[0] = "time,X,Y,Y".into());
    s.edit_run("bare-sway-U2", |r| r["columns"]["N"] = Value::from("Y"));
    assert_has(&s.fails(), &["names column `Y` twice (columns 3 and 4)"]);
}

#[test]
fn a_flipped_pure_sway_amplitude_is_named() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| r["amplitude"]["v"] = Value::from(-0.7));
    let err = s.identify(&[], 0);
    assert_has(
        &err,
        &[
            "warning [inconsistent] run `bare-sway-yaw-1-U2`",
            "warning [sign] run `bare-sway-U2`",
            "sway damping Y′v is positive",
        ],
    );
    // The consistent fixture has no such warning.
    let s = Scratch::new();
    let err = s.identify(&[], 0);
    assert!(
        !err.contains("inconsistent") && !err.contains("[sign]"),
        "{err}"
    );
}

#[test]
fn a_record_of_zeros_is_named() {
    let s = Scratch::new();
    s.edit_csv("bare-yaw-U2.csv", |l| {
        for line in l.iter_mut().skip(1) {
            let t = line.split(',').next().unwrap().to_string();
            *line = format!("{t},0,0,0");
        }
    });
    let err = s.identify(&[], 0);
    assert_has(
        &err,
        &["warning [constant-channel] run `bare-yaw-U2`: channel Y is constant"],
    );
}

#[test]
fn values_beyond_any_test_are_errors_not_nulls() {
    for (line, value) in [(5, "1e300"), (7, "-1e308")] {
        let s = Scratch::new();
        s.set_cell("bare-sway-U2.csv", line, 2, value);
        let err = s.fails();
        assert_has(&err, &["bare-sway-U2.csv:", "beyond ±1e15 N"]);
    }
    for amp in [1e-320, 1e103, -7e199] {
        let s = Scratch::new();
        s.edit_run("bare-sway-yaw-1-U2", |r| {
            r["amplitude"]["v"] = Value::from(amp)
        });
        let a = pmm()
            .arg("identify")
            .arg(s.path("campaign.json"))
            .arg("--out")
            .arg(s.path("out"))
            .timeout(Duration::from_secs(60))
            .assert()
            .code(2);
        assert_has(&text(&a.get_output().stderr), &["amplitude.v", "|v̂|/U"]);
    }
}

#[test]
fn record_paths_stay_inside_and_only_regular_files_are_read() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| {
        r["file"] = Value::from("../../etc/passwd")
    });
    assert_has(
        &s.fails(),
        &["outside the manifest's folder", "allow_outside_paths"],
    );
    let s = Scratch::new();
    std::fs::create_dir(s.path("folder")).unwrap();
    s.edit_run("bare-sway-U2", |r| r["file"] = Value::from("folder"));
    let err = s.fails();
    assert_has(
        &err,
        &["a folder with no force.dat", "OpenFOAM time folders"],
    );
    assert_for_people(&err);
    #[cfg(unix)]
    {
        let s = Scratch::new();
        let fifo = s.path("fifo.csv");
        let ok = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .map(|x| x.success());
        if ok.unwrap_or(false) {
            s.edit_run("bare-sway-U2", |r| r["file"] = Value::from("fifo.csv"));
            let a = pmm()
                .arg("identify")
                .arg(s.path("campaign.json"))
                .arg("--out")
                .arg(s.path("out"))
                .timeout(Duration::from_secs(60))
                .assert()
                .code(2);
            assert_has(&text(&a.get_output().stderr), &["not a regular file"]);
        }
    }
}

#[test]
fn coefficient_files_are_strict() {
    let dir = tempfile::tempdir().unwrap();
    let src =
        std::fs::read_to_string(root().join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
    let p = dir.path().join("m.json");
    std::fs::write(
        &p,
        src.replacen("\"reference_speed\"", "\"reference_sped\"", 1),
    )
    .unwrap();
    let a = pmm().arg("simulate").arg(&p).assert().code(2);
    assert_has(
        &text(&a.get_output().stderr),
        &["did you mean `reference_speed`"],
    );
    std::fs::write(
        &p,
        src.replacen(
            "\"derivatives\": {",
            "\"derivatives\": {\"X0\": {\"nd\": 1}, ",
            1,
        ),
    )
    .unwrap();
    let a = pmm().arg("simulate").arg(&p).assert().code(2);
    assert_has(&text(&a.get_output().stderr), &["`X0` is given twice"]);
}

#[test]
fn schedules_are_strict() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.csv");
    for (body, want) in [
        ("t,delta\n0,10\n", "did you mean `delta_deg`"),
        ("t,delta_deg,t\n0,10,0\n", "twice"),
        ("t,delta_deg\n10,5\n5,0\n", "goes back"),
    ] {
        std::fs::write(&p, body).unwrap();
        let a = pmm()
            .args([
                "simulate",
                "fixtures/mariner/mariner.coefficients.json",
                "--maneuver",
                "schedule",
                "--commands",
            ])
            .arg(&p)
            .current_dir(root())
            .assert()
            .code(2);
        assert_has(&text(&a.get_output().stderr), &[want]);
    }
}

#[test]
fn a_diverging_reference_turn_is_not_ranked() {
    let dir = identified_bare();
    let a = pmm()
        .arg("sensitivity")
        .arg(dir.path().join("bare.coefficients.json"))
        .args(BARE_AT_35)
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &text(&a.get_output().stderr),
        &["reference maneuver diverged"],
    );
}

#[test]
fn readme_commands_print_no_rust_formatting() {
    let dir = tempfile::tempdir().unwrap();
    let cmds: Vec<Vec<String>> = vec![
        vec![
            "identify".into(),
            "fixtures/osv-bare/campaign.json".into(),
            "--out".into(),
            dir.path().join("id").display().to_string(),
        ],
        vec![
            "simulate".into(),
            "fixtures/osv-sim/hull.coefficients.json".into(),
            "fixtures/osv-sim/thrusters.coefficients.json".into(),
            "--no-trim".into(),
            "--rudder".into(),
            "30".into(),
            "--thruster".into(),
            "starboard=off".into(),
            "--duration".into(),
            "300".into(),
        ],
        vec![
            "simulate".into(),
            "fixtures/mariner/mariner.coefficients.json".into(),
            "--maneuver".into(),
            "zigzag".into(),
            "--rudder".into(),
            "10".into(),
            "--heading".into(),
            "10".into(),
            "--duration".into(),
            "400".into(),
        ],
        vec![
            "inspect".into(),
            "fixtures/osv-bare/bare-sway-U2.csv".into(),
            "--omega".into(),
            "0.053763".into(),
        ],
        vec![
            "compare".into(),
            "fixtures/osv-bare/truth.coefficients.json".into(),
            "fixtures/osv-tunnel/truth.coefficients.json".into(),
        ],
    ];
    for c in cmds {
        let a = pmm().args(&c).current_dir(root()).assert();
        let o = a.get_output();
        assert!(
            o.status.code().is_some_and(|x| x == 0 || x == 4),
            "{c:?}: {}",
            text(&o.stderr)
        );
        assert_for_people(&text(&o.stdout));
        assert_for_people(&text(&o.stderr));
    }
}

#[test]
fn flags_out_of_range_are_errors() {
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "compare",
                "fixtures/osv-bare/truth.coefficients.json",
                "fixtures/osv-tunnel/truth.coefficients.json",
                "--threshold",
                "NaN",
            ],
            "--threshold",
        ),
        (
            vec![
                "sensitivity",
                "fixtures/osv-sim/hull.coefficients.json",
                "fixtures/osv-sim/azimuth.coefficients.json",
                "--rudder",
                "0",
                "--no-trim",
                "--duration",
                "300",
                "--terms",
                "Yr",
                "--threshold",
                "NaN",
            ],
            "threshold",
        ),
        (
            vec![
                "inspect",
                "fixtures/osv-bare/bare-sway-U2.csv",
                "--period",
                "1e-300",
            ],
            "--omega between",
        ),
        (
            vec![
                "identify",
                "fixtures/osv-bare/campaign.json",
                "--periods",
                "0",
            ],
            "--periods 0",
        ),
        (
            vec![
                "simulate",
                "fixtures/mariner/mariner.coefficients.json",
                "--rudder",
                "NaN",
            ],
            "not a number",
        ),
        (
            vec![
                "thruster",
                "points",
                "--data",
                "../shared/reference/osv-azimuth-thruster.csv",
                "--resistance",
                "NaN",
                "--calibrate",
                "0.23,0.81,0.91",
            ],
            "--resistance",
        ),
        (
            vec![
                "synth",
                "fixtures/osv-bare/truth.coefficients.json",
                "--plan",
                "fixtures/osv-speeds/plan.csv",
                "--out",
                "target/synth-never-written",
                "--step",
                "1e-9",
            ],
            "samples",
        ),
    ];
    for (args, want) in cases {
        let a = pmm()
            .args(&args)
            .current_dir(root())
            .timeout(Duration::from_secs(60))
            .assert()
            .code(2);
        let err = text(&a.get_output().stderr);
        assert_has(&err, &[want]);
        assert_for_people(&err);
    }
    assert!(
        !root().join("target/synth-never-written").exists(),
        "nothing is written on error"
    );
}

#[test]
fn an_output_folder_that_cannot_be_made_is_status_1_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out = blocker.join("out");
    let out = out.to_str().unwrap();
    for args in [
        vec!["identify", "fixtures/osv-bare/campaign.json", "--out", out],
        vec![
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--duration",
            "10",
            "--out",
            out,
        ],
        vec![
            "compare",
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/hull.coefficients.json",
            "--out",
            out,
        ],
        vec!["plot", "fixtures/osv-bare/campaign.json", "--out", out],
    ] {
        let a = pmm().args(&args).current_dir(root()).assert().code(1);
        let err = text(&a.get_output().stderr);
        assert_has(&err, &[out, "Not a directory"]);
        assert_for_people(&err);
    }
}
