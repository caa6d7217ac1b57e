//! The model compiled for evaluation: what [`ShipModel::system_at`] walks at every
//! call, done once. Each monomial becomes a product of entries of a per-state table of
//! the powers of Δu, v, r, δ and their absolute values; each term's constant
//! ½ρL^q·nd (·U0^p with a fixed prime speed) is premultiplied; the acceleration terms
//! that do not depend on the state are gathered into the mass matrix, whose inverse is
//! then computed once. [`ShipModel::system_by_terms`] keeps the term-by-term
//! evaluation as the reference it is tested against.

use crate::coefficients::SpeedScaling;
use crate::core::terms::{Factor, Var};
use nalgebra::{Matrix3, Vector3};

/// A term with its nondimensional value, split for fast evaluation.
#[derive(Debug, Clone)]
pub(super) struct SimTerm {
    pub(super) force: usize,
    pub(super) nd: f64,
    /// Factors other than the acceleration.
    pub(super) rest: Vec<Factor>,
    /// 0, 1, 2 for u̇, v̇, ṙ; None for a velocity term.
    pub(super) accel: Option<usize>,
    /// ½ρ L^q of the prime divisor (q with N's extra L).
    pub(super) l_scale: f64,
    /// The power p of U in the prime divisor.
    pub(super) u_power: i32,
}

/// Δu, v, r, δ, |Δu|, |v|, |r|, |δ|.
const BASES: usize = 8;

fn base(f: &Factor) -> usize {
    let i = match f.var {
        Var::U => 0,
        Var::V => 1,
        Var::R => 2,
        // Acceleration factors are taken out of `rest` before compiling.
        _ => 3,
    };
    if f.plain {
        i
    } else {
        i + 4
    }
}

/// A distinct monomial (with its power of U): a product of power-table entries.
#[derive(Debug, Clone, PartialEq)]
struct Monomial {
    /// Power-table indices (base × (max power + 1) + power).
    idx: Vec<u16>,
    u_power: i32,
}

/// A model's terms ready for fast evaluation: `F = C · m(state)` with `m` the vector of
/// the distinct monomials (times U^p) and C a dense 3 × K matrix of ½ρL^q·nd.
#[derive(Debug, Clone)]
pub(super) struct CompiledModel {
    /// Highest power of any base in any monomial.
    max_power: usize,
    /// The bases that occur (the others' table rows stay unfilled).
    bases: Vec<usize>,
    /// Power-table indices of each monomial, padded with the table's 1 (index 0).
    factors: Vec<[u16; GROUPS]>,
    /// U powers of the monomials, as offsets into the per-state U-power table.
    u_offsets: Vec<u8>,
    /// Lowest U power.
    u_min: i32,
    /// Number of U powers from `u_min`.
    u_count: usize,
    /// The columns of C: (X, Y, N) coefficients of each monomial.
    columns: Vec<[f64; 3]>,
    /// Acceleration terms whose factor depends on the state: (row, column, coefficient,
    /// monomial).
    varying: Vec<(usize, usize, f64, Monomial)>,
    /// Rigid-body mass matrix with the constant acceleration terms.
    pub(super) mass: Matrix3<f64>,
    /// Its inverse, when no acceleration term varies.
    pub(super) mass_inverse: Option<Matrix3<f64>>,
}

/// Largest power of one base the compiled form tabulates (higher: term by term).
const MAX_POWER: usize = 8;

/// Most distinct bases in one monomial the compiled form takes (more: term by term).
const GROUPS: usize = 4;

/// Most distinct powers of U the compiled form tabulates (more: term by term).
const U_POWERS: usize = 16;

impl CompiledModel {
    /// Compiles `terms` with the rigid-body mass matrix `rigid`; None when a monomial
    /// has a power above [`MAX_POWER`] or the terms more than [`U_POWERS`] powers of U
    /// (the model is then evaluated term by term).
    pub(super) fn new(
        terms: &[SimTerm],
        scaling: SpeedScaling,
        u0: f64,
        rigid: Matrix3<f64>,
    ) -> Option<Self> {
        let fixed_speed = scaling == SpeedScaling::Fixed;
        let stride = MAX_POWER + 1;
        let mut monomials: Vec<Monomial> = Vec::new();
        let mut coefs: Vec<(usize, usize, f64)> = Vec::new();
        let mut varying = Vec::new();
        let mut mass = rigid;
        let mut max_power = 1;
        for t in terms {
            // Runs of equal factors (the factors are in canonical order).
            let mut groups: Vec<(usize, usize)> = Vec::new();
            for f in &t.rest {
                let b = base(f);
                match groups.last_mut() {
                    Some((last, p)) if *last == b => *p += 1,
                    _ => groups.push((b, 1)),
                }
            }
            if groups.len() > GROUPS || groups.iter().any(|&(_, p)| p > MAX_POWER) {
                return None;
            }
            max_power = groups.iter().map(|g| g.1).fold(max_power, usize::max);
            let mut coef = t.nd * t.l_scale;
            let mut u_power = t.u_power;
            if fixed_speed || u_power == 0 {
                coef *= u0.powi(u_power);
                u_power = 0;
            }
            let mono = Monomial {
                idx: groups
                    .iter()
                    .map(|&(b, p)| (b * stride + p) as u16)
                    .collect(),
                u_power,
            };
            match t.accel {
                Some(k) if mono.idx.is_empty() && u_power == 0 => mass[(t.force, k)] -= coef,
                Some(k) => varying.push((t.force, k, coef, mono)),
                None => {
                    let k = match monomials.iter().position(|m| *m == mono) {
                        Some(k) => k,
                        None => {
                            monomials.push(mono);
                            monomials.len() - 1
                        }
                    };
                    coefs.push((t.force, k, coef));
                }
            }
        }
        let mut columns = vec![[0.0; 3]; monomials.len()];
        for (f, k, c) in coefs {
            columns[k][f] += c;
        }
        let u_min = monomials.iter().map(|m| m.u_power).min().unwrap_or(0);
        let u_max = monomials.iter().map(|m| m.u_power).max().unwrap_or(0);
        if u_max - u_min >= U_POWERS as i32 {
            return None;
        }
        // Index 0 is base Δu to the power 0: the table's 1.
        let factors = monomials
            .iter()
            .map(|m| std::array::from_fn(|g| m.idx.get(g).copied().unwrap_or(0)))
            .collect();
        let mass_inverse = if varying.is_empty() {
            mass.try_inverse()
        } else {
            None
        };
        let mut bases: Vec<usize> = monomials
            .iter()
            .chain(varying.iter().map(|v| &v.3))
            .flat_map(|m| m.idx.iter().map(|&i| i as usize / stride))
            .collect();
        bases.sort_unstable();
        bases.dedup();
        Some(CompiledModel {
            max_power,
            bases,
            u_offsets: monomials
                .iter()
                .map(|m| (m.u_power - u_min) as u8)
                .collect(),
            factors,
            u_min,
            u_count: (u_max - u_min + 1) as usize,
            columns,
            varying,
            mass,
            mass_inverse,
        })
    }

    /// The hull terms' forces and the mass matrix at a state `x` = (Δu, v, r, δ),
    /// `speed` the prime-system speed: F added into `f`; M returned when it varies with
    /// the state (else [`Self::mass`] holds it), its state-dependent acceleration terms
    /// weighed by `varying` (the identified terms' share of a low-speed handover; at 0
    /// they are left out).
    pub(super) fn evaluate(
        &self,
        x: [f64; 4],
        speed: f64,
        varying: f64,
        f: &mut Vector3<f64>,
    ) -> Option<Matrix3<f64>> {
        const STRIDE: usize = MAX_POWER + 1;
        if self.factors.is_empty() && self.varying.is_empty() {
            // No term (a model of devices alone, an MMG block): nothing to add.
            return None;
        }
        let mut table = [1.0f64; BASES * STRIDE];
        for &b in &self.bases {
            let v = if b < 4 { x[b] } else { x[b - 4].abs() };
            for p in 1..=self.max_power {
                table[b * STRIDE + p] = table[b * STRIDE + p - 1] * v;
            }
        }
        // U^p for the powers that occur, by multiplication from the lowest (with a
        // fixed prime speed every power was folded into the coefficients: U^0 alone).
        let mut upow = [1.0f64; U_POWERS];
        upow[0] = speed.powi(self.u_min);
        for k in 1..self.u_count {
            upow[k] = upow[k - 1] * speed;
        }
        let product = |idx: &[u16]| idx.iter().fold(1.0, |m, &i| m * table[i as usize]);
        let mut sums = [0.0f64; 3];
        for ((ix, &off), col) in self.factors.iter().zip(&self.u_offsets).zip(&self.columns) {
            // Branch-free: every monomial is a product of four entries (padded with 1).
            let m = table[ix[0] as usize]
                * table[ix[1] as usize]
                * table[ix[2] as usize]
                * table[ix[3] as usize]
                * upow[off as usize];
            sums[0] += col[0] * m;
            sums[1] += col[1] * m;
            sums[2] += col[2] * m;
        }
        for c in 0..3 {
            f[c] += sums[c];
        }
        if self.varying.is_empty() || varying == 0.0 {
            return None;
        }
        let mut mm = self.mass;
        for (row, col, coef, mono) in &self.varying {
            let up = if mono.u_power == 0 {
                1.0
            } else {
                speed.powi(mono.u_power)
            };
            mm[(*row, *col)] -= varying * coef * up * product(&mono.idx);
        }
        Some(mm)
    }
}
