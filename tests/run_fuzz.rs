//! A run-level fuzz test: seeded mutations of the examples, each run for 0.2 s on the kinematic
//! robot by the built `taskc`. Whatever a mutant is, `taskc run` must end with 0 (it ran), 1 (a
//! diagnostic or a failed run, with a message) or 2 (a usage error): never a panic, an abort, a
//! signal or a hang.
//!
//! `cargo test -p taskc --test run_fuzz` runs [`MUTANTS`] of them. A longer run, not part of CI:
//! `TASKC_FUZZ_MUTANTS=5000 TASKC_FUZZ_SEED=7 cargo test --release -p taskc --test run_fuzz -- --nocapture`.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mutants per `cargo test`.
const MUTANTS: usize = 300;
/// The longest a mutant may take, wall clock (a debug build, a loaded machine).
const TIMEOUT: Duration = Duration::from_secs(60);

/// Values a number is replaced by: the edges of every range a spec can carry.
const NUMBERS: [&str; 22] = [
    "0", "-0", "1", "-1", "2", "0.5", "-4", "1e-300", "5e-324", "1e-9", "1e6", "1e12", "1e21",
    "1e300", "1e308", "-1e308", "1e4", "100000", "9", "0.001", "3.5", "1e-3",
];
/// Units a unit is replaced by.
const UNITS: [&str; 12] = [
    "ms", "s", "Hz", "kHz", "m", "cm", "mm", "deg", "rad", "N", "m/s", "1/s",
];

/// The examples that check clean and whose DMP files exist.
fn examples() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .chain(std::fs::read_dir(root.join("priorities")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "task"))
        .collect();
    files.sort();
    files
        .into_iter()
        .filter(|p| p.parent() == Some(root.as_path()))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// Byte ranges of the numbers in `text` (outside comments).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_comment = false;
    while i < b.len() {
        if b[i] == b'\n' {
            in_comment = false;
        }
        if !in_comment && b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            in_comment = true;
        }
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if in_comment || !starts {
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
            i += 1;
        }
        if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
            let mut j = i + 1;
            if j < b.len() && (b[j] == b'-' || b[j] == b'+') {
                j += 1;
            }
            if j < b.len() && b[j].is_ascii_digit() {
                i = j;
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
        }
        out.push((start, i));
    }
    out
}

/// One to three mutations of `text`: a number replaced by an edge value, a unit swapped, a
/// line removed or doubled.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut t = text.to_string();
    for _ in 0..rng.random_range(1..=3) {
        match rng.random_range(0..10) {
            0..=5 => {
                let spots = numbers(&t);
                if spots.is_empty() {
                    continue;
                }
                let (a, b) = spots[rng.random_range(0..spots.len())];
                let v = NUMBERS[rng.random_range(0..NUMBERS.len())];
                t.replace_range(a..b, v);
            }
            6 | 7 => {
                let spots: Vec<(usize, &str)> = UNITS
                    .iter()
                    .flat_map(|u| {
                        t.match_indices(&format!(" {u}"))
                            .map(|(i, _)| (i + 1, *u))
                            .collect::<Vec<_>>()
                    })
                    .collect();
                if spots.is_empty() {
                    continue;
                }
                let (at, unit) = spots[rng.random_range(0..spots.len())];
                let by = UNITS[rng.random_range(0..UNITS.len())];
                t.replace_range(at..at + unit.len(), by);
            }
            8 => {
                let lines: Vec<&str> = t.lines().collect();
                let k = rng.random_range(0..lines.len());
                t = lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| format!("{l}\n"))
                    .collect();
            }
            _ => {
                let lines: Vec<&str> = t.lines().collect();
                let k = rng.random_range(0..lines.len());
                t = lines
                    .iter()
                    .enumerate()
                    .flat_map(|(i, l)| {
                        let n = if i == k { 2 } else { 1 };
                        std::iter::repeat_n(format!("{l}\n"), n)
                    })
                    .collect();
            }
        }
    }
    t
}

#[test]
fn mutants_of_the_examples_run_or_get_a_message() {
    let mutants: usize = std::env::var("TASKC_FUZZ_MUTANTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(MUTANTS);
    let seed: u64 = std::env::var("TASKC_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(16);
    let dir = std::env::temp_dir().join(format!("taskc-run-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The examples' DMP files, where the mutants name them (`demos/…`).
    let demos = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/demos");
    std::fs::create_dir_all(dir.join("demos")).unwrap();
    for f in std::fs::read_dir(&demos).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dir.join("demos").join(f.file_name().unwrap())).unwrap();
    }
    let examples = examples();
    assert!(examples.len() >= 10, "{}", examples.len());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut ran, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for k in 0..mutants {
        let (name, text) = &examples[rng.random_range(0..examples.len())];
        let mutant = mutate(text, &mut rng);
        let file = dir.join(format!("m{k}.task"));
        std::fs::write(&file, &mutant).unwrap();
        let start = Instant::now();
        let mut child = Command::new(env!("CARGO_BIN_EXE_taskc"))
            .args(["run", "--model", "kinematic", "--duration", "0.2s"])
            .arg(&file)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break Some(s);
            }
            if start.elapsed() > TIMEOUT {
                let _ = child.kill();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let err = String::from_utf8_lossy(&child.wait_with_output().unwrap().stderr).into_owned();
        let verdict = match status.map(|s| s.code()) {
            None => Some(format!("hung for over {TIMEOUT:?}")),
            Some(None) => Some("killed by a signal (abort?)".to_string()),
            Some(Some(0)) => {
                ran += 1;
                None
            }
            Some(Some(1 | 2)) if err.contains("panicked") => Some("panicked".into()),
            Some(Some(1 | 2)) if err.trim().is_empty() => Some("no message".into()),
            Some(Some(1 | 2)) => {
                refused += 1;
                None
            }
            Some(Some(c)) => Some(format!("exit {c}")),
        };
        if let Some(v) = verdict {
            let kept = dir.join(format!("failing_{k}.task"));
            std::fs::write(&kept, &mutant).unwrap();
            failures.push(format!(
                "mutant {k} of {name} ({}): {v}\n{}",
                kept.display(),
                err.lines().take(8).collect::<Vec<_>>().join("\n")
            ));
        } else {
            let _ = std::fs::remove_file(&file);
        }
    }
    eprintln!(
        "run fuzz, seed {seed}: {mutants} mutants, {ran} ran, {refused} refused with a message, {} failed",
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(
        ran > mutants / 10,
        "too few mutants ran ({ran}): the mutations are too rough"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
