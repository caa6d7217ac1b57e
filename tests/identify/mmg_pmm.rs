//! The MMG hull's r terms and added masses from PMM runs, combined with the HMRI
//! static tests of the same configuration (issue 26). The truth is the model the static
//! tests identify with its r terms and m_y, J_z changed to values no source holds; the
//! virtual PMM (`pmm synth`, which evaluates an `mmg` block as the MMG model) writes its
//! sway, yaw and sway-yaw records; `pmm identify` on the static table plus those runs
//! must give the truth back.

use crate::common::{pmm, root, stderr, stdout};

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The changed parameters and their factors on the identified static model's values.
const CHANGED: [(&str, f64); 12] = [
    ("hull.Xvr", 1.3),
    ("hull.Xrr", 1.3),
    ("hull.Yr", 1.3),
    ("hull.Yvvr", 0.8),
    ("hull.Yvrr", 1.3),
    ("hull.Yrrr", 2.0),
    ("hull.Nr", 1.3),
    ("hull.Nvvr", 0.8),
    ("hull.Nvrr", 1.5),
    ("hull.Nrrr", 1.4),
    ("added_mass.my", 1.2),
    ("added_mass.Jz", 1.25),
];

/// A sway, yaw and sway-yaw plan at the HMRI tests' speed (model scale).
const PLAN: &str = "id,test,speed_ms,v_amp_ms,r_amp_degps
sway-1,sway,1.1702,0.08,0
sway-2,sway,1.1702,0.16,0
sway-3,sway,1.1702,0.24,0
yaw-1,yaw,1.1702,0,1.0
yaw-2,yaw,1.1702,0,2.0
yaw-3,yaw,1.1702,0,3.0
yaw-4,yaw,1.1702,0,4.0
sy-1,sway-yaw,1.1702,0.10,2.0
sy-2,sway-yaw,1.1702,-0.10,2.0
sy-3,sway-yaw,1.1702,0.20,3.0
sy-4,sway-yaw,1.1702,-0.20,3.0
sy-5,sway-yaw,1.1702,0.15,4.0
";

/// The plan's header and the rows whose id starts with one of `ids`.
fn plan_of(ids: &[&str]) -> String {
    PLAN.lines()
        .filter(|l| l.starts_with("id") || ids.iter().any(|i| l.starts_with(i)))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn get<'a>(block: &'a Value, name: &str) -> &'a Value {
    let (group, key) = name.split_once('.').unwrap();
    &block[group][key]
}

fn value(p: &Value) -> f64 {
    p.as_f64().or_else(|| p["value"].as_f64()).unwrap()
}

/// The truth: the static tests' model with the changed values, its propeller at the
/// tests' 9.9 rev/s (what the PMM runs use unless the manifest says otherwise).
fn truth(dir: &Path) -> (PathBuf, Value) {
    let out = dir.join("static");
    pmm()
        .args(["identify", "fixtures/kvlcc2/campaign.json", "--out"])
        .arg(&out)
        .current_dir(root())
        .assert()
        .success();
    let mut file = read(&out.join("appended.mmg.coefficients.json"));
    let m = &mut file["mmg"];
    for (name, k) in CHANGED {
        let (group, key) = name.split_once('.').unwrap();
        let v = value(&m[group][key]) * k;
        m[group][key] = json!({ "value": v });
    }
    m["covariance"] = json!([]);
    m["propeller"]["rps"] = json!(9.9);
    let path = dir.join("truth.coefficients.json");
    std::fs::write(&path, serde_json::to_string_pretty(&file).unwrap()).unwrap();
    (path, file["mmg"].clone())
}

/// The fixture's static campaign with the virtual PMM runs of `plan` added.
fn campaign(dir: &Path, truth: &Path, plan: &str, noise: f64, seed: u64) -> PathBuf {
    std::fs::write(dir.join("plan.csv"), plan).unwrap();
    let runs = dir.join("pmm");
    pmm()
        .args(["synth"])
        .arg(truth)
        .arg("--plan")
        .arg(dir.join("plan.csv"))
        .arg("--out")
        .arg(&runs)
        .args(["--config", "appended", "--samples-per-period", "400"])
        .args(["--periods", "3", "--noise", &noise.to_string()])
        .args(["--seed", &seed.to_string()])
        .assert()
        .success();
    let fixture = root().join("fixtures/kvlcc2");
    let mut c = read(&fixture.join("campaign.json"));
    let mut pmm_runs = read(&runs.join("campaign.json"))["runs"].clone();
    for r in pmm_runs.as_array_mut().unwrap() {
        r["file"] = json!(runs.join(r["file"].as_str().unwrap()));
    }
    c["runs"] = pmm_runs;
    let st = &mut c["static_table"];
    let abs = |v: &Value| json!(fixture.join(v.as_str().unwrap()));
    st["file"] = abs(&st["file"]);
    st["mmg"]["propeller"]["open_water"]["file"] =
        abs(&st["mmg"]["propeller"]["open_water"]["file"]);
    st["mmg"]["borrow"] = abs(&st["mmg"]["borrow"]);
    let path = dir.join("campaign.json");
    std::fs::write(&path, serde_json::to_string_pretty(&c).unwrap()).unwrap();
    path
}

/// `pmm identify` on `campaign`: (stdout, the MMG block written).
fn identify(campaign: &Path) -> (String, Value) {
    let out = campaign.parent().unwrap().join("out");
    let a = pmm()
        .arg("identify")
        .arg(campaign)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let file = read(&out.join("appended.mmg.coefficients.json"));
    (stdout(&a), file)
}

/// `pmm identify` on `campaign` into `out/` beside it, expected to fail: (exit status,
/// stderr).
fn identify_fails(campaign: &Path) -> (Option<i32>, String) {
    let a = pmm()
        .arg("identify")
        .arg(campaign)
        .arg("--out")
        .arg(campaign.parent().unwrap().join("out"))
        .assert()
        .failure();
    (a.get_output().status.code(), stderr(&a))
}

#[test]
fn the_pmm_runs_give_the_r_terms_and_added_masses_back() {
    let dir = tempfile::tempdir().unwrap();
    let (truth_path, truth) = truth(dir.path());
    let c = campaign(dir.path(), &truth_path, PLAN, 0.0, 1);
    let (text, file) = identify(&c);
    let m = &file["mmg"];
    for (name, _) in CHANGED {
        let (want, got) = (value(get(&truth, name)), get(m, name));
        // The records' 400 samples a period alias the propeller's |β| kink: 5e-5 of
        // the smallest term, X′vr.
        assert!(
            ((value(got) - want) / want).abs() < 2e-4,
            "{name}: {} against the truth {want}",
            value(got)
        );
        assert_eq!(got["method"], "pmm", "{name}");
        assert!(
            got["from"]
                .as_str()
                .unwrap()
                .contains("12 PMM runs (sway, sway-yaw, yaw)"),
            "{name}: {}",
            got["from"]
        );
        assert!(got["se"].as_f64().unwrap() >= 0.0, "{name}");
    }
    // The static steps' values are the static tests' alone; m_x stays borrowed.
    assert_eq!(get(m, "hull.Yv")["method"], "static");
    assert_eq!(get(m, "added_mass.mx")["method"], "published");
    assert_eq!(
        value(get(m, "hull.Yv")),
        value(get(&truth, "hull.Yv")),
        "the PMM runs leave the static v terms alone"
    );
    // The r′ the runs reached bounds the model, and the note names what stayed borrowed.
    let r = file["validity"]["r"].as_array().unwrap();
    let r_max = 4f64.to_radians() * 6.8927 / 1.1702;
    assert!(
        (r[1].as_f64().unwrap() - r_max).abs() < 1e-3 * r_max,
        "{r:?}"
    );
    assert!(text.contains("mmg.hull.Nvrr"), "{text}");
    assert!(
        text.contains("the propeller at 9.9 rev/s and the rudder at 0°")
            && text.contains(": mx, x′P, x′R, l′R, f_α"),
        "{text}"
    );
    // Each fitted channel's covariance block is in the block, symmetric.
    let covs = m["covariance"].as_array().unwrap();
    let y = covs
        .iter()
        .find(|c| c["names"][0] == "mmg.hull.Yr")
        .expect("the Y block");
    let mat = y["matrix"].as_array().unwrap();
    assert_eq!(mat.len(), 5);
    assert_eq!(mat[0][1], mat[1][0]);
    // The identified file simulates (with the model's yaw inertia, which the campaign
    // does not give: k_zz = 0.25 L); a 35° turn leaves the r′ the runs tested, and says
    // so (exit 4).
    let mut sim = file.clone();
    sim["ship"]["izz"] = json!(3123.0 * (0.25f64 * 6.8927).powi(2));
    let sim_path = dir.path().join("sim.coefficients.json");
    std::fs::write(&sim_path, serde_json::to_string(&sim).unwrap()).unwrap();
    let a = pmm()
        .arg("simulate")
        .arg(&sim_path)
        .args(["--rudder", "35", "--duration", "200", "--out"])
        .arg(dir.path().join("sim"))
        .assert();
    let code = a.get_output().status.code();
    let said = stdout(&a) + &stderr(&a);
    assert!(matches!(code, Some(0) | Some(4)), "{code:?}: {said}");
    assert!(dir.path().join("sim/metrics.json").exists(), "{said}");
    assert!(said.contains("r′ = rL/U reaches"), "{said}");
}

#[test]
fn with_noise_the_truth_lies_within_the_standard_errors() {
    let dir = tempfile::tempdir().unwrap();
    let (truth_path, truth) = truth(dir.path());
    for seed in [7, 11] {
        let c = campaign(dir.path(), &truth_path, PLAN, 0.02, seed);
        let (_, file) = identify(&c);
        let mut z2 = 0.0;
        for (name, _) in CHANGED {
            let got = get(&file["mmg"], name);
            let z = (value(got) - value(get(&truth, name))) / got["se"].as_f64().unwrap();
            assert!(z.abs() < 4.5, "seed {seed}, {name}: z = {z}");
            z2 += z * z;
        }
        // Twelve z's: their mean square is near 1 when the standard errors are honest.
        let ms = z2 / CHANGED.len() as f64;
        assert!((0.1..4.0).contains(&ms), "seed {seed}: mean z² = {ms}");
    }
}

#[test]
fn yaw_runs_alone_give_only_what_they_excite() {
    let dir = tempfile::tempdir().unwrap();
    let (truth_path, truth) = truth(dir.path());
    let plan = plan_of(&["yaw"]);
    let c = campaign(dir.path(), &truth_path, &plan, 0.0, 1);
    let (text, file) = identify(&c);
    let m = &file["mmg"];
    for name in [
        "hull.Yr",
        "hull.Yrrr",
        "hull.Nr",
        "hull.Nrrr",
        "hull.Xrr",
        "added_mass.Jz",
    ] {
        let want = value(get(&truth, name));
        assert!(((value(get(m, name)) - want) / want).abs() < 1e-5, "{name}");
        assert_eq!(get(m, name)["method"], "pmm");
    }
    for name in ["hull.Yvvr", "hull.Nvrr", "hull.Xvr", "added_mass.my"] {
        assert_eq!(get(m, name)["method"], "published", "{name}");
    }
    assert!(text.contains("Yvvr, Yvrr, Nvvr, Nvrr"), "{text}");
}

#[test]
fn sway_yaw_runs_at_one_ratio_do_not_separate_the_cross_terms() {
    let dir = tempfile::tempdir().unwrap();
    let (truth_path, _) = truth(dir.path());
    let plan = plan_of(&["yaw", "sy-1"]);
    let c = campaign(dir.path(), &truth_path, &plan, 0.0, 1);
    let (code, err) = identify_fails(&c);
    assert_ne!(code, Some(0));
    assert!(
        err.contains("MMG step PMM r terms: the PMM runs do not determine")
            && err.contains("sway-yaw runs at two v̂/r̂ ratios or more"),
        "{err}"
    );
    assert!(!dir
        .path()
        .join("out/appended.mmg.coefficients.json")
        .exists());
}

#[test]
fn a_pmm_rate_that_is_not_positive_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (truth_path, _) = truth(dir.path());
    let c = campaign(dir.path(), &truth_path, PLAN, 0.0, 1);
    let mut m = read(&c);
    m["static_table"]["mmg"]["propeller"]["pmm_rps"] = json!(0.0);
    std::fs::write(&c, serde_json::to_string(&m).unwrap()).unwrap();
    let (code, err) = identify_fails(&c);
    assert_eq!(code, Some(2));
    assert!(err.contains("static_table.mmg.propeller.pmm_rps"), "{err}");
    assert!(!dir.path().join("out").exists());
}
