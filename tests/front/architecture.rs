//! The house's plan, checked: the floors that `docs/architecture.md` lists, arrows that
//! go down only (between floors and between the files of one folder), no cycle, no glob
//! import, every path and name the architecture page cites, and the size script measured
//! against a file whose sizes are known.
//!
//! An arrow is a path of the crate that a file names in code (comments and strings
//! excluded): a `use` line (`crate::`, `super::`, `self::`, or a child module), or a
//! `crate::…`, `super::…` or `self::…` path written inline. It points at the deepest module file that the path
//! names: `crate::ingest::records::X` at `ingest/records.rs`, `crate::ingest::X` at
//! `ingest/mod.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::common::root;

/// The text with comments, string and char literals blanked (newlines kept).
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        let after_ident = text[..i]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_');
        match skipped_len(rest, after_ident) {
            Some(n) => {
                out.extend(
                    rest[..n]
                        .chars()
                        .map(|c| if c == '\n' { '\n' } else { ' ' }),
                );
                i += n;
            }
            None => {
                let c = rest.chars().next().unwrap();
                out.push(c);
                i += c.len_utf8();
            }
        }
    }
    out
}

/// `code` with every `pub(in PATH)` made `pub`: a visibility names where an item may
/// be seen, not what the file uses.
fn without_visibility_paths(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    while let Some(i) = rest.find("pub(in ") {
        out.push_str(&rest[..i + 3]);
        rest = &rest[i..];
        rest = &rest[rest.find(')').map_or(rest.len(), |j| j + 1)..];
    }
    out.push_str(rest);
    out
}

#[test]
fn a_visibility_path_is_no_arrow() {
    assert_eq!(
        without_visibility_paths("pub(in crate::ingest) fn f() { crate::a::b(); }"),
        "pub fn f() { crate::a::b(); }"
    );
}

/// The length in bytes of the comment or the string or char literal that starts `s`,
/// if one does (`after_ident`: `s` follows a letter, so an `r` is no raw string).
fn skipped_len(s: &str, after_ident: bool) -> Option<usize> {
    if s.starts_with("//") {
        return Some(s.find('\n').unwrap_or(s.len()));
    }
    if s.starts_with("/*") {
        let (mut depth, mut j) = (1, 2);
        while j < s.len() && depth > 0 {
            if s[j..].starts_with("/*") {
                (depth, j) = (depth + 1, j + 2);
            } else if s[j..].starts_with("*/") {
                (depth, j) = (depth - 1, j + 2);
            } else {
                j += s[j..].chars().next().unwrap().len_utf8();
            }
        }
        return Some(j);
    }
    if !after_ident && s.starts_with('r') {
        let hashes = s[1..].bytes().take_while(|&c| c == b'#').count();
        if s[1 + hashes..].starts_with('"') {
            let close = format!("\"{}", "#".repeat(hashes));
            let start = 2 + hashes;
            return Some(
                s[start..]
                    .find(&close)
                    .map_or(s.len(), |k| start + k + close.len()),
            );
        }
    }
    if s.starts_with('"') {
        let b = s.as_bytes();
        let mut j = 1;
        while j < b.len() && b[j] != b'"' {
            j += if b[j] == b'\\' { 2 } else { 1 };
        }
        return Some((j + 1).min(b.len()));
    }
    // A char literal ('a', '\n', '\'', '\u{1F600}', '{'), not a lifetime ('a).
    let r = s.strip_prefix('\'')?;
    let body = if r.starts_with('\\') {
        r.get(2..)?.find('\'').map(|k| k + 2).filter(|&k| k <= 10)?
    } else {
        let n = r.chars().next()?.len_utf8();
        r[n..].starts_with('\'').then_some(n)?
    };
    Some(body + 2)
}

/// Every source file of `src/` (library only: `main.rs` and `cli/` are the binary) as
/// its module path (`ingest::records`, `ingest` for `ingest/mod.rs`, `` for lib.rs).
fn modules(src: &Path) -> BTreeMap<String, PathBuf> {
    let files = crate::common::files_with_extension(src, "rs");
    let mut out = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).unwrap().with_extension("");
        let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into()).collect();
        if parts.last().is_some_and(|s| s == "mod" || s == "lib") {
            parts.pop();
        }
        if parts.first().is_some_and(|s| s == "main" || s == "cli") {
            continue;
        }
        out.insert(parts.join("::"), f);
    }
    out
}

/// The paths of one `use` tree: `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e`.
fn expand_use(tree: &str) -> Vec<String> {
    // `X as Y` names X; then the spaces go.
    let words: Vec<&str> = tree.split_whitespace().collect();
    let mut kept = Vec::new();
    let mut i = 0;
    while i < words.len() {
        if words[i] == "as" && i + 1 < words.len() {
            let tail = words[i + 1].trim_start_matches(|c: char| c.is_alphanumeric() || c == '_');
            kept.push(tail);
            i += 2;
        } else {
            kept.push(words[i]);
            i += 1;
        }
    }
    let tree: String = kept.concat();
    fn go(prefix: &str, t: &str, out: &mut Vec<String>) {
        if let Some(open) = t.find('{') {
            let head = &t[..open];
            let inner = &t[open + 1..t.len() - 1];
            let mut depth = 0;
            let mut start = 0;
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        go(&format!("{prefix}{head}"), &inner[start..i], out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            if start < inner.len() {
                go(&format!("{prefix}{head}"), &inner[start..], out);
            }
        } else if !t.is_empty() {
            out.push(format!("{prefix}{t}"));
        }
    }
    let mut out = Vec::new();
    go("", &tree, &mut out);
    out
}

/// The crate paths a file names, each resolved to an absolute path (`ingest::records::X`).
fn named_paths(module: &str, code: &str, mods: &BTreeMap<String, PathBuf>) -> Vec<String> {
    let segs: Vec<&str> = if module.is_empty() {
        vec![]
    } else {
        module.split("::").collect()
    };
    let mut out = Vec::new();
    let resolve = |p: &str| -> Option<String> {
        let mut parts: Vec<&str> = p.split("::").filter(|s| !s.is_empty()).collect();
        let mut base: Vec<&str> = match parts.first() {
            Some(&"crate") => {
                parts.remove(0);
                vec![]
            }
            Some(&"super") => {
                let mut b = segs.clone();
                while parts.first() == Some(&"super") {
                    parts.remove(0);
                    b.pop();
                }
                b
            }
            Some(&"self") => {
                parts.remove(0);
                segs.clone()
            }
            Some(first) => {
                let child = [segs.as_slice(), &[*first]].concat().join("::");
                if mods.contains_key(&child) {
                    segs.clone()
                } else {
                    return None; // another crate
                }
            }
            None => return None,
        };
        base.extend(parts);
        Some(base.join("::"))
    };
    // `use` statements (possibly over several lines).
    let mut rest = code;
    while let Some(pos) = find_word(rest, "use") {
        let after = &rest[pos + 3..];
        let end = after.find(';').unwrap_or(after.len());
        for p in expand_use(&after[..end]) {
            if let Some(r) = resolve(&p) {
                out.push(r);
            }
        }
        rest = &after[end..];
    }
    // Inline `crate::`, `super::` and `self::` paths (`super::statics::X` in an
    // expression names `statics` as surely as a `use` line does).
    for start in ["crate::", "super::", "self::"] {
        let mut rest = code;
        while let Some(pos) = rest.find(start) {
            let b = rest.as_bytes();
            let before_ok = pos == 0
                || !(b[pos - 1].is_ascii_alphanumeric()
                    || b[pos - 1] == b'_'
                    || b[pos - 1] == b'$'
                    || b[pos - 1] == b':');
            let tail = &rest[pos..];
            let len = tail
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(tail.len());
            if before_ok {
                if let Some(r) = resolve(tail[..len].trim_end_matches(':')) {
                    out.push(r);
                }
            }
            rest = &rest[pos + len.max(start.len())..];
        }
    }
    out
}

/// Whether `w` stands in `s` not followed by a letter, digit or `_`
/// (`fn merge` is not found in `fn merged`).
fn has_word(s: &str, w: &str) -> bool {
    s.match_indices(w).any(|(i, _)| {
        !s[i + w.len()..]
            .chars()
            .next()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

fn find_word(s: &str, w: &str) -> Option<usize> {
    let b = s.as_bytes();
    let mut from = 0;
    while let Some(k) = s[from..].find(w) {
        let i = from + k;
        let ok_before = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        let j = i + w.len();
        let ok_after = j < b.len() && b[j].is_ascii_whitespace();
        if ok_before && ok_after {
            return Some(i);
        }
        from = j;
    }
    None
}

/// The deepest module that a resolved path names.
fn target(path: &str, mods: &BTreeMap<String, PathBuf>) -> String {
    let parts: Vec<&str> = path.split("::").collect();
    for n in (0..=parts.len()).rev() {
        let m = parts[..n].join("::");
        if mods.contains_key(&m) {
            return m;
        }
    }
    String::new()
}

/// The floors, bottom first, from the block after "## Floors" in docs/architecture.md:
/// one line a floor, its name in backticks first.
fn floors() -> Vec<String> {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let start = doc
        .find("## Floors")
        .expect("docs/architecture.md has a ## Floors section");
    let block = &doc[start..];
    let block = &block[..block[3..].find("\n## ").map_or(block.len(), |k| k + 3)];
    block
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(|s| s.trim_end_matches('/').to_string())
        .collect()
}

struct Graph {
    mods: BTreeMap<String, PathBuf>,
    edges: BTreeMap<String, BTreeSet<String>>,
}

fn graph() -> Graph {
    let src = root().join("src");
    let mods = modules(&src);
    let mut edges = BTreeMap::new();
    for (m, f) in &mods {
        let text = std::fs::read_to_string(f).unwrap();
        // Test modules may use anything of their own file; they are not arrows.
        let text = text.split("\n#[cfg(test)]").next().unwrap();
        let code = without_visibility_paths(&code_only(text));
        let mut to = BTreeSet::new();
        for p in named_paths(m, &code, &mods) {
            let t = target(&p, &mods);
            if &t != m && !t.is_empty() {
                to.insert(t);
            }
        }
        edges.insert(m.clone(), to);
    }
    Graph { mods, edges }
}

fn floor_of(m: &str) -> &str {
    m.split("::").next().unwrap()
}

#[test]
fn every_arrow_between_floors_points_down() {
    let fl = floors();
    assert!(
        fl.len() >= 8,
        "docs/architecture.md lists the floors: {fl:?}"
    );
    let g = graph();
    let rank = |m: &str| fl.iter().position(|f| f == floor_of(m));
    let mut bad = Vec::new();
    for (m, to) in &g.edges {
        if m.is_empty() {
            continue; // lib.rs declares the floors
        }
        let Some(a) = rank(m) else {
            bad.push(format!(
                "{m}: its floor `{}` is not in docs/architecture.md",
                floor_of(m)
            ));
            continue;
        };
        for t in to {
            match rank(t) {
                Some(b) if b <= a => {}
                Some(_) => bad.push(format!("{m} → {t} points up")),
                None if t.is_empty() => {}
                None => bad.push(format!("{m} → {t}: not a floor")),
            }
        }
    }
    assert!(
        bad.is_empty(),
        "arrows that break the floors:\n{}",
        bad.join("\n")
    );
}

/// Tarjan's strongly connected components: every component of more than one module is
/// a cycle.
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        e: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        n: usize,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        t.index.insert(v, t.n);
        t.low.insert(v, t.n);
        t.n += 1;
        t.stack.push(v);
        t.on.insert(v);
        if let Some(ws) = t.e.get(v) {
            for w in ws {
                let w = w.as_str();
                if !t.index.contains_key(w) {
                    visit(t, w);
                    let l = t.low[w].min(t.low[v]);
                    t.low.insert(v, l);
                } else if t.on.contains(w) {
                    let l = t.index[w].min(t.low[v]);
                    t.low.insert(v, l);
                }
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        e: edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        n: 0,
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// The backticked head of each `- ` item under the heading `section` of
/// docs/architecture.md, up to the next heading.
fn listed(section: &str) -> Vec<String> {
    list_items(section)
        .iter()
        .filter_map(|l| l.split('`').next())
        .map(String::from)
        .collect()
}

/// The list items (`- `…) of `section` of docs/architecture.md, each after its
/// opening backtick.
fn list_items(section: &str) -> Vec<String> {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    doc.lines()
        .skip_while(|l| !l.starts_with(section))
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .filter_map(|l| l.strip_prefix("- `"))
        .map(String::from)
        .collect()
}

/// The listed exceptions of `section` with the line count each names, `(948 lines)`.
fn listed_counts(section: &str) -> Vec<(String, usize)> {
    list_items(section)
        .iter()
        .filter_map(|l| {
            let (name, rest) = l.split_once('`')?;
            let n = rest.trim().strip_prefix('(')?.split_once(" lines)")?.0;
            Some((name.to_string(), n.parse().ok()?))
        })
        .collect()
}

/// No cycle crosses a folder, and inside folders only the circles that the
/// architecture page lists are left; a listed one that is gone must leave the list, so
/// the list only shrinks.
#[test]
fn no_module_imports_in_a_circle() {
    let g = graph();
    // The folders whose files still import each other in a circle.
    let listed = listed("## Circles left inside folders");
    let mut bad = Vec::new();
    let mut seen = BTreeSet::new();
    for comp in cycles(&g.edges) {
        // A circle inside one folder: every member is the folder's mod.rs or below it.
        let top = comp.iter().min_by_key(|x| x.len()).unwrap().clone();
        let inside = comp
            .iter()
            .all(|m| m == &top || m.starts_with(&format!("{top}::")));
        let arrows: Vec<String> = comp
            .iter()
            .flat_map(|a| {
                g.edges[a]
                    .iter()
                    .filter(|b| comp.contains(b))
                    .map(move |b| format!("  {a} → {b}"))
            })
            .collect();
        if inside && listed.contains(&top) {
            seen.insert(top);
        } else {
            bad.push(format!("{}:\n{}", comp.join(", "), arrows.join("\n")));
        }
    }
    for l in &listed {
        if !seen.contains(l) {
            bad.push(format!(
                "`{l}` has no circle left: take it off the list in docs/architecture.md"
            ));
        }
    }
    assert!(
        bad.is_empty(),
        "modules that import each other:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let mut e = BTreeMap::new();
    e.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    e.insert("b".to_string(), BTreeSet::from(["c".to_string()]));
    e.insert("c".to_string(), BTreeSet::from(["a".to_string()]));
    e.insert("d".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(
        cycles(&e),
        vec![vec!["a".to_string(), "b".into(), "c".into()]]
    );
    e.get_mut("c").unwrap().clear();
    assert!(cycles(&e).is_empty());
}

#[test]
fn paths_resolve_to_the_module_that_defines_them() {
    let mut mods = BTreeMap::new();
    for m in ["", "ingest", "ingest::records", "core", "core::text"] {
        mods.insert(m.to_string(), PathBuf::new());
    }
    let code = "use crate::core::text::{num, fixed};\nuse super::Campaign;\npub use records::{read, Row as R};\nfn f() { crate::core::text::num(1.0); }\n";
    let p = named_paths("ingest::records", code, &mods);
    assert!(p.contains(&"core::text::num".to_string()), "{p:?}");
    assert!(p.contains(&"ingest::Campaign".to_string()), "{p:?}");
    let p = named_paths("ingest", code, &mods);
    assert!(p.contains(&"ingest::records::read".to_string()), "{p:?}");
    assert_eq!(target("ingest::records::read", &mods), "ingest::records");
    assert_eq!(target("ingest::Campaign", &mods), "ingest");
    // Comments and strings are not arrows.
    let c = code_only("// use crate::x;\nlet s = \"crate::y\"; let c = '\"'; /* crate::z */");
    assert!(!c.contains("crate::"), "{c}");
    // An escaped quote closes where its literal does; a lifetime is code.
    let c = code_only("let q = '\\''; let s = \"crate::y\"; fn f<'a>(x: &'a str) {}");
    assert!(
        !c.contains("crate::") && c.contains("<'a>") && c.contains("&'a str"),
        "{c}"
    );
}

#[test]
fn no_glob_import_is_left_in_src() {
    let mut bad = Vec::new();
    let src = root().join("src");
    let mut all = modules(&src).into_values().collect::<Vec<_>>();
    // The binary's files, at any depth of `cli/`.
    all.extend(crate::common::files_with_extension(&src.join("cli"), "rs"));
    all.push(src.join("main.rs"));
    for f in all {
        let code = code_only(&std::fs::read_to_string(&f).unwrap());
        // Every `use` statement, over as many lines as it takes.
        let mut rest = code.as_str();
        while let Some(pos) = find_word(rest, "use") {
            let after = &rest[pos + 3..];
            let end = after.find(';').unwrap_or(after.len());
            if after[..end].contains('*') {
                let line = code.len() - rest.len() + pos;
                let line = code[..line].matches('\n').count() + 1;
                bad.push(format!("{}:{line}: use{};", f.display(), &after[..end]));
            }
            rest = &after[end..];
        }
    }
    assert!(bad.is_empty(), "glob imports:\n{}", bad.join("\n"));
}

/// Backticked `src/…` paths, `*.rs` files and `a::b` names of docs/architecture.md.
#[test]
fn every_path_and_name_the_architecture_page_cites_exists() {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let g = graph();
    let src = root().join("src");
    let all_code: String = g
        .mods
        .values()
        .chain([src.join("main.rs")].iter())
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let mut bad = Vec::new();
    for cited in doc.split('`').skip(1).step_by(2) {
        let c = cited.trim();
        if c.contains(' ') || c.is_empty() {
            continue;
        }
        if c.ends_with(".rs") || (c.ends_with('/') && !c.contains("::")) {
            let candidates = [root().join(c), src.join(c)];
            let bare = !c.contains('/') && g.mods.values().any(|p| p.ends_with(c));
            if !bare && !candidates.iter().any(|p| p.exists()) {
                bad.push(format!("path `{c}`"));
            }
        } else if c.contains("::")
            && c.chars()
                .all(|ch| ch.is_alphanumeric() || "_:{}, ".contains(ch))
        {
            for p in expand_use(c) {
                // The crate's own name, or `crate::`, stands for its root.
                let p = p
                    .strip_prefix("pmm::")
                    .or(p.strip_prefix("crate::"))
                    .unwrap_or(&p);
                if p.is_empty() {
                    continue;
                }
                let name = p.rsplit("::").next().unwrap();
                let defined = ["fn", "struct", "enum", "const", "static", "trait", "type", "mod"]
                    .iter()
                    .any(|kw| has_word(&all_code, &format!("{kw} {name}")))
                    // an enum variant or a struct field
                    || ["(", " {", ","].iter().any(|end| all_code.contains(&format!("    {name}{end}")));
                // Every segment before the name is a module or a type of the crate.
                let module = p.rsplit_once("::").map(|(m, _)| m).unwrap_or("");
                let module_ok = module.split("::").filter(|s| !s.is_empty()).all(|seg| {
                    g.mods.keys().any(|k| k.rsplit("::").next() == Some(seg))
                        || ["struct", "enum", "trait"]
                            .iter()
                            .any(|kw| has_word(&all_code, &format!("{kw} {seg}")))
                });
                if !defined || !module_ok {
                    bad.push(format!("name `{p}`"));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "docs/architecture.md cites what does not exist:\n{}",
        bad.join("\n")
    );
}

/// The size script, on a file whose functions' sizes were counted by hand: a generic
/// function with a `where` clause, a signature over several lines, braces in strings,
/// char literals and comments, a trait method without a body, a nested function.
#[test]
fn the_size_script_measures_a_known_file() {
    let out = std::process::Command::new("python3")
        .arg(root().join("scripts/function-lengths.py"))
        .arg("--file")
        .arg(root().join("tests/data/function-lengths.rs"))
        .output()
        .expect("python3 runs the size script");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = String::from_utf8(out.stdout).unwrap();
    let want =
        "5 3 plain\n10 9 generic\n7 19 braces_in_text\n6 27 outer\n3 28 inner\n3 35 provided\n";
    assert_eq!(got, want);
}

#[test]
fn functions_and_files_stay_within_their_bounds() {
    let out = std::process::Command::new("python3")
        .current_dir(root())
        .args(["scripts/function-lengths.py", "100000"])
        .output()
        .expect("python3 runs the size script");
    let text = String::from_utf8(out.stdout).unwrap();
    let exceptions = listed("## Sizes");
    let (funcs, files) = text.split_once("\n\n").unwrap();
    let mut bad = Vec::new();
    // The exceptions still over their bound: the list only shrinks.
    let mut over: Vec<String> = Vec::new();
    for l in funcs.lines() {
        let (n, what) = l.trim().split_once("  ").unwrap();
        let n: usize = n.trim().parse().unwrap();
        let name = what.split_whitespace().last().unwrap();
        let file = what.split(':').next().unwrap();
        let key = format!("{file} {name}");
        if n > 100 && !exceptions.contains(&key) {
            bad.push(format!("{n} lines: {what}"));
        }
        if n > 100 {
            over.push(key);
        }
    }
    let counts = listed_counts("## Sizes");
    for l in files.lines() {
        let (n, file) = l.trim().split_once("  ").unwrap();
        let n: usize = n.trim().parse().unwrap();
        if n > 600 && !exceptions.iter().any(|e| e == file.trim()) {
            bad.push(format!("{n} lines: {file}"));
        }
        if let Some((_, listed)) = counts.iter().find(|(e, _)| e == file.trim()) {
            if n > *listed {
                bad.push(format!(
                    "{file} has grown to {n} lines, past the {listed} listed: split it, or move code out"
                ));
            }
        }
        if n > 600 {
            over.push(file.trim().to_string());
        }
    }
    for e in &exceptions {
        if !over.contains(e) {
            bad.push(format!(
                "{e} is within its bound now: take it off the list in docs/architecture.md"
            ));
        }
    }
    assert!(
        bad.is_empty(),
        "over the bounds (functions 100, files 600):\n{}",
        bad.join("\n")
    );
}

/// A planted upward import and a planted circle, written only as inline paths (no
/// `use` line), are both found: the rules hold for every way a file names a module.
#[test]
fn inline_paths_are_arrows_a_planted_upward_one_and_a_circle_caught() {
    let mut mods = BTreeMap::new();
    for m in [
        "",
        "core",
        "core::text",
        "ingest",
        "ingest::statics",
        "ingest::mmg_tests",
        "pipeline",
    ] {
        mods.insert(m.to_string(), PathBuf::from(m));
    }
    // Upward: the ground floor names the top floor in an expression.
    let up = code_only("pub fn f() -> u8 { crate::pipeline::run(); 1 }");
    let to: Vec<String> = named_paths("core::text", &up, &mods)
        .iter()
        .map(|p| target(p, &mods))
        .collect();
    assert_eq!(to, ["pipeline"]);
    let rank = |m: &str| {
        ["core", "ingest", "pipeline"]
            .iter()
            .position(|f| *f == floor_of(m))
    };
    assert!(
        rank(&to[0]) > rank("core::text"),
        "the planted arrow points up"
    );
    // A circle: statics → mmg_tests by `super::`, mmg_tests → statics by `self::`'s parent.
    let a = code_only("fn g() { let t = super::mmg_tests::MmgTests::default(); }");
    let b = code_only("fn h() { super::super::ingest::statics::read(); }");
    let mut edges = BTreeMap::new();
    for (m, code) in [("ingest::statics", &a), ("ingest::mmg_tests", &b)] {
        let to: BTreeSet<String> = named_paths(m, code, &mods)
            .iter()
            .map(|p| target(p, &mods))
            .filter(|t| t != m)
            .collect();
        edges.insert(m.to_string(), to);
    }
    assert_eq!(
        cycles(&edges),
        vec![vec![
            "ingest::mmg_tests".to_string(),
            "ingest::statics".into()
        ]]
    );
    // `pub(super)` is a visibility, not a path; `a::super::b` is not this crate's.
    let vis = code_only("pub(super) fn k() {} fn m() { x::super::y(); }");
    assert!(named_paths("ingest::statics", &vis, &mods).is_empty());
}

/// Public fallible functions (`pub fn … -> Result<…>`) of the library, per top folder of
/// `src/`, whose doc comment has no `# Errors` section.
fn undocumented_errors() -> BTreeMap<String, Vec<String>> {
    let src = root().join("src");
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for f in crate::common::files_with_extension(&src, "rs") {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let top = rel
            .split('/')
            .next()
            .unwrap()
            .trim_end_matches(".rs")
            .to_string();
        if top == "cli" || top == "main" {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(rest) = line.trim_start().strip_prefix("pub fn ") else {
                continue;
            };
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let mut sig = String::new();
            for l in &lines[i..(i + 15).min(lines.len())] {
                sig.push_str(l);
                if l.contains('{') || l.trim_end().ends_with(';') {
                    break;
                }
            }
            let head = sig.split('{').next().unwrap_or("");
            if !head.contains("Result<") {
                continue;
            }
            let documented = lines[..i]
                .iter()
                .rev()
                .take_while(|l| {
                    let t = l.trim_start();
                    t.starts_with("///") || t.starts_with("#[")
                })
                .any(|l| l.contains("# Errors"));
            if !documented {
                out.entry(top.clone())
                    .or_default()
                    .push(format!("{rel}:{} {name}", i + 1));
            }
        }
    }
    out
}

/// Every public fallible function says in `# Errors` when it fails (every folder is
/// done: the allowances that shrank to this are gone).
#[test]
fn public_fallible_functions_say_when_they_fail() {
    let found = undocumented_errors();
    let bad: Vec<String> = found
        .iter()
        .map(|(top, fns)| {
            format!(
                "{top}: {} public fallible functions without `# Errors`:\n  {}",
                fns.len(),
                fns.join("\n  ")
            )
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The `; fix: ` texts of `src` outside doc comments that are not the structured
/// `fix: {fix}` of a message (file:line and the line).
fn hand_written_fixes(src: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for (_, path) in modules(src) {
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            let mut rest = line;
            while let Some(k) = rest.find("; fix: ") {
                let after = &rest[k + "; fix: ".len()..];
                if !after.starts_with("{fix}") {
                    found.push(format!("{}:{}: {}", path.display(), i + 1, line.trim()));
                    break;
                }
                rest = after;
            }
        }
    }
    found
}

/// Errors carry their fix as data (issue 39): a `fix` field, a `Problem { what, fix }`
/// or the error's own `fix()`, written into the message only as `fix: {fix}`. A planted
/// message with its fix in the text is found.
#[test]
fn every_fix_is_data_not_text() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = hand_written_fixes(&src);
    assert!(
        found.is_empty(),
        "fixes written into a message's text:\n{}",
        found.join("\n")
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("lib.rs"),
        "/// a doc line may show one; fix: do this\nfn f() -> String { format!(\"bad; fix: do this\") }\n#[error(\"{x}; fix: {fix}\", fix = self.fix_text())]\n",
    )
    .unwrap();
    let planted = hand_written_fixes(dir.path());
    assert_eq!(planted.len(), 1, "{planted:?}");
    assert!(planted[0].contains("lib.rs:2"), "{planted:?}");
}
