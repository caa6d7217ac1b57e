//! The prescribed motion of a planned run, written for the tools that carry it out:
//! OpenFOAM's `tabulated6DoFMotion` table, a STAR-CCM+ motion table, ANSYS CFX
//! expressions (CCL) and the carriage's set points.
//!
//! Every file describes [`Motion`] (Tab. 5.3) with θ = ω t, i.e. phase zero at t = 0,
//! the time origin pmm's manifest expects (no `phase_time` needed).
//!
//! **Frames.** The three CFD files give the ship origin's displacement and the rotation
//! in the solver frame of [`crate::core::motion`] (earth-fixed axes moving with the
//! carriage at U, so the inlet carries the forward speed), written in the z-up axes the
//! CFD codes use: x forward, y to port, z up. There y_cfd = −y_s and the rotation about
//! z_up is −ψ. The campaign's runs therefore carry `axes: {"x": "x", "y": "-y", "z": "-z"}`.
//! The carriage file is in pmm's own axes (y to starboard, ψ to starboard positive), as
//! the carriage's lateral and yaw drives take them.
//!
//! **Ramp.** Starting a PMM at full amplitude is a velocity jump. Each file may start
//! with `ramp_periods` whole periods in which the displacements grow with the smooth
//! step s(τ) = τ³(10 − 15τ + 6τ²) of τ = t/(ramp T); afterwards the motion is Tab. 5.3
//! exactly. The analysed periods are the run's last ones, after the ramp and the
//! transient.

use crate::core::motion::Motion;
use crate::core::text::num_sig;
use std::fmt::Write as _;

/// Where the motion is sampled and how it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Samples per period of the tables.
    pub per_period: usize,
    /// Periods written (ramp included).
    pub periods: usize,
    /// Whole periods of smooth start (0: full amplitude from t = 0).
    pub ramp_periods: usize,
}

/// The ramp factor at t: the smooth step over the first `ramp_periods` periods, 1 after.
pub fn ramp(m: &Motion, s: &Sampling, t: f64) -> f64 {
    if s.ramp_periods == 0 {
        return 1.0;
    }
    let tau = (t / (s.ramp_periods as f64 * m.period())).clamp(0.0, 1.0);
    tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau)
}

/// The prescribed pose at t in pmm's solver axes: (x_s, y_s \[m\], ψ \[rad\]), ramp applied.
pub fn pose(m: &Motion, s: &Sampling, t: f64) -> (f64, f64, f64) {
    let k = ramp(m, s, t);
    let (x, y) = m.origin_in_solver(t);
    (k * x, k * y, k * m.psi(t))
}

/// The sample times: `per_period` a period over `periods` periods, both ends included.
pub fn times(m: &Motion, s: &Sampling) -> Vec<f64> {
    let n = s.per_period * s.periods;
    let dt = m.period() / s.per_period as f64;
    (0..=n).map(|i| i as f64 * dt).collect()
}

/// A number as the tables and expressions give it to the solver: the shortest text
/// that reads back to the same f64 (the comment lines for people are rounded).
fn exact(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

/// OpenFOAM's `tabulated6DoFMotion` table (`timeDataFileContent`): the sample count,
/// then `(t ((x y z) (rx ry rz)))` with the rotations in degrees, z-up axes.
pub fn openfoam(m: &Motion, s: &Sampling, run: &str) -> String {
    let t = times(m, s);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// pmm plan: run {run}, {} test, U = {} m/s, omega = {} rad/s; phase zero at t = 0.\n\
         // Solver frame moving with the carriage, axes x forward, y to port, z up;\n\
         // translation [m] of the ship origin, rotation [deg] (tabulated6DoFMotion).",
        m.kind,
        num_sig(m.speed, 4),
        num_sig(m.omega, 6)
    );
    let _ = writeln!(out, "{}\n(", t.len());
    for &ti in &t {
        let (x, y, psi) = pose(m, s, ti);
        let _ = writeln!(
            out,
            "({} (({} {} 0) (0 0 {})))",
            exact(ti),
            exact(x),
            exact(-y),
            exact(-psi.to_degrees())
        );
    }
    out.push_str(")\n");
    out
}

/// The STAR-CCM+ motion table (CSV): time, translation and rotation of the ship origin
/// in z-up axes, SI units and radians named in the header.
pub fn starccm(m: &Motion, s: &Sampling) -> String {
    let mut out = String::from(
        "Time [s],Translation X [m],Translation Y [m],Translation Z [m],\
         Rotation X [rad],Rotation Y [rad],Rotation Z [rad]\n",
    );
    for ti in times(m, s) {
        let (x, y, psi) = pose(m, s, ti);
        let _ = writeln!(
            out,
            "{},{},{},0,0,0,{}",
            exact(ti),
            exact(x),
            exact(-y),
            exact(-psi)
        );
    }
    out
}

/// The carriage's set points (CSV, pmm axes): time, surge x, lateral y, heading ψ.
pub fn carriage(m: &Motion, s: &Sampling) -> String {
    let mut out = String::from("t_s,x_m,y_m,psi_deg\n");
    for ti in times(m, s) {
        let (x, y, psi) = pose(m, s, ti);
        let _ = writeln!(
            out,
            "{},{},{},{}",
            exact(ti),
            exact(x),
            exact(y),
            exact(psi.to_degrees())
        );
    }
    out
}

/// One harmonic sum as a CEL expression of `pmmTheta`: `a*sin(k*pmmTheta) + b*cos(…)`.
/// Terms below 1e-13 of the largest are rounding of the spectral path and left out.
fn cel_sum(terms: &[(usize, f64, f64)], scale: f64) -> String {
    let big = terms
        .iter()
        .map(|&(_, a, b)| a.abs().max(b.abs()))
        .fold(0.0, f64::max);
    let mut parts = Vec::new();
    for &(k, a, b) in terms {
        if a.abs() > 1e-13 * big {
            parts.push(format!("{}*sin({k}*pmmTheta)", exact(scale * a)));
        }
        if b.abs() > 1e-13 * big {
            parts.push(format!("{}*cos({k}*pmmTheta)", exact(scale * b)));
        }
    }
    if parts.is_empty() {
        "0".into()
    } else {
        parts.join(" + ")
    }
}

/// ANSYS CFX expressions (CCL) of the motion, as the thesis prescribed its mesh motion:
/// `pmmX`, `pmmY` \[m\] and `pmmPsi` \[rad\] of the ship origin in z-up axes (y to port,
/// the rotation about z up), `pmmRamp` the smooth start. The yaw path is its harmonic
/// series (the integral of Tab. 5.3 has no closed form).
pub fn cfx(m: &Motion, s: &Sampling, run: &str) -> String {
    let (xh, yh) = m.path_harmonics();
    let ramp = if s.ramp_periods == 0 {
        "1".to_string()
    } else {
        let t_ramp = s.ramp_periods as f64 * m.period();
        format!(
            "if(t < {r} [s], (t/{r} [s])^3*(10 - 15*(t/{r} [s]) + 6*(t/{r} [s])^2), 1)",
            r = exact(t_ramp)
        )
    };
    let psi_amp = m.r_amp / m.omega;
    let psi = if psi_amp == 0.0 {
        "0".to_string()
    } else {
        format!("{}*sin(pmmTheta)", exact(-psi_amp))
    };
    format!(
        "# pmm plan: run {run}, {} test, U = {} m/s; phase zero at t = 0.\n\
         # Solver frame moving with the carriage, axes x forward, y to port, z up.\n\
         LIBRARY:\n  CEL:\n    EXPRESSIONS:\n\
         \x20     pmmOmega = {} [s^-1]\n\
         \x20     pmmTheta = pmmOmega*t\n\
         \x20     pmmRamp = {ramp}\n\
         \x20     pmmX = pmmRamp*({})*1 [m]\n\
         \x20     pmmY = pmmRamp*({})*1 [m]\n\
         \x20     pmmPsi = pmmRamp*({})*1 [rad]\n\
         \x20   END\n  END\nEND\n",
        m.kind,
        num_sig(m.speed, 4),
        exact(m.omega),
        cel_sum(&xh, 1.0),
        cel_sum(&yh, -1.0),
        psi
    )
}

/// The four files of one run: `(folder, extension, text)`.
pub fn all(m: &Motion, s: &Sampling, run: &str) -> [(&'static str, &'static str, String); 4] {
    [
        ("openfoam", "dat", openfoam(m, s, run)),
        ("starccm", "csv", starccm(m, s)),
        ("cfx", "ccl", cfx(m, s, run)),
        ("carriage", "csv", carriage(m, s)),
    ]
}
