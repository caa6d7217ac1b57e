//! Azimuth thruster models against the thesis's tables: Tab. 6.8/6.9 (frames),
//! Tab. 6.10 (propulsion points), Tab. 6.12 (Eq. 6.18 terms, without and with the
//! tunnel propeller), Tab. 4.5 (azimuth-speed corrector) and Tab. 4.6 (Glauert).

use crate::common::{pmm, root, stderr, stdout};

use pmm::devices::thruster::*;

fn csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(root().join("../shared/reference").join(name)).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap()
}

/// Tab. 6.8/6.9 as table points: the port-turn table for δ ≤ 0, starboard for δ ≥ 0.
fn table() -> Vec<(String, TablePoint, [f64; 3])> {
    let (h, rows) = csv("osv-azimuth-thruster.csv");
    rows.iter()
        .map(|r| {
            let g = |n: &str| num(&r[col(&h, n)]);
            (
                r[col(&h, "turn")].clone(),
                TablePoint {
                    delta: g("delta_deg").to_radians(),
                    j: g("J"),
                    kx: g("k_x"),
                    ky: g("k_y"),
                    kn: g("k_n"),
                },
                [g("kFx"), g("kFy"), g("kQz")],
            )
        })
        .collect()
}

#[test]
fn ship_fixed_columns_of_tab_6_8_and_6_9() {
    let mut worst = [0.0f64; 3];
    for (_, p, [kfx, kfy, kqz]) in table() {
        let (kx, ky) = ship_fixed(kfx, kfy, p.delta);
        let kn = yaw_coefficient(kx, ky, kqz, -14.34, 0.0);
        worst[0] = worst[0].max((kx - p.kx).abs());
        worst[1] = worst[1].max((ky - p.ky).abs());
        worst[2] = worst[2].max((kn - p.kn).abs());
    }
    println!(
        "largest |difference|: k_x {:.4}, k_y {:.4}, k_n {:.4}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] <= 0.0015 && worst[1] <= 0.0015, "{worst:?}");
    // k_n = −14.34 k_y + kQ_z: the lever is rounded to 4 digits, and the residual grows
    // with j (a small lateral offset of the unit?); stated bound 0.03.
    assert!(worst[2] <= 0.03, "{worst:?}");
}

fn curves() -> Vec<AzimuthCurve> {
    let t = table();
    let mut out = Vec::new();
    for (turn, deg) in [
        ("port", -30.0),
        ("port", -15.0),
        ("port", 0.0),
        ("starboard", 15.0),
        ("starboard", 30.0),
    ] {
        let pts: Vec<TablePoint> = t
            .iter()
            .filter(|(tn, p, _)| tn == turn && (p.delta.to_degrees() - deg).abs() < 1e-9)
            .map(|(_, p, _)| *p)
            .collect();
        out.push(AzimuthCurve::fit(&pts).unwrap());
    }
    out
}

const D: f64 = 2.4;
const U0: f64 = 2.0;
const RHO: f64 = 1025.0;
const LPP: f64 = 74.4;

/// Tab. 6.11: static resistance without (A) and dynamic with (D) the tunnel propeller.
const RT_BARE: f64 = 11.528e3;
const RT_TUNNEL: f64 = 25.448e3;

fn propulsion(rt: f64) -> Propulsion {
    Propulsion {
        resistance: rt,
        speed: U0,
        rho: RHO,
        diameter: D,
        share: 0.5,
    }
}

#[test]
fn propulsion_points_of_tab_6_10() {
    let (h, rows) = csv("osv-propulsion-points.csv");
    let tab: Vec<[f64; 4]> = rows
        .iter()
        .map(|r| ["delta_deg", "k_x", "J", "n_hz"].map(|n| num(&r[col(&h, n)])))
        .collect();
    // t and w are not published: the δ = 0 row fixes them (with R_t = A of Tab. 6.11).
    let zero = tab.iter().find(|r| r[0] == 0.0).unwrap();
    let prop = propulsion(RT_BARE);
    let (t, w) = prop.calibrate(zero[1], zero[2], zero[3]);
    println!("calibrated: t = {t:.4}, w = {w:.4}");
    assert!((0.05..0.2).contains(&t) && (0.05..0.2).contains(&w));
    let demand = prop.demand(t, w);
    let mut worst = [0.0f64; 3];
    for c in curves() {
        let p = operating_point(&c, &demand).unwrap();
        let r = tab
            .iter()
            .find(|r| (r[0] - c.delta.to_degrees()).abs() < 1e-9)
            .unwrap();
        println!(
            "δ {:>4}: k_x {:.3} ({:.2})  j {:.3} ({:.2})  n {:.3} ({:.2})",
            r[0], p.kx, r[1], p.j, r[2], p.n, r[3]
        );
        worst[0] = worst[0].max((p.kx - r[1]).abs());
        worst[1] = worst[1].max((p.j - r[2]).abs());
        worst[2] = worst[2].max((p.n - r[3]).abs());
    }
    println!(
        "largest |difference|: k_x {:.4}, j {:.4}, n {:.4}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst[0] <= 0.01 && worst[1] <= 0.015 && worst[2] <= 0.02,
        "{worst:?}"
    );
}

#[test]
fn eq_6_18_terms_of_tab_6_12() {
    let (h, rows) = csv("osv-port-thruster-derivatives.csv");
    let get =
        |name: &str, c: &str| num(&rows.iter().find(|r| r[0] == name).unwrap()[col(&h, c)]) * 1e-5;
    let (t, w) = propulsion(RT_BARE).calibrate(0.23, 0.81, 0.91);
    // docs/devices.md's two pmm rows (× 1e5, as the page shows them).
    let shown = [
        ["57.08", "334.30", "293.43", "-156.25", "-134.96"],
        ["126.00", "457.55", "297.00", "-213.48", "-136.09"],
    ];
    for ((rt, column), shown) in [
        (RT_BARE, "without_tunnel_propeller"),
        (RT_TUNNEL, "with_tunnel_propeller"),
    ]
    .into_iter()
    .zip(shown)
    {
        let demand = propulsion(rt).demand(t, w);
        let pts: Vec<OperatingPoint> = curves()
            .iter()
            .map(|c| operating_point(c, &demand).unwrap())
            .collect();
        let a = azimuth_terms(&pts, D, U0, LPP).unwrap();
        let pairs = [
            ("X0P", a.x0),
            ("Ydelta", a.yd),
            ("Ydeltadeltadelta", a.yddd),
            ("Ndelta", a.nd),
            ("Ndeltadeltadelta", a.nddd),
        ];
        for ((name, mine), shown) in pairs.into_iter().zip(shown) {
            assert_eq!(format!("{:.2}", mine * 1e5), shown, "{column} {name}");
            let theirs = get(name, column);
            let rel = (mine - theirs) / theirs;
            println!(
                "{column:<25} {name:<17} {:>9.2} vs {:>9.2} (×1e-5)  {:+.1} %",
                mine * 1e5,
                theirs * 1e5,
                100.0 * rel
            );
            assert!(rel.abs() < 0.08, "{column} {name}: {mine} vs {theirs}");
        }
        println!(
            "  Y0' {:.2e}, N0' {:.2e}, fit RMS Y' {:.2e}, N' {:.2e}",
            a.y0, a.n0, a.y_rms, a.n_rms
        );
    }
}

#[test]
fn azimuth_speed_corrector_of_tab_4_5() {
    let (h, rows) = csv("azimuth-kFy-30deg.csv");
    let mut worst = 0.0f64;
    for r in &rows {
        let j = num(&r[0]);
        for (c, f) in [
            ("f2rpm", 2.0 / 60.0),
            ("f3rpm", 3.0 / 60.0),
            ("f6rpm", 6.0 / 60.0),
        ] {
            let Ok(base) = r[col(&h, "f0_rps")].parse::<f64>() else {
                continue;
            };
            let dynamic = num(&r[col(&h, c)]);
            let corr = dynamic - base;
            let model = azimuth_speed_correction(f);
            println!("j {j}: {c}: table {corr:.4}, 2.5 f = {model:.4}");
            worst = worst.max((corr - model).abs());
        }
    }
    println!("largest |difference| {worst:.4}");
    assert!(worst <= 0.0065, "{worst}");
    // docs/devices.md: the largest difference, at j = 0.6 and 6 rpm (0.2559 against
    // 2.5 f = 0.25), and Eq. 4.3's static part at δ = 30°, j = 0.6 (0.378 in the table).
    assert_eq!(format!("{worst:.4}"), "0.0059");
    let j06 = rows.iter().find(|r| num(&r[0]) == 0.6).unwrap();
    let corr = num(&j06[col(&h, "f6rpm")]) - num(&j06[col(&h, "f0_rps")]);
    assert_eq!(format!("{corr:.4}"), "0.2559");
    assert_eq!(
        format!("{:.3}", kfy_regression(30f64.to_radians(), 0.6, 0.0)),
        "0.422"
    );
}

#[test]
fn glauert_induced_velocity_of_tab_4_6() {
    // Tab. 4.6 (D = 4.2 m, nD = 8.82 m/s): kF_x(120°), v∞, v_ix, j_i.
    let rows = [
        (0.0, 0.727, 0.0, 5.999, 0.68),
        (0.1, 0.859, 0.882, 6.491, 0.74),
        (0.6, 1.370, 5.292, 7.435, 0.84),
        (1.0, 1.595, 8.820, 7.011, 0.79),
    ];
    // docs/devices.md's j_i, as it shows them.
    let shown = ["0.680", "0.736", "0.843", "0.795"];
    for ((j, kfx, vinf, vix, ji), shown) in rows.into_iter().zip(shown) {
        let mine = induced_advance(kfx, j);
        assert_eq!(format!("{mine:.3}"), shown);
        let nd = 8.82;
        println!(
            "j {j}: j_i {mine:.4} ({ji}), v_ix {:.3} ({vix}), v∞ {:.3} ({vinf}), Eq. 4.8 {:.3}",
            mine * nd,
            j * nd,
            induced_advance_fit(j)
        );
        assert!((mine - ji).abs() <= 0.005, "j {j}: {mine}");
        assert!((mine * nd - vix).abs() <= 0.02, "j {j}: v_ix {}", mine * nd);
        // Eq. 4.8 is a fit of these j_i.
        assert!((induced_advance_fit(j) - ji).abs() <= 0.02);
    }
}

const DATA: &str = "../shared/reference/osv-azimuth-thruster.csv";

#[test]
fn cli_points_write_the_thruster_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = pmm()
        .current_dir(root())
        .args([
            "thruster",
            "points",
            "--data",
            DATA,
            "--resistance",
            "11528",
            "--calibrate",
            "0.23,0.81,0.91",
            "--ship",
            "fixtures/osv-sim/hull.coefficients.json",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    let s = stdout(&out);
    // By hand, from Tab. 6.10's δ = 0 propulsion point (k_x 0.23 at J 0.81, n 0.91 Hz)
    // with D 2.4 m, U0 2 m/s, ρ 1025, one of two thrusters pushing R_t 11528 N:
    //   v_a = n J D = 0.91 · 0.81 · 2.4 = 1.769 04 m/s, w = 1 − v_a/U0 = 0.115 48;
    //   C = k_x/J² = 0.23/0.6561 = 0.350 56,
    //   t = 1 − ½R_t/(ρ v_a² D² C) = 1 − 5764/(1025 · 3.129 50 · 5.76 · 0.350 56)
    //     = 1 − 5764/6477.1 = 0.110 09.
    assert!(s.contains("t = 0.1101, wake fraction w = 0.1155"), "{s}");
    let pts = std::fs::read_to_string(dir.path().join("propulsion-points.csv")).unwrap();
    assert_eq!(pts.lines().count(), 6);
    let f = pmm::coefficients::CoefficientFile::read(&dir.path().join("azimuth.coefficients.json"))
        .unwrap();
    // Two thrusters: twice Tab. 6.12's port thruster (without the tunnel propeller).
    for (name, tab) in [
        ("Yd", 338.57),
        ("Yddd", 300.93),
        ("Nd", -158.29),
        ("Nddd", -138.14),
        ("X0", 56.91),
    ] {
        let v = f.derivatives[name].nd / 2.0 * 1e5;
        assert!(((v - tab) / tab).abs() < 0.03, "{name}: {v} vs {tab}");
    }
    assert_eq!(f.ship.mass, Some(4798242.571395537));
}

#[test]
fn cli_train_predict_round_trip_and_thread_independence() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    for (dir, threads) in [(&a, "1"), (&b, "2")] {
        pmm()
            .current_dir(root())
            .args([
                "thruster",
                "train",
                "--data",
                DATA,
                "--inputs",
                "delta_deg,J",
                "--output",
                "kFy",
                "--layers",
                "12",
                "--test-rows",
                "J=0.6",
                "--ensemble",
                "2x3",
                "--seed",
                "1",
                "--threads",
                threads,
                "--out",
            ])
            .arg(dir.path())
            .assert()
            .success();
    }
    let na = std::fs::read_to_string(a.path().join("network.json")).unwrap();
    let nb = std::fs::read_to_string(b.path().join("network.json")).unwrap();
    assert_eq!(
        na, nb,
        "the chosen network does not depend on the thread count"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.path().join("metrics.json")).unwrap())
            .unwrap();
    for k in [
        "mse_train",
        "mse_validation",
        "mse_test",
        "gamma",
        "alpha",
        "beta",
    ] {
        assert!(m[k].as_f64().is_some_and(f64::is_finite), "{k}: {}", m[k]);
    }
    // Held-out rows: the five J = 0.6 rows (δ = −30 … 30°), lines 5, 11, 17, 23, 29.
    assert_eq!(m["lines"]["test"].as_array().unwrap().len(), 5);
    // Stated bound: the held-out J = 0.6 rows are predicted to an MSE below 2e-4 (kF_y
    // spans ±0.7; measured 4.4e-5, an RMS of 0.007).
    assert!(m["mse_test"].as_f64().unwrap() < 2e-4, "{}", m["mse_test"]);
    assert!(a.path().join("network.png").exists() && a.path().join("network.svg").exists());
    // predict gives the training run's predictions.
    let pred = a.path().join("p.csv");
    pmm()
        .current_dir(root())
        .args(["thruster", "predict"])
        .arg(a.path().join("network.json"))
        .args(["--data", DATA, "--out"])
        .arg(&pred)
        .assert()
        .success();
    let p: Vec<f64> = std::fs::read_to_string(&pred)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    let q: Vec<f64> = std::fs::read_to_string(a.path().join("predictions.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(p, q);
}

fn fails(args: &[&str], needle: &str) {
    let out = pmm().current_dir(root()).args(args).assert().code(2);
    let err = stderr(&out);
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn cli_thruster_bad_input() {
    let t = [
        "thruster",
        "train",
        "--data",
        DATA,
        "--seed",
        "1",
        "--out",
        "/tmp/pmm-never",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        t.iter().copied().chain(extra.iter().copied()).collect()
    };
    for (extra, needle) in [
        (
            &["--inputs", "delta_deg,speed", "--output", "kFy"][..],
            "column `speed`: no such column",
        ),
        (
            &["--inputs", "J", "--output", "kFy", "--test-rows", "J=7"],
            "matches no row",
        ),
        (
            &["--inputs", "J", "--output", "kFy", "--test-rows", "J"],
            "COLUMN=VALUE",
        ),
        (
            &["--inputs", "J", "--output", "kFy", "--layers", "12,zero"],
            "--layers",
        ),
        (
            &["--inputs", "J", "--output", "kFy", "--ensemble", "10"],
            "GROUPSxSIZE",
        ),
        (
            &["--inputs", "J", "--output", "kFy", "--validation", "1.5"],
            "--validation",
        ),
    ] {
        fails(&with(extra), needle);
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "J,kFy\n0.1,0.2\n0.3,abc\n").unwrap();
    let b = bad.to_str().unwrap();
    fails(
        &[
            "thruster",
            "train",
            "--data",
            b,
            "--inputs",
            "J",
            "--output",
            "kFy",
            "--seed",
            "1",
            "--out",
            "/tmp/pmm-never",
        ],
        ":3, column `kFy`, value `abc`",
    );
    let net = dir.path().join("net.json");
    std::fs::write(&net, "{\"format\": \"x\"}").unwrap();
    fails(
        &["thruster", "predict", net.to_str().unwrap(), "--data", DATA],
        "not a network file",
    );
    let points = [
        "thruster",
        "points",
        "--data",
        DATA,
        "--resistance",
        "11528",
    ];
    for (extra, needle) in [
        (&[][..], "--calibrate"),
        (&["--calibrate", "0.23,0.81"], "K_X,J,N"),
    ] {
        let args: Vec<&str> = points.iter().chain(extra).copied().collect();
        fails(&args, needle);
    }
    assert!(!std::path::Path::new("/tmp/pmm-never").exists());
}
