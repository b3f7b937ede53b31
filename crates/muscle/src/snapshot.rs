//! A small, explicit byte format for the dynamic state of a [`crate::simulation::Simulation`]
//! (the FMU's `fmi2SerializeFMUstate`).
//!
//! Never a memory copy: every field is written in a fixed order as little-endian `f64`,
//! `u64` or a tag byte, behind a magic word and a format version, and every length is
//! checked on reading. The configuration (parameters, curves, tolerances of the model) is
//! not part of the snapshot: a snapshot is restored into a simulation built from the same
//! configuration, and the reader checks the structural sizes (state and quadrature
//! lengths) so that a snapshot of a different structure is an error, not garbage.
//!
//! ```text
//! snapshot := MAGIC (4 bytes "MSIM") VERSION (u8) n_state (u64) n_quad (u64)
//!             method (u8) running method (u8) integrator fields ... chain fields ...
//! ```

use crate::{Error, Result};

/// First bytes of every snapshot.
pub const MAGIC: &[u8; 4] = b"MSIM";
/// Version of the snapshot layout; bump on any change of the field order.
pub const VERSION: u8 = 2;

/// Appends fields to a byte buffer.
#[derive(Debug)]
pub struct Writer<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> Writer<'a> {
    /// A writer appending to `out`.
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        Writer { out }
    }
    /// One `f64` (little endian, bit exact).
    pub fn f64(&mut self, v: f64) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    /// One `u64`.
    pub fn u64(&mut self, v: u64) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    /// One byte.
    pub fn u8(&mut self, v: u8) {
        self.out.push(v);
    }
    /// A boolean as one byte (0 or 1).
    pub fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    /// A slice of `f64`, preceded by its length.
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
    /// Raw bytes (for the magic word).
    pub fn bytes(&mut self, b: &[u8]) {
        self.out.extend_from_slice(b);
    }
}

/// Reads fields back, failing cleanly on truncation or a malformed value.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(corrupt(format!(
                "truncated while reading {what} (need {n} bytes at offset {}, have {})",
                self.pos,
                self.bytes.len()
            ))),
        }
    }

    /// One `f64`.
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }
    /// One `u64`.
    pub fn u64(&mut self, what: &str) -> Result<u64> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    /// One byte.
    pub fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.take(1, what)?[0])
    }
    /// A boolean (must be 0 or 1).
    pub fn bool(&mut self, what: &str) -> Result<bool> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(corrupt(format!("{what}: invalid boolean byte {b}"))),
        }
    }
    /// A length-prefixed `f64` slice that must have exactly `len` entries, into `dst`.
    pub fn f64s_into(&mut self, dst: &mut [f64], what: &str) -> Result<()> {
        let n = self.u64(what)?;
        if n != dst.len() as u64 {
            return Err(corrupt(format!(
                "{what}: length {n} does not match this simulation's {}",
                dst.len()
            )));
        }
        for d in dst.iter_mut() {
            *d = self.f64(what)?;
        }
        Ok(())
    }
    /// Checks the magic word and version.
    pub fn header(&mut self) -> Result<()> {
        let m = self.take(4, "magic")?;
        if m != MAGIC {
            return Err(corrupt(
                "not a muscle simulation snapshot (bad magic)".into(),
            ));
        }
        let v = self.u8("version")?;
        if v != VERSION {
            return Err(corrupt(format!(
                "snapshot version {v} is not supported (this library reads version {VERSION})"
            )));
        }
        Ok(())
    }
    /// Fails unless every byte was consumed.
    pub fn finish(&self) -> Result<()> {
        if self.pos != self.bytes.len() {
            return Err(corrupt(format!(
                "{} trailing bytes after the snapshot",
                self.bytes.len() - self.pos
            )));
        }
        Ok(())
    }
}

/// The error of a malformed snapshot.
pub fn corrupt(message: String) -> Error {
    Error::Simulation(format!("invalid simulation snapshot: {message}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut buf = Vec::new();
        let mut w = Writer::new(&mut buf);
        w.bytes(MAGIC);
        w.u8(VERSION);
        w.f64(-0.0);
        w.f64s(&[1.5, f64::MIN_POSITIVE]);
        w.bool(true);
        let mut r = Reader::new(&buf);
        r.header().unwrap();
        assert_eq!(r.f64("x").unwrap().to_bits(), (-0.0f64).to_bits());
        let mut v = [0.0; 2];
        r.f64s_into(&mut v, "v").unwrap();
        assert_eq!(v, [1.5, f64::MIN_POSITIVE]);
        assert!(r.bool("b").unwrap());
        r.finish().unwrap();
        for cut in 0..buf.len() {
            let mut r = Reader::new(&buf[..cut]);
            let res = r.header().and_then(|_| {
                r.f64("x")?;
                r.f64s_into(&mut v, "v")?;
                r.bool("b")?;
                r.finish()
            });
            assert!(res.is_err(), "cut at {cut} accepted");
        }
        let mut wrong = [0.0; 3];
        let mut r = Reader::new(&buf);
        r.header().unwrap();
        r.f64("x").unwrap();
        assert!(r.f64s_into(&mut wrong, "v").is_err());
    }
}
