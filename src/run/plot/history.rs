//! What the figures draw, kept as the run goes in memory that does not grow with it: every
//! curve decimated to at most [`MAX_BUCKETS`] buckets of consecutive ticks, each holding the
//! smallest and the largest value of the bucket in the order they came (min/max decimation: a
//! spike or a chatter of one tick stays visible however long the run). A bucket starts as one
//! tick; when there would be more than [`MAX_BUCKETS`], neighbours merge and buckets double in
//! length. A run of up to 2·[`MAX_BUCKETS`] ticks is drawn exactly (buckets of one or two ticks
//! hold every value); a longer one with 1,024 to 2,048 buckets, 2,048 to 4,096 points per curve,
//! over two buckets per pixel of a panel. Its size is then at most 24 bytes per curve and bucket
//! (2.4 MB for a pose task, a joint task and 8 joints), whatever the run's length. Per bucket also: the tick times' largest value, and whether a task's bound or a
//! joint's limit row was active at one of its ticks (the shading).

use super::super::record::{RunMeta, TickRow};

/// At most this many buckets per curve.
pub const MAX_BUCKETS: usize = 1024;

/// Values per task axis: reference, virtual, physical, and their rates.
pub const TASK_SERIES: usize = 6;
/// Values per joint: q physical, q virtual, q̇ physical, q̇ virtual.
pub const JOINT_SERIES: usize = 4;

/// One bucket of consecutive ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bucket {
    /// Time of its first tick, s.
    pub first: f64,
    /// Time of its last tick, s.
    pub last: f64,
    /// Ticks in it.
    pub ticks: u64,
    /// Largest tick time, µs.
    pub tick_us: f64,
}

/// One curve's extremes in one bucket: NaN when no value of the bucket was finite.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Extremes {
    min: f64,
    max: f64,
    /// Whether the smallest value came first.
    min_first: bool,
}

impl Extremes {
    const NONE: Extremes = Extremes {
        min: f64::NAN,
        max: f64::NAN,
        min_first: true,
    };

    fn offer(&mut self, v: f64) {
        if !v.is_finite() {
            return;
        }
        if self.min.is_nan() {
            *self = Extremes {
                min: v,
                max: v,
                min_first: true,
            };
        } else if v < self.min {
            self.min = v;
            self.min_first = false;
        } else if v > self.max {
            self.max = v;
            self.min_first = true;
        }
    }

    /// `self` followed by `later`.
    fn then(self, later: Extremes) -> Extremes {
        if later.min.is_nan() {
            return self;
        }
        if self.min.is_nan() {
            return later;
        }
        let (min, min_late) = if later.min < self.min {
            (later.min, true)
        } else {
            (self.min, false)
        };
        let (max, max_late) = if later.max > self.max {
            (later.max, true)
        } else {
            (self.max, false)
        };
        let min_first = match (min_late, max_late) {
            (false, true) => true,
            (true, false) => false,
            (false, false) => self.min_first,
            (true, true) => later.min_first,
        };
        Extremes {
            min,
            max,
            min_first,
        }
    }

    /// The one or two values to draw, in time order.
    fn points(self) -> [f64; 2] {
        if self.min_first {
            [self.min, self.max]
        } else {
            [self.max, self.min]
        }
    }
}

/// The decimated history of a run.
#[derive(Debug, Clone)]
pub struct History {
    /// Where each task's series start: task `k`'s axis `a`, value `v` is series
    /// `task_base[k] + a·TASK_SERIES + v`.
    task_base: Vec<usize>,
    joint_base: usize,
    series: usize,
    flags: usize,
    /// Closed buckets, and the open one last.
    buckets: Vec<Bucket>,
    /// Per bucket, `series` extremes.
    values: Vec<Extremes>,
    /// Per bucket, per task (its bound active) then per joint (its limit row active).
    active: Vec<bool>,
    /// Ticks per closed bucket.
    per_bucket: u64,
    /// The earliest and the latest finite time.
    span: (f64, f64),
}

impl History {
    /// An empty history of the curves of `meta`.
    pub fn new(meta: &RunMeta) -> Self {
        let mut task_base = Vec::new();
        let mut next = 0;
        for t in &meta.tasks {
            task_base.push(next);
            next += t.axes.len() * TASK_SERIES;
        }
        History {
            task_base,
            joint_base: next,
            series: next + meta.joints.len() * JOINT_SERIES,
            flags: meta.tasks.len() + meta.joints.len(),
            buckets: Vec::new(),
            values: Vec::new(),
            active: Vec::new(),
            per_bucket: 1,
            span: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    /// A history of `rows`.
    #[cfg(test)]
    pub fn of_rows(meta: &RunMeta, rows: &[TickRow]) -> Self {
        let mut h = History::new(meta);
        for r in rows {
            h.add(meta, r);
        }
        h
    }

    /// Whether no tick was added.
    pub fn is_empty(&self) -> bool {
        self.buckets.is_empty()
    }

    /// The buckets, in time order.
    pub fn buckets(&self) -> &[Bucket] {
        &self.buckets
    }

    /// The earliest and the latest finite tick time (infinite when there is none).
    pub fn span(&self) -> (f64, f64) {
        self.span
    }

    /// Adds the next tick.
    pub fn add(&mut self, meta: &RunMeta, r: &TickRow) {
        let open = self
            .buckets
            .last()
            .is_some_and(|b| b.ticks < self.per_bucket);
        if !open {
            if self.buckets.len() == MAX_BUCKETS {
                self.merge_pairs();
            }
            self.buckets.push(Bucket {
                first: r.time,
                last: r.time,
                ticks: 0,
                tick_us: f64::NAN,
            });
            self.values
                .extend(std::iter::repeat_n(Extremes::NONE, self.series));
            self.active.extend(std::iter::repeat_n(false, self.flags));
        }
        let b = self.buckets.len() - 1;
        if let Some(bucket) = self.buckets.last_mut() {
            bucket.last = r.time;
            bucket.ticks += 1;
            bucket.tick_us = bucket.tick_us.max(r.tick_us);
        }
        if r.time.is_finite() {
            self.span = (self.span.0.min(r.time), self.span.1.max(r.time));
        }
        let values = &mut self.values[b * self.series..(b + 1) * self.series];
        for (k, t) in meta.tasks.iter().enumerate() {
            let rec = r.tasks.get(k);
            for a in 0..t.axes.len() {
                let base = self.task_base[k] + a * TASK_SERIES;
                let get = |f: fn(&super::super::record::TaskRow) -> &Vec<f64>| {
                    rec.and_then(|x| f(x).get(a).copied()).unwrap_or(f64::NAN)
                };
                for (v, value) in [
                    get(|x| &x.reference),
                    get(|x| &x.virtual_state),
                    get(|x| &x.physical_state),
                    get(|x| &x.reference_rate),
                    get(|x| &x.virtual_rate),
                    get(|x| &x.physical_rate),
                ]
                .into_iter()
                .enumerate()
                {
                    values[base + v].offer(value);
                }
            }
        }
        for j in 0..meta.joints.len() {
            let base = self.joint_base + j * JOINT_SERIES;
            let at = |v: &[f64]| v.get(j).copied().unwrap_or(f64::NAN);
            values[base].offer(at(&r.q_physical));
            values[base + 1].offer(at(&r.q_virtual));
            values[base + 2].offer(at(&r.qd_physical));
            values[base + 3].offer(at(&r.qd_virtual));
        }
        let active = &mut self.active[b * self.flags..(b + 1) * self.flags];
        let nt = meta.tasks.len();
        let (tasks, joints) = active.split_at_mut(nt);
        for (k, a) in tasks.iter_mut().enumerate() {
            *a |= r.tasks.get(k).is_some_and(|t| t.bound_active);
        }
        for (j, a) in joints.iter_mut().enumerate() {
            *a |= r.limit_active.get(j).copied().unwrap_or(false);
        }
    }

    /// Merges neighbouring buckets (all closed): half as many, twice as long.
    fn merge_pairs(&mut self) {
        let (s, f) = (self.series, self.flags);
        let n = self.buckets.len();
        for i in 0..n.div_ceil(2) {
            let (a, b) = (2 * i, 2 * i + 1);
            let mut bucket = self.buckets[a];
            if let Some(later) = self.buckets.get(b).copied() {
                bucket.last = later.last;
                bucket.ticks += later.ticks;
                bucket.tick_us = bucket.tick_us.max(later.tick_us);
            }
            self.buckets[i] = bucket;
            for k in 0..s {
                let first = self.values[a * s + k];
                let merged = match self.values.get(b * s + k) {
                    Some(later) if b < n => first.then(*later),
                    _ => first,
                };
                self.values[i * s + k] = merged;
            }
            for k in 0..f {
                let later = b < n && self.active[b * f + k];
                self.active[i * f + k] = self.active[a * f + k] || later;
            }
        }
        let m = n.div_ceil(2);
        self.buckets.truncate(m);
        self.values.truncate(m * s);
        self.active.truncate(m * f);
        self.per_bucket *= 2;
    }

    /// The times of the points of every curve: one per bucket of one tick, two (its first and
    /// its last tick) per longer bucket.
    pub fn times(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(2 * self.buckets.len());
        for b in &self.buckets {
            out.push(b.first);
            if b.ticks > 1 {
                out.push(b.last);
            }
        }
        out
    }

    fn curve(&self, series: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(2 * self.buckets.len());
        for (i, b) in self.buckets.iter().enumerate() {
            let e = self.values[i * self.series + series];
            let [first, second] = e.points();
            out.push(first);
            if b.ticks > 1 {
                out.push(second);
            }
        }
        out
    }

    /// Task `k`'s axis `a`, value `v` (0 reference, 1 virtual, 2 physical, 3–5 their rates).
    pub fn task_curve(&self, k: usize, a: usize, v: usize) -> Vec<f64> {
        self.curve(self.task_base[k] + a * TASK_SERIES + v)
    }

    /// Joint `j`'s value `v` (0 q physical, 1 q virtual, 2 q̇ physical, 3 q̇ virtual).
    pub fn joint_curve(&self, j: usize, v: usize) -> Vec<f64> {
        self.curve(self.joint_base + j * JOINT_SERIES + v)
    }

    /// Per bucket: whether task `k`'s bound was active at one of its ticks.
    pub fn bound_active(&self, k: usize) -> Vec<bool> {
        self.flag(k)
    }

    /// Per bucket: whether joint `j`'s limit row was active at one of its ticks.
    pub fn limit_active(&self, j: usize, tasks: usize) -> Vec<bool> {
        self.flag(tasks + j)
    }

    fn flag(&self, k: usize) -> Vec<bool> {
        (0..self.buckets.len())
            .map(|i| self.active[i * self.flags + k])
            .collect()
    }
}
