//! Atomic file writes: a file is written beside its final path and renamed into place, so a reader
//! (or a run resumed after `kill -9`) never sees half a file.
//!
//! Kept by hand (two functions on `std::fs`): the `tempfile` crate would add a dependency for the
//! same rename.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` via a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_beside(path)?;
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Writes `rows` to `path` as CSV (the header is the row struct's field names), atomically.
pub fn write_csv_atomic<R: serde::Serialize>(path: &Path, rows: &[R]) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(std::io::Error::other)?;
    }
    let bytes = w.into_inner().map_err(|e| std::io::Error::other(e.to_string()))?;
    write_atomic(path, &bytes)
}

/// Creates the parent folder of `path` and returns `path` with `.tmp` appended: where a file is
/// written before it is renamed into place.
pub fn temp_beside(path: &Path) -> std::io::Result<PathBuf> {
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    Ok(PathBuf::from(tmp))
}
