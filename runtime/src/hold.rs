//! Holding a posture: the first thing `taskc sim` does with a robot.
//!
//! The robot is commanded the same joint positions at every step for a given time, and the
//! report says how far the joints strayed from them (under gravity, a position-controlled arm
//! sags by roughly its gravity torque over the actuator gain).

use std::time::Instant;

use crate::robot::{PhysicalRobot, RobotError};

/// What holding a posture measured.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldReport {
    /// Steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Wall-clock time spent stepping, s.
    pub wall_time: f64,
    /// Largest |q − q_hold| over all joints and steps (m or rad, mixed: the lift is in m).
    pub max_drift: f64,
    /// The joint where [`max_drift`](HoldReport::max_drift) happened.
    pub max_drift_joint: String,
    /// |q − q_hold| per joint at the end.
    pub final_drift: Vec<f64>,
}

impl HoldReport {
    /// Simulated time over wall time (how much faster than real time the robot ran).
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_time > 0.0 {
            self.sim_time / self.wall_time
        } else {
            f64::INFINITY
        }
    }
}

/// Commands `q_hold` and steps the robot for `duration` seconds (rounded to whole steps).
pub fn hold_posture(
    robot: &mut dyn PhysicalRobot,
    q_hold: &[f64],
    duration: f64,
) -> Result<HoldReport, RobotError> {
    robot.command_positions(q_hold)?;
    let dt = robot.timestep();
    let steps = if duration > 0.0 && dt > 0.0 {
        (duration / dt).round() as u64
    } else {
        0
    };
    let names = robot.joint_names().to_vec();
    let mut max_drift = 0.0_f64;
    let mut max_joint = 0;
    let t0 = robot.state().time;
    let start = Instant::now();
    for _ in 0..steps {
        robot.step()?;
        for (i, (q, target)) in robot.state().q.iter().zip(q_hold).enumerate() {
            let drift = (q - target).abs();
            if drift > max_drift {
                max_drift = drift;
                max_joint = i;
            }
        }
    }
    let wall_time = start.elapsed().as_secs_f64();
    let state = robot.state();
    Ok(HoldReport {
        steps,
        sim_time: state.time - t0,
        wall_time,
        max_drift,
        max_drift_joint: names.get(max_joint).cloned().unwrap_or_default(),
        final_drift: state
            .q
            .iter()
            .zip(q_hold)
            .map(|(q, t)| (q - t).abs())
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::KinematicRobot;

    #[test]
    fn kinematic_robot_holds_with_only_the_initial_move_as_drift() {
        let names = vec!["a".to_string(), "b".to_string()];
        let mut robot = KinematicRobot::new(names, &[0.0, 0.0], 0.002).unwrap();
        let report = hold_posture(&mut robot, &[0.0, 0.0], 1.0).unwrap();
        assert_eq!(report.steps, 500);
        assert!((report.sim_time - 1.0).abs() < 1e-9);
        assert_eq!(report.max_drift, 0.0);

        // Starting away from the posture, the first step closes the gap: drift is reported 0
        // after it, because a kinematic robot is exactly at its command after every step.
        let mut robot = KinematicRobot::new(vec!["a".into()], &[0.3], 0.01).unwrap();
        let report = hold_posture(&mut robot, &[0.1], 0.1).unwrap();
        assert_eq!(report.final_drift, vec![0.0]);
        assert_eq!(report.steps, 10);
    }

    #[test]
    fn refused_command_is_an_error() {
        let mut robot = KinematicRobot::new(vec!["a".into()], &[0.0], 0.01).unwrap();
        assert!(hold_posture(&mut robot, &[0.0, 1.0], 1.0).is_err());
    }
}
