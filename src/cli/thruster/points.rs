//! `pmm thruster points`: the Eq. 6.18 terms of azimuth thrusters from propulsion points.

use super::list;
use crate::cli::{create_dir, flag, write_error, write_file, CliError};
use pmm::coefficients::{azimuth_set, CoefficientFile, Derivatives, Ship};
use pmm::devices::thruster::{
    azimuth_terms, operating_point, ship_fixed, yaw_coefficient, AzimuthCurve, Propulsion,
    TablePoint,
};
use pmm::ingest::read_table;
use std::path::PathBuf;

/// Options of `pmm thruster points`.
#[derive(clap::Args)]
pub struct PointsArgs {
    /// CSV with delta_deg, J, kFx, kFy, kQz.
    #[arg(long)]
    pub data: PathBuf,
    /// Ship resistance R_t at U0 [N].
    #[arg(long)]
    pub resistance: f64,
    /// A known propulsion point K_X,J,N (k_x, advance ratio, rate [Hz]) that fixes t and w.
    #[arg(long)]
    pub calibrate: Option<String>,
    /// Thrust deduction t (with --wake, instead of --calibrate).
    #[arg(long)]
    pub thrust_deduction: Option<f64>,
    /// Wake fraction w.
    #[arg(long)]
    pub wake: Option<f64>,
    /// Propeller diameter [m].
    #[arg(long, default_value_t = 2.4)]
    pub diameter: f64,
    /// Ship speed U0 [m/s].
    #[arg(long, default_value_t = 2.0)]
    pub speed: f64,
    /// Water density [kg/m³].
    #[arg(long, default_value_t = 1025.0)]
    pub rho: f64,
    /// Ship length Lpp [m] of the prime system.
    #[arg(long, default_value_t = 74.4)]
    pub lpp: f64,
    /// Share of the total thrust one thruster gives.
    #[arg(long, default_value_t = 0.5)]
    pub share: f64,
    /// Longitudinal position of the thruster from G, in diameters (aft negative).
    #[arg(long, default_value_t = -14.34, allow_negative_numbers = true)]
    pub lever: f64,
    /// Thrusters steered together (the coefficient file holds count × the terms).
    #[arg(long, default_value_t = 2)]
    pub count: usize,
    /// A hull coefficient file whose ship data and U0 the thruster file takes.
    #[arg(long)]
    pub ship: Option<PathBuf>,
    /// Folder for propulsion-points.csv and azimuth.coefficients.json.
    #[arg(long, value_parser = crate::cli::out_folder)]
    pub out: Option<PathBuf>,
    /// Replace --out even when it holds files pmm did not write (they are deleted).
    #[arg(long)]
    pub force: bool,
}

pub fn points(c: &PointsArgs) -> Result<(), CliError> {
    let curves = azimuth_curves(c)?;
    let (prop, td, w) = propulsion(c)?;
    let demand = prop.demand(td, w);
    println!(
        "demand k_t = {:.4} j², v_a = {:.3} m/s",
        demand.c, demand.va
    );
    let mut pts = Vec::new();
    let mut csv = String::from("delta_deg,k_x,J,n_hz,k_y,k_n\n");
    println!(
        "{:>8} {:>7} {:>7} {:>7} {:>8} {:>8}",
        "δ [°]", "k_x", "j", "n [Hz]", "k_y", "k_n"
    );
    for cv in &curves {
        let p = operating_point(cv, &demand).ok_or_else(|| {
            flag(format!(
                "δ = {:.1}°: k_x(j) never meets the demand {:.4} j² for 0 < j ≤ 1.5; the thruster cannot push this resistance",
                cv.delta.to_degrees(),
                demand.c
            ))
        })?;
        let v = [p.delta.to_degrees(), p.kx, p.j, p.n, p.ky, p.kn];
        println!(
            "{:>8.1} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.3}",
            v[0], v[1], v[2], v[3], v[4], v[5]
        );
        let cells: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        csv.push_str(&(cells.join(",") + "\n"));
        pts.push(p);
    }
    let a = azimuth_terms(&pts, c.diameter, c.speed, c.lpp)
        .ok_or_else(|| flag("Eq. 6.18 needs propulsion points at three or more azimuth angles"))?;
    println!("Eq. 6.18 per thruster (× 1e5): X0 {:.2}, Y0 {:.2}, Yd {:.2}, Yddd {:.2}, N0 {:.2}, Nd {:.2}, Nddd {:.2}; fit RMS Y' {:.2e}, N' {:.2e}",
        a.x0 * 1e5, a.y0 * 1e5, a.yd * 1e5, a.yddd * 1e5, a.n0 * 1e5, a.nd * 1e5, a.nddd * 1e5, a.y_rms, a.n_rms);
    if let Some(dir) = c.out.as_deref() {
        create_dir(dir)?;
        let p1 = write_file(dir, "propulsion-points.csv", &csv)?;
        let file = azimuth_file(c, &a)?;
        let p2 = dir.join("azimuth.coefficients.json");
        file.write(&p2).map_err(write_error(&p2))?;
        eprintln!(
            "wrote {} and {}",
            crate::cli::folder::shown(&p1).display(),
            crate::cli::folder::shown(&p2).display()
        );
        eprintln!("note: X0 is the thrust ({} × X0P); `pmm reduce --preset integrated` balances it against the hull's resistance", c.count);
    }
    Ok(())
}

/// The k_x(j) curve of each azimuth angle of `--data`, the forces turned into ship axes
/// and the moment about G (rows grouped by angle; the δ = 0 rows of both tables
/// coincide, a repeated advance ratio is kept once).
fn azimuth_curves(c: &PointsArgs) -> Result<Vec<AzimuthCurve>, CliError> {
    let cols = list("delta_deg,J,kFx,kFy,kQz");
    let t = read_table(&c.data, &cols)?;
    let mut groups: Vec<(f64, Vec<TablePoint>)> = Vec::new();
    for i in 0..t.len() {
        let r = t.row(i);
        let delta = r[0].to_radians();
        let (kx, ky) = ship_fixed(r[2], r[3], delta);
        let p = TablePoint {
            delta,
            j: r[1],
            kx,
            ky,
            kn: yaw_coefficient(kx, ky, r[4], c.lever, 0.0),
        };
        match groups.iter_mut().find(|(d, _)| (*d - r[0]).abs() < 1e-9) {
            Some((_, v)) => {
                if !v.iter().any(|q| (q.j - p.j).abs() < 1e-12) {
                    v.push(p);
                }
            }
            None => groups.push((r[0], vec![p])),
        }
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    groups
        .iter()
        .map(|(d, pts)| {
            AzimuthCurve::fit(pts).ok_or_else(|| {
                flag(format!(
                    "{}: δ = {d}° has {} advance ratios; a cubic k_x(j) needs at least 4",
                    c.data.display(),
                    pts.len()
                ))
            })
        })
        .collect()
}

/// The propulsion data of the flags, each checked, with the thrust deduction t and wake
/// fraction w: given, or calibrated on a known propulsion point.
fn propulsion(c: &PointsArgs) -> Result<(Propulsion, f64, f64), CliError> {
    for (name, v) in [
        ("--resistance", c.resistance),
        ("--speed", c.speed),
        ("--rho", c.rho),
        ("--diameter", c.diameter),
        ("--share", c.share),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(flag(format!(
                "{name} {}: give a positive number (SI units)",
                pmm::core::text::num(v)
            )));
        }
    }
    let prop = Propulsion {
        resistance: c.resistance,
        speed: c.speed,
        rho: c.rho,
        diameter: c.diameter,
        share: c.share,
    };
    let (td, w) = match (c.calibrate.as_deref(), c.thrust_deduction, c.wake) {
        (Some(s), None, None) => {
            let bad = || {
                flag(format!(
                    "--calibrate `{s}`: write K_X,J,N of a known propulsion point"
                ))
            };
            let v: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad())?;
            let [kx, j, n] = v[..] else {
                return Err(bad());
            };
            let (td, w) = prop.calibrate(kx, j, n);
            println!("calibrated on k_x = {kx}, j = {j}, n = {n} Hz: thrust deduction t = {td:.4}, wake fraction w = {w:.4}");
            (td, w)
        }
        (None, Some(td), Some(w)) => (td, w),
        _ => {
            return Err(flag(
                "give --calibrate K_X,J,N, or both --thrust-deduction and --wake",
            ))
        }
    };
    if !(0.0..1.0).contains(&td) || !(0.0..1.0).contains(&w) {
        return Err(flag(format!("t = {td:.4} and w = {w:.4} must lie in [0, 1): check the resistance and the calibration point")));
    }
    Ok((prop, td, w))
}

/// The coefficient file of `--count` thrusters ([`azimuth_set`]), on the hull of
/// `--ship` or the flags' ship and speed.
fn azimuth_file(
    c: &PointsArgs,
    a: &pmm::devices::thruster::AzimuthTerms,
) -> Result<CoefficientFile, CliError> {
    let like = match c.ship.as_deref() {
        Some(p) => CoefficientFile::read(p)?,
        None => CoefficientFile::new(
            String::new(),
            Ship {
                lpp: c.lpp,
                rho: c.rho,
                mass: None,
                izz: None,
                xg: None,
                beam: None,
                draft: None,
            },
            c.speed,
            Derivatives::default(),
        ),
    };
    Ok(azimuth_set(
        a,
        c.count,
        &like,
        &c.data.display().to_string(),
    ))
}
