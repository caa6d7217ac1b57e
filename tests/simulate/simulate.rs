//! The simulator against analytical cases, its integrators' order of convergence, the
//! trim, and the Mariner's independence of the step.

use crate::common::root;

use pmm::coefficients::CoefficientFile;
use pmm::simulate::*;

/// A coefficient file from (name, nd) pairs; L = 100 m, ρ = 1025, U0 = 5 m/s,
/// m' = 0.01, I'zz = 0.0005, x_G = 0.
fn model(terms: &[(&str, f64)], rigid: &str) -> ShipModel {
    let half = 0.5 * 1025.0;
    let derivatives: serde_json::Map<String, serde_json::Value> = terms
        .iter()
        .map(|(n, v)| (n.to_string(), serde_json::json!({"nd": v})))
        .collect();
    let file: CoefficientFile = serde_json::from_value(serde_json::json!({
        "format": "pmm-coefficients/1",
        "name": "test ship",
        "ship": {"lpp": 100.0, "rho": 1025.0, "mass": 0.01 * half * 1e6, "izz": 0.0005 * half * 1e10, "xg": 0.0},
        "reference_speed": 5.0,
        "speed_scaling": "fixed",
        "rigid_body": rigid,
        "derivatives": derivatives,
    }))
    .unwrap();
    ShipModel::from_files(&[file]).unwrap()
}

/// A linear model with the rigid-body terms folded in (Yr and Nr include −m'u, −m'x_G u):
/// with X = Xu Δu only, Δu stays 0 and sway-yaw is exactly linear.
fn linear() -> ShipModel {
    model(
        &[
            ("Xudot", -0.0004),
            ("Xu", -0.002),
            ("Yvdot", -0.007),
            ("Yrdot", -0.0001),
            ("Nvdot", -0.0001),
            ("Nrdot", -0.0004),
            ("Yv", -0.012),
            ("Yr", -0.007),
            ("Nv", -0.003),
            ("Nr", -0.003),
            ("Yd", 0.003),
            ("Nd", -0.0015),
        ],
        "in-derivatives",
    )
}

fn fast_rudder() -> Rudder {
    Rudder {
        max_angle: 0.7,
        max_rate: 10.0,
        lag: 0.0,
    }
}

#[test]
fn linear_steady_turn_solves_the_linear_steady_equations() {
    let m = linear();
    let delta = 10f64.to_radians();
    // 0 = Yv v' + Yr r' + Yd δ,  0 = Nv v' + Nr r' + Nd δ  (prime system, U = U0).
    let (yv, yr, nv, nr, yd, nd) = (-0.012, -0.007, -0.003, -0.003, 0.003, -0.0015);
    let det = yv * nr - yr * nv;
    let v_p = (-yd * delta * nr + nd * delta * yr) / det;
    let r_p = (-nd * delta * yv + yd * delta * nv) / det;
    let opts = RunOptions {
        step: 0.1,
        duration: 5000.0,
        integrator: Integrator::Rk4,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: false,
        rudder: fast_rudder(),
        tunnel_commands: Vec::new(),
        initial: None,
    };
    let run = simulate(
        &m,
        &Maneuver::Turning(pmm::simulate::Turning { angle: delta }),
        &opts,
    )
    .unwrap();
    let last = run.states.last().unwrap();
    assert!(
        (last.v / 5.0 - v_p).abs() < 1e-9 * v_p.abs().max(1e-6),
        "v' {} vs {v_p}",
        last.v / 5.0
    );
    assert!(
        (last.r * 100.0 / 5.0 - r_p).abs() < 1e-9 * r_p.abs(),
        "r' {} vs {r_p}",
        last.r * 20.0
    );
    assert!(r_p < 0.0, "positive δ turns to port");
    assert!((last.u - 5.0).abs() < 1e-12);
    let tm = turning_metrics(&run, 100.0, 5.0);
    // The origin runs on a circle of radius U/|r|, U = √(u² + v²).
    let diameter = 2.0 * 5.0 * (1.0 + v_p * v_p).sqrt() / (r_p * 5.0 / 100.0).abs();
    assert!((tm.turning_diameter_m - diameter).abs() < 1e-6 * diameter);
}

#[test]
fn constant_force_has_its_closed_form() {
    // X0 and Y0 constant, nothing else: u = U0 + a t, x0 = U0 t + a t²/2, y0 = b t²/2.
    let m = model(
        &[
            ("X0", 0.001),
            ("Y0", -0.0005),
            ("Xudot", -0.0004),
            ("Yvdot", -0.007),
        ],
        "separate",
    );
    let half = 0.5 * 1025.0;
    let q = half * 25.0 * 1e4;
    let a = 0.001 * q / (0.01 * half * 1e6 + 0.0004 * half * 1e6);
    let b = -0.0005 * q / (0.01 * half * 1e6 + 0.007 * half * 1e6);
    let s0 = State {
        t: 0.0,
        x0: 0.0,
        y0: 0.0,
        psi: 0.0,
        u: 5.0,
        v: 0.0,
        r: 0.0,
        delta: 0.0,
    };
    for (integrator, exact) in [(Integrator::Rk4, true), (Integrator::Euler, false)] {
        let h = 0.5;
        let mut s = s0;
        for _ in 0..200 {
            s = step(&m, &fast_rudder(), integrator, &s, 0.0, h).unwrap();
        }
        let t = s.t;
        assert!((s.u - (5.0 + a * t)).abs() < 1e-9);
        assert!((s.v - b * t).abs() < 1e-9);
        // Euler sums the velocity at the start of each step: x = U0 t + a t (t − h)/2.
        let (x, y) = if exact {
            (5.0 * t + 0.5 * a * t * t, 0.5 * b * t * t)
        } else {
            (5.0 * t + 0.5 * a * t * (t - h), 0.5 * b * t * (t - h))
        };
        assert!(
            (s.x0 - x).abs() < 1e-7 && (s.y0 - y).abs() < 1e-7,
            "{integrator:?}: ({}, {}) vs ({x}, {y})",
            s.x0,
            s.y0
        );
        assert!(s.psi.abs() < 1e-15 && s.r.abs() < 1e-15);
    }
}

fn error_at(m: &ShipModel, integrator: Integrator, h: f64, reference: &State) -> f64 {
    let d = 15f64.to_radians();
    let mut s = State {
        t: 0.0,
        x0: 0.0,
        y0: 0.0,
        psi: 0.0,
        u: 5.0,
        v: 0.0,
        r: 0.0,
        delta: d,
    };
    let n = (60.0 / h).round() as usize;
    for _ in 0..n {
        s = step(m, &fast_rudder(), integrator, &s, d, h).unwrap();
    }
    [
        (s.x0 - reference.x0) / 100.0,
        (s.y0 - reference.y0) / 100.0,
        s.psi - reference.psi,
        (s.v - reference.v) / 5.0,
        (s.r - reference.r) * 20.0,
    ]
    .iter()
    .fold(0.0f64, |m, e| m.max(e.abs()))
}

#[test]
fn integrators_converge_at_their_order() {
    // A smooth nonlinear case: the linear model plus cubic terms, rudder held.
    let m = model(
        &[
            ("Xudot", -0.0004),
            ("Xu", -0.002),
            ("Xvv", -0.009),
            ("Yvdot", -0.007),
            ("Nrdot", -0.0004),
            ("Yv", -0.012),
            ("Yr", 0.003),
            ("Yvvv", -0.08),
            ("Nv", -0.003),
            ("Nr", -0.003),
            ("Nvvr", -0.05),
            ("Yd", 0.003),
            ("Nd", -0.0015),
        ],
        "separate",
    );
    let d = 15f64.to_radians();
    let mut reference = State {
        t: 0.0,
        x0: 0.0,
        y0: 0.0,
        psi: 0.0,
        u: 5.0,
        v: 0.0,
        r: 0.0,
        delta: d,
    };
    for _ in 0..(60.0f64 / 0.001).round() as usize {
        reference = step(&m, &fast_rudder(), Integrator::Rk4, &reference, d, 0.001).unwrap();
    }
    for (integrator, order, hs) in [
        (Integrator::Euler, 1.0, [0.2, 0.1, 0.05]),
        (Integrator::Rk4, 4.0, [0.8, 0.4, 0.2]),
    ] {
        let e: Vec<f64> = hs
            .iter()
            .map(|&h| error_at(&m, integrator, h, &reference))
            .collect();
        for w in e.windows(2) {
            let p = (w[0] / w[1]).log2();
            println!("{integrator:?}: observed order {p:.3}");
            assert!(
                (p - order).abs() < 0.15,
                "{integrator:?} order {p} (errors {e:?})"
            );
        }
    }
}

fn mariner() -> (ShipModel, Rudder) {
    let f =
        CoefficientFile::read(&root().join("fixtures/mariner/mariner.coefficients.json")).unwrap();
    let r = f.rudder.clone().unwrap();
    (
        ShipModel::from_files(&[f]).unwrap(),
        Rudder {
            max_angle: r.max_deg.to_radians(),
            max_rate: r.rate_max_degps.to_radians(),
            lag: r.time_constant_s,
        },
    )
}

#[test]
fn mariner_trim_zeroes_the_forces() {
    let (m, _) = mariner();
    let t = trim(&m).unwrap();
    assert!(t.residual < 1e-9, "{t:?}");
    let (_, f) = m.system(t.u, t.v, 0.0, t.delta);
    let q = 0.5 * m.rho * m.u0 * m.u0 * m.lpp * m.lpp;
    assert!(f[0].abs() / q < 1e-9 && f[1].abs() / q < 1e-9 && f[2].abs() / (q * m.lpp) < 1e-9);
    // Y0 and N0 bias the Mariner: the equilibrium needs some rudder.
    assert!(t.delta.abs() > 1e-3);
}

#[test]
fn trim_fails_clearly_without_thrust() {
    // Resistance X0 < 0 and nothing that pushes: no straight-course equilibrium.
    let m = model(
        &[
            ("X0", -0.001),
            ("Xudot", -0.0004),
            ("Yv", -0.012),
            ("Nr", -0.003),
            ("Yd", 0.003),
            ("Nd", -0.0015),
        ],
        "separate",
    );
    let e = trim(&m).unwrap_err().to_string();
    assert!(e.contains("no straight-course equilibrium"), "{e}");
}

#[test]
fn mariner_measures_do_not_depend_on_the_step() {
    let (m, rudder) = mariner();
    let runs = |maneuver: Maneuver, duration: f64| {
        [0.1, 0.01].map(|h| {
            simulate(
                &m,
                &maneuver,
                &RunOptions {
                    step: h,
                    duration,
                    integrator: Integrator::Rk4,
                    tolerance: pmm::simulate::Tolerance::default(),
                    trim: true,
                    rudder,
                    tunnel_commands: Vec::new(),
                    initial: None,
                },
            )
            .unwrap()
        })
    };
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-3 * b.abs(),
            "{what}: h = 0.1 gives {a}, h = 0.01 gives {b}"
        )
    };
    let [a, b] = runs(
        Maneuver::Turning(pmm::simulate::Turning {
            angle: -35f64.to_radians(),
        }),
        900.0,
    );
    let (ta, tb) = (
        turning_metrics(&a, m.lpp, m.u0),
        turning_metrics(&b, m.lpp, m.u0),
    );
    close(ta.advance_m.unwrap(), tb.advance_m.unwrap(), "advance");
    close(ta.transfer_m.unwrap(), tb.transfer_m.unwrap(), "transfer");
    close(
        ta.tactical_diameter_m.unwrap(),
        tb.tactical_diameter_m.unwrap(),
        "tactical diameter",
    );
    close(
        ta.turning_diameter_m,
        tb.turning_diameter_m,
        "turning diameter",
    );
    close(ta.drift_deg, tb.drift_deg, "drift");
    close(ta.time_90_s.unwrap(), tb.time_90_s.unwrap(), "time to 90°");
    assert!(tb.r_steady_rad_s > 0.0, "negative δ turns to starboard");
    let [a, b] = runs(
        Maneuver::ZigZag(pmm::simulate::ZigZag {
            angle: -10f64.to_radians(),
            heading: 10f64.to_radians(),
        }),
        400.0,
    );
    let (za, zb) = (
        zigzag_metrics(&a, -10f64.to_radians(), 10f64.to_radians(), m.lpp),
        zigzag_metrics(&b, -10f64.to_radians(), 10f64.to_radians(), m.lpp),
    );
    close(
        za.overshoot1_deg.unwrap(),
        zb.overshoot1_deg.unwrap(),
        "first overshoot",
    );
    close(
        za.overshoot2_deg.unwrap(),
        zb.overshoot2_deg.unwrap(),
        "second overshoot",
    );
    close(
        za.initial_turning_time_s.unwrap(),
        zb.initial_turning_time_s.unwrap(),
        "initial turning time",
    );
}

#[test]
fn turning_to_port_and_starboard_mirror_each_other_without_bias() {
    // The linear model has no Y0/N0: the two sides are mirror images.
    let m = linear();
    let opts = RunOptions {
        step: 0.1,
        duration: 600.0,
        integrator: Integrator::Rk4,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: true,
        rudder: fast_rudder(),
        tunnel_commands: Vec::new(),
        initial: None,
    };
    let p = turning_metrics(
        &simulate(
            &m,
            &Maneuver::Turning(pmm::simulate::Turning { angle: 0.3 }),
            &opts,
        )
        .unwrap(),
        100.0,
        5.0,
    );
    let s = turning_metrics(
        &simulate(
            &m,
            &Maneuver::Turning(pmm::simulate::Turning { angle: -0.3 }),
            &opts,
        )
        .unwrap(),
        100.0,
        5.0,
    );
    assert!((p.tactical_diameter_m.unwrap() - s.tactical_diameter_m.unwrap()).abs() < 1e-6);
    assert!((p.drift_deg + s.drift_deg).abs() < 1e-9);
    assert!(p.r_steady_rad_s < 0.0 && s.r_steady_rad_s > 0.0);
}

#[test]
fn imo_limits() {
    assert_eq!(imo_overshoot1_10(5.0), 10.0);
    assert_eq!(imo_overshoot1_10(20.0), 15.0);
    assert_eq!(imo_overshoot1_10(40.0), 20.0);
    assert_eq!(imo_overshoot2_10(5.0), 25.0);
    assert_eq!(imo_overshoot2_10(20.0), 32.5);
    assert_eq!(imo_overshoot2_10(40.0), 40.0);
}

#[test]
fn outline_has_the_ship_s_length_and_beam_at_its_heading() {
    let s = State {
        t: 0.0,
        x0: 100.0,
        y0: -50.0,
        psi: 30f64.to_radians(),
        u: 5.0,
        v: 0.0,
        r: 0.0,
        delta: 0.0,
    };
    let o = pmm::present::plot::outline(&s, 160.0, 23.0);
    assert_eq!(o.first(), o.last(), "closed");
    // Bow point: 80 m ahead along the heading (north = x0, east = y0).
    let (e, n) = o[0];
    assert!((n - (100.0 + 80.0 * 30f64.to_radians().cos())).abs() < 1e-9);
    assert!((e - (-50.0 + 80.0 * 30f64.to_radians().sin())).abs() < 1e-9);
    // Transom corners are a beam apart.
    let (a, b) = (o[2], o[3]);
    assert!(((a.0 - b.0).hypot(a.1 - b.1) - 23.0).abs() < 1e-9);
}

#[test]
fn maneuver_plots_are_valid_svg_and_png_of_the_expected_size() {
    let (m, rudder) = mariner();
    let run = simulate(
        &m,
        &Maneuver::Turning(pmm::simulate::Turning { angle: -0.6 }),
        &RunOptions {
            step: 0.5,
            duration: 600.0,
            integrator: Integrator::Rk4,
            tolerance: pmm::simulate::Tolerance::default(),
            trim: true,
            rudder,
            tunnel_commands: Vec::new(),
            initial: None,
        },
    )
    .unwrap();
    let outlines = pmm::present::plot::track_outlines(&run, m.lpp, 23.0, 50.0);
    assert_eq!(outlines.len(), 13, "one every 50 s from 0 to 600 s");
    let h = pmm::present::plot::histories(&run);
    assert_eq!(
        h.iter().map(|x| x.0).collect::<Vec<_>>(),
        ["u", "v", "r", "β", "δ"]
    );
    assert!(h.iter().all(|x| x.2.len() == run.states.len()));
    let dir = tempfile::tempdir().unwrap();
    let files = pmm::present::plot::maneuver_plots(dir.path(), &run, m.lpp, 23.0, "Mariner — test")
        .unwrap();
    assert_eq!(files.len(), 4);
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        match f.extension().unwrap().to_str().unwrap() {
            "svg" => {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"));
                assert!(
                    text.contains("Mariner — test") && text.contains("x₀ (advance) [m]")
                        || text.contains("t after execute (rudder order at t = 0) [s]")
                );
            }
            "png" => {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
                let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
                let hgt = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
                let want = if f.file_name().unwrap() == "track.png" {
                    (900, 900)
                } else {
                    (900, 1100)
                };
                assert_eq!((w, hgt), want);
            }
            other => panic!("unexpected {other}"),
        }
    }
}

/// The compiled evaluation (power tables, premultiplied constants, the constant mass
/// matrix inverted once) against the term-by-term reference, at random states of the
/// Mariner (instantaneous prime speed), the OSV hull with its azimuth thrusters and a
/// model whose acceleration terms vary with the state: 1e-12 relative.
#[test]
fn the_compiled_model_evaluates_as_the_term_lists() {
    use rand::{Rng, SeedableRng};
    let read = |p: &str| CoefficientFile::read(&root().join(p)).unwrap();
    let mariner =
        ShipModel::from_files(&[read("fixtures/mariner/mariner.coefficients.json")]).unwrap();
    let osv = ShipModel::from_files(&[
        read("fixtures/osv-sim/hull.coefficients.json"),
        read("fixtures/osv-sim/azimuth.coefficients.json"),
    ])
    .unwrap();
    let varying = model(
        &[
            ("Xudot", -0.0004),
            ("Yvdot", -0.007),
            ("Yvdotvv", -0.02),
            ("Nrdot|r|", -0.001),
            ("Nrdot", -0.0004),
            ("Yv|v|", -0.05),
            ("Nvvr", 0.01),
            ("Xvvuu", 0.002),
            ("Yd", 0.003),
        ],
        "separate",
    );
    // With a low-speed hull the states below cover the handover (w from 0 to 1), where
    // the state-dependent added masses are weighed too.
    let low = ShipModel::from_files(&[
        read("fixtures/osv-sim/hull-bare.coefficients.json"),
        read("fixtures/osv-sim/thrusters.coefficients.json"),
        read("fixtures/osv-sim/low-speed.coefficients.json"),
    ])
    .unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for m in [&mariner, &osv, &varying, &low] {
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let u = m.u0 * rng.random_range(0.3..1.3);
            let v = m.u0 * rng.random_range(-0.4..0.4);
            let r = m.u0 / m.lpp * rng.random_range(-0.8..0.8);
            let d = rng.random_range(-0.6..0.6);
            let rate = rng.random_range(-0.05..0.05);
            let (ma, fa) = m.system_at(3.0, u, v, r, d, rate);
            let (mb, fb) = m.system_by_terms(3.0, u, v, r, d, rate);
            let a = m.accelerations(3.0, u, v, r, d, rate).unwrap();
            let b = mb.lu().solve(&fb).unwrap();
            for (x, y, scale) in [
                (fa.as_slice(), fb.as_slice(), fb.amax()),
                (ma.as_slice(), mb.as_slice(), mb.amax()),
                (a.as_slice(), b.as_slice(), b.amax()),
            ] {
                for (p, q) in x.iter().zip(y) {
                    worst = worst.max((p - q).abs() / scale);
                }
            }
        }
        assert!(worst < 1e-12, "{}: {worst:e}", m.len());
    }
}

/// A simulated run written as trajectory.csv and read back as a measured record gives
/// the same measures: the measured path and the simulator share one code path.
#[test]
fn a_simulated_run_read_back_as_measured_gives_the_same_measures() {
    let dir = tempfile::tempdir().unwrap();
    let model = ShipModel::from_files(&[CoefficientFile::read(
        &root().join("fixtures/mariner/mariner.coefficients.json"),
    )
    .unwrap()])
    .unwrap();
    let maneuver = Maneuver::ZigZag(pmm::simulate::ZigZag {
        angle: -20f64.to_radians(),
        heading: 20f64.to_radians(),
    });
    let opts = RunOptions {
        step: 0.1,
        duration: 600.0,
        integrator: Integrator::Rk4,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: false,
        rudder: Rudder {
            max_angle: 0.7,
            max_rate: 5f64.to_radians(),
            lag: 0.0,
        },
        tunnel_commands: Vec::new(),
        initial: None,
    };
    let run = simulate(&model, &maneuver, &opts).unwrap();
    // Written as pmm writes a run (trajectory.csv), read back as a record.
    let csv = output::trajectory_csv(&run);
    let p = dir.path().join("measured.csv");
    std::fs::write(&p, csv).unwrap();
    let m = read_measured(&p, 1.0).unwrap();
    assert_eq!(m.execute_s, 0.0);
    assert!(m.first_rudder < 0.0);
    let a = output::measure(&model, &maneuver, &opts, &run);
    let b = output::measure(&model, &maneuver, &opts, &m.run);
    let (za, zb) = (a.zigzag().unwrap(), b.zigzag().unwrap());
    assert!(za.overshoot1_deg.is_some() && za.overshoot2_deg.is_some());
    for (x, y) in [
        (za.overshoot1_deg, zb.overshoot1_deg),
        (za.overshoot2_deg, zb.overshoot2_deg),
        (za.initial_turning_time_s, zb.initial_turning_time_s),
    ] {
        assert!((x.unwrap() - y.unwrap()).abs() < 1e-9, "{x:?} vs {y:?}");
    }
    // Froude scaling: lengths × λ, times × √λ; angles kept.
    let s = read_measured(&p, 4.0).unwrap();
    let zs = output::measure(&model, &maneuver, &opts, &s.run);
    let zs = zs.zigzag().unwrap();
    assert!((zs.overshoot1_deg.unwrap() - za.overshoot1_deg.unwrap()).abs() < 1e-9);
    assert!(
        (zs.initial_turning_time_s.unwrap() - 2.0 * za.initial_turning_time_s.unwrap()).abs()
            < 1e-6
    );
}

/// The HSVA record at full scale beside the KVLCC2 model: both sets of measures, the
/// `measured` object in metrics.json, the overlaid plots; a record whose δ never moves
/// is an error.
#[test]
fn the_hsva_zigzag_is_measured_beside_the_kvlcc2_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let args = [
        "simulate",
        "fixtures/kvlcc2/full-scale.coefficients.json",
        "--maneuver",
        "zigzag",
        "--rudder",
        "20",
        "--heading",
        "5",
        "--step",
        "0.5",
        "--measured",
        "../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat",
        "--measured-scale",
        "45.714",
    ];
    let text = crate::common::pmm_ok(args.iter().copied().chain(["--out", out.to_str().unwrap()]));
    assert!(
        text.contains("measured (") && text.contains("simulated: first overshoot"),
        "{text}"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let o1 = m["measured"]["overshoot1_deg"].as_f64().unwrap();
    assert!((7.0..9.0).contains(&o1), "{o1}");
    assert!(m["overshoot1_deg"].is_number());
    for f in ["measured-histories.svg", "measured-track.png", "zigzag.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The zig-zag figure reads the overshoots on both: the model's and the record's.
    let svg = std::fs::read_to_string(out.join("zigzag.svg")).unwrap();
    crate::common::assert_has(
        &svg,
        &[
            "simulated: overshoot peaks (1st",
            &format!(
                "measured: overshoot peaks (1st {}°",
                pmm::core::text::num(o1)
            ),
            "check angles ±5°",
        ],
    );
    let still = dir.path().join("still.csv");
    std::fs::write(
        &still,
        "t,x0,y0,psi,u,v,r,delta\n0,0,0,0,1,0,0,0\n1,1,0,0,1,0,0,0\n2,2,0,0,1,0,0,0\n",
    )
    .unwrap();
    let a = crate::common::pmm()
        .args(&args[..10])
        .args(["--measured", still.to_str().unwrap()])
        .current_dir(root())
        .assert()
        .code(2);
    assert!(crate::common::stderr(&a).contains("δ never moves"));
}

/// The maneuver a record shows is found from it: the HSVA file is a 20°/5° zig-zag,
/// first rudder to starboard; a simulated 35° turn is a turning circle.
#[test]
fn the_maneuver_of_a_record_is_found_from_it() {
    let m = read_measured(
        &root().join("../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat"),
        45.714,
    )
    .unwrap();
    match m.maneuver() {
        Maneuver::ZigZag(pmm::simulate::ZigZag { angle, heading }) => {
            assert!(
                (angle.to_degrees() + 20.0).abs() < 0.1,
                "{}",
                angle.to_degrees()
            );
            assert!(
                (heading.to_degrees() - 5.0).abs() < 1e-9,
                "{}",
                heading.to_degrees()
            );
        }
        other => panic!("{other:?}"),
    }
}

/// A record with its own column names and angles in degrees reads as pmm's own.
#[test]
fn a_measured_csv_maps_its_columns_and_degrees() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("own.csv");
    let mut text = String::from("time,X,Y,heading,u,v,yaw rate,rudder\n");
    for k in 0..50 {
        let t = k as f64;
        let d = if k >= 10 { -20.0 } else { 0.0 };
        text.push_str(&format!("{t},{},0,{},5,0,{},{d}\n", 5.0 * t, 0.1 * t, 0.1));
    }
    std::fs::write(&p, text).unwrap();
    let cols = RecordColumns {
        names: [
            ("t", "time"),
            ("x0", "X"),
            ("y0", "Y"),
            ("psi", "heading"),
            ("r", "yaw rate"),
            ("delta", "rudder"),
        ]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect(),
        degrees: true,
    };
    let m = read_measured_with(&p, 1.0, &cols).unwrap();
    assert_eq!(m.execute_s, 9.0);
    assert!((m.first_rudder + 20f64.to_radians()).abs() < 1e-12);
    assert!((m.run.states[1].psi - 0.1f64.to_radians()).abs() < 1e-12);
    let bad = RecordColumns {
        names: vec![("heading".into(), "heading".into())],
        degrees: false,
    };
    assert!(read_measured_with(&p, 1.0, &bad)
        .unwrap_err()
        .to_string()
        .contains("`heading` is not one of"));
}

/// A measured record that is a pipe is refused before it is opened (it would block).
#[test]
fn a_measured_record_that_is_a_pipe_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.csv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return; // no mkfifo on this machine
    }
    let e = read_measured(&fifo, 1.0).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
}

/// `pmm simulate --measured` without maneuver flags takes the record's maneuver, as
/// `pmm run` does: the HSVA record is measured as the 20°/5° zig-zag it is (not as a
/// turning circle), and the measured record's overshoots are printed.
#[test]
fn simulate_measured_takes_the_maneuver_from_the_record() {
    let text = crate::common::pmm_ok([
        "simulate",
        "fixtures/kvlcc2/mmg.coefficients.json",
        "--step",
        "0.5",
        "--measured",
        "../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat",
        "--measured-scale",
        "45.714",
    ]);
    assert!(
        text.contains("°/5° zig-zag, first rudder to starboard"),
        "{text}"
    );
    assert!(
        text.contains("measured: first overshoot 8.05°, second overshoot 13.85°"),
        "{text}"
    );
    assert!(!text.contains("turning diameter"), "{text}");
    assert!(!text.contains("measured: no validity envelope"), "{text}");
}

/// A surge mass that vanishes along the motion (m′ − X′u̇ − X′u̇u Δu′ = 0 at
/// Δu′ = −0.104, the surge unstable so that the ship slows into it): the adaptive
/// integrator stops there with the singular mass matrix, at the time the exact solution
/// of Δu̇′ ∝ Δu′ reaches it, instead of stepping through the infinite acceleration.
#[test]
fn the_adaptive_integrator_stops_where_the_mass_matrix_vanishes() {
    let m = model(
        &[
            ("Xudot", -0.0004),
            ("Xudotu", -0.1),
            ("Xu", 0.002),
            ("Yvdot", -0.007),
            ("Nrdot", -0.0004),
            ("Yv", -0.012),
            ("Nr", -0.003),
        ],
        "in-derivatives",
    );
    let opts = RunOptions {
        step: 0.1,
        duration: 2000.0,
        integrator: Integrator::Adaptive,
        tolerance: Tolerance::default(),
        trim: false,
        rudder: fast_rudder(),
        tunnel_commands: Vec::new(),
        initial: Some([4.95, 0.0, 0.0]),
    };
    match simulate(
        &m,
        &Maneuver::Turning(pmm::simulate::Turning { angle: 0.0 }),
        &opts,
    ) {
        // (0.0104/x + 0.1) dx = 0.002 (U0/L) dt from x = −0.01 to −0.104: t = 149.5 s.
        Err(SimError::SingularMass { t }) => assert!((t - 149.5).abs() < 0.5, "{t}"),
        other => panic!("expected the singular mass matrix, got {other:?}"),
    }
}

/// A naive fixed-step RK4 of M(u, v, r, δ)·(u̇, v̇, ṙ) = F with the rudder at `delta(t)`
/// (changed instantly), from (u, v, r); returns r at each `at` time. Independent of the
/// simulator's integrators, its steering gear and its command laws.
fn naive_r(
    model: &pmm::simulate::ShipModel,
    start: [f64; 3],
    delta: impl Fn(f64) -> f64,
    at: &[f64],
    dt: f64,
) -> Vec<f64> {
    // The command of the step's start over all its stages: steps land on the command
    // times, so that none straddles a change.
    let f = |t: f64, x: [f64; 3]| -> [f64; 3] {
        let (m, rhs) = model.system(x[0], x[1], x[2], delta(t));
        let a = m.lu().solve(&rhs).unwrap();
        [a[0], a[1], a[2]]
    };
    let add =
        |x: [f64; 3], k: [f64; 3], h: f64| [x[0] + h * k[0], x[1] + h * k[1], x[2] + h * k[2]];
    let (mut t, mut x) = (0.0, start);
    let mut out = Vec::new();
    for &end in at {
        while t < end - 1e-9 {
            // Never step across a command change: land on the whole multiples of dt.
            let h = dt.min(end - t);
            let k1 = f(t, x);
            let k2 = f(t, add(x, k1, h / 2.0));
            let k3 = f(t, add(x, k2, h / 2.0));
            let k4 = f(t, add(x, k3, h));
            for i in 0..3 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += h;
        }
        out.push(x[2]);
    }
    out
}

/// Options with an instant steering gear (the naive integration has none).
fn instant_gear(duration: f64) -> RunOptions {
    RunOptions {
        step: 0.5,
        duration,
        integrator: Integrator::Adaptive,
        tolerance: pmm::simulate::Tolerance::default(),
        trim: true,
        rudder: Rudder {
            max_angle: 0.7,
            max_rate: 1e6,
            lag: 0.0,
        },
        tunnel_commands: Vec::new(),
        initial: None,
    }
}

/// The spiral of the Mariner and of the KVLCC2 (published MMG set and the one
/// identified from HMRI's captive tests): every settled step away from the neutral
/// rudder lands on the turn a hand-written RK4 reaches holding that rudder from the
/// straight course, every reverse-spiral point zeroes X, Y and N, and the loop is where
/// the models put it (none for the Mariner; a fraction of a degree for the KVLCC2s).
#[test]
fn the_spiral_matches_hand_integrated_steady_turns() {
    use pmm::simulate::{
        output, simulate, trim, Maneuver, Maneuvering, MeasureSet, ShipModel, Spiral,
    };
    for (file, looped) in [
        ("fixtures/mariner/mariner.coefficients.json", false),
        ("fixtures/kvlcc2/mmg-published.coefficients.json", true),
        ("fixtures/kvlcc2/mmg.coefficients.json", true),
    ] {
        let f = pmm::coefficients::CoefficientFile::read(&root().join(file)).unwrap();
        let model = ShipModel::from_file(&f).unwrap();
        let lu = model.lpp / model.u0;
        let spiral =
            Spiral::dieudonne((-20f64).to_radians(), 5f64.to_radians(), 40.0 * lu).unwrap();
        let o = instant_gear(spiral.duration().unwrap());
        let maneuver = Maneuver::Spiral(spiral);
        let run = simulate(&model, &maneuver, &o).unwrap();
        let m = output::measure(&model, &maneuver, &o, &run);
        let Some(MeasureSet::Spiral(s)) = &m.set else {
            panic!("{file}: no spiral measures")
        };
        let t = trim(&model).unwrap();
        let neutral = t.delta.to_degrees();
        assert_eq!(s.unstable, looped, "{file}: loop {} deg", s.loop_width_deg);
        assert_eq!(s.loop_width_deg > 0.0, looped, "{file}");
        if looped {
            assert!(
                s.loop_width_deg < 2.0 && s.loop_height_deg_s > 0.0,
                "{file}: {s:?}"
            );
        }
        let mut checked = 0;
        for p in s.descending.iter().chain(&s.ascending) {
            if !p.steady || (p.delta_deg - neutral).abs() < 3.0 {
                continue;
            }
            let d = p.delta_deg.to_radians();
            let r = naive_r(&model, [t.u, t.v, 0.0], |_| d, &[60.0 * lu], 0.05 * lu)[0];
            assert!(
                (r.to_degrees() - p.r_deg_s).abs() <= 2e-3 * p.r_deg_s.abs() + 1e-5,
                "{file}: δ = {}°: spiral r {} deg/s, hand-integrated {} deg/s",
                p.delta_deg,
                p.r_deg_s,
                r.to_degrees()
            );
            checked += 1;
        }
        assert!(checked >= 12, "{file}: {checked} steps checked");
        let q = 0.5 * model.rho * model.u0.powi(2) * model.lpp.powi(2);
        for p in &s.reverse {
            let (r, d) = (p.r_deg_s.to_radians(), p.delta_deg.to_radians());
            let beta = p.drift_deg.to_radians();
            let speed = p.speed_ratio * model.u0;
            let (u, v) = (speed * beta.cos(), -speed * beta.sin());
            let (_, force) = model.system(u, v, r, d);
            let worst = (force[0] / q)
                .abs()
                .max((force[1] / q).abs())
                .max((force[2] / (q * model.lpp)).abs());
            assert!(
                worst < 1e-8,
                "{file}: steady turn r = {} deg/s leaves {worst}",
                p.r_deg_s
            );
        }
        // The steady curve spans the r the steps reached, and the figure is written.
        assert!(s.reverse.len() > 100, "{file}");
        assert_eq!(m.figures.len(), 1);
        assert_eq!(m.figures[0].stem, "spiral");
    }
}

/// Inside a course-unstable ship's loop the direct spiral keeps the turn it came with:
/// the same rudder angle turns the ship one way on the way down and the other on the
/// way back (the KVLCC2's published MMG set, a loop about half a degree wide).
#[test]
fn the_spiral_keeps_two_turns_inside_the_loop() {
    use pmm::simulate::{output, simulate, Maneuver, Maneuvering, MeasureSet, ShipModel, Spiral};
    let f = pmm::coefficients::CoefficientFile::read(
        &root().join("fixtures/kvlcc2/mmg-published.coefficients.json"),
    )
    .unwrap();
    let model = ShipModel::from_file(&f).unwrap();
    let lu = model.lpp / model.u0;
    let first = output::measure(
        &model,
        &Maneuver::Spiral(
            Spiral::dieudonne((-20f64).to_radians(), 5f64.to_radians(), 40.0 * lu).unwrap(),
        ),
        &instant_gear(1.0),
        &simulate(
            &model,
            &Maneuver::Spiral(
                Spiral::dieudonne((-20f64).to_radians(), 5f64.to_radians(), 40.0 * lu).unwrap(),
            ),
            &instant_gear(37.0 * 40.0 * lu),
        )
        .unwrap(),
    );
    let Some(MeasureSet::Spiral(s)) = &first.set else {
        panic!()
    };
    let inside = s.neutral_deg;
    let angles: Vec<f64> = [-10.0, -5.0, inside, 5.0, 10.0, 5.0, inside, -5.0, -10.0]
        .iter()
        .map(|d: &f64| d.to_radians())
        .collect();
    let spiral = Spiral::new(angles, 80.0 * lu);
    let o = instant_gear(spiral.duration().unwrap());
    let maneuver = Maneuver::Spiral(spiral);
    let m = output::measure(
        &model,
        &maneuver,
        &o,
        &simulate(&model, &maneuver, &o).unwrap(),
    );
    let Some(MeasureSet::Spiral(t)) = &m.set else {
        panic!()
    };
    let (down, up) = (t.descending[2], t.ascending[1]);
    assert_eq!(down.delta_deg, up.delta_deg);
    assert!(down.steady && up.steady, "{down:?} {up:?}");
    assert!(
        down.r_deg_s * up.r_deg_s < 0.0,
        "one rudder, two turns: {down:?} {up:?}"
    );
    assert!(
        ((down.r_deg_s - up.r_deg_s).abs() - t.loop_height_deg_s).abs() < 0.2 * t.loop_height_deg_s,
        "the jump {} vs the loop's height {}",
        (down.r_deg_s - up.r_deg_s).abs(),
        t.loop_height_deg_s
    );
}

/// The pull-out's turn and residual r equal a hand-written RK4 of the same commands
/// (turn, midships, the other turn, midships), for a course-stable set (the Mariner:
/// one equilibrium, the same residual both ways) and a course-unstable one (the KVLCC2's
/// published MMG set: a residual turn kept to one side).
#[test]
fn the_pull_out_matches_an_independent_integration() {
    use pmm::simulate::{output, simulate, Maneuver, MeasureSet, PullOut, ShipModel};
    for (file, stable) in [
        ("fixtures/mariner/mariner.coefficients.json", true),
        ("fixtures/kvlcc2/mmg-published.coefficients.json", false),
    ] {
        let f = pmm::coefficients::CoefficientFile::read(&root().join(file)).unwrap();
        let model = ShipModel::from_file(&f).unwrap();
        let lu = model.lpp / model.u0;
        let h = 150.0 * lu;
        let a = (-20f64).to_radians();
        let maneuver = Maneuver::PullOut(PullOut::new(a, h));
        let o = instant_gear(4.0 * h);
        let run = simulate(&model, &maneuver, &o).unwrap();
        let m = output::measure(&model, &maneuver, &o, &run);
        let Some(MeasureSet::PullOut(p)) = &m.set else {
            panic!("{file}")
        };
        assert_eq!(p.stable, stable, "{file}: {p:?}");
        let t = pmm::simulate::trim(&model).unwrap();
        let delta = |s: f64| match s {
            s if s < h => a,
            s if s < 2.0 * h => 0.0,
            s if s < 3.0 * h => -a,
            _ => 0.0,
        };
        let r = naive_r(
            &model,
            [t.u, t.v, 0.0],
            delta,
            &[h, 2.0 * h, 3.0 * h, 4.0 * h],
            0.02 * lu,
        );
        let got = [
            p.first.r_turn_deg_s,
            p.first.r_residual_deg_s,
            p.second.r_turn_deg_s,
            p.second.r_residual_deg_s,
        ];
        for (g, want) in got.iter().zip(&r) {
            assert!(
                (g - want.to_degrees()).abs() <= 1e-3 * want.to_degrees().abs() + 1e-5,
                "{file}: pull-out r {g} deg/s, hand-integrated {} deg/s",
                want.to_degrees()
            );
        }
        assert!(p.first.settled && p.second.settled, "{file}: {p:?}");
        if stable {
            assert_eq!(p.residual_gap_deg_s, 0.0);
        } else {
            assert!(p.residual_gap_deg_s > 0.1, "{file}: {p:?}");
        }
    }
}

/// A mass or yaw inertia in tonnes (1000 times too small) is refused with its m′ or
/// (k_zz/L)² and the fix, by flag and by file; the fixtures' bodies pass.
#[test]
fn a_mass_or_inertia_in_tonnes_is_refused() {
    let base = [
        "simulate",
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/thrusters.coefficients.json",
        "--duration",
        "1",
    ];
    for (flag, value, words) in [
        ("--mass", "4800", "m′ = m / (½ρL³) = 2.27e-5"),
        ("--izz", "1e6", "(k_zz/L)² = I_z / (m L²) = 3.77e-5"),
    ] {
        let a = crate::common::pmm()
            .args(base)
            .args([flag, value])
            .current_dir(crate::common::root())
            .assert()
            .code(2);
        crate::common::assert_has(
            &crate::common::stderr(&a),
            &[
                &format!("{flag} {value}, for Lpp 74.4 m"),
                words,
                "fix: give",
            ],
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let mut f: serde_json::Value = serde_json::from_slice(
        &std::fs::read(crate::common::root().join("fixtures/osv-sim/hull.coefficients.json"))
            .unwrap(),
    )
    .unwrap();
    let m = f["ship"]["mass"].as_f64().unwrap();
    f["ship"]["mass"] = (m / 1000.0).into();
    let p = dir.path().join("tonnes.coefficients.json");
    std::fs::write(&p, serde_json::to_vec_pretty(&f).unwrap()).unwrap();
    let a = crate::common::pmm()
        .arg("simulate")
        .arg(&p)
        .args([
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--duration",
            "1",
        ])
        .current_dir(crate::common::root())
        .assert()
        .code(2);
    crate::common::assert_has(
        &crate::common::stderr(&a),
        &["'s ship.mass, for Lpp 74.4 m"],
    );
    crate::common::pmm_ok(base);
}

/// A turn too short for its measures says why they are missing, and a rudder angle
/// below 1° says the angle is in degrees (a slip for radians); both reach metrics.json.
#[test]
fn a_short_turn_and_a_rudder_in_radians_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let a = crate::common::pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--rudder",
            "0.61",
            "--duration",
            "200",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(crate::common::root())
        .assert()
        .success();
    let out = crate::common::stdout(&a) + &crate::common::stderr(&a);
    let words = [
        "less than the 90° that the advance, the transfer and the tactical diameter need",
        "simulate longer (--duration)",
        "a rudder angle of 0.61° is below 1°: the angle is in degrees (a 0.61 meant in radians is 34.95°)",
    ];
    crate::common::assert_has(&out, &words);
    let metrics = std::fs::read_to_string(dir.path().join("metrics.json")).unwrap();
    crate::common::assert_has(&metrics, &["less than the 90°", "below 1°"]);
}

/// A turn at 0° (the azimuth thrusters at 0°, a straight run) is not taken for a
/// radians slip.
#[test]
fn a_turn_at_zero_degrees_is_no_slip() {
    let dir = tempfile::tempdir().unwrap();
    let a = crate::common::pmm()
        .args([
            "simulate",
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--rudder",
            "0",
            "--no-trim",
            "--duration",
            "300",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(crate::common::root())
        .assert()
        .success();
    let out = crate::common::stdout(&a) + &crate::common::stderr(&a);
    assert!(!out.contains("below 1°"), "{out}");
    assert!(out.contains("tactical diameter"), "{out}");
}

/// A yaw inertia or a centre of gravity a ship seldom has is a warning that names the
/// option to check (the values still simulate: a ship can be unusual).
#[test]
fn an_unusual_mass_distribution_says_which_option_to_check() {
    let dir = tempfile::tempdir().unwrap();
    let a = crate::common::pmm()
        .args([
            "simulate",
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/thrusters.coefficients.json",
            "--no-trim",
            "--duration",
            "60",
            "--izz",
            "3.63e9",
            "--xg",
            "-9",
            "--out",
        ])
        .arg(dir.path().join("sim"))
        .current_dir(crate::common::root())
        .assert()
        .success();
    let out = crate::common::stdout(&a);
    crate::common::assert_has(
        &out,
        &[
            "the yaw radius of gyration is 0.37 L (k_zz = √(I_z/m)), where ships lie between 0.15 L and 0.35 L: check --izz",
            "the centre of gravity is 0.121 L aft of amidships, where ships' lie within 0.1 L: check --xg",
        ],
    );
    let metrics = std::fs::read_to_string(dir.path().join("sim/metrics.json")).unwrap();
    crate::common::assert_has(&metrics, &["radius of gyration is 0.37 L", "check --xg"]);
}

/// The track's legend gives the advance, transfer and tactical diameter that
/// metrics.json gives (located on the same continuous output), to its 4 digits.
#[test]
fn the_track_legend_gives_the_measures_of_metrics_json() {
    let dir = tempfile::tempdir().unwrap();
    crate::common::pmm()
        .args(["simulate", "fixtures/osv-sim/hull.coefficients.json"])
        .args(&crate::common::README_RUN[1..])
        .arg("--out")
        .arg(dir.path())
        .current_dir(crate::common::root())
        .assert()
        .success();
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("metrics.json")).unwrap())
            .unwrap();
    let svg = std::fs::read_to_string(dir.path().join("track.svg")).unwrap();
    let v = |k: &str| {
        m.get("turning")
            .and_then(|t| t.get(k))
            .or_else(|| m.get(k))
            .and_then(serde_json::Value::as_f64)
            .map(|x| pmm::core::text::num_sig(x, 4))
            .unwrap_or_else(|| panic!("no {k} in {m}"))
    };
    let (a, t, d) = (v("advance_m"), v("transfer_m"), v("tactical_diameter_m"));
    crate::common::assert_has(
        &svg,
        &[
            &format!("advance, transfer: {a} m, {t} m"),
            &format!("tactical diameter: {d} m"),
        ],
    );
}

/// A zig-zag's figure is the one it is read by: heading and rudder with the check
/// angles and the overshoot peaks, named with metrics.json's overshoots.
#[test]
fn a_zigzag_writes_its_heading_figure_with_checks_and_overshoots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("zz");
    crate::common::pmm()
        .args([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            "zigzag",
            "--rudder",
            "20",
            "--heading",
            "20",
            "--out",
        ])
        .arg(&out)
        .current_dir(crate::common::root())
        .assert()
        .success();
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let o1 = pmm::core::text::num(m["overshoot1_deg"].as_f64().unwrap());
    let svg = std::fs::read_to_string(out.join("zigzag.svg")).unwrap();
    crate::common::assert_has(
        &svg,
        &[
            "heading ψ (&gt; 0 to starboard)",
            "rudder δ (&gt; 0 to port)",
            "check angles ±20°",
            &format!("overshoot peaks (1st {o1}°"),
        ],
    );
    assert!(out.join("zigzag.png").is_file());
}

/// The robustness checks run every maneuver of the one list (`Maneuver::examples`): each
/// has an example, every word once, and on the Mariner each example runs and measures
/// without a null.
#[test]
fn every_maneuver_has_an_example_that_runs() {
    use pmm::simulate::{output, simulate, Maneuver, ShipModel};
    let f = pmm::coefficients::CoefficientFile::read(
        &root().join("fixtures/mariner/mariner.coefficients.json"),
    )
    .unwrap();
    let model = ShipModel::from_file(&f).unwrap();
    let examples = Maneuver::examples();
    let words: Vec<&str> = examples.iter().map(|m| m.logic().word()).collect();
    assert_eq!(
        words,
        ["turning", "zigzag", "schedule", "crab", "spiral", "pullout"]
    );
    for m in examples.iter().filter(|m| m.logic().word() != "crab") {
        let o = instant_gear(m.logic().duration().unwrap_or(20.0));
        let run = simulate(&model, m, &o).unwrap();
        let measures = output::measure(&model, m, &o, &run);
        let text = measures.metrics.to_string();
        assert!(!text.contains("null"), "{}: {text}", m.logic().word());
        assert!(measures.set.is_some(), "{}", m.logic().word());
    }
}
