//! Strict reading of the files people write: JSON without duplicate keys, unknown keys
//! named with the nearest known one, and only regular files inside the folder they
//! belong to.

use serde::de::{DeserializeOwned, Deserializer, MapAccess, SeqAccess, Visitor};
use std::path::{Component, Path, PathBuf};

/// A JSON text that is not what the reader expects: where and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct JsonProblem {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong and how to fix it.
    pub message: String,
}

impl JsonProblem {
    fn from_serde(e: &serde_json::Error) -> Self {
        JsonProblem {
            line: e.line(),
            column: e.column(),
            message: explain(&e.to_string()),
        }
    }
}

/// Serde's message without its position, with "did you mean" for an unknown field.
fn explain(msg: &str) -> String {
    let msg = match msg.rfind(" at line ") {
        Some(i) => &msg[..i],
        None => msg,
    };
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        if let Some((key, tail)) = rest.split_once('`') {
            let known: Vec<&str> = tail.split('`').skip(1).step_by(2).collect();
            return crate::core::text::unknown_key(key, &known);
        }
    }
    msg.to_string()
}

struct NoDuplicates;

impl<'de> Visitor<'de> for NoDuplicates {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }
    fn visit_none<E>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while seq.next_element_seed(Seed)?.is_some() {}
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                return Err(serde::de::Error::custom(
                    crate::core::problem::Problem::new(
                        format!("`{key}` is given twice in one object"),
                        "keep one (a reader would silently take either)",
                    ),
                ));
            }
            map.next_value_seed(Seed)?;
        }
        Ok(())
    }
}

struct Seed;

impl<'de> serde::de::DeserializeSeed<'de> for Seed {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(NoDuplicates)
    }
}

/// Checks that no JSON object in `text` has a key twice (nesting depth is bounded by
/// serde_json's recursion limit).
///
/// # Errors
/// [`JsonProblem`] with the line and column of the repeated key, or of the text that
/// is not JSON.
pub fn no_duplicate_keys(text: &str) -> Result<(), JsonProblem> {
    let mut de = serde_json::Deserializer::from_str(text);
    de.deserialize_any(NoDuplicates)
        .and_then(|()| de.end())
        .map_err(|e| JsonProblem::from_serde(&e))
}

/// Parses `text` as a `T` after [`no_duplicate_keys`]; an unknown field (with
/// `deny_unknown_fields`) is named with the nearest known one.
///
/// # Errors
/// [`JsonProblem`]: a repeated key, text that is not JSON, or JSON that is not a `T`
/// (a missing or unknown field, a value of the wrong type), with its line and column.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, JsonProblem> {
    no_duplicate_keys(text)?;
    serde_json::from_str(text).map_err(|e| JsonProblem::from_serde(&e))
}

/// Unknown keys of a JSON object: one message per key not in `known`.
pub fn unknown_keys(
    obj: &serde_json::Map<String, serde_json::Value>,
    known: &[&str],
) -> Vec<String> {
    obj.keys()
        .filter(|k| !known.contains(&k.as_str()))
        .map(|k| crate::core::text::unknown_key(k, known))
        .collect()
}

/// Refuses what is not a regular file (a folder, a FIFO, a device) before it is opened,
/// so that reading never blocks on a pipe.
///
/// # Errors
/// The file system's (a missing file), and `InvalidInput` for what is not a regular
/// file.
pub fn regular_file(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if meta.is_file() {
        Ok(())
    } else {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a pipe, socket or device)"
        };
        Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is {what}; name a file"),
        ))
    }
}

/// Reads a regular file to text (see [`regular_file`]).
///
/// # Errors
/// As [`regular_file`], and `InvalidData` for text that is not UTF-8.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    regular_file(path)?;
    std::fs::read_to_string(path)
}

/// An I/O error for people: the OS's words without "(os error N)".
pub fn io_text(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// Why `label` (a run id, a configuration) cannot name files, or None when it can:
/// pmm names files after these labels, so a `/` or `\\`, a `..`, a leading `.`, a
/// control character or an absolute form is refused where the label is read.
///
/// ```
/// use pmm::core::strict::name_problem;
/// assert_eq!(name_problem("sway-yaw-1-U2"), None);
/// assert_eq!(name_problem("U=2 m/s"), Some("holds a `/`"));
/// assert_eq!(name_problem(".hidden"), Some("starts with a `.`"));
/// ```
pub fn name_problem(label: &str) -> Option<&'static str> {
    if label.chars().any(char::is_control) {
        Some("holds a control character")
    } else if label.contains('/') {
        Some("holds a `/`")
    } else if label.contains('\\') {
        Some("holds a `\\`")
    } else if label.contains("..") {
        Some("holds `..`")
    } else if label.starts_with('.') {
        Some("starts with a `.`")
    } else if label.len() >= 2 && label.as_bytes()[1] == b':' {
        Some("is a drive path")
    } else {
        None
    }
}

/// `label` for a message: its control characters written as `\u{0}`.
pub fn visible(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_control() {
                format!("\\u{{{:x}}}", c as u32)
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// The fix for a label [`name_problem`] refuses.
pub const NAME_FIX: &str = "use letters, digits, spaces, `-`, `_`, `=` and inner dots (e.g. sway-yaw-1-U2); pmm names files after it";

/// A label from the data (a configuration, a run id) as one file name: letters, digits,
/// `-` and `_` are kept, a `.` is kept except at the start, and every other character
/// (a `/`, a `\\`, a space, an `=`, a `.` that would start the name) is written as `=`
/// and the two hex digits of each of its UTF-8 bytes. Different labels give different
/// names, none climbs out of its folder or names another one (`..` is `=2E.`), an empty
/// label is `=`, and the name needs no quoting in a Markdown link or a LaTeX
/// `\includegraphics` (where `%` would start a comment).
///
/// ```
/// use pmm::core::strict::file_stem;
/// assert_eq!(file_stem("tunnel-prop"), "tunnel-prop");
/// assert_eq!(file_stem("../escaped"), "=2E.=2Fescaped");
/// assert_eq!(file_stem("deg/s"), "deg=2Fs");
/// ```
pub fn file_stem(label: &str) -> String {
    if label.is_empty() {
        return "=".into();
    }
    let mut out = String::with_capacity(label.len());
    for (i, c) in label.chars().enumerate() {
        let kept = c.is_ascii_alphanumeric() || c == '-' || c == '_' || (c == '.' && i > 0);
        if kept {
            out.push(c);
        } else {
            let mut buf = [0u8; 4];
            for b in c.encode_utf8(&mut buf).bytes() {
                out.push_str(&format!("={b:02X}"));
            }
        }
    }
    out
}

/// `rel` joined to `dir`, or None when `rel` is absolute or climbs out of `dir` with
/// `..` (judged on the names, before any link is followed).
pub fn inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let p = Path::new(rel);
    let mut depth: i64 = 0;
    for c in p.components() {
        match c {
            Component::Prefix(_) | Component::RootDir => return None,
            Component::ParentDir => {
                depth -= 1;
                if depth < 0 {
                    return None;
                }
            }
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
        }
    }
    Some(dir.join(p))
}

/// A message for people: every " (os error N)" the OS appended removed.
///
/// ```
/// assert_eq!(pmm::core::strict::people("x: Is a directory (os error 21); fix"), "x: Is a directory; fix");
/// ```
pub fn people(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(i) = rest.find(" (os error ") {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 11..];
        match tail.find(')') {
            Some(j) if tail[..j].chars().all(|c| c.is_ascii_digit()) => rest = &tail[j + 1..],
            _ => {
                out.push_str(" (os error ");
                rest = tail;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {

    use crate::core::strict::{from_str, inside, io_text, no_duplicate_keys, Path, PathBuf};
    #[test]
    fn duplicate_keys_are_found_at_any_depth() {
        assert!(no_duplicate_keys(r#"{"a": 1, "b": {"c": 2, "d": 3}}"#).is_ok());
        let e = no_duplicate_keys("{\"a\": 1,\n \"b\": {\"c\": 2, \"c\": 3}}").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("`c` is given twice"), "{}", e.message);
        assert!(no_duplicate_keys(r#"[{"x": 1}, {"x": 1, "x": 2}]"#).is_err());
        assert!(no_duplicate_keys(r#"{"a": 1} trailing"#).is_err());
    }

    #[test]
    fn unknown_fields_suggest_the_nearest() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct S {
            units: String,
            omega: f64,
        }
        let e = from_str::<S>(r#"{"unit": "kN", "omega": 1}"#).unwrap_err();
        assert!(e.message.contains("did you mean `units`"), "{}", e.message);
    }

    #[test]
    fn paths_stay_inside() {
        let d = Path::new("/c");
        assert_eq!(inside(d, "a/b.csv"), Some(PathBuf::from("/c/a/b.csv")));
        assert_eq!(
            inside(d, "a/../b.csv"),
            Some(PathBuf::from("/c/a/../b.csv"))
        );
        assert_eq!(inside(d, "../../etc/passwd"), None);
        assert_eq!(inside(d, "a/../../x"), None);
        assert_eq!(inside(d, "/etc/passwd"), None);
    }

    #[test]
    fn io_text_drops_the_code() {
        let e = std::io::Error::from_raw_os_error(21);
        assert!(!io_text(&e).contains("os error"));
    }
}
