//! Sensitivity ranking, replacement studies and reduced sets (issue 6): the library
//! against independent hand-built models, and the `pmm sensitivity|replace|reduce`
//! commands on the OSV fixtures and on bad input.

use crate::common::{pmm, root, stderr, stdout};

use pmm::coefficients::{merge, CoefficientFile};
use pmm::core::terms::Term;
use pmm::simulate::{
    simulate, turning_metrics, Integrator, Maneuver, Rudder, RunOptions, ShipModel,
};
use pmm::studies::reduce::{self, Preset};
use pmm::studies::sensitivity::{
    rank, replacement_study, select, RankOptions, Ranked, Scenario, Target, Weights,
};

fn osv() -> Vec<CoefficientFile> {
    ["hull", "azimuth"]
        .iter()
        .map(|n| {
            CoefficientFile::read(&root().join(format!("fixtures/osv-sim/{n}.coefficients.json")))
                .unwrap()
        })
        .collect()
}

fn bare() -> CoefficientFile {
    CoefficientFile::read(&root().join("fixtures/osv-bare/truth.coefficients.json")).unwrap()
}

/// The thesis's reference turn (Tab. 6.6 "original"): the bow thruster working, the
/// azimuth thrusters amidships, 5 minutes from a straight run at U0.
fn thesis_turn() -> Scenario {
    Scenario {
        maneuver: Maneuver::Turning(pmm::simulate::Turning { angle: 0.0 }),
        options: RunOptions {
            step: 0.1,
            duration: 300.0,
            integrator: Integrator::Rk4,
            tolerance: pmm::simulate::Tolerance::default(),
            trim: false,
            rudder: Rudder {
                max_angle: 35f64.to_radians(),
                max_rate: 18f64.to_radians(),
                lag: 0.0,
            },
            tunnel_commands: Vec::new(),
            initial: None,
        },
    }
}

fn names(v: &[&str]) -> Vec<Target> {
    v.iter()
        .map(|n| Target::Term(n.parse::<Term>().unwrap()))
        .collect()
}

const TAB_6_7: [&str; 6] = ["Yr", "Yrrr", "Yrdot", "Yrdotrr", "Yrrv", "Yvvr"];

#[test]
fn the_fixture_turn_is_the_thesis_original() {
    // Tab. 6.6 "original": 1.358, 1.851, 1.643 (β 5.410°; see the README on β).
    let p = thesis_turn()
        .turning_parameters(&merge(&osv()).unwrap())
        .unwrap();
    assert!((p.advance_l - 1.358).abs() < 0.005, "{p:?}");
    assert!((p.tactical_l - 1.851).abs() < 0.005, "{p:?}");
    assert!((p.turning_l - 1.643).abs() < 0.005, "{p:?}");
}

#[test]
fn a_row_is_the_turn_of_the_hand_scaled_model() {
    // Independent path: scale the term in the JSON text of the file, simulate, measure.
    let files = osv();
    let sc = thesis_turn();
    let r = rank(
        &files,
        &names(&["Yrrr"]),
        &sc,
        &RankOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let mut edited = files.clone();
    edited[0].derivatives.by_name_mut("Yrrr").unwrap().nd *= 1.1;
    let model = ShipModel::from_files(&edited).unwrap();
    let run = simulate(&model, &sc.maneuver, &sc.options).unwrap();
    let m = turning_metrics(&run, model.lpp, model.u0);
    let p = r.rows[0].parameters.unwrap();
    assert_eq!(p.advance_l, m.advance_l.unwrap());
    assert_eq!(p.tactical_l, m.tactical_diameter_l.unwrap());
    assert_eq!(p.turning_l, m.turning_diameter_l);
    let o = sc.turning_parameters(&merge(&files).unwrap()).unwrap();
    let naive = 40.0 * (p.advance_l - o.advance_l).abs() / o.advance_l
        + 40.0 * (p.tactical_l - o.tactical_l).abs() / o.tactical_l
        + 20.0 * (p.turning_l - o.turning_l).abs() / o.turning_l;
    assert!((r.rows[0].deviation.unwrap().error - naive).abs() < 1e-12);
}

#[test]
fn ranking_is_bit_identical_whatever_the_threads() {
    let files = osv();
    let sc = thesis_turn();
    let terms = select(&merge(&files).unwrap(), &["Y-r".into(), "N-r".into()]).unwrap();
    let run = |threads| {
        let opts = RankOptions {
            perturbations: vec![0.1, -0.1],
            threads,
            ..RankOptions::default()
        };
        rank(&files, &terms, &sc, &opts, &|_, _| {}).unwrap()
    };
    let one = run(1);
    let text = serde_json::to_string(&one).unwrap();
    for threads in [2, 3, 7] {
        let other = run(threads);
        assert_eq!(one, other);
        // serde_json writes the shortest round-trip form: equal text is equal bits.
        assert_eq!(text, serde_json::to_string(&other).unwrap());
    }
    // Ranked: errors non-increasing.
    let e: Vec<f64> = one
        .rows
        .iter()
        .map(|r| r.deviation.unwrap().error)
        .collect();
    assert!(e.windows(2).all(|w| w[0] >= w[1]), "{e:?}");
}

#[test]
fn y_r_group_holds_every_y_term_with_r() {
    let model = merge(&osv()).unwrap();
    let g = select(&model, &["Y-r".into()]).unwrap();
    let want = names(&[
        "Yr", "Yrr", "Yrrr", "Yrdot", "Yrdotr", "Yrdotrr", "Yrv", "Yrrv", "Yvvr",
    ]);
    assert_eq!(g.len(), want.len(), "{g:?}");
    for t in &want {
        assert!(g.contains(t), "{t}");
    }
    assert!(select(&model, &["Q-r".into()]).is_err());
    assert!(select(&model, &["Y-z".into()]).is_err());
    assert!(select(&model, &["Yvvvv".into()]).is_err());
}

#[test]
fn thesis_significant_pair_at_a_doubling() {
    // The thesis does not state its percentage; doubling each derivative (p = +100 %)
    // gives errors of Tab. 6.7's size, and the same two above 5 %: Y_rrr and Y_rrv.
    let files = osv();
    let opts = RankOptions {
        perturbations: vec![1.0],
        ..RankOptions::default()
    };
    let r = rank(&files, &names(&TAB_6_7), &thesis_turn(), &opts, &|_, _| {}).unwrap();
    let mut sig = r.significant();
    sig.sort();
    assert_eq!(sig, vec!["Yrrr".to_string(), "Yrrv".to_string()]);
}

#[test]
fn replacing_with_own_values_changes_nothing_and_bare_values_match_by_hand() {
    let files = osv();
    let sc = thesis_turn();
    let w = Weights::default();
    let terms = names(&TAB_6_7);
    let same = replacement_study(&files, &files, &terms, &sc, &w).unwrap();
    assert_eq!(same.original, same.replaced);
    assert_eq!(same.deviation.error, 0.0);

    let r = replacement_study(&files, &[bare()], &terms, &sc, &w).unwrap();
    let mut edited = files.clone();
    let b = bare();
    for n in TAB_6_7 {
        // The azimuth file has no Y–r terms: the hull's value is the model's.
        edited[0].derivatives.by_name_mut(n).unwrap().nd = b.derivatives[n].nd;
    }
    let by_hand = sc.turning_parameters(&merge(&edited).unwrap()).unwrap();
    assert_eq!(r.replaced, by_hand);
    // Tab. 6.6: the bare-hull Y–r terms lengthen the advance and raise the drift angle.
    assert!(r.replaced.advance_l > r.original.advance_l);
    assert!(r.replaced.drift_deg > r.original.drift_deg + 2.0);
}

#[test]
fn integrated_preset_stays_near_the_full_model() {
    let files = osv();
    let red = reduce::preset(&files, Preset::Integrated).unwrap();
    assert_eq!(red.file.derivatives["X0"].nd, 0.0);
    assert_eq!(red.kept.len(), 30);
    let sc = thesis_turn();
    let full = sc.turning_parameters(&merge(&files).unwrap()).unwrap();
    let reduced = sc.turning_parameters(&red.file).unwrap();
    let d = pmm::studies::sensitivity::Deviation::between(&reduced, &full, &Weights::default());
    // Stated bound (README): the 30-term model of Eq. 6.22–6.24 turns within 15 %
    // (weighted error) of the 70-term model; measured 12.2 %, mostly from the dropped
    // even terms Y_rr and N_rr (the turn reaches r' = 1.2, four times the tests' r').
    assert!(d.error < 15.0, "{d:?}");
    let mut keep = red.clone();
    for n in ["Yrr", "Nrr"] {
        keep.file
            .derivatives
            .insert(n.parse().unwrap(), files[0].derivatives[n].clone());
    }
    let better = sc.turning_parameters(&keep.file).unwrap();
    let d2 = pmm::studies::sensitivity::Deviation::between(&better, &full, &Weights::default());
    assert!(d2.error < d.error, "{d2:?} vs {d:?}");
}

fn osv_args() -> Vec<String> {
    [
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/azimuth.coefficients.json",
        "--rudder",
        "0",
        "--no-trim",
        "--duration",
        "300",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn cli_sensitivity_writes_the_reference_columns_ranked() {
    let dir = tempfile::tempdir().unwrap();
    let out = pmm()
        .current_dir(root())
        .arg("sensitivity")
        .args(osv_args())
        .args(["--terms", "Y-r", "--perturbation", "1.0", "--out"])
        .arg(dir.path())
        .assert()
        .success();
    let stdout = stdout(&out);
    assert!(stdout.contains("original: advance/L 1.359"), "{stdout}");
    let csv = std::fs::read_to_string(dir.path().join("sensitivity.csv")).unwrap();
    let reference =
        std::fs::read_to_string(root().join("../shared/reference/osv-turning-sensitivity.csv"))
            .unwrap();
    let ref_head = reference
        .lines()
        .next()
        .unwrap()
        .replacen("case", "name", 1);
    let head = csv.lines().next().unwrap();
    assert!(
        head.starts_with(&format!("{ref_head},significant")),
        "{head}"
    );
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 9);
    let err: Vec<f64> = rows.iter().map(|r| r[8].parse().unwrap()).collect();
    assert!(err.windows(2).all(|w| w[0] >= w[1]));
    assert_eq!(rows[0][9], "true");
    for name in [
        "sensitivity.json",
        "sensitivity.md",
        "sensitivity.svg",
        "sensitivity.png",
    ] {
        assert!(dir.path().join(name).exists(), "{name}");
    }
    // The ranking feeds the reduction: significant kept, the other Y–r terms dropped.
    let red = tempfile::tempdir().unwrap();
    pmm()
        .current_dir(root())
        .arg("reduce")
        .args(osv_args())
        .arg("--from")
        .arg(dir.path().join("sensitivity.csv"))
        .args(["--keep", "Yr", "--out"])
        .arg(red.path())
        .assert()
        .success();
    let f = CoefficientFile::read(&red.path().join("reduced.coefficients.json")).unwrap();
    for n in ["Yrrr", "Yrrv", "Yr", "Nr", "Yd"] {
        assert!(f.derivatives.by_name(n).is_some(), "{n} kept");
    }
    for n in ["Yrdot", "Yrv", "Yvvr"] {
        assert!(f.derivatives.by_name(n).is_none(), "{n} dropped");
    }
}

#[test]
fn cli_reduce_integrated_runs_in_the_simulator() {
    let dir = tempfile::tempdir().unwrap();
    let out = pmm()
        .current_dir(root())
        .arg("reduce")
        .args(osv_args())
        .args([
            "--preset",
            "integrated",
            "--campaign",
            "fixtures/osv-tunnel/campaign.json",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    let stdout = stdout(&out);
    assert!(stdout.contains("kept 30 of 70"), "{stdout}");
    assert!(stdout.contains("reduced vs full"), "{stdout}");
    assert!(stdout.contains("tunnel-sway-yaw-2-U2"), "{stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("reduction.json")).unwrap())
            .unwrap();
    // Noise-free records: the full model reconstructs them exactly; the reduced Y and N
    // within the stated 15 % of the range.
    for r in report["reconstruction"].as_array().unwrap() {
        for c in 0..3 {
            assert!(r["full"][c].as_f64().unwrap() < 1e-6, "{r}");
        }
        for c in 1..3 {
            assert!(r["reduced"][c].as_f64().unwrap() < 0.15, "{r}");
        }
    }
    let sim = tempfile::tempdir().unwrap();
    pmm()
        .arg("simulate")
        .arg(dir.path().join("reduced.coefficients.json"))
        .args(["--rudder", "0", "--no-trim", "--duration", "300", "--out"])
        .arg(sim.path())
        .assert()
        .success();
    assert!(sim.path().join("metrics.json").exists());
}

#[test]
fn cli_replace_prints_both_turns() {
    let out = pmm()
        .current_dir(root())
        .arg("replace")
        .args(osv_args())
        .args([
            "--with",
            "fixtures/osv-bare/truth.coefficients.json",
            "--terms",
            "Yr,Yrrr,Yrdot,Yrdotrr,Yrrv,Yvvr",
        ])
        .assert()
        .success();
    let s = stdout(&out);
    assert!(
        s.contains("original") && s.contains("replaced") && s.contains("drift change"),
        "{s}"
    );
}

fn fails(args: &[&str], needle: &str) {
    let out = pmm().current_dir(root()).args(args).assert().code(2);
    let err = stderr(&out);
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
}

#[test]
fn cli_bad_input() {
    let h = "fixtures/osv-sim/hull.coefficients.json";
    fails(&["sensitivity", h, "--terms", "Yqq"], "Yqq");
    fails(&["sensitivity", h, "--terms", "Q-r"], "X, Y or N");
    fails(
        &["sensitivity", h, "--maneuver", "crab"],
        "needs a low-speed hull",
    );
    fails(&["sensitivity", h, "--weights", "0.4,0.4"], "three numbers");
    fails(&["sensitivity", h, "--perturbation", "-1.5"], "−100 %");
    fails(
        &[
            "sensitivity",
            h,
            "--rudder",
            "0",
            "--no-trim",
            "--duration",
            "20",
        ],
        "does not turn through 90°",
    );
    fails(&["reduce", h, "--out", "/tmp/pmm-never"], "--from");
    fails(
        &["reduce", h, "--preset", "tiny", "--out", "/tmp/pmm-never"],
        "bare-hull",
    );
    fails(
        &[
            "reduce",
            h,
            "--preset",
            "integrated",
            "--out",
            "/tmp/pmm-never",
        ],
        "azimuth thrusters",
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("s.csv");
    for (text, needle) in [
        ("name,significant\nYr,maybe\n", ":2: `maybe`"),
        ("case,error\nYr,1\n", "no `name` and `significant`"),
        ("name,significant\nYqq,true\n", "`Yqq` in column `name`"),
    ] {
        std::fs::write(&bad, text).unwrap();
        let b = bad.to_str().unwrap();
        fails(
            &["reduce", h, "--from", b, "--out", "/tmp/pmm-never"],
            needle,
        );
    }
    fails(
        &["replace", h, "--with", "nowhere.json", "--terms", "Yr"],
        "nowhere.json",
    );
    fails(
        &[
            "sensitivity",
            h,
            "fixtures/mariner/mariner.coefficients.json",
        ],
        "differ in lpp",
    );
}

#[test]
fn integrated_preset_takes_thruster_devices_and_balances_their_thrust() {
    let files = vec![
        CoefficientFile::read(&root().join("fixtures/osv-sim/hull.coefficients.json")).unwrap(),
        CoefficientFile::read(&root().join("fixtures/osv-sim/thrusters.coefficients.json"))
            .unwrap(),
    ];
    let red = reduce::preset(&files, Preset::Integrated).unwrap();
    assert_eq!(red.file.azimuth_thrusters.len(), 2);
    let thrust: f64 = red.file.azimuth_thrusters.iter().map(|t| t.x0).sum();
    assert_eq!(red.file.derivatives["X0"].nd, -thrust);
    // X = 0 at U0 on a straight course: the reduced model keeps its speed at first.
    let model = ShipModel::from_file(&red.file).unwrap();
    let (_, f) = model.system(model.u0, 0.0, 0.0, 0.0);
    assert!(f[0].abs() < 1e-6, "{f:?}");
    assert!(thesis_turn().turning_parameters(&red.file).is_ok());
}
