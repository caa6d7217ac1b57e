//! The README a newcomer reads: at most 200 lines, and every `pmm` command it shows runs
//! here (in the order shown, outputs under a scratch folder) with the exit status and a
//! stable part of the output the text promises. The first command ends with exit 0 and
//! every stage valid; the bare-hull one with exit 4 and the reason.

use crate::common::{pmm, root};

/// The commands of the README's `sh` blocks that run pmm (`cargo run --release -- …`),
/// as argument lists.
fn readme_commands() -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in text.lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh" && !in_sh;
            continue;
        }
        if let Some(rest) = line
            .strip_prefix("cargo run --release -- ")
            .filter(|_| in_sh)
        {
            out.push(rest.split_whitespace().map(String::from).collect());
        }
    }
    out
}

#[test]
fn the_readme_is_short() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let n = text.lines().count();
    assert!(
        n <= 200,
        "README.md has {n} lines (at most 200; the reference is in docs/)"
    );
    // Every page of its table of contents exists.
    for link in text.split("](").skip(1) {
        let target = link.split(')').next().unwrap();
        if !target.starts_with("http") {
            assert!(
                root().join(target).exists(),
                "README links to {target}, which is missing"
            );
        }
    }
}

#[test]
fn every_command_of_the_readme_runs_as_it_says() {
    let scratch = tempfile::tempdir().unwrap();
    let commands = readme_commands();
    assert!(
        commands.len() >= 8,
        "the README shows {} pmm commands",
        commands.len()
    );
    for (i, args) in commands.iter().enumerate() {
        // Outputs (and inputs written by an earlier command) go under the scratch folder.
        let args: Vec<String> = args
            .iter()
            .map(|a| {
                if a.starts_with("out/") || a.starts_with("out-") {
                    scratch.path().join(a).to_string_lossy().into_owned()
                } else {
                    a.clone()
                }
            })
            .collect();
        let out = pmm().args(&args).current_dir(root()).output().unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        );
        let code = out.status.code();
        let shown = format!(
            "pmm {}\nstdout:\n{stdout}\nstderr:\n{stderr}",
            args.join(" ")
        );
        let (want_code, want_text): (i32, &[&str]) = match (i, args[0].as_str()) {
            // The first command: every stage valid.
            (0, "run") => (0, &["report: "]),
            (_, "run") => (4, &["NOT VALID", "report: "]),
            // On free-running records: the prior updated, the table, leave-one-out.
            (_, "identify") if args[1].contains("free-running") => (
                0,
                &[
                    "posterior ± se",
                    "mmg.rudder.neutral_deg",
                    "leave one record out",
                ],
            ),
            (_, "identify") => (0, &["nondimensional derivatives × 1e5", "Yvdot"]),
            (_, "validate") => (0, &["(measured / predicted)", "hsva-zigzag-20-05"]),
            (_, "inspect") => (0, &["format csv", "periods recorded"]),
            (_, "simulate") => (0, &["tactical diameter", "IMO MSC.137(76)"]),
            (_, "compare") => (
                0,
                &["derivatives ranked by the change of their force contribution"],
            ),
            (_, "sensitivity") => (0, &["original: advance/L"]),
            (_, "uncertainty") => (0, &["200 samples", "95 % band"]),
            (_, other) => panic!("the README shows `pmm {other}`; say here what it must print"),
        };
        assert_eq!(code, Some(want_code), "{shown}");
        for w in want_text {
            assert!(
                stdout.contains(w) || stderr.contains(w),
                "missing {w:?} in {shown}"
            );
        }
        if i == 0 {
            for line in stderr.lines().filter(|l| l.starts_with("  ")) {
                let status = line
                    .split_whitespace()
                    .nth(1)
                    .unwrap_or("")
                    .trim_end_matches(',');
                assert!(
                    status == "ok" || line.contains("skipped: the campaign has one configuration"),
                    "the first command's stage is not valid: {line}\n{shown}"
                );
            }
            assert!(!stderr.contains("NOT VALID"), "{shown}");
        }
    }
}
