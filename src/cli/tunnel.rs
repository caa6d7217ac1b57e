//! `pmm thruster tunnel`: the bow tunnel thruster's operating point (Eq. 4.31–4.34),
//! and a device file calibrated to a measured increment.

use crate::cli::args::{pair, word};
use crate::cli::{create_dir, flag, write_error, CliError};
use pmm::coefficients::{CoefficientFile, Derivatives};
use pmm::core::terms::Force;
use pmm::devices::tunnel::{Direction, SpeedPoint, TunnelThruster};
use pmm::simulate::setup::Side;
use std::path::PathBuf;

/// The flags of `pmm thruster tunnel`.
#[derive(clap::Args)]
pub struct Args {
    /// Propeller diameter D [m].
    #[arg(long, allow_negative_numbers = true)]
    pub diameter: f64,
    /// Rate n [rev/s].
    #[arg(long, allow_negative_numbers = true)]
    pub rate: f64,
    /// Thrust ratio λ = Y_p / Y_r (Eq. 4.31).
    #[arg(long, allow_negative_numbers = true)]
    pub lambda: f64,
    /// The k_t line of Eq. 4.34, M,N0 (k_t = M j + N0).
    #[arg(long, value_parser = pair, allow_hyphen_values = true)]
    pub kt_line: (f64, f64),
    /// Water density [kg/m³].
    #[arg(long, default_value_t = 1025.0)]
    pub rho: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write a coefficient file holding the device (with --ship).
    #[arg(long, requires = "ship")]
    pub out: Option<PathBuf>,
    /// The hull coefficient file whose ship data and U0 the device file takes.
    #[arg(long)]
    pub ship: Option<PathBuf>,
    /// Device name (commands: --tunnel NAME=SETTING).
    #[arg(long, default_value = "bow")]
    pub name: String,
    /// x of the thruster from the origin [m].
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub x: f64,
    /// Direction of a positive setting's force.
    #[arg(long, value_parser = word::<Side>(), default_value = "starboard")]
    pub side: Side,
    /// Calibrate the speed table to measured increments (`pmm compare`'s
    /// increment.coefficients.json: ΔY0, ΔN0 at its U0; repeatable, one per speed): a
    /// row (U0, ΔY0/Y_r(0), ΔN0/ΔY0) each. Between the speeds the table interpolates;
    /// outside them it holds its ends and the validity check says so. The other terms
    /// of the increment at the hull's U0 (ΔX0, ΔYv, ...) are written as terms of the
    /// file: hull + file = hull + increment, with Y0 and N0 from the device.
    #[arg(long, requires = "out")]
    pub increment: Vec<PathBuf>,
    /// Add the bollard row (0 m/s, factor 1, lever --x) to the table: the momentum
    /// model's own value at rest.
    #[arg(long)]
    pub bollard_row: bool,
}

/// Runs `pmm thruster tunnel`.
pub fn tunnel(a: &Args) -> Result<(), CliError> {
    let mut device = TunnelThruster {
        name: a.name.clone(),
        x_m: a.x,
        y_m: 0.0,
        diameter_m: a.diameter,
        rate_hz: a.rate,
        thrust_ratio: a.lambda,
        kt_line: [a.kt_line.0, a.kt_line.1],
        direction: match a.side {
            Side::Port => Direction::Port,
            Side::Starboard => Direction::Starboard,
        },
        setting: 1.0,
        speed_table: Vec::new(),
    };
    if !(a.rho.is_finite() && a.rho > 0.0) {
        return Err(flag(format!(
            "--rho {}: give a positive density [kg/m³]",
            pmm::core::text::num(a.rho)
        )));
    }
    let (p, yp, yr) = device.bollard(a.rho).map_err(|e| flag(e.to_string()))?;
    if a.json {
        let v = serde_json::json!({
            "j": p.j, "kt": p.kt, "propeller_force_n": yp, "total_force_n": yr,
            "lambda": a.lambda, "rho": a.rho, "diameter_m": a.diameter, "rate_hz": a.rate,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "operating point j = {}, k_t = {}; propeller force Y_p = {} N, total transverse force Y_r = Y_p/λ = {} N (bollard)",
            pmm::core::text::num_sig(p.j, 6),
            pmm::core::text::num_sig(p.kt, 6),
            pmm::core::text::num_sig(yp, 6),
            pmm::core::text::num_sig(yr, 6)
        );
    }
    let Some(out) = &a.out else {
        return Ok(());
    };
    let hull = CoefficientFile::read(a.ship.as_ref().expect("clap requires --ship"))?;
    if a.bollard_row {
        device.speed_table.push(SpeedPoint {
            speed_mps: 0.0,
            force_factor: 1.0,
            lever_m: Some(a.x),
        });
    }
    // The increment measured at the hull's U0 also changes the hull's other terms
    // (ΔYv, ΔNr, ...): they stay in the device's file as terms, so that hull + file is
    // hull + increment with Y0 and N0 given by the device.
    let mut coupled = Derivatives::default();
    for inc in &a.increment {
        let inc_file = CoefficientFile::read(inc)?;
        if (inc_file.reference_speed - hull.reference_speed).abs() <= 1e-9 * hull.reference_speed {
            coupled = inc_file
                .derivatives
                .iter()
                .filter(|(t, _)| !(t.is_constant() && t.force() != Force::X))
                .map(|(n, d)| (n.clone(), d.clone()))
                .collect();
        }
        let (row, dy) = pmm::coefficients::tunnel_row(&inc_file, &hull, yr)?;
        let starboard = device.direction == Direction::Starboard;
        if (dy > 0.0) != starboard {
            return Err(flag(pmm::core::problem::Problem::new(
                format!(
                    "{}: the increment's ΔY0 pushes to {}, the device (--side) to {}",
                    inc.display(),
                    if dy > 0.0 { "starboard" } else { "port" },
                    if starboard { "starboard" } else { "port" }
                ),
                "give the side the thruster pushes to",
            )));
        }
        device.speed_table.push(row);
    }
    device
        .speed_table
        .sort_by(|p, q| p.speed_mps.total_cmp(&q.speed_mps));
    device.check().map_err(|e| flag(e.to_string()))?;
    let file = CoefficientFile {
        speed_scaling: hull.speed_scaling,
        rigid_body: hull.rigid_body,
        tunnel_thrusters: vec![device],
        ..CoefficientFile::new(
            format!("tunnel thruster `{}` (Sec. 4.3.2)", a.name),
            hull.ship.clone(),
            hull.reference_speed,
            coupled,
        )
    };
    if let Some(d) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        create_dir(d)?;
    }
    file.write(out).map_err(write_error(out))?;
    eprintln!("wrote {}", crate::cli::folder::shown(out).display());
    Ok(())
}
