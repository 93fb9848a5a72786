//! Byte offsets (the language's [`Span`]s) ↔ LSP positions (line, UTF-16 code unit).
//!
//! LSP counts a column in UTF-16 code units by default: `é` is one unit and two bytes, `🦾`
//! two units and four bytes. A [`LineIndex`] holds the byte offset of each line start; a
//! conversion scans one line only. Positions past a line's end clamp to it, offsets inside a
//! character to its start, so no client input can index out of the text.

use lsp_types::{Position, Range};
use taskc_lang::Span;

/// The line starts of one text.
#[derive(Debug, Clone)]
pub struct LineIndex {
    /// Byte offset of each line's first byte; `starts[0] == 0`.
    starts: Vec<usize>,
    /// The text's length in bytes.
    len: usize,
}

impl LineIndex {
    /// The index of `text`.
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex {
            starts,
            len: text.len(),
        }
    }

    /// The LSP position of byte `offset` of `text` (clamped to the text, and back to a
    /// character boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(self.len).min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self
            .starts
            .partition_point(|&s| s <= offset)
            .saturating_sub(1);
        let start = self.starts.get(line).copied().unwrap_or(0);
        let column: usize = text
            .get(start..offset)
            .map_or(0, |s| s.chars().map(char::len_utf16).sum());
        Position::new(to_u32(line), to_u32(column))
    }

    /// The byte offset of `position` in `text`: a column past the line's end is its end (before
    /// the line break), a line past the last line is the text's end.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let Some(&start) = self.starts.get(position.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(position.line as usize + 1)
            .map_or(text.len(), |&next| next.saturating_sub(1));
        let line = text.get(start..end.max(start)).unwrap_or("");
        let mut units = 0usize;
        for (i, c) in line.char_indices() {
            if units >= position.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        start + line.trim_end_matches('\r').len().min(line.len())
    }

    /// The LSP range of `span`.
    pub fn range(&self, text: &str, span: Span) -> Range {
        Range::new(
            self.position(text, span.start as usize),
            self.position(text, span.end.max(span.start) as usize),
        )
    }

    /// The range of the whole text.
    pub fn whole(&self, text: &str) -> Range {
        Range::new(Position::new(0, 0), self.position(text, text.len()))
    }
}

/// `n` as a u32 (LSP's integers), saturating.
fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units_after_non_ascii_text() {
        // `é` is 2 bytes and 1 unit, `🦾` 4 bytes and 2 units.
        let text = "// é🦾 x\ntask a: z\n";
        let index = LineIndex::new(text);
        let x = text.find('x').unwrap_or(0);
        assert_eq!(index.position(text, x), Position::new(0, 7));
        assert_eq!(index.offset(text, Position::new(0, 7)), x);
        let a = text.find("a:").unwrap_or(0);
        assert_eq!(index.position(text, a), Position::new(1, 5));
        assert_eq!(index.offset(text, Position::new(1, 5)), a);
        // Inside a surrogate pair or a multi-byte character: its start.
        assert_eq!(index.position(text, 4), Position::new(0, 3));
        assert_eq!(index.offset(text, Position::new(0, 5)), "// é".len() + 4);
    }

    #[test]
    fn positions_out_of_the_text_clamp() {
        let text = "ab\r\ncd";
        let index = LineIndex::new(text);
        assert_eq!(index.offset(text, Position::new(0, 99)), 2);
        assert_eq!(index.offset(text, Position::new(9, 0)), text.len());
        assert_eq!(index.position(text, 999), Position::new(1, 2));
        assert_eq!(index.whole(text).end, Position::new(1, 2));
        let empty = LineIndex::new("");
        assert_eq!(empty.position("", 5), Position::new(0, 0));
        assert_eq!(empty.offset("", Position::new(3, 3)), 0);
    }
}
