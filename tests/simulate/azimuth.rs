//! Azimuth thrusters as simulator devices (issue 7): the device path against the same
//! Eq. 6.18 terms as derivatives, the corrector and cross-flow against hand
//! calculation, the working modes, and `pmm simulate` with the flags.

use crate::common::{pmm, root, stderr, stdout};

use pmm::coefficients::{CoefficientFile, ThrusterMode};
use pmm::simulate::{
    simulate, turning_metrics, Integrator, Maneuver, Rudder, RunOptions, ShipModel,
};

fn read(name: &str) -> CoefficientFile {
    CoefficientFile::read(&root().join("fixtures/osv-sim").join(name)).unwrap()
}

fn opts() -> RunOptions {
    RunOptions {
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
    }
}

/// The end of a turning circle at a steady command of `deg` degrees.
fn turn_end(model: &ShipModel, deg: f64) -> pmm::simulate::Run {
    let m = Maneuver::Turning(pmm::simulate::Turning {
        angle: deg.to_radians(),
    });
    simulate(model, &m, &opts()).unwrap()
}

fn devices(corrector: bool, crossflow: Option<[f64; 2]>) -> Vec<CoefficientFile> {
    let mut t = read("thrusters.coefficients.json");
    let o = t.azimuth_options.get_or_insert_with(Default::default);
    o.corrector = corrector;
    o.crossflow = crossflow;
    vec![read("hull.coefficients.json"), t]
}

#[test]
fn devices_without_correctors_are_the_eq_6_18_terms() {
    // azimuth.coefficients.json holds 2 × the same terms as derivatives Yd, Yddd, Nd, Nddd
    // and the same X0: the turns must agree to rounding.
    let terms = ShipModel::from_files(&[
        read("hull.coefficients.json"),
        read("azimuth.coefficients.json"),
    ])
    .unwrap();
    let dev = ShipModel::from_files(&devices(false, None)).unwrap();
    for angle in [0.0f64, -15.0, -30.0] {
        let m = Maneuver::Turning(pmm::simulate::Turning {
            angle: angle.to_radians(),
        });
        let a = simulate(&terms, &m, &opts()).unwrap();
        let b = simulate(&dev, &m, &opts()).unwrap();
        let (sa, sb) = (a.states.last().unwrap(), b.states.last().unwrap());
        for (x, y) in [
            (sa.x0, sb.x0),
            (sa.y0, sb.y0),
            (sa.psi, sb.psi),
            (sa.u, sb.u),
            (sa.v, sb.v),
            (sa.r, sb.r),
        ] {
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                "δ {angle}: {x} vs {y}"
            );
        }
    }
}

#[test]
fn corrector_and_crossflow_by_hand() {
    let m = ShipModel::from_files(&devices(true, Some([0.45, 0.75]))).unwrap();
    let th = &m.thrusters[0];
    let (u, v, r, delta, rate) = (1.6, -0.1, 0.03, -0.3, 0.05);
    let s = m.thruster_state(0, u, v, r, delta, rate);
    let va = (1.0 - th.wake) * u;
    let vq = 0.45 * v + 0.75 * r * th.x_m;
    assert!((s.crossflow - vq).abs() < 1e-15);
    assert!((s.inflow - vq.atan2(va)).abs() < 1e-15);
    assert!((s.effective - (delta - vq.atan2(va))).abs() < 1e-15);
    // 2.5 (f + r) with f and r in rev/s.
    let c = 2.5 * (rate + r) / std::f64::consts::TAU;
    assert!((s.corrector - c).abs() < 1e-15);
    let q = 0.5 * m.rho * m.u0 * m.u0 * m.lpp * m.lpp;
    let k = m.rho * th.rate_hz.powi(2) * th.diameter_m.powi(4);
    let e = s.effective;
    let y = (th.yd * e + th.yddd * e.powi(3)) * q + c * delta.cos() * k;
    let x = th.x0 * q - c * delta.sin() * k;
    let n = (th.nd * e + th.nddd * e.powi(3)) * q * m.lpp
        + th.x_m * c * delta.cos() * k
        + th.y_m * c * delta.sin() * k;
    for (a, b) in [(s.force[0], x), (s.force[1], y), (s.force[2], n)] {
        assert!((a - b).abs() <= 1e-9 * b.abs(), "{a} vs {b}");
    }
}

#[test]
fn modes_off_and_fixed() {
    let mut files = devices(false, None);
    files[1].azimuth_thrusters[1].mode = ThrusterMode::Off;
    files[1].azimuth_thrusters[0].mode = ThrusterMode::Fixed(-20.0);
    let m = ShipModel::from_files(&files).unwrap();
    assert_eq!(m.thruster_state(1, 2.0, 0.0, 0.0, 0.3, 0.0).force, [0.0; 3]);
    let s = m.thruster_state(0, 2.0, 0.0, 0.0, 0.3, 0.1);
    assert!((s.angle - (-20f64).to_radians()).abs() < 1e-15);
    assert!(s.force[1] < 0.0);
}

#[test]
fn turning_tightens_with_the_azimuth_angle_and_the_correctors_cost_a_little() {
    // Fig. 6.30: the tactical diameter falls as both thrusters turn to port (−15, −30°);
    // Fig. 6.27, 6.29: the corrector and the cross-flow each widen the circle.
    let turn = |files: &[CoefficientFile], deg: f64| {
        let model = ShipModel::from_files(files).unwrap();
        let run = turn_end(&model, deg);
        turning_metrics(&run, model.lpp, model.u0)
            .tactical_diameter_m
            .unwrap()
    };
    let plain = devices(false, None);
    let corr = devices(true, None);
    let cross = devices(true, Some([0.45, 0.75]));
    let t: Vec<f64> = [0.0, -15.0, -30.0]
        .iter()
        .map(|d| turn(&corr, *d))
        .collect();
    assert!(t[0] > t[1] && t[1] > t[2], "{t:?}");
    assert!(turn(&corr, 0.0) > turn(&plain, 0.0));
    assert!(turn(&cross, 0.0) > turn(&corr, 0.0));
}

#[test]
fn effective_angles_near_tab_6_14() {
    // Tab. 6.14 "thruster inflow angle" 18.614, 7.615, −4.686° at δ = 0, −15, −30°, with
    // c1 = 0.45, c2 = 0.75. This model (mass, thruster positions assumed) gives 19.5,
    // 9.1, −2.3°; the check holds them within 3°.
    let model = ShipModel::from_files(&devices(true, Some([0.45, 0.75]))).unwrap();
    for (deg, tab) in [(0.0f64, 18.614), (-15.0, 7.615), (-30.0, -4.686)] {
        let run = turn_end(&model, deg);
        let s = run.states.last().unwrap();
        let t = model.thruster_state(0, s.u, s.v, s.r, s.delta, 0.0);
        let e = t.effective.to_degrees();
        assert!((e - tab).abs() < 3.0, "δ {deg}: {e:.3}° vs {tab}°");
    }
}

#[test]
fn cli_simulate_with_devices_and_flags() {
    let dir = tempfile::tempdir().unwrap();
    let out = pmm()
        .current_dir(root())
        .args([
            "simulate",
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--rudder",
            "60",
            "--max-rudder",
            "60",
            "--side",
            "starboard",
            "--thruster",
            "starboard=off",
            "--crossflow",
            "0.45,0.75",
            "--no-trim",
            "--duration",
            "300",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    let s = stdout(&out);
    assert!(s.contains("thruster starboard (off)"), "{s}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(m["thrusters"].as_array().unwrap().len(), 2);
    assert_eq!(m["azimuth_options"]["crossflow"][0], 0.45);
    assert!(m["tactical_diameter_l"].as_f64().is_some());
    let fails = |args: &[&str], needle: &str| {
        let o = pmm().current_dir(root()).args(args).assert().code(2);
        let e = stderr(&o);
        assert!(e.contains(needle), "expected `{needle}` in {e}");
    };
    let base = [
        "simulate",
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/thrusters.coefficients.json",
    ];
    let with = |x: &[&'static str]| -> Vec<&'static str> {
        base.iter().copied().chain(x.iter().copied()).collect()
    };
    fails(&with(&["--thruster", "bow=off"]), "no thruster `bow`");
    fails(&with(&["--thruster", "port=sideways"]), "NAME=fixed:DEG");
    fails(
        &[
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--no-corrector",
        ],
        "azimuth_thrusters",
    );
}
