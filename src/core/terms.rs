//! Derivative terms: a force (`X`, `Y`, `N`) times a monomial of motion variables.
//!
//! Names follow `shared/spec/interfaces.md` §1: the force letter, then one token per
//! factor (`u v r udot vdot rdot d |u| |v| |r|`, or `0` for the constant term), in any
//! order. Parsing takes the longest token first, so every name has one reading.
//!
//! Two spellings are printed:
//! - [`Term::canonical_name`]: tokens in the spec's canonical order
//!   (`u v r udot vdot rdot d`, absolute value before plain), e.g. `Yvvvdot`;
//! - [`Term::name`] (and `Display`): the thesis's spelling where the thesis names the
//!   term (Eq. 5.4, Tab. 6.2), e.g. `Yvdotvv`, `Xrv`, `Nrrv`, `Nvvr`; the canonical
//!   spelling otherwise. Coefficient files and tables use this one.
//!
//! Both parse back to the same [`Term`]; readers must compare terms, not strings.
//!
//! Nondimensionalization ([`Term::prime_scale`]) is the one rule of App. E
//! (`shared/seed/ERRATA.md`): for a term whose factors carry `a` powers of (Δu or v),
//! `b` of r, `c` of (u̇ or v̇) and `d` of ṙ,
//! `T' = T / (½ ρ U^(2−a−b−2c−2d) L^(2+b+c+2d))`, with one more power of L for N.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

/// The force or moment a derivative belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Force {
    /// Surge force.
    X,
    /// Sway force.
    Y,
    /// Yaw moment about z (positive turning the bow to starboard).
    N,
}

impl Force {
    /// All three, in table order.
    pub const ALL: [Force; 3] = [Force::X, Force::Y, Force::N];

    /// The letter used in names.
    pub fn letter(self) -> char {
        match self {
            Force::X => 'X',
            Force::Y => 'Y',
            Force::N => 'N',
        }
    }

    /// Index 0, 1, 2 for X, Y, N.
    pub fn index(self) -> usize {
        match self {
            Force::X => 0,
            Force::Y => 1,
            Force::N => 2,
        }
    }
}

/// A motion variable of the expansion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// Δu = u − U0, surge velocity change \[m/s\].
    U,
    /// Sway velocity v \[m/s\].
    V,
    /// Yaw rate r \[rad/s\].
    R,
    /// Surge acceleration u̇ \[m/s²\].
    Udot,
    /// Sway acceleration v̇ \[m/s²\].
    Vdot,
    /// Yaw acceleration ṙ \[rad/s²\].
    Rdot,
    /// Rudder or azimuth angle δ \[rad\].
    D,
}

impl Var {
    fn token(self) -> &'static str {
        match self {
            Var::U => "u",
            Var::V => "v",
            Var::R => "r",
            Var::Udot => "udot",
            Var::Vdot => "vdot",
            Var::Rdot => "rdot",
            Var::D => "d",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Var::U | Var::V => "m/s",
            Var::R => "rad/s",
            Var::Udot | Var::Vdot => "m/s²",
            Var::Rdot => "rad/s²",
            Var::D => "rad",
        }
    }
}

/// One factor of a monomial: a variable, or its absolute value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Factor {
    /// The variable.
    pub var: Var,
    /// Plain (`false`) or absolute value (`true`). Ordered so that `|v|` sorts before
    /// `v` (canonical order: absolute values before plain).
    pub plain: bool,
}

impl Factor {
    /// A plain factor.
    pub fn plain(var: Var) -> Self {
        Factor { var, plain: true }
    }

    /// An absolute-value factor `|var|`.
    pub fn abs(var: Var) -> Self {
        Factor { var, plain: false }
    }

    fn token(self) -> String {
        if self.plain {
            self.var.token().to_string()
        } else {
            format!("|{}|", self.var.token())
        }
    }

    /// The factor's value for a motion state.
    pub fn value(self, s: &MotionState) -> f64 {
        let x = s.get(self.var);
        if self.plain {
            x
        } else {
            x.abs()
        }
    }
}

/// The instantaneous motion variables a monomial is evaluated at (SI units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotionState {
    /// Δu = u − U0 \[m/s\].
    pub du: f64,
    /// v \[m/s\].
    pub v: f64,
    /// r \[rad/s\].
    pub r: f64,
    /// u̇ \[m/s²\].
    pub udot: f64,
    /// v̇ \[m/s²\].
    pub vdot: f64,
    /// ṙ \[rad/s²\].
    pub rdot: f64,
    /// δ \[rad\].
    pub d: f64,
}

impl MotionState {
    /// The value of one variable.
    pub fn get(&self, var: Var) -> f64 {
        match var {
            Var::U => self.du,
            Var::V => self.v,
            Var::R => self.r,
            Var::Udot => self.udot,
            Var::Vdot => self.vdot,
            Var::Rdot => self.rdot,
            Var::D => self.d,
        }
    }
}

/// A derivative term: force times monomial. Factors are kept sorted in canonical order,
/// so two terms are equal exactly when they denote the same derivative.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Term {
    force: Force,
    factors: Vec<Factor>,
}

/// A name that is not a derivative name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TermError {
    /// Empty string.
    #[error(
        "empty derivative name: write a force letter X, Y or N followed by variables, e.g. `Yv`"
    )]
    Empty,
    /// First character is not X, Y or N.
    #[error("derivative name `{name}` must start with X, Y or N, not `{found}`")]
    BadForce {
        /// The whole name.
        name: String,
        /// What was found instead.
        found: char,
    },
    /// A part after the force letter is not a token.
    #[error("derivative name `{name}`: `{rest}` (from character {position}) does not parse; tokens are u v r udot vdot rdot d |u| |v| |r|, or 0 alone for the constant term")]
    BadToken {
        /// The whole name.
        name: String,
        /// 1-based character position where parsing failed.
        position: usize,
        /// The unparsed remainder.
        rest: String,
    },
}

/// Tokens, longest first (parsing takes the longest match).
const TOKENS: [(&str, Var, bool); 10] = [
    ("udot", Var::Udot, true),
    ("vdot", Var::Vdot, true),
    ("rdot", Var::Rdot, true),
    ("|u|", Var::U, false),
    ("|v|", Var::V, false),
    ("|r|", Var::R, false),
    ("u", Var::U, true),
    ("v", Var::V, true),
    ("r", Var::R, true),
    ("d", Var::D, true),
];

/// The thesis's spellings (Eq. 5.4, Tab. 6.2, Sec. 5.5.2), without the force letter.
/// Each parses to a distinct monomial; [`Term::name`] prints these where they apply.
pub const THESIS_SPELLINGS: [&str; 38] = [
    "0", "u", "uu", "uuu", "udot", "udotu", "udotuu", "v", "vv", "vvv", "vdot", "vdotv", "vdotvv",
    "r", "rr", "rrr", "rdot", "rdotr", "rdotrr", "rv", "rrv", "vvr", "vu", "ru", "vvu", "rru",
    "rvu", "vuu", "ruu", "vdotu", "rdotu", "vdotvu", "rdotru", "vdotuu", "rdotuu", "d", "dd",
    "ddd",
];

fn thesis_spelling(factors: &[Factor]) -> Option<&'static str> {
    static MAP: OnceLock<HashMap<Vec<Factor>, &'static str>> = OnceLock::new();
    let map = MAP.get_or_init(|| {
        // Every spelling parses (a unit test holds them to it).
        THESIS_SPELLINGS
            .iter()
            .filter_map(|s| Some((parse_factors(s, s).ok()?, *s)))
            .collect()
    });
    map.get(factors).copied()
}

fn parse_factors(name: &str, body: &str) -> Result<Vec<Factor>, TermError> {
    if body == "0" {
        return Ok(Vec::new());
    }
    let offset = name.len() - body.len();
    let mut factors = Vec::new();
    let mut rest = body;
    'outer: while !rest.is_empty() {
        for (tok, var, plain) in TOKENS {
            if let Some(r) = rest.strip_prefix(tok) {
                factors.push(Factor { var, plain });
                rest = r;
                continue 'outer;
            }
        }
        let position = name[..offset + body.len() - rest.len()].chars().count() + 1;
        return Err(TermError::BadToken {
            name: name.to_string(),
            position,
            rest: rest.to_string(),
        });
    }
    if factors.is_empty() {
        return Err(TermError::BadToken {
            name: name.to_string(),
            position: offset + 1,
            rest: String::new(),
        });
    }
    factors.sort();
    Ok(factors)
}

impl Term {
    /// A term from a force and factors in any order.
    pub fn new(force: Force, mut factors: Vec<Factor>) -> Self {
        factors.sort();
        Term { force, factors }
    }

    /// The constant term `X0`, `Y0` or `N0`.
    pub fn constant(force: Force) -> Self {
        Term {
            force,
            factors: Vec::new(),
        }
    }

    /// A term of plain variables, e.g. `Term::of(Force::Y, &[Var::V, Var::V, Var::R])`.
    pub fn of(force: Force, vars: &[Var]) -> Self {
        Term::new(force, vars.iter().map(|&v| Factor::plain(v)).collect())
    }

    /// The force it belongs to.
    pub fn force(&self) -> Force {
        self.force
    }

    /// The factors, in canonical order.
    pub fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// The same monomial for another force.
    pub fn with_force(&self, force: Force) -> Self {
        Term {
            force,
            factors: self.factors.clone(),
        }
    }

    /// True for `X0`, `Y0`, `N0`.
    pub fn is_constant(&self) -> bool {
        self.factors.is_empty()
    }

    /// How many factors are of `var` (plain or absolute).
    pub fn power(&self, var: Var) -> usize {
        self.factors.iter().filter(|f| f.var == var).count()
    }

    /// True when the monomial has an acceleration factor (it enters a mass matrix).
    pub fn has_acceleration(&self) -> bool {
        self.factors
            .iter()
            .any(|f| matches!(f.var, Var::Udot | Var::Vdot | Var::Rdot))
    }

    /// Name with tokens in the spec's canonical order (`u v r udot vdot rdot d`,
    /// absolute before plain).
    pub fn canonical_name(&self) -> String {
        let mut s = String::new();
        s.push(self.force.letter());
        if self.factors.is_empty() {
            s.push('0');
        }
        for f in &self.factors {
            s.push_str(&f.token());
        }
        s
    }

    /// Name as printed in files and tables: the thesis's spelling where it has one
    /// (e.g. `Yvdotvv`, `Xrv`), the canonical spelling otherwise.
    pub fn name(&self) -> String {
        if let Some(s) = thesis_spelling(&self.factors) {
            return format!("{}{}", self.force.letter(), s);
        }
        // A surge coupling of a named term: its spelling followed by the u's, as App. E
        // writes them (`Yvdotvu`, `Nrdotru`, `Xrrvu`).
        let u = Factor::plain(Var::U);
        let k = self.factors.iter().filter(|f| **f == u).count();
        let rest: Vec<Factor> = self.factors.iter().copied().filter(|f| *f != u).collect();
        if k > 0 && !rest.is_empty() && !rest.iter().any(|f| matches!(f.var, Var::U | Var::Udot)) {
            if let Some(s) = thesis_spelling(&rest) {
                return format!("{}{}{}", self.force.letter(), s, "u".repeat(k));
            }
        }
        self.canonical_name()
    }

    /// The exponents (a, b, c, d) of the prime rule: powers of (Δu or v), of r, of
    /// (u̇ or v̇), of ṙ. δ is dimensionless and counts in none.
    pub fn prime_exponents(&self) -> (i32, i32, i32, i32) {
        let mut e = (0, 0, 0, 0);
        for f in &self.factors {
            match f.var {
                Var::U | Var::V => e.0 += 1,
                Var::R => e.1 += 1,
                Var::Udot | Var::Vdot => e.2 += 1,
                Var::Rdot => e.3 += 1,
                Var::D => {}
            }
        }
        e
    }

    /// The divisor of the prime system: `SI value = nd × prime_scale(ρ, L, U)`.
    /// `½ ρ U^(2−a−b−2c−2d) L^(2+b+c+2d)`, one more L for N (App. E, ERRATA).
    pub fn prime_scale(&self, rho: f64, lpp: f64, speed: f64) -> f64 {
        let (a, b, c, d) = self.prime_exponents();
        let pu = 2 - a - b - 2 * c - 2 * d;
        let mut pl = 2 + b + c + 2 * d;
        if self.force == Force::N {
            pl += 1;
        }
        0.5 * rho * speed.powi(pu) * lpp.powi(pl)
    }

    /// The SI unit of the dimensional derivative, e.g. `N/(m/s)` for `Yv`,
    /// `N·m/((rad/s)²·(m/s))` for `Nrrv`.
    pub fn unit(&self) -> String {
        let num = match self.force {
            Force::N => "N·m",
            _ => "N",
        };
        let mut groups: Vec<(Var, usize)> = Vec::new();
        for f in &self.factors {
            if f.var == Var::D {
                continue;
            }
            match groups.iter_mut().find(|(v, _)| *v == f.var) {
                Some(g) => g.1 += 1,
                None => groups.push((f.var, 1)),
            }
        }
        if groups.is_empty() {
            return num.to_string();
        }
        let parts: Vec<String> = groups
            .iter()
            .map(|&(v, n)| match n {
                1 => format!("({})", v.unit()),
                2 => format!("({})²", v.unit()),
                3 => format!("({})³", v.unit()),
                n => format!("({})^{n}", v.unit()),
            })
            .collect();
        if parts.len() == 1 {
            return format!("{num}/{}", parts[0]);
        }
        format!("{num}/({})", parts.join("·"))
    }

    /// The monomial's value at a motion state (SI).
    pub fn monomial(&self, s: &MotionState) -> f64 {
        self.factors.iter().map(|f| f.value(s)).product()
    }
}

impl fmt::Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Term {
    type Err = TermError;

    fn from_str(name: &str) -> Result<Self, TermError> {
        let mut chars = name.chars();
        let first = chars.next().ok_or(TermError::Empty)?;
        let force = match first {
            'X' => Force::X,
            'Y' => Force::Y,
            'N' => Force::N,
            found => {
                return Err(TermError::BadForce {
                    name: name.to_string(),
                    found,
                })
            }
        };
        let body = chars.as_str();
        let factors = parse_factors(name, body)?;
        Ok(Term { force, factors })
    }
}

impl Serialize for Term {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

impl<'de> Deserialize<'de> for Term {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// Nondimensional mass m' = m / (½ ρ L³) (App. E).
pub fn prime_mass(mass: f64, rho: f64, lpp: f64) -> f64 {
    mass / (0.5 * rho * lpp.powi(3))
}

/// Nondimensional yaw inertia I'zz = Izz / (½ ρ L⁵) (App. E).
pub fn prime_inertia(izz: f64, rho: f64, lpp: f64) -> f64 {
    izz / (0.5 * rho * lpp.powi(5))
}

/// The 22 monomials per channel that the single-run method identifies from surge, sway,
/// yaw and combined sway-yaw tests, in the row order of Tab. 6.2, as the X terms of the
/// rows (`X0`, `Xu`, …, `Xvvr`; [`Term::with_force`] gives the Y and N terms).
pub fn table_6_2_monomials() -> Vec<Term> {
    use Var::{Rdot, Udot, Vdot, R, U, V};
    #[rustfmt::skip]
    let rows: [&[Var]; 22] = [
        &[], &[U], &[U, U], &[U, U, U], &[Udot], &[Udot, U], &[Udot, U, U],
        &[V], &[V, V], &[V, V, V], &[Vdot], &[Vdot, V], &[Vdot, V, V],
        &[R], &[R, R], &[R, R, R], &[Rdot], &[Rdot, R], &[Rdot, R, R],
        &[R, V], &[R, R, V], &[V, V, R],
    ];
    rows.iter().map(|vars| Term::of(Force::X, vars)).collect()
}

/// The 66 terms of Tab. 6.2 (22 monomials × X, Y, N), in row order, X then Y then N.
pub fn table_6_2_terms() -> Vec<Term> {
    let mut out = Vec::new();
    for m in table_6_2_monomials() {
        for force in Force::ALL {
            out.push(m.with_force(force));
        }
    }
    out
}

#[cfg(test)]
mod tests {

    use crate::core::terms::{
        parse_factors, table_6_2_monomials, Term, TermError, Var, THESIS_SPELLINGS,
    };

    /// Tab. 6.2's rows, spelled as the thesis prints them.
    #[test]
    fn table_6_2_rows_are_the_thesis_rows() {
        let names: Vec<String> = table_6_2_monomials().iter().map(Term::name).collect();
        let want = [
            "X0", "Xu", "Xuu", "Xuuu", "Xudot", "Xudotu", "Xudotuu", "Xv", "Xvv", "Xvvv", "Xvdot",
            "Xvdotv", "Xvdotvv", "Xr", "Xrr", "Xrrr", "Xrdot", "Xrdotr", "Xrdotrr", "Xrv", "Xrrv",
            "Xvvr",
        ];
        assert_eq!(names, want);
    }

    #[test]
    fn thesis_spellings_parse_and_are_distinct() {
        let mut seen = std::collections::HashSet::new();
        for s in THESIS_SPELLINGS {
            let f = parse_factors(s, s).unwrap();
            assert!(seen.insert(f), "{s} duplicates another spelling");
        }
    }

    #[test]
    fn longest_token_first() {
        let t: Term = "Yvdotvv".parse().unwrap();
        assert_eq!(t.power(Var::Vdot), 1);
        assert_eq!(t.power(Var::V), 2);
        assert_eq!(t.canonical_name(), "Yvvvdot");
        assert_eq!(t.name(), "Yvdotvv");
    }

    #[test]
    fn abs_before_plain() {
        let t: Term = "Yv|v|".parse().unwrap();
        assert_eq!(t.canonical_name(), "Y|v|v");
    }

    #[test]
    fn bad_names_say_where() {
        let e = "Yvq".parse::<Term>().unwrap_err();
        assert_eq!(
            e,
            TermError::BadToken {
                name: "Yvq".into(),
                position: 3,
                rest: "q".into()
            }
        );
        assert!(matches!(
            "Zv".parse::<Term>(),
            Err(TermError::BadForce { .. })
        ));
        assert!(matches!("".parse::<Term>(), Err(TermError::Empty)));
        assert!("Y".parse::<Term>().is_err());
        assert!("Y0v".parse::<Term>().is_err());
    }

    #[test]
    fn units() {
        assert_eq!("Yv".parse::<Term>().unwrap().unit(), "N/(m/s)");
        assert_eq!("N0".parse::<Term>().unwrap().unit(), "N·m");
        assert_eq!("Yvvv".parse::<Term>().unwrap().unit(), "N/(m/s)³");
        assert_eq!(
            "Nrrv".parse::<Term>().unwrap().unit(),
            "N·m/((m/s)·(rad/s)²)"
        );
        assert_eq!("Yd".parse::<Term>().unwrap().unit(), "N");
    }
}
