//! Name lookup helpers: edit distance and "did you mean" suggestions.

use crate::Diagnostic;
use crate::ast::Ident;

/// The Levenshtein distance between two strings, by characters.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest candidate within edit distance 2, if any (the first among equals).
pub(crate) fn suggest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|c| (edit_distance(name, c), *c))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// `task::ir::unknown_name` for `name`, a `what` ("task", "joint", …) not among `candidates`.
pub(crate) fn unknown(what: &str, name: &Ident, candidates: &[&str]) -> Diagnostic {
    let help = match suggest(&name.name, candidates) {
        Some(s) => format!("did you mean `{s}`?"),
        None if candidates.is_empty() => format!("no {what} is declared; declare one first"),
        None => {
            let list: Vec<String> = candidates.iter().map(|c| format!("`{c}`")).collect();
            format!("the known {what}s are {}", list.join(", "))
        }
    };
    Diagnostic::error(
        "task::ir::unknown_name",
        format!("unknown {what} `{}`", name.name),
        name.span,
    )
    .with_label(format!("no {what} has this name"))
    .with_help(help)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("reach", "reach"), 0);
        assert_eq!(edit_distance("raech", "reach"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn suggestions_within_two_edits() {
        assert_eq!(suggest("rech", &["reach", "rest"]), Some("reach"));
        assert_eq!(suggest("zzzzz", &["reach", "rest"]), None);
    }
}
