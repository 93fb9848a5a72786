//! The boundary between the controller and a physical robot.
//!
//! The controller commands joint positions (the virtual robot's q) and reads back the physical
//! robot's joint state and wrist wrench. [`PhysicalRobot`] is that interface; `taskc-sims`
//! implements it over MuJoCo, and [`KinematicRobot`] implements it in pure Rust (a robot that
//! reaches every commanded position exactly), so everything above this boundary runs and tests
//! without a simulator.

use thiserror::Error;

/// A force/torque reading: force (N) and torque (N·m), both in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force in the sensor frame, N.
    pub force: [f64; 3],
    /// Torque about the sensor origin in the sensor frame, N·m.
    pub torque: [f64; 3],
}

/// What the physical robot reports after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Time since the start, s.
    pub time: f64,
    /// Joint positions, in the robot's joint order (m or rad).
    pub q: Vec<f64>,
    /// Joint velocities (m/s or rad/s).
    pub qd: Vec<f64>,
    /// The wrist force/torque sensor, when the robot has one.
    pub wrench: Option<Wrench>,
}

impl RobotState {
    /// A robot at rest at `q`, at time zero.
    pub fn at_rest(q: &[f64]) -> Self {
        RobotState {
            time: 0.0,
            q: q.to_vec(),
            qd: vec![0.0; q.len()],
            wrench: None,
        }
    }
}

/// Why a robot could not take a command or a step.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RobotError {
    /// The command has the wrong length.
    #[error("command has {got} joint positions, the robot has {expected} joints")]
    WrongLength {
        /// Joints of the robot.
        expected: usize,
        /// Length of the command.
        got: usize,
    },
    /// The command holds NaN or an infinity.
    #[error("command for joint `{joint}` is {value}, not a finite number")]
    NotFinite {
        /// Joint name.
        joint: String,
        /// The value.
        value: f64,
    },
    /// The simulation became unstable (MuJoCo warning, NaN state, ...).
    #[error("the simulation became unstable at t = {time:.4} s: {what}")]
    Unstable {
        /// Simulated time of the failure, s.
        time: f64,
        /// What happened.
        what: String,
    },
}

/// A robot that takes joint position commands and reports its state: a simulator or hardware.
pub trait PhysicalRobot {
    /// Names of the controlled joints, in the order of every vector exchanged.
    fn joint_names(&self) -> &[String];

    /// Duration of one [`step`](PhysicalRobot::step), s.
    fn timestep(&self) -> f64;

    /// Sets the joint position targets held from the next step on.
    fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError>;

    /// Advances the robot by one timestep.
    fn step(&mut self) -> Result<(), RobotError>;

    /// The state after the last step.
    fn state(&self) -> &RobotState;

    /// The robot's contacts with its surroundings after the last step, as (robot body, object)
    /// name pairs, each pair once. A backend without contacts (the kinematic robot) has none.
    fn scene_contacts(&self) -> Vec<(String, String)> {
        Vec::new()
    }

    /// The force the scene exerts on the parts beyond the wrist F/T sensor (the hand, its
    /// fingers, what they hold) after the last step: world frame, N, from the simulator's
    /// contact solver. It is what a perfect sensor with a perfect payload compensation would
    /// read as the external force, so it checks the sensor's signal path independently. `None`
    /// for a backend without contacts (the kinematic robot).
    fn hand_contact_force(&self) -> Option<[f64; 3]> {
        None
    }
}

macro_rules! forward_physical_robot {
    ($($ty:ty),*) => {$(
        impl<T: PhysicalRobot + ?Sized> PhysicalRobot for $ty {
            fn joint_names(&self) -> &[String] {
                (**self).joint_names()
            }
            fn timestep(&self) -> f64 {
                (**self).timestep()
            }
            fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError> {
                (**self).command_positions(q)
            }
            fn step(&mut self) -> Result<(), RobotError> {
                (**self).step()
            }
            fn state(&self) -> &RobotState {
                (**self).state()
            }
            fn scene_contacts(&self) -> Vec<(String, String)> {
                (**self).scene_contacts()
            }
            fn hand_contact_force(&self) -> Option<[f64; 3]> {
                (**self).hand_contact_force()
            }
        }
    )*};
}

// A boxed or borrowed robot is a robot (`Runner<Box<dyn PhysicalRobot>>`, `Runner<&mut Sim>`).
forward_physical_robot!(Box<T>, &mut T);

/// Checks a position command against a robot's joints.
pub fn check_command(joints: &[String], q: &[f64]) -> Result<(), RobotError> {
    if q.len() != joints.len() {
        return Err(RobotError::WrongLength {
            expected: joints.len(),
            got: q.len(),
        });
    }
    if let Some((name, &value)) = joints.iter().zip(q).find(|(_, v)| !v.is_finite()) {
        return Err(RobotError::NotFinite {
            joint: name.clone(),
            value,
        });
    }
    Ok(())
}

/// A robot without dynamics: each step it is exactly at the commanded positions.
///
/// It is the physical robot of kinematic-only runs and of tests of everything above the robot
/// boundary. It has no force/torque sensor, unless a test gives it a reading
/// ([`KinematicRobot::set_wrench`]).
#[derive(Debug, Clone)]
pub struct KinematicRobot {
    joints: Vec<String>,
    dt: f64,
    target: Vec<f64>,
    state: RobotState,
}

impl KinematicRobot {
    /// A robot with these joints, at rest at `q0`, stepping by `dt` seconds.
    pub fn new(joints: Vec<String>, q0: &[f64], dt: f64) -> Result<Self, RobotError> {
        check_command(&joints, q0)?;
        Ok(KinematicRobot {
            joints,
            dt,
            target: q0.to_vec(),
            state: RobotState::at_rest(q0),
        })
    }

    /// Gives the robot a wrist F/T reading (sensor frame, [`Wrench`]'s convention) until the
    /// next call: the kinematic robot has no sensor (`None`, the default), but a test of
    /// admittance pushes it by hand.
    pub fn set_wrench(&mut self, wrench: Option<Wrench>) {
        self.state.wrench = wrench;
    }
}

impl PhysicalRobot for KinematicRobot {
    fn joint_names(&self) -> &[String] {
        &self.joints
    }

    fn timestep(&self) -> f64 {
        self.dt
    }

    fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError> {
        check_command(&self.joints, q)?;
        crate::kernels::copy(&mut self.target, q);
        Ok(())
    }

    fn step(&mut self) -> Result<(), RobotError> {
        for ((q, qd), &target) in self
            .state
            .q
            .iter_mut()
            .zip(&mut self.state.qd)
            .zip(&self.target)
        {
            *qd = (target - *q) / self.dt;
            *q = target;
        }
        self.state.time += self.dt;
        Ok(())
    }

    fn state(&self) -> &RobotState {
        &self.state
    }
}

/// A robot that fails: it wraps another and returns [`RobotError::Unstable`] from its
/// `fail_at`-th physics step (counting from 1), as a simulation that blows up would. For testing
/// what a control loop does when the physics fails.
#[derive(Debug)]
pub struct FailingRobot<R> {
    /// The robot that does the work until it fails.
    pub inner: R,
    /// Steps taken so far.
    pub steps: usize,
    /// The step that fails.
    pub fail_at: usize,
}

impl<R: PhysicalRobot> FailingRobot<R> {
    /// `inner`, failing at its `fail_at`-th step.
    pub fn new(inner: R, fail_at: usize) -> Self {
        FailingRobot {
            inner,
            steps: 0,
            fail_at,
        }
    }
}

impl<R: PhysicalRobot> PhysicalRobot for FailingRobot<R> {
    fn joint_names(&self) -> &[String] {
        self.inner.joint_names()
    }
    fn timestep(&self) -> f64 {
        self.inner.timestep()
    }
    fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError> {
        self.inner.command_positions(q)
    }
    fn step(&mut self) -> Result<(), RobotError> {
        self.steps += 1;
        if self.steps == self.fail_at {
            return Err(RobotError::Unstable {
                time: self.inner.state().time,
                what: "the simulation diverged (FailingRobot)".into(),
            });
        }
        self.inner.step()
    }
    fn state(&self) -> &RobotState {
        self.inner.state()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> KinematicRobot {
        KinematicRobot::new(vec!["a".into(), "b".into()], &[0.0, 1.0], 0.01).unwrap()
    }

    #[test]
    fn kinematic_robot_reaches_the_command_in_one_step_with_matching_velocity() {
        let mut r = robot();
        r.command_positions(&[0.5, 0.5]).unwrap();
        r.step().unwrap();
        assert_eq!(r.state().q, vec![0.5, 0.5]);
        assert!((r.state().qd[0] - 50.0).abs() < 1e-9);
        assert!((r.state().qd[1] + 50.0).abs() < 1e-9);
        assert!((r.state().time - 0.01).abs() < 1e-15);
        r.step().unwrap();
        assert_eq!(r.state().qd, vec![0.0, 0.0]);
    }

    #[test]
    fn bad_commands_are_refused_and_change_nothing() {
        let mut r = robot();
        assert_eq!(
            r.command_positions(&[1.0]).unwrap_err(),
            RobotError::WrongLength {
                expected: 2,
                got: 1
            }
        );
        let err = r.command_positions(&[0.0, f64::NAN]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "command for joint `b` is NaN, not a finite number"
        );
        r.step().unwrap();
        assert_eq!(r.state().q, vec![0.0, 1.0]);
    }
}
