//! `outputs.json`: what wrote a folder, from what, and what it holds; the SHA-256 of
//! each file and the walk over a folder's files.

use crate::front::folder::error::{io_at, FolderError};
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The record every published folder holds.
pub const RECORD: &str = "outputs.json";

/// The commit pmm was built from (`-modified` when its tracked files differed;
/// `unknown` when built outside a git checkout).
pub const COMMIT: &str = env!("PMM_COMMIT");

/// pmm's build, as `outputs.json` names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Build {
    /// The package version.
    pub version: String,
    /// [`COMMIT`].
    pub commit: String,
}

/// One file of `outputs.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Inputs: as given (relative to the folder the command ran in); outputs: relative
    /// to the output folder, with `/` between folders.
    pub path: String,
    /// Size \[bytes\].
    pub bytes: u64,
    /// SHA-256 of the content, in lowercase hex.
    pub sha256: String,
}

/// `outputs.json`: what wrote the folder, from what, and what it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// pmm's version and commit.
    pub pmm: Build,
    /// The command line (or the Python call) that wrote the folder.
    pub command: Vec<String>,
    /// Start, UTC, ISO 8601 to the second.
    pub started_utc: String,
    /// End (just before publishing), UTC.
    pub finished_utc: String,
    /// The files read.
    pub inputs: Vec<Entry>,
    /// Every file of the folder except this record, by path.
    pub outputs: Vec<Entry>,
}

/// Flushes a folder's entries to disk (where the system can open a folder).
pub(in crate::front::folder) fn sync_dir(dir: &Path) {
    if let Ok(f) = std::fs::File::open(dir) {
        let _ = f.sync_all();
    }
}

/// The SHA-256 and size of a file; flushes it to disk first when `sync`.
pub(in crate::front::folder) fn digest(
    path: &Path,
    sync: bool,
) -> Result<(u64, String), FolderError> {
    use sha2::Digest;
    let mut f = std::fs::File::open(path).map_err(io_at(path, "read the file"))?;
    if sync {
        f.sync_all()
            .map_err(io_at(path, "flush the file to disk"))?;
    }
    let mut h = sha2::Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf).map_err(io_at(path, "read the file"))?;
        if n == 0 {
            break;
        }
        bytes += n as u64;
        h.update(&buf[..n]);
    }
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Ok((bytes, hex))
}

/// Every file below `dir` (folders holding their own `outputs.json` excepted: another
/// command's result), relative, sorted; the record itself is left out.
pub(in crate::front::folder) fn entries_below(
    dir: &Path,
    sync: bool,
) -> Result<Vec<Entry>, FolderError> {
    let mut out = Vec::new();
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((d, rel)) = stack.pop() {
        if sync {
            sync_dir(&d);
        }
        let rd = std::fs::read_dir(&d).map_err(io_at(&d, "read the folder"))?;
        for e in rd {
            let e = e.map_err(io_at(&d, "read the folder"))?;
            let name = e.file_name().to_string_lossy().into_owned();
            let r = if rel.is_empty() {
                name.clone()
            } else {
                format!("{rel}/{name}")
            };
            let p = e.path();
            if p.is_dir() {
                if !p.join(RECORD).exists() {
                    stack.push((p, r));
                }
            } else if !(rel.is_empty() && name == RECORD) {
                let (bytes, sha256) = digest(&p, sync)?;
                out.push(Entry {
                    path: r,
                    bytes,
                    sha256,
                });
            }
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

/// An input's entries: the file, or every file below a folder (an OpenFOAM case).
pub(in crate::front::folder) fn input_entries(p: &Path) -> Result<Vec<Entry>, FolderError> {
    if p.is_dir() {
        let mut v = entries_below(p, false)?;
        for e in &mut v {
            e.path = p.join(&e.path).display().to_string();
        }
        Ok(v)
    } else if p.is_file() {
        let (bytes, sha256) = digest(p, false)?;
        Ok(vec![Entry {
            path: p.display().to_string(),
            bytes,
            sha256,
        }])
    } else {
        Ok(Vec::new())
    }
}

/// The files a command read, for `outputs.json`: each of `paths` that exists, and for
/// a campaign manifest or a free-running manifest among them every record it names
/// (and every other file it names: tare readings, a static table).
/// Paths inside `target` (the output folder itself) are left out.
pub fn inputs_of(paths: &[PathBuf], target: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::new();
    let push = |p: PathBuf, out: &mut Vec<PathBuf>| {
        if p.exists() && !p.starts_with(target) && !out.contains(&p) {
            out.push(p);
        }
    };
    for p in paths {
        push(p.clone(), &mut out);
        let json = p
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        if !json || !p.is_file() {
            continue;
        }
        if crate::ingest::free::lists_free_running(p) {
            if let Ok(c) = crate::ingest::read_free_campaign(p) {
                for r in c.records {
                    push(r.path, &mut out);
                }
                if let Some(prior) = c.prior {
                    push(prior, &mut out);
                }
            }
        } else if let Ok(c) = crate::ingest::read_campaign(p) {
            for r in c.runs {
                for part in r.parts {
                    push(part, &mut out);
                }
                if let Some(m) = r.moment_file {
                    push(m, &mut out);
                }
            }
        }
        // And every other file the manifest names: tare readings, a static table.
        let dir = p.parent().unwrap_or(Path::new(""));
        for f in named_files(p) {
            let f = dir.join(f);
            if f.is_file() {
                push(f, &mut out);
            }
        }
    }
    out
}

/// The strings of a JSON file's `file`, `after` and `moment_file` keys, at any depth
/// (a `file` may be a list): the files a manifest names.
fn named_files(path: &Path) -> Vec<String> {
    fn walk(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(o) => {
                for (k, x) in o {
                    if matches!(k.as_str(), "file" | "after" | "moment_file") {
                        match x {
                            serde_json::Value::String(s) => out.push(s.clone()),
                            serde_json::Value::Array(a) => {
                                out.extend(a.iter().filter_map(|s| s.as_str().map(String::from)))
                            }
                            _ => walk(x, out),
                        }
                    } else {
                        walk(x, out);
                    }
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Some(v) = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    {
        walk(&v, &mut out);
    }
    out
}

/// A time as UTC `YYYY-MM-DDThh:mm:ssZ` (the civil calendar from days since 1970,
/// after Howard Hinnant's `civil_from_days`).
pub fn utc(t: SystemTime) -> String {
    let secs = t
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::utc;
    use std::time::{Duration, SystemTime};

    #[test]
    fn utc_matches_known_dates() {
        let at = |s: u64| utc(SystemTime::UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(0), "1970-01-01T00:00:00Z");
        // `date -u -d @951782400`: the leap day of a year divisible by 400.
        assert_eq!(at(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(at(1_798_070_400 + 3661), "2026-12-24T01:01:01Z");
    }
}
