//! The model payload of a serialized FMU state, written with serde: one version byte, then
//! the model's state in postcard's compact format (integers as varints, each `f64` as its 8
//! little-endian bytes, so values round-trip bit-exactly). It travels inside the glue's
//! versioned, length-checked and checksummed envelope ([`crate::state`]).
//!
//! A model derives `Serialize`/`Deserialize` on its state (skipping caches) and implements
//! [`crate::Model::serialize_state`] / [`crate::Model::deserialize_state`] with [`write`] and
//! [`read`]; it then validates the restored values as it validates values set by the master.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::model::{ModelError, ModelResult};

/// Appends `version` and `state` to `out`.
pub fn write<T: Serialize>(version: u8, state: &T, out: &mut Vec<u8>) {
    out.push(version);
    // Serializing plain data into a growable buffer cannot fail; should a model's Serialize
    // implementation fail anyway, the payload is left with only the version byte and reading
    // it back reports the truncation.
    if let Ok(bytes) = postcard::to_allocvec(state) {
        out.extend_from_slice(&bytes);
    }
}

/// Reads a payload written by [`write`] with the same `version`; `model` names the model in
/// the messages. A payload of another version is rejected naming both versions; a malformed
/// one (truncated, invalid value, trailing bytes) with the decoder's reason.
pub fn read<T: DeserializeOwned>(model: &str, version: u8, bytes: &[u8]) -> ModelResult<T> {
    let Some((&found, body)) = bytes.split_first() else {
        return Err(ModelError::error(format!("{model} payload is empty")));
    };
    if found != version {
        return Err(ModelError::error(format!(
            "{model} payload version {found} is not supported (this FMU reads version {version})"
        )));
    }
    let (state, rest) = postcard::take_from_bytes::<T>(body)
        .map_err(|e| ModelError::error(format!("{model} payload is malformed: {e}")))?;
    if !rest.is_empty() {
        return Err(ModelError::error(format!(
            "{model} payload has {} unexpected trailing bytes",
            rest.len()
        )));
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    struct S {
        x: f64,
        n: u32,
        flag: bool,
        v: Vec<f64>,
    }

    fn sample() -> S {
        S {
            x: -0.1 + f64::EPSILON,
            n: 7,
            flag: true,
            v: vec![f64::MIN_POSITIVE, 1e300, -0.0],
        }
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let mut out = Vec::new();
        write(3, &sample(), &mut out);
        let back: S = read("m", 3, &out).unwrap();
        assert_eq!(back.x.to_bits(), sample().x.to_bits());
        assert_eq!(back.v[2].to_bits(), (-0.0f64).to_bits());
        assert_eq!(back, sample());
    }

    #[test]
    fn other_version_truncation_and_trailing_bytes_are_rejected() {
        let mut out = Vec::new();
        write(3, &sample(), &mut out);
        let e = read::<S>("m", 4, &out).unwrap_err();
        assert!(
            e.message().contains("version 3") && e.message().contains("version 4"),
            "{e}"
        );
        let e = read::<S>("m", 3, &out[..out.len() - 1]).unwrap_err();
        assert!(e.message().contains("malformed"), "{e}");
        let mut long = out.clone();
        long.push(0);
        let e = read::<S>("m", 3, &long).unwrap_err();
        assert!(e.message().contains("1 unexpected trailing bytes"), "{e}");
        assert!(read::<S>("m", 3, &[]).is_err());
    }
}
