//! Rudder command schedules (the `schedule` maneuver's `commands` file): a CSV with the
//! columns `t` \[s\] and `delta_deg` \[deg, positive to port\], read through
//! [`crate::ingest::read_table`]; any other column is an error, and time must not go
//! back.

use super::error::SimError;
use std::path::Path;

/// The columns of a schedule.
pub const COLUMNS: [&str; 2] = ["t", "delta_deg"];

/// Reads a schedule: (t \[s\], δ \[rad\]) pairs in time order.
///
/// # Errors
/// [`SimError::Options`] for a schedule that cannot be read: an unknown column, a cell
/// that is not a number, a setting out of range, with the line and fix.
pub fn read_schedule(path: &Path) -> Result<Vec<(f64, f64)>, SimError> {
    Ok(read_schedule_with(path, &[])?.0)
}

/// Device commands of a schedule: per device, (from t \[s\], setting).
pub type DeviceCommands = Vec<(String, Vec<(f64, f64)>)>;

/// Reads a schedule whose further columns, named after the model's tunnel thrusters
/// (`devices`), give each one's setting from that time on (fraction of the rate within
/// ±1, negative to reverse, 0 off).
///
/// # Errors
/// As [`read_schedule`], and for a device column that names no device.
pub fn read_schedule_with(
    path: &Path,
    devices: &[String],
) -> Result<(Vec<(f64, f64)>, DeviceCommands), SimError> {
    let headers = crate::ingest::read_headers(path)?;
    let mut known: Vec<&str> = COLUMNS.to_vec();
    known.extend(devices.iter().map(String::as_str));
    for h in &headers {
        if !known.contains(&h.as_str()) {
            return Err(SimError::options(
                format!("{}:1: column {}", path.display(), crate::core::text::unknown_key(h, &known)),
                format!(
                    "a schedule has the columns t [s], delta_deg [deg, positive to port] and one per tunnel thruster of the model ({})",
                    if devices.is_empty() { "it has none".to_string() } else { devices.join(", ") }
                ),
            ));
        }
    }
    let used: Vec<String> = devices
        .iter()
        .filter(|d| headers.contains(d))
        .cloned()
        .collect();
    let mut names: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    names.extend(used.iter().cloned());
    let table = crate::ingest::read_table(path, &names).map_err(|e| {
        SimError::options(
            crate::core::strict::people(&e.to_string()),
            "a schedule has the columns t,delta_deg (s, deg) and a number in every cell",
        )
    })?;
    let mut commands: DeviceCommands = Vec::new();
    for (k, name) in used.iter().enumerate() {
        let col = &table.columns[2 + k];
        if let Some(i) = col.iter().position(|s| s.abs() > 1.0) {
            return Err(SimError::options(
                format!(
                    "{}:{}: `{name}` = {} is beyond ±1",
                    path.display(),
                    i + 2,
                    crate::core::text::num(col[i])
                ),
                "give the setting as a fraction of the rate (1 full, −1 reversed, 0 off)",
            ));
        }
        let steps = table.columns[0]
            .iter()
            .copied()
            .zip(col.iter().copied())
            .collect();
        commands.push((name.clone(), steps));
    }
    let (t, d) = (&table.columns[0], &table.columns[1]);
    let mut out = Vec::with_capacity(t.len());
    for i in 0..t.len() {
        if i > 0 && t[i] < t[i - 1] {
            return Err(SimError::options(
                format!(
                    "{}:{}: time {} s goes back (after {} s)",
                    path.display(),
                    i + 2,
                    crate::core::text::num(t[i]),
                    crate::core::text::num(t[i - 1])
                ),
                "sort the commands by time",
            ));
        }
        if d[i].abs() > 90.0 {
            return Err(SimError::options(
                format!(
                    "{}:{}: δ = {}° is beyond ±90°",
                    path.display(),
                    i + 2,
                    crate::core::text::num(d[i])
                ),
                "give the rudder angle in degrees",
            ));
        }
        out.push((t[i], d[i].to_radians()));
    }
    Ok((out, commands))
}
