//! Nothing the user had is lost, and no read blocks or grows without bound: outputs never
//! overwrite an input of the command and go through links and devices only when forced; inputs
//! must be regular files of a stated size; a closed standard output ends a command quietly.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-io-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn taskc_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .current_dir(dir)
        .env_remove("TASKC_MENAGERIE")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SPEC: &str = "use std::tiago
dmp grasp from \"grasp.dmp.json\"
task reach: cartesian.position { axes world.xyz  source dmp(grasp.position)  gains D 80, K 300 }
task rest: joint.position { axes joints.all  source zero  gains D 80 }
priority reach > rest
run { rate 500 Hz, duration 0.2 s }
";

/// A folder with `a.task` and its DMP (the taught grasp of the examples).
fn spec_dir(name: &str) -> PathBuf {
    let dir = temp(name);
    std::fs::write(dir.join("a.task"), SPEC).unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/demos/grasp.dmp.json");
    std::fs::copy(examples, dir.join("grasp.dmp.json")).unwrap();
    dir
}

#[test]
fn a_log_never_overwrites_the_spec_or_its_dmp() {
    let dir = spec_dir("log");
    let spec_before = std::fs::read(dir.join("a.task")).unwrap();
    let dmp_before = std::fs::read(dir.join("grasp.dmp.json")).unwrap();
    for target in ["a.task", "grasp.dmp.json", "./a.task"] {
        for force in [false, true] {
            let mut args = vec!["run", "a.task", "--model", "kinematic", "--log", target];
            if force {
                args.push("--force");
            }
            let out = taskc_in(&dir, &args);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{err}");
            assert!(err.contains("which this command reads"), "{err}");
        }
    }
    assert_eq!(std::fs::read(dir.join("a.task")).unwrap(), spec_before);
    assert_eq!(
        std::fs::read(dir.join("grasp.dmp.json")).unwrap(),
        dmp_before
    );
    // A regular log file is written as before.
    let out = taskc_in(
        &dir,
        &["run", "a.task", "--model", "kinematic", "--log", "x.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn a_link_or_a_device_is_written_through_only_when_forced() {
    let dir = spec_dir("link");
    std::fs::write(dir.join("old.csv"), "kept").unwrap();
    std::os::unix::fs::symlink(dir.join("old.csv"), dir.join("link.csv")).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "a.task", "--model", "kinematic", "--log", "link.csv"];
        args.extend_from_slice(extra);
        taskc_in(&dir, &args)
    };
    let out = run(&[]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("it is a symbolic link") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("old.csv")).unwrap(),
        "kept"
    );
    let out = run(&["--force"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::read_to_string(dir.join("old.csv"))
            .unwrap()
            .starts_with("time,")
    );
    // A DMP file is replaced by a rename: never over a device, even forced.
    let demo = dir.join("demo.csv");
    let rows: String = (0..=100)
        .map(|k| {
            let t = f64::from(k) * 0.01;
            format!("{t},{},{}\n", t * t, t)
        })
        .collect();
    std::fs::write(&demo, format!("time,x,y\n{rows}")).unwrap();
    if Path::new("/dev/null").exists() {
        for force in [false, true] {
            let mut args = vec!["dmp", "fit", "demo.csv", "-o", "/dev/null"];
            if force {
                args.push("--force");
            }
            let out = taskc_in(&dir, &args);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{err}");
            assert!(err.contains("a character device"), "{err}");
        }
        assert!(Path::new("/dev/null").exists());
    }
    let out = taskc_in(&dir, &["dmp", "fit", "demo.csv", "-o", "demo.csv"]);
    assert!(
        stderr(&out).contains("which this command reads"),
        "{}",
        stderr(&out)
    );
    // The temporary file of a killed fit (its process gone) is removed by the next fit.
    let stale = dir.join(format!(".out.dmp.json.{}.0.1.tmp", u32::MAX));
    std::fs::write(&stale, "half a file").unwrap();
    let out = taskc_in(&dir, &["dmp", "fit", "demo.csv", "-o", "out.dmp.json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(dir.join("out.dmp.json").is_file());
    if Path::new("/proc/self").exists() {
        assert!(!stale.exists(), "the stale temporary file is gone");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn reads_refuse_fifos_devices_and_links_that_loop_at_once() {
    let dir = temp("fifo");
    let made = Command::new("mkfifo")
        .arg(dir.join("pipe.task"))
        .status()
        .is_ok_and(|s| s.success());
    std::os::unix::fs::symlink(dir.join("b.json"), dir.join("a.json")).unwrap();
    std::os::unix::fs::symlink(dir.join("a.json"), dir.join("b.json")).unwrap();
    let spec = |path: &str| {
        format!(
            "use std::tiago\ndmp d from \"{path}\"\ntask t: joint.position {{ axes joints.all  source dmp(d)  gains D 80, K 300 }}\npriority t\nrun {{ duration 1 s }}\n"
        )
    };
    let mut cases: Vec<(Vec<String>, &str)> = Vec::new();
    std::fs::write(dir.join("loop.task"), spec("a.json")).unwrap();
    cases.push((vec!["check".into(), "loop.task".into()], "symbolic links"));
    std::fs::create_dir_all(dir.join("folder.json")).unwrap();
    std::fs::write(dir.join("dir.task"), spec("folder.json")).unwrap();
    cases.push((vec!["check".into(), "dir.task".into()], "it is a directory"));
    if Path::new("/dev/zero").exists() {
        std::fs::write(dir.join("zero.task"), spec("/dev/zero")).unwrap();
        cases.push((
            vec!["check".into(), "zero.task".into()],
            "a character device",
        ));
        cases.push((
            vec!["dmp".into(), "show".into(), "/dev/zero".into()],
            "a character device",
        ));
    }
    if made {
        cases.push((
            vec!["check".into(), "pipe.task".into()],
            "a named pipe (FIFO)",
        ));
        cases.push((
            vec!["dmp".into(), "show".into(), "pipe.task".into()],
            "a named pipe (FIFO)",
        ));
        cases.push((
            vec![
                "dmp".into(),
                "fit".into(),
                "pipe.task".into(),
                "-o".into(),
                "x.dmp.json".into(),
            ],
            "a named pipe (FIFO)",
        ));
    }
    for (args, expected) in cases {
        let start = Instant::now();
        let mut child = Command::new(env!("CARGO_BIN_EXE_taskc"))
            .args(&args)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // A blocked read would never end: give it 20 s, then fail.
        while child.try_wait().unwrap().is_none() {
            if start.elapsed() > Duration::from_secs(20) {
                let _ = child.kill();
                panic!("taskc {args:?} blocked");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let out = child.wait_with_output().unwrap();
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("does not exist"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_standard_output_ends_a_command_quietly() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for args in [
        vec!["compile", "table_3_3.task", "--emit", "ir"],
        vec!["compile", "table_3_3.task", "--emit", "json"],
        vec!["fmt", "table_3_3.task"],
        vec!["dmp", "show", "demos/grasp.dmp.json"],
        vec![
            "run",
            "table_3_3.task",
            "--model",
            "kinematic",
            "--duration",
            "0.1s",
        ],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_taskc"))
            .args(&args)
            .current_dir(&examples)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes away before anything is written.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = stderr(&out);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn an_endless_settle_is_refused() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let out = taskc_in(
        &examples,
        &["run", "table_3_3.task", "--settle", "100000000s"],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("longer than 60 s"), "{err}");
}
