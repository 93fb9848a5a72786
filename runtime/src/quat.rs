//! Orientation algebra on unit quaternions (thesis "From Learning to Execution", Sec. 2.1.5).
//!
//! Orientations are [`UnitQuaternion<f64>`]. nalgebra *stores* the coefficients as
//! `[x, y, z, w]` (see `Quaternion::coords`), whereas MuJoCo (`xquat`, `qpos` of free and ball
//! joints) uses `[w, x, y, z]`. Convert at the boundary with [`from_wxyz`] and [`to_wxyz`];
//! never index `coords` directly.
//!
//! # Convention: the log map returns the rotation vector
//!
//! For a rotation by the angle θ ∈ \[0, π\] about the unit axis k,
//!
//! * [`log`]`(Q) = η = θ·k` (the *rotation vector*, full angle), and
//! * [`exp`]`(η) = [cos(|η|/2), sin(|η|/2)·η/|η|]` is its inverse.
//!
//! Why the full angle: with this choice the time derivative of η equals the angular velocity
//! to first order near the identity (η̇ ≈ ω, exactly `η̇ = J⁻¹(η)·ω` with `J⁻¹(0) = I`), and
//! an orientation error `log(Q_d ⊗ Q̄)` is measured in radians, so the same gains and
//! tolerances can be used for it as for any other angular quantity.
//!
//! **Factor-2 pitfall.** The quaternion logarithm proper, `nalgebra::Quaternion::ln`, returns
//! the *half*-angle vector θ/2·k (as an imaginary quaternion). Using it as an orientation
//! error silently halves every orientation gain. (`UnitQuaternion::ln` in nalgebra 0.35 in
//! turn returns the full angle, so the two nalgebra functions disagree with each other.)
//! This module uses neither; all conversions go through [`log`] and [`exp`] below.
//!
//! # Frames
//!
//! Angular velocities ω are *spatial* (expressed in the fixed/world frame, the frame in which
//! η is expressed): `Q̇ = ½·[0, ω] ⊗ Q` ([`quat_rate`]). The Jacobian relating η̇ and ω is
//! then the left Jacobian of SO(3) ([`omega_from_eta_rate`]) and its inverse
//! ([`eta_rate_from_omega`]).
//!
//! # Singularities
//!
//! `Q` and `−Q` are the same rotation; [`log`] picks the representative with `w ≥ 0`, so it
//! always returns the shortest rotation, |η| ≤ π. The log map is therefore *discontinuous* at
//! θ = π: an infinitesimal change of `Q` there flips η to −η (a rotation by π about k equals
//! one about −k). The Jacobians themselves are smooth and finite at θ = π (and up to, but
//! excluding, θ = 2π for [`eta_rate_from_omega`]); only the choice of representative jumps.
//!
//! Every function is allocation-free and never panics. Near θ = 0 all coefficients are
//! evaluated with Taylor series so that there is neither a 0/0 nor cancellation.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Below `|v|/w < LOG_SERIES` (|v| the norm of the vector part), [`log`] uses a series.
const LOG_SERIES: f64 = 1e-4;
/// Below `|η| < EXP_SERIES`, [`exp`] uses a series for `sin(|η|/2)/|η|`.
const EXP_SERIES: f64 = 1e-4;
/// Below `θ < JAC_SERIES`, the Jacobian coefficients use series (through θ⁸). At the switch
/// the closed forms lose at most ~1e-13 (relative) to cancellation and the series truncation
/// error is below 1e-18, so both branches agree there.
const JAC_SERIES: f64 = 1e-1;
/// Quaternions with a smaller norm are treated as "no orientation" by [`from_wxyz`]
/// (the same threshold, `mjMINVAL`, that MuJoCo's `mju_normalize4` uses).
const MIN_NORM: f64 = 1e-15;

/// Builds a unit quaternion from MuJoCo's coefficient order `[w, x, y, z]`, normalizing it.
///
/// Like MuJoCo's `mju_normalize4`, an input with norm below 1e-15 (a zero quaternion, which
/// represents no orientation) yields the identity. Non-finite input yields a non-finite
/// quaternion.
pub fn from_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    let raw = Quaternion::new(q[0], q[1], q[2], q[3]);
    if raw.norm() < MIN_NORM {
        UnitQuaternion::identity()
    } else {
        UnitQuaternion::from_quaternion(raw)
    }
}

/// Returns the coefficients of `q` in MuJoCo's order `[w, x, y, z]`.
pub fn to_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Quaternion product `a ⊗ b` (thesis Eq. 2.6):
/// `[w_a·w_b − v_a·v_b,  w_a·v_b + w_b·v_a + v_a × v_b]`.
///
/// It composes rotations like matrices: `R(a ⊗ b) = R(a)·R(b)` (first `b`, then `a`, both
/// about fixed axes).
pub fn product(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    a * b
}

/// Conjugate `Q̄ = [w, −v]`, which for a unit quaternion is the inverse rotation
/// (`R(Q̄) = R(Q)ᵀ`).
pub fn conjugate(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    q.conjugate()
}

/// Skew-symmetric cross-product matrix: `skew(v)·u = v × u`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        0.0, -v.z, v.y, //
        v.z, 0.0, -v.x, //
        -v.y, v.x, 0.0,
    )
}

/// Logarithm map: the rotation vector `η = θ·k` of `q` (full angle θ ∈ \[0, π\], unit axis k).
///
/// `q` and `−q` give the same result (the `w ≥ 0` representative is used), so this is the
/// shortest rotation. Computed as `η = 2·atan2(|v|, w)/|v| · v`, which is accurate for every
/// angle; for tiny `|v|` the factor `2·atan2(|v|, w)/|v|` is evaluated by its series, so
/// `log(exp(η)) = η` to rounding even for |η| = 1e-12 and `log(identity) = 0` exactly.
/// Near θ = π the result is accurate but the map is discontinuous at θ = π (see the module
/// docs). This is **not** `nalgebra::Quaternion::ln`, which returns θ/2·k.
pub fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let n = v.norm();
    let factor = if n < LOG_SERIES * w {
        // atan(t)/t = 1 − t²/3 + t⁴/5 − …, with t = |v|/w < 1e-4 (next term ~1e-25).
        let t = n / w;
        let t2 = t * t;
        (2.0 / w) * (1.0 - t2 * (1.0 / 3.0 - t2 / 5.0))
    } else {
        2.0 * n.atan2(w) / n
    };
    v * factor
}

/// Exponential map, the inverse of [`log`]: `exp(η) = [cos(|η|/2), sin(|η|/2)·η/|η|]`.
///
/// Defined for every η (|η| > π wraps around as a rotation should); `sin(|η|/2)/|η|` is
/// evaluated by its series near 0, so `exp(0)` is exactly the identity.
pub fn exp(eta: &Vector3<f64>) -> UnitQuaternion<f64> {
    let theta = eta.norm();
    let half = 0.5 * theta;
    let s = if theta < EXP_SERIES {
        // sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840 − … (next term ~1e-30 here).
        let t2 = theta * theta;
        0.5 - t2 * (1.0 / 48.0 - t2 / 3840.0)
    } else {
        half.sin() / theta
    };
    UnitQuaternion::from_quaternion(Quaternion::from_parts(half.cos(), eta * s))
}

/// Coefficients `(a, b)` of the left Jacobian, `a = (1 − cos θ)/θ²`, `b = (θ − sin θ)/θ³`.
fn left_jacobian_coefficients(theta: f64) -> (f64, f64) {
    if theta < JAC_SERIES {
        let t2 = theta * theta;
        let a =
            0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 * (1.0 / 40320.0 - t2 / 3628800.0)));
        let b = 1.0 / 6.0
            - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 * (1.0 / 362880.0 - t2 / 39916800.0)));
        (a, b)
    } else {
        // 1 − cos θ = 2·sin²(θ/2) avoids the cancellation of the textbook form.
        let s = (0.5 * theta).sin();
        let a = 2.0 * s * s / (theta * theta);
        let b = (theta - theta.sin()) / (theta * theta * theta);
        (a, b)
    }
}

/// Coefficient of `[η]×²` in the inverse left Jacobian,
/// `c = 1/θ² − (1 + cos θ)/(2θ·sin θ) = 1/θ² − cot(θ/2)/(2θ)`.
fn inverse_jacobian_coefficient(theta: f64) -> f64 {
    if theta < JAC_SERIES {
        // From cot x = 1/x − x/3 − x³/45 − 2x⁵/945 − x⁷/4725 − 2x⁹/93555 − …
        let t2 = theta * theta;
        1.0 / 12.0
            + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)))
    } else {
        // The cot(θ/2) form stays finite at θ = π, where (1 + cos θ)/sin θ is 0/0.
        let half = 0.5 * theta;
        1.0 / (theta * theta) - half.cos() / (2.0 * theta * half.sin())
    }
}

/// The matrix `J(η)` with `ω = J(η)·η̇`, for `Q(t) = exp(η(t))` and ω the spatial angular
/// velocity (`Q̇ = ½·[0, ω] ⊗ Q`, ω in the same fixed frame as η).
///
/// This is the left Jacobian of SO(3),
/// `J(η) = I + (1 − cos θ)/θ²·[η]× + (θ − sin θ)/θ³·[η]×²`, θ = |η|, with the coefficients
/// evaluated by series near θ = 0 (`J(0) = I`). It is smooth for all η and invertible for
/// θ < 2π.
pub fn omega_from_eta_rate(eta: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = left_jacobian_coefficients(eta.norm());
    let s = skew(eta);
    Matrix3::identity() + s * a + s * s * b
}

/// The inverse of [`omega_from_eta_rate`]: `η̇ = J⁻¹(η)·ω` with
/// `J⁻¹(η) = I − ½[η]× + c(θ)·[η]×²`, `c(θ) = 1/θ² − (1 + cos θ)/(2θ·sin θ)`.
///
/// `c` is evaluated by its series near 0 (`c → 1/12 + θ²/720 + …`, so `J⁻¹(0) = I`) and in the
/// form `1/θ² − cot(θ/2)/(2θ)` elsewhere, which is finite at θ = π (`c(π) = 1/π²`). It grows
/// without bound as θ → 2π; for the output of [`log`] (θ ≤ π) it is always well-conditioned.
/// Note that although `J⁻¹` is finite at θ = π, the log map itself is discontinuous there, so
/// η obtained from [`log`] can jump from θ·k to −θ·k when a trajectory crosses θ = π.
pub fn eta_rate_from_omega(eta: &Vector3<f64>) -> Matrix3<f64> {
    let c = inverse_jacobian_coefficient(eta.norm());
    let s = skew(eta);
    Matrix3::identity() - s * 0.5 + s * s * c
}

/// Quaternion rate for the spatial angular velocity ω: `Q̇ = ½·[0, ω] ⊗ Q`.
pub fn quat_rate(q: &UnitQuaternion<f64>, omega: &Vector3<f64>) -> Quaternion<f64> {
    Quaternion::from_imag(*omega) * q.quaternion() * 0.5
}

/// Spatial angular velocity from a quaternion rate: ω = vector part of `2·Q̇ ⊗ Q̄`
/// (the inverse of [`quat_rate`] for rates tangent to the unit sphere).
pub fn omega_from_quat_rate(q: &UnitQuaternion<f64>, q_dot: &Quaternion<f64>) -> Vector3<f64> {
    (q_dot * q.quaternion().conjugate()).imag() * 2.0
}

/// Rate of the rotation vector of `q_rel` for the spatial angular velocity ω of `q_rel`
/// (`q̇_rel = ½·[0, ω] ⊗ q_rel`): `η̇ = J⁻¹(log(q_rel))·ω`
/// (the thesis's `J_Q` path, Alg. 3 line 9).
pub fn eta_rate(q_rel: &UnitQuaternion<f64>, omega: &Vector3<f64>) -> Vector3<f64> {
    eta_rate_from_omega(&log(q_rel)) * omega
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector4};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

    /// Uniformly distributed unit vector (rejection sampling in the cube).
    fn random_unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = v.norm();
            if n > 1e-3 && n <= 1.0 {
                return v / n;
            }
        }
    }

    /// Uniformly distributed unit quaternion (rejection sampling in the 4-cube), both signs of w.
    fn random_quat(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
        loop {
            let c = Vector4::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = c.norm();
            if n > 1e-3 && n <= 1.0 {
                return UnitQuaternion::from_quaternion(Quaternion::from(c / n));
            }
        }
    }

    fn random_vec(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
        Vector3::new(
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
        )
    }

    /// Rotation vectors covering the ball |η| ≤ π: random ones plus the listed special angles.
    fn ball_samples(rng: &mut ChaCha8Rng, n: usize, special: &[f64]) -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        for &theta in special {
            for _ in 0..20 {
                out.push(random_unit(rng) * theta);
            }
            // Axis-aligned directions too (zeros in the components).
            out.push(Vector3::x() * theta);
            out.push(Vector3::new(0.0, -theta, 0.0));
        }
        for _ in 0..n {
            let theta = rng.random_range(0.0..PI);
            out.push(random_unit(rng) * theta);
        }
        out
    }

    /// Distance between two quaternions up to sign (they are the same rotation iff ~0).
    fn quat_dist(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
        (a.coords - b.coords)
            .norm()
            .min((a.coords + b.coords).norm())
    }

    fn rot_x(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn rot_y(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rot_z(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// A random rotation matrix built from elementary rotations (independent of quaternions).
    fn random_rotation_matrix(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
        rot_z(rng.random_range(-PI..PI))
            * rot_y(rng.random_range(-PI..PI))
            * rot_x(rng.random_range(-PI..PI))
    }

    const SPECIAL_ANGLES: [f64; 6] = [0.0, 1e-12, 1e-8, 1e-4, PI - 1e-6, PI - 1e-9];

    #[test]
    fn log_exp_round_trip_over_the_ball() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut worst_rel = 0.0_f64;
        for eta in ball_samples(&mut rng, 20_000, &SPECIAL_ANGLES) {
            let back = log(&exp(&eta));
            let err = (back - eta).norm();
            let theta = eta.norm();
            if theta == 0.0 {
                assert_eq!(back, Vector3::zeros(), "log(exp(0)) must be exactly 0");
            } else {
                let rel = err / theta;
                worst_rel = worst_rel.max(rel);
                assert!(
                    rel <= 1e-12 && err <= 1e-12 * theta.max(1e-3),
                    "log(exp(η)) ≠ η: |η| = {theta:e}, err = {err:e}"
                );
            }
        }
        println!("log∘exp: worst relative error {worst_rel:e}");
    }

    #[test]
    fn exp_log_round_trip_for_random_quaternions() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut worst = 0.0_f64;
        let mut saw_negative_w = false;
        for _ in 0..20_000 {
            let q = random_quat(&mut rng);
            saw_negative_w |= q.w < 0.0;
            let eta = log(&q);
            assert!(
                eta.norm() <= PI + 1e-15,
                "log must return the shortest rotation"
            );
            // q and −q give the same rotation vector.
            let neg = UnitQuaternion::new_unchecked(-q.into_inner());
            assert!((log(&neg) - eta).norm() <= 1e-15, "log(−q) ≠ log(q)");
            let d = quat_dist(&exp(&eta), &q);
            worst = worst.max(d);
            assert!(d <= 1e-14, "exp(log(q)) ≠ ±q: distance {d:e}");
        }
        assert!(saw_negative_w);
        println!("exp∘log: worst quaternion distance (up to sign) {worst:e}");
    }

    #[test]
    fn log_agrees_with_nalgebra_scaled_axis_of_rotation_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut worst = 0.0_f64;
        let mut worst_matrix = 0.0_f64;
        let mut checked = 0;
        while checked < 5_000 {
            let m = random_rotation_matrix(&mut rng);
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
            if q.angle() > PI - 1e-6 {
                continue; // The sign of η is arbitrary at π.
            }
            let eta = log(&q);
            let reference = q.scaled_axis();
            let err = (eta - reference).norm();
            worst = worst.max(err);
            assert!(err <= 1e-14, "log ≠ scaled_axis: {eta} vs {reference}");
            // And exp(log(q)) reproduces the original (quaternion-free) matrix.
            let m_back = exp(&eta).to_rotation_matrix().into_inner();
            let err_m = (m_back - m).abs().max();
            worst_matrix = worst_matrix.max(err_m);
            assert!(err_m <= 1e-14, "R(exp(log(q))) ≠ R: {err_m:e}");
            checked += 1;
        }
        println!("log vs scaled_axis: worst {worst:e}; R round trip: worst {worst_matrix:e}");
    }

    #[test]
    fn exp_matches_rodrigues_formula() {
        // R(exp(η)) = I + sin θ/θ·[η]× + (1 − cos θ)/θ²·[η]×², an independent statement of the
        // full-angle convention (a half-angle exp would rotate by θ/2).
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut worst = 0.0_f64;
        for eta in ball_samples(&mut rng, 5_000, &[1e-3, 0.5, PI - 1e-6]) {
            let theta = eta.norm();
            let s = skew(&eta);
            let rodrigues = Matrix3::identity()
                + s * (theta.sin() / theta)
                + s * s * ((1.0 - theta.cos()) / (theta * theta));
            let err = (exp(&eta).to_rotation_matrix().into_inner() - rodrigues)
                .abs()
                .max();
            worst = worst.max(err);
            assert!(err <= 1e-14, "exp ≠ Rodrigues at |η| = {theta}: {err:e}");
        }
        println!("exp vs Rodrigues: worst {worst:e}");
    }

    #[test]
    fn small_angles_are_exact() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        assert_eq!(log(&UnitQuaternion::identity()), Vector3::zeros());
        assert_eq!(exp(&Vector3::zeros()), UnitQuaternion::identity());
        let mut worst = 0.0_f64;
        for _ in 0..1_000 {
            let axis = random_unit(&mut rng);
            let eta = axis * 1e-9;
            let q = exp(&eta);
            // The vector part is η/2 (not η): catches a factor 2 in exp.
            assert!((q.imag() - eta * 0.5).amax() <= 1e-25);
            let err = (log(&q) - eta).amax();
            worst = worst.max(err);
            assert!(err <= 1e-20, "log(exp(η)) ≠ η at |η| = 1e-9: {err:e}");
            // Same through an independent constructor.
            let q2 = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(axis), 1e-9);
            assert!((log(&q2) - eta).amax() <= 1e-20);
        }
        println!("|η| = 1e-9: worst absolute error of log(exp(η)) {worst:e}");
    }

    #[test]
    fn omega_from_eta_rate_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let h = 1e-6;
        let mut etas = ball_samples(&mut rng, 2_000, &[0.0, 1e-9, 1e-5, 0.1, 1.0, PI - 1e-3]);
        // exp and J are smooth through π (only log jumps there).
        etas.push(Vector3::z() * PI);
        etas.push(random_unit(&mut rng) * (PI + 0.5));
        let mut worst = 0.0_f64;
        for eta in etas {
            let eta_dot = random_vec(&mut rng, 1.0);
            let q = exp(&eta);
            let dq = (exp(&(eta + eta_dot * h)).into_inner()
                - exp(&(eta - eta_dot * h)).into_inner())
                / (2.0 * h);
            let omega_fd = (dq * q.quaternion().conjugate()).imag() * 2.0;
            let omega = omega_from_eta_rate(&eta) * eta_dot;
            let err = (omega - omega_fd).norm() / eta_dot.norm();
            worst = worst.max(err);
            assert!(
                err <= 1e-7,
                "J(η)·η̇ ≠ finite difference at |η| = {}: {err:e}",
                eta.norm()
            );
        }
        println!("J(η) vs finite differences: worst scaled error {worst:e}");
    }

    #[test]
    fn eta_rate_matches_finite_differences_of_log() {
        // η̇ = d/dt log(exp(t·ω) ⊗ Q) at t = 0, i.e. the spatial angular velocity ω.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let h = 1e-6;
        let mut worst = 0.0_f64;
        for eta in ball_samples(&mut rng, 2_000, &[0.0, 1e-9, 1e-5, 0.1, PI - 1e-3]) {
            let q = exp(&eta);
            let omega = random_vec(&mut rng, 1.0);
            let plus = log(&(exp(&(omega * h)) * q));
            let minus = log(&(exp(&(-omega * h)) * q));
            let fd = (plus - minus) / (2.0 * h);
            let err = (eta_rate(&q, &omega) - fd).norm() / omega.norm();
            worst = worst.max(err);
            assert!(
                err <= 1e-7,
                "J⁻¹(η)·ω ≠ finite difference at |η| = {}: {err:e}",
                eta.norm()
            );
        }
        println!("eta_rate vs finite differences of log: worst scaled error {worst:e}");
    }

    #[test]
    fn eta_rate_from_omega_inverts_omega_from_eta_rate() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut worst = 0.0_f64;
        let special = [0.0, 1e-10, 1e-5, JAC_SERIES, PI - 1e-4, PI];
        for eta in ball_samples(&mut rng, 5_000, &special) {
            let j = omega_from_eta_rate(&eta);
            let j_inv = eta_rate_from_omega(&eta);
            assert!(
                j_inv.iter().all(|x| x.is_finite()),
                "J⁻¹ not finite at {eta}"
            );
            let err = (j * j_inv - Matrix3::identity())
                .abs()
                .max()
                .max((j_inv * j - Matrix3::identity()).abs().max());
            worst = worst.max(err);
            assert!(err <= 1e-12, "J·J⁻¹ ≠ I at |η| = {}: {err:e}", eta.norm());
        }
        // At exactly θ = π the coefficient is 1/π².
        let eta = Vector3::new(0.0, 0.0, PI);
        let expected = Matrix3::identity() - skew(&eta) * 0.5 + skew(&eta) * skew(&eta) / (PI * PI);
        assert!((eta_rate_from_omega(&eta) - expected).abs().max() <= 1e-15);
        assert_eq!(omega_from_eta_rate(&Vector3::zeros()), Matrix3::identity());
        assert_eq!(eta_rate_from_omega(&Vector3::zeros()), Matrix3::identity());
        println!("J·J⁻¹ = I: worst entry error {worst:e}");
    }

    #[test]
    fn series_and_closed_forms_agree_where_they_switch() {
        // The closed forms, written out naively, compared with the functions just below and at
        // the series threshold.
        for theta in [0.05, JAC_SERIES * (1.0 - 1e-12), JAC_SERIES, 0.2] {
            let (a, b) = left_jacobian_coefficients(theta);
            let c = inverse_jacobian_coefficient(theta);
            let t2 = theta * theta;
            let a_ref = (1.0 - theta.cos()) / t2;
            let b_ref = (theta - theta.sin()) / (t2 * theta);
            let c_ref = 1.0 / t2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin());
            for (got, want, name) in [(a, a_ref, "a"), (b, b_ref, "b"), (c, c_ref, "c")] {
                let rel = ((got - want) / want).abs();
                assert!(
                    rel <= 1e-12,
                    "{name}({theta}) = {got} vs {want} (rel {rel:e})"
                );
            }
        }
    }

    #[test]
    fn product_conjugate_and_mujoco_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut worst = 0.0_f64;
        for _ in 0..2_000 {
            let a = random_quat(&mut rng);
            let b = random_quat(&mut rng);
            let ra = a.to_rotation_matrix().into_inner();
            let rb = b.to_rotation_matrix().into_inner();
            let ab = product(&a, &b);
            // Eq. 2.6 written out.
            let (wa, va, wb, vb) = (a.w, a.imag(), b.w, b.imag());
            let w = wa * wb - va.dot(&vb);
            let v = vb * wa + va * wb + va.cross(&vb);
            assert!((ab.w - w).abs() <= 1e-15 && (ab.imag() - v).amax() <= 1e-15);
            let err = (ab.to_rotation_matrix().into_inner() - ra * rb).abs().max();
            worst = worst.max(err);
            assert!(err <= 1e-14, "R(a ⊗ b) ≠ R(a)·R(b): {err:e}");
            // The conjugate is the inverse.
            let ac = conjugate(&a);
            assert!(quat_dist(&product(&a, &ac), &UnitQuaternion::identity()) <= 1e-15);
            assert!(
                (ac.to_rotation_matrix().into_inner() - ra.transpose())
                    .abs()
                    .max()
                    <= 1e-15
            );
            // [w, x, y, z] round trip, and normalization.
            let wxyz = to_wxyz(&a);
            assert_eq!(wxyz, [a.w, a.coords[0], a.coords[1], a.coords[2]]);
            assert!(quat_dist(&from_wxyz(wxyz), &a) <= 1e-15);
            let scaled = wxyz.map(|x| 3.0 * x);
            assert!(quat_dist(&from_wxyz(scaled), &a) <= 1e-15);
        }
        // 90° about z is [√½, 0, 0, √½] in MuJoCo's order.
        let qz = from_wxyz([FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2]);
        assert!((qz * Vector3::x() - Vector3::y()).amax() <= 1e-15);
        assert!((log(&qz) - Vector3::z() * FRAC_PI_2).amax() <= 1e-15);
        let w = to_wxyz(&UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            FRAC_PI_2,
        ));
        let expected = [FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2];
        assert!(w.iter().zip(expected).all(|(g, e)| (g - e).abs() <= 1e-15));
        assert_eq!(from_wxyz([0.0; 4]), UnitQuaternion::identity());
        println!("R(a ⊗ b) vs R(a)·R(b): worst entry error {worst:e}");
    }

    #[test]
    fn quat_rate_and_omega_from_quat_rate_are_inverse() {
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        let mut worst = 0.0_f64;
        for _ in 0..5_000 {
            let q = random_quat(&mut rng);
            let omega = random_vec(&mut rng, 5.0);
            let q_dot = quat_rate(&q, &omega);
            // A unit-norm trajectory has Q̇ ⟂ Q.
            assert!(q_dot.coords.dot(&q.coords).abs() <= 1e-14);
            let err = (omega_from_quat_rate(&q, &q_dot) - omega).norm();
            worst = worst.max(err);
            assert!(err <= 1e-14 * (1.0 + omega.norm()));
            // The other direction, for an arbitrary tangent rate.
            let r = Vector4::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let tangent = Quaternion::from(r - q.coords * r.dot(&q.coords));
            let back = quat_rate(&q, &omega_from_quat_rate(&q, &tangent));
            assert!((back.coords - tangent.coords).amax() <= 1e-15);
        }
        println!("ω → Q̇ → ω: worst error {worst:e}");
    }

    #[test]
    fn quat_rate_is_the_spatial_derivative() {
        // Q(t) = exp(t·ω) ⊗ Q rotates with the fixed-frame angular velocity ω.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let h = 1e-6;
        for _ in 0..1_000 {
            let q = random_quat(&mut rng);
            let omega = random_vec(&mut rng, 2.0);
            let fd = ((exp(&(omega * h)) * q).into_inner() - (exp(&(-omega * h)) * q).into_inner())
                / (2.0 * h);
            let err = (quat_rate(&q, &omega).coords - fd.coords).norm();
            assert!(
                err <= 1e-8 * (1.0 + omega.norm()),
                "Q̇ ≠ finite difference: {err:e}"
            );
        }
    }

    #[test]
    fn skew_is_the_cross_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for _ in 0..100 {
            let v = random_vec(&mut rng, 3.0);
            let u = random_vec(&mut rng, 3.0);
            assert!((skew(&v) * u - v.cross(&u)).amax() <= 1e-14);
            assert_eq!(skew(&v).transpose(), -skew(&v));
        }
    }
}
