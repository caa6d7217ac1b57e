//! The identification's data: what it returns, its errors, and each run's
//! nondimensional values.

use super::solve::advance_ratio;
use crate::coefficients::Validity;
use crate::devices::mmg::MmgBlock;
use crate::ingest::{MmgTests, StaticRun};
use serde::Serialize;

/// One identified (or borrowed) value, for the printout and the diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MmgValue {
    /// Its covariance name (`mmg.rudder.epsilon`).
    pub name: String,
    /// Value.
    pub value: f64,
    /// Standard error (None: borrowed or fixed).
    pub se: Option<f64>,
    /// Which runs, or which source.
    pub from: String,
    /// How it was found: `static` (the static steps) or `pmm` (the PMM runs).
    pub method: &'static str,
}

/// The MMG model of one configuration from its static runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MmgFit {
    /// Configuration.
    pub config: String,
    /// The block (MMG prime system), ready for a coefficient file.
    pub block: MmgBlock,
    /// Every parameter, in the order of the steps.
    pub values: Vec<MmgValue>,
    /// The tested rate \[rev/s\] and the self-propulsion rate at U0 the block holds.
    pub rates_rps: [f64; 2],
    /// RMS residual of each step's fit (nondimensional, pmm's prime).
    pub residual_rms: Vec<(String, f64)>,
    /// Notes for people.
    pub notes: Vec<String>,
    /// The envelope of the runs.
    pub validity: Validity,
}

/// Why an MMG identification failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("config `{config}`, MMG step {step}: {problem}; fix: {fix}")]
pub struct MmgIdentifyError {
    /// Configuration.
    pub config: String,
    /// Which step (`wake`, `rudder inflow`, ...).
    pub step: &'static str,
    /// What is wrong.
    pub problem: String,
    /// How to fix it.
    pub fix: String,
}

/// A run with its nondimensional values (pmm's prime, its own speed).
#[derive(Debug, Clone)]
pub(super) struct Point<'a> {
    pub(super) run: &'a StaticRun,
    /// X′, Y′, N′ totals.
    pub(super) f: [f64; 3],
    /// δ in MMG's sign.
    pub(super) dm: f64,
    /// F′_N.
    pub(super) fn_: f64,
    /// T′.
    pub(super) t: f64,
    /// K_T, J, 1 − w_P.
    pub(super) kt: f64,
    pub(super) j: f64,
    pub(super) ow: f64,
}

pub(super) struct Ctx<'a> {
    pub(super) config: &'a str,
    pub(super) tests: &'a MmgTests,
    pub(super) lpp: f64,
    pub(super) draft: f64,
    pub(super) u0: f64,
    pub(super) borrowed: &'a MmgBlock,
    pub(super) borrow_name: String,
}

impl Ctx<'_> {
    pub(super) fn err(&self, step: &'static str, problem: String, fix: &str) -> MmgIdentifyError {
        MmgIdentifyError {
            config: self.config.into(),
            step,
            problem,
            fix: fix.into(),
        }
    }

    pub(super) fn at_u0(&self, p: &Point) -> bool {
        (p.run.speed - self.u0).abs() <= 1e-6 * self.u0
    }

    /// The rudder's inflow u_R/U at a point (ε, κ), from its measured J and K_T.
    pub(super) fn ur_ratio(&self, p: &Point, eps: f64, kappa: f64) -> f64 {
        let eta = self.tests.diameter_m / self.tests.rudder_height_m;
        let s = (1.0 + 8.0 * p.kt / (std::f64::consts::PI * p.j * p.j))
            .max(0.0)
            .sqrt()
            - 1.0;
        eps * p.ow
            * p.run.beta.cos()
            * (eta * (1.0 + kappa * s).powi(2) + 1.0 - eta)
                .max(0.0)
                .sqrt()
    }
}

/// Every run's nondimensional values; runs without thrust or rudder forces are errors.
pub(super) fn points<'a>(
    ctx: &Ctx,
    runs: &[&'a StaticRun],
    rho: f64,
) -> Result<Vec<Point<'a>>, MmgIdentifyError> {
    let d = ctx.tests.diameter_m;
    let l = ctx.lpp;
    let mut out = Vec::new();
    for r in runs {
        let (Some([rx, ry]), Some(t), Some(n)) = (r.rudder_forces, r.thrust, r.rps) else {
            return Err(ctx.err(
                "data",
                format!(
                    "run {} has no rudder forces, thrust or propeller rate",
                    r.id
                ),
                "map the table's RX, RY, T and rps columns (static_table.columns)",
            ));
        };
        let q = 0.5 * rho * r.speed * r.speed * l * l;
        let kt = t / (rho * n * n * d.powi(4));
        let j = advance_ratio(&ctx.tests.open_water, kt).ok_or_else(|| {
            ctx.err(
                "wake",
                format!(
                    "run {}: K_T = {} from its thrust lies outside the open-water table",
                    r.id,
                    crate::core::text::num_sig(kt, 4)
                ),
                "extend the open-water table, or check the thrust column's units and the propeller diameter",
            )
        })?;
        let dm = -r.delta;
        let (rxp, ryp) = (rx / q, ry / q);
        out.push(Point {
            run: r,
            f: [r.forces[0] / q, r.forces[1] / q, r.forces[2] / (q * l)],
            dm,
            fn_: -(rxp * dm.sin() + ryp * dm.cos()),
            t: t / q,
            kt,
            j,
            ow: j * n * d / (r.speed * r.beta.cos()),
        });
    }
    Ok(out)
}

pub(super) fn push(
    values: &mut Vec<MmgValue>,
    name: &str,
    value: f64,
    se: Option<f64>,
    from: String,
) {
    push_with(values, name, value, se, from, "static");
}

/// [`push`] with the method named.
pub(super) fn push_with(
    values: &mut Vec<MmgValue>,
    name: &str,
    value: f64,
    se: Option<f64>,
    from: String,
    method: &'static str,
) {
    values.push(MmgValue {
        name: name.into(),
        value,
        se,
        from,
        method,
    });
}

pub(super) fn ids(points: &[&Point]) -> String {
    format!("{} static runs", points.len())
}
