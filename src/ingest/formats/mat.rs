//! MATLAB `.mat` files of versions 5, 6 and 7 (MathWorks, "MAT-File Format"): a
//! 128-byte header (text, version, the byte-order mark `IM`), then data elements, each
//! an 8-byte tag (type, size) or a 4-byte small tag, padded to 8 bytes; a
//! `miCOMPRESSED` element holds one zlib-compressed element (version 7).
//!
//! Read as channels: numeric vectors by variable name, the fields of a 1×1 struct as
//! `struct.field` (nested structs as `a.b.c`), and the columns of a 2-D matrix under
//! the names `mat_columns` gives them. Text, cells, sparse matrices and struct arrays
//! are listed, not read. A version 7.3 file is HDF5 and is refused with the fix.
//! Every length is checked against the bytes that remain before anything is
//! allocated; decompression stops at [`MAX_INFLATED`] bytes.
//!
//! Written here rather than taken from a crate: `matfile` reads numeric arrays only,
//! so the struct fields tanks save (`data.Fy`) would be lost.

use crate::ingest::error::IngestError;
use crate::ingest::formats::binary;
use crate::ingest::formats::channel_table::{ChannelTable, TankFileError};
use crate::ingest::formats::reader::{
    Columns4, RecordReader, Source, TankChannels, View, ViewError, Wanted,
};
use std::path::{Path, PathBuf};

/// MAT records (always a tank run).
pub struct Mat;

impl RecordReader for Mat {
    const WORDS: &'static [&'static str] = &["mat"];
    const LABEL: &'static str = "MAT";
    const EXTENSIONS: &'static [&'static str] = &["mat"];
    const TANK: TankChannels = TankChannels::Only;
    const FUZZ: (&'static str, &'static str) = (
        "r.mat",
        r#""columns": {"time": "t", "X": "ch1", "Y": "ch2", "N": "ch3"}, "mat_columns": {"raw": ["t", "ch1", "ch2", "ch3", "sway_mm", "yaw_deg", "carriage_mps"]}"#,
    );

    fn fuzz_seed(root: &Path, _sway: &str) -> Option<Vec<u8>> {
        std::fs::read(root.join("fixtures/tank-pmm/bare-sway-yaw-2-U2.mat")).ok()
    }

    fn by_magic(head: &[u8]) -> bool {
        head.starts_with(b"MATLAB ") && head.len() >= 128
    }

    fn forces(run: &Source) -> Result<Columns4, IngestError> {
        Err(binary::without_tank(run, Self::WORDS[0]))
    }

    fn channels(run: &Source, wanted: Wanted) -> Result<ChannelTable, IngestError> {
        binary::channels(run, wanted, Self::WORDS[0], read_mat)
    }

    fn view(
        files: &[PathBuf],
        matrices: &[(String, Vec<String>)],
        err: ViewError,
    ) -> Result<View, IngestError> {
        let naming = "name variables as they are, struct fields as `struct.field`; a matrix's columns get names in `mat_columns` (for pmm inspect: --mat-columns)";
        binary::view(&files[0], Self::WORDS[0], read_mat, matrices, naming, err)
    }
}
use std::io::Read;

/// The most bytes one compressed variable may inflate to (1 GiB).
pub const MAX_INFLATED: u64 = 1 << 30;

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;

/// One data element: its type and bytes.
struct Element<'a> {
    kind: u32,
    data: std::borrow::Cow<'a, [u8]>,
}

/// Reads the data elements of `b` in order (the byte order `big`).
fn elements(b: &[u8], big: bool) -> Result<Vec<Element<'_>>, String> {
    let mut out = Vec::new();
    let mut at = 0usize;
    while at < b.len() {
        let (e, next) = element(b, at, big)?;
        out.push(e);
        at = next;
    }
    Ok(out)
}

fn u32_at(b: &[u8], at: usize, big: bool) -> Result<u32, String> {
    let s = b.get(at..at + 4).ok_or_else(|| {
        format!(
            "the data end at byte {} inside a tag at byte {at} (truncated)",
            b.len()
        )
    })?;
    let a = [s[0], s[1], s[2], s[3]];
    Ok(if big {
        u32::from_be_bytes(a)
    } else {
        u32::from_le_bytes(a)
    })
}

/// The element at `at` and the offset after it (and its padding).
fn element(b: &[u8], at: usize, big: bool) -> Result<(Element<'_>, usize), String> {
    let first = u32_at(b, at, big)?;
    if first >> 16 != 0 {
        // Small data element: type and size in one word, up to 4 bytes of data.
        let (kind, n) = (first & 0xFFFF, (first >> 16) as usize);
        if n > 4 {
            return Err(format!("a small element claims {n} bytes (at most 4)"));
        }
        let data = b
            .get(at + 4..at + 4 + n)
            .ok_or("a small element cut off (truncated)")?;
        return Ok((
            Element {
                kind,
                data: data.into(),
            },
            at + 8,
        ));
    }
    let n = u32_at(b, at + 4, big)? as usize;
    let start = at + 8;
    let end = start
        .checked_add(n)
        .filter(|&e| e <= b.len())
        .ok_or_else(|| {
            format!(
                "an element at byte {at} claims {n} bytes but {} remain (truncated)",
                b.len().saturating_sub(start)
            )
        })?;
    let data = &b[start..end];
    if first == MI_COMPRESSED {
        let mut inflated = Vec::new();
        flate2::read::ZlibDecoder::new(data)
            .take(MAX_INFLATED + 1)
            .read_to_end(&mut inflated)
            .map_err(|e| format!("a compressed variable cannot be inflated: {e}"))?;
        if inflated.len() as u64 > MAX_INFLATED {
            return Err(format!(
                "a compressed variable inflates beyond {MAX_INFLATED} bytes"
            ));
        }
        let (inner, _) = element(&inflated, 0, big)?;
        let kind = inner.kind;
        let data = inner.data.into_owned();
        return Ok((
            Element {
                kind,
                data: data.into(),
            },
            end,
        ));
    }
    let padded = end.div_ceil(8) * 8;
    Ok((
        Element {
            kind: first,
            data: data.into(),
        },
        padded.min(b.len()).max(end),
    ))
}

/// The values of a numeric sub-element of type `kind` as f64.
fn numbers(kind: u32, d: &[u8], big: bool) -> Result<Vec<f64>, String> {
    let size = match kind {
        1 | 2 => 1,
        3 | 4 => 2,
        5..=7 => 4,
        9 | 12 | 13 => 8,
        _ => return Err(format!("numeric data of element type {kind}")),
    };
    Ok(d.chunks_exact(size)
        .map(|c| {
            let mut a = [0u8; 8];
            a[..size].copy_from_slice(c);
            if big {
                a[..size].reverse();
            }
            let le = |n: usize| {
                let mut x = [0u8; 8];
                x[..n].copy_from_slice(&a[..n]);
                x
            };
            match kind {
                1 => a[0] as i8 as f64,
                2 => a[0] as f64,
                3 => i16::from_le_bytes([a[0], a[1]]) as f64,
                4 => u16::from_le_bytes([a[0], a[1]]) as f64,
                5 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                6 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                7 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                12 => i64::from_le_bytes(le(8)) as f64,
                13 => u64::from_le_bytes(le(8)) as f64,
                _ => f64::from_le_bytes(le(8)),
            }
        })
        .collect())
}

/// Reads a MAT file's channels; `columns` names the columns of 2-D matrices.
///
/// # Errors
/// [`TankFileError`] for bytes that are not a MAT file pmm reads (version 7.3, a compressed element that does not inflate), with where and the fix.
pub fn read_mat(
    b: &[u8],
    columns: &[(String, Vec<String>)],
) -> Result<ChannelTable, TankFileError> {
    read(b, columns).map_err(|problem| TankFileError {
        format: "MAT",
        problem,
    })
}

/// [`read_mat`], its error a message.
fn read(
    b: &[u8],
    columns: &[(String, Vec<String>)],
) -> Result<ChannelTable, crate::core::problem::Problem> {
    if b.len() < 128 || !b.starts_with(b"MATLAB ") {
        return Err(
            "not a MATLAB 5 to 7 MAT-file (it does not start with a 128-byte `MATLAB` header)"
                .into(),
        );
    }
    let text = String::from_utf8_lossy(&b[..116]);
    if text.starts_with("MATLAB 7.3") || b.get(512..516) == Some(b"\x89HDF") {
        return Err(crate::core::problem::Problem::new(
            "a MATLAB 7.3 (HDF5) file",
            "save it with `save(file, '-v7')` (or -v6)",
        ));
    }
    let big = match &b[126..128] {
        b"IM" => false,
        b"MI" => true,
        m => {
            return Err(format!(
                "the byte-order mark is `{}`, not IM or MI",
                String::from_utf8_lossy(m)
            )
            .into())
        }
    };
    let mut table = ChannelTable::default();
    for e in elements(&b[128..], big)? {
        if e.kind == MI_MATRIX {
            matrix(&e.data, big, "", columns, &mut table)?;
        }
    }
    Ok(table)
}

/// One `miMATRIX` element: a vector, a matrix with named columns, or a struct's fields;
/// `prefix` is the enclosing struct's name and a dot.
fn matrix(
    d: &[u8],
    big: bool,
    prefix: &str,
    columns: &[(String, Vec<String>)],
    table: &mut ChannelTable,
) -> Result<(), crate::core::problem::Problem> {
    if d.is_empty() {
        return Ok(());
    }
    let subs = elements(d, big)?;
    let [flags, dims, name, rest @ ..] = subs.as_slice() else {
        return Err("a variable without flags, dimensions and name".into());
    };
    if flags.kind != MI_UINT32
        || flags.data.len() < 8
        || dims.kind != MI_INT32
        || name.kind != MI_INT8
    {
        return Err("a variable whose flags, dimensions or name are malformed".into());
    }
    let f = u32_at(&flags.data, 0, big)?;
    let class = f & 0xFF;
    let complex = f & 0x0800 != 0;
    let dims: Vec<usize> = (0..dims.data.len() / 4)
        .map(|i| u32_at(&dims.data, 4 * i, big).map(|x| x as usize))
        .collect::<Result<_, _>>()?;
    let var = format!(
        "{prefix}{}",
        String::from_utf8_lossy(&name.data).trim_end_matches('\0')
    );
    let shape = dims
        .iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("×");
    match class {
        2 => return fields(rest, big, &var, &dims, &shape, columns, table),
        6..=15 if !complex => {}
        6..=15 => {
            table.other.push(format!("{var} ({shape}, complex)"));
            return Ok(());
        }
        _ => {
            let what = match class {
                1 => "cell array",
                3 => "object",
                4 => "text",
                5 => "sparse matrix",
                _ => "unknown class",
            };
            table.other.push(format!("{var} ({shape} {what})"));
            return Ok(());
        }
    }
    let real = rest.first().ok_or_else(|| format!("`{var}` has no data"))?;
    let values = numbers(real.kind, &real.data, big).map_err(|e| format!("`{var}`: {e}"))?;
    let count = dims
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or("dimensions that overflow")?;
    if values.len() != count {
        return Err(format!("`{var}` is {shape} but holds {} values", values.len()).into());
    }
    let named = columns.iter().find(|(v, _)| *v == var);
    if dims.len() == 2 && dims[0] > 1 && dims[1] > 1 {
        match named {
            Some((_, names)) if names.len() == dims[1] => {
                for (j, n) in names.iter().enumerate() {
                    table.push(
                        n.clone(),
                        values[j * dims[0]..(j + 1) * dims[0]].to_vec(),
                        None,
                    );
                }
            }
            Some((_, names)) => {
                return Err(crate::core::problem::Problem::new(
                    format!(
                        "mat_columns names {} columns of `{var}`, which is {shape}",
                        names.len()
                    ),
                    format!("name each of its {} columns", dims[1]),
                ))
            }
            None => table.other.push(format!(
                "{var} ({shape} matrix: name its columns in mat_columns)"
            )),
        }
    } else if dims.iter().filter(|&&d| d != 1).count() <= 1 {
        table.push(var, values, None);
    } else {
        table.other.push(format!("{var} ({shape} array)"));
    }
    Ok(())
}

/// The fields of a 1×1 struct, as `var.field`; a struct array is listed.
fn fields(
    rest: &[Element],
    big: bool,
    var: &str,
    dims: &[usize],
    shape: &str,
    columns: &[(String, Vec<String>)],
    table: &mut ChannelTable,
) -> Result<(), crate::core::problem::Problem> {
    let [len, names, values @ ..] = rest else {
        return Err(format!("struct `{var}` without field names").into());
    };
    if dims.iter().product::<usize>() != 1 {
        table.other.push(format!("{var} ({shape} struct array)"));
        return Ok(());
    }
    let width = if len.kind == MI_INT32 && len.data.len() >= 4 {
        u32_at(&len.data, 0, big)? as usize
    } else {
        0
    };
    if width == 0 || names.data.len() % width != 0 {
        return Err(format!("struct `{var}` has malformed field names").into());
    }
    let field_names: Vec<String> = names
        .data
        .chunks_exact(width)
        .map(|c| {
            String::from_utf8_lossy(c)
                .trim_end_matches('\0')
                .to_string()
        })
        .collect();
    if field_names.len() != values.len() {
        return Err(format!(
            "struct `{var}` names {} fields but holds {}",
            field_names.len(),
            values.len()
        )
        .into());
    }
    for (fname, v) in field_names.iter().zip(values) {
        if v.kind != MI_MATRIX {
            return Err(format!("field `{var}.{fname}` is not a variable").into());
        }
        // A field's own name element is empty: it is named by the struct.
        matrix(&v.data, big, &format!("{var}.{fname}"), columns, table)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::read_mat;

    /// Builds a level-5 MAT file by hand: `t` (1×3 double), and struct `s` with field
    /// `f` (3×1 int16) and matrix `m` (3×2 double).
    fn file(compress: bool) -> Vec<u8> {
        fn el(kind: u32, data: &[u8]) -> Vec<u8> {
            let mut v = kind.to_le_bytes().to_vec();
            v.extend((data.len() as u32).to_le_bytes());
            v.extend(data);
            while v.len() % 8 != 0 {
                v.push(0);
            }
            v
        }
        fn mat(class: u32, dims: &[u32], name: &str, body: &[u8]) -> Vec<u8> {
            let mut d = el(6, &[class.to_le_bytes(), 0u32.to_le_bytes()].concat());
            d.extend(el(
                5,
                &dims
                    .iter()
                    .flat_map(|x| x.to_le_bytes())
                    .collect::<Vec<_>>(),
            ));
            d.extend(el(1, name.as_bytes()));
            d.extend(body);
            el(14, &d)
        }
        let doubles = |x: &[f64]| {
            el(
                9,
                &x.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<_>>(),
            )
        };
        let t = mat(6, &[1, 3], "t", &doubles(&[0.0, 0.5, 1.0]));
        let f = mat(
            10,
            &[3, 1],
            "",
            &el(
                3,
                &[1i16, -2, 3]
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect::<Vec<_>>(),
            ),
        );
        let m = mat(6, &[3, 2], "", &doubles(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
        let mut sbody = el(5, &4u32.to_le_bytes());
        sbody.extend(el(1, b"f\0\0\0m\0\0\0"));
        sbody.extend(f);
        sbody.extend(m);
        let s = mat(2, &[1, 1], "s", &sbody);
        let mut out = b"MATLAB 5.0 MAT-file, written by hand".to_vec();
        out.resize(116, b' ');
        out.extend([0u8; 8]);
        out.extend(0x0100u16.to_le_bytes());
        out.extend(b"IM");
        for v in [t, s] {
            if compress {
                use std::io::Write;
                let mut z =
                    flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                z.write_all(&v).unwrap();
                let z = z.finish().unwrap();
                out.extend(15u32.to_le_bytes());
                out.extend((z.len() as u32).to_le_bytes());
                out.extend(z);
            } else {
                out.extend(v);
            }
        }
        out
    }

    #[test]
    fn reads_vectors_struct_fields_and_named_matrix_columns() {
        for compress in [false, true] {
            let cols = vec![("s.m".to_string(), vec!["a".to_string(), "b".to_string()])];
            let t = read_mat(&file(compress), &cols).unwrap();
            assert_eq!(t.names, vec!["t", "s.f", "a", "b"], "{compress}");
            assert_eq!(t.columns[0], vec![0.0, 0.5, 1.0]);
            assert_eq!(t.columns[1], vec![1.0, -2.0, 3.0]);
            assert_eq!(t.columns[3], vec![4.0, 5.0, 6.0]);
            let t = read_mat(&file(compress), &[]).unwrap();
            assert!(t.other[0].contains("s.m (3×2 matrix"), "{:?}", t.other);
        }
    }

    #[test]
    fn truncations_and_v73_are_errors() {
        let f = file(false);
        for n in 0..f.len() {
            let _ = read_mat(&f[..n], &[]);
        }
        let mut h = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema".to_vec();
        h.resize(128, b' ');
        assert!(read_mat(&h, &[])
            .unwrap_err()
            .problem
            .to_string()
            .contains("-v7"));
    }
}
