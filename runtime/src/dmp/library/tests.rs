//! Tests of the parent module.

use super::primitive::rows;
use super::*;
use crate::dmp::position::{Dmp, FitOptions, Sample, Scaling};
use crate::dmp::quaternion::QuatDmp;
use nalgebra::{Unit, UnitQuaternion, Vector3};
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, UNIX_EPOCH};

/// A fresh, unique, empty folder under the system's temp dir.
fn temp_dir(name: &str) -> PathBuf {
    static N: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!(
        "taskc-dmp-library-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn times() -> Vec<f64> {
    (0..=2500).map(|k| k as f64 * 0.002).collect()
}

fn mj(s: f64) -> f64 {
    10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)
}

/// A 3-DoF reach with a there-and-back DoF (unscaled), 5 s.
fn positions(times: &[f64]) -> Vec<[f64; 3]> {
    times
        .iter()
        .map(|t| {
            let s = t / 5.0;
            [
                0.3 + 0.4 * mj(s),
                -0.1 + 0.2 * mj(s) + 0.05 * (std::f64::consts::PI * s).sin(),
                0.2 * (std::f64::consts::PI * s).sin().powi(2),
            ]
        })
        .collect()
}

fn orientations(times: &[f64]) -> Vec<UnitQuaternion<f64>> {
    let q0 = UnitQuaternion::from_euler_angles(0.2, -0.3, 0.5);
    let axis = Unit::new_normalize(Vector3::new(0.2, 1.0, 0.3));
    times
        .iter()
        .map(|t| {
            let s = t / 5.0;
            UnitQuaternion::from_axis_angle(&axis, 1.2 * mj(s))
                * UnitQuaternion::from_euler_angles(0.1 * (3.0 * s).sin(), 0.0, 0.0)
                * q0
        })
        .collect()
}

fn training(columns: &[&str]) -> Training {
    Training {
        source: Some("demo.csv".into()),
        date: Some(rfc3339_utc(UNIX_EPOCH + Duration::from_secs(1_797_197_400))),
        samples: Some(2501),
        columns: columns.iter().map(|c| c.to_string()).collect(),
        rms_error: vec![1e-5; 3],
        fit_options: Some(FitOptions::default().into()),
    }
}

fn close(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= 1e-12, "{what}: {x} vs {y}");
    }
}

fn same_position(a: &Dmp, b: &Dmp) {
    assert_eq!(a.scaling(), b.scaling());
    let (mut a, mut b) = (a.clone(), b.clone());
    let (mut sa, mut sb) = (Sample::zeros(a.dof()), Sample::zeros(b.dof()));
    for k in 0..=400 {
        let x = k as f64 / 400.0;
        a.eval(x, 0.2, 0.03, &mut sa);
        b.eval(x, 0.2, 0.03, &mut sb);
        close(&sa.y, &sb.y, "y");
        close(&sa.yd, &sb.yd, "ẏ");
        close(&sa.ydd, &sb.ydd, "ÿ");
    }
}

fn same_orientation(a: &QuatDmp, b: &QuatDmp) {
    assert_eq!(a.eta_dmp().scaling(), b.eta_dmp().scaling());
    let (mut a, mut b) = (a.clone(), b.clone());
    for k in 0..=400 {
        let x = k as f64 / 400.0;
        let (sa, sb) = (a.eval(x, 0.2, 0.03), b.eval(x, 0.2, 0.03));
        close(sa.q.coords.as_slice(), sb.q.coords.as_slice(), "Q");
        close(sa.eta.as_slice(), sb.eta.as_slice(), "η");
        close(sa.eta_dot.as_slice(), sb.eta_dot.as_slice(), "η̇");
        close(sa.eta_ddot.as_slice(), sb.eta_ddot.as_slice(), "η̈");
        close(sa.omega.as_slice(), sb.omega.as_slice(), "ω");
    }
}

fn round_trip(demo: Demonstration<'_>, columns: &[&str], name: &str) -> (Taught, Taught) {
    let taught = fit(&demo, FitOptions::default()).unwrap();
    let dir = temp_dir(name);
    let path = dir.join(format!("{name}.dmp.json"));
    let file = DmpFile::from_taught(&taught, training(columns));
    save(&path, &file).unwrap();
    assert_eq!(entries(&dir), vec![format!("{name}.dmp.json")]);
    let (loaded, back) = load_taught(&path).unwrap();
    assert_eq!(loaded.kind, file.kind);
    assert_eq!(loaded.training, file.training);
    assert_eq!(back.range(), taught.range());
    fs::remove_dir_all(&dir).unwrap();
    (taught, back)
}

#[test]
fn position_round_trip_reproduces_the_reference() {
    let t = times();
    let values = rows(&positions(&t));
    let (a, b) = round_trip(
        Demonstration::Position {
            times: &t,
            values: &values,
        },
        &["x", "y", "z"],
        "position",
    );
    let (Primitive::Position(pa), Primitive::Position(pb)) = (a.primitive(), b.primitive()) else {
        panic!("not a position primitive");
    };
    assert_eq!(
        pa.scaling(),
        &[Scaling::Spatial, Scaling::Spatial, Scaling::Unscaled]
    );
    same_position(pa, pb);
}

#[test]
fn quaternion_round_trip_reproduces_the_reference() {
    let t = times();
    let qs = orientations(&t);
    let (a, b) = round_trip(
        Demonstration::Quaternion {
            times: &t,
            orientations: &qs,
        },
        &["qw", "qx", "qy", "qz"],
        "quaternion",
    );
    let (Primitive::Quaternion(qa), Primitive::Quaternion(qb)) = (a.primitive(), b.primitive())
    else {
        panic!("not a quaternion primitive");
    };
    same_orientation(qa, qb);
}

#[test]
fn pose_round_trip_reproduces_the_reference() {
    let t = times();
    let (ps, qs) = (positions(&t), orientations(&t));
    let demo = Demonstration::Pose {
        times: &t,
        positions: &ps,
        orientations: &qs,
    };
    let (a, b) = round_trip(demo, &["x", "y", "z", "qw", "qx", "qy", "qz"], "pose");
    assert_eq!(a.primitive().dof(), 6);
    assert_eq!(b.primitive().kind(), Kind::Pose);
    same_position(
        a.primitive().position().unwrap(),
        b.primitive().position().unwrap(),
    );
    same_orientation(
        a.primitive().orientation().unwrap(),
        b.primitive().orientation().unwrap(),
    );
    let rms = b.rms_error(&demo);
    assert_eq!(rms.len(), 6);
    assert!(rms.iter().all(|e| *e < 5e-3), "{rms:?}");
}

/// A valid position file written into a fresh folder, and its JSON.
fn valid_file(name: &str) -> (PathBuf, PathBuf, serde_json::Value) {
    let t = times();
    let values = rows(&positions(&t));
    let taught = fit(
        &Demonstration::Position {
            times: &t,
            values: &values,
        },
        FitOptions::default(),
    )
    .unwrap();
    let dir = temp_dir(name);
    let path = dir.join("reach.dmp.json");
    save(
        &path,
        &DmpFile::from_taught(&taught, training(&["x", "y", "z"])),
    )
    .unwrap();
    let json = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    (dir, path, json)
}

/// Writes `text` and loads it, expecting an error whose message has the path and `needles`.
fn load_error(path: &Path, text: &str, needles: &[&str]) -> LibraryError {
    fs::write(path, text).unwrap();
    let err = load(path).unwrap_err();
    let message = err.to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    for n in needles {
        assert!(message.contains(n), "`{n}` not in: {message}");
    }
    err
}

#[test]
fn a_corrupt_file_is_an_error_with_the_line_and_column() {
    let (dir, path, _) = valid_file("corrupt");
    let err = load_error(
        &path,
        "{\n  \"format\": \"taskc-dmp\",\n  \"version\": 1,\n  tau: 3\n}\n",
        &["line 4, column 3", "not valid JSON", "key must be a string"],
    );
    assert!(
        matches!(err, LibraryError::Syntax { line: 4, .. }),
        "{err:?}"
    );
    load_error(&path, "\u{1}garbage", &["not valid JSON"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_truncated_file_is_an_error_that_says_so() {
    let (dir, path, _) = valid_file("truncated");
    let text = fs::read_to_string(&path).unwrap();
    let err = load_error(
        &path,
        &text[..text.len() / 2],
        &["ends in the middle of the JSON (truncated?)", "line "],
    );
    assert!(matches!(err, LibraryError::Truncated { .. }), "{err:?}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_wrong_version_says_which_versions_are_supported() {
    let (dir, path, mut json) = valid_file("version");
    json["version"] = 2.into();
    load_error(
        &path,
        &json.to_string(),
        &["version 2 is not supported", "this taskc reads version 1"],
    );
    json.as_object_mut().unwrap().remove("version");
    load_error(
        &path,
        &json.to_string(),
        &["`version` is missing: this taskc reads version 1"],
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_wrong_format_string_is_not_a_taskc_dmp_file() {
    let (dir, path, mut json) = valid_file("format");
    json["format"] = "rosbag".into();
    load_error(
        &path,
        &json.to_string(),
        &["`format` is \"rosbag\"", "not a taskc DMP file"],
    );
    load_error(&path, "[1, 2, 3]", &["not a taskc DMP file", "JSON array"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn inconsistent_sizes_and_values_are_errors_that_say_where() {
    let (dir, path, json) = valid_file("inconsistent");
    let mut j = json.clone();
    j["position"]["weights"].as_array_mut().unwrap().pop();
    load_error(
        &path,
        &j.to_string(),
        &["position.weights: has 2 rows, expected 3 (one per DoF)"],
    );
    let mut j = json.clone();
    j["position"]["weights"][1].as_array_mut().unwrap().pop();
    load_error(
        &path,
        &j.to_string(),
        &[
            "position.weights[1]: has 29 weights, expected 30",
            "kernels.count = 30",
        ],
    );
    let mut j = json.clone();
    j["kernels"]["count"] = 31.into();
    load_error(
        &path,
        &j.to_string(),
        &["position.weights[0]: has 30 weights, expected 31"],
    );
    let mut j = json.clone();
    j["position"]["range"]
        .as_array_mut()
        .unwrap()
        .push(1.0.into());
    load_error(
        &path,
        &j.to_string(),
        &["position.range: has 4 values, expected 3"],
    );
    let mut j = json.clone();
    j["position"]["goal"] = serde_json::json!([1.0, 2.0]);
    load_error(
        &path,
        &j.to_string(),
        &["position.goal: has 2 values, expected 3"],
    );
    let mut j = json.clone();
    j["tau"] = (-1.0).into();
    load_error(&path, &j.to_string(), &["tau: must be a positive duration"]);
    let mut j = json.clone();
    j["kind"] = "pose".into();
    load_error(&path, &j.to_string(), &["orientation: missing"]);
    let mut j = json.clone();
    j["kind"] = "sideways".into();
    load_error(
        &path,
        &j.to_string(),
        &["unknown variant `sideways`", "line 1, column"],
    );
    let mut j = json.clone();
    j.as_object_mut().unwrap().remove("tau");
    load_error(&path, &j.to_string(), &["missing field `tau`"]);
    let mut j = json.clone();
    j["position"]["weights"][0][0] = "many".into();
    load_error(
        &path,
        &j.to_string(),
        &["invalid type: string \"many\", expected f64"],
    );
    // Non-finite numbers: JSON writes them as null or overflowing literals.
    let text = json.to_string().replacen("\"tau\":5.0", "\"tau\":1e999", 1);
    load_error(&path, &text, &["number out of range"]);
    let mut j = json.clone();
    j["position"]["start"][2] = serde_json::Value::Null;
    load_error(&path, &j.to_string(), &["invalid type: null, expected f64"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn values_out_of_their_ranges_are_errors_that_name_the_field() {
    let (dir, path, json) = valid_file("ranges");
    // Once accepted by `check` and `taskc dmp show`, then a panic in the MPC.
    let mut j = json.clone();
    j["kernels"]["width_scale"] = 1e300.into();
    load_error(
        &path,
        &j.to_string(),
        &["kernels.width_scale: must be in [0.1, 10]", "got 1e300"],
    );
    let mut j = json.clone();
    j["kernels"]["width_scale"] = 0.01.into();
    load_error(
        &path,
        &j.to_string(),
        &["kernels.width_scale: must be in", "got 1e-2"],
    );
    // Once accepted, then a run that asked for 5.4 GB.
    let mut j = json.clone();
    let n = 200_000;
    j["kernels"]["count"] = n.into();
    for r in 0..3 {
        j["position"]["weights"][r] = serde_json::json!(vec![0.1; n]);
    }
    load_error(
        &path,
        &j.to_string(),
        &["kernels.count: must be from 2 to 1000", "got 200000"],
    );
    let mut j = json.clone();
    j["position"]["weights"][2][7] = 1e300.into();
    load_error(
        &path,
        &j.to_string(),
        &[
            "position.weights[2][7]: is 1e300",
            "at most 1000 in magnitude",
        ],
    );
    let mut j = json.clone();
    j["position"]["goal"][1] = (-5e3).into();
    load_error(&path, &j.to_string(), &["position.goal[1]: is -5e3"]);
    let mut j = json.clone();
    j["tau"] = 1e12.into();
    load_error(&path, &j.to_string(), &["tau: must be at most 1e9 s"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_quaternion_that_is_not_unit_is_an_error() {
    let t = times();
    let qs = orientations(&t);
    let taught = fit(
        &Demonstration::Quaternion {
            times: &t,
            orientations: &qs,
        },
        FitOptions::default(),
    )
    .unwrap();
    let dir = temp_dir("unit");
    let path = dir.join("turn.dmp.json");
    let mut file = DmpFile::from_taught(&taught, Training::default());
    save(&path, &file).unwrap();
    if let Some(o) = file.orientation.as_mut() {
        o.goal = vec![0.5, 0.5, 0.5, 0.0];
    }
    let text = serde_json::to_string(&file).unwrap();
    load_error(
        &path,
        &text,
        &[
            "orientation.goal",
            "has norm 0.866",
            "not a unit quaternion",
        ],
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_file_is_a_read_error_naming_it() {
    let dir = temp_dir("missing");
    let path = dir.join("nothing.dmp.json");
    let message = load(&path).unwrap_err().to_string();
    assert!(
        message.starts_with(&path.display().to_string()),
        "{message}"
    );
    assert!(message.contains("cannot read the DMP file"), "{message}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn save_replaces_a_file_completely_and_leaves_no_temporary_files() {
    let (dir, path, _) = valid_file("replace");
    let mut file = load(&path).unwrap();
    let old = fs::read_to_string(&path).unwrap();
    file.training = Some(Training {
        source: Some("second.csv".into()),
        ..Training::default()
    });
    save(&path, &file).unwrap();
    let new = fs::read_to_string(&path).unwrap();
    assert_ne!(old, new);
    assert_eq!(
        new,
        format!("{}\n", serde_json::to_string_pretty(&file).unwrap())
    );
    assert_eq!(load(&path).unwrap(), file);
    assert_eq!(entries(&dir), vec!["reach.dmp.json".to_string()]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_save_leaves_the_old_content_and_no_temporary_files() {
    let (dir, path, _) = valid_file("failed");
    let old = fs::read_to_string(&path).unwrap();
    let good = load(&path).unwrap();

    // The final rename fails: a directory has the target's name.
    let blocked = dir.join("blocked.dmp.json");
    fs::create_dir(&blocked).unwrap();
    fs::write(blocked.join("inside"), "keep").unwrap();
    let err = save(&blocked, &good).unwrap_err();
    assert!(matches!(err, LibraryError::Write { .. }), "{err:?}");
    let message = err.to_string();
    assert!(
        message.starts_with(&blocked.display().to_string())
            && message.contains("cannot write the DMP file"),
        "{message}"
    );
    assert!(blocked.is_dir());
    assert_eq!(entries(&blocked), vec!["inside".to_string()]);
    assert_eq!(
        entries(&dir),
        vec!["blocked.dmp.json".to_string(), "reach.dmp.json".to_string()]
    );

    // An invalid file is refused before anything is written.
    let mut bad = good.clone();
    if let Some(p) = bad.position.as_mut() {
        p.weights[2][7] = f64::NAN;
    }
    let message = save(&path, &bad).unwrap_err().to_string();
    assert!(
        message.contains(&path.display().to_string())
            && message.contains("position.weights[2][7] is NaN, not a finite number"),
        "{message}"
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), old);

    // A folder that does not exist.
    let nowhere = dir.join("no-such-folder").join("x.dmp.json");
    let message = save(&nowhere, &good).unwrap_err().to_string();
    assert!(message.contains("cannot write the DMP file"), "{message}");
    assert_eq!(
        entries(&dir),
        vec!["blocked.dmp.json".to_string(), "reach.dmp.json".to_string()]
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dates_are_rfc3339_utc() {
    let at = |s: u64| rfc3339_utc(UNIX_EPOCH + Duration::from_secs(s));
    assert_eq!(at(0), "1970-01-01T00:00:00Z");
    assert_eq!(at(1_797_197_400), "2026-12-13T21:30:00Z");
    assert_eq!(at(951_868_799), "2000-02-29T23:59:59Z");
    assert_eq!(
        rfc3339_utc(UNIX_EPOCH - Duration::from_millis(1500)),
        "1969-12-31T23:59:58Z"
    );
    assert_eq!(now_rfc3339().len(), 20);
}
