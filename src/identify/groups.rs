//! Runs grouped by configuration and speed, each group solved: pure runs first, then
//! the combined runs with the pure model subtracted.

use crate::coefficients::Model;
use crate::core::motion::{Motion, TestKind};
use crate::core::terms::{Force, Term, Var};
use crate::identify::report::GroupResult;
use crate::identify::report::Identified;
use crate::identify::report::IdentifyError;
use crate::identify::report::Method;
use crate::identify::report::SrmRun;
use crate::identify::report::Thresholds;
use crate::identify::report::Warning;
use crate::identify::report::WarningKind;
use crate::identify::run_fit::RunFit;
use crate::identify::run_fit::NH;
use crate::identify::srm::{amplitude, pure_terms, solve_pure, solve_sway_yaw, test_vars};
use nalgebra::DMatrix;

/// The structure of one (config, speed) group: which runs feed which solve.
pub(super) struct Group<'a> {
    config: String,
    speed: f64,
    pure: Vec<(TestKind, Vec<&'a RunFit>)>,
    sway_yaw: Vec<&'a RunFit>,
    /// Harmonics of the v-only and r-only monomials along each sway-yaw run.
    tk_basis: Vec<Vec<(Term, [f64; NH])>>,
}

/// Flat harmonic inputs of a group: run-major, channel, harmonic.
pub(super) fn group_runs<'a>(g: &Group<'a>) -> Vec<&'a RunFit> {
    let mut v: Vec<&RunFit> = g.pure.iter().flat_map(|(_, r)| r.iter().copied()).collect();
    v.extend(g.sway_yaw.iter().copied());
    v
}

pub(super) struct Solved {
    values: Vec<(Term, f64, String, Method)>,
    t0_by_run: Vec<(String, [f64; 3])>,
    trv_by_run: Vec<(String, [f64; 3])>,
    t0_source: String,
}

/// Sets channel `f` of `id`'s entry in a by-run list.
pub(super) fn set_by_run(list: &mut Vec<(String, [f64; 3])>, id: &str, f: Force, value: f64) {
    match list.iter_mut().find(|(i, _)| i == id) {
        Some((_, v)) => v[f.index()] = value,
        None => {
            let mut v = [0.0; 3];
            v[f.index()] = value;
            list.push((id.to_string(), v));
        }
    }
}

pub(super) fn joined_ids(rs: &[&RunFit]) -> String {
    rs.iter()
        .map(|r| r.spec.id.as_str())
        .collect::<Vec<_>>()
        .join("+")
}

/// The harmonics of one run's channel.
type Harmonics<'h> = dyn Fn(&RunFit, Force) -> [f64; NH] + 'h;

/// Solves a group for harmonics `h[run][channel]` (runs in [`group_runs`] order): the
/// pure tests first (SRM or MRM), then the combined runs with that pure model
/// subtracted (Eq. 5.27–5.29), then each channel's T0.
pub(super) fn solve_group(g: &Group, h: &[[[f64; NH]; 3]]) -> Solved {
    let runs = group_runs(g);
    let harm = |rf: &RunFit, f: Force| {
        let i = runs
            .iter()
            .position(|r| std::ptr::eq(*r, rf))
            .expect("run in group");
        h[i][f.index()]
    };
    // T0 shown: the first sway-yaw run's (as Tab. 6.3), else the first pure run's.
    let mut s = Solved {
        values: Vec::new(),
        t0_by_run: Vec::new(),
        trv_by_run: Vec::new(),
        t0_source: g
            .pure
            .first()
            .map(|(_, rs)| rs[0].spec.id.clone())
            .unwrap_or_default(),
    };
    let pure_model = solve_pure_tests(g, &harm, &mut s);
    let mut t0 = s
        .t0_by_run
        .iter()
        .find(|(i, _)| *i == s.t0_source)
        .map(|(_, v)| *v)
        .unwrap_or_default();
    if let Some(first) = g.sway_yaw.first() {
        t0 = solve_combined_tests(g, &harm, &pure_model, &mut s);
        s.t0_source = first.spec.id.clone();
    }
    for force in Force::ALL {
        s.values.push((
            Term::constant(force),
            t0[force.index()],
            s.t0_source.clone(),
            Method::Srm,
        ));
    }
    s
}

/// The pure tests of a group, each kind by SRM (one run) or MRM (several); pushes their
/// derivatives and each run's own T0 = A0 − A2 (Tab. 5.5) into `s`, and returns the
/// pure-sway and pure-yaw model T_k that the combined runs subtract.
fn solve_pure_tests(g: &Group, harm: &Harmonics, s: &mut Solved) -> Model {
    let mut pure_model = Model::default();
    for (kind, rs) in &g.pure {
        let (x, xdot) = test_vars(*kind);
        let from = joined_ids(rs);
        let method = if rs.len() > 1 {
            Method::Mrm
        } else {
            Method::Srm
        };
        for force in Force::ALL {
            let input: Vec<(f64, f64, [f64; NH])> = rs
                .iter()
                .map(|r| {
                    (
                        amplitude(&r.spec.motion),
                        r.spec.motion.omega,
                        harm(r, force),
                    )
                })
                .collect();
            for (r, (_, _, hr)) in rs.iter().zip(&input) {
                set_by_run(&mut s.t0_by_run, &r.spec.id, force, hr[0] - hr[3]);
            }
            let sol = solve_pure(&input);
            for (term, value) in pure_terms(force, x, xdot).into_iter().zip(sol).skip(1) {
                if *kind != TestKind::Surge {
                    pure_model.add(term.clone(), value);
                }
                s.values.push((term, value, from.clone(), method));
            }
        }
    }
    pure_model
}

/// The combined sway-yaw runs of a group with the pure model subtracted (Eq. 5.27–5.29):
/// pushes T_rv (and T_rrv, T_vvr from three or more runs) and each run's own T0 and
/// T_rv into `s`; returns the T0 of all combined runs together.
fn solve_combined_tests(
    g: &Group,
    harm: &Harmonics,
    pure_model: &Model,
    s: &mut Solved,
) -> [f64; 3] {
    let mut t0 = [0.0; 3];
    let from_all = joined_ids(&g.sway_yaw);
    let method = if g.sway_yaw.len() > 2 {
        Method::Mrm
    } else {
        Method::Srm
    };
    for force in Force::ALL {
        let remainders: Vec<(f64, f64, [f64; NH])> = g
            .sway_yaw
            .iter()
            .zip(&g.tk_basis)
            .map(|(r, basis)| {
                let mut rem = harm(r, force);
                for (term, bh) in basis {
                    let d = pure_model.get(&term.with_force(force));
                    for k in 0..NH {
                        rem[k] -= d * bh[k];
                    }
                }
                (r.spec.motion.v_amp, r.spec.motion.r_amp, rem)
            })
            .collect();
        for (i, r) in g.sway_yaw.iter().enumerate() {
            let own = solve_sway_yaw(&remainders[i..=i]);
            set_by_run(&mut s.t0_by_run, &r.spec.id, force, own.t0);
            set_by_run(&mut s.trv_by_run, &r.spec.id, force, own.trv);
        }
        let sol = solve_sway_yaw(&remainders);
        t0[force.index()] = sol.t0;
        let trv_from = if g.sway_yaw.len() > 2 {
            from_all.clone()
        } else {
            g.sway_yaw[0].spec.id.clone()
        };
        s.values.push((
            Term::of(force, &[Var::R, Var::V]),
            sol.trv,
            trv_from,
            method,
        ));
        if let Some((trrv, tvvr)) = sol.trrv_tvvr {
            for (vars, value) in [
                ([Var::R, Var::R, Var::V], trrv),
                ([Var::V, Var::V, Var::R], tvvr),
            ] {
                s.values
                    .push((Term::of(force, &vars), value, from_all.clone(), method));
            }
        }
    }
    t0
}

/// Harmonics of a pure-test monomial (degree ≤ 3 in v, r and their rates) along a
/// combined motion. Such a monomial is a trigonometric polynomial of degree ≤ 3, which
/// the least-squares fit of order ≥ 3 on the record's samples reproduces exactly, so a
/// 64-point projection over one period gives the same harmonics as fitting the monomial
/// on the record's samples.
pub(super) fn monomial_harmonics(term: &Term, motion: &Motion) -> [f64; NH] {
    let n = 64;
    let mut h = [0.0; NH];
    for i in 0..n {
        let th = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        let t = motion.phase_time + th / motion.omega;
        let y = term.monomial(&motion.state(t));
        h[0] += y / n as f64;
        for k in 1..=3 {
            let (s, c) = (k as f64 * th).sin_cos();
            h[2 * k - 1] += 2.0 / n as f64 * y * c;
            h[2 * k] += 2.0 / n as f64 * y * s;
        }
    }
    h
}

pub(super) use crate::core::motion::same_speed;

/// The (configuration, speed) of each group: configurations in the order they appear,
/// speeds ascending within each, one speed by [`same_speed`].
fn group_keys(fits: &[RunFit]) -> Vec<(String, f64)> {
    let mut keys: Vec<(String, f64)> = Vec::new();
    for f in fits {
        let k = (f.spec.config.clone(), f.spec.motion.speed);
        if !keys.iter().any(|(c, s)| *c == k.0 && same_speed(*s, k.1)) {
            keys.push(k);
        }
    }
    let mut order: Vec<String> = Vec::new();
    for (c, _) in &keys {
        if !order.contains(c) {
            order.push(c.clone());
        }
    }
    keys.sort_by(|a, b| {
        let ia = order.iter().position(|c| *c == a.0);
        let ib = order.iter().position(|c| *c == b.0);
        ia.cmp(&ib).then(a.1.total_cmp(&b.1))
    });
    keys
}

/// Builds groups, checks that sway-yaw runs have their pure runs.
pub(super) fn build_groups<'a>(
    fits: &'a [RunFit],
    failed: &[String],
    errors: &mut Vec<IdentifyError>,
) -> Vec<Group<'a>> {
    let mut groups = Vec::new();
    for (config, speed) in group_keys(fits) {
        let members: Vec<&RunFit> = fits
            .iter()
            .filter(|f| f.spec.config == config && same_speed(f.spec.motion.speed, speed))
            .collect();
        let mut pure = Vec::new();
        for kind in [TestKind::Surge, TestKind::Sway, TestKind::Yaw] {
            let rs: Vec<&RunFit> = members
                .iter()
                .copied()
                .filter(|f| f.spec.motion.kind == kind)
                .collect();
            if !rs.is_empty() {
                pure.push((kind, rs));
            }
        }
        let mut sway_yaw: Vec<&RunFit> = members
            .iter()
            .copied()
            .filter(|f| f.spec.motion.kind == TestKind::SwayYaw)
            .collect();
        if let Some(first) = sway_yaw.first() {
            let has = |k: TestKind| pure.iter().any(|(kk, _)| *kk == k);
            let missing = match (has(TestKind::Sway), has(TestKind::Yaw)) {
                (true, true) => None,
                (false, true) => Some("sway"),
                (true, false) => Some("yaw"),
                (false, false) => Some("sway and yaw"),
            };
            if let Some(missing) = missing {
                let note = if failed.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (failed above: {})",
                        failed
                            .iter()
                            .map(|f| format!("`{f}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                errors.push(IdentifyError::MissingPureRuns {
                    run: first.spec.id.clone(),
                    config: config.clone(),
                    speed,
                    missing: missing.into(),
                    note,
                });
                // The pure tests are still identified; the combined ones cannot be.
                sway_yaw.clear();
            }
        }
        let mut tk_basis = Vec::new();
        for r in &sway_yaw {
            let mut basis = Vec::new();
            for (x, xdot) in [(Var::V, Var::Vdot), (Var::R, Var::Rdot)] {
                for term in pure_terms(Force::X, x, xdot).iter().skip(1) {
                    basis.push((term.clone(), monomial_harmonics(term, &r.spec.motion)));
                }
            }
            tk_basis.push(basis);
        }
        groups.push(Group {
            config,
            speed,
            pure,
            sway_yaw,
            tk_basis,
        });
    }
    groups
}

pub(super) fn row_order(term: &Term) -> (usize, usize) {
    let monos = crate::core::terms::table_6_2_monomials();
    let row = monos
        .iter()
        .position(|m| term.with_force(Force::X) == *m)
        .unwrap_or(usize::MAX);
    (row, term.force().index())
}

pub(super) fn identify_group(
    g: &Group,
    lpp: f64,
    rho: f64,
    thresholds: &Thresholds,
    warnings: &mut Vec<Warning>,
) -> Result<GroupResult, IdentifyError> {
    let runs = group_runs(g);
    check_conditioning(g, lpp, thresholds, warnings)?;
    let h: Vec<[[f64; NH]; 3]> = runs
        .iter()
        .map(|r| {
            [
                r.harmonics(Force::X),
                r.harmonics(Force::Y),
                r.harmonics(Force::N),
            ]
        })
        .collect();
    let base = solve_group(g, &h);
    let cov_si = propagated_covariance(&runs, &h, g, &base);
    let scales: Vec<f64> = base
        .values
        .iter()
        .map(|(term, ..)| term.prime_scale(rho, lpp, g.speed))
        .collect();
    // Tab. 6.2 row order; the covariance follows the same permutation.
    let mut order: Vec<usize> = (0..base.values.len()).collect();
    order.sort_by_key(|&i| row_order(&base.values[i].0));
    let mut derivatives: Vec<Identified> = order
        .iter()
        .map(|&i| {
            let (term, si, from, method) = &base.values[i];
            Identified {
                term: term.clone(),
                si: *si,
                nd: si / scales[i],
                se: cov_si[(i, i)].max(0.0).sqrt() / scales[i],
                from: from.clone(),
                method: *method,
                spread: None,
            }
        })
        .collect();
    let mut covariance: Vec<Vec<f64>> = order
        .iter()
        .map(|&i| {
            order
                .iter()
                .map(|&j| cov_si[(i, j)] / (scales[i] * scales[j]))
                .collect()
        })
        .collect();
    let white_se: Vec<f64> = derivatives.iter().map(|d| d.se).collect();
    let srm_by_run = single_run_spreads(g, lpp, rho, &mut derivatives);
    scale_to_spread(&mut covariance, &derivatives, &white_se);
    let to_nd = |v: [f64; 3]| {
        let mut o = [0.0; 3];
        for f in Force::ALL {
            o[f.index()] = v[f.index()] / Term::constant(f).prime_scale(rho, lpp, g.speed);
        }
        o
    };
    let trv_nd = |v: [f64; 3]| {
        let mut o = [0.0; 3];
        for f in Force::ALL {
            o[f.index()] =
                v[f.index()] / Term::of(f, &[Var::R, Var::V]).prime_scale(rho, lpp, g.speed);
        }
        o
    };
    Ok(GroupResult {
        config: g.config.clone(),
        speed: g.speed,
        derivatives,
        t0_source: base.t0_source,
        t0_by_run: base
            .t0_by_run
            .into_iter()
            .map(|(r, v)| (r, to_nd(v)))
            .collect(),
        runs: runs.iter().map(|r| r.spec.id.clone()).collect(),
        srm_by_run,
        covariance,
        trv_by_run: base
            .trv_by_run
            .into_iter()
            .map(|(r, v)| (r, trv_nd(v)))
            .collect(),
    })
}

/// Where repeated runs' scatter raised an se above its white-residual value, the
/// covariance's row and column scale with it, so the correlations stay those of the
/// white-residual propagation.
fn scale_to_spread(covariance: &mut [Vec<f64>], derivatives: &[Identified], white_se: &[f64]) {
    for (i, d) in derivatives.iter().enumerate() {
        if d.se > white_se[i] && white_se[i] > 0.0 {
            let f = d.se / white_se[i];
            for row in covariance.iter_mut() {
                row[i] *= f;
            }
            for x in covariance[i].iter_mut() {
                *x *= f;
            }
        }
    }
}

/// The sway-yaw system's condition number in the prime system: an error above
/// `condition_error`, a warning above `condition_warn`; one combined run is incomplete.
fn check_conditioning(
    g: &Group,
    lpp: f64,
    thresholds: &Thresholds,
    warnings: &mut Vec<Warning>,
) -> Result<(), IdentifyError> {
    // Sway-yaw conditioning, in the prime system.
    if g.sway_yaw.len() >= 2 {
        let n = g.sway_yaw.len();
        let mut a = DMatrix::zeros(n, 2);
        for (i, r) in g.sway_yaw.iter().enumerate() {
            let m = &r.spec.motion;
            let (v, rr) = (m.v_amp / m.speed, m.r_amp * lpp / m.speed);
            a[(i, 0)] = rr * rr * v;
            a[(i, 1)] = v * v * rr;
        }
        let sv = a.singular_values();
        let cond = if sv.min() > 0.0 {
            sv.max() / sv.min()
        } else {
            f64::INFINITY
        };
        let ratios: Vec<(String, f64)> = g
            .sway_yaw
            .iter()
            .map(|r| (r.spec.id.clone(), r.spec.motion.v_amp / r.spec.motion.r_amp))
            .collect();
        if cond.is_nan() || cond > thresholds.condition_error {
            return Err(IdentifyError::SingularSwayYaw {
                runs: ratios,
                condition: cond,
            });
        }
        if cond > thresholds.condition_warn {
            warnings.push(Warning {
                run: Some(ratios.iter().map(|(r, _)| r.as_str()).collect::<Vec<_>>().join("+")),
                kind: WarningKind::IllConditioned,
                message: format!("the sway-yaw system has condition number {cond:.1}: Trrv and Tvvr are sensitive to noise; use v̂/r̂ ratios further apart"),
            });
        }
    } else if g.sway_yaw.len() == 1 {
        warnings.push(Warning {
            run: Some(g.sway_yaw[0].spec.id.clone()),
            kind: WarningKind::Incomplete,
            message: "one sway-yaw run gives T0 and Trv only: Trrv and Tvvr need a second run with another ratio v̂/r̂ (Eq. 5.29)".into(),
        });
    }
    Ok(())
}

/// The joint covariance (SI) of every derivative of the (affine) solve, in `base`
/// order: J Σ Jᵀ with J its Jacobian with respect to every harmonic of every run and Σ
/// each fit's covariance σ²(BᵀB)⁻¹ (white residuals; runs and channels independent).
fn propagated_covariance(
    runs: &[&RunFit],
    h: &[[[f64; NH]; 3]],
    g: &Group,
    base: &Solved,
) -> DMatrix<f64> {
    let nd = base.values.len();
    let mut cov = DMatrix::zeros(nd, nd);
    for (ri, r) in runs.iter().enumerate() {
        for f in Force::ALL {
            let fit = &r.fits[f.index()];
            let step = fit.signal_rms.max(1.0);
            // The solve is affine in the harmonics: one finite difference is exact.
            let mut jac = DMatrix::zeros(nd, NH);
            for k in 0..NH {
                let mut hp = h.to_vec();
                hp[ri][f.index()][k] += step;
                let p = solve_group(g, &hp);
                for d in 0..nd {
                    jac[(d, k)] = (p.values[d].1 - base.values[d].1) / step;
                }
            }
            let c = fit.unscaled_covariance.view((0, 0), (NH, NH)) * fit.sigma2;
            cov += &jac * c * jac.transpose();
        }
    }
    // Exactly symmetric.
    (&cov + cov.transpose()) * 0.5
}

/// Multiple-run groups: every run's own single-run solution, and their spread (which
/// bounds the standard error from below where the runs are repeats).
fn single_run_spreads(
    g: &Group,
    lpp: f64,
    rho: f64,
    derivatives: &mut [Identified],
) -> Vec<SrmRun> {
    // Multiple-run groups: every run's own single-run solution, and their spread.
    let mut srm_by_run = Vec::new();
    for (kind, rs) in g.pure.iter().filter(|(_, rs)| rs.len() > 1) {
        let (x, xdot) = test_vars(*kind);
        let mut per_term: Vec<(Term, Vec<f64>)> = Vec::new();
        for r in rs {
            let mut values = Vec::new();
            for force in Force::ALL {
                let m = &r.spec.motion;
                let sol = solve_pure(&[(amplitude(m), m.omega, r.harmonics(force))]);
                for (term, si) in pure_terms(force, x, xdot).into_iter().zip(sol).skip(1) {
                    let nd = si / term.prime_scale(rho, lpp, g.speed);
                    match per_term.iter_mut().find(|(t, _)| *t == term) {
                        Some((_, v)) => v.push(nd),
                        None => per_term.push((term.clone(), vec![nd])),
                    }
                    values.push((term.name(), nd));
                }
            }
            srm_by_run.push(SrmRun {
                run: r.spec.id.clone(),
                amplitude: amplitude(&r.spec.motion),
                values,
            });
        }
        let amps: Vec<f64> = rs.iter().map(|r| amplitude(&r.spec.motion)).collect();
        let repeats = amps
            .iter()
            .all(|a| (a - amps[0]).abs() <= 1e-9 * amps[0].abs());
        for (term, vals) in per_term {
            let n = vals.len() as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let sd = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            if let Some(d) = derivatives.iter_mut().find(|d| d.term == term) {
                d.spread = Some(sd);
                if repeats {
                    // Repeated runs: their scatter is a direct measure of the error.
                    d.se = d.se.max(sd / n.sqrt());
                }
            }
        }
    }
    srm_by_run
}
