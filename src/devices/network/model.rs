//! The Bayesian-regularized network: its layers, its training and its evaluation.

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Errors of network training and use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NetworkError {
    /// Layer sizes that make no network.
    #[error("layers {}: give at least one input, one output and no empty layer", .0.iter().map(|s| s.to_string()).collect::<Vec<_>>().join("-"))]
    Layers(Vec<usize>),
    /// Data that do not fit the network.
    #[error("{0}")]
    Data(String),
    /// A network file that cannot be read or is not a consistent `pmm-network/1` file.
    #[error("{path}: {message}; fix: {fix}", fix = self.fix_text())]
    File {
        /// File.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Linear map of a variable from \[min, max\] to \[−1, 1\] (MATLAB's `mapminmax`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scaling {
    /// Value mapped to −1.
    pub min: f64,
    /// Value mapped to +1.
    pub max: f64,
}

impl Scaling {
    /// The scaling of the values (a constant maps to 0).
    pub fn of(values: &[f64]) -> Self {
        let (min, max) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        Scaling { min, max }
    }

    /// The identity (no normalization).
    pub fn identity() -> Self {
        Scaling {
            min: -1.0,
            max: 1.0,
        }
    }

    /// Value → \[−1, 1\].
    pub fn forward(&self, x: f64) -> f64 {
        if self.max > self.min {
            2.0 * (x - self.min) / (self.max - self.min) - 1.0
        } else {
            0.0
        }
    }

    /// \[−1, 1\] → value.
    pub fn inverse(&self, z: f64) -> f64 {
        if self.max > self.min {
            self.min + (z + 1.0) * (self.max - self.min) / 2.0
        } else {
            self.min
        }
    }

    /// d value / d z.
    pub fn slope(&self) -> f64 {
        if self.max > self.min {
            (self.max - self.min) / 2.0
        } else {
            0.0
        }
    }
}

/// A multilayer perceptron: tanh hidden layers, a linear output layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mlp {
    /// Sizes from input to output, e.g. `[3, 12, 1]`.
    pub sizes: Vec<usize>,
    /// Parameters in the documented order.
    pub weights: Vec<f64>,
}

impl Mlp {
    /// A network of these sizes with all parameters zero.
    ///
    /// # Errors
    /// [`NetworkError::Layers`] for a layer list without an input, an output, or with an empty layer.
    pub fn zeros(sizes: &[usize]) -> Result<Self, NetworkError> {
        if sizes.len() < 2 || sizes.contains(&0) {
            return Err(NetworkError::Layers(sizes.to_vec()));
        }
        let l = sizes.windows(2).map(|w| w[1] * (w[0] + 1)).sum();
        Ok(Mlp {
            sizes: sizes.to_vec(),
            weights: vec![0.0; l],
        })
    }

    /// A network with weights drawn from N(0, 1/fan-in) (biases N(0, 1)), seeded.
    ///
    /// # Errors
    /// [`NetworkError::Layers`] for a layer list without an input, an output, or with an empty layer.
    pub fn random(sizes: &[usize], rng: &mut impl Rng) -> Result<Self, NetworkError> {
        let mut net = Self::zeros(sizes)?;
        let mut k = 0;
        for w in sizes.windows(2) {
            let (nin, nout) = (w[0], w[1]);
            let nw = Normal::new(0.0, 1.0 / (nin as f64).sqrt()).expect("positive sd");
            for _ in 0..nin * nout {
                net.weights[k] = nw.sample(rng);
                k += 1;
            }
            let nb = Normal::new(0.0, 1.0).expect("positive sd");
            for _ in 0..nout {
                net.weights[k] = nb.sample(rng);
                k += 1;
            }
        }
        Ok(net)
    }

    /// Number of parameters l.
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// True for a network without parameters (never, once built).
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// Outputs for one (already normalized) input.
    pub fn forward(&self, x: &[f64]) -> Vec<f64> {
        self.forward_grad(x, None)
    }

    /// Outputs; with `grad`, also ∂y₀/∂w of the first output into it (length l).
    fn forward_grad(&self, x: &[f64], grad: Option<&mut [f64]>) -> Vec<f64> {
        let nl = self.sizes.len() - 1;
        // Activations of every layer (input first).
        let mut acts: Vec<Vec<f64>> = Vec::with_capacity(nl + 1);
        acts.push(x.to_vec());
        let mut offsets = Vec::with_capacity(nl);
        let mut k = 0;
        for (li, w) in self.sizes.windows(2).enumerate() {
            let (nin, nout) = (w[0], w[1]);
            offsets.push(k);
            let a = &acts[li];
            let mut out = vec![0.0; nout];
            for (j, o) in out.iter_mut().enumerate() {
                let row = &self.weights[k + j * nin..k + (j + 1) * nin];
                let mut c = self.weights[k + nin * nout + j];
                for (wi, ai) in row.iter().zip(a) {
                    c += wi * ai;
                }
                *o = if li + 1 < nl { c.tanh() } else { c };
            }
            k += nout * (nin + 1);
            acts.push(out);
        }
        if let Some(g) = grad {
            // Backward pass for output 0: delta = ∂y₀/∂c of each layer's neurons.
            let mut delta: Vec<f64> = (0..self.sizes[nl]).map(|j| (j == 0) as u8 as f64).collect();
            for li in (0..nl).rev() {
                let (nin, nout) = (self.sizes[li], self.sizes[li + 1]);
                let k = offsets[li];
                let a = &acts[li];
                for j in 0..nout {
                    for i in 0..nin {
                        g[k + j * nin + i] = delta[j] * a[i];
                    }
                    g[k + nin * nout + j] = delta[j];
                }
                if li > 0 {
                    let mut prev = vec![0.0; nin];
                    for (i, p) in prev.iter_mut().enumerate() {
                        let mut s = 0.0;
                        for (j, dj) in delta.iter().enumerate() {
                            s += dj * self.weights[k + j * nin + i];
                        }
                        // tanh' = 1 − h² of the layer below's output.
                        *p = s * (1.0 - a[i] * a[i]);
                    }
                    delta = prev;
                }
            }
        }
        acts.pop().expect("output layer")
    }

    /// ∂y/∂w for one input (first output).
    pub fn gradient(&self, x: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.len()];
        self.forward_grad(x, Some(&mut g));
        g
    }
}

/// The damping of the Levenberg–Marquardt step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Damping {
    /// λ held constant, every step taken (the Tab. 4.7 example: λ = 20).
    Constant(f64),
    /// Marquardt's rule from an initial λ: ×0.1 after a step that lowers F, ×10 and
    /// retry otherwise, up to `max`.
    Adaptive {
        /// Initial λ.
        initial: f64,
        /// Largest λ before the training stops.
        max: f64,
    },
}

/// Options of Bayesian-regularized training.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainOptions {
    /// Iterations (LM steps with a hyperparameter update each).
    pub iterations: usize,
    /// Damping.
    pub damping: Damping,
    /// Stop when the relative change of F and of γ over an iteration are both below this
    /// (0: run all iterations).
    pub tolerance: f64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            iterations: 500,
            damping: Damping::Adaptive {
                initial: 0.005,
                max: 1e10,
            },
            tolerance: 1e-10,
        }
    }
}

/// The state after an iteration (Tab. 4.7's columns).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Iterate {
    /// Iteration number (1 = the initial weights, as in Tab. 4.7).
    pub iteration: usize,
    /// Parameters.
    pub weights: Vec<f64>,
    /// α.
    pub alpha: f64,
    /// β.
    pub beta: f64,
    /// γ, the effective number of parameters.
    pub gamma: f64,
    /// E_D = Σ e².
    pub ed: f64,
    /// E_W = Σ w².
    pub ew: f64,
}

/// The outcome of training.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trained {
    /// The trained network.
    pub net: Mlp,
    /// Every iterate (the first is the initial state).
    pub trace: Vec<Iterate>,
    /// Why training stopped: `iterations`, `converged` or `damping`.
    pub stop: &'static str,
}

pub(in crate::devices::network) fn errors(
    net: &Mlp,
    x: &[Vec<f64>],
    t: &[f64],
    jac: Option<&mut DMatrix<f64>>,
) -> DVector<f64> {
    let mut e = DVector::zeros(t.len());
    match jac {
        Some(j) => {
            let mut g = vec![0.0; net.len()];
            for (i, (xi, ti)) in x.iter().zip(t).enumerate() {
                let y = net.forward_grad(xi, Some(&mut g))[0];
                e[i] = ti - y;
                // J = ∂e/∂w = −∂y/∂w.
                for (k, gk) in g.iter().enumerate() {
                    j[(i, k)] = -gk;
                }
            }
        }
        None => {
            for (i, (xi, ti)) in x.iter().zip(t).enumerate() {
                e[i] = ti - net.forward(xi)[0];
            }
        }
    }
    e
}

pub(in crate::devices::network) fn sum_sq(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// Trains `net` on inputs `x` (each of the network's input size, already normalized)
/// and targets `t` by Bayesian regularization. The hyperparameters start from γ = l:
/// α = l/(2E_W), β = (N − l)/(2E_D) as in the thesis's example; where N ≤ l that β
/// would not be positive and β starts at 1 (as MATLAB's `trainbr` does). With α > 0,
/// γ = Σ βμᵢ/(βμᵢ + α) over the eigenvalues μᵢ of JᵀJ stays below N, so β stays
/// positive.
///
/// # Errors
/// [`NetworkError::Data`] for inputs and targets of different lengths or the wrong width.
pub fn train(
    net: &Mlp,
    x: &[Vec<f64>],
    t: &[f64],
    opts: &TrainOptions,
) -> Result<Trained, NetworkError> {
    check_data(net, x, t)?;
    let n = t.len();
    let l = net.len();
    let mut net = net.clone();
    let mut jac = DMatrix::zeros(n, l);
    let mut e = errors(&net, x, t, Some(&mut jac));
    let (mut ed, mut ew) = (e.norm_squared(), sum_sq(&net.weights));
    let mut gamma = l as f64;
    let mut alpha = if ew > 0.0 { gamma / (2.0 * ew) } else { 1.0 };
    let mut beta = if n > l && ed > 0.0 {
        (n as f64 - gamma) / (2.0 * ed)
    } else {
        1.0
    };
    let mut trace = vec![Iterate {
        iteration: 1,
        weights: net.weights.clone(),
        alpha,
        beta,
        gamma,
        ed,
        ew,
    }];
    let mut lambda = match opts.damping {
        Damping::Constant(v) => v,
        Damping::Adaptive { initial, .. } => initial,
    };
    let mut stop = "iterations";
    let eye = DMatrix::<f64>::identity(l, l);
    for it in 2..=opts.iterations.max(1) {
        let f_old = beta * ed + alpha * ew;
        let objective = Objective {
            x,
            t,
            alpha,
            beta,
            eye: &eye,
        };
        let Some(next) = objective.step(&net, &jac, &e, &mut lambda, opts.damping) else {
            stop = "damping";
            break;
        };
        net = next;
        e = errors(&net, x, t, Some(&mut jac));
        ed = e.norm_squared();
        ew = sum_sq(&net.weights);
        let gamma_old = gamma;
        gamma = effective_parameters(&jac, &eye, alpha, beta);
        let f_prev = f_old;
        alpha = if ew > 0.0 { gamma / (2.0 * ew) } else { 1.0 };
        beta = if ed > 0.0 {
            ((n as f64 - gamma) / (2.0 * ed)).max(1e-300)
        } else {
            beta
        };
        trace.push(Iterate {
            iteration: it,
            weights: net.weights.clone(),
            alpha,
            beta,
            gamma,
            ed,
            ew,
        });
        let f_now = beta * ed + alpha * ew;
        if opts.tolerance > 0.0
            && ((f_now - f_prev).abs() <= opts.tolerance * f_prev.abs().max(1e-300))
            && (gamma - gamma_old).abs() <= opts.tolerance * (l as f64)
        {
            stop = "converged";
            break;
        }
    }
    Ok(Trained { net, trace, stop })
}

/// One row of inputs per target, each row of the network's input size, all finite.
pub(in crate::devices::network) fn check_data(
    net: &Mlp,
    x: &[Vec<f64>],
    t: &[f64],
) -> Result<(), NetworkError> {
    let n = t.len();
    let nin = net.sizes[0];
    if n == 0 || x.len() != n {
        return Err(NetworkError::Data(format!(
            "{} input rows for {n} targets: give one target per row and at least one row",
            x.len()
        )));
    }
    if let Some((i, r)) = x.iter().enumerate().find(|(_, r)| r.len() != nin) {
        return Err(NetworkError::Data(format!(
            "input row {i} has {} values; the network takes {nin}",
            r.len()
        )));
    }
    if x.iter().flatten().chain(t).any(|v| !v.is_finite()) {
        return Err(NetworkError::Data(
            "inputs and targets must be finite".into(),
        ));
    }
    Ok(())
}

/// The regularized objective F = β E_D + α E_W on the training data.
pub(in crate::devices::network) struct Objective<'a> {
    x: &'a [Vec<f64>],
    t: &'a [f64],
    alpha: f64,
    beta: f64,
    /// The l × l identity, made once per training.
    eye: &'a DMatrix<f64>,
}

impl Objective<'_> {
    /// One Levenberg–Marquardt step from `net` (Jacobian `jac`, errors `e`): the
    /// Gauss–Newton Hessian 2βJᵀJ + 2αI damped by λ. With constant damping the step is
    /// taken as it is; with adaptive damping λ grows ×10 until F decreases (then shrinks
    /// ×0.1 for the next step). `None` when no step is accepted below the largest λ.
    fn step(
        &self,
        net: &Mlp,
        jac: &DMatrix<f64>,
        e: &DVector<f64>,
        lambda: &mut f64,
        damping: Damping,
    ) -> Option<Mlp> {
        let (alpha, beta, eye) = (self.alpha, self.beta, self.eye);
        let jtj = jac.transpose() * jac;
        let h = &jtj * (2.0 * beta) + eye * (2.0 * alpha);
        let w = DVector::from_column_slice(&net.weights);
        let rhs = jac.transpose() * e * beta + &w * alpha;
        let f_old = beta * e.norm_squared() + alpha * sum_sq(&net.weights);
        loop {
            let a = &h + eye * *lambda;
            let Some(dw) = a
                .clone()
                .cholesky()
                .map(|c| c.solve(&rhs))
                .or_else(|| a.lu().solve(&rhs))
            else {
                *lambda *= 10.0;
                if matches!(damping, Damping::Adaptive { max, .. } if *lambda <= max) {
                    continue;
                }
                return None;
            };
            let mut trial = net.clone();
            for (wk, d) in trial.weights.iter_mut().zip(dw.iter()) {
                *wk -= d;
            }
            match damping {
                Damping::Constant(_) => return Some(trial),
                Damping::Adaptive { max, .. } => {
                    let et = errors(&trial, self.x, self.t, None);
                    let f_new = beta * et.norm_squared() + alpha * sum_sq(&trial.weights);
                    if f_new < f_old {
                        *lambda = (*lambda * 0.1).max(1e-20);
                        return Some(trial);
                    }
                    *lambda *= 10.0;
                    if *lambda > max {
                        return None;
                    }
                }
            }
        }
    }
}

/// The effective number of parameters γ = l − 2α tr(H⁻¹), H = 2βJᵀJ + 2αI (MacKay),
/// kept in [0, l].
pub(in crate::devices::network) fn effective_parameters(
    jac: &DMatrix<f64>,
    eye: &DMatrix<f64>,
    alpha: f64,
    beta: f64,
) -> f64 {
    let l = jac.ncols();
    let jtj = jac.transpose() * jac;
    let h = &jtj * (2.0 * beta) + eye * (2.0 * alpha);
    let tr = h
        .clone()
        .cholesky()
        .map(|c| c.inverse().trace())
        .or_else(|| h.try_inverse().map(|m| m.trace()))
        .unwrap_or(0.0);
    (l as f64 - 2.0 * alpha * tr).clamp(0.0, l as f64)
}

impl NetworkError {
    /// What to do, as data.
    pub fn fix(&self) -> Option<String> {
        match self {
            NetworkError::Layers(_) => {
                Some("give at least one input, one output and no empty layer".into())
            }
            NetworkError::Data(_) => None,
            NetworkError::File { .. } => {
                Some("give the network.json that `pmm thruster train` wrote".into())
            }
        }
    }

    /// The fix of a variant that has one, for its message.
    fn fix_text(&self) -> String {
        self.fix().unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {

    use crate::devices::network::{train, Mlp, Scaling, TrainOptions};
    use rand::SeedableRng;
    /// Central differences of the output against the analytic gradient.
    #[test]
    fn gradient_matches_finite_differences() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for sizes in [vec![1, 1, 1], vec![3, 5, 1], vec![2, 4, 3, 1]] {
            let net = Mlp::random(&sizes, &mut rng).unwrap();
            let x: Vec<f64> = (0..sizes[0]).map(|i| 0.3 - 0.2 * i as f64).collect();
            let g = net.gradient(&x);
            for (k, gk) in g.iter().enumerate() {
                let h = 1e-6;
                let (mut a, mut b) = (net.clone(), net.clone());
                a.weights[k] += h;
                b.weights[k] -= h;
                let fd = (a.forward(&x)[0] - b.forward(&x)[0]) / (2.0 * h);
                assert!((fd - gk).abs() < 1e-8, "{sizes:?} {k}: {fd} vs {gk}");
            }
        }
    }

    #[test]
    fn scaling_round_trips() {
        let s = Scaling::of(&[-30.0, 0.0, 30.0]);
        assert_eq!(s.forward(-30.0), -1.0);
        assert_eq!(s.forward(30.0), 1.0);
        assert!((s.inverse(s.forward(12.5)) - 12.5).abs() < 1e-12);
        let c = Scaling::of(&[2.0, 2.0]);
        assert_eq!(c.forward(2.0), 0.0);
        assert_eq!(c.inverse(0.3), 2.0);
    }

    #[test]
    fn bad_layers_and_data_are_errors() {
        assert!(Mlp::zeros(&[1]).is_err());
        assert!(Mlp::zeros(&[2, 0, 1]).is_err());
        let net = Mlp::zeros(&[2, 3, 1]).unwrap();
        assert_eq!(net.len(), 3 * 3 + 4);
        let o = TrainOptions::default();
        assert!(train(&net, &[vec![0.0]], &[1.0], &o).is_err());
        assert!(train(&net, &[vec![0.0, f64::NAN]], &[1.0], &o).is_err());
        assert!(train(&net, &[], &[], &o).is_err());
    }
}
