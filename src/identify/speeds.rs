//! The surge-coupled derivatives from runs at several speeds (Sec. 5.5.2).

use nalgebra::DMatrix;

use crate::ingest::Campaign;
use crate::terms::{Term, Var};

use super::*;
#[allow(unused_imports)]
use super::{checks::*, fit::*, groups::*, srm::*};

/// Surge-coupled derivatives from runs at several speeds (Sec. 5.5.2, last paragraph).
///
/// Each dimensional derivative T_m identified at carriage speed U (m without Δu or u̇
/// factors) is the Taylor series of the fixed-speed model (Eq. 5.4) at Δu = U − U0:
/// `T_m(U) = T_m + T_mu Δu + T_muu Δu²`. A polynomial in Δu through the speeds (linear
/// with 2, quadratic with 3, least squares with more) gives T_mu and T_muu, written with
/// the fixed U0 prime system like every other term of the set. A derivative whose
/// per-speed nondimensional value T'_m(U) = T_m(U)/(½ρU^p L^q) is the same at every speed
/// still has a coupling in this convention: T'_mu = p·T'_m, T'_muu = p(p−1)/2·T'_m to
/// second order (e.g. Y'_vu = Y'_v, i.e. Y_vu = Y_v/U0).
pub(super) fn couple_speeds(
    results: &mut [GroupResult],
    campaign: &Campaign,
    warnings: &mut Vec<Warning>,
) {
    let (lpp, rho, u0) = (
        campaign.ship.lpp,
        campaign.ship.rho,
        campaign.reference_speed,
    );
    for config in campaign.configs() {
        let idx: Vec<usize> = (0..results.len())
            .filter(|&i| results[i].config == config)
            .collect();
        if idx.len() < 2 {
            continue;
        }
        let Some(&ri) = idx.iter().find(|&&i| same_speed(results[i].speed, u0)) else {
            warnings.push(Warning {
                run: None,
                kind: WarningKind::Incomplete,
                message: format!("config `{config}`: no runs at the reference speed {u0} m/s, so the surge-coupled derivatives are not fitted; set `reference_speed` to a speed of the campaign"),
            });
            continue;
        };
        let speeds: Vec<f64> = idx.iter().map(|&i| results[i].speed).collect();
        let deg = (speeds.len() - 1).min(2);
        let p = DMatrix::from_fn(speeds.len(), deg + 1, |i, k| {
            (speeds[i] - u0).powi(k as i32)
        });
        let pinv = (p.transpose() * &p).try_inverse().expect("distinct speeds") * p.transpose();
        let from = format!(
            "speeds {} m/s",
            speeds
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let mut added = Vec::new();
        for d in &results[ri].derivatives {
            let t = &d.term;
            if t.is_constant() || t.power(Var::U) > 0 || t.power(Var::Udot) > 0 {
                continue;
            }
            let mut si = Vec::new();
            let mut se = Vec::new();
            for &j in &idx {
                let g = &results[j];
                let Some(dj) = g.derivatives.iter().find(|x| x.term == *t) else {
                    break;
                };
                si.push(dj.si);
                se.push(dj.se * t.prime_scale(rho, lpp, g.speed));
            }
            if si.len() != idx.len() {
                continue;
            }
            for k in 1..=deg {
                let c: f64 = (0..si.len()).map(|i| pinv[(k, i)] * si[i]).sum();
                let var: f64 = (0..si.len()).map(|i| (pinv[(k, i)] * se[i]).powi(2)).sum();
                let mut factors = t.factors().to_vec();
                factors.extend(std::iter::repeat_n(crate::terms::Factor::plain(Var::U), k));
                let term = Term::new(t.force(), factors);
                let scale = term.prime_scale(rho, lpp, u0);
                added.push(Identified {
                    term,
                    si: c,
                    nd: c / scale,
                    se: var.sqrt() / scale,
                    from: from.clone(),
                    method: Method::Speeds,
                    spread: None,
                });
            }
        }
        results[ri].derivatives.extend(added);
    }
}
