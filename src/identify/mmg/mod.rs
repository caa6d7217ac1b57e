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
//! 7. **PMM runs** of the same configuration, where the campaign has them (`pmm`):
//!    the r terms and the added masses m_y, J_z from the harmonics of sway, yaw and
//!    sway-yaw runs, the propeller and rudder of steps 1–5 removed.
//!
//! What the tests do not determine (without PMM runs: the r terms and added masses;
//! always x′_P, x′_R, l′_R, f_α and m_x) comes from the borrowed model and says so. Standard errors come from each step's least squares (residual variance ×
//! (JᵀJ)⁻¹); each step's parameters carry their joint covariance (the block's
//! `covariance`), the steps treated as independent.

mod data;
mod pmm;
mod solve;
mod steps;

pub use data::{MmgFit, MmgIdentifyError, MmgValue};

use crate::coefficients::{Ship, Validity};
use crate::devices::mmg::{MmgBlock, Param, Prime};
use crate::identify::run_fit::RunFit;
use crate::ingest::{MmgTests, StaticRun};
use data::{points, Ctx};
use steps::{hull, inflow, interaction, straightening, thrust_deduction, wake};

/// Identifies the MMG model of `config` from its static runs, and from its PMM runs
/// (`pmm`: sway, yaw, sway-yaw fits of the same configuration) where it has them.
///
/// # Errors
/// [`MmgIdentifyError`] when a step of the MMG identification (resistance, wake, rudder
/// inflow, hull) has too few or ill-conditioned runs, with the fix.
pub fn identify_mmg(
    config: &str,
    runs: &[&StaticRun],
    pmm: &[&RunFit],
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
    let mut covs = Vec::new();
    wake(&ctx, &points, &mut values, &mut rms, &mut covs)?;
    let tp = thrust_deduction(&ctx, &points, &mut values, &mut rms)?;
    let inflow = inflow(&ctx, &points, &mut values, &mut rms, &mut covs)?;
    let beta_range = straightening(&ctx, &points, inflow, &mut values, &mut rms)?;
    let (tr, ah, xh) = interaction(&ctx, &points, tp, &mut values, &mut rms)?;
    hull(
        &ctx,
        &points,
        (tp, tr, ah, xh),
        &mut values,
        &mut rms,
        &mut covs,
    )?;
    let mut block = assemble(&ctx, &values, beta_range);
    block.covariance = covs;
    let tested = runs.iter().find_map(|r| r.rps).unwrap_or(f64::NAN);
    let mut validity = validity;
    let (pmm_note, r_max) = pmm_step(
        &ctx,
        &mut block,
        pmm,
        ship.rho,
        tested,
        (&mut values, &mut rms),
    )?;
    if let Some(r_max) = r_max {
        validity.r = Some([-r_max, r_max]);
    }
    let model = crate::devices::mmg::Mmg::new(&block, ship.lpp, ship.rho, Some(draft))
        .map_err(|e| ctx.err("assembly", e.to_string(), "check the tests' values"))?;
    let rate = model.self_propulsion_rps(u0).ok_or_else(|| {
        ctx.err(
            "assembly",
            "no propeller rate balances the identified resistance at U0".into(),
            "check the thrust and X columns (their signs)",
        )
    })?;
    block.propeller.rps = rate;
    let mut notes = vec![format!(
        "propeller rate {} rev/s: the self-propulsion point of the identified model at U0 = {} m/s (the tests ran at {} rev/s)",
        crate::core::text::num_sig(rate, 5),
        crate::core::text::num_sig(u0, 5),
        crate::core::text::num_sig(tested, 4)
    )];
    notes.push(pmm_note);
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

/// Step 7 on the assembled block ([`pmm`]): the PMM runs' r terms and added masses
/// replace the borrowed ones. Returns the note for people on what is borrowed, and the
/// runs' |r′|max (None when the configuration has no sway, yaw or sway-yaw run).
fn pmm_step(
    ctx: &Ctx,
    block: &mut MmgBlock,
    fits: &[&RunFit],
    rho: f64,
    tested_rps: f64,
    (values, rms): (&mut Vec<MmgValue>, &mut Vec<(String, f64)>),
) -> Result<(String, Option<f64>), MmgIdentifyError> {
    let none = || {
        format!(
            "borrowed from `{}` (no circular-motion tests, and f_α only scales ε² in the rudder's force): the r terms, added masses, x′P, x′R, l′R and f_α",
            ctx.borrow_name
        )
    };
    if fits
        .iter()
        .all(|f| f.spec.motion.kind == crate::core::motion::TestKind::Surge)
    {
        return Ok((none(), None));
    }
    let step = "PMM r terms";
    if let Some(f) = fits
        .iter()
        .find(|f| matches!(f.spec.forces, crate::ingest::Forces::Total { body: None }))
    {
        return Err(ctx.err(
            step,
            format!(
                "run {} holds dynamometer totals without the tested body's mass and inertia, so its hydrodynamic forces are unknown",
                f.spec.id
            ),
            "give mass, izz and xg of the tested body (model or ship)",
        ));
    }
    let rps = ctx.tests.pmm_rps.unwrap_or(tested_rps);
    if !(rps.is_finite() && rps > 0.0) {
        return Err(ctx.err(
            step,
            "the PMM runs' propeller rate is unknown (the static runs give none)".into(),
            "give static_table.mmg.propeller.pmm_rps in rev/s",
        ));
    }
    let mut covs = Vec::new();
    let Some(found) = pmm::pmm_terms(ctx, block, fits, rho, rps, (values, rms, &mut covs))? else {
        return Ok((none(), None));
    };
    for v in values.iter().filter(|v| v.method == "pmm") {
        if let Some(p) = block.parameter_mut(&v.name) {
            *p = Param::full(v.value, v.se, &v.from, "pmm");
        }
    }
    block.covariance.extend(covs);
    let names: Vec<&str> = found
        .values
        .iter()
        .map(|(n, _)| n.rsplit('.').next().unwrap_or(n))
        .collect();
    let mut borrowed: Vec<&str> = found.borrowed.clone();
    borrowed.extend(["mx", "x′P", "x′R", "l′R", "f_α"]);
    Ok((
        format!(
            "from the {}, the propeller at {} rev/s and the rudder at 0°: {}; borrowed from `{}`: {}",
            found.from,
            crate::core::text::num_sig(rps, 4),
            names.join(", "),
            ctx.borrow_name,
            borrowed.join(", ")
        ),
        Some(found.r_max),
    ))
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
            *p = Param::full(v.value, v.se, &v.from, v.method);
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
