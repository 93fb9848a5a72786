use super::*;
use crate::ft::{STANDARD_GRAVITY, SensorModel, SensorModelSettings};
use nalgebra::{Rotation3, UnitQuaternion};
use std::fs;
use std::path::{Path, PathBuf};

fn truth() -> Calibration {
    Calibration {
        mass_kg: 1.2068,
        com_sensor_m: [-0.0004, 0.0012, 0.061],
        gravity_m_s2: STANDARD_GRAVITY,
        force_offset_n: [0.4, -0.3, 1.1],
        torque_offset_nm: [0.012, -0.02, 0.005],
    }
}

/// `n` rotations whose gravity directions in the sensor frame cover the sphere (Fibonacci).
fn spread_rotations(n: usize) -> Vec<Matrix3<f64>> {
    let down = Vector3::new(0.0, 0.0, -1.0);
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let phi = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
            let r = (1.0 - z * z).sqrt();
            let d = Vector3::new(r * phi.cos(), r * phi.sin(), z);
            // R·d = down: gravity reads along d in the sensor frame; any turn about the
            // vertical keeps it.
            let tilt = UnitQuaternion::rotation_between(&d, &down).unwrap_or_else(|| {
                UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)
            });
            let yaw = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.9 * i as f64);
            *(yaw * tilt).to_rotation_matrix().matrix()
        })
        .collect()
}

fn sample(r: &Matrix3<f64>, wrench: Wrench) -> StaticSample {
    let mut rotation = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            rotation[3 * i + j] = r[(i, j)];
        }
    }
    StaticSample { rotation, wrench }
}

fn noiseless(rotations: &[Matrix3<f64>], cal: &Calibration) -> Vec<StaticSample> {
    rotations
        .iter()
        .map(|r| sample(r, cal.static_reading(r)))
        .collect()
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() < tol, "{what}: {a:?} vs {b:?}");
    }
}

#[test]
fn noiseless_poses_give_the_parameters_exactly() {
    let cal = truth();
    for n in [3, 6, 24] {
        let fit = fit(&noiseless(&spread_rotations(n), &cal), STANDARD_GRAVITY).unwrap();
        let got = &fit.calibration;
        assert!((got.mass_kg - cal.mass_kg).abs() < 1e-12, "{n}: {got:?}");
        assert_close(&got.com_sensor_m, &cal.com_sensor_m, 1e-12, "com");
        assert_close(&got.force_offset_n, &cal.force_offset_n, 1e-11, "F_off");
        assert_close(&got.torque_offset_nm, &cal.torque_offset_nm, 1e-12, "T_off");
        assert!(fit.residual_rms_force_n < 1e-12 && fit.residual_rms_torque_nm < 1e-12);
        assert!(fit.condition_number < 20.0, "{n}: {}", fit.condition_number);
    }
}

/// Mini45 noise and drift, 0.3 s averages (150 readings at 500 Hz) after 1 s of travel per
/// pose, as `taskc calibrate` does: mass within 1 %, CoM within 2 mm, offsets within the drift.
#[test]
fn mini45_noise_costs_less_than_a_percent_of_mass_and_two_millimetres() {
    let cal = truth();
    let mut worst_mass: f64 = 0.0;
    let mut worst_com: f64 = 0.0;
    for seed in 0..5 {
        let mut sensor = SensorModel::new(SensorModelSettings::mini45(), 0.002, seed).unwrap();
        let mut samples = Vec::new();
        for r in spread_rotations(16) {
            let ideal = cal.static_reading(&r);
            for _ in 0..500 {
                sensor.read(&ideal);
            }
            let mut sum = [0.0; 6];
            for _ in 0..150 {
                let y = sensor.read(&ideal);
                for k in 0..3 {
                    sum[k] += y.force[k] / 150.0;
                    sum[3 + k] += y.torque[k] / 150.0;
                }
            }
            let wrench = Wrench {
                force: [sum[0], sum[1], sum[2]],
                torque: [sum[3], sum[4], sum[5]],
            };
            samples.push(sample(&r, wrench));
        }
        let fit = fit(&samples, STANDARD_GRAVITY).unwrap();
        let got = &fit.calibration;
        worst_mass = worst_mass.max((got.mass_kg - cal.mass_kg).abs() / cal.mass_kg);
        let com_error = (Vector3::from(got.com_sensor_m) - Vector3::from(cal.com_sensor_m)).norm();
        worst_com = worst_com.max(com_error);
        // Residuals of the order of the drift's wander, not of the weight.
        assert!(fit.residual_rms_force_n < 1.0, "{fit:?}");
        assert!(fit.residual_rms_torque_nm < 0.05, "{fit:?}");
    }
    eprintln!(
        "mini45: worst mass error {:.3} %, CoM {:.3} mm",
        worst_mass * 100.0,
        worst_com * 1e3
    );
    assert!(worst_mass < 0.01, "mass error {:.3} %", worst_mass * 100.0);
    assert!(worst_com < 0.002, "CoM error {:.2} mm", worst_com * 1e3);
}

#[test]
fn the_offsets_the_sensor_adds_are_found() {
    let mut cal = truth();
    cal.force_offset_n = [0.0; 3];
    cal.torque_offset_nm = [0.0; 3];
    let mut settings = SensorModelSettings::ideal();
    settings.offset = [1.5, -0.7, 2.0, 0.03, 0.01, -0.02];
    let mut sensor = SensorModel::new(settings, 0.002, 0).unwrap();
    let samples: Vec<_> = spread_rotations(8)
        .iter()
        .map(|r| sample(r, sensor.read(&cal.static_reading(r))))
        .collect();
    let got = fit(&samples, STANDARD_GRAVITY).unwrap().calibration;
    assert_close(&got.force_offset_n, &[1.5, -0.7, 2.0], 1e-10, "F_off");
    assert_close(&got.torque_offset_nm, &[0.03, 0.01, -0.02], 1e-10, "T_off");
}

#[test]
fn too_few_poses_are_refused() {
    let samples = noiseless(&spread_rotations(2), &truth());
    let e = fit(&samples, STANDARD_GRAVITY).unwrap_err();
    assert_eq!(e, CalibrationError::TooFewPoses { poses: 2 });
    assert!(e.to_string().contains("at least 3"), "{e}");
}

#[test]
fn one_gravity_direction_cannot_separate_the_mass_from_the_offset() {
    // Turning the sensor about the vertical keeps gravity along one sensor direction.
    let rotations: Vec<_> = (0..6)
        .map(|i| *Rotation3::from_euler_angles(0.0, 0.0, f64::from(i)).matrix())
        .collect();
    let e = fit(&noiseless(&rotations, &truth()), STANDARD_GRAVITY).unwrap_err();
    let CalibrationError::Degenerate {
        poses,
        directions,
        add,
        ref unseen,
        ref suggestion,
        ..
    } = e
    else {
        panic!("{e:?}");
    };
    assert_eq!((poses, directions, add), (6, 1, 2));
    assert!(
        unseen.contains("mass") || unseen.contains("centre of mass"),
        "{e}"
    );
    // Gravity reads along the sensor's −z: the farthest axis to add is +z (or a side axis).
    assert!(suggestion.contains("axis pointing down"), "{e}");
    assert!(e.to_string().contains("Add at least 2 pose(s)"), "{e}");
}

#[test]
fn two_gravity_directions_leave_the_centre_of_mass_unseen_along_their_difference() {
    let a = *Rotation3::identity().matrix();
    let b = *Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0).matrix();
    let rotations = vec![a, b, a, b, a, b];
    let e = fit(&noiseless(&rotations, &truth()), STANDARD_GRAVITY).unwrap_err();
    let CalibrationError::Degenerate {
        directions,
        add,
        ref unseen,
        ..
    } = e
    else {
        panic!("{e:?}");
    };
    assert_eq!((directions, add), (2, 1));
    assert!(
        unseen.contains("centre of mass along the sensor direction"),
        "{e}"
    );
}

#[test]
fn readings_of_the_opposite_sign_are_named() {
    let samples: Vec<_> = noiseless(&spread_rotations(8), &truth())
        .into_iter()
        .map(|mut s| {
            for k in 0..3 {
                s.wrench.force[k] = -s.wrench.force[k];
                s.wrench.torque[k] = -s.wrench.torque[k];
            }
            s
        })
        .collect();
    let e = fit(&samples, STANDARD_GRAVITY).unwrap_err();
    assert!(matches!(e, CalibrationError::NegativeMass { .. }), "{e:?}");
    assert!(e.to_string().contains("negate the readings"), "{e}");
}

#[test]
fn non_finite_poses_and_gravity_are_refused() {
    let mut samples = noiseless(&spread_rotations(4), &truth());
    samples[2].wrench.torque[1] = f64::NAN;
    assert_eq!(
        fit(&samples, STANDARD_GRAVITY).unwrap_err(),
        CalibrationError::NotFinite { pose: 2 }
    );
    assert!(matches!(
        fit(&samples, [0.0; 3]),
        Err(CalibrationError::Gravity(_))
    ));
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-ftcal-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_file_round_trips() {
    let fit = fit(
        &noiseless(&spread_rotations(12), &truth()),
        STANDARD_GRAVITY,
    )
    .unwrap();
    let mut file = CalibrationFile::from_fit(&fit, "wrist_ft");
    file.source = Some("test".to_string());
    let dir = temp_dir("round-trip");
    let path = dir.join("hand.ftcal.json");
    file.save(&path).unwrap();
    let back = CalibrationFile::load(&path).unwrap();
    assert_eq!(back, file);
    assert_eq!(back.calibration(), fit.calibration);
    let text = fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"format\": \"taskc-ft-calibration\""),
        "{text}"
    );
    assert!(text.contains("\"version\": 1"), "{text}");
    assert!(text.contains("\"mass_kg\""), "{text}");
    // Nothing but the file is left in the directory.
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
    let _ = fs::remove_dir_all(&dir);
}

fn good_text() -> String {
    CalibrationFile::new(&truth(), "wrist_ft")
        .to_json()
        .unwrap()
}

fn parse_error(text: &str) -> CalibrationFileError {
    CalibrationFile::parse(Path::new("x.ftcal.json"), text).unwrap_err()
}

#[test]
fn bad_files_are_errors() {
    assert!(CalibrationFile::parse(Path::new("x"), &good_text()).is_ok());

    let e = parse_error("{ not json");
    assert!(matches!(e, CalibrationFileError::Content { .. }), "{e}");
    assert!(e.to_string().starts_with("x.ftcal.json: line 1"), "{e}");

    let e = parse_error(&good_text().replace("taskc-ft-calibration", "taskc-dmp-library"));
    assert!(matches!(e, CalibrationFileError::Format { .. }), "{e}");
    assert!(
        e.to_string().contains("not a taskc F/T calibration file"),
        "{e}"
    );
    let e = parse_error("{\"mass_kg\": 1}");
    assert!(e.to_string().contains("no `format` key"), "{e}");

    let e = parse_error(&good_text().replace("\"version\": 1", "\"version\": 2"));
    assert!(matches!(e, CalibrationFileError::Version { .. }), "{e}");
    assert!(e.to_string().contains("version 2 is not supported"), "{e}");

    let e = parse_error(&good_text().replace("\"mass_kg\"", "\"mass\""));
    assert!(matches!(e, CalibrationFileError::Content { .. }), "{e}");
    let missing = {
        let mut v: serde_json::Value = serde_json::from_str(&good_text()).unwrap();
        v.as_object_mut().unwrap().remove("com_sensor_m");
        v.to_string()
    };
    let e = parse_error(&missing);
    assert!(
        e.to_string().contains("missing field `com_sensor_m`"),
        "{e}"
    );

    let e = parse_error(&good_text().replace("1.2068", "1e999"));
    assert!(matches!(e, CalibrationFileError::Content { .. }), "{e}");
    assert!(e.to_string().contains("out of range"), "{e}");
    let e = parse_error(&good_text().replace("1.2068", "null"));
    assert!(matches!(e, CalibrationFileError::Content { .. }), "{e}");

    let e = parse_error(&good_text().replace("1.2068", "-1.0"));
    assert!(matches!(e, CalibrationFileError::Invalid { .. }), "{e}");
    assert!(e.to_string().contains("must be zero or positive"), "{e}");

    let mut bad = CalibrationFile::new(&truth(), "wrist_ft");
    bad.mass_kg = f64::INFINITY;
    let dir = temp_dir("bad");
    let e = bad.save(&dir.join("c.json")).unwrap_err();
    assert!(matches!(e, CalibrationFileError::Invalid { .. }), "{e}");
    assert!(!dir.join("c.json").exists());
    let e = CalibrationFile::load(&dir.join("missing.json")).unwrap_err();
    assert!(matches!(e, CalibrationFileError::Read { .. }), "{e}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_pose_with_a_contact_is_dropped() {
    let cal = truth();
    let mut samples = noiseless(&spread_rotations(16), &cal);
    // Pose 5 touches something: 8 N more along the sensor's z.
    samples[5].wrench.force[2] += 8.0;
    let plain = fit(&samples, STANDARD_GRAVITY).unwrap();
    assert!(
        (plain.calibration.mass_kg - cal.mass_kg).abs() > 1e-3,
        "{plain:?}"
    );
    let (robust, dropped) = fit_robust(&samples, STANDARD_GRAVITY).unwrap();
    assert_eq!(dropped.len(), 1, "{dropped:?}");
    assert_eq!(dropped[0].0, 5);
    assert!((dropped[0].1 - 8.0).abs() < 1.0, "{dropped:?}");
    assert!((robust.calibration.mass_kg - cal.mass_kg).abs() < 1e-12);
    assert_eq!(robust.poses, 15);
    // Clean poses lose nothing.
    let (_, none) = fit_robust(&noiseless(&spread_rotations(16), &cal), STANDARD_GRAVITY).unwrap();
    assert!(none.is_empty());
}
