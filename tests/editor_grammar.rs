//! The editor grammar in `editors/vscode/`: its files are valid JSON, every keyword and task
//! type of the language's grammar (`lang/src/grammar.pest`) is highlighted by it, and numbers
//! with units, comments and axes are matched as such.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use regex::Regex;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn json(path: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(root().join(path)).unwrap();
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The grammar's named `match` rules, compiled (TextMate's Oniguruma syntax, in the subset the
/// grammar uses, which the `regex` crate reads the same way).
fn rules() -> Vec<(String, Regex)> {
    let g = json("editors/vscode/syntaxes/task.tmLanguage.json");
    g["repository"]
        .as_object()
        .unwrap()
        .iter()
        .filter_map(|(name, rule)| {
            let m = rule["match"].as_str()?;
            Some((
                name.clone(),
                Regex::new(m).unwrap_or_else(|e| panic!("{name}: {e}")),
            ))
        })
        .collect()
}

/// The rule that matches all of `word`, if one does.
fn rule_of<'a>(rules: &'a [(String, Regex)], word: &str) -> Option<&'a str> {
    rules
        .iter()
        .find(|(_, r)| {
            r.find(word)
                .is_some_and(|m| m.start() == 0 && m.end() == word.len())
        })
        .map(|(n, _)| n.as_str())
}

#[test]
fn the_files_are_json_and_name_each_other() {
    let package = json("editors/vscode/package.json");
    json("editors/vscode/language-configuration.json");
    let grammar = json("editors/vscode/syntaxes/task.tmLanguage.json");
    assert_eq!(
        package["contributes"]["grammars"][0]["scopeName"],
        grammar["scopeName"]
    );
    assert_eq!(
        package["contributes"]["languages"][0]["extensions"][0],
        ".task"
    );
}

#[test]
fn every_keyword_and_task_type_of_the_language_is_highlighted() {
    let pest = std::fs::read_to_string(root().join("lang/src/grammar.pest")).unwrap();
    let keyword = Regex::new(r#"(?m)^(?:kw|src)_[a-z_]+\s*=\s*@\{\s*"([a-z_]+)""#).unwrap();
    let words: Vec<&str> = keyword
        .captures_iter(&pest)
        .map(|c| c.get(1).unwrap().as_str())
        .collect();
    assert!(words.len() > 25, "{words:?}");
    let types = Regex::new(r#""([a-z]+\.[a-z]+)""#).unwrap();
    let kinds: Vec<&str> = types
        .captures_iter(&pest)
        .map(|c| c.get(1).unwrap().as_str())
        .collect();
    assert!(kinds.contains(&"cartesian.pose"), "{kinds:?}");
    let rules = rules();
    for w in words.iter().chain(&kinds) {
        assert!(rule_of(&rules, w).is_some(), "`{w}` is not highlighted");
    }
    for kind in &kinds {
        assert_eq!(rule_of(&rules, kind), Some("task-type"), "{kind}");
    }
}

#[test]
fn quantities_comments_and_axes_are_matched() {
    let rules = rules();
    let quantity = &rules.iter().find(|(n, _)| n == "quantity").unwrap().1;
    for (text, number, unit) in [
        ("0.5 m", "0.5", Some("m")),
        ("80", "80", None),
        ("-1e-3 rad/s", "-1e-3", Some("rad/s")),
        ("300 N/m", "300", Some("N/m")),
    ] {
        let c = quantity.captures(text).unwrap();
        assert_eq!(c.get(1).unwrap().as_str(), number, "{text}");
        assert_eq!(c.get(2).map(|u| u.as_str()), unit, "{text}");
    }
    assert_eq!(rule_of(&rules, "// a comment"), Some("comment"));
    assert_eq!(rule_of(&rules, "world.xyz"), Some("axes"));
    assert_eq!(rule_of(&rules, "frame.rz"), Some("axes"));
    assert_eq!(rule_of(&rules, "std::tiago"), Some("path"));
}
