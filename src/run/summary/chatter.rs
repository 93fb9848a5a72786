//! Chattering of the command: per joint, the sign flips of the commanded joint velocity q̇
//! between consecutive ticks. A flip between two values both below [`SPEED_FLOOR`] of the
//! joint's velocity limit is noise about standing still and does not count. A joint chatters
//! when, in its busiest second (the whole run, if shorter), it flips more than
//! [`FLIPS_PER_S`] times per second and at least [`MIN_FLIPS`] times: 2 % of the ticks at
//! 500 Hz. A motion that reverses a few times, or settles, does not.

use serde::Serialize;

use super::super::record::{RunMeta, TickRow};

/// Flips below this share of the velocity limit on both sides are ignored.
pub const SPEED_FLOOR: f64 = 1e-3;
/// More flips per second than this, in the busiest second, is chattering.
pub const FLIPS_PER_S: f64 = 10.0;
/// Fewer flips than this are never chattering (a short run's few reversals).
pub const MIN_FLIPS: u64 = 3;
/// The window of the busiest-second count, s.
const WINDOW_S: f64 = 1.0;

/// One joint's sign flips.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct JointChatter {
    /// The joint.
    pub joint: String,
    /// Sign flips of its commanded velocity over the run.
    pub flips: u64,
    /// Flips in its busiest second (or the whole run, if shorter), per second.
    pub peak_flips_per_s: f64,
    /// Whether that is chattering: over [`FLIPS_PER_S`], and at least [`MIN_FLIPS`] flips in
    /// that second.
    pub chattering: bool,
}

/// The chattering of every joint, with the rule it was judged by.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Chatter {
    /// Flips with both values below this share of the velocity limit are not counted.
    pub speed_floor: f64,
    /// A joint chatters with more flips per second than this in its busiest second.
    pub threshold_flips_per_s: f64,
    /// Per joint, in the order of q.
    pub joints: Vec<JointChatter>,
}

impl Chatter {
    /// The joints that chatter.
    pub fn chattering(&self) -> impl Iterator<Item = &JointChatter> {
        self.joints.iter().filter(|j| j.chattering)
    }
}

/// Counts the flips of the commanded joint velocities.
pub fn chatter(meta: &RunMeta, rows: &[TickRow]) -> Chatter {
    let pairs = rows.len().saturating_sub(1);
    let window = ((WINDOW_S / meta.dt).round() as usize).clamp(1, pairs.max(1));
    let window_s = window as f64 * meta.dt;
    let joints = meta
        .joints
        .iter()
        .enumerate()
        .map(|(j, m)| {
            let floor = SPEED_FLOOR * m.velocity;
            let flipped: Vec<bool> = rows
                .windows(2)
                .map(|w| match (w[0].qd_virtual.get(j), w[1].qd_virtual.get(j)) {
                    (Some(&a), Some(&b)) => a * b < 0.0 && a.abs().max(b.abs()) >= floor,
                    _ => false,
                })
                .collect();
            let flips = flipped.iter().filter(|f| **f).count() as u64;
            // The busiest window, sliding one tick at a time.
            let mut count = flipped.iter().take(window).filter(|f| **f).count();
            let mut busiest = count;
            for k in window..flipped.len() {
                count += usize::from(flipped[k]);
                count -= usize::from(flipped[k - window]);
                busiest = busiest.max(count);
            }
            let peak_flips_per_s = busiest as f64 / window_s;
            JointChatter {
                joint: m.name.clone(),
                flips,
                peak_flips_per_s,
                chattering: peak_flips_per_s > FLIPS_PER_S && busiest as u64 >= MIN_FLIPS,
            }
        })
        .collect();
    Chatter {
        speed_floor: SPEED_FLOOR,
        threshold_flips_per_s: FLIPS_PER_S,
        joints,
    }
}
