//! The network file (`network.json`, written by `pmm thruster train`): the trained
//! perceptron with its variables' names and normalization, read strictly.

use crate::devices::network::model::Mlp;
use crate::devices::network::model::NetworkError;
use crate::devices::network::model::Scaling;
use serde::{Deserialize, Serialize};

/// A trained network with its variables' names and normalization, as written to
/// `network.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Network {
    /// Format tag `pmm-network/1`.
    pub format: String,
    /// Input column names.
    pub inputs: Vec<String>,
    /// Output column name.
    pub output: String,
    /// Input normalizations.
    pub input_scaling: Vec<Scaling>,
    /// Output normalization.
    pub output_scaling: Scaling,
    /// The network on normalized variables.
    pub mlp: Mlp,
    /// Final α, β, γ.
    pub alpha: f64,
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
}

/// Weights and biases of a network of these layer sizes, Σ (nᵢ + 1) nᵢ₊₁; `None` on
/// overflow.
fn parameter_count(sizes: &[usize]) -> Option<usize> {
    sizes.windows(2).try_fold(0usize, |acc, w| {
        acc.checked_add(w[0].checked_add(1)?.checked_mul(w[1])?)
    })
}

/// The format tag of a network file.
pub const NETWORK_FORMAT: &str = "pmm-network/1";

impl Network {
    /// Reads a `network.json` written by `pmm thruster train`: strict JSON (no duplicate
    /// or unknown keys), the format tag, and inputs, scalings and layers that agree.
    ///
    /// # Errors
    /// [`NetworkError::File`] for a file that cannot be read or is not a network pmm wrote.
    pub fn read(path: &std::path::Path) -> Result<Self, NetworkError> {
        let file = |message: String| NetworkError::File {
            path: path.display().to_string(),
            message,
        };
        let text = crate::core::strict::read_text(path)
            .map_err(|e| file(format!("cannot read: {}", crate::core::strict::io_text(&e))))?;
        let net: Network = crate::core::strict::from_str(&text)
            .map_err(|e| file(format!("not a network file: {e}")))?;
        if net.format != NETWORK_FORMAT
            || net.inputs.len() != net.input_scaling.len()
            || net.mlp.sizes.first() != Some(&net.inputs.len())
            || net.mlp.sizes.last() != Some(&1)
            || net.mlp.sizes.contains(&0)
            || Some(net.mlp.weights.len()) != parameter_count(&net.mlp.sizes)
        {
            return Err(file(format!(
                "not a {NETWORK_FORMAT} file with consistent inputs, scalings and layers"
            )));
        }
        let finite = |s: &Scaling| s.min.is_finite() && s.max.is_finite();
        if net.mlp.weights.iter().any(|w| !w.is_finite())
            || !net.input_scaling.iter().all(finite)
            || !finite(&net.output_scaling)
        {
            return Err(file("a weight or a scaling is not a finite number".into()));
        }
        Ok(net)
    }

    /// Prediction for one row of raw inputs.
    pub fn predict(&self, x: &[f64]) -> f64 {
        let z: Vec<f64> = x
            .iter()
            .zip(&self.input_scaling)
            .map(|(v, s)| s.forward(*v))
            .collect();
        self.output_scaling.inverse(self.mlp.forward(&z)[0])
    }
}
