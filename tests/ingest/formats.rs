//! Parquet, both OpenFOAM layouts, STAR-CCM+ and CFX monitor exports identify the same
//! derivatives as the CSV of the same data (with adaptive, non-uniform steps, and for
//! OpenFOAM a restart that repeats time stamps).

use crate::common::{assert_same, derivatives, root};

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use pmm::ingest::read_campaign;
use polars::prelude::*;
use serde_json::Value;

fn read_csv(p: &Path) -> Vec<[f64; 4]> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// Copies the bare fixture's manifest, rewriting each run with `f(run, rows, dir)`.
fn convert(dir: &Path, f: impl Fn(&mut Value, &[[f64; 4]], &Path)) -> PathBuf {
    let src = root().join("fixtures/osv-bare");
    let mut m: Value =
        serde_json::from_str(&std::fs::read_to_string(src.join("campaign.json")).unwrap()).unwrap();
    for run in m["runs"].as_array_mut().unwrap() {
        let rows = read_csv(&src.join(run["file"].as_str().unwrap()));
        f(run, &rows, dir);
    }
    let p = dir.join("campaign.json");
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    p
}

/// The campaign at `manifest` identifies the same derivatives as the bare CSV fixture.
fn assert_like_csv(manifest: &Path, what: &str) {
    assert_same(
        &derivatives(&root().join("fixtures/osv-bare/campaign.json")),
        &derivatives(manifest),
        what,
        1e-9,
    );
}

#[test]
fn parquet_identifies_like_csv() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = convert(dir.path(), |run, rows, dir| {
        let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<f64>>();
        let mut df = df!("t" => col(0), "fx" => col(1), "fy" => col(2), "mz" => col(3)).unwrap();
        let name = format!("{}.parquet", run["id"].as_str().unwrap());
        let f = std::fs::File::create(dir.join(&name)).unwrap();
        ParquetWriter::new(f).finish(&mut df).unwrap();
        run["file"] = Value::from(name);
        run.as_object_mut().unwrap().remove("format"); // detected from the extension
        run["columns"] = serde_json::json!({"time": "t", "X": "fx", "Y": "fy", "N": "mz"});
    });
    assert_like_csv(&manifest, "parquet");
}

/// Adaptive steps: keep two samples of three; a restart: the last 10 rows before the
/// restart are written twice, first with garbage (the run that was restarted), then
/// right (kept, being later).
fn cfd_rows(rows: &[[f64; 4]]) -> Vec<[f64; 4]> {
    let kept = adaptive(rows);
    let cut = kept.len() / 2;
    let mut out: Vec<[f64; 4]> = kept[..cut].to_vec();
    out.extend(
        kept[cut - 10..cut]
            .iter()
            .map(|r| [r[0], r[1] + 1e6, r[2] - 1e6, r[3] * 7.0]),
    );
    out.extend_from_slice(&kept[cut - 10..]);
    out
}

#[test]
fn openfoam_com_identifies_like_csv() {
    let dir = tempfile::tempdir().unwrap();
    let cofr = [1.5, -0.25, 0.0];
    let manifest = convert(dir.path(), |run, rows, dir| {
        let id = run["id"].as_str().unwrap().to_string();
        let d = dir.join(format!("postProcessing/forces/{id}/0"));
        std::fs::create_dir_all(&d).unwrap();
        let (mut f, mut m) = (String::new(), String::new());
        for (name, s) in [("Force", &mut f), ("Moment", &mut m)] {
            let _ = writeln!(
                s,
                "# {name}\n# CofR                : ({} {} {})\n#",
                cofr[0], cofr[1], cofr[2]
            );
            let _ = writeln!(s, "# Time          \ttotal_x\ttotal_y\ttotal_z\tpressure_x\tpressure_y\tpressure_z\tviscous_x\tviscous_y\tviscous_z");
        }
        for r in cfd_rows(rows) {
            let (x, y, n) = (r[1], r[2], r[3]);
            let nc = n - (cofr[0] * y - cofr[1] * x);
            let _ = writeln!(
                f,
                "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
                r[0],
                x,
                y,
                0.0,
                0.8 * x,
                0.7 * y,
                0.0,
                0.2 * x,
                0.3 * y,
                0.0
            );
            let _ = writeln!(
                m,
                "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
                r[0],
                0.0,
                0.0,
                nc,
                0.0,
                0.0,
                0.9 * nc,
                0.0,
                0.0,
                0.1 * nc
            );
        }
        std::fs::write(d.join("force.dat"), f).unwrap();
        std::fs::write(d.join("moment.dat"), m).unwrap();
        run["file"] = Value::from(format!("postProcessing/forces/{id}/0/force.dat"));
        run.as_object_mut().unwrap().remove("format"); // detected from the file name
        run.as_object_mut().unwrap().remove("columns");
    });
    assert_like_csv(&manifest, "OpenFOAM.com");
}

#[test]
fn openfoam_org_identifies_like_csv() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = convert(dir.path(), |run, rows, dir| {
        let id = run["id"].as_str().unwrap().to_string();
        let mut s = String::from("# Forces\n# CofR                : (0.000000e+00 0.000000e+00 0.000000e+00)\n# Time                forces(pressure viscous porous) moment(pressure viscous porous)\n");
        for (i, r) in cfd_rows(rows).iter().enumerate() {
            let (x, y, n) = (r[1], r[2], r[3]);
            if i % 2 == 0 {
                // With the porous group ...
                let _ = writeln!(
                    s,
                    "{}\t(({} {} 0) ({} {} 0) (0 0 0)) ((0 0 {}) (0 0 {}) (0 0 0))",
                    r[0],
                    0.6 * x,
                    0.5 * y,
                    0.4 * x,
                    0.5 * y,
                    0.75 * n,
                    0.25 * n
                );
            } else {
                // ... and without (older files).
                let _ = writeln!(
                    s,
                    "{}\t(({} {} 0) ({} {} 0)) ((0 0 {}) (0 0 {}))",
                    r[0],
                    0.6 * x,
                    0.5 * y,
                    0.4 * x,
                    0.5 * y,
                    0.75 * n,
                    0.25 * n
                );
            }
        }
        let name = format!("{id}-forces.dat");
        std::fs::write(dir.join(&name), s).unwrap();
        run["file"] = Value::from(name);
        run["format"] = Value::from("openfoam");
        run.as_object_mut().unwrap().remove("columns");
    });
    assert_like_csv(&manifest, "OpenFOAM.org");
}

#[test]
fn openfoam_bad_row_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("forces.dat"), "# Forces\n0.1 ((1 2 3) (4 5 6)) ((7 8 9) (1 2 3))\n0.2 ((1 2 x) (4 5 6)) ((7 8 9) (1 2 3))\n").unwrap();
    let e = pmm::ingest::openfoam::read(&dir.path().join("forces.dat"), None).unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.message.what.contains("`x`"));
    std::fs::write(dir.path().join("force.dat"), "# Force\n0.1 1 2 3\n").unwrap();
    let e = pmm::ingest::openfoam::read(&dir.path().join("force.dat"), None).unwrap_err();
    assert!(e.path.ends_with("moment.dat"), "{e:?}");
}

/// Adaptive steps only (keep two samples of three): what a CFD monitor export holds.
fn adaptive(rows: &[[f64; 4]]) -> Vec<[f64; 4]> {
    rows.iter()
        .enumerate()
        .filter(|(i, _)| i % 3 != 1 || *i + 1 == rows.len())
        .map(|(_, r)| *r)
        .collect()
}

#[test]
fn starccm_monitor_export_identifies_like_csv() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = convert(dir.path(), |run, rows, dir| {
        let id = run["id"].as_str().unwrap().to_string();
        let mut s = String::from("\"Iteration\",\"Physical Time: Physical Time (s)\",\"Fx Monitor: Force (kN)\",\"Fy Monitor: Force (kN)\",\"Mz Monitor: Moment (kN-m)\"\n");
        for (i, r) in adaptive(rows).iter().enumerate() {
            writeln!(
                s,
                "{},{},{},{},{}",
                i + 1,
                r[0],
                r[1] / 1e3,
                r[2] / 1e3,
                r[3] / 1e3
            )
            .unwrap();
        }
        let name = format!("{id}-star.csv");
        std::fs::write(dir.join(&name), s).unwrap();
        run["file"] = Value::from(name);
        // No format (detected) and no units (from the headers); monitor names map.
        run.as_object_mut().unwrap().remove("format");
        run.as_object_mut().unwrap().remove("units");
        run["columns"] =
            serde_json::json!({"X": "Fx Monitor", "Y": "Fy Monitor", "N": "Mz Monitor"});
    });
    let c = read_campaign(&manifest).unwrap();
    assert!(c
        .runs
        .iter()
        .all(|r| r.format == pmm::ingest::RecordFormat::StarCcm));
    assert_like_csv(&manifest, "STAR-CCM+");
}

#[test]
fn cfx_monitor_export_identifies_like_csv() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = convert(dir.path(), |run, rows, dir| {
        let id = run["id"].as_str().unwrap().to_string();
        let mut s = String::from("\"Accumulated Time Step\",\"Time [ s ]\",\"USER POINT,Force X [ N ]\",\"USER POINT,Force Y [ N ]\",\"USER POINT,Torque Z [ N m ]\"\n");
        for (i, r) in adaptive(rows).iter().enumerate() {
            writeln!(s, "{},{:e},{:e},{:e},{:e}", i + 1, r[0], r[1], r[2], r[3]).unwrap();
        }
        let name = format!("{id}-cfx.csv");
        std::fs::write(dir.join(&name), s).unwrap();
        run["file"] = Value::from(name);
        run["format"] = Value::from("cfx");
        run["columns"] = serde_json::json!({"time": "Time", "X": "Force X", "Y": "Force Y", "N": "USER POINT,Torque Z [ N m ]"});
    });
    assert_like_csv(&manifest, "CFX");
    // Detection tells CFX from the headers too.
    let c = read_campaign(&manifest).unwrap();
    assert_eq!(
        pmm::ingest::detect_format(&c.runs[0].file).unwrap(),
        pmm::ingest::RecordFormat::Cfx
    );
}

#[test]
fn cfd_header_units_and_detection_errors() {
    use pmm::ingest::{detect_format, header_unit, split_header};
    let h =
        split_header("\"Physical Time: Physical Time (s)\",\"USER POINT,Force Y [ kN ]\",plain");
    assert_eq!(
        h,
        vec![
            "Physical Time: Physical Time (s)",
            "USER POINT,Force Y [ kN ]",
            "plain"
        ]
    );
    assert_eq!(header_unit(&h[0]).as_deref(), Some("s"));
    assert_eq!(header_unit(&h[1]).as_deref(), Some("kN"));
    assert_eq!(header_unit(&h[2]), None);
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes, needle) in [
        ("a.csv", &b"0.1,0.2,0.3\n"[..], "numbers, not a header"),
        ("b.bin", &b"\x00\x01\x02garbage"[..], "binary"),
        ("c.txt", &b""[..], "empty"),
        ("d.txt", &b"just one word\n"[..], "not a header"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = detect_format(&p).unwrap_err();
        assert!(e.to_string().contains(needle), "{name}: {e}");
    }
    // In a manifest without `format`, the error names the file and the fix.
    let mut m: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/osv-bare/campaign.json")).unwrap(),
    )
    .unwrap();
    let run = &mut m["runs"][0];
    run.as_object_mut().unwrap().remove("format");
    run["file"] = Value::from("a.csv");
    let p = dir.path().join("campaign.json");
    std::fs::write(&p, serde_json::to_string(&m).unwrap()).unwrap();
    let errs = read_campaign(&p).unwrap_err();
    let text = errs
        .iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        text.contains("cannot be told") && text.contains("starccm, cfx, tdms or mat"),
        "{text}"
    );
}
