//! Calibrating the wrist F/T sensor on the simulated TIAGo (thesis Sec. 3.2.1): static poses
//! of the wrist spread over the sphere of gravity directions, the sensor read through a
//! [`SensorModel`] and averaged, and the model's own mass and centre of mass beyond the sensor
//! to compare the fit with.
//!
//! The poses move arm joints 5–7 from home (the wrist turns the sensor; the arm stays where it
//! is). Candidates on a grid inside the joint limits are ranked by MuJoCo's kinematics: the
//! first is home, each next the candidate whose gravity direction in the sensor frame is
//! farthest from those chosen (farthest-point sampling on the sphere). The robot then visits
//! them in that order: a smooth move (3s² − 2s³ in time), a settle, and the average of the
//! sensor over the last stretch. The sensor is read at every physics step, moves included, so
//! its drift runs on as on a real robot.

use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{Matrix3, Vector3};
use taskc_runtime::ft::{SensorError, SensorModel, SensorModelSettings, StaticSample};
use taskc_runtime::{PhysicalRobot, RobotError, Wrench};
use taskc_stdlib::tiago;
use thiserror::Error;

use crate::robot::Simulation;

/// The arm joints the poses move (indices into [`tiago::JOINTS`]: arm_5, arm_6, arm_7).
pub const WRIST_JOINTS: [usize; 3] = [5, 6, 7];

/// Kept from the joint limits, rad.
const LIMIT_MARGIN: f64 = 0.15;

/// A joint slower than this counts as still, rad/s (m/s for the torso).
pub const STILL_RAD_S: f64 = 1e-3;

/// The longest wait for the joints to be still, beyond `settle_s`, s.
const MAX_EXTRA_SETTLE_S: f64 = 5.0;

/// Grid points per wrist joint among the candidates.
const GRID: usize = 9;

/// How a calibration run goes.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSettings {
    /// The number of static poses (at least 3; 12–24 is usual).
    pub poses: usize,
    /// The sensor's noise seed.
    pub seed: u64,
    /// The sensor (default [`SensorModelSettings::mini45`]).
    pub sensor: SensorModelSettings,
    /// The move from one pose to the next, s.
    pub move_s: f64,
    /// The wait at a pose before averaging, s.
    pub settle_s: f64,
    /// The averaging at a pose, s.
    pub average_s: f64,
    /// The fastest a joint target moves, rad/s (a long move takes longer than `move_s`).
    pub max_speed_rad_s: f64,
}

impl Default for CalibrationSettings {
    /// 16 poses, seed 0, a Mini45, moves of 1 s or at 1 rad/s, 0.5 s settling (longer until
    /// every joint is below [`STILL_RAD_S`]), 0.3 s averages.
    fn default() -> Self {
        CalibrationSettings {
            poses: 16,
            seed: 0,
            sensor: SensorModelSettings::mini45(),
            move_s: 1.0,
            settle_s: 0.5,
            average_s: 0.3,
            max_speed_rad_s: 1.0,
        }
    }
}

/// Why a calibration run failed.
#[derive(Debug, Error)]
pub enum CalibrateError {
    /// The sensor settings were refused.
    #[error("sensor model: {0}")]
    Sensor(#[from] SensorError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Robot(#[from] RobotError),
    /// Fewer than three poses asked for, or a time that is not positive.
    #[error("{0}")]
    Settings(String),
}

/// One pose measured: the sample and how still the arm was.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The joint targets.
    pub q: [f64; tiago::DOF],
    /// The sensor's rotation and averaged reading.
    pub sample: StaticSample,
    /// The largest joint speed during the average, rad/s or m/s.
    pub max_speed: f64,
    /// The sensor's twist (J·q̇, linear over angular) at the last step of the average.
    pub twist: [f64; 6],
    /// The sensor model's drift averaged over the same steps (what a simulation can tell and a
    /// real sensor cannot), N and N·m per axis.
    pub drift: [f64; 6],
}

/// The mass beyond the sensor and its centre of mass, from the MuJoCo model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// Σ mass of the bodies in the subtree of the F/T site's body, kg.
    pub mass_kg: f64,
    /// Their centre of mass in the sensor (site) frame, m.
    pub com_sensor_m: [f64; 3],
    /// The number of bodies summed.
    pub bodies: usize,
}

/// The model's true payload at the current state: the bodies of the F/T site's body's
/// subtree (MuJoCo's force sensor measures the force on that subtree).
pub fn true_payload(sim: &Simulation) -> Payload {
    let model = sim.model();
    let site = sim.ft_site();
    let root = model.site_bodyid().get(site).copied().unwrap_or(0);
    let parent = model.body_parentid();
    let (mut mass, mut moment, mut bodies) = (0.0, Vector3::zeros(), 0);
    for (b, &m) in model.body_mass().iter().enumerate() {
        let Ok(id) = i32::try_from(b) else { continue };
        if !in_subtree(parent, root, id) {
            continue;
        }
        let pose = sim.body_pose(b);
        let r = Matrix3::from_row_slice(&pose.rot);
        let com = Vector3::from(pose.pos) + r * Vector3::from(model.body_ipos()[b]);
        mass += m;
        moment += m * com;
        bodies += 1;
    }
    let ft = sim.ft_pose();
    let r = Matrix3::from_row_slice(&ft.rot);
    let com_world = if mass > 0.0 {
        moment / mass
    } else {
        Vector3::from(ft.pos)
    };
    let com = r.transpose() * (com_world - Vector3::from(ft.pos));
    Payload {
        mass_kg: mass,
        com_sensor_m: com.into(),
        bodies,
    }
}

/// The names of the bodies [`true_payload`] sums, for messages.
pub fn payload_bodies(sim: &Simulation) -> Vec<String> {
    let model = sim.model();
    let root = model.site_bodyid().get(sim.ft_site()).copied().unwrap_or(0);
    let parent = model.body_parentid();
    (0..parent.len())
        .filter(|&b| i32::try_from(b).is_ok_and(|id| in_subtree(parent, root, id)))
        .map(|b| {
            model
                .id_to_name(MjtObjBase::mjOBJ_BODY, b)
                .unwrap_or("(unnamed)")
                .to_string()
        })
        .collect()
}

/// Whether body `b` is `root` or below it (`parent`: MuJoCo's `body_parentid`).
fn in_subtree(parent: &[i32], root: i32, mut b: i32) -> bool {
    // Walk up to the world (body 0); bodies form a tree, so this ends.
    for _ in 0..parent.len() {
        if b == root {
            return true;
        }
        if b <= 0 {
            return false;
        }
        b = usize::try_from(b)
            .ok()
            .and_then(|i| parent.get(i).copied())
            .unwrap_or(0);
    }
    false
}

/// `n` wrist poses around home whose gravity directions in the sensor frame are spread over
/// the sphere (see the module doc). Leaves the simulation at home, at rest.
pub fn calibration_poses(sim: &mut Simulation, n: usize) -> Vec<[f64; tiago::DOF]> {
    let model = sim.model();
    let ranges: Vec<[f64; 2]> = WRIST_JOINTS
        .iter()
        .map(|&j| {
            model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, tiago::JOINTS[j])
                .and_then(|id| model.jnt_range().get(id).copied())
                .unwrap_or([-1.5, 1.5])
        })
        .collect();
    let axis = |k: usize| -> Vec<f64> {
        let [lo, hi] = ranges[k];
        let (lo, hi) = (lo + LIMIT_MARGIN, hi - LIMIT_MARGIN);
        (0..GRID)
            .map(|i| lo + (hi - lo) * i as f64 / (GRID - 1) as f64)
            .collect()
    };
    let (a5, a6, a7) = (axis(0), axis(1), axis(2));
    let down = Vector3::new(0.0, 0.0, -1.0);
    let direction = |sim: &mut Simulation, q: &[f64; tiago::DOF]| {
        sim.set_joint_positions(q);
        let r = Matrix3::from_row_slice(&sim.ft_pose().rot);
        r.transpose() * down
    };
    let mut candidates = vec![(tiago::HOME, direction(sim, &tiago::HOME))];
    for &x in &a5 {
        for &y in &a6 {
            for &z in &a7 {
                let mut q = tiago::HOME;
                q[WRIST_JOINTS[0]] = x;
                q[WRIST_JOINTS[1]] = y;
                q[WRIST_JOINTS[2]] = z;
                let d = direction(sim, &q);
                candidates.push((q, d));
            }
        }
    }
    sim.set_joint_positions(&tiago::HOME);
    let mut chosen: Vec<([f64; tiago::DOF], Vector3<f64>)> = vec![candidates[0]];
    // The nearest chosen direction's cosine, per candidate.
    let mut nearest: Vec<f64> = candidates
        .iter()
        .map(|(_, d)| d.dot(&candidates[0].1))
        .collect();
    while chosen.len() < n {
        let Some((best, _)) = nearest.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) else {
            break;
        };
        let pick = candidates[best];
        chosen.push(pick);
        for (c, (_, d)) in nearest.iter_mut().zip(&candidates) {
            *c = c.max(d.dot(&pick.1));
        }
    }
    // Visit them nearest first (in the joints' largest move), home first.
    let mut left: Vec<[f64; tiago::DOF]> = chosen.into_iter().map(|(q, _)| q).collect();
    let mut order = Vec::with_capacity(left.len());
    let mut at = tiago::HOME;
    while !left.is_empty() {
        let distance = |q: &[f64; tiago::DOF]| {
            q.iter()
                .zip(&at)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let next = (0..left.len())
            .min_by(|&a, &b| distance(&left[a]).total_cmp(&distance(&left[b])))
            .unwrap_or(0);
        at = left.swap_remove(next);
        order.push(at);
    }
    order
}

/// Reads the sensor at every physics step: moves the servos' targets smoothly from `from` to
/// `to` over `settings.move_s`, waits `settle_s`, and averages over `average_s`.
pub fn measure(
    sim: &mut Simulation,
    sensor: &mut SensorModel,
    from: &[f64; tiago::DOF],
    to: &[f64; tiago::DOF],
    settings: &CalibrationSettings,
) -> Result<Measured, CalibrateError> {
    let dt = sim.timestep();
    let steps = |s: f64| (s / dt).round().max(1.0) as usize;
    let distance = from
        .iter()
        .zip(to)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let moving = steps(settings.move_s.max(distance / settings.max_speed_rad_s));
    let mut target = *from;
    for i in 1..=moving {
        let s = i as f64 / moving as f64;
        let blend = s * s * (3.0 - 2.0 * s);
        for j in 0..tiago::DOF {
            target[j] = from[j] + (to[j] - from[j]) * blend;
        }
        sim.command_positions(&target)?;
        step_and_read(sim, sensor)?;
    }
    sim.command_positions(to)?;
    for _ in 0..steps(settings.settle_s) {
        step_and_read(sim, sensor)?;
    }
    let still = |sim: &Simulation| sim.state().qd.iter().all(|v| v.abs() < STILL_RAD_S);
    for _ in 0..steps(MAX_EXTRA_SETTLE_S) {
        if still(sim) {
            break;
        }
        step_and_read(sim, sensor)?;
    }
    let averaging = steps(settings.average_s);
    let (mut sum, mut drift, mut max_speed) = ([0.0; 6], [0.0; 6], 0.0_f64);
    for _ in 0..averaging {
        let y = step_and_read(sim, sensor)?;
        for (d, v) in drift.iter_mut().zip(sensor.drift()) {
            *d += v / averaging as f64;
        }
        for k in 0..3 {
            sum[k] += y.force[k];
            sum[3 + k] += y.torque[k];
        }
        max_speed = sim.state().qd.iter().fold(max_speed, |m, v| m.max(v.abs()));
    }
    let n = averaging as f64;
    let wrench = Wrench {
        force: [sum[0] / n, sum[1] / n, sum[2] / n],
        torque: [sum[3] / n, sum[4] / n, sum[5] / n],
    };
    Ok(Measured {
        q: *to,
        sample: StaticSample {
            rotation: sim.ft_pose().rot,
            wrench,
        },
        max_speed,
        twist: sensor_twist(sim),
        drift,
    })
}

/// One physics step, and the sensor's reading of the wrench after it.
pub fn step_and_read(sim: &mut Simulation, sensor: &mut SensorModel) -> Result<Wrench, RobotError> {
    sim.step()?;
    let ideal = sim.state().wrench.unwrap_or(Wrench {
        force: [0.0; 3],
        torque: [0.0; 3],
    });
    Ok(sensor.read(&ideal))
}

/// The F/T site's twist J·q̇ (linear m/s over angular rad/s, world frame).
pub fn sensor_twist(sim: &Simulation) -> [f64; 6] {
    let j = sim.site_jacobian(sim.ft_site());
    let qd = &sim.state().qd;
    let mut twist = [0.0; 6];
    for (r, row) in j.iter().enumerate() {
        twist[r] = row.iter().zip(qd).map(|(a, b)| a * b).sum();
    }
    twist
}

/// A sensor for `sim`: `settings` read at every physics step, noise from `seed`.
pub fn sensor_for(
    sim: &Simulation,
    settings: &SensorModelSettings,
    seed: u64,
) -> Result<SensorModel, SensorError> {
    SensorModel::new(settings.clone(), sim.timestep(), seed)
}

/// Drives `sim` (at rest at home) through `settings.poses` static poses and returns what the
/// sensor read at each, with the sensor (to measure on with the same drift).
pub fn collect(
    sim: &mut Simulation,
    settings: &CalibrationSettings,
) -> Result<(Vec<Measured>, SensorModel), CalibrateError> {
    if settings.poses < 3 {
        return Err(CalibrateError::Settings(format!(
            "{} pose(s) cannot calibrate the sensor: give at least 3 (12–24 is usual)",
            settings.poses
        )));
    }
    let times = [
        ("move", settings.move_s),
        ("joint speed", settings.max_speed_rad_s),
        ("settle", settings.settle_s),
        ("average", settings.average_s),
    ];
    for (what, t) in times {
        if !(t.is_finite() && t > 0.0) {
            return Err(CalibrateError::Settings(format!(
                "the {what} {t} must be positive"
            )));
        }
    }
    let mut sensor = sensor_for(sim, &settings.sensor, settings.seed)?;
    let poses = calibration_poses(sim, settings.poses);
    let mut from = tiago::HOME;
    sim.command_positions(&from)?;
    let mut out = Vec::with_capacity(poses.len());
    for q in poses {
        out.push(measure(sim, &mut sensor, &from, &q, settings)?);
        from = q;
    }
    Ok((out, sensor))
}
