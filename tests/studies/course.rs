//! Sensitivity by one measure of any maneuver (issue 39): the spiral's loop width of the
//! KVLCC2, the pull-out's half time of the (course-stable) Mariner, each row against the
//! maneuver simulated by hand with the derivative scaled in the file, and the CLI.

use crate::common::{pmm, root, stderr, stdout};
use pmm::coefficients::CoefficientFile;
use pmm::simulate::{output, simulate, Maneuver, MeasureSet, PullOut, ShipModel, Spiral};
use pmm::studies::sensitivity::{rank_by_measure, MeasureScenario, RankOptions, Target};

fn file(path: &str) -> CoefficientFile {
    CoefficientFile::read(&root().join(path)).unwrap()
}

/// The maneuver with the CLI's defaults: adaptive steps sampled every L/(20 U0), from
/// the trimmed approach, a 35° rudder at 2.32°/s.
fn scenario(model: &ShipModel, maneuver: Maneuver, measure: Option<&str>) -> MeasureScenario {
    MeasureScenario {
        maneuver: maneuver.clone(),
        options: pmm::simulate::RunOptions {
            step: 0.05 * model.lpp / model.u0,
            duration: pmm::simulate::Maneuvering::duration(maneuver.logic()).unwrap_or(1000.0),
            integrator: pmm::simulate::Integrator::Adaptive,
            tolerance: pmm::simulate::Tolerance::default(),
            trim: true,
            rudder: pmm::simulate::Rudder {
                max_angle: 35f64.to_radians(),
                max_rate: 2.32f64.to_radians(),
                lag: 0.0,
            },
            tunnel_commands: Vec::new(),
            initial: None,
        },
        measure: measure.map(str::to_string),
    }
}

/// The scenario's maneuver simulated on `f` and measured, independently of the study.
fn measured(f: &CoefficientFile, sc: &MeasureScenario) -> Option<MeasureSet> {
    let m = ShipModel::from_file(f).unwrap();
    let run = simulate(&m, &sc.maneuver, &sc.options).unwrap();
    output::measure(&m, &sc.maneuver, &sc.options, &run).set
}

#[test]
fn the_kvlcc2_spiral_ranks_by_its_loop_and_each_row_is_the_hand_scaled_spiral() {
    let f = file("fixtures/kvlcc2/mmg-published.coefficients.json");
    let model = ShipModel::from_file(&f).unwrap();
    let lu = model.lpp / model.u0;
    let spiral = Spiral::dieudonne((-20f64).to_radians(), 5f64.to_radians(), 40.0 * lu).unwrap();
    let sc = scenario(&model, Maneuver::Spiral(spiral), None);
    let targets = [
        Target::Mmg("mmg.hull.Nv".into()),
        Target::Mmg("mmg.hull.Nrrr".into()),
    ];
    let r = rank_by_measure(
        std::slice::from_ref(&f),
        &targets,
        &sc,
        &RankOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(r.measure, "loop_width_deg");
    let loop_of = |f: &CoefficientFile| match measured(f, &sc) {
        Some(MeasureSet::Spiral(s)) => s.loop_width_deg,
        other => panic!("{other:?}"),
    };
    assert_eq!(r.original, loop_of(&f));
    assert!(
        r.original > 0.1,
        "the KVLCC2 is course-unstable: {}",
        r.original
    );
    for row in &r.rows {
        // Independent path: the parameter scaled in the file's JSON text.
        let mut text: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                root().join("fixtures/kvlcc2/mmg-published.coefficients.json"),
            )
            .unwrap(),
        )
        .unwrap();
        let key = row.name.strip_prefix("mmg.hull.").unwrap();
        let v = &mut text["mmg"]["hull"][key];
        let scaled = if v.is_object() { &mut v["value"] } else { v };
        *scaled = serde_json::json!(scaled.as_f64().unwrap() * 1.1);
        let dir = std::env::temp_dir().join(format!("pmm-course-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("{key}.coefficients.json"));
        std::fs::write(&p, text.to_string()).unwrap();
        let hand = loop_of(&CoefficientFile::read(&p).unwrap());
        assert!(
            (row.value.unwrap() - hand).abs() < 1e-12,
            "{}: {:?} vs {hand}",
            row.name,
            row.value
        );
        let naive = (hand - r.original).abs() / r.original * 100.0;
        assert!((row.error_percent.unwrap() - naive).abs() < 1e-9);
        assert_eq!(row.significant, naive > 5.0);
    }
    // N′v drives the loop (the stability criterion's N′v·(Y′r − m′) term); N′rrr does not.
    assert_eq!(r.rows[0].name, "mmg.hull.Nv");
    assert!(
        r.rows[0].significant && !r.rows[1].significant,
        "{:?}",
        r.rows
    );
}

#[test]
fn a_stable_ship_ranks_by_the_pull_outs_half_time_and_its_spiral_says_why_not() {
    let f = file("fixtures/mariner/mariner.coefficients.json");
    let model = ShipModel::from_file(&f).unwrap();
    let lu = model.lpp / model.u0;
    let pull = scenario(
        &model,
        Maneuver::PullOut(PullOut::new(20f64.to_radians(), 40.0 * lu)),
        None,
    );
    let targets: Vec<Target> = ["Nv", "Nr", "Xu"]
        .iter()
        .map(|n| Target::Term(n.parse().unwrap()))
        .collect();
    let r = rank_by_measure(
        std::slice::from_ref(&f),
        &targets,
        &pull,
        &RankOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(r.measure, "first.half_time_s");
    let half = |f: &CoefficientFile| match measured(f, &pull) {
        Some(MeasureSet::PullOut(p)) => (p.stable, p.first.half_time_s.unwrap()),
        other => panic!("{other:?}"),
    };
    let (stable, t0) = half(&f);
    assert!(stable);
    assert_eq!(r.original, t0);
    let mut nv = f.clone();
    nv.derivatives.by_name_mut("Nv").unwrap().nd *= 1.1;
    let row = r.rows.iter().find(|x| x.name == "Nv").unwrap();
    assert_eq!(row.value.unwrap(), half(&nv).1);
    // A yaw-damping increase (N′r more negative) shortens the decay, N′v (more
    // destabilizing) lengthens it: the half time moves as course stability does.
    let nr = r.rows.iter().find(|x| x.name == "Nr").unwrap();
    assert!(
        row.change.unwrap() > 0.0 && nr.change.unwrap() < 0.0,
        "{:?}",
        r.rows
    );
    // The Mariner's spiral has no loop: the study says so and names what can rank.
    let sp = scenario(
        &model,
        Maneuver::Spiral(
            Spiral::dieudonne((-20f64).to_radians(), 5f64.to_radians(), 40.0 * lu).unwrap(),
        ),
        None,
    );
    let e = rank_by_measure(
        std::slice::from_ref(&f),
        &targets,
        &sp,
        &RankOptions::default(),
        &|_, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no loop") && e.contains("⟨maneuver=pullout⟩"),
        "{e}"
    );
    let named = MeasureScenario {
        measure: Some("loop_width_deg".into()),
        ..sp
    };
    let e = rank_by_measure(&[f], &targets, &named, &RankOptions::default(), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`loop_width_deg` is 0 in the reference spiral"),
        "{e}"
    );
}

#[test]
fn cli_sensitivity_of_a_spiral_and_a_pull_out() {
    let out = std::env::temp_dir().join(format!("pmm-course-cli-{}", std::process::id()));
    let k = "fixtures/kvlcc2/mmg-published.coefficients.json";
    let o = pmm()
        .current_dir(root())
        .args([
            "sensitivity",
            k,
            "--maneuver",
            "spiral",
            "--terms",
            "mmg.hull.Nv,mmg.hull.Yv",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let text = stdout(&o);
    assert!(text.contains("ranked by loop_width_deg"), "{text}");
    assert!(stderr(&o).contains("significant (error > 5 %)"));
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).unwrap();
    assert!(
        csv.starts_with(
            "name,value,change,error_percent,significant,perturbation,rank\nmmg.hull.Nv,"
        ),
        "{csv}"
    );
    for f in [
        "sensitivity.json",
        "sensitivity.md",
        "sensitivity.svg",
        "sensitivity.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let m = "fixtures/mariner/mariner.coefficients.json";
    let o = pmm()
        .current_dir(root())
        .args([
            "sensitivity",
            m,
            "--maneuver",
            "pullout",
            "--terms",
            "Nv",
            "--format",
            "json",
        ])
        .assert()
        .success();
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["measure"], "first.half_time_s");
    assert_eq!(j["maneuver"], "pullout");
    // A zig-zag ranks by its first overshoot, and a turn by a measure when one is named.
    for (args, measure) in [
        (vec!["--maneuver", "zigzag"], "overshoot1_deg"),
        (
            vec!["--measure", "tactical_diameter_m"],
            "tactical_diameter_m",
        ),
    ] {
        let o = pmm()
            .current_dir(root())
            .args(["sensitivity", m, "--terms", "Nr", "--format", "json"])
            .args(args)
            .assert()
            .success();
        let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(j["measure"], measure);
        assert!(j["rows"][0]["error_percent"].as_f64().unwrap() > 0.0, "{j}");
    }
    for (args, needle) in [
        (vec!["--maneuver", "spiral"], "--maneuver pullout"),
        (
            vec!["--maneuver", "spiral", "--measure", "nope"],
            "reports no measure `nope`; it reports loop_width_deg",
        ),
    ] {
        let o = pmm()
            .current_dir(root())
            .args(["sensitivity", m])
            .args(args)
            .assert()
            .code(2);
        assert!(stderr(&o).contains(needle), "{}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(out);
}
