//! Atomic file writing: a temporary file in the same folder, then a rename, so that a
//! failed write never leaves a half-written file under the final name. Used by every
//! writer of blockfrac (this crate is the bottom of the dependency graph).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write a file atomically: `fill` writes the content into a temporary file in the same
/// folder as `path` (so that the rename stays on one file system), which is then flushed,
/// synced and renamed to `path`. On any error the temporary file is removed and `path` is
/// left as it was. I/O errors are turned into the caller's error type by `io`.
pub fn write_atomically<E, F, I>(path: &Path, fill: F, io: I) -> Result<(), E>
where
    F: FnOnce(&mut dyn Write) -> Result<(), E>,
    I: Fn(std::io::Error) -> E,
{
    let tmp = temporary_path(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(&io)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(&io)?;
        std::fs::rename(&tmp, path).map_err(&io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `dir/.name.tmp-<pid>-<n>` beside `path`.
fn temporary_path(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()))
}
