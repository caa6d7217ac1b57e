//! The thesis's tables as golden files: the noise-free fixtures give back every one of
//! the 66 derivatives of Tab. 6.2 (bare hull) and Tab. 6.3 (tunnel propeller); the
//! realistic fixtures stay within a bound derived from their noise level.

use crate::common::root;

use std::collections::HashMap;
use std::path::Path;

use pmm::coefficients::CoefficientFile;
use pmm::core::terms::{Force, Term};
use pmm::identify::fourier::{fit_fft, window};
use pmm::identify::synth::{read_plan, synthesize, SynthOptions};
use pmm::identify::{identify_campaign, IdentifyOptions, IdentifyReport};
use pmm::ingest::{read_campaign, read_record, Campaign};

/// Tab. 6.2 / 6.3 (× 1e5) by term.
fn thesis_table(column: &str) -> HashMap<Term, f64> {
    let text =
        std::fs::read_to_string(root().join("../shared/reference/osv-derivatives.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == column).unwrap();
    lines
        .map(|l| {
            let p: Vec<&str> = l.split(',').collect();
            (p[0].parse().unwrap(), p[col].parse().unwrap())
        })
        .collect()
}

fn identify(path: &Path) -> (Campaign, IdentifyReport) {
    let c = read_campaign(path).unwrap_or_else(|e| panic!("{e:?}"));
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap_or_else(|e| panic!("{e:?}"));
    (c, r)
}

fn check_noise_free(fixture: &str, config: &str, column: &str) {
    let (c, report) = identify(&root().join(format!("fixtures/{fixture}/campaign.json")));
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let table = thesis_table(column);
    let g = report.reference_group(config, c.reference_speed).unwrap();
    assert_eq!(g.derivatives.len(), 66);
    assert_eq!(
        g.t0_source,
        format!("{config}-sway-yaw-1-U2"),
        "T0 of the first sway-yaw run, as Tab. 6.3"
    );
    for force in Force::ALL {
        let largest = table
            .iter()
            .filter(|(t, _)| t.force() == force)
            .map(|(_, v)| v.abs())
            .fold(0.0, f64::max);
        for (term, &want) in table.iter().filter(|(t, _)| t.force() == force) {
            let got = g
                .derivatives
                .iter()
                .find(|d| d.term == *term)
                .unwrap_or_else(|| panic!("{term} missing"))
                .nd
                * 1e5;
            let err = (got - want).abs();
            assert!(
                err < 1e-6 * want.abs() || err < 1e-6 * largest,
                "{fixture} {term}: identified {got}, Tab. {want}"
            );
        }
    }
    // Every run's own T0 is kept; with one model behind all runs they agree.
    assert_eq!(g.t0_by_run.len(), 5);
    for (run, t0) in &g.t0_by_run {
        for f in Force::ALL {
            let want = table[&Term::constant(f)] * 1e-5;
            assert!((t0[f.index()] - want).abs() < 1e-9, "{run} {f:?}");
        }
    }
    // The coefficient file carries the same values under the thesis's names.
    let files = report.coefficient_files(&c);
    let file = &files[config];
    for (term, want) in &table {
        let d = &file.derivatives[term];
        assert!((d.nd * 1e5 - want).abs() <= 1e-6 * want.abs().max(1.0));
        assert!(d.si.is_some() && d.se.is_some() && d.from.is_some() && d.method.is_some());
    }
}

#[test]
fn bare_hull_reproduces_tab_6_2() {
    check_noise_free("osv-bare", "bare", "bare_hull");
}

#[test]
fn tunnel_propeller_reproduces_tab_6_3() {
    check_noise_free("osv-tunnel", "tunnel", "tunnel_propeller");
}

#[test]
fn fft_route_equals_least_squares_on_the_fixture() {
    let (c, report) = identify(&root().join("fixtures/osv-bare/campaign.json"));
    for (spec, fit) in c.runs.iter().zip(&report.runs) {
        let rec = read_record(spec).unwrap();
        let w = window(&rec.time, spec.motion.omega, spec.periods).unwrap();
        for f in Force::ALL {
            let fft = fit_fft(
                &rec.time[w.clone()],
                &rec.channel(f)[w.clone()],
                spec.motion.omega,
                spec.motion.phase_time,
                3,
            )
            .unwrap();
            let ls = &fit.fits[f.index()].series;
            let scale = ls.to_vector().iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (a, b) in fft.to_vector().iter().zip(ls.to_vector()) {
                assert!(
                    (a - b).abs() <= 1e-9 * scale,
                    "{} {f:?}: {a} vs {b}",
                    spec.id
                );
            }
        }
    }
}

/// The realistic fixtures carry white noise of 1 % and a 1.05 Hz ripple of 2 % of each
/// channel's RMS (scripts/make-fixtures.sh). The ripple is not periodic in the window,
/// so for the fit it is noise too: σ = rms·√(0.01² + 0.02²/2). Its coherent leakage into
/// a harmonic is at most 4a/(T_w (Ω − 3ω)) = 4·0.02/(116.9·(6.60 − 0.16)) ≈ 1.1e-4 rms,
/// a tenth of the noise's standard error √(2/M)·σ ≈ 1.0e-3 rms (M = 584), and the
/// start-up transient 0.2·e^(−233.7/30) ≈ 8e-5 rms is smaller still. So the errors are
/// noise-dominated and the test asserts |error| ≤ 5 standard errors for each of the 66
/// derivatives (P(|z| > 5) ≈ 6e-7 each), after checking that the σ each fit estimates
/// is the σ put in.
fn check_realistic(fixture: &str, config: &str, column: &str) {
    let (clean_c, _) = identify(&root().join(format!("fixtures/{fixture}/campaign.json")));
    let (c, report) = identify(&root().join(format!("fixtures/{fixture}/realistic/campaign.json")));
    let table = thesis_table(column);
    let g = report.reference_group(config, c.reference_speed).unwrap();
    let sigma_rel = (0.01f64.powi(2) + 0.02f64.powi(2) / 2.0).sqrt();
    for (spec, fit) in clean_c.runs.iter().zip(&report.runs) {
        assert_eq!(spec.id, fit.spec.id);
        let rec = read_record(spec).unwrap();
        let n = rec.time.len() - 1; // whole periods: drop the repeated end point
        for f in Force::ALL {
            let y = rec.channel(f);
            let rms = (y[..n].iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
            let est = fit.fits[f.index()].sigma2.sqrt() / (rms * sigma_rel);
            assert!(
                (0.85..1.15).contains(&est),
                "{} {f:?}: σ estimated {est} × the σ put in",
                spec.id
            );
        }
    }
    println!(
        "{fixture} realistic: derivative, thesis ×1e5, identified ×1e5, relative error, error/se"
    );
    let mut worst: f64 = 0.0;
    for (term, &want) in &table {
        let d = g.derivatives.iter().find(|d| d.term == *term).unwrap();
        let got = d.nd * 1e5;
        let z = (got - want) / (d.se * 1e5);
        worst = worst.max(z.abs());
        println!(
            "  {:<10} {:>12.3} {:>12.3} {:>10.2e} {:>6.2}",
            term.name(),
            want,
            got,
            (got - want) / want,
            z
        );
        assert!(
            z.abs() <= 5.0,
            "{fixture} {term}: error {} is {z:.2} standard errors",
            got - want
        );
    }
    println!("  largest |error|/se: {worst:.2}");
}

#[test]
fn realistic_bare_within_noise_bound() {
    check_realistic("osv-bare", "bare", "bare_hull");
}

#[test]
fn realistic_tunnel_within_noise_bound() {
    check_realistic("osv-tunnel", "tunnel", "tunnel_propeller");
}

#[test]
fn solver_frame_and_kn_records_identify_like_ship_frame_ones() {
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let plan = read_plan(&root().join("../shared/reference/osv-pmm-motions.csv")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut results = Vec::new();
    for (solver, kilo) in [(false, false), (true, true), (true, false)] {
        let opts = SynthOptions {
            solver_frame: solver,
            kilo,
            samples_per_period: Some(100),
            periods: 1,
            speed: Some(2.0),
            config: "t".into(),
            ..SynthOptions::default()
        };
        let out = dir.path().join(format!("{solver}-{kilo}"));
        let m = synthesize(&truth, &plan, &opts, &out).unwrap();
        let (c, r) = identify(&m);
        if solver {
            // The conversion matters: read as ship frame, the moments would be wrong.
            let text = std::fs::read_to_string(&m)
                .unwrap()
                .replace("\"solver\"", "\"ship\"");
            std::fs::write(&m, text).unwrap();
            let (c2, r2) = identify(&m);
            let a = r2.reference_group("t", c2.reference_speed).unwrap();
            let nv = a
                .derivatives
                .iter()
                .find(|d| d.term.name() == "Nrrr")
                .unwrap();
            assert!(
                (nv.nd * 1e5 - (-362.711)).abs() > 1.0,
                "ignoring the frame changes Nrrr"
            );
        }
        results.push(
            r.reference_group("t", c.reference_speed)
                .unwrap()
                .derivatives
                .clone(),
        );
    }
    for other in &results[1..] {
        for (a, b) in results[0].iter().zip(other) {
            assert_eq!(a.term, b.term);
            assert!(
                (a.nd - b.nd).abs() <= 1e-9 * a.nd.abs().max(1e-5),
                "{}: {} vs {}",
                a.term,
                a.nd,
                b.nd
            );
        }
    }
}

/// The combined runs carry the full pure-sway and pure-yaw forces; only after T_k is
/// subtracted along their motion (Eq. 5.27) do the coupled terms come out. A model with
/// large pure terms and known coupled terms shows it: without the subtraction Trrv
/// would absorb Tvvv and Trrr.
#[test]
fn sway_yaw_subtracts_the_pure_model() {
    let mut truth =
        CoefficientFile::read(&root().join("fixtures/osv-bare/truth.coefficients.json")).unwrap();
    truth.derivatives.retain(|t, _| {
        t.power(pmm::core::terms::Var::U) == 0 && t.power(pmm::core::terms::Var::Udot) == 0
    });
    for (t, d) in truth.derivatives.iter_mut() {
        let coupled =
            t.power(pmm::core::terms::Var::V) > 0 && t.power(pmm::core::terms::Var::R) > 0;
        d.nd = if coupled { d.nd * 0.5 } else { d.nd * 3.0 };
    }
    let plan: Vec<_> = read_plan(&root().join("../shared/reference/osv-pmm-motions.csv"))
        .unwrap()
        .into_iter()
        .filter(|p| p.kind != pmm::core::motion::TestKind::Surge)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let opts = SynthOptions {
        samples_per_period: Some(90),
        periods: 1,
        speed: Some(2.0),
        ..SynthOptions::default()
    };
    let m = synthesize(&truth, &plan, &opts, dir.path()).unwrap();
    let (c, r) = identify(&m);
    let g = r.reference_group("default", c.reference_speed).unwrap();
    for (name, d) in &truth.derivatives {
        let got = g.derivatives.iter().find(|x| x.term == *name).unwrap().nd;
        assert!(
            (got - d.nd).abs() <= 1e-9 * d.nd.abs().max(1e-6),
            "{name}: {got} vs {}",
            d.nd
        );
    }
    // Naively fitting the raw combined record instead leaves Trrv far off.
    let raw = &r
        .runs
        .iter()
        .find(|f| f.spec.id.contains("sway-yaw-1"))
        .unwrap();
    let raw2 = &r
        .runs
        .iter()
        .find(|f| f.spec.id.contains("sway-yaw-2"))
        .unwrap();
    let sol = pmm::identify::solve_sway_yaw(&[
        (
            raw.spec.motion.v_amp,
            raw.spec.motion.r_amp,
            raw.harmonics(Force::Y),
        ),
        (
            raw2.spec.motion.v_amp,
            raw2.spec.motion.r_amp,
            raw2.harmonics(Force::Y),
        ),
    ]);
    let yrrv = truth.derivatives["Yrrv"].nd
        * "Yrrv"
            .parse::<Term>()
            .unwrap()
            .prime_scale(1025.0, 74.4, 2.0);
    assert!((sol.trrv_tvvr.unwrap().0 - yrrv).abs() > 0.1 * yrrv.abs());
}

#[test]
fn reconstruction_is_exact_on_noise_free_records_and_sized_by_noise_otherwise() {
    let (_, clean) = identify(&root().join("fixtures/osv-tunnel/campaign.json"));
    assert_eq!(clean.reconstruction.len(), 5);
    for r in &clean.reconstruction {
        assert!(r.nrms.iter().all(|&x| x < 1e-9), "{r:?}");
    }
    let (_, noisy) = identify(&root().join("fixtures/osv-tunnel/realistic/campaign.json"));
    for (r, fit) in noisy.reconstruction.iter().zip(&noisy.runs) {
        for f in Force::ALL {
            // The model cannot follow the noise: its RMS difference is at least the fit
            // residual's, and not much more where the identification is sound.
            let y = &fit.window_values[f.index()];
            let range = y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - y.iter().cloned().fold(f64::INFINITY, f64::min);
            let resid = fit.fits[f.index()].residual_rms / range;
            assert!(
                r.nrms[f.index()] >= 0.999 * resid && r.nrms[f.index()] < 1.2 * resid,
                "{} {f:?}: {} vs residual {resid}",
                r.run,
                r.nrms[f.index()]
            );
        }
    }
}

/// The mirrored-pair cubics of every pure run of a report, each with its run.
fn polynomials<'a>(
    c: &pmm::ingest::Campaign,
    r: &'a pmm::identify::IdentifyReport,
) -> Vec<(
    &'a pmm::identify::RunFit,
    pmm::identify::polynomial::PolynomialFit,
)> {
    r.runs
        .iter()
        .filter_map(|fit| {
            pmm::identify::polynomial::polynomial_route(fit, c.ship.lpp, c.ship.rho)
                .map(|ps| ps.into_iter().map(move |p| (fit, p)))
        })
        .flatten()
        .collect()
}

/// The name of a pure run's motion variable in a derivative name: u, v or r.
fn variable(fit: &pmm::identify::RunFit) -> &'static str {
    match fit.spec.motion.kind {
        pmm::core::motion::TestKind::Surge => "u",
        pmm::core::motion::TestKind::Sway => "v",
        _ => "r",
    }
}

/// The polynomial route (Sec. 6.4.1) gives the Fourier route's velocity derivatives:
/// a, b, c, d of the mirrored-pair cubic are T'_0, T'_x, T'_xx, T'_xxx.
#[test]
fn polynomial_route_equals_the_fourier_route_on_noise_free_records() {
    for (fixture, config) in [("osv-bare", "bare"), ("osv-tunnel", "tunnel")] {
        let (c, r) = identify(&root().join(format!("fixtures/{fixture}/campaign.json")));
        let g = r.reference_group(config, c.reference_speed).unwrap();
        let nd = |name: String| {
            g.derivatives
                .iter()
                .find(|d| d.term.name() == name)
                .unwrap()
                .nd
        };
        let mut checked = 0;
        for (fit, p) in polynomials(&c, &r) {
            let (f, x) = (p.force.letter(), variable(fit));
            let want = [
                nd(format!("{f}0")),
                nd(format!("{f}{x}")),
                nd(format!("{f}{x}{x}")),
                nd(format!("{f}{x}{x}{x}")),
            ];
            // Each pure run's a is its own T0; one model made every run here, so all agree.
            let largest = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (got, want)) in p.coef.iter().zip(want).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-6 * want.abs().max(1e-3 * largest),
                    "{} {f} coefficient {k}: {got} vs {want}",
                    fit.spec.id
                );
            }
            assert_eq!(p.points.len(), p.acceleration.len());
            assert!(p.points.len() >= 60);
            checked += 1;
        }
        assert_eq!(checked, 9);
    }
}

/// On the realistic records the polynomial route stays within 5 standard errors of the
/// truth, the standard errors being those of its own least-squares cubic (residual
/// variance of the pair means × (XᵀX)⁻¹): noise and ripple enter the pair means as
/// near-white scatter, which the residual measures.
#[test]
fn polynomial_route_on_noisy_records_within_its_standard_errors() {
    for (fixture, column) in [
        ("osv-bare", "bare_hull"),
        ("osv-tunnel", "tunnel_propeller"),
    ] {
        let table = thesis_table(column);
        let (c, r) = identify(&root().join(format!("fixtures/{fixture}/realistic/campaign.json")));
        let mut worst: f64 = 0.0;
        for (fit, p) in polynomials(&c, &r) {
            let (f, x) = (p.force.letter(), variable(fit));
            let names = [
                format!("{f}0"),
                format!("{f}{x}"),
                format!("{f}{x}{x}"),
                format!("{f}{x}{x}{x}"),
            ];
            let mut xtx = nalgebra::Matrix4::<f64>::zeros();
            let mut rss = 0.0;
            for &(xv, yv) in &p.points {
                let row = nalgebra::Vector4::new(1.0, xv, xv * xv, xv * xv * xv);
                xtx += row * row.transpose();
                let fit_v =
                    p.coef[0] + p.coef[1] * xv + p.coef[2] * xv * xv + p.coef[3] * xv * xv * xv;
                rss += (yv - fit_v).powi(2);
            }
            let cov = xtx.try_inverse().unwrap() * (rss / (p.points.len() - 4) as f64);
            for (k, name) in names.iter().enumerate() {
                let want = table[&name.parse::<Term>().unwrap()] * 1e-5;
                let z = (p.coef[k] - want) / cov[(k, k)].sqrt();
                worst = worst.max(z.abs());
                assert!(
                    z.abs() <= 5.0,
                    "{fixture} {} {name}: {} vs {want} ({z:.2} σ)",
                    fit.spec.id,
                    p.coef[k]
                );
            }
        }
        println!("{fixture}: largest |error|/σ of the polynomial route {worst:.2}");
    }
}

/// Tab. 6.4 (`../shared/reference/osv-polynomials.csv`, × 1e5) as an oracle for the
/// polynomial route: the mirrored-pair cubic of each pure run of the bare-hull fixture
/// against the thesis's own polynomial fits, which it made from its CFD records, not
/// from Tab. 6.2. The thesis's two routes themselves differ by up to 3 % (N′vvv: −924.5
/// in Tab. 6.2, −952.5 in Tab. 6.4), so the bound is 4 % of the coefficient plus
/// 1e-5 (1 in the table's units) for the near-zero ones. The constant is left out:
/// Tab. 6.4's are each run's own mean force, Tab. 6.2 (and so the fixture) gives one
/// T0 for all runs (X′0 −137.2 against −103.5, −117.9, −100.1 per run).
#[test]
fn polynomial_route_reproduces_table_6_4() {
    let text =
        std::fs::read_to_string(root().join("../shared/reference/osv-polynomials.csv")).unwrap();
    let mut table: HashMap<String, [f64; 3]> = HashMap::new();
    for l in text.lines().skip(1) {
        let p: Vec<&str> = l.split(',').collect();
        let v = |k: usize| p[k].parse::<f64>().unwrap();
        // Columns: curve, cubic, quadratic, linear, constant.
        table.insert(p[0].to_string(), [v(3), v(2), v(1)]);
    }
    let (c, r) = identify(&root().join("fixtures/osv-bare/campaign.json"));
    let mut checked = 0;
    let mut worst = 0.0f64;
    for fit in &r.runs {
        let Some(polys) = pmm::identify::polynomial::polynomial_route(fit, c.ship.lpp, c.ship.rho)
        else {
            continue;
        };
        let x = match fit.spec.motion.kind {
            pmm::core::motion::TestKind::Surge => "du",
            pmm::core::motion::TestKind::Sway => "v",
            _ => "r",
        };
        for p in polys {
            let curve = format!("{}({x})", p.force.letter());
            let want = table[&curve];
            for (k, name) in ["linear", "quadratic", "cubic"].iter().enumerate() {
                let got = p.coef[k + 1] * 1e5;
                let err = (got - want[k]).abs();
                let bound = 0.04 * want[k].abs() + 1.0;
                worst = worst.max(err / bound);
                assert!(
                    err <= bound,
                    "{curve} {name}: pmm {got:.3}, Tab. 6.4 {:.3}",
                    want[k]
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 27, "nine curves, three coefficients each");
    println!("Tab. 6.4: largest error / bound {worst:.3}");
}
