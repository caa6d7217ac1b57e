//! The options as each front end spells them. Library messages name an option by its
//! keyword between angle brackets ([`crate::core::text::option`]: `⟨mass=-1⟩`,
//! `⟨trim=False⟩`, `⟨thruster='bow=x'⟩`); [`render`] turns them into the command line's
//! flags (`--mass -1`, `--no-trim`, ``--thruster `bow=x` ``) or the Python package's
//! keywords (`mass=-1`, `trim=False`, `thruster='bow=x'`). A flag is its keyword with
//! `-` for `_`; a switch given `False` is the flag `--no-…`, given `True` the flag
//! alone.
//!
//! ```
//! use pmm::front::options::{render, Front};
//! let m = "no equilibrium; fix: start at u = U0 (⟨trim=False⟩), or give ⟨mass=-1⟩";
//! assert_eq!(render(m, Front::Flags), "no equilibrium; fix: start at u = U0 (--no-trim), or give --mass -1");
//! assert_eq!(render(m, Front::Keywords), "no equilibrium; fix: start at u = U0 (trim=False), or give mass=-1");
//! ```

use crate::core::text::is_keyword_char;

/// How a front end names its options in messages: `pmm`'s flags or the Python
/// package's keywords (the same options, spelled each front end's way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Front {
    /// The command line's flags: `--mass -1`, `--no-trim`.
    #[default]
    Flags,
    /// The Python package's keywords: `mass=-1`, `trim=False`.
    Keywords,
}

/// The simulator's options (`pmm.simulate`'s keywords, `pmm simulate`'s flags), in the
/// order `pmm simulate --help` lists them: each keyword and whether its flag is the
/// switch `--no-…` (the keyword set to `False`).
pub const OPTIONS: &[(&str, bool)] = &[
    ("maneuver", false),
    ("rudder", false),
    ("heading", false),
    ("heading_period", false),
    ("side", false),
    ("rudder_step", false),
    ("hold", false),
    ("commands", false),
    ("step", false),
    ("output_step", false),
    ("duration", false),
    ("integrator", false),
    ("rtol", false),
    ("atol", false),
    ("trim", true),
    ("initial", false),
    ("max_rudder", false),
    ("rudder_rate", false),
    ("rudder_lag", false),
    ("corrector", true),
    ("crossflow", false),
    ("thruster", false),
    ("tunnel", false),
    ("ship", false),
    ("mass", false),
    ("izz", false),
    ("xg", false),
];

/// The flag of a simulator option of [`OPTIONS`]: `--heading-period`, `--no-trim`.
pub fn flag_of(keyword: &str, negated: bool) -> String {
    let word = keyword.replace('_', "-");
    if negated {
        format!("--no-{word}")
    } else {
        format!("--{word}")
    }
}

/// One option reference of a message.
enum Reference<'a> {
    /// `⟨kw⟩`
    Name(&'a str),
    /// `⟨kw=value⟩`
    Value(&'a str, &'a str),
    /// `⟨kw='text'⟩`
    Text(&'a str, &'a str),
}

/// The reference at the start of `s` (just after `⟨`) and the length it takes up to
/// and with its `⟩`; None when `s` does not start with one.
fn reference(s: &str) -> Option<(Reference<'_>, usize)> {
    let end_kw = s.find(|c| !is_keyword_char(c)).unwrap_or(s.len());
    let kw = &s[..end_kw];
    if kw.is_empty() {
        return None;
    }
    let rest = &s[end_kw..];
    if rest.starts_with('⟩') {
        return Some((Reference::Name(kw), end_kw + '⟩'.len_utf8()));
    }
    let value = rest.strip_prefix('=')?;
    if let Some(text) = value.strip_prefix('\'') {
        let close = text.find("'⟩")?;
        let used = end_kw + 2 + close + 1 + '⟩'.len_utf8();
        return Some((Reference::Text(kw, &text[..close]), used));
    }
    let close = value.find('⟩')?;
    Some((
        Reference::Value(kw, &value[..close]),
        end_kw + 1 + close + '⟩'.len_utf8(),
    ))
}

fn spell(r: &Reference<'_>, front: Front) -> String {
    match (front, r) {
        (Front::Flags, Reference::Name(k)) => flag_of(k, false),
        (Front::Flags, Reference::Value(k, "False")) => flag_of(k, true),
        (Front::Flags, Reference::Value(k, "True")) => flag_of(k, false),
        (Front::Flags, Reference::Value(k, v)) => format!("{} {v}", flag_of(k, false)),
        (Front::Flags, Reference::Text(k, v)) => format!("{} `{v}`", flag_of(k, false)),
        (Front::Keywords, Reference::Name(k)) => k.to_string(),
        (Front::Keywords, Reference::Value(k, v)) => format!("{k}={v}"),
        (Front::Keywords, Reference::Text(k, v)) => format!("{k}='{v}'"),
    }
}

/// A library message for a reader of `front`: its options spelled that front end's way
/// ([`render`]) and no OS error codes ([`crate::core::strict::people`]).
pub fn for_people(message: &str, front: Front) -> String {
    render(&crate::core::strict::people(message), front)
}

/// `text` with each option reference spelled the `front` way; text that is no
/// reference (a `⟨` not followed by a keyword and `⟩`) is kept as it stands.
pub fn render(text: &str, front: Front) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find('⟨') {
        out.push_str(&rest[..i]);
        let after = &rest[i + '⟨'.len_utf8()..];
        match reference(after) {
            Some((r, used)) => {
                out.push_str(&spell(&r, front));
                rest = &after[used..];
            }
            None => {
                out.push('⟨');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::{flag_of, render, Front, OPTIONS};
    use crate::core::text::{option, option_is, option_text};

    #[test]
    fn each_front_names_an_option_its_way() {
        let f = |t: &str| render(t, Front::Flags);
        let k = |t: &str| render(t, Front::Keywords);
        assert_eq!(f(&option_is("mass", -1)), "--mass -1");
        assert_eq!(k(&option_is("mass", -1)), "mass=-1");
        assert_eq!(f(&option_is("trim", "False")), "--no-trim");
        assert_eq!(k(&option_is("trim", "False")), "trim=False");
        assert_eq!(f(&option_is("keep_outside", "True")), "--keep-outside");
        assert_eq!(f(&option("heading_period")), "--heading-period");
        assert_eq!(k(&option("heading_period")), "heading_period");
        assert_eq!(k(&option_text("tunnel", "bow")), "tunnel='bow'");
        assert_eq!(f(&option_text("tunnel", "bow")), "--tunnel `bow`");
        assert_eq!(f(&option_text("thruster", "a=b⟩c")), "--thruster `a=b⟩c`");
    }

    #[test]
    fn text_that_is_no_reference_stands() {
        for t in [
            "⟨",
            "a ⟨b",
            "⟨Mass⟩",
            "⟨mass=",
            "⟨x='y⟩",
            "⟨⟩",
            "⟨ ⟩ ⟨mass⟩",
        ] {
            let r = render(t, Front::Flags);
            assert_eq!(r.replace("--mass", "⟨mass⟩"), t);
        }
    }

    #[test]
    fn every_simulator_option_has_one_keyword() {
        for (i, (k, negated)) in OPTIONS.iter().enumerate() {
            assert!(OPTIONS[i + 1..].iter().all(|(k2, _)| k2 != k), "{k}");
            let flag = flag_of(k, *negated);
            let spelled = if *negated {
                option_is(k, "False")
            } else {
                option(k)
            };
            assert_eq!(render(&spelled, Front::Flags), flag);
        }
    }

    #[test]
    fn a_keyword_set_up_names_no_flag() {
        use crate::simulate::setup::Setup;
        let s = Setup {
            mass: Some(-1.0),
            ..Setup::default()
        };
        let e = render(
            &s.apply(Vec::new()).unwrap_err().to_string(),
            Front::Keywords,
        );
        assert_eq!(e, "mass=-1: give a positive number in SI units");
        let s = Setup {
            tunnel: vec!["bow=2".into()],
            ..s
        };
        let e = render(&s.plan(&[]).unwrap_err().to_string(), Front::Keywords);
        assert!(e.starts_with("tunnel='bow=2': write NAME=SETTING"), "{e}");
    }

    proptest::proptest! {
        #[test]
        fn rendering_never_loses_plain_text(t in "[^⟨]{0,40}") {
            proptest::prop_assert_eq!(render(&t, Front::Flags), t.clone());
            proptest::prop_assert_eq!(render(&t, Front::Keywords), t);
        }
    }
}
