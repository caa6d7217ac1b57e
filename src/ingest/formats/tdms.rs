//! NI TDMS files (LabVIEW), after NI's "TDMS File Format Internal Structure": a chain
//! of segments, each a 28-byte lead-in (`TDSm`, the table-of-contents mask, version,
//! next-segment and raw-data offsets), optional metadata (objects `/'group'/'channel'`
//! with their raw-data index and properties) and raw data in chunks, interleaved or
//! not, little- or big-endian. An object list carries over from segment to segment
//! unless a segment starts a new one; a raw-data index of 0 repeats the previous one.
//!
//! Every numeric type is read as f64; text and timestamp channels are listed as
//! such, DAQmx raw data is refused. No count from the file is trusted: every length
//! is checked against the bytes that remain before anything is allocated, so a broken
//! or hostile file gives an error, never a panic or an allocation beyond its size.
//!
//! Written here rather than taken from a crate: `tdms-rs` reads from a path only and
//! sizes buffers by the file's counts; `tdms` returns raw bytes for most types.

use crate::ingest::error::IngestError;
use crate::ingest::formats::binary;
use crate::ingest::formats::channel_table::{ChannelTable, TankFileError, Waveform};
use crate::ingest::formats::reader::{
    Columns4, RecordReader, Source, TankChannels, View, ViewError, Wanted,
};
use std::path::{Path, PathBuf};

/// TDMS records (always a tank run).
pub struct Tdms;

impl RecordReader for Tdms {
    const WORDS: &'static [&'static str] = &["tdms"];
    const LABEL: &'static str = "TDMS";
    const EXTENSIONS: &'static [&'static str] = &["tdms"];
    const TANK: TankChannels = TankChannels::Only;
    const OWN_TIMING: bool = true;
    const FUZZ: (&'static str, &'static str) = (
        "r.tdms",
        r#""columns": {"X": "pmm/ch1", "Y": "pmm/ch2", "N": "pmm/ch3"}"#,
    );

    fn fuzz_seed(root: &Path, _sway: &str) -> Option<Vec<u8>> {
        std::fs::read(root.join("fixtures/tank-pmm/bare-sway-U2.tdms")).ok()
    }

    fn by_magic(head: &[u8]) -> bool {
        head.starts_with(b"TDSm")
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        Err(binary::without_tank(run, Self::WORDS[0]))
    }

    fn channels(run: &Source, wanted: Wanted) -> Result<ChannelTable, IngestError> {
        binary::channels(run, wanted, Self::WORDS[0], |b, _| read_tdms(b))
    }

    fn view(
        files: &[PathBuf],
        _matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        let naming = "name channels as `group/channel` in `columns`, `motion` and `channels`";
        binary::view(
            &files[0],
            Self::WORDS[0],
            |b, _| read_tdms(b),
            &[],
            naming,
            err,
        )
    }
}

const TOC_META: u32 = 1 << 1;
const TOC_NEW_LIST: u32 = 1 << 2;
const TOC_RAW: u32 = 1 << 3;
const TOC_INTERLEAVED: u32 = 1 << 5;
const TOC_BIG_ENDIAN: u32 = 1 << 6;
const TOC_DAQMX: u32 = 1 << 7;

/// A byte cursor with the segment's byte order.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
    big: bool,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| {
                format!(
                    "the file ends at byte {} inside a field of {n} bytes at byte {} (truncated)",
                    self.b.len(),
                    self.at
                )
            })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        if self.big {
            a.reverse();
        }
        Ok(a)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn string(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }
}

/// The size in bytes of one value of a TDMS data type, and whether it reads as a number.
fn type_size(t: u32) -> Option<(usize, bool)> {
    Some(match t {
        1 | 5 => (1, true),
        2 | 6 => (2, true),
        3 | 7 | 9 | 0x19 => (4, true),
        4 | 8 | 10 | 0x1A => (8, true),
        0x21 => (1, true),
        0x44 => (16, false),
        _ => return None,
    })
}

/// One value of numeric type `t` (the bytes already in little-endian order).
fn number(t: u32, b: &[u8]) -> f64 {
    let a = |n: usize| {
        let mut x = [0u8; 8];
        x[..n].copy_from_slice(&b[..n]);
        x
    };
    match t {
        1 => b[0] as i8 as f64,
        5 | 0x21 => b[0] as f64,
        2 => i16::from_le_bytes([b[0], b[1]]) as f64,
        6 => u16::from_le_bytes([b[0], b[1]]) as f64,
        3 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        7 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        9 | 0x19 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        4 => i64::from_le_bytes(a(8)) as f64,
        8 => u64::from_le_bytes(a(8)) as f64,
        _ => f64::from_le_bytes(a(8)),
    }
}

/// A property value as a number, where it is one.
fn property(c: &mut Cursor) -> Result<Option<f64>, String> {
    let t = c.u32()?;
    if t == 0x20 {
        c.string()?;
        return Ok(None);
    }
    let (size, numeric) = type_size(t).ok_or_else(|| format!("a property of unknown type {t}"))?;
    let raw = c.take(size)?;
    let mut v = raw.to_vec();
    if c.big {
        v.reverse();
    }
    Ok(numeric.then(|| number(t, &v)))
}

/// A channel being read.
#[derive(Default)]
struct Object {
    path: String,
    data_type: u32,
    count: u64,
    bytes: u64,
    values: Vec<f64>,
    start: Option<f64>,
    increment: Option<f64>,
    seen_data: bool,
}

/// `/'group'/'channel'` → (`group`, `channel`); `''` inside a name is one quote.
fn split_path(p: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = p.chars().peekable();
    while let Some(ch) = chars.next() {
        match ch {
            '\'' if quoted && chars.peek() == Some(&'\'') => {
                cur.push('\'');
                chars.next();
            }
            '\'' if quoted => {
                quoted = false;
                parts.push(std::mem::take(&mut cur));
            }
            '\'' => quoted = true,
            _ if quoted => cur.push(ch),
            _ => {}
        }
    }
    parts
}

/// Reads a TDMS file's numeric channels as `group/channel`, with their waveform timing.
///
/// # Errors
/// [`TankFileError`] for bytes that are not a TDMS file pmm reads (DAQmx raw data, a truncated segment), with where and the fix.
pub fn read_tdms(b: &[u8]) -> Result<ChannelTable, TankFileError> {
    read(b).map_err(|problem| TankFileError {
        format: "TDMS",
        problem,
    })
}

/// [`read_tdms`], its error a message.
fn read(b: &[u8]) -> Result<ChannelTable, crate::core::problem::Problem> {
    let mut objects: Vec<Object> = Vec::new();
    let mut list: Vec<usize> = Vec::new();
    let mut at = 0usize;
    let mut segment = 0usize;
    while at < b.len() {
        segment += 1;
        let lead = Cursor { b, at, big: false };
        read_segment(b, lead, &mut objects, &mut list, segment)
            .map(|next| at = next)
            .map_err(|e| format!("segment {segment} (byte {at}): {e}"))?;
    }
    if segment == 0 {
        return Err("the file is empty".into());
    }
    let mut table = ChannelTable::default();
    for o in objects {
        let parts = split_path(&o.path);
        if parts.len() != 2 {
            continue;
        }
        let name = format!("{}/{}", parts[0], parts[1]);
        if o.seen_data && !type_size(o.data_type).is_some_and(|(_, n)| n) {
            table.other.push(format!("{name} (text or timestamps)"));
            continue;
        }
        let waveform = match (o.start, o.increment) {
            (Some(start), Some(increment)) => Some(Waveform { start, increment }),
            (None, Some(increment)) => Some(Waveform {
                start: 0.0,
                increment,
            }),
            _ => None,
        };
        table.push(name, o.values, waveform);
    }
    Ok(table)
}

/// One segment from its lead-in; returns the offset of the next.
fn read_segment(
    b: &[u8],
    mut lead: Cursor,
    objects: &mut Vec<Object>,
    list: &mut Vec<usize>,
    segment: usize,
) -> Result<usize, crate::core::problem::Problem> {
    if lead.take(4)? != b"TDSm" {
        return Err(if segment == 1 {
            "not a TDMS file (it does not start with TDSm)".into()
        } else {
            "no TDSm tag where the previous segment says the next one starts".into()
        });
    }
    let toc = lead.u32()?;
    let _version = lead.u32()?;
    let next = lead.u64()?;
    let raw_offset = lead.u64()?;
    let body = lead.at;
    let remaining = (b.len() - body) as u64;
    let next = if next == u64::MAX || next > remaining {
        if next != u64::MAX && next > remaining {
            return Err(format!(
                "the segment claims {next} bytes but the file holds {remaining} more (truncated)"
            )
            .into());
        }
        remaining
    } else {
        next
    };
    if raw_offset > next {
        return Err(format!("its raw data starts at {raw_offset}, after its end {next}").into());
    }
    if toc & TOC_DAQMX != 0 {
        return Err(crate::core::problem::Problem::new(
            "DAQmx raw data is not read",
            "export the channels as plain TDMS (or CSV)",
        ));
    }
    let big = toc & TOC_BIG_ENDIAN != 0;
    if toc & TOC_NEW_LIST != 0 {
        list.clear();
    }
    if toc & TOC_META != 0 {
        let mut c = Cursor {
            b: &b[..body + raw_offset as usize],
            at: body,
            big,
        };
        read_metadata(&mut c, objects, list)?;
    }
    if toc & TOC_RAW != 0 {
        let raw = &b[body + raw_offset as usize..body + next as usize];
        read_raw(raw, big, toc & TOC_INTERLEAVED != 0, objects, list)?;
    }
    Ok(body + next as usize)
}

fn read_metadata(
    c: &mut Cursor,
    objects: &mut Vec<Object>,
    list: &mut Vec<usize>,
) -> Result<(), crate::core::problem::Problem> {
    let n = c.u32()?;
    for _ in 0..n {
        let path = c.string()?;
        let k = match objects.iter().position(|o| o.path == path) {
            Some(k) => k,
            None => {
                objects.push(Object {
                    path: path.clone(),
                    ..Object::default()
                });
                objects.len() - 1
            }
        };
        let index = c.u32()?;
        match index {
            u32::MAX => list.retain(|&j| j != k),
            0 => {
                if objects[k].count == 0 && objects[k].bytes == 0 {
                    return Err(format!("`{path}` repeats a raw-data index it never had").into());
                }
                if !list.contains(&k) {
                    list.push(k);
                }
            }
            0x6912_0000 | 0x6913_0000 => {
                return Err(crate::core::problem::Problem::new(
                    "DAQmx raw data is not read",
                    "export the channels as plain TDMS (or CSV)",
                ))
            }
            _ => {
                let t = c.u32()?;
                let dim = c.u32()?;
                let count = c.u64()?;
                if dim != 1 {
                    return Err(
                        format!("`{path}` has array dimension {dim} (TDMS allows 1)").into(),
                    );
                }
                let bytes = if t == 0x20 {
                    c.u64()?
                } else {
                    let (size, _) = type_size(t)
                        .ok_or_else(|| format!("`{path}` has unknown data type {t}"))?;
                    count
                        .checked_mul(size as u64)
                        .ok_or("a value count that overflows")?
                };
                let o = &mut objects[k];
                o.data_type = t;
                o.count = count;
                o.bytes = bytes;
                if !list.contains(&k) {
                    list.push(k);
                }
            }
        }
        let props = c.u32()?;
        for _ in 0..props {
            let name = c.string()?;
            let v = property(c)?;
            match name.as_str() {
                "wf_start_offset" => objects[k].start = v,
                "wf_increment" => objects[k].increment = v,
                _ => {}
            }
        }
    }
    Ok(())
}

fn read_raw(
    raw: &[u8],
    big: bool,
    interleaved: bool,
    objects: &mut [Object],
    list: &[usize],
) -> Result<(), String> {
    let chunk: u64 = list
        .iter()
        .map(|&k| objects[k].bytes)
        .try_fold(0u64, |a, x| a.checked_add(x))
        .ok_or("a chunk size that overflows")?;
    if chunk == 0 {
        return Ok(());
    }
    if raw.len() as u64 % chunk != 0 {
        return Err(format!(
            "its raw data ({} bytes) is not a whole number of chunks of {chunk} bytes",
            raw.len()
        ));
    }
    let chunks = raw.len() as u64 / chunk;
    let mut c = Cursor { b: raw, at: 0, big };
    if interleaved {
        let first = objects[list[0]].count;
        if list
            .iter()
            .any(|&k| objects[k].count != first || objects[k].data_type == 0x20)
        {
            return Err("interleaved channels of different lengths or with text".into());
        }
        for _ in 0..chunks * first {
            for &k in list {
                push_values(&mut c, &mut objects[k], 1)?;
            }
        }
    } else {
        for _ in 0..chunks {
            for &k in list {
                let o = &mut objects[k];
                if o.data_type == 0x20 {
                    c.take(o.bytes as usize)?;
                    o.seen_data = true;
                } else {
                    let n = o.count;
                    push_values(&mut c, o, n)?;
                }
            }
        }
    }
    Ok(())
}

fn push_values(c: &mut Cursor, o: &mut Object, n: u64) -> Result<(), String> {
    let (size, numeric) = type_size(o.data_type).ok_or("a value of unknown type")?;
    let total = (n as usize)
        .checked_mul(size)
        .ok_or("a count that overflows")?;
    let bytes = c.take(total)?;
    o.seen_data = true;
    if !numeric {
        return Ok(());
    }
    o.values.reserve(n as usize);
    let mut v = [0u8; 8];
    for x in bytes.chunks_exact(size) {
        v[..size].copy_from_slice(x);
        if c.big {
            v[..size].reverse();
        }
        o.values.push(number(o.data_type, &v));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::read_tdms;

    /// A segment written by hand: one group, channels `a` (f64) and `b` (i16), not
    /// interleaved, with waveform properties on `a`; then a second segment that
    /// repeats the index (raw-data index 0) with no metadata change.
    fn file() -> Vec<u8> {
        let s = |x: &str| {
            let mut v = (x.len() as u32).to_le_bytes().to_vec();
            v.extend(x.as_bytes());
            v
        };
        let mut meta = 3u32.to_le_bytes().to_vec();
        meta.extend(s("/'g'"));
        meta.extend(u32::MAX.to_le_bytes());
        meta.extend(0u32.to_le_bytes());
        meta.extend(s("/'g'/'a'"));
        meta.extend(20u32.to_le_bytes());
        meta.extend(10u32.to_le_bytes());
        meta.extend(1u32.to_le_bytes());
        meta.extend(2u64.to_le_bytes());
        meta.extend(2u32.to_le_bytes());
        meta.extend(s("wf_increment"));
        meta.extend(10u32.to_le_bytes());
        meta.extend(0.5f64.to_le_bytes());
        meta.extend(s("wf_start_offset"));
        meta.extend(10u32.to_le_bytes());
        meta.extend(1.0f64.to_le_bytes());
        meta.extend(s("/'g'/'b'"));
        meta.extend(20u32.to_le_bytes());
        meta.extend(2u32.to_le_bytes());
        meta.extend(1u32.to_le_bytes());
        meta.extend(2u64.to_le_bytes());
        meta.extend(0u32.to_le_bytes());
        let mut raw = Vec::new();
        raw.extend(1.5f64.to_le_bytes());
        raw.extend(2.5f64.to_le_bytes());
        raw.extend((-3i16).to_le_bytes());
        raw.extend(4i16.to_le_bytes());
        let seg = |toc: u32, meta: &[u8], raw: &[u8]| {
            let mut v = b"TDSm".to_vec();
            v.extend(toc.to_le_bytes());
            v.extend(4713u32.to_le_bytes());
            v.extend(((meta.len() + raw.len()) as u64).to_le_bytes());
            v.extend((meta.len() as u64).to_le_bytes());
            v.extend(meta);
            v.extend(raw);
            v
        };
        let mut f = seg(2 | 4 | 8, &meta, &raw);
        f.extend(seg(8, &[], &raw));
        f
    }

    #[test]
    fn reads_channels_segments_and_waveform() {
        let t = read_tdms(&file()).unwrap();
        assert_eq!(t.names, vec!["g/a", "g/b"]);
        assert_eq!(t.columns[0], vec![1.5, 2.5, 1.5, 2.5]);
        assert_eq!(t.columns[1], vec![-3.0, 4.0, -3.0, 4.0]);
        let w = t.waveform[0].unwrap();
        assert_eq!((w.start, w.increment), (1.0, 0.5));
        assert!(t.waveform[1].is_none());
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        let f = file();
        // The second segment is a lead-in and 20 bytes of raw data.
        let one = f.len() - 28 - 20;
        for n in 1..f.len() {
            let r = read_tdms(&f[..n]);
            assert_eq!(r.is_ok(), n == one, "{n}: {r:?}");
        }
        assert!(read_tdms(b"PAR1....")
            .unwrap_err()
            .problem
            .to_string()
            .contains("not a TDMS file"));
    }
}
