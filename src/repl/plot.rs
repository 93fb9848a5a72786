//! `plot [TASK] [--dir DIR]`: the figures of `taskc run --plot` ([`crate::run::plot`]) of what
//! ran since the last `load` or `reset`.
//!
//! The session keeps a [`Plots`]: the run as a short sequence of segments, one per set of logged
//! columns (tasks, their axes, joints), each a [`History`] (at most 1,024 buckets) with its
//! [`RunMeta`]. Every tick goes into the last segment. The first tick under a new plan (an edit,
//! `undo`, `redo`, `reload`) is marked; a plan of the same columns (a priority swap, new gains)
//! only replaces the segment's description (a task's figure's title gives its priorities as
//! they changed, `2 → 1`), one of other columns (a task added or removed, other axes) starts a new segment. At most
//! [`MAX_SEGMENTS`] are kept: the oldest two are merged into one when there would be more, so the
//! memory is bounded (a few [`History`]s) however long the session and however many its edits.
//!
//! `plot` draws the session as one run: every task by name over the whole time (a task's
//! curves have gaps where it was not in the plan), the joints and the tick time, with the times
//! of the edits as vertical lines. Segments are merged for it as for the bound: their buckets
//! (min and max of each curve, in time order) are fed to a fresh [`History`] of the union of
//! their columns as ticks of two rows, which keeps every extreme.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use crate::run::plot::history::{JOINT_SERIES, TASK_SERIES};
use crate::run::plot::{self, History, Select};
use crate::run::record::{RunMeta, TaskRow, TickRow};

use super::commands::Reply;
use super::session::Session;

/// At most this many segments (sets of columns) are kept; more merge the oldest two.
pub const MAX_SEGMENTS: usize = 4;
/// At most this many edit times are kept (the latest).
pub const MAX_MARKS: usize = 256;
/// At most this many tasks are drawn: those of the running plan, then those that ran last.
pub const MAX_TASKS: usize = 32;
/// A task's title shows at most this many of its priorities (the latest).
const MAX_RANKS: usize = 6;
/// Where `plot` writes without `--dir` (relative to the working folder).
pub const DEFAULT_DIR: &str = "taskc-repl-plots";
/// The command's usage.
pub const USAGE: &str = "usage: plot [TASK] [--dir DIR]";

/// The ticks of one set of columns, and the running plan's description of them.
#[derive(Debug, Clone)]
struct Segment {
    meta: RunMeta,
    history: History,
}

/// What ran since the last `load` or `reset`, for the figures (see the [module](self)).
#[derive(Debug, Clone)]
pub struct Plots {
    segments: Vec<Segment>,
    /// Times of the first ticks under a new plan, s.
    marks: Vec<f64>,
    /// Per task name, its ranks as they changed (the latest [`MAX_RANKS`]), and whether
    /// older ones were dropped.
    ranks: Vec<(String, Vec<usize>, bool)>,
}

/// Whether two plans log the same columns (what [`History`] keeps per tick).
fn same_columns(a: &RunMeta, b: &RunMeta) -> bool {
    a.tasks.len() == b.tasks.len()
        && a.tasks
            .iter()
            .zip(&b.tasks)
            .all(|(x, y)| x.name == y.name && x.axes == y.axes)
        && a.joints.len() == b.joints.len()
        && a.joints
            .iter()
            .zip(&b.joints)
            .all(|(x, y)| x.name == y.name)
}

impl Plots {
    /// Nothing run yet under the plan `meta`.
    pub fn new(meta: &RunMeta) -> Plots {
        let mut plots = Plots {
            segments: vec![Segment {
                meta: meta.clone(),
                history: History::new(meta),
            }],
            marks: Vec::new(),
            ranks: Vec::new(),
        };
        plots.rank(meta);
        plots
    }

    /// Notes the ranks of the tasks of `meta`.
    fn rank(&mut self, meta: &RunMeta) {
        for t in &meta.tasks {
            let at = match self.ranks.iter().position(|(n, _, _)| *n == t.name) {
                Some(at) => at,
                None => {
                    if self.ranks.len() == MAX_TASKS {
                        self.ranks.remove(0);
                    }
                    self.ranks.push((t.name.clone(), Vec::new(), false));
                    self.ranks.len() - 1
                }
            };
            let (_, ranks, dropped) = &mut self.ranks[at];
            if ranks.last() != Some(&t.rank) {
                if ranks.len() == MAX_RANKS {
                    ranks.remove(0);
                    *dropped = true;
                }
                ranks.push(t.rank);
            }
        }
    }

    /// Per task, its priorities as its figure's title shows them: `2 → 1` after a swap.
    fn priorities(&self) -> Vec<(String, String)> {
        self.ranks
            .iter()
            .map(|(name, ranks, dropped)| {
                let list: Vec<String> = ranks.iter().map(usize::to_string).collect();
                let more = if *dropped { "… → " } else { "" };
                (name.clone(), format!("{more}{}", list.join(" → ")))
            })
            .collect()
    }

    /// Adds a tick run under the plan `meta`; `edited`: the first tick after an edit (marked
    /// on the figures); `replanned`: the first tick of a plan swapped in without an edit of
    /// its own tick (a removal's plan, which comes in once the task faded out).
    pub fn add(&mut self, meta: &RunMeta, row: &TickRow, edited: bool, replanned: bool) {
        if edited || replanned {
            self.swapped(meta, row.time, edited);
        }
        if let Some(last) = self.segments.last_mut() {
            last.history.add(&last.meta, row);
        }
    }

    /// The plan `meta` runs from `time` on; `edited`: an edit put it there (a mark).
    fn swapped(&mut self, meta: &RunMeta, time: f64, edited: bool) {
        if self.is_empty() {
            // Nothing ran under the plans before: the new one is the whole story.
            *self = Plots::new(meta);
            return;
        }
        if edited {
            if self.marks.len() == MAX_MARKS {
                self.marks.remove(0);
            }
            self.marks.push(time);
        }
        self.rank(meta);
        match self.segments.last_mut() {
            Some(last) if last.history.is_empty() => {
                *last = Segment {
                    meta: meta.clone(),
                    history: History::new(meta),
                }
            }
            Some(last) if same_columns(&last.meta, meta) => last.meta = meta.clone(),
            _ => {
                self.segments.push(Segment {
                    meta: meta.clone(),
                    history: History::new(meta),
                });
                if self.segments.len() > MAX_SEGMENTS {
                    let merged = merge(&self.segments[..2]);
                    self.segments.splice(..2, [merged]);
                }
            }
        }
    }

    /// Whether no tick ran.
    pub fn is_empty(&self) -> bool {
        self.segments.iter().all(|s| s.history.is_empty())
    }

    /// How many segments (sets of columns) there are.
    pub fn segments(&self) -> usize {
        self.segments.len()
    }

    /// The first and the last tick's time, s.
    pub fn span(&self) -> (f64, f64) {
        self.segments
            .iter()
            .map(|s| s.history.span())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
                (lo.min(a), hi.max(b))
            })
    }

    /// The times of the edits, s.
    pub fn marks(&self) -> &[f64] {
        &self.marks
    }

    /// The whole session as one run: the union of the segments' columns and their ticks.
    fn whole(&self) -> Cow<'_, Segment> {
        match self.segments.as_slice() {
            [one] => Cow::Borrowed(one),
            all => Cow::Owned(merge(all)),
        }
    }

    /// Every task that ran, by name.
    pub fn task_names(&self) -> Vec<String> {
        union(&self.segments)
            .tasks
            .into_iter()
            .map(|t| t.name)
            .collect()
    }

    /// Writes the figures (all, or `task`'s) into `dir`, never over one of `inputs`: the files.
    pub fn write(
        &self,
        dir: &Path,
        task: Option<&str>,
        inputs: &[PathBuf],
    ) -> Result<Vec<PathBuf>, String> {
        let whole = self.whole();
        for file in plot::figure_files_of(&whole.meta, dir, task) {
            crate::files::check_output(&file, inputs, false, "a figure")?;
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            format!(
                "{}: the folder cannot be created or written to: {e}",
                dir.display()
            )
        })?;
        plot::write_figures(
            &whole.meta,
            &whole.history,
            dir,
            Select {
                task,
                marks: &self.marks,
                priorities: &self.priorities(),
            },
        )
    }
}

/// The columns of all `segments`: the tasks of the latest, then those only in earlier ones
/// (latest first; at most [`MAX_TASKS`] in all, so that merged segments stay bounded); a task's
/// axes and the joints likewise, by name. A task's description is its latest.
fn union(segments: &[Segment]) -> RunMeta {
    let mut metas = segments.iter().rev().map(|s| &s.meta);
    let Some(latest) = metas.next() else {
        return RunMeta {
            spec: String::new(),
            model: String::new(),
            scene: String::new(),
            dt: 0.0,
            physics_timestep: 0.0,
            substeps: 0,
            objective: "",
            tasks: Vec::new(),
            joints: Vec::new(),
            ft: None,
            contact: false,
        };
    };
    let mut out = latest.clone();
    for meta in metas {
        for task in &meta.tasks {
            let Some(have) = out.tasks.iter_mut().find(|t| t.name == task.name) else {
                out.tasks.push(task.clone());
                continue;
            };
            for (a, axis) in task.axes.iter().enumerate() {
                if have.axes.contains(axis) {
                    continue;
                }
                have.axes.push(axis.clone());
                have.units.push(task.units.get(a).copied().unwrap_or("?"));
                have.position_bounds
                    .push(task.position_bounds.get(a).copied().flatten());
                have.velocity_bounds
                    .push(task.velocity_bounds.get(a).copied().flatten());
                have.velocity_controlled
                    .push(task.velocity_controlled.get(a).copied().unwrap_or(false));
            }
        }
        for joint in &meta.joints {
            if !out.joints.iter().any(|j| j.name == joint.name) {
                out.joints.push(joint.clone());
            }
        }
    }
    out.tasks.truncate(MAX_TASKS.max(latest.tasks.len()));
    out
}

/// `segments` (in time order) as one: a [`History`] of the union of their columns, fed each
/// bucket's points as ticks (the first and the last tick's time), NaN where a segment has no
/// such column.
fn merge(segments: &[Segment]) -> Segment {
    let meta = union(segments);
    let mut history = History::new(&meta);
    for s in segments {
        replay(s, &meta, &mut history);
    }
    Segment { meta, history }
}

/// A segment's curves of one task axis of the union (reference, virtual, physical and their
/// rates), if it has the axis.
type AxisCurves = Option<[Vec<f64>; TASK_SERIES]>;
/// A segment's curves of one joint of the union, and per bucket whether its limit row was
/// active, if it has the joint.
type JointCurves = Option<([Vec<f64>; JOINT_SERIES], Vec<bool>)>;

/// Feeds the points of `s` to `into`, a history of `meta` (a superset of its columns).
fn replay(s: &Segment, meta: &RunMeta, into: &mut History) {
    let h = &s.history;
    let n_tasks = s.meta.tasks.len();
    // Per union task: its index in `s` and per union axis its curves there.
    let tasks: Vec<(Option<usize>, Vec<AxisCurves>)> = meta
        .tasks
        .iter()
        .map(|t| {
            let k = s.meta.tasks.iter().position(|x| x.name == t.name);
            let axes = t
                .axes
                .iter()
                .map(|axis| {
                    let k = k?;
                    let a = s.meta.tasks[k].axes.iter().position(|x| x == axis)?;
                    Some(std::array::from_fn(|v| h.task_curve(k, a, v)))
                })
                .collect();
            (k, axes)
        })
        .collect();
    let bound: Vec<Option<Vec<bool>>> = tasks
        .iter()
        .map(|(k, _)| k.map(|k| h.bound_active(k)))
        .collect();
    let joints: Vec<JointCurves> = meta
        .joints
        .iter()
        .map(|j| {
            let i = s.meta.joints.iter().position(|x| x.name == j.name)?;
            Some((
                std::array::from_fn(|v| h.joint_curve(i, v)),
                h.limit_active(i, n_tasks),
            ))
        })
        .collect();
    let at = |c: &[f64], p: usize| c.get(p).copied().unwrap_or(f64::NAN);
    let mut p = 0;
    for (i, b) in h.buckets().iter().enumerate() {
        let points = if b.ticks > 1 { 2 } else { 1 };
        for second in 0..points {
            let task_rows = tasks
                .iter()
                .zip(&bound)
                .map(|((_, axes), bound)| {
                    let value = |v: usize| -> Vec<f64> {
                        axes.iter()
                            .map(|c| c.as_ref().map_or(f64::NAN, |c| at(&c[v], p)))
                            .collect()
                    };
                    TaskRow {
                        reference: value(0),
                        virtual_state: value(1),
                        physical_state: value(2),
                        reference_rate: value(3),
                        virtual_rate: value(4),
                        physical_rate: value(5),
                        bound_active: bound
                            .as_ref()
                            .is_some_and(|f| f.get(i).copied().unwrap_or(false)),
                        rank: 0,
                    }
                })
                .collect();
            let joint = |v: usize| -> Vec<f64> {
                joints
                    .iter()
                    .map(|j| j.as_ref().map_or(f64::NAN, |(c, _)| at(&c[v], p)))
                    .collect()
            };
            let row = TickRow {
                time: if second == 0 { b.first } else { b.last },
                tasks: task_rows,
                q_physical: joint(0),
                q_virtual: joint(1),
                qd_physical: joint(2),
                qd_virtual: joint(3),
                limit_active: joints
                    .iter()
                    .map(|j| {
                        j.as_ref()
                            .is_some_and(|(_, f)| f.get(i).copied().unwrap_or(false))
                    })
                    .collect(),
                tick_us: if second == 0 { b.tick_us } else { f64::NAN },
                ..TickRow::default()
            };
            into.add(meta, &row);
            p += 1;
        }
    }
}

/// `plot [TASK] [--dir DIR]` on the session `s` (its running plan is not touched).
pub fn command(s: &Session, line: &str, w: &[(usize, &str)]) -> Reply {
    let mut dir: Option<&str> = None;
    let mut task: Option<(usize, &str)> = None;
    let mut args = w.iter().skip(1);
    while let Some(&(at, word)) = args.next() {
        match word {
            "--dir" => match args.next() {
                Some(&(_, d)) if dir.is_none() => dir = Some(d),
                _ => return Reply::failed(USAGE),
            },
            _ if word.starts_with("--") => {
                return Reply::failed(format!("`{word}` is not an option of plot; {USAGE}"));
            }
            _ if task.is_none() => task = Some((at, word)),
            _ => return Reply::failed(USAGE),
        }
    }
    let plots = s.plots();
    if let Some((at, name)) = task
        && !plots.task_names().iter().any(|t| t == name)
    {
        return super::commands::unknown_task(s, line, at, name);
    }
    if plots.is_empty() {
        return Reply::failed(
            "nothing ran since the last load or reset: `run` or `step` first, then `plot`",
        );
    }
    let dir = PathBuf::from(dir.unwrap_or(DEFAULT_DIR));
    let inputs = crate::files::run_inputs(&s.path, s.program());
    match plots.write(&dir, task.map(|t| t.1), &inputs) {
        Ok(files) => Reply::text(written(plots, &dir, &files)),
        Err(e) => Reply::failed(format!("error: {e}")),
    }
}

/// The reply: what the figures show and the files.
fn written(plots: &Plots, dir: &Path, files: &[PathBuf]) -> String {
    let marks = plots.marks();
    let edits = match marks {
        [] => String::new(),
        [t] => format!("; the edit at t = {t:.3} s marked"),
        _ => format!(
            "; the {} edits at t = {} s marked",
            marks.len(),
            marks
                .iter()
                .map(|t| format!("{t:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let plans = match plots.segments() {
        1 => String::new(),
        n => format!(" ({n} sets of tasks: each task drawn where it ran)"),
    };
    let names: Vec<String> = files
        .iter()
        .map(|f| {
            f.file_name()
                .map_or_else(|| f.display().to_string(), |n| n.to_string_lossy().into())
        })
        .collect();
    let (t0, t1) = plots.span();
    format!(
        "wrote {} figures of t = {t0:.3} to {t1:.3} s to {}{plans}{edits}:\n  {}",
        files.len(),
        dir.display(),
        names.join(" ")
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use std::path::PathBuf;

    use taskc_sims::Scene;

    use super::super::session::{Options, Session};
    use super::*;

    fn extremes(curves: impl IntoIterator<Item = Vec<f64>>) -> (f64, f64) {
        curves
            .into_iter()
            .flatten()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// Segments merged (for `plot` or for the bound) keep every curve's extremes and the span,
    /// and a task only in one segment has no values in the others.
    #[test]
    fn merged_segments_keep_the_extremes_of_every_curve() {
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/priorities/conflict.task");
        let text = std::fs::read_to_string(&path).unwrap();
        let opts = Options {
            model: "kinematic".into(),
            scene: Scene::Empty,
            blend: 0.0,
            ft: taskc_runtime::ft::FtSettings::ideal(),
        };
        let (mut s, _) = Session::load(opts, &path, &text).unwrap();
        // 3000 ticks: the first segment is decimated (buckets of several ticks).
        s.run_for(6.0).unwrap();
        let removed = text
            .replace("priority a ~ b : 0.5\n", "")
            .replace("priority b > rest\n", "");
        let removed = removed.split("task b:").next().unwrap().to_string()
            + "task rest: posture_damping\n\npriority a > rest\n\nrun {\n    rate      500 Hz\n    duration  6 s\n}\n";
        s.edit(&removed).unwrap();
        s.run_for(0.5).unwrap();
        let plots = s.plots();
        assert_eq!(plots.segments(), 2);
        let whole = plots.whole();
        assert_eq!(whole.history.span(), plots.span());
        assert!(whole.history.buckets().len() <= crate::run::plot::history::MAX_BUCKETS);
        for (j, joint) in whole.meta.joints.iter().enumerate() {
            for v in 0..JOINT_SERIES {
                let parts = plots.segments.iter().map(|seg| {
                    let i = seg
                        .meta
                        .joints
                        .iter()
                        .position(|x| x.name == joint.name)
                        .unwrap();
                    seg.history.joint_curve(i, v)
                });
                assert_eq!(
                    extremes([whole.history.joint_curve(j, v)]),
                    extremes(parts),
                    "{} {v}",
                    joint.name
                );
            }
        }
        let b = whole.meta.tasks.iter().position(|t| t.name == "b").unwrap();
        let first = &plots.segments[0];
        let k = first.meta.tasks.iter().position(|t| t.name == "b").unwrap();
        assert_eq!(
            extremes([whole.history.task_curve(b, 2, 1)]),
            extremes([first.history.task_curve(k, 2, 1)])
        );
        // After the swap b has no values: its curve ends.
        let times = whole.history.times();
        let curve = whole.history.task_curve(b, 2, 1);
        let after = times.iter().zip(&curve).filter(|(t, _)| **t > 6.0);
        assert!(after.clone().count() > 0 && after.clone().all(|(_, v)| v.is_nan()));
    }
}
