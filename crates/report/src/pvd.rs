//! ParaView collection files (`.pvd`): time series of `.vtu` files.

use std::io::Write;
use std::path::Path;

use crate::{write_atomically, ReportError};

/// Write a ParaView collection: one `DataSet` per entry `(time, file)`, where `file` is the
/// path of a `.vtu` relative to the folder of the `.pvd`. Time is in the caller's unit
/// (blockfrac uses seconds) and must be finite; entries are written in the order given
/// (ParaView sorts them by time).
pub fn write_pvd(path: &Path, entries: &[(f64, &str)]) -> Result<(), ReportError> {
    for (k, (t, file)) in entries.iter().enumerate() {
        let invalid = |reason: String| ReportError::Invalid {
            path: path.display().to_string(),
            reason,
        };
        if !t.is_finite() {
            return Err(invalid(format!(
                "entry {k} (`{file}`): time {t} is not finite"
            )));
        }
        if file.is_empty() {
            return Err(invalid(format!("entry {k}: the file name is empty")));
        }
    }
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
         <Collection>\n",
    );
    for (t, file) in entries {
        s.push_str(&format!(
            "    <DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            escape_attr(file)
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    write_atomically(path, |w: &mut dyn Write| {
        w.write_all(s.as_bytes()).map_err(|source| ReportError::Io {
            path: path.display().to_string(),
            source,
        })
    })
}

/// Escape a string for an XML attribute value in double quotes.
fn escape_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}
