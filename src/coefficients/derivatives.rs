//! A coefficient file's derivatives: each value keyed by its [`Term`], in the file's
//! order. The names are parsed once, where the file is read; from then on a lookup is
//! by term and cannot meet a name that does not parse.

use crate::core::terms::Term;
use indexmap::IndexMap;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::ops::{Deref, DerefMut, Index};

/// One derivative's entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Derivative {
    /// Nondimensional value (prime system, not × 1e5).
    pub nd: f64,
    /// SI value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub si: Option<f64>,
    /// Standard error of `nd`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub se: Option<f64>,
    /// Run id(s) it came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// `srm`, `mrm`, ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// The value and se it was updated from (`method: free-running`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<Prior>,
}

pub use crate::devices::mmg::Prior;

impl Derivative {
    /// An entry of value `nd` alone (no SI value, standard error, source or method).
    pub fn value(nd: f64) -> Self {
        Derivative {
            prior: None,
            nd,
            si: None,
            se: None,
            from: None,
            method: None,
        }
    }
}

/// The derivatives of a coefficient file by term, in the order written (spec §3
/// `derivatives`). It derefs to its `IndexMap<Term, Derivative>`; [`Derivatives::by_name`]
/// looks a name up without parsing it twice.
///
/// ```
/// use pmm::coefficients::{Derivative, Derivatives};
/// let mut d = Derivatives::default();
/// d.insert("Yv".parse().unwrap(), Derivative::value(-0.01));
/// assert_eq!(d.by_name("Yv").map(|d| d.nd), Some(-0.01));
/// assert!(d.by_name("Qv").is_none());
/// assert_eq!(d["Yv"].nd, -0.01);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Derivatives(IndexMap<Term, Derivative>);

impl Derivatives {
    /// The entry of the derivative named `name`, if the name is a derivative name
    /// (spec §1, in any order of its factors) and the file holds it.
    pub fn by_name(&self, name: &str) -> Option<&Derivative> {
        self.0.get(&name.parse::<Term>().ok()?)
    }

    /// [`Derivatives::by_name`], to change the entry.
    pub fn by_name_mut(&mut self, name: &str) -> Option<&mut Derivative> {
        self.0.get_mut(&name.parse::<Term>().ok()?)
    }

    /// The nondimensional value of `term`, 0 where the file does not hold it.
    pub fn nd_or_zero(&self, term: &Term) -> f64 {
        self.0.get(term).map_or(0.0, |d| d.nd)
    }

    /// The terms, in the file's order.
    pub fn terms(&self) -> impl Iterator<Item = &Term> {
        self.0.keys()
    }
}

impl Deref for Derivatives {
    type Target = IndexMap<Term, Derivative>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl DerefMut for Derivatives {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}

impl FromIterator<(Term, Derivative)> for Derivatives {
    fn from_iter<I: IntoIterator<Item = (Term, Derivative)>>(iter: I) -> Self {
        Derivatives(iter.into_iter().collect())
    }
}

impl From<IndexMap<Term, Derivative>> for Derivatives {
    fn from(map: IndexMap<Term, Derivative>) -> Self {
        Derivatives(map)
    }
}

impl<'a> IntoIterator for &'a Derivatives {
    type Item = (&'a Term, &'a Derivative);
    type IntoIter = indexmap::map::Iter<'a, Term, Derivative>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<'a> IntoIterator for &'a mut Derivatives {
    type Item = (&'a Term, &'a mut Derivative);
    type IntoIter = indexmap::map::IterMut<'a, Term, Derivative>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter_mut()
    }
}

/// `derivatives["Yv"]`, as a map's index: panics where the file does not hold the
/// derivative (or the name is not one); [`Derivatives::by_name`] is the lookup that
/// does not.
impl Index<&str> for Derivatives {
    type Output = Derivative;
    fn index(&self, name: &str) -> &Derivative {
        match self.by_name(name) {
            Some(d) => d,
            None => panic!("the coefficient file holds no derivative `{name}`"),
        }
    }
}

/// `derivatives[&term]`: panics where the file does not hold the derivative.
impl Index<&Term> for Derivatives {
    type Output = Derivative;
    fn index(&self, term: &Term) -> &Derivative {
        match self.0.get(term) {
            Some(d) => d,
            None => panic!("the coefficient file holds no derivative `{term}`"),
        }
    }
}

impl<'de> Deserialize<'de> for Derivatives {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(ByName)
    }
}

/// Reads the `derivatives` object: each key parsed once, where it stands, and two keys
/// that name one derivative (`Yvr` and `Yrv`) refused.
struct ByName;

impl<'de> Visitor<'de> for ByName {
    type Value = Derivatives;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("an object of derivatives keyed by name (spec §1)")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Derivatives, A::Error> {
        use serde::de::Error;
        let mut out: IndexMap<Term, Derivative> = IndexMap::new();
        let mut written: IndexMap<Term, String> = IndexMap::new();
        while let Some(name) = map.next_key::<String>()? {
            let term: Term = name.parse().map_err(|e| {
                A::Error::custom(crate::core::problem::Problem::new(
                    format!("{e}"),
                    "use a name of spec §1",
                ))
            })?;
            let value: Derivative = map.next_value()?;
            if let Some(first) = written.get(&term) {
                return Err(A::Error::custom(crate::core::problem::Problem::new(format!("`{first}` and `{name}` name one derivative, {term} (the order of the factors does not matter)"
                ), "keep one of them")));
            }
            written.insert(term.clone(), name);
            out.insert(term, value);
        }
        Ok(Derivatives(out))
    }
}
