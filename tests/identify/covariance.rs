//! The sum of coefficient files: the ship data each file gives, and the joint covariance
//! of the sets (written by identification, read back bit for bit, and carried through
//! the sum, the increment and the reduction, against closed forms on small sets).

use crate::common::{pmm, root, stderr};

use pmm::coefficients::{merge, CoefficientFile, Covariance};
use pmm::studies::compare::increment;
use pmm::studies::reduce::{preset, Preset};

/// A two-term set (Yv, Nv) with covariance [[a, c], [c, b]], written and read back.
fn set(dir: &std::path::Path, name: &str, nd: [f64; 2], cov: [[f64; 2]; 2]) -> CoefficientFile {
    let text = serde_json::json!({
        "format": "pmm-coefficients/1",
        "name": name,
        "ship": {"lpp": 10.0, "rho": 1000.0},
        "reference_speed": 2.0,
        "derivatives": {
            "Yv": {"nd": nd[0], "se": cov[0][0].sqrt()},
            "Nv": {"nd": nd[1], "se": cov[1][1].sqrt()}
        },
        "covariance": {"names": ["Yv", "Nv"], "matrix": cov}
    });
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, serde_json::to_string_pretty(&text).unwrap()).unwrap();
    CoefficientFile::read(&p).unwrap()
}

fn entry(c: &Covariance, a: &str, b: &str) -> f64 {
    let i = c.names.iter().position(|n| n.name() == a).unwrap();
    let j = c.names.iter().position(|n| n.name() == b).unwrap();
    c.matrix[i][j]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn independent_files_add_their_covariances() {
    let d = tempfile::tempdir().unwrap();
    let a = set(d.path(), "a", [-0.01, -0.002], [[4e-8, 1e-8], [1e-8, 9e-8]]);
    let b = set(
        d.path(),
        "b",
        [0.001, 0.0005],
        [[1e-8, -2e-9], [-2e-9, 1e-8]],
    );
    let m = merge(&[a, b]).unwrap();
    let c = m.covariance.as_ref().unwrap();
    assert!(close(entry(c, "Yv", "Yv"), 5e-8));
    assert!(close(entry(c, "Yv", "Nv"), 8e-9));
    assert!(close(entry(c, "Nv", "Nv"), 1e-7));
    assert!(close(m.derivatives["Yv"].se.unwrap(), 5e-8f64.sqrt()));
}

/// B − A carries Cov_A + Cov_B, and A + (B − A) has B's covariance exactly: the
/// increment's cross block with its parent cancels A's part.
#[test]
fn hull_plus_increment_has_the_other_configurations_covariance() {
    let d = tempfile::tempdir().unwrap();
    let ca = [[4e-8, 1e-8], [1e-8, 9e-8]];
    let cb = [[1e-8, -2e-9], [-2e-9, 2.5e-8]];
    let a = set(d.path(), "bare", [-0.01, -0.002], ca);
    let b = set(d.path(), "tunnel", [-0.012, -0.0015], cb);
    let inc = increment(&a, &b);
    let ci = inc.covariance.as_ref().unwrap();
    for (x, y, i, j) in [("Yv", "Yv", 0, 0), ("Yv", "Nv", 0, 1), ("Nv", "Nv", 1, 1)] {
        assert!(close(entry(ci, x, y), ca[i][j] + cb[i][j]), "{x} {y}");
    }
    assert!(close(
        inc.derivatives["Nv"].se.unwrap(),
        (9e-8f64 + 2.5e-8).sqrt()
    ));
    // Written and read back: the cross block survives the file.
    let p = d.path().join("inc.json");
    inc.write(&p).unwrap();
    let inc = CoefficientFile::read(&p).unwrap();
    assert_eq!(inc.covariance.as_ref().unwrap().cross[0].with, "bare");
    let sum = merge(&[a.clone(), inc.clone()]).unwrap();
    let cs = sum.covariance.as_ref().unwrap();
    for (x, y, i, j) in [("Yv", "Yv", 0, 0), ("Yv", "Nv", 0, 1), ("Nv", "Nv", 1, 1)] {
        let want = cb[i][j];
        assert!(
            (entry(cs, x, y) - want).abs() < 1e-22,
            "{x} {y}: {} vs {want}",
            entry(cs, x, y)
        );
    }
    assert!((sum.derivatives["Yv"].nd - -0.012).abs() < 1e-15);
    assert!((sum.derivatives["Yv"].se.unwrap() - 1e-4).abs() < 1e-15);
    // Without the parent's cross block (another hull), the parts are independent.
    let other = set(d.path(), "other hull", [-0.01, -0.002], ca);
    let sum = merge(&[other, inc]).unwrap();
    let cs = sum.covariance.as_ref().unwrap();
    assert!(close(entry(cs, "Yv", "Yv"), 2.0 * ca[0][0] + cb[0][0]));
}

/// A reduction keeps the marginal: the kept terms' rows and columns, bit for bit.
#[test]
fn a_reduction_keeps_the_kept_terms_rows_and_columns() {
    let dir = tempfile::tempdir().unwrap();
    crate::common::pmm_ok([
        "identify",
        "fixtures/osv-both/campaign.json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let bare = CoefficientFile::read(&dir.path().join("bare.coefficients.json")).unwrap();
    let full = bare.covariance.clone().unwrap();
    let r = preset(std::slice::from_ref(&bare), Preset::BareHull).unwrap();
    let c = r.file.covariance.as_ref().unwrap();
    assert_eq!(c.names.len(), r.file.derivatives.len());
    assert!(c.names.len() < full.names.len());
    for a in &c.names {
        for b in &c.names {
            let (a, b) = (a.name(), b.name());
            assert_eq!(entry(c, &a, &b).to_bits(), entry(&full, &a, &b).to_bits());
        }
    }
    let azimuth =
        CoefficientFile::read(&root().join("fixtures/osv-sim/azimuth.coefficients.json")).unwrap();
    let r = preset(&[bare, azimuth], Preset::Integrated).unwrap();
    let c = r.file.covariance.as_ref().unwrap();
    assert!(
        !c.names.iter().any(|n| n.name() == "X0"),
        "the balanced X0 is not estimated"
    );
}

/// Identification writes the covariance: symmetric, its diagonal the squared se, read
/// back bit for bit.
#[test]
fn identification_writes_the_covariance_and_it_reads_back_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    crate::common::pmm_ok([
        "identify",
        "fixtures/osv-speeds/campaign.json",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let p = dir.path().join("bare.coefficients.json");
    let f = CoefficientFile::read(&p).unwrap();
    let c = f.covariance.as_ref().unwrap();
    assert_eq!(c.names.len(), f.derivatives.len());
    for (i, n) in c.names.iter().enumerate() {
        let se = f.derivatives.get(n).unwrap().se.unwrap();
        assert!(
            (c.matrix[i][i].sqrt() - se).abs() <= 1e-12 * se.max(1e-300),
            "{n}"
        );
        for j in 0..i {
            assert_eq!(c.matrix[i][j].to_bits(), c.matrix[j][i].to_bits());
        }
    }
    let again = dir.path().join("again.json");
    f.write(&again).unwrap();
    let g = CoefficientFile::read(&again).unwrap();
    let bits =
        |c: &Covariance| -> Vec<u64> { c.matrix.iter().flatten().map(|x| x.to_bits()).collect() };
    assert_eq!(bits(c), bits(g.covariance.as_ref().unwrap()));
    assert_eq!(std::fs::read(&p).unwrap(), std::fs::read(&again).unwrap());
}

/// A covariance that does not fit its set is refused on read, with what is wrong.
#[test]
fn inconsistent_covariances_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let base = serde_json::json!({
        "format": "pmm-coefficients/1",
        "name": "x",
        "ship": {"lpp": 10.0, "rho": 1000.0},
        "reference_speed": 2.0,
        "derivatives": {"Yv": {"nd": -0.01, "se": 2e-4}, "Nv": {"nd": -0.002}},
    });
    for (cov, says) in [
        (
            serde_json::json!({"names": ["Yv"], "matrix": [[1e-8]]}),
            "not the square root",
        ),
        (
            serde_json::json!({"names": ["Yv", "Nv"], "matrix": [[4e-8, 1e-9], [2e-9, 1e-8]]}),
            "not symmetric",
        ),
        (
            serde_json::json!({"names": ["Yr"], "matrix": [[4e-8]]}),
            "`Yr` is not one of",
        ),
        (
            serde_json::json!({"names": ["Yv", "Yv"], "matrix": [[4e-8, 0], [0, 4e-8]]}),
            "listed twice",
        ),
        (
            serde_json::json!({"names": ["Yv"], "matrix": [[4e-8, 0]]}),
            "must be 1 × 1",
        ),
    ] {
        let mut f = base.clone();
        f["covariance"] = cov;
        let p = d.path().join("c.json");
        std::fs::write(&p, f.to_string()).unwrap();
        let e = CoefficientFile::read(&p).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
        assert!(e.contains("c.json"), "{e}");
    }
}

/// Mass, inertia, x_G, beam and draft come from whichever file gives them, and files that
/// give one must agree: two masses are an error naming both files and the fix, not the
/// first file's mass taken in silence.
#[test]
fn the_files_of_a_sum_agree_on_the_ship() {
    let dir = tempfile::tempdir().unwrap();
    let hull =
        CoefficientFile::read(&root().join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
    let mut bare = hull.clone();
    bare.name = "bare".into();
    bare.ship.mass = None;
    bare.ship.izz = None;
    bare.ship.xg = None;
    bare.ship.beam = None;
    bare.ship.draft = None;
    bare.derivatives.clear();
    let m = merge(&[bare.clone(), hull.clone()]).unwrap();
    assert_eq!(m.ship, hull.ship, "taken from the file that gives them");

    let mut heavy = hull.clone();
    heavy.name = "heavy".into();
    heavy.ship.mass = Some(hull.ship.mass.unwrap() * 1.1);
    heavy.derivatives.clear();
    let e = merge(&[hull.clone(), heavy.clone()])
        .unwrap_err()
        .to_string();
    let e = pmm::front::options::render(&e, pmm::front::options::Front::Flags);
    for part in [
        &format!("`{}`", hull.name),
        "`heavy`",
        "gives mass 4.798e6 kg",
        "gives 5.278e6 kg",
        "fix:",
        "--mass",
    ] {
        assert!(e.contains(part), "{part}: {e}");
    }
    let mut beamy = heavy.clone();
    beamy.ship.mass = hull.ship.mass;
    beamy.ship.beam = Some(18.0);
    let e = merge(&[hull.clone(), beamy]).unwrap_err().to_string();
    assert!(
        e.contains("gives beam 17.6 m") && e.contains("gives 18 m"),
        "{e}"
    );
    // Same to 1e-9: not a conflict.
    let mut close = heavy;
    close.ship.mass = Some(hull.ship.mass.unwrap() * (1.0 + 1e-12));
    assert!(merge(&[hull.clone(), close]).is_ok());

    // From the command line: exit 2 with the message; --mass sets it on every file.
    let p = dir.path().join("heavy.json");
    let mut h = hull;
    h.name = "heavy".into();
    h.ship.mass = Some(5.0e6);
    h.derivatives.clear();
    std::fs::write(&p, serde_json::to_string_pretty(&h).unwrap()).unwrap();
    let args = [
        "simulate",
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/azimuth.coefficients.json",
    ];
    let a = pmm()
        .args(args)
        .arg(&p)
        .args(["--duration", "5"])
        .current_dir(root())
        .assert()
        .code(2);
    assert!(stderr(&a).contains("gives 5e6 kg"), "{}", stderr(&a));
    pmm()
        .args(args)
        .arg(&p)
        .args(["--duration", "5", "--mass", "5000000"])
        .current_dir(root())
        .assert()
        .success();
}
