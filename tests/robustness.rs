//! The fuzz harness on stable (issue 12): the readers of manifests, CSV, OpenFOAM,
//! STAR-CCM+ and CFX records and coefficient files get random bytes and mutations of
//! real files (byte flips, insertions, deletions, truncations, and numbers replaced by
//! extremes). Each must answer with a typed error or a finite result: no panic, no
//! hang, no NaN. The same entry points (`pmm::front::robustness`) drive the cargo-fuzz
//! targets in `fuzz/` on nightly.

mod common;

use pmm::front::robustness::{self, Reader};
use proptest::prelude::*;

/// Cases per property: CI runs 7 properties × this many.
const CASES: u32 = 1000;

const EXTREMES: [&str; 12] = [
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "inf",
    "-0",
    "0",
    "1e103",
    "-7e199",
    "",
    "\"x\"",
    "9999999999999999999999",
];

/// One mutation of `seed`: what a mutation fuzzer does, driven by proptest's choices.
fn mutate(seed: &[u8], ops: &[(u8, usize, u8)]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for &(op, pos, byte) in ops {
        let n = b.len().max(1);
        let i = pos % n;
        match op % 6 {
            0 if !b.is_empty() => b[i] ^= 1 << (byte % 8),
            1 => b.insert(i.min(b.len()), byte),
            2 if !b.is_empty() => {
                b.remove(i);
            }
            3 => b.truncate(i),
            4 => {
                // Replace the number starting at or after i by an extreme.
                let s = String::from_utf8_lossy(&b).into_owned();
                let start = s
                    .char_indices()
                    .skip_while(|(k, _)| *k < i)
                    .find(|(_, c)| c.is_ascii_digit())
                    .map(|(k, _)| k);
                if let Some(st) = start {
                    let end = s[st..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(s.len(), |e| st + e);
                    let rep = EXTREMES[byte as usize % EXTREMES.len()];
                    b = format!("{}{rep}{}", &s[..st], &s[end..]).into_bytes();
                }
            }
            _ => {
                // Duplicate a line (a repeated key, a repeated row).
                let s = String::from_utf8_lossy(&b).into_owned();
                let lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let k = i % lines.len();
                    let mut out: Vec<&str> = lines[..=k].to_vec();
                    out.push(lines[k]);
                    out.extend(&lines[k + 1..]);
                    b = out.join("\n").into_bytes();
                }
            }
        }
    }
    b
}

fn seed(path: &str) -> Vec<u8> {
    std::fs::read(common::root().join(path)).unwrap()
}

/// A small sway record in the layout of each CFD export.
fn cfd_seed(reader: Reader) -> Vec<u8> {
    let plain = robustness::sway_record();
    let rows: Vec<&str> = plain.lines().skip(1).collect();
    match reader {
        Reader::Csv => plain.clone().into_bytes(),
        Reader::OpenFoam => {
            let mut s = String::from("# Forces\n# CofR : (0 0 0)\n# Time forces(pressure viscous) moment(pressure viscous)\n");
            for r in rows {
                let v: Vec<&str> = r.split(',').collect();
                s.push_str(&format!(
                    "{}\t(({} {} 0) (0 0 0))\t((0 0 {}) (0 0 0))\n",
                    v[0], v[1], v[2], v[3]
                ));
            }
            s.into_bytes()
        }
        Reader::StarCcm => {
            let mut s = String::from(
                "\"Physical Time: Physical Time (s)\",\"Fx Monitor: Force (N)\",\"Fy Monitor: Force (N)\",\"Mz Monitor: Moment (N-m)\"\n",
            );
            for r in rows {
                s.push_str(r);
                s.push('\n');
            }
            s.into_bytes()
        }
        Reader::Cfx => {
            let mut s = String::from(
                "\"Time [ s ]\",\"USER POINT,Fx [ N ]\",\"USER POINT,Fy [ N ]\",\"USER POINT,Mz [ N m ]\"\n",
            );
            for r in rows {
                s.push_str(r);
                s.push('\n');
            }
            s.into_bytes()
        }
    }
}

fn ops() -> impl Strategy<Value = Vec<(u8, usize, u8)>> {
    prop::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..6)
}

/// A fixed seed, so that CI runs the same cases every time; `PROPTEST_RNG_SEED=N`
/// explores others.
fn config() -> ProptestConfig {
    let base = ProptestConfig::default();
    ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            proptest::test_runner::RngSeed::Fixed(20_261_214)
        },
        ..base
    }
}

#[test]
fn the_seeds_themselves_read_cleanly() {
    for r in [Reader::Csv, Reader::OpenFoam, Reader::StarCcm, Reader::Cfx] {
        assert_eq!(robustness::record_read(r, &cfd_seed(r)), Ok(true), "{r:?}");
    }
    robustness::manifest(&seed("fixtures/osv-bare/campaign.json")).unwrap();
    robustness::manifest(&tank_seed()).unwrap();
    for p in [
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/mariner/mariner.coefficients.json",
        "fixtures/osv-sim/low-speed.coefficients.json",
    ] {
        robustness::coefficients(&seed(p)).unwrap();
    }
    robustness::coefficients(&robustness::crab_seed(&common::root()).unwrap()).unwrap();
}

/// The tank campaign (model scale, totals, axes, flipped signs, moment point) reading
/// `r.csv` for every run.
fn tank_seed() -> Vec<u8> {
    let mut m: serde_json::Value =
        serde_json::from_slice(&seed("fixtures/formats/tank-totals/campaign.json")).unwrap();
    for r in m["runs"].as_array_mut().unwrap() {
        r["file"] = "r.csv".into();
        r["columns"] = serde_json::json!({"time": "time", "X": "-X", "Y": "Y", "N": "N"});
        r["moment_point"] = serde_json::json!([0.1, 0.0, -0.05]);
    }
    serde_json::to_vec_pretty(&m).unwrap()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn tdms_files(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::tank_file(false, &mutate(&seed("fixtures/tank-pmm/bare-sway-U2.tdms"), &ops)), Ok(()));
        prop_assert_eq!(robustness::tank_file(false, &raw), Ok(()));
    }

    #[test]
    fn mat_files(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200), compressed in any::<bool>()) {
        let f = if compressed { "fixtures/tank-pmm/bare-sway-yaw-1-U2.mat" } else { "fixtures/tank-pmm/bare-sway-yaw-2-U2.mat" };
        prop_assert_eq!(robustness::tank_file(true, &mutate(&seed(f), &ops)), Ok(()));
        prop_assert_eq!(robustness::tank_file(true, &raw), Ok(()));
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn tank_manifests(ops in ops()) {
        prop_assert_eq!(robustness::manifest(&mutate(&tank_seed(), &ops)), Ok(()));
    }

    #[test]
    fn manifests(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        // The seed manifest names `r.csv` for every run.
        let m = String::from_utf8(seed("fixtures/osv-bare/campaign.json")).unwrap();
        let m = m.replace("bare-surge-U2.csv", "r.csv").replace("bare-sway-U2.csv", "r.csv")
            .replace("bare-yaw-U2.csv", "r.csv").replace("bare-sway-yaw-1-U2.csv", "r.csv")
            .replace("bare-sway-yaw-2-U2.csv", "r.csv");
        prop_assert_eq!(robustness::manifest(&mutate(m.as_bytes(), &ops)), Ok(()));
        prop_assert_eq!(robustness::manifest(&raw), Ok(()));
    }

    #[test]
    fn csv_records(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::record(Reader::Csv, &mutate(&cfd_seed(Reader::Csv), &ops)), Ok(()));
        prop_assert_eq!(robustness::record(Reader::Csv, &raw), Ok(()));
    }

    #[test]
    fn openfoam_records(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::record(Reader::OpenFoam, &mutate(&cfd_seed(Reader::OpenFoam), &ops)), Ok(()));
        prop_assert_eq!(robustness::record(Reader::OpenFoam, &raw), Ok(()));
    }

    #[test]
    fn starccm_records(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::record(Reader::StarCcm, &mutate(&cfd_seed(Reader::StarCcm), &ops)), Ok(()));
        prop_assert_eq!(robustness::record(Reader::StarCcm, &raw), Ok(()));
    }

    #[test]
    fn cfx_records(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::record(Reader::Cfx, &mutate(&cfd_seed(Reader::Cfx), &ops)), Ok(()));
        prop_assert_eq!(robustness::record(Reader::Cfx, &raw), Ok(()));
    }

    #[test]
    fn coefficient_files(ops in ops(), which in 0usize..4, raw in prop::collection::vec(any::<u8>(), 0..200)) {
        let bytes = match which {
            3 => robustness::crab_seed(&common::root()).unwrap(),
            k => seed(["fixtures/osv-sim/hull.coefficients.json", "fixtures/mariner/mariner.coefficients.json", "fixtures/osv-sim/thrusters.coefficients.json"][k]),
        };
        prop_assert_eq!(robustness::coefficients(&mutate(&bytes, &ops)), Ok(()));
        prop_assert_eq!(robustness::coefficients(&raw), Ok(()));
    }
}

/// Inputs the fuzzers found, kept as regression cases: each once made a reader panic.
#[test]
fn inputs_the_fuzzers_found() {
    // Three CSVs made polars 0.55's CSV reader panic ("slice index starts at 1 but ends
    // at 0"): NUL bytes, non-UTF-8 bytes and an unclosed quote (1); a quote inside an
    // unquoted field (2); a carriage return not followed by a line feed before a quote
    // (3). pmm now refuses each as not being CSV text before polars sees it.
    for name in [
        "csv-polars-slice-panic",
        "csv-polars-slice-panic-2",
        "csv-polars-slice-panic-3",
    ] {
        let bytes = std::fs::read(common::root().join("tests/data/fuzz").join(name)).unwrap();
        for r in [Reader::Csv, Reader::StarCcm, Reader::Cfx] {
            assert_eq!(
                robustness::record_read(r, &bytes),
                Ok(false),
                "{name} {r:?}"
            );
        }
    }
    // An OpenFOAM record whose header gave `CofR : (NaN 0 0)` was read with every
    // moment NaN (found by the stable harness's "replace a number by an extreme").
    let seed = String::from_utf8(cfd_seed(Reader::OpenFoam)).unwrap();
    assert!(seed.contains("# CofR : (0 0 0)"));
    let bad = seed.replace("# CofR : (0 0 0)", "# CofR : (NaN 0 0)");
    assert_eq!(
        robustness::record_read(Reader::OpenFoam, bad.as_bytes()),
        Ok(false)
    );
}
