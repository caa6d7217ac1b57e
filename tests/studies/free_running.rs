//! Free-running records as data: the synthetic twin (records simulated from a known
//! model, with noise, a prior a few σ off), the smoother against the truth, the update
//! recovering the truth, and validation on the HSVA records.

use pmm::coefficients::CoefficientFile;
use pmm::devices::mmg::Param;
use pmm::ingest::free::{FreeFormat, FreeRecord, FreeUse};
use pmm::simulate::setup::{ManeuverKind, Setup, Side};
use pmm::simulate::{simulate, ShipModel};
use pmm::studies::free::update::{update, UpdateOptions};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The KVLCC2's identified MMG model at the HSVA model's scale (7 m, fresh water).
fn truth() -> CoefficientFile {
    let full =
        CoefficientFile::read(&crate::common::root().join("fixtures/kvlcc2/mmg.coefficients.json"))
            .expect("the fixture reads");
    let mut f = pmm::studies::scale::scale(
        &full,
        &pmm::studies::scale::ScaleOptions {
            lpp: 7.0,
            rho: Some(1000.0),
            mass: Some(3272.0),
            izz: Some(9909.2),
            ..Default::default()
        },
    )
    .expect("it scales")
    .file;
    // A small neutral angle of the other sign than the captive tests' −2.9°.
    set(&mut f, "mmg.rudder.neutral_deg", -0.5, None);
    f
}

/// Sets a derivative (`nd`) or an MMG parameter, with its se.
fn set(f: &mut CoefficientFile, name: &str, value: f64, se: Option<f64>) {
    if let Some((_, d)) = f.derivatives.iter_mut().find(|(t, _)| t.name() == name) {
        d.nd = value;
        d.si = None;
        d.se = se;
        return;
    }
    let p = f
        .mmg
        .as_mut()
        .and_then(|b| b.parameter_mut(name))
        .unwrap_or_else(|| panic!("{name}"));
    *p = Param::full(value, se, "test", "test");
}

fn value(f: &CoefficientFile, name: &str) -> f64 {
    if let Some((_, d)) = f.derivatives.iter().find(|(t, _)| t.name() == name) {
        return d.nd;
    }
    f.mmg.as_ref().unwrap().parameter(name).unwrap().value()
}

/// The maneuvers of the twin: (kind, rudder, heading, side, duration).
const MANEUVERS: [(ManeuverKind, f64, f64, Side, f64); 4] = [
    (ManeuverKind::ZigZag, 20.0, 5.0, Side::Starboard, 120.0),
    (ManeuverKind::ZigZag, 10.0, 10.0, Side::Port, 150.0),
    (ManeuverKind::Turning, 35.0, 0.0, Side::Starboard, 80.0),
    (ManeuverKind::Turning, 35.0, 0.0, Side::Port, 80.0),
];

/// The truth's records at 20 Hz: noise on x0, y0 (2 cm), ψ (0.1°) and δ (0.1°) where
/// `seed` is given; an approach of 10 s before execute.
fn records(
    truth: &CoefficientFile,
    seed: Option<u64>,
) -> (Vec<FreeRecord>, Vec<pmm::simulate::Run>) {
    let model = ShipModel::from_file(truth).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed.unwrap_or(0));
    let pos = Normal::new(0.0, 0.02).unwrap();
    let ang = Normal::new(0.0, 0.1f64.to_radians()).unwrap();
    let mut recs = Vec::new();
    let mut runs = Vec::new();
    for (i, (kind, rudder, heading, side, duration)) in MANEUVERS.into_iter().enumerate() {
        let setup = Setup {
            maneuver: kind,
            rudder,
            heading: Some(heading),
            side,
            step: 0.05,
            duration,
            ..Setup::default()
        };
        let (maneuver, mut opts) = setup.plan(std::slice::from_ref(truth)).unwrap();
        opts.integrator = pmm::simulate::Integrator::Rk4;
        let run = simulate(&model, &maneuver, &opts).unwrap();
        let mut noise = |d: &Normal<f64>| {
            if seed.is_some() {
                d.sample(&mut rng)
            } else {
                0.0
            }
        };
        let s0 = run.states[0];
        let mut r = FreeRecord {
            id: format!("twin-{i}"),
            path: format!("twin-{i}").into(),
            format: FreeFormat::Table,
            use_: FreeUse::Train,
            lpp: 7.0,
            t: Vec::new(),
            x0: Vec::new(),
            y0: Vec::new(),
            psi: Vec::new(),
            delta: Vec::new(),
            u: None,
            v: None,
            r: None,
            n: None,
        };
        // The approach: 10 s straight at the trim, before execute.
        for k in (1..=200).rev() {
            let t = -0.05 * k as f64;
            r.t.push(t + 10.0);
            r.x0.push(s0.x0 + s0.u * t + noise(&pos));
            r.y0.push(s0.y0 + s0.v * t + noise(&pos));
            r.psi.push(s0.psi + noise(&ang));
            r.delta.push(s0.delta + noise(&ang));
        }
        for s in &run.states {
            r.t.push(s.t + 10.0);
            r.x0.push(s.x0 + noise(&pos));
            r.y0.push(s.y0 + noise(&pos));
            r.psi.push(s.psi + noise(&ang));
            r.delta.push(s.delta + noise(&ang));
        }
        recs.push(r);
        runs.push(run);
    }
    (recs, runs)
}

/// The prior: the truth with its se, and the chosen parameters 2–3 prior σ off (the
/// neutral angle with the wrong sign).
const OFF: [(&str, f64, f64); 4] = [
    ("mmg.rudder.neutral_deg", 2.5, 0.4),
    ("mmg.hull.Nr", -2.5, 0.006),
    ("mmg.hull.Yr", 2.0, 0.02),
    ("mmg.rudder.gammaR_plus", -2.0, 0.05),
];

fn prior(truth: &CoefficientFile) -> CoefficientFile {
    prior_of(truth, &OFF)
}

fn prior_of(truth: &CoefficientFile, off: &[(&str, f64, f64)]) -> CoefficientFile {
    let mut p = truth.clone();
    for &(name, sigmas, se) in off {
        let v = value(truth, name) + sigmas * se;
        set(&mut p, name, v, Some(se));
    }
    // Their se alone weighs them: out of the captive steps' joint covariances.
    let names: Vec<String> = off.iter().map(|o| o.0.to_string()).collect();
    if let Some(b) = p.mmg.as_mut() {
        b.covariance = b
            .covariance
            .iter()
            .map(|c| c.without(&names))
            .filter(|c| !c.names.is_empty())
            .collect();
    }
    p.covariance = None;
    p
}

/// Noise-free records: the update's smoothed rates (its last smoothing, with the
/// updated model) match the truth's accelerations to 1e-3 of their range.
#[test]
fn noise_free_smoothed_rates_match_the_truth() {
    noise_free(&truth(), &OFF);
}

#[test]
fn noise_free_smoothed_rates_match_the_mariner() {
    noise_free(&mariner(), &MARINER_OFF);
}

fn noise_free(t: &CoefficientFile, off: &[(&str, f64, f64)]) {
    let p = prior_of(t, off);
    let (recs, runs) = records(t, None);
    let truth_model = ShipModel::from_file(t).unwrap();
    let opts = UpdateOptions {
        estimate: Some(off.iter().map(|o| o.0.to_string()).collect()),
        leave_one_out: false,
        ..Default::default()
    };
    let up = update(&p, &p.ship, &recs, &opts).unwrap();
    for ((rec, run), s) in recs.iter().zip(&runs).zip(&up.smoothed) {
        // The true rates at the run's states (after the approach).
        let n = run.states.len();
        for c in 0..3 {
            let mut worst: f64 = 0.0;
            let (mut lo, mut hi) = (f64::MAX, f64::MIN);
            for (k, st) in run.states.iter().enumerate().take(n - 5).skip(5) {
                // Not within two samples of a corner of δ(t) (the gear starting or
                // reaching its stop inside a step: 20 Hz samples do not place it).
                let d = |j: usize| run.states[j + 1].delta - run.states[j].delta;
                if (k.saturating_sub(3)..(k + 3).min(n - 2)).any(|j| (d(j + 1) - d(j)).abs() > 1e-9)
                {
                    continue;
                }
                // Nor of a change of sign of the rudder's inflow angle β_R, where the
                // MMG rudder switches from γ_R− to γ_R+: the true accelerations jump.
                let b = |j: usize| {
                    let s = &run.states[j];
                    truth_model
                        .mmg
                        .as_ref()
                        .map_or(1.0, |m| m.beta_r(s.u, s.v, s.r, s.speed()).signum())
                };
                if (k.saturating_sub(3)..(k + 3).min(n - 1)).any(|j| b(j) != b(j + 1)) {
                    continue;
                }
                let a = truth_model
                    .accelerations(st.t, st.u, st.v, st.r, st.delta, 0.0)
                    .unwrap();
                lo = lo.min(a[c]);
                hi = hi.max(a[c]);
                worst = worst.max((s.rates[200 + k][c] - a[c]).abs());
            }
            assert!(
                worst <= 1e-3 * (hi - lo),
                "{}: rate {c}: worst error {worst:e} over a range {:e}",
                rec.id,
                hi - lo
            );
        }
    }
}

/// Ten noisy twins (seeds 100–109) of `truth` with the prior `off`: the posterior of
/// each chosen parameter within 2 posterior σ of the truth in at least 8 of the 10 (a
/// Gaussian posterior misses 2 σ in one of twenty), its mean within a tenth of a prior
/// σ of the truth (the prior's offset gone), the records informing it (posterior se under half the prior's),
/// and its mean se within a factor 2 of the estimates' spread over the seeds.
fn ten_seeds(t: &CoefficientFile, off: &[(&str, f64, f64)]) {
    let p = prior_of(t, off);
    let opts = UpdateOptions {
        estimate: Some(off.iter().map(|o| o.0.to_string()).collect()),
        leave_one_out: false,
        ..Default::default()
    };
    let mut est: Vec<Vec<f64>> = vec![Vec::new(); off.len()];
    let mut se: Vec<Vec<f64>> = vec![Vec::new(); off.len()];
    let mut prior_se = vec![0.0; off.len()];
    for seed in 0..10 {
        let (recs, _) = records(t, Some(100 + seed));
        let up = update(&p, &p.ship, &recs, &opts).unwrap();
        for (k, (name, _, _)) in off.iter().enumerate() {
            let q = up.parameters.iter().find(|q| q.name == *name).unwrap();
            est[k].push(q.posterior);
            se[k].push(q.posterior_se);
            prior_se[k] = q.prior_se;
        }
    }
    for (k, (name, _, _)) in off.iter().enumerate() {
        let n = est[k].len() as f64;
        let truth = value(t, name);
        let mean = est[k].iter().sum::<f64>() / n;
        let spread = (est[k].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let se_mean = se[k].iter().sum::<f64>() / n;
        let ratio = se_mean / spread;
        eprintln!(
            "{name}: truth {truth}, mean {mean}, spread {spread}, mean se {se_mean} (se/spread {ratio}), bias {} σ",
            (mean - truth) / se_mean
        );
        assert!((0.5..=2.0).contains(&ratio), "{name}: se/spread {ratio}");
        let within = (0..est[k].len())
            .filter(|&i| ((est[k][i] - truth) / se[k][i]).abs() <= 2.0)
            .count();
        assert!(within >= 8, "{name}: within 2 σ in {within} of 10");
        assert!(((mean - truth) / prior_se[k]).abs() < 0.1, "{name}: biased");
        assert!(se_mean < 0.5 * prior_se[k], "{name}: barely informed");
    }
}

#[test]
fn the_mmg_update_recovers_the_truth_over_ten_seeds() {
    ten_seeds(&truth(), &OFF);
}

/// The Mariner (Abkowitz, Chislett & Strøm-Tejsen) at 7 m: the asymmetric constant N0
/// with the wrong sign, Nr, Yr and Nδ off.
const MARINER_OFF: [(&str, f64, f64); 4] = [
    ("N0", -2.5, 2.4e-5),
    ("Nr", 2.5, 8e-5),
    ("Yr", 2.0, 2.5e-4),
    ("Nd", -2.0, 7e-5),
];

fn mariner() -> CoefficientFile {
    let full = CoefficientFile::read(
        &crate::common::root().join("fixtures/mariner/mariner.coefficients.json"),
    )
    .expect("the fixture reads");
    pmm::studies::scale::scale(
        &full,
        &pmm::studies::scale::ScaleOptions {
            lpp: 7.0,
            rho: Some(1000.0),
            ..Default::default()
        },
    )
    .expect("it scales")
    .file
}

#[test]
fn the_abkowitz_update_recovers_the_mariner_over_ten_seeds() {
    ten_seeds(&mariner(), &MARINER_OFF);
}

// ---- The command line on the HSVA records, and every kind of bad input ----

use serde_json::{json, Value};

const MODELS: [&str; 2] = [
    "fixtures/kvlcc2/mmg.coefficients.json",
    "fixtures/kvlcc2/mmg-published.coefficients.json",
];

/// A scratch folder with a CSV record (the HSVA 20°/5° record, its first 60 s, as
/// time, x, y, heading [deg], rudder [deg]) edited by `edit`, and a manifest for it.
fn scratch_record(edit: impl Fn(&mut Vec<Vec<f64>>)) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let src = crate::common::root().join("../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat");
    let bytes = std::fs::read(src).unwrap();
    let text: String = bytes.iter().map(|&b| b as char).collect();
    let mut rows: Vec<Vec<f64>> = text
        .lines()
        .skip(4)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|c| c.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .map(|v| vec![v[0], v[1], v[2], v[3], v[8]])
        .filter(|v| v[0] <= 60.0)
        .collect();
    edit(&mut rows);
    let mut csv = String::from("time,x,y,heading,rudder\n");
    for r in &rows {
        csv += &r
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",");
        csv.push('\n');
    }
    std::fs::write(dir.path().join("rec.csv"), csv).unwrap();
    let manifest = json!({
        "name": "scratch",
        "ship": {"lpp": 320.0, "rho": 1025.0},
        "model": {"lpp": 7.0, "rho": 1000.0, "mass": 3272.0, "izz": 9908.6},
        "free_running": [{
            "id": "rec", "file": "rec.csv", "format": "csv",
            "columns": {"t": "time", "x0": "x", "y0": "y", "psi": "heading", "delta": "rudder"},
            "units": {"psi": "deg", "delta": "deg"}
        }]
    });
    let m = dir.path().join("free.json");
    std::fs::write(&m, serde_json::to_string_pretty(&manifest).unwrap()).unwrap();
    (dir, m)
}

fn edit_manifest(path: &std::path::Path, f: impl FnOnce(&mut Value)) {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// `pmm ARGS` with `--out` a fresh folder beside `manifest`: exit 2, the message holds
/// `expect`, nothing written.
fn refuses(args: &[&std::ffi::OsStr], manifest: &std::path::Path, expect: &str) {
    let out = manifest.parent().unwrap().join("out");
    let a = crate::common::pmm()
        .current_dir(crate::common::root())
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let err = crate::common::stderr(&a);
    assert!(err.contains(expect), "expected `{expect}` in: {err}");
    assert!(!out.exists(), "something was written for: {err}");
}

/// `pmm validate MODELS --free manifest`: refused (see [`refuses`]).
fn validate_refuses(manifest: &std::path::Path, expect: &str) {
    let mut args: Vec<&std::ffi::OsStr> = vec!["validate".as_ref()];
    args.extend(MODELS.iter().map(std::ffi::OsStr::new));
    args.extend(["--free".as_ref(), manifest.as_os_str()]);
    refuses(&args, manifest, expect);
}

#[test]
fn validate_writes_the_table_and_figures_for_the_nine_hsva_records() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let a = crate::common::pmm()
        .current_dir(crate::common::root())
        .arg("validate")
        .args(MODELS)
        .args(["--free", "fixtures/kvlcc2/free-running.json", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = crate::common::stdout(&a);
    assert!(text.contains("20°/5° zig-zag, starboard first"), "{text}");
    assert!(text.contains("(measured / predicted)"), "{text}");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let recs = summary["records"].as_array().unwrap();
    assert_eq!(recs.len(), 9);
    // The record's own first overshoot of the 20°/5° zig-zag: 8.05° (the heading's
    // extreme past the 5° check, read off the file).
    let r = recs
        .iter()
        .find(|r| r["id"] == "hsva-zigzag-20-05")
        .unwrap();
    let os1 = r["measured"]["overshoot1_deg"].as_f64().unwrap();
    assert!((os1 - 8.05).abs() < 0.01, "{os1}");
    assert_eq!(r["models"].as_array().unwrap().len(), 2);
    for f in [
        "summary.csv",
        "summary.md",
        "overshoots-parity.png",
        "hsva-zigzag-20-05-histories.png",
        "hsva-zigzag-20-05-track.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 18);
    assert!(
        !csv.contains("NaN")
            && !std::fs::read_to_string(out.join("summary.json"))
                .unwrap()
                .contains("null")
    );
}

#[test]
fn validate_refuses_a_record_without_the_rudder_or_time() {
    let (_d, m) = scratch_record(|_| {});
    edit_manifest(&m, |v| {
        v["free_running"][0]["columns"]["delta"] = json!("helm")
    });
    validate_refuses(&m, "no column `helm` for the rudder angle δ");
    let (_d, m) = scratch_record(|_| {});
    edit_manifest(&m, |v| {
        v["free_running"][0]["columns"]["t"] = json!("clock")
    });
    validate_refuses(&m, "no column `clock` for time");
}

#[test]
fn validate_refuses_time_that_does_not_increase_and_gaps() {
    let (_d, m) = scratch_record(|rows| rows[100][0] = rows[99][0]);
    validate_refuses(&m, "time does not increase");
    let (_d, m) = scratch_record(|rows| {
        rows.drain(200..207);
    });
    validate_refuses(&m, "a gap of 0.4 s");
}

#[test]
fn validate_refuses_a_record_too_short_for_its_first_overshoot() {
    // The first 16 s of the 20°/5° zig-zag (model scale): the rudder has been reversed
    // once, the heading has not come back through the other check.
    let (_d, m) = scratch_record(|rows| rows.retain(|r| r[0] <= 16.0));
    validate_refuses(&m, "ends before its first overshoot");
}

#[test]
fn validate_refuses_ship_particulars_that_disagree() {
    let (_d, m) = scratch_record(|_| {});
    edit_manifest(&m, |v| v["model"]["mass"] = json!(4000.0));
    validate_refuses(&m, "disagree by more than 5 %");
}

#[test]
fn validate_warns_of_an_approach_speed_off_u0() {
    // The record at a scale that makes its approach 20 % faster than the model's U0.
    let (_d, m) = scratch_record(|rows| {
        for r in rows.iter_mut() {
            r[0] /= 1.2;
        }
    });
    let out = m.parent().unwrap().join("out");
    let a = crate::common::pmm()
        .current_dir(crate::common::root())
        .arg("validate")
        .arg(MODELS[1])
        .arg("--free")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert();
    let err = crate::common::stderr(&a);
    assert!(
        err.contains("approach speed") && err.contains("% off the U0"),
        "{err}"
    );
}

/// `pmm identify manifest`: refused (see [`refuses`]).
fn identify_refuses(manifest: &std::path::Path, expect: &str) {
    refuses(
        &["identify".as_ref(), manifest.as_os_str()],
        manifest,
        expect,
    );
}

fn with_prior(m: &std::path::Path, edit: impl FnOnce(&mut Value)) {
    let mut prior: Value = serde_json::from_str(
        &std::fs::read_to_string(
            crate::common::root().join("fixtures/kvlcc2/mmg-hsva.coefficients.json"),
        )
        .unwrap(),
    )
    .unwrap();
    edit(&mut prior);
    std::fs::write(
        m.parent().unwrap().join("prior.json"),
        serde_json::to_string_pretty(&prior).unwrap(),
    )
    .unwrap();
    edit_manifest(m, |v| {
        v["prior"] = json!("prior.json");
        v["estimate"] = json!(["mmg.rudder.neutral_deg", "mmg.hull.Nr"]);
        v["prior_se"] = json!({"mmg.hull.Nr": 0.015});
    });
}

#[test]
fn identify_refuses_an_estimate_the_prior_lacks() {
    let (_d, m) = scratch_record(|_| {});
    with_prior(&m, |_| {});
    edit_manifest(&m, |v| v["estimate"] = json!(["mmg.rudder.neutral_dg"]));
    identify_refuses(
        &m,
        "which the prior lacks (did you mean `mmg.rudder.neutral_deg`?)",
    );
}

#[test]
fn identify_refuses_a_prior_without_se() {
    let (_d, m) = scratch_record(|_| {});
    with_prior(&m, |_| {});
    edit_manifest(&m, |v| {
        v["estimate"] = json!(["mmg.hull.Yr"]);
        v["prior_se"] = json!({});
    });
    identify_refuses(&m, "which the prior gives without an se");
}

#[test]
fn identify_refuses_a_prior_covariance_that_is_not_positive_definite() {
    let (_d, m) = scratch_record(|_| {});
    with_prior(&m, |p| {
        let blocks = p["mmg"]["covariance"].as_array_mut().unwrap();
        let b = blocks
            .iter_mut()
            .find(|b| {
                b["names"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|n| n == "mmg.rudder.neutral_deg")
            })
            .unwrap();
        // Correlations beyond ±1 between the block's first two parameters.
        let m = b["matrix"].as_array_mut().unwrap();
        let (a, c) = (m[0][0].as_f64().unwrap(), m[1][1].as_f64().unwrap());
        let r = 3.0 * (a * c).sqrt();
        m[0][1] = json!(r);
        m[1][0] = json!(r);
    });
    edit_manifest(&m, |v| v["prior_se"] = json!({"mmg.hull.Nr": 0.015}));
    identify_refuses(&m, "not positive");
}

#[test]
fn identify_refuses_free_running_records_without_a_prior() {
    let (_d, m) = scratch_record(|_| {});
    identify_refuses(&m, "no `prior`");
}

#[test]
fn identify_updates_the_prior_and_writes_its_files() {
    let (d, m) = scratch_record(|_| {});
    with_prior(&m, |_| {});
    let out = d.path().join("out");
    let a = crate::common::pmm()
        .current_dir(crate::common::root())
        .arg("identify")
        .arg(&m)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let text = crate::common::stdout(&a);
    assert!(text.contains("mmg.rudder.neutral_deg"), "{text}");
    let f: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("free.coefficients.json")).unwrap())
            .unwrap();
    let p = &f["mmg"]["rudder"]["neutral_deg"];
    assert_eq!(p["method"], "free-running");
    assert!(p["prior"]["se"].as_f64().unwrap() > 0.0);
    assert!(p["se"].as_f64().unwrap() < p["prior"]["se"].as_f64().unwrap());
    // The file is a coefficient file the simulator takes.
    CoefficientFile::read(&out.join("free.coefficients.json")).unwrap();
    assert!(out.join("free.diagnostics.json").is_file());
    assert!(out.join("smoothed/rec.csv").is_file());
}

mod robustness {
    use proptest::prelude::*;

    /// The first 300 lines of the HSVA 20°/5° record.
    fn seed() -> Vec<u8> {
        let p = crate::common::root().join("../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat");
        let bytes = std::fs::read(p).unwrap();
        let end = bytes
            .iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .nth(300)
            .map_or(bytes.len(), |(i, _)| i + 1);
        bytes[..end].to_vec()
    }

    #[test]
    fn the_seed_reads() {
        pmm::front::robustness::free_record(&seed()).unwrap();
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
        /// Bytes overwritten, cut or repeated: an error or a finite record, never a panic.
        #[test]
        fn mutated_records_give_an_error_or_finite_channels(
            ops in proptest::collection::vec((0usize..40_000, any::<u8>(), 0u8..3), 1..12)
        ) {
            let mut b = seed();
            for (at, byte, kind) in ops {
                let i = at % b.len().max(1);
                match kind {
                    0 => b[i] = byte,
                    1 => b.truncate(i.max(1)),
                    _ => { let c = b[i]; b.insert(i, c); }
                }
            }
            prop_assert_eq!(pmm::front::robustness::free_record(&b), Ok(()));
        }
    }
}

/// The output-error refinement on a noisy twin: from the equation-error posterior, the
/// misfit of the simulated ψ, r, u, v; each chosen parameter within 2 posterior σ of
/// the truth and much nearer the truth than the prior.
#[test]
fn the_output_error_refinement_keeps_the_truth() {
    let t = truth();
    let p = prior(&t);
    let (recs, _) = records(&t, Some(7));
    let opts = UpdateOptions {
        estimate: Some(OFF.iter().map(|o| o.0.to_string()).collect()),
        leave_one_out: false,
        output_error: true,
        ..Default::default()
    };
    let up = update(&p, &p.ship, &recs, &opts).unwrap();
    assert!(
        up.notes
            .iter()
            .any(|n| n.contains("refined by output error")),
        "{:?}",
        up.notes
    );
    for (name, _, _) in OFF {
        let q = up.parameters.iter().find(|q| q.name == name).unwrap();
        let truth = value(&t, name);
        let z = (q.posterior - truth) / q.posterior_se;
        eprintln!(
            "{name}: truth {truth}, posterior {} ± {} ({z:.2} σ)",
            q.posterior, q.posterior_se
        );
        assert!(z.abs() <= 2.0, "{name}: {z} posterior σ off");
        assert!(
            (q.posterior - truth).abs() < 0.25 * (q.prior - truth).abs(),
            "{name}"
        );
    }
}
