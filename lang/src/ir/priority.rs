//! The priority matrix A, stored sparsely: per row, the runs of consecutive columns that hold
//! the same non-zero value.
//!
//! A program of n_t tasks has an n_t × n_t matrix, but what the statements set is far smaller:
//! a chain `t0 > t1 > … > tk` in declaration order gives row `ti` one run (columns `t0 … ti−1`
//! at 1), a soft statement one entry, a matrix row the entries it writes. Storing runs keeps the
//! checker, the IR printer and `--emit json` linear in the number of tasks for those shapes (a
//! chain whose tasks are shuffled against the declaration order still costs one run per
//! out-of-order pair: that is what it sets). [`Priority::to_dense`] builds the full matrix the
//! runtime's projector takes.
//!
//! Ranks ([`Priority::ranks`]) are longest paths over the "above" relation: a depth-first
//! post-order puts every task after the tasks above it (a union-find skips the visited columns
//! of a run), then one pass in that order with a segment tree for the range maxima of a run
//! gives the lengths, O((n_t + runs) · log n_t) whatever the declaration order. Only a matrix
//! with a cycle (which the checker rejects for strict entries) needs further passes, at most
//! n_t + 1 in all.

use std::ops::Range;

/// A run of one row: columns `start..end` (declaration indices) all hold `value` (never 0).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PriorityRun {
    /// The first column.
    pub start: usize,
    /// One past the last column.
    pub end: usize,
    /// The entry, in (0, 1].
    pub value: f64,
}

/// The n_t × n_t priority matrix A: row i is task i's A_i, entry (i, j) how strictly task i is
/// projected into the null space of task j; the diagonal holds each task's `level`. Entries not
/// stored are 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Priority {
    rows: Vec<Vec<PriorityRun>>,
}

impl Priority {
    /// The zero matrix of `n` tasks.
    pub fn zeros(n: usize) -> Self {
        Priority {
            rows: vec![Vec::new(); n],
        }
    }

    /// The strict chain `0 > 1 > … > n−1` (declaration order): row i holds 1 in columns `0..i`.
    pub fn strict_chain(n: usize) -> Self {
        let mut p = Self::zeros(n);
        for (i, row) in p.rows.iter_mut().enumerate().skip(1) {
            row.push(PriorityRun {
                start: 0,
                end: i,
                value: 1.0,
            });
        }
        p
    }

    /// The matrix of dense rows (missing entries are 0; the size is the number of rows).
    pub fn from_dense(rows: &[Vec<f64>]) -> Self {
        let n = rows.len();
        let mut p = Self::zeros(n);
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate().take(n) {
                p.set(i, j, *v);
            }
        }
        p
    }

    /// The number of tasks n_t.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no tasks.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The runs of row `i`, by column (empty for a row out of range).
    pub fn row(&self, i: usize) -> &[PriorityRun] {
        self.rows.get(i).map_or(&[][..], Vec::as_slice)
    }

    /// The number of stored runs (the storage is linear in it).
    pub fn run_count(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }

    /// Entry (i, j); 0 when not stored or out of range.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let row = self.row(i);
        let k = row.partition_point(|r| r.end <= j);
        row.get(k).filter(|r| r.start <= j).map_or(0.0, |r| r.value)
    }

    /// Sets entry (i, j) to `value` (ignored out of range).
    pub fn set(&mut self, i: usize, j: usize, value: f64) {
        self.assign(i, j..j + 1, value);
    }

    /// Sets the entries (i, j) for every j in `cols` to `value`, overwriting what was there
    /// (ignored out of range; columns past n_t are cut).
    pub fn assign(&mut self, i: usize, cols: Range<usize>, value: f64) {
        let n = self.rows.len();
        let Some(row) = self.rows.get_mut(i) else {
            return;
        };
        let (s, e) = (cols.start, cols.end.min(n));
        if s >= e {
            return;
        }
        let lo = row.partition_point(|r| r.end <= s);
        let hi = row.partition_point(|r| r.start < e);
        let mut new = Vec::with_capacity(3);
        if let Some(first) = row.get(lo).filter(|r| lo < hi && r.start < s) {
            new.push(PriorityRun { end: s, ..*first });
        }
        if value != 0.0 {
            new.push(PriorityRun {
                start: s,
                end: e,
                value,
            });
        }
        if let Some(last) = row.get(hi.wrapping_sub(1)).filter(|r| lo < hi && r.end > e) {
            new.push(PriorityRun { start: e, ..*last });
        }
        row.splice(lo..hi, new);
        // Merge equal neighbours around the change, so a row set column by column stays short.
        let mut k = lo.saturating_sub(1);
        while k + 1 < row.len() && k <= lo + 3 {
            if row[k].end == row[k + 1].start && row[k].value == row[k + 1].value {
                row[k].end = row[k + 1].end;
                row.remove(k + 1);
            } else {
                k += 1;
            }
        }
    }

    /// Every stored entry (i, j, A_ij), by row then column. As many items as non-zero entries:
    /// for printing small matrices; large ones are read through [`Priority::row`].
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.rows.iter().enumerate().flat_map(|(i, row)| {
            row.iter()
                .flat_map(move |r| (r.start..r.end).map(move |j| (i, j, r.value)))
        })
    }

    /// The full matrix, row by row (n_t² entries: for the runtime, which needs it per tick).
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        let n = self.len();
        let mut out = vec![vec![0.0; n]; n];
        for (i, j, v) in self.entries() {
            out[i][j] = v;
        }
        out
    }

    /// The rank of each task: 1 + the length of the longest chain of tasks above it, where task
    /// j is above task i when A_ij > A_ji (of a soft pair pointing both ways, the stronger
    /// direction counts; a pair strict both ways, which the checker rejects as a cycle, counts
    /// both ways). Strict top tasks have rank 1. Even a matrix with a cycle gives finite ranks
    /// (the sweeps stop after n_t + 1).
    pub fn ranks(&self) -> Vec<usize> {
        self.longest_paths(false)
            .into_iter()
            .map(|d| d + 1)
            .collect()
    }

    /// The strict levels: 0 for a task with no strict entry (A_ij ≥ 1, j ≠ i) in its row, else
    /// 1 + the largest level among the tasks its strict entries name.
    pub fn strict_levels(&self) -> Vec<usize> {
        self.longest_paths(true)
    }

    /// Longest path lengths over "j above i": strict entries (value ≥ 1) as whole runs, soft
    /// entries (only unless `strict_only`) one by one with the reverse entry compared. Relaxed
    /// in a topological order, so an acyclic relation takes one pass (and one to confirm).
    fn longest_paths(&self, strict_only: bool) -> Vec<usize> {
        let n = self.len();
        let order = self.above_first(strict_only);
        let mut depth = MaxTree::new(n);
        for _ in 0..=n {
            let mut changed = false;
            for &i in &order {
                let mut d = depth.get(i);
                for r in self.row(i) {
                    if r.value >= 1.0 {
                        // Column i (the level) is not "above" its own task.
                        for part in [r.start..r.end.min(i), r.start.max(i + 1)..r.end] {
                            if let Some(m) = depth.max(part) {
                                d = d.max(m + 1);
                            }
                        }
                    } else if !strict_only {
                        for j in (r.start..r.end).filter(|&j| j != i) {
                            if r.value > self.get(j, i) {
                                d = d.max(depth.get(j) + 1);
                            }
                        }
                    }
                }
                if d > depth.get(i) {
                    depth.set(i, d);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        (0..n).map(|i| depth.get(i)).collect()
    }

    /// The tasks with every task above one before it (a depth-first post-order; with a cycle,
    /// some order). A strict run's unvisited columns are found through a "next unvisited"
    /// union-find, so each task is entered once: O((n_t + runs + soft entries) · α).
    fn above_first(&self, strict_only: bool) -> Vec<usize> {
        let n = self.len();
        // next[k]: a link towards the smallest unvisited index ≥ k (n is the end).
        let mut next: Vec<usize> = (0..=n).collect();
        let find = |next: &mut [usize], mut k: usize| {
            while next[k] != k {
                let up = next[next[k]];
                next[k] = up;
                k = up;
            }
            k
        };
        let mut visited = vec![false; n];
        let mut order = Vec::with_capacity(n);
        // (task, run index, column cursor)
        let mut stack: Vec<(usize, usize, usize)> = Vec::new();
        for start in 0..n {
            if visited[start] {
                continue;
            }
            visited[start] = true;
            next[start] = start + 1;
            stack.push((start, 0, 0));
            while let Some(top) = stack.last_mut() {
                let u = top.0;
                let row = self.row(u);
                let mut child = None;
                while let Some(r) = row.get(top.1) {
                    top.2 = top.2.max(r.start);
                    if r.value >= 1.0 {
                        let j = find(&mut next, top.2);
                        if j < r.end {
                            top.2 = j + 1;
                            child = Some(j);
                            break;
                        }
                    } else if !strict_only {
                        while top.2 < r.end && child.is_none() {
                            let j = top.2;
                            top.2 += 1;
                            if !visited[j] && j != u && r.value > self.get(j, u) {
                                child = Some(j);
                            }
                        }
                        if child.is_some() {
                            break;
                        }
                    }
                    top.1 += 1;
                    top.2 = 0;
                }
                match child {
                    Some(j) => {
                        visited[j] = true;
                        next[j] = j + 1;
                        stack.push((j, 0, 0));
                    }
                    None => {
                        order.push(u);
                        stack.pop();
                    }
                }
            }
        }
        order
    }
}

/// A segment tree of `usize` with point updates and range maxima.
struct MaxTree {
    n: usize,
    tree: Vec<usize>,
}

impl MaxTree {
    fn new(n: usize) -> Self {
        MaxTree {
            n,
            tree: vec![0; 2 * n],
        }
    }

    fn get(&self, i: usize) -> usize {
        self.tree[self.n + i]
    }

    fn set(&mut self, i: usize, v: usize) {
        let mut k = self.n + i;
        self.tree[k] = v;
        while k > 1 {
            k /= 2;
            self.tree[k] = self.tree[2 * k].max(self.tree[2 * k + 1]);
        }
    }

    /// The maximum over `range`, `None` when it is empty.
    fn max(&self, range: Range<usize>) -> Option<usize> {
        if range.start >= range.end {
            return None;
        }
        let (mut l, mut r) = (range.start + self.n, range.end + self.n);
        let mut m = 0;
        while l < r {
            if l % 2 == 1 {
                m = m.max(self.tree[l]);
                l += 1;
            }
            if r % 2 == 1 {
                r -= 1;
                m = m.max(self.tree[r]);
            }
            l /= 2;
            r /= 2;
        }
        Some(m)
    }
}

impl serde::Serialize for Priority {
    /// `{"size": n_t, "rows": [[{"start", "end", "value"}, …], …]}`: per row its runs, columns
    /// `start..end` (end exclusive, declaration indices) all holding `value`; the rest is 0.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct as _;
        let mut s = serializer.serialize_struct("Priority", 2)?;
        s.serialize_field("size", &self.len())?;
        s.serialize_field("rows", &self.rows)?;
        s.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The old dense algorithm: n rounds of relaxation over every pair.
    fn dense_ranks(a: &[Vec<f64>]) -> Vec<usize> {
        let n = a.len();
        let above = |i: usize, j: usize| i != j && a[i][j] > 0.0 && a[i][j] > a[j][i];
        let mut depth = vec![0usize; n];
        for _ in 0..n {
            for i in 0..n {
                for j in 0..n {
                    if above(i, j) && depth[i] < depth[j] + 1 {
                        depth[i] = depth[j] + 1;
                    }
                }
            }
        }
        depth.into_iter().map(|d| d + 1).collect()
    }

    #[test]
    fn assign_overwrites_and_merges() {
        let mut p = Priority::zeros(6);
        p.assign(0, 1..5, 1.0);
        p.set(0, 2, 0.5);
        assert_eq!(p.row(0).len(), 3);
        assert_eq!(
            (0..6).map(|j| p.get(0, j)).collect::<Vec<_>>(),
            [0.0, 1.0, 0.5, 1.0, 1.0, 0.0]
        );
        p.set(0, 2, 1.0);
        assert_eq!(
            p.row(0),
            [PriorityRun {
                start: 1,
                end: 5,
                value: 1.0
            }]
        );
        p.assign(0, 0..6, 0.0);
        assert!(p.row(0).is_empty());
        for j in 0..6 {
            p.set(1, j, 0.25);
        }
        assert_eq!(p.row(1).len(), 1, "set column by column, one run");
        p.set(9, 0, 1.0);
        p.set(0, 9, 1.0);
        assert_eq!(p.run_count(), 1, "out of range is ignored");
    }

    #[test]
    fn dense_round_trip() {
        let d = vec![
            vec![0.3, 0.0, 0.9],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 0.25, 1.0],
        ];
        assert_eq!(Priority::from_dense(&d).to_dense(), d);
        assert_eq!(
            Priority::strict_chain(3).to_dense(),
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
        );
    }

    #[test]
    fn ranks_agree_with_the_dense_algorithm() {
        // A small seeded generator: every entry 0, 0.5, 0.9 or 1, with cycles allowed.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |k: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % k
        };
        for _ in 0..300 {
            let n = 1 + next(7) as usize;
            let values = [0.0, 0.0, 0.0, 0.5, 0.9, 1.0];
            // A random order: only a later task may see an earlier one as above (acyclic;
            // with a cycle the two algorithms relax a different number of times).
            let mut perm: Vec<usize> = (0..n).collect();
            for k in (1..n).rev() {
                perm.swap(k, next(k as u64 + 1) as usize);
            }
            let mut d = vec![vec![0.0; n]; n];
            for (a, &i) in perm.iter().enumerate() {
                d[i][i] = values[next(6) as usize];
                for &j in &perm[..a] {
                    let v = values[next(6) as usize];
                    d[i][j] = v;
                    // The reverse entry at most as strong, and strict only if this one is not.
                    let w = values[next(6) as usize];
                    d[j][i] = if w <= v && !(w >= 1.0 && v >= 1.0) {
                        w
                    } else {
                        0.0
                    };
                }
            }
            let p = Priority::from_dense(&d);
            assert_eq!(p.ranks(), dense_ranks(&d), "{d:?}");
        }
    }

    #[test]
    fn a_chain_shuffled_against_the_declarations_ranks_in_one_pass() {
        // `priority` lines `c0 > c1`, `c1 > c2`, … over tasks declared in a shuffled order: the
        // sweeps in declaration order of before needed about n/2 passes here.
        let n = 5000;
        let mut chain: Vec<usize> = (0..n).collect();
        let mut state = 7_u64;
        for k in (1..n).rev() {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            chain.swap(k, (state >> 33) as usize % (k + 1));
        }
        let mut p = Priority::zeros(n);
        for w in chain.windows(2) {
            p.set(w[1], w[0], 1.0);
        }
        let ranks = p.ranks();
        for (pos, &task) in chain.iter().enumerate() {
            assert_eq!(ranks[task], pos + 1);
        }
        assert_eq!(p.above_first(true).len(), n);
    }

    #[test]
    fn chains_in_either_direction_take_few_sweeps() {
        let n = 2000;
        let forward = Priority::strict_chain(n);
        assert_eq!(forward.ranks(), (1..=n).collect::<Vec<_>>());
        let mut backward = Priority::zeros(n);
        for i in 0..n - 1 {
            backward.assign(i, i + 1..n, 1.0);
        }
        assert_eq!(backward.strict_levels(), (0..n).rev().collect::<Vec<_>>());
    }
}
