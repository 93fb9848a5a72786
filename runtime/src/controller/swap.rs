//! [`Controller::swap_plan`]: a new plan, the old state.

use nalgebra::UnitQuaternion;

use super::{Controller, ControllerError};
use crate::robot::RobotState;
use crate::task::{Snapshot, Task};

impl Controller {
    /// Swaps in the plan of `next` (its tasks, references, gains, bounds, priority matrix) and
    /// keeps this controller's state: time, the virtual robot's q and q̇, the frames and their
    /// orientation origins, the QP's warm active set and solver (when the new QP has the same
    /// shape) and the coupled solve's workspace. `reuse[i] = Some(j)` keeps this controller's task
    /// `j` (its object, its reference with a DMP-MPC's warm plan, its [`Task::id`]) as the new
    /// task `i`: the caller has checked that the two are the same task. The other new tasks'
    /// references are started again from the carried state (an `init` source holds the task
    /// where the virtual robot is now). Takes effect at the next tick.
    pub fn swap_plan(
        &mut self,
        next: Controller,
        reuse: &[Option<usize>],
    ) -> Result<(), ControllerError> {
        self.swap_plan_fading(next, reuse, &[], 0)
    }

    /// [`swap_plan`](Controller::swap_plan), and a new task `i` that is not kept but replaces
    /// this controller's task `fade_from[i] = Some(j)` (the same type, frame and axes, with
    /// other gains or another source: the caller checks) fades in over `ticks` ticks: its
    /// task-space command is `(1 − s)·v_j + s·v_i` with `s` rising linearly from 0 to 1, where
    /// `v_j` is task `j`'s command (its reference running on) on the same task state. So a
    /// change of gains or source does not step the command. `fade_from` is empty or one entry
    /// per new task; with `ticks = 0` nothing fades. A kept task keeps its own fade.
    pub fn swap_plan_fading(
        &mut self,
        mut next: Controller,
        reuse: &[Option<usize>],
        fade_from: &[Option<usize>],
        ticks: u64,
    ) -> Result<(), ControllerError> {
        let setup = |s: String| Err(ControllerError::Setup(s));
        if next.n != self.n || next.config.dt != self.config.dt {
            return setup(format!(
                "the new plan drives {} joints at Δt = {} s, this one {} at {} s",
                next.n, next.config.dt, self.n, self.config.dt
            ));
        }
        if next.frames.len() != self.frames.len()
            || next
                .frames
                .iter()
                .zip(&self.frames)
                .any(|(a, b)| a.name != b.name)
        {
            return setup("the new plan has other frames".into());
        }
        if reuse.len() != next.tasks.len() {
            return setup(format!(
                "{} reuse entries for {} tasks",
                reuse.len(),
                next.tasks.len()
            ));
        }
        let mut taken = vec![false; self.tasks.len()];
        for (i, r) in reuse.iter().enumerate() {
            let Some(j) = *r else { continue };
            let (Some(old), new) = (self.tasks.get(j), &next.tasks[i]) else {
                return setup(format!("reuse of task {j}: there are {}", self.tasks.len()));
            };
            let bounded = |t: &Task| (t.bounds.position.is_some(), t.bounds.velocity.is_some());
            if std::mem::replace(&mut taken[j], true)
                || old.full_dim(self.n) != new.full_dim(self.n)
                || old.axes.dim() != new.axes.dim()
                || bounded(old) != bounded(new)
            {
                return setup(format!(
                    "task `{}` cannot be kept as `{}`",
                    old.name, new.name
                ));
            }
        }
        if !fade_from.is_empty() && fade_from.len() != next.tasks.len() {
            return setup(format!(
                "{} fade entries for {} tasks",
                fade_from.len(),
                next.tasks.len()
            ));
        }
        // The plan: the kept task objects move into the new controller, with their fades.
        let mut old: Vec<Option<Task>> = std::mem::take(&mut self.tasks)
            .into_iter()
            .map(Some)
            .collect();
        let mut kept = vec![false; next.tasks.len()];
        for (i, r) in reuse.iter().enumerate() {
            if let Some(j) = *r
                && let Some(task) = old[j].take()
            {
                next.tasks[i] = task;
                next.fades[i] = self.fades.get_mut(j).and_then(Option::take);
                kept[i] = true;
            }
        }
        // Replaced tasks fade into their successors.
        for (i, from) in fade_from.iter().enumerate() {
            let (Some(j), false, true) = (*from, kept[i], ticks > 0) else {
                continue;
            };
            let new = &next.tasks[i];
            let fits = old.get(j).and_then(Option::as_ref).is_some_and(|o| {
                o.full_dim(self.n) == new.full_dim(self.n)
                    && o.axes == new.axes
                    && o.model.frame() == new.model.frame()
                    && o.model.name() == new.model.name()
            });
            if let (true, Some(task)) = (fits, old.get_mut(j).and_then(Option::take)) {
                let full = task.full_dim(self.n);
                next.fades[i] = Some(super::Fade {
                    old: task,
                    sample: crate::reference::RefSample::zeros(full),
                    ticks,
                    done: 0,
                });
            }
        }
        // The state.
        std::mem::swap(&mut next.output.q, &mut self.output.q);
        std::mem::swap(&mut next.output.qd, &mut self.output.qd);
        std::mem::swap(&mut next.qd_prev, &mut self.qd_prev);
        next.output.time = self.output.time;
        next.output.qp = self.output.qp;
        std::mem::swap(&mut next.virtual_frames, &mut self.virtual_frames);
        std::mem::swap(&mut next.physical_frames, &mut self.physical_frames);
        std::mem::swap(&mut next.coupled, &mut self.coupled);
        if next.qp.same_shape(&self.qp) {
            std::mem::swap(&mut next.qp, &mut self.qp);
        }
        if next.qp_q.same_shape(&self.qp_q) {
            std::mem::swap(&mut next.qp_q, &mut self.qp_q);
        }
        for ((i, r), diag) in reuse.iter().enumerate().zip(&mut next.output.tasks) {
            if let Some(old) = r.and_then(|j| self.output.tasks.get(j)) {
                diag.clone_from(old);
            }
            debug_assert!(kept[i] == r.is_some());
        }
        // New tasks start from where the virtual robot is now, on the carried frame origins.
        if kept.iter().any(|k| !k) {
            let q = next.output.q.clone();
            for (frame, state) in next.frames.iter().zip(&mut next.virtual_frames) {
                if let Ok(pose) = frame.kinematics.pose_and_jacobian(&q, &mut state.jacobian) {
                    state.pose = pose;
                }
                state.update_derived(&next.qd_prev);
            }
            let physical = RobotState {
                time: next.output.time,
                q: q.clone(),
                qd: next.qd_prev.clone(),
                wrench: None,
            };
            for ((task, buf), _) in next
                .tasks
                .iter_mut()
                .zip(&mut next.buffers)
                .zip(&kept)
                .filter(|(_, k)| !**k)
            {
                let snapshot = Snapshot {
                    dt: next.config.dt,
                    time: next.output.time,
                    q: &q,
                    qd: &next.qd_prev,
                    frames: &next.virtual_frames,
                    physical: &physical,
                    physical_frames: &next.physical_frames,
                };
                task.model.state(&snapshot, &mut buf.xi, &mut buf.xi_dot);
                let q0_frame: Option<UnitQuaternion<f64>> = task
                    .model
                    .frame()
                    .map(|f| next.virtual_frames[f].orientation0);
                task.reference.start(&buf.xi, q0_frame.as_ref());
            }
        }
        *self = next;
        Ok(())
    }
}
