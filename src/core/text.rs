//! Numbers and values in text meant for people: no `-0`, no 17-digit floats, no
//! exponent where a plain number reads better.

/// A number with `sig` significant digits for people: plain notation between 1e-4 and
/// 1e6, else `1.6e29`; trailing zeros dropped; never `-0`; `NaN`/`∞` spelled out.
///
/// ```
/// assert_eq!(pmm::core::text::num_sig(385.59999999999997, 4), "385.6");
/// assert_eq!(pmm::core::text::num_sig(-0.0, 4), "0");
/// assert_eq!(pmm::core::text::num_sig(1.6e29, 3), "1.6e29");
/// assert_eq!(pmm::core::text::num_sig(-0.00002, 3), "-2e-5");
/// ```
pub fn num_sig(x: f64, sig: usize) -> String {
    if x.is_nan() {
        return "not a number".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    let sig = sig.max(1);
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let mag = a.log10().floor() as i32;
        let decimals = (sig as i32 - 1 - mag).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = trim_zeros(&s);
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{:.*e}", sig - 1, x);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        format!("{}e{e}", trim_zeros(m))
    }
}

/// [`num_sig`] with 4 significant digits.
pub fn num(x: f64) -> String {
    num_sig(x, 4)
}

/// A number with a fixed count of decimals, without `-0` (`-0.000` reads `0.000`).
///
/// ```
/// assert_eq!(pmm::core::text::fixed(-0.0001, 3), "0.000");
/// assert_eq!(pmm::core::text::fixed(-1.23456, 2), "-1.23");
/// ```
pub fn fixed(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return num(x);
    }
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// An optional number for people: the number, or `–` when there is none.
pub fn opt(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "–".into(), |v| fixed(v, decimals))
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// The known word nearest to `word` (edit distance at most 2, or one a prefix of the
/// other), for "did you mean" hints.
///
/// ```
/// assert_eq!(pmm::core::text::nearest("unit", &["units", "omega"]), Some("units"));
/// assert_eq!(pmm::core::text::nearest("zzz", &["units", "omega"]), None);
/// ```
pub fn nearest<'a>(word: &str, known: &[&'a str]) -> Option<&'a str> {
    let w = word.to_lowercase();
    known
        .iter()
        .map(|k| (edit_distance(&w, &k.to_lowercase()), *k))
        .filter(|(d, k)| {
            *d <= 2.min(k.chars().count().saturating_sub(1)).max(1)
                || (w.len() >= 3
                    && (k.to_lowercase().starts_with(&w) || w.starts_with(&k.to_lowercase())))
        })
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// "`key`: unknown key; did you mean `near`?" or the list of known keys.
pub fn unknown_key(key: &str, known: &[&str]) -> String {
    match nearest(key, known) {
        Some(n) => format!("`{key}`: unknown key; did you mean `{n}`?"),
        None => format!(
            "`{key}`: unknown key; the known keys are {}",
            known
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An option of a front end, by its keyword (the Python package's name, `_` between
/// words: `mass`, `heading_period`), for a message. The library never spells a flag or
/// a keyword itself: it writes `⟨mass⟩`, and the front end that shows the message
/// renders it its own way, a flag or a keyword (`pmm::front::options::render`).
///
/// ```
/// assert_eq!(pmm::core::text::option("heading_period"), "⟨heading_period⟩");
/// ```
pub fn option(keyword: &str) -> String {
    debug_assert!(is_keyword(keyword), "{keyword}");
    format!("⟨{keyword}⟩")
}

/// An option given a number or a word: `⟨mass=-1⟩`. A switch is given `True` or
/// `False`: `⟨trim=False⟩`.
pub fn option_is(keyword: &str, value: impl std::fmt::Display) -> String {
    debug_assert!(is_keyword(keyword), "{keyword}");
    format!("⟨{keyword}={value}⟩")
}

/// An option given a text: `⟨thruster='bow=x'⟩`.
pub fn option_text(keyword: &str, value: impl std::fmt::Display) -> String {
    debug_assert!(is_keyword(keyword), "{keyword}");
    format!("⟨{keyword}='{value}'⟩")
}

/// A keyword of [`option`]: lower-case letters, digits and `_`.
pub fn is_keyword(word: &str) -> bool {
    !word.is_empty() && word.chars().all(is_keyword_char)
}

/// A character of a keyword ([`is_keyword`]).
pub fn is_keyword_char(c: char) -> bool {
    c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'
}

#[cfg(test)]
mod tests {

    use crate::core::text::{fixed, nearest, num, opt, unknown_key};
    #[test]
    fn numbers_read_as_people_write_them() {
        assert_eq!(num(103.3), "103.3");
        assert_eq!(num(4.911447621257983), "4.911");
        assert_eq!(num(-0.000000), "0");
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.5), "0.5");
        assert_eq!(num(1234567.0), "1.235e6");
        assert_eq!(num(f64::NAN), "not a number");
        assert_eq!(fixed(-0.0, 1), "0.0");
        assert_eq!(opt(None, 2), "–");
    }

    #[test]
    fn nearest_keys() {
        assert_eq!(nearest("speeed", &["speed", "omega"]), Some("speed"));
        assert_eq!(nearest("colums", &["columns", "units"]), Some("columns"));
        assert_eq!(nearest("x", &["u", "v"]), Some("u"));
        assert!(unknown_key("unit", &["units"]).contains("did you mean `units`"));
    }
}
