//! The summary of a run (`--summary text|json`): the objective; per task and unit, the RMS,
//! final and late tracking error of the virtual and the physical robot, and the likely causes of
//! an error that stays large (`causes.rs`); the worst joint-limit excesses of both robots
//! (`limits.rs`); chattering of the command (`chatter.rs`); bound violations; QP fallbacks; tick
//! times; the real-time factor; contacts. They are streamed ([`stream::Summarizer`]): a run's
//! memory does not grow with its length.

pub mod causes;
pub mod chatter;
pub mod contact;
pub mod late;
pub mod limits;
pub mod stream;
#[cfg(test)]
mod tests;

use serde::Serialize;

use causes::Cause;
use chatter::Chatter;
use contact::{ForceBand, HandContact};
use limits::{JointLimits, Worst};
pub use stream::Summarizer;

/// Tracking of one group of a task's axes that share a unit (a pose task has a position group
/// in m and an orientation group in rad).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Tracking {
    /// The axes.
    pub axes: Vec<String>,
    /// The unit of the errors: the axes' unit, or its rate for a velocity-controlled task.
    pub unit: &'static str,
    /// Whether the errors are of the velocity (a velocity-controlled task, K = 0).
    pub velocity: bool,
    /// RMS over the run of ‖reference − virtual‖ on these axes.
    pub rms_virtual: f64,
    /// RMS of ‖reference − physical‖.
    pub rms_physical: f64,
    /// ‖reference − virtual‖ at the last tick.
    pub final_virtual: f64,
    /// ‖reference − physical‖ at the last tick.
    pub final_physical: f64,
    /// Largest ‖reference − virtual‖.
    pub max_virtual: f64,
    /// Largest ‖reference − physical‖.
    pub max_physical: f64,
    /// Mean ‖reference − virtual‖ over the late ticks (the last 10 % of the run).
    pub late_virtual: f64,
    /// The late error above which it is large, in `unit` (`None`: no threshold for the unit).
    pub large_error_threshold: Option<f64>,
    /// Whether the late error is over the threshold (then the task's `causes` say why).
    pub large: bool,
}

/// One task's summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TaskSummary {
    /// The task.
    pub name: String,
    /// Its type.
    pub kind: String,
    /// Its rank (1 = highest).
    pub priority: usize,
    /// Per unit group.
    pub tracking: Vec<Tracking>,
    /// Largest violation of its `bound position` by the virtual robot (0 when held), m.
    pub max_bound_violation_position: f64,
    /// Largest violation of its `bound velocity` by the virtual robot, m/s.
    pub max_bound_violation_velocity: f64,
    /// Ticks with one of its bounds active.
    pub bound_active_ticks: u64,
    /// When one of its tracking groups is `large`: the likely causes, in the order checked
    /// (joint limits, its bounds, tasks above it or a singular posture, out of reach), each with
    /// its evidence. Empty otherwise.
    pub causes: Vec<Cause>,
    /// A force task's force after the hand's first contact has settled ([`contact`]): `None`
    /// for other tasks, a robot that reports no contact force, or no contact.
    pub force_band: Option<ForceBand>,
}

/// The run's summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// The `.task` file.
    pub spec: String,
    /// The physical model.
    pub model: String,
    /// The scene.
    pub scene: String,
    /// How the tasks composed into one command: `coupled`, `thesis` or `projected`.
    pub objective: String,
    /// Control ticks run.
    pub ticks: u64,
    /// Control period, s.
    pub dt_s: f64,
    /// The physical robot's step (MuJoCo's timestep), s.
    pub physics_timestep_s: f64,
    /// Physical robot steps per control tick.
    pub substeps: usize,
    /// Physical robot steps taken.
    pub physics_steps: u64,
    /// Time on the physical robot's clock over the run, s.
    pub physics_time_s: f64,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall time of the whole loop, s.
    pub wall_time_s: f64,
    /// Simulated over wall time.
    pub real_time_factor: f64,
    /// Median controller tick, µs.
    pub tick_median_us: f64,
    /// 99th percentile controller tick, µs.
    pub tick_p99_us: f64,
    /// Longest controller tick, µs.
    pub tick_max_us: f64,
    /// Median wall time of one step of the whole loop, µs: the runner's step (the sensor, the
    /// controller tick, the record, the command, the physics steps), then the summary, the log,
    /// the pictures and the progress line. Over the control period, the loop could not keep
    /// up with a real robot at that tick.
    pub step_median_us: f64,
    /// 99th percentile of the loop's step, µs.
    pub step_p99_us: f64,
    /// Longest step of the loop, µs.
    pub step_max_us: f64,
    /// Ticks whose command was the safe hold (QP failed, non-finite data).
    pub qp_fallbacks: u64,
    /// Ticks solved by clarabel (neither the unconstrained shortcut nor the active set).
    pub qp_clarabel: u64,
    /// Largest virtual joint-limit violation (0 when every limit held), m or rad (the same as
    /// `joint_limits.virtual.position_excess.value`).
    pub max_limit_violation_virtual: f64,
    /// Largest physical joint-limit violation, m or rad.
    pub max_limit_violation_physical: f64,
    /// The joint of the largest physical violation.
    pub max_limit_violation_physical_joint: String,
    /// The worst position, velocity and acceleration excess of the virtual and the physical
    /// robot, with the joint and the time.
    pub joint_limits: JointLimits,
    /// Per joint, the sign flips of the commanded velocity, and whether it chatters.
    pub chatter: Chatter,
    /// Where the late ticks (what `late_virtual` and the causes are judged on) start, s.
    pub late_from_s: f64,
    /// Per task, in declaration order.
    pub tasks: Vec<TaskSummary>,
    /// Ticks at which the physical robot touched the scene (floor, table, cubes).
    pub contact_ticks: u64,
    /// When it first did, s.
    pub first_contact_s: Option<f64>,
    /// Every (robot body, object) pair that touched, in order of first contact.
    pub contacts: Vec<(String, String)>,
    /// The same pairs with their timing.
    pub contact_pairs: Vec<ContactPair>,
    /// The hand's contact from MuJoCo's contact solver: when it first touched and whether it
    /// stayed (`None` for the kinematic robot).
    pub hand_contact: Option<HandContact>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

fn rate_unit(unit: &str) -> &'static str {
    match unit {
        "m" => "m/s",
        "rad" => "rad/s",
        "N" => "N/s",
        "Nm" => "Nm/s",
        _ => "1/s",
    }
}

/// One (robot body, object) pair that touched during a run, and when.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ContactPair {
    /// The robot's body (link).
    pub body: String,
    /// The object (floor, table, a cube).
    pub object: String,
    /// When they first touched, s.
    pub first_s: f64,
    /// When they last touched, s.
    pub last_s: f64,
    /// Ticks at which they touched.
    pub ticks: u64,
    /// Those ticks as time, s.
    pub duration_s: f64,
}

/// What the physical robot did over a run, as the loop counted it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhysicsRun {
    /// Steps taken.
    pub steps: u64,
    /// Time on its clock, s.
    pub time_s: f64,
}

/// Summarizes the rows of a run (all of them at hand: its late window is exact).
#[cfg(test)]
pub fn summarize(
    meta: &super::record::RunMeta,
    rows: &[super::record::TickRow],
    wall_time_s: f64,
    physics: PhysicsRun,
    stopped: Option<String>,
) -> Summary {
    let mut s = Summarizer::new(meta, Some(rows.len() as u64));
    for r in rows {
        s.add(meta, r);
    }
    s.finish(meta, wall_time_s, physics, stopped)
}

/// The summary as text: a header, the joint-limit excesses, a chattering line (only when a
/// joint chatters), one line per task and unit group, and under a task whose error stays large
/// one line per likely cause.
pub fn text(s: &Summary) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "taskc run: {} on {} ({} scene): {} ticks, {:.3} s simulated in {:.3} s wall ({:.1}x real time)",
        s.spec, s.model, s.scene, s.ticks, s.sim_time_s, s.wall_time_s, s.real_time_factor
    );
    let _ = writeln!(
        out,
        "  objective {}; physics {} step{} of {:.3} ms per tick; tick median {:.1} us, p99 {:.1} us, max {:.0} us; loop step max {:.0} us; QP fallbacks {}, clarabel ticks {}",
        s.objective,
        s.substeps,
        if s.substeps == 1 { "" } else { "s" },
        s.physics_timestep_s * 1e3,
        s.tick_median_us,
        s.tick_p99_us,
        s.tick_max_us,
        s.step_max_us,
        s.qp_fallbacks,
        s.qp_clarabel
    );
    limits_text(&mut out, &s.joint_limits);
    let chattering: Vec<String> = s
        .chatter
        .chattering()
        .map(|j| format!("{} {} ({:.0}/s)", j.joint, j.flips, j.peak_flips_per_s))
        .collect();
    if !chattering.is_empty() {
        let _ = writeln!(
            out,
            "  chattering: the commanded velocity changes sign more than {:.0} times a second; flips (busiest second): {}",
            s.chatter.threshold_flips_per_s,
            chattering.join(", ")
        );
    }
    for t in &s.tasks {
        for g in &t.tracking {
            let _ = writeln!(
                out,
                "  [{}] {:<12} {:<22} {:<10} RMS virtual {:.2e} physical {:.2e}  final virtual {:.2e} physical {:.2e} {}",
                t.priority,
                t.name,
                t.kind,
                g.axes.join(" "),
                g.rms_virtual,
                g.rms_physical,
                g.final_virtual,
                g.final_physical,
                g.unit
            );
        }
        if t.max_bound_violation_position > 0.0 || t.max_bound_violation_velocity > 0.0 {
            let _ = writeln!(
                out,
                "      bounds violated by up to {:.2e} m, {:.2e} m/s",
                t.max_bound_violation_position, t.max_bound_violation_velocity
            );
        }
        let large: Vec<String> = t
            .tracking
            .iter()
            .filter(|g| g.large)
            .map(|g| {
                format!(
                    "{} {:.2e} {u} (over {:.2e} {u})",
                    g.axes.join(" "),
                    g.late_virtual,
                    g.large_error_threshold.unwrap_or(0.0),
                    u = g.unit
                )
            })
            .collect();
        if !large.is_empty() {
            let _ = writeln!(
                out,
                "      error stays large from {:.3} s: {}; {}",
                s.late_from_s,
                large.join(", "),
                if t.causes.is_empty() {
                    "no cause found among joint limits, its bounds, tasks above it, reach"
                } else {
                    "likely causes:"
                }
            );
            for c in &t.causes {
                let _ = writeln!(out, "        - {}", causes::describe(c));
            }
        }
        if let Some(b) = &t.force_band {
            let solver = match (b.solver_rms_n, b.solver_peak_n, b.solver_within_percent) {
                (Some(rms), Some(peak), Some(within)) => format!(
                    "; contact solver: RMS {rms:.3} N, peak {peak:.3} N, within {within:.1} %"
                ),
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "      force from {:.3} s (first contact + {} s): RMS error {:.3} N, peak {:.3} N, within ±{} N {:.1} %{solver}",
                b.from_s,
                contact::SETTLE_S,
                b.rms_n,
                b.peak_n,
                b.band_n,
                b.within_percent
            );
        }
    }
    if let Some(first) = s.first_contact_s {
        let pairs: Vec<String> = s.contacts.iter().map(|(r, o)| format!("{r}/{o}")).collect();
        let _ = writeln!(
            out,
            "  contact with the scene: {} ticks ({:.3} s) from {first:.3} s: {}",
            s.contact_ticks,
            s.contact_ticks as f64 * s.dt_s,
            pairs.join(", ")
        );
    }
    if let Some(h) = &s.hand_contact
        && let Some(first) = h.first_s
    {
        let lost = match h.first_lost_s {
            Some(at) => format!(
                "lost in {} ticks after it (first at {at:.3} s, longest gap {} ticks)",
                h.lost_ticks, h.longest_gap_ticks
            ),
            None => "never lost after it".to_string(),
        };
        let _ = writeln!(
            out,
            "  hand contact (MuJoCo's contact solver): first at {first:.3} s, {lost}"
        );
    }
    if let Some(why) = &s.stopped {
        let _ = writeln!(out, "  stopped early: {why}");
    }
    out
}

/// The joint-limit lines: the worst position, velocity and acceleration excess of each robot.
fn limits_text(out: &mut String, l: &JointLimits) {
    use std::fmt::Write as _;
    fn worst(w: &Worst) -> String {
        match (&w.joint, &w.unit, w.time_s) {
            (Some(j), Some(u), Some(t)) => format!("{:.2e} {u} ({j} at {t:.3} s)", w.value),
            _ => "0".to_string(),
        }
    }
    let (v, p) = (&l.virtual_robot, &l.physical);
    let _ = writeln!(out, "  joint limits, worst excess: virtual | physical");
    let _ = writeln!(
        out,
        "    position      {:<44} | {}",
        worst(&v.position_excess),
        worst(&p.position_excess)
    );
    let _ = writeln!(
        out,
        "    velocity      {:<44} | {}",
        worst(&v.velocity_excess),
        worst(&p.velocity_excess)
    );
    if let (Some(va), Some(pa)) = (&v.acceleration_excess, &p.acceleration_excess) {
        let _ = writeln!(out, "    acceleration  {:<44} | {}", worst(va), worst(pa));
    }
    if let (Some(va), Some(pa)) = (&v.acceleration_peak, &p.acceleration_peak) {
        let _ = writeln!(
            out,
            "    peak acceleration of the joints without a limit in the model: {} | {}",
            worst(va),
            worst(pa)
        );
    }
}
