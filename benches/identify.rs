//! Whole identification of a generated campaign of 30 runs × 200 000 samples, beside the
//! time polars alone needs to read the same CSV files.
//!
//! `cargo bench --bench identify` (the campaign, ~0.5 GB of CSV, is generated once into
//! `target/bench-campaign/` and reused).

use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use pmm::coefficients::CoefficientFile;
use pmm::identify::synth::{read_plan, synthesize, PlannedRun, SynthOptions};
use pmm::identify::{identify_campaign, IdentifyOptions};
use pmm::ingest::read_campaign;
use polars::prelude::*;

const SAMPLES_PER_PERIOD: usize = 11_765;
const PERIODS: usize = 17; // 17 × 11 765 = 200 005 samples per run

fn campaign() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("target/bench-campaign");
    let manifest = out.join("campaign.json");
    if manifest.exists() {
        return manifest;
    }
    let truth =
        CoefficientFile::read(&root.join("fixtures/osv-bare/truth.coefficients.json")).unwrap();
    let base: Vec<PlannedRun> = read_plan(&root.join("../shared/reference/osv-pmm-motions.csv"))
        .unwrap()
        .into_iter()
        .filter(|p| p.speed == 2.0)
        .collect();
    // 5 tests × 6 repeats = 30 runs.
    let mut plan = Vec::new();
    for rep in 0..6 {
        for p in &base {
            let mut q = p.clone();
            q.id = format!("{}-rep{rep}", p.id);
            plan.push(q);
        }
    }
    let opts = SynthOptions {
        samples_per_period: Some(SAMPLES_PER_PERIOD),
        periods: PERIODS,
        noise: 0.01,
        speed: Some(2.0),
        digits: Some(10),
        ..SynthOptions::default()
    };
    synthesize(&truth, &plan, &opts, &out).unwrap()
}

fn read_only(manifest: &Path) -> usize {
    let c = read_campaign(manifest).unwrap();
    c.runs
        .iter()
        .map(|r| {
            CsvReadOptions::default()
                .with_has_header(true)
                .try_into_reader_with_file_path(Some(r.file.clone()))
                .unwrap()
                .finish()
                .unwrap()
                .height()
        })
        .sum()
}

fn bench(c: &mut Criterion) {
    let manifest = campaign();
    assert_eq!(
        read_only(&manifest),
        30 * (PERIODS * SAMPLES_PER_PERIOD + 1)
    );
    let mut g = c.benchmark_group("campaign-30x200k");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("polars-read-only", |b| b.iter(|| read_only(&manifest)));
    g.bench_function("identify", |b| {
        b.iter(|| {
            let camp = read_campaign(&manifest).unwrap();
            identify_campaign(&camp, &IdentifyOptions::default()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
