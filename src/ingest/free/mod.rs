//! Free-running model tests as data (spec §2 `free_running`): the records, read strictly
//! into plain channels, and the manifest that lists them with the `prior` they update.
//!
//! A record gives time, the rudder angle δ and the ship's earth-fixed track (x0, y0 of
//! the ship origin, heading ψ), with u, v, r and the propeller rate n where measured.
//! Everything is SI and radians once read, in pmm's conventions (x0 north, y0 east,
//! ψ clockwise from x0, positive δ turning the ship to port); `columns` maps each
//! channel to the file's column (a leading `-` flips its sign) and `units` names a
//! channel's unit where it is not SI.
//!
//! Layouts:
//! - `hsva`: the SIMMAN HSVA free-running layout (`hsva-free-zigzag-20-05.dat`): four
//!   header lines (ISO-8859-1), then 12 whitespace-separated columns: time \[s\], x0,
//!   y0 \[m\], ψ \[deg\], u, v \[m/s\], p \[deg/s\], r \[deg/s\], δ \[deg\], n \[rps\],
//!   thrust \[N\], torque \[N m\]. Only t, x0, y0, ψ, u, δ and n are taken: the file's v
//!   and r columns disagree with the rates of its own track (v′ of the other sign and
//!   r a third of dψ/dt), so the track is trusted and they are left out.
//! - `csv`: a CSV file with a header; `columns` names the file's columns (default: the
//!   channel names `t, x0, y0, psi, u, v, r, delta, n`).
//! - `table`: whitespace-separated numbers, lines starting with `#` skipped; a first
//!   line that is not all numbers is the header. `columns` gives names of that header
//!   or 1-based column numbers (`"4"`).

mod campaign;
mod layouts;
mod parse;
mod record;

pub use campaign::read_free_campaign;
pub use layouts::read_free_record;
pub use record::{
    id_ok, lists_free_running, FreeCampaign, FreeFormat, FreeLayout, FreeRecord, FreeUse, CHANNELS,
    MAX_GAP_STEPS,
};
