//! Blended plan swaps ([`Runner::swap_plan_blended`]): a new plan taken over without a step in
//! the command. The priority matrix moves between two matrices over the blend, one tick at a
//! time, each entry on a logistic path ([`blend_entry`]), which the generalized projector turns into a continuous command (thesis
//! Sec. 2.4.1: "continuous priority modulation … as well as task insertion and deletion as the
//! task can be projected onto its own null space"):
//!
//! - **Tasks that stay** move from their old relations A_ij to their new ones.
//! - **A task that leaves** first fades out on the running plan: its own level A_ii goes to 1
//!   (its command is projected out) and its column A_ki, k ≠ i, to 0 (no task keeps out of its
//!   directions any longer). Once it is out, the new plan is swapped in, which no longer has it:
//!   the same command.
//! - **A task that enters** comes in with A_ii = 1 and an empty column, and moves to its
//!   written relations.
//! - **A task whose gains or source change** (the same type, frame and axes) fades its
//!   task-space command from the old task's to the new one's
//!   ([`Controller::swap_plan_fading`](crate::controller::Controller::swap_plan_fading)).
//!
//! A swap that removes tasks therefore takes effect after one blend time (the fade-out), and
//! one that also adds tasks takes two. A new blended swap while one is under way starts from
//! the plan and the matrix running at that tick (a plan waiting for a fade-out is dropped: the
//! new one is built from the same edited spec, so its tasks leave again, from where they are).
//! A task replaced while it fades into a successor starts a new fade from the successor, so
//! what remained of the old one is a step.

use nalgebra::DMatrix;
use taskc_lang::ir;

use super::{RunError, Runner};
use crate::robot::PhysicalRobot;
use crate::synth::Synthesized;

/// A priority matrix moving from `from` to `to` over `ticks` ticks.
#[derive(Debug)]
pub(super) struct MatrixBlend {
    from: DMatrix<f64>,
    to: DMatrix<f64>,
    ticks: u64,
    done: u64,
}

/// How close to 0 or 1 the path of an entry starts and ends ([`blend_entry`]).
const EDGE: f64 = 1e-3;

/// An entry of the priority matrix a fraction `s` of the way from `a` to `b`, both in [0, 1],
/// along the logistic path: linear in logit(A) between `EDGE` and `1 − EDGE`, exactly `a` at
/// `s = 0` and `b` at `s = 1`. The command depends on the ratios of the tasks' weights 1 − A
/// and A (coupled composition, `crate::coupled`): in a direction a task reaches only weakly
/// (singular value σ), it changes over A ≈ σ², so a linear path would make most of the change
/// in its first ticks; the logistic one spends equal time on every decade of A and of 1 − A.
pub fn blend_entry(a: f64, b: f64, s: f64) -> f64 {
    if a == b || s >= 1.0 {
        return b;
    }
    if s <= 0.0 {
        return a;
    }
    let logit = |x: f64| {
        let x = x.clamp(EDGE, 1.0 - EDGE);
        (x / (1.0 - x)).ln()
    };
    let l = logit(a) * (1.0 - s) + logit(b) * s;
    1.0 / (1.0 + (-l).exp())
}

impl MatrixBlend {
    /// The next tick's matrix, and whether it is the last one.
    fn advance(&mut self) -> (DMatrix<f64>, bool) {
        self.done += 1;
        let s = (self.done as f64 / self.ticks as f64).min(1.0);
        let m = self.from.zip_map(&self.to, |a, b| blend_entry(a, b, s));
        (m, self.done >= self.ticks)
    }
}

/// A plan waiting for the running plan's removed tasks to fade out.
#[derive(Debug)]
pub(super) struct Pending {
    next: Synthesized,
    ticks: u64,
}

/// What a blended swap does.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BlendedSwap {
    /// Per new task, the running task it keeps ([`Runner::swap_plan`]).
    pub kept: Vec<Option<usize>>,
    /// The running tasks the new plan does not have: they fade out first, and the new plan is
    /// swapped in after them.
    pub leaving: Vec<String>,
    /// The new plan's tasks that enter through their level.
    pub entering: Vec<String>,
    /// The tasks whose command fades from the old task's to the new one's (other gains or
    /// source).
    pub faded: Vec<String>,
    /// Whether the relations of the tasks that stay move.
    pub priorities: bool,
    /// Seconds from now until the new plan runs at full strength (0: at once).
    pub seconds: f64,
}

/// The names of a plan's tasks.
fn names(plan: &[ir::Task]) -> Vec<&str> {
    plan.iter().map(|t| t.name.as_str()).collect()
}

/// The running matrix `current` (over `old`'s tasks) with the tasks that stay moved to their
/// relations in `to` (over `new`'s tasks) and the ones that leave switched off: A_ii = 1 and
/// an empty column.
pub fn fade_out_matrix(
    current: &DMatrix<f64>,
    old: &[&str],
    new: &[&str],
    to: &DMatrix<f64>,
) -> DMatrix<f64> {
    let at = |name: &str| new.iter().position(|n| *n == name);
    let mut m = current.clone();
    for (i, a) in old.iter().enumerate() {
        for (j, b) in old.iter().enumerate() {
            m[(i, j)] = match (at(a), at(b)) {
                (Some(x), Some(y)) => to[(x, y)],
                // Task j leaves: nobody keeps out of it, and it projects itself out.
                (_, None) if i == j => 1.0,
                (_, None) => 0.0,
                // Task i leaves: its row does not matter once it is off; keep it.
                (None, Some(_)) => current[(i, j)],
            };
        }
    }
    m
}

/// The new plan's matrix `to` (over `new`'s tasks) as it starts after a swap from `running`
/// (over `old`'s tasks): the tasks that were running keep their running relations, and the
/// ones that enter are off (A_ii = 1, an empty column; their rows as in `to`).
pub fn fade_in_matrix(
    running: &DMatrix<f64>,
    old: &[&str],
    new: &[&str],
    to: &DMatrix<f64>,
) -> DMatrix<f64> {
    let at = |name: &str| old.iter().position(|n| *n == name);
    let mut m = to.clone();
    for (i, a) in new.iter().enumerate() {
        for (j, b) in new.iter().enumerate() {
            m[(i, j)] = match (at(a), at(b)) {
                (Some(x), Some(y)) => running[(x, y)],
                (_, None) if i == j => 1.0,
                (_, None) => 0.0,
                (None, Some(_)) => to[(i, j)],
            };
        }
    }
    m
}

/// Whether the new task `b` can take over the command of the running task `a` by a fade: the
/// same name, type, frame and axes.
fn fades_into(a: &ir::Task, b: &ir::Task) -> bool {
    a.name == b.name && a.kind == b.kind && a.frame == b.frame && a.axes == b.axes
}

impl<R: PhysicalRobot> Runner<R> {
    /// [`swap_plan`](Runner::swap_plan) without a step in the command: over `seconds` the
    /// priority matrix moves to the new plan's, tasks leave and enter through their level, and a
    /// task with other gains or another source fades into its successor (see [the
    /// module](crate::runner::blend)). `seconds = 0` is `swap_plan`. A swap that removes tasks
    /// runs the old plan
    /// until they are out: [`swap_pending`](Runner::swap_pending) says so.
    pub fn swap_plan_blended(
        &mut self,
        next: Synthesized,
        seconds: f64,
    ) -> Result<BlendedSwap, RunError> {
        // A blend under way stops where it is, and a plan waiting for its leaving tasks is
        // dropped: `next` is taken over from the plan and the matrix running now (a task still
        // fading out leaves `next` too, and goes on fading from where it is).
        self.blend = None;
        self.pending = None;
        let ticks = (seconds.max(0.0) / self.controller.dt()).round() as u64;
        let old = names(&self.plan);
        let new = names(&next.plan);
        let leaving: Vec<String> = old
            .iter()
            .filter(|a| !new.contains(a))
            .map(|a| a.to_string())
            .collect();
        let entering: Vec<String> = new
            .iter()
            .filter(|a| !old.contains(a))
            .map(|a| a.to_string())
            .collect();
        let kept = self.reuse_of(&next);
        let faded: Vec<String> = if ticks == 0 {
            Vec::new()
        } else {
            self.fade_from(&next, &kept)
                .iter()
                .zip(&next.plan)
                .filter(|(f, _)| f.is_some())
                .map(|(_, t)| t.name.clone())
                .collect()
        };
        let to = next.controller.priority();
        let stay_moves = old.iter().enumerate().any(|(i, a)| {
            old.iter().enumerate().any(|(j, b)| {
                match (
                    new.iter().position(|n| n == a),
                    new.iter().position(|n| n == b),
                ) {
                    (Some(x), Some(y)) => self.controller.priority()[(i, j)] != to[(x, y)],
                    _ => false,
                }
            })
        });
        let mut report = BlendedSwap {
            kept,
            priorities: stay_moves,
            faded,
            seconds: 0.0,
            leaving,
            entering,
        };
        if ticks == 0 {
            report.kept = self.swap_plan(next)?;
            return Ok(report);
        }
        let dt = self.controller.dt();
        if !report.leaving.is_empty() {
            let pre = fade_out_matrix(self.controller.priority(), &old, &new, to);
            self.blend = Some(MatrixBlend {
                from: self.controller.priority().clone(),
                to: pre,
                ticks,
                done: 0,
            });
            self.pending = Some(Pending { next, ticks });
            let phases = if report.entering.is_empty() { 1 } else { 2 };
            report.seconds = (phases * ticks) as f64 * dt;
            return Ok(report);
        }
        let moves = self.swap_in(next, ticks)?;
        if moves || !report.faded.is_empty() {
            report.seconds = ticks as f64 * dt;
        }
        Ok(report)
    }

    /// Whether a blended swap is under way (the matrix moving, or a plan waiting).
    pub fn blending(&self) -> bool {
        self.blend.is_some() || self.pending.is_some()
    }

    /// Whether a plan waits for the running plan's leaving tasks to fade out.
    pub fn swap_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Ends a blended swap under way at once: the matrix jumps to its end and a waiting plan is
    /// swapped in, at full strength.
    pub fn finish_blend(&mut self) -> Result<(), RunError> {
        if let Some(b) = self.blend.take() {
            self.controller.set_priority(b.to)?;
        }
        if let Some(p) = self.pending.take() {
            self.swap_in(p.next, 0)?;
        }
        if let Some(b) = self.blend.take() {
            self.controller.set_priority(b.to)?;
        }
        Ok(())
    }

    /// Before a tick: a waiting plan goes in once its leaving tasks are out, and the matrix
    /// takes its next step.
    pub(super) fn advance_blend(&mut self) -> Result<(), RunError> {
        if self.blend.is_none()
            && let Some(p) = self.pending.take()
        {
            self.swap_in(p.next, p.ticks)?;
        }
        if let Some(b) = &mut self.blend {
            let (m, last) = b.advance();
            self.controller.set_priority(m)?;
            if last {
                self.blend = None;
            }
        }
        Ok(())
    }

    /// Per new task, the running task it can fade from (not one it keeps).
    fn fade_from(&self, next: &Synthesized, kept: &[Option<usize>]) -> Vec<Option<usize>> {
        next.plan
            .iter()
            .zip(kept)
            .map(|(t, k)| match k {
                Some(_) => None,
                None => self.plan.iter().position(|old| fades_into(old, t)),
            })
            .collect()
    }

    /// Swaps `next` in now; over `ticks` its entering tasks come in, the tasks that were
    /// running move from their running relations, and replaced tasks fade. Whether the matrix
    /// moves.
    fn swap_in(&mut self, next: Synthesized, ticks: u64) -> Result<bool, RunError> {
        let running = self.controller.priority().clone();
        let old: Vec<String> = self.plan.iter().map(|t| t.name.clone()).collect();
        let kept = self.reuse_of(&next);
        let fade = if ticks > 0 {
            self.fade_from(&next, &kept)
        } else {
            Vec::new()
        };
        let new: Vec<String> = next.plan.iter().map(|t| t.name.clone()).collect();
        self.swap_with(next, &kept, &fade, ticks)?;
        if ticks == 0 {
            return Ok(false);
        }
        let to = self.controller.priority().clone();
        let old: Vec<&str> = old.iter().map(String::as_str).collect();
        let new: Vec<&str> = new.iter().map(String::as_str).collect();
        let from = fade_in_matrix(&running, &old, &new, &to);
        if from == to {
            return Ok(false);
        }
        self.controller.set_priority(from.clone())?;
        self.blend = Some(MatrixBlend {
            from,
            to,
            ticks,
            done: 0,
        });
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn a_leaving_task_is_switched_off_and_freed() {
        // a > b > c, then c removed and b above a.
        let current = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        let to = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let m = fade_out_matrix(&current, &["a", "b", "c"], &["a", "b"], &to);
        let expected =
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        assert_eq!(m, expected);
    }

    #[test]
    fn an_entering_task_starts_off_and_the_others_where_they_ran() {
        let running = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]);
        // x enters between a and b: a > x > b.
        let to = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        let m = fade_in_matrix(&running, &["a", "b"], &["a", "x", "b"], &to);
        let expected =
            DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(m, expected);
    }
}
