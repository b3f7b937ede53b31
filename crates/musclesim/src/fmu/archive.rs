//! Unpacking an `.fmu` (a zip archive) into a cache directory.
//!
//! The directory is keyed by a hash of the archive's bytes, so an FMU that is rebuilt gets a
//! fresh directory, and several processes (or parallel tests) that open the same FMU share
//! one. Extraction goes to a private directory first and is renamed into place, so nobody
//! sees a half-written tree.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// 64-bit FNV-1a.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The root of the unpack cache (`$MUSCLESIM_CACHE` or `<tmp>/musclesim-cache`).
pub fn cache_root() -> PathBuf {
    std::env::var_os("MUSCLESIM_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("musclesim-cache"))
}

/// Unpack `fmu` (once) into [`cache_root`] and return the directory that holds
/// `modelDescription.xml`.
pub fn unpack(fmu: &Path) -> Result<PathBuf> {
    unpack_in(fmu, &cache_root())
}

/// Unpack `fmu` (once) below `root` and return the directory that holds
/// `modelDescription.xml`.
pub fn unpack_in(fmu: &Path, root: &Path) -> Result<PathBuf> {
    let bytes = std::fs::read(fmu).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            Error::MissingFmu(fmu.to_owned())
        } else {
            Error::io(fmu, e)
        }
    })?;
    let stem = fmu
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("fmu")
        .to_owned();
    let dir = root.join(format!("{stem}-{:016x}", fnv1a64(&bytes)));
    if dir.join("modelDescription.xml").is_file() {
        return Ok(dir);
    }
    let archive_err = |msg: String| Error::Archive {
        path: fmu.to_owned(),
        msg,
    };
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&bytes))
        .map_err(|e| archive_err(e.to_string()))?;
    std::fs::create_dir_all(root).map_err(|e| Error::io(root, e))?;
    // Private to this call: several threads of one process may unpack the same FMU at once.
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = root.join(format!(
        ".{stem}-{:016x}.{}.{}.tmp",
        fnv1a64(&bytes),
        std::process::id(),
        COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&tmp);
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| archive_err(e.to_string()))?;
        let Some(rel) = entry.enclosed_name() else {
            return Err(archive_err(format!(
                "entry '{}' escapes the archive",
                entry.name().unwrap_or_default()
            )));
        };
        let out = tmp.join(rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            continue;
        }
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        let mut data = Vec::with_capacity(entry.size() as usize);
        entry
            .read_to_end(&mut data)
            .map_err(|e| archive_err(format!("entry {i}: {e}")))?;
        std::fs::write(&out, &data).map_err(|e| Error::io(&out, e))?;
    }
    if !tmp.join("modelDescription.xml").is_file() {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(archive_err(
            "no modelDescription.xml at the top level".into(),
        ));
    }
    match std::fs::rename(&tmp, &dir) {
        Ok(()) => Ok(dir),
        Err(_) if dir.join("modelDescription.xml").is_file() => {
            // Another process won the race; its copy has the same bytes.
            let _ = std::fs::remove_dir_all(&tmp);
            Ok(dir)
        }
        Err(e) => Err(Error::io(&dir, e)),
    }
}
