//! The serialized FMU-state format, and byte helpers for models.
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `b"RSFMI2ST"` |
//! | 8 | 1 | format version (`FORMAT_VERSION`) |
//! | 9 | 8 | total length of the buffer in bytes (u64) |
//! | 17 | 8 | FNV-1a 64 hash of the model GUID (rejects another model's buffer) |
//! | 25 | 1 | state-machine phase |
//! | 26 | 8 | current time (f64) |
//! | 34 | 8 | start time (f64) |
//! | 42 | 1 | stop time defined (0/1) |
//! | 43 | 8 | stop time (f64) |
//! | 51 | 1 | terminate requested (0/1) |
//! | 52 | 8 | model payload length n (u64) |
//! | 60 | n | model payload ([`crate::Model::serialize_state`]) |
//! | 60+n | 8 | FNV-1a 64 checksum of bytes `0 .. 60+n` |
//!
//! Every field is checked on the way in; any mismatch (magic, version, length, GUID,
//! checksum, phase, trailing bytes) is an error, never undefined behaviour.

/// Magic bytes at the start of every serialized state.
pub const MAGIC: &[u8; 8] = b"RSFMI2ST";
/// Current format version.
pub const FORMAT_VERSION: u8 = 1;

/// Why a serialized state was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    /// The buffer is shorter than its content requires.
    #[error("serialized state is truncated: needed {needed} bytes at offset {offset}, {available} available")]
    Truncated {
        /// Offset of the read.
        offset: usize,
        /// Bytes needed.
        needed: usize,
        /// Bytes available from `offset`.
        available: usize,
    },
    /// Wrong magic bytes: not a serialized state of this glue.
    #[error("not a serialized FMU state (bad magic bytes)")]
    BadMagic,
    /// A format version this build does not read.
    #[error(
        "unsupported serialized state format version {0} (this FMU reads version {FORMAT_VERSION})"
    )]
    Version(u8),
    /// The recorded length differs from the buffer size.
    #[error("serialized state length mismatch: header says {header} bytes, buffer has {actual}")]
    Length {
        /// Length recorded in the header.
        header: u64,
        /// Size of the buffer handed over.
        actual: usize,
    },
    /// The state was written by another model (or another version of its variable table).
    #[error("serialized state belongs to another model (GUID hash mismatch)")]
    WrongModel,
    /// The checksum does not match: the buffer was modified.
    #[error("serialized state checksum mismatch (corrupted buffer)")]
    Checksum,
    /// A field has an impossible value.
    #[error("serialized state field '{0}' has an invalid value")]
    Invalid(&'static str),
    /// Bytes left over after the last field.
    #[error("serialized state has {0} unexpected trailing bytes")]
    Trailing(usize),
}

/// 64-bit FNV-1a hash (used for the GUID tag and the checksum; not cryptographic).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Appends fixed-layout little-endian values to a byte vector.
pub struct ByteWriter<'a> {
    out: &'a mut Vec<u8>,
}

impl<'a> ByteWriter<'a> {
    /// Writes into `out` (appending).
    pub fn new(out: &'a mut Vec<u8>) -> Self {
        ByteWriter { out }
    }
    /// Appends a byte.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.out.push(v);
        self
    }
    /// Appends a bool as one byte (0/1).
    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.u8(u8::from(v))
    }
    /// Appends a u32.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends an i32.
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends a u64.
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// Appends an f64 (its exact bit pattern).
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.out.extend_from_slice(&v.to_bits().to_le_bytes());
        self
    }
    /// Appends a length-prefixed byte string.
    pub fn bytes(&mut self, v: &[u8]) -> &mut Self {
        self.u64(v.len() as u64);
        self.out.extend_from_slice(v);
        self
    }
    /// Appends a length-prefixed UTF-8 string.
    pub fn str(&mut self, v: &str) -> &mut Self {
        self.bytes(v.as_bytes())
    }
    /// Appends a length-prefixed f64 slice.
    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
        self
    }
}

/// Reads what [`ByteWriter`] wrote, with bounds checks on every read.
pub struct ByteReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    /// Reads from `buf`, starting at offset 0.
    pub fn new(buf: &'a [u8]) -> Self {
        ByteReader { buf, pos: 0 }
    }
    /// Current offset.
    pub fn position(&self) -> usize {
        self.pos
    }
    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }
    /// Takes `n` raw bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], StateError> {
        if self.remaining() < n {
            return Err(StateError::Truncated {
                offset: self.pos,
                needed: n,
                available: self.remaining(),
            });
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], StateError> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    /// Reads a byte.
    pub fn u8(&mut self) -> Result<u8, StateError> {
        Ok(self.array::<1>()?[0])
    }
    /// Reads a bool written as 0/1 (anything else is invalid).
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(StateError::Invalid("bool")),
        }
    }
    /// Reads a u32.
    pub fn u32(&mut self) -> Result<u32, StateError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    /// Reads an i32.
    pub fn i32(&mut self) -> Result<i32, StateError> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    /// Reads a u64.
    pub fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    /// Reads an f64 (exact bit pattern).
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn len(&mut self, elem: usize) -> Result<usize, StateError> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| StateError::Invalid("length"))?;
        match n.checked_mul(elem) {
            Some(bytes) if bytes <= self.remaining() => Ok(n),
            _ => Err(StateError::Truncated {
                offset: self.pos,
                needed: n.saturating_mul(elem),
                available: self.remaining(),
            }),
        }
    }
    /// Reads a length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<&'a [u8], StateError> {
        let n = self.len(1)?;
        self.take(n)
    }
    /// Reads a length-prefixed UTF-8 string.
    pub fn str(&mut self) -> Result<&'a str, StateError> {
        std::str::from_utf8(self.bytes()?).map_err(|_| StateError::Invalid("string"))
    }
    /// Reads a length-prefixed f64 vector.
    pub fn f64s(&mut self) -> Result<Vec<f64>, StateError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    /// Checks that everything was read.
    pub fn finish(&self) -> Result<(), StateError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(StateError::Trailing(n)),
        }
    }
}

/// The glue-level fields stored with every state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// State-machine phase code.
    pub phase: u8,
    /// Current time.
    pub time: f64,
    /// Start time.
    pub start_time: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// Termination requested by the model.
    pub terminate_requested: bool,
}

const HEADER_LEN: usize = 8 + 1 + 8 + 8;

/// Writes a complete serialized state.
pub fn encode(guid: &str, env: &Envelope, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + 43 + payload.len() + 8);
    out.extend_from_slice(MAGIC);
    let mut w = ByteWriter::new(&mut out);
    w.u8(FORMAT_VERSION);
    w.u64(0); // total length, patched below
    w.u64(fnv1a64(guid.as_bytes()));
    w.u8(env.phase);
    w.f64(env.time);
    w.f64(env.start_time);
    w.bool(env.stop_time.is_some());
    w.f64(env.stop_time.unwrap_or(0.0));
    w.bool(env.terminate_requested);
    w.bytes(payload);
    let total = (out.len() + 8) as u64;
    out[9..17].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Checks and splits a serialized state into its envelope and the model payload.
pub fn decode<'a>(guid: &str, buf: &'a [u8]) -> Result<(Envelope, &'a [u8]), StateError> {
    let mut r = ByteReader::new(buf);
    if r.take(8)? != MAGIC {
        return Err(StateError::BadMagic);
    }
    let version = r.u8()?;
    if version != FORMAT_VERSION {
        return Err(StateError::Version(version));
    }
    let total = r.u64()?;
    if total != buf.len() as u64 {
        return Err(StateError::Length {
            header: total,
            actual: buf.len(),
        });
    }
    if r.u64()? != fnv1a64(guid.as_bytes()) {
        return Err(StateError::WrongModel);
    }
    // The length matches the header, so the checksum sits in the last 8 bytes.
    let body_len = buf.len().checked_sub(8).ok_or(StateError::Truncated {
        offset: 0,
        needed: 8,
        available: buf.len(),
    })?;
    let mut sum = [0u8; 8];
    sum.copy_from_slice(&buf[body_len..]);
    if u64::from_le_bytes(sum) != fnv1a64(&buf[..body_len]) {
        return Err(StateError::Checksum);
    }
    let mut r = ByteReader::new(&buf[..body_len]);
    r.take(HEADER_LEN)?;
    let phase = r.u8()?;
    let time = r.f64()?;
    let start_time = r.f64()?;
    let stop_defined = r.bool()?;
    let stop = r.f64()?;
    let terminate_requested = r.bool()?;
    let payload = r.bytes()?;
    r.finish()?;
    if !time.is_finite() || !start_time.is_finite() || (stop_defined && !stop.is_finite()) {
        return Err(StateError::Invalid("time"));
    }
    Ok((
        Envelope {
            phase,
            time,
            start_time,
            stop_time: stop_defined.then_some(stop),
            terminate_requested,
        },
        payload,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> Envelope {
        Envelope {
            phase: 3,
            time: 1.25,
            start_time: 0.0,
            stop_time: Some(10.0),
            terminate_requested: false,
        }
    }

    #[test]
    fn round_trip() {
        let buf = encode("{guid}", &env(), b"payload");
        let (e, p) = decode("{guid}", &buf).expect("decodes");
        assert_eq!(e, env());
        assert_eq!(p, b"payload");
    }

    #[test]
    fn rejects_every_truncation() {
        let buf = encode("{guid}", &env(), &[7u8; 40]);
        for n in 0..buf.len() {
            assert!(decode("{guid}", &buf[..n]).is_err(), "length {n} accepted");
        }
    }

    #[test]
    fn rejects_mismatches() {
        let buf = encode("{guid}", &env(), b"abc");
        assert_eq!(decode("{other}", &buf), Err(StateError::WrongModel));
        let mut b = buf.clone();
        b[0] ^= 1;
        assert_eq!(decode("{guid}", &b), Err(StateError::BadMagic));
        let mut b = buf.clone();
        b[8] = 99;
        assert_eq!(decode("{guid}", &b), Err(StateError::Version(99)));
        let mut b = buf.clone();
        b.push(0);
        assert!(matches!(
            decode("{guid}", &b),
            Err(StateError::Length { .. })
        ));
        // flip every payload/body byte: always rejected (checksum or field check)
        for i in 25..buf.len() {
            let mut b = buf.clone();
            b[i] ^= 0x40;
            assert!(decode("{guid}", &b).is_err(), "flip at {i} accepted");
        }
    }

    #[test]
    fn reader_bounds() {
        let mut v = Vec::new();
        ByteWriter::new(&mut v).f64s(&[1.0, 2.0]).str("hi").i32(-3);
        let mut r = ByteReader::new(&v);
        assert_eq!(r.f64s(), Ok(vec![1.0, 2.0]));
        assert_eq!(r.str(), Ok("hi"));
        assert_eq!(r.i32(), Ok(-3));
        assert_eq!(r.finish(), Ok(()));
        // a huge length prefix is rejected without allocating
        let mut v = Vec::new();
        ByteWriter::new(&mut v).u64(u64::MAX);
        assert!(ByteReader::new(&v).f64s().is_err());
        assert!(ByteReader::new(&v).bytes().is_err());
    }
}
