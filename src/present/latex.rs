//! LaTeX that compiles with a standard `pdflatex`: text escaped with every non-ASCII
//! character pmm writes mapped to LaTeX (Greek, primes, hats, sub- and superscripts,
//! arrows, dashes), derivative names typeset as the thesis does (`Yvdotvv` →
//! `$Y_{\dot{v}vv}$`), and the preamble of a complete document (booktabs, graphicx).
//!
//! ```
//! assert_eq!(pmm::present::latex::name("Yvdotvv").unwrap(), "$Y_{\\dot{v}vv}$");
//! assert_eq!(pmm::present::latex::name("N0").unwrap(), "$N_{0}$");
//! assert_eq!(pmm::present::latex::html_name("Nrdot").unwrap(), "N<sub>r\u{307}</sub>");
//! assert_eq!(pmm::present::latex::text("v̂ = 0.7 m/s → β"), "$\\hat{v}$ = 0.7 m/s $\\rightarrow$ $\\beta$");
//! ```

/// The subscript tokens of a derivative name with their LaTeX and HTML forms.
const TOKENS: [(&str, &str, &str); 12] = [
    ("udot", "\\dot{u}", "u\u{307}"),
    ("vdot", "\\dot{v}", "v\u{307}"),
    ("rdot", "\\dot{r}", "r\u{307}"),
    ("|u|", "|u|", "|u|"),
    ("|v|", "|v|", "|v|"),
    ("|r|", "|r|", "|r|"),
    ("|d|", "|\\delta|", "|δ|"),
    ("u", "u", "u"),
    ("v", "v", "v"),
    ("r", "r", "r"),
    ("d", "\\delta", "δ"),
    ("0", "0", "0"),
];

/// A derivative name's force letter and its subscript in LaTeX and in HTML; None when
/// `s` is not a derivative name of spec §1.
fn parts(s: &str) -> Option<(char, String, String)> {
    s.parse::<crate::core::terms::Term>().ok()?;
    let mut chars = s.chars();
    let force = chars.next()?;
    let mut rest = chars.as_str();
    let (mut tex, mut html) = (String::new(), String::new());
    while !rest.is_empty() {
        let (token, t, h) = TOKENS.iter().find(|(k, _, _)| rest.starts_with(k))?;
        tex.push_str(t);
        html.push_str(h);
        rest = &rest[token.len()..];
    }
    Some((force, tex, html))
}

/// A derivative name of spec §1 typeset in math: `Y_{\dot{v}vv}`; None when `s` is not
/// a derivative name.
pub fn name(s: &str) -> Option<String> {
    let (force, tex, _) = parts(s)?;
    Some(format!("${force}_{{{tex}}}$"))
}

/// A derivative name in HTML with its subscript: `Y<sub>v̇vv</sub>`.
pub fn html_name(s: &str) -> Option<String> {
    let (force, _, html) = parts(s)?;
    Some(format!("{force}<sub>{html}</sub>"))
}

/// Text for LaTeX (outside math): the special characters escaped, the non-ASCII ones
/// pmm writes in math or a text command; any other non-ASCII character becomes `?`, so
/// the document always compiles.
pub fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 8);
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        // A letter with a combining circumflex: v̂ → \hat{v}.
        if chars.peek() == Some(&'\u{302}') && c.is_ascii_alphabetic() {
            chars.next();
            out.push_str(&format!("$\\hat{{{c}}}$"));
            continue;
        }
        let m = |t: &str| format!("${t}$");
        let piece = match c {
            '\\' => "\\textbackslash{}".to_string(),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => format!("\\{c}"),
            '~' => "\\textasciitilde{}".into(),
            '^' => "\\textasciicircum{}".into(),
            '<' => m("<"),
            '>' => m(">"),
            '|' => m("|"),
            '±' => m("\\pm"),
            '×' => m("\\times"),
            '·' => m("\\cdot"),
            '−' => m("-"),
            '′' => m("'"),
            '″' => m("''"),
            '→' => m("\\rightarrow"),
            '←' => m("\\leftarrow"),
            '≤' => m("\\le"),
            '≥' => m("\\ge"),
            '≈' => m("\\approx"),
            '√' => m("\\surd"),
            '∞' => m("\\infty"),
            '°' => m("^\\circ"),
            '…' => "\\ldots{}".into(),
            '—' => "---".into(),
            '–' => "--".into(),
            '“' => "``".into(),
            '”' => "''".into(),
            '‘' => "`".into(),
            '’' => "'".into(),
            'Δ' => m("\\Delta"),
            'δ' => m("\\delta"),
            'β' => m("\\beta"),
            'ω' => m("\\omega"),
            'γ' => m("\\gamma"),
            'α' => m("\\alpha"),
            'λ' => m("\\lambda"),
            'ρ' => m("\\rho"),
            'ψ' => m("\\psi"),
            'θ' => m("\\theta"),
            'σ' => m("\\sigma"),
            'μ' => m("\\mu"),
            'π' => m("\\pi"),
            '²' => m("^2"),
            '³' => m("^3"),
            '⁴' => m("^4"),
            '⁵' => m("^5"),
            '⁻' => m("^-"),
            '¹' => m("^1"),
            '⁰' => m("^0"),
            '₀' => m("_0"),
            '₁' => m("_1"),
            '₂' => m("_2"),
            c if c.is_ascii() => c.to_string(),
            _ => "?".into(),
        };
        out.push_str(&piece);
    }
    out
}

/// Whether a cell is a number (with a sign, a decimal point, `±` and spaces).
pub fn is_number(s: &str) -> bool {
    let t = s.trim();
    !t.is_empty()
        && t.chars().any(|c| c.is_ascii_digit())
        && t.chars()
            .all(|c| c.is_ascii_digit() || " .-+−±".contains(c))
}

/// A table cell: a derivative name typeset, a number in math (`$-1.5 \pm 0.2$`),
/// anything else as text.
pub fn cell(s: &str) -> String {
    if let Some(n) = name(s) {
        return n;
    }
    if is_number(s) {
        let m = s.trim().replace('−', "-").replace('±', "\\pm ");
        return format!("${m}$");
    }
    text(s)
}

/// The preamble of a complete document that pdflatex compiles with the packages of
/// TeX Live's `latex-recommended` set.
pub fn preamble(title: &str) -> String {
    format!(
        "\\documentclass[a4paper,10pt]{{article}}\n\\usepackage[utf8]{{inputenc}}\n\\usepackage{{booktabs}}\n\\usepackage{{graphicx}}\n\\usepackage{{amsmath}}\n\\usepackage[margin=2cm]{{geometry}}\n\\usepackage{{float}}\n\\title{{{}}}\n\\date{{}}\n\\begin{{document}}\n\\maketitle\n",
        text(title)
    )
}
