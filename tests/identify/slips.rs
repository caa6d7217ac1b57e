//! Unit and scale slips (issue 40): one run's forces off the others' by 10³, 10⁻³, g or
//! the pound-force factor is named, with the factor and the likely slip, and its
//! neighbours (the sway-yaw runs that share its Y′v) are not blamed.

use crate::common::{pmm, root};
use std::path::Path;

/// A copy of `fixtures/osv-bare` whose sway run's X, Y and N are multiplied by `k`.
fn campaign_with_sway_scaled(dir: &Path, k: f64) {
    let src = root().join("fixtures/osv-bare");
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&p).unwrap();
        let text = if name == "bare-sway-U2.csv" {
            let mut lines = text.lines();
            let mut out = format!("{}\n", lines.next().unwrap());
            for l in lines {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                out += &format!("{},{},{},{}\n", v[0], v[1] * k, v[2] * k, v[3] * k);
            }
            out
        } else {
            text
        };
        std::fs::write(dir.join(name), text).unwrap();
    }
}

/// The warnings `pmm identify` prints on `manifest`.
fn warnings(manifest: &Path) -> Vec<String> {
    let o = pmm().arg("identify").arg(manifest).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .filter(|l| l.starts_with("warning"))
        .map(String::from)
        .collect()
}

#[test]
fn a_sway_run_in_the_wrong_force_unit_is_named_with_its_factor() {
    for (k, factor, slip) in [
        (1000.0, "1000×", "labelled kN"),
        (1e-3, "0.001×", "forces in kN labelled N"),
        (9.80665, "9.807×", "read as kgf"),
        (
            1.0 / 4.448_221_615_260_5,
            "0.2248×",
            "forces in lbf read as N",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        campaign_with_sway_scaled(dir.path(), k);
        let w = warnings(&dir.path().join("campaign.json"));
        assert_eq!(w.len(), 1, "k = {k}: {w:?}");
        assert!(
            w[0].starts_with("warning [inconsistent] run `bare-sway-U2`: its forces are ")
                && w[0].contains(factor)
                && w[0].contains(slip)
                && w[0].contains("fix: correct the run's `units`"),
            "k = {k}: {}",
            w[0]
        );
    }
}

#[test]
fn a_slip_in_a_noisy_campaign_is_named_too() {
    // The realistic OSV records are in kN; the sway run's `units` say N.
    let dir = tempfile::tempdir().unwrap();
    let src = root().join("fixtures/osv-tunnel/realistic");
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            continue;
        }
        std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
    }
    let manifest = dir.path().join("campaign.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    let sway = m["runs"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|r| r["test"] == "sway")
        .unwrap();
    sway["units"] = serde_json::json!({"force": "N", "moment": "N*m"});
    std::fs::write(&manifest, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let w = warnings(&manifest);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("run `tunnel-sway-U2`: its forces are 0.001×"),
        "{}",
        w[0]
    );
    // And the same campaign as recorded gives no such warning.
    assert!(warnings(&src.join("campaign.json"))
        .iter()
        .all(|w| !w.contains("its forces are")));
}

/// A copy of `fixtures/osv-bare` whose sway run's ω is multiplied by `k`.
fn campaign_with_sway_omega(dir: &Path, k: f64) -> std::path::PathBuf {
    let src = root().join("fixtures/osv-bare");
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    let manifest = dir.join("campaign.json");
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    for r in m["runs"].as_array_mut().unwrap() {
        if r["id"] == "bare-sway-U2" {
            r["omega"] = (r["omega"].as_f64().unwrap() * k).into();
        }
    }
    std::fs::write(&manifest, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    manifest
}

#[test]
fn an_omega_in_hertz_or_twice_two_pi_says_so() {
    use std::f64::consts::TAU;
    let dir = tempfile::tempdir().unwrap();
    // In Hz: 2π/ω is longer than the record, which the error says, with the 2π.
    let o = pmm()
        .arg("identify")
        .arg(campaign_with_sway_omega(dir.path(), 1.0 / TAU))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("run `bare-sway-U2`): the record covers")
            && e.contains("2π times shorter than 2π/ω = 734.3 s: ω looks given in Hz")
            && e.contains("fix: give the run's `omega` in rad/s: 0.05355 rad/s"),
        "{e}"
    );
    // 2π too large: the run is fitted, and a warning says why it looks wrong.
    let dir = tempfile::tempdir().unwrap();
    let w = warnings(&campaign_with_sway_omega(dir.path(), TAU));
    assert!(
        w.iter()
            .any(|w| w
                .contains("2π times longer than 2π/ω = 18.6 s: ω looks multiplied by 2π twice")),
        "{w:?}"
    );
}
