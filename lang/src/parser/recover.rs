//! Recovery inside an item: which property to leave out after a syntax error.
//!
//! pest stops at the first error of a chunk. When the error lies inside the body of a `task`,
//! a `robot` or a `run` block, [`cut`] finds the property (or setting) it belongs to: the text
//! from that property's keyword to the next property's keyword, or to the body's `}`. The
//! parser blanks that text (same length, so every span stays right), records it as an
//! [`ast::Broken`](crate::ast::Broken) of the item and parses the chunk again; each round
//! reports one error and removes at least one token, so it ends. An error anywhere else (the
//! header, a missing `}`, text after the body) drops the whole item as before, recorded as a
//! [`Dropped`] with its words ([`dropped`]).
//!
//! A property keyword is a body keyword (`source`, `gains`, …; `rate`, …; `model`, …) not
//! after a `.` (but after `..`) nor before a `:` (an argument key) nor, except
//! `gains.linear`, before a `.` (`axes frame.xyz`). A name in an expression that happens to be a keyword splits a property
//! in two; that costs at most one more diagnostic.

use crate::Span;
use crate::ast::{Dropped, ROBOT_KEYWORDS, RUN_KEYWORDS, TASK_KEYWORDS};
use crate::scan::ITEM_KEYWORDS;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// Letters, digits and `_`.
    Word,
    /// A string literal.
    Str,
    /// Any other character.
    Punct(u8),
}

struct Token {
    start: usize,
    end: usize,
    kind: Kind,
    /// Whether it starts at column 0.
    line_start: bool,
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The tokens of `text`, comments and whitespace left out. Never fails: an unterminated
/// string ends at its line, an unterminated comment at the end.
fn tokens(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        let line_start = i == 0 || bytes[i - 1] == b'\n';
        let start = i;
        let kind = match b {
            b' ' | b'\t' | b'\r' | b'\n' => {
                i += 1;
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = bytes[i..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(bytes.len(), |p| i + p);
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i = text
                    .get(i + 2..)
                    .and_then(|rest| rest.find("*/"))
                    .map_or(bytes.len(), |p| i + 2 + p + 2);
                continue;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                i = (i + 1).min(bytes.len());
                Kind::Str
            }
            _ if is_word_byte(b) => {
                while i < bytes.len() && is_word_byte(bytes[i]) {
                    i += 1;
                }
                Kind::Word
            }
            _ => {
                i += text
                    .get(i..)
                    .and_then(|r| r.chars().next())
                    .map_or(1, char::len_utf8);
                Kind::Punct(b)
            }
        };
        out.push(Token {
            start,
            end: i.min(bytes.len()),
            kind,
            line_start,
        });
    }
    out
}

/// The text of a word token that is a name or a keyword (starts with a letter or `_`).
fn name<'t>(text: &'t str, t: &Token) -> Option<&'t str> {
    let s = text.get(t.start..t.end)?;
    (t.kind == Kind::Word && s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
        .then_some(s)
}

/// The words of a chunk `text` left out, which starts at byte `offset` of file `file`.
pub(super) fn dropped(file: u32, offset: usize, text: &str) -> Dropped {
    let at = |i: usize| u32::try_from(offset + i).unwrap_or(u32::MAX);
    let mut words: Vec<String> = Vec::new();
    let mut unknown_item = false;
    for t in &tokens(text) {
        if t.line_start && t.kind == Kind::Word {
            let w = text.get(t.start..t.end).unwrap_or_default();
            unknown_item |= !ITEM_KEYWORDS.contains(&w);
        }
        if let Some(w) = name(text, t)
            && !words.iter().any(|x| x == w)
        {
            words.push(w.to_string());
        }
    }
    Dropped {
        span: Span::new(file, at(0), at(text.len())),
        words,
        unknown_item,
    }
}

/// A property to leave out: bytes `start..end` of the chunk, and its key (see
/// [`crate::ast::Broken::key`]).
pub(super) struct Cut {
    pub start: usize,
    pub end: usize,
    pub key: String,
}

/// The property of the chunk `text` that holds the syntax error at byte `at`, if the error
/// lies inside a body; `may_start` says whether pest would have taken a new property at `at`.
pub(super) fn cut(text: &str, at: usize, may_start: bool) -> Option<Cut> {
    let toks = tokens(text);
    let keywords: &[&str] = match toks.first().and_then(|t| name(text, t)) {
        Some("task") => &TASK_KEYWORDS,
        Some("robot") => &ROBOT_KEYWORDS,
        Some("run") => &RUN_KEYWORDS,
        _ => return None,
    };
    let open = toks.iter().position(|t| t.kind == Kind::Punct(b'{'))?;
    let close = open
        + 1
        + toks[open + 1..]
            .iter()
            .position(|t| t.kind == Kind::Punct(b'}'))?;
    let body = &toks[open + 1..close];
    if toks[open].start >= at
        || toks[close].start < at
        || body.iter().any(|t| t.kind == Kind::Punct(b'{'))
    {
        return None;
    }
    let punct = |i: usize, c: u8| toks.get(i).is_some_and(|t| t.kind == Kind::Punct(c));
    let is_start = |i: usize| {
        let Some(w) = name(text, &toks[i]) else {
            return false;
        };
        // After a `.` of a dotted word (`world.frame`), but not after `..` (`.. level`).
        let dotted = punct(i - 1, b'.') && !(i >= 2 && punct(i - 2, b'.'));
        keywords.contains(&w)
            && !dotted
            && !punct(i + 1, b':')
            && (!punct(i + 1, b'.') || w == "gains")
    };
    let starts: Vec<usize> = (open + 1..close).filter(|&i| is_start(i)).collect();
    // The token at the error (or the first after it, when pest stopped in whitespace).
    let a = (open + 1..close)
        .find(|&i| toks[i].end > at)
        .unwrap_or(close);
    let next_start = |i: usize| starts.iter().copied().find(|&s| s > i).unwrap_or(close);
    let (first, last) = if starts.contains(&a) {
        // The property before is incomplete: `gains D frame ee`.
        let s = starts.iter().copied().rev().find(|&s| s < a)?;
        (s, a)
    } else if may_start && a < close && name(text, &toks[a]).is_some() {
        // A word where a property could start, but no keyword: `sourc zero`.
        (a, next_start(a))
    } else {
        let s = starts
            .iter()
            .copied()
            .rev()
            .find(|&s| s < a)
            .unwrap_or(open + 1);
        (s, next_start(a))
    };
    let cut = &toks[first..last];
    if cut.is_empty()
        || cut
            .iter()
            .any(|t| name(text, t).is_some_and(|w| ITEM_KEYWORDS.contains(&w)))
    {
        return None;
    }
    let key = cut
        .iter()
        .find_map(|t| name(text, t))
        .unwrap_or_default()
        .to_string();
    Some(Cut {
        start: cut[0].start,
        end: cut[cut.len() - 1].end,
        key,
    })
}

/// `text` with bytes `start..end` replaced by spaces (line breaks kept).
pub(super) fn blank(text: &mut String, start: usize, end: usize) {
    let mut bytes = std::mem::take(text).into_bytes();
    for b in bytes.iter_mut().take(end).skip(start) {
        if *b != b'\n' {
            *b = b' ';
        }
    }
    // Only whole characters are blanked (the cut is at token boundaries), so this holds.
    *text = String::from_utf8(bytes).unwrap_or_default();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The text and key of the cut for an error at the first `at` marker of `text`.
    fn cut_at(text: &str, marker: &str, may_start: bool) -> Option<(String, String)> {
        let at = text.find(marker).expect("the marker");
        cut(text, at, may_start).map(|c| (text[c.start..c.end].to_string(), c.key))
    }

    fn some(text: &str, key: &str) -> Option<(String, String)> {
        Some((text.to_string(), key.to_string()))
    }

    #[test]
    fn a_property_runs_from_its_keyword_to_the_next() {
        let t = "task a: joint.position { axes joints.all  gains D 80 K  level 0.5 }";
        assert_eq!(cut_at(t, "K", true), some("K", "K"));
        assert_eq!(cut_at(t, "K", false), some("gains D 80 K", "gains"));
        // An error at a keyword belongs to the property before it.
        let t = "task a: cartesian.position { gains D frame ee }";
        assert_eq!(cut_at(t, "frame", false), some("gains D", "gains"));
        // Up to the `}` for the last one; `frame.` and `..` do not end it early.
        let t = "task a: cartesian.position { axes frame.xyz, world.q }";
        assert_eq!(
            cut_at(t, "q }", false),
            some("axes frame.xyz, world.q", "axes")
        );
        let t = "task a: cartesian.position { bound velocity -1 m/s .. level 0.5 }";
        assert_eq!(
            cut_at(t, "level", false),
            some("bound velocity -1 m/s ..", "bound")
        );
    }

    #[test]
    fn settings_and_robot_properties_too_but_argument_keys_are_not_keywords() {
        let t = "run { phase hold(start: 0.5 rate 5 Hz }";
        assert_eq!(
            cut_at(t, "rate", false),
            some("phase hold(start: 0.5", "phase")
        );
        let t = "robot r { joints [a, b  frame ee: tool }";
        assert_eq!(cut_at(t, "frame", false), some("joints [a, b", "joints"));
        // Punctuation alone holds no property.
        let t = "task a: joint.position { , level 0.5 }";
        assert_eq!(cut_at(t, ",", true), some(",", ""));
    }

    #[test]
    fn errors_outside_a_body_are_not_cut() {
        assert_eq!(
            cut_at("task a joint.position { level 0.5 }", "joint", false),
            None
        );
        assert_eq!(
            cut_at("task a: joint.position { level 0.5 } x", "x", false),
            None
        );
        assert_eq!(
            cut_at("task a: joint.position { level", "level", false),
            None
        );
        assert_eq!(cut_at("priority matrix { a: [1 }", "}", false), None);
        assert_eq!(cut_at("dmp g from 5", "5", false), None);
    }

    #[test]
    fn dropped_text_keeps_its_words_and_whether_its_kind_is_known() {
        let d = dropped(3, 10, "task b cartesian.position { axes world.z } // c\n");
        assert_eq!(d.span, Span::new(3, 10, 58));
        assert!(d.may_declare("b") && !d.may_declare("c") && !d.unknown_item);
        assert!(d.may_hold("task") && !d.may_hold("priority"));
        let d = dropped(0, 0, "priorty a > b\n");
        assert!(d.unknown_item && d.may_hold("use") && d.may_declare("b"));
    }
}
