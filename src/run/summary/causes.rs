//! Why a task's error stays large: the evidence the run's records hold, checked in this order.
//!
//! A task's error is **large** when its virtual robot's error, averaged over the late ticks (the
//! last [`LATE_SHARE`](super::late::LATE_SHARE) of the run), is over [`threshold`] of its unit: 1 cm, 0.05 rad, 1 cm/s,
//! 0.05 rad/s, 1 N, 0.1 Nm, whatever the task's size or reference. A condition is evidence when
//! it holds in at least [`EVIDENCE_SHARE`] of the late ticks.
//!
//! 1. **A joint limit**: the limit row of one of the task's joints (every joint for a Cartesian
//!    task, its own for a joint task) is active: at a position limit, at the velocity limit, or
//!    braking to stop at a position limit.
//! 2. **A bound** of the task itself is active.
//! 3. **Tasks above it use the directions**: the projector kept fewer directions of the task than
//!    its dimension, and tasks of a higher level exist (named). With none above, the directions
//!    were lost to a singular posture (or to a task of the same level).
//! 4. **The target is out of reach** (Cartesian position axes in the world frame): the reference
//!    is farther from the arm's shoulder than the arm's span (see [`super::super::reach`]).

use serde::Serialize;

use super::super::record::{RunMeta, TickRow};
use super::late::LateStats;

/// A condition counts as evidence when it holds in at least this share of the late ticks.
pub const EVIDENCE_SHARE: f64 = 0.1;

/// The error above which a task's late error is large, per unit; `None` for units without one.
pub fn threshold(unit: &str) -> Option<f64> {
    match unit {
        "m" | "m/s" => Some(0.01),
        "rad" | "rad/s" => Some(0.05),
        "N" => Some(1.0),
        "Nm" => Some(0.1),
        _ => None,
    }
}

/// Which limit holds a joint.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LimitSide {
    /// At its lower position limit.
    Lower,
    /// At its upper position limit.
    Upper,
    /// At its velocity limit.
    Velocity,
    /// Slowing down to stop at its nearest position limit (the acceleration limit's braking).
    Braking,
}

/// One joint whose limit row was active in the late ticks.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AtLimit {
    /// The joint.
    pub joint: String,
    /// Share of the late ticks with its limit row active.
    pub share: f64,
    /// Which limit, at the last late tick it was active.
    pub at: LimitSide,
    /// That limit's value (a position, or the velocity limit), SI.
    pub limit: f64,
    /// The joint's virtual position then, m or rad.
    pub q: f64,
    /// The unit of its position.
    pub unit: &'static str,
}

/// A likely cause of a large error, with its evidence.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum Cause {
    /// Joint limits were active.
    JointLimit {
        /// The joints, most active first.
        joints: Vec<AtLimit>,
    },
    /// One of the task's own Cartesian bounds was active.
    Bound {
        /// Share of the late ticks.
        share: f64,
    },
    /// Tasks of a higher level took some of the task's directions.
    HigherPriority {
        /// The fewest directions the projector kept, in the late ticks.
        kept: usize,
        /// The task's dimension.
        dimension: usize,
        /// Share of the late ticks with fewer than `dimension` kept.
        share: f64,
        /// The tasks of a higher level.
        tasks: Vec<String>,
    },
    /// Directions were lost with no task above: a singular posture, or tasks of the same level.
    Singular {
        /// The fewest directions the projector kept, in the late ticks.
        kept: usize,
        /// The task's dimension.
        dimension: usize,
        /// Share of the late ticks with fewer than `dimension` kept.
        share: f64,
        /// Other tasks of the same level.
        same_level: Vec<String>,
    },
    /// The reference is farther from the shoulder than the arm reaches.
    OutOfReach {
        /// The shoulder joint.
        shoulder_joint: String,
        /// The position axes judged (world frame).
        axes: Vec<String>,
        /// The reference on them at the last tick, m.
        target: Vec<f64>,
        /// The shoulder nearest to it over the travel of the joints before the shoulder, m.
        shoulder: Vec<f64>,
        /// Distance from that shoulder to the target, m.
        distance_m: f64,
        /// The arm's span from the shoulder to the task's frame, m.
        span_m: f64,
    },
}

/// What the last tick of a run showed, for the reach test: the references and the virtual q.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LastTick {
    /// Per task, its reference.
    pub references: Vec<Vec<f64>>,
    /// The virtual joint positions.
    pub q_virtual: Vec<f64>,
}

impl LastTick {
    /// Keeps `row` (reusing the buffers).
    pub fn set(&mut self, row: &TickRow) {
        self.references.resize_with(row.tasks.len(), Vec::new);
        for (r, t) in self.references.iter_mut().zip(&row.tasks) {
            r.clone_from(&t.reference);
        }
        self.q_virtual.clone_from(&row.q_virtual);
    }
}

/// The likely causes of task `i`'s large error, in the order of the module doc, from the sums
/// over the late ticks and the last tick.
pub fn causes(meta: &RunMeta, late: &LateStats, last: Option<&LastTick>, i: usize) -> Vec<Cause> {
    let t = &meta.tasks[i];
    let mut out = Vec::new();

    // 1. Joint limits.
    let joint_task = t.kind == taskc_lang::ir::TaskKind::JointPosition;
    let mut joints: Vec<AtLimit> = Vec::new();
    for (j, m) in meta.joints.iter().enumerate() {
        if joint_task && !t.axes.contains(&m.name) {
            continue;
        }
        let s = late.share(late.limit_active[j]);
        let Some((q, qd)) = late.last_active[j] else {
            continue;
        };
        if s < EVIDENCE_SHARE {
            continue;
        }
        let one_tick = m.velocity * meta.dt;
        let (at, limit) = if q - m.lower <= one_tick {
            (LimitSide::Lower, m.lower)
        } else if m.upper - q <= one_tick {
            (LimitSide::Upper, m.upper)
        } else if qd.abs() >= 0.99 * m.velocity {
            (LimitSide::Velocity, m.velocity)
        } else if q - m.lower < m.upper - q {
            (LimitSide::Braking, m.lower)
        } else {
            (LimitSide::Braking, m.upper)
        };
        joints.push(AtLimit {
            joint: m.name.clone(),
            share: s,
            at,
            limit,
            q,
            unit: m.unit,
        });
    }
    if !joints.is_empty() {
        joints.sort_by(|a, b| b.share.total_cmp(&a.share));
        out.push(Cause::JointLimit { joints });
    }

    // 2. The task's bounds.
    let s = late.share(late.bound_active[i]);
    if s >= EVIDENCE_SHARE {
        out.push(Cause::Bound { share: s });
    }

    // 3. Directions taken by tasks above (or lost to a singularity).
    let dimension = t.axes.len();
    let s = late.share(late.lost[i]);
    if s >= EVIDENCE_SHARE {
        let kept = if late.ticks == 0 {
            dimension
        } else {
            late.kept_min[i]
        };
        let named = |f: &dyn Fn(usize) -> bool| -> Vec<String> {
            meta.tasks
                .iter()
                .enumerate()
                .filter(|(k, o)| *k != i && f(o.rank))
                .map(|(_, o)| o.name.clone())
                .collect()
        };
        let above = named(&|r| r < t.rank);
        out.push(if above.is_empty() {
            Cause::Singular {
                kept,
                dimension,
                share: s,
                same_level: named(&|r| r == t.rank),
            }
        } else {
            Cause::HigherPriority {
                kept,
                dimension,
                share: s,
                tasks: above,
            }
        });
    }

    // 4. Out of reach.
    if let (Some(reach), Some(last)) = (&t.reach, last.filter(|_| late.ticks > 0)) {
        let mut target = [None; 3];
        let mut axes = Vec::new();
        for (k, a) in t.axes.iter().enumerate() {
            let c = ["x", "y", "z"].iter().position(|n| n == a);
            let v = last.references.get(i).and_then(|x| x.get(k));
            if let (Some(c), Some(v), Some("m")) = (c, v, t.units.get(k).copied()) {
                target[c] = Some(*v);
                axes.push((c, a.clone()));
            }
        }
        if let Some(n) = reach.nearest(&last.q_virtual, target)
            && !axes.is_empty()
            && n.distance > reach.span
        {
            out.push(Cause::OutOfReach {
                shoulder_joint: reach.shoulder_joint.clone(),
                target: axes.iter().filter_map(|(c, _)| target[*c]).collect(),
                shoulder: axes.iter().map(|(c, _)| n.shoulder[*c]).collect(),
                axes: axes.into_iter().map(|(_, a)| a).collect(),
                distance_m: n.distance,
                span_m: reach.span,
            });
        }
    }
    out
}

/// One line of text per cause.
pub fn describe(c: &Cause) -> String {
    let pct = |s: f64| format!("{:.0} %", 100.0 * s);
    match c {
        Cause::JointLimit { joints } => {
            // Grouped by the limit that holds them, most active first within each.
            let mut groups: Vec<String> = Vec::new();
            for side in [
                LimitSide::Lower,
                LimitSide::Upper,
                LimitSide::Velocity,
                LimitSide::Braking,
            ] {
                let list: Vec<String> = joints
                    .iter()
                    .filter(|j| j.at == side)
                    .map(|j| {
                        let u = j.unit;
                        match side {
                            LimitSide::Velocity => format!("{} {}", j.joint, pct(j.share)),
                            LimitSide::Braking => format!(
                                "{} (q {:.4} {u}, limit {:.4} {u}) {}",
                                j.joint,
                                j.q,
                                j.limit,
                                pct(j.share)
                            ),
                            _ => format!("{} {:.4} {u} {}", j.joint, j.limit, pct(j.share)),
                        }
                    })
                    .collect();
                if list.is_empty() {
                    continue;
                }
                let name = match side {
                    LimitSide::Lower => "at the lower limit",
                    LimitSide::Upper => "at the upper limit",
                    LimitSide::Velocity => "at the velocity limit",
                    LimitSide::Braking => "braking to stop at a position limit",
                };
                groups.push(format!("{name}: {}", list.join(", ")));
            }
            format!(
                "joint limits active (share of the late ticks): {}",
                groups.join("; ")
            )
        }
        Cause::Bound { share } => {
            format!("its bound is active in {} of the late ticks", pct(*share))
        }
        Cause::HigherPriority {
            kept,
            dimension,
            share,
            tasks,
        } => format!(
            "higher-priority tasks use its directions: {kept} of {dimension} kept in {} of the late ticks; above it: {}",
            pct(*share),
            tasks.join(", ")
        ),
        Cause::Singular {
            kept,
            dimension,
            share,
            same_level,
        } => {
            let peers = if same_level.is_empty() {
                String::new()
            } else {
                format!(", or the tasks of its level: {}", same_level.join(", "))
            };
            format!(
                "directions lost with no task above it: {kept} of {dimension} kept in {} of the late ticks (a singular posture{peers})",
                pct(*share)
            )
        }
        Cause::OutOfReach {
            shoulder_joint,
            distance_m,
            span_m,
            ..
        } => format!(
            "target out of reach: {distance_m:.2} m from the shoulder ({shoulder_joint}), arm span {span_m:.2} m"
        ),
    }
}
