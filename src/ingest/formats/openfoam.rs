//! OpenFOAM `forces` function-object output, the two layouts CFD users have:
//!
//! - OpenFOAM.com (v1906 and later): `force.dat` and `moment.dat` side by side, each with
//!   `#` header lines (one of them `# CofR : (x y z)`), then tab-separated rows
//!   `time total_x total_y total_z pressure_x ... viscous_z`; pmm takes the totals.
//! - OpenFOAM.org (and older .com): one `forces.dat` whose rows read
//!   `time ((px py pz) (vx vy vz) [(ox oy oz)]) ((mpx mpy mpz) (mvx mvy mvz) [(...)])`;
//!   pmm sums the pressure, viscous (and porous) parts of force and moment.
//!
//! Moments are about the centre of rotation `CofR` of the header, returned as read with
//! that point; ingest moves them to the ship origin (`N_origin = N_CofR + x_c·Y − y_c·X`
//! in ship axes) and warns when a header has no CofR.

use crate::ingest::error::IngestError;
use crate::ingest::formats::reader::{Columns4, RecordReader, Source, View, ViewError};
use std::path::{Path, PathBuf};

/// OpenFOAM `forces` records.
pub struct OpenFoam;

impl RecordReader for OpenFoam {
    const WORDS: &'static [&'static str] = &["openfoam"];
    const LABEL: &'static str = "OpenFOAM";
    const FILE_NAMES: &'static [&'static str] = &["force.dat", "forces.dat"];
    const RESTARTS: bool = true;
    const STATES_MOMENT_POINT: bool = true;
    const FUZZ: (&'static str, &'static str) = ("forces.dat", "");

    fn fuzz_seed(_root: &Path, sway: &str) -> Option<Vec<u8>> {
        let mut s = String::from("# Forces\n# CofR : (0 0 0)\n# Time forces(pressure viscous) moment(pressure viscous)\n");
        for r in sway.lines().skip(1) {
            let v: Vec<&str> = r.split(',').collect();
            s.push_str(&format!(
                "{}\t(({} {} 0) (0 0 0))\t((0 0 {}) (0 0 0))\n",
                v[0], v[1], v[2], v[3]
            ));
        }
        Some(s.into_bytes())
    }

    /// `#` header lines.
    fn by_first_line(first: &str) -> bool {
        first.trim_start().starts_with('#')
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        let raw =
            read(&run.file, run.moment_file.as_deref()).map_err(|e| IngestError::RecordParse {
                path: e.path.clone(),
                run: run.id.clone(),
                format: "OpenFOAM forces",
                message: if e.line > 0 {
                    e.message.map(|m| format!("line {}: {m}", e.line))
                } else {
                    e.message
                },
            })?;
        let t = raw.time.iter().map(|v| v * run.units.time).collect();
        let f = |c: &[f64], k: f64| c.iter().map(|v| v * k).collect::<Vec<f64>>();
        Ok(Columns4 {
            time: t,
            x: f(&raw.x, run.units.force),
            y: f(&raw.y, run.units.force),
            n: f(&raw.n, run.units.moment),
            lines: raw.lines,
            cofr: raw.cofr,
            warnings: Vec::new(),
        })
    }

    /// The parts joined: time, forces and moment with their units and files, the
    /// header's CofR, the `moment.dat` read, and notes for the manifest.
    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        let mut cofr = None;
        let mut moment_file = None;
        let mut joined: Vec<Vec<f64>> = vec![Vec::new(); 4];
        for f in files {
            let raw = read(f, None).map_err(|e| {
                err(
                    format!("{}: line {}: {}", e.path.display(), e.line, e.message),
                    "check the OpenFOAM forces output",
                )
            })?;
            cofr = raw.cofr;
            let m = f.with_file_name("moment.dat");
            if m.is_file() {
                moment_file = Some(m);
            }
            for (k, v) in [raw.time, raw.x, raw.y, raw.n].into_iter().enumerate() {
                joined[k].extend(v);
            }
        }
        let mut notes = vec![match cofr {
            Some(c) => format!(
                "the moment is about the header's CofR ({}) m; pmm moves it to the ship origin (give moment_point only to confirm it)",
                c.map(crate::core::text::num).join(", ")
            ),
            None => "no CofR line: give \"moment_point\": [x, y, z] (m, ship axes) of the point the moment is about, else pmm takes the ship origin and warns".into(),
        }];
        if files.len() > 1 {
            notes.push(format!(
                "{} parts (restarts) are joined in time, later samples replacing earlier ones; give the folder as `file`",
                files.len()
            ));
        }
        let (forces, moments) = if moment_file.is_some() {
            ("force.dat", "moment.dat")
        } else {
            ("forces.dat", "forces.dat")
        };
        Ok(View {
            names: vec![
                "Time [s]".into(),
                format!("total_x of {forces} [N]"),
                format!("total_y of {forces} [N]"),
                format!("total_z of {moments}, about the CofR [N m]"),
            ],
            values: joined.into_iter().map(Some).collect(),
            cofr,
            moment_file,
            notes,
        })
    }
}

/// Forces and moment read from OpenFOAM files, before frame conversion (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct RawForces {
    /// Time \[s\].
    pub time: Vec<f64>,
    /// Fx \[N\].
    pub x: Vec<f64>,
    /// Fy \[N\].
    pub y: Vec<f64>,
    /// Mz about the CofR (or as written, without one) \[N·m\].
    pub n: Vec<f64>,
    /// The CofR of the header (x, y, z) \[m, record axes\], when it has one.
    pub cofr: Option<[f64; 3]>,
    /// 1-based line of each row in the (force) file.
    pub lines: Vec<usize>,
}

/// A problem in an OpenFOAM file: file, 1-based line, what and how to fix it.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenFoamError {
    /// File.
    pub path: PathBuf,
    /// Line (0 when the whole file is concerned).
    pub line: usize,
    /// What is wrong, with the fix.
    pub message: crate::core::problem::Problem,
}

fn err(
    path: &Path,
    line: usize,
    message: impl Into<crate::core::problem::Problem>,
) -> OpenFoamError {
    OpenFoamError {
        path: path.into(),
        line,
        message: message.into(),
    }
}

fn parse_cofr(line: &str) -> Option<[f64; 3]> {
    let (_, rest) = line.split_once("CofR")?;
    let inner = rest.split_once('(')?.1.split_once(')')?.0;
    let v: Vec<f64> = inner
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

fn read_text(path: &Path) -> Result<String, OpenFoamError> {
    crate::core::strict::read_text(path).map_err(|e| {
        err(
            path,
            0,
            crate::core::problem::Problem::new(
                format!("cannot read: {}", crate::core::strict::io_text(&e)),
                "check `file` in the manifest",
            ),
        )
    })
}

/// Numbers of a data row; `Err` names the first token that is not a finite number.
fn numbers(s: &str) -> Result<Vec<f64>, String> {
    s.replace(['(', ')'], " ")
        .split_whitespace()
        .map(|t| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(t.to_string()),
        })
        .collect()
}

/// The data rows of an OpenFOAM `.dat` file: (1-based line, numbers) with the brackets
/// of the .org groups dropped, and the CofR of the header.
type DataRows = (Vec<(usize, Vec<f64>)>, Option<[f64; 3]>);

fn data_rows(path: &Path, text: &str) -> Result<DataRows, OpenFoamError> {
    let mut cofr = None;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        if l.starts_with('#') {
            if cofr.is_none() {
                cofr = parse_cofr(l);
            }
            continue;
        }
        let nums = numbers(l).map_err(|tok| {
            err(
                path,
                i + 1,
                crate::core::problem::Problem::new(
                    format!("`{tok}` is not a finite number"),
                    "repair or remove that row",
                ),
            )
        })?;
        rows.push((i + 1, nums));
    }
    Ok((rows, cofr))
}

/// Reads `(time, vector triple)` rows of a .com `force.dat` or `moment.dat`: totals are
/// columns 1–3.
type Rows = (Vec<f64>, Vec<[f64; 3]>, Option<[f64; 3]>, Vec<usize>);

fn read_com_file(path: &Path) -> Result<Rows, OpenFoamError> {
    let (rows, cofr) = data_rows(path, &read_text(path)?)?;
    let (mut t, mut v, mut lines) = (Vec::new(), Vec::new(), Vec::new());
    for (line, nums) in rows {
        if nums.len() < 4 {
            return Err(err(
                path,
                line,
                format!(
                    "{} values, expected time and at least the three totals",
                    nums.len()
                ),
            ));
        }
        t.push(nums[0]);
        v.push([nums[1], nums[2], nums[3]]);
        lines.push(line);
    }
    Ok((t, v, cofr, lines))
}

/// Reads an OpenFOAM forces record. `file` is `force.dat` (.com; `moment.dat` is read
/// from `moment_file` or beside it) or `forces.dat` (.org, with `((` groups).
///
/// # Errors
/// [`OpenFoamError`] for a file that cannot be read, a row that is not numbers, or moment times that do not match the forces', with the line and fix.
pub fn read(file: &Path, moment_file: Option<&Path>) -> Result<RawForces, OpenFoamError> {
    let text = read_text(file)?;
    let org = text
        .lines()
        .any(|l| !l.trim_start().starts_with('#') && l.contains("(("));
    let (time, force, moment, cofr, lines) = if org {
        let (rows, cofr) = data_rows(file, &text)?;
        let (mut t, mut f, mut m, mut lines) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (line, nums) in rows {
            let triples = nums.len().saturating_sub(1) / 3;
            if nums.len() < 13 || (nums.len() - 1) % 3 != 0 || triples % 2 != 0 {
                return Err(err(file, line, format!("{} values: expected time then force and moment groups of (pressure viscous [porous]) triples", nums.len())));
            }
            let half = triples / 2;
            let sum = |from: usize| {
                let mut s = [0.0; 3];
                for k in from..from + half {
                    for c in 0..3 {
                        s[c] += nums[1 + 3 * k + c];
                    }
                }
                s
            };
            t.push(nums[0]);
            f.push(sum(0));
            m.push(sum(half));
            lines.push(line);
        }
        (t, f, m, cofr, lines)
    } else {
        let (t, f, cofr_f, lines) = read_com_file(file)?;
        let mpath = match moment_file {
            Some(p) => p.to_path_buf(),
            None => file.with_file_name("moment.dat"),
        };
        let (tm, m, cofr_m, _) = read_com_file(&mpath)?;
        if tm.len() != t.len()
            || tm
                .iter()
                .zip(&t)
                .any(|(a, b)| (a - b).abs() > 1e-9 * b.abs().max(1.0))
        {
            return Err(err(
                &mpath,
                0,
                crate::core::problem::Problem::new(
                    format!(
                        "its times do not match {}'s ({} vs {} rows)",
                        file.display(),
                        tm.len(),
                        t.len()
                    ),
                    "use the moment.dat written with that force.dat",
                ),
            ));
        }
        (t, f, m, cofr_f.or(cofr_m), lines)
    };
    if time.is_empty() {
        return Err(err(
            file,
            0,
            crate::core::problem::Problem::new(
                "no data rows",
                "point `file` at the function object's output",
            ),
        ));
    }
    let x: Vec<f64> = force.iter().map(|f| f[0]).collect();
    let y: Vec<f64> = force.iter().map(|f| f[1]).collect();
    let n = moment.iter().map(|m| m[2]).collect();
    Ok(RawForces {
        time,
        x,
        y,
        n,
        cofr,
        lines,
    })
}

/// Why an OpenFOAM `postProcessing/<name>/` folder gives no record files.
#[derive(Debug, thiserror::Error)]
pub(crate) enum FolderProblem {
    /// The folder cannot be listed.
    #[error("the folder cannot be listed: {}", crate::core::strict::io_text(.0))]
    Unlistable(std::io::Error),
    /// No record and no time folder.
    #[error("a folder with no force.dat, forces.dat or OpenFOAM time folders (0/, 250/, ...)")]
    Empty,
    /// A time folder without a record.
    #[error("the time folder {} holds no force.dat or forces.dat", .0.display())]
    EmptyTime(PathBuf),
}

/// The record files of an OpenFOAM `postProcessing/<name>/` folder: its own
/// `force.dat`/`forces.dat`, else that of every time folder (`0/`, `250/`, ...) in
/// numeric order.
///
/// # Errors
/// [`FolderProblem`]: the folder cannot be listed, has no record and no time folder,
/// or a time folder holds no record.
pub(crate) fn openfoam_folder(folder: &Path) -> Result<Vec<PathBuf>, FolderProblem> {
    let record_in = |d: &Path| {
        ["force.dat", "forces.dat"]
            .iter()
            .map(|n| d.join(n))
            .find(|p| p.is_file())
    };
    if let Some(p) = record_in(folder) {
        return Ok(vec![p]);
    }
    let entries = std::fs::read_dir(folder).map_err(FolderProblem::Unlistable)?;
    let mut times: Vec<(f64, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            let t: f64 = e.file_name().to_str()?.parse().ok()?;
            t.is_finite().then(|| (t, e.path()))
        })
        .collect();
    if times.is_empty() {
        return Err(FolderProblem::Empty);
    }
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    times
        .iter()
        .map(|(_, d)| record_in(d).ok_or_else(|| FolderProblem::EmptyTime(d.clone())))
        .collect()
}
