//! [`ModelError`]: what can be wrong with a model file, or with a model to be written; and
//! [`KindName`], the name of a scalar kind in its messages.

use crate::check::list::ListProblem;
use crate::check::Invalid;
use crate::scalar::ScalarKind;
use core::fmt;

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
    /// A value a profile's check would refuse (the Shepard power, a universe's size or step).
    Refused {
        /// Dimension concerned (`None` for the Shepard power).
        dim: Option<u8>,
        /// The key and what is wrong with its value.
        invalid: Invalid,
    },
    /// A list a profile's check would refuse (scaling points, a grid, the actions, names), or a
    /// universe or vague environment that is not strictly increasing in the model's scalar type.
    List {
        /// Dimension concerned (the action is the last).
        dim: u8,
        /// Which list.
        what: &'static str,
        /// What is wrong with it.
        problem: ListProblem,
    },
    /// A rule whose action coordinate is not one of the action values.
    NotAnAction {
        /// The rule's index.
        rule: u32,
        /// Its action coordinate.
        value: f64,
    },
    /// The model has no rules.
    NoRules,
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
            ModelError::ValueOutOfRange { what, index, value } => write!(
                f,
                "{what} {index} ({value:?}) cannot be represented in the model's scalar type"
            ),
            ModelError::InvalidSpec { what, dim } => write!(f, "dimension {dim}: {what}"),
            ModelError::BufferTooSmall { capacity } => {
                write!(f, "the model does not fit in {capacity} bytes")
            }
            ModelError::Refused { dim: None, invalid } => write!(f, "{invalid}"),
            ModelError::Refused {
                dim: Some(dim),
                invalid,
            } => write!(f, "dimension {dim}: {invalid}"),
            ModelError::List { dim, what, problem } => {
                write!(f, "dimension {dim}: {what}: {problem}")
            }
            ModelError::NotAnAction { rule, value } => write!(
                f,
                "rule {rule}: its action coordinate {value} is not an action value"
            ),
            ModelError::NoRules => write!(f, "the model has no rules"),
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
