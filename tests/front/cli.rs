//! The `pmm` binary end to end: the fixtures, every output format, and every kind of
//! bad input (exit status 2, a message naming file/row/column and the fix, no output).

use crate::common::*;
use serde_json::Value;

#[test]
fn identify_writes_coefficients_and_prints_tab_6_2() {
    let out = tempfile::tempdir().unwrap();
    let a = pmm()
        .args(["identify", "fixtures/osv-bare/campaign.json", "--out"])
        .arg(out.path())
        .current_dir(root())
        .assert()
        .success();
    let stdout = stdout(&a);
    assert_has(
        &stdout,
        &[
            "X0",
            "-137.175",
            "Yv ",
            "-1578.367",
            "Nvvr",
            "-1269.099",
            "bare-sway-yaw-1-U2",
        ],
    );
    // Tab. 6.2 layout: 22 rows, X | Y | N.
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.matches('|').count() == 2)
        .collect();
    assert_eq!(rows.len(), 22);
    assert!(
        rows[0].trim_start().starts_with("X0") && rows[0].contains("Y0") && rows[0].contains("N0")
    );
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(out.path().join("bare.coefficients.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(file["format"], "pmm-coefficients/1");
    assert_eq!(file["derivatives"].as_object().unwrap().len(), 66);
    assert!((file["derivatives"]["Yv"]["nd"].as_f64().unwrap() + 0.01578367).abs() < 1e-9);
    assert!(out.path().join("bare.diagnostics.json").exists());
    // The coefficient file reads back through the library's validating reader.
    pmm::coefficients::CoefficientFile::read(&out.path().join("bare.coefficients.json")).unwrap();
}

#[test]
fn identify_formats() {
    let run = |fmt: &str| {
        let a = pmm()
            .args([
                "identify",
                "fixtures/osv-tunnel/campaign.json",
                "--format",
                fmt,
            ])
            .current_dir(root())
            .assert()
            .success();
        stdout(&a)
    };
    let csv = run("csv");
    assert!(csv.starts_with("X,X_x1e5,X_se_x1e5,Y,"));
    assert_eq!(csv.lines().count(), 23);
    assert!(csv.lines().nth(1).unwrap().starts_with("X0,-224.408"));
    let md = run("markdown");
    assert_has(&md, &["| X | × 10⁵ |", "`Yrrv` | -11682.707"]);
    let json: Value = serde_json::from_str(&run("json")).unwrap();
    assert!(
        (json["tunnel"]["derivatives"]["Y0"]["nd"].as_f64().unwrap() - 707.975e-5).abs() < 1e-10
    );
}

#[test]
fn realistic_fixture_prints_uncertainty() {
    let stdout = pmm_ok(["identify", "fixtures/osv-bare/realistic/campaign.json"]);
    assert_has(&stdout, &["±", "one standard error"]);
}

#[test]
fn synth_then_identify_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    pmm()
        .args([
            "synth",
            "fixtures/osv-bare/truth.coefficients.json",
            "--plan",
            "../shared/reference/osv-pmm-motions.csv",
            "--speed",
            "2",
            "--config",
            "x",
            "--kn",
            "--solver-frame",
            "--samples-per-period",
            "64",
            "--periods",
            "2",
            "--columns",
            "t [s],Fx,Fy,Mz",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(root())
        .assert()
        .success();
    let a = pmm()
        .args(["identify", "--format", "json"])
        .arg(dir.path().join("campaign.json"))
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert!((v["x"]["derivatives"]["Nvvr"]["nd"].as_f64().unwrap() + 1269.099e-5).abs() < 1e-11);
}

#[test]
fn warnings_are_printed() {
    let s = Scratch::new();
    // One recorded period only: the convergence check cannot be made.
    s.edit_csv("bare-sway-U2.csv", |l| {
        let keep = l.len() - 129;
        l.drain(1..keep);
    });
    let a = pmm()
        .arg("identify")
        .arg(s.path("campaign.json"))
        .assert()
        .success();
    let stderr = stderr(&a);
    assert_has(&stderr, &["warning [too-few-periods]", "bare-sway-U2"]);
}

#[test]
fn omega_prime_out_of_range_warns() {
    let s = Scratch::new();
    // Slower carriage: ω' = ωL/U = 2·(2/0.5) = 8 > 4.
    let mut m = s.manifest();
    for r in m["runs"].as_array_mut().unwrap() {
        r["speed"] = Value::from(0.5);
    }
    s.set_manifest(&m);
    let a = pmm()
        .arg("identify")
        .arg(s.path("campaign.json"))
        .assert()
        .success();
    assert_has(
        &stderr(&a),
        &["warning [omega-prime]", "ω' = ωL/U = 8.000", "ITTC"],
    );
}

// ---- bad input: one test per case ----

#[test]
fn missing_manifest() {
    let a = pmm()
        .args(["identify", "no/such/campaign.json"])
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["no/such/campaign.json", "cannot read the campaign manifest"],
    );
}

#[test]
fn manifest_not_json() {
    let s = Scratch::new();
    std::fs::write(s.path("campaign.json"), "{ \"runs\": [ }").unwrap();
    assert_has(&s.fails(), &["campaign.json:1:", "not valid JSON"]);
}

/// An `--out` that names a file is refused before anything is computed (exit 2), for
/// every command whose results are a folder.
#[test]
fn an_out_that_names_a_file_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("results.txt");
    std::fs::write(&file, "mine").unwrap();
    let m = "fixtures/osv-tunnel/campaign.json";
    let c = "fixtures/osv-sim/hull.coefficients.json";
    for args in [
        vec!["identify", m],
        vec!["run", m],
        vec!["plot", m],
        vec!["simulate", c],
        vec!["sensitivity", c],
        vec!["uncertainty", c],
        vec!["reduce", c, "--preset", "bare-hull"],
        vec!["synth", c],
    ] {
        let a = pmm()
            .args(&args)
            .arg("--out")
            .arg(&file)
            .current_dir(root())
            .assert()
            .code(2);
        assert_has(&stderr(&a), &["is a file", "give a folder"]);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine", "{args:?}");
    }
}

/// A file of another kind given where a manifest or a coefficient file is expected
/// says what it is and what to give instead (exit 2).
#[test]
fn a_file_of_another_kind_says_what_it_is() {
    for (args, words) in [
        (
            vec!["identify", "fixtures/osv-sim/hull.coefficients.json"],
            "this is a coefficient file (spec §3), not a campaign manifest",
        ),
        (
            vec!["identify", "fixtures/osv-bare/bare-sway-U2.csv"],
            "this is a record file (CSV), not a campaign manifest (JSON)",
        ),
        (
            vec!["identify", "fixtures/tank-pmm/bare-sway-U2.tdms"],
            "this is a record file (TDMS), not a campaign manifest (JSON)",
        ),
        (
            vec!["simulate", "fixtures/osv-bare/campaign.json"],
            "this is a campaign manifest (spec §2), not a coefficient file",
        ),
        (
            vec!["identify", "notebooks/01-identify.ipynb"],
            "this is a Jupyter notebook, not a campaign manifest",
        ),
        (
            vec!["simulate", "notebooks/01-identify.ipynb"],
            "this is a Jupyter notebook, not a coefficient file",
        ),
    ] {
        let a = pmm().args(&args).current_dir(root()).assert().code(2);
        assert_has(&stderr(&a), &[words, "fix: "]);
    }
    // A Markdown file starts with `#` as an OpenFOAM record does: it is not called one.
    let a = pmm()
        .args(["identify", "README.md"])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["not valid JSON"]);
}

#[test]
fn missing_record_file() {
    let s = Scratch::new();
    std::fs::remove_file(s.path("bare-yaw-U2.csv")).unwrap();
    assert_has(
        &s.fails(),
        &[
            "bare-yaw-U2.csv",
            "run `bare-yaw-U2`",
            "cannot read the record",
            "fix:",
        ],
    );
}

#[test]
fn missing_column() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| r["columns"]["Y"] = Value::from("Fy"));
    assert_has(
        &s.fails(),
        &[
            "bare-sway-U2.csv",
            "no column `Fy` (for Y)",
            "`time`, `X`, `Y`, `N`",
            "columns.Y",
        ],
    );
}

#[test]
fn non_numeric_cell() {
    let s = Scratch::new();
    s.set_cell("bare-surge-U2.csv", 10, 2, "abc");
    assert_has(
        &s.fails(),
        &[
            "bare-surge-U2.csv:11",
            "column `Y`",
            "`abc` is not a finite number [N]",
        ],
    );
}

#[test]
fn nan_cell() {
    let s = Scratch::new();
    s.set_cell("bare-sway-U2.csv", 5, 3, "NaN");
    assert_has(
        &s.fails(),
        &["bare-sway-U2.csv:6", "column `N`", "NaN", "[N·m]"],
    );
}

#[test]
fn empty_cell() {
    let s = Scratch::new();
    s.set_cell("bare-sway-U2.csv", 7, 1, "");
    assert_has(&s.fails(), &["bare-sway-U2.csv:8", "column `X`"]);
}

#[test]
fn time_not_increasing() {
    let s = Scratch::new();
    s.edit_csv("bare-yaw-U2.csv", |l| l.swap(20, 21));
    assert_has(&s.fails(), &["bare-yaw-U2.csv:22", "time must increase"]);
}

#[test]
fn record_shorter_than_analysed_periods() {
    let s = Scratch::new();
    s.edit_run("bare-surge-U2", |r| r["periods"] = Value::from(3));
    assert_has(
        &s.fails(),
        &["bare-surge-U2", "3 period(s)", "set `periods` lower"],
    );
}

#[test]
fn unknown_test() {
    let s = Scratch::new();
    s.edit_run("bare-surge-U2", |r| r["test"] = Value::from("heave"));
    assert_has(
        &s.fails(),
        &[
            "run `bare-surge-U2`",
            "`test` = \"heave\"",
            "surge, sway, yaw, sway-yaw",
        ],
    );
}

#[test]
fn missing_amplitude() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| r["amplitude"] = serde_json::json!({}));
    assert_has(
        &s.fails(),
        &[
            "run `bare-sway-U2`",
            "`amplitude.v`",
            "missing for a sway test",
            "(or `y`)",
        ],
    );
}

#[test]
fn zero_amplitude() {
    let s = Scratch::new();
    s.edit_run("bare-yaw-U2", |r| r["amplitude"]["r"] = Value::from(0.0));
    assert_has(
        &s.fails(),
        &["run `bare-yaw-U2`", "`amplitude.r`", "zero amplitude"],
    );
}

#[test]
fn omega_not_positive() {
    for w in [0.0, -0.05] {
        let s = Scratch::new();
        s.edit_run("bare-sway-U2", |r| r["omega"] = Value::from(w));
        assert_has(&s.fails(), &["run `bare-sway-U2`", "`omega`", "ω > 0"]);
    }
}

#[test]
fn duplicate_run_id() {
    let s = Scratch::new();
    s.edit_run("bare-yaw-U2", |r| r["id"] = Value::from("bare-sway-U2"));
    assert_has(&s.fails(), &["run `bare-sway-U2`", "duplicate run id"]);
}

#[test]
fn sway_yaw_pair_without_pure_runs() {
    let s = Scratch::new();
    let mut m = s.manifest();
    m["runs"]
        .as_array_mut()
        .unwrap()
        .retain(|r| r["test"] != "yaw");
    s.set_manifest(&m);
    assert_has(
        &s.fails(),
        &[
            "sway-yaw run `bare-sway-yaw-1-U2`",
            "needs a pure yaw run",
            "config `bare`",
        ],
    );
}

#[test]
fn singular_sway_yaw_pair() {
    let s = Scratch::new();
    // Same v̂/r̂ in both combined runs: Trrv and Tvvr cannot be separated.
    s.edit_run("bare-sway-yaw-2-U2", |r| {
        r["amplitude"]["v"] = Value::from(-0.7);
    });
    assert_has(
        &s.fails(),
        &[
            "`bare-sway-yaw-1-U2` and `bare-sway-yaw-2-U2`",
            "v̂/r̂",
            "different ratio",
        ],
    );
}

#[test]
fn bad_runs_are_reported_together() {
    let s = Scratch::new();
    s.edit_run("bare-surge-U2", |r| r["test"] = Value::from("heave"));
    s.edit_run("bare-sway-U2", |r| r["omega"] = Value::from(-1.0));
    s.edit_run("bare-yaw-U2", |r| r["speed"] = Value::from("fast"));
    let e = s.fails();
    assert_has(
        &e,
        &[
            "bare-surge-U2",
            "bare-sway-U2",
            "bare-yaw-U2",
            "3 problem(s)",
        ],
    );
}

#[test]
fn unknown_unit() {
    let s = Scratch::new();
    s.edit_run("bare-sway-U2", |r| {
        r["units"] = serde_json::json!({"force": "lbf"})
    });
    assert_has(&s.fails(), &["`units.force` = \"lbf\"", "N, kN, MN"]);
}

#[test]
fn bad_ship() {
    let s = Scratch::new();
    let mut m = s.manifest();
    m["ship"]["lpp"] = Value::from(-1.0);
    s.set_manifest(&m);
    assert_has(&s.fails(), &["`ship.lpp`", "must be positive"]);
}

#[test]
fn kn_and_period_and_displacement_amplitudes_are_read() {
    let s = Scratch::new();
    // Rewrite the sway record in kN/kN·m, give the period instead of ω and ŷ instead of v̂.
    s.edit_csv("bare-sway-U2.csv", |l| {
        for line in l.iter_mut().skip(1) {
            let p: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            *line = format!(
                "{},{},{},{}",
                p[0] * 1e3,
                p[1] / 1e3,
                p[2] / 1e3,
                p[3] / 1e3
            );
        }
    });
    s.edit_run("bare-sway-U2", |r| {
        let w = r["omega"].as_f64().unwrap();
        let v = r["amplitude"]["v"].as_f64().unwrap();
        r.as_object_mut().unwrap().remove("omega");
        r["period"] = Value::from(2.0 * std::f64::consts::PI / w * 1e3);
        r["amplitude"] = serde_json::json!({"y": v / w * 1e3 / 1e3});
        r["units"] = serde_json::json!({"force": "kN", "moment": "kN*m", "time": "ms"});
    });
    // period is in s in the manifest: undo the ms scaling of the period we wrote.
    s.edit_run("bare-sway-U2", |r| {
        let t = r["period"].as_f64().unwrap();
        r["period"] = Value::from(t / 1e3);
    });
    let a = pmm()
        .args(["identify", "--format", "json"])
        .arg(s.path("campaign.json"))
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert!((v["bare"]["derivatives"]["Yv"]["nd"].as_f64().unwrap() + 1578.367e-5).abs() < 1e-10);
}

#[test]
fn partial_keeps_going_past_a_bad_run() {
    let s = Scratch::new();
    s.edit_csv("bare-surge-U2.csv", |l| l[30] = "oops,1,2,3".into());
    // Strict (default): exit 2, nothing written, the bad run named with its cause.
    assert_has(&s.fails(), &["run `bare-surge-U2`", "`oops`", "--partial"]);
    // --partial: the other runs are identified and written, exit 3.
    let (stderr, d) = s.partial();
    assert_has(&stderr, &["bare-surge-U2", "partial results"]);
    assert!(d.get("Xu").is_none() && d.get("Yv").is_some() && d.get("Nvvr").is_some());
    assert_eq!(d.len(), 66 - 18);
}

#[test]
fn partial_without_a_needed_pure_run_still_identifies_the_pure_tests() {
    let s = Scratch::new();
    std::fs::remove_file(s.path("bare-yaw-U2.csv")).unwrap();
    let (stderr, d) = s.partial();
    assert_has(
        &stderr,
        &["needs a pure yaw run", "failed above: `bare-yaw-U2`"],
    );
    assert!(
        d.get("Yv").is_some()
            && d.get("Xu").is_some()
            && d.get("Nr").is_none()
            && d.get("Yrrv").is_none()
    );
}

#[test]
fn table_prints_the_reconstruction_check() {
    let stdout = pmm_ok(["identify", "fixtures/osv-bare/campaign.json"]);
    assert_has(&stdout, &["reconstruction:", "bare-sway-yaw-2-U2"]);
}

#[test]
fn simulate_writes_trajectory_and_metrics() {
    let out = tempfile::tempdir().unwrap();
    let a = pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            "turning",
            "--rudder",
            "35",
            "--side",
            "port",
            "--duration",
            "600",
            "--out",
        ])
        .arg(out.path())
        .current_dir(root())
        .assert()
        .success();
    let stdout = stdout(&a);
    assert_has(
        &stdout,
        &[
            "trimmed approach",
            "advance",
            "IMO MSC.137(76): advance / L ≤ 4.5",
        ],
    );
    let traj = std::fs::read_to_string(out.path().join("trajectory.csv")).unwrap();
    assert!(traj.starts_with("t,x0,y0,psi,u,v,r,delta,beta,U\n"));
    assert_eq!(traj.lines().count(), 6002);
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("metrics.json")).unwrap())
            .unwrap();
    for k in [
        "advance_m",
        "transfer_m",
        "tactical_diameter_m",
        "turning_diameter_m",
        "drift_deg",
        "speed_ratio",
        "time_90_s",
        "time_180_s",
        "r_prime",
        "imo",
        "trim",
    ] {
        assert!(!m[k].is_null(), "{k}");
    }
    assert!(
        m["r_steady_rad_s"].as_f64().unwrap() < 0.0,
        "a port turn has r < 0"
    );
}

#[test]
fn simulate_zigzag_and_schedule() {
    let a = pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            "zigzag",
            "--rudder",
            "10",
            "--heading",
            "10",
            "--duration",
            "400",
        ])
        .current_dir(root())
        .assert()
        .success();
    assert_has(&stdout(&a), &["first overshoot", "10/10 second overshoot"]);
    let dir = tempfile::tempdir().unwrap();
    let cmds = dir.path().join("commands.csv");
    std::fs::write(&cmds, "t,delta_deg\n0,0\n10,-20\n60,0\n").unwrap();
    pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            "schedule",
            "--duration",
            "120",
            "--commands",
        ])
        .arg(&cmds)
        .current_dir(root())
        .assert()
        .success();
    std::fs::write(&cmds, "t,delta_deg\n0,zero\n").unwrap();
    let a = pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            "schedule",
            "--commands",
        ])
        .arg(&cmds)
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["commands.csv:2", "t,delta_deg"]);
}

#[test]
fn simulate_needs_mass() {
    let a = pmm()
        .args(["simulate", "fixtures/osv-bare/truth.coefficients.json"])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["ship.mass and ship.izz"]);
}

#[test]
fn simulate_osv_hull_plus_thrusters() {
    let a = pmm()
        .args([
            "simulate",
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/azimuth.coefficients.json",
            "--rudder",
            "35",
            "--duration",
            "1200",
        ])
        .current_dir(root())
        .assert()
        .success();
    assert_has(&stdout(&a), &["tactical diameter"]);
    // The hull alone has its resistance X0 and nothing to balance it.
    let a = pmm()
        .args(["simulate", "fixtures/osv-sim/hull.coefficients.json"])
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["no straight-course equilibrium", "--no-trim"],
    );
}

#[test]
fn plot_writes_fit_and_polynomial_plots_for_every_run() {
    let out = tempfile::tempdir().unwrap();
    pmm()
        .args(["plot", "fixtures/osv-bare/campaign.json", "--out"])
        .arg(out.path())
        .current_dir(root())
        .assert()
        .success();
    let mut names: Vec<String> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    // 5 runs × fit (svg + png) + 3 pure runs × polynomial (svg + png), and the record.
    assert!(names.contains(&"outputs.json".to_string()));
    names.retain(|n| n != "outputs.json");
    assert_eq!(names.len(), 16, "{names:?}");
    for n in &names {
        let bytes = std::fs::read(out.path().join(n)).unwrap();
        if n.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1000);
            assert_eq!(
                u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
                120 + 3 * 300
            );
        } else {
            let t = String::from_utf8(bytes).unwrap();
            assert!(t.contains("<svg") && t.contains("identified model") || t.contains("cubic"));
        }
    }
}

#[test]
fn fit_panel_data_follow_the_record_on_noise_free_runs() {
    let c = pmm::ingest::read_campaign(&root().join("fixtures/osv-bare/campaign.json")).unwrap();
    let r =
        pmm::identify::identify_campaign(&c, &pmm::identify::IdentifyOptions::default()).unwrap();
    let g = &r.groups[0];
    let mut model = pmm::coefficients::Model::default();
    for d in &g.derivatives {
        model.add(d.term.clone(), d.si);
    }
    for fit in &r.runs {
        let panels = pmm::present::plot::fit_panels(fit, &model, c.ship.lpp, c.ship.rho);
        assert_eq!(panels.len(), 3);
        for p in &panels {
            let (rec, reg, rek) = (
                &p.series[0].points,
                &p.series[1].points,
                &p.series[2].points,
            );
            assert_eq!(rec.len(), 128, "one period of 128 samples");
            assert!(
                rec.first().unwrap().0 > 0.0 && (rec.last().unwrap().0 - 1.0).abs() < 1e-9,
                "t/T in (0, 1]"
            );
            let scale = rec.iter().fold(0.0f64, |m, q| m.max(q.1.abs()));
            for ((a, b), c) in rec.iter().zip(reg).zip(rek) {
                assert!((a.1 - b.1).abs() < 1e-9 * scale && (a.1 - c.1).abs() < 1e-9 * scale);
            }
        }
    }
}

#[test]
fn inspect_shows_columns_units_sampling_and_periods() {
    let out = pmm()
        .arg("inspect")
        .arg(root().join("fixtures/osv-bare/realistic/bare-sway-U2.csv"))
        .args(["--omega", "0.053763"])
        .assert()
        .success();
    let s = stdout(&out);
    assert_has(
        &s,
        &[
            "format csv",
            "`Fy`",
            "1754 samples",
            "3.000 periods recorded, 3 whole",
        ],
    );
    let dir = tempfile::tempdir().unwrap();
    let star = dir.path().join("star.csv");
    std::fs::write(
        &star,
        "\"Physical Time: Physical Time (s)\",\"Fy Monitor: Force (kN)\"\n0,1\n0.5,2\n1.0,3\n",
    )
    .unwrap();
    let out = pmm()
        .arg("inspect")
        .arg(&star)
        .args(["--json"])
        .assert()
        .success();
    let v: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["format"], "starccm");
    assert_eq!(v["columns"][1]["unit"], "kN");
    assert_eq!(v["time_column"], "Physical Time: Physical Time (s)");
    assert_eq!(v["samples"], 3);
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "1,2,3\n4,5,6\n").unwrap();
    let out = pmm().arg("inspect").arg(&bad).assert().code(2);
    let e = stderr(&out);
    assert!(e.contains("numbers, not a header"), "{e}");
    pmm()
        .arg("inspect")
        .arg(&star)
        .args(["--omega", "-1"])
        .assert()
        .code(2);
}

#[test]
fn a_maneuver_starts_from_the_initial_state_given() {
    let dir = tempfile::tempdir().unwrap();
    pmm()
        .args(["simulate", "fixtures/mariner/mariner.coefficients.json"])
        .args(["--initial", "5,0.25,-0.5", "--duration", "20", "--out"])
        .arg(dir.path())
        .current_dir(root())
        .assert()
        .success();
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // t, x0, y0, psi, u, v, r: u and v in m/s, r given in deg/s and written in rad/s.
    assert_eq!(first[4], 5.0);
    assert_eq!(first[5], 0.25);
    assert_eq!(first[6], (-0.5f64).to_radians());
    for bad in ["5,0", "5,nan,0", "a,b,c", "1,2,3,4"] {
        let a = pmm()
            .args([
                "simulate",
                "fixtures/mariner/mariner.coefficients.json",
                "--initial",
                bad,
            ])
            .current_dir(root())
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains("U,V,R"), "{err}");
    }
}

/// The set-up's option table (what the package's keywords and the messages use) names
/// `pmm simulate`'s flags as they are: each is in its `--help`.
#[test]
fn every_setup_option_is_a_simulate_flag() {
    let a = pmm().args(["simulate", "--help"]).assert().success();
    let help = stdout(&a);
    for &(key, negated) in pmm::front::options::OPTIONS {
        let flag = pmm::front::options::flag_of(key, negated);
        let shown = help
            .split(|c: char| c.is_whitespace() || c == ',' || c == '=')
            .any(|w| w == flag.as_str());
        assert!(
            shown,
            "`{flag}` (keyword `{key}`) is not in pmm simulate --help"
        );
    }
}

/// A coefficient file's derivative names are read once, where they stand: a name that
/// is not one of spec §1, or two spellings of one derivative (`Yvr` and `Yrv`), is
/// refused with the line, the column and the fix (exit 2, nothing written).
#[test]
fn derivative_names_are_checked_where_they_stand() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(root().join("fixtures/mariner/mariner.coefficients.json")).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let entry = json["derivatives"]["Yv"].clone();
    for (label, key, want) in [
        (
            "bad",
            "Qv",
            &["must start with X, Y or N", "fix: use a name of spec §1"][..],
        ),
        (
            "twice",
            "Yuv",
            &["`Yvu` and `Yuv` name one derivative", "fix: keep one"][..],
        ),
    ] {
        let mut j = json.clone();
        let m = j["derivatives"].as_object_mut().unwrap();
        if label == "twice" {
            // The Mariner's file spells it `Yuv`; add the other spelling first.
            let v = m.remove("Yuv").unwrap();
            m.insert("Yvu".into(), v);
        }
        m.insert(key.into(), entry.clone());
        let file = dir.path().join(format!("{label}.coefficients.json"));
        std::fs::write(&file, serde_json::to_string_pretty(&j).unwrap()).unwrap();
        let out = dir.path().join(format!("{label}-out"));
        let a = pmm()
            .arg("simulate")
            .arg(&file)
            .args(["--rudder", "35", "--duration", "60", "--out"])
            .arg(&out)
            .assert()
            .code(2);
        let err = stderr(&a);
        for w in want {
            assert!(err.contains(w), "{label}: {err}");
        }
        assert!(err.contains("line "), "{label}: {err}");
        assert!(!out.exists(), "{label}: nothing written");
    }
}

/// `pmm … | head`: a reader that closes the pipe early ends pmm quietly (by SIGPIPE, as
/// other Unix tools end), never with a panic on stderr.
#[test]
fn a_closed_pipe_ends_pmm_without_a_panic() {
    use std::io::Read;
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("pmm"))
        .current_dir(root())
        .args([
            "identify",
            "fixtures/osv-both/campaign.json",
            "--format",
            "json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is closed here; pmm has far more than a pipe's buffer (64 KiB) to
    // print, so its next write meets the closed pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

/// The spiral and the pull-out on the command line: their measures and figures, and
/// every value they cannot use refused with the flag to give (exit 2, nothing
/// written); `pmm run` refuses them as its reference turn.
#[test]
fn simulate_spiral_and_pull_out() {
    let out = tempfile::tempdir().unwrap();
    let mariner = "fixtures/mariner/mariner.coefficients.json";
    let a = pmm()
        .args(["simulate", mariner, "--maneuver", "spiral", "--out"])
        .arg(out.path().join("spiral"))
        .current_dir(root())
        .assert()
        .success();
    assert_has(
        &stdout(&a),
        &["spiral: course-stable, no loop (neutral rudder 1.11°); 37 steps"],
    );
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("spiral/metrics.json")).unwrap())
            .unwrap();
    assert_eq!(m["maneuver"], "spiral");
    assert_eq!(m["descending"].as_array().unwrap().len(), 19);
    assert!(out.path().join("spiral/spiral.png").exists());
    let a = pmm()
        .args([
            "simulate",
            mariner,
            "--maneuver",
            "pullout",
            "--hold",
            "3000",
            "--out",
        ])
        .arg(out.path().join("pullout"))
        .current_dir(root())
        .assert()
        .success();
    assert_has(
        &stdout(&a),
        &["pull-out: course-stable (r decays to the same value both ways)"],
    );
    assert!(out.path().join("pullout/pull-out.svg").exists());
    for (args, words) in [
        (&["--maneuver", "spiral", "--rudder-step", "0"][..], "the spiral's rudder step is 0°; fix: give a positive step no larger than the largest angle, 25° (--rudder-step 5)"),
        (&["--maneuver", "spiral", "--rudder", "60"][..], "the spiral's largest rudder angle is 60°; fix: give one between 0 and 45° (--rudder 25)"),
        (&["--maneuver", "pullout", "--hold", "-5"][..], "--hold -5: give a positive time in seconds"),
        (&["--maneuver", "pullout", "--rudder", "0"][..], "the pull-out's rudder angle is 0°: there is no turn to pull out of; fix: give the turn's angle (--rudder 20)"),
    ] {
        let dir = out.path().join("bad");
        let a = pmm()
            .args(["simulate", mariner])
            .args(args)
            .arg("--out")
            .arg(&dir)
            .current_dir(root())
            .assert()
            .code(2);
        assert_has(&stderr(&a), &[words]);
        assert!(!dir.exists(), "{args:?} wrote {}", dir.display());
    }
    let a = pmm()
        .args([
            "run",
            "fixtures/osv-tunnel/campaign.json",
            "--with",
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--maneuver",
            "spiral",
            "--out",
        ])
        .arg(out.path().join("run"))
        .current_dir(root())
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["the pipeline's reference maneuver is a turning circle"],
    );
}
