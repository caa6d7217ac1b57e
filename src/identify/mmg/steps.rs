//! The six steps of the identification (see the module above).

use super::data::{ids, push, Ctx, MmgIdentifyError, MmgValue, Point};
use super::solve::{linear, nonlinear};
use crate::devices::mmg::MmgCovariance;
use nalgebra::{DMatrix, DVector};

/// Step 1: w_P0, C1, C2±.
pub(super) fn wake(
    ctx: &Ctx,
    points: &[Point],
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
    covs: &mut Vec<MmgCovariance>,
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
    covs.push(block(
        &[
            "mmg.propeller.c1",
            "mmg.propeller.c2_plus",
            "mmg.propeller.c2_minus",
        ],
        &cov,
        &[1.0; 3],
    ));
    Ok(())
}

/// Step 2: t_P from the straight runs at every speed.
pub(super) fn thrust_deduction(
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
pub(super) fn inflow(
    ctx: &Ctx,
    points: &[Point],
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
    covs: &mut Vec<MmgCovariance>,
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
    covs.push(block(
        &[
            "mmg.rudder.epsilon",
            "mmg.rudder.kappa",
            "mmg.rudder.neutral_deg",
        ],
        &cov,
        &[1.0, 1.0, 180.0 / std::f64::consts::PI],
    ));
    Ok((x[0], x[1], x[2]))
}

/// Step 4: γ_R− and γ_R+ from the runs in drift at U0; the β_R range.
pub(super) fn straightening(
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
pub(super) fn interaction(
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
pub(super) fn hull(
    ctx: &Ctx,
    points: &[Point],
    (tp, tr, ah, xh): (f64, f64, f64, f64),
    values: &mut Vec<MmgValue>,
    rms: &mut Vec<(String, f64)>,
    covs: &mut Vec<MmgCovariance>,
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
        let names: Vec<String> = terms.iter().map(|(n, _)| format!("mmg.hull.{n}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        covs.push(block(&names, &cov, &vec![1.0; names.len()]));
    }
    Ok(())
}

/// A step's covariance block, each parameter's row and column scaled by its unit factor.
pub(super) fn block(names: &[&str], cov: &DMatrix<f64>, unit: &[f64]) -> MmgCovariance {
    let n = names.len();
    MmgCovariance {
        names: names.iter().map(|s| s.to_string()).collect(),
        matrix: (0..n)
            .map(|i| (0..n).map(|j| cov[(i, j)] * unit[i] * unit[j]).collect())
            .collect(),
    }
}
