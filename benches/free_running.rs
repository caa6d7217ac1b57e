//! The KVLCC2's free-running studies on the nine HSVA zig-zags
//! (`fixtures/kvlcc2/free-running.json`): the validation of the captive MMG model on
//! every record, and the update of its prior from all of them (EKF/RTS smoothing of
//! each record, the MAP fit, alternated; leave-one-out off). `cargo bench --bench
//! free_running`

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use pmm::coefficients::CoefficientFile;
use pmm::studies::free::update::{update, UpdateOptions};
use pmm::studies::free::{validate, FreeModel, ValidationOptions};

fn bench(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let campaign = pmm::ingest::read_free_campaign(&root.join("fixtures/kvlcc2/free-running.json"))
        .expect("the fixture reads");
    let model = CoefficientFile::read(&root.join("fixtures/kvlcc2/mmg.coefficients.json")).unwrap();
    let prior = CoefficientFile::read(campaign.prior.as_ref().unwrap()).unwrap();
    let (_, run) = pmm::simulate::setup::Setup::default()
        .plan(std::slice::from_ref(&model))
        .unwrap();
    let models = [FreeModel {
        label: "mmg".into(),
        files: vec![model],
    }];
    let opts = UpdateOptions {
        estimate: campaign.estimate.clone(),
        assume_se: campaign.assume_se,
        prior_se: campaign.prior_se.clone(),
        output_error: campaign.output_error,
        leave_one_out: false,
        ..UpdateOptions::default()
    };
    let mut g = c.benchmark_group("free_running");
    g.sample_size(10);
    g.bench_function("validate nine HSVA records", |b| {
        b.iter(|| validate(&models, &campaign, &ValidationOptions { run: run.clone() }).unwrap())
    });
    g.bench_function("update from nine HSVA records", |b| {
        b.iter(|| update(&prior, &campaign.tested, &campaign.records, &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
