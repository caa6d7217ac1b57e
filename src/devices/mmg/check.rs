//! The MMG block's checks on read, and its open-water curve.

use super::block::{MmgBlock, Prime, Propeller};

/// What is wrong with an MMG block, and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mmg.{what}; fix: {fix}")]
pub struct MmgProblem {
    /// What is wrong (names the parameter).
    pub what: String,
    /// How to fix it.
    pub fix: String,
}

fn problem(what: String, fix: &str) -> MmgProblem {
    MmgProblem {
        what,
        fix: fix.into(),
    }
}

impl MmgBlock {
    /// Checks every value: finite, in its physical range; the K_T curve reaching zero
    /// thrust at some J > 0; a positive rate; the draft where the prime system needs it.
    ///
    /// # Errors
    /// [`MmgProblem`] for a parameter out of its physical range, with the fix.
    pub fn check(&self, draft: Option<f64>) -> Result<(), MmgProblem> {
        for (name, p) in self.parameters() {
            let v = p.value();
            if !v.is_finite() || p.se().is_some_and(|s| !(s.is_finite() && s >= 0.0)) {
                return Err(problem(
                    format!(
                        "{} is not a finite value with a standard error of zero or more",
                        &name[4..]
                    ),
                    "give a number (and an se ≥ 0)",
                ));
            }
        }
        if self.prime == Prime::Mmg && draft.is_none() {
            return Err(problem(
                "prime is mmg, which divides by L·d, but the file gives no ship.draft".into(),
                "give ship.draft in m, or the values in pmm's prime system (\"prime\": \"pmm\")",
            ));
        }
        let p = &self.propeller;
        let r = &self.rudder;
        let positive = [
            ("propeller.diameter_m", p.diameter_m.value()),
            ("rudder.area_m2", r.area_m2.value()),
            ("rudder.height_m", r.height_m.value()),
            ("rudder.f_alpha", r.f_alpha.value()),
            ("rudder.epsilon", r.epsilon.value()),
            ("propeller.c2_plus", p.c2_plus.value()),
            ("propeller.c2_minus", p.c2_minus.value()),
        ];
        for (name, v) in positive {
            if v <= 0.0 {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "give a positive value",
                ));
            }
        }
        let fractions = [
            ("propeller.thrust_deduction", p.thrust_deduction.value()),
            (
                "propeller.wake_fraction_straight",
                p.wake_fraction_straight.value(),
            ),
            ("rudder.tR", r.tR.value()),
        ];
        for (name, v) in fractions {
            if !(0.0..1.0).contains(&v) {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "a deduction or wake fraction lies in [0, 1)",
                ));
            }
        }
        for (name, v) in [
            ("propeller.c1", p.c1.value()),
            ("rudder.kappa", r.kappa.value()),
            ("rudder.gammaR_minus", r.gammaR_minus.value()),
            ("rudder.gammaR_plus", r.gammaR_plus.value()),
        ] {
            if v < 0.0 {
                return Err(problem(
                    format!("{name} is {}", crate::core::text::num(v)),
                    "give a value of zero or more",
                ));
            }
        }
        self.check_rate()?;
        self.check_covariance()?;
        KtCurve::from_block(p)?;
        if let Some([lo, hi]) = r.beta_r_range_deg {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(problem(
                    "rudder.beta_r_range_deg is not a range [low, high] in degrees".into(),
                    "give two finite angles, the lower first",
                ));
            }
        }
        Ok(())
    }

    /// Each covariance block: known names, each once, a finite symmetric square matrix
    /// with a non-negative diagonal.
    fn check_covariance(&self) -> Result<(), MmgProblem> {
        let known: Vec<String> = self.parameters().into_iter().map(|(n, _)| n).collect();
        let fix = "give `names` (covariance names of the block's parameters, each once) and a symmetric n × n `matrix`";
        for (b, c) in self.covariance.iter().enumerate() {
            let n = c.names.len();
            if let Some(bad) = c.names.iter().find(|x| !known.contains(x)) {
                return Err(problem(
                    format!("covariance[{b}] names `{bad}`, not a parameter of the block"),
                    fix,
                ));
            }
            if (1..n).any(|i| c.names[..i].contains(&c.names[i])) {
                return Err(problem(
                    format!("covariance[{b}] names a parameter twice"),
                    fix,
                ));
            }
            let square = c.matrix.len() == n && c.matrix.iter().all(|r| r.len() == n);
            let sound = square
                && (0..n).all(|i| {
                    c.matrix[i][i] >= 0.0
                        && (0..n).all(|j| {
                            let (a, d) = (c.matrix[i][j], c.matrix[j][i]);
                            a.is_finite() && (a - d).abs() <= 1e-9 * a.abs().max(d.abs())
                        })
                });
            if !sound {
                return Err(problem(format!("covariance[{b}] is not a finite symmetric {n} × {n} matrix with a diagonal of zero or more"), fix));
            }
        }
        Ok(())
    }

    fn check_rate(&self) -> Result<(), MmgProblem> {
        let p = &self.propeller;
        if !(p.rps.is_finite() && p.rps > 0.0) {
            return Err(problem(
                format!("propeller.rps is {}", crate::core::text::num(p.rps)),
                "give the rate ahead in rev/s, above zero (the MMG propeller model holds ahead only)",
            ));
        }
        let mut last = f64::NEG_INFINITY;
        for [t, n] in &p.rps_commands {
            if !(t.is_finite() && *t >= last && n.is_finite() && *n > 0.0) {
                return Err(problem(
                    format!(
                        "propeller.rps_commands has [{}, {}]",
                        crate::core::text::num(*t),
                        crate::core::text::num(*n)
                    ),
                    "give [time s, rate rev/s] rows in time order, each rate above zero",
                ));
            }
            last = *t;
        }
        Ok(())
    }
}

/// K_T at J on the table's segment `i` (rows i and i + 1), the last one extended.
fn segment(t: &[[f64; 2]], i: usize, j: f64) -> f64 {
    let i = i.min(t.len() - 2);
    let ([j0, k0], [j1, k1]) = (t[i], t[i + 1]);
    k0 + (j - j0) * (k1 - k0) / (j1 - j0)
}

/// The segment index of an open-water table ([`KtCurve::index`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KtIndex {
    first: f64,
    /// 1 / the cells' width.
    per_step: f64,
    /// The segment at each cell's left edge.
    start: Vec<usize>,
    /// Each segment's slope dK_T/dJ.
    slopes: Vec<f64>,
}

/// The open-water curve K_T(J).
#[derive(Debug, Clone, PartialEq)]
pub enum KtCurve {
    /// k0 + k1 J + k2 J² + …
    Polynomial(Vec<f64>),
    /// Rows \[J, K_T\].
    Table(Vec<[f64; 2]>),
}

impl KtCurve {
    /// The block's curve, checked: exactly one of the two forms, K_T(0) > 0, and a J > 0
    /// where the thrust reaches zero.
    ///
    /// # Errors
    /// [`MmgProblem`] for a propeller without exactly one finite open-water curve
    /// (`kt_polynomial` or `kt_table` with J increasing).
    pub fn from_block(p: &Propeller) -> Result<KtCurve, MmgProblem> {
        let curve = match (&p.kt_polynomial, &p.kt_table) {
            (Some(k), None) if !k.is_empty() && k.iter().all(|c| c.is_finite()) => {
                KtCurve::Polynomial(k.clone())
            }
            (None, Some(t))
                if t.len() >= 2
                    && t.iter().flatten().all(|x| x.is_finite())
                    && t.windows(2).all(|w| w[1][0] > w[0][0]) =>
            {
                KtCurve::Table(t.clone())
            }
            _ => {
                return Err(problem(
                    "propeller needs one open-water curve: kt_polynomial [k0, k1, k2] or kt_table [[J, K_T], ...] with J increasing (both finite)".into(),
                    "give exactly one of the two",
                ))
            }
        };
        if curve.kt(0.0) <= 0.0 {
            return Err(problem(
                format!(
                    "propeller's K_T at J = 0 is {}",
                    crate::core::text::num(curve.kt(0.0))
                ),
                "give the open-water curve of a propeller ahead (K_T > 0 at bollard)",
            ));
        }
        if curve.zero_thrust_j().is_none() {
            return Err(problem(
                "propeller's K_T curve never reaches zero thrust at an advance ratio J > 0 (up to J = 3)".into(),
                "give the open-water curve up to and past its zero-thrust J (measured rows, or a polynomial fitted to them)",
            ));
        }
        Ok(curve)
    }

    /// K_T at J.
    pub fn kt(&self, j: f64) -> f64 {
        match self {
            KtCurve::Polynomial(k) => k.iter().rev().fold(0.0, |acc, c| acc * j + c),
            KtCurve::Table(t) => {
                // The segment holding j (the end segments extended): a binary search.
                let i = t[1..t.len() - 1].partition_point(|row| row[0] < j);
                segment(t, i, j)
            }
        }
    }

    /// An index of the table's segments on a regular grid of J (half its smallest row
    /// spacing), so that the simulator finds a J's segment by one division and at most
    /// a step or two; None for a polynomial.
    pub fn index(&self) -> Option<KtIndex> {
        let KtCurve::Table(t) = self else { return None };
        let (first, last) = (t[0][0], t[t.len() - 1][0]);
        let smallest = t
            .windows(2)
            .map(|w| w[1][0] - w[0][0])
            .fold(f64::INFINITY, f64::min);
        let cells = (((last - first) / (0.5 * smallest)).ceil() as usize).clamp(1, 100_000);
        let step = (last - first) / cells as f64;
        let start = (0..=cells)
            .map(|c| t[1..t.len() - 1].partition_point(|row| row[0] < first + c as f64 * step))
            .collect();
        let slopes = t
            .windows(2)
            .map(|w| (w[1][1] - w[0][1]) / (w[1][0] - w[0][0]))
            .collect();
        Some(KtIndex {
            first,
            per_step: 1.0 / step,
            start,
            slopes,
        })
    }

    /// K_T at J by the table's [`KtIndex`], exactly as [`KtCurve::kt`] gives it.
    #[inline]
    pub fn kt_indexed(&self, j: f64, index: &KtIndex) -> f64 {
        let KtCurve::Table(t) = self else {
            return self.kt(j);
        };
        // Truncation is the floor here (not below zero): no libm call on the hot path.
        let c = (((j - index.first) * index.per_step).max(0.0) as usize).min(index.start.len() - 1);
        // From the segment at the cell's edge to the one holding j: the count of the
        // interior rows below j, as the search counts them.
        let mut i = index.start[c].min(t.len() - 2);
        while i + 1 < t.len() - 1 && t[i + 1][0] < j {
            i += 1;
        }
        while i > 0 && t[i][0] >= j {
            i -= 1;
        }
        t[i][1] + (j - t[i][0]) * index.slopes[i]
    }

    /// The first J > 0 (up to 3) where K_T reaches zero.
    pub fn zero_thrust_j(&self) -> Option<f64> {
        let n = 3000;
        let mut prev = self.kt(0.0);
        for i in 1..=n {
            let j = 3.0 * i as f64 / n as f64;
            let k = self.kt(j);
            if prev > 0.0 && k <= 0.0 {
                return Some(j);
            }
            prev = k;
        }
        None
    }
}
