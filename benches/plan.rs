//! Planning the OSV worked example (`fixtures/plan/osv-tunnel.plan.json`): the prior's
//! 30° turn, the 24 runs, the Monte Carlo of 200 virtual campaigns (synth + identify)
//! and the band of the turn's measures (200 draws), on every core. Issue 41 asks for
//! at most 30 s on 2 cores. `cargo bench --bench plan`

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use pmm::coefficients::CoefficientFile;
use pmm::studies::plan::{make_plan, PlanSpec, Prediction};

fn bench(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let spec = PlanSpec::read(&root.join("fixtures/plan/osv-tunnel.plan.json")).unwrap();
    let prior = CoefficientFile::read(&spec.prior).unwrap();
    let prediction = Prediction {
        campaigns: 200,
        ..Prediction::default()
    };
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    g.bench_function("OSV plan, 200 virtual campaigns", |b| {
        b.iter(|| make_plan(&spec, &prior, &prediction).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
