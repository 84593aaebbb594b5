//! Reading the project's input files: text of bounded size (so that a device or a stray
//! large file cannot exhaust memory), and UTF-8, with the place of the first bad byte.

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
