//! Bayesian-regularized multilayer perceptrons (thesis Sec. 4.2.2.2, Eq. 4.10–4.24;
//! MacKay's evidence framework as used by Foresee and Hagan \[77\]).
//!
//! A network maps inputs normalized to \[−1, 1\] through tanh hidden layers to one linear
//! output, also normalized to \[−1, 1\]. Training minimizes `F(w) = β E_D + α E_W` with
//! `E_D = Σ eᵢ²`, `E_W = Σ wᵢ²`, `e = t − y` (Eq. 4.10) by Levenberg–Marquardt steps on
//! the Gauss–Newton Hessian, and after each step re-estimates the hyperparameters from
//! the evidence:
//!
//! - `H = 2β JᵀJ + 2α I` with `J = ∂e/∂w` (Eq. 4.20, 4.21);
//! - `(H + λI) δw = β Jᵀe + α w`, `w ← w − δw` (Eq. 4.22);
//! - `γ = l − 2α tr(H⁻¹)`, `α = γ / (2 E_W)`, `β = (N − γ) / (2 E_D)` (Eq. 4.23, 4.24),
//!
//! read with `shared/seed/ERRATA.md`: with λ = 20 held constant this reproduces the
//! 1-1-1 example of Tab. 4.7. For general training λ adapts (Marquardt): a step that
//! lowers F is taken and λ shrinks tenfold, otherwise λ grows tenfold and the step is
//! tried again.
//!
//! Parameters are ordered layer by layer, each layer's weights (row by row: neuron j's
//! weights from every input) then its biases; for a 1-1-1 network `[w1, b1, w2, b2]`.

mod ensemble;
mod file;
mod model;
pub use ensemble::{
    split_rows, train_ensemble, Ensemble, EnsembleOptions, Member, Mse, Role, SplitProblem,
};
pub use file::{Network, NETWORK_FORMAT};
pub use model::{train, Damping, Iterate, Mlp, NetworkError, Scaling, TrainOptions, Trained};
