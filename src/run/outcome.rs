//! What a `taskc run` keeps of its ticks and how it ends.
//!
//! Every tick goes to a [`Sink`]: the streamed summary ([`Summarizer`]), the decimated history
//! of the figures ([`History`], with `--plot`) and the count of ticks the robot was held
//! ([`Held`]); none of them grows with the run. The exit status then tells the shell how it
//! ended:
//!
//! | exit | when |
//! |---|---|
//! | 0 | the run reached its duration and the robot was held in at most [`HELD_SHARE`] of the ticks |
//! | 1 | the spec has errors or cannot run, a file cannot be read or written (the log too, mid-run), the run stopped early on a run-time error, or the robot was held (QP failed, projector failed) in more than [`HELD_SHARE`] of the ticks; a message says which |
//! | 2 | the command line is wrong |
//! | 129, 130, 143 | SIGHUP, SIGINT, SIGTERM stopped the run (128 + the signal) |

use taskc_runtime::controller::Event;
use taskc_runtime::qp::FailureKind;

use super::plot::History;
use super::record::{RunMeta, TickRow};
use super::summary::Summarizer;

/// A run whose robot was held in more than this share of its ticks fails (exit 1).
pub const HELD_SHARE: f64 = 0.05;
/// Exit status of a run whose robot was held too often.
pub const EXIT_HELD: u8 = 1;
/// A task value beyond this (SI units: 1000 km, 10⁶ rad, 10⁶ N) is out of any robot's range.
const ABSURD: f64 = 1e6;

/// The first tick at which the robot was held, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstHeld {
    /// Its index (0 = the first tick).
    pub tick: u64,
    /// Its time, s.
    pub time: f64,
    /// What held it.
    pub why: String,
    /// The task whose values are out of range then, with its largest value, if one is.
    pub task: Option<(String, f64)>,
}

/// The ticks whose command was the safe hold.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Held {
    /// Ticks held.
    pub ticks: u64,
    /// The first of them.
    pub first: Option<FirstHeld>,
}

impl Held {
    /// Counts `row`, the tick of index `tick`.
    pub fn add(&mut self, meta: &RunMeta, tick: u64, row: &TickRow) {
        if !row.fell_back() {
            return;
        }
        self.ticks += 1;
        if self.first.is_none() {
            self.first = Some(FirstHeld {
                tick,
                time: row.time,
                why: why(&row.events),
                task: blame(meta, row),
            });
        }
    }

    /// The message of a run held in more than [`HELD_SHARE`] of its `ticks`; `None` otherwise.
    pub fn failure(&self, ticks: u64) -> Option<String> {
        if ticks == 0 || (self.ticks as f64) <= HELD_SHARE * ticks as f64 {
            return None;
        }
        let first = self.first.as_ref()?;
        let blame = match &first.task {
            Some((task, value)) => format!(
                "; task `{task}` is likely to blame: its reference or error reaches {value:.3e} \
                 (SI units), beyond any robot's range"
            ),
            None => String::new(),
        };
        Some(format!(
            "the controller held the robot (its safe command) in {} of {ticks} ticks ({:.1} %, more \
             than {:.0} %): first at tick {} (t = {:.3} s), {}{blame}",
            self.ticks,
            100.0 * self.ticks as f64 / ticks as f64,
            100.0 * HELD_SHARE,
            first.tick,
            first.time,
            first.why
        ))
    }
}

fn why(events: &[Event]) -> String {
    for e in events {
        match e {
            Event::QpFailed(kind) => {
                return format!(
                    "the QP failed ({})",
                    match kind {
                        FailureKind::Infeasible => "infeasible: the constraints cannot all hold",
                        FailureKind::NotConverged => "not converged",
                        FailureKind::Numerical => "numerical trouble or a non-finite value",
                    }
                );
            }
            Event::ProjectorFailed => return "the projector rejected a non-finite Jacobian".into(),
            Event::NonFinite => return "a task value was not a number".into(),
            Event::PositionClamped => {}
        }
    }
    "the command was the safe hold".into()
}

/// The task with the largest reference, error or reference rate beyond [`ABSURD`] (or not a
/// number), if one has one.
fn blame(meta: &RunMeta, row: &TickRow) -> Option<(String, f64)> {
    let mut worst: Option<(usize, f64)> = None;
    for (k, t) in row.tasks.iter().enumerate() {
        let errors = t.reference.iter().zip(&t.virtual_state).map(|(r, s)| r - s);
        let value = t
            .reference
            .iter()
            .copied()
            .chain(errors)
            .chain(t.reference_rate.iter().copied())
            .map(|v| if v.is_nan() { f64::INFINITY } else { v.abs() })
            .fold(0.0, f64::max);
        if value > ABSURD && worst.is_none_or(|(_, w)| value > w) {
            worst = Some((k, value));
        }
    }
    let (k, value) = worst?;
    Some((meta.tasks.get(k)?.name.clone(), value))
}

/// Where every tick goes.
#[derive(Debug)]
pub struct Sink {
    /// The summary's statistics.
    pub summary: Summarizer,
    /// The figures' history, with `--plot`.
    pub history: Option<History>,
    /// The held ticks.
    pub held: Held,
}

impl Sink {
    /// Nothing kept yet, for a run of `planned` ticks.
    pub fn new(meta: &RunMeta, planned: Option<u64>, plot: bool) -> Self {
        Sink {
            summary: Summarizer::new(meta, planned),
            history: plot.then(|| History::new(meta)),
            held: Held::default(),
        }
    }

    /// Keeps the next tick.
    pub fn add(&mut self, meta: &RunMeta, row: &TickRow) {
        let tick = self.summary.ticks();
        self.summary.add(meta, row);
        if let Some(h) = &mut self.history {
            h.add(meta, row);
        }
        self.held.add(meta, tick, row);
    }
}

/// The exit status of a signal: 128 + its number.
pub fn signal_exit(sig: i32) -> u8 {
    u8::try_from(128 + sig).unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use taskc_runtime::qp::QpStatus;

    fn held_row(time: f64) -> TickRow {
        TickRow {
            time,
            events: vec![Event::QpFailed(FailureKind::Infeasible)],
            qp: QpStatus::Failed {
                status: FailureKind::Infeasible,
            },
            ..TickRow::default()
        }
    }

    fn meta() -> RunMeta {
        RunMeta {
            spec: "t.task".into(),
            model: "kinematic".into(),
            scene: "empty".into(),
            dt: 0.01,
            physics_timestep: 0.01,
            substeps: 1,
            objective: "thesis",
            tasks: Vec::new(),
            joints: Vec::new(),
            ft: None,
            contact: false,
        }
    }

    #[test]
    fn five_percent_of_the_ticks_held_passes_and_more_fails_from_the_first() {
        let m = meta();
        let mut held = Held::default();
        for tick in 0..100u64 {
            if (40..45).contains(&tick) {
                held.add(&m, tick, &held_row(tick as f64 * 0.01));
            } else {
                held.add(&m, tick, &TickRow::default());
            }
        }
        assert_eq!(held.ticks, 5);
        assert_eq!(held.failure(100), None, "5 % is not more than 5 %");
        held.add(&m, 100, &held_row(1.0));
        let message = held.failure(101).expect("6 of 101 is more than 5 %");
        assert!(
            message.contains("first at tick 40 (t = 0.400 s)"),
            "{message}"
        );
        assert!(message.contains("infeasible"), "{message}");
        assert!(
            !message.contains("to blame"),
            "no task's values are out of range"
        );
        assert_eq!(Held::default().failure(0), None);
    }
}
