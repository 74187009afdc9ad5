//! Host errors: each names what is wrong and where (file, line, column, key or value), and maps
//! to the exit status of the CLI.

use crate::escape::escape;
use std::cell::Cell;
use std::fmt;
use std::path::Path;

/// Everything the host can fail with.
#[derive(Debug, Clone, PartialEq)]
pub enum HostError {
    /// Bad command-line usage.
    Usage(String),
    /// A file could not be read or written.
    Io {
        /// The path.
        path: String,
        /// What the operating system said.
        message: String,
    },
    /// A profile or data file is malformed or holds an invalid value.
    Config {
        /// The file (or `builtin:NAME`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// A model file is unusable (or a model cannot be written).
    Model {
        /// The file.
        path: String,
        /// The loader's (or encoder's) error.
        error: friq_core::Error,
    },
    /// The core refused something during a run.
    Core {
        /// What was being done.
        context: String,
        /// The core's error.
        error: friq_core::Error,
    },
}

impl HostError {
    /// Wraps an I/O error.
    pub fn io(path: &Path, e: &std::io::Error) -> Self {
        HostError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    /// Converts a TOML error, with its position in `text`.
    pub fn from_toml(file: &str, text: &str, e: &toml::de::Error) -> Self {
        let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        HostError::Config {
            file: file.to_string(),
            line,
            col,
            message: e.message().trim().to_string(),
        }
    }

    /// Wraps a core error with what was being done.
    pub fn core(context: impl Into<String>, error: friq_core::Error) -> Self {
        HostError::Core {
            context: context.into(),
            error,
        }
    }

    /// The CLI's exit status for this error: 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> i32 {
        match self {
            HostError::Core { .. } => 1,
            _ => 2,
        }
    }
}

impl fmt::Display for HostError {
    /// One line: every text from a file or an argument is escaped ([`escape`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HostError::Usage(m) => write!(f, "{}", escape(m)),
            HostError::Io { path, message } => write!(f, "{}: {}", escape(path), escape(message)),
            HostError::Config {
                file,
                line,
                col,
                message,
            } => write!(f, "{}:{line}:{col}: {}", escape(file), escape(message)),
            HostError::Core { context, error } => write!(f, "{}: {error}", escape(context)),
            HostError::Model { path, error } => write!(f, "{}: {error}", escape(path)),
        }
    }
}

impl std::error::Error for HostError {}

/// 1-based line and column of byte offset `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Line starts of a text, found once, so that each byte offset's line is a binary search and
/// locating every rule of a large file stays linear.
pub struct LineIndex<'a> {
    text: &'a str,
    /// Byte offset of the start of every line.
    starts: Vec<usize>,
    /// The last offset located and its column: offsets located in increasing order on one line
    /// count only the characters in between.
    last: Cell<(usize, usize)>,
}

impl<'a> LineIndex<'a> {
    /// Indexes the lines of `text`.
    pub fn new(text: &'a str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Self {
            text,
            starts,
            last: Cell::new((0, 1)),
        }
    }

    /// 1-based line and column (in characters) of byte offset `offset`, as [`line_col`].
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= offset);
        let start = self.starts.get(line - 1).copied().unwrap_or(0);
        let (last, last_col) = self.last.get();
        let (from, col) = if last >= start && last <= offset {
            (last, last_col)
        } else {
            (start, 1)
        };
        let between = self
            .text
            .get(from..offset)
            .map_or(offset - from, |t| t.chars().count());
        self.last.set((offset, col + between));
        (line, col + between)
    }
}

/// Line and column of a dotted key path such as `learning.alpha`, `state[1].grid` or `name` in a
/// TOML text written with `[table]` / `[[array]]` headers, as the profiles are. `None` if the
/// path cannot be found.
pub fn locate_key(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut segments: Vec<&str> = path.split('.').collect();
    let key = segments.pop()?;
    let (table, index) = match segments.as_slice() {
        [] => (None, 0),
        [t] => match t.split_once('[') {
            Some((name, rest)) => (Some(name), rest.trim_end_matches(']').parse().ok()?),
            None => (Some(*t), 0),
        },
        _ => return None,
    };
    // `grid[3]` locates the `grid` key.
    let key_name = key.split_once('[').map_or(key, |(k, _)| k);
    let mut current: Option<(String, usize)> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut header_line = None;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim_start();
        let indent = raw.len() - line.len();
        if let Some(rest) = line.strip_prefix("[[") {
            let name = rest.split("]]").next().unwrap_or("").trim().to_string();
            let c = counts.entry(name.clone()).or_insert(0);
            current = Some((name, *c));
            *c += 1;
        } else if let Some(rest) = line.strip_prefix('[') {
            let name = rest.split(']').next().unwrap_or("").trim().to_string();
            current = Some((name, 0));
        } else {
            let in_table = match (&current, table) {
                (None, None) => true,
                (Some((name, i)), Some(t)) => name == t && *i == index,
                _ => false,
            };
            if in_table {
                if let Some(rest) = line.strip_prefix(key_name) {
                    if rest.trim_start().starts_with('=') {
                        return Some((n + 1, indent + 1));
                    }
                }
            }
            continue;
        }
        if let (Some((name, i)), Some(t)) = (&current, table) {
            if name == t && *i == index && header_line.is_none() {
                header_line = Some((n + 1, indent + 1));
            }
        }
        if table.is_none()
            && key_name == current.as_ref().map(|c| c.0.as_str()).unwrap_or("")
            && header_line.is_none()
        {
            header_line = Some((n + 1, indent + 1));
        }
    }
    header_line
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "name = \"x\"\n[learning]\nalpha = 0.5\n[[state]]\ngrid = [1]\n[[state]]\n  grid = [2]\n";

    #[test]
    fn keys_are_located() {
        assert_eq!(locate_key(TEXT, "name"), Some((1, 1)));
        assert_eq!(locate_key(TEXT, "learning.alpha"), Some((3, 1)));
        assert_eq!(locate_key(TEXT, "state[1].grid"), Some((7, 3)));
        assert_eq!(locate_key(TEXT, "state[0].grid"), Some((5, 1)));
        assert_eq!(locate_key(TEXT, "state[1].terms"), Some((6, 1)));
        assert_eq!(locate_key(TEXT, "state"), Some((4, 1)));
        assert_eq!(locate_key(TEXT, "learning.beta"), Some((2, 1)));
    }

    #[test]
    fn line_and_column_of_offsets() {
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab", 0), (1, 1));
    }

    #[test]
    fn the_line_index_agrees_with_line_col_in_any_order() {
        let text = "ab\nγδ x\n\n[[rule]]\né = 1\n";
        let offsets: Vec<usize> = (0..=text.len() + 2)
            .filter(|&o| o >= text.len() || text.is_char_boundary(o))
            .collect();
        let index = LineIndex::new(text);
        for &o in offsets.iter().chain(offsets.iter().rev()) {
            assert_eq!(index.line_col(o), line_col(text, o), "offset {o}");
        }
    }

    #[test]
    fn messages_are_one_line_with_their_controls_escaped() {
        let e = HostError::Config {
            file: "a\nb.toml".into(),
            line: 1,
            col: 2,
            message: "`na\u{1b}[31mme`".into(),
        };
        assert_eq!(e.to_string(), "a\\nb.toml:1:2: `na\\u{1b}[31mme`");
    }
}
