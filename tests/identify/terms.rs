//! Term algebra: names, units and the prime rule against every entry of App. E.

use pmm::core::terms::{prime_inertia, prime_mass, Factor, Force, Term, Var};
use proptest::prelude::*;

fn appendix_e() -> Vec<(String, i32, i32)> {
    let text = include_str!("../data/appendix-e.csv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("monomial"))
        .map(|l| {
            let p: Vec<&str> = l.split(',').collect();
            (
                p[0].to_string(),
                p[1].parse().unwrap(),
                p[2].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn prime_rule_matches_every_entry_of_appendix_e() {
    let entries = appendix_e();
    assert_eq!(entries.len(), 35);
    // Awkward values so that a wrong power cannot cancel.
    let (rho, l, u): (f64, f64, f64) = (1025.0, 74.4, 2.0_f64.sqrt() + 0.3);
    for (mono, pu, pl) in entries {
        for force in Force::ALL {
            let t: Term = format!("{}{mono}", force.letter()).parse().unwrap();
            let extra = if force == Force::N { 1 } else { 0 };
            let want = 0.5 * rho * u.powi(pu) * l.powi(pl + extra);
            let got = t.prime_scale(rho, l, u);
            assert!(
                (got / want - 1.0).abs() < 1e-13,
                "{t}: {got} vs App. E {want}"
            );
        }
    }
}

#[test]
fn mass_and_inertia_primes() {
    assert!(
        (prime_mass(4.8e6, 1025.0, 74.4) - 4.8e6 / (0.5 * 1025.0 * 74.4f64.powi(3))).abs() < 1e-15
    );
    assert!(
        (prime_inertia(1.66e9, 1025.0, 74.4) - 1.66e9 / (0.5 * 1025.0 * 74.4f64.powi(5))).abs()
            < 1e-15
    );
}

#[test]
fn reference_table_names_parse_and_print_back() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/reference/osv-derivatives.csv"
    ))
    .unwrap();
    let names: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(names.len(), 66);
    for n in names {
        let t: Term = n.parse().unwrap();
        assert_eq!(t.name(), n, "the thesis spelling is printed");
        assert_eq!(t.canonical_name().parse::<Term>().unwrap(), t);
    }
}

#[test]
fn spec_examples() {
    for (name, canonical) in [
        ("Yv", "Yv"),
        ("Yvvv", "Yvvv"),
        ("Yvdotvv", "Yvvvdot"),
        ("Nrrv", "Nvrr"),
        ("Yvvr", "Yvvr"),
        ("Xrv", "Xvr"),
        ("Yd", "Yd"),
        ("Yddd", "Yddd"),
        ("Y|v|v", "Y|v|v"),
        ("X0", "X0"),
    ] {
        let t: Term = name.parse().unwrap();
        assert_eq!(t.canonical_name(), canonical);
        assert_eq!(t.name().parse::<Term>().unwrap(), t);
    }
}

fn factor() -> impl Strategy<Value = Factor> {
    let vars = prop_oneof![
        Just(Var::U),
        Just(Var::V),
        Just(Var::R),
        Just(Var::Udot),
        Just(Var::Vdot),
        Just(Var::Rdot),
        Just(Var::D)
    ];
    (vars, any::<bool>()).prop_map(|(var, abs)| {
        if abs && matches!(var, Var::U | Var::V | Var::R) {
            Factor::abs(var)
        } else {
            Factor::plain(var)
        }
    })
}

fn force() -> impl Strategy<Value = Force> {
    prop_oneof![Just(Force::X), Just(Force::Y), Just(Force::N)]
}

fn token(f: &Factor) -> String {
    let base = match f.var {
        Var::U => "u",
        Var::V => "v",
        Var::R => "r",
        Var::Udot => "udot",
        Var::Vdot => "vdot",
        Var::Rdot => "rdot",
        Var::D => "d",
    };
    if f.plain {
        base.into()
    } else {
        format!("|{base}|")
    }
}

proptest! {
    #[test]
    fn parse_print_is_identity(force in force(), factors in prop::collection::vec(factor(), 0..6)) {
        let t = Term::new(force, factors);
        prop_assert_eq!(t.name().parse::<Term>().unwrap(), t.clone());
        prop_assert_eq!(t.canonical_name().parse::<Term>().unwrap(), t.clone());
        prop_assert_eq!(t.to_string(), t.name());
    }

    #[test]
    fn any_token_order_is_the_same_term(force in force(), factors in prop::collection::vec(factor(), 1..6), seed in any::<u64>()) {
        let mut shuffled = factors.clone();
        let mut s = seed;
        for i in (1..shuffled.len()).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            shuffled.swap(i, (s >> 33) as usize % (i + 1));
        }
        let name: String = std::iter::once(force.letter().to_string()).chain(shuffled.iter().map(token)).collect();
        prop_assert_eq!(name.parse::<Term>().unwrap(), Term::new(force, factors));
    }

    #[test]
    fn prime_rule_is_dimensionally_consistent(force in force(), factors in prop::collection::vec(factor(), 0..5), k in 0.5f64..3.0) {
        // Dimensional analysis, independent of the rule: the SI derivative has units
        // force/Π(variable units) = kg·m^(1−#lin)·s^(−2+#vel+2#acc) (one more m for N),
        // where m/s counts for Δu, v; 1/s for r; m/s² for u̇, v̇; 1/s² for ṙ. The
        // divisor ½ρU^p L^q has kg·m^(p+q−3)·s^(−p), so p and q follow.
        let (mut m_exp, mut s_exp) = (if force == Force::N { 2 } else { 1 }, -2);
        for f in &factors {
            match f.var {
                Var::U | Var::V => { m_exp -= 1; s_exp += 1; }
                Var::R => { s_exp += 1; }
                Var::Udot | Var::Vdot => { m_exp -= 1; s_exp += 2; }
                Var::Rdot => { s_exp += 2; }
                Var::D => {}
            }
        }
        let p = -s_exp;
        let q = m_exp + 3 - p;
        let t = Term::new(force, factors);
        let (rho, l, u) = (1000.0, 10.0, 3.0);
        let ratio_l = t.prime_scale(rho, l * k, u) / t.prime_scale(rho, l, u);
        prop_assert!((ratio_l / k.powi(q) - 1.0).abs() < 1e-12);
        let ratio_u = t.prime_scale(rho, l, u * k) / t.prime_scale(rho, l, u);
        prop_assert!((ratio_u / k.powi(p) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn garbage_never_panics(s in "\\PC{0,12}") {
        let _ = s.parse::<Term>();
    }
}
