//! Fourier routes: least squares = FFT = naive projection, on random series.

use pmm::identify::fourier::{fit_fft, fit_least_squares, project_naive, window, FourierSeries};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

fn random_series(rng: &mut impl Rng, order: usize, omega: f64, phase: f64) -> FourierSeries {
    FourierSeries {
        omega,
        phase_time: phase,
        a0: rng.random_range(-5.0..5.0),
        a: (0..order).map(|_| rng.random_range(-3.0..3.0)).collect(),
        b: (0..order).map(|_| rng.random_range(-3.0..3.0)).collect(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn three_routes_agree(seed in any::<u64>(), order in 3usize..=8, n_per in 24usize..200, periods in 1usize..4, extra in 0usize..3, noise in 0.0f64..0.5) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let omega = rng.random_range(0.01..3.0);
        let phase = rng.random_range(-50.0..50.0);
        // The record holds more than the window; only the last `periods` are fitted.
        let truth = random_series(&mut rng, order + 2, omega, phase);
        let dt = 2.0 * std::f64::consts::PI / omega / n_per as f64;
        let t0 = rng.random_range(-10.0..10.0);
        let total = (periods + extra) * n_per;
        let t: Vec<f64> = (0..=total).map(|i| t0 + i as f64 * dt).collect();
        let y: Vec<f64> = t.iter().map(|&t| truth.eval(t) + noise * rng.random_range(-1.0..1.0)).collect();
        let w = window(&t, omega, periods).unwrap();
        prop_assert_eq!(w.len(), periods * n_per);
        let (tw, yw) = (&t[w.clone()], &y[w]);
        let ls = fit_least_squares(tw, yw, omega, phase, order).unwrap().series;
        let fft = fit_fft(tw, yw, omega, phase, order).unwrap();
        let naive = project_naive(tw, yw, omega, phase, order);
        let scale = 1.0 + truth.to_vector().iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for ((a, b), c) in ls.to_vector().iter().zip(fft.to_vector()).zip(naive.to_vector()) {
            prop_assert!((a - b).abs() < 1e-9 * scale, "LS {} vs FFT {}", a, b);
            prop_assert!((b - c).abs() < 1e-9 * scale, "FFT {} vs naive {}", b, c);
        }
    }

    #[test]
    fn ls_recovers_truth_without_noise_on_any_sampling(seed in any::<u64>(), order in 3usize..=8) {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let omega = rng.random_range(0.01..3.0);
        let phase = rng.random_range(-50.0..50.0);
        let truth = random_series(&mut rng, order, omega, phase);
        let period = 2.0 * std::f64::consts::PI / omega;
        // Adaptive CFD-like steps: random between 0.2 % and 2 % of a period.
        let mut t = vec![0.0];
        while *t.last().unwrap() < 2.5 * period {
            let dt = period * rng.random_range(0.002..0.02);
            t.push(t.last().unwrap() + dt);
        }
        let y: Vec<f64> = t.iter().map(|&t| truth.eval(t)).collect();
        let w = window(&t, omega, 2).unwrap();
        let fit = fit_least_squares(&t[w.clone()], &y[w], omega, phase, order).unwrap();
        for (a, b) in fit.series.to_vector().iter().zip(truth.to_vector()) {
            prop_assert!((a - b).abs() < 1e-9, "{} vs {}", a, b);
        }
        prop_assert!(fit.residual_rms < 1e-9);
    }
}

#[test]
fn ls_covariance_matches_white_noise_theory() {
    // For M uniform samples over whole periods, Var(A0) = σ²/M and Var(Ak) = Var(Bk) = 2σ²/M.
    let omega = 0.5;
    let n = 400;
    let dt = 2.0 * std::f64::consts::PI / omega / n as f64;
    let t: Vec<f64> = (1..=n).map(|i| i as f64 * dt).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let y: Vec<f64> = t.iter().map(|_| rng.random_range(-1.0..1.0)).collect();
    let fit = fit_least_squares(&t, &y, omega, 0.0, 3).unwrap();
    let c = &fit.unscaled_covariance;
    assert!((c[(0, 0)] * n as f64 - 1.0).abs() < 1e-9);
    for k in 1..7 {
        assert!((c[(k, k)] * n as f64 - 2.0).abs() < 1e-9);
    }
    // σ² of a uniform(−1, 1) is 1/3.
    assert!((fit.sigma2 - 1.0 / 3.0).abs() < 0.05);
}

#[test]
fn fft_route_refuses_non_integer_sampling() {
    let omega = 1.0;
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let y = vec![0.0; 100];
    assert!(fit_fft(&t, &y, omega, 0.0, 3).is_err());
}
