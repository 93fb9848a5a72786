//! `taskc fmt` and `taskc_lang::fmt::format`: the formatter is idempotent, keeps the program
//! (same IR text), keeps every comment exactly once, refuses files with syntax errors, and the
//! command's three modes (print, `--check`, `--write`) behave as documented.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use taskc_lang::fmt::format;
use taskc_lang::print::print_ir;
use taskc_lang::{Diagnostic, compile, parse};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn task_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "task"))
        .collect();
    files.sort();
    files
}

fn has_error(diags: &[Diagnostic]) -> bool {
    diags.iter().any(Diagnostic::is_error)
}

/// The comments of a source, as written, in order.
fn comments(source: &str) -> Vec<String> {
    let (file, _) = parse(0, source);
    let file = file.unwrap();
    file.comments
        .iter()
        .map(|c| source[c.span.start as usize..c.span.end as usize].to_string())
        .collect()
}

/// What checking says about a source: the IR text, or the codes and messages of its
/// diagnostics when it has an error.
fn meaning(source: &str) -> String {
    let (program, diags) = compile(0, source);
    match program {
        Some(program) if !has_error(&diags) => print_ir(&program),
        _ => diags
            .iter()
            .map(|d| format!("{:?} {} {}\n", d.severity, d.code, d.message))
            .collect(),
    }
}

/// Every property of the formatter on one source that parses without error.
fn assert_formats_well(name: &str, source: &str) -> String {
    let once = format(source).unwrap_or_else(|d| panic!("{name}: not formatted: {d:?}"));
    let (_, diags) = parse(0, &once);
    assert!(
        !has_error(&diags),
        "{name}: the output does not parse:\n{once}\n{diags:?}"
    );
    let twice = format(&once).unwrap();
    assert_eq!(once, twice, "{name}: formatting twice changes the text");
    assert_eq!(
        meaning(source),
        meaning(&once),
        "{name}: formatting changes the program:\n{once}"
    );
    // Every comment exactly once (a `//` comment moved above its line may change the order).
    let (mut before, mut after) = (comments(source), comments(&once));
    before.sort();
    after.sort();
    assert_eq!(
        before, after,
        "{name}: a comment is lost, duplicated or changed:\n{once}"
    );
    assert!(
        once.is_empty() || (once.ends_with('\n') && !once.ends_with("\n\n")),
        "{name}: {once:?}"
    );
    assert!(
        once.lines().all(|l| l == l.trim_end()),
        "{name}: trailing spaces:\n{once}"
    );
    once
}

#[test]
fn every_example_formats_idempotently_to_the_same_ir() {
    let files = task_files(&root().join("examples"));
    assert!(!files.is_empty());
    for path in files {
        let source = fs::read_to_string(&path).unwrap();
        assert_formats_well(&path.display().to_string(), &source);
    }
}

#[test]
fn every_bad_case_without_a_syntax_error_formats_idempotently_to_the_same_result() {
    let mut formatted = 0;
    let mut refused = 0;
    for path in task_files(&root().join("lang/tests/golden/bad")) {
        let source = fs::read_to_string(&path).unwrap();
        let name = path.display().to_string();
        let (_, diags) = parse(0, &source);
        if has_error(&diags) {
            // A syntax error: the file is not formatted.
            assert!(format(&source).is_err(), "{name}: formatted despite errors");
            refused += 1;
        } else {
            assert_formats_well(&name, &source);
            formatted += 1;
        }
    }
    assert!(
        formatted > 0 && refused > 0,
        "{formatted} formatted, {refused} refused"
    );
}

const MESSY: &str = "// header comment\n\n\n   use   std :: tiago\t// the robot\ndmp grasp from \"demos/grasp.dmp.json\"\n/* block\n   comment */\ntask reach :cartesian.position{axes world.xyz , frame.rx source fn( t )[ 0.5+0.1*t , (0.1 * sin(2*pi*t/5)) , 0.8 ] m gains M 1,D 80,K 300 bound velocity -0.5 m/s..0.5 m/s // trailing\n\n\n  // before level\n  level 0.3 }\ntask\trest: joint.position {\n\tsource zero, gains D 80 /* inline */ limits joints\n\t// before the brace\n}  // after the brace\npriority reach>rest\nrun{rate 500 Hz duration 10 s phase linear( tau : 6 s ) }\n// the end\n";

const MESSY_FORMATTED: &str = "// header comment\n\nuse std::tiago        // the robot\n\ndmp grasp from \"demos/grasp.dmp.json\"\n\n/* block\n   comment */\ntask reach: cartesian.position {\n    axes    world.xyz, frame.rx\n    source  fn(t) [0.5 + 0.1 * t, 0.1 * sin(2 * pi * t / 5), 0.8] m\n    gains   M 1, D 80, K 300\n    bound   velocity -0.5 m/s .. 0.5 m/s  // trailing\n\n    // before level\n    level   0.3\n}\n\ntask rest: joint.position {\n    source  zero\n    gains   D 80         /* inline */\n    limits  joints\n    // before the brace\n}  // after the brace\n\npriority reach > rest\n\nrun {\n    rate      500 Hz\n    duration  10 s\n    phase     linear(tau: 6 s)\n}\n// the end\n";

#[test]
fn a_messy_file_gets_the_canonical_layout() {
    let once = assert_formats_well("messy", MESSY);
    assert_eq!(once, MESSY_FORMATTED, "\n{once}");
}

#[test]
fn messy_inputs_keep_their_meaning_and_comments() {
    let cases = [
        "task a: joint.position { source fn(t) -t^2 + 2^-t - (t - (t - 1)) / (2 * (t + 1)) rad gains D 80 }\n",
        "task a: joint.position { source fn(t) (-t)^2 + t^(2^t) + (t^2)^3 - -t + ((((t)))) rad }\n",
        "task a: cartesian.pose {\n  axes world.xyz,world.rxryrz\n  source position: fn(t) [0.6, 0.1*t, 0.7] m, // first\n  orientation: init // second\n  gains.linear D 80\n  gains.angular M 1, D 80, K 300\n}\n",
        "task a: cartesian.position { axes world.xyz source [1e-3, 2.50, -0.0] m gains\n  M 1, // m\n  D 80 /* d */ , K 300 // k\n}\n",
        "/* a */ use std::tiago /* b */ // c\n\n\n// d\n\n\ntask a: joint.position { source zero /* e\n spans lines */ gains D 80 }\n\n// f\n\n// g\n",
        "task a: joint.position { source zero }\ntask b: joint.position { source init }\npriority a ~ b : 0.5\npriority matrix { a: [0, 0] // row a\n b: [1, 0] }\nrun { duration_law stretch(gain: 2, threshold: 0.01) phase linear() }\n",
        "task a: joint.position {}\ntask b: joint.position { // empty\n}\n",
        "",
        "// only a comment\n",
        "robot arm{model \"arm.urdf\" // the model\n base base_link joints[a,b] frame ee:tool\n\n\n home [0,1.5] }\ntask a: cartesian.position { source init }\n",
        "use std::tiago\nuse std::tasks\ntask rest: posture_damping // the lowest level\ntask b: hold_pose{gains D 1}\ntask c: joint.position\n",
        "use std::tiago\ntask a: joint.position {\n\n  source zero\n\n\n  gains D 80 // d\n\n  // limits next\n  limits joints\n\n}\n",
    ];
    for (n, case) in cases.iter().enumerate() {
        assert_formats_well(&format!("case {n}"), case);
    }
}

#[test]
fn robots_templates_and_blank_lines_get_the_canonical_layout() {
    let source = "use std::tasks\nrobot arm{model \"arm.urdf\" base base_link joints[a,b]\n\n frame ee:tool home [0,1.5] }\ntask rest: posture_damping  // low\ntask b: hold_pose{gains D 1\n\n\n level 0.5}\n";
    let expected = "use std::tasks\n\nrobot arm {\n    model   \"arm.urdf\"\n    base    base_link\n    joints  [a, b]\n\n    frame   ee: tool\n    home    [0, 1.5]\n}\n\ntask rest: posture_damping  // low\n\ntask b: hold_pose {\n    gains   D 1\n\n    level   0.5\n}\n";
    assert_eq!(assert_formats_well("robot", source), expected);
}

#[test]
fn trailing_comments_stay_on_their_block_line() {
    let source = "task a: cartesian.pose {\n  axes world.xyz,world.rxryrz\n  source position: fn(t) [0.6, 0.1*t, 0.7] m, // first\n  orientation: init // second\n  gains.linear D 80\n}\n";
    let expected = "task a: cartesian.pose {\n    axes    world.xyz, world.rxryrz\n    source  position: fn(t) [0.6, 0.1 * t, 0.7] m,  // first\n            orientation: init  // second\n    gains.linear   D 80\n}\n";
    assert_eq!(assert_formats_well("blocks", source), expected);
}

#[test]
fn a_long_fn_vector_puts_one_element_per_line_with_its_comments() {
    let source = "task a: cartesian.pose {\n  axes world.xyz,world.rxryrz\n  source position: fn(t) [0.6 + 0.1 * sin(2 * pi * t / 5) + 0.01 * cos(t), // x\n 0.1 * cos(2 * pi * t / 5) - 0.2, 0.7 + 0.05 * t] m, orientation: init\n}\n";
    let expected = "task a: cartesian.pose {\n    axes    world.xyz, world.rxryrz\n    source  position: fn(t) [0.6 + 0.1 * sin(2 * pi * t / 5) + 0.01 * cos(t),  // x\n                             0.1 * cos(2 * pi * t / 5) - 0.2,\n                             0.7 + 0.05 * t] m,\n            orientation: init\n}\n";
    assert_eq!(assert_formats_well("long", source), expected);
}

#[test]
fn a_file_with_a_syntax_error_is_not_formatted() {
    let broken = "task a: joint.position { source zero\n\ntask b: joint.position { gains D }\n";
    let diags = format(broken).unwrap_err();
    assert!(has_error(&diags));
    assert!(format("use std::tiago\ntask a joint.position {}\n").is_err());
}

// The command.

fn taskc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .output()
        .expect("taskc runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskc-fmt-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn fmt_prints_the_formatted_file_and_leaves_it_alone() {
    let d = dir("print");
    let f = write(&d, "messy.task", MESSY);
    let out = taskc(&["fmt", &f]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout), MESSY_FORMATTED);
    assert_eq!(fs::read_to_string(&f).unwrap(), MESSY);
}

#[test]
fn fmt_check_lists_the_files_that_would_change() {
    let d = dir("check");
    let messy = write(&d, "messy.task", MESSY);
    let clean = write(&d, "clean.task", MESSY_FORMATTED);
    let out = taskc(&["fmt", "--check", &messy, &clean]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&out.stdout), format!("{messy}\n"));
    assert_eq!(fs::read_to_string(&messy).unwrap(), MESSY);
    let out = taskc(&["fmt", "--check", &clean]);
    assert!(out.status.success());
    assert!(out.stdout.is_empty());
}

#[test]
fn fmt_write_rewrites_only_the_files_that_change() {
    let d = dir("write");
    let messy = write(&d, "messy.task", MESSY);
    let clean = write(&d, "clean.task", MESSY_FORMATTED);
    let before = fs::metadata(&clean).unwrap().modified().unwrap();
    let out = taskc(&["fmt", "--write", &messy, &clean]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(fs::read_to_string(&messy).unwrap(), MESSY_FORMATTED);
    assert_eq!(fs::read_to_string(&clean).unwrap(), MESSY_FORMATTED);
    assert_eq!(fs::metadata(&clean).unwrap().modified().unwrap(), before);
    // No temporary file is left behind.
    let names: Vec<_> = fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(taskc(&["fmt", "--check", &messy]).status.success());
}

#[test]
fn fmt_reports_errors_and_changes_nothing() {
    let d = dir("error");
    let broken_text = "task a: joint.position { gains D }\n";
    let broken = write(&d, "broken.task", broken_text);
    for mode in [None, Some("--check"), Some("--write")] {
        let mut args = vec!["fmt"];
        args.extend(mode);
        args.push(&broken);
        let out = taskc(&args);
        assert_eq!(out.status.code(), Some(1), "{mode:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("error"), "{mode:?}: {err}");
        assert!(out.stdout.is_empty(), "{mode:?}");
        assert_eq!(fs::read_to_string(&broken).unwrap(), broken_text);
    }
}

/// The examples are in the canonical layout (they were rewritten with `taskc fmt --write`;
/// their golden IR did not change).
#[test]
fn examples_are_formatted() {
    let mut args = vec!["fmt".to_string(), "--check".to_string()];
    for path in task_files(&root().join("examples")) {
        args.push(path.to_string_lossy().into_owned());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = taskc(&args);
    assert!(
        out.status.success(),
        "not in the canonical layout (run `taskc fmt --write examples/*.task`):\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
