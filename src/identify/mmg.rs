//! The MMG model identified from component captive tests (Yasukawa & Yoshimura 2015,
//! Sec. 3), the way a towing tank analyses them: the static table's totals X, Y, N,
//! the rudder dynamometer's X_R0, Y_R0, the propeller's thrust T, and the propeller's
//! open-water curve (`static_table.mmg`, [`crate::ingest::MmgTests`]). Every run's
//! values are nondimensional with its own carriage speed U (forces / ½ρU²L², pmm's
//! prime system, converted to MMG's L·d at the end); δ_MMG = −δ (MMG: positive to
//! starboard). Step by step:
//!
//! 1. **Wake**: K_T = T/(ρn²D⁴) of each run, J from the open-water curve (the thrust
//!    identity), 1 − w_P = J n D / (U cos β). w_P0 is the mean over the straight runs
//!    at U0; C1 and C2± fit `(1 − w_P)/(1 − w_P0) = 1 + (1 − e^{−C1|β|})(C2 − 1)` to the
//!    drift runs at U0 (δ = 0), C2 per side.
//! 2. **Thrust deduction**: the straight runs at every speed (δ = 0, fixed rate, so the
//!    loading changes): `X′ = −R′0 + (1 − t_P) T′`, the slope.
//! 3. **Rudder inflow**: the rudder's normal force `F_N = −(X_R0 sin δ + Y_R0 cos δ)`
//!    of the straight rudder runs at every speed against `½ρA_R u_R² f_α sin(δ − δ_0)`,
//!    u_R from each run's measured J and K_T: ε, κ and the neutral angle δ_0 (least
//!    squares). f_α only multiplies ε² there (and γ_R/ε with drift), so it is borrowed.
//! 4. **Flow straightening**: F_N of the runs in drift at U0 (with and without rudder)
//!    against the same form with `v_R = U γ_R β`: γ_R− and γ_R+ (least squares per side).
//! 5. **Hull interaction**: the straight rudder runs: `ΔX′ − (1 − t_P)ΔT′ =
//!    −(1 − t_R) F′_N sin δ` against each speed's δ = 0 run, `Y′ = −(1 + a_H) F′_N cos δ`,
//!    `N′ = −(x′_R + a_H x′_H) F′_N cos δ` (x′_R borrowed): t_R, a_H, x′_H.
//! 6. **Hull**: every run at U0 with the propeller's and the rudder's parts removed
//!    (`X_H = X − (1 − t_P)T − X_R`, X_R, Y_R, N_R from the measured F_N): R′0, X′vv,
//!    X′vvvv, Y′v, Y′vvv, N′v, N′vvv by least squares in v′ = −sin β.
//!
//! The r terms, added masses, x′_P, x′_R, l′_R and f_α come from the borrowed model and
//! say so. Standard errors come from each step's least squares (residual variance ×
//! (JᵀJ)⁻¹); the steps are treated as independent, so the file's se are per parameter.

use crate::coefficients::{Ship, Validity};
use crate::devices::mmg::{MmgBlock, Param, Prime};
use crate::ingest::{MmgTests, StaticRun};
use nalgebra::{DMatrix, DVector};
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
struct Point<'a> {
    run: &'a StaticRun,
    /// X′, Y′, N′ totals.
    f: [f64; 3],
    /// δ in MMG's sign.
    dm: f64,
    /// F′_N.
    fn_: f64,
    /// T′.
    t: f64,
    /// K_T, J, 1 − w_P.
    kt: f64,
    j: f64,
    ow: f64,
}

/// Least squares of y on the columns of `a`: (coefficients, their covariance, RMS).
fn linear(a: &DMatrix<f64>, y: &DVector<f64>) -> Option<(DVector<f64>, DMatrix<f64>, f64)> {
    let (n, p) = a.shape();
    if n < p || p == 0 {
        return None;
    }
    let ata = a.transpose() * a;
    let inv = ata.try_inverse()?;
    let x = &inv * a.transpose() * y;
    let r = y - a * &x;
    let dof = (n - p).max(1) as f64;
    let s2 = r.norm_squared() / dof;
    let rms = (r.norm_squared() / n as f64).sqrt();
    Some((x, inv * s2, rms))
}

/// Gauss–Newton with Levenberg damping on residuals `res(x)`, numeric Jacobian:
/// (x, covariance, RMS).
fn nonlinear(
    res: &dyn Fn(&[f64]) -> Vec<f64>,
    x0: &[f64],
) -> Option<(Vec<f64>, DMatrix<f64>, f64)> {
    let p = x0.len();
    let mut x = x0.to_vec();
    let mut lambda = 1e-3;
    let cost = |x: &[f64]| res(x).iter().map(|r| r * r).sum::<f64>();
    let jac = |x: &[f64]| {
        let r0 = res(x);
        let mut j = DMatrix::zeros(r0.len(), p);
        for k in 0..p {
            let h = 1e-7 * x[k].abs().max(1e-3);
            let mut xp = x.to_vec();
            xp[k] += h;
            let rp = res(&xp);
            for i in 0..r0.len() {
                j[(i, k)] = (rp[i] - r0[i]) / h;
            }
        }
        (DVector::from_vec(r0), j)
    };
    let mut c = cost(&x);
    for _ in 0..200 {
        let (r, j) = jac(&x);
        let jtj = j.transpose() * &j;
        let g = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..20 {
            let mut m = jtj.clone();
            for k in 0..p {
                m[(k, k)] *= 1.0 + lambda;
            }
            let Some(dx) = m.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let xn: Vec<f64> = x.iter().zip(dx.iter()).map(|(a, b)| a + b).collect();
            let cn = cost(&xn);
            if cn.is_finite() && cn <= c {
                let done = (c - cn) <= 1e-14 * c.max(1e-300);
                x = xn;
                c = cn;
                lambda = (lambda * 0.3).max(1e-12);
                improved = true;
                if done {
                    break;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let (r, j) = jac(&x);
    let n = r.len();
    if n <= p {
        return None;
    }
    let inv = (j.transpose() * &j).try_inverse()?;
    let s2 = r.norm_squared() / (n - p) as f64;
    Some((x, inv * s2, (r.norm_squared() / n as f64).sqrt()))
}

/// J where the open-water K_T (decreasing) equals `kt`, by linear interpolation.
fn advance_ratio(table: &[[f64; 2]], kt: f64) -> Option<f64> {
    table.windows(2).find_map(|w| {
        let ([j0, k0], [j1, k1]) = (w[0], w[1]);
        ((k0 - kt) * (k1 - kt) <= 0.0 && k0 != k1).then(|| j0 + (kt - k0) * (j1 - j0) / (k1 - k0))
    })
}

struct Ctx<'a> {
    config: &'a str,
    tests: &'a MmgTests,
    lpp: f64,
    draft: f64,
    u0: f64,
    borrowed: &'a MmgBlock,
    borrow_name: String,
}

impl Ctx<'_> {
    fn err(&self, step: &'static str, problem: String, fix: &str) -> MmgIdentifyError {
        MmgIdentifyError {
            config: self.config.into(),
            step,
            problem,
            fix: fix.into(),
        }
    }

    fn at_u0(&self, p: &Point) -> bool {
        (p.run.speed - self.u0).abs() <= 1e-6 * self.u0
    }

    /// The rudder's inflow u_R/U at a point (ε, κ), from its measured J and K_T.
    fn ur_ratio(&self, p: &Point, eps: f64, kappa: f64) -> f64 {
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

/// Identifies the MMG model of `config` from its static runs.
pub fn identify_mmg(
    config: &str,
    runs: &[&StaticRun],
    tests: &MmgTests,
    ship: &Ship,
    u0: f64,
    validity: Validity,
) -> Result<MmgFit, MmgIdentifyError> {
    let borrowed = tests
        .borrow
        .mmg
        .as_ref()
        .expect("the manifest reader checks the borrowed file has an mmg block");
    let first_err = |problem: String, fix: &str| MmgIdentifyError {
        config: config.into(),
        step: "data",
        problem,
        fix: fix.into(),
    };
    let draft = ship.draft.ok_or_else(|| {
        first_err(
            "the campaign's ship gives no draft, which the MMG prime system (L·d) needs".into(),
            "give ship.draft in m",
        )
    })?;
    let borrowed = borrowed.in_prime(
        Prime::Mmg,
        tests.borrow.ship.lpp,
        tests.borrow.ship.draft.unwrap_or(draft),
    );
    let ctx = Ctx {
        config,
        tests,
        lpp: ship.lpp,
        draft,
        u0,
        borrowed: &borrowed,
        borrow_name: tests.borrow.name.clone(),
    };
    let points = points(&ctx, runs, ship.rho)?;
    let mut values = Vec::new();
    let mut rms = Vec::new();
    wake(&ctx, &points, &mut values, &mut rms)?;
    let tp = thrust_deduction(&ctx, &points, &mut values, &mut rms)?;
    let inflow = inflow(&ctx, &points, &mut values, &mut rms)?;
    let beta_range = straightening(&ctx, &points, inflow, &mut values, &mut rms)?;
    let (tr, ah, xh) = interaction(&ctx, &points, tp, &mut values, &mut rms)?;
    hull(&ctx, &points, (tp, tr, ah, xh), &mut values, &mut rms)?;
    let block = assemble(&ctx, &values, beta_range);
    let model = crate::devices::mmg::Mmg::new(&block, ship.lpp, ship.rho, Some(draft))
        .map_err(|e| ctx.err("assembly", e.to_string(), "check the tests' values"))?;
    let tested = runs.iter().find_map(|r| r.rps).unwrap_or(f64::NAN);
    let rate = model.self_propulsion_rps(u0).ok_or_else(|| {
        ctx.err(
            "assembly",
            "no propeller rate balances the identified resistance at U0".into(),
            "check the thrust and X columns (their signs)",
        )
    })?;
    let mut block = block;
    block.propeller.rps = rate;
    let mut notes = vec![format!(
        "propeller rate {} rev/s: the self-propulsion point of the identified model at U0 = {} m/s (the tests ran at {} rev/s)",
        crate::core::text::num_sig(rate, 5),
        crate::core::text::num_sig(u0, 5),
        crate::core::text::num_sig(tested, 4)
    )];
    notes.push(format!(
        "borrowed from `{}` (no circular-motion tests, and f_α only scales ε² in the rudder's force): the r terms, added masses, x′P, x′R, l′R and f_α",
        ctx.borrow_name
    ));
    Ok(MmgFit {
        config: config.into(),
        block,
        values,
        rates_rps: [tested, rate],
        residual_rms: rms,
        notes,
        validity,
    })
}

/// Every run's nondimensional values; runs without thrust or rudder forces are errors.
fn points<'a>(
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

fn push(values: &mut Vec<MmgValue>, name: &str, value: f64, se: Option<f64>, from: String) {
    values.push(MmgValue {
        name: name.into(),
        value,
        se,
        from,
    });
}

fn ids(points: &[&Point]) -> String {
    format!("{} static runs", points.len())
}

/// Step 1: w_P0, C1, C2±.
fn wake(
    ctx: &Ctx,
    points: &[Point],
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<(), MmgIdentifyError> {
    let straight: Vec<&Point> = points
        .iter()
        .filter(|p| p.run.beta == 0.0 && ctx.at_u0(p))
        .collect();
    if straight.is_empty() {
        return Err(ctx.err(
            "wake",
            "no straight run (β = 0) at U0".into(),
            "add the straight runs at the reference speed",
        ));
    }
    let n = straight.len() as f64;
    let mean = straight.iter().map(|p| p.ow).sum::<f64>() / n;
    let sd =
        (straight.iter().map(|p| (p.ow - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let wp0 = 1.0 - mean;
    push(
        values,
        "mmg.propeller.wake_fraction_straight",
        wp0,
        Some(sd / n.sqrt()),
        ids(&straight),
    );
    let drift: Vec<&Point> = points
        .iter()
        .filter(|p| p.run.delta == 0.0 && ctx.at_u0(p))
        .collect();
    let sides = |s: f64| drift.iter().filter(|p| p.run.beta * s > 0.0).count();
    if sides(1.0) < 2 || sides(-1.0) < 2 {
        return Err(ctx.err(
            "wake",
            "C2 needs drift runs (δ = 0) at U0 on both sides, two or more each".into(),
            "add drift runs at positive and negative β",
        ));
    }
    let res = |x: &[f64]| -> Vec<f64> {
        drift
            .iter()
            .map(|p| {
                let b = p.run.beta;
                let c2 = if b > 0.0 { x[1] } else { x[2] };
                p.ow / mean - (1.0 + (1.0 - (-x[0] * b.abs()).exp()) * (c2 - 1.0))
            })
            .collect()
    };
    let (x, cov, r) = nonlinear(&res, &[2.0, 1.5, 1.1]).ok_or_else(|| {
        ctx.err(
            "wake",
            "the fit of C1, C2 does not converge".into(),
            "check the drift runs' thrust",
        )
    })?;
    let from = ids(&drift);
    push(
        values,
        "mmg.propeller.c1",
        x[0],
        Some(cov[(0, 0)].sqrt()),
        from.clone(),
    );
    push(
        values,
        "mmg.propeller.c2_plus",
        x[1],
        Some(cov[(1, 1)].sqrt()),
        from.clone(),
    );
    push(
        values,
        "mmg.propeller.c2_minus",
        x[2],
        Some(cov[(2, 2)].sqrt()),
        from,
    );
    rms.push(("wake (1 − w_P)/(1 − w_P0)".into(), r));
    Ok(())
}

/// Step 2: t_P from the straight runs at every speed.
fn thrust_deduction(
    ctx: &Ctx,
    points: &[Point],
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<f64, MmgIdentifyError> {
    let mut straight: Vec<&Point> = points
        .iter()
        .filter(|p| p.run.beta == 0.0 && p.run.delta == 0.0)
        .collect();
    straight.dedup_by(|a, b| a.run.speed == b.run.speed);
    let speeds = {
        let mut s: Vec<f64> = straight.iter().map(|p| p.run.speed).collect();
        s.dedup();
        s.len()
    };
    if speeds < 3 {
        return Err(ctx.err(
            "thrust deduction",
            format!("t_P needs straight runs (β = δ = 0) at three speeds or more at one rate; the table has {speeds}"),
            "add straight runs at other carriage speeds, the propeller rate held",
        ));
    }
    let a = DMatrix::from_fn(
        straight.len(),
        2,
        |i, k| if k == 0 { 1.0 } else { straight[i].t },
    );
    let y = DVector::from_iterator(straight.len(), straight.iter().map(|p| p.f[0]));
    let (x, cov, r) = linear(&a, &y).ok_or_else(|| {
        ctx.err(
            "thrust deduction",
            "the regression of X′ on T′ is singular".into(),
            "add runs at other speeds",
        )
    })?;
    push(
        values,
        "mmg.propeller.thrust_deduction",
        1.0 - x[1],
        Some(cov[(1, 1)].sqrt()),
        ids(&straight),
    );
    rms.push(("X′ = −R′0 + (1 − t_P) T′ (straight runs)".into(), r));
    Ok(1.0 - x[1])
}

/// Step 3: ε, κ, δ_0 from the straight rudder runs.
fn inflow(
    ctx: &Ctx,
    points: &[Point],
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<(f64, f64, f64), MmgIdentifyError> {
    let runs: Vec<&Point> = points.iter().filter(|p| p.run.beta == 0.0).collect();
    let f_alpha = ctx.borrowed.rudder.f_alpha.value();
    let area = ctx.tests.rudder_area_m2 / (ctx.lpp * ctx.lpp);
    let res = |x: &[f64]| -> Vec<f64> {
        runs.iter()
            .map(|p| {
                let ur = ctx.ur_ratio(p, x[0], x[1]);
                p.fn_ - area * f_alpha * ur * ur * (p.dm - x[2]).sin()
            })
            .collect()
    };
    let (x, cov, r) = nonlinear(&res, &[1.0, 0.5, 0.0]).ok_or_else(|| {
        ctx.err(
            "rudder inflow",
            "ε, κ and δ_0 are not determined by the straight rudder runs".into(),
            "give rudder runs at two speeds or more (the propeller loading must change)",
        )
    })?;
    let from = ids(&runs);
    push(
        values,
        "mmg.rudder.epsilon",
        x[0],
        Some(cov[(0, 0)].sqrt()),
        from.clone(),
    );
    push(
        values,
        "mmg.rudder.kappa",
        x[1],
        Some(cov[(1, 1)].sqrt()),
        from.clone(),
    );
    push(
        values,
        "mmg.rudder.neutral_deg",
        x[2].to_degrees(),
        Some(cov[(2, 2)].sqrt().to_degrees()),
        from,
    );
    rms.push(("F′N, straight rudder runs".into(), r));
    Ok((x[0], x[1], x[2]))
}

/// Step 4: γ_R− and γ_R+ from the runs in drift at U0; the β_R range.
fn straightening(
    ctx: &Ctx,
    points: &[Point],
    (eps, kappa, neutral): (f64, f64, f64),
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<[f64; 2], MmgIdentifyError> {
    let f_alpha = ctx.borrowed.rudder.f_alpha.value();
    let area = ctx.tests.rudder_area_m2 / (ctx.lpp * ctx.lpp);
    let mut range = [0.0f64, 0.0f64];
    for (side, name) in [
        (-1.0, "mmg.rudder.gammaR_minus"),
        (1.0, "mmg.rudder.gammaR_plus"),
    ] {
        let runs: Vec<&Point> = points
            .iter()
            .filter(|p| p.run.beta * side > 0.0 && ctx.at_u0(p))
            .collect();
        if runs.len() < 2 {
            return Err(ctx.err(
                "flow straightening",
                format!(
                    "γ_R for β_R {} 0 needs two runs or more in drift to that side at U0",
                    if side < 0.0 { "<" } else { ">" }
                ),
                "add drift (and drift-rudder) runs on both sides",
            ));
        }
        for p in &runs {
            range[0] = range[0].min(p.run.beta.to_degrees());
            range[1] = range[1].max(p.run.beta.to_degrees());
        }
        let res = |x: &[f64]| -> Vec<f64> {
            runs.iter()
                .map(|p| {
                    let ur = ctx.ur_ratio(p, eps, kappa);
                    let vr = x[0] * p.run.beta;
                    p.fn_
                        - area
                            * f_alpha
                            * (ur * ur + vr * vr)
                            * (p.dm - neutral - vr.atan2(ur)).sin()
                })
                .collect()
        };
        let (x, cov, r) = nonlinear(&res, &[0.5]).ok_or_else(|| {
            ctx.err(
                "flow straightening",
                "γ_R does not converge".into(),
                "check the rudder forces of the drift runs",
            )
        })?;
        push(values, name, x[0], Some(cov[(0, 0)].sqrt()), ids(&runs));
        rms.push((
            format!("F′N in drift, β {} 0", if side < 0.0 { "<" } else { ">" }),
            r,
        ));
    }
    Ok(range)
}

/// Step 5: t_R, a_H, x′_H from the straight rudder runs.
fn interaction(
    ctx: &Ctx,
    points: &[Point],
    tp: f64,
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<(f64, f64, f64), MmgIdentifyError> {
    let runs: Vec<&Point> = points.iter().filter(|p| p.run.beta == 0.0).collect();
    let base = |p: &Point| {
        runs.iter()
            .find(|b| b.run.delta == 0.0 && b.run.speed == p.run.speed)
            .copied()
    };
    let with_base: Vec<(&Point, &Point)> = runs
        .iter()
        .filter(|p| p.run.delta != 0.0)
        .filter_map(|p| base(p).map(|b| (*p, b)))
        .collect();
    let step = "hull interaction";
    let fail = |what: &str| {
        ctx.err(
            step,
            format!("the regression of {what} is singular"),
            "give straight rudder runs at several angles, each speed with its δ = 0 run",
        )
    };
    let a = DMatrix::from_fn(with_base.len(), 1, |i, _| {
        -with_base[i].0.fn_ * with_base[i].0.dm.sin()
    });
    let y = DVector::from_iterator(
        with_base.len(),
        with_base
            .iter()
            .map(|(p, b)| (p.f[0] - b.f[0]) - (1.0 - tp) * (p.t - b.t)),
    );
    let (x, cov, r) = linear(&a, &y).ok_or_else(|| fail("ΔX′ on F′N sin δ"))?;
    let tr = 1.0 - x[0];
    push(
        values,
        "mmg.rudder.tR",
        tr,
        Some(cov[(0, 0)].sqrt()),
        ids(&with_base.iter().map(|w| w.0).collect::<Vec<_>>()),
    );
    rms.push(("ΔX′, straight rudder runs".into(), r));
    let a = DMatrix::from_fn(runs.len(), 1, |i, _| -runs[i].fn_ * runs[i].dm.cos());
    let yy = DVector::from_iterator(runs.len(), runs.iter().map(|p| p.f[1]));
    let (x, cov, r) = linear(&a, &yy).ok_or_else(|| fail("Y′ on F′N cos δ"))?;
    let ah = x[0] - 1.0;
    let se_ah = cov[(0, 0)].sqrt();
    push(values, "mmg.rudder.aH", ah, Some(se_ah), ids(&runs));
    rms.push(("Y′, straight rudder runs".into(), r));
    let yn = DVector::from_iterator(runs.len(), runs.iter().map(|p| p.f[2]));
    let (x, cov, r) = linear(&a, &yn).ok_or_else(|| fail("N′ on F′N cos δ"))?;
    let xr = ctx.borrowed.rudder.xR_over_lpp.value();
    if ah.abs() < 1e-3 {
        return Err(ctx.err(
            step,
            "a_H came out near zero, so x′_H is not determined".into(),
            "check the Y and RY columns' signs",
        ));
    }
    let xh = (x[0] - xr) / ah;
    // se of (k − x_R)/a_H with k and a_H independent estimates.
    let se_xh =
        ((cov[(0, 0)] / (ah * ah)) + ((x[0] - xr) / (ah * ah)).powi(2) * se_ah * se_ah).sqrt();
    push(
        values,
        "mmg.rudder.xH_over_lpp",
        xh,
        Some(se_xh),
        ids(&runs),
    );
    rms.push(("N′, straight rudder runs".into(), r));
    Ok((tr, ah, xh))
}

/// Step 6: the hull's v terms from every run at U0.
fn hull(
    ctx: &Ctx,
    points: &[Point],
    (tp, tr, ah, xh): (f64, f64, f64, f64),
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
) -> Result<(), MmgIdentifyError> {
    let runs: Vec<&Point> = points.iter().filter(|p| ctx.at_u0(p)).collect();
    let to_mmg = ctx.lpp / ctx.draft;
    let xr = ctx.borrowed.rudder.xR_over_lpp.value();
    let v = |p: &Point| -p.run.beta.sin();
    let from = ids(&runs);
    let fits: [(usize, &[(&str, i32)]); 3] = [
        (0, &[("R0", 0), ("Xvv", 2), ("Xvvvv", 4)]),
        (1, &[("Yv", 1), ("Yvvv", 3)]),
        (2, &[("Nv", 1), ("Nvvv", 3)]),
    ];
    for (c, terms) in fits {
        let y = DVector::from_iterator(
            runs.len(),
            runs.iter().map(|p| {
                let (s, co) = p.dm.sin_cos();
                let part = match c {
                    0 => p.f[0] - (1.0 - tp) * p.t - (1.0 - tr) * p.fn_ * s,
                    1 => p.f[1] + (1.0 + ah) * p.fn_ * co,
                    _ => p.f[2] + (xr + ah * xh) * p.fn_ * co,
                };
                part * to_mmg
            }),
        );
        let a = DMatrix::from_fn(runs.len(), terms.len(), |i, k| {
            let sign = if terms[k].0 == "R0" { -1.0 } else { 1.0 };
            sign * v(runs[i]).powi(terms[k].1)
        });
        let (x, cov, r) = linear(&a, &y).ok_or_else(|| {
            ctx.err(
                "hull",
                "the regression of the hull forces is singular".into(),
                "add drift runs at several angles",
            )
        })?;
        for (k, (name, _)) in terms.iter().enumerate() {
            push(
                values,
                &format!("mmg.hull.{name}"),
                x[k],
                Some(cov[(k, k)].sqrt()),
                from.clone(),
            );
        }
        rms.push((format!("hull {} (MMG prime)", ["X", "Y", "N"][c]), r));
    }
    Ok(())
}

/// The block: identified values where the steps gave them, the borrowed model's
/// elsewhere (saying so).
fn assemble(ctx: &Ctx, values: &[MmgValue], beta_range: [f64; 2]) -> MmgBlock {
    let mut block = ctx.borrowed.clone();
    let source = format!("borrowed from `{}`", ctx.borrow_name);
    let names: Vec<String> = block.parameters().into_iter().map(|(n, _)| n).collect();
    for name in names {
        let p = block.parameter_mut(&name).expect("listed");
        let v = p.value();
        *p = Param::full(v, p.se(), &source, "published");
    }
    for v in values {
        if v.name == "mmg.rudder.neutral_deg" {
            block.rudder.neutral_deg = Some(Param::full(v.value, v.se, &v.from, "static"));
            continue;
        }
        if let Some(p) = block.parameter_mut(&v.name) {
            *p = Param::full(v.value, v.se, &v.from, "static");
        }
    }
    let t = &ctx.tests;
    block.propeller.diameter_m =
        Param::full(t.diameter_m, None, "the campaign's propeller", "given");
    block.rudder.area_m2 = Param::full(t.rudder_area_m2, None, "the campaign's rudder", "given");
    block.rudder.height_m = Param::full(t.rudder_height_m, None, "the campaign's rudder", "given");
    block.propeller.kt_polynomial = None;
    block.propeller.kt_table = Some(t.open_water.clone());
    block.propeller.rps_commands = Vec::new();
    block.rudder.beta_r_range_deg = Some(beta_range);
    block.source = Some(format!(
        "identified by pmm from the static captive tests (rudder dynamometer, thrust, open water {}); the rest {source}",
        t.open_water_file.display()
    ));
    block
}
