//! `taskc_lang::parse` on malformed and hostile input: every diagnostic well formed, random
//! bytes, and random mutations of the full example; never a panic.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_lang::{Diagnostic, parse, render};

/// The full example of the syntax (shared by the parse and check tests).
const EXAMPLE: &str = include_str!("fixtures/full_example.task");

/// Every diagnostic has a code, a label, a help line and a span inside the source.
fn well_formed(source: &str, diags: &[Diagnostic]) {
    for d in diags {
        assert!(d.code.starts_with("task::syntax::"), "{d:?}");
        assert!(
            !d.message.is_empty() && !d.label.is_empty() && !d.help.is_empty(),
            "{d:?}"
        );
        assert!(d.span.start <= d.span.end, "{d:?}");
        assert!(
            d.span.end as usize <= source.len(),
            "{d:?} beyond {}",
            source.len()
        );
        assert!(source.is_char_boundary(d.span.start as usize), "{d:?}");
        assert!(source.is_char_boundary(d.span.end as usize), "{d:?}");
        assert!(
            !d.message.contains('\u{1b}') && !d.help.contains('\u{1b}'),
            "{d:?}"
        );
    }
    let _ = render(diags, "x.task", source);
}

/// What the parser left out lies inside the source, a broken property inside its item; a
/// file with something left out has an error, a complete file only errors that keep their item
/// (checks of one token).
fn recovered_well(source: &str, file: &taskc_lang::ast::File, diags: &[Diagnostic]) {
    use taskc_lang::ast::Item;
    let inside = |s: taskc_lang::Span, outer: taskc_lang::Span| {
        outer.start <= s.start && s.start <= s.end && s.end <= outer.end
    };
    let whole = taskc_lang::Span::new(3, 0, u32::try_from(source.len()).unwrap());
    for d in &file.dropped {
        assert!(inside(d.span, whole), "{d:?}");
    }
    for item in &file.items {
        let broken = match item {
            Item::Task(t) => &t.broken,
            Item::Robot(r) => &r.broken,
            Item::Run(r) => &r.broken,
            _ => continue,
        };
        for b in broken {
            assert!(
                inside(b.span, item.span()),
                "{b:?} outside {:?}",
                item.span()
            );
        }
    }
    if file.is_complete() {
        assert!(broken_less(diags), "{diags:?}");
    } else {
        assert!(
            diags.iter().any(|d| d.is_error()),
            "left out without an error"
        );
    }
}

/// Whether every error is one that keeps its item whole (a check of one token); true for none.
fn broken_less(diags: &[Diagnostic]) -> bool {
    diags.iter().filter(|d| d.is_error()).all(|d| {
        matches!(
            d.code,
            "task::syntax::unknown_unit"
                | "task::syntax::unknown_function"
                | "task::syntax::number_out_of_range"
        )
    })
}

#[test]
fn malformed_inputs_give_diagnostics_and_never_panic() {
    let deep = format!(
        "task a: joint.position {{ source fn(t) {}t }}",
        "(".repeat(10_000)
    );
    let deep_close = format!(
        "task a: joint.position {{ source fn(t) {}t{} }}",
        "(".repeat(10_000),
        ")".repeat(10_000)
    );
    let cases: Vec<(&str, String, Option<&str>)> = vec![
        (
            "unterminated string",
            "dmp g from \"demos/g.json\n".into(),
            Some("task::syntax::unterminated_string"),
        ),
        (
            "missing }",
            "task a: joint.position {\n  source zero\n".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "task without a name",
            "task : joint.position { }".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "unknown unit",
            "task a: joint.position { source 5 furlongs }".into(),
            Some("task::syntax::unknown_unit"),
        ),
        (
            "gains M",
            "task a: joint.position { gains M }".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "axes world.q",
            "task a: cartesian.position { axes world.q }".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "stray @",
            "use std::tiago @".into(),
            Some("task::syntax::invalid_character"),
        ),
        (
            "unterminated comment",
            "use std::tiago /* never closed\nrun {}".into(),
            Some("task::syntax::unterminated_comment"),
        ),
        (
            "bad escape",
            r#"dmp g from "a\nb""#.into(),
            Some("task::syntax::invalid_escape"),
        ),
        (
            "keyword as name",
            "task run: joint.position { }".into(),
            Some("task::syntax::keyword_as_name"),
        ),
        (
            // (A misspelt type such as `cartesian.posit` parses as a template base; checking
            // reports it with a suggestion.)
            "no task type",
            "task a: 5 { }".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "unknown function",
            "task a: joint.position { source fn(t) sine(t) }".into(),
            Some("task::syntax::unknown_function"),
        ),
        (
            "priority without operator",
            "priority a b".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "range without ..",
            "task a: joint.position { bound velocity -1 1 }".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "garbage item",
            "foo bar baz".into(),
            Some("task::syntax::unexpected"),
        ),
        ("deep nesting", deep, Some("task::syntax::nesting_too_deep")),
        (
            "deep balanced nesting",
            deep_close,
            Some("task::syntax::nesting_too_deep"),
        ),
        (
            "unclosed run",
            "run { rate 500 Hz".into(),
            Some("task::syntax::unexpected"),
        ),
        (
            "non-ASCII name",
            "task é: joint.position {}".into(),
            Some("task::syntax::invalid_character"),
        ),
        ("empty file", String::new(), None),
        ("only comments", "// nothing\n/* at\n all */\n".into(), None),
        ("only whitespace", " \n\t\r\n".into(), None),
    ];
    assert!(cases.len() >= 15);
    for (what, source, code) in &cases {
        let (file, diags) = parse(0, source);
        assert!(file.is_some(), "{what}");
        well_formed(source, &diags);
        match code {
            Some(code) => {
                assert!(!diags.is_empty(), "{what}: no diagnostic");
                assert_eq!(
                    diags[0].code,
                    *code,
                    "{what}: {}",
                    render(&diags, "x.task", source)
                );
            }
            None => {
                assert!(diags.is_empty(), "{what}: {diags:?}");
                assert!(file.is_some_and(|f| f.items.is_empty()), "{what}");
            }
        }
    }
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

#[test]
fn a_megabyte_of_random_bytes_does_not_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let bytes: Vec<u8> = (0..1 << 20).map(|_| rng.next() as u8).collect();
    let source = String::from_utf8_lossy(&bytes).into_owned();
    let (file, diags) = parse(0, &source);
    assert!(file.is_some());
    assert!(!diags.is_empty());
    well_formed(&source, &diags);
    // Random text made of the language's own characters and words.
    let pieces = [
        "task ",
        "run ",
        "{",
        "}",
        "(",
        ")",
        "[",
        "]",
        ",",
        ":",
        ".",
        "..",
        "-",
        "1.5",
        "t",
        "\n",
        " ",
        "\"",
        "/*",
        "*/",
        "//",
        "m/s",
        "fn(t)",
        "world.xyz",
        "gains",
        "D",
    ];
    let mut source = String::new();
    while source.len() < 1 << 20 {
        source.push_str(pieces[rng.below(pieces.len())]);
    }
    let (file, diags) = parse(0, &source);
    assert!(file.is_some());
    well_formed(&source, &diags);
}

#[test]
fn two_thousand_random_mutations_of_the_example_never_panic() {
    let tokens = [
        "{",
        "}",
        "(",
        ")",
        "[",
        "]",
        ",",
        ":",
        "..",
        ".",
        "\"",
        "/*",
        "*/",
        "//",
        "-",
        "^",
        "task",
        "run",
        "priority",
        "gains",
        "axes",
        "source",
        "fn(t)",
        "zero",
        "1e-3",
        "m/s",
        "furlongs",
        "@",
        "é",
        "\n",
        "\t",
        "joints.all",
        "world.q",
        "~",
        ">",
        "0.5",
        "robot",
        "model",
        "home",
        "frame ee: ee_link",
        "task rest: posture_damping\n",
    ];
    // The seeds: the example and the standard library's modules.
    let seeds = [
        EXAMPLE,
        taskc_stdlib::module("std::tiago").unwrap(),
        taskc_stdlib::module("std::tasks").unwrap(),
    ];
    let mut rng = Rng(42);
    let mut parsed_clean = 0;
    for round in 0..2000 {
        let mut s = seeds[round % seeds.len()].to_string();
        for _ in 0..1 + rng.below(3) {
            let mut at = rng.below(s.len() + 1);
            while !s.is_char_boundary(at) {
                at -= 1;
            }
            let next =
                |s: &str, at: usize| s[at..].chars().next().map_or(at, |c| at + c.len_utf8());
            match rng.below(5) {
                0 => {
                    let end = next(&s, at);
                    s.replace_range(at..end, "");
                }
                1 => s.insert(at, (b' ' + rng.below(95) as u8) as char),
                2 => {
                    let end = next(&s, at);
                    s.replace_range(at..end, &((b' ' + rng.below(95) as u8) as char).to_string());
                }
                3 => s.insert_str(at, tokens[rng.below(tokens.len())]),
                _ => {
                    // Delete a whole word.
                    let end = s[at..]
                        .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                        .map_or(s.len(), |p| at + p.max(1));
                    let end = if s.is_char_boundary(end) {
                        end
                    } else {
                        next(&s, at)
                    };
                    s.replace_range(at..end, "");
                }
            }
        }
        let (file, diags) = parse(3, &s);
        let file = file.expect("an AST");
        well_formed(&s, &diags);
        assert!(diags.iter().all(|d| d.span.file == 3));
        recovered_well(&s, &file, &diags);
        let _ = taskc_lang::compile(3, &s);
        if diags.is_empty() {
            parsed_clean += 1;
        }
    }
    // Some mutations (inside comments, say) leave a valid file: the test sees both outcomes.
    assert!(parsed_clean > 0 && parsed_clean < 2000, "{parsed_clean}");
}
