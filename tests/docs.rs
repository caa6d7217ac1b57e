//! Every `pmm` command that a page of `docs/` shows runs here, with the exit status and
//! the stable part of its output that the page shows. The pages' `console` blocks are
//! trycmd cases (`$ pmm …` lines, `? 4` for an exit status other than 0, `...` and `[..]`
//! for what varies), run in order in a scratch folder that sees the bundled `fixtures/`.
//! Commands written inline in the prose with real files (`pmm identify
//! fixtures/kvlcc2/campaign.json`) run too, and must end with exit 0.

mod common;

use common::{pmm, root};

/// The scratch checkout the pages' commands run in (`work/` of the returned folder):
/// `work/fixtures` links to the bundled fixtures and `shared` to `../shared` beside the
/// checkout, and every output path of a page (`--out id/`) lands in `work/`.
fn scratch() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("work");
    std::fs::create_dir(&work).unwrap();
    std::os::unix::fs::symlink(root().join("fixtures"), work.join("fixtures")).unwrap();
    std::os::unix::fs::symlink(root().join("../shared"), dir.path().join("shared")).unwrap();
    (dir, work)
}

#[test]
fn every_console_block_of_the_docs_runs_as_it_shows() {
    let (_dir, work) = scratch();
    // The cases inherit this process's folder (this test binary has no other test that
    // depends on it).
    std::env::set_current_dir(&work).unwrap();
    trycmd::TestCases::new()
        .register_bin("pmm", trycmd::cargo::cargo_bin("pmm"))
        .case(root().join("docs/*.md"));
}

/// The `pmm …` commands written inline (between backticks) in the pages' prose that
/// name real inputs (a file or a flag; no placeholder in capitals, no `[option]`, no `…`).
fn inline_commands() -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "md") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        for cited in text.split('`').skip(1).step_by(2) {
            let Some(rest) = cited.strip_prefix("pmm ") else {
                continue;
            };
            let words: Vec<String> = rest.split_whitespace().map(String::from).collect();
            // A command, not the name of one (`pmm thruster points`): it gives a file or
            // a flag.
            let runnable = words.iter().any(|w| w.starts_with('-') || w.contains('/'))
                && words.iter().all(|w| {
                    !w.contains(['[', '…', '|', '(', '<'])
                        && w != "..."
                        && !w.chars().any(|c| c.is_ascii_uppercase())
                });
            if runnable {
                out.push((name.clone(), words));
            }
        }
    }
    out
}

#[test]
fn every_inline_command_of_the_docs_runs() {
    let (_dir, work) = scratch();
    let commands = inline_commands();
    assert!(
        commands.len() >= 5,
        "the pages name {} runnable commands inline",
        commands.len()
    );
    for (page, args) in &commands {
        let a = pmm().current_dir(&work).args(args).assert();
        let out = a.get_output();
        assert!(
            out.status.success(),
            "docs/{page}: `pmm {}` exited with {:?}:\n{}",
            args.join(" "),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        common::rendered(String::from_utf8_lossy(&out.stderr).into_owned());
    }
}

/// The `$ pmm …` commands of the pages' `console` blocks, page by page in file order,
/// then the README's.
fn console_commands() -> Vec<(String, Vec<String>)> {
    let mut pages: Vec<std::path::PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    pages.sort();
    let mut out = Vec::new();
    for p in pages {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let mut inside = false;
        for line in std::fs::read_to_string(&p).unwrap().lines() {
            if line.starts_with("```") {
                inside = line.trim() == "```console";
                continue;
            }
            if let Some(cmd) = line.strip_prefix("$ pmm ").filter(|_| inside) {
                out.push((
                    name.clone(),
                    cmd.split_whitespace().map(String::from).collect(),
                ));
            }
        }
    }
    // And the README's, which it writes as `cargo run --release -- …`.
    for line in std::fs::read_to_string(root().join("README.md"))
        .unwrap()
        .lines()
    {
        if let Some(cmd) = line.strip_prefix("cargo run --release -- ") {
            out.push((
                "../README.md".into(),
                cmd.split_whitespace().map(String::from).collect(),
            ));
        }
    }
    out
}

/// Runs of `min` or more digits in `text` (a number printed with more digits than a
/// measured quantity carries), outside hex digests and commit hashes.
fn long_digit_runs(text: &str, min: usize) -> Vec<String> {
    text.split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| {
            let hex = w.len() >= 12
                && w.chars().all(|c| c.is_ascii_hexdigit())
                && w.chars().any(|c| c.is_ascii_alphabetic());
            !hex
        })
        .flat_map(|w| w.split(|c: char| !c.is_ascii_digit()))
        .filter(|d| d.len() >= min)
        .map(String::from)
        .collect()
}

#[test]
fn text_for_people_never_prints_eight_digits_or_more() {
    // Issue 40: every command the pages show, run as they show it; output meant for
    // machines (`--json`, `--format json|csv|latex`) is exact on purpose and left out.
    let (_dir, work) = scratch();
    let mut found = Vec::new();
    let commands = console_commands();
    assert!(commands.len() >= 25, "{} commands", commands.len());
    for (page, args) in commands {
        let machine = args
            .windows(2)
            .any(|w| w[0] == "--format" && matches!(w[1].as_str(), "json" | "csv" | "latex"))
            || args.iter().any(|a| a == "--json");
        let o = pmm().current_dir(&work).args(&args).output().unwrap();
        if machine {
            continue;
        }
        for stream in [&o.stdout, &o.stderr] {
            for line in String::from_utf8_lossy(stream).lines() {
                let runs = long_digit_runs(line, 8);
                if !runs.is_empty() {
                    found.push(format!("docs/{page}: pmm {}: {line}", args.join(" ")));
                }
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn long_digit_runs_are_found_and_digests_are_not() {
    assert_eq!(
        long_digit_runs("U = 0.5163977794943222 m/s", 8),
        ["5163977794943222"]
    );
    assert!(long_digit_runs("U = 0.5164 m/s, 1200 samples, 2026-12-23", 8).is_empty());
    let sha = "c836c5ddb0754849cfc2bd0c50d65bc8f1b7f1d57c42bc5cfd20cd737dea123b";
    assert!(long_digit_runs(&format!("commit {sha}"), 8).is_empty());
}
