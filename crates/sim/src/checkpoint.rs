//! The byte codec of checkpoints (issue 9): the simulation state written so that a run
//! resumed from it continues exactly as the uninterrupted run would have.
//!
//! A checkpoint holds numbers bit for bit (every `f64` as its 8 little-endian bytes), so
//! a resumed run reproduces the uninterrupted one to the last bit. The format is a flat
//! sequence of fields in a fixed order, each vector prefixed with its length; the reader
//! names the field that is truncated, malformed or of the wrong length, so a damaged or
//! foreign file is refused with a message rather than read into a wrong state. The file
//! framing (magic, version, case identity) belongs to the writer of the file (the CLI's
//! `run`); this module only encodes and decodes fields.

/// A checkpoint that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The data ended inside a field.
    #[error("checkpoint: truncated in {0}")]
    Truncated(&'static str),
    /// A field has a value no writer produces.
    #[error("checkpoint: {what}: {reason}")]
    Invalid {
        /// The field.
        what: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// A vector's length does not match the model it is read into.
    #[error("checkpoint: {what} has {found} entries, the model has {expected} (a checkpoint of another model?)")]
    Length {
        /// The field.
        what: &'static str,
        /// Entries in the checkpoint.
        found: usize,
        /// Entries the model needs.
        expected: usize,
    },
}

/// Appends fields to a byte buffer.
#[derive(Debug, Default)]
pub struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    /// An empty buffer.
    pub fn new() -> Writer {
        Writer::default()
    }

    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    /// Raw bytes (no length prefix).
    pub fn raw(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }

    /// An unsigned integer (8 bytes).
    pub fn u64(&mut self, x: u64) {
        self.raw(&x.to_le_bytes());
    }

    /// A `usize`, as a `u64`.
    pub fn usize(&mut self, x: usize) {
        self.u64(x as u64);
    }

    /// A float, bit for bit.
    pub fn f64(&mut self, x: f64) {
        self.raw(&x.to_le_bytes());
    }

    /// A flag (one byte, 0 or 1).
    pub fn bool(&mut self, x: bool) {
        self.buf.push(u8::from(x));
    }

    /// A length-prefixed vector of floats.
    pub fn f64s(&mut self, xs: &[f64]) {
        self.usize(xs.len());
        for &x in xs {
            self.f64(x);
        }
    }

    /// A length-prefixed vector of flags.
    pub fn bools(&mut self, xs: &[bool]) {
        self.usize(xs.len());
        for &x in xs {
            self.bool(x);
        }
    }

    /// A length-prefixed UTF-8 string.
    pub fn str(&mut self, s: &str) {
        self.usize(s.len());
        self.raw(s.as_bytes());
    }
}

/// Reads fields back in the order they were written.
#[derive(Debug)]
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// Bytes read so far.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// Read from `buf`.
    pub fn new(buf: &'a [u8]) -> Reader<'a> {
        Reader { buf, pos: 0 }
    }

    /// `n` raw bytes of field `what`.
    pub fn raw(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], CheckpointError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or(CheckpointError::Truncated(what))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    /// An unsigned integer.
    pub fn u64(&mut self, what: &'static str) -> Result<u64, CheckpointError> {
        let b = self.raw(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    /// A `usize` that fits in memory (a length or a count).
    pub fn usize(&mut self, what: &'static str) -> Result<usize, CheckpointError> {
        let x = self.u64(what)?;
        usize::try_from(x).map_err(|_| CheckpointError::Invalid {
            what,
            reason: format!("{x} does not fit in memory"),
        })
    }

    /// A float.
    pub fn f64(&mut self, what: &'static str) -> Result<f64, CheckpointError> {
        let b = self.raw(8, what)?;
        Ok(f64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    /// A flag.
    pub fn bool(&mut self, what: &'static str) -> Result<bool, CheckpointError> {
        match self.raw(1, what)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(CheckpointError::Invalid {
                what,
                reason: format!("flag byte {b}"),
            }),
        }
    }

    /// A vector's length, which must leave at least `len * item` bytes to read (so a
    /// corrupt length fails as truncated instead of allocating without bound).
    fn len(&mut self, item: usize, what: &'static str) -> Result<usize, CheckpointError> {
        let n = self.usize(what)?;
        if n.checked_mul(item)
            .is_none_or(|b| b > self.buf.len() - self.pos)
        {
            return Err(CheckpointError::Truncated(what));
        }
        Ok(n)
    }

    /// A vector of floats of any length.
    pub fn f64s(&mut self, what: &'static str) -> Result<Vec<f64>, CheckpointError> {
        let n = self.len(8, what)?;
        (0..n).map(|_| self.f64(what)).collect()
    }

    /// A vector of flags of any length.
    pub fn bools(&mut self, what: &'static str) -> Result<Vec<bool>, CheckpointError> {
        let n = self.len(1, what)?;
        (0..n).map(|_| self.bool(what)).collect()
    }

    /// A string.
    pub fn str(&mut self, what: &'static str) -> Result<String, CheckpointError> {
        let n = self.len(1, what)?;
        let b = self.raw(n, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| CheckpointError::Invalid {
            what,
            reason: "not UTF-8".into(),
        })
    }

    /// Whether every byte has been read.
    pub fn is_done(&self) -> bool {
        self.pos == self.buf.len()
    }

    /// Fail unless every byte has been read (trailing bytes: a checkpoint of another
    /// version or a damaged file).
    pub fn finish(&self) -> Result<(), CheckpointError> {
        if self.is_done() {
            Ok(())
        } else {
            Err(CheckpointError::Invalid {
                what: "end of file",
                reason: format!("{} bytes left over", self.buf.len() - self.pos),
            })
        }
    }
}

/// Fail unless `v` has `expected` entries.
pub fn check_len<T>(v: &[T], expected: usize, what: &'static str) -> Result<(), CheckpointError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(CheckpointError::Length {
            what,
            found: v.len(),
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_read_back_bit_for_bit() {
        let mut w = Writer::new();
        let xs = [0.1 + 0.2, -0.0, f64::MIN_POSITIVE / 3.0, 1e300, f64::NAN];
        w.f64s(&xs);
        w.bools(&[true, false, true]);
        w.str("cycle 1: injection");
        w.u64(u64::MAX);
        let b = w.into_bytes();
        let mut r = Reader::new(&b);
        let ys = r.f64s("xs").unwrap();
        assert_eq!(ys.len(), xs.len());
        for (x, y) in xs.iter().zip(&ys) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        assert_eq!(r.bools("flags").unwrap(), vec![true, false, true]);
        assert_eq!(r.str("name").unwrap(), "cycle 1: injection");
        assert_eq!(r.u64("count").unwrap(), u64::MAX);
        r.finish().unwrap();
    }

    #[test]
    fn a_damaged_checkpoint_names_the_field() {
        let mut w = Writer::new();
        w.f64s(&[1.0, 2.0, 3.0]);
        let mut b = w.into_bytes();
        b.truncate(b.len() - 3);
        let e = Reader::new(&b).f64s("displacements").unwrap_err();
        assert_eq!(e.to_string(), "checkpoint: truncated in displacements");
        // A length far beyond the data is refused before any allocation.
        let mut w = Writer::new();
        w.u64(u64::MAX / 2);
        let b = w.into_bytes();
        let e = Reader::new(&b).f64s("pressures").unwrap_err();
        assert!(matches!(e, CheckpointError::Truncated("pressures")), "{e}");
        let e = Reader::new(&[7]).bool("open").unwrap_err();
        assert!(e.to_string().contains("flag byte 7"), "{e}");
        let r = Reader::new(&[0, 0]);
        assert!(r
            .finish()
            .unwrap_err()
            .to_string()
            .contains("2 bytes left over"));
        let e = check_len(&[1, 2], 3, "joint states").unwrap_err();
        assert!(e
            .to_string()
            .contains("joint states has 2 entries, the model has 3"));
    }
}
