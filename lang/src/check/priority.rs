//! The priority matrix A from the `priority` statements, with cycle, coverage and DoF checks.
//!
//! Rules: with no `priority` statement the tasks form a strict chain in declaration order.
//! Otherwise every task must appear in some statement (`task::ir::unprioritized_task`), and the
//! statements apply in source order, a later one overwriting the entries it sets: a chain
//! `a > b > c` sets A[later][earlier] = 1 for every pair, `a ~ b : x` sets A[b][a] = x, a
//! matrix row sets the whole row. A task's `level` then sets its diagonal entry A_ii.
//! A strict entry A[i][j] = 1 makes j "above" i; an order that puts a task strictly above
//! itself, directly or through other statements, is a `task::ir::priority_cycle`. Soft entries
//! (0 < A[i][j] < 1) may point both ways: `reach > align` with `align ~ reach : 0.9` keeps the
//! orientation strictly below the position while the position yields 90 % of the orientation's
//! directions (the thesis's Sec. 4.3 remedy for a blocked secondary task: give it a soft
//! priority relative to the task that blocks it). Such a pair is not a cycle.

use super::Checker;
use super::names;
use crate::ast::{self, PriorityStmt};
use crate::ir::Priority;
use crate::{Diagnostic, Severity, Span};
use std::ops::Range;

/// Adds `i` to a sorted list of disjoint, non-adjacent ranges.
fn insert(set: &mut Vec<Range<usize>>, i: usize) {
    let k = set.partition_point(|r| r.end < i);
    match set.get_mut(k) {
        Some(r) if r.contains(&i) => {}
        Some(r) if r.end == i => {
            r.end = i + 1;
            if set.get(k + 1).is_some_and(|next| next.start == i + 1) {
                let next = set.remove(k + 1);
                set[k].end = next.end;
            }
        }
        Some(r) if r.start == i + 1 => r.start = i,
        _ => set.insert(k, i..i + 1),
    }
}

/// The strict "above" edges recorded so far, as adjacency lists (memory O(n + e)).
struct Graph {
    above: Vec<Vec<usize>>,
    /// Whether the statements are only recorded, cycles looked for once at the end
    /// ([`Graph::is_acyclic`], O(n + e)); else each edge is checked as it is added.
    deferred: bool,
    /// Per task, the search that last visited it (no clearing between searches).
    seen: Vec<u32>,
    search: u32,
    stack: Vec<usize>,
}

impl Graph {
    fn new(n: usize, deferred: bool) -> Self {
        Graph {
            above: vec![Vec::new(); n],
            deferred,
            seen: vec![0; n],
            search: 0,
            stack: Vec::new(),
        }
    }

    /// Whether the edges form no cycle: Kahn's algorithm, O(n + e).
    fn is_acyclic(&self) -> bool {
        let n = self.above.len();
        let mut incoming = vec![0usize; n];
        for v in self.above.iter().flatten() {
            incoming[*v] += 1;
        }
        let mut ready: Vec<usize> = (0..n).filter(|v| incoming[*v] == 0).collect();
        let mut done = 0;
        while let Some(u) = ready.pop() {
            done += 1;
            for &v in &self.above[u] {
                incoming[v] -= 1;
                if incoming[v] == 0 {
                    ready.push(v);
                }
            }
        }
        done == n
    }

    /// Whether `from` is above `to` through the edges so far: O(n + e) at worst, O(1) when
    /// `from` has nothing below it yet (a chain written top to bottom).
    fn reaches(&mut self, from: usize, to: usize) -> bool {
        self.search += 1;
        let mark = self.search;
        self.stack.clear();
        self.stack.push(from);
        while let Some(u) = self.stack.pop() {
            if u == to {
                return true;
            }
            if std::mem::replace(&mut self.seen[u], mark) == mark {
                continue;
            }
            for &v in &self.above[u] {
                if self.seen[v] != mark {
                    self.stack.push(v);
                }
            }
        }
        false
    }
}

impl Checker<'_> {
    fn task_index(&mut self, id: &ast::Ident, mentioned: &mut [bool]) -> Option<usize> {
        let i = self.task_index.get(&id.name).copied();
        match i {
            Some(i) => mentioned[i] = true,
            None if self.may_be_declared(&id.name) => {}
            None => {
                let names: Vec<&str> = self.task_names.iter().map(String::as_str).collect();
                let d = names::unknown("task", id, &names);
                self.push(d);
            }
        }
        i
    }

    /// Records "`hi` is above `lo`"; reports a cycle at `span` and returns false if `lo` is
    /// already above `hi`.
    fn above(&mut self, g: &mut Graph, hi: usize, lo: usize, span: Span) -> bool {
        if hi == lo || (!g.deferred && g.reaches(lo, hi)) {
            let (h, l) = (&self.task_names[hi], &self.task_names[lo]);
            let message = if hi == lo {
                format!("the task `{h}` is put above itself")
            } else {
                format!("`{h}` is put above `{l}`, but `{l}` is already above `{h}`")
            };
            self.push(
                Diagnostic::error("task::ir::priority_cycle", message, span)
                    .with_label("this order closes a cycle")
                    .with_help(
                        "priorities must form an order: delete or reverse one of the statements",
                    ),
            );
            return false;
        }
        g.above[hi].push(lo);
        true
    }

    /// The priority matrix, `None` when a statement has an error.
    ///
    /// A first pass records the strict statements and looks for a cycle once, O(n + e); only
    /// when there is one does a second pass check every statement as it comes, to report the
    /// statement that closes it (a search per statement, O(n + e) each).
    pub(crate) fn priority(
        &mut self,
        stmts: &[&PriorityStmt],
        decls: &[&ast::TaskDecl],
        dims: &[usize],
        levels: &[Option<f64>],
    ) -> Option<Priority> {
        let mark = self.diags.len();
        if let Some(done) = self.priority_pass(stmts, decls, dims, levels, true) {
            return done;
        }
        self.diags.truncate(mark);
        self.priority_pass(stmts, decls, dims, levels, false)
            .flatten()
    }

    /// One pass over the statements; `None` when `deferred` and the strict order has a cycle.
    fn priority_pass(
        &mut self,
        stmts: &[&PriorityStmt],
        decls: &[&ast::TaskDecl],
        dims: &[usize],
        levels: &[Option<f64>],
        deferred: bool,
    ) -> Option<Option<Priority>> {
        let n = decls.len();
        let mut a = if stmts.is_empty() {
            Priority::strict_chain(n)
        } else {
            Priority::zeros(n)
        };
        let mut mentioned = vec![false; n];
        let mut g = Graph::new(n, deferred);
        let mut ok = true;
        for s in stmts {
            match s {
                PriorityStmt::Chain { tasks, .. } => {
                    let idx: Vec<Option<usize>> = tasks
                        .iter()
                        .map(|t| self.task_index(t, &mut mentioned))
                        .collect();
                    ok &= idx.iter().all(Option::is_some);
                    // Only neighbours need the cycle check: the chain's other pairs follow by
                    // transitivity.
                    let mut cycle = false;
                    for (p, w) in idx.windows(2).enumerate() {
                        if let [Some(hi), Some(lo)] = *w {
                            let span = Span::new(
                                tasks[p].span.file,
                                tasks[p].span.start,
                                tasks[p + 1].span.end,
                            );
                            if !self.above(&mut g, hi, lo, span) {
                                cycle = true;
                                break;
                            }
                        }
                    }
                    ok &= !cycle;
                    if cycle {
                        continue;
                    }
                    // A[lo][hi] = 1 for every pair: each task's row gets the set of the tasks
                    // before it, kept as runs (one run for a chain in declaration order).
                    let mut before: Vec<Range<usize>> = Vec::new();
                    for &i in idx.iter().flatten() {
                        for r in &before {
                            a.assign(i, r.clone(), 1.0);
                        }
                        insert(&mut before, i);
                    }
                }
                PriorityStmt::Soft {
                    high,
                    low,
                    level,
                    span,
                } => {
                    let h = self.task_index(high, &mut mentioned);
                    let l = self.task_index(low, &mut mentioned);
                    let in_range = self.unit_interval(level, "the soft priority");
                    match (h, l, in_range) {
                        (Some(h), Some(l), true) => {
                            if level.value >= 1.0 && !self.above(&mut g, h, l, *span) {
                                ok = false;
                            }
                            a.set(l, h, level.value);
                        }
                        _ => ok = false,
                    }
                }
                PriorityStmt::Matrix { rows, .. } => {
                    for row in rows {
                        let Some(i) = self.task_index(&row.task, &mut mentioned) else {
                            ok = false;
                            continue;
                        };
                        let entries = &row.entries.elements;
                        if entries.len() != n {
                            self.push(
                                Diagnostic::error(
                                    "task::ir::dimension_mismatch",
                                    format!(
                                        "the row of `{}` has {} entries, but there are {n} tasks",
                                        row.task.name,
                                        entries.len()
                                    ),
                                    row.entries.span,
                                )
                                .with_label(format!("{} entries", entries.len()))
                                .with_help("give one entry per task, in declaration order"),
                            );
                            ok = false;
                            continue;
                        }
                        for (j, e) in entries.iter().enumerate() {
                            let fits = self.unit_interval(e, "the priority entry")
                                && (j == i || e.value < 1.0 || self.above(&mut g, j, i, e.span));
                            ok &= fits;
                            a.set(i, j, e.value);
                        }
                    }
                }
            }
        }
        if deferred && !g.is_acyclic() {
            return None;
        }
        for (i, l) in levels.iter().enumerate() {
            if let Some(l) = l {
                a.set(i, i, *l);
            }
        }
        // A `priority` item the parser left out may have named the others.
        if !stmts.is_empty() && !self.may_be_lost("priority") {
            for (i, d) in decls.iter().enumerate() {
                if !mentioned[i] {
                    ok = false;
                    self.push(
                        Diagnostic::error(
                            "task::ir::unprioritized_task",
                            format!("the task `{}` is in no `priority` statement", d.name.name),
                            d.name.span,
                        )
                        .with_label("no priority")
                        .with_help(format!("add `{}` to a `priority` line", d.name.name)),
                    );
                }
            }
        }
        if ok {
            self.too_many_dof(&a, decls, dims);
        }
        Some(ok.then_some(a))
    }

    /// Warns when the tasks of one strict priority level need more than the robot's DoF.
    fn too_many_dof(&mut self, a: &Priority, decls: &[&ast::TaskDecl], dims: &[usize]) {
        if !self.robot_known {
            // Without a robot there are no DoF to compare with (`task::ir::no_robot` says so).
            return;
        }
        let n = a.len();
        // rank(i) = 1 + max rank(j) over the tasks j strictly above i (0 at the top): a longest
        // path in the strict-priority DAG (cycles were rejected before), over the runs.
        let rank = a.strict_levels();
        let mut groups: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, r) in rank.iter().enumerate() {
            groups[*r].push(i);
        }
        let dof = self.robot.dof();
        for group in groups {
            let need: usize = group.iter().map(|i| dims[*i]).sum();
            let Some(first) = group.first() else { continue };
            if need <= dof {
                continue;
            }
            let names: Vec<String> = group
                .iter()
                .map(|i| format!("`{}`", decls[*i].name.name))
                .collect();
            self.push(
                Diagnostic::error(
                    "task::ir::too_many_dof",
                    format!("the tasks {} share a priority level and need {need} DoF, but the robot has {dof}", names.join(", ")),
                    decls[*first].name.span,
                )
                .with_label(format!("{need} of {dof} DoF at this level"))
                .with_help(format!("{} will not all be fully met; order them with a strict `priority a > b`, or select fewer axes", names.join(", ")))
                .with_severity(Severity::Warning),
            );
        }
    }
}
