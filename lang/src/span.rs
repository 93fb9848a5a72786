//! [`Span`]: the byte range every AST node, IR item and diagnostic carries. Its own module so
//! that the AST, the IR, the printer and the diagnostics depend on it and not on each other.

/// A byte range in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// Index of the file in the session's file table.
    pub file: u32,
    /// First byte.
    pub start: u32,
    /// One past the last byte.
    pub end: u32,
}

impl Span {
    /// The span from `start` to `end` in `file`.
    pub fn new(file: u32, start: u32, end: u32) -> Self {
        Span { file, start, end }
    }

    /// Length in bytes.
    pub fn len(&self) -> u32 {
        self.end.saturating_sub(self.start)
    }

    /// Whether the span covers no byte.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::Span;

    #[test]
    fn length_of_spans() {
        assert_eq!(Span::new(0, 3, 7).len(), 4);
        assert!(Span::new(0, 5, 5).is_empty());
        assert_eq!(Span::new(0, 7, 3).len(), 0);
    }
}
