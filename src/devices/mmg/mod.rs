//! The MMG standard method's hull, propeller and rudder (Yasukawa & Yoshimura 2015,
//! "Introduction of MMG standard method for ship maneuvering predictions", J Mar Sci
//! Technol 20:37–52, Eq. 4–17): the second model family beside the Abkowitz terms.
//!
//! Axes are pmm's (x forward, y starboard, origin at midship, where the MMG equations
//! are written). The one difference of sign is the rudder: MMG's δ is positive to
//! starboard (trailing edge to starboard, turning the ship to starboard), pmm's δ is
//! positive to port, so the module evaluates at δ_MMG = −δ. Every parameter of the
//! block is Yasukawa's own, under his symbol and sign:
//!
//! - hull: `X_H = ½ρ L d U² (−R′0 + X′vv v′² + X′vr v′r′ + X′rr r′² + X′vvvv v′⁴)`,
//!   `Y_H = ½ρ L d U² (Y′v v′ + Y′r r′ + Y′vvv v′³ + Y′vvr v′²r′ + Y′vrr v′r′² + Y′rrr r′³)`,
//!   `N_H = ½ρ L² d U² (N′v v′ + …)` with U = √(u² + v²), v′ = v/U, r′ = rL/U (the MMG
//!   prime system, `"prime": "mmg"`); with `"prime": "pmm"` the same values are
//!   divided by ½ρL²U² (N: L³) instead, and masses by ½ρL³ (inertia ½ρL⁵). The two
//!   convert exactly: pmm = mmg · d/L ([`MmgBlock::in_prime`]);
//! - added masses m_x, m_y, J_z in the same prime system, entering the mass matrix and
//!   the Coriolis terms of Eq. 4: `(m + m_x) u̇ − (m + m_y) v r − x_G m r² = X`,
//!   `(m + m_y) v̇ + (m + m_x) u r + x_G m ṙ = Y`;
//! - propeller: `X_P = (1 − t_P) ρ n² D⁴ K_T(J_P)`, `J_P = u (1 − w_P)/(n D)`,
//!   `1 − w_P = (1 − w_P0)(1 + (1 − exp(−C1 |β_P|))(C2 − 1))`, `β_P = β − x′_P r′`, C2
//!   for β_P > 0 and < 0 (Eq. 15–16); β = atan(−v/u);
//! - rudder: `F_N = ½ρ A_R U_R² f_α sin α_R`, `α_R = δ_MMG − δ_0 − atan(v_R/u_R)`,
//!   `u_R = ε u (1 − w_P) √(η {1 + κ (√(1 + 8K_T/(πJ_P²)) − 1)}² + 1 − η)` with
//!   η = D/H_R, `v_R = U γ_R β_R`, `β_R = β − l′_R r′`, γ_R for β_R < 0 and > 0;
//!   `X_R = −(1 − t_R) F_N sin δ`, `Y_R = −(1 + a_H) F_N cos δ`,
//!   `N_R = −(x_R + a_H x_H) F_N cos δ` (Eq. 7–13). δ_0 (`neutral_deg`, default 0) is
//!   pmm's extension: the rudder angle of zero normal force straight ahead, where a
//!   single propeller's swirl shifts it.

mod block;
mod check;
mod model;

pub use block::{
    is_dimension, AddedMass, Hull, MmgBlock, MmgCovariance, Param, ParamEntry, Prime, Prior,
    Propeller, Rudder,
};
pub use check::{KtCurve, KtIndex, MmgProblem};
pub use model::{Mmg, MmgState};
