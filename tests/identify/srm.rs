//! Each column of Tab. 5.5, checked against its closed form on harmonics computed
//! directly from the expansion (an independent evaluation and naive projection).

use pmm::identify::fourier::project_naive;
use pmm::identify::{solve_pure, solve_sway_yaw, srm_matrix, NH};
use rand::{Rng, SeedableRng};

/// Harmonics `[A0, A1, B1, A2, B2, A3, B3]` of f(θ) by a 64-point naive projection.
fn harmonics(f: impl Fn(f64) -> f64, omega: f64) -> [f64; NH] {
    let n = 64;
    let t: Vec<f64> = (0..n)
        .map(|i| i as f64 * 2.0 * std::f64::consts::PI / omega / n as f64)
        .collect();
    let y: Vec<f64> = t.iter().map(|&t| f(omega * t)).collect();
    let s = project_naive(&t, &y, omega, 0.0, 3);
    let v = s.to_vector();
    let mut h = [0.0; NH];
    h.copy_from_slice(&v);
    h
}

/// The pure-test expansion written out: x = a cos θ, ẋ = −aω sin θ.
fn pure_signal(d: &[f64; 7], a: f64, w: f64) -> impl Fn(f64) -> f64 + '_ {
    move |th: f64| {
        let x = a * th.cos();
        let xd = -a * w * th.sin();
        d[0] + d[1] * x
            + d[2] * xd
            + d[3] * x * x
            + d[4] * xd * x
            + d[5] * x * x * x
            + d[6] * xd * x * x
    }
}

/// Tab. 5.5, surge/sway/yaw column (amplitudes in the denominators, ERRATA).
fn tab_5_5_pure(h: &[f64; NH], a: f64, w: f64) -> [f64; 7] {
    let [a0, a1, b1, a2, b2, a3, b3] = *h;
    [
        a0 - a2,
        (a1 - 3.0 * a3) / a,
        -(b1 - b3) / (w * a),
        2.0 * a2 / (a * a),
        -2.0 * b2 / (a * a * w),
        4.0 * a3 / a.powi(3),
        -4.0 * b3 / (a.powi(3) * w),
    ]
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * scale.max(b.abs())
}

#[test]
fn pure_columns_surge_sway_yaw() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    // (test, amplitude, ω): the OSV's Tab. 6.1 motions at 2 m/s, then random ones.
    let mut cases: Vec<(&str, f64, f64)> = vec![
        ("surge", 0.2, 0.053763),
        ("sway", 0.7, 0.053763),
        ("yaw", 0.46f64.to_radians(), 0.053763),
    ];
    for _ in 0..30 {
        let a: f64 = rng.random_range(0.1..2.0) * if rng.random::<bool>() { 1.0 } else { -1.0 };
        cases.push(("random", a, rng.random_range(0.05..2.0)));
    }
    for (name, a, w) in cases {
        // Each term contributes O(1) to the force, as in a well-posed test.
        let (pa, pw) = ([0, 1, 1, 2, 2, 3, 3], [0, 0, 1, 0, 1, 0, 1]);
        let d: [f64; 7] = std::array::from_fn(|k| {
            rng.random_range(-1.0..1.0) / (a.abs().powi(pa[k]) * w.powi(pw[k]))
        });
        let h = harmonics(pure_signal(&d, a, w), w);
        let closed = tab_5_5_pure(&h, a, w);
        let solved = solve_pure(&[(a, w, h)]);
        for k in 0..7 {
            assert!(
                close(closed[k], d[k], 0.0),
                "{name} Tab. 5.5 unknown {k}: {} vs {}",
                closed[k],
                d[k]
            );
            assert!(
                (solved[k] - closed[k]).abs() <= 1e-8 * closed[k].abs().max(1.0),
                "{name} solve vs Tab. 5.5, unknown {k}: {} vs {}",
                solved[k],
                closed[k]
            );
        }
        // The forward matrix of Eq. 5.22 reproduces the harmonics.
        let m = srm_matrix(a, w);
        for i in 0..NH {
            let f: f64 = (0..7).map(|j| m[(i, j)] * d[j]).sum();
            assert!((f - h[i]).abs() <= 1e-8 * h.iter().fold(1.0f64, |m, x| m.max(x.abs())));
        }
    }
}

#[test]
fn multiple_runs_stack_to_the_same_derivatives() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let d: [f64; 7] = std::array::from_fn(|_| rng.random_range(-1e5..1e5));
    let w = 0.08;
    let runs: Vec<(f64, f64, [f64; NH])> = [0.3, 0.6, 0.9]
        .iter()
        .map(|&a| (a, w, harmonics(pure_signal(&d, a, w), w)))
        .collect();
    let sol = solve_pure(&runs);
    for k in 0..7 {
        assert!(
            (sol[k] - d[k]).abs() <= 1e-8 * d[k].abs().max(1.0),
            "{k}: {} vs {}",
            sol[k],
            d[k]
        );
    }
}

#[test]
fn sway_yaw_column() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    for _ in 0..30 {
        let (t0, trv, trrv, tvvr) = (
            rng.random_range(-1e4..1e4),
            rng.random_range(-1e6..1e6),
            rng.random_range(-1e8..1e8),
            rng.random_range(-1e7..1e7),
        );
        let w = rng.random_range(0.02..1.0);
        let runs: Vec<(f64, f64)> = vec![
            (rng.random_range(-1.5..-0.3), rng.random_range(0.002..0.02)),
            (rng.random_range(-0.3..-0.05), rng.random_range(0.002..0.02)),
        ];
        // The remainder T − T_k of Eq. 5.27 (with the ERRATA's ¼ on cos 3ωt).
        let rem: Vec<[f64; NH]> = runs
            .iter()
            .map(|&(v, r)| {
                harmonics(
                    |th| {
                        let (vv, rr) = (v * th.cos(), r * th.cos());
                        t0 + trv * rr * vv + trrv * rr * rr * vv + tvvr * vv * vv * rr
                    },
                    w,
                )
            })
            .collect();
        let ((v1, r1), (v2, r2)) = (runs[0], runs[1]);
        let (a3_1, a3_2) = (rem[0][5], rem[1][5]);
        // Tab. 5.5, sway + yaw column.
        let tab_t0 = rem[0][0] - rem[0][3];
        let tab_trv = 2.0 * rem[0][3] / (r1 * v1);
        let tab_tvvr = (4.0 * a3_1 * r2 * r2 * v2 - 4.0 * a3_2 * r1 * r1 * v1)
            / (v1 * v1 * r1 * r2 * r2 * v2 - v2 * v2 * r2 * r1 * r1 * v1);
        let tab_trrv = (4.0 * a3_1 * v2 * v2 * r2 - 4.0 * a3_2 * v1 * v1 * r1)
            / (r1 * r1 * v1 * v2 * v2 * r2 - r2 * r2 * v2 * v1 * v1 * r1);
        for (got, want) in [
            (tab_t0, t0),
            (tab_trv, trv),
            (tab_trrv, trrv),
            (tab_tvvr, tvvr),
        ] {
            assert!(
                (got - want).abs() <= 1e-6 * want.abs(),
                "Tab. 5.5: {got} vs {want}"
            );
        }
        let input: Vec<(f64, f64, [f64; NH])> = runs
            .iter()
            .zip(&rem)
            .map(|(&(v, r), h)| (v, r, *h))
            .collect();
        let sol = solve_sway_yaw(&input);
        let (s_trrv, s_tvvr) = sol.trrv_tvvr.unwrap();
        for (got, want) in [
            (sol.t0, tab_t0),
            (sol.trv, tab_trv),
            (s_trrv, tab_trrv),
            (s_tvvr, tab_tvvr),
        ] {
            assert!(
                (got - want).abs() <= 1e-8 * want.abs(),
                "solve: {got} vs Tab. 5.5 {want}"
            );
        }
        // A1 carries ¾ of the same combination as A3 (ERRATA: one run cannot separate them).
        for h in &rem {
            assert!((h[1] - 3.0 * h[5]).abs() <= 1e-8 * h[1].abs().max(1.0));
        }
    }
}

#[test]
fn sway_yaw_multiple_runs_use_a1_and_a3_of_all() {
    let (t0, trv, trrv, tvvr) = (3.0e3, -2.0e5, 4.0e7, -6.0e6);
    let w = 0.05;
    let runs = [(-0.7, 0.008), (-0.4, 0.008), (-0.55, 0.012)];
    let input: Vec<(f64, f64, [f64; NH])> = runs
        .iter()
        .map(|&(v, r)| {
            let h = harmonics(
                |th| {
                    let (vv, rr) = (v * th.cos(), r * th.cos());
                    t0 + trv * rr * vv + trrv * rr * rr * vv + tvvr * vv * vv * rr
                },
                w,
            );
            (v, r, h)
        })
        .collect();
    let sol = solve_sway_yaw(&input);
    let (a, b) = sol.trrv_tvvr.unwrap();
    for (got, want) in [(sol.t0, t0), (sol.trv, trv), (a, trrv), (b, tvvr)] {
        assert!((got - want).abs() <= 1e-8 * want.abs(), "{got} vs {want}");
    }
    // A perturbed A1 of one run moves the three-run solution (A1 rows are used) ...
    let mut p = input.clone();
    p[2].2[1] += 1.0;
    assert_ne!(solve_sway_yaw(&p).trrv_tvvr.unwrap().0, a);
    // ... but not the two-run one, which is Eq. 5.29 on A3 alone.
    let mut q = input[..2].to_vec();
    let base = solve_sway_yaw(&q).trrv_tvvr.unwrap();
    q[1].2[1] += 1.0;
    assert_eq!(solve_sway_yaw(&q).trrv_tvvr.unwrap(), base);
}
