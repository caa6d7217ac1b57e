//! The figures a page quotes in its prose (issue 40: "every figure a docs page quotes is
//! produced by a command that a test runs, and the page shows that command's output").
//!
//! A figure is a decimal number of three or more significant digits outside code (`6.51°`,
//! `37.4 s`, `1029.3 m`). Each one must be backed by one of:
//!
//! 1. the page's `console` blocks, which trycmd checks against what the command prints
//!    (the figure rounded to its decimals, as it stands, in thousands or in percent);
//! 2. the commands the page names in `<!-- figures: pmm … -->` comments: the test runs
//!    them, and the figure must be one of the numbers they print or write (`metrics.json`,
//!    a CSV), rounded to the figure's decimals;
//! 3. a test the page names (`cargo test --test identify thruster::`): the figure must be
//!    written in that test's source, which asserts it;
//! 4. a file the page names in inline code (`fixtures/kvlcc2/mmg.coefficients.json`),
//!    read as the commands' outputs are;
//! 5. the thesis, its ERRATA or a reference table of `../shared/reference`: a quoted
//!    published value, which cannot go stale.
//!
//! docs/speed.md is left out: its figures are timings, each with the command, the date and
//! the machine that gave it, and no second run prints the same digits. So is a table
//! marked `<!-- figures: dated study -->`: the output of a study too long for a test
//! (docs/mmg.md's blind prediction, 500 draws per maneuver and model), whose text names
//! the script, the date, the commit and the machine.

use std::path::{Path, PathBuf};

/// One page read for its figures.
pub struct Page {
    pub name: String,
    /// The text outside code blocks, inline code, comments and link targets.
    pub prose: String,
    /// The text of the `console` blocks.
    pub console: String,
    /// The `<!-- figures: pmm … -->` commands, as words after `pmm`.
    pub sources: Vec<Vec<String>>,
    /// The `cargo test --test BIN [FILTER]` commands named in inline code.
    pub tests: Vec<(String, Option<String>)>,
    /// The files named in inline code (`fixtures/kvlcc2/mmg.coefficients.json`), as
    /// written.
    pub files: Vec<String>,
    /// How many tables are marked `<!-- figures: dated study -->`.
    pub dated: usize,
    /// How many of those follow a paragraph that does not name the script, the date
    /// (YYYY-MM-DD), the commit and the machine.
    pub undated: usize,
}

impl Page {
    pub fn read(path: &Path, name: &str) -> Page {
        let text = std::fs::read_to_string(path).unwrap();
        let mut page = Page {
            name: name.into(),
            prose: String::new(),
            console: String::new(),
            sources: Vec::new(),
            tests: Vec::new(),
            files: Vec::new(),
            dated: 0,
            undated: 0,
        };
        let mut fence: Option<bool> = None;
        let mut paragraph = String::new();
        let (mut dated, mut skipped) = (false, 0);
        let mut previous = String::new();
        for line in text.lines() {
            // A table after `<!-- figures: dated study -->` is a study's output that names
            // its script, date, commit and machine (too long for a test): left out.
            if line.contains("<!-- figures: dated study -->") {
                dated = true;
                page.dated += 1;
                if !names_its_run(&format!("{previous}{paragraph}")) {
                    page.undated += 1;
                }
            }
            if dated && line.starts_with('|') {
                skipped += 1;
                continue;
            }
            if skipped > 0 {
                (dated, skipped) = (false, 0);
            }
            if line.starts_with("```") {
                page.read_paragraph(&std::mem::take(&mut paragraph));
                fence = match fence {
                    None => Some(line.trim() == "```console"),
                    Some(_) => None,
                };
                continue;
            }
            match fence {
                Some(true) => {
                    page.console.push_str(line);
                    page.console.push('\n');
                }
                Some(false) => {}
                None if line.trim().is_empty() => {
                    if !paragraph.is_empty() {
                        previous = std::mem::take(&mut paragraph);
                        page.read_paragraph(&previous);
                    }
                }
                None => {
                    paragraph.push_str(line);
                    paragraph.push('\n');
                }
            }
        }
        page.read_paragraph(&paragraph);
        page
    }

    /// One paragraph of prose: inline code and comments may span its lines.
    fn read_paragraph(&mut self, text: &str) {
        let mut rest = text;
        while let Some(at) = rest.find("<!--") {
            self.prose.push_str(&rest[..at]);
            let end = rest[at..].find("-->").map_or(rest.len(), |e| at + e + 3);
            let comment = rest[at + 4..end.saturating_sub(3).max(at + 4)].trim();
            if let Some(cmd) = comment.strip_prefix("figures: pmm ") {
                self.sources
                    .push(cmd.split_whitespace().map(String::from).collect());
            }
            rest = &rest[end..];
        }
        for (i, part) in rest.split('`').enumerate() {
            if i % 2 == 1 {
                if !part.contains(char::is_whitespace) && part.contains('/') {
                    self.files
                        .push(part.trim_end_matches(['.', ',']).to_string());
                }
                let words: Vec<&str> = part.split_whitespace().collect();
                let at = words.iter().position(|w| *w == "--test");
                if let Some(at) = at.filter(|_| words.starts_with(&["cargo", "test"])) {
                    let bin = words.get(at + 1).unwrap_or(&"");
                    let filter = words
                        .get(at + 2)
                        .filter(|f| !f.starts_with('-'))
                        .map(|f| f.to_string());
                    self.tests.push((bin.to_string(), filter));
                }
                continue;
            }
            // Link targets (`](figures/x-1.2.png)`) are paths, not figures.
            let mut p = part;
            while let Some(at) = p.find("](") {
                self.prose.push_str(&p[..at]);
                p = &p[at..];
                p = p.find(')').map_or("", |e| &p[e + 1..]);
            }
            self.prose.push_str(p);
        }
        self.prose.push('\n');
    }

    /// The figures of the prose, each with a little of the text around it.
    pub fn figures(&self) -> Vec<(String, String)> {
        figures(&self.prose)
    }
}

/// Decimal numbers of three or more significant digits in `text`, unsigned, with their
/// context.
pub fn figures(text: &str) -> Vec<(String, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts = chars[i].is_ascii_digit()
            && (i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '.'));
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
            j += 1;
        }
        let mut word: String = chars[i..j].iter().collect();
        while word.ends_with('.') {
            word.pop();
        }
        let followed = chars.get(i + word.chars().count()).copied();
        let plain = word.matches('.').count() == 1 && !followed.is_some_and(char::is_alphanumeric);
        if plain && significant(&word) >= 3 {
            let a = i.saturating_sub(40);
            let b = (j + 15).min(chars.len());
            let ctx: String = chars[a..b].iter().collect();
            out.push((word, ctx.replace('\n', " ")));
        }
        i = j;
    }
    out
}

/// Whether `text` names a script (`scripts/`), a date (YYYY-MM-DD), a commit and the
/// machine's cores.
pub fn names_its_run(text: &str) -> bool {
    let b = text.as_bytes();
    let date = b.windows(10).any(|w| {
        w.iter().enumerate().all(|(i, c)| match i {
            4 | 7 => *c == b'-',
            _ => c.is_ascii_digit(),
        })
    });
    date && text.contains("scripts/") && text.contains("commit") && text.contains("cores")
}

fn significant(word: &str) -> usize {
    word.replace('.', "").trim_start_matches('0').len()
}

/// Every number in `text` (as a machine writes it: `-6.8612`, `1.2e-3`), unsigned.
pub fn numbers(text: &str) -> Vec<f64> {
    text.split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+')))
        .flat_map(|w| {
            w.split(['-', '+'])
                .map(str::to_string)
                .chain([w.to_string()])
        })
        .filter_map(|w| w.trim_matches(['-', '+', '.']).parse::<f64>().ok())
        .filter(|x| x.is_finite())
        .map(f64::abs)
        .collect()
}

/// Whether one of `values` shows as `figure` when rounded to its decimals, as it stands,
/// in thousands (a force in N quoted in kN) or as a percentage.
pub fn rounds_to(values: &[f64], figure: &str) -> bool {
    let decimals = figure.split('.').nth(1).map_or(0, str::len);
    values.iter().any(|x| {
        [1.0, 1e-3, 1e2]
            .iter()
            .any(|scale| format!("{:.decimals$}", x * scale) == figure)
    })
}

/// The text of every summary file below `dir` (not following links): JSON, Markdown,
/// text and HTML under 1 MB. CSV files (trajectories, samples, records) are left out:
/// among their thousands of values some number rounds to almost any figure.
pub fn texts_below(dir: &Path) -> String {
    let mut out = String::new();
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            let Ok(kind) = e.file_type() else { continue };
            if kind.is_dir() {
                stack.push(p);
            } else if kind.is_file()
                && e.metadata().is_ok_and(|m| m.len() < 1_000_000)
                && p.extension().is_some_and(|x| {
                    ["json", "md", "txt", "html", "tex"].contains(&x.to_str().unwrap_or(""))
                })
            {
                out.push_str(&std::fs::read_to_string(&p).unwrap_or_default());
                out.push('\n');
            }
        }
    }
    out
}

/// The published sources a figure may quote: the thesis, its ERRATA and the reference
/// tables (files under 300 kB: the free-running records are data, not quotable values).
pub fn published(shared: &Path) -> String {
    let mut out = std::fs::read_to_string(shared.join("seed/ERRATA.md")).unwrap_or_default();
    for e in std::fs::read_dir(shared.join("seed")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "txt") {
            out.push_str(&std::fs::read_to_string(e.path()).unwrap_or_default());
        }
    }
    let mut stack = vec![shared.join("reference")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if e.metadata().is_ok_and(|m| m.len() < 300_000) {
                out.push_str(&std::fs::read_to_string(&p).unwrap_or_default());
                out.push('\n');
            }
        }
    }
    out
}

/// The source of test binary `bin` (`tests/BIN.rs` or `tests/BIN/`), narrowed to the
/// file `filter`'s first path segment names when there is one (`thruster::` →
/// `tests/identify/thruster.rs`).
pub fn test_source(root: &Path, bin: &str, filter: Option<&str>) -> Option<String> {
    let single = root.join("tests").join(format!("{bin}.rs"));
    if single.is_file() {
        return std::fs::read_to_string(single).ok();
    }
    let dir = root.join("tests").join(bin);
    if !dir.join("main.rs").is_file() {
        return None;
    }
    let module = filter
        .and_then(|f| f.split("::").next())
        .map(|m| dir.join(format!("{m}.rs")))
        .filter(|p| p.is_file());
    let files: Vec<PathBuf> = match module {
        Some(p) => vec![p],
        None => std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "rs"))
            .collect(),
    };
    let text: String = files
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    if let Some(f) = filter {
        let name = f.rsplit("::").next().unwrap_or(f);
        if !name.is_empty() && !text.contains(name) {
            return None;
        }
    }
    Some(text)
}

/// The figures of `page` that nothing backs.
pub fn unbacked(page: &Page, outputs: &str, published: &str, tests: &str) -> Vec<String> {
    let values = numbers(&format!("{outputs}\n{}", page.console));
    page.figures()
        .into_iter()
        .filter(|(f, _)| {
            !(rounds_to(&values, f) || tests.contains(f.as_str()) || published.contains(f.as_str()))
        })
        .map(|(f, ctx)| format!("docs/{}: {f} in “…{ctx}…”", page.name))
        .collect()
}
