//! CFD and towing-tank outputs as they come (issue 14): the fixtures of
//! `fixtures/formats/` (written by `scripts/make-format-fixtures.py` from the plain-CSV
//! bare-hull campaign, independently of pmm's readers) identify the CSV twin's
//! derivatives; restarts, moment points, axes, sign flips and dynamometer totals; bad
//! input refused; a model-scale set carried to full scale.

use std::path::{Path, PathBuf};

use crate::common::*;
use pmm::identify::{identify_campaign, IdentifyOptions};
use pmm::ingest::read_campaign;
use serde_json::Value;

fn csv_twin() -> Vec<(String, f64)> {
    derivatives(&root().join("fixtures/osv-bare/campaign.json"))
}

fn fixture(name: &str) -> PathBuf {
    root().join(format!("fixtures/formats/{name}/campaign.json"))
}

/// Warnings of a campaign's identification, as text.
fn warnings(manifest: &Path) -> Vec<String> {
    let c = read_campaign(manifest).unwrap_or_else(|e| panic!("{e:?}"));
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap();
    r.warnings.iter().map(|w| w.message.clone()).collect()
}

/// A copy of a fixture folder in a temporary folder, its manifest edited by `f`.
fn edited(name: &str, f: impl Fn(&mut Value)) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(&root().join(format!("fixtures/formats/{name}")), dir.path());
    let p = dir.path().join("campaign.json");
    let mut m: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    f(&mut m);
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    (dir, p)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn each_run(m: &mut Value, f: impl Fn(&mut Value)) {
    for r in m["runs"].as_array_mut().unwrap() {
        f(r);
    }
}

/// Each format's fixture gives the CSV twin's derivatives: exactly (1e-9 relative,
/// what decimal round trips of kN and of the CofR transfer leave) for the CFD files,
/// 1e-6 for the tank's totals at model scale (the rigid-body force added back).
#[test]
fn every_format_fixture_identifies_like_its_csv_twin() {
    let twin = csv_twin();
    for (name, tol) in [
        ("openfoam-com", 1e-9),
        ("openfoam-org", 1e-9),
        ("starccm-xy", 1e-9),
        ("cfx", 1e-9),
        ("tank-totals", 1e-6),
    ] {
        assert_same(&twin, &derivatives(&fixture(name)), name, tol);
    }
}

#[test]
fn an_openfoam_restart_folder_is_read_with_the_overlap_named() {
    let c = read_campaign(&fixture("openfoam-com")).unwrap();
    let run = &c.runs[0];
    assert_eq!(run.parts.len(), 2, "{:?}", run.parts);
    assert!(run.parts[0].ends_with("0/force.dat"));
    assert!(run.parts[1].ends_with("156.127/force.dat"));
    let w = warnings(&fixture("openfoam-com"));
    let restart: Vec<&String> = w.iter().filter(|m| m.contains("(a restart)")).collect();
    assert_eq!(restart.len(), 5, "{w:?}");
    assert_has(
        restart[0],
        &[
            "its last 10 sample(s), from t = 156.1 s to 164.3 s",
            "superseded by",
            "156.127/force.dat",
        ],
    );
}

#[test]
fn an_openfoam_record_without_cofr_or_moment_point_warns() {
    let (_d, p) = edited("openfoam-org", |m| {
        each_run(m, |r| {
            r.as_object_mut().unwrap().remove("moment_point");
        })
    });
    let w = warnings(&p);
    assert!(
        w.iter()
            .any(|m| m.contains("no CofR line") && m.contains("moment_point")),
        "{w:?}"
    );
    // And the moment is then about the origin: N-derivatives move.
    let twin = csv_twin();
    let got = derivatives(&p);
    let nv = |d: &[(String, f64)]| d.iter().find(|(n, _)| n == "Nv").unwrap().1;
    assert!((nv(&got) - nv(&twin)).abs() > 1e-3 * nv(&twin).abs());
}

#[test]
fn a_cofr_that_contradicts_moment_point_is_an_error() {
    let (d, p) = edited("openfoam-com", |m| {
        each_run(m, |r| {
            r["moment_point"] = serde_json::json!([0.0, 0.0, 0.0])
        })
    });
    let out = d.path().join("out");
    let a = pmm()
        .args([
            "identify",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["CofR is (1.5, -0.25, 0) m", "moment_point is (0, 0, 0) m"],
    );
    assert!(!out.exists());
}

#[test]
fn a_list_of_csv_restarts_is_joined_and_a_list_out_of_order_refused() {
    // Each run's CSV split in two overlapping files, the first with its overlap spoiled.
    let dir = tempfile::tempdir().unwrap();
    let src = root().join("fixtures/osv-bare");
    let mut m: Value =
        serde_json::from_str(&std::fs::read_to_string(src.join("campaign.json")).unwrap()).unwrap();
    for r in m["runs"].as_array_mut().unwrap() {
        let text = std::fs::read_to_string(src.join(r["file"].as_str().unwrap())).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let cut = lines.len() / 2;
        let spoiled: Vec<String> = lines[cut..cut + 5]
            .iter()
            .map(|l| {
                let v: Vec<&str> = l.split(',').collect();
                format!("{},1e6,1e6,1e6", v[0])
            })
            .collect();
        let id = r["id"].as_str().unwrap().to_string();
        let a = format!("{}\n{}\n", lines[..cut].join("\n"), spoiled.join("\n"));
        let b = format!("{}\n{}\n", lines[0], lines[cut..].join("\n"));
        std::fs::write(dir.path().join(format!("{id}-a.csv")), a).unwrap();
        std::fs::write(dir.path().join(format!("{id}-b.csv")), b).unwrap();
        r["file"] = serde_json::json!([format!("{id}-a.csv"), format!("{id}-b.csv")]);
    }
    let p = dir.path().join("campaign.json");
    std::fs::write(&p, serde_json::to_string(&m).unwrap()).unwrap();
    assert_same(&csv_twin(), &derivatives(&p), "CSV list", 1e-12);
    assert!(warnings(&p)
        .iter()
        .any(|w| w.contains("its last 5 sample(s)")));
    // The same files listed the other way round.
    for r in m["runs"].as_array_mut().unwrap() {
        let l = r["file"].as_array_mut().unwrap();
        l.reverse();
    }
    std::fs::write(&p, serde_json::to_string(&m).unwrap()).unwrap();
    let a = pmm()
        .args(["identify", p.to_str().unwrap()])
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &["list the files in the order they were written"],
    );
}

#[test]
fn starccm_series_on_different_time_bases_are_resampled_with_a_warning() {
    let (d, p) = edited("starccm-xy", |_| {});
    // Shift the Y and N series' samples by half a step, with the values at those times
    // taken from the CSV twin by linear interpolation... of a smooth record: here the
    // twin's own values at the shifted times are the cubic Fourier fit, so write
    // the midpoints' averages (second-order accurate) and allow 1e-3.
    for e in std::fs::read_dir(d.path()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "csv") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let rows: Vec<Vec<f64>> = lines[1..]
            .iter()
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        for i in 0..rows.len() - 1 {
            let mid = |k: usize| 0.5 * (rows[i][k] + rows[i + 1][k]);
            lines[i + 1] = format!(
                "{},{},{},{},{},{}",
                rows[i][0],
                rows[i][1],
                mid(2),
                mid(3),
                mid(4),
                mid(5)
            );
        }
        lines.pop();
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    }
    let w = warnings(&p);
    assert!(
        w.iter().any(|m| m.contains("different time columns")
            && m.contains("interpolated linearly onto the times of `Fx Monitor: Fx Monitor (kN)`")),
        "{w:?}"
    );
    let twin = csv_twin();
    let got = derivatives(&p);
    for name in ["Yv", "Nv", "Yr", "Nr", "Yvdot", "Nrdot"] {
        let f = |d: &[(String, f64)]| d.iter().find(|(n, _)| n == name).unwrap().1;
        assert!(
            (f(&got) - f(&twin)).abs() <= 2e-3 * f(&twin).abs(),
            "{name}: {} vs {}",
            f(&got),
            f(&twin)
        );
    }
}

#[test]
fn a_monitor_name_that_matches_several_columns_is_an_error() {
    let (_d, p) = edited("starccm-xy", |m| {
        each_run(m, |r| r["columns"]["Y"] = Value::from("F"))
    });
    let a = pmm()
        .args(["identify", p.to_str().unwrap()])
        .assert()
        .code(2);
    assert_has(
        &stderr(&a),
        &[
            "`F` (for Y) matches several columns",
            "`Fx Monitor: Fx Monitor (kN)`",
        ],
    );
}

#[test]
fn totals_without_the_body_fold_the_rigid_body_in_and_separate_refuses_them() {
    let strip = |m: &mut Value| {
        let model = m["model"].as_object_mut().unwrap();
        for k in ["mass", "izz", "xg"] {
            model.remove(k);
        }
    };
    let (d, p) = edited("tank-totals", strip);
    let out = d.path().join("out");
    let a = pmm()
        .args([
            "identify",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .assert()
        .success();
    assert_has(
        &stderr(&a),
        &["without the tested body's mass", "in-derivatives"],
    );
    let f = pmm::coefficients::CoefficientFile::read(&out.join("bare.coefficients.json")).unwrap();
    assert_eq!(f.rigid_body, pmm::coefficients::RigidBody::InDerivatives);
    // Yvdot then holds −m′ too: m′ = m / (½ρL³) of the 1358 kg model.
    let model_l: f64 = 74.4 / 15.0;
    let m_prime = 1358.0 / (0.5 * 1000.0 * model_l.powi(3));
    let twin = csv_twin();
    let yvdot = twin.iter().find(|(n, _)| n == "Yvdot").unwrap().1;
    let got = f.derivatives["Yvdot"].nd;
    assert!(
        (got - (yvdot - m_prime)).abs() < 1e-6 * m_prime,
        "{got} vs {}",
        yvdot - m_prime
    );
    // Asked for hydrodynamic derivatives without the mass: refused.
    let (_d2, p2) = edited("tank-totals", |m| {
        strip(m);
        m["rigid_body"] = Value::from("separate");
    });
    let a = pmm()
        .args(["identify", p2.to_str().unwrap()])
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["rigid_body: separate", "mass and izz"]);
}

/// `pmm synth --forces total` writes what a dynamometer reports; identified, the
/// totals give the hydrodynamic derivatives again (noise-free: 1e-6 relative).
#[test]
fn synth_totals_identify_to_the_hydrodynamic_derivatives() {
    let dir = tempfile::tempdir().unwrap();
    let truth = root().join("fixtures/osv-bare/truth.coefficients.json");
    let mut set: Value = serde_json::from_str(&std::fs::read_to_string(&truth).unwrap()).unwrap();
    set["ship"]["mass"] = Value::from(4.7e6);
    set["ship"]["izz"] = Value::from(1.66e9);
    set["ship"]["xg"] = Value::from(-1.2);
    let with_mass = dir.path().join("truth.json");
    std::fs::write(&with_mass, serde_json::to_string(&set).unwrap()).unwrap();
    let plan = root().join("../shared/reference/osv-pmm-motions.csv");
    let mut got = Vec::new();
    // Totals in ship axes, and in the solver frame (moment about the solver origin): the
    // inertial force is added back once the record is in ship axes.
    for (forces, frame) in [
        ("hydrodynamic", None),
        ("total", None),
        ("total", Some("--solver-frame")),
    ] {
        let out = dir.path().join(format!("{forces}{}", frame.unwrap_or("")));
        pmm()
            .args(["synth", with_mass.to_str().unwrap(), "--plan"])
            .arg(&plan)
            .args(["--speed", "2", "--forces", forces, "--out"])
            .arg(&out)
            .args(frame)
            .assert()
            .success();
        let m = std::fs::read_to_string(out.join("campaign.json")).unwrap();
        assert_eq!(m.contains("\"forces\": \"total\""), forces == "total");
        got.push(derivatives(&out.join("campaign.json")));
    }
    assert_same(&got[0], &got[1], "totals", 1e-6);
    assert_same(&got[0], &got[2], "totals in the solver frame", 1e-6);
}

/// A model-scale set carried to the ship by `pmm scale` turns the same circle in ship
/// lengths (Mariner, 35°; step, duration and the gear's rate scale with √λ).
#[test]
fn a_scaled_set_turns_the_same_circle_in_ship_lengths() {
    let dir = tempfile::tempdir().unwrap();
    let ship = root().join("fixtures/mariner/mariner.coefficients.json");
    let model = dir.path().join("model.json");
    let a = pmm()
        .args(["scale", ship.to_str().unwrap(), "--lpp", "6.4372", "--out"])
        .arg(&model)
        .assert()
        .success();
    assert_has(&stdout(&a), &["λ = 0.04", "Lpp 6.4372 m"]);
    let lambda: f64 = 6.4372 / 160.93;
    let measures = |file: &Path, scale: f64| -> Value {
        let out = dir.path().join(format!("sim-{scale}"));
        pmm()
            .args([
                "simulate",
                file.to_str().unwrap(),
                "--rudder",
                "35",
                "--step",
            ])
            .arg((0.1 * scale.sqrt()).to_string())
            .arg("--duration")
            .arg((600.0 * scale.sqrt()).to_string())
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
    };
    let full = measures(&ship, 1.0);
    let small = measures(&model, lambda);
    for key in ["advance_l", "tactical_diameter_l", "turning_diameter_l"] {
        let (a, b) = (full[key].as_f64().unwrap(), small[key].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-6 * a.abs(), "{key}: {a} vs {b}");
    }
}

#[test]
fn simulate_takes_mass_inertia_and_ship_data_from_flags() {
    let dir = tempfile::tempdir().unwrap();
    let mut set: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/mariner/mariner.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    let ship = set["ship"].clone();
    for k in ["mass", "izz", "xg"] {
        set["ship"].as_object_mut().unwrap().remove(k);
    }
    let bare = dir.path().join("no-mass.json");
    std::fs::write(&bare, serde_json::to_string(&set).unwrap()).unwrap();
    let short = ["--rudder", "35", "--duration", "60"];
    let a = pmm()
        .arg("simulate")
        .arg(&bare)
        .args(short)
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["ship.mass and ship.izz"]);
    pmm()
        .arg("simulate")
        .arg(&bare)
        .args(short)
        .args([
            "--mass",
            &ship["mass"].to_string(),
            "--izz",
            &ship["izz"].to_string(),
        ])
        .args(["--xg", &ship["xg"].to_string()])
        .assert()
        .success();
    let ship_file = dir.path().join("ship.json");
    std::fs::write(&ship_file, ship.to_string()).unwrap();
    pmm()
        .arg("simulate")
        .arg(&bare)
        .args(short)
        .arg("--ship")
        .arg(&ship_file)
        .assert()
        .success();
    // A ship of another length: scale the set first.
    let mut other = ship.clone();
    other["lpp"] = Value::from(100.0);
    std::fs::write(&ship_file, other.to_string()).unwrap();
    let a = pmm()
        .arg("simulate")
        .arg(&bare)
        .args(short)
        .arg("--ship")
        .arg(&ship_file)
        .assert()
        .code(2);
    assert_has(&stderr(&a), &["Lpp 100 m", "pmm scale"]);
}

#[test]
fn a_model_scale_campaign_writes_the_model_set_with_a_note_on_scaling() {
    let dir = tempfile::tempdir().unwrap();
    pmm()
        .args([
            "identify",
            fixture("tank-totals").to_str().unwrap(),
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    let f = pmm::coefficients::CoefficientFile::read(&dir.path().join("bare.coefficients.json"))
        .unwrap();
    assert!((f.ship.lpp - 74.4 / 15.0).abs() < 1e-12);
    assert_eq!(f.ship.rho, 1000.0);
    assert_eq!(f.ship.mass, Some(1358.0));
    assert!((f.reference_speed - 2.0 / 15f64.sqrt()).abs() < 1e-12);
    let notes = f.notes.unwrap().to_string();
    assert_has(&notes, &["model scale 1:15", "pmm scale"]);
}

#[test]
fn inspect_lists_the_parts_of_a_folder_its_cofr_and_units() {
    let folder = root().join("fixtures/formats/openfoam-com/postProcessing/forces/bare-sway-U2");
    let out = pmm_ok(["inspect", folder.to_str().unwrap(), "--json"]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 2);
    assert!(files[1].as_str().unwrap().ends_with("156.127/force.dat"));
    assert_eq!(v["cofr"], serde_json::json!([1.5, -0.25, 0.0]));
    assert!(v["moment_file"].as_str().unwrap().ends_with("moment.dat"));
    let units: Vec<&str> = v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["unit"].as_str().unwrap())
        .collect();
    assert_eq!(units, ["s", "N", "N", "N m"]);
    let text = pmm_ok(["inspect", folder.to_str().unwrap()]);
    assert_has(
        &text,
        &[
            "files read, in order:",
            "CofR (1.5, -0.25, 0) m",
            "2 parts (restarts)",
        ],
    );
    let org = root()
        .join("fixtures/formats/openfoam-org/postProcessing/forces/bare-sway-U2/0/forces.dat");
    assert_has(
        &pmm_ok(["inspect", org.to_str().unwrap()]),
        &["no CofR line", "moment_point"],
    );
}
