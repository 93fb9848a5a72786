//! [`Controller::tick`]: one control tick (Alg. 3).

use nalgebra::UnitQuaternion;

use nalgebra::DMatrix;

use super::{Controller, ControllerError, Event, Objective, TaskBuffers, TickOutput};
use crate::kernels::all_finite;
use crate::projector::Weighting;
use crate::qp::{FailureKind, QpStatus};
use crate::robot::RobotState;
use crate::task::{FrameState, Snapshot};

impl Controller {
    /// One control tick with the physical robot's state: returns the new virtual position command.
    pub fn tick(&mut self, physical: &RobotState) -> Result<&TickOutput, ControllerError> {
        let n = self.n;
        if physical.q.len() != n || physical.qd.len() != n {
            return Err(ControllerError::StateSize {
                expected: n,
                got: physical.q.len(),
            });
        }
        let dt = self.config.dt;
        self.output.events.clear();

        let (mut finite, same) = self.update_frames(physical);
        finite &= self.task_rows(physical, same);

        // 3. Projector.
        let projected = finite
            && self
                .projector
                .compute_prepared(
                    &self.j_aug,
                    Weighting::Identity,
                    self.config.epsilon,
                    &mut self.p,
                    &mut self.ranks,
                )
                .is_ok();

        // 4. QP.
        let status = if !finite {
            self.output.events.push(Event::NonFinite);
            None
        } else if !projected {
            self.output.events.push(Event::ProjectorFailed);
            None
        } else if self.config.objective == Objective::Coupled {
            self.solve_coupled()
        } else {
            // A task with nothing above it has P = I (its block as the projector wrote it).
            for (t, block) in self.p.as_slice().chunks_exact((n * n).max(1)).enumerate() {
                self.qp.identity_blocks[t] = crate::kernels::is_identity(n, block);
            }
            self.fill_qp();
            Some(self.qp.solve())
        };
        let coupled = self.config.objective == Objective::Coupled;
        let qd = &mut self.output.qd;
        match status {
            Some(
                QpStatus::Unconstrained | QpStatus::ActiveSet { .. } | QpStatus::Solved { .. },
            ) if coupled => crate::kernels::copy(qd, &self.qp_q.x),
            Some(
                QpStatus::Unconstrained | QpStatus::ActiveSet { .. } | QpStatus::Solved { .. },
            ) => {
                // q̇ = P·x column by column (each entry's sum in the order of the columns); an
                // identity block adds its x (the one non-zero term of each entry).
                qd.fill(0.0);
                let blocks = self.p.as_slice().chunks_exact((n * n).max(1));
                for ((block, xb), &identity) in blocks
                    .zip(self.qp.x.chunks_exact(n.max(1)))
                    .zip(&self.qp.identity_blocks)
                {
                    if identity {
                        for (v, x) in qd.iter_mut().zip(xb) {
                            *v += x;
                        }
                        continue;
                    }
                    for (pc, x) in block.chunks_exact(n.max(1)).zip(xb) {
                        for (v, p) in qd.iter_mut().zip(pc) {
                            *v += p * x;
                        }
                    }
                }
            }
            Some(QpStatus::Failed { status }) => {
                self.output.events.push(Event::QpFailed(status));
                qd.fill(0.0);
            }
            None => qd.fill(0.0),
        }
        if qd.iter().any(|v| !v.is_finite()) {
            qd.fill(0.0);
            self.output.events.push(Event::NonFinite);
        }
        self.output.qp = status.unwrap_or(QpStatus::Failed {
            status: FailureKind::Numerical,
        });

        // 5. Integrate, with the position limits as a last safety net.
        let mut clamped = false;
        for ((q, v), l) in self
            .output
            .q
            .iter_mut()
            .zip(qd.iter_mut())
            .zip(&self.limits)
        {
            let next = *q + *v * dt;
            let safe = next.clamp(l.lower, l.upper);
            if (safe - next).abs() > 1e-9 {
                clamped = true;
            }
            *v = (safe - *q) / dt;
            *q = safe;
        }
        if clamped {
            self.output.events.push(Event::PositionClamped);
        }
        crate::kernels::copy(&mut self.qd_prev, &self.output.qd);
        self.output.time += dt;

        self.diagnostics(coupled);
        Ok(&self.output)
    }

    /// Step 1: the frames of the virtual robot and the physical one; whether every pass
    /// succeeded, and whether the physical robot is bit for bit the virtual one.
    #[inline(never)]
    fn update_frames(&mut self, physical: &RobotState) -> (bool, bool) {
        // 1. Frames of the virtual robot (at q_v, moving at the last command) and the physical one:
        // one pass over the joints per chain and robot, shared by the chain's frames. A physical
        // robot that is exactly where the virtual one is (a kinematic robot: bit for bit the
        // command and its rate) has the virtual frames, copied.
        let mut finite = true;
        let same = same_bits(&physical.q, &self.output.q)
            && same_bits(&physical.qd, &self.qd_prev)
            && self
                .virtual_frames
                .iter()
                .zip(&self.physical_frames)
                .all(|(v, p)| v.orientation0 == p.orientation0);
        for robot in 0..2 {
            let (states, q, qd) = if robot == 0 {
                (&mut self.virtual_frames, &self.output.q, &self.qd_prev)
            } else if same {
                for (p, v) in self.physical_frames.iter_mut().zip(&self.virtual_frames) {
                    copy_frame_state(p, v);
                }
                break;
            } else {
                (&mut self.physical_frames, &physical.q, &physical.qd)
            };
            let mut passes = 0;
            for ((frame, state), &c) in self
                .frames
                .iter()
                .zip(states.iter_mut())
                .zip(&self.frame_chain)
            {
                let pass = &mut self.chain_passes[c];
                if c == passes {
                    // The chain's first frame: the pass itself.
                    finite &= frame.kinematics.chain_pass(q, pass).is_ok();
                    passes += 1;
                }
                match frame.kinematics.frame_from_pass(pass, &mut state.jacobian) {
                    Ok(pose) => state.pose = pose,
                    Err(_) => finite = false,
                }
                state.update_derived(qd);
            }
        }

        (finite, same)
    }

    /// Step 2: per task its state, reference, Eq. 2.36 and J̃ into the augmented rows; whether
    /// every value is finite.
    #[inline(never)]
    fn task_rows(&mut self, physical: &RobotState, same: bool) -> bool {
        let (dt, n) = (self.config.dt, self.n);
        let mut finite = true;
        // 2. Tasks.
        let snapshot = Snapshot {
            dt,
            time: self.output.time,
            q: &self.output.q,
            qd: &self.qd_prev,
            frames: &self.virtual_frames,
            physical,
            physical_frames: &self.physical_frames,
        };
        // The same tasks seen on the physical robot (for diagnostics and logs).
        let physical_snapshot = Snapshot {
            q: &physical.q,
            qd: &physical.qd,
            frames: &self.physical_frames,
            ..snapshot
        };
        for (((task, buf), diag), fade) in self
            .tasks
            .iter_mut()
            .zip(&mut self.buffers)
            .zip(&mut self.output.tasks)
            .zip(&mut self.fades)
        {
            task.model.state(&snapshot, &mut buf.xi, &mut buf.xi_dot);
            if same {
                // The two snapshots hold the same values, and a task's state is a function of
                // its snapshot.
                crate::kernels::copy(&mut buf.xi_p, &buf.xi);
                crate::kernels::copy(&mut buf.xi_dot_p, &buf.xi_dot);
            } else {
                task.model
                    .state(&physical_snapshot, &mut buf.xi_p, &mut buf.xi_dot_p);
            }
            task.reference.observe(&buf.xi);
            task.reference.sample(snapshot.time, &mut buf.reference);
            task.model.compensation(&snapshot, &mut buf.comp);
            if !buf.jacobian_ready {
                task.model.jacobian(&snapshot, &mut buf.jacobian);
            }
            if !buf.constant_f {
                let rotation = task
                    .model
                    .frame()
                    .map_or_else(UnitQuaternion::identity, |f| {
                        snapshot.frames[f].pose.rotation
                    });
                task.axes
                    .write_frame_matrix(&rotation, &mut buf.frame_matrix);
            }
            // A task this one replaced runs on, on the same state, while its command fades.
            let fading = fade.as_mut().map(|f| {
                f.old.reference.observe(&buf.xi);
                f.old.reference.sample(snapshot.time, &mut f.sample);
                f.done += 1;
                (f.done as f64 / f.ticks as f64).min(1.0)
            });
            // J̃ = Fᵀ·J into the augmented Jacobian. Eq. 2.36 on each selected axis c, with the
            // axis's gains (F is fixed within the tick, so for equal gains this is Fᵀ·ξ̇*):
            // v_c = Fᵀξ̇ + (M·Fᵀξ̈_r + D·Fᵀ(ξ̇_r − ξ̇) + K·Fᵀ(ξ_r − ξ))·Δt + Fᵀξ̇_comp.
            // F of world or joint axes selects one row per axis: then Fᵀ·x is that row of x, the
            // same number as the sum (the other terms are zeros), when every input is finite (a
            // zero times a non-finite value would not be zero; that tick takes the sum).
            let selects = if buf.constant_f {
                buf.selects
            } else {
                selection(&buf.frame_matrix, &mut buf.selected)
            };
            let select = selects && inputs_finite(buf);
            if select && buf.jacobian_ready {
                // A constant J̃, written at an earlier tick: the rows hold it.
            } else if select {
                // Column by column (contiguous in both column-major matrices): entry k of the
                // task's rows is the selected row of J.
                let (total, full) = (self.j_aug.nrows(), buf.jacobian.nrows());
                let (to, from) = (self.j_aug.as_mut_slice(), buf.jacobian.as_slice());
                let m = buf.selected.len();
                if total > 0 && full > 0 {
                    for (to, from) in to
                        .chunks_exact_mut(total)
                        .zip(from.chunks_exact(full))
                        .take(n)
                    {
                        for (t, &row) in to[buf.row..buf.row + m].iter_mut().zip(&buf.selected) {
                            *t = from[row];
                        }
                    }
                }
            } else {
                self.j_aug.rows_mut(buf.row, buf.m).gemm_tr(
                    1.0,
                    &buf.frame_matrix,
                    &buf.jacobian,
                    0.0,
                );
            }
            buf.jacobian_ready = buf.constant_jacobian && select;
            let r = &buf.reference;
            for c in 0..buf.m {
                let (xi, xi_dot, rv, rd, rdd, comp, xp, xdp) = if select {
                    let row = buf.selected[c];
                    (
                        buf.xi[row],
                        buf.xi_dot[row],
                        r.value[row],
                        r.rate[row],
                        r.accel[row],
                        buf.comp[row],
                        buf.xi_p[row],
                        buf.xi_dot_p[row],
                    )
                } else {
                    let (mut xi, mut xi_dot, mut rv, mut rd, mut rdd, mut comp) =
                        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
                    let (mut xp, mut xdp) = (0.0, 0.0);
                    for row in 0..buf.full {
                        let f = buf.frame_matrix[(row, c)];
                        xi += f * buf.xi[row];
                        xi_dot += f * buf.xi_dot[row];
                        xp += f * buf.xi_p[row];
                        xdp += f * buf.xi_dot_p[row];
                        rv += f * r.value[row];
                        rd += f * r.rate[row];
                        rdd += f * r.accel[row];
                        comp += f * buf.comp[row];
                    }
                    (xi, xi_dot, rv, rd, rdd, comp, xp, xdp)
                };
                let gains = task.axis_gains.get(c).unwrap_or(&task.gains);
                let mut v = gains.desired_velocity(dt, xi, xi_dot, rv, rd, rdd) + comp;
                if let (Some(s), Some(f)) = (fading, fade.as_ref()) {
                    let (mut ov, mut od, mut oa) = (0.0, 0.0, 0.0);
                    for row in 0..buf.full {
                        let w = buf.frame_matrix[(row, c)];
                        ov += w * f.sample.value[row];
                        od += w * f.sample.rate[row];
                        oa += w * f.sample.accel[row];
                    }
                    let old_gains = f.old.axis_gains.get(c).unwrap_or(&f.old.gains);
                    let v_old = old_gains.desired_velocity(dt, xi, xi_dot, ov, od, oa) + comp;
                    v = (1.0 - s) * v_old + s * v;
                }
                self.v_aug[buf.row + c] = v;
                diag.error[c] = rv - xi;
                diag.reference[c] = rv;
                diag.reference_rate[c] = rd;
                diag.state[c] = xi;
                diag.state_rate[c] = xi_dot;
                diag.physical_state[c] = xp;
                diag.physical_rate[c] = xdp;
                diag.desired_velocity[c] = v;
            }
            if fading.is_some_and(|s| s >= 1.0) {
                *fade = None;
            }
        }
        finite &= all_finite(self.v_aug.as_slice()) && all_finite(self.j_aug.as_slice());

        finite
    }

    /// The diagnostics of the tick: achieved task velocities, ranks, active rows.
    #[inline(never)]
    fn diagnostics(&mut self, coupled: bool) {
        let n = self.n;
        // Diagnostics: achieved velocity, ranks, active rows.
        let qp = if coupled { &self.qp_q } else { &self.qp };
        // J̃·q̇ column by column over J̃'s contiguous columns: each row's sum takes its terms in
        // the order of the joints, as a row-wise loop would.
        let total = self.j_aug.nrows();
        self.achieved.fill(0.0);
        if total > 0 {
            for (col, &v) in self
                .j_aug
                .as_slice()
                .chunks_exact(total)
                .zip(&self.output.qd)
            {
                for (a, &j) in self.achieved.iter_mut().zip(col) {
                    *a += j * v;
                }
            }
        }
        for ((buf, diag), rank) in self
            .buffers
            .iter()
            .zip(&mut self.output.tasks)
            .zip(&self.ranks)
        {
            crate::kernels::copy(
                &mut diag.achieved_velocity[..buf.m],
                &self.achieved[buf.row..buf.row + buf.m],
            );
            diag.rank = *rank;
            diag.bound_active = buf
                .bound_row
                .is_some_and(|r| (r..r + 3).any(|k| row_active(qp.cx[k], qp.lo[k], qp.hi[k])));
        }
        for j in 0..n {
            self.output.joint_limit_active[j] = row_active(qp.cx[j], qp.lo[j], qp.hi[j]);
        }
    }
}

/// Whether F (full × m) selects one row per column — a single 1 in each column, zeros
/// elsewhere, as world and joint axes give — with the rows written into `rows` (length m).
pub(super) fn selection(f: &DMatrix<f64>, rows: &mut [usize]) -> bool {
    for (c, row) in rows.iter_mut().enumerate() {
        let mut one = None;
        for (r, &v) in f.column(c).iter().enumerate() {
            if v == 1.0 && one.is_none() {
                one = Some(r);
            } else if v != 0.0 {
                return false;
            }
        }
        match one {
            Some(r) => *row = r,
            None => return false,
        }
    }
    true
}

/// Whether every value a task's row of Eq. 2.36 and J̃ reads is finite.
fn inputs_finite(buf: &TaskBuffers) -> bool {
    let r = &buf.reference;
    // A constant Jacobian was checked on the tick it was written (and is not written again).
    let jacobian: &[f64] = if buf.jacobian_ready {
        &[]
    } else {
        buf.jacobian.as_slice()
    };
    [
        &buf.xi[..],
        &buf.xi_dot,
        &buf.xi_p,
        &buf.xi_dot_p,
        &buf.comp,
        &r.value,
        &r.rate,
        &r.accel,
        jacobian,
    ]
    .iter()
    .all(|v| all_finite(v))
}

/// Whether two vectors hold the same bits (so that everything computed from them is the same).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// `to ← from` without allocating (`clone_from` of a `DMatrix` allocates).
fn copy_frame_state(to: &mut FrameState, from: &FrameState) {
    // Every field by name: a new one is a compile error here until it is copied.
    let FrameState {
        pose,
        orientation0,
        jacobian,
        twist,
        eta,
        eta_rate,
        log_jacobian,
    } = from;
    to.pose = *pose;
    to.orientation0 = *orientation0;
    to.jacobian
        .as_mut_slice()
        .copy_from_slice(jacobian.as_slice());
    to.twist = *twist;
    to.eta = *eta;
    to.eta_rate = *eta_rate;
    to.log_jacobian
        .as_mut_slice()
        .copy_from_slice(log_jacobian.as_slice());
}

fn row_active(value: f64, lo: f64, hi: f64) -> bool {
    const TOL: f64 = 1e-7;
    (value - lo).abs() <= TOL * (1.0 + lo.abs()) || (value - hi).abs() <= TOL * (1.0 + hi.abs())
}
