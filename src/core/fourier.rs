//! Fourier series fits of periodic force records.
//!
//! The series is `A0 + Σ_{k=1..n} (Ak cos kθ + Bk sin kθ)` with `θ = ω (t − t_phase)`,
//! phase zero of the prescribed motion (u = û cos θ etc.). Fits are taken over the last
//! `P` whole periods ending at the record's last sample: the window is the half-open
//! interval `(t_end − P·T, t_end]`.
//!
//! Three routes give the same coefficients on whole-period, uniformly sampled windows:
//! - [`fit_least_squares`]: ordinary least squares on any sampling (adaptive CFD steps
//!   included); also returns the covariance of the coefficients for white residuals;
//! - [`fit_fft`]: rustfft on a window holding an integer number of samples per period;
//!   bin `kP` of an `M`-point FFT gives harmonic `k`: `Ak − iBk = (2/M) e^{−ikθ0} X[kP]`,
//!   `A0 = X[0]/M`;
//! - [`project_naive`]: the direct sums `Ak = (2/M) Σ y cos kθ`, the oracle of the tests.

use nalgebra::{DMatrix, DVector};
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::PI;

/// Coefficients of one fitted series.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FourierSeries {
    /// Circular frequency ω \[rad/s\].
    pub omega: f64,
    /// Time at which θ = 0 \[s\].
    pub phase_time: f64,
    /// Mean A0.
    pub a0: f64,
    /// Cosine coefficients A1..An.
    pub a: Vec<f64>,
    /// Sine coefficients B1..Bn.
    pub b: Vec<f64>,
}

impl FourierSeries {
    /// The order n.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// Cosine coefficient Ak (k = 0 is A0); 0 beyond the order.
    pub fn cos_coef(&self, k: usize) -> f64 {
        if k == 0 {
            self.a0
        } else {
            self.a.get(k - 1).copied().unwrap_or(0.0)
        }
    }

    /// Sine coefficient Bk (k ≥ 1); 0 beyond the order.
    pub fn sin_coef(&self, k: usize) -> f64 {
        self.b.get(k.wrapping_sub(1)).copied().unwrap_or(0.0)
    }

    /// Coefficients as one vector `[A0, A1, B1, A2, B2, ...]` (the LS column order).
    pub fn to_vector(&self) -> Vec<f64> {
        let mut v = vec![self.a0];
        for k in 0..self.order() {
            v.push(self.a[k]);
            v.push(self.b[k]);
        }
        v
    }

    /// From `[A0, A1, B1, ...]`.
    pub fn from_vector(omega: f64, phase_time: f64, v: &[f64]) -> Self {
        let n = (v.len() - 1) / 2;
        FourierSeries {
            omega,
            phase_time,
            a0: v[0],
            a: (0..n).map(|k| v[1 + 2 * k]).collect(),
            b: (0..n).map(|k| v[2 + 2 * k]).collect(),
        }
    }

    /// The series' value at time t.
    pub fn eval(&self, t: f64) -> f64 {
        let th = self.omega * (t - self.phase_time);
        let mut y = self.a0;
        for k in 0..self.order() {
            let kt = (k + 1) as f64 * th;
            y += self.a[k] * kt.cos() + self.b[k] * kt.sin();
        }
        y
    }
}

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FourierError {
    /// The record ends before P whole periods are covered.
    #[error("the record covers {available:.4} s but {periods} period(s) of {period:.4} s are analysed ({needed:.4} s): record longer, or set `periods` lower")]
    TooShort {
        /// Record duration \[s\].
        available: f64,
        /// Needed duration \[s\].
        needed: f64,
        /// Period T \[s\].
        period: f64,
        /// Periods asked for.
        periods: usize,
    },
    /// Not enough samples in the window for the order.
    #[error("{samples} samples in the analysed window, a fit of order {order} needs at least {needed}: sample more densely or lower the order")]
    TooFewSamples {
        /// Samples in window.
        samples: usize,
        /// Fit order.
        order: usize,
        /// Minimum samples.
        needed: usize,
    },
    /// Order outside 1..=8.
    #[error("Fourier order {0} is outside 1 to 8")]
    BadOrder(usize),
    /// The FFT route needs uniform sampling with an integer number of samples per period.
    #[error("the FFT route needs uniform sampling with an integer number of samples per period: {0}; use the least-squares fit")]
    NotFftable(String),
    /// The normal equations are singular (samples bunched in a part of the period).
    #[error("the samples do not determine a Fourier series of order {0} (they leave part of the period uncovered)")]
    Singular(usize),
}

/// A least-squares fit with its statistics.
#[derive(Debug, Clone)]
pub struct LsFit {
    /// The fitted series.
    pub series: FourierSeries,
    /// Samples used.
    pub samples: usize,
    /// RMS of the residual y − fit.
    pub residual_rms: f64,
    /// RMS of the signal in the window (about zero, i.e. including its mean).
    pub signal_rms: f64,
    /// Residual variance estimate σ² = RSS/(M − p).
    pub sigma2: f64,
    /// (BᵀB)⁻¹, in the order `[A0, A1, B1, ...]`: the coefficient covariance is σ²·this.
    pub unscaled_covariance: DMatrix<f64>,
}

impl LsFit {
    /// Standard errors of `[A0, A1, B1, ...]` for white residuals.
    pub fn standard_errors(&self) -> Vec<f64> {
        (0..self.unscaled_covariance.nrows())
            .map(|i| (self.sigma2 * self.unscaled_covariance[(i, i)]).sqrt())
            .collect()
    }
}

/// The sample range of the last `periods` whole periods: indices `i` with
/// `t[i] > t_end − periods·T` (half-open window).
///
/// # Errors
/// [`FourierError::TooShort`] when the record is shorter than `periods` periods.
pub fn window(
    t: &[f64],
    omega: f64,
    periods: usize,
) -> Result<std::ops::Range<usize>, FourierError> {
    let period = 2.0 * PI / omega;
    let needed = periods as f64 * period;
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
        return Err(FourierError::TooShort {
            available: 0.0,
            needed,
            period,
            periods,
        });
    };
    let start_time = last - needed;
    let tol = 1e-9 * period;
    if first > start_time + tol {
        return Err(FourierError::TooShort {
            available: last - first,
            needed,
            period,
            periods,
        });
    }
    let start = t.partition_point(|&x| x <= start_time + tol);
    Ok(start..t.len())
}

/// Fills `row` with `[1, cos θ, sin θ, cos 2θ, sin 2θ, ...]` by the angle-addition
/// recurrence (accurate to rounding for the orders used here).
fn basis_row(theta: f64, order: usize, row: &mut [f64]) {
    row[0] = 1.0;
    let (s1, c1) = theta.sin_cos();
    let (mut c, mut s) = (c1, s1);
    for k in 0..order {
        row[1 + 2 * k] = c;
        row[2 + 2 * k] = s;
        let cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
}

fn check_order(order: usize) -> Result<(), FourierError> {
    if order == 0 || order > 8 {
        return Err(FourierError::BadOrder(order));
    }
    Ok(())
}

/// The basis `[1, cos θ, sin θ, ..., cos nθ, sin nθ]` evaluated once at the samples of a
/// record slice, so that several channels and sub-windows are fitted without evaluating
/// the trigonometric functions again.
#[derive(Debug, Clone)]
pub struct Basis {
    order: usize,
    rows: Vec<f64>,
}

impl Basis {
    /// The basis at times `t` for frequency ω, phase zero at `phase_time`.
    ///
    /// # Errors
    /// [`FourierError::BadOrder`] for an order outside 1–8.
    pub fn new(t: &[f64], omega: f64, phase_time: f64, order: usize) -> Result<Self, FourierError> {
        check_order(order)?;
        let p = 2 * order + 1;
        let mut rows = vec![0.0; t.len() * p];
        for (row, &ti) in rows.chunks_exact_mut(p).zip(t) {
            basis_row(omega * (ti - phase_time), order, row);
        }
        Ok(Basis { order, rows })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.rows.len() / (2 * self.order + 1)
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Least-squares fit of `y` (the samples `range` of the basis) by the normal
    /// equations (the basis is near-orthogonal over whole periods, so they are well
    /// conditioned).
    ///
    /// # Errors
    /// As [`Basis::fit_channels`].
    pub fn fit(
        &self,
        range: std::ops::Range<usize>,
        y: &[f64],
        omega: f64,
        phase_time: f64,
    ) -> Result<LsFit, FourierError> {
        let mut v = self.fit_channels(range, &[y], omega, phase_time)?;
        Ok(v.pop().expect("one channel"))
    }

    /// Least-squares fits of several channels sampled at the same times (the normal
    /// matrix is formed once).
    ///
    /// # Errors
    /// [`FourierError::TooFewSamples`] when the range holds fewer samples than
    /// coefficients; [`FourierError::Singular`] when the normal matrix cannot be solved.
    pub fn fit_channels(
        &self,
        range: std::ops::Range<usize>,
        ys: &[&[f64]],
        omega: f64,
        phase_time: f64,
    ) -> Result<Vec<LsFit>, FourierError> {
        let order = self.order;
        let p = 2 * order + 1;
        let m = range.len();
        for y in ys {
            assert_eq!(m, y.len(), "one value per sample of the range");
        }
        if m < p + 1 {
            return Err(FourierError::TooFewSamples {
                samples: m,
                order,
                needed: p + 1,
            });
        }
        let rows = &self.rows[range.start * p..range.end * p];
        let mut ata = DMatrix::<f64>::zeros(p, p);
        for row in rows.chunks_exact(p) {
            for i in 0..p {
                for j in 0..=i {
                    ata[(i, j)] += row[i] * row[j];
                }
            }
        }
        for i in 0..p {
            for j in 0..i {
                ata[(j, i)] = ata[(i, j)];
            }
        }
        let chol = ata.cholesky().ok_or(FourierError::Singular(order))?;
        let inv = chol.inverse();
        ys.iter()
            .map(|y| {
                let mut aty = DVector::<f64>::zeros(p);
                let mut sum_y2 = 0.0;
                for (row, &yi) in rows.chunks_exact(p).zip(y.iter()) {
                    for i in 0..p {
                        aty[i] += row[i] * yi;
                    }
                    sum_y2 += yi * yi;
                }
                let coef = chol.solve(&aty);
                let rss: f64 = rows
                    .chunks_exact(p)
                    .zip(y.iter())
                    .map(|(row, &yi)| {
                        let f: f64 = row.iter().zip(coef.iter()).map(|(a, b)| a * b).sum();
                        (yi - f) * (yi - f)
                    })
                    .sum();
                Ok(LsFit {
                    series: FourierSeries::from_vector(omega, phase_time, coef.as_slice()),
                    samples: m,
                    residual_rms: (rss / m as f64).sqrt(),
                    signal_rms: (sum_y2 / m as f64).sqrt(),
                    sigma2: rss / (m - p) as f64,
                    unscaled_covariance: inv.clone(),
                })
            })
            .collect()
    }

    /// The convergence check of Fig. 6.4 on two sub-ranges of the basis.
    pub fn convergence(
        &self,
        last: std::ops::Range<usize>,
        prev: std::ops::Range<usize>,
        y_last: &[f64],
        y_prev: &[f64],
    ) -> Option<Convergence> {
        let f_last = self.fit(last, y_last, 1.0, 0.0).ok()?;
        let f_prev = self.fit(prev, y_prev, 1.0, 0.0).ok()?;
        Some(Convergence::between(&f_last, &f_prev))
    }
}

/// Least-squares fit of order `order` to samples `(t, y)` (any sampling). `t` and `y`
/// are the window's samples.
///
/// # Errors
/// As [`Basis::new`] and [`Basis::fit_channels`].
pub fn fit_least_squares(
    t: &[f64],
    y: &[f64],
    omega: f64,
    phase_time: f64,
    order: usize,
) -> Result<LsFit, FourierError> {
    Basis::new(t, omega, phase_time, order)?.fit(0..t.len(), y, omega, phase_time)
}

/// Samples per period when `t` is uniform with an integer number of samples per period.
///
/// # Errors
/// [`FourierError::NotFftable`] for fewer than three samples, a sampling that is not
/// uniform, or a period that holds no whole number of samples.
pub fn samples_per_period(t: &[f64], omega: f64) -> Result<usize, FourierError> {
    if t.len() < 3 {
        return Err(FourierError::NotFftable("fewer than 3 samples".into()));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let uniform = t
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt);
    if !uniform {
        return Err(FourierError::NotFftable(
            "the time steps are not uniform".into(),
        ));
    }
    let period = 2.0 * PI / omega;
    let n = period / dt;
    let nr = n.round();
    if (n - nr).abs() > 1e-6 * n || nr < 1.0 {
        return Err(FourierError::NotFftable(format!(
            "T/Δt = {n:.6} is not an integer"
        )));
    }
    Ok(nr as usize)
}

/// The period of the strongest oscillation of `y(t)` (its mean removed): the peak of
/// its discrete spectrum over the whole record, sampled as if uniform at the mean step.
/// The resolution is the record's length over the peak's bin; None for fewer than 8
/// samples, a constant record or a record of no duration.
///
/// ```
/// let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.5).collect();
/// let y: Vec<f64> = t.iter().map(|t| (std::f64::consts::TAU * t / 50.0).sin()).collect();
/// let p = pmm::core::fourier::dominant_period(&t, &y).unwrap();
/// assert!((p - 50.0).abs() < 1.0);
/// ```
pub fn dominant_period(t: &[f64], y: &[f64]) -> Option<f64> {
    let n = t.len().min(y.len());
    let span = t.get(n.checked_sub(1)?)? - t.first()?;
    if n < 8 || span.is_nan() || span <= 0.0 {
        return None;
    }
    let mean = y[..n].iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = y[..n].iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let (k, peak) = (1..n / 2)
        .map(|k| (k, buf[k].norm_sqr()))
        .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
    (k > 0 && peak > 0.0).then(|| span * n as f64 / (n - 1) as f64 / k as f64)
}

/// FFT route: `t`, `y` hold exactly `P·N` uniform samples, N per period.
///
/// # Errors
/// [`FourierError::BadOrder`] for an order outside 1–8; [`FourierError::NotFftable`]
/// when the samples are not whole uniform periods; [`FourierError::TooFewSamples`] when
/// a period holds too few samples for the order.
pub fn fit_fft(
    t: &[f64],
    y: &[f64],
    omega: f64,
    phase_time: f64,
    order: usize,
) -> Result<FourierSeries, FourierError> {
    check_order(order)?;
    let n = samples_per_period(t, omega)?;
    let m = t.len();
    if m % n != 0 {
        return Err(FourierError::NotFftable(format!(
            "{m} samples are not a whole number of periods of {n} samples"
        )));
    }
    let periods = m / n;
    if 2 * order >= n {
        return Err(FourierError::TooFewSamples {
            samples: n,
            order,
            needed: 2 * order + 1,
        });
    }
    let mut buf: Vec<Complex<f64>> = y.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    let theta0 = omega * (t[0] - phase_time);
    let scale = 2.0 / m as f64;
    let mut a = Vec::with_capacity(order);
    let mut b = Vec::with_capacity(order);
    for k in 1..=order {
        let rot = Complex::from_polar(1.0, -(k as f64) * theta0);
        let c = buf[k * periods] * rot * scale; // = Ak − i Bk
        a.push(c.re);
        b.push(-c.im);
    }
    Ok(FourierSeries {
        omega,
        phase_time,
        a0: buf[0].re / m as f64,
        a,
        b,
    })
}

/// Naive projection on a whole-period uniform window (the test oracle):
/// `A0 = mean`, `Ak = (2/M) Σ y cos kθ`, `Bk = (2/M) Σ y sin kθ`.
pub fn project_naive(
    t: &[f64],
    y: &[f64],
    omega: f64,
    phase_time: f64,
    order: usize,
) -> FourierSeries {
    let m = t.len() as f64;
    let a0 = y.iter().sum::<f64>() / m;
    let mut a = vec![0.0; order];
    let mut b = vec![0.0; order];
    for k in 1..=order {
        for (&ti, &yi) in t.iter().zip(y) {
            let th = k as f64 * omega * (ti - phase_time);
            a[k - 1] += 2.0 / m * yi * th.cos();
            b[k - 1] += 2.0 / m * yi * th.sin();
        }
    }
    FourierSeries {
        omega,
        phase_time,
        a0,
        a,
        b,
    }
}

/// The convergence check of Fig. 6.4: the change of each coefficient between the last
/// period and the one before, relative to the RMS of the signal over the last period.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Convergence {
    /// `|c_last − c_prev| / rms_last` for `[A0, A1, B1, ...]`.
    pub relative_change: Vec<f64>,
    /// The largest of them.
    pub max_relative_change: f64,
}

impl Convergence {
    /// The change from the previous period's fit to the last one's, relative to the
    /// last period's signal RMS.
    pub fn between(last: &LsFit, prev: &LsFit) -> Self {
        let scale = last.signal_rms.max(f64::MIN_POSITIVE);
        let relative_change: Vec<f64> = last
            .series
            .to_vector()
            .iter()
            .zip(prev.series.to_vector())
            .map(|(a, b)| (a - b).abs() / scale)
            .collect();
        let max_relative_change = relative_change.iter().cloned().fold(0.0, f64::max);
        Convergence {
            relative_change,
            max_relative_change,
        }
    }
}

/// Compares the fits of the last and the previous period. `None` when the record holds
/// fewer than two whole periods.
pub fn convergence(
    t: &[f64],
    y: &[f64],
    omega: f64,
    phase_time: f64,
    order: usize,
) -> Option<Convergence> {
    let last = window(t, omega, 1).ok()?;
    let two = window(t, omega, 2).ok()?;
    let basis = Basis::new(&t[two.clone()], omega, phase_time, order).ok()?;
    let split = last.start - two.start;
    basis.convergence(
        split..two.len(),
        0..split,
        &y[last.clone()],
        &y[two.start..last.start],
    )
}

#[cfg(test)]
mod tests {

    use crate::core::fourier::{fit_least_squares, window, FourierError, PI};
    fn signal(t: f64, omega: f64) -> f64 {
        let th = omega * (t - 3.0);
        1.5 + 2.0 * th.cos() - 0.5 * th.sin() + 0.25 * (2.0 * th).cos() + 0.125 * (3.0 * th).sin()
    }

    #[test]
    fn ls_recovers_a_trig_polynomial_on_irregular_samples() {
        let omega = 0.7;
        let mut t = Vec::new();
        let mut x = 0.0;
        let mut k = 0u64;
        while x < 40.0 {
            t.push(x);
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            x += 0.01 + 0.05 * ((k >> 33) as f64 / (1u64 << 31) as f64);
        }
        let y: Vec<f64> = t.iter().map(|&t| signal(t, omega)).collect();
        let w = window(&t, omega, 2).unwrap();
        let f = fit_least_squares(&t[w.clone()], &y[w], omega, 3.0, 4).unwrap();
        let v = f.series.to_vector();
        let want = [1.5, 2.0, -0.5, 0.25, 0.0, 0.0, 0.125, 0.0, 0.0];
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{v:?}");
        }
    }

    #[test]
    fn window_is_half_open_and_checks_length() {
        let omega = 2.0 * PI; // T = 1
        let t: Vec<f64> = (0..=40).map(|i| i as f64 * 0.1).collect(); // 0..4 s
        let w = window(&t, omega, 2).unwrap();
        assert_eq!(w.len(), 20);
        assert!(window(&t, omega, 4).is_ok());
        assert!(matches!(
            window(&t, omega, 5),
            Err(FourierError::TooShort { .. })
        ));
    }
}
