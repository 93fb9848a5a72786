//! The CSV log of `taskc run`: one header row, then one row per control tick, written as the run
//! goes (so a run that stops early keeps what it logged). Every column of a row is at the row's
//! `time`, the start of the tick (positions, frames, task states), or is what the tick commands
//! from there (`qd_virtual`, `virtual_rate`). Column names are `time`, then per task
//! and selected axis `<task>.<axis>.{ref,virtual,physical,ref_rate,virtual_rate,physical_rate}`
//! and `<task>.bound_active`; per robot frame `<frame>.{virtual,physical}.{x,y,z,qw,qx,qy,qz}`
//! (world frame, a unit quaternion w,x,y,z: `taskc dmp fit LOG.csv --columns ee.physical.x,…
//! --orientation ee.physical.qw,…` teaches a DMP from a run); per joint `<joint>.{q_virtual,
//! q_physical,qd_virtual,qd_physical,lower,upper,limit_active}`; then `qp` (how the QP was
//! solved: 0 unconstrained, 1 active set, 2 clarabel, 3 failed → hold), `tick_us`, and
//! `contacts` (how many robot-body/object pairs touch: the floor, the table, a cube).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use taskc_runtime::qp::QpStatus;

use super::record::{RunMeta, TickRow};

/// The QP status as a number for the CSV.
pub fn qp_code(status: &QpStatus) -> u8 {
    match status {
        QpStatus::Unconstrained => 0,
        QpStatus::ActiveSet { .. } => 1,
        QpStatus::Solved { .. } => 2,
        QpStatus::Failed { .. } => 3,
    }
}

/// A CSV log being written.
pub struct CsvLog {
    path: PathBuf,
    out: BufWriter<File>,
    line: String,
    rows: u64,
}

impl CsvLog {
    /// Creates the file and writes the header.
    pub fn create(path: &Path, meta: &RunMeta, frames: &[String]) -> Result<Self, String> {
        let file = File::create(path)
            .map_err(|e| format!("{}: cannot create the log: {e}", path.display()))?;
        let mut log = CsvLog {
            path: path.to_path_buf(),
            // Large enough for 250 rows: the file then only grows by whole rows.
            out: BufWriter::with_capacity(1 << 20, file),
            line: String::with_capacity(4096),
            rows: 0,
        };
        let mut h: Vec<String> = vec!["time".into()];
        for t in &meta.tasks {
            for a in &t.axes {
                for what in [
                    "ref",
                    "virtual",
                    "physical",
                    "ref_rate",
                    "virtual_rate",
                    "physical_rate",
                ] {
                    h.push(format!("{}.{a}.{what}", t.name));
                }
            }
            h.push(format!("{}.bound_active", t.name));
        }
        for f in frames {
            for robot in ["virtual", "physical"] {
                for c in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
                    h.push(format!("{f}.{robot}.{c}"));
                }
            }
        }
        for j in &meta.joints {
            for what in [
                "q_virtual",
                "q_physical",
                "qd_virtual",
                "qd_physical",
                "lower",
                "upper",
                "limit_active",
            ] {
                h.push(format!("{}.{what}", j.name));
            }
        }
        h.push("qp".into());
        h.push("tick_us".into());
        h.push("contacts".into());
        log.line = h.join(",");
        log.line.push('\n');
        log.flush_line()?;
        Ok(log)
    }

    fn flush_line(&mut self) -> Result<(), String> {
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| format!("{}: cannot write the log: {e}", self.path.display()))
    }

    /// Appends one tick.
    pub fn write(&mut self, meta: &RunMeta, row: &TickRow) -> Result<(), String> {
        use std::fmt::Write as _;
        self.line.clear();
        let l = &mut self.line;
        let _ = write!(l, "{}", row.time);
        for t in &row.tasks {
            for k in 0..t.reference.len() {
                for v in [
                    t.reference[k],
                    t.virtual_state[k],
                    t.physical_state[k],
                    t.reference_rate[k],
                    t.virtual_rate[k],
                    t.physical_rate[k],
                ] {
                    let _ = write!(l, ",{v}");
                }
            }
            let _ = write!(l, ",{}", u8::from(t.bound_active));
        }
        for (v, p) in row.virtual_frames.iter().zip(&row.physical_frames) {
            for x in v.iter().chain(p) {
                let _ = write!(l, ",{x}");
            }
        }
        for (j, meta) in meta.joints.iter().enumerate() {
            let _ = write!(
                l,
                ",{},{},{},{},{},{},{}",
                row.q_virtual[j],
                row.q_physical[j],
                row.qd_virtual[j],
                row.qd_physical[j],
                meta.lower,
                meta.upper,
                u8::from(row.limit_active[j])
            );
        }
        let _ = writeln!(
            l,
            ",{},{:.3},{}",
            qp_code(&row.qp),
            row.tick_us,
            row.contacts.len()
        );
        self.flush_line()?;
        // Flush every 250 rows (0.5 s at 500 Hz): a run killed from outside (Ctrl-C) keeps its
        // log up to the last flush.
        self.rows += 1;
        if self.rows.is_multiple_of(250) {
            self.finish()?;
        }
        Ok(())
    }

    /// Flushes the file (also done on drop, but this reports errors).
    pub fn finish(&mut self) -> Result<(), String> {
        self.out
            .flush()
            .map_err(|e| format!("{}: cannot write the log: {e}", self.path.display()))
    }
}
