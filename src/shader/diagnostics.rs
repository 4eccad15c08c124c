//! Located shader errors: `path:line:col: message` plus the offending source line.

use std::fmt;

/// One shader error, located in the file that contains it (an imported module's own file when
/// the error is inside an import).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ShaderError {
    pub path: String,
    /// 1-based line; 0 when the error has no location (e.g. a missing file).
    pub line: usize,
    /// 1-based column, in characters.
    pub col: usize,
    pub message: String,
    /// The source line the error points at (empty without a location).
    #[serde(skip)]
    pub source_line: String,
}

impl ShaderError {
    pub fn unlocated(path: impl Into<String>, message: impl Into<String>) -> Self {
        ShaderError { path: path.into(), line: 0, col: 0, message: message.into(), source_line: String::new() }
    }

    /// Locates byte `offset` of `source` (clamped) and records its line.
    pub fn at_offset(path: impl Into<String>, source: &str, offset: usize, message: impl Into<String>) -> Self {
        let (line, col, text) = line_col(source, offset);
        ShaderError { path: path.into(), line, col, message: message.into(), source_line: text.to_owned() }
    }

    /// The error with its source line and a caret under the column.
    pub fn rendered(&self) -> String {
        self.to_string()
    }
}

impl fmt::Display for ShaderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            return write!(f, "{}: {}", self.path, self.message);
        }
        writeln!(f, "{}:{}:{}: {}", self.path, self.line, self.col, self.message)?;
        let gutter = self.line.to_string();
        writeln!(f, "{gutter} | {}", self.source_line)?;
        write!(f, "{} | {}^", " ".repeat(gutter.len()), " ".repeat(self.col.saturating_sub(1)))
    }
}

pub use crate::util::line_col;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        let s = "ab\ncde\n";
        assert_eq!(line_col(s, 0), (1, 1, "ab"));
        assert_eq!(line_col(s, 4), (2, 2, "cde"));
        assert_eq!(line_col(s, 999).0, 3);
    }
}
