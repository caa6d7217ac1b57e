//! Rudder command schedules (`--maneuver schedule --commands FILE.csv`): a CSV with the
//! columns `t` \[s\] and `delta_deg` \[deg, positive to port\], read through
//! [`crate::ingest::read_table`]; any other column is an error, and time must not go
//! back.

use std::path::Path;

use super::SimError;

/// The columns of a schedule.
pub const COLUMNS: [&str; 2] = ["t", "delta_deg"];

/// Reads a schedule: (t \[s\], δ \[rad\]) pairs in time order.
pub fn read_schedule(path: &Path) -> Result<Vec<(f64, f64)>, SimError> {
    let names: Vec<String> = COLUMNS.iter().map(|s| s.to_string()).collect();
    let err = |m: String| SimError::Options(m);
    let headers = crate::ingest::read_headers(path).map_err(|e| err(e.to_string()))?;
    for h in &headers {
        if !COLUMNS.contains(&h.as_str()) {
            return Err(err(format!(
                "{}:1: column {}; a schedule has the columns t [s] and delta_deg [deg, positive to port]",
                path.display(),
                crate::text::unknown_key(h, &COLUMNS)
            )));
        }
    }
    let table = crate::ingest::read_table(path, &names).map_err(|e| {
        err(format!(
            "{}; a schedule has the columns t,delta_deg",
            crate::strict::people(&e.to_string())
        ))
    })?;
    let (t, d) = (&table.columns[0], &table.columns[1]);
    let mut out = Vec::with_capacity(t.len());
    for i in 0..t.len() {
        if i > 0 && t[i] < t[i - 1] {
            return Err(err(format!(
                "{}:{}: time {} s goes back (after {} s); fix: sort the commands by time",
                path.display(),
                i + 2,
                crate::text::num(t[i]),
                crate::text::num(t[i - 1])
            )));
        }
        if d[i].abs() > 90.0 {
            return Err(err(format!(
                "{}:{}: δ = {}° is beyond ±90°; fix: give the rudder angle in degrees",
                path.display(),
                i + 2,
                crate::text::num(d[i])
            )));
        }
        out.push((t[i], d[i].to_radians()));
    }
    Ok(out)
}
