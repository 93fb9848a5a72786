//! The late ticks of a run (the last [`LATE_SHARE`] of it, at least one), summed as the run goes
//! in memory that does not grow with it: what `late_virtual` and the causes
//! ([`super::causes`]) are judged on.
//!
//! The run's planned length N is known at its start, so the window of a run that reaches it,
//! ticks N − ⌈0.1·N⌉ … N − 1, is summed exactly, tick by tick in order (the same sums as over a
//! slice of all rows). A run that ends before N (an error, a signal, a log that cannot be
//! written) needs the last ⌈0.1·n⌉ of its n ticks, unknown until it ends: for it the ticks are
//! also summed in blocks of equal length, at most [`MAX_BLOCKS`] of them (two neighbours merge and
//! the length doubles when there would be more), and its window starts at the block boundary at
//! or before n − ⌈0.1·n⌉. That window is exact while blocks are one tick (n ≤ 1024), and
//! otherwise longer by fewer than n/512 ticks (under 0.2 % of the run).

use super::super::record::{RunMeta, TickRow};

/// The late ticks: this share of the run, at its end.
pub const LATE_SHARE: f64 = 0.1;
/// At most this many blocks.
pub const MAX_BLOCKS: usize = 1024;

/// How many of `n` ticks are late: ⌈0.1·n⌉, at least one if there is one.
pub fn late_ticks(n: u64) -> u64 {
    ((n as f64 * LATE_SHARE).ceil() as u64).clamp(n.min(1), n)
}

/// Sums over a run of consecutive ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct LateStats {
    /// Ticks summed.
    pub ticks: u64,
    /// The time of the first, s (0 when none).
    pub first_time: f64,
    /// Per task, per tracking group: the sum of ‖reference − virtual‖.
    pub error_sums: Vec<Vec<f64>>,
    /// Per task: ticks with one of its bounds active.
    pub bound_active: Vec<u64>,
    /// Per task: ticks at which the projector kept fewer directions than its dimension.
    pub lost: Vec<u64>,
    /// Per task: the fewest directions kept (`usize::MAX` when no tick).
    pub kept_min: Vec<usize>,
    /// Per joint: ticks with its limit row active.
    pub limit_active: Vec<u64>,
    /// Per joint: its virtual q and q̇ at the last tick its limit row was active.
    pub last_active: Vec<Option<(f64, f64)>>,
}

impl LateStats {
    /// Nothing summed, for `groups[i]` tracking groups of task `i`.
    pub fn empty(meta: &RunMeta, groups: &[usize]) -> Self {
        let nt = meta.tasks.len();
        let nj = meta.joints.len();
        LateStats {
            ticks: 0,
            first_time: 0.0,
            error_sums: groups.iter().map(|g| vec![0.0; *g]).collect(),
            bound_active: vec![0; nt],
            lost: vec![0; nt],
            kept_min: vec![usize::MAX; nt],
            limit_active: vec![0; nj],
            last_active: vec![None; nj],
        }
    }

    /// Adds one tick, with its tracking errors per task and group.
    pub fn add(&mut self, meta: &RunMeta, row: &TickRow, errors: &[Vec<f64>]) {
        if self.ticks == 0 {
            self.first_time = row.time;
        }
        self.ticks += 1;
        for (sums, e) in self.error_sums.iter_mut().zip(errors) {
            for (s, v) in sums.iter_mut().zip(e) {
                *s += v;
            }
        }
        for (i, t) in meta.tasks.iter().enumerate() {
            let rec = row.tasks.get(i);
            self.bound_active[i] += u64::from(rec.is_some_and(|x| x.bound_active));
            let dimension = t.axes.len();
            let kept = rec.map_or(dimension, |x| x.rank);
            self.lost[i] += u64::from(kept < dimension);
            self.kept_min[i] = self.kept_min[i].min(kept);
        }
        for j in 0..meta.joints.len() {
            if row.limit_active.get(j).copied().unwrap_or(false) {
                self.limit_active[j] += 1;
                self.last_active[j] = Some((
                    row.q_virtual.get(j).copied().unwrap_or(f64::NAN),
                    row.qd_virtual.get(j).copied().unwrap_or(0.0),
                ));
            }
        }
    }

    /// Appends `later`, the ticks right after these.
    pub fn merge(&mut self, later: &LateStats) {
        if later.ticks == 0 {
            return;
        }
        if self.ticks == 0 {
            self.first_time = later.first_time;
        }
        self.ticks += later.ticks;
        for (a, b) in self.error_sums.iter_mut().zip(&later.error_sums) {
            for (s, v) in a.iter_mut().zip(b) {
                *s += v;
            }
        }
        let add = |a: &mut [u64], b: &[u64]| a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        add(&mut self.bound_active, &later.bound_active);
        add(&mut self.lost, &later.lost);
        add(&mut self.limit_active, &later.limit_active);
        for (a, b) in self.kept_min.iter_mut().zip(&later.kept_min) {
            *a = (*a).min(*b);
        }
        for (a, b) in self.last_active.iter_mut().zip(&later.last_active) {
            if b.is_some() {
                *a = *b;
            }
        }
    }

    /// The share of these ticks that `count` is.
    pub fn share(&self, count: u64) -> f64 {
        count as f64 / self.ticks.max(1) as f64
    }
}

/// The late window of a run in progress.
#[derive(Debug, Clone)]
pub struct Late {
    /// The planned ticks and the exact window of a run that reaches them.
    planned: Option<(u64, LateStats)>,
    /// Closed blocks of `block` ticks each, in order.
    blocks: Vec<LateStats>,
    /// The block being filled.
    open: LateStats,
    block: u64,
    ticks: u64,
}

impl Late {
    /// The window of a run of `planned` ticks (if known).
    pub fn new(meta: &RunMeta, groups: &[usize], planned: Option<u64>) -> Self {
        let empty = LateStats::empty(meta, groups);
        Late {
            planned: planned.map(|n| (n, empty.clone())),
            blocks: Vec::new(),
            open: empty,
            block: 1,
            ticks: 0,
        }
    }

    /// Adds the next tick.
    pub fn add(&mut self, meta: &RunMeta, row: &TickRow, errors: &[Vec<f64>]) {
        if let Some((n, stats)) = &mut self.planned
            && self.ticks >= *n - late_ticks(*n)
            && self.ticks < *n
        {
            stats.add(meta, row, errors);
        }
        self.ticks += 1;
        self.open.add(meta, row, errors);
        if self.open.ticks == self.block {
            if self.blocks.len() < MAX_BLOCKS {
                let empty = LateStats::empty_like(&self.open);
                self.blocks.push(std::mem::replace(&mut self.open, empty));
            } else {
                // Half as many blocks, twice as long; the open one has half a block now.
                // In place: pair k merges into block 2k, which moves to k (the block left
                // at 2k is spent and ends past the truncation). A copy of the blocks cost one
                // tick in 1024 over 0.5 ms.
                let half = self.blocks.len().div_ceil(2);
                for k in 0..half {
                    let (left, right) = self.blocks.split_at_mut(2 * k + 1);
                    if let (Some(a), Some(b)) = (left.last_mut(), right.first()) {
                        a.merge(b);
                    }
                    self.blocks.swap(k, 2 * k);
                }
                self.blocks.truncate(half);
                self.block *= 2;
            }
        }
    }

    /// The late window of the ticks added so far.
    pub fn window(&self) -> LateStats {
        let n = self.ticks;
        if let Some((planned, stats)) = &self.planned
            && *planned == n
        {
            return stats.clone();
        }
        let start = n - late_ticks(n);
        let first = ((start / self.block) as usize).min(self.blocks.len());
        let mut out = LateStats::empty_like(&self.open);
        for b in &self.blocks[first..] {
            out.merge(b);
        }
        out.merge(&self.open);
        out
    }
}

impl LateStats {
    fn empty_like(other: &LateStats) -> Self {
        LateStats {
            ticks: 0,
            first_time: 0.0,
            error_sums: other
                .error_sums
                .iter()
                .map(|g| vec![0.0; g.len()])
                .collect(),
            bound_active: vec![0; other.bound_active.len()],
            lost: vec![0; other.lost.len()],
            kept_min: vec![usize::MAX; other.kept_min.len()],
            limit_active: vec![0; other.limit_active.len()],
            last_active: vec![None; other.last_active.len()],
        }
    }
}
