//! The joint covariance of a coefficient set (spec §3 `covariance`) and how it follows
//! a set through the algebra pmm does with sets: the sum of files (hull + increment +
//! devices), the increment B − A, and the restriction to the terms a reduction keeps.
//!
//! A set's covariance covers its own derivatives. Two files are independent unless one
//! says otherwise: an increment B − A carries, as `cross`, its covariance with its parent
//! A (−Cov_A, from A and B being identified from different runs), so that A + (B − A)
//! has exactly B's covariance again. The extension `cross` is optional and named by the
//! other file's `name`.

use crate::coefficients::derivatives::Derivatives;
use crate::core::terms::Term;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The joint covariance of a set's nondimensional derivatives (spec §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Covariance {
    /// The derivatives, the order of the matrix (read and written by their names).
    pub names: Vec<Term>,
    /// Symmetric matrix, row-major.
    pub matrix: Vec<Vec<f64>>,
    /// Covariances with the derivatives of other files (extension of spec §3): what an
    /// increment shares with its parents.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cross: Vec<CrossCovariance>,
}

/// The covariance of this set's derivatives (rows, in the order of
/// [`Covariance::names`]) with those of another file (columns, `names`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossCovariance {
    /// The other file's `name`.
    pub with: String,
    /// The other file's derivatives, the columns (by their names).
    pub names: Vec<Term>,
    /// Rows: this set's covariance names; columns: `names`.
    pub matrix: Vec<Vec<f64>>,
}

/// Relative tolerance of `se` against the square root of the covariance's diagonal.
const SE_TOLERANCE: f64 = 1e-6;

impl Covariance {
    /// A covariance over `names` from a square matrix.
    pub fn new(names: Vec<Term>, matrix: Vec<Vec<f64>>) -> Self {
        Covariance {
            names,
            matrix,
            cross: Vec::new(),
        }
    }

    /// What is wrong with it, if anything: a shape that does not match the names, a
    /// name that is not a derivative of the set (or is listed twice),
    /// a value that is not finite, a matrix that is not symmetric or has a negative
    /// variance, an `se` that is not the square root of its diagonal.
    pub fn problem(&self, derivatives: &Derivatives) -> Option<String> {
        let n = self.names.len();
        if self.matrix.len() != n || self.matrix.iter().any(|r| r.len() != n) {
            return Some(format!(
                "covariance.matrix must be {n} × {n}, the count of covariance.names"
            ));
        }
        for (i, name) in self.names.iter().enumerate() {
            if derivatives.get(name).is_none() {
                return Some(format!(
                    "covariance.names: `{name}` is not one of the set's derivatives"
                ));
            }
            if self.names[..i].contains(name) {
                return Some(format!("covariance.names: `{name}` is listed twice"));
            }
        }
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (self.matrix[i][j], self.matrix[j][i]);
                if !a.is_finite() {
                    return Some(format!("covariance.matrix[{i}][{j}] is not finite"));
                }
                if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) {
                    return Some(format!(
                        "covariance.matrix is not symmetric at [{i}][{j}] ({} against {})",
                        crate::core::text::num(a),
                        crate::core::text::num(b)
                    ));
                }
            }
            let var = self.matrix[i][i];
            if var < 0.0 {
                return Some(format!(
                    "covariance.matrix[{i}][{i}], the variance of `{}`, is negative",
                    self.names[i]
                ));
            }
            if let Some(se) = derivatives.get(&self.names[i]).and_then(|d| d.se) {
                let sd = var.sqrt();
                if (sd - se).abs() > SE_TOLERANCE * sd.max(se) {
                    return Some(format!(
                        "`{}`: se {} is not the square root of its covariance diagonal {}",
                        self.names[i],
                        crate::core::text::num(se),
                        crate::core::text::num(var)
                    ));
                }
            }
        }
        for c in &self.cross {
            if c.matrix.len() != n || c.matrix.iter().any(|r| r.len() != c.names.len()) {
                return Some(format!(
                    "covariance.cross with `{}`: the matrix must be {n} × {}, covariance.names by its names",
                    c.with,
                    c.names.len()
                ));
            }
            if c.matrix.iter().flatten().any(|x| !x.is_finite()) {
                return Some(format!(
                    "covariance.cross with `{}` holds a value that is not finite",
                    c.with
                ));
            }
        }
        None
    }

    /// The covariance of the names `keep` accepts (a marginal of the joint
    /// distribution: the rows and columns kept; cross blocks keep their rows). None when
    /// nothing is kept.
    pub fn restrict(&self, keep: &dyn Fn(&Term) -> bool) -> Option<Covariance> {
        let idx: Vec<usize> = (0..self.names.len())
            .filter(|&i| keep(&self.names[i]))
            .collect();
        if idx.is_empty() {
            return None;
        }
        Some(Covariance {
            names: idx.iter().map(|&i| self.names[i].clone()).collect(),
            matrix: idx
                .iter()
                .map(|&i| idx.iter().map(|&j| self.matrix[i][j]).collect())
                .collect(),
            cross: self
                .cross
                .iter()
                .map(|c| CrossCovariance {
                    with: c.with.clone(),
                    names: c.names.clone(),
                    matrix: idx.iter().map(|&i| c.matrix[i].clone()).collect(),
                })
                .collect(),
        })
    }

    /// Sets the `se` of every derivative it covers to the square root of its diagonal.
    pub fn set_se(&self, derivatives: &mut Derivatives) {
        for (k, term) in self.names.iter().enumerate() {
            if let Some(d) = derivatives.get_mut(term) {
                d.se = Some(self.matrix[k][k].max(0.0).sqrt());
            }
        }
    }

    /// The matrix as nalgebra's.
    pub fn to_matrix(&self) -> DMatrix<f64> {
        let n = self.names.len();
        DMatrix::from_fn(n, n, |i, j| self.matrix[i][j])
    }
}
