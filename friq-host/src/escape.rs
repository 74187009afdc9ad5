//! The one escaping of text that comes from files or arguments (names, keys, terms, values,
//! paths) before it reaches a terminal: an error message stays one line and a file cannot forge
//! lines, move the cursor or reorder text with control characters.

use std::borrow::Cow;
use std::fmt::Write as _;

/// Characters shown escaped: the C0 and C1 controls and DEL (newlines and ESC among them), the
/// Unicode line and paragraph separators, and the bidirectional overrides and isolates.
pub fn needs_escape(c: char) -> bool {
    c.is_control()
        || matches!(c, '\u{2028}' | '\u{2029}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with every character of [`needs_escape`] written as `\n`, `\r`, `\t` or `\u{…}`
/// (as Rust writes them); borrowed when there is none.
pub fn escape(text: &str) -> Cow<'_, str> {
    if !text.chars().any(needs_escape) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if needs_escape(c) => {
                let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_text_is_borrowed_unchanged() {
        let text = "position γ ≥ 0, `LEFT8` \\n";
        assert!(matches!(escape(text), Cow::Borrowed(t) if t == text));
    }

    #[test]
    fn controls_are_escaped() {
        assert_eq!(escape("a\nb\rc\td"), "a\\nb\\rc\\td");
        assert_eq!(
            escape("\u{1b}[2J\u{7f}\u{85}\u{9b}"),
            "\\u{1b}[2J\\u{7f}\\u{85}\\u{9b}"
        );
        assert_eq!(escape("x\u{2028}y\u{202e}z"), "x\\u{2028}y\\u{202e}z");
    }

    #[test]
    fn every_char_comes_out_without_a_control() {
        for c in (0u32..0x3000).filter_map(char::from_u32) {
            let s = c.to_string();
            let e = escape(&s);
            assert!(!e.chars().any(needs_escape), "{c:?} -> {e:?}");
            assert_eq!(e.lines().count(), 1, "{c:?}");
        }
    }
}
