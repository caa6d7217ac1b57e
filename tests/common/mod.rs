//! Helpers shared by the integration tests: the crate root, the `pmm` binary, a
//! scratch copy of the bare-hull fixture, and substring assertions.
#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

/// The simulator flags of the README's first command (`pmm run` on `osv-both`).
pub const README_RUN: [&str; 9] = [
    "--with",
    "fixtures/osv-sim/thrusters.coefficients.json",
    "--rudder",
    "30",
    "--side",
    "starboard",
    "--no-trim",
    "--duration",
    "300",
];

/// A short 20° turn with the OSV's azimuth thrusters (the thrusters file first), for
/// tests that add a hull identified from a campaign.
pub const SHORT_TURN: [&str; 8] = [
    "fixtures/osv-sim/thrusters.coefficients.json",
    "--rudder",
    "20",
    "--no-trim",
    "--duration",
    "150",
    "--step",
    "0.2",
];

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every file under `dir` (recursively) whose name ends in `.ext`, in no set order.
pub fn files_with_extension(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_with_extension(&p, ext));
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
    out
}

pub fn pmm() -> Command {
    Command::cargo_bin("pmm").unwrap()
}

/// `pmm ARGS` run in the crate root; asserts success and returns its stdout.
pub fn pmm_ok<I, S>(args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let a = pmm().args(args).current_dir(root()).assert().success();
    stdout(&a)
}

/// A finished command's stdout as text.
pub fn stdout(a: &assert_cmd::assert::Assert) -> String {
    rendered(String::from_utf8_lossy(&a.get_output().stdout).into_owned())
}

/// A finished command's stderr as text.
pub fn stderr(a: &assert_cmd::assert::Assert) -> String {
    rendered(String::from_utf8_lossy(&a.get_output().stderr).into_owned())
}

/// `text`, asserted to hold no option reference that the command line left unspelled
/// (`⟨mass⟩` instead of `--mass`): every test that reads an output checks it.
pub fn rendered(text: String) -> String {
    assert!(
        !text.contains('⟨'),
        "an option reference reached the reader unrendered:\n{text}"
    );
    text
}

/// A copy of a campaign fixture's folder (by default the noise-free bare hull) in a
/// temporary folder.
pub struct Scratch {
    pub dir: tempfile::TempDir,
}

impl Scratch {
    pub fn new() -> Self {
        Self::of("fixtures/osv-bare")
    }

    /// A copy of the files of `fixture` (a folder under the crate's root).
    pub fn of(fixture: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        for e in std::fs::read_dir(root().join(fixture)).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), dir.path().join(e.file_name())).unwrap();
            }
        }
        Scratch { dir }
    }

    /// The realistic tunnel-propeller campaign with the azimuth thrusters' mass and
    /// inertia in its `ship` (so the identified file gives them too).
    pub fn campaign_with_mass() -> Self {
        let s = Self::of("fixtures/osv-tunnel/realistic");
        let mut m = s.manifest();
        m["ship"]["mass"] = serde_json::json!(4798242.571395537);
        m["ship"]["izz"] = serde_json::json!(1.66e9);
        s.set_manifest(&m);
        s
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    pub fn manifest(&self) -> Value {
        serde_json::from_str(&std::fs::read_to_string(self.path("campaign.json")).unwrap()).unwrap()
    }

    pub fn set_manifest(&self, v: &Value) {
        std::fs::write(
            self.path("campaign.json"),
            serde_json::to_string_pretty(v).unwrap(),
        )
        .unwrap();
    }

    pub fn edit_run(&self, id: &str, f: impl FnOnce(&mut Value)) {
        let mut m = self.manifest();
        let run = m["runs"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .find(|r| r["id"] == id)
            .unwrap();
        f(run);
        self.set_manifest(&m);
    }

    pub fn edit_csv(&self, file: &str, f: impl FnOnce(&mut Vec<String>)) {
        let p = self.path(file);
        let mut lines: Vec<String> = std::fs::read_to_string(&p)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        f(&mut lines);
        std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    }

    /// Replaces cell `col` of 0-based line `line` of a CSV record.
    pub fn set_cell(&self, file: &str, line: usize, col: usize, value: &str) {
        self.edit_csv(file, |l| {
            let mut p: Vec<String> = l[line].split(',').map(String::from).collect();
            p[col] = value.into();
            l[line] = p.join(",");
        });
    }

    /// Runs `identify CAMPAIGN --out DIR [extra]`, expects `code`; returns stderr.
    pub fn identify(&self, extra: &[&str], code: i32) -> String {
        let a = pmm()
            .arg("identify")
            .arg(self.path("campaign.json"))
            .arg("--out")
            .arg(self.path("out"))
            .args(extra)
            .assert()
            .code(code);
        String::from_utf8(a.get_output().stderr.clone()).unwrap()
    }

    /// Runs `identify --partial`, expects exit 3; returns stderr and the written
    /// derivatives.
    pub fn partial(&self) -> (String, serde_json::Map<String, Value>) {
        let stderr = self.identify(&["--partial"], 3);
        let file: Value = serde_json::from_str(
            &std::fs::read_to_string(self.path("out/bare.coefficients.json")).unwrap(),
        )
        .unwrap();
        (stderr, file["derivatives"].as_object().unwrap().clone())
    }

    /// Runs identify, expects exit 2, no output files; returns stderr.
    pub fn fails(&self) -> String {
        let out = self.path("out");
        let stderr = self.identify(&[], 2);
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "nothing is written on error"
        );
        stderr
    }
}

pub fn assert_has(s: &str, parts: &[&str]) {
    for p in parts {
        assert!(s.contains(p), "missing `{p}` in:\n{s}");
    }
}

/// The derivatives of the first group of a campaign's identification, by name.
pub fn derivatives(manifest: &std::path::Path) -> Vec<(String, f64)> {
    let c = pmm::ingest::read_campaign(manifest).unwrap_or_else(|e| panic!("{e:?}"));
    let r = pmm::identify::identify_campaign(&c, &pmm::identify::IdentifyOptions::default())
        .unwrap_or_else(|e| panic!("{e:?}"));
    r.groups[0]
        .derivatives
        .iter()
        .map(|d| (d.term.name(), d.nd))
        .collect()
}

/// Two derivative lists name the same terms with values within `rel` (relative to
/// the value, or to 1e-7 for values near zero).
pub fn assert_same(a: &[(String, f64)], b: &[(String, f64)], what: &str, rel: f64) {
    assert_eq!(a.len(), b.len(), "{what}");
    for ((na, va), (nb, vb)) in a.iter().zip(b) {
        assert_eq!(na, nb, "{what}");
        assert!(
            (va - vb).abs() <= rel * va.abs().max(1e-7),
            "{what} {na}: {va} vs {vb}"
        );
    }
}

/// The thesis's bow thruster (Tab. 4.11, λ = 0.68) 30 m forward of G on the bare OSV
/// hull, written by `pmm thruster tunnel` into `dir`; its path.
pub fn bow_thruster(dir: &Path) -> PathBuf {
    let bow = dir.join("bow.coefficients.json");
    pmm_ok([
        "thruster",
        "tunnel",
        "--diameter",
        "1.93",
        "--rate",
        "5.2917",
        "--lambda",
        "0.68",
        "--kt-line",
        "-0.6,0.98826",
        "--x",
        "30",
        "--ship",
        root()
            .join("fixtures/osv-sim/hull-bare.coefficients.json")
            .to_str()
            .unwrap(),
        "--out",
        bow.to_str().unwrap(),
    ]);
    bow
}

/// Every file below `dir` with its bytes, keyed by its path relative to `dir` (`/`
/// between names).
pub fn files_below(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}
