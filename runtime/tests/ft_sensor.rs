//! The F/T sensor model of `runtime::ft`: its statistics, saturation, drift, determinism and
//! errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_runtime::Wrench;
use taskc_runtime::ft::{PerAxis, SensorError, SensorModel, SensorModelSettings};

const DT: f64 = 0.002;

fn wrench(v: PerAxis) -> Wrench {
    Wrench {
        force: [v[0], v[1], v[2]],
        torque: [v[3], v[4], v[5]],
    }
}

fn axes(w: &Wrench) -> PerAxis {
    [
        w.force[0],
        w.force[1],
        w.force[2],
        w.torque[0],
        w.torque[1],
        w.torque[2],
    ]
}

#[test]
fn the_ideal_sensor_is_the_identity() {
    let mut s = SensorModel::new(SensorModelSettings::ideal(), DT, 7).unwrap();
    for i in 0..1000 {
        let x = i as f64;
        let w = wrench([x * 0.37 - 100.0, -x, 1e4 * x, x.sin(), -1e-9 * x, 0.0]);
        assert_eq!(s.read(&w), w, "reading {i}");
    }
    assert_eq!(s.drift(), [0.0; 6]);
}

#[test]
fn the_mean_is_the_offset_and_the_spread_is_sigma() {
    let settings = SensorModelSettings {
        noise_sigma: [0.125, 0.25, 0.5, 0.004, 0.01, 0.02],
        offset: [1.0, -2.0, 0.5, 0.03, -0.01, 0.0],
        ..SensorModelSettings::ideal()
    };
    let truth = [3.0, 0.0, -11.8, 0.2, 0.0, -0.1];
    let n = 40_000;
    let mut s = SensorModel::new(settings.clone(), DT, 42).unwrap();
    let mut sum = [0.0; 6];
    let mut sum_sq = [0.0; 6];
    for _ in 0..n {
        let y = axes(&s.read(&wrench(truth)));
        for k in 0..6 {
            let e = y[k] - truth[k];
            sum[k] += e;
            sum_sq[k] += e * e;
        }
    }
    let nf = n as f64;
    for k in 0..6 {
        let sigma = settings.noise_sigma[k];
        let mean = sum[k] / nf;
        let sd = ((sum_sq[k] - nf * mean * mean) / (nf - 1.0)).sqrt();
        // Five standard errors: the sample mean's is σ/√n, the sample standard deviation's
        // σ/√(2n) for a normal sample. A correct model misses by that much with probability
        // below 1e-6 per axis (and the seed is fixed, so the test cannot flake).
        let mean_tol = 5.0 * sigma / nf.sqrt();
        let sd_tol = 5.0 * sigma / (2.0 * nf).sqrt();
        assert!(
            (mean - settings.offset[k]).abs() < mean_tol,
            "axis {k}: mean {mean} vs offset {} ± {mean_tol}",
            settings.offset[k]
        );
        assert!(
            (sd - sigma).abs() < sd_tol,
            "axis {k}: σ {sd} vs {sigma} ± {sd_tol}"
        );
    }
}

#[test]
fn readings_beyond_the_range_are_clipped() {
    let range = [290.0, 290.0, 580.0, 10.0, 10.0, 10.0];
    let settings = SensorModelSettings {
        range: Some(range),
        ..SensorModelSettings::ideal()
    };
    let mut s = SensorModel::new(settings, DT, 1).unwrap();
    let over = s.read(&wrench([1e3, -300.0, 580.5, 11.0, -1e9, f64::INFINITY]));
    assert_eq!(axes(&over), [290.0, -290.0, 580.0, 10.0, -10.0, 10.0]);
    let inside = wrench([289.0, -290.0, 0.0, 9.99, -10.0, 0.0]);
    assert_eq!(s.read(&inside), inside);
    // With noise and an offset the clipped value is still exactly the range.
    let noisy = SensorModelSettings {
        range: Some(range),
        ..SensorModelSettings::mini45()
    };
    let mut s = SensorModel::new(noisy, DT, 1).unwrap();
    for _ in 0..100 {
        let y = axes(&s.read(&wrench([-1e4, 1e4, 1e4, 50.0, -50.0, 50.0])));
        assert_eq!(y, [-290.0, 290.0, 580.0, 10.0, -10.0, 10.0]);
    }
}

#[test]
fn the_same_seed_gives_the_same_readings() {
    let read = |seed: u64| {
        let mut s = SensorModel::new(SensorModelSettings::mini45(), DT, seed).unwrap();
        (0..500)
            .map(|i| s.read(&wrench([i as f64, 0.0, -11.8, 0.0, 0.1, 0.0])))
            .collect::<Vec<_>>()
    };
    assert_eq!(read(3), read(3));
    assert_ne!(read(3), read(4));
}

#[test]
fn the_drift_wanders_within_its_bound() {
    let bound = [0.5, 1.0, 2.0, 0.01, 0.02, 0.03];
    let settings = SensorModelSettings {
        drift_rate: [2.0, 2.0, 2.0, 0.05, 0.05, 0.05],
        drift_bound: bound,
        ..SensorModelSettings::ideal()
    };
    let mut s = SensorModel::new(settings, DT, 9).unwrap();
    let mut reached = [0.0f64; 6];
    for _ in 0..50_000 {
        let y = axes(&s.read(&wrench([0.0; 6])));
        let d = s.drift();
        assert_eq!(y, d, "no noise, no offset: the reading is the drift");
        for k in 0..6 {
            assert!(
                d[k].abs() <= bound[k],
                "axis {k}: {} beyond {}",
                d[k],
                bound[k]
            );
            reached[k] = reached[k].max(d[k].abs());
        }
    }
    for k in 0..6 {
        assert!(
            reached[k] > 0.9 * bound[k],
            "axis {k} reached only {}",
            reached[k]
        );
    }
}

#[test]
fn unbounded_drift_spreads_as_the_square_root_of_time() {
    // Var d(t) = r²·t for a random walk of intensity r, far from its bound.
    let (rate, steps, runs) = (0.05, 500, 2000);
    let settings = SensorModelSettings {
        drift_rate: [rate; 6],
        drift_bound: [1e6; 6],
        ..SensorModelSettings::ideal()
    };
    let mut sum_sq = 0.0;
    for seed in 0..runs {
        let mut s = SensorModel::new(settings.clone(), DT, seed).unwrap();
        for _ in 0..steps {
            s.read(&wrench([0.0; 6]));
        }
        sum_sq += s.drift().iter().map(|d| d * d).sum::<f64>();
    }
    let n = (runs * 6) as f64;
    let var = sum_sq / n;
    let want = rate * rate * DT * steps as f64;
    // The variance estimate of n normal draws has relative standard error √(2/n) ≈ 0.013.
    assert!(
        (var / want - 1.0).abs() < 5.0 * (2.0 / n).sqrt(),
        "drift variance {var} vs r²t = {want}"
    );
}

#[test]
fn the_mini45_defaults_are_valid_and_saturate_at_its_ranges() {
    let d = SensorModelSettings::default();
    assert_eq!(d, SensorModelSettings::mini45());
    d.validate().unwrap();
    assert_eq!(d.range, Some([290.0, 290.0, 580.0, 10.0, 10.0, 10.0]));
    assert_eq!(d.noise_sigma[0], 0.125);
    assert!(d.noise_sigma[3] > 0.0 && d.noise_sigma[3] < d.noise_sigma[0]);
    assert_eq!(d.offset, [0.0; 6]);
    SensorModelSettings::ideal().validate().unwrap();
}

#[test]
fn invalid_settings_are_errors() {
    let ideal = SensorModelSettings::ideal;
    let mut cases: Vec<(SensorModelSettings, &str)> = Vec::new();
    let mut s = ideal();
    s.noise_sigma[1] = -0.1;
    cases.push((s, "noise σ of axis Fy is -0.1"));
    let mut s = ideal();
    s.noise_sigma[5] = f64::NAN;
    cases.push((s, "noise σ of axis Tz is NaN"));
    let mut s = ideal();
    s.offset[2] = f64::INFINITY;
    cases.push((s, "offset of axis Fz is inf"));
    let mut s = ideal();
    s.drift_rate[3] = -1.0;
    cases.push((s, "drift intensity of axis Tx"));
    let mut s = ideal();
    s.drift_bound[4] = f64::NEG_INFINITY;
    cases.push((s, "drift bound of axis Ty"));
    let mut s = ideal();
    s.range = Some([1.0, 1.0, 0.0, 1.0, 1.0, 1.0]);
    cases.push((s, "sensing range of axis Fz is 0"));
    let mut s = ideal();
    s.range = Some([1.0, -1.0, 1.0, 1.0, 1.0, 1.0]);
    cases.push((s, "sensing range of axis Fy is -1"));
    let mut s = ideal();
    s.range = Some([1.0, 1.0, 1.0, f64::NAN, 1.0, 1.0]);
    cases.push((s, "sensing range of axis Tx is NaN"));
    let mut s = ideal();
    s.range = Some([f64::INFINITY, 1.0, 1.0, 1.0, 1.0, 1.0]);
    cases.push((s, "sensing range of axis Fx is inf"));
    for (settings, message) in cases {
        let e = settings.validate().unwrap_err();
        assert!(e.to_string().contains(message), "{e} lacks {message:?}");
        // (Compared as text: a NaN inside the error is unequal to itself.)
        let from_new = SensorModel::new(settings, DT, 0).unwrap_err();
        assert_eq!(from_new.to_string(), e.to_string());
    }
    for dt in [0.0, -0.002, f64::NAN, f64::INFINITY] {
        let e = SensorModel::new(ideal(), dt, 0).unwrap_err();
        assert!(matches!(e, SensorError::SamplePeriod(_)), "{e:?}");
    }
}
