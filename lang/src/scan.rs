//! A small hand-written pass over the raw text, run before pest.
//!
//! It knows just enough of the lexical syntax (comments, strings, brackets) to
//! - collect every comment into the side table of [`crate::ast::File`];
//! - cut the file into chunks, one before every line that starts with an item keyword
//!   (`use robot dmp task priority run`) at column 0 outside comments (strings cannot span lines),
//!   so each chunk is parsed on its own and a broken item costs only its own chunk;
//! - find lexical errors pest would report poorly (an unterminated string or block comment, an
//!   unknown escape) and nesting deep enough to exhaust the stack, which keeps such a chunk
//!   away from pest altogether.

use crate::Span;
use crate::ast::{Comment, CommentKind};
use crate::diagnostic::Diagnostic;

/// Brackets (`(`, `[`, `{`) nested deeper than this in one item are refused.
pub(crate) const MAX_NESTING: usize = 32;

/// The words that start a top-level item.
pub(crate) const ITEM_KEYWORDS: [&str; 6] = ["use", "robot", "dmp", "task", "priority", "run"];

/// The result of the scan.
pub(crate) struct Scan {
    /// Every complete comment, in source order.
    pub comments: Vec<Comment>,
    /// The chunks, covering the whole source in order.
    pub chunks: Vec<Chunk>,
}

/// A byte range of the source holding whole items (or the text before the first item).
pub(crate) struct Chunk {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
    /// The first lexical error inside the chunk, if any; pest does not see such a chunk.
    pub error: Option<Diagnostic>,
}

/// `text` for a message: as written, unless it holds control characters.
fn shown(text: &str) -> String {
    if text.chars().any(char::is_control) {
        text.escape_debug().to_string()
    } else {
        text.to_string()
    }
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Whether an item keyword starts at `i` (followed by a non-name character or the end).
fn item_keyword_at(bytes: &[u8], i: usize) -> bool {
    ITEM_KEYWORDS.iter().any(|kw| {
        let end = i + kw.len();
        bytes.get(i..end) == Some(kw.as_bytes())
            && bytes.get(end).is_none_or(|&b| !is_ident_byte(b))
    })
}

/// Byte length of the character starting at `i` (1 past the end or inside a character).
fn char_len(source: &str, i: usize) -> usize {
    source
        .get(i..)
        .and_then(|rest| rest.chars().next())
        .map_or(1, char::len_utf8)
}

struct Scanner<'s> {
    file: u32,
    source: &'s str,
    comments: Vec<Comment>,
    chunks: Vec<Chunk>,
    chunk_start: usize,
    chunk_error: Option<Diagnostic>,
    depth: usize,
}

impl Scanner<'_> {
    fn span(&self, start: usize, end: usize) -> Span {
        // The caller guarantees the source fits in u32.
        Span::new(self.file, start as u32, end as u32)
    }

    fn error(&mut self, diagnostic: Diagnostic) {
        if self.chunk_error.is_none() {
            self.chunk_error = Some(diagnostic);
        }
    }

    fn close_chunk(&mut self, end: usize) {
        self.chunks.push(Chunk {
            start: self.chunk_start,
            end,
            error: self.chunk_error.take(),
        });
        self.chunk_start = end;
        self.depth = 0;
    }

    /// Scans a string literal whose `"` is at `start`; returns the index after it.
    fn string(&mut self, start: usize) -> usize {
        let bytes = self.source.as_bytes();
        let mut i = start + 1;
        loop {
            match bytes.get(i) {
                Some(b'"') => return i + 1,
                Some(b'\\') => {
                    match bytes.get(i + 1) {
                        Some(b'"' | b'\\') => i += 2,
                        Some(b'\n') | None => i += 1,
                        Some(_) => {
                            let end = i + 1 + char_len(self.source, i + 1);
                            let escape = self.source.get(i..end).unwrap_or("\\");
                            let d = Diagnostic::error(
                            "task::syntax::invalid_escape",
                            format!("unknown escape `{}` in a string", shown(escape)),
                            self.span(i, end),
                        )
                        .with_label("not an escape")
                        .with_help("the escapes are `\\\"` and `\\\\`; write other characters as they are");
                            self.error(d);
                            i = end;
                        }
                    }
                }
                Some(b'\n') | None => {
                    let mut end = i;
                    if end > start + 1 && bytes.get(end - 1) == Some(&b'\r') {
                        end -= 1;
                    }
                    let d = Diagnostic::error(
                        "task::syntax::unterminated_string",
                        "unterminated string",
                        self.span(start, end),
                    )
                    .with_label("this string has no closing `\"`")
                    .with_help(
                        "close the string with `\"` on the same line (strings cannot span lines)",
                    );
                    self.error(d);
                    return i;
                }
                Some(_) => i += 1,
            }
        }
    }

    fn run(mut self) -> Scan {
        let bytes = self.source.as_bytes();
        let mut i = 0;
        let mut line_start = true;
        while i < bytes.len() {
            if line_start && i > self.chunk_start && item_keyword_at(bytes, i) {
                self.close_chunk(i);
            }
            line_start = false;
            match bytes[i] {
                b'\n' => {
                    line_start = true;
                    i += 1;
                }
                b'/' if bytes.get(i + 1) == Some(&b'/') => {
                    let end = bytes[i..]
                        .iter()
                        .position(|&b| b == b'\n')
                        .map_or(bytes.len(), |p| i + p);
                    let text = self.source.get(i + 2..end).unwrap_or_default();
                    self.comments.push(Comment {
                        kind: CommentKind::Line,
                        text: text.strip_suffix('\r').unwrap_or(text).to_string(),
                        span: self.span(i, end),
                    });
                    i = end;
                }
                b'/' if bytes.get(i + 1) == Some(&b'*') => {
                    match self.source.get(i + 2..).and_then(|rest| rest.find("*/")) {
                        Some(p) => {
                            let end = i + 2 + p + 2;
                            self.comments.push(Comment {
                                kind: CommentKind::Block,
                                text: self.source.get(i + 2..end - 2).unwrap_or_default().into(),
                                span: self.span(i, end),
                            });
                            i = end;
                        }
                        None => {
                            let d = Diagnostic::error(
                                "task::syntax::unterminated_comment",
                                "unterminated block comment",
                                self.span(i, i + 2),
                            )
                            .with_label("this comment has no closing `*/`")
                            .with_help("close the comment with `*/` (block comments do not nest)");
                            self.error(d);
                            i = bytes.len();
                        }
                    }
                }
                b'"' => i = self.string(i),
                b'(' | b'[' | b'{' => {
                    self.depth += 1;
                    if self.depth > MAX_NESTING {
                        let d = Diagnostic::error(
                            "task::syntax::nesting_too_deep",
                            format!("brackets nested deeper than {MAX_NESTING} levels"),
                            self.span(i, i + 1),
                        )
                        .with_label("too deep")
                        .with_help("remove redundant parentheses or split the expression");
                        self.error(d);
                    }
                    i += 1;
                }
                b')' | b']' | b'}' => {
                    self.depth = self.depth.saturating_sub(1);
                    i += 1;
                }
                _ => i += 1,
            }
        }
        self.close_chunk(bytes.len());
        Scan {
            comments: self.comments,
            chunks: self.chunks,
        }
    }
}

/// Scans `source` (at most `u32::MAX` bytes) of file `file`.
pub(crate) fn scan(file: u32, source: &str) -> Scan {
    Scanner {
        file,
        source,
        comments: Vec::new(),
        chunks: Vec::new(),
        chunk_start: 0,
        chunk_error: None,
        depth: 0,
    }
    .run()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chunks(source: &str) -> Vec<&str> {
        scan(0, source)
            .chunks
            .iter()
            .map(|c| &source[c.start..c.end])
            .collect()
    }

    #[test]
    fn cuts_before_item_keywords_at_column_zero_only() {
        let src = "// head\nuse std::tiago\ntask a: joint.position {\n  run\n}\nrunner\nrun { }";
        assert_eq!(
            chunks(src),
            vec![
                "// head\n",
                "use std::tiago\n",
                "task a: joint.position {\n  run\n}\nrunner\n",
                "run { }"
            ]
        );
    }

    #[test]
    fn ignores_keywords_inside_block_comments() {
        let src = "use a\n/*\ntask x\n*/\nrun {}";
        assert_eq!(chunks(src), vec!["use a\n/*\ntask x\n*/\n", "run {}"]);
    }

    #[test]
    fn collects_comments_but_not_inside_strings() {
        let s = scan(0, "dmp g from \"a//b\" // tail\r\n/* block\n */ use x");
        let texts: Vec<_> = s
            .comments
            .iter()
            .map(|c| (c.kind, c.text.as_str()))
            .collect();
        assert_eq!(
            texts,
            vec![
                (CommentKind::Line, " tail"),
                (CommentKind::Block, " block\n ")
            ]
        );
        assert_eq!(s.comments[0].span, Span::new(0, 18, 26));
    }

    #[test]
    fn reports_lexical_errors_once_per_chunk() {
        let s = scan(0, "dmp g from \"abc\ndmp h from \"a\\n\" \"x\ntask /* open");
        let codes: Vec<_> = s
            .chunks
            .iter()
            .map(|c| c.error.as_ref().map(|d| (d.code, d.span.start, d.span.end)))
            .collect();
        assert_eq!(
            codes,
            vec![
                Some(("task::syntax::unterminated_string", 11, 15)),
                Some(("task::syntax::invalid_escape", 29, 31)),
                Some(("task::syntax::unterminated_comment", 41, 43)),
            ]
        );
        let escape = s.chunks[1].error.as_ref().map(|d| d.message.as_str());
        assert_eq!(escape, Some("unknown escape `\\n` in a string"));
    }

    #[test]
    fn refuses_deep_nesting() {
        let src = format!("task a {}", "(".repeat(MAX_NESTING + 5));
        let s = scan(0, &src);
        let d = s.chunks[0].error.as_ref().expect("an error");
        assert_eq!(d.code, "task::syntax::nesting_too_deep");
        assert_eq!(d.span.start as usize, 7 + MAX_NESTING);
    }
}
