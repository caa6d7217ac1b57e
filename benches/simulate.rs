//! A 600 s 35° turning circle for the Mariner (45 terms), the OSV model (66 hull terms
//! and 5 azimuth-thruster terms), and the KVLCC2 twice: its Abkowitz model (38 terms) and
//! its MMG model (hull, propeller, rudder), the same hull and the same turn. Two
//! groups: the default adaptive integrator (Dormand–Prince 5(4), rtol = atol = 1e-6,
//! sampled at 0.1 s) and RK4 at h = 0.05 s (12,000 steps, 48,000 evaluations). Before
//! the timings, each model's right-hand-side evaluations per turn are printed.
//!
//! `cargo bench --bench simulate`

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use pmm::coefficients::CoefficientFile;
use pmm::simulate::{simulate, Integrator, Maneuver, Rudder, RunOptions, ShipModel};

fn load(files: &[&str]) -> ShipModel {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let f: Vec<CoefficientFile> = files
        .iter()
        .map(|p| CoefficientFile::read(&root.join(p)).unwrap())
        .collect();
    ShipModel::from_files(&f).unwrap()
}

fn bench(c: &mut Criterion) {
    let rudder = Rudder {
        max_angle: 35f64.to_radians(),
        max_rate: 5f64.to_radians(),
        lag: 1.0,
    };
    let rk4 = RunOptions {
        step: 0.05,
        duration: 600.0,
        integrator: Integrator::Rk4,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: true,
        rudder,
        tunnel_commands: Vec::new(),
        initial: None,
    };
    let adaptive = RunOptions {
        step: 0.1,
        integrator: Integrator::Adaptive,
        ..rk4.clone()
    };
    let maneuver = Maneuver::Turning(pmm::simulate::Turning {
        angle: -35f64.to_radians(),
    });
    let models = [
        (
            "mariner",
            vec!["fixtures/mariner/mariner.coefficients.json"],
        ),
        (
            "osv-66-terms",
            vec![
                "fixtures/osv-sim/hull.coefficients.json",
                "fixtures/osv-sim/azimuth.coefficients.json",
            ],
        ),
        (
            "kvlcc2-abkowitz",
            vec!["fixtures/kvlcc2/full-scale.coefficients.json"],
        ),
        ("kvlcc2-mmg", vec!["fixtures/kvlcc2/mmg.coefficients.json"]),
    ];
    let models: Vec<(&str, ShipModel)> = models.iter().map(|(n, f)| (*n, load(f))).collect();
    for (group, opts) in [
        ("turning-600s-adaptive", &adaptive),
        ("turning-600s-h0.05-rk4", &rk4),
    ] {
        for (name, model) in &models {
            let run = simulate(model, &maneuver, opts).unwrap();
            println!(
                "{group}/{name}: {} right-hand-side evaluations per 600 s turn",
                run.evaluations
            );
        }
        let mut g = c.benchmark_group(group);
        for (name, model) in &models {
            g.bench_function(*name, |b| {
                b.iter(|| simulate(model, &maneuver, opts).unwrap())
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
