//! Figures a person prefers (issue 19): the README's first command writes no tick label
//! with an exponent or a negative zero, and the track carries its marks.

use std::path::Path;

use crate::common::*;

/// The text elements of an SVG, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_string())
        })
        .collect()
}

#[test]
fn no_tick_label_of_the_readme_run_has_an_exponent_or_a_negative_zero() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    pmm()
        .args(["run", "fixtures/osv-both/campaign.json"])
        .args(README_RUN)
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .assert()
        .code(4);
    let files = files_with_extension(&out, "svg");
    assert!(files.len() > 10, "{} SVGs", files.len());
    let mut ticks = 0;
    for f in &files {
        let svg = std::fs::read_to_string(f).unwrap();
        for t in texts(&svg) {
            // A tick label: a number, in any notation.
            let numeric = !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_digit() || ".−-+eE ".contains(c))
                && t.chars().any(|c| c.is_ascii_digit());
            if !numeric {
                continue;
            }
            ticks += 1;
            for bad in ["e0", "e-", "e+", "E"] {
                assert!(!t.contains(bad), "{}: tick `{t}`", f.display());
            }
            let zero = t
                .trim_start_matches(['-', '−'])
                .chars()
                .all(|c| c == '0' || c == '.');
            assert!(
                !(zero && t.starts_with(['-', '−'])),
                "{}: tick `{t}`",
                f.display()
            );
        }
    }
    assert!(ticks > 100, "{ticks} tick labels");
}

#[test]
fn the_track_marks_advance_transfer_and_tactical_diameter() {
    let dir = tempfile::tempdir().unwrap();
    pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--rudder",
            "35",
            "--duration",
            "600",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(root())
        .assert()
        .success();
    let svg = std::fs::read_to_string(dir.path().join("track.svg")).unwrap();
    let t = texts(&svg).join("\n");
    assert_has(
        &t,
        &[
            "advance, transfer: 572 m, 420.3 m", // metrics.json: 420.3 m
            "tactical diameter: 1029 m",
            "steady circle: diameter 1111 m",
        ],
    );
}

#[test]
fn compare_of_two_sets_writes_the_bar_chart_and_the_curves() {
    let dir = tempfile::tempdir().unwrap();
    let err = stderr(
        &pmm()
            .args([
                "compare",
                "fixtures/osv-bare/truth.coefficients.json",
                "fixtures/osv-tunnel/truth.coefficients.json",
                "--out",
            ])
            .arg(dir.path())
            .current_dir(root())
            .assert()
            .success(),
    );
    for stem in ["force-changes", "curves-u", "curves-v", "curves-r"] {
        assert!(err.contains(&format!("{stem}.svg")), "{err}");
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        let t = texts(&svg).join("\n");
        if stem == "force-changes" {
            // The thruster's constant terms lead, and the threshold is drawn.
            assert_has(&t, &["N0", "Y0", "threshold 5 %"]);
        } else {
            assert_has(
                &t,
                &["A: OSV bare hull", "B: OSV with working tunnel propeller"],
            );
        }
    }
}

/// Runs pdflatex twice on `tex` in its folder; returns the page count of the PDF.
fn pdflatex(tex: &Path) -> usize {
    let dir = tex.parent().unwrap();
    let mut log = String::new();
    for _ in 0..2 {
        let out = std::process::Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error"])
            .arg(tex.file_name().unwrap())
            .current_dir(dir)
            .output()
            .expect("pdflatex (TeX Live's latex-recommended; .ci/run installs it)");
        log = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "pdflatex failed on {}:\n{log}",
            tex.display()
        );
    }
    let pages = log
        .split("Output written on ")
        .nth(1)
        .and_then(|s| s.split_once(" ("))
        .and_then(|(_, s)| s.split_once(" page"))
        .and_then(|(n, _)| n.parse().ok())
        .unwrap_or_else(|| panic!("no page count in:\n{log}"));
    pages
}

#[test]
fn report_tex_and_identify_latex_compile_with_pdflatex() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    pmm()
        .args(["run", "fixtures/osv-both/campaign.json"])
        .args(README_RUN)
        .args(["--format", "latex", "--out"])
        .arg(&out)
        .current_dir(root())
        .assert()
        .code(4);
    let report = std::fs::read_to_string(out.join("report.tex")).unwrap();
    assert!(
        report.starts_with("\\documentclass") && report.trim_end().ends_with("\\end{document}")
    );
    // Derivative names typeset as the thesis does, no raw Unicode.
    assert!(
        report.contains("$Y_{\\dot{v}vv}$") || report.contains("$Y_{\\dot{v}}$"),
        "names"
    );
    assert!(report.is_ascii(), "non-ASCII characters in report.tex");
    let pages = pdflatex(&out.join("report.tex"));
    assert!(pages >= 5, "{pages} pages");
    let fragments = std::fs::read_to_string(out.join("report-tables.tex")).unwrap();
    assert!(fragments.contains("\\toprule") && !fragments.contains("\\documentclass"));
    let id = pmm_ok([
        "identify",
        "fixtures/osv-both/campaign.json",
        "--format",
        "latex",
    ]);
    let tex = dir.path().join("identify.tex");
    std::fs::write(&tex, &id).unwrap();
    assert!(id.is_ascii());
    assert_eq!(pdflatex(&tex), 2);
}

/// `pmm run --pdf` prints the report with headless Chromium; its first page (read back
/// with mutool) carries the validity verdict and the headline numbers.
#[test]
fn run_pdf_has_the_verdict_and_the_headline_numbers_on_its_first_page() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    pmm()
        .args(["run", "fixtures/osv-both/campaign.json"])
        .args(README_RUN)
        .args(["--pdf", "--out"])
        .arg(&out)
        .current_dir(root())
        .assert()
        .code(4);
    let pdf = out.join("report.pdf");
    assert!(std::fs::read(&pdf).unwrap().starts_with(b"%PDF"));
    let text = std::process::Command::new("mutool")
        .args(["draw", "-F", "txt", "-o", "-"])
        .arg(&pdf)
        .arg("1")
        .output()
        .expect("mutool (Debian's mupdf-tools; .ci/run installs it)");
    let page1 = String::from_utf8_lossy(&text.stdout);
    assert_has(
        &page1,
        &[
            "Validity of the results",
            "simulate — NOT VALID: bare",
            "Headline numbers",
            "IMO MSC.137(76)",
            "1.09 pass",
            "Key derivatives",
            "-1977.3 ± 0.0",
        ],
    );
}
