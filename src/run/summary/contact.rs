//! Contact that holds (a wiping or pressing spec): whether the hand, once it touched the scene,
//! stayed in contact, and how well each force task's measured force held its reference after
//! settling. Both are read against MuJoCo's contact solver, an independent source: the hand's
//! contact force ([`TickRow::contact_force`]) says when the hand touches, and its components
//! give the force the robot exerts beside the F/T signal path's estimate that the force task
//! itself reads.

use serde::Serialize;
use taskc_lang::ir;

use super::super::record::{RunMeta, TickRow};

/// The force statistics start this long after the hand's first contact, s.
pub const SETTLE_S: f64 = 1.5;
/// Half-width of the band around a force task's reference, N.
pub const BAND_N: f64 = 1.0;

/// The hand's contact with the scene, from MuJoCo's contact solver.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct HandContact {
    /// The first tick at which the solver put a force on the hand, s (`None`: never).
    pub first_s: Option<f64>,
    /// Ticks after that one with no contact force on the hand.
    pub lost_ticks: u64,
    /// The longest run of such ticks.
    pub longest_gap_ticks: u64,
    /// When the first of them was, s.
    pub first_lost_s: Option<f64>,
}

/// How one force task's force held its reference from [`SETTLE_S`] after the first contact.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ForceBand {
    /// Where the statistics start, s.
    pub from_s: f64,
    /// Half-width of the band, N.
    pub band_n: f64,
    /// Ticks counted.
    pub ticks: u64,
    /// The force the task reads (its physical state: the F/T estimate, for an indirect force
    /// less its value at the first tick): RMS of ‖reference − force‖ over its force axes, N.
    pub rms_n: f64,
    /// Its largest ‖reference − force‖, N.
    pub peak_n: f64,
    /// Share of the ticks within the band, %.
    pub within_percent: f64,
    /// The same three for the force of MuJoCo's contact solver on the hand (the robot's force on
    /// the scene), when every force axis of the task is a world axis: RMS, N.
    pub solver_rms_n: Option<f64>,
    /// Largest, N.
    pub solver_peak_n: Option<f64>,
    /// Within the band, %.
    pub solver_within_percent: Option<f64>,
}

/// Sums of one force task's errors: `[task's force, solver's force]`.
#[derive(Debug, Clone)]
struct BandCount {
    /// The task's axes in N, with their world component (0–2) if expressed in the world.
    axes: Vec<(usize, Option<usize>)>,
    ticks: u64,
    sum_sq: [f64; 2],
    peak: [f64; 2],
    within: [u64; 2],
}

/// The contact statistics of a run in progress.
#[derive(Debug, Clone)]
pub struct ContactCount {
    /// Whether the robot reports its hand's contact force at all.
    reported: bool,
    first: Option<f64>,
    lost: u64,
    gap: u64,
    longest_gap: u64,
    first_lost: Option<f64>,
    /// Per task: `Some` for a force task.
    bands: Vec<Option<BandCount>>,
}

impl ContactCount {
    /// Nothing counted.
    pub fn new(meta: &RunMeta) -> Self {
        let bands = meta
            .tasks
            .iter()
            .map(|t| {
                let force = matches!(
                    t.kind,
                    ir::TaskKind::ForceIndirect | ir::TaskKind::ForceMeasured
                );
                if !force {
                    return None;
                }
                let axes: Vec<(usize, Option<usize>)> = (0..t.axes.len())
                    .filter(|k| t.units[*k] == "N")
                    .map(|k| {
                        let world = t.world.get(k).copied().unwrap_or(false);
                        let component = ["x", "y", "z"].iter().position(|c| *c == t.axes[k]);
                        (k, component.filter(|_| world))
                    })
                    .collect();
                (!axes.is_empty()).then_some(BandCount {
                    axes,
                    ticks: 0,
                    sum_sq: [0.0; 2],
                    peak: [0.0; 2],
                    within: [0; 2],
                })
            })
            .collect();
        ContactCount {
            reported: meta.contact,
            first: None,
            lost: 0,
            gap: 0,
            longest_gap: 0,
            first_lost: None,
            bands,
        }
    }

    /// Adds the next tick.
    pub fn add(&mut self, r: &TickRow) {
        let Some(f) = r.contact_force else { return };
        if f.iter().any(|c| *c != 0.0) {
            self.first.get_or_insert(r.time);
            self.gap = 0;
        } else if self.first.is_some() {
            self.lost += 1;
            self.gap += 1;
            self.longest_gap = self.longest_gap.max(self.gap);
            self.first_lost.get_or_insert(r.time);
        }
        let Some(first) = self.first else { return };
        if r.time < first + SETTLE_S {
            return;
        }
        for (band, tr) in self.bands.iter_mut().zip(&r.tasks) {
            let Some(band) = band else { continue };
            let mut e = [0.0f64; 2];
            let mut solver = true;
            for &(k, component) in &band.axes {
                let reference = tr.reference.get(k).copied().unwrap_or(f64::NAN);
                let own = tr.physical_state.get(k).copied().unwrap_or(f64::NAN);
                e[0] += (reference - own).powi(2);
                match component {
                    // The solver's force is the scene's on the hand; the task's, the hand's on
                    // the scene.
                    Some(c) => e[1] += (reference + f[c]).powi(2),
                    None => solver = false,
                }
            }
            band.ticks += 1;
            for (i, e) in e.into_iter().enumerate() {
                if i == 1 && !solver {
                    continue;
                }
                let e = e.sqrt();
                band.sum_sq[i] += e * e;
                band.peak[i] = band.peak[i].max(e);
                band.within[i] += u64::from(e <= BAND_N);
            }
        }
    }

    /// The hand's contact, when the robot reports it.
    pub fn hand(&self) -> Option<HandContact> {
        self.reported.then_some(HandContact {
            first_s: self.first,
            lost_ticks: self.lost,
            longest_gap_ticks: self.longest_gap,
            first_lost_s: self.first_lost,
        })
    }

    /// Task `i`'s force band, when it is a force task and the run went past the settling time.
    pub fn band(&self, i: usize) -> Option<ForceBand> {
        let band = self.bands.get(i)?.as_ref()?;
        let first = self.first?;
        if band.ticks == 0 {
            return None;
        }
        let n = band.ticks as f64;
        let solver = band.axes.iter().all(|(_, c)| c.is_some());
        Some(ForceBand {
            from_s: first + SETTLE_S,
            band_n: BAND_N,
            ticks: band.ticks,
            rms_n: (band.sum_sq[0] / n).sqrt(),
            peak_n: band.peak[0],
            within_percent: 100.0 * band.within[0] as f64 / n,
            solver_rms_n: solver.then(|| (band.sum_sq[1] / n).sqrt()),
            solver_peak_n: solver.then_some(band.peak[1]),
            solver_within_percent: solver.then(|| 100.0 * band.within[1] as f64 / n),
        })
    }
}
