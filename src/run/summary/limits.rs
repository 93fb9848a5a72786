//! The worst joint-limit excess of a run, for the virtual robot (the command) and the physical
//! one: position outside [lower, upper], speed over the velocity limit, and acceleration —
//! consecutive velocities over Δt — over the model's acceleration limit. A joint whose model gives
//! no acceleration limit has no excess; its peak acceleration is reported instead.

use serde::Serialize;

use super::super::record::{JointMeta, RunMeta, TickRow};

/// An excess this small is rounding (the controller clamps at the limits): not reported.
const ROUNDING: f64 = 1e-9;

/// The worst value of one quantity over the joints and the ticks.
#[derive(Debug, Clone, Serialize, PartialEq, Default)]
pub struct Worst {
    /// The value (0 when no limit was exceeded by more than 1e-9).
    pub value: f64,
    /// Its unit (`m`, `rad/s`, `rad/s^2`, …), with the joint; `None` when the value is 0.
    pub unit: Option<String>,
    /// The joint; `None` when the value is 0.
    pub joint: Option<String>,
    /// When, s (the time of the tick, or of the later of two ticks for an acceleration).
    pub time_s: Option<f64>,
}

impl Worst {
    /// Keeps `value` if it is the worst so far; `unit` is only written then (this runs per
    /// joint and tick: a unit formatted every time was 8 % of Table 3.3's loop).
    fn offer(&mut self, value: f64, joint: &JointMeta, unit: impl FnOnce() -> String, time: f64) {
        if value > self.value.max(ROUNDING) {
            *self = Worst {
                value,
                unit: Some(unit()),
                joint: Some(joint.name.clone()),
                time_s: Some(time),
            };
        }
    }
}

/// The worst excesses of one robot, virtual or physical.
#[derive(Debug, Clone, Serialize, PartialEq, Default)]
pub struct RobotLimits {
    /// Largest distance of a joint outside [lower, upper], m or rad.
    pub position_excess: Worst,
    /// Largest |q̇| over the velocity limit.
    pub velocity_excess: Worst,
    /// Largest |q̈| over the acceleration limit, among the joints that have one; `None` when no
    /// joint has one.
    pub acceleration_excess: Option<Worst>,
    /// Largest |q̈| among the joints without an acceleration limit; `None` when every joint has
    /// one.
    pub acceleration_peak: Option<Worst>,
}

/// The worst excesses of both robots.
#[derive(Debug, Clone, Serialize, PartialEq, Default)]
pub struct JointLimits {
    /// The virtual robot: the command.
    #[serde(rename = "virtual")]
    pub virtual_robot: RobotLimits,
    /// The physical robot.
    pub physical: RobotLimits,
}

fn rate(unit: &str) -> String {
    format!("{unit}/s")
}

fn accel(unit: &str) -> String {
    format!("{unit}/s^2")
}

/// The worst excesses of one robot as the run goes: the worst so far and the last tick's
/// velocities (for the accelerations).
#[derive(Debug, Clone)]
struct RobotCount {
    out: RobotLimits,
    previous: Option<Vec<f64>>,
}

impl RobotCount {
    fn new(meta: &RunMeta) -> Self {
        let any_limit = meta.joints.iter().any(|j| j.acceleration.is_some());
        let any_free = meta.joints.iter().any(|j| j.acceleration.is_none());
        RobotCount {
            out: RobotLimits {
                acceleration_excess: any_limit.then(Worst::default),
                acceleration_peak: any_free.then(Worst::default),
                ..RobotLimits::default()
            },
            previous: None,
        }
    }

    fn add(&mut self, meta: &RunMeta, time: f64, q: &[f64], qd: &[f64]) {
        let out = &mut self.out;
        for (j, m) in meta.joints.iter().enumerate() {
            if let Some(&x) = q.get(j) {
                let over = (m.lower - x).max(x - m.upper);
                out.position_excess.offer(over, m, || m.unit.into(), time);
            }
            let Some(&v) = qd.get(j) else { continue };
            out.velocity_excess
                .offer(v.abs() - m.velocity, m, || rate(m.unit), time);
            let Some(&before) = self.previous.as_ref().and_then(|p| p.get(j)) else {
                continue;
            };
            let a = (v - before).abs() / meta.dt;
            let worst = match m.acceleration {
                Some(limit) => out.acceleration_excess.as_mut().map(|w| (w, a - limit)),
                None => out.acceleration_peak.as_mut().map(|w| (w, a)),
            };
            if let Some((w, value)) = worst {
                w.offer(value, m, || accel(m.unit), time);
            }
        }
        let p = self.previous.get_or_insert_with(Vec::new);
        p.clear();
        p.extend_from_slice(qd);
    }
}

/// The worst excesses of both robots as the run goes.
#[derive(Debug, Clone)]
pub struct LimitsCount {
    virtual_robot: RobotCount,
    physical: RobotCount,
}

impl LimitsCount {
    /// Nothing counted.
    pub fn new(meta: &RunMeta) -> Self {
        LimitsCount {
            virtual_robot: RobotCount::new(meta),
            physical: RobotCount::new(meta),
        }
    }

    /// Adds the next tick.
    pub fn add(&mut self, meta: &RunMeta, r: &TickRow) {
        self.virtual_robot
            .add(meta, r.time, &r.q_virtual, &r.qd_virtual);
        self.physical
            .add(meta, r.time, &r.q_physical, &r.qd_physical);
    }

    /// The worst excesses so far.
    pub fn finish(&self) -> JointLimits {
        JointLimits {
            virtual_robot: self.virtual_robot.out.clone(),
            physical: self.physical.out.clone(),
        }
    }
}

/// The worst excesses of the virtual and the physical robot over `rows`.
#[cfg(test)]
pub fn joint_limits(meta: &RunMeta, rows: &[TickRow]) -> JointLimits {
    let mut c = LimitsCount::new(meta);
    for r in rows {
        c.add(meta, r);
    }
    c.finish()
}
