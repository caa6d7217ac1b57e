//! The with/without-thruster difference analysis on the coefficient files that
//! `pmm identify` writes from the two fixtures.

use crate::common::{root, stdout};

use assert_cmd::Command;
use pmm::coefficients::CoefficientFile;
use pmm::core::terms::Term;
use pmm::studies::compare::{compare, increment, monomial_amplitude, TestAmplitudes};

fn identified(dir: &std::path::Path) -> (CoefficientFile, CoefficientFile) {
    // Each campaign into its own folder (a second identify into one folder replaces
    // the first's result whole), the coefficient files then side by side in `dir`.
    for (f, config) in [("osv-bare", "bare"), ("osv-tunnel", "tunnel")] {
        let out = dir.join(f);
        Command::cargo_bin("pmm")
            .unwrap()
            .args(["identify", &format!("fixtures/{f}/campaign.json"), "--out"])
            .arg(&out)
            .current_dir(root())
            .assert()
            .success();
        let name = format!("{config}.coefficients.json");
        std::fs::copy(out.join(&name), dir.join(&name)).unwrap();
    }
    (
        CoefficientFile::read(&dir.join("bare.coefficients.json")).unwrap(),
        CoefficientFile::read(&dir.join("tunnel.coefficients.json")).unwrap(),
    )
}

#[test]
fn compare_ranks_the_thesis_main_differences_on_top_and_writes_the_increment() {
    let dir = tempfile::tempdir().unwrap();
    identified(dir.path());
    let out = dir.path().join("cmp");
    let a = Command::cargo_bin("pmm")
        .unwrap()
        .arg("compare")
        .arg(dir.path().join("bare.coefficients.json"))
        .arg(dir.path().join("tunnel.coefficients.json"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let stdout = stdout(&a);
    assert!(stdout.contains("N0") && stdout.contains("significant"));
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "name,a,b,difference,ratio,force_change,significant"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 66);
    // The working thruster's mean force and moment lead (thesis Sec. 6.3.3) ...
    let top: Vec<&str> = rows.iter().take(2).map(|r| r[0]).collect();
    assert!(top.contains(&"Y0") && top.contains(&"N0"), "{top:?}");
    // ... and the coupled Y–r terms the thesis discusses are significant.
    for name in ["Yrrv", "Yvvr", "Yrdotr"] {
        let r = rows.iter().find(|r| r[0] == name).unwrap();
        assert_eq!(r[6], "true", "{name}");
    }
    let fc: Vec<f64> = rows.iter().map(|r| r[5].parse().unwrap()).collect();
    assert!(
        fc.windows(2).all(|w| w[0] >= w[1]),
        "sorted by force change"
    );
    assert!(out.join("increment.coefficients.json").exists());
}

#[test]
fn hull_plus_increment_is_the_tunnel_set() {
    let dir = tempfile::tempdir().unwrap();
    let (bare, tunnel) = identified(dir.path());
    let inc = increment(&bare, &tunnel);
    for (name, d) in &tunnel.derivatives {
        let sum = bare.derivatives[name].nd + inc.derivatives[name].nd;
        assert!(
            (sum - d.nd).abs()
                <= 2.0 * f64::EPSILON * d.nd.abs().max(bare.derivatives[name].nd.abs()),
            "{name}: {sum} vs {}",
            d.nd
        );
    }
    // And as a model: the simulator's sum of hull + increment has the tunnel set's forces.
    let mut ship = bare.ship.clone();
    ship.mass = Some(4.8e6);
    ship.izz = Some(1.66e9);
    let (mut b2, mut i2, mut t2) = (bare.clone(), inc.clone(), tunnel.clone());
    b2.ship = ship.clone();
    i2.ship = ship.clone();
    t2.ship = ship;
    let sum = pmm::simulate::ShipModel::from_files(&[b2, i2]).unwrap();
    let full = pmm::simulate::ShipModel::from_files(&[t2]).unwrap();
    for (u, v, r, d) in [(2.1, 0.3, 0.01, 0.1), (1.8, -0.5, -0.02, -0.3)] {
        let (ma, fa) = sum.system(u, v, r, d);
        let (mb, fb) = full.system(u, v, r, d);
        assert!((fa - fb).norm() <= 1e-9 * fb.norm() && (ma - mb).norm() <= 1e-12 * mb.norm());
    }
}

#[test]
fn force_change_uses_each_test_s_amplitudes() {
    let amp = TestAmplitudes::default();
    let m = |n: &str| monomial_amplitude(&n.parse::<Term>().unwrap(), &amp);
    assert!((m("Yvvv") - 0.35f64.powi(3)).abs() < 1e-15);
    assert!((m("Yrdot") - 2.0 * 0.3).abs() < 1e-15);
    assert!(
        (m("Yrrv") - 0.3 * 0.3 * 0.35).abs() < 1e-15,
        "sway-yaw amplitudes"
    );
    assert_eq!(m("Y0"), 1.0);
    let f =
        CoefficientFile::read(&root().join("fixtures/osv-bare/truth.coefficients.json")).unwrap();
    let c = compare(&f, &f, &amp, 0.05);
    assert!(c.rows.iter().all(|r| r.difference == 0.0 && !r.significant));
}

#[test]
fn compare_from_one_campaign_writes_the_with_without_plots() {
    let out = tempfile::tempdir().unwrap();
    let a = Command::cargo_bin("pmm")
        .unwrap()
        .args(["compare", "fixtures/osv-both/campaign.json", "--out"])
        .arg(out.path())
        .current_dir(root())
        .assert()
        .success();
    assert!(String::from_utf8(a.get_output().stdout.clone())
        .unwrap()
        .contains("N0"));
    for f in [
        "comparison.csv",
        "increment.coefficients.json",
        "difference-surge.png",
        "difference-sway.svg",
        "difference-yaw.png",
        "difference-sway-yaw.png",
        "polynomials-surge.png",
        "polynomials-sway.svg",
        "polynomials-yaw.png",
    ] {
        assert!(out.path().join(f).exists(), "{f}");
    }
    assert!(
        !out.path().join("polynomials-sway-yaw.png").exists(),
        "no single velocity in a combined run"
    );
    // The same ranking as from the two coefficient files.
    let dir = tempfile::tempdir().unwrap();
    identified(dir.path());
    let b = Command::cargo_bin("pmm")
        .unwrap()
        .arg("compare")
        .arg(dir.path().join("bare.coefficients.json"))
        .arg(dir.path().join("tunnel.coefficients.json"))
        .assert()
        .success();
    let table = |o: &[u8]| {
        String::from_utf8(o.to_vec())
            .unwrap()
            .lines()
            .skip(2)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(table(&a.get_output().stdout), table(&b.get_output().stdout));
}

#[test]
fn difference_panels_are_the_model_difference_on_noise_free_records() {
    let c = pmm::ingest::read_campaign(&root().join("fixtures/osv-both/campaign.json")).unwrap();
    let r =
        pmm::identify::identify_campaign(&c, &pmm::identify::IdentifyOptions::default()).unwrap();
    let run = |cfg: &str| {
        r.runs
            .iter()
            .find(|f| {
                f.spec.config == cfg && f.spec.motion.kind == pmm::core::motion::TestKind::Yaw
            })
            .unwrap()
    };
    let (a, b) = (run("bare"), run("tunnel"));
    let panels = pmm::present::plot::difference_panels(a, b, c.ship.lpp, c.ship.rho);
    let (ta, tb) = (
        CoefficientFile::read(&root().join("fixtures/osv-bare/truth.coefficients.json"))
            .unwrap()
            .model(),
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json"))
            .unwrap()
            .model(),
    );
    let m = &a.spec.motion;
    let t_end = *a.window_time.last().unwrap();
    let q = 0.5 * c.ship.rho * m.speed * m.speed * c.ship.lpp * c.ship.lpp;
    for (f, p) in pmm::core::terms::Force::ALL.iter().zip(&panels) {
        let scale = if *f == pmm::core::terms::Force::N {
            q * c.ship.lpp
        } else {
            q
        };
        for &(x, d) in &p.series[0].points {
            let t = t_end - (1.0 - x) * m.period();
            let s = m.state(t);
            let want = (tb.force(*f, &s) - ta.force(*f, &s)) / scale;
            assert!(
                (d - want).abs() < 1e-9 * want.abs().max(1e-4),
                "{f:?} at t/T = {x}: {d} vs {want}"
            );
        }
        assert!(!p.series[1].points.is_empty());
    }
}
