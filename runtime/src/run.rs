//! The control loop (thesis 1.2, Alg. 3): at the controller's rate, tick the controller with the
//! physical robot's state, command the virtual positions, and step the physical robot (several
//! physics steps per tick when its timestep is shorter).

use std::time::Instant;

use thiserror::Error;

use crate::controller::{Controller, ControllerError, Event, TickOutput};
use crate::robot::{PhysicalRobot, RobotError, RobotState};

/// Why a run stopped early.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RunError {
    /// The controller refused the robot's state.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
    /// The robot refused a command or became unstable.
    #[error("robot: {0}")]
    Robot(#[from] RobotError),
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

/// What a run measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunStats {
    /// Control ticks.
    pub ticks: u64,
    /// Simulated time, s.
    pub sim_time: f64,
    /// Wall time, s.
    pub wall_time: f64,
    /// Wall time of each `tick` call alone, µs (for medians and percentiles).
    pub tick_micros: Vec<f64>,
    /// Ticks that ended in the safe hold (QP failed, non-finite data, projector error).
    pub fallbacks: u64,
}

impl RunStats {
    /// Simulated over wall time.
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_time > 0.0 {
            self.sim_time / self.wall_time
        } else {
            f64::INFINITY
        }
    }

    /// The p-quantile (0..=1) of the tick times, µs.
    pub fn tick_quantile(&self, p: f64) -> f64 {
        let mut v = self.tick_micros.clone();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * p.clamp(0.0, 1.0)).round() as usize]
    }
}

/// Runs `controller` on `robot` for `duration` seconds. `observe` sees every tick's output and
/// the physical state the tick used (for logs); an error stops the run, and what was observed so
/// far stays observed.
pub fn run(
    controller: &mut Controller,
    robot: &mut dyn PhysicalRobot,
    dt: f64,
    duration: f64,
    mut observe: impl FnMut(&TickOutput, &RobotState),
) -> Result<RunStats, RunError> {
    let per_tick = (dt / robot.timestep()).round();
    if per_tick < 1.0 || ((per_tick * robot.timestep()) - dt).abs() > 1e-9 {
        return Err(RunError::Rates {
            control: dt,
            robot: robot.timestep(),
        });
    }
    let per_tick = per_tick as usize;
    let ticks = (duration / dt).round().max(0.0) as u64;
    let mut stats = RunStats {
        tick_micros: Vec::with_capacity(ticks as usize),
        ..RunStats::default()
    };
    let start = Instant::now();
    let t0 = robot.state().time;
    for _ in 0..ticks {
        let t = Instant::now();
        let out = controller.tick(robot.state())?;
        stats.tick_micros.push(t.elapsed().as_secs_f64() * 1e6);
        if out.events.iter().any(|e| {
            matches!(
                e,
                Event::QpFailed(_) | Event::NonFinite | Event::ProjectorFailed
            )
        }) {
            stats.fallbacks += 1;
        }
        observe(out, robot.state());
        robot.command_positions(&out.q)?;
        for _ in 0..per_tick {
            robot.step()?;
        }
        stats.ticks += 1;
    }
    stats.wall_time = start.elapsed().as_secs_f64();
    stats.sim_time = robot.state().time - t0;
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerConfig;
    use crate::robot::KinematicRobot;
    use crate::specs::{Table, tiago_controller};
    use nalgebra::{UnitQuaternion, Vector3};
    use taskc_stdlib::tiago;

    fn controller() -> Controller {
        tiago_controller(
            Table::T3_2,
            &tiago::HOME,
            Vector3::new(0.3, 0.0, 0.8),
            UnitQuaternion::identity(),
            ControllerConfig::default(),
        )
        .unwrap()
    }

    #[test]
    fn runs_for_the_duration_and_observes_every_tick() {
        let mut c = controller();
        let mut r = KinematicRobot::new(
            tiago::JOINTS.map(String::from).to_vec(),
            &tiago::HOME,
            0.001,
        )
        .unwrap();
        let mut seen = 0;
        let stats = run(&mut c, &mut r, 0.002, 0.5, |_, _| seen += 1).unwrap();
        assert_eq!((stats.ticks, seen), (250, 250));
        assert!(
            (stats.sim_time - 0.5).abs() < 1e-9,
            "two robot steps per tick"
        );
        assert_eq!(stats.fallbacks, 0);
        assert!(stats.tick_quantile(0.5) > 0.0);
    }

    #[test]
    fn mismatched_rates_are_an_error() {
        let mut c = controller();
        let mut r = KinematicRobot::new(
            tiago::JOINTS.map(String::from).to_vec(),
            &tiago::HOME,
            0.0015,
        )
        .unwrap();
        assert!(matches!(
            run(&mut c, &mut r, 0.002, 0.1, |_, _| {}),
            Err(RunError::Rates { .. })
        ));
    }
}
