//! Checkpoint files of coupled runs: a framed binary file that is written atomically and read
//! back only whole and unchanged.
//!
//! Layout: the 8-byte magic `QSCKPT` + format version (u16, little-endian), the payload's
//! length (u64) and its CRC-32 (u32), then the payload: the state in postcard's encoding,
//! which keeps every `f64` bit for bit (NaN and infinities included, which JSON cannot hold).
//! A file shorter than its stated length is refused as truncated, one whose payload does not
//! match its CRC as damaged, one of another magic or version by name; none is ever decoded.
//!
//! Writing goes to `NAME.tmp`, is flushed and synced, the present file is kept as
//! `NAME.prev` (a second name renamed over the old `.prev`), and the new one is renamed into
//! place (then the folder synced): every step replaces its target atomically, so a process
//! killed at any instant leaves a complete checkpoint at `NAME`, and a damaged one leaves the
//! one before it ([`read_latest`]).

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::Write;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 6] = b"QSCKPT";
/// The format version of the frame and its payload's layout.
pub const VERSION: u16 = 1;
const HEADER: usize = 6 + 2 + 8 + 4;

/// A checkpoint that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum FramedError {
    #[error("checkpoint {path}: {reason}")]
    Access { path: String, reason: String },
    #[error(
        "checkpoint {path} is truncated: {have} bytes of {want} (the run was stopped while writing it, or the file was cut)"
    )]
    Truncated {
        path: String,
        have: usize,
        want: usize,
    },
    #[error(
        "checkpoint {path} is damaged: its checksum is {found:08x}, its content's {computed:08x}"
    )]
    Damaged {
        path: String,
        found: u32,
        computed: u32,
    },
    #[error("{path} is not a quicksand checkpoint of format {VERSION}: {what}")]
    Foreign { path: String, what: String },
    #[error("checkpoint {path}: its content does not decode: {reason}")]
    Decode { path: String, reason: String },
}

fn access(path: &Path, e: impl std::fmt::Display) -> FramedError {
    FramedError::Access {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The file beside `path` that holds the checkpoint before it.
pub fn previous(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".prev");
    path.with_file_name(name)
}

/// Writes `value` to `path` atomically, keeping the file it replaces as [`previous`].
pub fn write<T: Serialize>(path: &Path, value: &T) -> Result<(), FramedError> {
    let payload = postcard::to_allocvec(value).map_err(|e| access(path, e))?;
    let mut bytes = Vec::with_capacity(HEADER + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    let mut tmp_name = path.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    let mut f = std::fs::File::create(&tmp).map_err(|e| access(&tmp, e))?;
    f.write_all(&bytes)
        .and_then(|_| f.flush())
        .and_then(|_| f.sync_all())
        .map_err(|e| access(&tmp, e))?;
    drop(f);
    if path.exists() {
        // The present file becomes the previous one through a second name and a rename, so
        // that `path` never goes missing: each rename replaces its target atomically.
        let prev = previous(path);
        let mut link = prev.file_name().unwrap_or_default().to_os_string();
        link.push(".tmp");
        let link = prev.with_file_name(link);
        let _ = std::fs::remove_file(&link);
        if std::fs::hard_link(path, &link).is_err() {
            std::fs::copy(path, &link).map_err(|e| access(&link, e))?;
        }
        std::fs::rename(&link, &prev).map_err(|e| access(&prev, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| access(path, e))?;
    // The renames reach the disk with the folder's entry.
    if let Some(Ok(d)) = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map(std::fs::File::open)
    {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Reads the checkpoint at `path`, refusing it unless it is whole, unchanged and of this
/// format (module doc).
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<T, FramedError> {
    let bytes = std::fs::read(path).map_err(|e| access(path, e))?;
    let p = || path.display().to_string();
    if bytes.len() < HEADER {
        if !bytes.starts_with(&MAGIC[..bytes.len().min(MAGIC.len())]) {
            return Err(FramedError::Foreign {
                path: p(),
                what: "it does not start with the checkpoint magic".into(),
            });
        }
        return Err(FramedError::Truncated {
            path: p(),
            have: bytes.len(),
            want: HEADER,
        });
    }
    if &bytes[..6] != MAGIC {
        return Err(FramedError::Foreign {
            path: p(),
            what: "it does not start with the checkpoint magic".into(),
        });
    }
    let version = u16::from_le_bytes([bytes[6], bytes[7]]);
    if version != VERSION {
        return Err(FramedError::Foreign {
            path: p(),
            what: format!("it is of format {version}"),
        });
    }
    let len = u64::from_le_bytes(bytes[8..16].try_into().expect("8 bytes")) as usize;
    let found = u32::from_le_bytes(bytes[16..20].try_into().expect("4 bytes"));
    let want = HEADER.saturating_add(len);
    if bytes.len() != want {
        return Err(FramedError::Truncated {
            path: p(),
            have: bytes.len(),
            want,
        });
    }
    let payload = &bytes[HEADER..];
    let computed = crc32fast::hash(payload);
    if computed != found {
        return Err(FramedError::Damaged {
            path: p(),
            found,
            computed,
        });
    }
    postcard::from_bytes(payload).map_err(|e| FramedError::Decode {
        path: p(),
        reason: e.to_string(),
    })
}

/// The checkpoint at `path`, or, if it cannot be read, the one before it ([`previous`]),
/// with the reason the newer one was refused; the error of `path` if neither reads.
pub fn read_latest<T: DeserializeOwned>(path: &Path) -> Result<(T, Option<String>), FramedError> {
    match read(path) {
        Ok(v) => Ok((v, None)),
        Err(first) => match read(&previous(path)) {
            Ok(v) => Ok((v, Some(first.to_string()))),
            Err(_) => Err(first),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("quicksand-framed-{name}"));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_value_comes_back_bit_for_bit_with_nan_and_infinities() {
        let d = dir("roundtrip");
        let path = d.join("c.bin");
        let v = vec![1.5, f64::NAN, f64::INFINITY, -0.0, f64::MIN_POSITIVE];
        write(&path, &v).unwrap();
        let back: Vec<f64> = read(&path).unwrap();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_truncated_or_flipped_checkpoint_is_refused_and_the_previous_one_is_read() {
        let d = dir("damage");
        let path = d.join("c.bin");
        write(&path, &vec![1u64, 2, 3]).unwrap();
        write(&path, &vec![4u64, 5, 6]).unwrap();
        let good = std::fs::read(&path).unwrap();
        // Truncated: every length short of the whole is refused.
        for cut in [0, 5, HEADER - 1, HEADER, good.len() - 1] {
            std::fs::write(&path, &good[..cut]).unwrap();
            let e = read::<Vec<u64>>(&path).unwrap_err();
            assert!(
                matches!(
                    e,
                    FramedError::Truncated { .. } | FramedError::Foreign { .. }
                ),
                "cut at {cut}: {e}"
            );
            // The previous checkpoint is used instead, and the reason given.
            let (v, why) = read_latest::<Vec<u64>>(&path).unwrap();
            assert_eq!(v, vec![1, 2, 3]);
            assert!(why.is_some());
        }
        // One flipped bit anywhere in the payload is caught by the CRC.
        for byte in HEADER..good.len() {
            let mut bad = good.clone();
            bad[byte] ^= 1 << (byte % 8);
            std::fs::write(&path, &bad).unwrap();
            let e = read::<Vec<u64>>(&path).unwrap_err();
            assert!(matches!(e, FramedError::Damaged { .. }), "byte {byte}: {e}");
            assert!(e.to_string().contains("damaged"), "{e}");
        }
        // A flipped length or version is refused too, never decoded.
        let mut bad = good.clone();
        bad[8] ^= 1;
        std::fs::write(&path, &bad).unwrap();
        assert!(matches!(
            read::<Vec<u64>>(&path).unwrap_err(),
            FramedError::Truncated { .. }
        ));
        let mut bad = good.clone();
        bad[6] ^= 2;
        std::fs::write(&path, &bad).unwrap();
        let e = read::<Vec<u64>>(&path).unwrap_err();
        assert!(e.to_string().contains("of format 3"), "{e}");
        // Neither readable: the newer one's error.
        std::fs::write(previous(&path), b"QS").unwrap();
        assert!(read_latest::<Vec<u64>>(&path).is_err());
    }
}
