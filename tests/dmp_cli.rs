//! `taskc dmp fit` and `taskc dmp show` as a user runs them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicU64, Ordering};

fn taskc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .output()
        .expect("taskc runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh, unique, empty folder under the system's temp dir.
fn temp_dir(name: &str) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "taskc-dmp-cli-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A smooth 3-DoF reach (minimum jerk, plus a lift and return in z), 5 s at 500 Hz.
fn write_demo(path: &Path) {
    let mut csv = String::from("time,x,y,z\n");
    for k in 0..=2500 {
        let t = k as f64 * 0.002;
        let s = t / 5.0;
        let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        let x = 0.45 + 0.25 * mj;
        let y = -0.2 + 0.4 * mj;
        let z = 0.8 + 0.1 * (std::f64::consts::PI * s).sin().powi(2);
        csv.push_str(&format!("{t:.3},{x:.9},{y:.9},{z:.9}\n"));
    }
    fs::write(path, csv).unwrap();
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Fits the demo in a fresh folder; returns the folder and the DMP file.
fn fitted(name: &str) -> (PathBuf, PathBuf, String) {
    let dir = temp_dir(name);
    let demo = dir.join("reach.csv");
    write_demo(&demo);
    let out = dir.join("reach.dmp.json");
    let run = taskc(&["dmp", "fit", path_str(&demo), "-o", path_str(&out)]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    (dir, out, text(&run.stdout))
}

#[test]
fn fit_prints_a_small_error_and_writes_a_loadable_file() {
    let (dir, out, stdout) = fitted("fit");
    assert!(
        stdout.contains("position DMP, 3 DoF, 2501 samples, τ = 5 s, 30 kernels"),
        "{stdout}"
    );
    // One error line per DoF, each with its % of the DoF's range.
    let percents: Vec<f64> = stdout
        .lines()
        .filter(|l| l.contains("% of range"))
        .map(|l| {
            let before = l.split(" % of range").next().unwrap();
            before.rsplit('(').next().unwrap().trim().parse().unwrap()
        })
        .collect();
    assert_eq!(percents.len(), 3, "{stdout}");
    assert!(percents.iter().all(|p| *p < 1.0), "{stdout}");
    for name in ["x  ", "y  ", "z  "] {
        assert!(stdout.contains(&format!("  {name}")), "{stdout}");
    }
    assert!(stdout.contains("wrote "), "{stdout}");

    let file: serde_json::Value = serde_json::from_str(&fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(file["format"], "taskc-dmp");
    assert_eq!(file["version"], 1);
    assert_eq!(file["kind"], "position");
    assert_eq!(file["position"]["dof"], 3);
    assert_eq!(file["training"]["samples"], 2501);
    assert_eq!(
        file["training"]["columns"],
        serde_json::json!(["x", "y", "z"])
    );
    let loaded = taskc_runtime::dmp::library::load_taught(&out).unwrap();
    assert_eq!(loaded.1.primitive().dof(), 3);
    assert!((loaded.1.primitive().tau() - 5.0).abs() < 1e-12);
    // Only the demo and the DMP file: no temporary file is left.
    let mut names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, vec!["reach.csv", "reach.dmp.json"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn show_prints_a_summary_and_plots_png_and_svg() {
    let (dir, out, _) = fitted("show");
    let png = dir.join("x.png");
    let run = taskc(&["dmp", "show", path_str(&out), "--plot", path_str(&png)]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let stdout = text(&run.stdout);
    for needle in [
        "position DMP",
        "DoF        3 (x, y, z)",
        "τ          5 s",
        "kernels    30, width scale 1.5",
        "start      x 0.45, y -0.2, z 0.8",
        "goal       x 0.7, y 0.2, z 0.8",
        "2501 samples",
        "RMS fit error per DoF",
        "% of range",
    ] {
        assert!(stdout.contains(needle), "`{needle}` not in:\n{stdout}");
    }
    let bytes = fs::read(&png).unwrap();
    assert!(bytes.len() > 1000);
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));

    let svg = dir.join("x.svg");
    let run = taskc(&[
        "dmp",
        "show",
        path_str(&out),
        "--plot",
        path_str(&svg),
        "--samples",
        "200",
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let svg_text = fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg") && svg_text.contains("time [s]"));

    let run = taskc(&["dmp", "show", path_str(&out), "--plot", "x.pdf"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run.stderr).contains("must end in .png or .svg"));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_csv_with_a_non_number_names_the_file_line_and_column() {
    let dir = temp_dir("nan");
    let demo = dir.join("reach.csv");
    write_demo(&demo);
    let content = fs::read_to_string(&demo).unwrap();
    let mut lines: Vec<String> = content.lines().map(String::from).collect();
    // Line 12 of the file (the header is line 1): y becomes a word.
    let mut fields: Vec<String> = lines[11].split(',').map(String::from).collect();
    fields[2] = "oops".into();
    lines[11] = fields.join(",");
    fs::write(&demo, lines.join("\n") + "\n").unwrap();
    let out = dir.join("reach.dmp.json");
    let run = taskc(&["dmp", "fit", path_str(&demo), "-o", path_str(&out)]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}: line 12, column 3 (`y`): `oops` is not a number",
            demo.display()
        )),
        "{stderr}"
    );
    assert!(!out.exists());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_csv_whose_time_goes_back_names_the_line() {
    let dir = temp_dir("time");
    let demo = dir.join("reach.csv");
    write_demo(&demo);
    let content = fs::read_to_string(&demo)
        .unwrap()
        .replacen("\n0.100,", "\n0.090,", 1);
    fs::write(&demo, content).unwrap();
    let run = taskc(&["dmp", "fit", path_str(&demo), "-o", "unused.dmp.json"]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    // t = 0.100 s is sample 50, line 52.
    assert!(
        stderr.contains("line 52, column 1 (`time`): time does not increase"),
        "{stderr}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_corrupt_dmp_file_is_an_error_naming_it() {
    let (dir, out, _) = fitted("corrupt");
    let content = fs::read_to_string(&out).unwrap();
    fs::write(&out, &content[..content.len() / 2]).unwrap();
    let run = taskc(&["dmp", "show", path_str(&out)]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    assert!(
        stderr.starts_with(&format!("error: {}: line ", out.display())),
        "{stderr}"
    );
    assert!(stderr.contains("truncated"), "{stderr}");

    fs::write(&out, "not json at all").unwrap();
    let run = taskc(&["dmp", "show", path_str(&out)]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = text(&run.stderr);
    assert!(
        stderr.contains(&out.display().to_string()) && stderr.contains("not valid JSON"),
        "{stderr}"
    );
    fs::remove_dir_all(&dir).unwrap();
}
