//! The closed form of `stability.rs` against the loop itself: Eq. 2.36 and the virtual robot's
//! integration simulated tick by tick.

use super::*;

/// One tick of Eq. 2.36 with the reference frozen at 0, then the virtual robot's exact
/// integration: (ξ, ξ̇) → (ξ + ξ̇*·Δt, ξ̇*).
fn tick(d: f64, k: f64, dt: f64, (xi, v): (f64, f64)) -> (f64, f64) {
    let cmd = v + (d * (0.0 - v) + k * (0.0 - xi)) * dt;
    (xi + cmd * dt, cmd)
}

/// Whether the loop's error grows: 10⁴ ticks from a state that excites both roots, measured
/// in (ξ, Δt·ξ̇) so that the velocity's scale 1/Δt does not count as growth.
fn grows(d: f64, k: f64, dt: f64) -> bool {
    let mut s = (1.0, -0.37 / dt);
    for _ in 0..10_000 {
        s = tick(d, k, dt, s);
        let size = s.0.abs().max((s.1 * dt).abs());
        if !size.is_finite() || size > 1e3 {
            return true;
        }
    }
    false
}

const RATES: [f64; 8] = [10.0, 25.0, 50.0, 100.0, 250.0, 500.0, 1000.0, 2000.0];
const DS: [f64; 10] = [
    0.0, 1.0, 10.0, 40.0, 80.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0,
];
const KS: [f64; 8] = [0.0, 10.0, 300.0, 1e3, 1e4, 1e5, 1e6, 1e7];

#[test]
fn the_tick_is_the_matrix_of_the_module_doc() {
    // [eₖ₊₁; ėₖ₊₁] = [[1 − KΔt², Δt(1 − DΔt)]; [−KΔt, 1 − DΔt]]·[eₖ; ėₖ], e = 0 − ξ.
    for (d, k, dt) in [(80.0, 300.0, 0.002), (2000.0, 1e6, 0.002), (3.0, 7.0, 0.1)] {
        let (e, ed) = (0.3, -1.7);
        let (xi, v) = tick(d, k, dt, (-e, -ed));
        let e1 = (1.0 - k * dt * dt) * e + dt * (1.0 - d * dt) * ed;
        let ed1 = -k * dt * e + (1.0 - d * dt) * ed;
        assert!((-xi - e1).abs() < 1e-12 && (-v - ed1).abs() < 1e-9 * ed1.abs().max(1.0));
    }
}

#[test]
fn the_roots_are_the_eigenvalues_of_the_tick() {
    for &rate in &RATES {
        for &d in &DS {
            for &k in &KS {
                let dt = 1.0 / rate;
                let (a, b) = (d * dt, k * dt * dt);
                // det(A − λI) of the unscaled matrix, in complex arithmetic.
                let (a11, a12, a21, a22) = (1.0 - b, dt * (1.0 - a), -k * dt, 1.0 - a);
                for (re, im) in roots(a, b) {
                    let (p, q) = (a11 - re, a22 - re);
                    let det_re = p * q - im * im - a12 * a21;
                    let det_im = -im * (p + q);
                    let scale = 1.0 + a * a + b * b + re * re + im * im;
                    assert!(
                        det_re.hypot(det_im) < 1e-9 * scale,
                        "D {d}, K {k}, {rate} Hz: ({re}, {im}) is no eigenvalue"
                    );
                }
            }
        }
    }
}

#[test]
fn the_rule_agrees_with_simulating_the_loop() {
    let (mut unstable, mut stable) = (0, 0);
    for &rate in &RATES {
        for &d in &DS {
            for &k in &KS {
                let dt = 1.0 / rate;
                let (a, b) = (d * dt, k * dt * dt);
                if (a == 0.0 && b == 0.0) || (2.0 * a + b - 4.0).abs() < 0.05 {
                    continue; // no feedback, or too near the boundary for 10⁴ ticks to tell
                }
                let rule = verdict(a, b) == Verdict::Unstable;
                assert_eq!(
                    grows(d, k, dt),
                    rule,
                    "D {d}, K {k} at {rate} Hz (D·Δt {a}, K·Δt² {b})"
                );
                if rule {
                    unstable += 1;
                } else {
                    stable += 1;
                }
            }
        }
    }
    assert!(
        unstable > 100 && stable > 100,
        "{unstable} unstable, {stable} stable"
    );
}

#[test]
fn the_simulated_boundary_is_the_closed_form() {
    // The smallest K that grows, by bisection on the simulation, against K·Δt² = 4 − 2·D·Δt;
    // and for K = 0 the smallest D that grows against D·Δt = 2.
    for (d, rate) in [
        (0.0, 500.0),
        (80.0, 500.0),
        (600.0, 500.0),
        (80.0, 50.0),
        (1.0, 1.0),
    ] {
        let dt = 1.0 / rate;
        // From K·Δt² = 0.1 (a smaller K with D = 0 is an undamped swing too wide to tell from
        // growth in 10⁴ ticks) to 10.
        let (mut lo, mut hi) = (0.1 * rate * rate, 10.0 * rate * rate);
        assert!(!grows(d, lo, dt) && grows(d, hi, dt));
        for _ in 0..40 {
            let mid = (lo + hi) / 2.0;
            if grows(d, mid, dt) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let k = (4.0 - 2.0 * d * dt) * rate * rate;
        assert!(
            (hi - k).abs() < 1e-2 * k,
            "D {d} at {rate} Hz: K* {hi}, closed form {k}"
        );
        assert!((stable_rate(d, k) - rate).abs() < 1e-9 * rate);
    }
    for rate in [10.0, 500.0] {
        let dt = 1.0 / rate;
        let (mut lo, mut hi) = (0.0, 10.0 * rate);
        for _ in 0..40 {
            let mid = (lo + hi) / 2.0;
            if grows(mid, 0.0, dt) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        assert!((hi - 2.0 * rate).abs() < 1e-2 * rate, "{rate} Hz: D* {hi}");
    }
}

#[test]
fn the_spectral_radius_is_the_simulated_growth_per_tick() {
    for (d, k, rate) in [
        (2000.0, 1e6, 500.0),
        (80.0, 0.0, 25.0),
        (80.0, 0.0, 10.0),
        (0.0, 2.5e5, 100.0),
    ] {
        let dt = 1.0 / rate;
        let (a, b) = (d * dt, k * dt * dt);
        let mut s = (1.0, -0.37 / dt);
        let n = 200;
        let mut log_growth = 0.0;
        for _ in 0..n {
            s = tick(d, k, dt, s);
            // Renormalized each tick so nothing overflows; the log-sizes add up.
            let size = s.0.abs().max((s.1 * dt).abs());
            log_growth += size.ln();
            s = (s.0 / size, s.1 / size);
        }
        let per_tick = (log_growth / n as f64).exp();
        let rho = spectral_radius(a, b);
        assert!(
            (per_tick - rho).abs() < 2e-2 * rho,
            "D {d}, K {k}, {rate} Hz: {per_tick} vs {rho}"
        );
    }
}

#[test]
fn a_velocity_loop_chatters_exactly_above_one_tick_of_damping() {
    // K = 0: ėₖ₊₁ = (1 − D·Δt)·ėₖ, which flips sign every tick iff D·Δt > 1.
    let dt = 0.002;
    for a in [0.1, 0.5, 0.99, 1.01, 1.5, 1.99] {
        let d = a / dt;
        let mut s = (0.0, 1.0);
        let mut flips = 0;
        for _ in 0..50 {
            let next = tick(d, 0.0, dt, s);
            flips += usize::from(next.1 * s.1 < 0.0);
            s = next;
        }
        let chatter = verdict(a, 0.0) == Verdict::Chatters;
        assert_eq!(chatter, a > 1.0);
        assert_eq!(flips, if chatter { 50 } else { 0 }, "D·Δt {a}");
    }
}

#[test]
fn chatter_is_a_root_with_negative_real_part() {
    let mut chatter = 0;
    for &rate in &RATES {
        for &d in &DS {
            for &k in &KS {
                let dt = 1.0 / rate;
                let (a, b) = (d * dt, k * dt * dt);
                let v = verdict(a, b);
                if v == Verdict::Unstable || b == 0.0 {
                    continue;
                }
                let negative = roots(a, b).iter().any(|(re, _)| *re < -1e-12);
                assert_eq!(v == Verdict::Chatters, negative, "D {d}, K {k}, {rate} Hz");
                chatter += usize::from(negative);
            }
        }
    }
    assert!(chatter > 10, "{chatter}");
}

#[test]
fn the_rates_are_where_the_verdict_changes() {
    for &d in &DS {
        for &k in &KS {
            if d == 0.0 && k == 0.0 {
                continue;
            }
            let v = |rate: f64| verdict(d / rate, k / (rate * rate));
            let (s, c) = (stable_rate(d, k), calm_rate(d, k));
            assert_eq!(v(s * 0.999), Verdict::Unstable, "D {d}, K {k}");
            assert_ne!(v(s * 1.001), Verdict::Unstable, "D {d}, K {k}");
            assert_eq!(v(c * 1.001), Verdict::WellDamped, "D {d}, K {k}");
            if c > s * 1.002 {
                assert_eq!(v(c * 0.999), Verdict::Chatters, "D {d}, K {k}");
            }
        }
    }
}

#[test]
fn the_cases_of_the_report_and_the_thesis() {
    let at = |d: f64, k: f64, rate: f64| verdict(d / rate, k / (rate * rate));
    // The user report: D·Δt = 4, K·Δt² = 4.
    assert_eq!(at(2000.0, 1e6, 500.0), Verdict::Unstable);
    assert!((spectral_radius(4.0, 4.0) - (3.0 + 12f64.sqrt())).abs() < 1e-12);
    assert!((stable_rate(2000.0, 1e6) - (2000.0 + 8e6f64.sqrt()) / 4.0).abs() < 1e-9);
    assert_eq!(calm_rate(2000.0, 1e6), 2000.0);
    // D 80 velocity-only at 25 Hz (D·Δt = 3.2) and 10 Hz (8), 50 Hz (1.6), 80 Hz (1).
    assert_eq!(at(80.0, 0.0, 25.0), Verdict::Unstable);
    assert!((spectral_radius(3.2, 0.0) - 2.2).abs() < 1e-12);
    assert_eq!(at(80.0, 0.0, 10.0), Verdict::Unstable);
    assert_eq!(at(80.0, 0.0, 50.0), Verdict::Chatters);
    assert_eq!(at(80.0, 0.0, 80.0), Verdict::WellDamped);
    // The thesis's gains at 500 Hz; continuous under-damping alone is no chatter.
    assert_eq!(at(80.0, 300.0, 500.0), Verdict::WellDamped);
    assert_eq!(at(80.0, 0.0, 500.0), Verdict::WellDamped);
    assert_eq!(at(1.0, 1e4, 500.0), Verdict::WellDamped);
    assert_eq!(at(0.0, 0.0, 1.0), Verdict::WellDamped);
}

#[test]
fn short_numbers() {
    assert_eq!(short(4.0), "4");
    assert_eq!(short(6.464_101_6), "6.464");
    assert_eq!(short(0.0012), "0.0012");
    assert_eq!(short(1e6), "1000000");
    assert_eq!(short(1207.1068), "1207");
    assert_eq!(short(0.0), "0");
}
