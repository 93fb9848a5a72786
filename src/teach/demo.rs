//! The recorded demonstration of `taskc teach`: the end-effector's physical pose every tick,
//! trimmed to rest-to-rest, and how close it came to the operator's targets. Pure: no
//! simulator, no files.

use taskc_runtime::dmp::Sample as DmpSample;
use taskc_runtime::dmp::library::Primitive;
use taskc_runtime::quat;

/// One tick of the demonstration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Controller time, s.
    pub time: f64,
    /// The end-effector's physical position, m (world frame).
    pub position: [f64; 3],
    /// Its orientation, unit quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
    /// The operator's hand target, when the hand holds the gripper.
    pub target: Option<[f64; 3]>,
}

/// When the end-effector counts as moving: faster than [`LINEAR_SPEED`] or turning faster than
/// [`ANGULAR_SPEED`] for [`MOVING_TICKS`] ticks in a row.
pub const LINEAR_SPEED: f64 = 0.005;
/// Angular speed threshold, rad/s.
pub const ANGULAR_SPEED: f64 = 0.05;
/// Consecutive ticks above a threshold that make a motion.
pub const MOVING_TICKS: usize = 3;
/// Rest kept on each side of the motion, s.
pub const PADDING: f64 = 0.1;
/// The shortest demonstration fitted, s (trimmed, padding included).
pub const MIN_DURATION: f64 = 0.3;

/// Linear (m/s) and angular (rad/s) speed from sample `a` to `b`.
pub fn speeds(a: &Sample, b: &Sample) -> (f64, f64) {
    let dt = (b.time - a.time).max(1e-12);
    let d = dist(a.position, b.position);
    (d / dt, angle(&a.orientation, &b.orientation) / dt)
}

/// Distance between two points, m.
pub fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A stretch of motion counts only if it takes the end-effector this far from where the
/// stretch began, m (the arm's sag as the run starts, about 4 mm, is no demonstration)…
pub const MIN_TRAVEL: f64 = 0.01;
/// … or turns it this far, rad.
pub const MIN_TURN: f64 = 0.05;

/// Why a demonstration cannot be fitted.
#[derive(Debug, Clone, PartialEq)]
pub enum TrimError {
    /// No stretch of motion took the end-effector [`MIN_TRAVEL`] or [`MIN_TURN`] away.
    NeverMoved {
        /// The fastest it went, m/s.
        max_speed: f64,
        /// The farthest it got from where it was at the start, m.
        farthest: f64,
        /// Seconds recorded.
        recorded: f64,
    },
    /// The motion is shorter than [`MIN_DURATION`].
    TooShort {
        /// Its trimmed duration, s.
        duration: f64,
    },
}

impl std::fmt::Display for TrimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrimError::NeverMoved {
                max_speed,
                farthest,
                recorded,
            } => write!(
                f,
                "the end-effector never moved: in {recorded:.2} s no stretch of motion (faster \
                 than {} mm/s or {ANGULAR_SPEED} rad/s for {MOVING_TICKS} ticks in a row) took it \
                 {} mm or {MIN_TURN} rad from where it began (fastest {:.1} mm/s, farthest \
                 {:.1} mm from the start); check that the operator's script moves the hand and \
                 that the spec's `ft_sensor` dead-bands are below the operator's push",
                LINEAR_SPEED * 1e3,
                MIN_TRAVEL * 1e3,
                max_speed * 1e3,
                farthest * 1e3
            ),
            TrimError::TooShort { duration } => write!(
                f,
                "the demonstration is {duration:.3} s from rest to rest, shorter than \
                 {MIN_DURATION} s: a DMP needs a motion to fit; let the operator move longer"
            ),
        }
    }
}

/// The angle between two unit quaternions `[w, x, y, z]`, rad.
fn angle(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    2.0 * dot.abs().min(1.0).acos()
}

/// The samples of the motion from rest to rest, as an index range. A stretch of motion is a
/// run of at least [`MOVING_TICKS`] consecutive ticks above a speed threshold
/// ([`LINEAR_SPEED`], [`ANGULAR_SPEED`]); it counts if it takes the end-effector [`MIN_TRAVEL`]
/// or [`MIN_TURN`] from where it began. The demonstration runs from the first such stretch's
/// start to the last one's end, widened by [`PADDING`] on each side (within the recording).
pub fn trim(samples: &[Sample]) -> Result<std::ops::Range<usize>, TrimError> {
    // moving[k]: from sample k to k + 1.
    let moving: Vec<bool> = samples
        .windows(2)
        .map(|w| {
            let (v, w) = speeds(&w[0], &w[1]);
            v > LINEAR_SPEED || w > ANGULAR_SPEED
        })
        .collect();
    let mut first: Option<usize> = None;
    let mut last: Option<usize> = None;
    let mut k = 0;
    while k < moving.len() {
        if !moving[k] {
            k += 1;
            continue;
        }
        let mut end = k;
        while end < moving.len() && moving[end] {
            end += 1;
        }
        // Samples k..=end.
        if end - k >= MOVING_TICKS {
            let from = &samples[k];
            let significant = samples[k..=end].iter().any(|s| {
                dist(s.position, from.position) >= MIN_TRAVEL
                    || angle(&s.orientation, &from.orientation) >= MIN_TURN
            });
            if significant {
                first.get_or_insert(k);
                last = Some(end);
            }
        }
        k = end;
    }
    let (Some(first), Some(last)) = (first, last) else {
        let max_speed = samples
            .windows(2)
            .map(|w| speeds(&w[0], &w[1]).0)
            .fold(0.0, f64::max);
        let farthest = samples.first().map_or(0.0, |a| {
            samples
                .iter()
                .map(|s| dist(s.position, a.position))
                .fold(0.0, f64::max)
        });
        let recorded = match (samples.first(), samples.last()) {
            (Some(a), Some(b)) => b.time - a.time,
            _ => 0.0,
        };
        return Err(TrimError::NeverMoved {
            max_speed,
            farthest,
            recorded,
        });
    };
    let t_start = samples[first].time - PADDING;
    let t_end = samples[last].time + PADDING;
    let start = samples.partition_point(|s| s.time < t_start);
    let end = samples.partition_point(|s| s.time <= t_end);
    let duration = samples[end - 1].time - samples[start].time;
    if duration < MIN_DURATION {
        return Err(TrimError::TooShort { duration });
    }
    Ok(start..end)
}

/// One target of the operator's hand and how close the end-effector came to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// The target, m.
    pub target: [f64; 3],
    /// When the hand's target arrived there, s.
    pub at: f64,
    /// Until when the hand kept it there, s.
    pub until: f64,
    /// The end-effector's distance from it at `until`, m.
    pub final_distance: f64,
    /// The closest the end-effector came to it in `[at, until]`, m.
    pub closest: f64,
}

/// The targets the hand rested at (held for at least 0.2 s), in order, and the end-effector's
/// distance from each.
pub fn targets(samples: &[Sample]) -> Vec<Reached> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < samples.len() {
        let Some(target) = samples[k].target else {
            k += 1;
            continue;
        };
        // The run of ticks whose target stays within 0.1 mm of this one.
        let mut end = k;
        while end + 1 < samples.len()
            && samples[end + 1]
                .target
                .is_some_and(|t| dist(t, target) < 1e-4)
        {
            end += 1;
        }
        let (at, until) = (samples[k].time, samples[end].time);
        if until - at >= 0.2 {
            let closest = samples[k..=end]
                .iter()
                .map(|s| dist(s.position, target))
                .fold(f64::INFINITY, f64::min);
            out.push(Reached {
                target,
                at,
                until,
                final_distance: dist(samples[end].position, target),
                closest,
            });
        }
        k = end + 1;
    }
    // The first rest is where the hand took the gripper (its own position): not a target.
    if out
        .first()
        .is_some_and(|r| r.at <= samples.first().map_or(0.0, |s| s.time) + 0.05)
    {
        out.remove(0);
    }
    out
}

/// A pose primitive rolled out on a linear phase from its demonstrated start to its goal, at
/// `n` ≥ 2 evenly spaced phases: position (m) and orientation `[w, x, y, z]`. Empty for a
/// primitive without both parts.
pub fn rollout(primitive: &Primitive, n: usize) -> Vec<([f64; 3], [f64; 4])> {
    let (Some(p), Some(q)) = (primitive.position(), primitive.orientation()) else {
        return Vec::new();
    };
    let (mut p, mut q) = (p.clone(), q.clone());
    let tau = p.demo_tau();
    let mut s = DmpSample::zeros(3);
    (0..n.max(2))
        .map(|k| {
            let x = k as f64 / (n.max(2) - 1) as f64;
            p.eval(x, 1.0 / tau, 0.0, &mut s);
            let o = q.eval(x, 1.0 / tau, 0.0);
            ([s.y[0], s.y[1], s.y[2]], quat::to_wxyz(&o.q))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(time: f64, x: f64) -> Sample {
        Sample {
            time,
            position: [x, 0.0, 0.0],
            orientation: [1.0, 0.0, 0.0, 0.0],
            target: None,
        }
    }

    /// Rest for 1 s, move 10 cm at 0.1 m/s, rest for 1 s, at 500 Hz.
    fn rest_move_rest() -> Vec<Sample> {
        (0..1500)
            .map(|k| {
                let t = k as f64 * 0.002;
                at(t, 0.1 * (t - 1.0).clamp(0.0, 1.0))
            })
            .collect()
    }

    #[test]
    fn trims_to_the_motion_with_padding() {
        let s = rest_move_rest();
        let r = trim(&s).unwrap();
        let (t0, t1) = (s[r.start].time, s[r.end - 1].time);
        assert!((t0 - 0.9).abs() < 0.005, "{t0}");
        assert!((t1 - 2.1).abs() < 0.01, "{t1}");
    }

    #[test]
    fn a_demonstration_at_rest_is_refused() {
        let s: Vec<Sample> = (0..500)
            .map(|k| at(k as f64 * 0.002, 1e-6 * k as f64))
            .collect();
        assert!(matches!(trim(&s), Err(TrimError::NeverMoved { .. })));
        // Two fast ticks are not a motion.
        let mut s: Vec<Sample> = (0..500).map(|k| at(k as f64 * 0.002, 0.0)).collect();
        s[100].position[0] = 0.001;
        assert!(matches!(trim(&s), Err(TrimError::NeverMoved { .. })));
    }

    #[test]
    fn a_sag_before_the_motion_is_not_the_demonstration() {
        // 4 mm down over the first 0.2 s, rest, then the 10 cm move from 1 s.
        let mut s = rest_move_rest();
        for x in &mut s {
            x.position[2] = -0.004 * (x.time / 0.2).clamp(0.0, 1.0);
        }
        let r = trim(&s).unwrap();
        assert!((s[r.start].time - 0.9).abs() < 0.005, "{}", s[r.start].time);
        // The sag alone is no demonstration.
        let sag: Vec<Sample> = s.iter().copied().filter(|x| x.time < 0.8).collect();
        assert!(matches!(trim(&sag), Err(TrimError::NeverMoved { .. })));
    }

    #[test]
    fn a_short_motion_is_refused() {
        let s: Vec<Sample> = (0..500)
            .map(|k| {
                let t = k as f64 * 0.002;
                at(t, 0.1 * ((t - 0.5) / 0.05).clamp(0.0, 1.0))
            })
            .collect();
        assert!(
            matches!(trim(&s), Err(TrimError::TooShort { .. })),
            "{:?}",
            trim(&s)
        );
    }

    #[test]
    fn targets_report_the_distance_where_the_hand_rested() {
        let mut s = rest_move_rest();
        for x in &mut s {
            x.target = Some(if x.time < 1.0 {
                [0.0, 0.0, 0.0]
            } else if x.time < 2.0 {
                [0.1 * (x.time - 1.0), 0.0, 0.0]
            } else {
                [0.11, 0.0, 0.0]
            });
        }
        let r = targets(&s);
        assert_eq!(r.len(), 1, "{r:?}");
        assert!((r[0].final_distance - 0.01).abs() < 1e-9);
        assert!((r[0].at - 2.0).abs() < 0.003);
    }
}
