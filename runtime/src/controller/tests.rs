//! The controller's tests: hold on bad states, compensation, strict priority, bounds, limits,
//! swaps, per-axis gains, setup errors, the joint velocity interval.

use super::*;
use crate::model::RobotModel;
use crate::projector::strict_chain;
use crate::reference::{Constant, Init};
use crate::specs::{JOINT_DAMPING, Table, tiago_controller, tiago_frames};
use crate::task::{Axes, IndirectForce, JointPosition, TaskModel};
use nalgebra::Vector3;
use taskc_stdlib::tiago;

fn tiago_limits() -> Vec<JointLimits> {
    RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap()
        .limits()
}

fn indirect_force_controller() -> Controller {
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let spring = IndirectForce {
        frame: 0,
        stiffness: [500.0; 6],
    };
    let tasks = vec![
        Task::new(
            "spring",
            spring,
            Axes::pose(),
            Constant(vec![0.0; 6]),
            Gains::new(0.0, 10.0, 50.0),
        ),
        Task::new(
            "rest",
            JointPosition,
            Axes::all_joints(8),
            Init::default(),
            JOINT_DAMPING,
        )
        .with_joint_limits(),
    ];
    Controller::new(
        tiago_frames(&model).unwrap(),
        tiago_limits(),
        tasks,
        strict_chain(2),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap()
}

use crate::task::Gains;

#[test]
fn non_finite_physical_state_gives_hold_and_an_event() {
    let mut c = indirect_force_controller();
    let mut state = RobotState::at_rest(&tiago::HOME);
    state.q[3] = f64::NAN;
    let out = c.tick(&state).unwrap();
    assert!(out.events.contains(&Event::NonFinite), "{:?}", out.events);
    assert!(out.qd.iter().all(|v| *v == 0.0));
    assert_eq!(out.q, tiago::HOME.to_vec());
    // And it recovers when the state is good again.
    let out = c.tick(&RobotState::at_rest(&tiago::HOME)).unwrap();
    assert!(out.events.is_empty(), "{:?}", out.events);
    assert!(out.q.iter().all(|v| v.is_finite()));
}

#[test]
fn indirect_force_compensation_removes_the_physical_motion() {
    let c = indirect_force_controller();
    let kind = IndirectForce {
        frame: 0,
        stiffness: [500.0; 6],
    };
    // Virtual at home moving one way, physical elsewhere moving another way.
    let n = 8;
    let kin = &c.frames()[0].kinematics;
    let mut frames_v = vec![FrameState::new(n)];
    let mut frames_p = vec![FrameState::new(n)];
    let qd_v = [0.01, 0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.05];
    let mut q_p = tiago::HOME;
    q_p[2] += 0.05;
    let qd_p = [0.0, -0.3, 0.2, 0.1, 0.0, 0.1, -0.1, 0.2];
    frames_v[0].pose = kin
        .pose_and_jacobian(&tiago::HOME, &mut frames_v[0].jacobian)
        .unwrap();
    frames_v[0].orientation0 = frames_v[0].pose.rotation;
    frames_v[0].update_derived(&qd_v);
    frames_p[0].pose = kin
        .pose_and_jacobian(&q_p, &mut frames_p[0].jacobian)
        .unwrap();
    frames_p[0].orientation0 = frames_v[0].orientation0;
    frames_p[0].update_derived(&qd_p);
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
    let (mut xi, mut xi_dot, mut comp) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    kind.state(&snapshot, &mut xi, &mut xi_dot);
    kind.compensation(&snapshot, &mut comp);
    let mut j = DMatrix::zeros(6, n);
    kind.jacobian(&snapshot, &mut j);
    let jq = &j * nalgebra::DVector::from_column_slice(&qd_v);
    for r in 0..6 {
        assert!((xi_dot[r] + comp[r] - jq[r]).abs() < 1e-9, "row {r}");
    }
}

#[test]
fn physical_feedback_reads_the_physical_robot_and_keeps_the_virtual_rate_and_jacobian() {
    use crate::task::{CartesianPose, PhysicalCartesianPose, PhysicalJointPosition};
    let c = indirect_force_controller();
    let kin = &c.frames()[0].kinematics;
    let n = 8;
    let mut frames_v = vec![FrameState::new(n)];
    let mut frames_p = vec![FrameState::new(n)];
    let qd_v = [0.01, 0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.05];
    let mut q_p = tiago::HOME;
    q_p[2] += 0.05;
    q_p[6] -= 0.1;
    let qd_p = [0.0, -0.3, 0.2, 0.1, 0.0, 0.1, -0.1, 0.2];
    frames_v[0].pose = kin
        .pose_and_jacobian(&tiago::HOME, &mut frames_v[0].jacobian)
        .unwrap();
    frames_v[0].orientation0 = frames_v[0].pose.rotation;
    frames_v[0].update_derived(&qd_v);
    frames_p[0].pose = kin
        .pose_and_jacobian(&q_p, &mut frames_p[0].jacobian)
        .unwrap();
    // The physical frame's own Q₀ differs: the error is still taken against the virtual one's.
    frames_p[0].orientation0 = frames_p[0].pose.rotation;
    frames_p[0].update_derived(&qd_p);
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
    let (mut xi, mut xi_dot) = ([0.0; 6], [0.0; 6]);
    PhysicalCartesianPose { frame: 0 }.state(&snapshot, &mut xi, &mut xi_dot);
    let p = frames_p[0].pose.translation.vector;
    let eta = crate::quat::log(&(frames_p[0].pose.rotation * frames_v[0].orientation0.inverse()));
    let expected = [p.x, p.y, p.z, eta.x, eta.y, eta.z];
    let rate = frames_v[0].log_pose_rate();
    for r in 0..6 {
        assert!((xi[r] - expected[r]).abs() < 1e-12, "row {r}");
        assert!((xi_dot[r] - rate[r]).abs() < 1e-12, "row {r}");
    }
    assert!(eta.norm() > 0.05, "the two robots differ: {eta}");
    let (mut jp, mut jv) = (DMatrix::zeros(6, n), DMatrix::zeros(6, n));
    PhysicalCartesianPose { frame: 0 }.jacobian(&snapshot, &mut jp);
    CartesianPose { frame: 0 }.jacobian(&snapshot, &mut jv);
    assert_eq!(jp, jv);
    let (mut xi, mut xi_dot) = ([0.0; 8], [0.0; 8]);
    PhysicalJointPosition.state(&snapshot, &mut xi, &mut xi_dot);
    assert_eq!(xi, q_p);
    assert_eq!(xi_dot, qd_v);
}

#[test]
fn a_strictly_higher_task_moves_as_if_it_were_alone() {
    let goal_p = |c: &Controller| {
        c.virtual_frames()[0].pose.translation.vector + Vector3::new(0.05, 0.02, -0.03)
    };
    let probe = tiago_controller(
        Table::T3_2,
        &tiago::HOME,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .unwrap();
    let g = goal_p(&probe);
    let mut with_rest = tiago_controller(
        Table::T3_2,
        &tiago::HOME,
        g,
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .unwrap();
    let first_tick = |c: &mut Controller| {
        let out = c.tick(&RobotState::at_rest(&tiago::HOME)).unwrap();
        out.tasks[0].achieved_velocity.clone()
    };
    let a = first_tick(&mut with_rest);
    // The same reach task, alone.
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let (mut tasks, _) = crate::specs::hierarchy(Table::T3_2, 8, g, UnitQuaternion::identity());
    tasks.truncate(1);
    let mut alone = Controller::new(
        tiago_frames(&model).unwrap(),
        tiago_limits(),
        tasks,
        strict_chain(1),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap();
    let b = first_tick(&mut alone);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-9, "{a:?} vs {b:?}");
    }
    assert!(
        a.iter().any(|v| v.abs() > 1e-4),
        "the task should move: {a:?}"
    );
}

#[test]
fn cartesian_velocity_bound_binds_and_is_reported() {
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let frames = tiago_frames(&model).unwrap();
    let home = frames[0].kinematics.pose(&tiago::HOME).unwrap();
    let goal = crate::reference::PoseGoal::new(
        home.translation.vector + Vector3::new(0.2, 0.0, -0.1),
        home.rotation,
    );
    let run = |bounded: bool| {
        let mut reach = Task::new(
            "reach",
            crate::task::CartesianPose { frame: 0 },
            Axes::position(),
            goal.clone(),
            crate::specs::CARTESIAN_GAINS,
        );
        if bounded {
            reach = reach.with_bounds(crate::task::CartesianBounds {
                position: None,
                velocity: Some(([-0.05; 3], [0.05; 3])),
            });
        }
        let mut c = Controller::new(
            tiago_frames(&model).unwrap(),
            tiago_limits(),
            vec![reach],
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap();
        let (mut fastest, mut reported) = (0.0_f64, false);
        let mut state = RobotState::at_rest(&tiago::HOME);
        for _ in 0..300 {
            let out = c.tick(&state).unwrap();
            reported |= out.tasks[0].bound_active;
            // J(q_k)·q̇_k: the velocity the linearized bound constrains.
            let v = &out.tasks[0].achieved_velocity;
            fastest = fastest.max(v[0].abs()).max(v[1].abs()).max(v[2].abs());
            state.q.copy_from_slice(&out.q);
        }
        (fastest, reported)
    };
    let (free, free_reported) = run(false);
    let (bounded, reported) = run(true);
    assert!(free > 0.1, "unbounded reach should be fast: {free}");
    assert!(!free_reported);
    assert!(bounded <= 0.05 + 1e-9, "bounded reach at {bounded} m/s");
    assert!(reported, "the active bound must be reported");
}

#[test]
fn a_joint_driven_past_its_limit_stops_at_it() {
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let limits = tiago_limits();
    let mut target = tiago::HOME.to_vec();
    target[6] = 2.5; // arm_6's upper limit is 1.41372
    let task = Task::new(
        "pose",
        JointPosition,
        Axes::all_joints(8),
        Constant(target),
        Gains::new(0.0, 20.0, 100.0),
    )
    .with_joint_limits();
    let mut c = Controller::new(
        tiago_frames(&model).unwrap(),
        limits.clone(),
        vec![task],
        strict_chain(1),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap();
    let mut state = RobotState::at_rest(&tiago::HOME);
    let mut active_seen = false;
    for _ in 0..1500 {
        let out = c.tick(&state).unwrap();
        assert!(out.q[6] <= limits[6].upper, "{}", out.q[6]);
        assert!(
            !out.events.contains(&Event::PositionClamped),
            "the QP itself must keep the limit"
        );
        active_seen |= out.joint_limit_active[6];
        state.q.copy_from_slice(&out.q);
    }
    assert!(active_seen);
    assert!(
        (state.q[6] - limits[6].upper).abs() < 1e-6,
        "arm_6 rests at its limit: {}",
        state.q[6]
    );
}

#[test]
fn a_swap_keeps_the_warm_active_set() {
    // A joint driven into its limit: the limit row is active tick after tick, and the warm
    // start finds it at once (0 working-set changes) where a cold one needs a step.
    let make = || {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let mut target = tiago::HOME.to_vec();
        target[6] = 2.5;
        let task = Task::new(
            "pose",
            JointPosition,
            Axes::all_joints(8),
            Constant(target),
            Gains::new(0.0, 20.0, 100.0),
        )
        .with_joint_limits();
        let config = ControllerConfig {
            objective: Objective::Thesis,
            ..ControllerConfig::default()
        };
        Controller::new(
            tiago_frames(&model).unwrap(),
            tiago_limits(),
            vec![task],
            strict_chain(1),
            config,
            &tiago::HOME,
        )
        .unwrap()
    };
    let (mut plain, mut swapped) = (make(), make());
    let mut state = RobotState::at_rest(&tiago::HOME);
    let mut statuses = Vec::new();
    for _ in 0..600 {
        let a = plain.tick(&state).unwrap().clone();
        let b = swapped.tick(&state).unwrap();
        assert_eq!(&a, b);
        statuses.push(a.qp);
        state.q.copy_from_slice(&a.q);
    }
    assert!(
        matches!(statuses.last(), Some(QpStatus::ActiveSet { iterations: 0 })),
        "warm at the limit: {:?}",
        statuses.last()
    );
    let id = swapped.tasks()[0].id();
    swapped.swap_plan(make(), &[Some(0)]).unwrap();
    assert_eq!(swapped.tasks()[0].id(), id);
    for _ in 0..50 {
        let a = plain.tick(&state).unwrap().clone();
        let b = swapped.tick(&state).unwrap();
        assert_eq!(
            &a, b,
            "the same as without the swap, the QP's status included"
        );
        state.q.copy_from_slice(&a.q);
    }
}

#[test]
fn per_axis_gains_apply_to_their_axes_only() {
    // Table 3.5's pose task: position velocity-controlled (0, 80, 0), orientation (1, 80, 300).
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let frames = tiago_frames(&model).unwrap();
    let home = frames[0].kinematics.pose(&tiago::HOME).unwrap();
    let goal_q = UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0) * home.rotation;
    let goal = crate::reference::PoseGoal::new(
        home.translation.vector + Vector3::new(0.1, 0.0, 0.0),
        goal_q,
    );
    let position = Gains::new(0.0, 80.0, 0.0);
    let orientation = Gains::new(1.0, 80.0, 300.0);
    let task = Task::new(
        "wipe",
        crate::task::CartesianPose { frame: 0 },
        Axes::pose(),
        goal,
        position,
    )
    .with_axis_gains(vec![
        position,
        position,
        position,
        orientation,
        orientation,
        orientation,
    ]);
    let mut c = Controller::new(
        frames,
        tiago_limits(),
        vec![task],
        strict_chain(1),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap();
    let mut state = RobotState::at_rest(&tiago::HOME);
    for _ in 0..3000 {
        let out = c.tick(&state).unwrap();
        state.q.copy_from_slice(&out.q);
    }
    let v = c.virtual_frames()[0].pose;
    assert!(
        v.rotation.angle_to(&goal_q) < 1e-3,
        "orientation (K 300) converges"
    );
    let moved = (v.translation.vector - home.translation.vector).norm();
    assert!(
        moved < 1e-3,
        "position (K 0) must not move toward its goal: moved {moved} m"
    );
    // A gains list of the wrong length is a setup error.
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let bad = Task::new(
        "x",
        JointPosition,
        Axes::all_joints(8),
        Init::default(),
        JOINT_DAMPING,
    )
    .with_axis_gains(vec![JOINT_DAMPING; 3]);
    let err = Controller::new(
        tiago_frames(&model).unwrap(),
        tiago_limits(),
        vec![bad],
        strict_chain(1),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap_err();
    assert!(err.to_string().contains("gains for 3 axes, but 8"), "{err}");
}

#[test]
fn bad_setups_are_errors() {
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let frames = || tiago_frames(&model).unwrap();
    let rest = || {
        Task::new(
            "rest",
            JointPosition,
            Axes::all_joints(8),
            Init::default(),
            JOINT_DAMPING,
        )
    };
    let err = Controller::new(
        frames(),
        tiago_limits(),
        vec![rest()],
        strict_chain(2),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap_err();
    assert!(err.to_string().contains("priority matrix is 2×2"), "{err}");
    let mut q = tiago::HOME;
    q[6] = 3.0;
    let err = Controller::new(
        frames(),
        tiago_limits(),
        vec![rest()],
        strict_chain(1),
        ControllerConfig::default(),
        &q,
    )
    .unwrap_err();
    assert!(err.to_string().contains("outside its limits"), "{err}");
    let wrong = Task::new(
        "x",
        JointPosition,
        Axes::position(),
        Init::default(),
        JOINT_DAMPING,
    );
    let err = Controller::new(
        frames(),
        tiago_limits(),
        vec![wrong],
        strict_chain(1),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("Cartesian axes on a joint-space type"),
        "{err}"
    );
}

fn limits() -> JointLimits {
    JointLimits {
        lower: -1.0,
        upper: 1.0,
        velocity: 2.0,
        acceleration: Some(4.0),
        effort: 10.0,
    }
}

#[test]
fn joint_bounds_are_the_tightest_of_position_velocity_and_braking() {
    let l = limits();
    // Far from the limits: the velocity limit.
    assert_eq!(joint_velocity_bounds(&l, 0.0, 0.002), (-2.0, 2.0));
    // 0.1 from the upper limit: braking sqrt(2·4·0.1) ≈ 0.894 < 2.
    let (_, hi) = joint_velocity_bounds(&l, 0.9, 0.002);
    assert!((hi - (0.8_f64).sqrt()).abs() < 1e-12);
    // 1 mm from the limit with a long period: the position term (0.001/0.1 = 0.01).
    let (_, hi) = joint_velocity_bounds(&l, 0.999, 0.1);
    assert!((hi - 0.01).abs() < 1e-9, "{hi}");
    // At the limit: no motion outward.
    let (lo, hi) = joint_velocity_bounds(&l, 1.0, 0.002);
    assert_eq!(hi, 0.0);
    assert!(lo < 0.0);
}

/// [`JointPosition`] that does not say its Jacobian is constant: the controller then rewrites
/// its J̃, H block and factor every tick, the reference for the cached path.
#[derive(Debug)]
struct Uncached;

impl TaskModel for Uncached {
    fn name(&self) -> &'static str {
        JointPosition.name()
    }
    fn space(&self) -> crate::task::TaskSpace {
        JointPosition.space()
    }
    fn state(&self, s: &crate::task::Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        JointPosition.state(s, xi, xi_dot);
    }
    fn jacobian(&self, s: &crate::task::Snapshot<'_>, out: &mut DMatrix<f64>) {
        JointPosition.jacobian(s, out);
    }
}

/// Two joint tasks (the first on `axes` toward arm_6 = 2.5 rad, past its upper limit, and arm_4
/// = 0.5 rad, the second damping all joints), `objective thesis`; cached or not.
fn joint_tasks_controller(axes: Vec<usize>, cached: bool) -> Controller {
    fn tasks<M: TaskModel + 'static>(model: impl Fn() -> M, axes: Vec<usize>) -> Vec<Task> {
        let mut target = tiago::HOME.to_vec();
        target[6] = 2.5;
        target[4] = 0.5;
        vec![
            Task::new(
                "reach",
                model(),
                Axes::Joints(axes),
                Constant(target),
                Gains::new(0.0, 20.0, 100.0),
            )
            .with_joint_limits(),
            Task::new(
                "rest",
                model(),
                Axes::all_joints(8),
                Init::default(),
                JOINT_DAMPING,
            ),
        ]
    }
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let tasks = if cached {
        tasks(|| JointPosition, axes)
    } else {
        tasks(|| Uncached, axes)
    };
    let config = ControllerConfig {
        objective: Objective::Thesis,
        ..ControllerConfig::default()
    };
    Controller::new(
        tiago_frames(&model).unwrap(),
        tiago_limits(),
        tasks,
        strict_chain(2),
        config,
        &tiago::HOME,
    )
    .unwrap()
}

#[test]
fn a_constant_jacobian_written_once_gives_the_same_ticks_as_one_written_every_tick() {
    // The joint tasks' J̃, H blocks and factors are kept from the first tick; a joint limit is
    // active from ~0.2 s, so the kept factors also serve the active set. Then a swap to a plan
    // whose first task has other axes (another H block, in the QP the swap keeps): the cached
    // controller must rewrite the block, not keep the old plan's.
    let some = vec![4, 6];
    let (mut cached, mut uncached) = (
        joint_tasks_controller(some.clone(), true),
        joint_tasks_controller(some, false),
    );
    let mut state = RobotState::at_rest(&tiago::HOME);
    let mut last = None;
    for _ in 0..400 {
        let a = uncached.tick(&state).unwrap().clone();
        let b = cached.tick(&state).unwrap();
        assert_eq!(&a, b);
        last = Some(a.qp);
        state.q.copy_from_slice(&a.q);
    }
    assert!(
        matches!(last, Some(QpStatus::ActiveSet { .. })),
        "arm_6 held at its limit by the active set: {last:?}"
    );
    let all: Vec<usize> = (0..8).collect();
    cached
        .swap_plan(joint_tasks_controller(all.clone(), true), &[None, Some(1)])
        .unwrap();
    uncached
        .swap_plan(joint_tasks_controller(all, false), &[None, Some(1)])
        .unwrap();
    for _ in 0..200 {
        let a = uncached.tick(&state).unwrap().clone();
        let b = cached.tick(&state).unwrap();
        assert_eq!(&a, b, "after the swap");
        state.q.copy_from_slice(&a.q);
    }
}
