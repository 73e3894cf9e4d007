//! The one file format for stored learner state (training checkpoints and policies), written
//! atomically and checked on reading:
//!
//! ```text
//! "SLOSHCKP"            8 bytes magic
//! format version        u32 LE (FORMAT_VERSION)
//! header length         u64 LE
//! header                JSON: {"kind": .., "meta": .., "arrays": [{name, dtype, len}, ..]}
//! data length           u64 LE
//! data                  the arrays, in header order, little-endian f32 / f64
//! checksum              u32 LE, CRC-32 of every byte before it
//! ```
//!
//! Writing goes to `NAME.tmp` in the same folder, is flushed to disk, then renamed over `NAME`, so
//! a reader (or a resumed run after a kill) sees either the previous complete file or the new
//! one. Reading refuses, naming the file and the reason, a file that is too short, not ours
//! (wrong magic), of another format version, truncated, corrupted (checksum), of another kind
//! (a policy where a checkpoint is expected), or whose arrays do not match their header.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{de::DeserializeOwned, Deserialize, Serialize};

pub const MAGIC: &[u8; 8] = b"SLOSHCKP";
pub const FORMAT_VERSION: u32 = 1;

/// A stored file could not be used; says which and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct CheckpointError {
    pub path: PathBuf,
    pub reason: String,
}

fn err(path: &Path, reason: impl Into<String>) -> CheckpointError {
    CheckpointError { path: path.to_path_buf(), reason: reason.into() }
}

/// One stored array.
#[derive(Debug, Clone, PartialEq)]
pub enum Array {
    F32(Vec<f32>),
    F64(Vec<f64>),
}

#[derive(Debug, Serialize, Deserialize)]
struct ArrayHeader {
    name: String,
    dtype: String,
    len: usize,
}

#[derive(Debug, Serialize, Deserialize)]
struct Header {
    kind: String,
    meta: serde_json::Value,
    arrays: Vec<ArrayHeader>,
}

/// A read archive: its metadata and named arrays.
#[derive(Debug)]
pub struct Archive {
    pub path: PathBuf,
    pub meta: serde_json::Value,
    pub arrays: Vec<(String, Array)>,
}

impl Archive {
    pub fn meta<T: DeserializeOwned>(&self) -> Result<T, CheckpointError> {
        serde_json::from_value(self.meta.clone())
            .map_err(|e| err(&self.path, format!("metadata: {e}")))
    }

    fn find(&self, name: &str) -> Result<&Array, CheckpointError> {
        self.arrays
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, a)| a)
            .ok_or_else(|| err(&self.path, format!("array {name:?} missing")))
    }

    /// An `f32` array of exactly `len` values.
    pub fn f32(&self, name: &str, len: usize) -> Result<&[f32], CheckpointError> {
        match self.find(name)? {
            Array::F32(v) if v.len() == len => Ok(v),
            Array::F32(v) => Err(err(
                &self.path,
                format!("array {name:?} has {} values, expected {len}", v.len()),
            )),
            Array::F64(_) => Err(err(&self.path, format!("array {name:?} is f64, expected f32"))),
        }
    }

    /// An `f64` array of exactly `len` values.
    pub fn f64(&self, name: &str, len: usize) -> Result<&[f64], CheckpointError> {
        match self.find(name)? {
            Array::F64(v) if v.len() == len => Ok(v),
            Array::F64(v) => Err(err(
                &self.path,
                format!("array {name:?} has {} values, expected {len}", v.len()),
            )),
            Array::F32(_) => Err(err(&self.path, format!("array {name:?} is f32, expected f64"))),
        }
    }
}

/// Encodes an archive into bytes.
pub fn encode(kind: &str, meta: &impl Serialize, arrays: &[(String, Array)]) -> Vec<u8> {
    let header = Header {
        kind: kind.to_string(),
        meta: serde_json::to_value(meta).expect("metadata serialises"),
        arrays: arrays
            .iter()
            .map(|(name, a)| match a {
                Array::F32(v) => {
                    ArrayHeader { name: name.clone(), dtype: "f32".into(), len: v.len() }
                }
                Array::F64(v) => {
                    ArrayHeader { name: name.clone(), dtype: "f64".into(), len: v.len() }
                }
            })
            .collect(),
    };
    let header = serde_json::to_vec(&header).expect("header serialises");
    let data_len: usize = arrays
        .iter()
        .map(|(_, a)| match a {
            Array::F32(v) => 4 * v.len(),
            Array::F64(v) => 8 * v.len(),
        })
        .sum();
    let mut out = Vec::with_capacity(8 + 4 + 8 + header.len() + 8 + data_len + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(header.len() as u64).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(data_len as u64).to_le_bytes());
    for (_, a) in arrays {
        match a {
            Array::F32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Array::F64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        }
    }
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = File::create(&tmp)?;
        if stall_here(path) {
            // Test hook: half the bytes on disk, then wait to be killed (see `stall_here`).
            f.write_all(&bytes[..bytes.len() / 2])?;
            f.sync_all()?;
            eprintln!(
                "failpoint: stalled writing {} after {} of {} bytes",
                tmp.display(),
                bytes.len() / 2,
                bytes.len()
            );
            loop {
                std::thread::sleep(std::time::Duration::from_secs(1));
            }
        }
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)?;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Fault injection for the kill tests: with `SLOSH_FAILPOINT_STALL_WRITE=NAME:K` in the
/// environment, the K-th atomic write (counting from 1) of a file called NAME in this process
/// writes half its bytes to `NAME.tmp`, says so on stderr and then blocks, so a test can kill the
/// process in the middle of writing that file. Unset, it costs one environment lookup per write.
fn stall_here(path: &Path) -> bool {
    use std::sync::atomic::{AtomicU64, Ordering};
    static WRITES: AtomicU64 = AtomicU64::new(0);
    let Some(spec) = std::env::var_os("SLOSH_FAILPOINT_STALL_WRITE") else {
        return false;
    };
    let spec = spec.to_string_lossy();
    let Some((name, k)) = spec.rsplit_once(':') else {
        return false;
    };
    if path.file_name().and_then(|n| n.to_str()) != Some(name) {
        return false;
    }
    let k: u64 = k.parse().unwrap_or(0);
    WRITES.fetch_add(1, Ordering::SeqCst) + 1 == k
}

/// Encodes and writes an archive atomically.
pub fn save(
    path: &Path,
    kind: &str,
    meta: &impl Serialize,
    arrays: &[(String, Array)],
) -> std::io::Result<()> {
    write_atomic(path, &encode(kind, meta, arrays))
}

fn take<'a>(
    bytes: &'a [u8],
    at: &mut usize,
    n: usize,
    path: &Path,
    what: &str,
) -> Result<&'a [u8], CheckpointError> {
    let end = at.checked_add(n).filter(|&e| e <= bytes.len()).ok_or_else(|| {
        err(
            path,
            format!(
                "truncated: {what} needs {n} bytes at offset {at}, the file has {}",
                bytes.len()
            ),
        )
    })?;
    let s = &bytes[*at..end];
    *at = end;
    Ok(s)
}

/// Decodes bytes read from `path` (named in errors), expecting an archive of `kind`.
pub fn decode(path: &Path, bytes: &[u8], kind: &str) -> Result<Archive, CheckpointError> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(err(path, "not a slosh checkpoint (bad magic bytes)"));
    }
    let mut at = 8;
    let version =
        u32::from_le_bytes(take(bytes, &mut at, 4, path, "format version")?.try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(err(
            path,
            format!("format version {version}, this slosh reads version {FORMAT_VERSION}"),
        ));
    }
    let header_len =
        u64::from_le_bytes(take(bytes, &mut at, 8, path, "header length")?.try_into().unwrap());
    let header_bytes = take(bytes, &mut at, header_len as usize, path, "header")?;
    let data_len =
        u64::from_le_bytes(take(bytes, &mut at, 8, path, "data length")?.try_into().unwrap());
    let data = take(bytes, &mut at, data_len as usize, path, "array data")?;
    let body_end = at;
    let stored = u32::from_le_bytes(take(bytes, &mut at, 4, path, "checksum")?.try_into().unwrap());
    if at != bytes.len() {
        return Err(err(path, format!("{} unexpected bytes after the checksum", bytes.len() - at)));
    }
    let actual = crc32fast::hash(&bytes[..body_end]);
    if actual != stored {
        return Err(err(path, format!("checksum mismatch (stored {stored:08x}, computed {actual:08x}): the file is corrupted")));
    }
    let header: Header =
        serde_json::from_slice(header_bytes).map_err(|e| err(path, format!("header: {e}")))?;
    if header.kind != kind {
        return Err(err(path, format!("holds a {:?}, expected a {kind:?}", header.kind)));
    }
    let mut arrays = Vec::with_capacity(header.arrays.len());
    let mut offset = 0usize;
    for a in &header.arrays {
        let width = match a.dtype.as_str() {
            "f32" => 4,
            "f64" => 8,
            other => return Err(err(path, format!("array {:?}: unknown dtype {other:?}", a.name))),
        };
        let n = a.len.checked_mul(width).ok_or_else(|| err(path, "array length overflows"))?;
        let chunk = data.get(offset..offset + n).ok_or_else(|| {
            err(path, format!("array {:?} runs past the data ({} bytes)", a.name, data.len()))
        })?;
        offset += n;
        let array = if width == 4 {
            Array::F32(
                chunk.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect(),
            )
        } else {
            Array::F64(
                chunk.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect(),
            )
        };
        arrays.push((a.name.clone(), array));
    }
    if offset != data.len() {
        return Err(err(
            path,
            format!("{} data bytes not described by the header", data.len() - offset),
        ));
    }
    Ok(Archive { path: path.to_path_buf(), meta: header.meta, arrays })
}

/// Reads and checks an archive of `kind` from `path`.
pub fn load(path: &Path, kind: &str) -> Result<Archive, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|e| err(path, format!("cannot read: {e}")))?;
    decode(path, &bytes, kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let arrays = vec![
            ("a".to_string(), Array::F32(vec![1.0, -2.5, 3.25])),
            ("b".to_string(), Array::F64(vec![std::f64::consts::PI])),
        ];
        encode("test", &serde_json::json!({"round": 3}), &arrays)
    }

    #[test]
    fn round_trip_keeps_every_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.ckpt");
        write_atomic(&path, &sample()).unwrap();
        assert!(!dir.path().join("x.ckpt.tmp").exists());
        let a = load(&path, "test").unwrap();
        assert_eq!(a.f32("a", 3).unwrap(), &[1.0, -2.5, 3.25]);
        assert_eq!(a.f64("b", 1).unwrap(), &[std::f64::consts::PI]);
        assert_eq!(a.meta["round"], 3);
        assert!(a.f32("a", 4).unwrap_err().to_string().contains("expected 4"));
    }

    #[test]
    fn truncated_corrupted_foreign_and_other_kinds_are_refused_with_file_and_reason() {
        let p = Path::new("/some/run/checkpoint.ckpt");
        let good = sample();
        let cases: Vec<(Vec<u8>, &str, &str)> = vec![
            (good[..good.len() - 7].to_vec(), "test", "truncated"),
            (good[..5].to_vec(), "test", "bad magic"),
            (b"PK\x03\x04 a zip file, say".to_vec(), "test", "bad magic"),
            (
                {
                    let mut b = good.clone();
                    let k = b.len() - 10;
                    b[k] ^= 0x40;
                    b
                },
                "test",
                "checksum mismatch",
            ),
            (
                {
                    let mut b = good.clone();
                    b[8] = 9;
                    b
                },
                "test",
                "format version 9",
            ),
            (good.clone(), "policy", "expected a \"policy\""),
            (
                {
                    let mut b = good.clone();
                    b.push(0);
                    b
                },
                "test",
                "unexpected bytes",
            ),
        ];
        for (bytes, kind, reason) in cases {
            let e = decode(p, &bytes, kind).unwrap_err().to_string();
            assert!(e.starts_with("/some/run/checkpoint.ckpt: "), "{e}");
            assert!(e.contains(reason), "expected {reason:?} in {e:?}");
        }
        let e = load(Path::new("/nonexistent/x.ckpt"), "test").unwrap_err().to_string();
        assert!(e.contains("/nonexistent/x.ckpt") && e.contains("cannot read"), "{e}");
    }
}
