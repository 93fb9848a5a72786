//! The runner's typed records: one per tick ([`TickRecord`], its tasks' [`TaskRecord`]) and what
//! a run measured ([`RunStats`]).

use super::RunError;
use crate::controller::Event;
use crate::qp::QpStatus;
use crate::tick_times::TickTimes;

/// A frame's pose at one tick: position (m) and unit quaternion w, x, y, z (world frame).
pub type FramePose = [f64; 7];

/// One task at one tick; every vector has one entry per selected axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskRecord {
    /// The reference Fᵀ·ξ_r.
    pub reference: Vec<f64>,
    /// The virtual robot's task state Fᵀ·ξ_v.
    pub virtual_state: Vec<f64>,
    /// The physical robot's task state Fᵀ·ξ_p; for an indirect force, the wrist F/T sensor's
    /// force (world axes) less its value at the first tick ([`crate::wrench`]).
    pub physical_state: Vec<f64>,
    /// The reference rate Fᵀ·ξ̇_r.
    pub reference_rate: Vec<f64>,
    /// The virtual task velocity this tick commands, J̃·q̇_cmd (what the QP's bounds hold).
    pub virtual_rate: Vec<f64>,
    /// The physical task velocity Fᵀ·ξ̇_p; for a force task, its physical value differenced over
    /// the tick, (f_k − f_{k−1})/Δt (0 at the first tick): the controller's own physical rate of
    /// a force is no measurement (an indirect force's is 0 by definition).
    pub physical_rate: Vec<f64>,
    /// Whether one of the task's Cartesian bounds is active.
    pub bound_active: bool,
    /// Directions of the task the projector kept (below the task's dimension when tasks above
    /// it, or a singular posture, took the others).
    pub rank: usize,
}

/// One control tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickRecord {
    /// Controller time at the start of the tick, s.
    pub time: f64,
    /// Per task, in hierarchy (declaration) order.
    pub tasks: Vec<TaskRecord>,
    /// Virtual joint positions at the start of the tick (the previous tick's command), where
    /// the tick's virtual frames and task states are.
    pub q_virtual: Vec<f64>,
    /// Physical joint positions.
    pub q_physical: Vec<f64>,
    /// Virtual joint velocities: the commanded q̇.
    pub qd_virtual: Vec<f64>,
    /// Physical joint velocities.
    pub qd_physical: Vec<f64>,
    /// Per joint: whether its limit row (Eq. 2.54) is active.
    pub limit_active: Vec<bool>,
    /// How the QP was solved.
    pub qp: QpStatus,
    /// What happened at the tick (empty when all went well).
    pub events: Vec<Event>,
    /// Wall time of the controller tick, µs.
    pub tick_us: f64,
    /// The physical robot's contacts with the scene at the tick's state: (robot body, object).
    pub contacts: Vec<(String, String)>,
    /// The virtual robot's frames (in the controller's frame order).
    pub virtual_frames: Vec<FramePose>,
    /// The physical robot's frames.
    pub physical_frames: Vec<FramePose>,
    /// The wrist wrench in the world frame less the first tick's, when a task shows it.
    pub wrench: Option<[f64; 6]>,
    /// The external wrench on the hand the F/T signal path estimated this tick (world frame,
    /// `[fx fy fz τx τy τz]`), when the run has one ([`Runner::set_ft`](super::Runner::set_ft)).
    pub external: Option<[f64; 6]>,
    /// The force the scene exerted on the hand at the tick's state, world frame, N, from the
    /// simulator's contact solver
    /// ([`PhysicalRobot::hand_contact_force`](crate::PhysicalRobot::hand_contact_force)):
    /// independent of the F/T sensor.
    pub contact_force: Option<[f64; 3]>,
}

impl Default for TickRecord {
    fn default() -> Self {
        TickRecord {
            time: 0.0,
            tasks: Vec::new(),
            q_virtual: Vec::new(),
            q_physical: Vec::new(),
            qd_virtual: Vec::new(),
            qd_physical: Vec::new(),
            limit_active: Vec::new(),
            qp: QpStatus::Unconstrained,
            events: Vec::new(),
            tick_us: 0.0,
            contacts: Vec::new(),
            virtual_frames: Vec::new(),
            physical_frames: Vec::new(),
            wrench: None,
            external: None,
            contact_force: None,
        }
    }
}

impl TickRecord {
    /// Whether the tick ended in the safe hold (QP failed, non-finite data, projector error).
    pub fn fell_back(&self) -> bool {
        self.events.iter().any(|e| {
            matches!(
                e,
                Event::QpFailed(_) | Event::NonFinite | Event::ProjectorFailed
            )
        })
    }
}

/// What a run measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunStats {
    /// Control ticks recorded.
    pub ticks: u64,
    /// The physical robot's clock over the run, s.
    pub sim_time: f64,
    /// Wall time, s.
    pub wall_time: f64,
    /// Physics steps taken.
    pub physics_steps: u64,
    /// Wall time of each controller tick alone, µs, as a fixed-size histogram (its quantiles
    /// are within 0.5 % of the exact ones: [`TickTimes`]).
    pub tick_times: TickTimes,
    /// Ticks that ended in the safe hold (QP failed, non-finite data, projector error).
    pub fallbacks: u64,
    /// Why the run stopped early, if it did.
    pub stopped: Option<RunError>,
}

impl RunStats {
    /// Simulated over wall time.
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_time > 0.0 {
            self.sim_time / self.wall_time
        } else {
            f64::INFINITY
        }
    }

    /// The p-quantile (0..=1) of the tick times, µs (within 0.5 % of the exact one).
    pub fn tick_quantile(&self, p: f64) -> f64 {
        self.tick_times.quantile(p)
    }
}

/// The p-quantile (0..=1, clamped) of `values`: the sorted value nearest rank `(n − 1)·p`;
/// 0 when there is none.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut v = values.to_vec();
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize]
}
