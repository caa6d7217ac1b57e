//! The ship model: the terms of the coefficient files evaluated at a state, the
//! azimuth thruster devices (Eq. 6.18, 6.25–6.28), the mass matrix (Eq. 5.3, 5.32).

use super::compiled::{CompiledModel, SimTerm};
use crate::coefficients::SpeedScaling;
use crate::coefficients::{
    AzimuthOptions, AzimuthThruster, CoefficientFile, ThrusterMode, Validity,
};
use crate::core::terms::{Factor, MotionState, Term, Var};
use crate::simulate::error::SimError;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// A ship model assembled from one or more coefficient files (terms of the same name add up).
#[derive(Debug, Clone)]
pub struct ShipModel {
    /// Lpp \[m\].
    pub lpp: f64,
    /// ρ \[kg/m³\].
    pub rho: f64,
    /// U0 \[m/s\].
    pub u0: f64,
    /// Prime-system speed.
    pub scaling: SpeedScaling,
    /// Coriolis terms already in the derivatives.
    pub rigid_in_derivatives: bool,
    /// m \[kg\].
    pub mass: f64,
    /// I_zz \[kg m²\].
    pub izz: f64,
    /// x_G \[m\].
    pub xg: f64,
    /// Azimuth thrusters simulated as devices.
    pub thrusters: Vec<AzimuthThruster>,
    /// How they are simulated.
    pub azimuth: AzimuthOptions,
    /// The envelope the derivatives were identified in (None: not known).
    pub validity: Option<Validity>,
    /// Bow tunnel thrusters as devices, each with its bollard force Y_r(0) \[N\].
    pub tunnels: Vec<(crate::devices::tunnel::TunnelThruster, f64)>,
    /// Each tunnel thruster's commands: (from t \[s\], setting), in time order; before
    /// the first, the device's own setting.
    pub tunnel_commands: Vec<Vec<(f64, f64)>>,
    /// The low-speed hull and its handover (None: the identified terms at every speed).
    pub low_speed: Option<crate::devices::low_speed::LowSpeed>,
    /// The MMG hull, propeller and rudder (None: the terms alone).
    pub mmg: Option<crate::devices::mmg::Mmg>,
    /// The identified linear velocity terms as dimensional coefficients at U0,
    /// \[X, Y, N\] × \[v, r\]: the low-speed hull's lift, scaled by |u|/U0.
    lift: [[f64; 2]; 3],
    terms: Vec<SimTerm>,
    compiled: Option<CompiledModel>,
    /// lpp, ρ, U0, m, I_zz, x_G as compiled: a model whose public fields were changed
    /// after assembly is evaluated term by term instead.
    compiled_for: [f64; 6],
    compiled_scaling: SpeedScaling,
}

/// What an azimuth thruster sees and gives at a state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThrusterState {
    /// Azimuth angle \[rad\].
    pub angle: f64,
    /// Advance speed v_a = (1 − w) u \[m/s\].
    pub va: f64,
    /// Lateral velocity of the thruster through the water with the cross-flow factors,
    /// `c1 v + c2 r x` \[m/s\] (Eq. 6.27; without cross-flow, 0).
    pub crossflow: f64,
    /// Its sway part c1 v \[m/s\] (Tab. 6.13 "ship transverse velocity").
    pub sway_part: f64,
    /// Its yaw part c2 r x \[m/s\] (Tab. 6.13 "yaw induced transverse velocity").
    pub yaw_part: f64,
    /// Inflow angle β_p = atan(v_q / v_a) \[rad\] (Eq. 6.28).
    pub inflow: f64,
    /// Angle the Eq. 6.18 polynomial is evaluated at: azimuth − β_p \[rad\].
    pub effective: f64,
    /// Azimuth-speed corrector term 2.5 (f + r) \[-\] (f, r in rev/s).
    pub corrector: f64,
    /// Force and moment \[X, Y, N\] (N, N·m).
    pub force: [f64; 3],
    /// With a low-speed hull: the open-water thrust blended in (None without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_water: Option<OpenWaterState>,
}

/// An azimuth thruster's open-water part where a low-speed hull hands over
/// ([`crate::devices::low_speed`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OpenWaterState {
    /// Share w of Eq. 6.18 in the force (the rest is the open-water thrust).
    pub eq_6_18_share: f64,
    /// Advance ratio J along the thrust.
    pub advance_ratio: f64,
    /// Open-water thrust K_T(J) ρ n² D⁴ \[N\].
    pub thrust_n: f64,
}

/// The hull terms of a file, summed by term and compiled for the simulator: each one's
/// acceleration factor apart and its prime-system scaling (ρ/2 L^q U^p).
fn sim_terms(first: &CoefficientFile) -> Result<Vec<SimTerm>, SimError> {
    let mut sum: indexmap::IndexMap<Term, f64> = indexmap::IndexMap::new();
    for (t, d) in &first.derivatives {
        *sum.entry(t.clone()).or_insert(0.0) += d.nd;
    }
    let mut terms = Vec::new();
    for (t, nd) in sum {
        let accels: Vec<&Factor> = t
            .factors()
            .iter()
            .filter(|f| matches!(f.var, Var::Udot | Var::Vdot | Var::Rdot))
            .collect();
        if accels.len() > 1 || accels.iter().any(|f| !f.plain) {
            return Err(SimError::NonlinearAcceleration(t.to_string()));
        }
        let accel = accels.first().map(|f| match f.var {
            Var::Udot => 0,
            Var::Vdot => 1,
            _ => 2,
        });
        let mut rest = t.factors().to_vec();
        if let Some(pos) = rest
            .iter()
            .position(|f| matches!(f.var, Var::Udot | Var::Vdot | Var::Rdot))
        {
            rest.remove(pos);
        }
        let (pa, pb, pc, pd) = t.prime_exponents();
        let mut q = 2 + pb + pc + 2 * pd;
        if t.force() == crate::core::terms::Force::N {
            q += 1;
        }
        terms.push(SimTerm {
            force: t.force().index(),
            nd,
            rest,
            accel,
            l_scale: 0.5 * first.ship.rho * first.ship.lpp.powi(q),
            u_power: 2 - pa - pb - 2 * pc - 2 * pd,
        });
    }
    Ok(terms)
}

impl ShipModel {
    /// Assembles a model from coefficient files ([`crate::coefficients::merge`]): all
    /// must share Lpp, ρ, U0, speed scaling and rigid-body convention, and agree on the
    /// mass, inertia and x_G where they give them.
    ///
    /// # Errors
    /// [`SimError`] when the files do not merge, lack the ship's mass and inertia, or hold a device that cannot be built (an MMG block, a tunnel thruster out of range).
    pub fn from_files(files: &[CoefficientFile]) -> Result<Self, SimError> {
        let merged = crate::coefficients::merge(files)?;
        Self::from_file(&merged)
    }

    /// Assembles a model from one coefficient file (see [`crate::coefficients::merge`]
    /// for several).
    ///
    /// # Errors
    /// [`SimError`] when the file lacks the ship's mass and inertia, or holds a device that cannot be built.
    pub fn from_file(first: &CoefficientFile) -> Result<Self, SimError> {
        let scaling = first.speed_scaling;
        if first.low_speed.is_some() {
            if let Some(t) = first
                .azimuth_thrusters
                .iter()
                .find(|t| t.open_water.is_empty())
            {
                return Err(SimError::options(
                    format!("{}: azimuth thruster `{}` has no `open_water` table, which the low-speed hull needs (Eq. 6.18 holds at U0 only)", first.name, t.name),
                    "give it rows [J, K_T] (e.g. kFx at 0° of ../shared/reference/osv-azimuth-thruster.csv), or leave out the `low_speed` file",
                ));
            }
        }
        let rigid_in_derivatives =
            first.rigid_body == crate::coefficients::RigidBody::InDerivatives;
        let ship = Some(&first.ship)
            .filter(|s| s.mass.is_some() && s.izz.is_some())
            .ok_or(SimError::NoMass)?;
        let terms = sim_terms(first)?;
        let (mass, izz, xg) = (
            ship.mass.expect("checked"),
            ship.izz.expect("checked"),
            ship.xg.unwrap_or(0.0),
        );
        let mmg = first
            .mmg
            .as_ref()
            .map(|b| {
                crate::devices::mmg::Mmg::new(b, first.ship.lpp, first.ship.rho, first.ship.draft)
            })
            .transpose()
            .map_err(|source| SimError::Mmg {
                file: first.name.clone(),
                source,
            })?;
        let added = mmg.as_ref().map_or([0.0; 3], |m| m.added);
        let compiled = CompiledModel::new(
            &terms,
            scaling,
            first.reference_speed,
            base_mass(mass, izz, xg, added),
        );
        Ok(ShipModel {
            compiled,
            compiled_for: [
                first.ship.lpp,
                first.ship.rho,
                first.reference_speed,
                mass,
                izz,
                xg,
            ],
            compiled_scaling: scaling,
            lpp: first.ship.lpp,
            rho: first.ship.rho,
            u0: first.reference_speed,
            scaling,
            rigid_in_derivatives,
            mass,
            izz,
            xg,
            thrusters: first.azimuth_thrusters.clone(),
            azimuth: first.azimuth_options.unwrap_or_default(),
            validity: first.validity,
            low_speed: first.low_speed.clone(),
            mmg,
            lift: linear_terms(&terms, first.reference_speed),
            tunnel_commands: vec![Vec::new(); first.tunnel_thrusters.len()],
            tunnels: first
                .tunnel_thrusters
                .iter()
                .map(|t| {
                    let (_, _, yr) =
                        t.bollard(first.ship.rho)
                            .map_err(|source| SimError::Tunnel {
                                file: first.name.clone(),
                                source,
                            })?;
                    Ok((t.clone(), yr))
                })
                .collect::<Result<_, SimError>>()?,
            terms,
        })
    }

    /// Tunnel thruster `k`'s setting at time t.
    pub fn tunnel_setting(&self, k: usize, t: f64) -> f64 {
        let steps = &self.tunnel_commands[k];
        match steps.iter().rposition(|(from, _)| *from <= t) {
            Some(i) => steps[i].1,
            None => self.tunnels[k].0.setting,
        }
    }

    /// The times \[s\] where a command of the model changes: the tunnel thrusters'
    /// and the propeller rate's (unsorted; the adaptive integrator steps to each).
    pub fn command_times(&self) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .tunnel_commands
            .iter()
            .flat_map(|c| c.iter().map(|(t, _)| *t))
            .collect();
        if let Some(m) = &self.mmg {
            out.extend(m.block.propeller.rps_commands.iter().map(|c| c[0]));
        }
        out.retain(|t| t.is_finite());
        out
    }

    /// True when a steering command changes a force: a term with δ, or an azimuth
    /// thruster that follows the steering.
    pub fn steers(&self) -> bool {
        self.terms
            .iter()
            .any(|t| t.rest.iter().any(|f| f.var == Var::D))
            || self
                .thrusters
                .iter()
                .any(|t| t.mode == ThrusterMode::Steered)
            || self.mmg.is_some()
    }

    /// The speed the prime system is taken with at (u, v).
    pub(super) fn prime_speed(&self, u: f64, v: f64) -> f64 {
        match self.scaling {
            SpeedScaling::Fixed => self.u0,
            // √(u² + v²): ship speeds cannot overflow, and libm's hypot costs 13 % of
            // a Mariner run.
            SpeedScaling::Instantaneous => (u * u + v * v).sqrt(),
        }
    }

    /// Number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True without terms.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Velocity forces F (with the Coriolis terms where they are separate) and the mass
    /// matrix M at a state: M \[u̇ v̇ ṙ\]ᵀ = F, the steering at rest.
    pub fn system(&self, u: f64, v: f64, r: f64, delta: f64) -> (Matrix3<f64>, Vector3<f64>) {
        self.system_at(0.0, u, v, r, delta, 0.0)
    }

    /// What thruster `k` sees and gives at a state, with the steering moving at
    /// `delta_rate` \[rad/s\]. Eq. 6.18 at the effective angle, scaled like the hull's
    /// terms (½ρU²L², N: L³); the corrector of Eq. 6.25–6.26 in ρn²D⁴ with f the
    /// azimuth rate and r the yaw rate in rev/s; the cross-flow of Eq. 6.27–6.28.
    pub fn thruster_state(
        &self,
        k: usize,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> ThrusterState {
        let th = &self.thrusters[k];
        let (angle, rate) = match th.mode {
            ThrusterMode::Steered => (delta, delta_rate),
            ThrusterMode::Fixed(deg) => (deg.to_radians(), 0.0),
            ThrusterMode::Off => (0.0, 0.0),
        };
        let va = (1.0 - th.wake) * u;
        let (sway_part, yaw_part) = match self.azimuth.crossflow {
            Some([c1, c2]) => (c1 * v, c2 * r * th.x_m),
            None => (0.0, 0.0),
        };
        let crossflow = sway_part + yaw_part;
        let inflow = if self.azimuth.crossflow.is_some() {
            crossflow.atan2(va)
        } else {
            0.0
        };
        let effective = angle - inflow;
        let corrector = if self.azimuth.corrector {
            2.5 * (rate + r) / std::f64::consts::TAU
        } else {
            0.0
        };
        let mut state = ThrusterState {
            angle,
            va,
            crossflow,
            sway_part,
            yaw_part,
            inflow,
            effective,
            corrector,
            force: [0.0; 3],
            open_water: None,
        };
        if th.mode == ThrusterMode::Off {
            state.corrector = 0.0;
            return state;
        }
        let speed = match self.scaling {
            SpeedScaling::Fixed => self.u0,
            SpeedScaling::Instantaneous => u.hypot(v),
        };
        let q = 0.5 * self.rho * speed * speed * self.lpp * self.lpp;
        let d3 = effective.powi(3);
        let mut x = th.x0 * q;
        let mut y = (th.y0 + th.yd * effective + th.yddd * d3) * q;
        let mut n = (th.n0 + th.nd * effective + th.nddd * d3) * q * self.lpp;
        if corrector != 0.0 {
            let k = self.rho * th.rate_hz * th.rate_hz * th.diameter_m.powi(4);
            let (s, c) = angle.sin_cos();
            let (dx, dy) = (-corrector * s * k, corrector * c * k);
            x += dx;
            y += dy;
            n += th.x_m * dy - th.y_m * dx;
        }
        state.force = [x, y, n];
        let w = self.hull_weight(u);
        if w < 1.0 {
            // The open-water thrust along the azimuth, handed over with the hull.
            let (sa, ca) = angle.sin_cos();
            let along = (1.0 - th.wake) * (u - th.y_m * r) * ca + (v + th.x_m * r) * sa;
            let j = along / (th.rate_hz * th.diameter_m);
            let thrust = crate::devices::low_speed::open_water_thrust(
                &th.open_water,
                j,
                self.rho,
                th.rate_hz,
                th.diameter_m,
            );
            let (ox, oy) = (thrust * ca, thrust * sa);
            let open = [ox, oy, th.x_m * oy - th.y_m * ox];
            for (f, o) in state.force.iter_mut().zip(open) {
                *f = w * *f + (1.0 - w) * o;
            }
            state.open_water = Some(OpenWaterState {
                eq_6_18_share: w,
                advance_ratio: j,
                thrust_n: thrust,
            });
        }
        state
    }

    /// The identified terms' share of the hull forces at forward speed u: 1 without a
    /// low-speed hull, else its handover weight ([`crate::devices::low_speed`]).
    pub fn hull_weight(&self, u: f64) -> f64 {
        self.low_speed.as_ref().map_or(1.0, |l| l.weight(u))
    }

    /// Hands the hull's velocity forces `f` over to the low-speed model at (u, v, r),
    /// `w` the identified terms' share.
    fn hand_over(&self, u: f64, v: f64, r: f64, w: f64, f: &mut Vector3<f64>) {
        let Some(l) = &self.low_speed else {
            return;
        };
        if w < 1.0 {
            let mut low = l.forces(self.rho, self.u0, u, v, r);
            // The lift of the identified linear terms, proportional to the speed ahead.
            let ahead = u.abs() / self.u0;
            for (c, [kv, kr]) in self.lift.iter().enumerate() {
                low[c] += ahead * (kv * v + kr * r);
            }
            for c in 0..3 {
                // At w = 0 the identified terms are not used (with an instantaneous
                // prime speed they may not be finite at rest).
                f[c] = if w == 0.0 {
                    low[c]
                } else {
                    w * f[c] + (1.0 - w) * low[c]
                };
            }
        }
    }

    /// The rigid-body mass matrix with the MMG model's added masses.
    fn rigid_mass(&self) -> Matrix3<f64> {
        base_mass(
            self.mass,
            self.izz,
            self.xg,
            self.mmg.as_ref().map_or([0.0; 3], |m| m.added),
        )
    }

    /// The compiled form, where it still describes this model.
    fn current_compiled(&self) -> Option<&CompiledModel> {
        self.compiled.as_ref().filter(|_| {
            self.compiled_for == [self.lpp, self.rho, self.u0, self.mass, self.izz, self.xg]
                && self.compiled_scaling == self.scaling
        })
    }

    /// The forces by the compiled form, and the mass matrix where it varies with the
    /// state (else `c.mass`).
    fn compiled_system(
        &self,
        c: &CompiledModel,
        t: f64,
        x: [f64; 5],
    ) -> (Option<Matrix3<f64>>, Vector3<f64>) {
        let [u, v, r, delta, _] = x;
        let mut f = Vector3::zeros();
        let w = self.hull_weight(u);
        let m = c.evaluate(
            [u - self.u0, v, r, delta],
            self.prime_speed(u, v),
            w,
            &mut f,
        );
        self.hand_over(u, v, r, w, &mut f);
        self.add_devices_and_coriolis(t, x, w, &mut f);
        (m, f)
    }

    /// [`Self::system`] with the steering moving at `delta_rate` \[rad/s\] (the azimuth
    /// thrusters' corrector uses it), at time `t` (the tunnel thrusters' commands).
    pub fn system_at(
        &self,
        t: f64,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        match self.current_compiled() {
            Some(c) => {
                let (m, f) = self.compiled_system(c, t, [u, v, r, delta, delta_rate]);
                (m.unwrap_or(c.mass), f)
            }
            None => self.system_by_terms(t, u, v, r, delta, delta_rate),
        }
    }

    /// [`Self::system_at`] evaluated term by term, walking each term's factors: the
    /// reference the compiled evaluation is tested against (equal to 1e-12 relative).
    pub fn system_by_terms(
        &self,
        t: f64,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let speed = self.prime_speed(u, v);
        let s = MotionState {
            du: u - self.u0,
            v,
            r,
            udot: 0.0,
            vdot: 0.0,
            rdot: 0.0,
            d: delta,
        };
        let mut mm = self.rigid_mass();
        let mut f = Vector3::zeros();
        let w = self.hull_weight(u);
        for t in &self.terms {
            // A low-speed handover weighs the state-dependent acceleration terms (the
            // plain added masses hold at every speed).
            let share = if t.accel.is_some() && !t.rest.is_empty() {
                w
            } else {
                1.0
            };
            if share == 0.0 {
                continue;
            }
            let scale = t.l_scale * speed.powi(t.u_power);
            let mono: f64 = t.rest.iter().map(|fa| fa.value(&s)).product();
            let value = t.nd * scale * mono;
            match t.accel {
                None => f[t.force] += value,
                Some(k) => mm[(t.force, k)] -= share * value,
            }
        }
        self.hand_over(u, v, r, w, &mut f);
        self.add_devices_and_coriolis(t, [u, v, r, delta, delta_rate], w, &mut f);
        (mm, f)
    }

    /// Adds the azimuth and tunnel thrusters' forces and the Coriolis terms where the
    /// identified terms do not hold them (separate, or handed over by the share 1 − w
    /// to the low-speed hull) at (u, v, r, δ, δ̇).
    fn add_devices_and_coriolis(&self, t: f64, x: [f64; 5], w: f64, f: &mut Vector3<f64>) {
        let [u, v, r, delta, delta_rate] = x;
        for k in 0..self.thrusters.len() {
            let th = self.thruster_state(k, u, v, r, delta, delta_rate);
            for c in 0..3 {
                f[c] += th.force[c];
            }
        }
        for (k, (tunnel, yr0)) in self.tunnels.iter().enumerate() {
            let s = self.tunnel_setting(k, t);
            if s != 0.0 {
                let g = tunnel.force(*yr0, u.hypot(v), s);
                for c in 0..3 {
                    f[c] += g[c];
                }
            }
        }
        if let Some(m) = &self.mmg {
            let g = m.state(u, v, r, delta, m.rps(t)).total();
            for c in 0..3 {
                f[c] += g[c];
            }
        }
        let share = if self.rigid_in_derivatives {
            1.0 - w
        } else {
            1.0
        };
        if share > 0.0 {
            let (m, xg) = (share * self.mass, self.xg);
            f[0] += m * (v * r + xg * r * r);
            f[1] -= m * u * r;
            f[2] -= m * xg * u * r;
        }
    }

    /// Accelerations (u̇, v̇, ṙ), the steering moving at `delta_rate` \[rad/s\]: with a
    /// mass matrix that does not change with the state, its inverse computed once.
    ///
    /// # Errors
    /// [`SimError::SingularMass`] when the added masses cancel the rigid-body mass at this state.
    pub fn accelerations(
        &self,
        t: f64,
        u: f64,
        v: f64,
        r: f64,
        delta: f64,
        delta_rate: f64,
    ) -> Result<Vector3<f64>, SimError> {
        let (m, f) = match self.current_compiled() {
            Some(c) => match self.compiled_system(c, t, [u, v, r, delta, delta_rate]) {
                (None, f) => match &c.mass_inverse {
                    Some(inv) => return Ok(inv * f),
                    None => (c.mass, f),
                },
                (Some(m), f) => (m, f),
            },
            None => self.system_by_terms(t, u, v, r, delta, delta_rate),
        };
        m.lu().solve(&f).ok_or(SimError::SingularMass { t })
    }
}

/// The simulated state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct State {
    /// Time \[s\].
    pub t: f64,
    /// Earth x0 \[m\].
    pub x0: f64,
    /// Earth y0 \[m\].
    pub y0: f64,
    /// Heading ψ \[rad\].
    pub psi: f64,
    /// Total surge velocity u \[m/s\].
    pub u: f64,
    /// Sway velocity v \[m/s\].
    pub v: f64,
    /// Yaw rate r \[rad/s\].
    pub r: f64,
    /// Rudder angle δ \[rad\].
    pub delta: f64,
}

impl State {
    /// Speed U = √(u² + v²).
    pub fn speed(&self) -> f64 {
        self.u.hypot(self.v)
    }

    /// Drift angle β = atan(−v/u) (Eq. 5.2); 0, not −0, without sway.
    pub fn drift(&self) -> f64 {
        (-self.v).atan2(self.u) + 0.0
    }
}

/// The identified linear velocity terms (X_v, X_r, Y_v, Y_r, N_v, N_r) as dimensional
/// coefficients at U0: \[force\]\[v, r\].
fn linear_terms(terms: &[SimTerm], u0: f64) -> [[f64; 2]; 3] {
    let mut out = [[0.0; 2]; 3];
    for t in terms {
        let k = match t.rest.as_slice() {
            [f] if t.accel.is_none() && f.plain && f.var == Var::V => 0,
            [f] if t.accel.is_none() && f.plain && f.var == Var::R => 1,
            _ => continue,
        };
        out[t.force][k] += t.nd * t.l_scale * u0.powi(t.u_power);
    }
    out
}

/// The rigid-body mass matrix of Eq. 5.3 (m, m x_G, I_zz) with the MMG model's added
/// masses m_x, m_y, J_z on its diagonal (Yasukawa & Yoshimura 2015, Eq. 4).
fn base_mass(m: f64, izz: f64, xg: f64, added: [f64; 3]) -> Matrix3<f64> {
    let [mx, my, jz] = added;
    Matrix3::new(m + mx, 0.0, 0.0, 0.0, m + my, m * xg, 0.0, m * xg, izz + jz)
}
