//! The low-speed hull and the crab (issue 17): the cross-flow integrals against a naive
//! strip sum, the steady crab speed against its closed form, the handover (no change
//! where the identified terms hold, the compiled and term-by-term forms agree), the
//! crab maneuver's heading hold, and every kind of bad input.

use std::path::PathBuf;

use crate::common::*;
use pmm::coefficients::CoefficientFile;
use pmm::devices::low_speed::{CrossFlowDrag, LowSpeed};
use pmm::simulate::{simulate, Integrator, Maneuver, Rudder, RunOptions, ShipModel};
use proptest::prelude::*;
use serde_json::{json, Value};

fn hull(cd: CrossFlowDrag) -> LowSpeed {
    LowSpeed {
        handover_u_m_s: [0.9, 1.8],
        draft_m: 5.0,
        x_aft_m: -37.2,
        x_fore_m: 37.2,
        drag_coefficient: cd,
        resistance_at_u0_n: 15_565.9,
        source: None,
    }
}

/// The strip sum of Fossen's `crossFlowDrag`, with many strips (midpoint rule).
fn naive(l: &LowSpeed, rho: f64, v: f64, r: f64) -> [f64; 2] {
    let n = 200_000;
    let dx = (l.x_fore_m - l.x_aft_m) / n as f64;
    let (mut y, mut m) = (0.0, 0.0);
    for i in 0..n {
        let x = l.x_aft_m + (i as f64 + 0.5) * dx;
        let c = v + x * r;
        let q = -0.5 * rho * l.draft_m * l.drag_at(x) * c.abs() * c * dx;
        y += q;
        m += q * x;
    }
    [y, m]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The exact piecewise Gauss integrals equal the naive strip sum (to its own
    /// O(dx²) error), for one C_D and for a table, with and without the point where
    /// v + x r changes sign inside the length.
    #[test]
    fn cross_flow_drag_matches_a_naive_strip_sum(
        v in -2.0f64..2.0,
        r in -0.06f64..0.06,
        table in proptest::bool::ANY,
    ) {
        let cd = if table {
            CrossFlowDrag::Table(vec![[-30.0, 0.9], [0.0, 0.6], [25.0, 0.7], [40.0, 1.1]])
        } else {
            CrossFlowDrag::Uniform(0.67)
        };
        let l = hull(cd);
        let exact = l.cross_flow(1025.0, v, r);
        let slow = naive(&l, 1025.0, v, r);
        let scale = 0.5 * 1025.0 * 5.0 * 1.1 * (v.abs() + 37.2 * r.abs()).powi(2) * 74.4;
        prop_assert!((exact[0] - slow[0]).abs() <= 1e-6 * scale, "{exact:?} {slow:?}");
        prop_assert!((exact[1] - slow[1]).abs() <= 1e-6 * scale * 37.2, "{exact:?} {slow:?}");
    }
}

/// Pure yaw about the middle of a uniform hull: Y = 0 and
/// N = −½ρ T C_D r|r| ∫ x³ sign(x) dx = −½ρ T C_D r|r| L⁴/32, by hand.
#[test]
fn pure_yaw_gives_the_moment_computed_by_hand() {
    let l = hull(CrossFlowDrag::Uniform(0.67));
    let r = 0.01;
    let [y, n] = l.cross_flow(1025.0, 0.0, r);
    let by_hand = -0.5 * 1025.0 * 5.0 * 0.67 * r * r * 74.4f64.powi(4) / 32.0;
    assert!(y.abs() < 1e-9, "{y}");
    assert!((n - by_hand).abs() < 1e-9 * by_hand.abs(), "{n} {by_hand}");
}

/// The handover weight: 0 and 1 at its ends, monotone, with zero slope at both ends.
#[test]
fn the_handover_weight_is_smooth_and_monotone() {
    let l = hull(CrossFlowDrag::Uniform(0.67));
    assert_eq!(l.weight(0.0), 0.0);
    assert_eq!(l.weight(0.9), 0.0);
    assert_eq!(l.weight(1.8), 1.0);
    assert_eq!(l.weight(2.0), 1.0);
    assert!((l.weight(1.35) - 0.5).abs() < 1e-12);
    let mut last = 0.0;
    for i in 0..=900 {
        let w = l.weight(0.9 + i as f64 * 0.001);
        assert!(w >= last);
        last = w;
    }
    let h = 1e-6;
    assert!((l.weight(0.9 + h) - l.weight(0.9)) / h < 1e-4);
    assert!((l.weight(1.8) - l.weight(1.8 - h)) / h < 1e-4);
}

/// A file with the ship, a low-speed hull and a tunnel thruster at the origin: pushed
/// sideways from rest by F, it reaches v = √(2F / (ρ T C_D L))) and does not yaw.
fn side_push_files(setting: f64) -> Vec<CoefficientFile> {
    let text = json!({
        "format": "pmm-coefficients/1",
        "name": "a box pushed sideways",
        "ship": {"lpp": 74.4, "rho": 1025.0, "mass": 4.8e6, "izz": 1.66e9},
        "reference_speed": 2.0,
        "derivatives": {"Yvdot": {"nd": -0.0138}, "Nrdot": {"nd": -0.00068}},
        "low_speed": {
            "handover_u_m_s": [0.9, 1.8], "draft_m": 5.0, "x_aft_m": -37.2,
            "x_fore_m": 37.2, "drag_coefficient": 0.67, "resistance_at_u0_n": 15565.9
        },
        "tunnel_thrusters": [{
            "name": "mid", "x_m": 0.0, "diameter_m": 1.93, "rate_hz": 5.2917,
            "thrust_ratio": 0.68, "kt_line": [-0.6, 0.98826], "setting": setting
        }]
    })
    .to_string();
    vec![CoefficientFile::parse(&text, std::path::Path::new("box.json")).unwrap()]
}

fn from_rest(duration: f64) -> RunOptions {
    RunOptions {
        step: 0.2,
        duration,
        integrator: Integrator::Rk4,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: false,
        rudder: Rudder {
            max_angle: 0.6,
            max_rate: 0.04,
            lag: 0.0,
        },
        tunnel_commands: Vec::new(),
        initial: Some([0.0, 0.0, 0.0]),
    }
}

#[test]
fn a_side_force_gives_the_steady_crab_speed_of_the_closed_form() {
    for setting in [1.0, -0.5] {
        let files = side_push_files(setting);
        let model = ShipModel::from_files(&files).unwrap();
        let (_, _, yr) = files[0].tunnel_thrusters[0].bollard(1025.0).unwrap();
        let force = setting * f64::abs(setting) * yr;
        let run = simulate(
            &model,
            &Maneuver::Turning(pmm::simulate::Turning { angle: 0.0 }),
            &from_rest(2000.0),
        )
        .unwrap();
        assert!(run.validity.is_valid(), "{:?}", run.validity.messages());
        let last = run.states.last().unwrap();
        let closed = force.signum() * (2.0 * force.abs() / (1025.0 * 5.0 * 0.67 * 74.4)).sqrt();
        assert!(
            (last.v - closed).abs() < 1e-6 * closed.abs(),
            "{} {closed}",
            last.v
        );
        assert!(last.r.abs() < 1e-12 && last.u.abs() < 1e-12 && last.psi.abs() < 1e-12);
        // 90° of drift at rest is the low-speed hull's domain: not a divergence.
        assert!((last.drift().to_degrees().abs() - 90.0).abs() < 1e-9);
        let low = run.validity.low_speed.as_ref().unwrap();
        assert_eq!(low.share_low_speed, 1.0);
        assert!(low.share_tunnel_sideways > 0.99);
    }
}

fn read(path: &str) -> CoefficientFile {
    CoefficientFile::read(&root().join(path)).unwrap()
}

/// Where the forward speed stays above the handover, a low-speed file changes no bit
/// of a run (the Mariner's 35° turn slows to 0.78 U0).
#[test]
fn above_the_handover_a_low_speed_hull_changes_nothing() {
    let mariner = read("fixtures/mariner/mariner.coefficients.json");
    let mut low = mariner.clone();
    low.name = "low".into();
    low.derivatives.clear();
    low.low_speed = Some(LowSpeed {
        handover_u_m_s: [1.0, 3.0],
        ..hull(CrossFlowDrag::Uniform(0.8))
    });
    low.covariance = None;
    let plain = ShipModel::from_files(std::slice::from_ref(&mariner)).unwrap();
    let with = ShipModel::from_files(&[mariner, low]).unwrap();
    let opts = RunOptions {
        initial: None,
        trim: true,
        ..from_rest(600.0)
    };
    let turn = Maneuver::Turning(pmm::simulate::Turning { angle: -0.6 });
    let a = simulate(&plain, &turn, &opts).unwrap();
    let b = simulate(&with, &turn, &opts).unwrap();
    assert!(b.states.iter().all(|s| s.u > 3.0));
    assert_eq!(a.states, b.states);
    assert_eq!(b.validity.low_speed.as_ref().unwrap().share_handover, 0.0);
}

/// In the upper handover band (u = 1.4 m/s, w = 0.58) the identified terms carry most
/// of the force, so a drift beyond 60° (U/U0 1.44, below the speed bound) still stops
/// the run.
#[test]
fn the_drift_bound_holds_where_the_identified_terms_carry_the_force() {
    let files = [
        read("fixtures/osv-sim/hull-bare.coefficients.json"),
        read("fixtures/osv-sim/low-speed.coefficients.json"),
    ];
    let model = ShipModel::from_files(&files).unwrap();
    let opts = RunOptions {
        initial: Some([1.4, 2.52, 0.0]),
        ..from_rest(10.0)
    };
    let run = simulate(
        &model,
        &Maneuver::Turning(pmm::simulate::Turning { angle: 0.0 }),
        &opts,
    )
    .unwrap();
    let d = run.validity.diverged.expect("drift beyond 60° at U0");
    assert_eq!(d.kind, pmm::simulate::DivergenceKind::Drift);
}

struct Crab {
    _dir: tempfile::TempDir,
    bow: PathBuf,
}

/// The thesis's bow thruster (Tab. 4.11, λ = 0.68) 30 m forward of G, as a device.
fn crab_files() -> Crab {
    let dir = tempfile::tempdir().unwrap();
    let bow = crate::common::bow_thruster(dir.path());
    Crab { _dir: dir, bow }
}

fn crab_args(c: &Crab, side: &str, out: &std::path::Path) -> Vec<String> {
    let f = |p: &str| root().join(p).to_string_lossy().into_owned();
    vec![
        "simulate".into(),
        f("fixtures/osv-sim/hull-bare.coefficients.json"),
        c.bow.to_string_lossy().into_owned(),
        f("fixtures/osv-sim/thrusters.coefficients.json"),
        f("fixtures/osv-sim/low-speed.coefficients.json"),
        "--maneuver".into(),
        "crab".into(),
        "--side".into(),
        side.into(),
        "--duration".into(),
        "300".into(),
        "--out".into(),
        out.to_string_lossy().into_owned(),
    ]
}

/// The OSV crabs from rest, the bow thruster holding the heading: the two sides mirror
/// each other, the heading stays within 1°, and at the end the side forces balance the
/// cross-flow drag: bow s|s| Y_r + azimuths' open-water thrust = ½ρ T C_D L v².
#[test]
fn the_osv_crabs_sideways_holding_its_heading() {
    let c = crab_files();
    let mut metrics = Vec::new();
    for side in ["starboard", "port"] {
        let out = c._dir.path().join(side);
        let text = pmm_ok(crab_args(&c, side, &out));
        assert_has(
            &text,
            &["crab: sway", "steady", "low-speed hull: 100 % of the run"],
        );
        let m: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap())
                .unwrap();
        assert_eq!(m["maneuver"], "crab");
        assert_eq!(m["valid"], true);
        metrics.push(m);
    }
    let get = |m: &Value, k: &str| m[k].as_f64().unwrap();
    let (s, p) = (&metrics[0], &metrics[1]);
    // Mirrors, but for the identified hull's small asymmetric added masses
    // (X_v̇, Y_u̇, N_u̇), which hold at every speed.
    assert!((get(s, "crab_speed_m_s") / get(p, "crab_speed_m_s") - 1.0).abs() < 1e-3);
    assert!(get(s, "heading_max_deg").abs() < 1.0);
    assert!(get(s, "hold_saturated_share") == 0.0);
    assert!((get(s, "hold_setting_end") / get(p, "hold_setting_end") + 1.0).abs() < 1e-3);
    let v = get(s, "crab_speed_m_s");
    let bow = 259_007.0 * get(s, "hold_setting_end").powi(2);
    let azimuth = |c: usize| -> f64 {
        s["thrusters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["end"]["force"][c].as_f64().unwrap())
            .sum()
    };
    // The hull's lift at the small speed ahead u: ½ρL²|u| (Y′v v + Y′r L r), N with L³.
    let csv = std::fs::read_to_string(c._dir.path().join("starboard/trajectory.csv")).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let (u, r) = (last[4], last[6]);
    let hull = read("fixtures/osv-sim/hull-bare.coefficients.json");
    let nd = |k: &str| hull.derivatives[k].nd;
    let q = 0.5 * 1025.0 * 74.4f64.powi(2) * u.abs();
    let lift = q * (nd("Yv") * v + nd("Yr") * 74.4 * r);
    let lift_n = q * 74.4 * (nd("Nv") * v + nd("Nr") * 74.4 * r);
    let drag = 0.5 * 1025.0 * 5.0 * 0.67 * 74.4 * v * v;
    assert!(
        ((bow + azimuth(1) + lift) / drag - 1.0).abs() < 1e-4,
        "{bow} + {} + {lift} vs {drag}",
        azimuth(1)
    );
    // The yaw moments balance too: 30 m · bow against the azimuth thrusters' and the
    // lift's.
    assert!(((30.0 * bow + lift_n) / -azimuth(2) - 1.0).abs() < 1e-4);
}

/// A crab needs a low-speed hull, azimuth thrusters and a tunnel thruster; the bow
/// thruster it holds the heading with takes no commands; every number is checked.
#[test]
fn bad_crabs_and_bad_low_speed_files_are_errors() {
    let c = crab_files();
    let out = c._dir.path().join("bad");
    let base = crab_args(&c, "starboard", &out);
    let without = |skip: &str| -> Vec<String> {
        base.iter()
            .filter(|a| !a.ends_with(skip))
            .cloned()
            .collect()
    };
    let mut extra = base.clone();
    extra.extend(["--tunnel".into(), "bow=1".into()]);
    let mut period = base.clone();
    period.extend(["--heading-period".into(), "0".into()]);
    for (args, needle) in [
        (
            without("low-speed.coefficients.json"),
            "a crab needs a low-speed hull",
        ),
        (
            without("bow.coefficients.json"),
            "a crab needs a tunnel thruster",
        ),
        (
            without("thrusters.coefficients.json"),
            "a crab needs a working azimuth thruster",
        ),
        (extra, "the crab sets tunnel thruster `bow` itself"),
        (period, "the crab's heading period is 0 s"),
    ] {
        let a = pmm().args(&args).assert().code(2);
        assert_has(&stderr(&a), &[needle, "fix:"]);
    }
    // Bad low-speed files.
    let low: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/osv-sim/low-speed.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    let edits: [(&str, Value, &str); 6] = [
        (
            "handover_u_m_s",
            json!([1.8, 0.9]),
            "is not 0 ≤ u_a < u_b ≤ U0",
        ),
        (
            "handover_u_m_s",
            json!([0.5, 2.5]),
            "is not 0 ≤ u_a < u_b ≤ U0",
        ),
        ("draft_m", json!(0), "draft_m = 0 is not positive"),
        (
            "drag_coefficient",
            json!([[0, 0.6], [-10, 0.7]]),
            "does not increase at row 1",
        ),
        (
            "drag_coefficient",
            json!(-0.2),
            "drag_coefficient = -0.2 is not ≥ 0",
        ),
        ("x_fore_m", json!(-40), "not an aft end behind a fore end"),
    ];
    for (key, value, needle) in edits {
        let mut v = low.clone();
        v["low_speed"][key] = value;
        let p = c._dir.path().join("low.json");
        std::fs::write(&p, v.to_string()).unwrap();
        let mut args = without("low-speed.coefficients.json");
        args.insert(1, p.to_string_lossy().into_owned());
        let a = pmm().args(&args).assert().code(2);
        assert_has(&stderr(&a), &[needle, "fix:"]);
    }
    // Two low-speed files; azimuth thrusters without open-water tables.
    let mut twice = base.clone();
    twice.insert(
        1,
        root()
            .join("fixtures/osv-sim/low-speed.coefficients.json")
            .to_string_lossy()
            .into_owned(),
    );
    let a = pmm().args(&twice).assert().code(2);
    assert_has(&stderr(&a), &["both carry `low_speed`"]);
    let mut th: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/osv-sim/thrusters.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    th["azimuth_thrusters"][1]
        .as_object_mut()
        .unwrap()
        .remove("open_water");
    let p = c._dir.path().join("th.json");
    std::fs::write(&p, th.to_string()).unwrap();
    let mut args = without("thrusters.coefficients.json");
    args.insert(1, p.to_string_lossy().into_owned());
    let a = pmm().args(&args).assert().code(2);
    assert_has(
        &stderr(&a),
        &[
            "azimuth thruster `starboard` has no `open_water` table",
            "fix:",
        ],
    );
    th["azimuth_thrusters"][1]["open_water"] = json!([[0.2, 0.6], [0.1, 0.7]]);
    std::fs::write(&p, th.to_string()).unwrap();
    let a = pmm().args(&args).assert().code(2);
    assert_has(
        &stderr(&a),
        &["open_water: the first column does not increase"],
    );
}

/// An open-water table that stops short of the crab's advance ratio is reported as
/// outside its table, and the identified envelope is not checked where the low-speed
/// hull alone carries the force.
#[test]
fn a_crab_beyond_the_open_water_table_says_so() {
    let c = crab_files();
    let mut th: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/osv-sim/thrusters.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    for k in 0..2 {
        th["azimuth_thrusters"][k]["open_water"] = json!([[0.0, 0.713], [0.2, 0.584]]);
    }
    let p = c._dir.path().join("th.json");
    std::fs::write(&p, th.to_string()).unwrap();
    let out = c._dir.path().join("short");
    let args: Vec<String> = crab_args(&c, "starboard", &out)
        .into_iter()
        .map(|a| {
            if a.ends_with("thrusters.coefficients.json") {
                p.to_string_lossy().into_owned()
            } else {
                a
            }
        })
        .collect();
    let text = pmm_ok(args);
    assert_has(
        &text,
        &["outside the tested motion: J (the azimuth thrusters' open-water table) reaches"],
    );
    assert!(!text.contains("Δu′"), "{text}");
}

/// The pipeline, whose reference maneuver is a turning circle, refuses a crab; the
/// sensitivity study ranks a crab by its speed; the uncertainty of a crab says that the
/// low-speed hull's values are not drawn.
#[test]
fn the_pipeline_refuses_a_crab_sensitivity_ranks_it_by_its_speed() {
    let c = crab_files();
    let id = c._dir.path().join("id");
    pmm_ok([
        "identify",
        root()
            .join("fixtures/osv-bare/campaign.json")
            .to_str()
            .unwrap(),
        "--out",
        id.to_str().unwrap(),
    ]);
    let mut args = crab_args(&c, "starboard", &c._dir.path().join("u"));
    args[1] = id
        .join("bare.coefficients.json")
        .to_string_lossy()
        .into_owned();
    args.truncate(args.len() - 2); // no --out
    let mut sensitivity = args.clone();
    sensitivity[0] = "sensitivity".into();
    sensitivity.extend(["--terms".into(), "Yv,Nr".into()]);
    let out = pmm().args(&sensitivity).assert().success();
    assert_has(&stdout(&out), &["ranked by crab_speed_m_s"]);
    let out = pmm()
        .arg("run")
        .arg(root().join("fixtures/osv-bare/campaign.json"))
        .arg("--with")
        .arg(root().join("fixtures/osv-sim/low-speed.coefficients.json"))
        .args(["--maneuver", "crab", "--out"])
        .arg(c._dir.path().join("run"))
        .assert()
        .code(2);
    assert_has(
        &stderr(&out),
        &["the pipeline's reference maneuver is a turning circle"],
    );
    args[0] = "uncertainty".into();
    args.extend(["--samples", "8", "--seed", "1"].map(String::from));
    let text = pmm_ok(args);
    assert_has(
        &text,
        &[
            "crab_speed_m_s: nominal",
            "the low-speed hull carries 100 % of the nominal run alone",
        ],
    );
}

/// Below the handover the hull is the cross-flow drag, the resistance and the lift of
/// the identified linear terms scaled by |u|/U0, computed here by hand; the identified
/// nonlinear and constant terms are left out.
#[test]
fn below_the_handover_the_hull_is_cross_flow_resistance_and_scaled_lift() {
    let text = json!({
        "format": "pmm-coefficients/1",
        "name": "lift",
        "ship": {"lpp": 74.4, "rho": 1025.0, "mass": 4.8e6, "izz": 1.66e9},
        "reference_speed": 2.0,
        "derivatives": {
            "Yv": {"nd": -0.02}, "Yr": {"nd": 0.004}, "Nv": {"nd": -0.006}, "Nr": {"nd": -0.003},
            "Yvvv": {"nd": -0.1}, "Y0": {"nd": 0.001}, "Xu": {"nd": -0.002}
        },
        "low_speed": {
            "handover_u_m_s": [0.9, 1.8], "draft_m": 5.0, "x_aft_m": -37.2,
            "x_fore_m": 37.2, "drag_coefficient": 0.67, "resistance_at_u0_n": 15565.9
        }
    })
    .to_string();
    let file = CoefficientFile::parse(&text, std::path::Path::new("lift.json")).unwrap();
    let model = ShipModel::from_files(&[file]).unwrap();
    let (u, v, r) = (-0.6, 0.4, 0.003);
    let (_, f) = model.system(u, v, r, 0.0);
    let l = hull(CrossFlowDrag::Uniform(0.67));
    let [cy, cn] = l.cross_flow(1025.0, v, r);
    let q = 0.5 * 1025.0 * 74.4f64.powi(2) * u.abs();
    let y = cy + q * (-0.02 * v + 0.004 * 74.4 * r);
    let n = cn + q * 74.4 * (-0.006 * v - 0.003 * 74.4 * r);
    // Rigid-body terms are separate: X = −R0 u|u|/U0² + m v r, Y − m u r.
    let x = -15565.9 * u * u.abs() / 4.0 + 4.8e6 * v * r;
    let y = y - 4.8e6 * u * r;
    for (got, want) in [(f[0], x), (f[1], y), (f[2], n)] {
        assert!((got - want).abs() < 1e-9 * want.abs(), "{got} {want}");
    }
}

/// A crab started at 1.5 m/s ahead asks more of the bow thruster than it has: the run
/// says that it was at its limit and could not hold the heading.
#[test]
fn a_crab_beyond_the_bow_thruster_says_it_could_not_hold_the_heading() {
    let c = crab_files();
    let mut args = crab_args(&c, "starboard", &c._dir.path().join("fast"));
    args.extend(["--initial".into(), "1.5,0,0".into()]);
    let text = pmm_ok(args);
    assert_has(
        &text,
        &["at its limit 100 % of the run: there it could not hold the heading"],
    );
}
