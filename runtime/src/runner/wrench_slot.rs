//! The runner's side of admittance: the wrench slot the plan's `ft_sensor` sources read
//! ([`SharedWrench`]), written once per tick before the controller's tick, and kept by a swap.

use taskc_lang::ir;

use crate::controller::ControllerError;
use crate::reference::{SharedWrench, lock_wrench};
use crate::robot::RobotState;
use crate::task::FrameState;
use crate::wrench::{MeasuredWrench, external_wrench_estimate};

use super::RunError;

/// The slot and whether a task of the running plan reads it.
#[derive(Debug, Default)]
pub(super) struct WrenchSlot {
    slot: Option<SharedWrench>,
    /// Whether a task of the plan reads the slot (it is written each tick only then).
    reads: bool,
}

impl WrenchSlot {
    /// The slot of a synthesized plan.
    pub(super) fn of_plan(slot: SharedWrench, plan: &[ir::Task]) -> Self {
        WrenchSlot {
            slot: Some(slot),
            reads: reads_wrench(plan),
        }
    }

    /// The slot, if the plan came from a program.
    pub(super) fn slot(&self) -> Option<&SharedWrench> {
        self.slot.as_ref()
    }

    /// Checks that a new plan built on `slot` (with tasks `plan`) can take over: a plan on
    /// another slot is taken only when no running task reads the run's. Returns whether the
    /// new plan reads a wrench; nothing changes yet.
    pub(super) fn check_swap(
        &self,
        slot: &SharedWrench,
        plan: &[ir::Task],
    ) -> Result<bool, RunError> {
        let next_reads = reads_wrench(plan);
        if next_reads && self.reads && self.other(slot) {
            return Err(RunError::Controller(ControllerError::Setup(
                "the new plan reads another wrench slot; synthesize it with Runner::synthesize_plan"
                    .into(),
            )));
        }
        Ok(next_reads)
    }

    /// The swap, once [`check_swap`](WrenchSlot::check_swap) said `next_reads`: the run keeps
    /// its slot (it takes the new plan's only when it had none, or the new plan reads another
    /// one no running task reads); a plan that reads no wrench gets a zero one (a task fading
    /// out sees no push).
    pub(super) fn swap(&mut self, slot: SharedWrench, next_reads: bool) {
        if next_reads && (self.slot.is_none() || self.other(&slot)) {
            self.slot = Some(slot);
        }
        if self.reads
            && !next_reads
            && let Some(own) = &self.slot
        {
            lock_wrench(own).wrench = [0.0; 6];
        }
        self.reads = next_reads;
    }

    /// Writes this tick's external wrench estimate, when a task reads it: `external`, the F/T
    /// signal path's ([`crate::ft::FtPipeline`]), else [`external_wrench_estimate`] of the state.
    pub(super) fn write(
        &self,
        measured: &mut MeasuredWrench,
        state: &RobotState,
        frames: &[FrameState],
        external: Option<[f64; 6]>,
    ) {
        if self.reads
            && let Some(slot) = &self.slot
        {
            let w = external.unwrap_or_else(|| external_wrench_estimate(measured, state, frames));
            let point = measured.sensor_position(frames).unwrap_or([0.0; 3]);
            let mut slot = lock_wrench(slot);
            slot.wrench = w;
            slot.point = point;
        }
    }

    fn other(&self, slot: &SharedWrench) -> bool {
        self.slot
            .as_ref()
            .is_some_and(|own| !std::sync::Arc::ptr_eq(own, slot))
    }
}

/// Whether a task of `plan` has an `ft_sensor` source (alone or in a block).
fn reads_wrench(plan: &[ir::Task]) -> bool {
    fn reads(s: &ir::Source) -> bool {
        match s {
            ir::Source::FtSensor(_) => true,
            ir::Source::Blocks {
                position,
                orientation,
            } => reads(position) || reads(orientation),
            _ => false,
        }
    }
    plan.iter().any(|t| reads(&t.source))
}
