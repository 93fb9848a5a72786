//! DMP fit and reference evaluation.
//!
//! - fit: a 10 s demonstration at 500 Hz (5001 samples), 30 kernels, 1 and 3 DoF (target ≤ 5 ms);
//! - eval: one reference sample (y, ẏ, ÿ) of a 3-DoF DMP (target ≤ 1 µs per DoF), and of a
//!   quaternion DMP.
//!
//! `cargo bench -p taskc-runtime --bench dmp`

#![allow(clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{UnitQuaternion, Vector3};
use taskc_runtime::dmp::{Dmp, FitOptions, QuatDmp, Sample};

fn demo(dof: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let times: Vec<f64> = (0..=5000).map(|k| k as f64 * 0.002).collect();
    let values = times
        .iter()
        .map(|t| {
            let s = t / 10.0;
            let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            (0..dof)
                .map(|d| (d as f64 + 1.0) * mj + 0.1 * (3.0 * s + d as f64).sin())
                .collect()
        })
        .collect();
    (times, values)
}

fn dmp(c: &mut Criterion) {
    for dof in [1, 3] {
        let (t, v) = demo(dof);
        c.bench_function(&format!("fit/10s-500Hz-30k/{dof}dof"), |b| {
            b.iter(|| Dmp::fit(&t, &v, FitOptions::default()).expect("fit"))
        });
    }
    let (t, v) = demo(3);
    let mut d = Dmp::fit(&t, &v, FitOptions::default()).expect("fit");
    d.set_goal(&[1.2, 2.1, 3.3]);
    let mut s = Sample::zeros(3);
    let mut x = 0.0;
    c.bench_function("eval/3dof", |b| {
        b.iter(|| {
            x = (x + 0.000_37) % 1.0;
            d.eval(std::hint::black_box(x), 0.1, 0.0, &mut s);
            std::hint::black_box(s.y[0])
        })
    });
    let qs: Vec<UnitQuaternion<f64>> = t
        .iter()
        .map(|t| UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.5, -0.2) * (t / 10.0)))
        .collect();
    let mut q = QuatDmp::fit(&t, &qs, FitOptions::default()).expect("fit");
    c.bench_function("eval/quaternion", |b| {
        b.iter(|| {
            x = (x + 0.000_37) % 1.0;
            std::hint::black_box(q.eval(std::hint::black_box(x), 0.1, 0.0).q)
        })
    });
}

criterion_group!(benches, dmp);
criterion_main!(benches);
