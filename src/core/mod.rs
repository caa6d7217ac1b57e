//! The ground floor: what every stage speaks. Derivative names, units and the prime
//! system ([`terms`]), Fourier series fits over whole periods ([`fourier`]), the Tab. 5.3 motions and the solver frame ([`motion`]), numbers
//! and words for people ([`text`]), duplicate-free JSON and files inside their folder
//! ([`strict`]), the check every written file passes ([`output`]), the one index-ordered thread pool ([`parallel`]), and errors as data ([`problem`]).
//!
//! Nothing here imports from any other floor.

pub mod fourier;
pub mod motion;
pub mod output;
pub mod parallel;
pub mod problem;
pub mod strict;
pub mod terms;
pub mod text;
