//! The summary's statistics, streamed: [`Summarizer::add`] takes one tick at a time and keeps
//! only sums, counts, extremes, the last tick, the late window ([`super::late`]), a one-second
//! ring per joint ([`super::chatter`]) and a fixed tick-time histogram
//! ([`taskc_runtime::tick_times`]), so a run's memory does not grow with its length. Every
//! number is the one a pass over all rows gives, summed in the same order (bit for bit), except
//! the tick-time quantiles (within 0.5 %) and the late window of a run that ends before its
//! planned length (see [`super::late`]).

use taskc_runtime::qp::QpStatus;
use taskc_runtime::tick_times::TickTimes;

use super::super::record::{RunMeta, TickRow};
use super::causes::{self, LastTick};
use super::chatter::ChatterCount;
use super::contact::ContactCount;
use super::late::Late;
use super::limits::LimitsCount;
use super::{ContactPair, PhysicsRun, Summary, TaskSummary, Tracking, rate_unit};

/// One tracking group of a task: axes of one unit and one kind of control.
#[derive(Debug, Clone)]
struct Group {
    unit: &'static str,
    rate: bool,
    idx: Vec<usize>,
    sum_sq: [f64; 2],
    last: [f64; 2],
    max: [f64; 2],
}

/// Per task: its groups, bound violations and active ticks.
#[derive(Debug, Clone)]
struct TaskCount {
    groups: Vec<Group>,
    violation_position: f64,
    violation_velocity: f64,
    bound_active: u64,
}

/// The summary of a run in progress.
#[derive(Debug, Clone)]
pub struct Summarizer {
    ticks: u64,
    tasks: Vec<TaskCount>,
    /// This tick's ‖reference − virtual‖ per task and group (a buffer reused every tick).
    errors: Vec<Vec<f64>>,
    late: Late,
    last: Option<LastTick>,
    limits: LimitsCount,
    chatter: ChatterCount,
    tick_times: TickTimes,
    /// The wall time of each step of the whole loop ([`Summarizer::add_step_time`]).
    step_times: TickTimes,
    qp_fallbacks: u64,
    qp_clarabel: u64,
    contact_ticks: u64,
    first_contact_s: Option<f64>,
    contact_pairs: Vec<ContactPair>,
    hand: ContactCount,
}

impl Summarizer {
    /// Nothing summed, for a run of `planned` ticks if known (its late window is then exact).
    pub fn new(meta: &RunMeta, planned: Option<u64>) -> Self {
        let tasks: Vec<TaskCount> = meta
            .tasks
            .iter()
            .map(|t| {
                // Groups of axes with one unit and one kind of control (position or velocity).
                let rate_of = |k: usize| t.velocity_controlled.get(k).copied().unwrap_or(false);
                let mut keys: Vec<(&'static str, bool)> = Vec::new();
                for (k, u) in t.units.iter().enumerate() {
                    if !keys.contains(&(*u, rate_of(k))) {
                        keys.push((u, rate_of(k)));
                    }
                }
                let groups = keys
                    .into_iter()
                    .map(|(unit, rate)| Group {
                        unit,
                        rate,
                        idx: (0..t.axes.len())
                            .filter(|k| t.units[*k] == unit && rate_of(*k) == rate)
                            .collect(),
                        sum_sq: [0.0; 2],
                        last: [0.0; 2],
                        max: [0.0; 2],
                    })
                    .collect();
                TaskCount {
                    groups,
                    violation_position: 0.0,
                    violation_velocity: 0.0,
                    bound_active: 0,
                }
            })
            .collect();
        let sizes: Vec<usize> = tasks.iter().map(|t| t.groups.len()).collect();
        Summarizer {
            ticks: 0,
            errors: sizes.iter().map(|n| vec![0.0; *n]).collect(),
            late: Late::new(meta, &sizes, planned),
            tasks,
            last: None,
            limits: LimitsCount::new(meta),
            chatter: ChatterCount::new(meta),
            tick_times: TickTimes::new(),
            step_times: TickTimes::new(),
            qp_fallbacks: 0,
            qp_clarabel: 0,
            contact_ticks: 0,
            first_contact_s: None,
            contact_pairs: Vec::new(),
            hand: ContactCount::new(meta),
        }
    }

    /// Ticks summed.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Adds the wall time of one step of the whole loop, µs (the caller measures it: the
    /// runner's step and what the loop does with its record).
    pub fn add_step_time(&mut self, us: f64) {
        self.step_times.add(us);
    }

    /// Adds the next tick.
    pub fn add(&mut self, meta: &RunMeta, r: &TickRow) {
        self.ticks += 1;
        for (i, (t, count)) in meta.tasks.iter().zip(&mut self.tasks).enumerate() {
            let Some(tr) = r.tasks.get(i) else { continue };
            for (g, group) in count.groups.iter_mut().enumerate() {
                // Velocity-controlled axes (K = 0) are judged on their velocity.
                let norm = |physical: bool| -> f64 {
                    let (reference, state) = match (group.rate, physical) {
                        (false, false) => (&tr.reference, &tr.virtual_state),
                        (false, true) => (&tr.reference, &tr.physical_state),
                        (true, false) => (&tr.reference_rate, &tr.virtual_rate),
                        (true, true) => (&tr.reference_rate, &tr.physical_rate),
                    };
                    group
                        .idx
                        .iter()
                        .map(|k| (reference[*k] - state[*k]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                };
                for (p, physical) in [false, true].into_iter().enumerate() {
                    let e = norm(physical);
                    group.sum_sq[p] += e.powi(2);
                    group.last[p] = e;
                    group.max[p] = group.max[p].max(e);
                }
                self.errors[i][g] = group.last[0];
            }
            let worst = |w: &mut f64, bounds: &[Option<(f64, f64)>], values: &[f64]| {
                for (k, b) in bounds.iter().enumerate() {
                    if let Some((lo, hi)) = b {
                        let v = values[k];
                        *w = w.max(lo - v).max(v - hi);
                    }
                }
            };
            worst(
                &mut count.violation_position,
                &t.position_bounds,
                &tr.virtual_state,
            );
            worst(
                &mut count.violation_velocity,
                &t.velocity_bounds,
                &tr.virtual_rate,
            );
            count.bound_active += u64::from(tr.bound_active);
        }
        self.late.add(meta, r, &self.errors);
        self.last.get_or_insert_with(LastTick::default).set(r);
        self.limits.add(meta, r);
        self.chatter.add(r);
        self.tick_times.add(r.tick_us);
        self.qp_fallbacks += u64::from(matches!(r.qp, QpStatus::Failed { .. }));
        self.qp_clarabel += u64::from(matches!(r.qp, QpStatus::Solved { .. }));
        self.hand.add(r);
        if !r.contacts.is_empty() {
            self.contact_ticks += 1;
            self.first_contact_s.get_or_insert(r.time);
        }
        for c in &r.contacts {
            match self
                .contact_pairs
                .iter_mut()
                .find(|p| p.body == c.0 && p.object == c.1)
            {
                Some(pair) => {
                    pair.ticks += 1;
                    pair.last_s = r.time;
                }
                None => self.contact_pairs.push(ContactPair {
                    body: c.0.clone(),
                    object: c.1.clone(),
                    first_s: r.time,
                    last_s: r.time,
                    ticks: 1,
                    duration_s: 0.0,
                }),
            }
        }
    }

    /// The summary of the ticks added.
    pub fn finish(
        &self,
        meta: &RunMeta,
        wall_time_s: f64,
        physics: PhysicsRun,
        stopped: Option<String>,
    ) -> Summary {
        let ticks = self.ticks;
        let n = ticks.max(1) as f64;
        let late = self.late.window();
        let mut tasks = Vec::new();
        for (i, (t, count)) in meta.tasks.iter().zip(&self.tasks).enumerate() {
            let tracking: Vec<Tracking> = count
                .groups
                .iter()
                .enumerate()
                .map(|(g, group)| {
                    let unit = if group.rate {
                        rate_unit(group.unit)
                    } else {
                        group.unit
                    };
                    let late_virtual = late.error_sums[i][g] / late.ticks.max(1) as f64;
                    let large_error_threshold = causes::threshold(unit);
                    Tracking {
                        axes: group.idx.iter().map(|k| t.axes[*k].clone()).collect(),
                        unit,
                        velocity: group.rate,
                        rms_virtual: (group.sum_sq[0] / n).sqrt(),
                        rms_physical: (group.sum_sq[1] / n).sqrt(),
                        final_virtual: group.last[0],
                        final_physical: group.last[1],
                        max_virtual: group.max[0],
                        max_physical: group.max[1],
                        late_virtual,
                        large_error_threshold,
                        large: large_error_threshold.is_some_and(|th| late_virtual > th),
                    }
                })
                .collect();
            let causes = if tracking.iter().any(|g| g.large) {
                causes::causes(meta, &late, self.last.as_ref(), i)
            } else {
                Vec::new()
            };
            tasks.push(TaskSummary {
                name: t.name.clone(),
                kind: t.kind.as_str().to_string(),
                priority: t.rank,
                tracking,
                max_bound_violation_position: count.violation_position,
                max_bound_violation_velocity: count.violation_velocity,
                bound_active_ticks: count.bound_active,
                causes,
                force_band: self.hand.band(i),
            });
        }
        let joint_limits = self.limits.finish();
        let mut contact_pairs = self.contact_pairs.clone();
        for p in &mut contact_pairs {
            p.duration_s = p.ticks as f64 * meta.dt;
        }
        let sim_time_s = ticks as f64 * meta.dt;
        Summary {
            spec: meta.spec.clone(),
            model: meta.model.clone(),
            scene: meta.scene.clone(),
            objective: meta.objective.to_string(),
            ticks,
            dt_s: meta.dt,
            physics_timestep_s: meta.physics_timestep,
            substeps: meta.substeps,
            physics_steps: physics.steps,
            physics_time_s: physics.time_s,
            sim_time_s,
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 {
                sim_time_s / wall_time_s
            } else {
                0.0
            },
            tick_median_us: self.tick_times.quantile(0.5),
            tick_p99_us: self.tick_times.quantile(0.99),
            tick_max_us: self.tick_times.quantile(1.0),
            step_median_us: self.step_times.quantile(0.5),
            step_p99_us: self.step_times.quantile(0.99),
            step_max_us: self.step_times.quantile(1.0),
            qp_fallbacks: self.qp_fallbacks,
            qp_clarabel: self.qp_clarabel,
            max_limit_violation_virtual: joint_limits.virtual_robot.position_excess.value,
            max_limit_violation_physical: joint_limits.physical.position_excess.value,
            max_limit_violation_physical_joint: joint_limits
                .physical
                .position_excess
                .joint
                .clone()
                .unwrap_or_default(),
            joint_limits,
            chatter: self.chatter.finish(meta),
            late_from_s: late.first_time,
            tasks,
            contact_ticks: self.contact_ticks,
            first_contact_s: self.first_contact_s,
            contacts: contact_pairs
                .iter()
                .map(|p| (p.body.clone(), p.object.clone()))
                .collect(),
            contact_pairs,
            hand_contact: self.hand.hand(),
            stopped,
        }
    }
}
