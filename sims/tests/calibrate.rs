//! The wrist F/T calibration on the simulated TIAGo: the sign convention against MuJoCo, the
//! fit against the model's own payload, and the compensation at rest with the fit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix3, Vector3};
use taskc_runtime::ft::{Compensator, STANDARD_GRAVITY, SensorModelSettings, StaticSample, fit};
use taskc_sims::calibrate::{CalibrationSettings, collect, measure, true_payload};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

fn bundled() -> Simulation {
    Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap()
}

/// MuJoCo's force/torque sensors on `wrist_ft` read the wrist's support of the hand: at rest
/// F = −m·Rᵀg (up) and T = p_CoM × F, with m and p_CoM summed over the site's subtree — the
/// convention `taskc_runtime::ft::compensation` is written for.
#[test]
fn mujoco_reads_the_wrists_support_of_the_hand() {
    let mut sim = bundled();
    let settings = CalibrationSettings {
        poses: 4,
        sensor: SensorModelSettings::ideal(),
        ..CalibrationSettings::default()
    };
    let (measured, _) = collect(&mut sim, &settings).unwrap();
    assert_eq!(measured.len(), 4);
    let payload = true_payload(&sim);
    assert!((payload.mass_kg - 1.20676).abs() < 1e-4, "{payload:?}");
    for m in &measured {
        let r = m.sample.rotation_matrix();
        let u = r.transpose() * Vector3::from(STANDARD_GRAVITY);
        let f = Vector3::from(m.sample.wrench.force);
        let expected = -payload.mass_kg * u;
        // The payload at this pose (the fingers do not move, so the CoM is fixed in the frame).
        let t_expected = Vector3::from(payload.com_sensor_m).cross(&f);
        assert!(
            (f - expected).norm() < 0.02,
            "F {f:?} vs {expected:?} at {:?}",
            m.q
        );
        let t = Vector3::from(m.sample.wrench.torque);
        assert!((t - t_expected).norm() < 2e-3, "T {t:?} vs {t_expected:?}");
        assert!(m.max_speed < 1e-2, "still: {}", m.max_speed);
    }
}

/// The default calibration (16 poses, Mini45 noise and drift, seed 0) against the model.
#[test]
fn calibration_recovers_the_models_payload_and_compensates_at_rest() {
    let mut sim = bundled();
    let settings = CalibrationSettings::default();
    let (measured, mut sensor) = collect(&mut sim, &settings).unwrap();
    let samples: Vec<StaticSample> = measured.iter().map(|m| m.sample.clone()).collect();
    let fit = fit(&samples, STANDARD_GRAVITY).unwrap();
    let payload = true_payload(&sim);
    let cal = &fit.calibration;
    let mass_error = (cal.mass_kg - payload.mass_kg).abs() / payload.mass_kg;
    let com_error = (Vector3::from(cal.com_sensor_m) - Vector3::from(payload.com_sensor_m)).norm();
    eprintln!(
        "calibration: m {:.4} kg (true {:.4}, {:.2} %), CoM {:?} m (true {:?}, error {:.2} mm), \
         residual {:.3} N / {:.4} N·m, condition {:.2}",
        cal.mass_kg,
        payload.mass_kg,
        mass_error * 100.0,
        cal.com_sensor_m,
        payload.com_sensor_m,
        com_error * 1e3,
        fit.residual_rms_force_n,
        fit.residual_rms_torque_nm,
        fit.condition_number
    );
    assert!(mass_error < 0.02, "mass error {:.2} %", mass_error * 100.0);
    assert!(com_error < 0.005, "CoM error {:.2} mm", com_error * 1e3);

    // Other poses, away from the calibration's: the arm moved too, not only the wrist.
    let others: [[f64; tiago::DOF]; 4] = [
        [0.25, 0.6, -1.0, -0.5, 1.6, -0.8, 0.5, 0.7],
        [0.10, 0.0, -1.2, 0.3, 1.2, 1.0, -0.6, -1.2],
        [0.30, 0.9, -0.6, -1.0, 2.0, 0.4, 1.0, 1.8],
        tiago::HOME,
    ];
    // The sensor's drift: the fit's offsets hold its mean over the calibration; at a later pose
    // the reading holds its value then. Their difference is no calibration error (a real run
    // re-tares the sensor), so it is taken out for the check, and reported.
    let mean_drift: Vec<f64> = (0..6)
        .map(|k| measured.iter().map(|m| m.drift[k]).sum::<f64>() / measured.len() as f64)
        .collect();
    let mut comp = Compensator::new(cal.clone(), sim.model().opt().timestep).unwrap();
    let mut from = measured.last().map_or(tiago::HOME, |m| m.q);
    let (mut ssf, mut sst, mut worst_f, mut worst_t) = (0.0, 0.0, 0.0_f64, 0.0_f64);
    let (mut raw_ssf, mut raw_sst, mut raw_worst_f, mut raw_worst_t) = (0.0, 0.0, 0.0_f64, 0.0_f64);
    for q in others {
        let m = measure(&mut sim, &mut sensor, &from, &q, &settings).unwrap();
        from = q;
        comp.reset();
        let r: Matrix3<f64> = m.sample.rotation_matrix();
        let w = comp.external(&m.sample.wrench, &r, &m.twist);
        let raw_f = Vector3::new(w[0], w[1], w[2]).norm();
        let raw_t = Vector3::new(w[3], w[4], w[5]).norm();
        raw_ssf += raw_f * raw_f;
        raw_sst += raw_t * raw_t;
        raw_worst_f = raw_worst_f.max(raw_f);
        raw_worst_t = raw_worst_t.max(raw_t);
        let mut corrected = m.sample.wrench;
        for k in 0..3 {
            corrected.force[k] -= m.drift[k] - mean_drift[k];
            corrected.torque[k] -= m.drift[3 + k] - mean_drift[3 + k];
        }
        comp.reset();
        let w = comp.external(&corrected, &r, &m.twist);
        let f = Vector3::new(w[0], w[1], w[2]).norm();
        let t = Vector3::new(w[3], w[4], w[5]).norm();
        eprintln!(
            "at rest {q:?}: |F_ext| {f:.3} N, |T_ext| {t:.4} N·m without the drift since the \
             calibration ({raw_f:.3} N, {raw_t:.4} N·m with it)"
        );
        ssf += f * f;
        sst += t * t;
        worst_f = worst_f.max(f);
        worst_t = worst_t.max(t);
    }
    eprintln!(
        "compensated at rest: RMS |F| {:.3} N, |T| {:.4} N·m; worst {worst_f:.3} N, {worst_t:.4} N·m",
        (ssf / 4.0).sqrt(),
        (sst / 4.0).sqrt()
    );
    eprintln!(
        "with the drift: RMS |F| {:.3} N, |T| {:.4} N·m; worst {raw_worst_f:.3} N, {raw_worst_t:.4} N·m",
        (raw_ssf / 4.0).sqrt(),
        (raw_sst / 4.0).sqrt()
    );
    // As the sensor reads (its drift included): the brief's bound.
    assert!(raw_worst_f < 0.5, "{raw_worst_f} N");
    assert!(raw_worst_t < 0.05, "{raw_worst_t} N·m");
    // The calibration's own error, the drift since it taken out: a fifth of that.
    assert!(worst_f < 0.1, "{worst_f} N");
    assert!(worst_t < 0.01, "{worst_t} N·m");
}

/// Moving: the wrist swings (0.5 rad at 1 Hz on arm joints 5–7, and the elbow) and Alg. 5's
/// motion term, fed the F/T site's twist J·q̇, removes most of what gravity compensation alone
/// leaves. What stays (≈ 2 N RMS against ≈ 9 N) is the hand's rotational inertia, which the
/// thesis neglects, and the backward difference's lag at these accelerations.
#[test]
fn motion_is_compensated_in_mujoco() {
    let mut sim = bundled();
    let settings = CalibrationSettings {
        poses: 8,
        sensor: SensorModelSettings::ideal(),
        ..CalibrationSettings::default()
    };
    let (measured, _) = collect(&mut sim, &settings).unwrap();
    let samples: Vec<StaticSample> = measured.iter().map(|m| m.sample.clone()).collect();
    let cal = fit(&samples, STANDARD_GRAVITY).unwrap().calibration;
    let dt = sim.model().opt().timestep;
    let mut moving = Compensator::new(cal.clone(), dt).unwrap();
    let mut static_only = Compensator::new(cal, dt).unwrap();
    let start = measured.last().unwrap().q;
    let (mut ss_moving, mut ss_static, mut n) = (0.0, 0.0, 0.0);
    let (mut ts_moving, mut ts_static) = (0.0, 0.0);
    for k in 0..1500 {
        let t = f64::from(k) * dt;
        let s = (2.0 * std::f64::consts::PI * t).sin();
        let ramp = (t / 0.25).min(1.0);
        let mut q = start;
        q[4] += 0.3 * ramp * s;
        for qj in &mut q[5..8] {
            *qj += 0.5 * ramp * s;
        }
        taskc_runtime::PhysicalRobot::command_positions(&mut sim, &q).unwrap();
        taskc_runtime::PhysicalRobot::step(&mut sim).unwrap();
        let reading = taskc_runtime::PhysicalRobot::state(&sim).wrench.unwrap();
        let r = Matrix3::from_row_slice(&sim.ft_pose().rot);
        let twist = taskc_sims::calibrate::sensor_twist(&sim);
        let w = moving.external(&reading, &r, &twist);
        let g = static_only.external(&reading, &r, &[0.0; 6]);
        if t > 0.3 {
            ss_moving += Vector3::new(w[0], w[1], w[2]).norm_squared();
            ss_static += Vector3::new(g[0], g[1], g[2]).norm_squared();
            ts_moving += Vector3::new(w[3], w[4], w[5]).norm_squared();
            ts_static += Vector3::new(g[3], g[4], g[5]).norm_squared();
            n += 1.0;
        }
    }
    let (f_moving, f_static) = ((ss_moving / n).sqrt(), (ss_static / n).sqrt());
    let (t_moving, t_static) = ((ts_moving / n).sqrt(), (ts_static / n).sqrt());
    eprintln!(
        "moving: RMS |F_ext| {f_moving:.3} N with Alg. 5's motion term, {f_static:.3} N with \
         gravity only; |T_ext| {t_moving:.4} vs {t_static:.4} N·m"
    );
    assert!(f_moving < 0.5 * f_static, "{f_moving} vs {f_static}");
}
