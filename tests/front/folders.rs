//! Output folders published whole (issue 40): a new result replaces an earlier one
//! whole, a folder pmm did not write is refused, a killed or failing command leaves
//! the target as it was (`pmm verify` passes on it), stale staging folders are
//! removed, two runs at once leave one run's result.

use crate::common::root;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_pmm"))
}

/// `pmm ARGS` in the crate root, with `env` set.
fn pmm(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(bin());
    c.current_dir(root()).args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Asserts that `pmm verify dir` passes.
fn verified(dir: &Path) {
    let o = pmm(&["verify", dir.to_str().unwrap()], &[]);
    assert!(
        o.status.success(),
        "{}: {}{}",
        dir.display(),
        text(&o.stdout),
        text(&o.stderr)
    );
    assert!(
        text(&o.stdout).contains("all as written"),
        "{}",
        text(&o.stdout)
    );
}

/// The staging folders beside `target`.
fn staging_left(target: &Path) -> Vec<String> {
    let name = target.file_name().unwrap().to_string_lossy().into_owned();
    names(target.parent().unwrap())
        .into_iter()
        .filter(|n| n.starts_with(&format!(".{name}.pmm-")))
        .collect()
}

fn identify(campaign: &str, out: &Path) -> Output {
    pmm(
        &[
            "identify",
            campaign,
            "--out",
            out.to_str().unwrap(),
            "--format",
            "json",
        ],
        &[],
    )
}

/// A folder's `outputs.json` and the paths of its inputs.
fn record(out: &Path) -> (serde_json::Value, Vec<String>) {
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("outputs.json")).unwrap()).unwrap();
    let inputs = rec["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["path"].as_str().unwrap().to_string())
        .collect();
    (rec, inputs)
}

#[test]
fn a_new_result_replaces_the_old_one_whole_and_verifies() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    assert!(identify("fixtures/osv-both/campaign.json", &out)
        .status
        .success());
    assert!(names(&out).contains(&"tunnel.coefficients.json".to_string()));
    verified(&out);
    assert!(identify("fixtures/osv-bare/campaign.json", &out)
        .status
        .success());
    assert_eq!(
        names(&out),
        [
            "bare.coefficients.json",
            "bare.diagnostics.json",
            "outputs.json"
        ],
        "no file of the earlier run survives"
    );
    verified(&out);
    assert!(staging_left(&out).is_empty());
    // outputs.json names the command, the build, every input and every output.
    let (rec, inputs) = record(&out);
    assert_eq!(rec["command"][1], "identify");
    assert_eq!(rec["pmm"]["version"], env!("CARGO_PKG_VERSION"));
    assert!(inputs
        .iter()
        .any(|i| i == "fixtures/osv-bare/campaign.json"));
    assert!(
        inputs
            .iter()
            .any(|i| i == "fixtures/osv-bare/bare-sway-U2.csv"),
        "{inputs:?}"
    );
    let sha = &rec["outputs"][0]["sha256"];
    assert_eq!(sha.as_str().unwrap().len(), 64);
}

#[test]
fn verify_names_each_difference() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    assert!(identify("fixtures/osv-both/campaign.json", &out)
        .status
        .success());
    std::fs::remove_file(out.join("bare.diagnostics.json")).unwrap();
    let mut f = std::fs::read(out.join("tunnel.coefficients.json")).unwrap();
    f[10] ^= 1;
    std::fs::write(out.join("tunnel.coefficients.json"), f).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = pmm(&["verify", out.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(2));
    let s = text(&o.stdout);
    assert!(s.contains("bare.diagnostics.json: missing"), "{s}");
    assert!(s.contains("tunnel.coefficients.json: changed"), "{s}");
    assert!(s.contains("notes.txt: not written by the command"), "{s}");
    assert!(s.contains("3 differences"), "{s}");
    // A folder no pmm command wrote.
    let o = pmm(&["verify", t.path().to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("not a folder pmm published"));
}

#[test]
fn a_folder_pmm_did_not_write_is_refused_before_any_computation() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "my notes").unwrap();
    for args in [
        vec!["identify", "fixtures/osv-bare/campaign.json"],
        vec![
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--duration",
            "60",
        ],
        vec!["plot", "fixtures/osv-bare/campaign.json"],
    ] {
        let mut a = args.clone();
        a.extend(["--out", out.to_str().unwrap()]);
        let o = pmm(&a, &[]);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = text(&o.stderr);
        assert!(
            e.contains("holds 1 entry pmm did not write (notes.txt)") && e.contains("--force"),
            "{e}"
        );
        assert!(o.stdout.is_empty(), "nothing computed: {}", text(&o.stdout));
        assert_eq!(names(&out), ["notes.txt"]);
    }
    let o = pmm(
        &[
            "identify",
            "fixtures/osv-bare/campaign.json",
            "--out",
            out.to_str().unwrap(),
            "--force",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(!out.join("notes.txt").exists());
    verified(&out);
}

#[test]
fn a_folder_inside_a_published_one_may_be_replaced() {
    // `pmm run --out out/` writes out/identify/; the README then identifies into it.
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    assert!(identify("fixtures/osv-bare/campaign.json", &out)
        .status
        .success());
    let inner = out.join("inner");
    assert!(identify("fixtures/osv-bare/campaign.json", &inner)
        .status
        .success());
    // The outer record does not list inner/, which now holds its own record.
    let o = pmm(&["verify", out.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", text(&o.stdout));
    verified(&inner);
}

/// The pid of a process that has ended.
fn dead_pid() -> u32 {
    let mut c = Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}

#[test]
fn a_stale_staging_folder_is_removed_and_said() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    let stale = t.path().join(format!(".out.pmm-{}-0", dead_pid()));
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("half.json"), "{").unwrap();
    // Another target's staging folder is left alone.
    let other = t.path().join(format!(".outer.pmm-{}-0", dead_pid()));
    std::fs::create_dir(&other).unwrap();
    let o = identify("fixtures/osv-bare/campaign.json", &out);
    assert!(o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains("removed") && e.contains(".out.pmm-") && e.contains("killed"),
        "{e}"
    );
    assert!(!stale.exists());
    assert!(other.exists());
    verified(&out);
}

/// Every k up to the number of files `args` writes into `out` (with outputs.json): the
/// k-th write fails as a full disk would, and the target keeps the previous result.
fn fail_each_write(args: &[&str], out: &Path) {
    let mut full: Vec<&str> = args.to_vec();
    full.extend(["--out", out.to_str().unwrap()]);
    let ok = |o: &Output| o.status.code().is_some_and(|c| c == 0 || c == 4);
    let o = pmm(&full, &[]);
    assert!(ok(&o), "{}", text(&o.stderr));
    let before = std::fs::read(out.join("outputs.json")).unwrap();
    let rec: serde_json::Value = serde_json::from_slice(&before).unwrap();
    let files = rec["outputs"].as_array().unwrap().len() + 1;
    for k in 1..=files + 1 {
        let ks = k.to_string();
        let o = pmm(&full, &[("PMM_FAIL_AT_WRITE", &ks)]);
        let e = text(&o.stderr);
        if k <= files {
            assert!(!ok(&o), "k = {k} of {files}: the failure must show");
            assert!(e.contains("injected fault"), "k = {k}: {e}");
            assert!(!e.contains(".pmm-"), "messages name the target: {e}");
            assert_eq!(
                std::fs::read(out.join("outputs.json")).unwrap(),
                before,
                "k = {k}"
            );
        } else {
            assert!(ok(&o), "k = {k} is past the last write: {e}");
        }
        verified(out);
        assert!(staging_left(out).is_empty(), "k = {k}");
    }
}

/// `check(args, out)` with `out` in a fresh temporary folder.
fn in_temp(check: fn(&[&str], &Path), args: &[&str]) {
    let t = tempfile::tempdir().unwrap();
    check(args, &t.path().join("out"));
}

/// Both configurations of the OSV identified.
const IDENTIFY: [&str; 2] = ["identify", "fixtures/osv-both/campaign.json"];

/// The README's first command.
fn readme_run() -> Vec<&'static str> {
    let mut args = vec!["run", "fixtures/osv-tunnel/campaign.json"];
    args.extend(crate::common::README_RUN);
    args
}

#[test]
fn a_failing_write_leaves_the_previous_identification() {
    in_temp(fail_each_write, &IDENTIFY);
}

#[test]
fn a_failing_write_leaves_the_previous_uncertainty_study() {
    in_temp(fail_each_write, &UNCERTAINTY);
}

#[test]
fn a_failing_write_leaves_the_previous_pipeline_run() {
    in_temp(fail_each_write, &readme_run());
}

/// A short uncertainty study of the Mariner's turn.
const UNCERTAINTY: [&str; 12] = [
    "uncertainty",
    "fixtures/mariner/mariner.coefficients.json",
    "--assume-se",
    "0.05",
    "--rudder",
    "35",
    "--duration",
    "300",
    "--samples",
    "100",
    "--seed",
    "1",
];

#[test]
fn two_runs_at_once_leave_one_complete_result() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    for _ in 0..3 {
        let spawn = |campaign: &str| {
            Command::new(bin())
                .current_dir(root())
                .args(["identify", campaign, "--out", out.to_str().unwrap()])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        };
        let mut a = spawn("fixtures/osv-both/campaign.json");
        let mut b = spawn("fixtures/osv-bare/campaign.json");
        assert!(a.wait().unwrap().success());
        assert!(b.wait().unwrap().success());
        let n = names(&out);
        let both = n.contains(&"tunnel.coefficients.json".to_string());
        let expected: &[&str] = if both {
            &[
                "bare.coefficients.json",
                "bare.diagnostics.json",
                "outputs.json",
                "tunnel.coefficients.json",
                "tunnel.diagnostics.json",
            ]
        } else {
            &[
                "bare.coefficients.json",
                "bare.diagnostics.json",
                "outputs.json",
            ]
        };
        assert_eq!(n, expected);
        verified(&out);
        assert!(staging_left(&out).is_empty());
    }
}

/// Kills `args` (writing into `out`, which holds an earlier complete result) with
/// `signal` at 20 points over its wall time; after each the target is that result or
/// the new one, whole, and a final run removes what SIGKILL left.
fn kill_at_20_points(args: &[&str], out: &Path) {
    let mut full: Vec<&str> = args.to_vec();
    full.extend(["--out", out.to_str().unwrap()]);
    let started = Instant::now();
    let o = pmm(&full, &[]);
    let wall = started.elapsed();
    assert!(
        o.status.code().is_some_and(|c| c == 0 || c == 4),
        "{}",
        text(&o.stderr)
    );
    verified(out);
    let (mut interrupted, mut killed) = (0, 0);
    for i in 1..=20u32 {
        for signal in [libc::SIGKILL, libc::SIGINT] {
            let child = Command::new(bin())
                .current_dir(root())
                .args(&full)
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            std::thread::sleep(wall.mul_f64(f64::from(i) / 21.0));
            // SAFETY: the child's pid, alive or reaped below only.
            unsafe {
                libc::kill(child.id() as libc::pid_t, signal);
            }
            let o = child.wait_with_output().unwrap();
            let e = text(&o.stderr);
            use std::os::unix::process::ExitStatusExt;
            killed += usize::from(o.status.signal() == Some(libc::SIGKILL));
            if signal == libc::SIGINT && o.status.code() == Some(130) {
                interrupted += 1;
                assert!(
                    e.contains("interrupted: nothing written to")
                        || e.contains("already published in full"),
                    "{e}"
                );
            }
            assert!(!e.contains("panicked"), "{e}");
            if out.exists() {
                verified(out);
            }
        }
    }
    // The points land while the command runs (not all before its handler or after
    // its end), or the test would show nothing.
    assert!(
        interrupted >= 10 && killed >= 10,
        "{interrupted} interrupted, {killed} killed"
    );
    let o = pmm(&full, &[]);
    assert!(o.status.code().is_some_and(|c| c == 0 || c == 4));
    verified(out);
    assert!(staging_left(out).is_empty(), "{:?}", staging_left(out));
}

#[test]
fn sigkill_and_sigint_leave_identify_whole() {
    in_temp(kill_at_20_points, &IDENTIFY);
}

#[test]
fn sigkill_and_sigint_leave_uncertainty_whole() {
    in_temp(kill_at_20_points, &UNCERTAINTY);
}

#[test]
fn sigkill_and_sigint_leave_run_whole() {
    in_temp(kill_at_20_points, &readme_run());
}

#[test]
fn an_interrupt_says_nothing_was_written_and_exits_130() {
    interrupted_with(libc::SIGINT, 130);
}

#[test]
fn a_sigterm_says_nothing_was_written_and_exits_143() {
    interrupted_with(libc::SIGTERM, 143);
}

/// Sends `signal` to an uncertainty study while it computes: `status`, the message, no
/// folder and no staging left.
fn interrupted_with(signal: libc::c_int, status: i32) {
    // The uncertainty study of 4000 samples takes seconds: an interrupt at 0.5 s
    // lands while it computes.
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    let child = Command::new(bin())
        .current_dir(root())
        .args([
            "uncertainty",
            "fixtures/mariner/mariner.coefficients.json",
            "--assume-se",
            "0.05",
            "--samples",
            "4000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    // SAFETY: the child's pid.
    unsafe {
        libc::kill(child.id() as libc::pid_t, signal);
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(status), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains(&format!(
        "interrupted: nothing written to {}",
        out.display()
    )));
    assert!(!out.exists());
    assert!(staging_left(&out).is_empty());
}

/// A small tmpfs, unmounted when dropped (None unless this is Linux, as root, and the
/// mount works: in a container without the capability it does not).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        // SAFETY: geteuid has no preconditions.
        if !cfg!(target_os = "linux") || unsafe { libc::geteuid() } != 0 {
            return None;
        }
        std::fs::create_dir_all(at).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(at.to_path_buf()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_leaves_the_previous_result() {
    let t = tempfile::tempdir().unwrap();
    // Room for one configuration's files (about 125 kB), not for two beside them.
    let Some(fs) = Tmpfs::mount(&t.path().join("small"), "200k") else {
        eprintln!("skipped: mounting a tmpfs needs Linux and root");
        return;
    };
    let out = fs.0.join("out");
    assert!(identify("fixtures/osv-bare/campaign.json", &out)
        .status
        .success());
    let before = std::fs::read(out.join("outputs.json")).unwrap();
    let o = identify("fixtures/osv-both/campaign.json", &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(!e.contains(".pmm-"), "messages name the target: {e}");
    assert_eq!(std::fs::read(out.join("outputs.json")).unwrap(), before);
    verified(&out);
    assert!(staging_left(&out).is_empty());
    drop(fs);
}

#[test]
fn outputs_json_lists_every_file_a_manifest_names() {
    // A tank campaign: the records, and the zero readings before and after each run.
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    assert!(identify("fixtures/tank-pmm/campaign.json", &out)
        .status
        .success());
    let (_, inputs) = record(&out);
    for f in [
        "fixtures/tank-pmm/campaign.json",
        "fixtures/tank-pmm/bare-sway-yaw-1-U2.mat",
        "fixtures/tank-pmm/bare-sway-U2-zero-before.tdms",
        "fixtures/tank-pmm/bare-sway-yaw-2-U2-zero-after.mat",
    ] {
        assert!(inputs.iter().any(|i| i == f), "{f} not in {inputs:?}");
    }
    assert_eq!(inputs.len(), 16, "{inputs:?}");
}
