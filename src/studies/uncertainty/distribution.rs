//! The distribution derivative sets are drawn from: the model's joint covariance,
//! factored once, and independent streams per sample.

use crate::coefficients::CoefficientFile;
use crate::core::terms::Term;
use crate::devices::mmg::is_dimension;
use crate::studies::uncertainty::error::UncertaintyError;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution as _, StandardNormal};

/// The distribution derivative sets are drawn from: N(mean, F Fᵀ) over `names`.
#[derive(Debug, Clone)]
pub struct Distribution {
    /// The merged model the draws replace derivatives of.
    pub model: CoefficientFile,
    /// Sampled derivatives (canonical names).
    pub names: Vec<String>,
    /// Their nominal values (nondimensional).
    pub mean: Vec<f64>,
    /// The covariance over `names`.
    pub covariance: DMatrix<f64>,
    /// F with F Fᵀ = covariance (V √Λ of its eigendecomposition).
    factor: DMatrix<f64>,
    /// For each derivative of `model` (in its order), its index in `names`.
    slots: Vec<Option<usize>>,
    /// What was assumed or corrected, for people.
    pub notes: Vec<String>,
}

impl Sources {
    /// The notes that say where the drawn variances come from: the se outside a joint
    /// covariance (`joint`: the model has one), the assumed se, and what is held.
    fn describe(self, joint: bool, assume_se: Option<f64>, notes: &mut Vec<String>) {
        let Sources {
            from_se,
            assumed,
            fixed,
        } = self;
        if !joint && !from_se.is_empty() {
            notes.push(format!(
            "the model has no joint covariance: {} derivatives (or MMG parameters) are drawn independently from their se",
            from_se.len()
        ));
        } else if !from_se.is_empty() {
            notes.push(format!(
                "{} derivatives outside the covariance are drawn independently from their se: {}",
                from_se.len(),
                from_se.join(", ")
            ));
        }
        if let Some(f) = assume_se.filter(|_| !assumed.is_empty()) {
            notes.push(format!(
            "assumed: a standard error of {} % of the value, independent, for the {} derivatives without one",
            crate::core::text::num_sig(100.0 * f, 3),
            assumed.len()
        ));
        }
        if !fixed.is_empty() {
            notes.push(format!(
                "held at their values (no se; ⟨assume_se⟩ samples them): {}",
                fixed.join(", ")
            ));
        }
    }
}

impl Distribution {
    /// The distribution of a (merged) model's derivatives: its joint covariance where it
    /// has one, its `se` (independent) for derivatives it covers only that way, and with
    /// `assume_se = Some(f)` a relative standard error f·|nd| (independent) for the
    /// derivatives that have neither; the others are held at their values. With
    /// `nearest_psd`, a covariance that is not positive semi-definite is replaced by the
    /// nearest one (negative eigenvalues set to zero) and a note says so.
    ///
    /// # Errors
    /// [`UncertaintyError::NothingToSample`] when the model carries neither covariance nor se (and none is assumed), [`UncertaintyError::NotPositiveSemiDefinite`] for a covariance that is not (unless `nearest_psd`).
    pub fn of(
        model: &CoefficientFile,
        assume_se: Option<f64>,
        nearest_psd: bool,
    ) -> Result<Self, UncertaintyError> {
        if let Some(f) = assume_se.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return Err(UncertaintyError::Options(
                format!(
                    "the assumed standard error {}: {}",
                    crate::core::text::num(f),
                    crate::studies::uncertainty::error::ASSUME_SE_FIX
                )
                .into(),
            ));
        }
        let mut notes = Vec::new();
        let (mut names, mut blocks): (Vec<String>, Vec<Vec<f64>>) = match &model.covariance {
            Some(c) => (c.names.iter().map(Term::name).collect(), c.matrix.clone()),
            None => (Vec::new(), Vec::new()),
        };
        let mut sources = Sources::default();
        for (term, d) in &model.derivatives {
            let n = term.name();
            if names.contains(&n) {
                continue;
            }
            if let Some(var) = sources.variance(&n, d.se, d.nd, assume_se) {
                append_block(&mut names, &mut blocks, vec![n], &[vec![var]]);
            }
        }
        // An MMG block's parameters, by their covariance names (`mmg.rudder.epsilon`): those
        // with an se, and with an assumed se those without one but the given dimensions.
        if let Some(b) = &model.mmg {
            // The block's joint covariances (one per identification step) first.
            let mut joint = 0;
            for c in &b.covariance {
                let fresh: Vec<usize> = (0..c.names.len())
                    .filter(|&i| !names.contains(&c.names[i]))
                    .collect();
                let matrix: Vec<Vec<f64>> = fresh
                    .iter()
                    .map(|&i| fresh.iter().map(|&j| c.matrix[i][j]).collect())
                    .collect();
                let new = fresh.iter().map(|&i| c.names[i].clone()).collect();
                append_block(&mut names, &mut blocks, new, &matrix);
                joint += fresh.len();
            }
            if joint > 0 {
                notes.push(format!(
                    "{joint} MMG parameters are drawn jointly within their identification steps (the block's covariance), the steps independent"
                ));
            }
            for (n, p) in b.parameters() {
                if names.contains(&n) {
                    continue;
                }
                let assume = assume_se.filter(|_| !is_dimension(&n));
                if let Some(var) = sources.variance(&n, p.se(), p.value(), assume) {
                    append_block(&mut names, &mut blocks, vec![n], &[vec![var]]);
                }
            }
        }
        if names.is_empty() {
            return Err(UncertaintyError::NothingToSample);
        }
        sources.describe(model.covariance.is_some(), assume_se, &mut notes);
        let mean: Vec<f64> = names
            .iter()
            .map(|n| nominal(model, n).unwrap_or(0.0))
            .collect();
        let n = names.len();
        let covariance = DMatrix::from_fn(n, n, |i, j| 0.5 * (blocks[i][j] + blocks[j][i]));
        let factor = psd_factor(&covariance, nearest_psd, &mut notes)?;
        let slots = model
            .derivatives
            .terms()
            .map(|t| {
                let c = t.name();
                names.iter().position(|x| *x == c)
            })
            .collect();
        Ok(Distribution {
            slots,
            model: model.clone(),
            names,
            mean,
            covariance,
            factor,
            notes,
        })
    }

    /// Draw `index` of the stream `seed`: θ̂ + F z, z standard normal.
    pub fn draw(&self, seed: u64, index: usize) -> Vec<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(stream_seed(seed, index as u64));
        let z = DVector::from_fn(self.names.len(), |_, _| StandardNormal.sample(&mut rng));
        let x = &self.factor * z;
        self.mean.iter().zip(x.iter()).map(|(m, d)| m + d).collect()
    }

    /// The model with the sampled derivatives set to `values` (nd, and si where the
    /// file gives one).
    pub fn with_values(&self, values: &[f64]) -> CoefficientFile {
        let mut f = self.model.clone();
        f.covariance = None;
        let (rho, lpp, u0) = (f.ship.rho, f.ship.lpp, f.reference_speed);
        for ((term, d), slot) in f.derivatives.iter_mut().zip(&self.slots) {
            if let Some(k) = *slot {
                d.nd = values[k];
                if d.si.is_some() {
                    d.si = Some(values[k] * term.prime_scale(rho, lpp, u0));
                }
            }
        }
        if let Some(b) = f.mmg.as_mut() {
            for (k, name) in self.names.iter().enumerate() {
                if let Some(p) = b.parameter_mut(name) {
                    *p = p.with_value(values[k]);
                }
            }
        }
        f
    }

    /// The sampled derivatives' values in another set of the same model (a bootstrap
    /// replicate): its `nd` by name, 0 where it lacks one.
    pub fn values_of(&self, f: &CoefficientFile) -> Vec<f64> {
        let mut v = vec![0.0; self.names.len()];
        if let Some(b) = &f.mmg {
            for (name, p) in b.parameters() {
                if let Some(k) = self.names.iter().position(|x| *x == name) {
                    v[k] = p.value();
                }
            }
        }
        for (term, d) in &f.derivatives {
            let c = term.name();
            if let Some(k) = self.names.iter().position(|x| *x == c) {
                v[k] = d.nd;
            }
        }
        v
    }

    /// Standard deviations of the sampled derivatives.
    pub fn std(&self) -> Vec<f64> {
        (0..self.names.len())
            .map(|i| self.covariance[(i, i)].max(0.0).sqrt())
            .collect()
    }
}

fn nominal(model: &CoefficientFile, canonical_name: &str) -> Option<f64> {
    if let Some(b) = &model.mmg {
        if let Some((_, p)) = b
            .parameters()
            .into_iter()
            .find(|(n, _)| n == canonical_name)
        {
            return Some(p.value());
        }
    }
    model
        .derivatives
        .iter()
        .find(|(t, _)| t.name() == canonical_name)
        .map(|(_, d)| d.nd)
}

/// Where each sampled value's variance comes from, by name, for the notes.
#[derive(Default)]
struct Sources {
    from_se: Vec<String>,
    assumed: Vec<String>,
    fixed: Vec<String>,
}

impl Sources {
    /// The variance of `name` (value `value`): its se squared, else (with an assumed
    /// relative se) (f · value)², else None (held at its value); the source is noted.
    fn variance(
        &mut self,
        name: &str,
        se: Option<f64>,
        value: f64,
        assume: Option<f64>,
    ) -> Option<f64> {
        match (se, assume) {
            (Some(se), _) => {
                self.from_se.push(name.into());
                Some(se * se)
            }
            (None, Some(f)) => {
                self.assumed.push(name.into());
                Some((f * value).powi(2))
            }
            (None, None) => {
                self.fixed.push(name.into());
                None
            }
        }
    }
}

/// Appends the covariance `m` of `new` (square, in their order) block-diagonally to
/// the growing `names` and `blocks`: independent of what is there.
fn append_block(
    names: &mut Vec<String>,
    blocks: &mut Vec<Vec<f64>>,
    new: Vec<String>,
    m: &[Vec<f64>],
) {
    let (base, k) = (names.len(), new.len());
    for row in blocks.iter_mut() {
        row.extend(std::iter::repeat_n(0.0, k));
    }
    for r in m {
        let mut row = vec![0.0; base + k];
        row[base..].copy_from_slice(r);
        blocks.push(row);
    }
    names.extend(new);
}

/// SplitMix64 of (seed, index): independent streams for the samples.
fn stream_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// F = V √Λ with Λ the eigenvalues of `c`: negative ones beyond rounding are an error
/// (or, with `nearest`, set to zero with a note).
fn psd_factor(
    c: &DMatrix<f64>,
    nearest: bool,
    notes: &mut Vec<String>,
) -> Result<DMatrix<f64>, UncertaintyError> {
    // Eigen-decompose the correlation-scaled matrix (entries of very different sizes).
    let n = c.nrows();
    let sd: Vec<f64> = (0..n).map(|i| c[(i, i)].max(0.0).sqrt()).collect();
    let scale = |i: usize| if sd[i] > 0.0 { sd[i] } else { 1.0 };
    let r = DMatrix::from_fn(n, n, |i, j| c[(i, j)] / (scale(i) * scale(j)));
    let eig = r.symmetric_eigen();
    let largest = eig.eigenvalues.max().max(0.0);
    let smallest = eig.eigenvalues.min();
    let tol = 1e-10 * largest.max(1.0);
    if smallest < -tol {
        if !nearest {
            return Err(UncertaintyError::NotPositiveSemiDefinite {
                smallest: crate::core::text::num_sig(smallest, 3),
                largest: crate::core::text::num_sig(largest, 3),
            });
        }
        notes.push(format!(
            "the covariance was not positive semi-definite (smallest eigenvalue of the correlation matrix {}): the nearest positive semi-definite matrix is used (⟨nearest_psd=True⟩)",
            crate::core::text::num_sig(smallest, 3)
        ));
    }
    let mut f = eig.eigenvectors.clone();
    for k in 0..n {
        let l = eig.eigenvalues[k].max(0.0).sqrt();
        f.column_mut(k).scale_mut(l);
    }
    for i in 0..n {
        f.row_mut(i).scale_mut(scale(i));
    }
    Ok(f)
}
