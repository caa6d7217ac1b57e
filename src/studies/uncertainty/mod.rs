//! Maneuver uncertainty: the identification's uncertainty carried into the maneuver.
//!
//! Derivative sets are drawn from the multivariate normal N(θ̂, Σ) of the model's joint
//! covariance (spec §3 `covariance`, see [`crate::coefficients::Covariance`]), or made by
//! the residual bootstrap (each identified again from the campaign's records with their
//! fit residuals resampled, [`crate::identify::bootstrap_fits`]); each is simulated, and the maneuver's measures (the keys of `metrics.json`) are summarized:
//! mean, standard deviation, the 2.5, 50 and 97.5 percentiles, the counts. Samples that
//! diverge are excluded and counted; samples that leave the identification's envelope
//! are excluded too when the nominal run stays inside it (when the nominal run itself
//! leaves it, the whole study is an extrapolation, said as a warning, and they are kept).
//!
//! **Which uncertainty matters** ([`VarianceShare`]): the first-order variance of each
//! measure, `Var m ≈ gᵀ Σ g` with g = ∂m/∂θ by central differences of ± one standard
//! error, split by derivative as `c_j = g_j (Σ g)_j` (the shares add up to one; a
//! negative share is a derivative whose correlation with others reduces the variance),
//! beside `g_j² Σ_jj`, what the derivative's own uncertainty alone would give.
//!
//! **Determinism**: sample i is drawn from a generator seeded with (seed, i), and the
//! samples are simulated in parallel with the results kept in index order, so the same
//! seed gives the same bytes whatever the thread count.
//!
//! ```
//! use pmm::coefficients::CoefficientFile;
//! use pmm::studies::uncertainty::Distribution;
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//! let hull = CoefficientFile::read(&root.join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
//! // The thesis's set has no standard errors; assume 5 % of each value, independent.
//! let d = Distribution::of(&hull, Some(0.05), false).unwrap();
//! assert_eq!(d.names.len(), hull.derivatives.len());
//! let draw = d.draw(7, 0);
//! assert_eq!(draw, d.draw(7, 0));
//! ```

mod distribution;
mod error;
mod report;
mod sample;
mod study;
mod types;
mod variance;
pub use distribution::Distribution;
pub use error::UncertaintyError;
pub use report::headline;
pub(crate) use sample::measures_of;
pub use study::{percentile, study};
pub use types::{
    Band, BootstrapBase, MeasureStats, Options, Sample, SampleStatus, Source, Study, VarianceShare,
    BAND_VARIABLES,
};
