//! `taskc run --video` and `--storyboard`: frames rendered offscreen (EGL) show the scene, change
//! where the arm moves and nowhere else, and leave the control untouched (the log is the same).
//!
//! Where no EGL display can be opened the tests say so and pass, unless `TASKC_REQUIRE_RENDER=1`
//! (set by `.ci/run`), which makes them fail.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{root, stderr, taskc};

fn temp(name: &str) -> PathBuf {
    common::temp("render", name)
}

/// Whether the run failed for want of EGL: then the test passes, saying so, unless rendering is
/// required.
fn no_render(out: &Output) -> bool {
    let err = stderr(out);
    if out.status.success() || !err.contains("cannot render offscreen") {
        return false;
    }
    if std::env::var("TASKC_REQUIRE_RENDER").is_ok_and(|v| v == "1") {
        panic!("TASKC_REQUIRE_RENDER=1 but rendering is not available: {err}");
    }
    eprintln!("skipped: no offscreen rendering here ({})", err.trim());
    true
}

const SPEC: &str = "examples/table_3_3.task";

/// The frames of an animated PNG, RGB.
fn frames(path: &Path) -> (u32, u32, Vec<Vec<u8>>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let (w, h) = (reader.info().width, reader.info().height);
    let n = reader
        .info()
        .animation_control()
        .map_or(1, |a| a.num_frames);
    let mut out = Vec::new();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for _ in 0..n {
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!((info.width, info.height), (w, h), "every frame is whole");
        out.push(buf[..info.buffer_size()].to_vec());
    }
    (w, h, out)
}

#[test]
fn frames_change_where_the_arm_moves_and_nowhere_else() {
    let dir = temp("frames");
    let video = dir.join("run.png");
    let out = taskc(&[
        "run",
        SPEC,
        "--duration",
        "1s",
        "--video",
        video.to_str().unwrap(),
        "--fps",
        "10",
        "--size",
        "320x240",
    ]);
    if no_render(&out) {
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("video (11 frames) written"),
        "{}",
        stderr(&out)
    );
    let (w, h, frames) = frames(&video);
    assert_eq!((w, h), (320, 240));
    assert_eq!(frames.len(), 11, "1 s at 10 fps, both ends included");
    let px = |f: &[u8], x: u32, y: u32| {
        let i = ((y * w + x) * 3) as usize;
        [f[i], f[i + 1], f[i + 2]]
    };
    // Not blank: many distinct colours, and the scene's parts are lit.
    for f in &frames {
        let mut colours: Vec<[u8; 3]> = (0..h)
            .step_by(4)
            .flat_map(|y| (0..w).step_by(4).map(move |x| (x, y)))
            .map(|(x, y)| px(f, x, y))
            .collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 50, "a frame of {} colours", colours.len());
        let bright = f.chunks(3).filter(|p| p.iter().any(|&c| c > 60)).count();
        assert!(bright > (w * h / 4) as usize, "a dark frame");
    }
    // Between the first and the last frame, outside the overlay text (top left), pixels change
    // only where the arm is: some change, within a box that is a small part of the image, and
    // the image's corners (floor, sky, table legs) stay as they were.
    let (first, last) = (&frames[0], &frames[frames.len() - 1]);
    let overlay = |x: u32, y: u32| x < w * 2 / 3 && y < h / 4;
    let mut changed = 0;
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if overlay(x, y) {
                continue;
            }
            let (a, b) = (px(first, x, y), px(last, x, y));
            if a.iter().zip(&b).any(|(p, q)| p.abs_diff(*q) > 12) {
                changed += 1;
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    eprintln!("changed {changed} pixels within ({x0}, {y0})..({x1}, {y1})");
    assert!(changed > 40, "the arm moved: only {changed} pixels changed");
    let area = (x1 - x0 + 1) * (y1 - y0 + 1);
    assert!(
        area < w * h / 4,
        "pixels changed over ({x0}, {y0})..({x1}, {y1}), too much of the image for the arm"
    );
    for (cx, cy) in [(0, h - 30), (w - 30, 0), (w - 30, h - 30)] {
        for y in cy..cy + 30 {
            for x in cx..cx + 30 {
                assert_eq!(
                    px(first, x, y),
                    px(last, x, y),
                    "corner pixel ({x}, {y}) changed"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The log's rows without the wall-clock column `tick_us`.
fn rows(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let skip = header.iter().position(|c| *c == "tick_us").unwrap();
    std::iter::once(header.join(","))
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != skip)
                .map(|(_, v)| v)
                .collect::<Vec<_>>()
                .join(",")
        }))
        .collect()
}

#[test]
fn rendering_leaves_the_log_as_it_is() {
    let dir = temp("log");
    let plain = dir.join("plain.csv");
    let filmed = dir.join("filmed.csv");
    let gif = dir.join("run.gif");
    let board = dir.join("board.png");
    let out = taskc(&[
        "run",
        SPEC,
        "--duration",
        "1s",
        "--log",
        plain.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = taskc(&[
        "run",
        SPEC,
        "--duration",
        "1s",
        "--log",
        filmed.to_str().unwrap(),
        "--video",
        gif.to_str().unwrap(),
        "--storyboard",
        board.to_str().unwrap(),
        "--frames",
        "4",
        "--size",
        "160x120",
    ]);
    if no_render(&out) {
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
    let (a, b) = (rows(&plain), rows(&filmed));
    assert_eq!(a.len(), 501, "header and 500 ticks");
    assert!(a == b, "the log changed with --video");
    let gif_bytes = std::fs::read(&gif).unwrap();
    assert!(gif_bytes.starts_with(b"GIF89a"), "a GIF");
    // The storyboard: 2×2 tiles of half the frame size, with 4 px gaps.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&board).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!(
        (reader.info().width, reader.info().height),
        (2 * 80 + 3 * 4, 2 * 60 + 3 * 4)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_picture_arguments_are_one_clear_error() {
    let dir = temp("bad");
    let unwritable = "/nonexistent-dir/run.gif".to_string();
    let avi = dir.join("run.avi").display().to_string();
    let webp = dir.join("run.webp").display().to_string();
    let jpg = dir.join("board.jpg").display().to_string();
    let cases: [(&[&str], &str); 7] = [
        (&["--video", &avi], "a video is a .gif"),
        (&["--video", &webp], "WebP"),
        (&["--storyboard", &jpg], "a storyboard is a .png"),
        (&["--video", "x.gif", "--size", "10x10"], "16 to"),
        (&["--video", "x.gif", "--size", "big"], "WIDTHxHEIGHT"),
        (&["--video", "x.gif", "--fps", "0"], "fps"),
        (
            &["--video", "x.gif", "--model", "kinematic"],
            "simulated robot",
        ),
    ];
    for (args, want) in cases {
        let mut all = vec!["run", SPEC, "--duration", "0.1s"];
        all.extend_from_slice(args);
        let out = taskc(&all);
        assert!(!out.status.success(), "{args:?} ran");
        let err = stderr(&out);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    for (args, want) in [
        (vec!["--video", unwritable.as_str()], "nonexistent-dir"),
        (
            vec!["--storyboard", "b.png", "--camera", "nope"],
            "no camera `nope`",
        ),
    ] {
        let mut all = vec!["run", SPEC, "--duration", "0.1s"];
        all.extend(args.iter().copied());
        let out = taskc(&all);
        if no_render(&out) {
            continue;
        }
        assert!(!out.status.success(), "{args:?} ran");
        let err = stderr(&out);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_file(root().join("b.png"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_mp4_needs_ffmpeg_and_says_so() {
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["run", SPEC, "--duration", "0.1s", "--video", "run.mp4"])
        .current_dir(root())
        .env("PATH", "/nonexistent")
        .output()
        .expect("taskc runs");
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("needs `ffmpeg` on PATH"), "{err}");
    assert!(!root().join("run.mp4").exists(), "nothing is written");
}

#[test]
fn view_without_a_display_or_the_feature_names_the_fix() {
    let run: &[&str] = &["run", SPEC, "--duration", "0.1s", "--view"];
    let repl: &[&str] = &["repl", SPEC, "--view"];
    let dmp = temp("teach-view").join("never.dmp.json");
    let teach: &[&str] = &[
        "teach",
        "examples/teach.task",
        "--operator",
        "examples/operators/nudge.op",
        "-o",
        dmp.to_str().unwrap(),
        "--view",
    ];
    for args in [run, repl, teach] {
        let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
            .args(args)
            .current_dir(root())
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .stdin(std::process::Stdio::null())
            .output()
            .expect("taskc runs");
        assert!(!out.status.success(), "{args:?}");
        let err = stderr(&out);
        let want = if cfg!(feature = "viewer") {
            "there is no display"
        } else {
            "--features viewer"
        };
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(err.contains("--video"), "the fix names --video: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one sentence: {err}");
    }
    assert!(
        !dmp.exists(),
        "teach --view without a display writes nothing"
    );
}

/// The DMP file's text without its `date` line.
fn undated(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with("\"date\""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn teach_storyboard_shows_the_teaching_and_leaves_the_demonstration_as_it_is() {
    let dir = temp("teach");
    let (with, without, board) = (
        dir.join("with.dmp.json"),
        dir.join("without.dmp.json"),
        dir.join("teach.png"),
    );
    let teach = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "teach",
            "examples/teach.task",
            "--operator",
            "examples/operators/nudge.op",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        taskc(&args)
    };
    let out = teach(
        &with,
        &["--storyboard", board.to_str().unwrap(), "--size", "320x240"],
    );
    if no_render(&out) {
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("storyboard (6 frames) written"),
        "{}",
        stderr(&out)
    );
    let plain = teach(&without, &[]);
    assert!(plain.status.success(), "{}", stderr(&plain));
    assert_eq!(
        undated(&with),
        undated(&without),
        "the pictures changed the demonstration"
    );

    // Six half-size frames (160x120) in 3 columns and 2 rows, 4 px apart.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&board).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (3 * 160 + 16, 2 * 120 + 12));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let w = info.width;
    let tile = |i: u32| -> Vec<u8> {
        let (x0, y0) = (4 + (i % 3) * 164, 4 + (i / 3) * 124);
        (y0..y0 + 120)
            .flat_map(|y| {
                let at = ((y * w + x0) * 3) as usize;
                buf[at..at + 160 * 3].to_vec()
            })
            .collect()
    };
    for i in 0..6 {
        let t = tile(i);
        let mut colours: Vec<&[u8]> = t.chunks(3).collect();
        colours.sort_unstable();
        colours.dedup();
        assert!(colours.len() > 50, "frame {i}: {} colours", colours.len());
        let bright = t.chunks(3).filter(|p| p.iter().any(|&c| c > 60)).count();
        assert!(bright > 160 * 120 / 4, "frame {i} is dark");
    }
    // The operator moved the arm: the first and the last frame differ (below their labels).
    let (first, last) = (tile(0), tile(5));
    let changed = first[160 * 3 * 30..]
        .chunks(3)
        .zip(last[160 * 3 * 30..].chunks(3))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 30))
        .count();
    assert!(
        changed > 20,
        "{changed} pixels changed between the first and the last frame"
    );
}
