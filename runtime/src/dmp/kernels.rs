//! Normalized Gaussian kernels of the phase (thesis Eq. 2.13–2.21).
//!
//! The phase runs over x ∈ [0, 1] (see [`crate::phase`]). Centres are equally spaced,
//! cᵢ = (i − 1)/(N − 1), which for the linear canonical system is equal spacing in time — the
//! purpose of Eq. 2.15's exponential spacing for the exponential canonical system. Widths follow
//! Eq. 2.16 with a width scale s: σᵢ = 1/(s·Δc)². s = 1 is Eq. 2.16; 1.5–2 overlaps neighbours
//! more and fits smoother (thesis 2.2.1).
//!
//! φ(x) = ψ(x)/Σψ(x) and its first two derivatives in x are analytic, so a DMP's position,
//! velocity and acceleration are linear in its weights (Eq. 2.19–2.21).

/// Kernels whose value is below this fraction of their peak are truncated (≈ 3.7 σ in
/// standard deviations): [`Kernels::support`] gives the ones that matter at a phase.
pub const TRUNCATION: f64 = 1e-6;

/// The most kernels a primitive may have. A DMP-MPC's window may span every kernel of a DoF,
/// and its QP is dense in the window: a Gram matrix and an active-set factor of W² doubles each,
/// plus basis rows of points × 3·W (`runtime/src/dmp/mpc/rows.rs`). At 1000 kernels and the
/// language's 2000 plan points that is about 64 MB; at 200 000 kernels a run asked for 5.4 GB.
/// Fits of a demonstration use tens (the examples: 30).
pub const MAX_KERNELS: usize = 1000;

/// The allowed width scales s, [`MIN_WIDTH_SCALE`, `MAX_WIDTH_SCALE`]. Below 0.1 neighbours
/// barely overlap: between two centres every ψ is below e⁻²⁵ of its peak, and at 0.01 their sum
/// underflows to 0 (φ is then undefined). Above 10 every kernel covers the whole phase (σ·Δc² =
/// 1/s² = 0.01) and the fit is ill-conditioned; at 1e300 the widths σ underflow to 0 and the
/// support becomes infinite.
pub const MIN_WIDTH_SCALE: f64 = 0.1;
/// See [`MIN_WIDTH_SCALE`].
pub const MAX_WIDTH_SCALE: f64 = 10.0;

/// N Gaussian kernels on [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct Kernels {
    centers: Vec<f64>,
    widths: Vec<f64>,
    width_scale: f64,
    /// Half-width of the support in x: ψ < TRUNCATION·peak beyond it.
    reach: f64,
}

impl Kernels {
    /// `n` kernels, 2 ≤ n ≤ [`MAX_KERNELS`], with a width scale in [`MIN_WIDTH_SCALE`,
    /// `MAX_WIDTH_SCALE`]: their widths σ = 1/(s·Δc)² are then finite and positive.
    pub fn new(n: usize, width_scale: f64) -> Option<Self> {
        if !(2..=MAX_KERNELS).contains(&n)
            || !(MIN_WIDTH_SCALE..=MAX_WIDTH_SCALE).contains(&width_scale)
        {
            return None;
        }
        let dc = 1.0 / (n - 1) as f64;
        let centers: Vec<f64> = (0..n).map(|i| i as f64 * dc).collect();
        let sigma = 1.0 / (width_scale * dc).powi(2);
        Some(Kernels {
            centers,
            widths: vec![sigma; n],
            width_scale,
            reach: (-TRUNCATION.ln() / sigma).sqrt(),
        })
    }

    /// Number of kernels N.
    pub fn len(&self) -> usize {
        self.centers.len()
    }

    /// Never true (N ≥ 2).
    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Width scale s.
    pub fn width_scale(&self) -> f64 {
        self.width_scale
    }

    /// Kernel centres cᵢ.
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// The index range of kernels that are not truncated at phase `x`.
    pub fn support(&self, x: f64) -> std::ops::Range<usize> {
        let n = self.len();
        let dc = 1.0 / (n - 1) as f64;
        let lo = ((x - self.reach) / dc).floor().max(0.0) as usize;
        let hi = (((x + self.reach) / dc).ceil() as usize + 1).min(n);
        lo.min(n)..hi.max(lo.min(n))
    }

    /// φ(x), dφ/dx and d²φ/dx² into the three slices (length N). Kernels outside the support are
    /// written as zero. Allocates nothing.
    pub fn eval(&self, x: f64, phi: &mut [f64], dphi: &mut [f64], ddphi: &mut [f64]) {
        phi.fill(0.0);
        dphi.fill(0.0);
        ddphi.fill(0.0);
        let range = self.support(x);
        // ψ, ψ', ψ'' and their sums; φ = ψ/S, φ' = (ψ'S − ψS')/S², φ'' by the quotient rule.
        let (mut s, mut s1, mut s2) = (0.0, 0.0, 0.0);
        for i in range.clone() {
            let d = x - self.centers[i];
            let sig = self.widths[i];
            let psi = (-sig * d * d).exp();
            let d1 = -2.0 * sig * d * psi;
            let d2 = (4.0 * sig * sig * d * d - 2.0 * sig) * psi;
            phi[i] = psi;
            dphi[i] = d1;
            ddphi[i] = d2;
            s += psi;
            s1 += d1;
            s2 += d2;
        }
        if s <= 0.0 {
            return;
        }
        for i in range {
            let (p, p1, p2) = (phi[i], dphi[i], ddphi[i]);
            let f = p / s;
            let f1 = (p1 - f * s1) / s;
            let f2 = (p2 - 2.0 * f1 * s1 - f * s2) / s;
            phi[i] = f;
            dphi[i] = f1;
            ddphi[i] = f2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalized_kernels_sum_to_one_and_derivatives_to_zero() {
        let k = Kernels::new(30, 1.5).unwrap();
        let (mut p, mut d, mut dd) = (vec![0.0; 30], vec![0.0; 30], vec![0.0; 30]);
        for i in 0..=200 {
            let x = i as f64 / 200.0;
            k.eval(x, &mut p, &mut d, &mut dd);
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(d.iter().sum::<f64>().abs() < 1e-8);
            assert!(dd.iter().sum::<f64>().abs() < 1e-5);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let k = Kernels::new(12, 2.0).unwrap();
        let n = 12;
        let (mut p0, mut d0, mut dd0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut pp, mut dp, mut ddp) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut pm, mut dm, mut ddm) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let h = 1e-5;
        for i in 1..100 {
            let x = i as f64 / 100.0;
            k.eval(x, &mut p0, &mut d0, &mut dd0);
            k.eval(x + h, &mut pp, &mut dp, &mut ddp);
            k.eval(x - h, &mut pm, &mut dm, &mut ddm);
            for j in 0..n {
                assert!(
                    ((pp[j] - pm[j]) / (2.0 * h) - d0[j]).abs() < 1e-4 * (1.0 + d0[j].abs()),
                    "φ' at {x}"
                );
                assert!(
                    ((dp[j] - dm[j]) / (2.0 * h) - dd0[j]).abs() < 1e-3 * (1.0 + dd0[j].abs()),
                    "φ'' at {x}"
                );
            }
        }
    }

    #[test]
    fn truncation_drops_only_negligible_kernels() {
        let k = Kernels::new(30, 1.5).unwrap();
        let r = k.support(0.5);
        assert!(r.len() < 30 && r.contains(&15), "{r:?}");
        assert!(Kernels::new(1, 1.0).is_none());
        assert!(Kernels::new(10, 0.0).is_none());
        assert!(Kernels::new(10, 1e300).is_none());
        assert!(Kernels::new(10, 0.01).is_none());
        assert!(Kernels::new(MAX_KERNELS + 1, 1.5).is_none());
        let k = Kernels::new(MAX_KERNELS, MAX_WIDTH_SCALE).unwrap();
        assert!(k.widths.iter().all(|w| w.is_finite() && *w > 0.0));
        let k = Kernels::new(MAX_KERNELS, MIN_WIDTH_SCALE).unwrap();
        assert!(k.widths.iter().all(|w| w.is_finite() && *w > 0.0));
    }
}
