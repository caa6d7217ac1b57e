//! A record's header line and text: CSV header splitting, the units and aliases of
//! CFD headers, duplicate names, and the check that a CSV file is text the reader takes.

use crate::ingest::error::IngestError;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Opens a regular file (see [`crate::core::strict::regular_file`]): a folder, a pipe or a
/// device is refused before it is opened.
pub(super) fn open_file(path: &Path) -> std::io::Result<File> {
    crate::core::strict::regular_file(path)?;
    File::open(path)
}

/// The first header name that occurs twice, with its two 1-based positions.
pub fn duplicate_header(headers: &[String]) -> Option<(String, usize, usize)> {
    for (j, h) in headers.iter().enumerate() {
        if let Some(i) = headers[..j].iter().position(|g| g == h) {
            return Some((h.clone(), i + 1, j + 1));
        }
    }
    None
}

/// The column names of a CSV file's header line (a regular file; duplicates refused).
///
/// # Errors
/// [`IngestError::Table`] for a file that cannot be read or is not CSV text, with the line and fix.
pub fn read_headers(path: &Path) -> Result<Vec<String>, IngestError> {
    let table_err = |problem: String, fix: &str| IngestError::Table {
        path: path.into(),
        line: Some(1),
        column: None,
        value: None,
        problem,
        fix: fix.into(),
    };
    let h = first_line_headers(path).map_err(|e| {
        table_err(
            format!("cannot read: {}", crate::core::strict::io_text(&e)),
            "check the path",
        )
    })?;
    if let Some((n, i, j)) = duplicate_header(&h) {
        return Err(table_err(
            format!("the header names `{n}` twice (columns {i} and {j})"),
            "rename one of them",
        ));
    }
    Ok(h)
}

/// The header line of a text file, split into names (bounded: at most 1 MiB is read).
pub(super) fn first_line_headers(path: &Path) -> std::io::Result<Vec<String>> {
    use std::io::{BufRead, BufReader, Read};
    let f = open_file(path)?;
    let mut line = Vec::new();
    BufReader::new(f.take(1 << 20)).read_until(b'\n', &mut line)?;
    Ok(split_header(&String::from_utf8_lossy(&line)))
}

/// Splits a CSV header line into its names; a double-quoted name may hold commas
/// (`""` is a quote inside one).
pub fn split_header(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches(['\r', '\n']).chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    out
}

/// The unit a CFD export writes at the end of a column header: STAR-CCM+ `Label (unit)`,
/// CFX `Label [ unit ]`.
pub fn header_unit(h: &str) -> Option<String> {
    let h = h.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let Some(rest) = h.strip_suffix(close) {
            if let Some(i) = rest.rfind(open) {
                return Some(rest[i + 1..].trim().to_string());
            }
        }
    }
    None
}

/// The header without its unit.
pub(super) fn strip_unit(h: &str) -> &str {
    let h = h.trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if h.ends_with(close) {
            if let Some(i) = h.rfind(open) {
                return h[..i].trim();
            }
        }
    }
    h
}

/// The names a manifest may give for a CFD header: the header itself, the header
/// without its unit, and the monitor's own name (STAR-CCM+: before `:`; CFX: after the
/// category and its `,`).
pub fn header_aliases(h: &str) -> Vec<String> {
    let bare = strip_unit(h);
    let mut out = vec![h.trim().to_string(), bare.to_string()];
    if let Some((monitor, _)) = bare.split_once(':') {
        out.push(monitor.trim().to_string());
    }
    if let Some((_, name)) = bare.split_once(',') {
        out.push(name.trim().to_string());
    }
    out.dedup();
    out
}

/// The header a mapped name means: an exact header, else the one header with that
/// alias, else the one whose alias starts with the name (`Mz` for `Mz Monitor`).
/// `Err` holds the candidates when several match (empty when none does).
pub(super) fn resolve_header(wanted: &str, headers: &[String]) -> Result<String, Vec<String>> {
    if let Some(h) = headers.iter().find(|h| h.as_str() == wanted) {
        return Ok(h.clone());
    }
    for prefix in [false, true] {
        let matches = |a: &String| {
            if prefix {
                a.starts_with(wanted)
            } else {
                a == wanted
            }
        };
        let hits: Vec<&String> = headers
            .iter()
            .filter(|h| header_aliases(h).iter().any(matches))
            .collect();
        match hits.len() {
            0 => continue,
            1 => return Ok(hits[0].clone()),
            _ => return Err(hits.into_iter().cloned().collect()),
        }
    }
    Err(Vec::new())
}

/// Checks that a CSV file is text the CSV reader can take: UTF-8, no control
/// characters but tab, CR and LF (a CR only before an LF), and RFC 4180 quoting. Read in 1 MiB chunks, so a
/// large record costs one pass; that pass also returns the header line's names (its
/// first 1 MiB), so that the file is not opened again for them. The message says where
/// the first problem is.
pub(super) fn check_csv_text(path: &Path) -> Result<Vec<String>, CsvTextProblem> {
    csv_text(path).map_err(|problem| CsvTextProblem { problem })
}

/// Why a file is not a CSV text pmm reads: where the first problem is, and what it is.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{problem}")]
pub struct CsvTextProblem {
    /// The line and column, and what is wrong there, with the fix.
    pub problem: crate::core::problem::Problem,
}

fn csv_text(path: &Path) -> Result<Vec<String>, crate::core::problem::Problem> {
    let mut f = open_file(path).map_err(|e| crate::core::strict::io_text(&e))?;
    let mut buf = vec![0u8; 1 << 20];
    let (mut line, mut column) = (1usize, 0usize);
    let mut quoting = Quoting::FieldStart;
    let mut carry: Vec<u8> = Vec::new();
    let mut header = String::new();
    // A carriage return must end a line with the line feed after it: the CSV reader
    // takes a lone CR as part of a field (polars 0.55 panics on some such fields).
    let mut after_cr = false;
    loop {
        let n = f
            .read(&mut buf)
            .map_err(|e| crate::core::strict::io_text(&e))?;
        if n == 0 {
            break;
        }
        let mut chunk = std::mem::take(&mut carry);
        chunk.extend_from_slice(&buf[..n]);
        // Past the header, a chunk of plain ASCII (what numeric records are) needs no
        // UTF-8 check and cuts no character.
        let past_header = line > 1;
        if past_header {
            let mut scan = Scan {
                line,
                column,
                quoting,
                after_cr,
            };
            if scan.plain(&chunk) {
                (line, column, quoting, after_cr) =
                    (scan.line, scan.column, scan.quoting, scan.after_cr);
                continue;
            }
        }
        // A UTF-8 sequence cut at the chunk's end is carried over to the next one.
        let valid = match std::str::from_utf8(&chunk) {
            Ok(_) => chunk.len(),
            Err(e) if e.error_len().is_none() => e.valid_up_to(),
            Err(e) => {
                let before = &chunk[..e.valid_up_to()];
                let (l, c) = advance(line, column, before);
                return Err(crate::core::problem::Problem::new(
                    format!(
                        "line {l}, column {}: byte 0x{:02x} is not UTF-8 text",
                        c + 1,
                        chunk[e.valid_up_to()]
                    ),
                    "export the file as UTF-8 text",
                ));
            }
        };
        let text = std::str::from_utf8(&chunk[..valid]).expect("checked");
        // The header line char by char; the rest of the chunk by bytes when it is
        // plain ASCII without quotes (what numeric records are), else char by char.
        let cut = if line == 1 {
            text.find('\n').map_or(text.len(), |p| p + 1)
        } else {
            0
        };
        let mut scan = Scan {
            line,
            column,
            quoting,
            after_cr,
        };
        scan.chars(&text[..cut], &mut header)?;
        // (A chunk past the header was found not plain above: no second look.)
        if past_header || !scan.plain(&text.as_bytes()[cut..]) {
            scan.chars(&text[cut..], &mut header)?;
        }
        (line, column, quoting, after_cr) = (scan.line, scan.column, scan.quoting, scan.after_cr);
        carry = chunk[valid..].to_vec();
    }
    if !carry.is_empty() {
        return Err(crate::core::problem::Problem::new(
            format!("line {line}: the file ends inside a UTF-8 character"),
            "export the file as UTF-8 text",
        ));
    }
    if after_cr {
        return Err(lone_cr(line, column));
    }
    if quoting == Quoting::Quoted {
        return Err(crate::core::problem::Problem::new(
            "a double quote is not closed",
            "quote each quoted name or cell on both sides",
        ));
    }
    Ok(split_header(&header))
}

/// Where the CSV check is: line, column, quoting, and a carriage return just read.
struct Scan {
    line: usize,
    column: usize,
    quoting: Quoting,
    after_cr: bool,
}

fn lone_cr(line: usize, column: usize) -> crate::core::problem::Problem {
    crate::core::problem::Problem::new(
        format!(
            "line {line}, column {column}: a carriage return that is not followed by a line feed"
        ),
        "save the file with LF or CRLF line ends",
    )
}

impl Scan {
    /// Checks `text` char by char (RFC 4180 quoting, no control characters, no lone
    /// CR), keeping the first line in `header`.
    fn chars(
        &mut self,
        text: &str,
        header: &mut String,
    ) -> Result<(), crate::core::problem::Problem> {
        for ch in text.chars() {
            if self.after_cr && ch != '\n' {
                return Err(lone_cr(self.line, self.column));
            }
            self.after_cr = ch == '\r';
            let (next, bad_quote) = self.quoting.next(ch);
            self.quoting = next;
            if bad_quote {
                return Err(crate::core::problem::Problem::new(
                    format!(
                        "line {}, column {}: a double quote inside a field",
                        self.line,
                        self.column + 1
                    ),
                    "quote the whole field and double the quotes inside it (RFC 4180)",
                ));
            }
            if self.line == 1 && ch != '\n' && header.len() < 1 << 20 {
                header.push(ch);
            }
            match ch {
                '\n' => {
                    self.line += 1;
                    self.column = 0;
                    continue;
                }
                '\t' | '\r' => {}
                c if c.is_control() => {
                    return Err(crate::core::problem::Problem::new(
                        format!(
                            "line {}, column {}: the control character U+{:04X} is not CSV text",
                            self.line,
                            self.column + 1,
                            c as u32
                        ),
                        "export the file as plain text",
                    ))
                }
                _ => {}
            }
            self.column += 1;
        }
        Ok(())
    }

    /// The fast path: `bytes` that are printable ASCII without quotes, tabs, line feeds
    /// and CRLF pairs, outside a quoted field, break no rule; the position advances
    /// as `chars` would. False (nothing done) otherwise.
    fn plain(&mut self, bytes: &[u8]) -> bool {
        if self.after_cr || !matches!(self.quoting, Quoting::FieldStart | Quoting::Unquoted) {
            return false;
        }
        // Branch-free over blocks, so that the compiler vectorizes it: a byte is plain
        // when printable ASCII but the quote, or a line feed or tab; a carriage return
        // is plain only before a line feed, which the (rare) second pass checks.
        // The line feeds are counted in the same pass, by bytes within a block.
        let mut bad = false;
        let mut cr = false;
        let mut lines = 0usize;
        for block in bytes.chunks(64) {
            let (mut b_bad, mut b_cr, mut b_nl) = (false, false, 0u8);
            for &b in block {
                let printable = b.wrapping_sub(0x20) < 0x5f && b != b'"';
                b_bad |= !(printable | (b == b'\n') | (b == b'\t') | (b == b'\r'));
                b_cr |= b == b'\r';
                b_nl += u8::from(b == b'\n');
            }
            bad |= b_bad;
            cr |= b_cr;
            lines += usize::from(b_nl);
            if bad {
                break;
            }
        }
        let ok = !bad
            && (!cr
                || bytes
                    .iter()
                    .enumerate()
                    .all(|(i, &b)| b != b'\r' || bytes.get(i + 1) == Some(&b'\n')));
        if !ok || bytes.is_empty() {
            return ok;
        }
        match bytes.iter().rposition(|&b| b == b'\n') {
            Some(last) => {
                self.line += lines;
                self.column = bytes.len() - last - 1;
            }
            None => self.column += bytes.len(),
        }
        self.quoting = match bytes[bytes.len() - 1] {
            b',' | b'\n' | b'\r' => Quoting::FieldStart,
            _ => Quoting::Unquoted,
        };
        true
    }
}

/// Where the CSV check is inside a field.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Quoting {
    /// At the start of a field.
    FieldStart,
    /// Inside a field that did not start with a quote.
    Unquoted,
    /// Inside a quoted field.
    Quoted,
    /// Just after a quote inside a quoted field: a doubled quote or the field's end.
    QuoteInQuoted,
}

fn advance(mut line: usize, mut column: usize, bytes: &[u8]) -> (usize, usize) {
    for ch in String::from_utf8_lossy(bytes).chars() {
        if ch == '\n' {
            line += 1;
            column = 0;
        } else {
            column += 1;
        }
    }
    (line, column)
}

impl Quoting {
    /// RFC 4180 quoting: a quote opens a field only at its start, closes it right before
    /// a comma or a line end, and is doubled inside it; an unquoted field holds no
    /// quote. The state after `ch`, and whether `ch` breaks these rules (polars 0.55
    /// panics on some files that do).
    fn next(self, ch: char) -> (Quoting, bool) {
        match (self, ch) {
            (Quoting::FieldStart, '"') => (Quoting::Quoted, false),
            (Quoting::FieldStart | Quoting::Unquoted, ',') => (Quoting::FieldStart, false),
            (Quoting::FieldStart | Quoting::Unquoted, '\n' | '\r') => (Quoting::FieldStart, false),
            (Quoting::Unquoted, '"') => (self, true),
            (Quoting::FieldStart, _) => (Quoting::Unquoted, false),
            (Quoting::Unquoted, _) => (self, false),
            (Quoting::Quoted, '"') => (Quoting::QuoteInQuoted, false),
            (Quoting::Quoted, _) => (self, false),
            (Quoting::QuoteInQuoted, '"') => (Quoting::Quoted, false),
            (Quoting::QuoteInQuoted, ',' | '\n' | '\r') => (Quoting::FieldStart, false),
            (Quoting::QuoteInQuoted, _) => (self, true),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{check_csv_text, split_header, Quoting, Scan};
    use proptest::prelude::{prop, prop_assert_eq, proptest, ProptestConfig};

    /// The check done the naive way: the whole text char by char, in one piece.
    fn naive(text: &str) -> Result<Vec<String>, crate::core::problem::Problem> {
        let mut scan = Scan {
            line: 1,
            column: 0,
            quoting: Quoting::FieldStart,
            after_cr: false,
        };
        let mut header = String::new();
        scan.chars(text, &mut header)?;
        if scan.after_cr {
            return Err(super::lone_cr(scan.line, scan.column));
        }
        if scan.quoting == Quoting::Quoted {
            return Err(crate::core::problem::Problem::new(
                "a double quote is not closed",
                "quote each quoted name or cell on both sides",
            ));
        }
        Ok(split_header(&header))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// The chunked check with its byte fast path gives the naive check's answer,
        /// message and all, for a file of several 1 MiB chunks with a flaw (or none) at
        /// any place: a lone CR, a control character, a stray quote, a CRLF, a
        /// non-ASCII letter (whose bytes may straddle a chunk's end).
        #[test]
        fn the_chunked_check_is_the_naive_one(
            at in 0usize..2_300_000,
            flaw in prop::sample::select(vec!["", "\r", "\u{1}", "\"", "\r\n", "é", "ü\"x\"", "\"a,b\""]),
        ) {
            let mut text = String::from("time,X,Y,N\n");
            let mut i = 0u64;
            while text.len() < 2_400_000 {
                text.push_str(&format!("{}.25,{},-{}.5,7\n", i, i * 3, i % 97));
                i += 1;
            }
            let at = (at..).find(|k| text.is_char_boundary(*k)).unwrap();
            text.insert_str(at, flaw);
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("run.csv");
            std::fs::write(&path, &text).unwrap();
            prop_assert_eq!(check_csv_text(&path).map_err(|e| e.problem), naive(&text));
        }
    }
}
