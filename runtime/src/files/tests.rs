use std::path::PathBuf;

use super::*;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-files-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    dir
}

fn message(r: io::Result<String>) -> String {
    match r {
        Ok(_) => panic!("read succeeded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_regular_file_within_the_limit_is_read() {
    let dir = scratch("ok");
    let f = dir.join("a.task");
    fs::write(&f, "use std::tiago\n").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        read_text(&f, 100, "x").ok().as_deref(),
        Some("use std::tiago\n")
    );
}

#[test]
fn what_is_not_a_regular_file_is_refused_saying_what_it_is() {
    let dir = scratch("kinds");
    assert!(message(read_text(&dir, 100, "x")).contains("it is a directory"));
    #[cfg(unix)]
    {
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let m = message(read_text(zero, 100, "x"));
            assert!(m.contains("a character device, not a regular file"), "{m}");
        }
        let fifo = dir.join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Must not block: a FIFO is refused before it is opened.
            let m = message(read_text(&fifo, 100, "x"));
            assert!(m.contains("a named pipe (FIFO)"), "{m}");
        }
        let a = dir.join("loop_a");
        let b = dir.join("loop_b");
        std::os::unix::fs::symlink(&b, &a).unwrap_or_else(|e| panic!("{e}"));
        std::os::unix::fs::symlink(&a, &b).unwrap_or_else(|e| panic!("{e}"));
        let e = read_text(&a, 100, "x")
            .err()
            .unwrap_or_else(|| panic!("read"));
        assert_ne!(
            e.kind(),
            io::ErrorKind::NotFound,
            "a loop is not a missing file: {e}"
        );
    }
    let missing = read_text(&dir.join("none"), 100, "x").err();
    assert_eq!(missing.map(|e| e.kind()), Some(io::ErrorKind::NotFound));
}

#[test]
fn a_file_over_the_limit_or_not_text_is_refused() {
    let dir = scratch("big");
    let f = dir.join("big.json");
    fs::write(&f, vec![b'a'; 2_000_001]).unwrap_or_else(|e| panic!("{e}"));
    let m = message(read_text(&f, 1_000_000, "a DMP file"));
    assert!(
        m.contains("it is 2.0 MB, more than the 1.0 MB a DMP file may be"),
        "{m}"
    );
    let bin = dir.join("bin.task");
    fs::write(&bin, [b'o', b'k', 0xff, 0xfe]).unwrap_or_else(|e| panic!("{e}"));
    let m = message(read_text(&bin, 100, "x"));
    assert!(m.contains("not UTF-8 text (byte 2"), "{m}");
}

#[test]
fn an_output_never_overwrites_an_input_and_only_forced_goes_through_a_link() {
    let dir = scratch("out");
    let spec = dir.join("a.task");
    fs::write(&spec, "x").unwrap_or_else(|e| panic!("{e}"));
    let log = dir.join("log.csv");
    assert!(
        check_output(&log, &[&spec], false, "the log").is_ok(),
        "new file"
    );
    fs::write(&log, "old").unwrap_or_else(|e| panic!("{e}"));
    assert!(
        check_output(&log, &[&spec], false, "the log").is_ok(),
        "regular file"
    );
    let e = check_output(&spec, &[&spec], true, "the log").err();
    assert!(e.is_some_and(|e| e.contains("which this command reads")));
    // The same file under another name is still the input.
    let other = dir.join(".").join("a.task");
    assert!(check_output(&other, &[&spec], true, "the log").is_err());
    assert!(
        check_output(&dir, &[], true, "the log").is_err(),
        "a directory"
    );
    #[cfg(unix)]
    {
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&log, &link).unwrap_or_else(|e| panic!("{e}"));
        let e = check_output(&link, &[&spec], false, "the log").err();
        assert!(e.is_some_and(|e| e.contains("a symbolic link") && e.contains("--force")));
        assert!(check_output(&link, &[&spec], true, "the log").is_ok());
        let to_spec = dir.join("spec_link.csv");
        std::os::unix::fs::symlink(&spec, &to_spec).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            check_output(&to_spec, &[&spec], true, "the log").is_err(),
            "a link to an input is the input"
        );
        if Path::new("/dev/null").exists() {
            let e = check_output(Path::new("/dev/null"), &[], false, "the log").err();
            assert!(e.is_some_and(|e| e.contains("a character device")));
        }
    }
}

#[test]
fn temporary_files_of_dead_writers_are_removed_and_live_ones_kept() {
    let dir = scratch("temps");
    let target = dir.join("grasp.dmp.json");
    // u32::MAX is no process id Linux hands out.
    let dead = dir.join(format!(".grasp.dmp.json.{}.0.1.tmp", u32::MAX));
    let mine = dir.join(format!(".grasp.dmp.json.{}.0.1.tmp", std::process::id()));
    let unrelated = dir.join(format!(".other.json.{}.0.1.tmp", u32::MAX));
    for f in [&dead, &mine, &unrelated] {
        fs::write(f, "x").unwrap_or_else(|e| panic!("{e}"));
    }
    if Path::new("/proc/self").exists() {
        assert_eq!(remove_stale_temps(&target), 1);
        assert!(!dead.exists());
    }
    assert!(mine.exists() && unrelated.exists());
}
