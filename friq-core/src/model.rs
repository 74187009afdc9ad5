//! The versioned `.friq` model file and the fixed-capacity [`Controller`] that runs it.
//!
//! A model file carries everything a device needs to make the decisions the trained rule base
//! makes: the scalar kind the controller computes in, the universes and their scaling points
//! (from which the device rebuilds the vague environments), the observation grids (so that
//! observations are quantized exactly as in training), the action values, the Shepard power,
//! optional names and linguistic terms, and the rules with their provenance. `FORMAT.md` in this
//! crate specifies it byte by byte:
//!
//! ```text
//! "FRIQ" | version u16 LE | kind, bits, frac | total length u32 LE | postcard payload | CRC-32 LE
//! ```
//!
//! The CRC covers every byte before it, the fixed header included, and the length field makes a
//! truncated file a [`ModelError::Truncated`] rather than a checksum error. Decoding reads the
//! slice in place, one postcard item at a time, straight into a caller-provided [`Controller`]:
//! no allocation, and the universes, grids and actions are written where they stay; the one
//! buffer on the stack holds a universe's scaling points (three scalars per point of the
//! universe capacity).
//!
//! ```
//! use friq_core::model::{encode, Controller, DimSpec, ModelSpec};
//! use friq_core::prelude::*;
//!
//! # fn main() -> Result<(), friq_core::model::ModelError> {
//! let flat = [ScalingPoint { point: 0.0, left: 1.0, right: 1.0 }];
//! let dims = [
//!     DimSpec { name: "x", universe_points: 5, universe_step: 0.5, scaling: &flat,
//!               grid: &[-1.0, 0.0, 1.0], grid_step: 1.0, terms: &["NEG", "ZERO", "POS"] },
//!     DimSpec { name: "a", universe_points: 3, universe_step: 1.0, scaling: &flat,
//!               grid: &[], grid_step: 1.0, terms: &[] },
//! ];
//! let spec = ModelSpec { shepard: Shepard { power: 2, mode: PowerMode::Multiplied },
//!                        dims: &dims, actions: &[-1.0, 1.0] };
//! let rules = [
//!     Rule { antecedents: [-1.0, -1.0], q: 1.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [-1.0, 1.0], q: 0.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [1.0, -1.0], q: 0.0, provenance: Provenance::Corner },
//!     Rule { antecedents: [1.0, 1.0], q: 2.0, provenance: Provenance::Learned },
//! ];
//! let mut file = [0u8; 256];
//! let len = encode::<f32, 2>(&spec, &rules, &mut file)?;
//!
//! let mut controller: Controller<f32, 2, 8, 8> = Controller::new();
//! let info = controller.load(&file[..len])?;
//! assert_eq!(info.rules, 4);
//! // Observation 0.8 is quantized to the grid point 1.0, where action 1 (+1) is best.
//! assert_eq!(controller.best_action(&[0.8]).map(|g| g.action), Ok(1));
//! # Ok(())
//! # }
//! ```

use crate::env::{Environment, ObservationGrid};
use crate::error::Error;
use crate::five::{Five, Greedy};
use crate::rule::{Provenance, Rule};
use crate::rulebase::RuleBase;
use crate::scalar::{Scalar, ScalarKind};
use crate::space::{PowerMode, Shepard, Space};
use crate::universe::ScalingPoint;
use core::fmt;
use heapless::Vec;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// The four bytes every model file starts with.
pub const MAGIC: [u8; 4] = *b"FRIQ";
/// The format version this crate writes and reads.
pub const VERSION: u16 = 1;
/// Length of the fixed (non-postcard) header: magic, version, kind, total length.
pub const FIXED_HEADER: usize = 13;
/// Length of the CRC trailer.
pub const TRAILER: usize = 4;

/// Everything that can be wrong with a model file, or with a model to be written.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// The file is shorter than its header says (or shorter than a header).
    Truncated {
        /// Bytes the file should have.
        expected: u32,
        /// Bytes it has.
        found: u32,
    },
    /// The file is longer than its header says.
    TrailingBytes {
        /// Bytes the file should have.
        expected: u32,
        /// Bytes it has.
        found: u32,
    },
    /// The first four bytes are not `FRIQ`.
    BadMagic {
        /// What they are.
        found: [u8; 4],
    },
    /// Written by a newer version of the format than this crate reads.
    VersionTooNew {
        /// The file's version.
        found: u16,
        /// The version this crate reads.
        supported: u16,
    },
    /// Written by an older version of the format than this crate reads.
    VersionTooOld {
        /// The file's version.
        found: u16,
        /// The version this crate reads.
        supported: u16,
    },
    /// The CRC-32 trailer does not match the bytes before it.
    BadCrc {
        /// The CRC in the file.
        stored: u32,
        /// The CRC of the bytes.
        computed: u32,
    },
    /// The scalar-kind bytes name no known kind.
    UnknownScalarKind {
        /// Kind code (byte 6).
        code: u8,
        /// Width (byte 7).
        bits: u8,
        /// Fractional bits (byte 8).
        frac: u8,
    },
    /// The file's controller computes in another scalar type than the target.
    WrongScalarKind {
        /// The file's kind.
        file: ScalarKind,
        /// The target's kind.
        target: ScalarKind,
    },
    /// The file has another number of state dimensions than the target.
    WrongDimensions {
        /// State dimensions in the file.
        file: u8,
        /// State dimensions of the target.
        target: u8,
    },
    /// The file has more rules than the target's capacity.
    TooManyRules {
        /// Rules in the file.
        count: u32,
        /// The target's capacity.
        capacity: u32,
    },
    /// A dimension has more points (universe, scaling, grid, actions) than the target's
    /// capacity.
    TooManyPoints {
        /// Dimension (the action is the last).
        dim: u8,
        /// Which list.
        what: &'static str,
        /// Its length in the file.
        count: u32,
        /// The target's capacity.
        capacity: u32,
    },
    /// An item could not be decoded (only possible for a file with a valid CRC written by a
    /// faulty encoder).
    Malformed {
        /// Byte offset of the item.
        offset: u32,
        /// What was being read.
        what: &'static str,
    },
    /// The core refused a decoded value (a universe, an action, a rule).
    Invalid {
        /// Byte offset of the item.
        offset: u32,
        /// The core's error.
        error: Error,
    },
    /// A value to be written cannot be represented in the model's scalar kind.
    ValueOutOfRange {
        /// Which value.
        what: &'static str,
        /// Its index within its list.
        index: u32,
        /// The value.
        value: f64,
    },
    /// A model to be written is inconsistent (term count, dimension count, sizes).
    InvalidSpec {
        /// What is wrong.
        what: &'static str,
        /// Dimension concerned.
        dim: u8,
    },
    /// The output buffer is too small for the model.
    BufferTooSmall {
        /// Its size.
        capacity: u32,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ModelError::Truncated { expected, found } => {
                write!(
                    f,
                    "model file truncated: {found} bytes, expected {expected}"
                )
            }
            ModelError::TrailingBytes { expected, found } => write!(
                f,
                "model file has {found} bytes but its header says {expected}"
            ),
            ModelError::BadMagic { found } => {
                write!(
                    f,
                    "not a friq model file (magic {found:02x?}, expected \"FRIQ\")"
                )
            }
            ModelError::VersionTooNew { found, supported } => write!(
                f,
                "model format version {found} is newer than this build reads ({supported})"
            ),
            ModelError::VersionTooOld { found, supported } => write!(
                f,
                "model format version {found} is older than this build reads ({supported})"
            ),
            ModelError::BadCrc { stored, computed } => write!(
                f,
                "model file corrupt: CRC-32 is {computed:#010x}, the file says {stored:#010x}"
            ),
            ModelError::UnknownScalarKind { code, bits, frac } => write!(
                f,
                "unknown scalar kind (code {code}, {bits} bits, {frac} fractional)"
            ),
            ModelError::WrongScalarKind { file, target } => write!(
                f,
                "the model computes in {} but the target in {}",
                KindName(file),
                KindName(target)
            ),
            ModelError::WrongDimensions { file, target } => write!(
                f,
                "the model has {file} state dimensions, the target {target}"
            ),
            ModelError::TooManyRules { count, capacity } => write!(
                f,
                "the model has {count} rules, more than the target's capacity of {capacity}"
            ),
            ModelError::TooManyPoints {
                dim,
                what,
                count,
                capacity,
            } => write!(
                f,
                "dimension {dim}: {count} {what}, more than the target's capacity of {capacity}"
            ),
            ModelError::Malformed { offset, what } => {
                write!(
                    f,
                    "model file malformed at byte {offset}: cannot read {what}"
                )
            }
            ModelError::Invalid { offset, error } => {
                write!(f, "model file invalid at byte {offset}: {error}")
            }
            ModelError::ValueOutOfRange { what, index, value } => write!(
                f,
                "{what} {index} ({value:?}) cannot be represented in the model's scalar type"
            ),
            ModelError::InvalidSpec { what, dim } => write!(f, "dimension {dim}: {what}"),
            ModelError::BufferTooSmall { capacity } => {
                write!(f, "the model does not fit in {capacity} bytes")
            }
        }
    }
}

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}

/// Displays a [`ScalarKind`] as `f64`, `f32` or `i16f16`.
#[derive(Clone, Copy, Debug)]
pub struct KindName(pub ScalarKind);

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            ScalarKind::F64 => f.write_str("f64"),
            ScalarKind::F32 => f.write_str("f32"),
            ScalarKind::Fixed { bits, frac } => {
                write!(f, "i{}f{}", bits.saturating_sub(frac), frac)
            }
        }
    }
}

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
}

/// Wire form of a rule's provenance: variant index `0` corner, `1` expert (then the 0-based
/// expert rule index as a varint), `2` learned.
#[derive(Serialize, Deserialize)]
enum WireProvenance {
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

/// One antecedent dimension of a model to be written.
#[derive(Clone, Copy, Debug)]
pub struct DimSpec<'a> {
    /// Name (may be empty).
    pub name: &'a str,
    /// Universe points (the universe is `−(n−1)·step/2 … (n−1)·step/2`).
    pub universe_points: u16,
    /// Step between universe points.
    pub universe_step: f64,
    /// Scaling points of the vague environment.
    pub scaling: &'a [ScalingPoint<f64>],
    /// Observation grid of a state dimension (ignored for the action, which is quantized by
    /// the action set).
    pub grid: &'a [f64],
    /// Step of the observation grid.
    pub grid_step: f64,
    /// Linguistic term per grid point (per action for the action dimension), or empty.
    pub terms: &'a [&'a str],
}

/// A model to be written: its dimensions (states, then the action), action values and Shepard
/// weighting. The scalar kind is the type parameter of [`encode`].
#[derive(Clone, Copy, Debug)]
pub struct ModelSpec<'a> {
    /// Shepard weighting.
    pub shepard: Shepard,
    /// Antecedent dimensions, the action last.
    pub dims: &'a [DimSpec<'a>],
    /// Action values in action-index order.
    pub actions: &'a [f64],
}

struct Writer<'b> {
    buf: &'b mut [u8],
    len: usize,
}

impl Writer<'_> {
    fn too_small(&self) -> ModelError {
        ModelError::BufferTooSmall {
            capacity: self.buf.len() as u32,
        }
    }
    fn bytes(&mut self, b: &[u8]) -> Result<(), ModelError> {
        let err = self.too_small();
        let end = self.len + b.len();
        self.buf
            .get_mut(self.len..end)
            .ok_or(err)?
            .copy_from_slice(b);
        self.len = end;
        Ok(())
    }
    fn put<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), ModelError> {
        let err = self.too_small();
        let rest = self.buf.get_mut(self.len..).ok_or(err)?;
        let used = postcard::to_slice(v, rest).map_err(|_| err)?.len();
        self.len += used;
        Ok(())
    }
    fn scalar<S: ModelScalar>(
        &mut self,
        x: f64,
        what: &'static str,
        index: usize,
    ) -> Result<(), ModelError> {
        let s = S::checked_from_f64(x).ok_or(ModelError::ValueOutOfRange {
            what,
            index: index as u32,
            value: x,
        })?;
        self.put(&s.to_raw())
    }
}

fn count_u16(n: usize, what: &'static str, dim: usize) -> Result<u16, ModelError> {
    u16::try_from(n).map_err(|_| ModelError::InvalidSpec {
        what,
        dim: dim as u8,
    })
}

/// Writes the model of `spec` and `rules`, computing in `S`, into `out`; returns its length.
///
/// Values are converted to `S` by [`ModelScalar::checked_from_f64`]; nothing is clamped.
///
/// # Errors
/// [`ModelError::InvalidSpec`] for a spec whose dimension count is not `D` or whose term lists do
/// not match their grids, [`ModelError::ValueOutOfRange`] for a value `S` cannot hold,
/// [`ModelError::BufferTooSmall`].
pub fn encode<S: ModelScalar, const D: usize>(
    spec: &ModelSpec<'_>,
    rules: &[Rule<f64, D>],
    out: &mut [u8],
) -> Result<usize, ModelError> {
    if spec.dims.len() != D || D < 2 || D > 8 {
        return Err(ModelError::InvalidSpec {
            what: "a model needs 1 to 7 state dimensions and the action, as many as the rules have",
            dim: spec.dims.len().min(255) as u8,
        });
    }
    let mut w = Writer { buf: out, len: 0 };
    w.bytes(&MAGIC)?;
    w.bytes(&VERSION.to_le_bytes())?;
    w.bytes(&kind_bytes(S::KIND))?;
    // Total length, patched at the end.
    w.bytes(&[0; 4])?;
    w.put(&((D - 1) as u8))?;
    w.put(&count_u16(spec.actions.len(), "too many actions", D - 1)?)?;
    w.put(&spec.shepard.power)?;
    w.put(&match spec.shepard.mode {
        PowerMode::Multiplied => 0u8,
        PowerMode::Exact => 1u8,
    })?;
    for (k, dim) in spec.dims.iter().enumerate() {
        let is_state = k + 1 < D;
        w.put(dim.name)?;
        w.put(&dim.universe_points)?;
        w.scalar::<S>(dim.universe_step, "universe step", k)?;
        w.put(&count_u16(dim.scaling.len(), "too many scaling points", k)?)?;
        for (i, sp) in dim.scaling.iter().enumerate() {
            w.scalar::<S>(sp.point, "scaling point", i)?;
            w.scalar::<S>(sp.left, "scaling slope", i)?;
            w.scalar::<S>(sp.right, "scaling slope", i)?;
        }
        if is_state {
            w.put(&count_u16(dim.grid.len(), "too many grid points", k)?)?;
            for &g in dim.grid {
                w.put(&g)?;
            }
            w.put(&dim.grid_step)?;
        }
        let expected = if is_state {
            dim.grid.len()
        } else {
            spec.actions.len()
        };
        if !dim.terms.is_empty() && dim.terms.len() != expected {
            return Err(ModelError::InvalidSpec {
                what: "the number of terms differs from the number of grid points (or actions)",
                dim: k as u8,
            });
        }
        w.put(&count_u16(dim.terms.len(), "too many terms", k)?)?;
        for &t in dim.terms {
            w.put(t)?;
        }
    }
    for (i, &a) in spec.actions.iter().enumerate() {
        w.scalar::<S>(a, "action value", i)?;
    }
    let count = u32::try_from(rules.len()).map_err(|_| ModelError::InvalidSpec {
        what: "too many rules",
        dim: 0,
    })?;
    w.put(&count)?;
    for (i, r) in rules.iter().enumerate() {
        for &x in &r.antecedents {
            w.scalar::<S>(x, "rule antecedent of rule", i)?;
        }
        w.scalar::<S>(r.q, "consequent of rule", i)?;
        w.put(&WireProvenance::from(r.provenance))?;
    }
    let total = w.len + TRAILER;
    let total32 = u32::try_from(total).map_err(|_| w.too_small())?;
    let err = w.too_small();
    w.buf
        .get_mut(9..13)
        .ok_or(err)?
        .copy_from_slice(&total32.to_le_bytes());
    let crc = crc32(w.buf.get(..w.len).ok_or(err)?);
    w.bytes(&crc.to_le_bytes())?;
    Ok(w.len)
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
    if version > VERSION {
        return Err(ModelError::VersionTooNew {
            found: version,
            supported: VERSION,
        });
    }
    if version < VERSION {
        return Err(ModelError::VersionTooOld {
            found: version,
            supported: VERSION,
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

/// Names and linguistic terms met while loading (borrowed from the file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Text<'a> {
    /// The name of dimension `dim` (the action is the last).
    Name {
        /// Dimension.
        dim: u8,
        /// Its name.
        name: &'a str,
    },
    /// The linguistic term of grid point (or action) `index` of dimension `dim`.
    Term {
        /// Dimension.
        dim: u8,
        /// Grid point or action index.
        index: u16,
        /// The term.
        term: &'a str,
    },
}

/// What a successful load found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    /// Format version.
    pub version: u16,
    /// Scalar kind.
    pub kind: ScalarKind,
    /// State dimensions.
    pub states: u8,
    /// Actions.
    pub actions: u16,
    /// Rules.
    pub rules: u32,
    /// Shepard weighting.
    pub shepard: Shepard,
    /// Total file length.
    pub bytes: u32,
    /// Bytes before the rule section (fixed header and postcard header).
    pub header_bytes: u32,
    /// Bytes of the rule section (count and rules).
    pub rule_bytes: u32,
}

struct Reader<'a> {
    all: &'a [u8],
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    fn offset(&self) -> u32 {
        (self.all.len() - self.rest.len()) as u32
    }
    fn take<T: Deserialize<'a>>(&mut self, what: &'static str) -> Result<T, ModelError> {
        let offset = self.offset();
        let (v, rest) = postcard::take_from_bytes::<T>(self.rest)
            .map_err(|_| ModelError::Malformed { offset, what })?;
        self.rest = rest;
        Ok(v)
    }
    fn scalar<S: ModelScalar>(&mut self, what: &'static str) -> Result<S, ModelError> {
        let offset = self.offset();
        let raw: S::Raw = {
            let (v, rest) = postcard::take_from_bytes::<S::Raw>(self.rest)
                .map_err(|_| ModelError::Malformed { offset, what })?;
            self.rest = rest;
            v
        };
        Ok(S::from_raw(raw))
    }
}

/// The outcome of a greedy closed-loop episode of a [`Controller`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeOutcome {
    /// Decisions (plant steps) taken.
    pub steps: u32,
    /// The plant reported success (goal reached).
    pub success: bool,
    /// Sum of the rewards.
    pub total_reward: f64,
}

/// A deployed FRIQ controller: the space, the rule base and the observation grids of a model,
/// with capacities in the type (`D` antecedents, `N` rules — a power of two, `P` points per
/// universe, grid and action set). It never allocates; `const fn new` lets it live in a static.
#[derive(Clone)]
pub struct Controller<S, const D: usize, const N: usize, const P: usize> {
    // The loaded model's space, rebuilt in place by every load (built elsewhere and moved in,
    // it would put its whole capacity on the stack); meaningful only while `loaded`.
    space: Space<S, D, P>,
    loaded: bool,
    rules: RuleBase<S, D, N>,
    grids: Vec<ObservationGrid<P>, D>,
}

impl<S: ModelScalar, const D: usize, const N: usize, const P: usize> Default
    for Controller<S, D, N, P>
{
    /// The same empty controller as [`Controller::new`], built at run time writing only the
    /// lengths, so that `Box::default()` builds it in its allocation and touches none of the
    /// capacity (`new()`'s value is a constant that the compiler copies whole, through the
    /// stack). Prefer it over `new` outside `const` contexts.
    fn default() -> Self {
        Self {
            space: Space::unbuilt_at_run_time(),
            loaded: false,
            rules: RuleBase::default(),
            grids: crate::rulebase::empty(),
        }
    }
}

impl<S: ModelScalar, const D: usize, const N: usize, const P: usize> Controller<S, D, N, P> {
    /// An empty controller (every decision fails with [`Error::EmptyRuleBase`] until a model
    /// is loaded), `const` so that it can live in a static. At run time prefer
    /// [`Controller::default`], which writes only the lengths.
    pub const fn new() -> Self {
        Self {
            space: Space::unbuilt(),
            loaded: false,
            rules: RuleBase::new(),
            grids: Vec::new(),
        }
    }

    /// Loads a model file, replacing what the controller held. On error the controller is
    /// left empty.
    ///
    /// # Errors
    /// Every [`ModelError`] of [`frame`], then [`ModelError::WrongScalarKind`],
    /// [`ModelError::WrongDimensions`], [`ModelError::TooManyRules`],
    /// [`ModelError::TooManyPoints`], [`ModelError::Malformed`], [`ModelError::Invalid`].
    pub fn load(&mut self, bytes: &[u8]) -> Result<ModelInfo, ModelError> {
        self.load_with(bytes, &mut |_| {})
    }

    /// [`Controller::load`], handing every dimension name and linguistic term to `text`.
    ///
    /// # Errors
    /// As [`Controller::load`].
    pub fn load_with<'a>(
        &mut self,
        bytes: &'a [u8],
        text: &mut dyn FnMut(Text<'a>),
    ) -> Result<ModelInfo, ModelError> {
        self.loaded = false;
        self.rules.clear();
        self.grids.clear();
        let result = self.decode(bytes, text);
        self.loaded = result.is_ok();
        if result.is_err() {
            self.rules.clear();
            self.grids.clear();
        }
        result
    }

    fn decode<'a>(
        &mut self,
        bytes: &'a [u8],
        text: &mut dyn FnMut(Text<'a>),
    ) -> Result<ModelInfo, ModelError> {
        let frame = frame(bytes)?;
        if frame.kind != S::KIND {
            return Err(ModelError::WrongScalarKind {
                file: frame.kind,
                target: S::KIND,
            });
        }
        let payload = bytes
            .get(..bytes.len() - TRAILER)
            .ok_or(ModelError::Truncated {
                expected: frame.len,
                found: bytes.len() as u32,
            })?;
        let mut r = Reader {
            all: payload,
            rest: payload.get(FIXED_HEADER..).unwrap_or(&[]),
        };
        let states: u8 = r.take("the number of state dimensions")?;
        if usize::from(states) + 1 != D {
            return Err(ModelError::WrongDimensions {
                file: states,
                target: (D - 1) as u8,
            });
        }
        let n_actions: u16 = r.take("the number of actions")?;
        if usize::from(n_actions) > P {
            return Err(ModelError::TooManyPoints {
                dim: states,
                what: "actions",
                count: u32::from(n_actions),
                capacity: P as u32,
            });
        }
        let power: u32 = r.take("the Shepard power")?;
        let mode = match r.take::<u8>("the power mode")? {
            0 => PowerMode::Multiplied,
            1 => PowerMode::Exact,
            _ => {
                return Err(ModelError::Malformed {
                    offset: r.offset().saturating_sub(1),
                    what: "the power mode (0 or 1)",
                })
            }
        };
        let shepard = Shepard { power, mode };
        // The space, the grids and the actions are read straight into the controller: built
        // elsewhere and moved in, each would put its whole capacity on the stack (a host-sized
        // space is 67 KiB; the device's load needed 12 KB of stack that way).
        let space = &mut self.space;
        let (universes, actions) = space.parts_mut();
        for (k, universe) in universes.iter_mut().enumerate() {
            let dim = k as u8;
            let name: &'a str = r.take("a dimension name")?;
            text(Text::Name { dim, name });
            let points: u16 = r.take("the universe size")?;
            if usize::from(points) > P {
                return Err(ModelError::TooManyPoints {
                    dim,
                    what: "universe points",
                    count: u32::from(points),
                    capacity: P as u32,
                });
            }
            let step: S = r.scalar("the universe step")?;
            let n_scaling: u16 = r.take("the number of scaling points")?;
            let too_many = |what, count: u16| ModelError::TooManyPoints {
                dim,
                what,
                count: u32::from(count),
                capacity: P as u32,
            };
            {
                // The one buffer of the capacity left: `Universe::regenerate` reads its scaling
                // points as a slice.
                let mut scaling: Vec<ScalingPoint<S>, P> = Vec::new();
                for _ in 0..n_scaling {
                    let point = r.scalar("a scaling point")?;
                    let left = r.scalar("a scaling slope")?;
                    let right = r.scalar("a scaling slope")?;
                    scaling
                        .push(ScalingPoint { point, left, right })
                        .map_err(|_| too_many("scaling points", n_scaling))?;
                }
                let at = r.offset();
                universe
                    .regenerate(usize::from(points), step, &scaling, dim)
                    .map_err(|error| ModelError::Invalid { offset: at, error })?;
            }
            let n_terms_expected = if k + 1 < D {
                let n_grid: u16 = r.take("the number of grid points")?;
                // `D − 1` grids in a vector of capacity `D`: neither error can occur.
                let no_grid = ModelError::Malformed {
                    offset: r.offset(),
                    what: "a grid",
                };
                self.grids
                    .push(ObservationGrid::empty())
                    .map_err(|_| no_grid)?;
                let grid = self.grids.last_mut().ok_or(no_grid)?;
                for _ in 0..n_grid {
                    let g: f64 = r.take("a grid point")?;
                    grid.values_mut()
                        .push(g)
                        .map_err(|_| too_many("grid points", n_grid))?;
                }
                let grid_step: f64 = r.take("the grid step")?;
                let at = r.offset();
                grid.finish(grid_step, dim)
                    .map_err(|error| ModelError::Invalid { offset: at, error })?;
                n_grid
            } else {
                n_actions
            };
            let n_terms: u16 = r.take("the number of terms")?;
            if n_terms != 0 && n_terms != n_terms_expected {
                return Err(ModelError::Malformed {
                    offset: r.offset(),
                    what: "terms: their number differs from the grid's",
                });
            }
            for index in 0..n_terms {
                let term: &'a str = r.take("a term")?;
                text(Text::Term { dim, index, term });
            }
        }
        actions.clear();
        for _ in 0..n_actions {
            let a = r.scalar("an action value")?;
            // At most `P` actions, checked with the header.
            let _ = actions.push(a);
        }
        let at = r.offset();
        space
            .finish(shepard)
            .map_err(|error| ModelError::Invalid { offset: at, error })?;
        let header_bytes = r.offset();
        let count: u32 = r.take("the number of rules")?;
        if count as usize > N {
            return Err(ModelError::TooManyRules {
                count,
                capacity: N as u32,
            });
        }
        for _ in 0..count {
            let at = r.offset();
            let mut antecedents = [S::ZERO; D];
            for a in antecedents.iter_mut() {
                *a = r.scalar("a rule antecedent")?;
            }
            let q = r.scalar("a rule consequent")?;
            let provenance: WireProvenance = r.take("a rule provenance")?;
            self.rules
                .push(
                    space,
                    Rule {
                        antecedents,
                        q,
                        provenance: provenance.into(),
                    },
                )
                .map_err(|error| ModelError::Invalid { offset: at, error })?;
        }
        if !r.rest.is_empty() {
            return Err(ModelError::Malformed {
                offset: r.offset(),
                what: "the CRC (the rules end before it)",
            });
        }
        let end = r.offset();
        Ok(ModelInfo {
            version: frame.version,
            kind: frame.kind,
            states,
            actions: n_actions,
            rules: count,
            shepard,
            bytes: frame.len,
            header_bytes,
            rule_bytes: end - header_bytes,
        })
    }

    /// `true` once a model is loaded.
    pub fn is_loaded(&self) -> bool {
        self.loaded
    }

    /// The space of the loaded model.
    pub fn space(&self) -> Option<&Space<S, D, P>> {
        self.loaded.then_some(&self.space)
    }

    /// The rule base of the loaded model.
    pub fn rules(&self) -> &RuleBase<S, D, N> {
        &self.rules
    }

    /// The observation grids, one per state dimension.
    pub fn grids(&self) -> &[ObservationGrid<P>] {
        &self.grids
    }

    /// Quantizes a raw observation as training did (in `f64`, [`ObservationGrid::quantize`]) and
    /// converts it to `S`.
    ///
    /// # Errors
    /// [`Error::EmptyRuleBase`] before a model is loaded, [`Error::WrongDimensionCount`],
    /// [`Error::NotFinite`].
    pub fn quantize(&self, observation: &[f64]) -> Result<[S; D], Error> {
        if !self.loaded {
            return Err(Error::EmptyRuleBase);
        }
        if observation.len() + 1 != D || self.grids.len() + 1 != D {
            return Err(Error::WrongDimensionCount {
                expected: (D - 1) as u8,
                found: observation.len().min(255) as u8,
            });
        }
        let mut state = [S::ZERO; D];
        for (k, ((slot, g), &x)) in state
            .iter_mut()
            .zip(self.grids.iter())
            .zip(observation)
            .enumerate()
        {
            *slot = S::from_f64(g.quantize(x, k as u8)?);
        }
        Ok(state)
    }

    /// The greedy action for a raw observation: quantized as in training, then FIVE's argmax
    /// (ties to the lowest action index).
    ///
    /// # Errors
    /// As [`Controller::quantize`] and [`Five::best_action`] (a quantized state outside a
    /// universe gives [`Error::OutsideUniverse`]).
    pub fn best_action(&self, observation: &[f64]) -> Result<Greedy<S>, Error> {
        let state = self.quantize(observation)?;
        self.best_action_state(state.get(..D - 1).unwrap_or(&[]))
    }

    /// The greedy action at an already quantized (or any in-universe) state, without
    /// quantization.
    ///
    /// # Errors
    /// As [`Five::best_action`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn best_action_state(&self, state: &[S]) -> Result<Greedy<S>, Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        Five::new(space, &self.rules).best_action(state)
    }

    /// `Q(s, a)` of every action at a state (no quantization), into `out`.
    ///
    /// # Errors
    /// As [`Five::action_values`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn action_values_state(&self, state: &[S], out: &mut [S]) -> Result<(), Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        Five::new(space, &self.rules).action_values(state, out)
    }

    /// The value of action `a` as the plant takes it.
    ///
    /// # Errors
    /// [`Error::NoSuchAction`]; [`Error::EmptyRuleBase`] before a model is loaded.
    pub fn action_value(&self, a: usize) -> Result<f64, Error> {
        let space = self.space().ok_or(Error::EmptyRuleBase)?;
        Ok(space.action(a)?.to_f64())
    }

    /// Runs the plant greedily from the raw state `start` for at most `max_steps` decisions:
    /// every decision is [`Controller::best_action`] of the plant's current state (the start
    /// included), and `on_decision` sees each chosen action index. No learning.
    ///
    /// # Errors
    /// Any error of the plant or of [`Controller::best_action`].
    pub fn run_episode<E: Environment>(
        &self,
        env: &mut E,
        start: &[f64],
        max_steps: u32,
        on_decision: &mut dyn FnMut(usize),
    ) -> Result<EpisodeOutcome, Error> {
        env.reset(start)?;
        let mut out = EpisodeOutcome {
            steps: 0,
            success: false,
            total_reward: 0.0,
        };
        while out.steps < max_steps {
            let g = self.best_action(env.state())?;
            on_decision(g.action);
            let t = env.step(self.action_value(g.action)?);
            out.steps += 1;
            out.total_reward += t.reward;
            if t.done {
                out.success = t.success;
                break;
            }
        }
        Ok(out)
    }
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
