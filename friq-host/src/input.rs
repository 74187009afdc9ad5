//! Input files and their size caps: every file friq reads whole has a maximum size, checked
//! before it is read (the length its metadata gives, then a read that stops one byte past the
//! maximum, for pipes and files whose length the metadata does not tell).
//!
//! The caps are far above any file friq writes or ships, and low enough that parsing a file at
//! the cap takes well under a second and its parsed form fits in memory many times over.

use crate::error::HostError;
use std::io::Read;
use std::path::Path;

/// A kind of input file and the most bytes it may have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limit {
    /// What the file is, for messages (`a profile`).
    pub what: &'static str,
    /// The most bytes it may have.
    pub bytes: u64,
}

/// A profile (`--config`): 1 MiB. The largest profile the capacities allow (four dimensions of
/// 1024 literal grid points with a term each) is a few hundred KiB.
pub const PROFILE: Limit = Limit {
    what: "a profile",
    bytes: 1 << 20,
};

/// An expert file (`--expert`): 4 MiB, 256 bytes for each of its most rules ([`EXPERT_RULES`]).
pub const EXPERT: Limit = Limit {
    what: "an expert file",
    bytes: 4 << 20,
};

/// A rules TSV (`friq export`): 4 MiB, 256 bytes for each of its most rows ([`TSV_ROWS`]); a
/// row of five shortest round-trip floats and its origin is under 150.
pub const RULES_TSV: Limit = Limit {
    what: "a rules TSV",
    bytes: 4 << 20,
};

/// A model file (`friq inspect`, `friq run`): 4 MiB. The host's controller holds at most
/// [`crate::deploy::MODEL_RULE_CAPACITY`] rules of under 50 bytes and universes of
/// [`crate::UNIVERSE_CAPACITY`] points; the rest is names and terms, which come from a profile.
pub const MODEL: Limit = Limit {
    what: "a model file",
    bytes: 4 << 20,
};

/// The most `[[rule]]` tables of an expert file: the compiled rule capacity, since the merged
/// initial rule base holds every expert rule.
pub const EXPERT_RULES: usize = crate::RULE_CAPACITY;

/// The most rule rows of a rules TSV: the compiled rule capacity, the most rules a training run
/// can write.
pub const TSV_ROWS: usize = crate::RULE_CAPACITY;

/// The error of a file over its cap; `len` is its length if the metadata gave it.
fn too_large(path: &Path, limit: Limit, len: Option<u64>) -> HostError {
    let size = len.map_or_else(|| "the file".to_string(), |n| format!("{n} bytes"));
    HostError::Io {
        path: path.display().to_string(),
        message: format!(
            "{size} exceeds the limit of {} bytes for {}",
            limit.bytes, limit.what
        ),
    }
}

/// Reads `path` whole, if it has at most `limit.bytes` bytes.
///
/// # Errors
/// [`HostError::Io`] naming the path if it cannot be read or exceeds the limit.
pub fn read_bytes(path: &Path, limit: Limit) -> Result<Vec<u8>, HostError> {
    let file = std::fs::File::open(path).map_err(|e| HostError::io(path, &e))?;
    let len = file.metadata().map_err(|e| HostError::io(path, &e))?.len();
    if len > limit.bytes {
        return Err(too_large(path, limit, Some(len)));
    }
    // The metadata's length only sizes the buffer: the read itself stops past the limit.
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit.bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| HostError::io(path, &e))?;
    if bytes.len() as u64 > limit.bytes {
        return Err(too_large(path, limit, None));
    }
    Ok(bytes)
}

/// Reads `path` whole as UTF-8 text, if it has at most `limit.bytes` bytes.
///
/// # Errors
/// As [`read_bytes`]; [`HostError::Io`] if the file is not UTF-8.
pub fn read_text(path: &Path, limit: Limit) -> Result<String, HostError> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|e| HostError::Io {
        path: path.display().to_string(),
        message: format!(
            "stream did not contain valid UTF-8 (byte {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: Limit = Limit {
        what: "a test file",
        bytes: 4,
    };

    #[test]
    fn a_file_at_the_cap_is_read_and_one_past_it_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        std::fs::write(&path, "abcd").unwrap();
        assert_eq!(read_text(&path, TINY).unwrap(), "abcd");
        std::fs::write(&path, "abcde").unwrap();
        let e = read_text(&path, TINY).unwrap_err().to_string();
        assert!(
            e.ends_with(": 5 bytes exceeds the limit of 4 bytes for a test file"),
            "{e}"
        );
    }

    #[test]
    fn a_file_without_a_length_is_cut_at_the_cap() {
        // /dev/zero has length 0 in its metadata and never ends.
        let e = read_bytes(Path::new("/dev/zero"), TINY)
            .unwrap_err()
            .to_string();
        assert!(e.contains("the file exceeds the limit of 4 bytes"), "{e}");
    }

    #[test]
    fn text_that_is_not_utf8_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        std::fs::write(&path, [b'a', 0xff]).unwrap();
        let e = read_text(&path, TINY).unwrap_err().to_string();
        assert!(e.contains("valid UTF-8 (byte 1)"), "{e}");
    }
}
