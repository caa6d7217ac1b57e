//! The figures a page quotes in its prose (issue 40: "every figure a docs page quotes is
//! produced by a command that a test runs, and the page shows that command's output").
//!
//! A figure is a number of three or more significant digits outside code (`6.51°`,
//! `37.4 s`, `1029.3 m`, `254 samples`; not a date, a year or a hash). Each one must be backed by one of:
//!
//! 1. the page's `console` blocks, which trycmd checks against what the command prints
//!    (the figure rounded to its decimals, as it stands, in thousands, in percent or
//!    × 1e5);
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
//! docs/speed.md and docs/robustness.md are left out: their figures are timings and
//! fuzzing counts, each with the command, the date and the machine that gave it, and no
//! second run prints the same digits.
//!
//! A table after `<!-- table from: python3 scripts/x.py PMM -->` is a script's output
//! (PMM: the `pmm` binary under test): the test runs the script and the table must be
//! its output, line for line.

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
    /// The tables after `<!-- table from: … -->`: the command's words and the table's
    /// lines.
    pub scripted: Vec<(Vec<String>, Vec<String>)>,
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
            scripted: Vec::new(),
        };
        let mut fence: Option<bool> = None;
        let mut paragraph = String::new();
        let mut table: Option<(Vec<String>, Vec<String>)> = None;
        for line in text.lines() {
            if let Some(cmd) = line
                .trim()
                .strip_prefix("<!-- table from: ")
                .and_then(|c| c.strip_suffix("-->"))
            {
                table = Some((
                    cmd.split_whitespace().map(String::from).collect(),
                    Vec::new(),
                ));
                continue;
            }
            if let Some((_, rows)) = table.as_mut().filter(|_| line.starts_with('|')) {
                rows.push(line.to_string());
                continue;
            }
            if let Some(done) = table.take_if(|(_, rows)| !rows.is_empty()) {
                page.scripted.push(done);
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
                    page.read_paragraph(&std::mem::take(&mut paragraph));
                }
                None => {
                    paragraph.push_str(line);
                    paragraph.push('\n');
                }
            }
        }
        page.read_paragraph(&paragraph);
        page.scripted
            .extend(table.filter(|(_, rows)| !rows.is_empty()));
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
                for word in part.split_whitespace().filter(|w| w.contains('/')) {
                    self.files
                        .push(word.trim_end_matches(['.', ',']).to_string());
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

/// Numbers of three or more significant digits in `text` (`1,000,000` read as one),
/// unsigned, with their context; dates, years, hashes and standards' numbers left out.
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
        loop {
            let at = chars.get(j).copied();
            let group = at == Some(',')
                && chars.len() >= j + 4
                && chars[j + 1..j + 4].iter().all(char::is_ascii_digit)
                && !chars.get(j + 4).is_some_and(char::is_ascii_digit);
            if at.is_some_and(|c| c.is_ascii_digit() || c == '.') || group {
                j += 1;
            } else {
                break;
            }
        }
        let mut word: String = chars[i..j].iter().filter(|c| **c != ',').collect();
        while word.ends_with('.') {
            word.pop();
            j -= 1;
        }
        let followed = chars.get(j).copied();
        let after = chars.get(j + 1).copied();
        let before = (i >= 2).then(|| (chars[i - 2], chars[i - 1]));
        // Parts of a date or a standard's number (2026-12-23, 7.5-02-06-02), words (2nd,
        // a hash), commit hashes with a leading zero and years are not figures.
        let joined = (followed == Some('-') && after.is_some_and(|c| c.is_ascii_digit()))
            || before.is_some_and(|(d, h)| h == '-' && d.is_ascii_digit());
        let integer = !word.contains('.');
        // `(672 lines)`: docs/architecture.md's size bounds, which the architecture test
        // reads and enforces.
        let bound = chars[j..].iter().take(7).collect::<String>() == " lines)";
        let year = integer && word.len() == 4 && ("1900".."2100").contains(&word.as_str());
        let hash = integer && word.len() > 1 && word.starts_with('0');
        let plain = word.matches('.').count() <= 1
            && !followed.is_some_and(char::is_alphanumeric)
            && !joined
            && !year
            && !hash
            && !bound;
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

/// Whether one of `values` shows as `figure` when rounded to its decimals (a whole-number
/// figure under 1000 only as a whole number), as it stands,
/// in thousands (a force in N quoted in kN), as a percentage or × 1e5 (a derivative in
/// the thesis's units).
pub fn rounds_to(values: &[f64], figure: &str) -> bool {
    let decimals = figure.split('.').nth(1).map_or(0, str::len);
    values.iter().any(|x| {
        [1.0, 1e-3, 1e2, 1e5].iter().any(|scale| {
            let v = x * scale;
            // A whole number (a count, 254 samples) must be one in the output; only a large
            // measure (1039 m) is quoted rounded to a whole number.
            let whole = decimals > 0 || *scale != 1.0 || v.fract() == 0.0 || v.abs() >= 1000.0;
            whole && format!("{v:.decimals$}") == figure
        })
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

/// Whether `text` holds `figure` as a number of its own (not inside a longer one).
pub fn has_token(text: &str, figure: &str) -> bool {
    let edge = |c: Option<char>| !c.is_some_and(|c| c.is_ascii_digit() || c == '.');
    text.match_indices(figure).any(|(at, _)| {
        edge(text[..at].chars().next_back()) && edge(text[at + figure.len()..].chars().next())
    })
}

/// Whether `text` holds a number that `figure` quotes to fewer digits (`18.6` of
/// `18.614`, `5.41` of `5.410`), or `figure` itself.
pub fn quotes(text: &str, figure: &str) -> bool {
    let edge = |c: Option<char>| !c.is_some_and(|c| c.is_ascii_digit() || c == '.');
    text.match_indices(figure).any(|(at, _)| {
        let rest = &text[at + figure.len()..];
        let more: String = rest.chars().take_while(char::is_ascii_digit).collect();
        let tail = rest[more.len()..].chars().next();
        edge(text[..at].chars().next_back())
            && edge(tail)
            && (more.is_empty() || figure.contains('.'))
    })
}

/// The figures of `page` that nothing backs.
pub fn unbacked(page: &Page, outputs: &str, published: &str, tests: &str) -> Vec<String> {
    let values = numbers(&format!("{outputs}\n{}", page.console));
    page.figures()
        .into_iter()
        .filter(|(f, _)| !(rounds_to(&values, f) || has_token(tests, f) || quotes(published, f)))
        .map(|(f, ctx)| format!("docs/{}: {f} in “…{ctx}…”", page.name))
        .collect()
}
