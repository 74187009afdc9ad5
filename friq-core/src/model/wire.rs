//! The wire format's fixed parts: magic, version, the scalar-kind bytes, the CRC-32 trailer and
//! the framing check, and how each scalar type is stored.

use super::error::ModelError;
use crate::rule::Provenance;
use crate::scalar::{Scalar, ScalarKind};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// The four bytes every model file starts with.
pub const MAGIC: [u8; 4] = *b"FRIQ";
/// The format version this crate writes for a model whose rules have no "don't care"
/// antecedent: such a model is written exactly as before don't cares existed.
pub const VERSION: u16 = 2;
/// The version it writes when some rule has a don't care: version 2 with a don't-care set after
/// each rule's provenance.
pub const DONT_CARE_VERSION: u16 = 3;
/// The newest format version this crate reads.
pub const NEWEST_VERSION: u16 = DONT_CARE_VERSION;
/// The oldest format version this crate reads.
pub const OLDEST_VERSION: u16 = 1;
/// Length of the fixed (non-postcard) header: magic, version, kind, total length.
pub const FIXED_HEADER: usize = 13;
/// Length of the CRC trailer.
pub const TRAILER: usize = 4;

/// The three kind bytes (code, width, fractional bits) of a scalar kind.
pub fn kind_bytes(kind: ScalarKind) -> [u8; 3] {
    match kind {
        ScalarKind::F64 => [0, 64, 0],
        ScalarKind::F32 => [1, 32, 0],
        ScalarKind::Fixed { bits, frac } => [2, bits, frac],
    }
}

/// The scalar kind of three kind bytes.
///
/// # Errors
/// [`ModelError::UnknownScalarKind`].
pub fn kind_from_bytes(b: [u8; 3]) -> Result<ScalarKind, ModelError> {
    match b {
        [0, 64, 0] => Ok(ScalarKind::F64),
        [1, 32, 0] => Ok(ScalarKind::F32),
        [2, bits @ (16 | 32 | 64), frac] if frac < bits => Ok(ScalarKind::Fixed { bits, frac }),
        [code, bits, frac] => Err(ModelError::UnknownScalarKind { code, bits, frac }),
    }
}

/// CRC-32 (IEEE 802.3: reflected polynomial `0xEDB88320`, initial value and final XOR
/// `0xFFFFFFFF`; `crc32(b"123456789") = 0xCBF43926`). Bitwise, to keep firmware small.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

/// A scalar a model file can store: its postcard wire form and a checked conversion from the
/// `f64` values of training.
pub trait ModelScalar: Scalar {
    /// The value as postcard serializes it (`f64`/`f32` little-endian; fixed point as its raw
    /// integer, zigzag varint).
    type Raw: Serialize + DeserializeOwned;
    /// The wire form.
    fn to_raw(self) -> Self::Raw;
    /// From the wire form.
    fn from_raw(raw: Self::Raw) -> Self;
    /// The nearest value, or `None` if `x` is NaN or outside the type's range.
    fn checked_from_f64(x: f64) -> Option<Self>;
    /// The value's place in the type's order, as an integer: consecutive values (NaN aside)
    /// have consecutive keys, and −0 comes just before +0. The controller searches it at load
    /// for the exact bounds of quantization in `Self`.
    fn to_key(self) -> i64;
    /// The value of a key of [`ModelScalar::to_key`].
    fn from_key(key: i64) -> Self;
}

/// The key of a float's bits (as a signed integer): sign and magnitude to two's complement, by
/// flipping the magnitude bits of negative values (its own inverse).
fn float_key(bits: i64, magnitude: i64) -> i64 {
    if bits < 0 {
        bits ^ magnitude
    } else {
        bits
    }
}

impl ModelScalar for f64 {
    type Raw = f64;
    fn to_raw(self) -> f64 {
        self
    }
    fn from_raw(raw: f64) -> Self {
        raw
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        x.is_finite().then_some(x)
    }
    fn to_key(self) -> i64 {
        float_key(self.to_bits() as i64, i64::MAX)
    }
    fn from_key(key: i64) -> Self {
        f64::from_bits(float_key(key, i64::MAX) as u64)
    }
}

impl ModelScalar for f32 {
    type Raw = f32;
    fn to_raw(self) -> f32 {
        self
    }
    fn from_raw(raw: f32) -> Self {
        raw
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        let y = x as f32;
        (x.is_finite() && y.is_finite()).then_some(y)
    }
    fn to_key(self) -> i64 {
        float_key(i64::from(self.to_bits() as i32), i64::from(i32::MAX))
    }
    fn from_key(key: i64) -> Self {
        f32::from_bits(float_key(key, i64::from(i32::MAX)) as u32)
    }
}

#[cfg(feature = "fast-math")]
impl ModelScalar for crate::fast_math::FastF32 {
    type Raw = f32;
    fn to_raw(self) -> f32 {
        self.0
    }
    fn from_raw(raw: f32) -> Self {
        crate::fast_math::FastF32(raw)
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        f32::checked_from_f64(x).map(crate::fast_math::FastF32)
    }
    fn to_key(self) -> i64 {
        self.0.to_key()
    }
    fn from_key(key: i64) -> Self {
        crate::fast_math::FastF32(f32::from_key(key))
    }
}

#[cfg(feature = "fixed")]
impl ModelScalar for crate::fixed_point::Fx16 {
    type Raw = i32;
    fn to_raw(self) -> i32 {
        self.to_bits()
    }
    fn from_raw(raw: i32) -> Self {
        Self::from_bits(raw)
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        fixed::types::I16F16::checked_from_num(x).map(crate::fixed_point::Fx16)
    }
    fn to_key(self) -> i64 {
        i64::from(self.to_bits())
    }
    fn from_key(key: i64) -> Self {
        Self::from_bits(key as i32)
    }
}

#[cfg(feature = "fixed")]
impl ModelScalar for crate::fixed_point::Fx32 {
    type Raw = i64;
    fn to_raw(self) -> i64 {
        self.to_bits()
    }
    fn from_raw(raw: i64) -> Self {
        Self::from_bits(raw)
    }
    fn checked_from_f64(x: f64) -> Option<Self> {
        fixed::types::I32F32::checked_from_num(x).map(crate::fixed_point::Fx32)
    }
    fn to_key(self) -> i64 {
        self.to_bits()
    }
    fn from_key(key: i64) -> Self {
        Self::from_bits(key)
    }
}

/// Wire form of a rule's provenance: variant index `0` corner, `1` expert (then the 0-based
/// expert rule index as a varint), `2` learned.
#[derive(Serialize, Deserialize)]
pub(super) enum WireProvenance {
    Corner,
    Expert(u16),
    Learned,
}

impl From<Provenance> for WireProvenance {
    fn from(p: Provenance) -> Self {
        match p {
            Provenance::Corner => WireProvenance::Corner,
            Provenance::Expert(k) => WireProvenance::Expert(k),
            Provenance::Learned => WireProvenance::Learned,
        }
    }
}

impl From<WireProvenance> for Provenance {
    fn from(p: WireProvenance) -> Self {
        match p {
            WireProvenance::Corner => Provenance::Corner,
            WireProvenance::Expert(k) => Provenance::Expert(k),
            WireProvenance::Learned => Provenance::Learned,
        }
    }
}

/// What the fixed header and the trailer of a model file say, once checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Format version.
    pub version: u16,
    /// Scalar kind of the controller.
    pub kind: ScalarKind,
    /// Total length in bytes.
    pub len: u32,
    /// The CRC-32 trailer.
    pub crc: u32,
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    let mut a = [0u8; 2];
    if let Some(s) = b.get(at..at + 2) {
        a.copy_from_slice(s);
    }
    u16::from_le_bytes(a)
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    let mut a = [0u8; 4];
    if let Some(s) = b.get(at..at + 4) {
        a.copy_from_slice(s);
    }
    u32::from_le_bytes(a)
}

/// Checks magic, version, length and CRC, in that order, and decodes the scalar kind.
///
/// # Errors
/// [`ModelError::Truncated`], [`ModelError::BadMagic`], [`ModelError::VersionTooNew`] /
/// [`ModelError::VersionTooOld`], [`ModelError::TrailingBytes`], [`ModelError::BadCrc`],
/// [`ModelError::UnknownScalarKind`].
pub fn frame(bytes: &[u8]) -> Result<Frame, ModelError> {
    let found = bytes.len().min(u32::MAX as usize) as u32;
    let minimum = (FIXED_HEADER + TRAILER) as u32;
    if bytes.len() < 4 {
        return Err(ModelError::Truncated {
            expected: minimum,
            found,
        });
    }
    let mut magic = [0u8; 4];
    magic.copy_from_slice(bytes.get(..4).unwrap_or(&[0; 4]));
    if magic != MAGIC {
        return Err(ModelError::BadMagic { found: magic });
    }
    if bytes.len() < FIXED_HEADER + TRAILER {
        return Err(ModelError::Truncated {
            expected: minimum,
            found,
        });
    }
    let version = le_u16(bytes, 4);
    if version > NEWEST_VERSION {
        return Err(ModelError::VersionTooNew {
            found: version,
            supported: NEWEST_VERSION,
        });
    }
    if version < OLDEST_VERSION {
        return Err(ModelError::VersionTooOld {
            found: version,
            supported: OLDEST_VERSION,
        });
    }
    let len = le_u32(bytes, 9);
    if found < len {
        return Err(ModelError::Truncated {
            expected: len,
            found,
        });
    }
    if found > len || (len as usize) < FIXED_HEADER + TRAILER {
        return Err(ModelError::TrailingBytes {
            expected: len,
            found,
        });
    }
    let body = bytes.len() - TRAILER;
    let stored = le_u32(bytes, body);
    let computed = crc32(bytes.get(..body).unwrap_or(&[]));
    if stored != computed {
        return Err(ModelError::BadCrc { stored, computed });
    }
    let kind = kind_from_bytes([
        bytes.get(6).copied().unwrap_or(0),
        bytes.get(7).copied().unwrap_or(0),
        bytes.get(8).copied().unwrap_or(0),
    ])?;
    Ok(Frame {
        version,
        kind,
        len,
        crc: stored,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn kind_bytes_round_trip() {
        for k in [
            ScalarKind::F64,
            ScalarKind::F32,
            ScalarKind::Fixed { bits: 32, frac: 16 },
            ScalarKind::Fixed { bits: 64, frac: 32 },
        ] {
            assert_eq!(kind_from_bytes(kind_bytes(k)), Ok(k));
        }
        assert!(matches!(
            kind_from_bytes([1, 64, 0]),
            Err(ModelError::UnknownScalarKind {
                code: 1,
                bits: 64,
                frac: 0
            })
        ));
        assert!(kind_from_bytes([2, 32, 32]).is_err());
    }
}
