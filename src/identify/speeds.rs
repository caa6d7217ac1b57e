//! The surge-coupled derivatives from runs at several speeds (Sec. 5.5.2).

use crate::core::terms::{Term, Var};
use crate::identify::groups::same_speed;
use crate::identify::report::GroupResult;
use crate::identify::report::Identified;
use crate::identify::report::Method;
use crate::identify::report::Warning;
use crate::identify::report::WarningKind;
use crate::ingest::Campaign;
use nalgebra::DMatrix;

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
        // Each added term: c = Σ_i pinv[k, i] T_m(U_i), with the groups' (independent
        // runs') covariances carried through the same linear map.
        let mut added = Vec::new();
        // (row of pinv, index of the base term in each group of `idx`).
        let mut maps: Vec<(usize, Vec<usize>)> = Vec::new();
        for d in &results[ri].derivatives {
            let t = &d.term;
            if t.is_constant() || t.power(Var::U) > 0 || t.power(Var::Udot) > 0 {
                continue;
            }
            let at: Vec<usize> = idx
                .iter()
                .filter_map(|&j| results[j].derivatives.iter().position(|x| x.term == *t))
                .collect();
            if at.len() != idx.len() {
                continue;
            }
            let si: Vec<f64> = idx
                .iter()
                .zip(&at)
                .map(|(&j, &p)| results[j].derivatives[p].si)
                .collect();
            for k in 1..=deg {
                let c: f64 = (0..si.len()).map(|i| pinv[(k, i)] * si[i]).sum();
                let mut factors = t.factors().to_vec();
                factors.extend(std::iter::repeat_n(
                    crate::core::terms::Factor::plain(Var::U),
                    k,
                ));
                let term = Term::new(t.force(), factors);
                let scale = term.prime_scale(rho, lpp, u0);
                added.push(Identified {
                    term,
                    si: c,
                    nd: c / scale,
                    se: 0.0,
                    from: from.clone(),
                    method: Method::Speeds,
                    spread: None,
                });
                maps.push((k, at.clone()));
            }
        }
        let cov = coupled_covariance(results, &idx, ri, &pinv, &added, &maps, (rho, lpp));
        for (i, a) in added.iter_mut().enumerate() {
            let n0 = results[ri].derivatives.len();
            a.se = cov[n0 + i][n0 + i].max(0.0).sqrt();
        }
        results[ri].covariance = cov;
        results[ri].derivatives.extend(added);
    }
}

/// The covariance (nondimensional, U0 prime system) of the reference group's derivatives
/// followed by the `added` speed-coupled terms. Groups at different speeds come from
/// different runs and are independent: Cov(c_k, c_l) = Σ_i pinv[k,i] pinv[l,i] Cov_i,
/// Cov(c_k, T_ref) = pinv[k, ref] Cov_ref (in SI, then scaled).
fn coupled_covariance(
    results: &[GroupResult],
    idx: &[usize],
    ri: usize,
    pinv: &DMatrix<f64>,
    added: &[Identified],
    maps: &[(usize, Vec<usize>)],
    (rho, lpp): (f64, f64),
) -> Vec<Vec<f64>> {
    let refg = &results[ri];
    let n0 = refg.derivatives.len();
    let n = n0 + added.len();
    let pos_ref = idx.iter().position(|&j| j == ri).expect("reference in idx");
    // SI covariance of group `j` between its derivatives p and q.
    let si_cov = |j: usize, p: usize, q: usize| {
        let g = &results[j];
        let (a, b) = (&g.derivatives[p].term, &g.derivatives[q].term);
        g.covariance[p][q] * a.prime_scale(rho, lpp, g.speed) * b.prime_scale(rho, lpp, g.speed)
    };
    let u0 = refg.speed;
    let scale = |i: usize| {
        if i < n0 {
            refg.derivatives[i].term.prime_scale(rho, lpp, u0)
        } else {
            added[i - n0].term.prime_scale(rho, lpp, u0)
        }
    };
    let mut cov = vec![vec![0.0; n]; n];
    for a in 0..n {
        for b in a..n {
            // b ≥ a: the pair is ref–ref, ref–added or added–added.
            let v = if b < n0 {
                refg.covariance[a][b]
            } else if a < n0 {
                let (k, at) = &maps[b - n0];
                pinv[(*k, pos_ref)] * si_cov(ri, a, at[pos_ref]) / (scale(a) * scale(b))
            } else {
                let ((k, ap), (l, bp)) = (&maps[a - n0], &maps[b - n0]);
                let s: f64 = idx
                    .iter()
                    .enumerate()
                    .map(|(i, &j)| pinv[(*k, i)] * pinv[(*l, i)] * si_cov(j, ap[i], bp[i]))
                    .sum();
                s / (scale(a) * scale(b))
            };
            cov[a][b] = v;
            cov[b][a] = v;
        }
    }
    cov
}
