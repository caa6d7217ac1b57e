//! The fuzz harness on stable (issue 12): the readers of manifests, CSV, OpenFOAM,
//! STAR-CCM+ and CFX records and coefficient files get random bytes and mutations of
//! real files (byte flips, insertions, deletions, truncations, and numbers replaced by
//! extremes). Each must answer with a typed error or a finite result: no panic, no
//! hang, no NaN. The same entry points (`pmm::front::robustness`) drive the cargo-fuzz
//! targets in `fuzz/` on nightly.

use pmm::front::robustness;
use pmm::ingest::RecordFormat;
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
    std::fs::read(crate::common::root().join(path)).unwrap()
}

/// A small sway record in the layout of each CFD export.
/// The fuzz harness's seed of a format (every format has one).
fn format_seed(format: RecordFormat) -> Vec<u8> {
    robustness::record_seed(&crate::common::root(), format)
        .unwrap_or_else(|| panic!("{} has no fuzz seed", format.name()))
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
    for &f in RecordFormat::ALL {
        assert_eq!(
            robustness::record_read(f, &format_seed(f)),
            Ok(true),
            "{}",
            f.name()
        );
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
    robustness::coefficients(&robustness::crab_seed(&crate::common::root()).unwrap()).unwrap();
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

    /// Every format of the list, its seed mutated and random bytes.
    #[test]
    fn records_of_every_format(ops in ops(), raw in prop::collection::vec(any::<u8>(), 0..200)) {
        for &f in RecordFormat::ALL {
            prop_assert_eq!(robustness::record(f, &mutate(&format_seed(f), &ops)), Ok(()), "{}", f.name());
            prop_assert_eq!(robustness::record(f, &raw), Ok(()), "{}", f.name());
        }
    }

    /// A compressed (v7) MAT file beside the seed's uncompressed one.
    #[test]
    fn compressed_mat_files(ops in ops()) {
        let f = seed("fixtures/tank-pmm/bare-sway-yaw-1-U2.mat");
        prop_assert_eq!(robustness::record(RecordFormat::Mat, &mutate(&f, &ops)), Ok(()));
    }

    /// The one fuzz target's entry: the first byte picks the format.
    #[test]
    fn any_record(raw in prop::collection::vec(any::<u8>(), 0..200)) {
        prop_assert_eq!(robustness::any_record(&raw), Ok(()));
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
    fn coefficient_files(ops in ops(), which in 0usize..4, raw in prop::collection::vec(any::<u8>(), 0..200)) {
        let bytes = match which {
            3 => robustness::crab_seed(&crate::common::root()).unwrap(),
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
        let bytes =
            std::fs::read(crate::common::root().join("tests/data/fuzz").join(name)).unwrap();
        for r in [RecordFormat::Csv, RecordFormat::StarCcm, RecordFormat::Cfx] {
            assert_eq!(
                robustness::record_read(r, &bytes),
                Ok(false),
                "{name} {}",
                r.name()
            );
        }
    }
    // An OpenFOAM record whose header gave `CofR : (NaN 0 0)` was read with every
    // moment NaN (found by the stable harness's "replace a number by an extreme").
    let seed = String::from_utf8(format_seed(RecordFormat::OpenFoam)).unwrap();
    assert!(seed.contains("# CofR : (0 0 0)"));
    let bad = seed.replace("# CofR : (0 0 0)", "# CofR : (NaN 0 0)");
    assert_eq!(
        robustness::record_read(RecordFormat::OpenFoam, bad.as_bytes()),
        Ok(false)
    );
    // The Parquet seed with bit 4 of byte 60 flipped (a column chunk's offset, so that
    // the footer places it beyond the file's end) made polars 0.55's Parquet reader
    // panic ("range end index 5119 out of range for slice of length 2915"), found by
    // the stable harness once every format of the list was fed: pmm checks the footer
    // first. (The byte depends on polars's writer; the harness's cases cover the rest.)
    let mut flipped = format_seed(RecordFormat::Parquet);
    flipped[60] ^= 0x10;
    assert!(robustness::record_read(RecordFormat::Parquet, &flipped).is_ok());
}

/// Every JSON object in `v` with the key `pmm_unplanned` planted in it, one at a time,
/// with the object's path for the message.
fn planted(v: &serde_json::Value) -> Vec<(String, serde_json::Value)> {
    fn walk(
        v: &serde_json::Value,
        path: &str,
        root: &serde_json::Value,
        out: &mut Vec<(String, serde_json::Value)>,
        at: &mut Vec<PathStep>,
    ) {
        match v {
            serde_json::Value::Object(o) => {
                let mut copy = root.clone();
                let mut target = &mut copy;
                for s in at.iter() {
                    target = match s {
                        PathStep::Key(k) => &mut target[k.as_str()],
                        PathStep::Index(i) => &mut target[*i],
                    };
                }
                target
                    .as_object_mut()
                    .unwrap()
                    .insert("pmm_unplanned".into(), serde_json::json!(1));
                out.push((path.to_string(), copy));
                for (k, x) in o {
                    at.push(PathStep::Key(k.clone()));
                    walk(x, &format!("{path}.{k}"), root, out, at);
                    at.pop();
                }
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    at.push(PathStep::Index(i));
                    walk(x, &format!("{path}[{i}]"), root, out, at);
                    at.pop();
                }
            }
            _ => {}
        }
    }
    enum PathStep {
        Key(String),
        Index(usize),
    }
    let mut out = Vec::new();
    walk(v, "$", v, &mut out, &mut Vec::new());
    out
}

/// Every reader of a JSON file refuses a key it does not know, wherever in the file it
/// is planted (issue 39: `deny_unknown_fields` everywhere a file is read): coefficient
/// files (hull, MMG, thrusters, tunnel, low-speed, covariance), captive and
/// free-running manifests, and a network file.
#[test]
fn every_json_reader_refuses_an_unknown_key_anywhere() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    // A network file as `pmm thruster train` writes it (a small one, trained briefly).
    let net = pmm::devices::network::Network {
        format: pmm::devices::network::NETWORK_FORMAT.into(),
        inputs: vec!["a".into()],
        output: "b".into(),
        input_scaling: vec![pmm::devices::network::Scaling { min: 0.0, max: 1.0 }],
        output_scaling: pmm::devices::network::Scaling { min: 0.0, max: 1.0 },
        mlp: pmm::devices::network::Mlp::zeros(&[1, 2, 1]).unwrap(),
        alpha: 0.1,
        beta: 1.0,
        gamma: 1.0,
    };
    let net_path = dir.path().join("network.json");
    std::fs::write(&net_path, serde_json::to_string(&net).unwrap()).unwrap();
    type Check = fn(&std::path::Path) -> Result<(), String>;
    let coefficients: Check = |p| {
        pmm::coefficients::CoefficientFile::read(p)
            .map(drop)
            .map_err(|e| e.to_string())
    };
    let manifest: Check = |p| {
        pmm::ingest::read_campaign(p).map(drop).map_err(|v| {
            v.iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        })
    };
    let free: Check = |p| {
        pmm::ingest::free::read_free_campaign(p)
            .map(drop)
            .map_err(|v| {
                v.iter()
                    .map(|e| e.to_string())
                    .collect::<Vec<_>>()
                    .join("\n")
            })
    };
    let network: Check = |p| {
        pmm::devices::network::Network::read(p)
            .map(drop)
            .map_err(|e| e.to_string())
    };
    let mut files: Vec<(std::path::PathBuf, Check)> = Vec::new();
    for entry in walk_json(&root.join("fixtures")) {
        let name = entry.file_name().unwrap().to_string_lossy().to_string();
        let check = if name.ends_with(".coefficients.json") {
            coefficients
        } else if name == "free-running.json" {
            free
        } else if name == "campaign.json" {
            manifest
        } else {
            continue;
        };
        files.push((entry, check));
    }
    files.push((net_path, network));
    assert!(
        files.len() >= 20,
        "the fixtures' JSON files: {}",
        files.len()
    );
    let mut accepted = Vec::new();
    let mut planted_count = 0;
    for (path, check) in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        // Written beside the original, so that its relative paths still resolve.
        let folder = path.parent().unwrap();
        for (at, v) in planted(&value) {
            planted_count += 1;
            let copy = tempfile::Builder::new()
                .prefix(".planted-")
                .suffix(path.file_name().unwrap().to_str().unwrap())
                .tempfile_in(if path.starts_with(dir.path()) {
                    dir.path()
                } else {
                    folder
                })
                .unwrap();
            std::fs::write(copy.path(), serde_json::to_string_pretty(&v).unwrap()).unwrap();
            match check(copy.path()) {
                Err(message) if message.contains("pmm_unplanned") => {}
                other => accepted.push(format!(
                    "{} at {at}: {}",
                    path.strip_prefix(root).unwrap_or(path).display(),
                    match other {
                        Ok(()) => "read as if it were not there".to_string(),
                        Err(m) => format!("refused without naming the key: {m}"),
                    }
                )),
            }
        }
    }
    assert!(planted_count > 200, "planted {planted_count}");
    // The two objects whose keys are data, not a schema: a coefficient file's `notes`
    // (free JSON for people, never read by pmm) and a free-running manifest's
    // `prior_se` (parameter names, checked against the prior when the update runs:
    // tests/studies/free_running.rs refuses a name the prior lacks).
    let by_design = [
        "fixtures/kvlcc2/free-running.json at $.prior_se: read as if it were not there",
        "fixtures/mariner/mariner.coefficients.json at $.notes: read as if it were not there",
        "fixtures/mariner/mariner.coefficients.json at $.notes.ship_nondimensional: read as if it were not there",
    ];
    accepted.retain(|a| !by_design.contains(&a.as_str()));
    assert!(
        accepted.is_empty(),
        "{} of {planted_count} planted keys not refused:\n{}",
        accepted.len(),
        accepted.join("\n")
    );
}

fn walk_json(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk_json(&p));
        } else if p.extension().is_some_and(|x| x == "json") {
            out.push(p);
        }
    }
    out.sort();
    out
}

proptest! {
    #![proptest_config(config())]

    /// A label from the data becomes one file name inside its folder, and different
    /// labels different names.
    #[test]
    fn labels_become_one_file_name_each(a in any::<String>(), b in any::<String>()) {
        use pmm::core::strict::{file_stem, inside};
        let (sa, sb) = (file_stem(&a), file_stem(&b));
        for s in [&sa, &sb] {
            prop_assert!(!s.is_empty() && !s.starts_with('.'));
            prop_assert!(!s.contains('/') && !s.contains('\\') && !s.contains('\0'));
            let dir = std::path::Path::new("out");
            prop_assert_eq!(inside(dir, s), Some(dir.join(s)));
            prop_assert_eq!(std::path::Path::new(s).components().count(), 1);
        }
        prop_assert_eq!(a == b, sa == sb);
    }
}

/// The OSV tunnel campaign's records copied into `dir`, and its manifest (to edit and
/// write beside them).
fn osv_tunnel_records(dir: &std::path::Path) -> serde_json::Value {
    let src = crate::common::root().join("fixtures/osv-tunnel");
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "csv") {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    serde_json::from_slice(&std::fs::read(src.join("campaign.json")).unwrap()).unwrap()
}

/// Configurations and run ids that are allowed but no file name as they stand (spaces,
/// `=`, `%`, non-ASCII) give files inside the output folder, each under its own name.
#[test]
fn unusual_names_from_a_manifest_stay_inside_the_output_folder() {
    use pmm::core::strict::file_stem;
    let dir = tempfile::tempdir().unwrap();
    let mut m = osv_tunnel_records(dir.path());
    let runs = m["runs"].as_array_mut().unwrap();
    let base = runs.clone();
    let (a, b) = ("U = 2 m per s", "Schlepp 100 % ü");
    for r in runs.iter_mut() {
        r["config"] = a.into();
    }
    for r in base {
        let mut r = r.clone();
        r["config"] = b.into();
        r["id"] = format!("run {} %", r["id"].as_str().unwrap()).into();
        m["runs"].as_array_mut().unwrap().push(r);
    }
    let manifest = dir.path().join("campaign.json");
    std::fs::write(&manifest, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
    let out = dir.path().join("nest/out");
    crate::common::pmm()
        .args(["run"])
        .arg(&manifest)
        .arg("--out")
        .arg(&out)
        .arg("--with")
        .arg(crate::common::root().join("fixtures/osv-sim/thrusters.coefficients.json"))
        .args(["--uncertainty-samples", "0"])
        .assert()
        .success();
    crate::common::pmm()
        .args(["identify"])
        .arg(&manifest)
        .arg("--out")
        .arg(out.join("identify-cli"))
        .assert()
        .success();
    let inside: Vec<String> = crate::common::files_below(&out).into_keys().collect();
    for f in [
        format!("identify/{}.coefficients.json", file_stem(a)),
        format!("identify/{}.coefficients.json", file_stem(b)),
        format!("identify-cli/{}.coefficients.json", file_stem(a)),
        format!("identify-cli/{}.diagnostics.json", file_stem(b)),
    ] {
        assert!(inside.contains(&f), "{f} not in {inside:?}");
    }
    assert!(
        inside
            .iter()
            .any(|p| p.starts_with(&format!("plots/{}", file_stem("run tunnel-")))),
        "{inside:?}"
    );
    // Nothing beside the output folder, nor above it.
    let beside: Vec<String> = crate::common::files_below(dir.path())
        .into_keys()
        .filter(|p| !p.starts_with("nest/out/") && !p.ends_with(".csv") && p != "campaign.json")
        .collect();
    assert!(
        beside.is_empty(),
        "written outside the output folder: {beside:?}"
    );
}

/// The names of issue 40's traversal test, as run ids and configurations.
const HOSTILE: [&str; 7] = [
    "../x",
    "../../x",
    "/tmp/x",
    "a/b",
    "..\\x",
    ".hidden",
    "nul\u{0}x",
];

/// Every hostile name is refused where it is read: as a configuration or a run id by
/// `identify` and `run`, as a plan id by `synth` (exit 2, the key named, nothing
/// written: not even the output folder).
#[test]
fn hostile_names_are_refused_where_they_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let m = osv_tunnel_records(dir.path());
    let out = dir.path().join("out");
    let truth = crate::common::root().join("fixtures/osv-tunnel/truth.coefficients.json");
    for name in HOSTILE {
        for key in ["config", "id"] {
            let mut m = m.clone();
            m["runs"][0][key] = name.into();
            let manifest = dir.path().join("campaign.json");
            std::fs::write(&manifest, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
            for cmd in ["identify", "run"] {
                let a = crate::common::pmm()
                    .arg(cmd)
                    .arg(&manifest)
                    .arg("--out")
                    .arg(&out)
                    .assert()
                    .code(2);
                let e = crate::common::stderr(&a);
                assert!(
                    e.contains(&format!("`{key}` = ")) && e.contains("fix: use letters, digits"),
                    "{cmd} {key} {name:?}: {e}"
                );
                assert!(
                    !e.contains('\u{0}'),
                    "a control character is shown escaped: {e}"
                );
                if cmd == "run" {
                    // `pmm run` publishes the report of why, inside its folder only.
                    assert!(out.join("report.html").is_file(), "{cmd} {key} {name:?}");
                    std::fs::remove_dir_all(&out).unwrap();
                }
                assert!(
                    !out.exists(),
                    "{cmd} {key} {name:?} wrote {}",
                    out.display()
                );
                let names: Vec<String> = std::fs::read_dir(dir.path())
                    .unwrap()
                    .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                    .filter(|n| !n.ends_with(".csv") && n != "campaign.json" && n != "plan.csv")
                    .collect();
                assert!(names.is_empty(), "{cmd} {key} {name:?} wrote {names:?}");
            }
        }
        let plan =
            format!("id,test,speed_ms,u_amp_ms,v_amp_ms,r_amp_degps\n\"{name}\",surge,2,0.2,0,0\n");
        std::fs::write(dir.path().join("plan.csv"), plan).unwrap();
        let a = crate::common::pmm()
            .args(["synth"])
            .arg(&truth)
            .arg("--plan")
            .arg(dir.path().join("plan.csv"))
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        // A control character is refused by the CSV reader itself, earlier.
        let e = crate::common::stderr(&a);
        assert!(
            e.contains("fix: use letters, digits") || e.contains("the control character U+0000"),
            "synth {name:?}: {e}"
        );
        assert_eq!(e.matches("fix: ").count(), 1, "one fix: {e}");
        assert!(!out.exists());
    }
    assert!(!std::path::Path::new("/tmp/x.coefficients.json").exists());
}
