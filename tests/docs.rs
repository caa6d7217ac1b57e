//! Every `pmm` command that a page of `docs/` shows runs here, with the exit status and
//! the stable part of its output that the page shows. The pages' `console` blocks are
//! trycmd cases (`$ pmm …` lines, `? 4` for an exit status other than 0, `...` and `[..]`
//! for what varies), run in order in a scratch folder that sees the bundled `fixtures/`.
//! Commands written inline in the prose with real files (`pmm identify
//! fixtures/kvlcc2/campaign.json`) run too, and must end with exit 0; with the pages'
//! `<!-- figures: pmm … -->` commands they back the figures the prose quotes
//! (`docs_figures/`).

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

#[path = "docs_figures/mod.rs"]
mod docs_figures;

/// Every page of docs/, then the README.
fn figure_pages() -> Vec<docs_figures::Page> {
    let mut paths: Vec<(std::path::PathBuf, String)> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (p, name)
        })
        .collect();
    paths.sort();
    paths.push((root().join("README.md"), "../README.md".into()));
    paths
        .iter()
        .map(|(p, n)| docs_figures::Page::read(p, n))
        .collect()
}

#[test]
fn every_figure_a_page_quotes_is_backed_by_a_command_a_test_or_the_thesis() {
    let published = docs_figures::published(&root().join("../shared"));
    let inline = inline_commands();
    let console = console_commands();
    assert!(
        inline.len() >= 5,
        "the pages name {} runnable commands inline",
        inline.len()
    );
    let mut unbacked = Vec::new();
    let mut sources = 0;
    let pages = figure_pages();
    // The scripts' tables first: once checked, any page may quote them.
    let mut published = published;
    for page in &pages {
        for (cmd, rows) in &page.scripted {
            unbacked.extend(scripted_table(&page.name, cmd, rows));
            published.push_str(&rows.join("\n"));
        }
    }
    for page in pages {
        let (_dir, work) = scratch();
        let mut outputs = String::new();
        // The commands written inline must end with exit 0; a figure command may also end
        // with a result's status (3: not valid, 4: warnings).
        // The page's console commands (the README's `cargo run --release -- …` lines),
        // again, for the files they write: trycmd checks their status and output.
        let shown: Vec<(String, Vec<String>)> = console
            .iter()
            .filter(|(p, _)| *p == page.name)
            .cloned()
            .collect();
        let written = inline.iter().filter(|(p, _)| *p == page.name);
        let runs = written
            .map(|(_, a)| (a, "inline", &[0][..]))
            .chain(
                shown
                    .iter()
                    .map(|(_, a)| (a, "console", &[0, 1, 2, 3, 4][..])),
            )
            .chain(
                page.sources
                    .iter()
                    .map(|a| (a, "<!-- figures: -->", &[0, 3, 4][..])),
            );
        for (args, kind, allowed) in runs {
            sources += 1;
            let o = pmm().current_dir(&work).args(args).output().unwrap();
            assert!(
                o.status.code().is_some_and(|c| allowed.contains(&c)),
                "docs/{}: {kind} `pmm {}` exited with {:?}:\n{}",
                page.name,
                args.join(" "),
                o.status.code(),
                String::from_utf8_lossy(&o.stderr)
            );
            common::rendered(String::from_utf8_lossy(&o.stderr).into_owned());
            outputs.push_str(&String::from_utf8_lossy(&o.stdout));
            outputs.push_str(&String::from_utf8_lossy(&o.stderr));
        }
        outputs.push_str(&docs_figures::texts_below(&work));
        for f in &page.files {
            let p = root().join(f);
            if p.is_file() && p.metadata().is_ok_and(|m| m.len() < 2_000_000) {
                outputs.push_str(&std::fs::read_to_string(&p).unwrap_or_default());
            }
        }
        let mut tests = String::new();
        for (bin, filter) in &page.tests {
            let Some(text) = docs_figures::test_source(&root(), bin, filter.as_deref()) else {
                unbacked.push(format!(
                    "docs/{}: `cargo test --test {bin} {}` names no test",
                    page.name,
                    filter.as_deref().unwrap_or("")
                ));
                continue;
            };
            tests.push_str(&text);
        }
        // speed.md's and robustness.md's figures are timings and fuzzing counts (see
        // docs_figures/); their commands still run.
        if !["speed.md", "robustness.md"].contains(&page.name.as_str()) {
            unbacked.extend(docs_figures::unbacked(&page, &outputs, &published, &tests));
        }
    }
    assert!(sources >= 5, "{sources} figure commands");
    assert!(
        unbacked.is_empty(),
        "{} figure(s) that no console block, figure command, named test or published table \
         backs:\n{}",
        unbacked.len(),
        unbacked.join("\n")
    );
}

#[test]
fn figures_are_read_as_a_person_reads_them() {
    let f: Vec<String> = docs_figures::figures(
        "advance 594.9 m, Tab. 6.12, drift −6.86°, 2.5 %, v2, 0.0400 and 1.2.3, x1.234",
    )
    .into_iter()
    .map(|(f, _)| f)
    .collect();
    assert_eq!(f, ["594.9", "6.12", "6.86", "0.0400"]);
    let v = docs_figures::numbers("{\"drift_deg\": -6.8612, \"x\": 1.5e-3} 2026-12-24");
    assert!(docs_figures::rounds_to(&v, "6.86"));
    assert!(docs_figures::rounds_to(&v, "0.0015"));
    assert!(!docs_figures::rounds_to(&v, "6.87"));
    let v = docs_figures::numbers("254 failed, 254.7 m, 1039.4 m");
    assert!(docs_figures::rounds_to(&v, "254"));
    assert!(!docs_figures::rounds_to(&v, "255"));
    assert!(docs_figures::rounds_to(&v, "1039"));
    assert!(docs_figures::has_token("Tab. 6.12, 255 s", "255"));
    assert!(!docs_figures::has_token("12550 and 2.255", "255"));
    assert!(docs_figures::quotes("0,1.024,4.613,18.614", "18.6"));
    assert!(docs_figures::quotes("drift 5.410 deg", "5.41"));
    assert!(!docs_figures::quotes("118.614 and 2555", "18.6"));
    assert!(!docs_figures::quotes("2555", "255"));
}

/// Runs a page's `<!-- table from: … -->` command from the crate root (`PMM` is the
/// binary under test) and compares its output with the table the page shows.
fn scripted_table(page: &str, cmd: &[String], rows: &[String]) -> Vec<String> {
    let bin = trycmd::cargo::cargo_bin("pmm");
    let args: Vec<std::ffi::OsString> = cmd[1..]
        .iter()
        .map(|a| {
            if a == "PMM" {
                bin.clone().into_os_string()
            } else {
                a.into()
            }
        })
        .collect();
    let o = std::process::Command::new(&cmd[0])
        .args(&args)
        .current_dir(root())
        .output()
        .unwrap();
    let printed = String::from_utf8_lossy(&o.stdout);
    let printed: Vec<&str> = printed.lines().filter(|l| l.starts_with('|')).collect();
    if !o.status.success() || printed != rows {
        vec![format!(
            "docs/{page}: the table from `{}` is stale (exit {:?}); it prints:\n{}\n{}",
            cmd.join(" "),
            o.status.code(),
            printed.join("\n"),
            String::from_utf8_lossy(&o.stderr)
        )]
    } else {
        Vec::new()
    }
}
