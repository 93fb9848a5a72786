//! The control loop (thesis 1.2, Alg. 3), the one every caller runs: `taskc run`, the tests, the
//! benches and, later, the REPL and kinesthetic teaching.
//!
//! A [`Runner`] owns the controller, the physical robot, the phase clock of the plan's DMPs, the
//! physics substeps per tick, the wrist wrench's tare and the stop rules. [`Runner::step`] is one
//! tick: the controller's tick on the robot's state, the position command, the physics substeps;
//! it returns a typed [`TickRecord`]. [`Runner::run`] loops `step` until the duration is reached
//! or a run-time error stops it (after that tick is recorded), showing every record to an
//! observer. Between two steps the caller may read the robot (its F/T sensor) and swap the plan
//! ([`Runner::swap_plan`]).
//!
//! The phase clock is the runner's state: a swap carries it over, and applies the new plan's
//! `run { phase … }` settings to it at the current phase. The runner steps it once per tick,
//! before the controller's tick, so the phase runs on whatever the plan (a plan without DMPs
//! too), and the duration law sees the tracking errors every DMP task reported at the last
//! tick. (A controller ticked without a runner still steps it from its first DMP source,
//! [`crate::reference`].)
//!
//! The wrench slot of the plan's `ft_sensor` sources ([`SharedWrench`]) is state too: a swap
//! keeps it. When a task of the plan reads it, the runner writes the external wrench estimate
//! into it each tick before the controller's tick
//! ([`crate::wrench::external_wrench_estimate`]); a swap to a plan
//! without such a task zeroes it (a task fading out sees no push).

use std::ops::ControlFlow;
use std::time::Instant;

use taskc_lang::{Diagnostic, ir};
use thiserror::Error;

use crate::controller::{Controller, ControllerError, Event};
use crate::ft::{FtError, FtPipeline, FtSettings};
use crate::kernels::copy_vec;
use crate::reference::SharedWrench;
use crate::reference::{ClockSettings, SharedClock, lock};
use crate::robot::{PhysicalRobot, RobotError, RobotState};
use crate::synth::{Inputs, Running, Synthesized, TaskInputs, synthesize_running};
use crate::task::FrameState;
use crate::wrench::MeasuredWrench;

pub mod blend;
mod record;
mod wrench_slot;
pub use blend::{BlendedSwap, fade_in_matrix, fade_out_matrix};
pub use record::{FramePose, RunStats, TaskRecord, TickRecord, quantile};

/// Why a run stopped early.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RunError {
    /// The controller refused the robot's state.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
    /// The robot refused a command or became unstable.
    #[error("robot: {0}")]
    Robot(#[from] RobotError),
    /// A task's value was not a number: the controller held the robot.
    #[error("{}", match task {
        Some(t) => format!("task `{t}` has a value that is not a number (its reference, state or desired velocity); the robot was held"),
        None => "a value in the controller is not a number; the robot was held".to_string(),
    })]
    NonFinite {
        /// The first task whose reference, state or desired velocity is not finite.
        task: Option<String>,
    },
    /// The control period is not a whole number of robot timesteps.
    #[error(
        "the control period {control} s is not a whole multiple of the robot's timestep {robot} s"
    )]
    Rates {
        /// Control period, s.
        control: f64,
        /// Robot timestep, s.
        robot: f64,
    },
}

/// The control loop around one controller and one physical robot.
#[derive(Debug)]
pub struct Runner<R> {
    controller: Controller,
    robot: R,
    /// The robot's state of the tick, copied into buffers kept from tick to tick.
    state_buf: RobotState,
    /// The phase clock of the plan's DMPs (state: a swap keeps it).
    clock: Option<SharedClock>,
    /// The settings the clock runs under, when the plan came from a program (a swap applies a
    /// changed setting).
    clock_settings: Option<ClockSettings>,
    /// The IR of the plan's tasks, when it came from a program (for swaps and the wrench).
    plan: Vec<ir::Task>,
    /// Per task of `plan`: the DMPs and object positions it was built from (for swaps).
    plan_inputs: Vec<TaskInputs>,
    wrench: MeasuredWrench,
    /// The slot the plan's `ft_sensor` sources read (state: a swap keeps it).
    wrench_slot: wrench_slot::WrenchSlot,
    /// Per task: whether it is a force task, and its physical value at the last tick (from
    /// which its physical rate is differenced).
    force_last: Vec<Option<Option<Vec<f64>>>>,
    substeps: usize,
    max_ticks: Option<u64>,
    ticks: u64,
    physics_steps: u64,
    stopped: Option<RunError>,
    /// A blended swap's priority matrix in motion ([`Runner::swap_plan_blended`]).
    blend: Option<blend::MatrixBlend>,
    /// A plan waiting for the running plan's leaving tasks to fade out.
    pending: Option<blend::Pending>,
    /// The wrist F/T signal path ([`Runner::set_ft`]), and the index of the sensor's frame.
    ft: Option<(FtPipeline, usize)>,
    /// The hand's contact force averaged over the last tick's physics steps (`None` before the
    /// first, or for a robot that reports none).
    contact_mean: Option<[f64; 3]>,
}

impl<R: PhysicalRobot> Runner<R> {
    /// A runner of `controller` on `robot`, whose timestep must divide the control period.
    pub fn new(controller: Controller, robot: R) -> Result<Self, RunError> {
        let dt = controller.dt();
        let ts = robot.timestep();
        let per_tick = (dt / ts).round();
        if per_tick < 1.0 || (per_tick * ts - dt).abs() > 1e-9 * dt.max(1.0) {
            return Err(RunError::Rates {
                control: dt,
                robot: ts,
            });
        }
        Ok(Runner {
            controller,
            robot,
            state_buf: RobotState::at_rest(&[]),
            clock: None,
            clock_settings: None,
            plan: Vec::new(),
            plan_inputs: Vec::new(),
            wrench: MeasuredWrench::default(),
            wrench_slot: wrench_slot::WrenchSlot::default(),
            force_last: Vec::new(),
            substeps: per_tick as usize,
            max_ticks: None,
            ticks: 0,
            physics_steps: 0,
            contact_mean: None,
            stopped: None,
            blend: None,
            pending: None,
            ft: None,
        })
    }

    /// A runner of a synthesized program: its controller, its phase clock, its tasks' IR (which
    /// indirect forces show the wrist F/T sensor), and its duration, if it gives one.
    pub fn from_synthesized(s: Synthesized, robot: R) -> Result<Self, RunError> {
        let Synthesized {
            controller,
            clock,
            wrench,
            duration,
            plan,
            plan_inputs,
            clock_settings,
            ..
        } = s;
        let mut runner = Runner::new(controller, robot)?;
        runner.wrench = MeasuredWrench::new(
            runner.controller.frames(),
            runner.controller.tasks(),
            &kinds(&plan),
        );
        runner.clock = Some(clock);
        runner.clock_settings = Some(clock_settings);
        runner.wrench_slot = wrench_slot::WrenchSlot::of_plan(wrench, &plan);
        runner.force_last = force_slots(&plan);
        runner.plan = plan;
        runner.plan_inputs = plan_inputs;
        if let Some(d) = duration {
            runner = runner.with_duration(d);
        }
        Ok(runner)
    }

    /// Stops [`run`](Runner::run) after `duration` seconds (rounded to whole ticks).
    pub fn with_duration(mut self, duration: f64) -> Self {
        self.max_ticks = Some((duration / self.controller.dt()).round().max(0.0) as u64);
        self
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// The controller, for changes between ticks.
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// The physical robot (its state, its F/T sensor).
    pub fn robot(&self) -> &R {
        &self.robot
    }

    /// The physical robot, for changes between ticks.
    pub fn robot_mut(&mut self) -> &mut R {
        &mut self.robot
    }

    /// Reads the wrist F/T sensor through `settings`' signal path from the next tick on
    /// ([`FtPipeline`]: the sensor model, the low-pass, and gravity and motion compensation or
    /// the tare): `ft_sensor` sources read its external wrench, `force.measured` tasks its
    /// compensated reading, and the record's wrench is the compensated one (untared). Without
    /// it the sensor is read as the robot gives it, tared at the first tick. A robot without a
    /// `wrist_ft` frame has nothing to read: the settings are checked and kept aside.
    pub fn set_ft(&mut self, settings: FtSettings) -> Result<(), FtError> {
        let n = self.controller.output().q.len();
        let pipeline = FtPipeline::new(settings, self.controller.dt(), n)?;
        let frame = self
            .controller
            .frames()
            .iter()
            .position(|f| f.name == crate::wrench::SENSOR_FRAME);
        self.ft = frame.map(|k| (pipeline, k));
        if self.ft.is_some() {
            self.wrench.untared();
        }
        Ok(())
    }

    /// The wrist F/T signal path, once [`set_ft`](Runner::set_ft) set one.
    pub fn ft(&self) -> Option<&FtPipeline> {
        self.ft.as_ref().map(|(p, _)| p)
    }

    /// The phase clock of the plan's DMPs, if the plan came from a program.
    pub fn clock(&self) -> Option<&SharedClock> {
        self.clock.as_ref()
    }

    /// The IR of the plan's tasks (empty for a controller built in code).
    pub fn plan(&self) -> &[ir::Task] {
        &self.plan
    }

    /// Physics steps per control tick.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Ticks recorded so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Physics steps taken so far.
    pub fn physics_steps(&self) -> u64 {
        self.physics_steps
    }

    /// Why the loop stopped, once a tick ended in a run-time error.
    pub fn stopped(&self) -> Option<&RunError> {
        self.stopped.as_ref()
    }

    /// Whether the duration is reached or a run-time error stopped the loop.
    pub fn done(&self) -> bool {
        self.stopped.is_some() || self.max_ticks.is_some_and(|m| self.ticks >= m)
    }

    /// The slot the plan's `ft_sensor` sources read the external wrench from, if the plan came
    /// from a program. A test or a teaching front end may write it between two steps when the
    /// plan reads no sensor; while it does, [`step`](Runner::step) overwrites it each tick.
    pub fn wrench_slot(&self) -> Option<&SharedWrench> {
        self.wrench_slot.slot()
    }

    /// What a new plan shares with this run (its phase clock and wrench slot), for
    /// [`crate::synth::synthesize_running`] on an editor's thread.
    pub fn running(&self) -> Running {
        Running {
            clock: self.clock.clone(),
            wrench: self.wrench_slot.slot().cloned(),
        }
    }

    /// The controller, the robot and the clock.
    pub fn into_parts(self) -> (Controller, R, Option<SharedClock>) {
        (self.controller, self.robot, self.clock)
    }

    /// Synthesizes `program` as the next plan of this run: its DMPs on this run's phase clock,
    /// its `ft_sensor` sources on this run's wrench slot, its references started at the virtual robot's current positions (`inputs.q0` is
    /// ignored). Then [`swap_plan`](Runner::swap_plan) it.
    pub fn synthesize_plan(
        &self,
        program: &ir::Program,
        inputs: &Inputs<'_>,
    ) -> Result<Synthesized, Vec<Diagnostic>> {
        let q = self.controller.output().q.clone();
        let inputs = Inputs { q0: &q, ..*inputs };
        synthesize_running(program, &inputs, self.running())
    }

    /// Swaps in the plan `next` between two ticks and keeps the run's state: time, the virtual
    /// robot's q and q̇, the frames' orientation origins, the phase clock, the QP's warm active
    /// set, the wrench's tare. A task of `next` with the name and the definition (ignoring
    /// where it is written and its own priority level) of a running task, built from the same
    /// DMP primitives and object positions ([`TaskInputs`]: a DMP file taught again behind the
    /// same text is a new task), keeps that task's object, with its reference (a DMP-MPC's warm
    /// plan) and [`Task::id`](crate::task::Task::id); the others start from the current state.
    /// Changed `run { phase … }` settings apply to the running clock at its current phase
    /// ([`PhaseClock::apply`](crate::reference::PhaseClock::apply)). Returns, per new task, the running task it
    /// kept. `next` must come from [`synthesize_plan`](Runner::synthesize_plan) (so its DMPs run
    /// on this run's clock); the loop's duration does not change.
    /// A blended swap under way ([`swap_plan_blended`](Runner::swap_plan_blended)) is dropped.
    pub fn swap_plan(&mut self, next: Synthesized) -> Result<Vec<Option<usize>>, RunError> {
        self.blend = None;
        self.pending = None;
        let reuse = self.reuse_of(&next);
        self.swap_with(next, &reuse, &[], 0)?;
        Ok(reuse)
    }

    /// Per task of `next`, the running task it keeps: the same task ([`same_task`]) built from
    /// the same inputs.
    fn reuse_of(&self, next: &Synthesized) -> Vec<Option<usize>> {
        next.plan
            .iter()
            .zip(&next.plan_inputs)
            .map(|(t, inputs)| {
                self.plan
                    .iter()
                    .zip(&self.plan_inputs)
                    .position(|(old, old_inputs)| same_task(old, t) && old_inputs == inputs)
            })
            .collect()
    }

    /// Swaps `next` in, keeping the running tasks `reuse` names and fading the ones `fade`
    /// names into their successors over `fade_ticks`.
    fn swap_with(
        &mut self,
        next: Synthesized,
        reuse: &[Option<usize>],
        fade: &[Option<usize>],
        fade_ticks: u64,
    ) -> Result<(), RunError> {
        let Synthesized {
            controller,
            clock,
            wrench,
            plan,
            plan_inputs,
            clock_settings,
            ..
        } = next;
        if let Some(own) = &self.clock
            && !std::sync::Arc::ptr_eq(own, &clock)
        {
            return Err(RunError::Controller(ControllerError::Setup(
                "the new plan runs on another phase clock; synthesize it with Runner::synthesize_plan"
                    .into(),
            )));
        }
        // The wrench slot is the run's: a new plan's admittance reads it.
        let next_reads = self.wrench_slot.check_swap(&wrench, &plan)?;
        self.controller
            .swap_plan_fading(controller, reuse, fade, fade_ticks)?;
        // The new plan's `run { phase … }` takes over the running clock, at its phase.
        if let Some(old) = self.clock_settings.replace(clock_settings)
            && old != clock_settings
        {
            lock(&clock).apply(&old, &clock_settings);
        }
        self.wrench.replan(
            self.controller.frames(),
            self.controller.tasks(),
            &kinds(&plan),
        );
        self.clock.get_or_insert(clock);
        self.wrench_slot.swap(wrench, next_reads);
        self.force_last = force_slots(&plan);
        self.plan = plan;
        self.plan_inputs = plan_inputs;
        Ok(())
    }

    /// One tick: the controller's tick on the robot's state, then the command and the physics
    /// substeps. `Err` when the controller refused the state (nothing recorded), or when an
    /// earlier tick stopped the loop. A tick that fails after the controller ran (a non-finite
    /// value: the robot is held and not commanded; a refused command; an unstable step) is
    /// recorded and returned, and the loop is stopped ([`stopped`](Runner::stopped)).
    pub fn step(&mut self) -> Result<TickRecord, RunError> {
        let mut record = TickRecord::default();
        self.step_into(&mut record)?;
        Ok(record)
    }

    /// [`step`](Runner::step) into a record the caller keeps from tick to tick: its vectors are
    /// refilled in place, so a loop that reuses one record allocates nothing per tick for it
    /// (what [`run`](Runner::run) does). On `Err` the record is left as it was or partly
    /// refilled, and nothing was recorded.
    pub fn step_into(&mut self, record: &mut TickRecord) -> Result<(), RunError> {
        if let Some(e) = &self.stopped {
            return Err(e.clone());
        }
        let mut state = std::mem::replace(&mut self.state_buf, RobotState::at_rest(&[]));
        let now = self.robot.state();
        state.time = now.time;
        copy_vec(&mut state.q, &now.q);
        copy_vec(&mut state.qd, &now.qd);
        state.wrench = now.wrench;
        self.step_from(state, record)
    }

    /// The body of [`step_into`](Runner::step_into) on the robot's state, copied (the copy goes
    /// back into `state_buf` for the next tick).
    fn step_from(
        &mut self,
        mut state: RobotState,
        record: &mut TickRecord,
    ) -> Result<(), RunError> {
        // The wrist sensor through its signal path: the controller's `force.measured` tasks see
        // the compensated reading, the `ft_sensor` sources the external wrench.
        let external = match &mut self.ft {
            Some((ft, k)) => {
                let estimate = self
                    .controller
                    .frames()
                    .get(*k)
                    .and_then(|f| ft.process(&state, f));
                state.wrench = estimate.map(|e| e.compensated);
                Some(estimate.map_or([0.0; 6], |e| e.external))
            }
            None => None,
        };
        let contacts = self.robot.scene_contacts();
        // Over the steps that led here (they may be several per tick), or at this state before
        // the first tick.
        let contact_force = self
            .contact_mean
            .take()
            .or_else(|| self.robot.hand_contact_force());
        // The record describes the instant the tick starts from: the virtual robot's position
        // before this tick's command, like the frames and task states the tick computes.
        copy_vec(&mut record.q_virtual, &self.controller.output().q);
        // The phase clock steps to the tick's time here, once, whatever the plan's sources: a
        // plan without DMPs (or with its DMP tasks disabled) does not stop the phase, and the
        // duration law sees every task's error of the last tick, whatever their order.
        if let Some(clock) = &self.clock {
            lock(clock).advance_to(self.controller.output().time);
        }
        // The admittance sources read the external wrench of this tick's state (the sensor
        // frame's orientation of the last tick's physical frames: one tick old).
        self.wrench_slot.write(
            &mut self.wrench,
            &state,
            self.controller.physical_frames(),
            external,
        );
        if let Err(e) = self.advance_blend() {
            self.stopped = Some(e.clone());
            self.state_buf = state;
            return Err(e);
        }
        let t0 = Instant::now();
        if let Err(e) = self.controller.tick(&state) {
            let e = RunError::from(e);
            self.stopped = Some(e.clone());
            self.state_buf = state;
            return Err(e);
        }
        let tick_us = t0.elapsed().as_secs_f64() * 1e6;
        let c = &self.controller;
        let out = c.output();
        let wrench = self.wrench.world_wrench(&state, c.physical_frames());
        let dt = c.dt();
        let force_last = &mut self.force_last;
        record.time = out.time - dt;
        record
            .tasks
            .resize_with(out.tasks.len(), TaskRecord::default);
        for (i, (d, r)) in out.tasks.iter().zip(&mut record.tasks).enumerate() {
            match self.wrench.of_task(i, wrench.as_ref()) {
                Some(v) => r.physical_state = v,
                None => copy_vec(&mut r.physical_state, &d.physical_state),
            }
            match force_last.get_mut(i) {
                Some(Some(last)) => {
                    r.physical_rate = match last.as_ref() {
                        Some(p) => r
                            .physical_state
                            .iter()
                            .zip(p)
                            .map(|(v, p)| (v - p) / dt)
                            .collect(),
                        None => vec![0.0; r.physical_state.len()],
                    };
                    *last = Some(r.physical_state.clone());
                }
                _ => copy_vec(&mut r.physical_rate, &d.physical_rate),
            }
            copy_vec(&mut r.reference, &d.reference);
            copy_vec(&mut r.virtual_state, &d.state);
            copy_vec(&mut r.reference_rate, &d.reference_rate);
            copy_vec(&mut r.virtual_rate, &d.achieved_velocity);
            r.bound_active = d.bound_active;
            r.rank = d.rank;
        }
        copy_vec(&mut record.q_physical, &state.q);
        copy_vec(&mut record.qd_virtual, &out.qd);
        copy_vec(&mut record.qd_physical, &state.qd);
        record.limit_active.clone_from(&out.joint_limit_active);
        record.qp = out.qp;
        record.events.clone_from(&out.events);
        record.tick_us = tick_us;
        record.contacts = contacts;
        record.virtual_frames.clear();
        record
            .virtual_frames
            .extend(c.virtual_frames().iter().map(pose_of));
        record.physical_frames.clear();
        record
            .physical_frames
            .extend(c.physical_frames().iter().map(pose_of));
        record.wrench = wrench;
        record.external = external;
        record.contact_force = contact_force;
        self.state_buf = state;
        self.ticks += 1;
        // A non-finite task value: the controller held the robot (its safe command); the loop
        // stops here, after recording this tick, and says which task.
        if out.events.contains(&Event::NonFinite) {
            let task = out.tasks.iter().find(|d| {
                d.reference
                    .iter()
                    .chain(&d.state)
                    .chain(&d.desired_velocity)
                    .any(|v| !v.is_finite())
            });
            self.stopped = Some(RunError::NonFinite {
                task: task.map(|d| d.name.clone()),
            });
            return Ok(());
        }
        if let Err(e) = self.robot.command_positions(&out.q) {
            self.stopped = Some(e.into());
            return Ok(());
        }
        let mut contact: Option<[f64; 3]> = None;
        let mut steps = 0.0;
        for _ in 0..self.substeps {
            if let Err(e) = self.robot.step() {
                self.stopped = Some(e.into());
                break;
            }
            self.physics_steps += 1;
            if let Some(f) = self.robot.hand_contact_force() {
                let sum = contact.get_or_insert([0.0; 3]);
                for (s, f) in sum.iter_mut().zip(f) {
                    *s += f;
                }
                steps += 1.0;
            }
        }
        self.contact_mean = contact.map(|sum| sum.map(|s| s / steps));
        Ok(())
    }

    /// Steps until [`done`](Runner::done), showing every record to `observe`, which may stop
    /// the loop early with `ControlFlow::Break`.
    pub fn run(&mut self, mut observe: impl FnMut(&TickRecord) -> ControlFlow<()>) -> RunStats {
        let start = Instant::now();
        let t_robot = self.robot.state().time;
        let (ticks0, steps0) = (self.ticks, self.physics_steps);
        // Nothing here grows with the run: the tick times go into a fixed histogram.
        let mut stats = RunStats::default();
        let mut record = TickRecord::default();
        while !self.done() {
            if self.step_into(&mut record).is_err() {
                break;
            }
            stats.tick_times.add(record.tick_us);
            stats.fallbacks += u64::from(record.fell_back());
            if observe(&record).is_break() {
                break;
            }
        }
        stats.ticks = self.ticks - ticks0;
        stats.physics_steps = self.physics_steps - steps0;
        stats.wall_time = start.elapsed().as_secs_f64();
        stats.sim_time = self.robot.state().time - t_robot;
        stats.stopped = self.stopped.clone();
        stats
    }
}

/// Whether two IR tasks are the same task: the same name and definition, wherever they are
/// written and whatever their own priority level (the priority matrix is the plan's).
fn same_task(a: &ir::Task, b: &ir::Task) -> bool {
    a.name == b.name && a.definition() == b.definition()
}

/// The IR kinds of a plan's tasks.
/// Per task: `Some(None)` for a force task (no value yet), `None` for the others.
fn force_slots(plan: &[ir::Task]) -> Vec<Option<Option<Vec<f64>>>> {
    plan.iter()
        .map(|t| {
            matches!(
                t.kind,
                ir::TaskKind::ForceIndirect | ir::TaskKind::ForceMeasured
            )
            .then_some(None)
        })
        .collect()
}

fn kinds(plan: &[ir::Task]) -> Vec<ir::TaskKind> {
    plan.iter().map(|t| t.kind).collect()
}

fn pose_of(f: &FrameState) -> FramePose {
    let p = f.pose.translation.vector;
    let q = f.pose.rotation;
    [p.x, p.y, p.z, q.w, q.i, q.j, q.k]
}

#[cfg(test)]
mod tests;
