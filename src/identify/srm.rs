//! The single-run and multiple-run solves (Tab. 5.5, Eq. 5.21–5.25) and the sway-yaw
//! system (Eq. 5.27–5.29), as least squares over the harmonics with their covariance.

use crate::core::motion::{Motion, TestKind};
use crate::core::terms::{Force, Term, Var};
use crate::identify::run_fit::NH;
use nalgebra::{DMatrix, DVector};

/// The pure-test unknowns for variable x: `[T0, Tx, Txdot, Txx, Txdotx, Txxx, Txdotxx]`.
pub(super) fn pure_terms(force: Force, x: Var, xdot: Var) -> [Term; 7] {
    [
        Term::constant(force),
        Term::of(force, &[x]),
        Term::of(force, &[xdot]),
        Term::of(force, &[x, x]),
        Term::of(force, &[xdot, x]),
        Term::of(force, &[x, x, x]),
        Term::of(force, &[xdot, x, x]),
    ]
}

pub(super) fn test_vars(kind: TestKind) -> (Var, Var) {
    match kind {
        TestKind::Surge => (Var::U, Var::Udot),
        TestKind::Sway => (Var::V, Var::Vdot),
        TestKind::Yaw => (Var::R, Var::Rdot),
        TestKind::SwayYaw => unreachable!("combined runs have no single variable"),
    }
}

pub(super) fn amplitude(m: &Motion) -> f64 {
    match m.kind {
        TestKind::Surge => m.u_amp,
        TestKind::Sway => m.v_amp,
        TestKind::Yaw => m.r_amp,
        TestKind::SwayYaw => f64::NAN,
    }
}

/// The 7×7 matrix of Eq. 5.22 for amplitude `a` and frequency `w`.
pub fn srm_matrix(a: f64, w: f64) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(NH, 7);
    m[(0, 0)] = 1.0;
    m[(0, 3)] = 0.5 * a * a;
    m[(1, 1)] = a;
    m[(1, 5)] = 0.75 * a.powi(3);
    m[(2, 2)] = -a * w;
    m[(2, 6)] = -0.25 * w * a.powi(3);
    m[(3, 3)] = 0.5 * a * a;
    m[(4, 4)] = -0.5 * w * a * a;
    m[(5, 5)] = 0.25 * a.powi(3);
    m[(6, 6)] = -0.25 * w * a.powi(3);
    m
}

/// Least squares with column equilibration (the columns differ by orders of magnitude).
pub(super) fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, f64) {
    let norms: Vec<f64> = (0..a.ncols())
        .map(|j| a.column(j).norm().max(f64::MIN_POSITIVE))
        .collect();
    let mut s = a.clone();
    for (j, n) in norms.iter().enumerate() {
        s.column_mut(j).scale_mut(1.0 / n);
    }
    let svd = s.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let x = svd.solve(b, 1e-14 * smax).expect("u and v computed");
    let x = DVector::from_iterator(x.len(), x.iter().zip(&norms).map(|(v, n)| v / n));
    (
        x,
        if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        },
    )
}

/// Solves the stacked Eq. 5.22 systems of one pure test: `runs` holds (amplitude x̂,
/// ω, `[A0, A1, B1, A2, B2, A3, B3]`) of each run of one channel. Returns
/// `[T0, Tx, Tẋ, Txx, Tẋx, Txxx, Tẋxx]`: exactly Tab. 5.5 for one run, the
/// least-squares multiple-run solution for several.
pub fn solve_pure(runs: &[(f64, f64, [f64; NH])]) -> [f64; 7] {
    let mut a = DMatrix::zeros(NH * runs.len(), 7);
    let mut b = DVector::zeros(NH * runs.len());
    for (i, (amp, w, h)) in runs.iter().enumerate() {
        a.view_mut((NH * i, 0), (NH, 7))
            .copy_from(&srm_matrix(*amp, *w));
        for k in 0..NH {
            b[NH * i + k] = h[k];
        }
    }
    let (sol, _) = lstsq(&a, &b);
    let mut out = [0.0; 7];
    out.copy_from_slice(sol.as_slice());
    out
}

/// The combined sway-yaw solution of one channel (Eq. 5.27–5.29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwayYawSolution {
    /// T0 of the first run: A0(1) − A2(1).
    pub t0: f64,
    /// Trv: 2 A2(1)/(r̂1 v̂1) of the first run for one or two runs (Tab. 5.5), the least
    /// squares over every run's A2 for more.
    pub trv: f64,
    /// Trrv and Tvvr from the A3 equations of all runs (None with one run).
    pub trrv_tvvr: Option<(f64, f64)>,
}

/// Solves Eq. 5.29 for one channel. `runs` holds (v̂, r̂, harmonics of the remainder
/// T − T_k) of each combined run, the first being run (1) of Tab. 5.5.
pub fn solve_sway_yaw(runs: &[(f64, f64, [f64; NH])]) -> SwayYawSolution {
    let (v1, r1, h1) = runs[0];
    let n = runs.len();
    // Two runs: Eq. 5.29 exactly (A3 rows). More: the multiple-run least squares over
    // the A1 and A3 rows of every run, which both carry r̂²v̂ Trrv + v̂²r̂ Tvvr.
    let trrv_tvvr = (n >= 2).then(|| {
        let rows: Vec<(f64, usize)> = if n == 2 {
            vec![(0.25, 5)]
        } else {
            vec![(0.75, 1), (0.25, 5)]
        };
        let mut a = DMatrix::zeros(n * rows.len(), 2);
        let mut b = DVector::zeros(n * rows.len());
        for (i, (v, r, h)) in runs.iter().enumerate() {
            for (j, &(c, k)) in rows.iter().enumerate() {
                let row = i * rows.len() + j;
                a[(row, 0)] = c * r * r * v;
                a[(row, 1)] = c * v * v * r;
                b[row] = h[k];
            }
        }
        let (sol, _) = lstsq(&a, &b);
        (sol[0], sol[1])
    });
    let trv = if n > 2 {
        let (num, den) = runs.iter().fold((0.0, 0.0), |(p, q), (v, r, h)| {
            let c = 0.5 * r * v;
            (p + c * h[3], q + c * c)
        });
        num / den
    } else {
        2.0 * h1[3] / (r1 * v1)
    };
    SwayYawSolution {
        t0: h1[0] - h1[3],
        trv,
        trrv_tvvr,
    }
}
