//! `pmm uncertainty`: the sampler against its covariance, the command on the fixtures,
//! its determinism, its bad inputs, and the calibration of its bands against the spread
//! of independent noisy campaigns.

use crate::common::{pmm, pmm_ok, root, stderr, Scratch, SHORT_TURN};

use pmm::coefficients::CoefficientFile;
use pmm::identify::synth::{read_plan, synthesize, SynthOptions};
use pmm::identify::{identify_campaign, IdentifyOptions};
use pmm::ingest::read_campaign;
use pmm::simulate::{Integrator, Maneuver, Rudder, RunOptions};
use pmm::studies::uncertainty::{study, Distribution, Options};

/// The tunnel-propeller OSV identified from a campaign with 0.5 % white noise (seed),
/// with covariance. (With 2 % noise some identified sets lose the X balance and gain
/// speed in the turn: the calibration is tested where the runs are valid.)
fn identified(seed: u64, dir: &std::path::Path) -> CoefficientFile {
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let plan = read_plan(&root().join("../shared/reference/osv-pmm-motions.csv")).unwrap();
    let opts = SynthOptions {
        noise: 0.005,
        seed,
        samples_per_period: Some(200),
        periods: 1,
        speed: Some(2.0),
        ..SynthOptions::default()
    };
    let out = dir.join(seed.to_string());
    let m = synthesize(&truth, &plan, &opts, &out).unwrap();
    let c = read_campaign(&m).unwrap();
    let r = identify_campaign(&c, &IdentifyOptions::default()).unwrap();
    let files = r.coefficient_files(&c);
    std::fs::remove_dir_all(&out).unwrap();
    files.into_values().next().unwrap()
}

fn thrusters() -> CoefficientFile {
    CoefficientFile::read(&root().join("fixtures/osv-sim/thrusters.coefficients.json")).unwrap()
}

/// A gentle turn (10° of thruster angle, 200 s) that the identified models can do.
fn turn() -> (Maneuver, RunOptions) {
    (
        Maneuver::Turning(pmm::simulate::Turning {
            angle: -10f64.to_radians(),
        }),
        RunOptions {
            step: 0.2,
            duration: 200.0,
            integrator: Integrator::Rk4,
            tolerance: pmm::simulate::Tolerance::default(),
            trim: false,
            rudder: Rudder {
                max_angle: 35f64.to_radians(),
                max_rate: (65.0f64 / 28.0).to_radians(),
                lag: 0.0,
            },
            tunnel_commands: Vec::new(),
            initial: None,
        },
    )
}

/// The draws' sample covariance matches the file's covariance (an oracle for the
/// eigendecomposition factor): 20,000 draws, every correlation within 0.03 and every
/// variance within 4 %.
#[test]
fn draws_have_the_covariance_they_are_drawn_from() {
    let dir = tempfile::tempdir().unwrap();
    let f = identified(0, dir.path());
    let d = Distribution::of(&f, None, false).unwrap();
    let n = d.names.len();
    let k = 20_000;
    let draws: Vec<Vec<f64>> = (0..k).map(|i| d.draw(5, i)).collect();
    let mean: Vec<f64> = (0..n)
        .map(|j| draws.iter().map(|x| x[j]).sum::<f64>() / k as f64)
        .collect();
    let cov = |a: usize, b: usize| {
        draws
            .iter()
            .map(|x| (x[a] - mean[a]) * (x[b] - mean[b]))
            .sum::<f64>()
            / (k - 1) as f64
    };
    for (a, m) in mean.iter().enumerate() {
        let (va, want) = (cov(a, a), d.covariance[(a, a)]);
        assert!(
            (va / want - 1.0).abs() < 0.04,
            "{}: {va} vs {want}",
            d.names[a]
        );
        for b in 0..a {
            let r = cov(a, b) / (va * cov(b, b)).sqrt();
            let rw = d.covariance[(a, b)] / (want * d.covariance[(b, b)]).sqrt();
            assert!(
                (r - rw).abs() < 0.03,
                "{} {}: {r} vs {rw}",
                d.names[a],
                d.names[b]
            );
        }
        assert!((m - d.mean[a]).abs() < 4.0 * (want / k as f64).sqrt());
    }
}

/// Calibration: identify K = 20 independent noisy campaigns of one model and simulate
/// each identified set. The spread of a measure across the campaigns must match the
/// spread `study` predicts from one campaign: the ratio of the campaigns' standard
/// deviation to the mean predicted one within [0.7, 1.4] (the sample sd of 20 values
/// has a relative sd of 16 %), and the true model's measure inside a campaign's 95 %
/// band for at least 17 of the 20 (P ≈ 0.98 for a calibrated band).
#[test]
fn bands_are_calibrated_against_independent_campaigns() {
    let dir = tempfile::tempdir().unwrap();
    let (maneuver, run_opts) = turn();
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let measure_of = |files: &[CoefficientFile]| {
        let m = pmm::simulate::ShipModel::from_files(files).unwrap();
        let run = pmm::simulate::simulate(&m, &maneuver, &run_opts).unwrap();
        assert!(run.validity.is_valid(), "{:?}", run.validity.diverged);
        let t = pmm::simulate::turning_metrics(&run, m.lpp, m.u0);
        [
            t.advance_m.unwrap(),
            t.transfer_m.unwrap(),
            t.turning_diameter_m,
        ]
    };
    let want = measure_of(&[truth, thrusters()]);
    let keys = ["advance_m", "transfer_m", "turning_diameter_m"];
    let mut found: Vec<[f64; 3]> = Vec::new();
    let mut predicted = [0.0; 3];
    let mut inside = [0usize; 3];
    let k = 20;
    for seed in 100..100 + k as u64 {
        let files = [identified(seed, dir.path()), thrusters()];
        found.push(measure_of(&files));
        let opts = Options {
            samples: 300,
            seed,
            decompose: false,
            ..Options::default()
        };
        let s = study(
            &files,
            &maneuver,
            &run_opts,
            &pmm::studies::uncertainty::Source::Covariance {
                assume_se: None,
                nearest_psd: false,
            },
            &opts,
            &|_, _| {},
        )
        .unwrap();
        for (i, key) in keys.iter().enumerate() {
            let st = &s.stats.iter().find(|(k, _)| k == key).unwrap().1;
            predicted[i] += st.std / k as f64;
            if st.p2_5 <= want[i] && want[i] <= st.p97_5 {
                inside[i] += 1;
            }
        }
    }
    let mut shown = Vec::new();
    for (i, key) in keys.iter().enumerate() {
        let mean = found.iter().map(|f| f[i]).sum::<f64>() / k as f64;
        let sd = (found.iter().map(|f| (f[i] - mean).powi(2)).sum::<f64>() / (k - 1) as f64).sqrt();
        let ratio = sd / predicted[i];
        println!(
            "{key}: campaigns' sd {sd:.3}, predicted {:.3}, ratio {ratio:.3}; truth {:.2} inside the band {}/{k}",
            predicted[i], want[i], inside[i]
        );
        assert!((0.7..=1.4).contains(&ratio), "{key}: ratio {ratio}");
        assert!(inside[i] >= 17, "{key}: {}/{k}", inside[i]);
        shown.push(format!("{key} {ratio:.3}, {}/{k}", inside[i]));
    }
    // docs/uncertainty.md's figures, as it shows them (the seeds are fixed).
    assert_eq!(
        shown,
        [
            "advance_m 0.994, 20/20",
            "transfer_m 0.974, 19/20",
            "turning_diameter_m 0.832, 19/20"
        ]
    );
}

/// The same seed gives the same bytes whatever the thread count; another seed differs.
#[test]
fn the_same_seed_gives_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let f = identified(3, dir.path());
    let p = dir.path().join("hull.json");
    f.write(&p).unwrap();
    let run = |threads: &str, seed: &str, out: &str| {
        let o = dir.path().join(out);
        pmm_ok([
            "uncertainty",
            p.to_str().unwrap(),
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--rudder",
            "10",
            "--no-trim",
            "--duration",
            "150",
            "--step",
            "0.2",
            "--samples",
            "64",
            "--seed",
            seed,
            "--threads",
            threads,
            "--out",
            o.to_str().unwrap(),
        ]);
        (
            std::fs::read(o.join("uncertainty.json")).unwrap(),
            std::fs::read(o.join("samples.csv")).unwrap(),
            std::fs::read(o.join("variance.csv")).unwrap(),
        )
    };
    let one = run("1", "9", "a");
    let two = run("2", "9", "b");
    let three = run("3", "9", "c");
    assert!(one == two && two == three);
    let other = run("2", "10", "d");
    assert_ne!(one.1, other.1);
    let json: serde_json::Value = serde_json::from_slice(&one.0).unwrap();
    for key in [
        "advance_m",
        "tactical_diameter_m",
        "turning_diameter_m",
        "drift_deg",
    ] {
        let m = &json["measures"][key];
        for stat in ["nominal", "mean", "std", "p2.5", "p50", "p97.5", "count"] {
            assert!(m[stat].is_number(), "{key}.{stat}: {m}");
        }
        assert!(
            m["p2.5"].as_f64() <= m["p50"].as_f64() && m["p50"].as_f64() <= m["p97.5"].as_f64()
        );
    }
    assert_eq!(
        json["counts"]["used"].as_u64().unwrap()
            + json["counts"]["diverged"].as_u64().unwrap()
            + json["counts"]["outside_excluded"].as_u64().unwrap()
            + json["counts"]["failed"].as_u64().unwrap(),
        64
    );
    let csv = String::from_utf8(one.1).unwrap();
    assert_eq!(csv.lines().count(), 65);
    assert!(csv.starts_with("sample,status,advance_m,"));
    // The variance shares of each measure add up to one.
    let var = String::from_utf8(one.2).unwrap();
    let mut sum = std::collections::BTreeMap::<String, f64>::new();
    for l in var.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        *sum.entry(f[0].to_string()).or_default() += f[3].parse::<f64>().unwrap();
    }
    for (k, s) in sum {
        assert!((s - 1.0).abs() < 1e-9, "{k}: {s}");
    }
}

/// Bad inputs: a clear error, exit 2, nothing to sample named with its fix.
#[test]
fn bad_inputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "uncertainty",
        "fixtures/mariner/mariner.coefficients.json",
        "--duration",
        "50",
    ];
    let fails = |extra: &[&str], says: &str| {
        let a = pmm()
            .args(base)
            .args(extra)
            .current_dir(root())
            .assert()
            .code(2);
        let e = stderr(&a);
        assert!(e.contains(says), "{extra:?}: {e}");
    };
    fails(&[], "no covariance and no standard error");
    fails(&["--assume-se", "0.05", "--samples", "0"], "--samples 0");
    fails(&["--assume-se", "0.05", "--seed", "abc"], "abc");
    fails(&["--assume-se", "-1"], "--assume-se -1");
    // A covariance that is not positive semi-definite: refused with its smallest
    // eigenvalue, or replaced by the nearest one with --nearest-psd.
    let mut f =
        CoefficientFile::read(&root().join("fixtures/osv-sim/hull.coefficients.json")).unwrap();
    let names: Vec<String> = ["Yv", "Nv"].iter().map(|s| s.to_string()).collect();
    let (a, b) = (1e-8, 1e-8);
    for (n, v) in names.iter().zip([a, b]) {
        f.derivatives.by_name_mut(n).unwrap().se = Some(f64::sqrt(v));
    }
    f.covariance = Some(pmm::coefficients::Covariance::new(
        names.iter().map(|n| n.parse().unwrap()).collect(),
        vec![vec![a, 2e-8], vec![2e-8, b]],
    ));
    let p = dir.path().join("bad.json");
    f.write(&p).unwrap();
    let args = [
        "uncertainty",
        p.to_str().unwrap(),
        "fixtures/osv-sim/azimuth.coefficients.json",
        "--rudder",
        "0",
        "--no-trim",
        "--duration",
        "30",
        "--samples",
        "8",
    ];
    let a = pmm().args(args).current_dir(root()).assert().code(2);
    let e = stderr(&a);
    assert!(
        e.contains("smallest eigenvalue is -1") && e.contains("--nearest-psd"),
        "{e}"
    );
    let out = pmm()
        .args(args)
        .arg("--nearest-psd")
        .current_dir(root())
        .assert()
        .success();
    assert!(crate::common::stdout(&out).contains("nearest positive semi-definite"));
}

/// The residual bootstrap (each sample identified again from resampled records) agrees
/// with the covariance's spread where the residuals are white, as the synthetic
/// campaign's are: the ratio of the two standard deviations within [0.8, 1.25] for
/// every headline measure (300 samples each: the ratio's sampling sd is about 6 %).
#[test]
fn the_bootstrap_agrees_with_the_covariance_on_white_noise() {
    let dir = tempfile::tempdir().unwrap();
    let truth =
        CoefficientFile::read(&root().join("fixtures/osv-tunnel/truth.coefficients.json")).unwrap();
    let plan = read_plan(&root().join("../shared/reference/osv-pmm-motions.csv")).unwrap();
    let synth = SynthOptions {
        noise: 0.005,
        seed: 42,
        samples_per_period: Some(200),
        periods: 1,
        speed: Some(2.0),
        ..SynthOptions::default()
    };
    let m = synthesize(&truth, &plan, &synth, dir.path()).unwrap();
    let c = read_campaign(&m).unwrap();
    let id = IdentifyOptions::default();
    let r = identify_campaign(&c, &id).unwrap();
    let config = c.configs()[0].clone();
    let files = [r.coefficient_files(&c)[&config].clone(), thrusters()];
    let (maneuver, run_opts) = turn();
    let opts = Options {
        samples: 300,
        seed: 7,
        decompose: false,
        ..Options::default()
    };
    let cov = pmm::studies::uncertainty::Source::Covariance {
        assume_se: None,
        nearest_psd: false,
    };
    let boot = pmm::studies::uncertainty::Source::Bootstrap {
        campaign: &c,
        report: &r,
        identify: &id,
        config: &config,
        block: 1,
    };
    let a = study(&files, &maneuver, &run_opts, &cov, &opts, &|_, _| {}).unwrap();
    let b = study(&files, &maneuver, &run_opts, &boot, &opts, &|_, _| {}).unwrap();
    assert_eq!(b.method, "bootstrap");
    assert_eq!(b.count(pmm::studies::uncertainty::SampleStatus::Failed), 0);
    for key in [
        "advance_m",
        "transfer_m",
        "tactical_diameter_m",
        "turning_diameter_m",
    ] {
        let sd = |s: &pmm::studies::uncertainty::Study| {
            s.stats.iter().find(|(k, _)| k == key).unwrap().1.std
        };
        let ratio = sd(&b) / sd(&a);
        println!(
            "{key}: bootstrap sd {:.4}, covariance sd {:.4}, ratio {ratio:.3}",
            sd(&b),
            sd(&a)
        );
        assert!((0.8..=1.25).contains(&ratio), "{key}: {ratio}");
    }
}

/// `--method bootstrap` on the realistic campaign: it runs, says so in its output, and
/// its flags are checked.
#[test]
fn the_bootstrap_runs_from_the_command_line_and_checks_its_flags() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("boot");
    let base = [
        "uncertainty",
        "fixtures/osv-sim/thrusters.coefficients.json",
        "--rudder",
        "10",
        "--no-trim",
        "--duration",
        "100",
        "--step",
        "0.2",
        "--samples",
        "16",
    ];
    pmm_ok(base.iter().copied().chain([
        "--method",
        "bootstrap",
        "--campaign",
        "fixtures/osv-tunnel/realistic/campaign.json",
        "--out",
        out.to_str().unwrap(),
    ]));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("uncertainty.json")).unwrap())
            .unwrap();
    assert_eq!(json["method"], "bootstrap");
    assert_eq!(json["samples"], 16);
    for (extra, says) in [
        (vec!["--method", "bootstrap"], "needs --campaign"),
        (
            vec!["--campaign", "fixtures/osv-tunnel/realistic/campaign.json"],
            "--campaign is for --method bootstrap",
        ),
        (
            vec!["--block", "4"],
            "--block and --config are for --method bootstrap",
        ),
        (
            vec![
                "--method",
                "bootstrap",
                "--campaign",
                "fixtures/osv-tunnel/realistic/campaign.json",
                "--config",
                "bare",
            ],
            "--config `bare` is not in the campaign; it has tunnel",
        ),
        (
            vec![
                "--method",
                "bootstrap",
                "--campaign",
                "fixtures/osv-tunnel/realistic/campaign.json",
                "--assume-se",
                "0.1",
            ],
            "resamples the records instead",
        ),
    ] {
        let a = pmm()
            .args(base)
            .args(&extra)
            .current_dir(root())
            .assert()
            .code(2);
        let e = stderr(&a);
        assert!(e.contains(says), "{extra:?}: {e}");
    }
}

/// `--mass` (like `--ship`, `--izz` and `--xg`) acts on the identified file of a bootstrap
/// too. The identified file comes first in the merge, and with a campaign whose `ship`
/// gives mass and inertia the flag was once passed over. The nominal turn must change
/// with it, and be the turn of the covariance route on the identified file with the same
/// flag.
#[test]
fn the_bootstrap_applies_the_mass_flag_to_the_identified_file() {
    let s = Scratch::campaign_with_mass();
    let campaign = s.path("campaign.json");
    let base = [
        &["uncertainty"][..],
        &SHORT_TURN,
        &["--samples", "2", "--no-ranking"],
    ]
    .concat();
    let nominal = |name: &str, extra: &[&str]| -> Vec<(String, f64)> {
        let out = s.path(name);
        pmm()
            .args(&base)
            .args(extra)
            .arg("--out")
            .arg(&out)
            .current_dir(root())
            .assert()
            .success();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("uncertainty.json")).unwrap())
                .unwrap();
        json["measures"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v["nominal"].as_f64().unwrap()))
            .collect()
    };
    let boot = [
        "--method",
        "bootstrap",
        "--campaign",
        campaign.to_str().unwrap(),
    ];
    let plain = nominal("plain", &boot);
    let heavy = nominal("heavy", &[&boot[..], &["--mass", "6000000"]].concat());
    let tactical = |v: &[(String, f64)]| {
        v.iter()
            .find(|(k, _)| k == "tactical_diameter_m")
            .unwrap()
            .1
    };
    assert!(
        (tactical(&heavy) / tactical(&plain) - 1.0).abs() > 1e-3,
        "--mass 6000000 left the tactical diameter at {} m",
        tactical(&plain)
    );
    pmm()
        .args(["identify", campaign.to_str().unwrap(), "--out"])
        .arg(s.path("identified"))
        .current_dir(root())
        .assert()
        .success();
    let identified = s.path("identified/tunnel.coefficients.json");
    let covariance = nominal(
        "covariance",
        &[
            identified.to_str().unwrap(),
            "--assume-se",
            "0.05",
            "--mass",
            "6000000",
        ],
    );
    assert_eq!(covariance.len(), heavy.len());
    for ((k, a), (_, b)) in heavy.iter().zip(&covariance) {
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "{k}: bootstrap nominal {a}, covariance nominal {b}"
        );
    }
}
