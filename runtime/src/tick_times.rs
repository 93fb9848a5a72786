//! Tick-time quantiles in memory that does not grow with the run: a fixed log-scale histogram.
//!
//! Bucket `i` holds the times in (γ^(i−1), γ^i] µs with γ = 1.01 (DDSketch's mapping), from
//! [`LOW_US`] to [`HIGH_US`]; one more bucket holds everything at or below `LOW_US`. A
//! quantile is the nearest-rank one of [`quantile`](crate::runner::quantile): the bucket holding the value of rank
//! `round((n − 1)·p)` gives 2γ^i/(γ + 1), clamped to the exact minimum and maximum seen.
//! **Error bound**: for a value in (`LOW_US`, `HIGH_US`] the result is within
//! (γ − 1)/(γ + 1) < 0.5 % of the exact nearest-rank quantile (relative); at or below `LOW_US`
//! (1 ns) within `LOW_US` (absolute); p = 0 and p = 1 are exact (the minimum and the maximum).
//! Values over `HIGH_US` (1000 s) fall into the last bucket and read as its value or the maximum.
//!
//! Why a histogram and not a reservoir sample: its answer is deterministic, its error is a
//! bound on the value (a reservoir's is a probable bound on the rank, and p99 of 10⁶ ticks from
//! a few thousand samples is noisy), adding a tick is O(1) with no allocation, and its size is
//! fixed (2,779 counters, 22 KB) whatever the run's length.

/// Times at or below this, µs, share one bucket.
pub const LOW_US: f64 = 1e-3;
/// Times over this, µs, share the last bucket.
pub const HIGH_US: f64 = 1e9;
/// The ratio of a bucket's upper to its lower edge.
pub const GAMMA: f64 = 1.01;

fn buckets() -> usize {
    // Bucket 0: ≤ LOW_US; then ⌈log_γ(HIGH/LOW)⌉ buckets.
    ((HIGH_US / LOW_US).ln() / GAMMA.ln()).ceil() as usize + 1
}

/// A histogram of tick times, µs.
#[derive(Debug, Clone, PartialEq)]
pub struct TickTimes {
    counts: Vec<u64>,
    n: u64,
    min: f64,
    max: f64,
}

impl Default for TickTimes {
    fn default() -> Self {
        TickTimes {
            counts: vec![0; buckets()],
            n: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl TickTimes {
    /// An empty histogram.
    pub fn new() -> Self {
        Self::default()
    }

    fn bucket(us: f64) -> usize {
        if us.is_nan() || us <= LOW_US {
            return 0;
        }
        let i = ((us / LOW_US).ln() / GAMMA.ln()).ceil();
        (i.max(1.0) as usize).min(buckets() - 1)
    }

    /// Adds one tick's time, µs.
    pub fn add(&mut self, us: f64) {
        let i = Self::bucket(us);
        if let Some(c) = self.counts.get_mut(i) {
            *c += 1;
        }
        self.n += 1;
        if !us.is_nan() {
            self.min = self.min.min(us);
            self.max = self.max.max(us);
        }
    }

    /// Ticks added.
    pub fn len(&self) -> u64 {
        self.n
    }

    /// Whether no tick was added.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The p-quantile (0..=1, clamped), µs, within the bound of the module doc of the
    /// nearest-rank [`quantile`](crate::runner::quantile) of the times added; 0 when there is none.
    pub fn quantile(&self, p: f64) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let rank = ((self.n - 1) as f64 * p.clamp(0.0, 1.0)).round() as u64;
        if rank == 0 {
            return self.min;
        }
        if rank == self.n - 1 {
            return self.max;
        }
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen > rank {
                let value = if i == 0 {
                    LOW_US
                } else {
                    LOW_US * 2.0 * GAMMA.powi(i as i32) / (GAMMA + 1.0)
                };
                return value.clamp(self.min, self.max);
            }
        }
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::quantile;
    use rand::{Rng, SeedableRng};

    #[test]
    fn quantiles_are_within_half_a_percent_of_the_exact_ones() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
        let mut h = TickTimes::new();
        let mut all = Vec::new();
        for _ in 0..20_000 {
            // Log-uniform from 0.01 µs to 10 s, with a few spikes.
            let v = 10f64.powf(rng.random_range(-2.0..7.0));
            h.add(v);
            all.push(v);
        }
        for p in [0.0, 0.01, 0.25, 0.5, 0.9, 0.99, 0.999, 1.0] {
            let exact = quantile(&all, p);
            let got = h.quantile(p);
            assert!(
                (got - exact).abs() <= 0.005 * exact,
                "p {p}: {got} vs {exact}"
            );
        }
        assert_eq!(h.quantile(0.0), quantile(&all, 0.0), "the minimum is exact");
        assert_eq!(h.quantile(1.0), quantile(&all, 1.0), "the maximum is exact");
        assert_eq!(h.len(), 20_000);
    }

    #[test]
    fn odd_values_do_not_panic_and_an_empty_histogram_reads_zero() {
        let mut h = TickTimes::new();
        assert_eq!(h.quantile(0.5), 0.0);
        for v in [0.0, -1.0, f64::NAN, 1e300, f64::INFINITY, 5.0] {
            h.add(v);
        }
        assert_eq!(h.len(), 6);
        assert!(!h.quantile(0.5).is_nan());
        assert_eq!(h.quantile(0.0), -1.0);
    }
}
