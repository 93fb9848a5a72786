//! The `spring` of `force.indirect` and the `stiffness` of `force.measured` reach the task
//! models synthesis builds: the state K·(x_v − x_p) and the Jacobians K·J, row by row.

use nalgebra::{DMatrix, DVector};
use taskc_stdlib::tiago;

use super::tests::program;
use super::*;
use crate::robot::RobotState;
use crate::task::{FrameState, Snapshot};

/// Frame states of every frame of `c` at `q` moving at `qd`, origins at `origin`'s.
fn frames(c: &Controller, q: &[f64], qd: &[f64], origin: Option<&[FrameState]>) -> Vec<FrameState> {
    c.frames()
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut s = FrameState::new(q.len());
            s.pose = f.kinematics.pose_and_jacobian(q, &mut s.jacobian).unwrap();
            s.orientation0 = origin.map_or(s.pose.rotation, |o| o[i].orientation0);
            s.update_derived(qd);
            s
        })
        .collect()
}

#[test]
fn the_written_stiffness_reaches_the_task_models() {
    let src = "use std::tiago
task press: force.indirect { axes world.xyz, world.rxryrz  spring 250 N/m, 40 Nm/rad }
task feel: force.measured { frame wrist_ft  axes world.xyz, world.rxryrz  stiffness 500 N/m, 20 Nm/rad }
task plain: force.measured { axes world.xyz, world.rxryrz }
";
    let s = synthesize(
        &program(src),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    let c = &s.controller;
    let n = tiago::HOME.len();
    // The physical robot 0.05 rad behind on arm_2 and moving: the spring is stretched.
    let qd_v = [0.01, 0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.05];
    let mut q_p = tiago::HOME;
    q_p[2] += 0.05;
    let qd_p = [0.0, -0.3, 0.2, 0.1, 0.0, 0.1, -0.1, 0.2];
    let frames_v = frames(c, &tiago::HOME, &qd_v, None);
    let frames_p = frames(c, &q_p, &qd_p, Some(&frames_v));
    let mut physical = RobotState::at_rest(&q_p);
    physical.qd = qd_p.to_vec();
    let snapshot = Snapshot {
        dt: 0.002,
        time: 0.0,
        q: &tiago::HOME,
        qd: &qd_v,
        frames: &frames_v,
        physical: &physical,
        physical_frames: &frames_p,
    };
    let expected = [
        [250.0, 250.0, 250.0, 40.0, 40.0, 40.0],
        [500.0, 500.0, 500.0, 20.0, 20.0, 20.0],
        [1000.0; 6],
    ];
    for (task, k) in c.tasks().iter().zip(expected) {
        let frame = task.model.frame().unwrap();
        let mut j = DMatrix::zeros(6, n);
        task.model.jacobian(&snapshot, &mut j);
        let geometric = if task.model.name() == "force.indirect" {
            &frames_v[frame].log_jacobian
        } else {
            &frames_v[frame].jacobian
        };
        for r in 0..6 {
            for col in 0..n {
                let want = k[r] * geometric[(r, col)];
                assert!(
                    (j[(r, col)] - want).abs() < 1e-9 * want.abs().max(1.0),
                    "{}: J[{r}][{col}] = {} ≠ {} × {}",
                    task.name,
                    j[(r, col)],
                    k[r],
                    geometric[(r, col)]
                );
            }
        }
        let (mut xi, mut xi_dot) = ([0.0; 6], [0.0; 6]);
        task.model.state(&snapshot, &mut xi, &mut xi_dot);
        if task.model.name() == "force.indirect" {
            // ξ = K·(x_v − x_p): the indirect force is the spring's stretch times its stiffness.
            let offset = frames_v[frame].log_pose() - frames_p[frame].log_pose();
            assert!(offset.norm() > 1e-3, "the robots are apart: {offset}");
            for r in 0..6 {
                assert!(
                    (xi[r] - k[r] * offset[r]).abs() < 1e-9,
                    "{}: row {r}",
                    task.name
                );
            }
        } else {
            // ξ̇ = K_c·J·q̇_v.
            let twist = &frames_v[frame].jacobian * DVector::from_column_slice(&qd_v);
            for r in 0..6 {
                assert!(
                    (xi_dot[r] - k[r] * twist[r]).abs() < 1e-9,
                    "{}: row {r}",
                    task.name
                );
            }
        }
    }
}
