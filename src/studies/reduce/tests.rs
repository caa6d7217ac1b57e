//! Unit tests of the reduction: the presets and the ranking reader.

use crate::coefficients::Ship;
use crate::coefficients::{CoefficientFile, Derivative};
use crate::core::terms::Term;
use crate::studies::reduce::error::ReduceError;
use crate::studies::reduce::structures::{from_ranking, preset, Preset, RankedName};

fn file(names: &[(&str, f64)]) -> CoefficientFile {
    let ship = Ship {
        lpp: 74.4,
        rho: 1025.0,
        mass: Some(4.8e6),
        izz: Some(1.66e9),
        xg: Some(0.0),
        beam: None,
        draft: None,
    };
    let derivatives = names
        .iter()
        .map(|(n, v)| (n.parse::<Term>().unwrap(), Derivative::value(*v)))
        .collect();
    CoefficientFile::new("t".into(), ship, 2.0, derivatives)
}

#[test]
fn presets_follow_the_equations() {
    // Counts of Eq. 6.9–6.11 (8 + 11 + 11), 6.12–6.14 (7 + 12 + 12), 6.22–6.24 (6 + 12 + 12):
    // every name of the presets' lists parses.
    assert_eq!(Preset::BareHull.terms().len(), 30);
    assert_eq!(Preset::BowThruster.terms().len(), 31);
    assert_eq!(Preset::Integrated.terms().len(), 30);
    // Eq. 6.22–6.24 drop the velocity-acceleration terms of the bow-thruster model.
    for n in ["Xrdotr", "Yvdotvv", "Yrdotrr", "Nvdotvv", "Nrdotrr"] {
        let t: Term = n.parse().unwrap();
        assert!(Preset::BowThruster.terms().contains(&t));
        assert!(!Preset::Integrated.terms().contains(&t));
    }
    assert!("integrated".parse::<Preset>().is_ok());
    assert!("all".parse::<Preset>().is_err());
}

#[test]
fn integrated_balances_x_and_needs_thrusters() {
    let hull = file(&[("X0", -2e-3), ("Xu", -1e-3), ("Xuu", 5e-4), ("Yv", -2e-2)]);
    assert!(matches!(
        preset(std::slice::from_ref(&hull), Preset::Integrated),
        Err(ReduceError::Missing { .. })
    ));
    let thr = file(&[("X0", 1.5e-3), ("Yd", 9e-3), ("Nd", -4e-3), ("Ydd", 1.0)]);
    let r = preset(&[hull, thr], Preset::Integrated).unwrap();
    assert_eq!(r.file.derivatives["X0"].nd, 0.0);
    assert!(r.kept.contains(&"Yd".to_string()));
    assert!(r.dropped.iter().any(|d| d.name == "Xuu"));
    assert!(r.dropped.iter().any(|d| d.name == "Ydd"));
    assert!(r.absent.contains(&"Nr".to_string()));
    assert!(r.notes[0].contains("-5.000000e-4"), "{}", r.notes[0]);
}

#[test]
fn ranking_keeps_significant_always_and_unranked() {
    let m = file(&[("Yr", 1.0), ("Yrrr", 2.0), ("Yrdot", 3.0), ("Nr", 4.0)]);
    let ranking = vec![
        RankedName {
            name: "Yrrr".into(),
            significant: true,
        },
        RankedName {
            name: "Yr".into(),
            significant: false,
        },
        RankedName {
            name: "Yrdot".into(),
            significant: false,
        },
    ];
    let r = from_ranking(&[m], &ranking, &["Yrdot".parse().unwrap()]).unwrap();
    assert_eq!(r.kept, vec!["Yrrr", "Yrdot", "Nr"]);
    assert_eq!(r.dropped.len(), 1);
    assert_eq!(r.dropped[0].name, "Yr");
    assert!(r.notes[0].contains("Nr"));
}
