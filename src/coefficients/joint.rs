//! The covariance of files joined: merged files (each derivative from the file that
//! gives it, cross terms within a file) and increments (B − A of two independent
//! identifications).

use crate::coefficients::covariance::{Covariance, CrossCovariance};
use crate::coefficients::file::CoefficientFile;
use crate::core::terms::Term;
use nalgebra::DMatrix;

/// One random quantity of a file: the derivative `name` of file `file`.
struct Entry {
    file: usize,
    term: Term,
    /// Its index in the file's covariance names (None: only its se is known).
    at: Option<usize>,
    se: Option<f64>,
}

/// The covariance of two entries of `files`.
fn entry_cov(files: &[CoefficientFile], a: &Entry, b: &Entry) -> f64 {
    if a.file == b.file {
        return match (a.at, b.at, &files[a.file].covariance) {
            (Some(i), Some(j), Some(c)) => c.matrix[i][j],
            _ if std::ptr::eq(a, b) => a.se.map_or(0.0, |s| s * s),
            _ => 0.0,
        };
    }
    // A cross block declared by either side.
    let lookup = |x: &Entry, y: &Entry| -> Option<f64> {
        let c = files[x.file].covariance.as_ref()?;
        let i = x.at?;
        let block = c.cross.iter().find(|k| k.with == files[y.file].name)?;
        let j = block.names.iter().position(|n| *n == y.term)?;
        Some(block.matrix[i][j])
    };
    lookup(a, b).or_else(|| lookup(b, a)).unwrap_or(0.0)
}

/// The covariance of the sum of `files` over `terms` (the merged set's terms whose every
/// part has a variance): Cov(Σ parts of s, Σ parts of t). None when no file carries a
/// covariance block (the merged set then keeps its combined `se` only, as before).
pub fn merged_covariance(files: &[CoefficientFile], terms: &[Term]) -> Option<Covariance> {
    if files.iter().all(|f| f.covariance.is_none()) {
        return None;
    }
    let mut entries: Vec<Entry> = Vec::new();
    for (fi, f) in files.iter().enumerate() {
        let named: &[Term] = f.covariance.as_ref().map_or(&[], |c| &c.names);
        for (term, d) in &f.derivatives {
            let term = term.clone();
            let at = named.iter().position(|n| *n == term);
            entries.push(Entry {
                file: fi,
                term,
                at,
                se: d.se,
            });
        }
    }
    let parts: Vec<Vec<&Entry>> = terms
        .iter()
        .map(|t| entries.iter().filter(|e| e.term == *t).collect())
        .collect();
    let n = terms.len();
    let mut m = vec![vec![0.0; n]; n];
    for a in 0..n {
        for b in a..n {
            let mut s = 0.0;
            for x in &parts[a] {
                for y in &parts[b] {
                    s += entry_cov(files, x, y);
                }
            }
            m[a][b] = s;
            m[b][a] = s;
        }
    }
    Some(Covariance::new(terms.to_vec(), m))
}

/// The covariance of a file's derivatives as (term → index, matrix): its block where it
/// has one, else its `se` on the diagonal; None when neither.
fn own_covariance(f: &CoefficientFile) -> Option<(Vec<Term>, DMatrix<f64>)> {
    if let Some(c) = &f.covariance {
        return Some((c.names.clone(), c.to_matrix()));
    }
    let with_se: Vec<(Term, f64)> = f
        .derivatives
        .iter()
        .filter_map(|(t, d)| Some((t.clone(), d.se?)))
        .collect();
    if with_se.is_empty() {
        return None;
    }
    let m = DMatrix::from_fn(with_se.len(), with_se.len(), |i, j| {
        if i == j {
            with_se[i].1 * with_se[i].1
        } else {
            0.0
        }
    });
    Some((with_se.into_iter().map(|(t, _)| t).collect(), m))
}

/// The covariance of the increment B − A over `terms` (A and B identified from different
/// runs, so independent): Cov_A + Cov_B, and the cross block with A, −Cov_A, so that
/// A + (B − A) carries B's covariance. None unless A or B has a covariance block.
pub fn increment_covariance(
    a: &CoefficientFile,
    b: &CoefficientFile,
    terms: &[Term],
) -> Option<Covariance> {
    if a.covariance.is_none() && b.covariance.is_none() {
        return None;
    }
    let ca = own_covariance(a);
    let cb = own_covariance(b);
    let get = |c: &Option<(Vec<Term>, DMatrix<f64>)>, s: &Term, t: &Term| -> Option<f64> {
        let (ts, m) = c.as_ref()?;
        let i = ts.iter().position(|x| x == s)?;
        let j = ts.iter().position(|x| x == t)?;
        Some(m[(i, j)])
    };
    let n = terms.len();
    let matrix: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    get(&ca, &terms[i], &terms[j]).unwrap_or(0.0)
                        + get(&cb, &terms[i], &terms[j]).unwrap_or(0.0)
                })
                .collect()
        })
        .collect();
    let mut cov = Covariance::new(terms.to_vec(), matrix);
    if let Some((ta, ma)) = &ca {
        cov.cross.push(CrossCovariance {
            with: a.name.clone(),
            names: ta.clone(),
            matrix: terms
                .iter()
                .map(|s| {
                    ta.iter()
                        .enumerate()
                        .map(|(j, _)| match ta.iter().position(|x| x == s) {
                            Some(i) => -ma[(i, j)],
                            None => 0.0,
                        })
                        .collect()
                })
                .collect(),
        });
    }
    Some(cov)
}
