//! Linear combinations of a record's channels (spec §2 `channels`, and `columns`
//! values that combine channels): terms `[+|-] [number *] name`, where a name with
//! spaces or operators goes in backticks (`` `Fy [N]` ``).
//!
//! A combination is parsed once ([`parse`]), then expanded against the manifest's
//! `channels` ([`expand`]) into a sum over the file's own columns: a channel defined in
//! terms of itself, directly or through others, is an error naming the circle.

use std::collections::BTreeMap;

/// A sum of named channels with coefficients, `Σ cᵢ · nameᵢ`, each name once.
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    /// The terms in the order first written.
    pub terms: Vec<(f64, String)>,
}

impl Combination {
    /// One name with coefficient 1.
    pub fn single(name: &str) -> Self {
        Combination {
            terms: vec![(1.0, name.to_string())],
        }
    }

    /// The names it reads.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.terms.iter().map(|(_, n)| n.as_str())
    }

    /// Adds `c · name`, merging a name already present.
    fn add(&mut self, c: f64, name: &str) {
        match self.terms.iter_mut().find(|(_, n)| n == name) {
            Some(t) => t.0 += c,
            None => self.terms.push((c, name.to_string())),
        }
    }
}

/// Whether a `columns` value outside a tank run is meant as a combination: it holds a
/// `*`, a backtick, or a `+`/`-` between spaces (a header such as `Fy-aft` or
/// `Force Y [ N ]` stays a name).
pub fn looks_combined(s: &str) -> bool {
    s.contains('*') || s.contains('`') || s.contains(" + ") || s.contains(" - ")
}

/// Why a channel combination cannot be read or expanded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{problem}")]
pub struct ExprError {
    /// What is wrong and where (the character, the circle, the unknown name).
    pub problem: String,
}

/// Parses `[+|-] [number *] name (± [number *] name)*`. The error says where and what.
///
/// # Errors
/// [`ExprError`] for text that is not a channel combination (where, and what was expected).
pub fn parse(text: &str) -> Result<Combination, ExprError> {
    parse_text(text).map_err(|problem| ExprError { problem })
}

/// [`parse`], its error a message.
fn parse_text(text: &str) -> Result<Combination, String> {
    let b: Vec<char> = text.chars().collect();
    let mut i = 0;
    let mut out = Combination { terms: Vec::new() };
    let skip = |i: &mut usize| {
        while *i < b.len() && b[*i].is_whitespace() {
            *i += 1;
        }
    };
    let mut first = true;
    loop {
        skip(&mut i);
        let mut sign = 1.0;
        match b.get(i) {
            Some('+') => i += 1,
            Some('-') => {
                sign = -1.0;
                i += 1
            }
            None if first => return Err("it is empty; write a channel name".into()),
            None => return Err("it ends after an operator; write the term that follows".into()),
            _ if !first => {
                return Err(format!(
                    "character {} (`{}`): expected + or - between terms",
                    i + 1,
                    b[i]
                ))
            }
            _ => {}
        }
        first = false;
        skip(&mut i);
        let mut coef = 1.0;
        if b.get(i).is_some_and(|c| c.is_ascii_digit() || *c == '.') {
            let start = i;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == '.'
                    || ((b[i] == 'e' || b[i] == 'E') && i > start)
                    || ((b[i] == '+' || b[i] == '-') && matches!(b[i - 1], 'e' | 'E')))
            {
                i += 1;
            }
            let num: String = b[start..i].iter().collect();
            coef = match num.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => return Err(format!("`{num}` (character {}) is not a number", start + 1)),
            };
            skip(&mut i);
            if b.get(i) != Some(&'*') {
                return Err(format!(
                    "character {}: expected `*` after the number {num} (a name that starts with a digit goes in backticks)",
                    i + 1
                ));
            }
            i += 1;
            skip(&mut i);
        }
        let name = read_name(&b, &mut i)?;
        out.add(sign * coef, &name);
        skip(&mut i);
        if i >= b.len() {
            return Ok(out);
        }
    }
}

/// A bare name (up to whitespace or an operator) or a backticked one.
fn read_name(b: &[char], i: &mut usize) -> Result<String, String> {
    match b.get(*i) {
        Some('`') => {
            let start = *i + 1;
            let Some(len) = b[start..].iter().position(|&c| c == '`') else {
                return Err(format!("the backtick at character {} is not closed", start));
            };
            *i = start + len + 1;
            let name: String = b[start..start + len].iter().collect();
            if name.is_empty() {
                return Err(format!("empty name in backticks at character {start}"));
            }
            Ok(name)
        }
        Some(c) if !matches!(c, '+' | '-' | '*') => {
            let start = *i;
            while *i < b.len() && !b[*i].is_whitespace() && !matches!(b[*i], '+' | '-' | '*' | '`')
            {
                *i += 1;
            }
            Ok(b[start..*i].iter().collect())
        }
        Some(c) => Err(format!(
            "character {} (`{c}`): expected a channel name",
            *i + 1
        )),
        None => Err("it ends where a channel name should follow".into()),
    }
}

/// `c` with every name that `defs` defines replaced by its definition, recursively,
/// so that only the file's own columns remain. A circle is an error that names it
/// (`a → b → a`).
///
/// # Errors
/// [`ExprError`] for a channel defined in terms of itself (the circle of names).
pub fn expand(
    c: &Combination,
    defs: &BTreeMap<String, Combination>,
) -> Result<Combination, ExprError> {
    expand_text(c, defs).map_err(|problem| ExprError { problem })
}

/// [`expand`], its error a message.
fn expand_text(
    c: &Combination,
    defs: &BTreeMap<String, Combination>,
) -> Result<Combination, String> {
    let mut out = Combination { terms: Vec::new() };
    let mut stack = Vec::new();
    expand_into(c, 1.0, defs, &mut stack, &mut out)?;
    Ok(out)
}

fn expand_into(
    c: &Combination,
    scale: f64,
    defs: &BTreeMap<String, Combination>,
    stack: &mut Vec<String>,
    out: &mut Combination,
) -> Result<(), String> {
    for (k, name) in &c.terms {
        match defs.get(name) {
            Some(def) => {
                if let Some(at) = stack.iter().position(|s| s == name) {
                    let mut circle: Vec<&str> = stack[at..].iter().map(String::as_str).collect();
                    circle.push(name);
                    return Err(format!(
                        "channel `{name}` is defined in terms of itself ({})",
                        circle.join(" → ")
                    ));
                }
                stack.push(name.clone());
                expand_into(def, scale * k, defs, stack, out)?;
                stack.pop();
            }
            None => out.add(scale * k, name),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{expand, looks_combined, parse, BTreeMap, Combination};

    #[test]
    fn grammar() {
        let c = parse("0.9981*ch2 + 0.0042*ch3").unwrap();
        assert_eq!(
            c.terms,
            vec![(0.9981, "ch2".into()), (0.0042, "ch3".into())]
        );
        let c = parse(" - 2.0 * `Fy aft [N]` -1e-3*x+x").unwrap();
        assert_eq!(
            c.terms,
            vec![(-2.0, "Fy aft [N]".into()), (1.0 - 1e-3, "x".into())]
        );
        assert_eq!(parse("-Fy").unwrap().terms, vec![(-1.0, "Fy".into())]);
        assert!(parse("g/ch 1")
            .unwrap_err()
            .problem
            .contains("expected + or -"));
        for bad in ["", "a +", "2 ch", "`a", "a * b", "1e*a", "``"] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        assert!(looks_combined("a + b") && !looks_combined("Fy-aft") && !looks_combined("-Fy"));
    }

    #[test]
    fn expansion_and_circles() {
        let mut defs = BTreeMap::new();
        defs.insert("f".to_string(), parse("2*a + b").unwrap());
        defs.insert("g".to_string(), parse("f - b").unwrap());
        let e = expand(&parse("g + 0.5*f").unwrap(), &defs).unwrap();
        assert_eq!(e.terms, vec![(3.0, "a".into()), (0.5, "b".into())]);
        defs.insert("a".to_string(), Combination::single("g"));
        let err = expand(&Combination::single("g"), &defs).unwrap_err();
        assert!(err.problem.contains("g → f → a → g"), "{err}");
    }
}
