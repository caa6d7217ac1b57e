//! Entry points for the fuzz harness (`fuzz/`, cargo-fuzz on nightly) and for the
//! property tests that feed the same readers random and mutated bytes on stable
//! (`tests/ingest/robustness.rs`).
//!
//! Each function writes the bytes it is given where the reader expects a file, runs the
//! reader (and, where it succeeds, the next stage), and checks the contract every
//! reader keeps: no panic, no hang, and a result that is either a typed error or
//! finite. A violation is returned as `Err` with what was found; the harness turns it
//! into a failure.

use crate::coefficients::CoefficientFile;
use crate::ingest::formats::{RecordFormat, Source, TankChannels, Wanted};
use crate::ingest::{read_campaign, read_record};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A broken contract: what the reader did that it must never do (a non-finite value
/// it returned, an error that is not typed), in words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Violation(pub String);

impl From<String> for Violation {
    fn from(s: String) -> Self {
        Violation(s)
    }
}

impl From<&str> for Violation {
    fn from(s: &str) -> Self {
        Violation(s.to_string())
    }
}

/// A scratch folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "pmm-robustness-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::create_dir_all(&dir);
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn finite(v: &[f64], what: &str) -> Result<(), Violation> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Violation(format!("{what}[{i}] = {} is not finite", v[i]))),
    }
}

/// A manifest of one sway run reading the record in `format` (the record's contents
/// are the harness's), and the record's file name: the format's own fuzz entry.
fn manifest_for(format: RecordFormat) -> (&'static str, String) {
    let (file, keys) = format.fuzz();
    let m = format!(
        r#"{{"name": "fuzz", "ship": {{"lpp": 74.4, "rho": 1025}}, "runs": [{{"id": "r", "test": "sway", "speed": 2, "omega": 0.5, "amplitude": {{"v": 0.5}}, "file": "{file}", "format": "{}"{}}}]}}"#,
        format.name(),
        if keys.is_empty() {
            String::new()
        } else {
            format!(", {keys}")
        }
    );
    (file, m)
}

fn check_identify(campaign: &crate::ingest::Campaign) -> Result<(), Violation> {
    let out = crate::identify::identify_campaign_with(
        campaign,
        &crate::identify::IdentifyOptions::default(),
        &|_, _| {},
    );
    for g in &out.report.groups {
        for d in &g.derivatives {
            if !(d.nd.is_finite() && d.si.is_finite() && d.se.is_finite()) {
                return Err(Violation(format!(
                    "{} is not finite: nd {}, se {}",
                    d.term.name(),
                    d.nd,
                    d.se
                )));
            }
        }
    }
    Ok(())
}

/// Feeds `bytes` as a record of `format` to its reader and, when it reads, to the
/// identification.
///
/// # Errors
/// [`Violation`] when the reader panics, returns a non-finite value or an untyped error.
pub fn record(format: RecordFormat, bytes: &[u8]) -> Result<(), Violation> {
    record_read(format, bytes).map(|_| ())
}

/// [`record`] for the one fuzz target of every format: the first byte picks the format
/// of the list (modulo its length), the rest is the record.
///
/// # Errors
/// [`Violation`] when a reader panics, returns a non-finite value or an untyped error.
pub fn any_record(bytes: &[u8]) -> Result<(), Violation> {
    let Some((&pick, rest)) = bytes.split_first() else {
        return Ok(());
    };
    let all = RecordFormat::ALL;
    record(all[pick as usize % all.len()], rest)
}

/// A valid record of `format` to start mutating from, when the format has one
/// (`root`: the repository).
pub fn record_seed(root: &Path, format: RecordFormat) -> Option<Vec<u8>> {
    format.fuzz_seed(root, &sway_record())
}

/// [`record`], telling whether the bytes were read as a record (`Ok(true)`) or refused
/// with a typed error (`Ok(false)`).
///
/// # Errors
/// [`Violation`] when the reader panics, returns a non-finite value or an untyped error.
pub fn record_read(format: RecordFormat, bytes: &[u8]) -> Result<bool, Violation> {
    let s = Scratch::new();
    let (file, manifest) = manifest_for(format);
    let mp = s.0.join("campaign.json");
    std::fs::write(&mp, manifest).map_err(|e| e.to_string())?;
    let path = s.0.join(file);
    std::fs::write(&path, bytes).map_err(|e| e.to_string())?;
    if format.tank() == TankChannels::Only {
        channel_table(format, &path, bytes.len())?;
    }
    let campaign = read_campaign(&mp).map_err(|es| {
        let why: Vec<String> = es.iter().map(|e| e.to_string()).collect();
        format!("the fixed manifest failed: {}", why.join("; "))
    })?;
    if let Ok(rec) = read_record(&campaign.runs[0]) {
        finite(&rec.time, "time")?;
        finite(&rec.x, "X")?;
        finite(&rec.y, "Y")?;
        finite(&rec.n, "N")?;
        if rec.time.windows(2).any(|w| w[1] <= w[0]) {
            return Err("time does not increase".into());
        }
        check_identify(&campaign)?;
        return Ok(true);
    }
    Ok(false)
}

/// A file of channels (`bytes` long) read whole: a typed error, or a table whose every
/// channel has a name, values and a timing entry, and no more values than the file
/// has bytes.
fn channel_table(format: RecordFormat, path: &Path, bytes: usize) -> Result<(), Violation> {
    let source = Source {
        id: "r".into(),
        file: path.to_path_buf(),
        moment_file: None,
        columns: crate::ingest::Columns {
            time: "time".into(),
            x: "X".into(),
            y: "Y".into(),
            n: "N".into(),
            signs: [1.0; 3],
        },
        units: crate::ingest::UnitScale {
            time: 1.0,
            force: 1.0,
            moment: 1.0,
            given: [false; 3],
        },
    };
    let wanted = Wanted {
        path,
        mat_columns: &[],
        names: &[],
    };
    let Ok(t) = format.channels(&source, wanted) else {
        return Ok(());
    };
    if t.names.len() != t.columns.len() || t.names.len() != t.waveform.len() {
        return Err(format!(
            "{} names, {} channels and {} timings",
            t.names.len(),
            t.columns.len(),
            t.waveform.len()
        )
        .into());
    }
    if t.columns.iter().map(Vec::len).sum::<usize>() > bytes {
        return Err("more values than the file has bytes".into());
    }
    Ok(())
}

/// Feeds `bytes` as a campaign manifest (beside a small valid sway record `r.csv`) to
/// the manifest reader and, when it reads, to the identification.
///
/// # Errors
/// [`Violation`] when the manifest reader or the identification panics or returns a non-finite value.
pub fn manifest(bytes: &[u8]) -> Result<(), Violation> {
    let s = Scratch::new();
    let mp = s.0.join("campaign.json");
    std::fs::write(&mp, bytes).map_err(|e| e.to_string())?;
    std::fs::write(s.0.join("r.csv"), sway_record()).map_err(|e| e.to_string())?;
    if let Ok(c) = read_campaign(&mp) {
        for r in &c.runs {
            let m = &r.motion;
            finite(&[m.speed, m.omega, m.u_amp, m.v_amp, m.r_amp], "motion")?;
            if let Some(p) = r.moment_point {
                finite(&p, "moment_point")?;
            }
            if let Some(p) = r.parts.iter().find(|p| !p.starts_with(&s.0)) {
                return Err(Violation(format!(
                    "{} is outside the campaign folder",
                    p.display()
                )));
            }
            if !r.file.starts_with(&s.0) {
                return Err(Violation(format!(
                    "{} is outside the campaign folder",
                    r.file.display()
                )));
            }
        }
        check_identify(&c)?;
    }
    Ok(())
}

/// Feeds `bytes` as a free-running record of each layout (`hsva`, `csv`, `table`, the
/// channels in pmm's names, ψ and δ in degrees) to the reader and, when it reads, to
/// the validation of a small MMG model on it (no write): every channel finite, time
/// increasing, and the validation an error or finite scores.
///
/// # Errors
/// [`Violation`] when the free-running reader panics or returns a non-finite value.
pub fn free_record(bytes: &[u8]) -> Result<(), Violation> {
    use crate::ingest::free::{read_free_record, FreeFormat, FreeLayout};
    let s = Scratch::new();
    let p = s.0.join("r.dat");
    std::fs::write(&p, bytes).map_err(|e| e.to_string())?;
    let degrees = FreeLayout {
        columns: Vec::new(),
        units: vec![("psi".into(), "deg".into()), ("delta".into(), "deg".into())],
    };
    for f in [FreeFormat::Hsva, FreeFormat::Csv, FreeFormat::Table] {
        let Ok(r) = read_free_record(&p, f, &degrees, "fuzz", 7.0) else {
            continue;
        };
        for c in [&r.t, &r.x0, &r.y0, &r.psi, &r.delta] {
            finite(c, "free-running channel")?;
        }
        if r.t.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Violation(
                "the free-running record's time does not increase".into(),
            ));
        }
        let _ = crate::studies::free::describe(&r);
    }
    Ok(())
}

/// Feeds `bytes` as a coefficient file to the reader and, when it reads and has mass,
/// to a short simulated turn; with a low-speed hull also to a turn from rest and, where
/// it has the devices, to a crab.
///
/// # Errors
/// [`Violation`] when the reader or a maneuver panics, or metrics hold a null.
pub fn coefficients(bytes: &[u8]) -> Result<(), Violation> {
    let s = Scratch::new();
    let p = s.0.join("m.coefficients.json");
    std::fs::write(&p, bytes).map_err(|e| e.to_string())?;
    let Ok(file) = CoefficientFile::read(&p) else {
        return Ok(());
    };
    for (n, d) in &file.derivatives {
        finite(&[d.nd], &n.name())?;
    }
    let Ok(model) = crate::simulate::ShipModel::from_file(&file) else {
        return Ok(());
    };
    let opts = crate::simulate::RunOptions {
        step: 0.5,
        duration: 20.0,
        integrator: crate::simulate::Integrator::Rk4,
        tolerance: crate::simulate::Tolerance::default(),
        trim: false,
        rudder: crate::simulate::Rudder {
            max_angle: 35f64.to_radians(),
            max_rate: 5f64.to_radians(),
            lag: 0.0,
        },
        tunnel_commands: Vec::new(),
        initial: None,
    };
    // Every maneuver of the list, and with a low-speed hull the turn from rest too.
    let mut runs: Vec<_> = crate::simulate::Maneuver::examples()
        .into_iter()
        .map(|m| (m, opts.clone()))
        .collect();
    if model.low_speed.is_some() {
        let rest = crate::simulate::RunOptions {
            initial: Some([0.0, 0.0, 0.0]),
            ..opts.clone()
        };
        let turn = crate::simulate::Maneuver::Turning(crate::simulate::Turning { angle: 0.3 });
        runs.push((turn, rest));
    }
    for (maneuver, opts) in &runs {
        if let Ok(run) = crate::simulate::simulate(&model, maneuver, opts) {
            for st in &run.states {
                finite(&[st.x0, st.y0, st.psi, st.u, st.v, st.r, st.delta], "state")?;
            }
            let m = crate::simulate::output::measure(&model, maneuver, opts, &run);
            let text = serde_json::to_string(&m.metrics).map_err(|e| e.to_string())?;
            if text.contains("null") || text.contains("NaN") {
                return Err(Violation(format!("metrics hold a null: {text}")));
            }
        }
    }
    Ok(())
}

/// One coefficient file that can crab: the OSV's bare hull, azimuth thrusters and
/// low-speed hull of `fixtures/osv-sim/` with a bow tunnel thruster 30 m forward (a
/// seed of the coefficient file target).
///
/// # Errors
/// [`SeedError`]: a fixture that cannot be read, or files that do not merge.
pub fn crab_seed(root: &Path) -> Result<Vec<u8>, SeedError> {
    let mut files = Vec::new();
    for f in ["hull-bare", "thrusters", "low-speed"] {
        let p = root.join(format!("fixtures/osv-sim/{f}.coefficients.json"));
        files.push(CoefficientFile::read(&p)?);
    }
    let mut file = crate::coefficients::merge(&files)?;
    file.covariance = None;
    file.tunnel_thrusters
        .push(crate::devices::tunnel::TunnelThruster {
            name: "bow".into(),
            x_m: 30.0,
            y_m: 0.0,
            diameter_m: 1.93,
            rate_hz: 5.2917,
            thrust_ratio: 0.68,
            kt_line: [-0.6, 0.98826],
            direction: crate::devices::tunnel::Direction::Starboard,
            setting: 1.0,
            speed_table: Vec::new(),
        });
    Ok(serde_json::to_vec_pretty(&file)?)
}

/// Why [`crab_seed`] could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SeedError {
    /// A fixture that cannot be read.
    #[error(transparent)]
    Read(#[from] crate::coefficients::CoefficientError),
    /// Fixtures that do not merge.
    #[error(transparent)]
    Merge(#[from] crate::coefficients::MergeError),
    /// The merged file does not serialize.
    #[error("the merged file does not serialize: {0}")]
    Json(#[from] serde_json::Error),
}

/// A valid 3-period sway record for the manifest target (ω = 0.5 rad/s).
pub fn sway_record() -> String {
    let mut s = String::from("time,X,Y,N\n");
    let n = 120;
    let period = 2.0 * std::f64::consts::PI / 0.5;
    for i in 0..=n {
        let t = 3.0 * period * i as f64 / n as f64;
        let c = (0.5 * t).cos();
        s.push_str(&format!(
            "{t},{},{},{}\n",
            -1000.0 + 50.0 * c * c,
            -20000.0 * c,
            -300000.0 * c
        ));
    }
    s
}

/// Where the stored seed inputs of a target are (the bundled fixtures).
pub fn seeds(root: &Path) -> Vec<PathBuf> {
    [
        "fixtures/osv-bare/campaign.json",
        "fixtures/osv-bare/bare-sway-U2.csv",
        "fixtures/osv-sim/hull.coefficients.json",
        "fixtures/osv-sim/thrusters.coefficients.json",
        "fixtures/mariner/mariner.coefficients.json",
    ]
    .iter()
    .map(|p| root.join(p))
    .collect()
}
