//! One run's Fourier stage: its fits over the analysed window, their convergence, and
//! the window as columns for the reconstruction check and the figures.

use crate::core::fourier::{Convergence, LsFit};
use crate::core::terms::Force;
use crate::ingest::RunSpec;

/// Per-run results of the Fourier stage.
#[derive(Debug, Clone)]
pub struct RunFit {
    /// The run.
    pub spec: RunSpec,
    /// Fits of X, Y, N over the analysed window.
    pub fits: [LsFit; 3],
    /// Convergence checks of X, Y, N (None: fewer than two periods recorded).
    pub convergence: [Option<Convergence>; 3],
    /// Window sample times.
    pub window_time: Vec<f64>,
    /// The record's X, Y, N over the window (for the reconstruction check).
    pub window_values: [Vec<f64>; 3],
    /// The motion the run's channels measured, when it logs them; `spec.motion` is
    /// this motion when `motion_source` is measured.
    pub measured: Option<crate::ingest::tank::MeasuredMotion>,
}

/// A run's analysed window as columns, SI (N, N m): the record, its Fourier regression
/// and the identified model evaluated along the run's motion, per force X, Y, N
/// (Fig. 6.17 before the nondimensionalization).
#[derive(Debug, Clone, PartialEq)]
pub struct FitColumns {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The record's X, Y, N.
    pub record: [Vec<f64>; 3],
    /// The Fourier series fitted to X, Y, N.
    pub regression: [Vec<f64>; 3],
    /// The identified model's X, Y, N along the motion.
    pub model: [Vec<f64>; 3],
}

impl RunFit {
    /// The analysed window's record, regression and `model` (e.g.
    /// [`crate::identify::IdentifyReport::model_of_run`]) as columns.
    pub fn columns(&self, model: &crate::coefficients::Model) -> FitColumns {
        let t = &self.window_time;
        let m = &self.spec.motion;
        let per = |f: &dyn Fn(usize) -> Vec<f64>| [f(0), f(1), f(2)];
        FitColumns {
            time: t.clone(),
            record: self.window_values.clone(),
            regression: per(&|i| t.iter().map(|&ti| self.fits[i].series.eval(ti)).collect()),
            model: per(&|i| {
                let f = Force::ALL[i];
                t.iter().map(|&ti| model.force(f, &m.state(ti))).collect()
            }),
        }
    }

    /// `[A0, A1, B1, A2, B2, A3, B3]` of a channel.
    pub fn harmonics(&self, f: Force) -> [f64; NH] {
        let v = self.fits[f.index()].series.to_vector();
        let mut h = [0.0; NH];
        h.copy_from_slice(&v[..NH]);
        h
    }
}

/// Harmonics used by the method: `[A0, A1, B1, A2, B2, A3, B3]`.
pub const NH: usize = 7;
