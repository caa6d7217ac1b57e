//! Real-campaign identification: several speeds (surge-coupled derivatives), several
//! amplitudes (multiple-run method), and the coverage of the standard errors.

use crate::common::root;

use pmm::coefficients::CoefficientFile;
use pmm::core::terms::{Force, Term, Var};
use pmm::identify::synth::{read_plan, synthesize, SynthOptions};
use pmm::identify::{identify_campaign, IdentifyOptions, IdentifyReport};
use pmm::ingest::{read_campaign, Campaign};

fn identify(path: &std::path::Path) -> (Campaign, IdentifyReport) {
    let c = read_campaign(path).unwrap_or_else(|e| panic!("{e:?}"));
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap_or_else(|e| panic!("{e:?}"));
    (c, r)
}

fn truth() -> CoefficientFile {
    CoefficientFile::read(&root().join("fixtures/osv-speeds/truth.coefficients.json")).unwrap()
}

/// Direction 1: from the per-speed identifications to the coupled derivatives of the
/// fixed-U0 set: every one of the 66 + 90 terms of the truth comes back.
#[test]
fn surge_coupled_derivatives_from_three_speeds() {
    let (c, r) = identify(&root().join("fixtures/osv-speeds/campaign.json"));
    let g = r.reference_group("bare", c.reference_speed).unwrap();
    let truth = truth();
    assert_eq!(truth.derivatives.len(), 156);
    assert_eq!(g.derivatives.len(), 156);
    for force in Force::ALL {
        let largest = truth
            .derivatives
            .iter()
            .filter(|(t, _)| t.force() == force)
            .map(|(_, d)| d.nd.abs())
            .fold(0.0, f64::max);
        for (name, want) in truth.derivatives.iter().filter(|(t, _)| t.force() == force) {
            let t: Term = name.clone();
            let got = g
                .derivatives
                .iter()
                .find(|d| d.term == t)
                .unwrap_or_else(|| panic!("{name} missing"));
            let err = (got.nd - want.nd).abs();
            assert!(
                err < 1e-6 * want.nd.abs() || err < 1e-6 * largest,
                "{name}: {} vs {}",
                got.nd,
                want.nd
            );
            if t.power(Var::U) > 0 && !(t.power(Var::V) == 0 && t.power(Var::R) == 0) {
                assert_eq!(got.method.name(), "speeds", "{name}");
            }
        }
    }
    // Names as App. E writes them.
    for n in [
        "Yvu", "Yvuu", "Nrrru", "Yvdotvu", "Nrdotru", "Xrvu", "Yrrvu", "Nvvruu",
    ] {
        assert!(g.derivatives.iter().any(|d| d.term.name() == n), "{n}");
    }
}

/// Direction 2: from the coupled set to the per-speed nondimensional derivatives. At
/// speed U the identification sees T'_m(U) = (T_m + T_mu Δu + T_muu Δu²)/(½ρU^p L^q),
/// Δu = U − U0; the fixture's couplings make that change with speed by known amounts.
#[test]
fn per_speed_nondimensional_derivatives_change_as_the_couplings_say() {
    let (c, r) = identify(&root().join("fixtures/osv-speeds/campaign.json"));
    let truth = truth();
    let model = truth.model(); // SI at U0
    let (rho, l, u0) = (c.ship.rho, c.ship.lpp, c.reference_speed);
    let mut checked = 0;
    for g in r.groups.iter().filter(|g| g.speed != u0) {
        let du = g.speed - u0;
        for d in g.derivatives.iter().filter(|d| {
            d.term.power(Var::U) == 0 && d.term.power(Var::Udot) == 0 && !d.term.is_constant()
        }) {
            let with_u = |k: usize| {
                let mut f = d.term.factors().to_vec();
                f.extend(std::iter::repeat_n(
                    pmm::core::terms::Factor::plain(Var::U),
                    k,
                ));
                Term::new(d.term.force(), f)
            };
            let si =
                model.get(&d.term) + model.get(&with_u(1)) * du + model.get(&with_u(2)) * du * du;
            let want = si / d.term.prime_scale(rho, l, g.speed);
            assert!(
                (d.nd - want).abs() <= 1e-7 * want.abs().max(1e-6),
                "U = {} {}: {} vs {want}",
                g.speed,
                d.term,
                d.nd
            );
            // And it really changes with speed (not the trivial prime-system coupling).
            let at_u0 = model.get(&d.term) / d.term.prime_scale(rho, l, u0);
            if at_u0.abs() > 1e-4 {
                assert!((want - at_u0).abs() > 1e-4 * at_u0.abs(), "{}", d.term);
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * 45);
}

#[test]
fn prime_system_coupling_of_a_speed_independent_derivative() {
    // T'_m the same at every speed ⇒ in the fixed-U0 convention T'_mu = p T'_m, with p
    // the power of U in the divisor: Y'_vu = Y'_v (Y_vu = Y_v/U0), N'_rrvu = −N'_rrv.
    let (rho, l, u0) = (1025.0, 74.4, 2.0);
    for (name, p) in [("Yv", 1.0), ("Nrrv", -1.0), ("Yvdot", 0.0), ("Xvvr", -1.0)] {
        let t: Term = name.parse().unwrap();
        let nd = 1e-3;
        let si = |u: f64| nd * t.prime_scale(rho, l, u);
        let h = 1e-4;
        let slope = (si(u0 + h) - si(u0 - h)) / (2.0 * h);
        let mut f = t.factors().to_vec();
        f.push(pmm::core::terms::Factor::plain(Var::U));
        let tu = Term::new(t.force(), f);
        let nd_u = slope / tu.prime_scale(rho, l, u0);
        assert!((nd_u - p * nd).abs() < 1e-9, "{name}: {nd_u} vs {}", p * nd);
    }
}

#[test]
fn multiple_run_method_reports_each_run_and_the_spread() {
    let (c, r) = identify(&root().join("fixtures/osv-speeds/campaign.json"));
    let g = r.reference_group("bare", c.reference_speed).unwrap();
    let yv = g
        .derivatives
        .iter()
        .find(|d| d.term.name() == "Yvvv")
        .unwrap();
    assert_eq!(yv.method.name(), "mrm");
    assert_eq!(yv.from, "bare-sway-v035-U2+bare-sway-U2+bare-sway-v105-U2");
    assert!(yv.spread.unwrap() < 1e-12, "noise-free runs agree");
    assert_eq!(g.srm_by_run.len(), 3);
    for s in &g.srm_by_run {
        let (_, v) = s.values.iter().find(|(n, _)| n == "Yvvv").unwrap();
        assert!((v - (-4401.338e-5)).abs() < 1e-9, "{}: {v}", s.run);
    }
}

/// With several amplitudes and noise, the MRM value has a smaller error than the
/// single runs on average, and the spread of the SRM values is reported.
#[test]
fn multiple_run_method_on_noisy_runs() {
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-bare/truth.coefficients.json")).unwrap();
    let plan: Vec<_> = read_plan(&root().join("fixtures/osv-speeds/plan.csv"))
        .unwrap()
        .into_iter()
        .filter(|p| p.kind == pmm::core::motion::TestKind::Sway && p.speed == 2.0)
        .collect();
    assert_eq!(plan.len(), 3);
    let dir = tempfile::tempdir().unwrap();
    let opts = SynthOptions {
        noise: 0.01,
        seed: 3,
        step: 0.5,
        periods: 2,
        speed: Some(2.0),
        ..SynthOptions::default()
    };
    let m = synthesize(&truth, &plan, &opts, dir.path()).unwrap();
    let (c, r) = identify(&m);
    let g = r.reference_group("default", c.reference_speed).unwrap();
    for d in g.derivatives.iter().filter(|d| !d.term.is_constant()) {
        assert!(d.spread.unwrap() > 0.0);
        let want = truth.derivatives[&d.term].nd;
        assert!(
            (d.nd - want).abs() < 5.0 * d.se,
            "{}: {} ± {} vs {want}",
            d.term,
            d.nd,
            d.se
        );
    }
}

/// Coverage of the standard errors: over 60 seeds of white noise the truth lies within
/// ±2σ for about 95 % of the derivatives. 60 seeds × 66 derivatives; the derivatives
/// of one seed are correlated, so the band is wider than binomial: 92–98 %.
#[test]
fn uncertainty_coverage_over_many_seeds() {
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let plan = read_plan(&root().join("../shared/reference/osv-pmm-motions.csv")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (mut inside, mut total) = (0usize, 0usize);
    // The joint covariance: the Mahalanobis distance of each seed's error, and the
    // errors of the most strongly correlated pair the propagation predicts.
    let (mut chi2, mut dof) = (Vec::new(), 0usize);
    let mut pair: Option<(usize, usize, f64)> = None;
    let mut pair_errors: Vec<(f64, f64)> = Vec::new();
    for seed in 0..60u64 {
        let opts = SynthOptions {
            noise: 0.02,
            seed,
            samples_per_period: Some(200),
            periods: 1,
            speed: Some(2.0),
            ..SynthOptions::default()
        };
        let out = dir.path().join(seed.to_string());
        let m = synthesize(&truth, &plan, &opts, &out).unwrap();
        let (c, r) = identify(&m);
        let g = r.reference_group("default", c.reference_speed).unwrap();
        let mut err = Vec::new();
        for d in &g.derivatives {
            let want = truth.derivatives[&d.term].nd;
            total += 1;
            if (d.nd - want).abs() <= 2.0 * d.se {
                inside += 1;
            }
            err.push(d.nd - want);
        }
        let (q, rank) = mahalanobis(&g.covariance, &err);
        chi2.push(q);
        dof = rank;
        let (i, j, _) = *pair.get_or_insert_with(|| strongest_correlation(&g.covariance));
        pair_errors.push((err[i], err[j]));
        std::fs::remove_dir_all(&out).unwrap();
    }
    let frac = inside as f64 / total as f64;
    println!("coverage ±2σ: {inside}/{total} = {frac:.4}");
    assert!((0.92..=0.98).contains(&frac), "coverage {frac}");
    // E[χ²] = rank; over 60 seeds the mean has a relative sd of √(2/rank/60) ≈ 2 %;
    // the σ² of each fit is estimated, which widens it a little: within 15 %.
    let mean = chi2.iter().sum::<f64>() / chi2.len() as f64;
    println!("Mahalanobis: mean {mean:.2} for rank {dof}");
    assert!((mean / dof as f64 - 1.0).abs() < 0.15, "{mean} vs {dof}");
    // The strongest predicted correlation is seen in the errors: the sample
    // correlation of 60 pairs has an sd of about (1 − ρ²)/√60.
    let (_, _, rho) = pair.unwrap();
    let n = pair_errors.len() as f64;
    let (ma, mb) = (
        pair_errors.iter().map(|p| p.0).sum::<f64>() / n,
        pair_errors.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sab: f64 = pair_errors.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let saa: f64 = pair_errors.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let sbb: f64 = pair_errors.iter().map(|p| (p.1 - mb).powi(2)).sum();
    let seen = sab / (saa * sbb).sqrt();
    println!("strongest correlation: predicted {rho:.4}, seen {seen:.4}");
    // docs/identification.md's figures, as it shows them (the seeds are fixed).
    assert_eq!(
        [
            format!("{inside} of {total}"),
            format!("{:.1}", 100.0 * frac),
            format!("{mean:.1}"),
            format!("{rho:.3}"),
            format!("{seen:.3}"),
        ],
        ["3802 of 3960", "96.0", "64.4", "-0.949", "-0.958"]
    );
    assert!((seen - rho).abs() < 5.0 * (1.0 - rho * rho) / n.sqrt() + 0.02);
}

/// eᵀ Σ⁺ e over the eigenvectors of Σ above 1e-12 of its largest eigenvalue (in the
/// correlation scaling), and that rank.
fn mahalanobis(cov: &[Vec<f64>], e: &[f64]) -> (f64, usize) {
    let n = e.len();
    let sd: Vec<f64> = (0..n).map(|i| cov[i][i].sqrt()).collect();
    let c = nalgebra::DMatrix::from_fn(n, n, |i, j| cov[i][j] / (sd[i] * sd[j]));
    let z = nalgebra::DVector::from_fn(n, |i, _| e[i] / sd[i]);
    let eig = c.symmetric_eigen();
    let top = eig.eigenvalues.max();
    let mut q = 0.0;
    let mut rank = 0;
    for k in 0..n {
        let l = eig.eigenvalues[k];
        if l > 1e-12 * top {
            q += eig.eigenvectors.column(k).dot(&z).powi(2) / l;
            rank += 1;
        }
    }
    (q, rank)
}

/// The pair of derivatives with the largest |correlation| and that correlation.
fn strongest_correlation(cov: &[Vec<f64>]) -> (usize, usize, f64) {
    let n = cov.len();
    let mut best = (0, 0, 0.0f64);
    for i in 0..n {
        for j in 0..i {
            let r = cov[i][j] / (cov[i][i] * cov[j][j]).sqrt();
            if r.abs() > best.2.abs() {
                best = (i, j, r);
            }
        }
    }
    best
}
