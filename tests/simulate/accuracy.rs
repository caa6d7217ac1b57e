//! The adaptive integrator's contract (issue 27): on the Mariner, the OSV with its
//! azimuth thrusters, the KVLCC2 (Abkowitz and MMG) and a crab, its measures agree with
//! RK4 at h = 0.005 s: advance, transfer, tactical and turning diameters within 0.05 %,
//! overshoots within 0.01°, event times within 0.05 s; and a 600 s turn takes at most
//! 2,000 right-hand-side evaluations. The fixed-step path stays as it was: RK4 at the
//! old default step gives the old states bit for bit (`tests/simulate/simulate.rs` holds the
//! MSS and held-out checks that rest on it).

use crate::common::{pmm_ok, root};

use pmm::simulate::setup::{ManeuverKind, Setup, Side};
use pmm::simulate::*;

/// The run of `setup` on `files` with the adaptive integrator and with RK4 at 0.005 s.
fn both(files: &[&str], setup: &Setup) -> (Run, Run, ShipModel) {
    let paths: Vec<_> = files.iter().map(|f| root().join(f)).collect();
    let loaded = setup.load(&paths).unwrap();
    let model = ShipModel::from_files(&loaded).unwrap();
    let (maneuver, opts) = setup.plan(&loaded).unwrap();
    assert_eq!(opts.integrator, Integrator::Adaptive, "the default");
    let adaptive = simulate(&model, &maneuver, &opts).unwrap();
    let reference = RunOptions {
        integrator: Integrator::Rk4,
        step: 0.005,
        ..opts
    };
    let rk4 = simulate(&model, &maneuver, &reference).unwrap();
    assert!(adaptive.validity.is_valid() && rk4.validity.is_valid());
    (adaptive, rk4, model)
}

fn close(what: &str, a: f64, b: f64, rel: f64) {
    assert!(
        (a / b - 1.0).abs() <= rel,
        "{what}: adaptive {a} against RK4 at 0.005 s {b} ({:.2e} relative)",
        (a / b - 1.0).abs()
    );
}

fn within(what: &str, a: Option<f64>, b: Option<f64>, abs: f64) {
    let (a, b) = (a.expect(what), b.expect(what));
    assert!(
        (a - b).abs() <= abs,
        "{what}: adaptive {a} against RK4 at 0.005 s {b}"
    );
}

fn turn(files: &[&str], rudder: f64, side: Side) {
    let setup = Setup {
        rudder,
        side,
        duration: 600.0,
        ..Setup::default()
    };
    let (a, r, model) = both(files, &setup);
    let (ma, mr) = (
        turning_metrics(&a, model.lpp, model.u0),
        turning_metrics(&r, model.lpp, model.u0),
    );
    let pairs = [
        ("advance", ma.advance_m, mr.advance_m),
        ("transfer", ma.transfer_m, mr.transfer_m),
        (
            "tactical diameter",
            ma.tactical_diameter_m,
            mr.tactical_diameter_m,
        ),
        (
            "turning diameter",
            Some(ma.turning_diameter_m),
            Some(mr.turning_diameter_m),
        ),
    ];
    for (what, x, y) in pairs {
        close(
            &format!("{files:?} {what}"),
            x.expect(what),
            y.expect(what),
            5e-4,
        );
    }
    within("time to 90°", ma.time_90_s, mr.time_90_s, 0.05);
    within("time to 180°", ma.time_180_s, mr.time_180_s, 0.05);
    assert!(
        a.evaluations <= 2000,
        "{files:?}: {} right-hand-side evaluations for a 600 s turn",
        a.evaluations
    );
    // The states are still sampled at the output step.
    assert_eq!(a.states.len(), 6001);
    assert_eq!(a.states[10].t, 1.0);
}

#[test]
fn the_mariner_turns_as_rk4_at_a_fine_step() {
    turn(
        &["fixtures/mariner/mariner.coefficients.json"],
        35.0,
        Side::Starboard,
    );
    turn(
        &["fixtures/mariner/mariner.coefficients.json"],
        15.0,
        Side::Port,
    );
}

#[test]
fn the_osv_with_azimuth_thrusters_turns_as_rk4_at_a_fine_step() {
    turn(
        &[
            "fixtures/osv-sim/hull.coefficients.json",
            "fixtures/osv-sim/azimuth.coefficients.json",
        ],
        20.0,
        Side::Starboard,
    );
}

#[test]
fn the_kvlcc2_turns_as_rk4_at_a_fine_step() {
    turn(
        &["fixtures/kvlcc2/full-scale.coefficients.json"],
        35.0,
        Side::Starboard,
    );
    turn(&["fixtures/kvlcc2/mmg.coefficients.json"], 35.0, Side::Port);
}

fn zigzag(files: &[&str], angle: f64) {
    let setup = Setup {
        maneuver: ManeuverKind::ZigZag,
        rudder: angle,
        duration: 600.0,
        ..Setup::default()
    };
    let (a, r, model) = both(files, &setup);
    let (angle, heading) = (setup.signed_angle(), angle.to_radians());
    let (ma, mr) = (
        zigzag_metrics(&a, angle, heading, model.lpp),
        zigzag_metrics(&r, angle, heading, model.lpp),
    );
    within(
        "first overshoot",
        ma.overshoot1_deg,
        mr.overshoot1_deg,
        0.01,
    );
    within(
        "second overshoot",
        ma.overshoot2_deg,
        mr.overshoot2_deg,
        0.01,
    );
    within(
        "initial turning time",
        ma.initial_turning_time_s,
        mr.initial_turning_time_s,
        0.05,
    );
    close(
        "track at the first check",
        ma.track_at_first_check_m.unwrap(),
        mr.track_at_first_check_m.unwrap(),
        5e-4,
    );
}

#[test]
fn zig_zags_overshoot_as_rk4_at_a_fine_step() {
    zigzag(&["fixtures/mariner/mariner.coefficients.json"], 10.0);
    zigzag(&["fixtures/mariner/mariner.coefficients.json"], 20.0);
    zigzag(&["fixtures/kvlcc2/mmg.coefficients.json"], 20.0);
}

/// The crab's heading hold follows the state continuously on the adaptive path, RK4
/// holds it over each 0.005 s step: the two agree.
#[test]
fn the_crab_moves_as_rk4_at_a_fine_step() {
    let dir = tempfile::tempdir().unwrap();
    let bow = crate::common::bow_thruster(dir.path());
    let hull = "fixtures/osv-sim/hull-bare.coefficients.json";
    let bow = bow.to_string_lossy().into_owned();
    let files = [
        hull,
        bow.as_str(),
        "fixtures/osv-sim/thrusters.coefficients.json",
        "fixtures/osv-sim/low-speed.coefficients.json",
    ];
    let setup = Setup {
        maneuver: ManeuverKind::Crab,
        duration: 300.0,
        ..Setup::default()
    };
    let (a, r, model) = both(&files, &setup);
    let (ma, mr) = (
        crab_metrics(&model, &a, 1.0).unwrap(),
        crab_metrics(&model, &r, 1.0).unwrap(),
    );
    close("crab speed", ma.crab_speed_m_s, mr.crab_speed_m_s, 5e-4);
    close("distance sideways", ma.sideways_m, mr.sideways_m, 5e-4);
    within("rise time", ma.rise_time_s, mr.rise_time_s, 0.05);
    assert!((ma.heading_max_deg - mr.heading_max_deg).abs() < 0.01);
    close(
        "hold setting",
        ma.hold_setting_end,
        mr.hold_setting_end,
        5e-4,
    );
}

/// A schedule's commands are step boundaries: a command inside an output step acts at
/// its own time, whatever the output step.
#[test]
fn a_scheduled_command_acts_at_its_time_whatever_the_output_step() {
    let files = [root().join("fixtures/mariner/mariner.coefficients.json")];
    let loaded = Setup::default().load(&files).unwrap();
    let model = ShipModel::from_files(&loaded).unwrap();
    let schedule = Maneuver::Schedule(pmm::simulate::Schedule {
        commands: vec![(0.0, 0.0), (13.37, -0.3), (91.1, 0.2)],
    });
    let (_, opts) = Setup::default().plan(&loaded).unwrap();
    let at = |step: f64| {
        let run = simulate(
            &model,
            &schedule,
            &RunOptions {
                step,
                duration: 300.0,
                ..opts.clone()
            },
        )
        .unwrap();
        *run.states.last().unwrap()
    };
    let (a, b) = (at(0.1), at(2.5));
    assert_eq!(a.t, b.t);
    for (x, y) in [(a.x0, b.x0), (a.y0, b.y0), (a.psi, b.psi), (a.r, b.r)] {
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{x} vs {y}");
    }
}

/// FNV-1a, 64 bits: a fingerprint of a file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `--integrator rk4` writes the Mariner's trajectory.csv with the bytes it had before
/// the adaptive integrator came (the fingerprints are of the files the binary of commit
/// 692881a wrote, 546,428 and 555,987 bytes), for a turn and for a zig-zag.
#[test]
fn rk4_writes_the_bytes_it_wrote_before_the_adaptive_integrator() {
    let dir = tempfile::tempdir().unwrap();
    for (maneuver, fingerprint) in [
        (["turning", "35"], 0xc73e_e7dc_5b43_08bf_u64),
        (["zigzag", "10"], 0x6dec_84b8_a7df_dd54),
    ] {
        let out = dir.path().join(maneuver[0]);
        pmm_ok([
            "simulate",
            "fixtures/mariner/mariner.coefficients.json",
            "--maneuver",
            maneuver[0],
            "--rudder",
            maneuver[1],
            "--duration",
            "300",
            "--integrator",
            "rk4",
            "--out",
            out.to_str().unwrap(),
        ]);
        let bytes = std::fs::read(out.join("trajectory.csv")).unwrap();
        assert_eq!(fnv1a(&bytes), fingerprint, "{}", maneuver[0]);
    }
}
