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

/// Counts the flips of the commanded joint velocities of `rows`.
#[cfg(test)]
pub fn chatter(meta: &RunMeta, rows: &[TickRow]) -> Chatter {
    let mut c = ChatterCount::new(meta);
    for r in rows {
        c.add(r);
    }
    c.finish(meta)
}

/// One joint's count as the run goes: the flips of the last window as a ring of bits.
#[derive(Debug, Clone)]
struct JointCount {
    floor: f64,
    previous: Option<f64>,
    flips: u64,
    /// Flip (1) or not (0) of the last `window` pairs of ticks, pair `p` at bit `p % window`.
    ring: Vec<u64>,
    in_window: u64,
    busiest: u64,
}

/// The chattering count of a run in progress: per joint, its flips, and the busiest window of
/// one second, sliding one tick at a time over a ring of one bit per pair of ticks in the
/// window (its memory depends on the rate, not on the run's length).
#[derive(Debug, Clone)]
pub struct ChatterCount {
    window: usize,
    ticks: u64,
    pairs: u64,
    joints: Vec<JointCount>,
}

impl ChatterCount {
    /// Nothing counted.
    pub fn new(meta: &RunMeta) -> Self {
        let window = ((WINDOW_S / meta.dt).round() as usize).max(1);
        ChatterCount {
            window,
            ticks: 0,
            pairs: 0,
            joints: meta
                .joints
                .iter()
                .map(|m| JointCount {
                    floor: SPEED_FLOOR * m.velocity,
                    previous: None,
                    flips: 0,
                    ring: vec![0; window.div_ceil(64)],
                    in_window: 0,
                    busiest: 0,
                })
                .collect(),
        }
    }

    /// Adds the next tick.
    pub fn add(&mut self, row: &TickRow) {
        let first = self.ticks == 0;
        self.ticks += 1;
        let w = self.window as u64;
        let p = self.pairs;
        for (j, c) in self.joints.iter_mut().enumerate() {
            let now = row.qd_virtual.get(j).copied();
            let before = std::mem::replace(&mut c.previous, now);
            if first {
                continue;
            }
            let flipped = matches!((before, now),
                (Some(a), Some(b)) if a * b < 0.0 && a.abs().max(b.abs()) >= c.floor);
            let slot = (p % w) as usize;
            let (word, bit) = (slot / 64, 1u64 << (slot % 64));
            if p >= w && c.ring[word] & bit != 0 {
                c.in_window -= 1;
            }
            if flipped {
                c.ring[word] |= bit;
                c.in_window += 1;
                c.flips += 1;
            } else {
                c.ring[word] &= !bit;
            }
            if p + 1 >= w {
                c.busiest = c.busiest.max(c.in_window);
            }
        }
        if !first {
            self.pairs += 1;
        }
    }

    /// The chattering of every joint.
    pub fn finish(&self, meta: &RunMeta) -> Chatter {
        let pairs = self.pairs as usize;
        let window = self.window.clamp(1, pairs.max(1));
        let window_s = window as f64 * meta.dt;
        let joints = meta
            .joints
            .iter()
            .zip(&self.joints)
            .map(|(m, c)| {
                // Shorter than a window: the whole run is the window.
                let busiest = if pairs < self.window {
                    c.flips
                } else {
                    c.busiest
                };
                let peak_flips_per_s = busiest as f64 / window_s;
                JointChatter {
                    joint: m.name.clone(),
                    flips: c.flips,
                    peak_flips_per_s,
                    chattering: peak_flips_per_s > FLIPS_PER_S && busiest >= MIN_FLIPS,
                }
            })
            .collect();
        Chatter {
            speed_floor: SPEED_FLOOR,
            threshold_flips_per_s: FLIPS_PER_S,
            joints,
        }
    }
}
