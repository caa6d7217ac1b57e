//! The MMG model evaluated at a state: hull, propeller, rudder forces.

use super::block::{MmgBlock, Prime};
use super::check::{KtCurve, MmgProblem};
use serde::Serialize;

/// The MMG model prepared for evaluation: dimensional factors, pmm's prime system.
#[derive(Debug, Clone)]
pub struct Mmg {
    /// The block as given (reported, perturbed by studies).
    pub block: MmgBlock,
    rho: f64,
    lpp: f64,
    /// Hull coefficients in pmm's prime system, the paper's order.
    hull: [f64; 17],
    /// Added masses m_x, m_y \[kg\], J_z \[kg m²\].
    pub added: [f64; 3],
    kt: KtCurve,
    /// The open-water table's segment index.
    kt_index: Option<super::check::KtIndex>,
    d: f64,
    xp: f64,
    tp: f64,
    wp0: f64,
    c1: f64,
    c2: [f64; 2],
    area: f64,
    eta: f64,
    xr: f64,
    tr: f64,
    ah: f64,
    xh: f64,
    f_alpha: f64,
    eps: f64,
    kappa: f64,
    gamma: [f64; 2],
    lr: f64,
    neutral_sin: f64,
    neutral_cos: f64,
}

/// What the MMG model sees and gives at a state (forces \[N\], moment \[N m\]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MmgState {
    /// Hull X, Y, N.
    pub hull: [f64; 3],
    /// Propeller X, Y, N (Y = N = 0).
    pub propeller: [f64; 3],
    /// Rudder X, Y, N (with the hull's interaction t_R, a_H, x_H).
    pub rudder: [f64; 3],
    /// The added masses' Coriolis terms m_y v r, −m_x u r, 0.
    pub added_coriolis: [f64; 3],
    /// β_P \[rad\].
    pub beta_p: f64,
    /// w_P.
    pub wake: f64,
    /// J_P.
    pub advance_ratio: f64,
    /// K_T(J_P).
    pub kt: f64,
    /// Thrust T \[N\].
    pub thrust_n: f64,
    /// u_R, v_R \[m/s\].
    pub u_r: f64,
    /// v_R \[m/s\].
    pub v_r: f64,
    /// β_R \[rad\].
    pub beta_r: f64,
    /// sin α_R, the rudder's effective angle of attack (MMG sign).
    pub sin_alpha_r: f64,
    /// Rudder normal force F_N \[N\].
    pub normal_force_n: f64,
}

impl MmgState {
    /// The sum of every part \[X, Y, N\].
    pub fn total(&self) -> [f64; 3] {
        let mut f = [0.0; 3];
        for part in [self.hull, self.propeller, self.rudder, self.added_coriolis] {
            for c in 0..3 {
                f[c] += part[c];
            }
        }
        f
    }
}

impl Mmg {
    /// Prepares a checked block for a ship of length `lpp` \[m\], density ρ, draft d \[m\]
    /// (needed for the MMG prime system).
    ///
    /// # Errors
    /// [`MmgProblem`] for a parameter out of its physical range, with the fix.
    pub fn new(
        block: &MmgBlock,
        lpp: f64,
        rho: f64,
        draft: Option<f64>,
    ) -> Result<Mmg, MmgProblem> {
        block.check(draft)?;
        let pmm = block.in_prime(Prime::Pmm, lpp, draft.unwrap_or(lpp));
        let hull: Vec<f64> = pmm.hull.named().iter().map(|(_, p)| p.value()).collect();
        let q3 = 0.5 * rho * lpp.powi(3);
        let a = &pmm.added_mass;
        let p = &block.propeller;
        let r = &block.rudder;
        let d = p.diameter_m.value();
        let kt = KtCurve::from_block(p)?;
        let neutral = r
            .neutral_deg
            .as_ref()
            .map_or(0.0, |p| p.value().to_radians());
        Ok(Mmg {
            rho,
            lpp,
            hull: hull.try_into().expect("17 hull parameters"),
            added: [
                a.mx.value() * q3,
                a.my.value() * q3,
                a.Jz.value() * q3 * lpp * lpp,
            ],
            kt_index: kt.index(),
            kt,
            d,
            xp: p.xp_over_lpp.value(),
            tp: p.thrust_deduction.value(),
            wp0: p.wake_fraction_straight.value(),
            c1: p.c1.value(),
            c2: [p.c2_minus.value(), p.c2_plus.value()],
            area: r.area_m2.value(),
            eta: d / r.height_m.value(),
            xr: r.xR_over_lpp.value() * lpp,
            tr: r.tR.value(),
            ah: r.aH.value(),
            xh: r.xH_over_lpp.value() * lpp,
            f_alpha: r.f_alpha.value(),
            eps: r.epsilon.value(),
            kappa: r.kappa.value(),
            gamma: [r.gammaR_minus.value(), r.gammaR_plus.value()],
            lr: r.lR_over_lpp.value(),
            neutral_sin: neutral.sin(),
            neutral_cos: neutral.cos(),
            block: block.clone(),
        })
    }

    /// The propeller rate \[rev/s\] at time t (the block's commands, else its rate).
    pub fn rps(&self, t: f64) -> f64 {
        let p = &self.block.propeller;
        p.rps_commands
            .iter()
            .rev()
            .find(|[from, _]| *from <= t)
            .map_or(p.rps, |[_, n]| *n)
    }

    /// v′, r′ and β at (u, v, r) with the speed U = √(u² + v²) (all 0 at rest).
    fn motion(&self, u: f64, v: f64, r: f64, speed: f64) -> (f64, f64, f64) {
        if speed > 1e-9 {
            // β = atan(−v/u) (Yasukawa's form; atan2 where the ship goes astern).
            let beta = if u > 0.0 {
                (-v / u).atan()
            } else {
                (-v).atan2(u)
            };
            let inv = 1.0 / speed;
            (v * inv, r * self.lpp * inv, beta)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// The rudder's inflow angle β_R = β − l′_R r′ \[rad\] at (u, v, r), as
    /// [`Mmg::state`] takes it; `speed` is U = √(u² + v²), which the caller has.
    pub fn beta_r(&self, u: f64, v: f64, r: f64, speed: f64) -> f64 {
        let (_, rp, beta) = self.motion(u, v, r, speed);
        beta - self.lr * rp
    }

    /// Bounds \[rad\] that hold [`Mmg::beta_r`] at the same arguments, without its
    /// arc tangent, where the ship goes ahead and |v| ≤ u (else None): for |x| ≤ 1,
    /// atan x lies between the partial sums x − x³/3 + x⁵/5 − x⁷/7 and that + x⁹/9
    /// (an alternating series whose terms fall), widened by 1e-12 rad for the rounding
    /// of both sides. The envelope check computes β_R exactly only where these bounds
    /// straddle a tested bound or the peak so far.
    pub fn beta_r_bounds(&self, u: f64, v: f64, r: f64, speed: f64) -> Option<[f64; 2]> {
        if !(u > 0.0 && speed > 1e-9 && v.abs() <= u) {
            return None;
        }
        let x = -v / u;
        let x2 = x * x;
        let p = x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 / 7.0)));
        let q = p + x * (x2 * x2) * (x2 * x2) / 9.0;
        let shift = self.lr * (r * self.lpp * (1.0 / speed));
        const ROUNDING: f64 = 1e-12;
        Some([p.min(q) - shift - ROUNDING, p.max(q) - shift + ROUNDING])
    }

    /// The forces at body velocities (u, v, r) \[m/s, rad/s\], pmm's rudder angle δ
    /// \[rad\] (positive to port) and the rate n \[rev/s\].
    pub fn state(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> MmgState {
        let (rho, l) = (self.rho, self.lpp);
        let speed2 = u * u + v * v;
        let speed = speed2.sqrt();
        let mut s = MmgState {
            added_coriolis: [self.added[1] * v * r, -self.added[0] * u * r, 0.0],
            ..MmgState::default()
        };
        let (vp, rp, beta) = self.motion(u, v, r, speed);
        let h = &self.hull;
        let q = 0.5 * rho * l * l * speed2;
        s.hull = [
            q * (-h[0] + h[1] * vp * vp + h[2] * vp * rp + h[3] * rp * rp + h[4] * vp.powi(4)),
            q * (h[5] * vp
                + h[6] * rp
                + h[7] * vp.powi(3)
                + h[8] * vp * vp * rp
                + h[9] * vp * rp * rp
                + h[10] * rp.powi(3)),
            q * l
                * (h[11] * vp
                    + h[12] * rp
                    + h[13] * vp.powi(3)
                    + h[14] * vp * vp * rp
                    + h[15] * vp * rp * rp
                    + h[16] * rp.powi(3)),
        ];
        // Propeller.
        let beta_p = beta - self.xp * rp;
        let c2 = if beta_p > 0.0 { self.c2[1] } else { self.c2[0] };
        let one_minus_w =
            (1.0 - self.wp0) * (1.0 + (1.0 - (-self.c1 * beta_p.abs()).exp()) * (c2 - 1.0));
        let ua = u * one_minus_w;
        let j = ua / (n * self.d);
        let kt = match &self.kt_index {
            Some(index) => self.kt.kt_indexed(j, index),
            None => self.kt.kt(j),
        };
        let thrust = rho * n * n * self.d.powi(4) * kt;
        s.propeller = [(1.0 - self.tp) * thrust, 0.0, 0.0];
        // Rudder: u(1 − w_P)·√(1 + 8K_T/(πJ²)) written as √(u_a² + 8K_T n²D²/π), finite at J = 0.
        let slip = (ua * ua + 8.0 * kt * n * n * self.d * self.d / std::f64::consts::PI)
            .max(0.0)
            .sqrt();
        let accelerated = ua + self.kappa * (slip - ua);
        let u_r = self.eps
            * (self.eta * accelerated * accelerated + (1.0 - self.eta) * ua * ua)
                .max(0.0)
                .sqrt();
        let beta_r = beta - self.lr * rp;
        let gamma = if beta_r < 0.0 {
            self.gamma[0]
        } else {
            self.gamma[1]
        };
        let v_r = speed * gamma * beta_r;
        // sin α_R = sin(δ − δ_0) cos φ − cos(δ − δ_0) sin φ with tan φ = v_R/u_R: no
        // atan2 on the simulator's path (it cost a sixth of a turn).
        let (sd, cd) = (-delta).sin_cos();
        let (sa, ca) = (
            sd * self.neutral_cos - cd * self.neutral_sin,
            cd * self.neutral_cos + sd * self.neutral_sin,
        );
        let big_ur = (u_r * u_r + v_r * v_r).sqrt();
        // U_R² sin α_R = U_R (sin(δ − δ_0) u_R − cos(δ − δ_0) v_R).
        let ur2_sin = big_ur * (sa * u_r - ca * v_r);
        let sin_alpha = if big_ur > 0.0 {
            ur2_sin / (big_ur * big_ur)
        } else {
            sa
        };
        let f_n = 0.5 * rho * self.area * self.f_alpha * ur2_sin;
        s.rudder = [
            -(1.0 - self.tr) * f_n * sd,
            -(1.0 + self.ah) * f_n * cd,
            -(self.xr + self.ah * self.xh) * f_n * cd,
        ];
        s.beta_p = beta_p;
        s.wake = 1.0 - one_minus_w;
        s.advance_ratio = j;
        s.kt = kt;
        s.thrust_n = thrust;
        s.u_r = u_r;
        s.v_r = v_r;
        s.beta_r = beta_r;
        s.sin_alpha_r = sin_alpha;
        s.normal_force_n = f_n;
        s
    }

    /// The hydrodynamic force \[N, N, N m\] on a body held to a motion: the total of
    /// [`Mmg::state`] (with the added masses' Coriolis terms) less the added masses'
    /// inertia m_x u̇, m_y v̇, J_z ṙ, `acc` = (u̇, v̇, ṙ) \[m/s², m/s², rad/s²\].
    pub fn hydrodynamic(
        &self,
        (u, v, r): (f64, f64, f64),
        delta: f64,
        n: f64,
        acc: [f64; 3],
    ) -> [f64; 3] {
        let total = self.state(u, v, r, delta, n).total();
        std::array::from_fn(|c| total[c] - self.added[c] * acc[c])
    }

    /// The self-propulsion rate \[rev/s\]: where the propeller's X balances the hull's
    /// resistance straight ahead at speed u \[m/s\] (δ = δ_0's trim aside).
    pub fn self_propulsion_rps(&self, u: f64) -> Option<f64> {
        let resist = -self.state(u, 0.0, 0.0, 0.0, 1.0).hull[0];
        if resist <= 0.0 {
            return None;
        }
        let (mut lo, mut hi) = (1e-6, 1.0);
        let x = |n: f64| self.state(u, 0.0, 0.0, 0.0, n).propeller[0] - resist;
        while x(hi) < 0.0 {
            hi *= 2.0;
            if hi > 1e6 {
                return None;
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if x(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }
}
