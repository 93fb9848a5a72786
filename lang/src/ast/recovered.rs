//! What error recovery left out of the tree, so checking can tell "not written" from "written
//! but unparseable" (see `LANGUAGE.md`, "How errors are reported").

use crate::Span;

/// A property of a task or robot body, or a setting of a run block, that was written but did
/// not parse (its syntax error is reported). It is left out of the item's properties; checking
/// does not report what its absence would cause (a missing required property, values that do
/// not fit the axes it would have set, …).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Broken {
    /// The first word of the text left out, as written: its keyword (`source`, `gains`,
    /// `rate`, …) or a word that is not one (`sourc`), which checking takes as "any property".
    /// Empty when the text left out holds no word (a stray `,`): no property was lost.
    pub key: String,
    /// The text left out.
    pub span: Span,
}

impl Broken {
    /// Whether this may be the property `key`: the same keyword, or a word that is none of
    /// `keywords` (the keywords of its item's body).
    pub fn may_be(&self, key: &str, keywords: &[&str]) -> bool {
        !self.key.is_empty() && (self.key == key || !keywords.contains(&self.key.as_str()))
    }
}

/// Whether any of `broken` may be the property `key` (see [`Broken::may_be`]).
pub fn any_may_be(broken: &[Broken], key: &str, keywords: &[&str]) -> bool {
    broken.iter().any(|b| b.may_be(key, keywords))
}

impl super::File {
    /// Whether the parser left nothing out: no item ([`super::File::dropped`]) and no
    /// property ([`super::TaskDecl::broken`] and the like). Only a complete file checks to a
    /// program.
    pub fn is_complete(&self) -> bool {
        self.dropped.is_empty()
            && self.items.iter().all(|i| match i {
                super::Item::Task(t) => t.broken.is_empty(),
                super::Item::Robot(r) => r.broken.is_empty(),
                super::Item::Run(r) => r.broken.is_empty(),
                _ => true,
            })
    }
}

/// The keywords of a task body.
pub const TASK_KEYWORDS: [&str; 10] = [
    "frame",
    "axes",
    "source",
    "gains",
    "bound",
    "limits",
    "level",
    "stiffness",
    "spring",
    "feedback",
];
/// The keywords of a robot body.
pub const ROBOT_KEYWORDS: [&str; 5] = ["model", "base", "joints", "frame", "home"];
/// The keywords of a run block.
pub const RUN_KEYWORDS: [&str; 6] = [
    "rate",
    "duration",
    "duration_law",
    "phase",
    "objective",
    "start",
];

/// A whole item (or text between items) left out of the tree because of a syntax error. Its
/// words are kept so checking does not report a name the item may have declared as unknown,
/// nor the absence of what it may have given (a robot, templates, priorities, a run block).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dropped {
    /// The text left out.
    pub span: Span,
    /// Every word of the text (names and keywords, outside strings and comments), each once.
    pub words: Vec<String>,
    /// Whether a line of the text starts with a word that is not an item keyword (a
    /// misspelled `tsk` or `us`): such an item may be of any kind.
    pub unknown_item: bool,
}

impl Dropped {
    /// Whether the text left out may hold an item starting with `keyword` (`use`, `robot`,
    /// `priority`, `run`, …).
    pub fn may_hold(&self, keyword: &str) -> bool {
        self.unknown_item || self.words.iter().any(|w| w == keyword)
    }

    /// Whether the text left out may declare `name`.
    pub fn may_declare(&self, name: &str) -> bool {
        self.words.iter().any(|w| w == name)
    }
}
