//! `pmm run` end to end: every stage on the bundled campaign, stable names, identical
//! files on a re-run, a failing stage that keeps the earlier outputs, and the HTML
//! report rendered by headless Chromium.

use std::path::Path;

use crate::common::{pmm, root, stderr, stdout, Scratch, README_RUN as ARGS, SHORT_TURN};

fn run_into(out: &Path) -> assert_cmd::assert::Assert {
    pmm()
        .current_dir(root())
        .args(["run", "fixtures/osv-both/campaign.json", "--out"])
        .arg(out)
        .args(ARGS)
        .assert()
}

#[test]
fn run_writes_every_stage_under_stable_names_and_reruns_identically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // The bare hull's turn with these thrusters diverges (issue 12): status 4, the
    // configuration flagged, and neither ranked nor reduced.
    let a = run_into(&out).code(4);
    let stdout = stdout(&a);
    assert!(
        stdout.contains("report: ") && stdout.contains("report.html"),
        "{stdout}"
    );
    for name in [
        "identify/bare.coefficients.json",
        "identify/tunnel.diagnostics.json",
        "identify/tunnel.md",
        "plots/bare-sway-U2-fit.svg",
        "plots/tunnel-yaw-U2-polynomial.png",
        "compare/comparison.csv",
        "compare/increment.coefficients.json",
        "simulate/tunnel/metrics.json",
        "simulate/bare/track.svg",
        "rank/tunnel/sensitivity.csv",
        "rank/tunnel/sensitivity.svg",
        "reduce/tunnel/reduced.coefficients.json",
        "reduce/tunnel/reduction.json",
        "uncertainty/tunnel/uncertainty.json",
        "uncertainty/tunnel/samples.csv",
        "uncertainty/tunnel/uncertainty-track.svg",
        "report.html",
        "report.md",
        "report.tex",
        "run.json",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("## Maneuver uncertainty — tunnel") && md.contains("Mucha rank"),
        "the report shows the bands and which uncertainty matters"
    );
    let stages: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let names: Vec<&str> = stages
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "identify",
            "plots",
            "compare",
            "simulate",
            "rank",
            "uncertainty",
            "reduce",
            "report"
        ]
    );
    for s in stages.as_array().unwrap() {
        let invalid =
            ["simulate", "rank", "uncertainty", "reduce"].contains(&s["stage"].as_str().unwrap());
        let want = if invalid { "invalid" } else { "ok" };
        assert_eq!(s["status"], want, "{stages}");
        if invalid {
            assert!(s["why"].as_str().unwrap().contains("bare"), "{s}");
        }
    }
    for name in ["rank/bare", "reduce/bare", "uncertainty/bare"] {
        assert!(
            !out.join(name).exists(),
            "{name}: a diverged turn is not ranked or reduced"
        );
    }
    // The identified coefficients are the fixture's truth.
    let bare =
        pmm::coefficients::CoefficientFile::read(&out.join("identify/bare.coefficients.json"))
            .unwrap();
    let truth = pmm::coefficients::CoefficientFile::read(
        &root().join("fixtures/osv-bare/truth.coefficients.json"),
    )
    .unwrap();
    for (n, d) in &truth.derivatives {
        let got = bare.derivatives[n].nd;
        assert!(
            (got - d.nd).abs() <= 1e-8 * d.nd.abs().max(1e-6),
            "{n}: {got} vs {}",
            d.nd
        );
    }
    // The report holds the tables and the plots inline.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for part in [
        "<table>",
        "Derivatives — tunnel",
        "Sensitivity — tunnel",
        "Reduced model — tunnel",
        "<svg",
        "pmm 0.1.0",
    ] {
        assert!(html.contains(part), "report.html lacks {part}");
    }
    assert!(
        !html.contains("src=\"http"),
        "the report must be self-contained"
    );
    let tex = std::fs::read_to_string(out.join("report.tex")).unwrap();
    assert!(tex.contains("\\toprule") && tex.contains("\\bottomrule"));
    // Same input, same command: the same bytes (but outputs.json's times).
    let mut first = crate::common::files_below(&out);
    run_into(&out).code(4);
    let mut second = crate::common::files_below(&out);
    assert!(first.remove("outputs.json").is_some() && second.remove("outputs.json").is_some());
    assert_eq!(
        first.keys().collect::<Vec<_>>(),
        second.keys().collect::<Vec<_>>()
    );
    for (k, v) in &first {
        assert!(second[k] == *v, "{k} changed on a re-run");
    }
}

#[test]
fn a_failing_stage_says_why_and_keeps_earlier_outputs() {
    let dir = tempfile::tempdir().unwrap();
    // No mass anywhere: the maneuver stages cannot run.
    let a = pmm()
        .current_dir(root())
        .args([
            "run",
            "fixtures/osv-both/campaign.json",
            "--rudder",
            "0",
            "--no-trim",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .code(3);
    let err = stderr(&a);
    assert!(
        err.contains("simulate    FAILED") && err.contains("ship.mass"),
        "{err}"
    );
    assert!(
        err.contains("rank        skipped: simulate failed"),
        "{err}"
    );
    assert!(
        err.contains("uncertainty skipped: simulate failed"),
        "{err}"
    );
    assert!(dir.path().join("identify/bare.coefficients.json").is_file());
    assert!(dir.path().join("compare/comparison.csv").is_file());
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(
        html.contains("failed — simulate"),
        "the report shows the failure"
    );
    // A manifest that does not parse fails identify (exit 2), and still reports.
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{ not json").unwrap();
    let out2 = dir.path().join("out2");
    pmm()
        .args(["run"])
        .arg(&bad)
        .arg("--out")
        .arg(&out2)
        .assert()
        .code(2);
    assert!(out2.join("report.html").is_file());
}

/// Headless Chromium renders the report: the DOM it builds holds the tables, and a
/// screenshot is written. `.ci/run` installs Chromium (Debian's `chromium`).
#[test]
fn report_renders_in_headless_chromium() {
    let chromium = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| Path::new(p).exists())
        .expect(
            "Chromium is needed for this test: `apt-get install -y chromium` (.ci/run does it)",
        );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_into(&out).code(4);
    let url = format!("file://{}", out.join("report.html").display());
    let profile = dir.path().join("profile");
    let flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ];
    let dom = std::process::Command::new(chromium)
        .args(flags)
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&dom.stdout);
    assert!(
        text.contains("<table>") && text.contains("Turning circles"),
        "DOM: {}",
        &text[..text.len().min(500)]
    );
    assert!(
        text.matches("<svg").count() >= 10,
        "the plots are in the DOM"
    );
    let shot = dir.path().join("report.png");
    let s = std::process::Command::new(chromium)
        .args(flags)
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1200,1600")
        .arg(&url)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let png = std::fs::read(&shot).unwrap();
    assert!(
        png.starts_with(b"\x89PNG") && png.len() > 20_000,
        "{} bytes",
        png.len()
    );
}

/// `pmm simulate` and `pmm run` share one writer: the same model and maneuver give the
/// same trajectory.csv and metrics.json, byte for byte.
#[test]
fn simulate_and_run_write_one_schema() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_into(&out).code(4);
    let sim = dir.path().join("sim");
    pmm()
        .current_dir(root())
        .arg("simulate")
        .arg(out.join("identify/tunnel.coefficients.json"))
        .args(ARGS[1..].iter())
        .arg("--out")
        .arg(&sim)
        .assert()
        .success();
    for f in ["trajectory.csv", "metrics.json"] {
        let a = std::fs::read_to_string(out.join("simulate/tunnel").join(f)).unwrap();
        let b = std::fs::read_to_string(sim.join(f)).unwrap();
        assert!(a == b, "{f} differs between pmm run and pmm simulate");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("metrics.json")).unwrap()).unwrap();
    for k in [
        "valid",
        "envelope",
        "integrator",
        "advance_m",
        "drift_deg",
        "speed_ratio",
        "imo",
    ] {
        assert!(m.get(k).is_some(), "metrics.json lacks {k}");
    }
}

/// `pmm run --measured`: a free-running record (here the OSV's truth simulated and
/// written as trajectory.csv) beside each valid configuration's identified model on the
/// same rudder history; the identified tunnel-propeller model reproduces the truth's
/// turn, the bare configuration (its reference turn diverged) is not used.
#[test]
fn pmm_run_sets_a_measured_record_beside_the_models() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("rec");
    crate::common::pmm_ok([
        "simulate",
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/thrusters.coefficients.json",
        "--rudder",
        "20",
        "--no-trim",
        "--duration",
        "200",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let out = dir.path().join("run");
    let a = pmm()
        .args(["run", "fixtures/osv-both/campaign.json"])
        .args(crate::common::README_RUN)
        .args(["--uncertainty-samples", "0", "--measured"])
        .arg(rec.join("trajectory.csv"))
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .assert()
        .code(4);
    assert!(stderr(&a).contains("measured    ok"), "{}", stderr(&a));
    assert!(!out.join("measured/bare").exists());
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("measured/tunnel/metrics.json")).unwrap(),
    )
    .unwrap();
    for k in ["advance_m", "tactical_diameter_m", "turning_diameter_m"] {
        let (x, y) = (m["measured"][k].as_f64().unwrap(), m[k].as_f64().unwrap());
        assert!(
            (x - y).abs() < 0.005 * x,
            "{k}: measured {x}, simulated {y}"
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Measured beside simulated — tunnel"));
    assert!(out.join("measured/tunnel/measured-histories.svg").is_file());
}

/// The simulator flags act on the identified file as `pmm simulate` applies them: with a
/// campaign whose `ship` gives mass and inertia, `pmm run --mass` once left the mass at
/// the campaign's (the merge took it from the first file, the identified one).
/// The pipeline's turn must be `pmm simulate`'s on the file it identified, same flags.
#[test]
fn run_applies_the_mass_flag_to_the_identified_file() {
    let s = Scratch::campaign_with_mass();
    let sim = [&SHORT_TURN[..], &["--mass", "6000000"]].concat();
    let out = s.path("run");
    pmm()
        .current_dir(root())
        .arg("run")
        .arg(s.path("campaign.json"))
        .arg("--out")
        .arg(&out)
        .arg("--with")
        .args(&sim)
        .args(["--uncertainty-samples", "0"])
        .assert()
        .success();
    let alone = s.path("alone");
    pmm()
        .current_dir(root())
        .arg("simulate")
        .arg(out.join("identify/tunnel.coefficients.json"))
        .args(&sim)
        .arg("--out")
        .arg(&alone)
        .assert()
        .success();
    let metrics = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p.join("metrics.json")).unwrap()).unwrap()
    };
    let (a, b) = (metrics(&out.join("simulate/tunnel")), metrics(&alone));
    let mut compared = 0;
    for (k, v) in a.as_object().unwrap() {
        if let (Some(x), Some(y)) = (v.as_f64(), b[k].as_f64()) {
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                "{k}: pmm run {x}, pmm simulate {y}"
            );
            compared += 1;
        }
    }
    assert!(compared >= 5, "{a}");
    assert!(a["tactical_diameter_m"].is_number(), "{a}");
}

/// `--stability` adds each configuration's spiral and pull-out: their files under
/// stability/, a stage in run.json, and a report section that shows each run's lines
/// (the envelope findings first) and figures.
#[test]
fn run_with_stability_adds_the_spiral_and_the_pull_out() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    pmm()
        .current_dir(root())
        .args([
            "run",
            "fixtures/osv-tunnel/campaign.json",
            "--stability",
            "--out",
        ])
        .arg(&out)
        .args(ARGS)
        .assert()
        .success();
    for name in [
        "stability/tunnel/spiral/metrics.json",
        "stability/tunnel/spiral/spiral.svg",
        "stability/tunnel/spiral/trajectory.csv",
        "stability/tunnel/pullout/metrics.json",
        "stability/tunnel/pullout/pull-out.png",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let runs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let st = runs
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["stage"] == "stability")
        .expect("a stability stage");
    assert_eq!(st["status"], "ok", "{st}");
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(p)).unwrap()).unwrap()
    };
    let spiral = read("stability/tunnel/spiral/metrics.json");
    let pull = read("stability/tunnel/pullout/metrics.json");
    assert_eq!(spiral["maneuver"], "spiral");
    assert_eq!(pull["maneuver"], "pullout");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let section = &md[md.find("## Course stability").expect("the section")..];
    assert!(
        section.contains("](stability/tunnel/spiral/spiral.svg)"),
        "{section}"
    );
    assert!(section.contains("](stability/tunnel/pullout/pull-out.svg)"));
    // The section says what the measures say, and an open loop is named as one.
    let closed = spiral["loop_closed"].as_bool().unwrap();
    assert_eq!(
        !closed,
        section.contains("lower bounds, not measures"),
        "{section}"
    );
    let stable = pull["stable"].as_bool().unwrap();
    assert!(section.contains(if stable {
        "pull-out: course-stable"
    } else {
        "pull-out: course-unstable"
    }));
    assert!(
        !section.contains('⟨'),
        "options rendered as flags: {section}"
    );
}
