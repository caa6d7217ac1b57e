//! Whether a ship's mass and yaw inertia can be a ship's: the unit slips (tonnes for
//! kilograms) that would otherwise simulate a ship 1000 times too light and pass.

/// The smallest and largest m′ = m / (½ρL³) of a ship or model (a slender 0.4-block
/// hull to a full 0.9-block barge: 0.003 to 0.065), with a factor of three each way.
const PRIME_MASS: (f64, f64) = (1e-3, 0.2);

/// The smallest and largest (k_zz/L)² = I_z / (m L²) (k_zz from 0.1 L to 0.39 L).
const RADIUS_SQUARED: (f64, f64) = (0.01, 0.15);

/// Which of a ship's mass and yaw inertia cannot be a ship's (a unit slip: tonnes for
/// kg), and why, when one cannot: m′ outside [`PRIME_MASS`], the block coefficient
/// m / (ρ L B T) outside 0.2 to 1.1 where B and T are given, (k_zz/L)² outside
/// [`RADIUS_SQUARED`].
pub(crate) fn implausible_body(s: &crate::coefficients::Ship) -> Option<(&'static str, String)> {
    use crate::core::text::num;
    let m = s.mass?;
    let prime = crate::core::terms::prime_mass(m, s.rho, s.lpp);
    if !(PRIME_MASS.0..=PRIME_MASS.1).contains(&prime) {
        return Some((
            "mass",
            format!(
                "m′ = m / (½ρL³) = {}, where a ship's lies between {} and {}",
                crate::core::text::num_sig(prime, 3),
                num(PRIME_MASS.0),
                num(PRIME_MASS.1)
            ),
        ));
    }
    if let (Some(b), Some(t)) = (s.beam, s.draft) {
        let cb = m / (s.rho * s.lpp * b * t);
        if !(0.2..=1.1).contains(&cb) {
            return Some(("mass", format!(
                "the block coefficient m / (ρ L B T) with B {} m and T {} m is {}, where a ship's lies between 0.2 and 1.1",
                num(b),
                num(t),
                crate::core::text::num_sig(cb, 3)
            )));
        }
    }
    let k2 = s.izz? / (m * s.lpp * s.lpp);
    (!(RADIUS_SQUARED.0..=RADIUS_SQUARED.1).contains(&k2)).then(|| {
        ("izz", format!(
            "(k_zz/L)² = I_z / (m L²) = {}, where a ship's lies between {} and {} (k_zz from 0.1 L to 0.39 L)",
            crate::core::text::num_sig(k2, 3),
            num(RADIUS_SQUARED.0),
            num(RADIUS_SQUARED.1)
        ))
    })
}

/// What is unusual, though possible, in a ship's mass distribution, for the warnings of
/// a simulation: the yaw radius of gyration k_zz = √(I_z/m) outside 0.15 L to 0.35 L
/// (ships lie near 0.25 L), the centre of gravity more than 0.1 L from amidships.
pub(crate) fn unusual_body(mass: f64, izz: f64, xg: f64, lpp: f64) -> Vec<String> {
    use crate::core::text::num_sig;
    let mut w = Vec::new();
    if !(mass > 0.0 && izz > 0.0 && lpp > 0.0) {
        return w;
    }
    let k = (izz / mass).sqrt() / lpp;
    if !(0.15..=0.35).contains(&k) {
        w.push(format!(
            "the yaw radius of gyration is {} L (k_zz = √(I_z/m)), where ships lie between 0.15 L and 0.35 L: check ⟨izz⟩ (kg·m², about the centre of gravity) against ⟨mass⟩",
            num_sig(k, 3)
        ));
    }
    if (xg / lpp).abs() > 0.1 {
        w.push(format!(
            "the centre of gravity is {} L {} amidships, where ships' lie within 0.1 L: check ⟨xg⟩ (metres from amidships, forward positive)",
            num_sig((xg / lpp).abs(), 3),
            if xg > 0.0 { "forward of" } else { "aft of" }
        ));
    }
    w
}
