//! Studies of identified models, above [`crate::simulate`]: two configurations
//! compared and their increment ([`compare`]), Mucha's ranking and the replacement
//! study ([`sensitivity`], Tab. 6.6–6.7), reduced sets ([`reduce`], Eq. 6.9–6.14,
//! 6.22–6.24), Froude scaling ([`scale`]), maneuver uncertainty ([`uncertainty`]) and the
//! planning of a campaign before it runs ([`plan`]).

pub mod compare;
pub mod free;
pub mod plan;
pub mod reduce;
pub mod scale;
pub mod sensitivity;
pub mod uncertainty;
