//! The one list of maneuvers: [`Maneuver`] has a variant per maneuver module, and
//! every question about a maneuver goes through [`Maneuver::logic`], so adding a
//! maneuver is its module and one line here (the compiler checks the rest).

use super::law::Maneuvering;

macro_rules! maneuvers {
    ($($(#[$doc:meta])* $variant:ident($kind:path),)*) => {
        /// A maneuver the simulator runs: each variant holds its module's type.
        #[derive(Debug, Clone, PartialEq)]
        pub enum Maneuver {
            $($(#[$doc])* $variant($kind),)*
        }

        impl Maneuver {
            /// What the maneuver answers: its word, description, commands, measures.
            pub fn logic(&self) -> &dyn Maneuvering {
                match self {
                    $(Maneuver::$variant(m) => m,)*
                }
            }

            /// A short run of every maneuver ([`Maneuvering::example`]), in list order.
            pub fn examples() -> Vec<Maneuver> {
                vec![$(Maneuver::$variant(<$kind as Maneuvering>::example()),)*]
            }
        }

        $(impl From<$kind> for Maneuver {
            fn from(m: $kind) -> Self {
                Maneuver::$variant(m)
            }
        })*
    };
}

maneuvers! {
    /// The turning circle.
    Turning(super::turning::Turning),
    /// The zig-zag.
    ZigZag(super::zigzag::ZigZag),
    /// A rudder schedule.
    Schedule(super::schedule::Schedule),
    /// The crab from rest.
    Crab(super::crab::Crab),
    /// The spiral (Dieudonné) and its steady (reverse) curve.
    Spiral(super::spiral::Spiral),
    /// The pull-out to both sides.
    PullOut(super::pullout::PullOut),
}
