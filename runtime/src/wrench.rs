//! The measured counterpart of an indirect force (thesis Fig. 3.24): the wrist F/T wrench in the
//! world frame, less its value at the first tick (the gripper's weight at the start pose), on
//! the task's axes.
//!
//! MuJoCo's sensor reports the force the wrist exerts on what hangs beyond it (+11.8 N up at
//! rest), so pressing down on a table makes it negative, like the indirect force's reference. An
//! indirect force is a spring between the two robots, so its own "physical" state is zero by
//! definition; the run's record shows what the sensor measures instead. There is no gravity or
//! motion compensation (Alg. 5): a changing orientation or acceleration shows.
//!
//! The tare (the first tick's wrench) is state: it survives a plan swap
//! ([`MeasuredWrench::replan`]).

use taskc_lang::ir;

use crate::controller::Frame;
use crate::robot::RobotState;
use crate::task::{Axes, FrameState, Task};

/// The name of the F/T sensor's frame.
pub const SENSOR_FRAME: &str = "wrist_ft";

/// The wrist wrench in the world frame, tared at the first tick, and which tasks show it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeasuredWrench {
    /// The frame of the F/T sensor ([`SENSOR_FRAME`]), if the robot has one.
    frame: Option<usize>,
    /// Per task: for an indirect force, the wrench components (0–5: force x y z, torque x y z)
    /// of its selected axes.
    components: Vec<Option<Vec<usize>>>,
    /// The world-frame wrench of the first tick.
    bias: Option<[f64; 6]>,
}

impl MeasuredWrench {
    /// For `tasks` (of these IR `kinds`, in the same order; a task without a kind never shows
    /// the sensor) on a robot with `frames`.
    pub fn new(frames: &[Frame], tasks: &[Task], kinds: &[ir::TaskKind]) -> Self {
        let mut w = MeasuredWrench::default();
        w.replan(frames, tasks, kinds);
        w
    }

    /// The same wrench (its tare kept) for a new plan.
    pub fn replan(&mut self, frames: &[Frame], tasks: &[Task], kinds: &[ir::TaskKind]) {
        self.frame = frames.iter().position(|f| f.name == SENSOR_FRAME);
        self.components = tasks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                (kinds.get(i) == Some(&ir::TaskKind::ForceIndirect))
                    .then(|| selected_components(&t.axes))
            })
            .collect();
    }

    /// The sensor frame's origin in `frames` (world frame), if the robot has the frame.
    pub fn sensor_position(&self, frames: &[FrameState]) -> Option<[f64; 3]> {
        let p = frames.get(self.frame?)?.pose.translation.vector;
        Some([p.x, p.y, p.z])
    }

    /// No tare: the wrench is read as it is (the F/T signal path compensates it instead).
    pub fn untared(&mut self) {
        self.bias = Some([0.0; 6]);
    }

    /// Whether any task shows the sensor.
    pub fn shown(&self) -> bool {
        self.components.iter().any(Option::is_some)
    }

    /// The sensor's wrench in the world frame, less the first tick's (which this call records
    /// when it is the first). `None` when no task shows it, or the robot has no sensor.
    pub fn world_wrench(&mut self, state: &RobotState, frames: &[FrameState]) -> Option<[f64; 6]> {
        if !self.shown() {
            return None;
        }
        self.tared(state, frames)
    }

    /// The sensor's wrench in the world frame less the first call's (which this call records
    /// when it is the first), whether or not a task shows it; `None` without a sensor.
    pub fn tared(&mut self, state: &RobotState, frames: &[FrameState]) -> Option<[f64; 6]> {
        let w = state.wrench?;
        let r = frames.get(self.frame?)?.pose.rotation.to_rotation_matrix();
        let m = r.matrix();
        let mut now = [0.0; 6];
        for i in 0..3 {
            for j in 0..3 {
                now[i] += m[(i, j)] * w.force[j];
                now[3 + i] += m[(i, j)] * w.torque[j];
            }
        }
        let bias = *self.bias.get_or_insert(now);
        let mut out = [0.0; 6];
        for k in 0..6 {
            out[k] = now[k] - bias[k];
        }
        Some(out)
    }

    /// Task `task`'s axes of `wrench`, if the task shows the sensor.
    pub fn of_task(&self, task: usize, wrench: Option<&[f64; 6]>) -> Option<Vec<f64>> {
        let components = self.components.get(task)?.as_ref()?;
        let w = wrench?;
        Some(components.iter().map(|&k| w[k]).collect())
    }
}

/// The external wrench on the end-effector that `ft_sensor` sources read (world frame,
/// `[fx fy fz τx τy τz]`, the wrench a person applies on the gripper: pushing it down is −z),
/// zero without a sensor.
///
/// For now it is the sensor's tared world-frame wrench ([`MeasuredWrench::tared`]) with its sign
/// turned: the sensor reports what the wrist exerts on the gripper (+11.8 N up at rest), so a
/// push down on the gripper makes the wrist hold up harder (the sensor's z grows) and a push
/// along +x reads −x. The tare removes the gripper's weight at the first tick but neither its
/// change with orientation nor the motion's inertial part: gravity and motion compensation
/// (thesis Alg. 5, `runtime/src/ft/compensation.rs`) will replace the tare here.
pub fn external_wrench_estimate(
    measured: &mut MeasuredWrench,
    state: &RobotState,
    frames: &[FrameState],
) -> [f64; 6] {
    match measured.tared(state, frames) {
        Some(w) => w.map(|v| -v),
        None => [0.0; 6],
    }
}

/// The selected Cartesian components (0–5) of `axes`, in axis order; none for joint axes.
fn selected_components(axes: &Axes) -> Vec<usize> {
    match axes {
        Axes::Cartesian { linear, angular } => [(0, linear), (3, angular)]
            .into_iter()
            .flat_map(|(offset, block)| {
                (0..3).filter(|&k| block.select[k]).map(move |k| offset + k)
            })
            .collect(),
        Axes::Joints(_) => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Constant;
    use crate::robot::Wrench;
    use crate::task::{AxisBlock, Gains, IndirectForce};
    use nalgebra::{Isometry3, UnitQuaternion, Vector3};

    fn task(axes: Axes) -> Task {
        let spring = IndirectForce {
            frame: 0,
            stiffness: [500.0; 6],
        };
        Task::new(
            "f",
            spring,
            axes,
            Constant(vec![0.0; 6]),
            Gains::new(0.0, 1.0, 1.0),
        )
    }

    #[test]
    fn the_wrench_is_rotated_to_the_world_and_tared_at_the_first_tick() {
        let z_only = Axes::Cartesian {
            linear: AxisBlock {
                select: [false, false, true],
                ..AxisBlock::WORLD_XYZ
            },
            angular: AxisBlock::NONE,
        };
        let mut w = MeasuredWrench {
            frame: Some(0),
            components: vec![Some(selected_components(&z_only)), None],
            bias: None,
        };
        assert_eq!(w.components[0].as_deref(), Some(&[2][..]));
        let mut frame = FrameState::new(1);
        // The sensor turned half a turn about x: its +z is the world's −z.
        frame.pose = Isometry3::from_parts(
            Vector3::zeros().into(),
            UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
        );
        let mut state = RobotState::at_rest(&[0.0]);
        state.wrench = Some(Wrench {
            force: [0.0, 0.0, 10.0],
            torque: [0.0; 3],
        });
        let first = w
            .world_wrench(&state, std::slice::from_ref(&frame))
            .unwrap();
        assert!(first.iter().all(|v| v.abs() < 1e-12), "tared: {first:?}");
        state.wrench = Some(Wrench {
            force: [0.0, 0.0, 12.0],
            torque: [0.0; 3],
        });
        let later = w
            .world_wrench(&state, std::slice::from_ref(&frame))
            .unwrap();
        let z = w.of_task(0, Some(&later)).unwrap();
        assert!(
            (z[0] + 2.0).abs() < 1e-9,
            "2 N more along the sensor's z is −2 N in the world: {z:?}"
        );
        assert_eq!(w.of_task(1, Some(&later)), None, "not an indirect force");
        // A new plan keeps the tare.
        let tare = w.bias;
        assert!(tare.is_some());
        w.replan(&[], &[task(Axes::pose())], &[ir::TaskKind::ForceIndirect]);
        assert_eq!(w.bias, tare);
        assert_eq!(w.components[0].as_deref(), Some(&[0, 1, 2, 3, 4, 5][..]));
    }
}
