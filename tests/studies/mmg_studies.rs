//! compare, replace and reduce on MMG models (issue 26): the KVLCC2 identified from the
//! HMRI tests against the published model of the same hull.

use crate::common::{pmm, root, stderr, stdout};

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const IDENTIFIED: &str = "fixtures/kvlcc2/mmg.coefficients.json";
const PUBLISHED: &str = "fixtures/kvlcc2/mmg-published.coefficients.json";

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

fn value(p: &Value) -> f64 {
    p.as_f64().or_else(|| p["value"].as_f64()).unwrap()
}

/// comparison.csv's rows: name → (a, b, force_change, significant).
fn rows(csv: &Path) -> Vec<(String, f64, f64, f64, bool)> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].to_string(),
                c[1].parse().unwrap(),
                c[2].parse().unwrap(),
                c[5].parse().unwrap(),
                c[6] == "true",
            )
        })
        .collect()
}

#[test]
fn compare_ranks_mmg_parameters_by_the_force_they_change() {
    let dir = tempfile::tempdir().unwrap();
    // Against itself: every row, no difference, nothing significant.
    let a = pmm()
        .args(["compare", IDENTIFIED, IDENTIFIED, "--out"])
        .arg(dir.path().join("self"))
        .current_dir(root())
        .assert()
        .success();
    let same = rows(&dir.path().join("self/comparison.csv"));
    assert_eq!(same.len(), 37, "every MMG parameter but the dimensions");
    assert!(same.iter().all(|r| r.3 == 0.0 && !r.4), "{same:?}");
    assert!(stderr(&a).contains("no increment file"));
    assert!(!dir.path().join("self/increment.coefficients.json").exists());
    // One parameter changed: its row alone moves the force, and is significant.
    let mut b = read(&root().join(IDENTIFIED));
    let nr = value(&b["mmg"]["hull"]["Nr"]);
    b["mmg"]["hull"]["Nr"] = json!({ "value": 2.0 * nr });
    let bp = write(dir.path(), "b.json", &b);
    pmm()
        .args(["compare", IDENTIFIED])
        .arg(&bp)
        .arg("--out")
        .arg(dir.path().join("one"))
        .current_dir(root())
        .assert()
        .success();
    let one = rows(&dir.path().join("one/comparison.csv"));
    assert_eq!(one[0].0, "mmg.hull.Nr", "{one:?}");
    assert!(one[0].4 && one[0].3 > 0.05, "{:?}", one[0]);
    assert!((one[0].2 - 2.0 * nr).abs() < 1e-12);
    assert!(one[1..].iter().all(|r| r.3 == 0.0), "{one:?}");
    // The published model: the table names both sets and ranks by force change.
    let a = pmm()
        .args(["compare", IDENTIFIED, PUBLISHED, "--top", "5"])
        .current_dir(root())
        .assert()
        .success();
    let text = stdout(&a);
    assert!(
        text.contains("MMG parameters ranked by the change of A's force"),
        "{text}"
    );
    assert!(!text.contains("derivatives ranked"), "{text}");
}

#[test]
fn replace_takes_mmg_parameters_and_groups_from_the_donor_in_its_prime_system() {
    let dir = tempfile::tempdir().unwrap();
    // The donor written in pmm's prime system (L²): its hull values are the MMG ones
    // × d/L, and the replacement must convert them back.
    let mut donor = read(&root().join(PUBLISHED));
    let ship = &donor["ship"];
    let k = ship["draft"].as_f64().unwrap() / ship["lpp"].as_f64().unwrap();
    let published_nr = value(&donor["mmg"]["hull"]["Nr"]);
    for (_, p) in donor["mmg"]["hull"].as_object_mut().unwrap() {
        *p = json!(value(p) * k);
    }
    for (_, p) in donor["mmg"]["added_mass"].as_object_mut().unwrap() {
        *p = json!(value(p) * k);
    }
    donor["mmg"]["prime"] = json!("pmm");
    donor["mmg"]["covariance"] = json!([]);
    let dp = write(dir.path(), "donor.json", &donor);
    let a = pmm()
        .args(["replace", IDENTIFIED, "--with"])
        .arg(&dp)
        .args(["--terms", "N-r,mmg.rudder.tR", "--duration", "1200"])
        .current_dir(root())
        .assert()
        .success();
    let text = stdout(&a);
    for name in [
        "mmg.hull.Nr",
        "mmg.hull.Nvvr",
        "mmg.hull.Nvrr",
        "mmg.hull.Nrrr",
        "mmg.rudder.tR",
    ] {
        assert!(text.contains(name), "{name}: {text}");
    }
    assert!(
        !text.contains("mmg.hull.Nv "),
        "N-r takes no pure v term: {text}"
    );
    let line = text.lines().find(|l| l.contains("mmg.hull.Nr ")).unwrap();
    let after: f64 = line.split("->").nth(1).unwrap().trim().parse().unwrap();
    assert!((after - published_nr).abs() < 1e-12, "{line}");
    let line = text.lines().find(|l| l.contains("mmg.rudder.tR")).unwrap();
    let after: f64 = line.split("->").nth(1).unwrap().trim().parse().unwrap();
    assert!((after - 0.387).abs() < 1e-12, "{line}");
    assert!(text.contains("weighted deviations"), "{text}");
    // An unknown MMG name is refused with the model's parameters listed.
    let a = pmm()
        .args([
            "replace",
            IDENTIFIED,
            "--with",
            PUBLISHED,
            "--terms",
            "mmg.hull.Yq",
        ])
        .current_dir(root())
        .assert()
        .code(2);
    let err = stderr(&a);
    assert!(
        err.contains("`mmg.hull.Yq` is neither an MMG parameter") && err.contains("mmg.hull.Yr"),
        "{err}"
    );
}

#[test]
fn reduce_zeroes_the_insignificant_hull_terms_and_keeps_the_structure() {
    let dir = tempfile::tempdir().unwrap();
    let sens = dir.path().join("sens");
    let a_sens = pmm()
        .args([
            "sensitivity",
            IDENTIFIED,
            "--duration",
            "1200",
            "--threshold",
            "0.5",
            "--out",
        ])
        .arg(&sens)
        .current_dir(root())
        .assert()
        .success();
    // The tables name what they rank: MMG parameters, not derivatives.
    let table = stdout(&a_sens);
    assert!(table.contains("rank MMG parameter"), "{table}");
    let md = std::fs::read_to_string(sens.join("sensitivity.md")).unwrap();
    assert!(md.starts_with("| MMG parameter | p |"), "{md}");
    let ranking = std::fs::read_to_string(sens.join("sensitivity.csv")).unwrap();
    let significant = |name: &str| {
        ranking
            .lines()
            .any(|l| l.starts_with(&format!("{name},")) && l.contains(",true,"))
    };
    let out = dir.path().join("red");
    let a = pmm()
        .args(["reduce", IDENTIFIED, "--from"])
        .arg(sens.join("sensitivity.csv"))
        .args(["--duration", "1200", "--out"])
        .arg(&out)
        .current_dir(root())
        .assert()
        .success();
    let text = stdout(&a);
    assert!(text.contains("MMG parameters"), "{text}");
    let full = read(&root().join(IDENTIFIED));
    let red = read(&out.join("reduced.coefficients.json"));
    let mut zeroed = 0;
    for (key, p) in full["mmg"]["hull"].as_object().unwrap() {
        let name = format!("mmg.hull.{key}");
        let got = value(&red["mmg"]["hull"][key]);
        let structural = ["R0", "Yv", "Yr", "Nv", "Nr"].contains(&key.as_str());
        if structural || significant(&name) {
            assert_eq!(got, value(p), "{name} kept");
        } else {
            assert_eq!(got, 0.0, "{name} zeroed");
            assert_eq!(red["mmg"]["hull"][key]["method"], "dropped");
            zeroed += 1;
            for c in red["mmg"]["covariance"].as_array().unwrap() {
                assert!(!c["names"].as_array().unwrap().contains(&json!(name)));
            }
        }
    }
    assert!(zeroed > 0, "{text}");
    // The rudder and propeller stay, whatever their rank.
    assert_eq!(red["mmg"]["rudder"]["tR"], full["mmg"]["rudder"]["tR"]);
    assert!(text.contains("reduced vs full"), "{text}");
    // A thesis preset is an Abkowitz structure.
    let a = pmm()
        .args(["reduce", IDENTIFIED, "--preset", "bare-hull", "--out"])
        .arg(dir.path().join("preset"))
        .current_dir(root())
        .assert()
        .code(2);
    assert!(
        stderr(&a).contains("is an Abkowitz structure"),
        "{}",
        stderr(&a)
    );
    assert!(!dir.path().join("preset").exists());
}

#[test]
fn pmm_run_carries_the_mmg_model_through_every_stage() {
    let dir = tempfile::tempdir().unwrap();
    // The campaign gives the model's mass but not its yaw inertia: a --with file does.
    let (m, l) = (3123.0, 6.8927);
    let mass = json!({
        "format": "pmm-coefficients/1",
        "name": "KVLCC2 model, mass and inertia (hmri-model.json)",
        "ship": {"lpp": l, "rho": 1000.0, "mass": m, "izz": m * (0.253f64 * l).powi(2) + m * (0.035f64 * l).powi(2), "xg": 0.035 * l},
        "reference_speed": 1.1702,
        "derivatives": {}
    });
    let with = write(dir.path(), "mass.json", &mass);
    let out = dir.path().join("run");
    let a = pmm()
        .args(["run", "fixtures/kvlcc2/campaign.json", "--with"])
        .arg(&with)
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .assert();
    let said = stdout(&a) + &stderr(&a);
    // The Abkowitz set's turn diverges, so the run is not valid (exit 3); the MMG model
    // is simulated, ranked and studied beside it.
    assert_eq!(a.get_output().status.code(), Some(3), "{said}");
    let identified = read(&out.join("identify/appended.mmg.coefficients.json"));
    assert!(
        identified["mmg"]["rudder"]["epsilon"]["se"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(out.join("identify/appended.mmg.diagnostics.json").exists());
    assert!(
        out.join("simulate/appended.mmg/metrics.json").exists(),
        "{said}"
    );
    let run = read(&out.join("run.json"));
    let text = serde_json::to_string(&run).unwrap();
    assert!(text.contains("appended.mmg"), "{text}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("appended.mmg: sensitivity ranking"),
        "{report}"
    );
    assert!(report.contains("mmg.rudder.epsilon"), "{report}");
    assert!(
        report.contains("appended.mmg: the 15 most sensitive MMG parameters"),
        "{report}"
    );
}
