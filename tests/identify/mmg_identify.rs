//! The MMG identification from the HMRI component captive tests, step by step by hand
//! on the table's rows (read here with its own parser), and the table's port and
//! starboard convention tested against the published model of the same hull.

use crate::common::{pmm, root};

use serde_json::Value;
use std::collections::BTreeMap;

const L: f64 = 6.8927;
const D: f64 = 0.2124;
const U0: f64 = 1.1702;

/// The HMRI rows (one per run id): β, δ (deg, the table's signs), U, n, X′, Y′, N′, RX′,
/// RY′, TX′.
fn rows() -> Vec<[f64; 10]> {
    let text =
        std::fs::read_to_string(root().join("../shared/reference/kvlcc2/hmri-static-captive.csv"))
            .unwrap();
    let mut seen = BTreeMap::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').map(str::trim).collect();
        let v: Vec<f64> = c[1..12].iter().map(|x| x.parse().unwrap()).collect();
        seen.insert(
            c[0].to_string(),
            [v[0], v[1], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]],
        );
    }
    seen.into_values().collect()
}

fn open_water() -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(
        root().join("../shared/reference/kvlcc2/hmri-propeller-open-water.csv"),
    )
    .unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            (c[0], c[1])
        })
        .collect()
}

/// 1 − w_P of a row by the thrust identity.
fn one_minus_w(row: &[f64; 10]) -> f64 {
    let [beta, _, u, n, _, _, _, _, _, tx] = *row;
    let kt = tx * 0.5 * u * u * L * L / (n * n * D.powi(4));
    let ow = open_water();
    let j = ow
        .windows(2)
        .find_map(|w| {
            let ((j0, k0), (j1, k1)) = (w[0], w[1]);
            ((k0 - kt) * (k1 - kt) <= 0.0).then(|| j0 + (kt - k0) * (j1 - j0) / (k1 - k0))
        })
        .unwrap();
    j * n * D / (u * beta.to_radians().cos())
}

/// Least squares through the normal equations, by hand, for 1 or 2 or 3 columns.
#[allow(clippy::needless_range_loop)]
fn lsq(a: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let p = a[0].len();
    let mut m = vec![vec![0.0; p + 1]; p];
    for (row, yi) in a.iter().zip(y) {
        for i in 0..p {
            for j in 0..p {
                m[i][j] += row[i] * row[j];
            }
            m[i][p] += row[i] * yi;
        }
    }
    // Gauss–Jordan.
    for i in 0..p {
        let piv = m[i][i];
        for j in 0..=p {
            m[i][j] /= piv;
        }
        for k in 0..p {
            if k != i {
                let f = m[k][i];
                for j in 0..=p {
                    m[k][j] -= f * m[i][j];
                }
            }
        }
    }
    (0..p).map(|i| m[i][p]).collect()
}

fn identified(manifest: &std::path::Path) -> Value {
    let out = tempfile::tempdir().unwrap();
    pmm()
        .args(["identify", manifest.to_str().unwrap(), "--out"])
        .arg(out.path())
        .assert()
        .success();
    let text = std::fs::read_to_string(out.path().join("appended.mmg.coefficients.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn val(v: &Value) -> f64 {
    v["value"].as_f64().unwrap()
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1e-12),
        "{what}: pmm {got} vs by hand {want}"
    );
}

#[test]
fn each_step_matches_a_hand_computation_on_the_hmri_rows() {
    let m = identified(&root().join("fixtures/kvlcc2/campaign.json"));
    let b = &m["mmg"];
    let rows = rows();
    // Step 1: w_P0, the mean over the straight runs at U0.
    let straight: Vec<&[f64; 10]> = rows.iter().filter(|r| r[0] == 0.0 && r[2] == U0).collect();
    let mean = straight.iter().map(|r| one_minus_w(r)).sum::<f64>() / straight.len() as f64;
    close(
        val(&b["propeller"]["wake_fraction_straight"]),
        1.0 - mean,
        1e-9,
        "w_P0",
    );
    // Step 2: t_P, the slope of X′ on TX′ over the straight runs (β = δ = 0) at every speed.
    let base: Vec<&[f64; 10]> = rows.iter().filter(|r| r[0] == 0.0 && r[1] == 0.0).collect();
    assert_eq!(base.len(), 6);
    let a: Vec<Vec<f64>> = base.iter().map(|r| vec![1.0, r[9]]).collect();
    let y: Vec<f64> = base.iter().map(|r| r[4]).collect();
    let x = lsq(&a, &y);
    close(
        val(&b["propeller"]["thrust_deduction"]),
        1.0 - x[1],
        1e-9,
        "t_P",
    );
    // The rudder's normal force of a row (MMG δ = −δ_pmm = −δ_table under the README's
    // reading): F_N = −(RX sin δ + RY cos δ).
    let fn_of = |r: &[f64; 10]| {
        let dm = -r[1].to_radians();
        -(r[7] * dm.sin() + r[8] * dm.cos())
    };
    // Step 5: a_H, the slope of Y′ on −F′N cos δ over the straight rudder runs.
    let rudder: Vec<&[f64; 10]> = rows.iter().filter(|r| r[0] == 0.0).collect();
    let a: Vec<Vec<f64>> = rudder
        .iter()
        .map(|r| vec![-fn_of(r) * (-r[1].to_radians()).cos()])
        .collect();
    let y: Vec<f64> = rudder.iter().map(|r| r[5]).collect();
    close(val(&b["rudder"]["aH"]), lsq(&a, &y)[0] - 1.0, 1e-9, "a_H");
    // Step 6: Y′v and Y′vvv of the hull, from every run at U0 with the rudder's part
    // −(1 + a_H) F_N cos δ removed, in the MMG prime system (× L/d), v′ = −sin β.
    let ah = val(&b["rudder"]["aH"]);
    let at_u0: Vec<&[f64; 10]> = rows.iter().filter(|r| r[2] == U0).collect();
    let a: Vec<Vec<f64>> = at_u0
        .iter()
        .map(|r| {
            let v = -r[0].to_radians().sin();
            vec![v, v.powi(3)]
        })
        .collect();
    let y: Vec<f64> = at_u0
        .iter()
        .map(|r| (r[5] + (1.0 + ah) * fn_of(r) * (-r[1].to_radians()).cos()) * L / 0.448)
        .collect();
    let x = lsq(&a, &y);
    close(val(&b["hull"]["Yv"]), x[0], 1e-8, "Y'v");
    close(val(&b["hull"]["Yvvv"]), x[1], 1e-7, "Y'vvv");
    // Steps 1, 3, 4 are nonlinear least squares: check that pmm's values are a minimum
    // of the sum of squares written here by hand (every parameter nudged by a tenth of
    // its se makes it no smaller).
    let r_ = &b["rudder"];
    let (fa, area) = (2.747, 0.0523 / (L * L));
    let eta = D / 0.3397;
    let ur = |r: &[f64; 10], eps: f64, kappa: f64| {
        let kt = r[9] * 0.5 * r[2] * r[2] * L * L / (r[3] * r[3] * D.powi(4));
        let ow = one_minus_w(r);
        let j = ow * r[2] * r[0].to_radians().cos() / (r[3] * D);
        let s = (1.0 + 8.0 * kt / (std::f64::consts::PI * j * j)).sqrt() - 1.0;
        eps * ow * r[0].to_radians().cos() * (eta * (1.0 + kappa * s).powi(2) + 1.0 - eta).sqrt()
    };
    let sse = |eps: f64, kappa: f64, d0: f64| -> f64 {
        rudder
            .iter()
            .map(|r| {
                let u = ur(r, eps, kappa);
                (fn_of(r) - area * fa * u * u * (-r[1].to_radians() - d0).sin()).powi(2)
            })
            .sum()
    };
    let (eps, kappa, d0) = (
        val(&r_["epsilon"]),
        val(&r_["kappa"]),
        val(&r_["neutral_deg"]).to_radians(),
    );
    let best = sse(eps, kappa, d0);
    for (de, dk, dd) in [
        (1e-3, 0.0, 0.0),
        (-1e-3, 0.0, 0.0),
        (0.0, 1e-3, 0.0),
        (0.0, -1e-3, 0.0),
        (0.0, 0.0, 1e-4),
        (0.0, 0.0, -1e-4),
    ] {
        assert!(sse(eps + de, kappa + dk, d0 + dd) >= best * (1.0 - 1e-9));
    }
    // Step 4: γ_R+ from the runs in drift to β > 0 at U0.
    let drift: Vec<&[f64; 10]> = rows.iter().filter(|r| r[0] > 0.0 && r[2] == U0).collect();
    let sse_g = |g: f64| -> f64 {
        drift
            .iter()
            .map(|r| {
                let u = ur(r, eps, kappa);
                let vr = g * r[0].to_radians();
                (fn_of(r)
                    - area * fa * (u * u + vr * vr) * (-r[1].to_radians() - d0 - vr.atan2(u)).sin())
                .powi(2)
            })
            .sum()
    };
    let g = val(&r_["gammaR_plus"]);
    assert!(sse_g(g + 1e-3) >= sse_g(g) && sse_g(g - 1e-3) >= sse_g(g));
    // Every identified parameter carries its standard error and its runs; every borrowed
    // one names its source.
    for group in ["hull", "propeller", "rudder", "added_mass"] {
        for (name, p) in b[group].as_object().unwrap() {
            if let Some(method) = p.get("method").and_then(Value::as_str) {
                let from = p["from"].as_str().unwrap();
                match method {
                    "static" => assert!(p["se"].as_f64().unwrap() > 0.0, "{name}"),
                    "published" => assert!(from.contains("Yasukawa"), "{name}: {from}"),
                    _ => {}
                }
            }
        }
    }
}

/// The table's y axis: under the README's reading (v = −U sin β, δ > 0 to port, Y and N
/// as given) the two asymmetries a single right-handed propeller gives the hull in drift,
/// the wake's C2 and the flow straightening γ_R, come out as the published model of the
/// same hull and propeller has them (larger for β > 0), within 2 se; read mirrored
/// (β, δ, Y, N, RY negated) they come out swapped. The symmetric terms are the same.
#[test]
fn the_readme_reading_of_the_hmri_table_agrees_with_the_published_asymmetries() {
    let a = identified(&root().join("fixtures/kvlcc2/campaign.json"));
    let dir = tempfile::tempdir().unwrap();
    let mut c: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/kvlcc2/campaign.json")).unwrap(),
    )
    .unwrap();
    c["static_table"]["signs"] =
        serde_json::json!({"beta": -1, "delta": -1, "X": 1, "Y": -1, "N": -1});
    c["static_table"]["file"] = serde_json::json!(root()
        .join("../shared/reference/kvlcc2/hmri-static-captive.csv")
        .to_str()
        .unwrap());
    c["static_table"]["mmg"]["propeller"]["open_water"]["file"] = serde_json::json!(root()
        .join("../shared/reference/kvlcc2/hmri-propeller-open-water.csv")
        .to_str()
        .unwrap());
    c["static_table"]["mmg"]["borrow"] = serde_json::json!(root()
        .join("fixtures/kvlcc2/mmg-published.coefficients.json")
        .to_str()
        .unwrap());
    let path = dir.path().join("mirrored.json");
    std::fs::write(&path, serde_json::to_string(&c).unwrap()).unwrap();
    let b = identified(&path);
    let published: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/kvlcc2/mmg-published.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    let p = &published["mmg"];
    let within = |m: &Value, group: &str, name: &str, want: f64| {
        let e = &m["mmg"][group][name];
        (val(e) - want).abs() <= 2.0 * e["se"].as_f64().unwrap()
    };
    for (group, plus, minus) in [
        ("propeller", "c2_plus", "c2_minus"),
        ("rudder", "gammaR_plus", "gammaR_minus"),
    ] {
        let (wp, wm) = (val(&p[group][plus]), val(&p[group][minus]));
        assert!(wp > wm);
        assert!(
            within(&a, group, plus, wp) && within(&a, group, minus, wm),
            "{group}: README reading"
        );
        assert!(val(&a["mmg"][group][plus]) > val(&a["mmg"][group][minus]));
        assert!(
            val(&b["mmg"][group][plus]) < val(&b["mmg"][group][minus]),
            "{group}: mirrored"
        );
        assert!(!within(&b, group, plus, wp) || !within(&b, group, minus, wm));
    }
    for name in ["Yv", "Nv", "R0"] {
        close(
            val(&b["mmg"]["hull"][name]),
            val(&a["mmg"]["hull"][name]),
            1e-9,
            name,
        );
    }
    // The neutral angle flips with the reading: under the README's, the HMRI model's
    // rudder needs 2.9° to port for zero force straight ahead (MMG sign: negative).
    let n = val(&a["mmg"]["rudder"]["neutral_deg"]);
    assert!((-3.5..-2.3).contains(&n), "{n}");
    close(
        val(&b["mmg"]["rudder"]["neutral_deg"]),
        -n,
        1e-9,
        "mirrored δ0",
    );
}
