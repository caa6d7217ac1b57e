//! Coefficient files of installed devices, built from what a device's tests give: the
//! Eq. 6.18 terms of azimuth thrusters steered together, and the speed-table row that
//! makes a tunnel thruster give a measured increment.

use crate::coefficients::derivatives::Derivative;
use crate::coefficients::derivatives::Derivatives;
use crate::coefficients::file::CoefficientFile;
use crate::core::terms::{Force, Term, Var};
use crate::devices::thruster::AzimuthTerms;
use crate::devices::tunnel::SpeedPoint;

/// The coefficient file of `count` azimuth thrusters steered together, as terms: X0,
/// Yd, Yddd, Nd, Nddd, each `count` times one thruster's (Y0 and N0 of a twin
/// installation cancel, the flow being symmetric, Sec. 6.4.3.2). The ship data, U0,
/// speed scaling and rigid-body convention are `like`'s (the hull the terms go with);
/// `source` names the data the terms come from.
///
/// ```
/// use pmm::coefficients::{azimuth_set, CoefficientFile, Derivatives, Ship};
/// use pmm::devices::thruster::AzimuthTerms;
/// let one = AzimuthTerms { x0: 1e-3, y0: 1e-4, yd: 2e-3, yddd: -1e-4, n0: -1e-4, nd: -1e-3, nddd: 5e-5, y_rms: 0.0, n_rms: 0.0 };
/// let ship = Ship { lpp: 74.4, rho: 1025.0, mass: None, izz: None, xg: None, beam: None, draft: None };
/// let hull = CoefficientFile::new("hull".into(), ship, 2.0, Derivatives::default());
/// let f = azimuth_set(&one, 2, &hull, "points.csv");
/// assert_eq!(f.derivatives["Yd"].nd, 4e-3);
/// assert!(f.derivatives.by_name("Y0").is_none());
/// ```
pub fn azimuth_set(
    a: &AzimuthTerms,
    count: usize,
    like: &CoefficientFile,
    source: &str,
) -> CoefficientFile {
    let k = count as f64;
    let d = |nd: f64| Derivative {
        prior: None,
        nd,
        si: None,
        se: None,
        from: Some(source.to_string()),
        method: Some("propulsion-points".into()),
    };
    let mut derivatives = Derivatives::default();
    for (force, vars, v) in [
        (Force::X, &[][..], a.x0),
        (Force::Y, &[Var::D][..], a.yd),
        (Force::Y, &[Var::D; 3][..], a.yddd),
        (Force::N, &[Var::D][..], a.nd),
        (Force::N, &[Var::D; 3][..], a.nddd),
    ] {
        derivatives.insert(Term::of(force, vars), d(k * v));
    }
    CoefficientFile {
        speed_scaling: like.speed_scaling,
        rigid_body: like.rigid_body,
        ..CoefficientFile::new(
            format!("{count} azimuth thruster(s), Eq. 6.18 from {source}"),
            like.ship.clone(),
            like.reference_speed,
            derivatives,
        )
    }
}

/// Why a tunnel thruster cannot be calibrated to an increment ([`tunnel_row`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// The increment holds no Y0 and N0.
    #[error("{0}: the increment has no Y0 and N0 to calibrate the device to")]
    NoForce(String),
    /// The increment and the hull are of different ships.
    #[error("the increment and the hull of {} are of different lengths or densities: give the hull the increment was measured on", crate::core::text::option("ship"))]
    OtherShip,
    /// ΔY0 is zero.
    #[error("the increment's ΔY0 is zero: the thruster did nothing measurable")]
    NoEffect,
}

/// The speed-table row that makes a tunnel thruster of bollard force `yr0` \[N\] give the
/// increment's ΔY0 and ΔN0 at its U0 (f = |ΔY0| / Y_r, lever ΔN0 / ΔY0, from
/// ½ρU0²L² and ½ρU0²L³), and that ΔY0 \[N\]; `hull` must be the ship the increment
/// was measured on.
///
/// # Errors
/// [`CalibrationError`] when the increment has no Y0 and N0, is of another ship than the hull, or its ΔY0 is zero.
pub fn tunnel_row(
    inc: &CoefficientFile,
    hull: &CoefficientFile,
    yr0: f64,
) -> Result<(SpeedPoint, f64), CalibrationError> {
    let nd = |n: &str| inc.derivatives.by_name(n).map(|d| d.nd);
    let (Some(dy), Some(dn)) = (nd("Y0"), nd("N0")) else {
        return Err(CalibrationError::NoForce(inc.name.clone()));
    };
    let (u0, l, rho) = (inc.reference_speed, inc.ship.lpp, inc.ship.rho);
    if (l - hull.ship.lpp).abs() > 1e-9 * l || (rho - hull.ship.rho).abs() > 1e-9 * rho {
        return Err(CalibrationError::OtherShip);
    }
    let q = 0.5 * rho * u0 * u0 * l * l;
    let (dy, dn) = (dy * q, dn * q * l);
    if dy == 0.0 {
        return Err(CalibrationError::NoEffect);
    }
    Ok((
        SpeedPoint {
            speed_mps: u0,
            force_factor: dy.abs() / yr0,
            lever_m: Some(dn / dy),
        },
        dy,
    ))
}
