//! Atomic file writing: a temporary file in the same folder, then a rename.

use std::io::Write;
use std::path::Path;

use crate::ReportError;

/// Write a file atomically: `fill` writes the content into a temporary file in the same
/// folder as `path`, which is then synced and renamed to `path`. On any error the
/// temporary file is removed and `path` is left as it was
/// (see [`blockfrac_mesh::atomic::write_atomically`]).
pub fn write_atomically<F>(path: &Path, fill: F) -> Result<(), ReportError>
where
    F: FnOnce(&mut dyn Write) -> Result<(), ReportError>,
{
    blockfrac_mesh::atomic::write_atomically(path, fill, |source| ReportError::Io {
        path: path.display().to_string(),
        source,
    })
}
