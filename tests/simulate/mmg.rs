//! The MMG model family (Yasukawa & Yoshimura 2015): the published KVLCC2 model against
//! a second implementation of the paper's equations written here from the paper
//! (forces at given states, and a 35° turn integrated by its own RK4), its prime
//! systems, its derivable behaviour, and the errors of its inputs.

use crate::common::{pmm, root, stderr};

use pmm::coefficients::CoefficientFile;
use pmm::devices::mmg::{Mmg, MmgBlock, Prime};
use pmm::simulate::*;
use serde_json::Value;

fn published_json() -> Value {
    let text =
        std::fs::read_to_string(root().join("fixtures/kvlcc2/mmg-published.coefficients.json"))
            .unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A run's options with the ship's steering gear (35°, 2.34 °/s, no lag).
fn ship_options(step: f64, duration: f64, integrator: Integrator, trim: bool) -> RunOptions {
    RunOptions {
        step,
        duration,
        integrator,
        tolerance: pmm::simulate::Tolerance::default(),
        trim,
        rudder: Rudder {
            max_angle: 35f64.to_radians(),
            max_rate: 2.34f64.to_radians(),
            lag: 0.0,
        },
        tunnel_commands: Vec::new(),
        initial: None,
    }
}

fn published() -> CoefficientFile {
    CoefficientFile::read(&root().join("fixtures/kvlcc2/mmg-published.coefficients.json")).unwrap()
}

/// A value of the block, plain or `{"value": …}`.
fn val(v: &Value) -> f64 {
    v.get("value").unwrap_or(v).as_f64().unwrap()
}

/// The paper's model, written out once more from Yasukawa & Yoshimura (2015) Eq. 4–17
/// in MMG axes and MMG's rudder sign (δ > 0 to starboard), reading the fixture's JSON
/// directly: returns (X, Y, N) of hull, propeller and rudder, and the left side's
/// added masses as (m_x, m_y, J_z).
struct Paper {
    rho: f64,
    l: f64,
    d: f64,
    h: Value,
    p: Value,
    r: Value,
    mx: f64,
    my: f64,
    jz: f64,
    m: f64,
    xg: f64,
    izz_midship: f64,
}

impl Paper {
    fn new(file: &Value) -> Paper {
        let ship = &file["ship"];
        let (rho, l, d) = (
            ship["rho"].as_f64().unwrap(),
            ship["lpp"].as_f64().unwrap(),
            ship["draft"].as_f64().unwrap(),
        );
        let b = &file["mmg"];
        let a = &b["added_mass"];
        let half = 0.5 * rho;
        Paper {
            rho,
            l,
            d,
            h: b["hull"].clone(),
            p: b["propeller"].clone(),
            r: b["rudder"].clone(),
            mx: val(&a["mx"]) * half * l * l * d,
            my: val(&a["my"]) * half * l * l * d,
            jz: val(&a["Jz"]) * half * l.powi(4) * d,
            m: ship["mass"].as_f64().unwrap(),
            xg: ship["xg"].as_f64().unwrap(),
            izz_midship: ship["izz"].as_f64().unwrap(),
        }
    }

    /// Hull + propeller + rudder forces at (u, v_m, r), MMG rudder angle δ, rate n.
    fn forces(&self, u: f64, vm: f64, r: f64, delta: f64, n: f64) -> [f64; 3] {
        let h = |k: &str| val(&self.h[k]);
        let p = |k: &str| val(&self.p[k]);
        let q = |k: &str| val(&self.r[k]);
        let big_u = (u * u + vm * vm).sqrt();
        let beta = (-vm / u).atan();
        let v = vm / big_u;
        let rr = r * self.l / big_u;
        let dyn_ = 0.5 * self.rho * self.l * self.d * big_u * big_u;
        let xh = dyn_
            * (-h("R0")
                + h("Xvv") * v * v
                + h("Xvr") * v * rr
                + h("Xrr") * rr * rr
                + h("Xvvvv") * v.powi(4));
        let yh = dyn_
            * (h("Yv") * v
                + h("Yr") * rr
                + h("Yvvv") * v.powi(3)
                + h("Yvvr") * v * v * rr
                + h("Yvrr") * v * rr * rr
                + h("Yrrr") * rr.powi(3));
        let nh = dyn_
            * self.l
            * (h("Nv") * v
                + h("Nr") * rr
                + h("Nvvv") * v.powi(3)
                + h("Nvvr") * v * v * rr
                + h("Nvrr") * v * rr * rr
                + h("Nrrr") * rr.powi(3));
        // Propeller (Eq. 12–16).
        let dp = p("diameter_m");
        let beta_p = beta - p("xp_over_lpp") * rr;
        let c2 = if beta_p > 0.0 {
            p("c2_plus")
        } else {
            p("c2_minus")
        };
        let wp = 1.0
            - (1.0 - p("wake_fraction_straight"))
                * (1.0 + (1.0 - (-p("c1") * beta_p.abs()).exp()) * (c2 - 1.0));
        let jp = u * (1.0 - wp) / (n * dp);
        let k: Vec<f64> = self.p["kt_polynomial"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let kt = k[0] + k[1] * jp + k[2] * jp * jp;
        let xp = (1.0 - p("thrust_deduction")) * self.rho * n * n * dp.powi(4) * kt;
        // Rudder (Eq. 7–11), in the paper's own form with 8 K_T / (π J²).
        let eta = dp / q("height_m");
        let ur = q("epsilon")
            * u
            * (1.0 - wp)
            * (eta
                * (1.0
                    + q("kappa")
                        * ((1.0 + 8.0 * kt / (std::f64::consts::PI * jp * jp)).sqrt() - 1.0))
                    .powi(2)
                + (1.0 - eta))
                .sqrt();
        let beta_r = beta - q("lR_over_lpp") * rr;
        let gamma = if beta_r < 0.0 {
            q("gammaR_minus")
        } else {
            q("gammaR_plus")
        };
        let vr = big_u * gamma * beta_r;
        let alpha = delta - (vr / ur).atan();
        let fn_ = 0.5 * self.rho * q("area_m2") * (ur * ur + vr * vr) * q("f_alpha") * alpha.sin();
        let xr = -(1.0 - q("tR")) * fn_ * delta.sin();
        let yr = -(1.0 + q("aH")) * fn_ * delta.cos();
        let nr = -(q("xR_over_lpp") + q("aH") * q("xH_over_lpp")) * self.l * fn_ * delta.cos();
        [xh + xp + xr, yh + yr, nh + nr]
    }

    /// Eq. 4 solved for (u̇, v̇, ṙ).
    fn accelerations(&self, u: f64, vm: f64, r: f64, delta: f64, n: f64) -> [f64; 3] {
        let [x, y, nn] = self.forces(u, vm, r, delta, n);
        let (m, xg) = (self.m, self.xg);
        let fx = x + (m + self.my) * vm * r + xg * m * r * r;
        let fy = y - (m + self.mx) * u * r;
        let fn_ = nn - xg * m * u * r;
        // [m+my, xg m; xg m, Iz+Jz] [v̇; ṙ] = [fy; fn]
        let (a, b, c) = (m + self.my, xg * m, self.izz_midship + self.jz);
        let det = a * c - b * b;
        [
            fx / (m + self.mx),
            (c * fy - b * fn_) / det,
            (a * fn_ - b * fy) / det,
        ]
    }
}

/// pmm's forces at a state: M a = F, with the rigid-body Coriolis terms in F.
fn pmm_accelerations(model: &ShipModel, u: f64, v: f64, r: f64, delta: f64) -> [f64; 3] {
    let a = model.accelerations(0.0, u, v, r, delta, 0.0).unwrap();
    [a[0], a[1], a[2]]
}

#[test]
fn forces_at_given_states_match_the_papers_equations() {
    let json = published_json();
    let paper = Paper::new(&json);
    let model = ShipModel::from_files(&[published()]).unwrap();
    let n = json["mmg"]["propeller"]["rps"].as_f64().unwrap();
    let u0 = json["reference_speed"].as_f64().unwrap();
    // (u, v, r, pmm δ): ahead, drifting both ways, turning both ways, with helm.
    let states = [
        (u0, 0.0, 0.0, 0.0),
        (u0, -0.8, 0.0, 0.0),
        (u0, 0.8, 0.0, 0.0),
        (0.7 * u0, -1.2, 0.004, -0.4),
        (0.5 * u0, 1.5, -0.006, 0.6),
        (0.9 * u0, 0.3, 0.002, 0.1),
    ];
    for (u, v, r, delta) in states {
        let want = paper.accelerations(u, v, r, -delta, n);
        let got = pmm_accelerations(&model, u, v, r, delta);
        for c in 0..3 {
            let scale = want[c].abs().max(1e-9);
            assert!(
                (got[c] - want[c]).abs() < 1e-9 * scale.max(1e-6),
                "state {:?}: component {c}: pmm {} vs paper {}",
                (u, v, r, delta),
                got[c],
                want[c]
            );
        }
    }
}

#[test]
fn the_published_35_degree_turn_is_reproduced_by_an_independent_integration() {
    let json = published_json();
    let paper = Paper::new(&json);
    let n = json["mmg"]["propeller"]["rps"].as_f64().unwrap();
    let u0 = json["reference_speed"].as_f64().unwrap();
    let l = json["ship"]["lpp"].as_f64().unwrap();
    let model = ShipModel::from_files(&[published()]).unwrap();
    // docs/mmg.md quotes the paper's rate and the turns, as it shows them.
    assert_eq!(format!("{n:.4}"), "1.7502");
    let mut shown = Vec::new();
    for side in [1.0f64, -1.0] {
        // pmm: δ > 0 to port. The paper's δ (to starboard) is −δ.
        let target = -side * 35f64.to_radians();
        let opts = ship_options(0.5, 1200.0, Integrator::Rk4, false);
        let run = simulate(
            &model,
            &Maneuver::Turning(pmm::simulate::Turning { angle: target }),
            &opts,
        )
        .unwrap();
        let ours = turning_metrics(&run, l, u0);
        // The independent integration: RK4 at 0.5 s on (x, y, ψ, u, v, r), the gear
        // moving at 2.34 °/s, the tactical diameter where ψ passes 180°.
        let h = 0.5;
        let mut s = [0.0, 0.0, 0.0, u0, 0.0, 0.0];
        let mut delta: f64 = 0.0;
        let mut t = 0.0;
        let (mut advance, mut tactical) = (None, None);
        let rhs = |s: &[f64; 6], d: f64| -> [f64; 6] {
            let (psi, u, v, r) = (s[2], s[3], s[4], s[5]);
            let a = paper.accelerations(u, v, r, -d, n);
            [
                u * psi.cos() - v * psi.sin(),
                u * psi.sin() + v * psi.cos(),
                r,
                a[0],
                a[1],
                a[2],
            ]
        };
        while t < 1200.0 && tactical.is_none() {
            let rate = 2.34f64.to_radians();
            // The gear at the start and the end of the step, and the middle.
            let d_at = |tt: f64| (rate * tt).min(35f64.to_radians()) * target.signum();
            let (d0, dm, d1) = (d_at(t), d_at(t + 0.5 * h), d_at(t + h));
            let k1 = rhs(&s, d0);
            let mid = |k: &[f64; 6], f: f64| -> [f64; 6] {
                let mut o = s;
                for i in 0..6 {
                    o[i] += f * h * k[i];
                }
                o
            };
            let k2 = rhs(&mid(&k1, 0.5), dm);
            let k3 = rhs(&mid(&k2, 0.5), dm);
            let k4 = rhs(&mid(&k3, 1.0), d1);
            let prev = s;
            for i in 0..6 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            t += h;
            delta = d1;
            let turned = |x: &[f64; 6]| x[2].abs();
            for (angle, slot, coord) in [
                (std::f64::consts::FRAC_PI_2, &mut advance, 0usize),
                (std::f64::consts::PI, &mut tactical, 1usize),
            ] {
                if slot.is_none() && turned(&s) >= angle {
                    let f = (angle - turned(&prev)) / (turned(&s) - turned(&prev));
                    *slot = Some((prev[coord] + f * (s[coord] - prev[coord])).abs());
                }
            }
        }
        assert!(delta.abs() > 0.6);
        let (a, td) = (advance.unwrap(), tactical.unwrap());
        let pa = ours.advance_m.unwrap();
        let ptd = ours.tactical_diameter_m.unwrap();
        shown.push(format!("AD {:.2} L, TD {:.2} L", pa / l, ptd / l));
        assert!(
            (pa - a).abs() < 0.005 * a,
            "side {side}: advance {pa} vs {a}"
        );
        assert!(
            (ptd - td).abs() < 0.005 * td,
            "side {side}: tactical diameter {ptd} vs {td}"
        );
        // The paper's KVLCC2 turns within IMO's bounds with room: AD ≈ 3.1 L, TD ≈ 3.1 L.
        assert!(
            (2.8..3.4).contains(&(a / l)) && (2.8..3.4).contains(&(td / l)),
            "{a} {td}"
        );
    }
    // δ > 0 (to port) first.
    assert_eq!(shown, ["AD 3.08 L, TD 3.11 L", "AD 3.09 L, TD 3.10 L"]);
}

#[test]
fn the_published_rate_holds_the_approach_speed() {
    let model = ShipModel::from_files(&[published()]).unwrap();
    let t = trim(&model).unwrap();
    assert!(
        (t.u - model.u0).abs() < 1e-6 * model.u0,
        "u {} vs {}",
        t.u,
        model.u0
    );
    assert!(t.v.abs() < 1e-9 && t.delta.abs() < 1e-9);
    let m = model.mmg.as_ref().unwrap();
    let n = m.self_propulsion_rps(model.u0).unwrap();
    assert!((n - m.rps(0.0)).abs() < 1e-5, "{n}");
}

/// The published model turns tighter to port than to starboard, through its two
/// asymmetries, the flow straightening γ_R and the wake's C2 (a single propeller's):
/// swapping their two sides swaps the turns, equal sides make them equal, and γ_R alone
/// keeps port the tighter.
#[test]
fn port_and_starboard_differ_through_gamma_r() {
    let tactical = |file: &CoefficientFile, side: f64| {
        let model = ShipModel::from_files(std::slice::from_ref(file)).unwrap();
        let opts = ship_options(1.0, 900.0, Integrator::Rk4, true);
        let run = simulate(
            &model,
            &Maneuver::Turning(pmm::simulate::Turning {
                angle: -side * 35f64.to_radians(),
            }),
            &opts,
        )
        .unwrap();
        turning_metrics(&run, model.lpp, model.u0).turning_diameter_m
    };
    let file = published();
    let (stbd, port) = (tactical(&file, 1.0), tactical(&file, -1.0));
    assert!(port < stbd, "port {port} vs starboard {stbd}");
    let mut swapped = file.clone();
    let r = &mut swapped.mmg.as_mut().unwrap().rudder;
    std::mem::swap(&mut r.gammaR_minus, &mut r.gammaR_plus);
    let p = &mut swapped.mmg.as_mut().unwrap().propeller;
    std::mem::swap(&mut p.c2_minus, &mut p.c2_plus);
    let mut gamma_only = file.clone();
    let pg = &mut gamma_only.mmg.as_mut().unwrap().propeller;
    pg.c2_plus = pg.c2_minus.clone();
    let mut both = gamma_only.clone();
    let rb = &mut both.mmg.as_mut().unwrap().rudder;
    rb.gammaR_plus = rb.gammaR_minus.clone();
    let (s2, p2) = (tactical(&swapped, 1.0), tactical(&swapped, -1.0));
    assert!((s2 - port).abs() < 1e-6 * port && (p2 - stbd).abs() < 1e-6 * stbd);
    assert!(tactical(&gamma_only, -1.0) < tactical(&gamma_only, 1.0));
    let (s3, p3) = (tactical(&both, 1.0), tactical(&both, -1.0));
    assert!((s3 - p3).abs() < 1e-6 * s3, "{s3} {p3}");
}

/// pmm's prime system and MMG's convert exactly: the same ship in either gives the same
/// forces.
#[test]
fn the_two_prime_systems_give_the_same_forces() {
    let file = published();
    let block: &MmgBlock = file.mmg.as_ref().unwrap();
    let (l, rho, d) = (file.ship.lpp, file.ship.rho, file.ship.draft.unwrap());
    let pmm_block = block.in_prime(Prime::Pmm, l, d);
    assert_eq!(pmm_block.prime, Prime::Pmm);
    let yv = pmm_block.hull.Yv.value();
    assert!((yv - (-0.315 * d / l)).abs() < 1e-15, "{yv}");
    let back = pmm_block.in_prime(Prime::Mmg, l, d);
    assert!((back.hull.Nvvr.value() - block.hull.Nvvr.value()).abs() < 1e-15);
    let a = Mmg::new(block, l, rho, Some(d)).unwrap();
    // A pmm-prime block needs no draft.
    let b = Mmg::new(&pmm_block, l, rho, None).unwrap();
    for (u, v, r, delta) in [(7.0, -0.5, 0.003, -0.3), (4.0, 1.0, -0.005, 0.5)] {
        let (fa, fb) = (
            a.state(u, v, r, delta, 1.7).total(),
            b.state(u, v, r, delta, 1.7).total(),
        );
        for c in 0..3 {
            assert!(
                (fa[c] - fb[c]).abs() <= 1e-12 * fa[c].abs().max(1.0),
                "{fa:?} {fb:?}"
            );
        }
    }
    assert_eq!(a.added, b.added);
}

/// The rudder module's sign: pmm's δ > 0 (to port) pushes the stern to starboard and
/// turns the ship to port, as every pmm model does.
#[test]
fn positive_rudder_turns_to_port() {
    let model = ShipModel::from_files(&[published()]).unwrap();
    let m = model.mmg.as_ref().unwrap();
    let s = m.state(model.u0, 0.0, 0.0, 0.2, m.rps(0.0));
    assert!(s.rudder[1] > 0.0 && s.rudder[2] < 0.0, "{:?}", s.rudder);
    assert!(s.sin_alpha_r < 0.0);
}

/// Writes the published file with an edit and runs `pmm simulate` on it.
fn simulate_edited(edit: impl FnOnce(&mut Value)) -> (String, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap().keep();
    let mut v = published_json();
    edit(&mut v);
    let path = dir.join("edited.coefficients.json");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let out = dir.join("out");
    let a = pmm()
        .args([
            "simulate",
            path.to_str().unwrap(),
            "--rudder",
            "35",
            "--out",
        ])
        .arg(&out)
        .assert()
        .code(2);
    assert!(!out.exists(), "nothing is written on an input error");
    (stderr(&a), dir)
}

#[test]
fn bad_mmg_blocks_are_refused_with_the_fix() {
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["rudder"].as_object_mut().unwrap().remove("kappa");
    });
    assert!(e.contains("kappa"), "{e}");
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["propeller"]["kt_polynomial"] = serde_json::json!([0.3, 0.1, 0.01]);
    });
    assert!(
        e.contains("never reaches zero thrust") && e.contains("fix"),
        "{e}"
    );
    for rate in [0.0, -1.0] {
        let (e, _) = simulate_edited(|v| {
            v["mmg"]["propeller"]["rps"] = serde_json::json!(rate);
        });
        assert!(
            e.contains("propeller.rps") && e.contains("above zero"),
            "{e}"
        );
    }
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["rudder"]["beta_r_range_deg"] = serde_json::json!([10.0, -10.0]);
    });
    assert!(e.contains("beta_r_range_deg"), "{e}");
    let (e, _) = simulate_edited(|v| {
        v["ship"].as_object_mut().unwrap().remove("draft");
    });
    assert!(e.contains("ship.draft"), "{e}");
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["hull"]["Yv"] = serde_json::json!({"value": -0.3, "se": -1.0});
    });
    assert!(e.contains("hull.Yv"), "{e}");
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["covariance"] = serde_json::json!([{"names": ["mmg.hull.Yv", "mmg.hull.Yq"], "matrix": [[1.0, 0.0], [0.0, 1.0]]}]);
    });
    assert!(e.contains("mmg.hull.Yq"), "{e}");
    let (e, _) = simulate_edited(|v| {
        v["mmg"]["covariance"] = serde_json::json!([{"names": ["mmg.hull.Yv", "mmg.hull.Nv"], "matrix": [[1.0, 0.5], [0.2, 1.0]]}]);
    });
    assert!(e.contains("symmetric"), "{e}");
}

/// Uncertainty samples an MMG block's parameters by their covariance names, each drawn
/// from its se (the identified file's), and puts the draws back into the block.
#[test]
fn uncertainty_draws_the_identified_mmg_parameters() {
    use pmm::studies::uncertainty::Distribution;
    let file =
        CoefficientFile::read(&root().join("fixtures/kvlcc2/mmg.coefficients.json")).unwrap();
    let d = Distribution::of(&file, None, false).unwrap();
    let k = d
        .names
        .iter()
        .position(|n| n == "mmg.rudder.epsilon")
        .expect("ε is sampled");
    let eps = file.mmg.as_ref().unwrap().rudder.epsilon.clone();
    assert_eq!(d.mean[k], eps.value());
    assert!((d.std()[k] - eps.se().unwrap()).abs() < 1e-15);
    // Borrowed values without se are held.
    assert!(!d.names.iter().any(|n| n == "mmg.hull.Yr"));
    // ε and κ, fitted together, are drawn with their joint covariance.
    let b = file.mmg.as_ref().unwrap();
    let c = b
        .covariance
        .iter()
        .find(|c| c.names.iter().any(|n| n == "mmg.rudder.kappa"))
        .expect("the inflow step's block");
    let (i, j) = (
        c.names
            .iter()
            .position(|n| n == "mmg.rudder.epsilon")
            .unwrap(),
        c.names
            .iter()
            .position(|n| n == "mmg.rudder.kappa")
            .unwrap(),
    );
    let kk = d
        .names
        .iter()
        .position(|n| n == "mmg.rudder.kappa")
        .unwrap();
    assert!(c.matrix[i][j] != 0.0);
    assert_eq!(d.covariance[(k, kk)], c.matrix[i][j]);
    assert!((c.matrix[i][i].sqrt() - eps.se().unwrap()).abs() < 1e-12);
    let v = d.draw(7, 0);
    let drawn = d.with_values(&v);
    assert_eq!(drawn.mmg.as_ref().unwrap().rudder.epsilon.value(), v[k]);
    assert_eq!(d.values_of(&drawn), v);
}

/// Mucha's ranking covers an MMG model's parameters: the rudder's inflow ε of the
/// published KVLCC2 moves its 35° turn most, and the given dimensions are not ranked.
#[test]
fn mucha_ranks_the_mmg_parameters() {
    use pmm::studies::sensitivity::{rank, RankOptions, Scenario};
    let opts = ship_options(1.0, 1200.0, Integrator::Rk4, true);
    let scenario = Scenario::new(
        Maneuver::Turning(pmm::simulate::Turning {
            angle: -35f64.to_radians(),
        }),
        opts,
    )
    .unwrap();
    let r = rank(
        &[published()],
        &[],
        &scenario,
        &RankOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    assert_eq!(r.rows[0].name, "mmg.rudder.epsilon");
    assert!(r.rows[0].significant);
    assert!(r
        .rows
        .iter()
        .all(|row| !row.name.ends_with("_m2") && !row.name.ends_with("_m")));
    assert!(r.rows.iter().any(|row| row.name == "mmg.hull.Nr"));
}

/// The open-water table's index finds the segment the search finds, on a table with
/// an uneven last row (the HMRI one) and on an uneven one.
#[test]
fn the_indexed_open_water_lookup_is_the_search() {
    use pmm::devices::mmg::KtCurve;
    let file =
        CoefficientFile::read(&root().join("fixtures/kvlcc2/mmg.coefficients.json")).unwrap();
    let hmri = KtCurve::from_block(&file.mmg.unwrap().propeller).unwrap();
    let uneven = KtCurve::Table(vec![[0.0, 0.3], [0.1, 0.28], [0.3, 0.2], [0.9, -0.05]]);
    for curve in [hmri, uneven] {
        let index = curve.index().expect("a table");
        for i in -200..1500 {
            let j = i as f64 * 0.000713;
            let (a, b) = (curve.kt(j), curve.kt_indexed(j, &index));
            assert!((a - b).abs() <= 1e-15, "J = {j}: {a} vs {b}");
        }
        for j in [0.0, 0.05, 0.1, 0.3, 0.777, 0.9] {
            assert!((curve.kt(j) - curve.kt_indexed(j, &index)).abs() <= 1e-15);
        }
    }
}

/// A turn of the identified model that takes the rudder's β_R past the drift angles its
/// γ_R was identified over says so (the published model, without that range, does not).
#[test]
fn a_turn_beyond_the_tested_beta_r_says_so() {
    let text = crate::common::pmm_ok([
        "simulate",
        "fixtures/kvlcc2/mmg.coefficients.json",
        "--rudder",
        "35",
        "--duration",
        "600",
        "--step",
        "0.5",
    ]);
    assert!(
        text.contains("outside the tested motion: β_R [deg]") && text.contains("tested -30 to 30"),
        "{text}"
    );
    let text = crate::common::pmm_ok([
        "simulate",
        "fixtures/kvlcc2/mmg-published.coefficients.json",
        "--rudder",
        "35",
        "--duration",
        "600",
        "--step",
        "0.5",
    ]);
    assert!(!text.contains("β_R"), "{text}");
}

proptest::proptest! {
    /// The envelope's cheap bounds on β_R hold the exact β_R wherever they are given
    /// (ahead, |v| ≤ u), and are tight to 2.5e-4 rad for drift angles below 26°.
    #[test]
    fn beta_r_bounds_hold_the_exact_value(
        u in 0.01f64..10.0,
        ratio in -1.0f64..1.0,
        r in -0.05f64..0.05,
    ) {
        let file = published();
        let block: &MmgBlock = file.mmg.as_ref().unwrap();
        let (l, rho, d) = (file.ship.lpp, file.ship.rho, file.ship.draft.unwrap());
        let m = Mmg::new(block, l, rho, Some(d)).unwrap();
        let v = ratio * u;
        let speed = (u * u + v * v).sqrt();
        let exact = m.beta_r(u, v, r, speed);
        let [lo, hi] = m.beta_r_bounds(u, v, r, speed).unwrap();
        proptest::prop_assert!(lo <= exact && exact <= hi, "{lo} {exact} {hi}");
        if ratio.abs() < 0.5 {
            proptest::prop_assert!(hi - lo < 2.5e-4, "{lo} {hi}");
        }
        // Astern, or more sideways than ahead: no bounds, the exact value is used.
        proptest::prop_assert!(m.beta_r_bounds(-u, v, r, speed).is_none());
        proptest::prop_assert!(m.beta_r_bounds(u, 1.01 * u, r, speed).is_none());
    }
}

/// The envelope's β_R line, which skips the arc tangent where its bracket decides, is the
/// line of the exact β_R at every sample: the same peak to the bit and the same share,
/// on the identified model's turns both ways and a zig-zag, on the adaptive integrator.
#[test]
fn the_beta_r_envelope_is_the_exact_one() {
    let file =
        CoefficientFile::read(&root().join("fixtures/kvlcc2/mmg.coefficients.json")).unwrap();
    let block: &MmgBlock = file.mmg.as_ref().unwrap();
    let [lo, hi] = block.rudder.beta_r_range_deg.unwrap();
    let mmg = Mmg::new(block, file.ship.lpp, file.ship.rho, file.ship.draft).unwrap();
    let model = ShipModel::from_files(std::slice::from_ref(&file)).unwrap();
    let opts = ship_options(0.1, 900.0, Integrator::Adaptive, true);
    let maneuvers = [
        Maneuver::Turning(pmm::simulate::Turning {
            angle: -35f64.to_radians(),
        }),
        Maneuver::Turning(pmm::simulate::Turning {
            angle: 35f64.to_radians(),
        }),
        Maneuver::ZigZag(pmm::simulate::ZigZag {
            angle: 20f64.to_radians(),
            heading: 20f64.to_radians(),
        }),
    ];
    let tol = 1e-9 * lo.abs().max(hi.abs()) + 1e-4 * (hi - lo);
    let mut lines = 0;
    for m in &maneuvers {
        let run = simulate(&model, m, &opts).unwrap();
        let (mut outside, mut peak) = (0usize, None::<f64>);
        let dist = |y: f64| if y < lo { lo - y } else { y - hi };
        for s in &run.states {
            let b = mmg
                .beta_r(s.u, s.v, s.r, (s.u * s.u + s.v * s.v).sqrt())
                .to_degrees();
            if b < lo - tol || b > hi + tol {
                outside += 1;
                if peak.is_none_or(|p| dist(b) > dist(p)) {
                    peak = Some(b);
                }
            }
        }
        let line = run.validity.envelope.iter().find(|e| e.variable == "bR");
        match (line, peak) {
            (Some(e), Some(p)) => {
                lines += 1;
                assert_eq!(e.peak.to_bits(), p.to_bits(), "{m:?}");
                assert_eq!(e.share, outside as f64 / run.states.len() as f64);
            }
            (None, None) => {}
            (e, p) => panic!("{m:?}: envelope {e:?}, exact peak {p:?}"),
        }
    }
    // The 35° turns leave the tested β_R (the case the bracket must get right).
    assert!(lines >= 2, "{lines}");
}
