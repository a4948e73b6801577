//! A run folder's checkpoint, `checkpoint.bin` (`blockfrac run --resume DIR`).
//!
//! Layout: the magic line `blockfrac checkpoint`, the format version, the case it is a
//! run of (its absolute path, or empty for the embedded reference case, and the FNV-1a
//! hash of its text), then the run's own state (`run::RunState`) and the coupled
//! model's (`Coupled::checkpoint`), as `blockfrac_sim::checkpoint` encodes them: every
//! number bit for bit, so that the resumed run writes what the uninterrupted one would
//! have. The file is replaced atomically (temporary file, then rename): a run killed
//! while writing it keeps the previous one.

use std::path::{Path, PathBuf};

use blockfrac_sim::checkpoint::{CheckpointError, Reader, Writer};

use super::CliError;

/// The checkpoint's file name in a run folder.
pub const FILE: &str = "checkpoint.bin";

const MAGIC: &[u8] = b"blockfrac checkpoint\n";

/// Format version: a checkpoint of another version is refused (1: with the casing's
/// contact flags, before the casing became a bonded spring; 2: with the joints' active
/// set and the largest balance error, both derived from what is written now; 3: without
/// the volume balance's fluid from the rock; 4: without the coarse level's active set,
/// when the coarse level was refactored at every change of the grouping; 5: without the
/// closed broken joints' slip tractions and sliding stiffnesses; 6: with the joints'
/// traction offsets and shear stiffnesses only while slip is iterated, without the
/// cohesive joints; 7: without the sub-contacts' pressures and open sub-contacts; 8: with
/// the slip flag and the sliding stiffnesses of the Coulomb slip iteration, the traction
/// offsets of held and cohesive joints in one vector; 9: without the leak-off's opening
/// times, leaked volume and fracture faces; 10: with held joints tying their nodes in
/// the coarse level, without its held set).
const VERSION: u64 = 11;

/// Wall-clock time between checkpoints when `--checkpoint-every` is not given, s.
pub const DEFAULT_INTERVAL: f64 = 60.0;

/// The case a run folder is a run of.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseId {
    /// The case file, absolute (`None`: the embedded reference case).
    pub path: Option<PathBuf>,
    /// FNV-1a hash of the case text: a resume refuses a case file changed since.
    pub hash: u64,
}

impl CaseId {
    /// The identity of the case at `path` (`None`: the embedded case).
    pub fn of(path: Option<&Path>) -> Result<CaseId, CliError> {
        match path {
            None => Ok(CaseId {
                path: None,
                hash: fnv1a(blockfrac_case::REFERENCE_CASE_TOML.as_bytes()),
            }),
            Some(p) => {
                let text = std::fs::read(p)
                    .map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
                let abs = std::path::absolute(p)
                    .map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
                Ok(CaseId {
                    path: Some(abs),
                    hash: fnv1a(&text),
                })
            }
        }
    }
}

/// 64-bit FNV-1a.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The wall-clock interval between checkpoints, s, from `--checkpoint-every` ("30 s",
/// "5 min"; 0: after every step).
pub fn interval(text: Option<&str>) -> Result<f64, CliError> {
    let Some(t) = text else {
        return Ok(DEFAULT_INTERVAL);
    };
    let v = blockfrac_case::units::parse_as(t, blockfrac_case::units::Dimension::TIME)
        .map_err(|e| CliError::Input(format!("--checkpoint-every: {e}")))?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(CliError::Input(format!(
            "--checkpoint-every: {t} is negative"
        )))
    }
}

/// Write `dir`'s checkpoint: the header for `case`, then what `body` appends.
pub fn write(dir: &Path, case: &CaseId, body: impl FnOnce(&mut Writer)) -> Result<(), CliError> {
    let mut w = Writer::new();
    w.raw(MAGIC);
    w.u64(VERSION);
    w.str(
        &case
            .path
            .as_ref()
            .map_or(String::new(), |p| p.to_string_lossy().into_owned()),
    );
    w.u64(case.hash);
    body(&mut w);
    let bytes = w.into_bytes();
    let path = dir.join(FILE);
    let io = |e: std::io::Error| CliError::Failed(format!("{}: {e}", path.display()));
    blockfrac_mesh::atomic::write_atomically(&path, |f| f.write_all(&bytes).map_err(io), io)
}

/// The checkpoint of run folder `dir`: its case and its bytes (read the body from
/// [`Loaded::body`]).
pub struct Loaded {
    /// The case of the run.
    pub case: CaseId,
    bytes: Vec<u8>,
    body: usize,
}

impl Loaded {
    /// A reader at the start of the body.
    pub fn body(&self) -> Reader<'_> {
        Reader::new(&self.bytes[self.body..])
    }
}

/// A damaged checkpoint is an input error naming the file.
pub fn bad(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Input(format!("{}: {e}", path.display()))
}

/// Read `dir`'s checkpoint header. Refuses a folder without one, a file that is not a
/// checkpoint or of another version, and a run whose case file changed since.
pub fn load(dir: &Path) -> Result<Loaded, CliError> {
    let path = dir.join(FILE);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(CliError::Input(format!(
                "{}: no checkpoint to resume from (the run stopped before its first checkpoint, or it completed)",
                dir.display()
            )))
        }
        Err(e) => return Err(bad(&path, e)),
    };
    let mut r = Reader::new(&bytes);
    let header = (|| -> Result<CaseId, CheckpointError> {
        if r.raw(MAGIC.len(), "magic")? != MAGIC {
            return Err(CheckpointError::Invalid {
                what: "magic",
                reason: "not a blockfrac checkpoint".into(),
            });
        }
        let v = r.u64("version")?;
        if v != VERSION {
            return Err(CheckpointError::Invalid {
                what: "version",
                reason: format!("format {v}, this blockfrac reads {VERSION}"),
            });
        }
        let p = r.str("case path")?;
        let hash = r.u64("case hash")?;
        Ok(CaseId {
            path: (!p.is_empty()).then(|| PathBuf::from(p)),
            hash,
        })
    })()
    .map_err(|e| bad(&path, e))?;
    let now = CaseId::of(header.path.as_deref())?;
    if now.hash != header.hash {
        return Err(CliError::Input(format!(
            "{}: the case file changed since the checkpoint was written; a resumed run must be of the same case",
            header
                .path
                .as_ref()
                .map_or("the embedded case".into(), |p| p.display().to_string())
        )));
    }
    let body = r.position();
    Ok(Loaded {
        case: header,
        bytes,
        body,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_vectors() {
        // From the FNV reference test suite (Fowler, Noll, Vo).
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn the_interval_takes_units_and_refuses_other_dimensions() {
        assert_eq!(interval(None).unwrap(), DEFAULT_INTERVAL);
        assert_eq!(interval(Some("5 min")).unwrap(), 300.0);
        assert_eq!(interval(Some("0")).unwrap(), 0.0);
        let e = interval(Some("5 MPa")).unwrap_err().to_string();
        assert!(e.contains("--checkpoint-every"), "{e}");
        assert!(interval(Some("-1 s")).is_err());
    }
}
