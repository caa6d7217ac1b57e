//! Static captive tests: the HMRI KVLCC2 table read as it is, and its regression against
//! an independent least-squares solve written here (hand-built normal equations).

use crate::common::{pmm, root, stderr};

use pmm::identify::{identify_campaign, IdentifyOptions};
use pmm::ingest::read_campaign;

const TABLE: &str = "../shared/reference/kvlcc2/hmri-static-captive.csv";

/// (β, δ, U, X′, Y′, N′) of every distinct run of the HMRI table, read with `str`.
fn hmri_runs() -> Vec<[f64; 6]> {
    let text = std::fs::read_to_string(root().join(TABLE)).unwrap();
    let mut seen = Vec::new();
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').map(str::trim).collect();
        if seen.contains(&c[0].to_string()) {
            continue;
        }
        seen.push(c[0].to_string());
        let f = |i: usize| c[i].parse::<f64>().unwrap();
        out.push([f(1), f(2), f(4), f(6), f(7), f(8)]);
    }
    out
}

/// Solves A x = b by Gauss–Jordan elimination with partial pivoting; returns x and A⁻¹.
fn gauss_jordan(a: Vec<Vec<f64>>, b: Vec<f64>) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = b.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .zip(&b)
        .enumerate()
        .map(|(i, (row, bi))| {
            let mut r = row.clone();
            r.push(*bi);
            r.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            r
        })
        .collect();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap();
        m.swap(col, p);
        let d = m[col][col];
        for x in m[col].iter_mut() {
            *x /= d;
        }
        for i in 0..n {
            if i != col {
                let f = m[i][col];
                let pivot = m[col].clone();
                for (x, y) in m[i].iter_mut().zip(pivot) {
                    *x -= f * y;
                }
            }
        }
    }
    (
        m.iter().map(|r| r[n]).collect(),
        m.iter().map(|r| r[n + 1..].to_vec()).collect(),
    )
}

/// pmm's static regression of the HMRI file equals least squares by the normal
/// equations, for the default Y and N terms (0, v, vvv, d, ddd, vvd, vdd, u, ud), to
/// 1e-8 relative, and so do the standard errors.
#[test]
fn the_static_regression_is_least_squares_on_the_hmri_table() {
    let c = read_campaign(&root().join("fixtures/kvlcc2/campaign.json")).unwrap();
    assert_eq!(c.static_runs.len(), 63, "81 rows, 63 distinct runs");
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap();
    let fit = &r.statics[0];
    let u0 = c.reference_speed;
    let runs = hmri_runs();
    assert_eq!(runs.len(), 63);
    for (force, col, names) in [
        (
            'Y',
            4,
            [
                "Y0", "Yv", "Yvvv", "Yd", "Yddd", "Yvvd", "Yvdd", "Yu", "Ydu",
            ],
        ),
        (
            'N',
            5,
            [
                "N0", "Nv", "Nvvv", "Nd", "Nddd", "Nvvd", "Nvdd", "Nu", "Ndu",
            ],
        ),
    ] {
        // Regressors in the fixed prime system of U0; forces from each run's U to U0.
        let rows: Vec<(Vec<f64>, f64)> = runs
            .iter()
            .map(|x| {
                let (b, d, u) = (x[0].to_radians(), x[1].to_radians(), x[2]);
                let v = -u * b.sin() / u0;
                let du = (u * b.cos() - u0) / u0;
                let reg = vec![
                    1.0,
                    v,
                    v * v * v,
                    d,
                    d * d * d,
                    v * v * d,
                    v * d * d,
                    du,
                    du * d,
                ];
                (reg, x[col] * (u / u0).powi(2))
            })
            .collect();
        let p = names.len();
        let mut ata = vec![vec![0.0; p]; p];
        let mut aty = vec![0.0; p];
        for (reg, y) in &rows {
            for i in 0..p {
                aty[i] += reg[i] * y;
                for j in 0..p {
                    ata[i][j] += reg[i] * reg[j];
                }
            }
        }
        let (x, inv) = gauss_jordan(ata, aty);
        let rss: f64 = rows
            .iter()
            .map(|(reg, y)| (y - reg.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>()).powi(2))
            .sum();
        let s2 = rss / (rows.len() - p) as f64;
        for (k, name) in names.iter().enumerate() {
            let d = fit
                .derivatives
                .iter()
                .find(|d| d.term.name() == *name)
                .unwrap_or_else(|| panic!("{force}: {name} missing"));
            assert!(
                (d.nd - x[k]).abs() <= 1e-8 * x[k].abs().max(1e-6),
                "{name}: {} vs {}",
                d.nd,
                x[k]
            );
            let se = (s2 * inv[k][k]).sqrt();
            assert!(
                (d.se - se).abs() <= 1e-6 * se,
                "{name} se: {} vs {se}",
                d.se
            );
            assert_eq!(d.method.name(), "static");
        }
    }
}

/// The command writes a coefficient file of method `static` with its covariance and
/// the envelope of the runs (δ up to ±25°, β up to ±30°).
#[test]
fn pmm_identify_writes_the_static_set() {
    let dir = tempfile::tempdir().unwrap();
    let a = pmm()
        .args([
            "identify",
            "fixtures/kvlcc2/campaign.json",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .current_dir(root())
        .assert()
        .success();
    let out = crate::common::stdout(&a);
    assert!(out.contains("static regression over 63 runs"), "{out}");
    assert!(stderr(&a).contains("18 runs are listed twice"));
    let f =
        pmm::coefficients::CoefficientFile::read(&dir.path().join("appended.coefficients.json"))
            .unwrap();
    assert_eq!(f.derivatives["Yv"].method.as_deref(), Some("static"));
    assert_eq!(
        f.covariance.as_ref().unwrap().names.len(),
        f.derivatives.len()
    );
    let v = f.validity.unwrap();
    assert!((v.d.unwrap()[1] - 25f64.to_radians()).abs() < 1e-12);
    assert!((v.v.unwrap()[1] - 30f64.to_radians().sin()).abs() < 1e-12);
}

/// A table with a missing column, a cell that is not a number, or terms the runs
/// cannot determine: an error naming the file, line and column or the terms, exit 2.
#[test]
fn bad_static_tables_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(TABLE)).unwrap();
    let manifest = |table: &str, extra: &str| {
        format!(
            r#"{{"name": "t", "ship": {{"lpp": 6.8927, "rho": 1000}}, "reference_speed": 1.1702,
              "static_table": {{"file": "{table}", "columns": {{"run": "Run No.", "beta": "beta(deg)",
              "delta": "delta(deg)", "r": "r", "speed": "Speed(m/s)", "X": "X'", "Y": "Y'", "N": "N'",
              "test": "test type"}}{extra}}}}}"#
        )
    };
    let case = |name: &str, table: String, extra: &str, says: &[&str]| {
        std::fs::write(dir.path().join(format!("{name}.csv")), table).unwrap();
        let m = dir.path().join(format!("{name}.json"));
        std::fs::write(&m, manifest(&format!("{name}.csv"), extra)).unwrap();
        let a = pmm()
            .args(["identify", m.to_str().unwrap()])
            .assert()
            .code(2);
        let e = stderr(&a);
        for s in says {
            assert!(e.contains(s), "{name}: {e}");
        }
    };
    case(
        "no-n",
        text.replace("N',RX'", "Nz,RX'"),
        "",
        &["no-n.csv", "N'", "no such column"],
    );
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[5] = lines[5].replacen("1.1702", "fast", 1);
    case(
        "cell",
        lines.join("\n"),
        "",
        &["cell.csv:6", "Speed(m/s)", "fast", "not a finite number"],
    );
    // Only rudder runs, but a drift-rudder term asked for.
    let rudder: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("Run") || l.ends_with("rudder angle") && !l.contains("drift"))
        .collect();
    case(
        "terms",
        rudder.join("\n"),
        r#", "terms": {"Y": ["Y0", "Yd", "Yvdd"]}"#,
        &["do not determine the Y terms Y0, Yd, Yvdd", "Yvdd"],
    );
}

/// `fixtures/kvlcc2/full-scale.coefficients.json` is what `scripts/make-kvlcc2.py`
/// writes with this build, byte for byte; the MMG conversion checked on one term by
/// hand (Yr = 0.083 in the L·d system, × d/L = 0.46/7 in pmm's L², kept by the Froude
/// scaling); the ship is the SIMMAN KVLCC2 (Lpp 320 m, 15.5 kn = 7.9736 m/s).
#[test]
fn the_kvlcc2_model_is_what_its_script_writes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("full-scale.json");
    let bin = assert_cmd::cargo::cargo_bin("pmm");
    let status = std::process::Command::new("python3")
        .arg(root().join("scripts/make-kvlcc2.py"))
        .arg(&bin)
        .arg(&out)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let committed = root().join("fixtures/kvlcc2/full-scale.coefficients.json");
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(&committed).unwrap()
    );
    let f = pmm::coefficients::CoefficientFile::read(&committed).unwrap();
    assert_eq!(f.derivatives["Yr"].nd, 0.083 * (0.46 / 7.0));
    assert_eq!(f.derivatives["Yvdot"].nd, -0.223 * (0.46 / 7.0));
    assert_eq!(f.ship.lpp, 320.0);
    assert!((f.reference_speed - 15.5 * 1852.0 / 3600.0).abs() < 2e-3);
    assert_eq!(f.derivatives["X0"].nd, 0.0);
    assert_eq!(f.rudder.as_ref().unwrap().rate_max_degps, 2.34);
}

/// Static runs from time records: each row of the run table names a record whose
/// steady window is averaged (its standard error from batch means); from records made
/// with a known linear model and white noise the derivatives come back within 4 se, and
/// a record that drifts is named as not steady.
#[test]
fn static_runs_from_time_records() {
    use rand::{Rng, SeedableRng};
    let dir = tempfile::tempdir().unwrap();
    let (lpp, rho, u) = (5.0f64, 1000.0f64, 1.5f64);
    let q = 0.5 * rho * u * u * lpp * lpp;
    // Truth (prime): Y′ = −0.02 v′ + 0.004 δ, N′ = −0.007 v′ − 0.002 δ, X′ = −0.001.
    let (yv, yd, nv, nd, x0) = (-0.02, 0.004, -0.007, -0.002, -0.001);
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let mut table = String::from("run,beta,delta,speed,file\n");
    let mut k = 0;
    for beta in [-8.0f64, -4.0, 0.0, 4.0, 8.0] {
        for delta in [-10.0f64, 0.0, 10.0] {
            let v = -beta.to_radians().sin();
            let d = delta.to_radians();
            let f = [x0 * q, (yv * v + yd * d) * q, (nv * v + nd * d) * q * lpp];
            let name = format!("r{k}.csv");
            let mut rec = String::from("t,Fx,Fy,Mz\n");
            for i in 0..2000 {
                let t = i as f64 * 0.01;
                // The run that drifts: Y grows through the window.
                let drift = if k == 7 {
                    0.3 * f[1].abs().max(10.0) * t / 20.0
                } else {
                    0.0
                };
                let noise = |s: f64, rng: &mut rand::rngs::StdRng| s * (rng.random::<f64>() - 0.5);
                rec.push_str(&format!(
                    "{t},{},{},{}\n",
                    f[0] + noise(2.0, &mut rng),
                    f[1] + drift + noise(5.0, &mut rng),
                    f[2] + noise(10.0, &mut rng)
                ));
            }
            std::fs::write(dir.path().join(&name), rec).unwrap();
            table.push_str(&format!("{k},{beta},{delta},{u},{name}\n"));
            k += 1;
        }
    }
    std::fs::write(dir.path().join("runs.csv"), table).unwrap();
    let manifest = format!(
        r#"{{"name": "records", "ship": {{"lpp": {lpp}, "rho": {rho}}}, "reference_speed": {u},
          "static_table": {{"file": "runs.csv", "columns": {{"run": "run", "beta": "beta",
            "delta": "delta", "speed": "speed", "file": "file"}},
            "records": {{"time": "t", "X": "Fx", "Y": "Fy", "N": "Mz"}},
            "terms": {{"X": ["X0"], "Y": ["Y0", "Yv", "Yd"], "N": ["N0", "Nv", "Nd"]}}}}}}"#
    );
    let m = dir.path().join("campaign.json");
    std::fs::write(&m, manifest).unwrap();
    let c = read_campaign(&m).unwrap();
    assert_eq!(c.static_runs.len(), 15);
    assert!(c.static_runs.iter().all(|r| r.se.is_some()));
    let unsteady: Vec<&String> = c
        .static_options
        .notes
        .iter()
        .filter(|n| n.contains("not steady"))
        .collect();
    assert!(
        unsteady.len() == 1
            && unsteady[0].contains("run 7")
            && unsteady[0].contains("Y is not steady"),
        "{unsteady:?}"
    );
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap();
    let fit = &r.statics[0];
    // The same runs as entries of `runs` (spec §2: test drift, rudder, ...; β, δ in
    // rad) give the same derivatives.
    let entries: Vec<serde_json::Value> = c
        .static_runs
        .iter()
        .map(|s| {
            serde_json::json!({"id": format!("e{}", s.id), "test": s.kind.name(), "speed": s.speed,
                "beta": s.beta, "delta": s.delta, "file": format!("r{}.csv", s.id),
                "columns": {"time": "t", "X": "Fx", "Y": "Fy", "N": "Mz"}})
        })
        .collect();
    let m2 = dir.path().join("runs.json");
    std::fs::write(
        &m2,
        serde_json::json!({"name": "records", "ship": {"lpp": lpp, "rho": rho}, "reference_speed": u,
            "runs": entries,
            "static_table": {"terms": {"X": ["X0"], "Y": ["Y0", "Yv", "Yd"], "N": ["N0", "Nv", "Nd"]}}})
        .to_string(),
    )
    .unwrap();
    let c2 = read_campaign(&m2).unwrap();
    assert_eq!(c2.static_runs.len(), 15);
    assert!(c2.runs.is_empty());
    let r2 = identify_campaign(&c2, &IdentifyOptions::default()).unwrap();
    for name in ["Y0", "Yv", "Yd", "N0", "Nv", "Nd"] {
        let get = |f: &pmm::identify::StaticFit| {
            f.derivatives
                .iter()
                .find(|d| d.term.name() == name)
                .map(|d| d.nd)
        };
        let (a, b) = (get(fit).unwrap(), get(&r2.statics[0]).unwrap());
        assert!((a - b).abs() <= 1e-12 * a.abs(), "{name}: {a} vs {b}");
    }
    for (name, want) in [("Yd", yd), ("Nv", nv), ("Nd", nd), ("X0", x0)] {
        let d = fit
            .derivatives
            .iter()
            .find(|d| d.term.name() == name)
            .unwrap();
        assert!(
            (d.nd - want).abs() < 4.0 * d.se,
            "{name}: {} ± {} vs {want}",
            d.nd,
            d.se
        );
    }
}

/// A configuration with PMM runs and static runs: the terms only the static runs give
/// are added, a term both give keeps the PMM value and the file's notes give both.
#[test]
fn pmm_and_static_runs_of_one_configuration_combine() {
    let dir = tempfile::tempdir().unwrap();
    let truth = pmm::coefficients::CoefficientFile::read(
        &root().join("fixtures/osv-bare/truth.coefficients.json"),
    )
    .unwrap();
    let nd = |n: &str| truth.derivatives[n].nd;
    // Drift and rudder runs at U0 from the truth's Y(v) plus an invented rudder term.
    let yd = 0.003;
    let mut table = String::from("run,beta,delta,speed,X,Y,N\n");
    let mut k = 0;
    for beta in [-12.0f64, -6.0, 0.0, 6.0, 12.0] {
        for delta in [-10.0f64, 0.0, 10.0] {
            let v = -beta.to_radians().sin();
            let d = delta.to_radians();
            let y = nd("Y0") + nd("Yv") * v + nd("Yvvv") * v.powi(3) + yd * d;
            let n = nd("N0") + nd("Nv") * v + nd("Nvvv") * v.powi(3) - 0.5 * yd * d;
            let x = nd("X0") + nd("Xvv") * v * v;
            table.push_str(&format!("s{k},{beta},{delta},2.0,{x},{y},{n}\n"));
            k += 1;
        }
    }
    std::fs::write(dir.path().join("static.csv"), table).unwrap();
    let mut manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/osv-bare/campaign.json")).unwrap(),
    )
    .unwrap();
    let bare = root().join("fixtures/osv-bare");
    for run in manifest["runs"].as_array_mut().unwrap() {
        let f = run["file"].as_str().unwrap().to_string();
        run["file"] = serde_json::json!(bare.join(f).to_str().unwrap());
    }
    manifest["allow_outside_paths"] = serde_json::json!(true);
    let config = manifest["runs"][0]["config"]
        .as_str()
        .unwrap_or("default")
        .to_string();
    manifest["static_table"] = serde_json::json!({
        "file": "static.csv", "config": config,
        "columns": {"run": "run", "beta": "beta", "delta": "delta", "speed": "speed", "X": "X", "Y": "Y", "N": "N"},
        "terms": {"X": ["X0", "Xvv"], "Y": ["Y0", "Yv", "Yvvv", "Yd"], "N": ["N0", "Nv", "Nvvv", "Nd"]}
    });
    let m = dir.path().join("campaign.json");
    std::fs::write(&m, manifest.to_string()).unwrap();
    let out = dir.path().join("out");
    crate::common::pmm_ok([
        "identify",
        m.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let f =
        pmm::coefficients::CoefficientFile::read(&out.join(format!("{config}.coefficients.json")))
            .unwrap();
    assert_eq!(f.derivatives["Yd"].method.as_deref(), Some("static"));
    assert!((f.derivatives["Yd"].nd - yd).abs() < 1e-9);
    assert_ne!(f.derivatives["Yv"].method.as_deref(), Some("static"));
    let notes = f.notes.as_ref().unwrap().to_string();
    assert!(
        notes.contains("Yv: PMM") && notes.contains("the PMM value is kept"),
        "{notes}"
    );
    assert_eq!(
        f.covariance.as_ref().unwrap().names.len(),
        f.derivatives.len()
    );
    let v = f.validity.unwrap();
    assert!(v.d.is_some(), "the static runs' δ range joins the envelope");
}
