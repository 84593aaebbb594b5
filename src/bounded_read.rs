//! Reading the project's input files: text of bounded size (so that a device or a stray
//! large file cannot exhaust memory), and UTF-8, with the place of the first bad byte; and
//! quoting their TOML parse errors with the source line cut to a readable length.

use std::io::Read as _;
use std::path::Path;

/// Why a file's text could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TextError {
    /// It could not be opened or read.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// It is larger than the limit.
    #[error("larger than {limit} bytes")]
    TooLarge {
        /// The limit [bytes].
        limit: u64,
    },
    /// It is not UTF-8.
    #[error("not UTF-8 text: byte 0x{byte:02x} at line {line}, column {column}")]
    NotUtf8 {
        /// The first bad byte.
        byte: u8,
        /// Its line, 1-based.
        line: usize,
        /// Its column in bytes, 1-based.
        column: usize,
    },
}

/// The text of the file at `path`, at most `limit` bytes.
pub fn read_bounded(path: &Path, limit: u64) -> Result<String, TextError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(TextError::TooLarge { limit });
    }
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let before = bytes.get(..at).unwrap_or_default();
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        TextError::NotUtf8 {
            byte: bytes.get(at).copied().unwrap_or(0),
            line: before.iter().filter(|&&b| b == b'\n').count() + 1,
            column: at - line_start + 1,
        }
    })
}

/// The most characters of a source line a parse error quotes; a longer line is cut to
/// this many around the error's column, marked with `…`.
pub const MAX_QUOTED_CHARS: usize = 120;

/// A TOML parse error of `text` as the parser words it (`TOML parse error at line L,
/// column C`, the line with a caret under the error, the reason), the line cut to
/// [`MAX_QUOTED_CHARS`] around the column so that a huge line is not echoed whole.
pub fn toml_error(text: &str, error: &toml::de::Error) -> String {
    let reason = error.message().trim_end();
    let Some(span) = error.span() else {
        return reason.to_owned();
    };
    let at = floor_char_boundary(text, span.start);
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let line = text[line_start..line_end].trim_end_matches('\r');
    let line_no = text[..line_start].matches('\n').count() + 1;
    let column = text[line_start..at].chars().count();
    let width = text[at..floor_char_boundary(text, span.end.max(at))]
        .chars()
        .take_while(|&c| c != '\n')
        .count()
        .max(1);
    let (quoted, caret_at) = excerpt(line, column);
    let width = width.min(MAX_QUOTED_CHARS.saturating_sub(caret_at)).max(1);
    let gutter = " ".repeat(line_no.to_string().len());
    format!(
        "TOML parse error at line {line_no}, column {}\n{gutter} |\n{line_no} | {quoted}\n{gutter} | {}{}\n{reason}",
        column + 1,
        " ".repeat(caret_at),
        "^".repeat(width)
    )
}

/// `line` cut to at most [`MAX_QUOTED_CHARS`] characters around character `column`, with
/// `…` where it was cut, and the column's place in the cut line.
fn excerpt(line: &str, column: usize) -> (String, usize) {
    let chars: Vec<char> = line.chars().collect();
    if chars.len() <= MAX_QUOTED_CHARS {
        return (line.to_owned(), column);
    }
    let start = column
        .saturating_sub(MAX_QUOTED_CHARS / 2)
        .min(chars.len() - MAX_QUOTED_CHARS);
    let end = start + MAX_QUOTED_CHARS;
    let mut quoted = String::new();
    let mut caret_at = column - start;
    if start > 0 {
        quoted.push('…');
        caret_at += 1;
    }
    quoted.extend(&chars[start..end]);
    if end < chars.len() {
        quoted.push('…');
    }
    (quoted, caret_at)
}

/// The largest character boundary of `text` at or before byte `i`.
fn floor_char_boundary(text: &str, i: usize) -> usize {
    let mut i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}
