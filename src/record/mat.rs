//! MATLAB Level 5 MAT-file writer (and a reader of what it writes) for real
//! double matrices, as `load('file.mat')` in MATLAB or
//! `scipy.io.loadmat` read them.
//!
//! Format (MathWorks, "MAT-File Format", Level 5): a 128-byte header (116
//! bytes of text, 8 bytes subsystem offset, version `0x0100`, endian
//! indicator `IM` for little-endian), then one `miMATRIX` data element per
//! variable holding four sub-elements: array flags (`miUINT32`, class
//! `mxDOUBLE_CLASS` = 6), dimensions (`miINT32`), the name (`miINT8`) and the
//! real part (`miDOUBLE`, column-major). Every sub-element is padded to a
//! multiple of 8 bytes. No compression.

use crate::error::{Error, Result};
use std::path::Path;

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MX_DOUBLE_CLASS: u32 = 6;

/// One named real matrix, `rows × cols`, stored row-major in `data`.
#[derive(Clone, Debug, PartialEq)]
pub struct MatVar {
    pub name: String,
    pub rows: usize,
    pub cols: usize,
    /// Row-major values (`data[r * cols + c]`).
    pub data: Vec<f64>,
}

impl MatVar {
    /// A matrix from its rows (all of the same length).
    pub fn from_rows(name: &str, rows: &[Vec<f64>]) -> MatVar {
        let cols = rows.first().map(|r| r.len()).unwrap_or(0);
        MatVar {
            name: name.to_string(),
            rows: rows.len(),
            cols,
            data: rows.iter().flat_map(|r| r.iter().copied()).collect(),
        }
    }
}

fn pad8(v: &mut Vec<u8>) {
    while v.len() % 8 != 0 {
        v.push(0);
    }
}

fn element(ty: u32, payload: &[u8], out: &mut Vec<u8>) {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(payload);
    pad8(out);
}

/// A MATLAB variable name: letters, digits and `_`, starting with a letter.
fn valid_name(n: &str) -> bool {
    let mut ch = n.chars();
    matches!(ch.next(), Some(c) if c.is_ascii_alphabetic())
        && ch.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && n.len() <= 63
}

/// Encodes the variables as a Level 5 MAT-file.
pub fn encode(vars: &[MatVar], description: &str) -> std::result::Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut text = format!("MATLAB 5.0 MAT-file, {description}").into_bytes();
    text.truncate(116);
    text.resize(116, b' ');
    out.extend_from_slice(&text);
    out.extend_from_slice(&[0u8; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    for v in vars {
        if !valid_name(&v.name) {
            return Err(format!(
                "'{}' is not a MATLAB variable name (letters, digits, '_', starting with a letter)",
                v.name
            ));
        }
        if v.data.len() != v.rows * v.cols {
            return Err(format!(
                "{}: {} values for a {}×{} matrix",
                v.name,
                v.data.len(),
                v.rows,
                v.cols
            ));
        }
        let mut body = Vec::new();
        let mut flags = Vec::new();
        flags.extend_from_slice(&MX_DOUBLE_CLASS.to_le_bytes());
        flags.extend_from_slice(&0u32.to_le_bytes());
        element(MI_UINT32, &flags, &mut body);
        let mut dims = Vec::new();
        dims.extend_from_slice(&(v.rows as i32).to_le_bytes());
        dims.extend_from_slice(&(v.cols as i32).to_le_bytes());
        element(MI_INT32, &dims, &mut body);
        element(MI_INT8, v.name.as_bytes(), &mut body);
        let mut re = Vec::with_capacity(8 * v.data.len());
        for c in 0..v.cols {
            for r in 0..v.rows {
                re.extend_from_slice(&v.data[r * v.cols + c].to_le_bytes());
            }
        }
        element(MI_DOUBLE, &re, &mut body);
        element(MI_MATRIX, &body, &mut out);
    }
    Ok(out)
}

/// Writes the variables to `path` as a Level 5 MAT-file.
pub fn write(path: &Path, vars: &[MatVar], description: &str) -> Result<()> {
    let bytes = encode(vars, description).map_err(|e| Error::output(path, e))?;
    if let Some(d) = path.parent() {
        if !d.as_os_str().is_empty() {
            std::fs::create_dir_all(d).map_err(|e| Error::output(d, e))?;
        }
    }
    std::fs::write(path, bytes).map_err(|e| Error::output(path, e))
}

fn u32_at(b: &[u8], i: usize) -> std::result::Result<u32, String> {
    b.get(i..i + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        .ok_or_else(|| "truncated MAT-file".to_string())
}

/// Reads the real double matrices of a little-endian, uncompressed Level 5
/// MAT-file (the subset [`encode`] writes).
pub fn decode(b: &[u8]) -> std::result::Result<Vec<MatVar>, String> {
    if b.len() < 128 || &b[126..128] != b"IM" || !b.starts_with(b"MATLAB 5.0") {
        return Err("not a little-endian Level 5 MAT-file".into());
    }
    let mut vars = Vec::new();
    let mut i = 128;
    while i + 8 <= b.len() {
        let ty = u32_at(b, i)?;
        let n = u32_at(b, i + 4)? as usize;
        let body = b.get(i + 8..i + 8 + n).ok_or("truncated element")?;
        i += 8 + n.div_ceil(8) * 8;
        if ty != MI_MATRIX {
            return Err(format!("data element of type {ty}, expected miMATRIX"));
        }
        let mut subs = Vec::new();
        let mut j = 0;
        while j + 8 <= body.len() {
            let t = u32_at(body, j)?;
            let m = u32_at(body, j + 4)? as usize;
            subs.push((
                t,
                body.get(j + 8..j + 8 + m).ok_or("truncated sub-element")?,
            ));
            j += 8 + m.div_ceil(8) * 8;
        }
        if subs.len() < 4 || u32_at(subs[0].1, 0)? & 0xff != MX_DOUBLE_CLASS {
            return Err("only real double matrices are read".into());
        }
        let rows = u32_at(subs[1].1, 0)? as usize;
        let cols = u32_at(subs[1].1, 4)? as usize;
        let name = String::from_utf8_lossy(subs[2].1).to_string();
        let re: Vec<f64> = subs[3]
            .1
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        if re.len() != rows * cols {
            return Err(format!("{name}: {} values for {rows}×{cols}", re.len()));
        }
        let mut data = vec![0.0; rows * cols];
        for c in 0..cols {
            for r in 0..rows {
                data[r * cols + c] = re[c * rows + r];
            }
        }
        vars.push(MatVar {
            name,
            rows,
            cols,
            data,
        });
    }
    Ok(vars)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_shape_order_and_values() {
        let a = MatVar::from_rows("A", &[vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.5]]);
        let e = MatVar::from_rows("empty_0", &[]);
        let b = encode(&[a.clone(), e.clone()], "test").unwrap();
        assert_eq!(b.len() % 8, 0);
        // Column-major: the first stored double after A's name is A(1,1),
        // the second A(2,1) = 4.
        let back = decode(&b).unwrap();
        assert_eq!(back, vec![a, e]);
        assert!(encode(&[MatVar::from_rows("1x", &[vec![1.0]])], "t").is_err());
    }

    #[test]
    fn layout_matches_the_level5_spec() {
        let a = MatVar::from_rows("M", &[vec![1.0, 2.0], vec![3.0, 4.0]]);
        let b = encode(&[a], "x").unwrap();
        assert_eq!(&b[124..126], &[0x00, 0x01]);
        assert_eq!(u32_at(&b, 128).unwrap(), MI_MATRIX);
        // flags (16) + dims (16) + name "M" (8 + 8) + 4 doubles (8 + 32)
        assert_eq!(u32_at(&b, 132).unwrap(), 16 + 16 + 16 + 40);
        let first = 128 + 8 + 16 + 16 + 16 + 8;
        let v =
            |k: usize| f64::from_le_bytes(b[first + 8 * k..first + 8 * k + 8].try_into().unwrap());
        assert_eq!([v(0), v(1), v(2), v(3)], [1.0, 3.0, 2.0, 4.0]);
    }
}
