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
//! `contacts` (how many robot-body/object pairs touch: the floor, the table, a cube); with the
//! F/T signal path, `wrist.external.{fx,fy,fz,tx,ty,tz}` (its estimate of the external wrench,
//! world frame); on a simulated robot, `contact.hand.{fx,fy,fz}` (the force the scene exerts on
//! the hand by MuJoCo's contact solver, world frame: what a perfect sensor would read).
//!
//! Rows are buffered and written every [`FLUSH_ROWS`] rows (and at the end). When a write
//! fails (disk full, the file-size limit), the file is cut back to the end of its last whole
//! row and the error is returned: the run stops there, with a log that parses to the end.

use std::fs::File;
use std::io::Write;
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

/// Rows buffered between two writes (0.5 s at 500 Hz).
pub const FLUSH_ROWS: u64 = 250;

/// A CSV log being written.
pub struct CsvLog {
    path: PathBuf,
    file: File,
    /// Whole rows not yet written.
    buf: Vec<u8>,
    /// Where each row of `buf` ends.
    row_ends: Vec<usize>,
    line: String,
    rows: u64,
    /// The first write error: later writes fail with it.
    failed: Option<String>,
}

impl CsvLog {
    /// Creates the file and writes the header.
    pub fn create(path: &Path, meta: &RunMeta, frames: &[String]) -> Result<Self, String> {
        let file = File::create(path)
            .map_err(|e| format!("{}: cannot create the log: {e}", path.display()))?;
        let mut log = CsvLog {
            path: path.to_path_buf(),
            file,
            buf: Vec::with_capacity(1 << 20),
            row_ends: Vec::with_capacity(FLUSH_ROWS as usize + 1),
            line: String::with_capacity(4096),
            rows: 0,
            failed: None,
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
        if meta.ft.is_some() {
            for c in ["fx", "fy", "fz", "tx", "ty", "tz"] {
                h.push(format!("wrist.external.{c}"));
            }
        }
        if meta.contact {
            for c in ["fx", "fy", "fz"] {
                h.push(format!("contact.hand.{c}"));
            }
        }
        log.line = h.join(",");
        log.line.push('\n');
        log.push_line();
        // The header at once: a log that cannot be written fails before the run.
        log.finish()?;
        Ok(log)
    }

    fn push_line(&mut self) {
        self.buf.extend_from_slice(self.line.as_bytes());
        self.row_ends.push(self.buf.len());
    }

    /// Appends one tick.
    pub fn write(&mut self, meta: &RunMeta, row: &TickRow) -> Result<(), String> {
        use std::fmt::Write as _;
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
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
        let _ = write!(
            l,
            ",{},{:.3},{}",
            qp_code(&row.qp),
            row.tick_us,
            row.contacts.len()
        );
        if meta.ft.is_some() {
            match &row.external {
                Some(w) => {
                    for v in w {
                        let _ = write!(l, ",{v}");
                    }
                }
                None => l.push_str(",,,,,,"),
            }
        }
        if meta.contact {
            match &row.contact_force {
                Some(f) => {
                    for v in f {
                        let _ = write!(l, ",{v}");
                    }
                }
                None => l.push_str(",,,"),
            }
        }
        l.push('\n');
        self.push_line();
        // Written every FLUSH_ROWS rows: a run killed from outside (SIGKILL) keeps its log up
        // to the last write; SIGINT, SIGTERM and SIGHUP stop the run and write all of it.
        self.rows += 1;
        if self.rows.is_multiple_of(FLUSH_ROWS) {
            self.finish()?;
        }
        Ok(())
    }

    /// Writes the buffered rows. On an error the file is cut back to its last whole row, and
    /// this and every later write return the error.
    pub fn finish(&mut self) -> Result<(), String> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let mut done = 0;
        while done < self.buf.len() {
            match self.file.write(&self.buf[done..]) {
                Ok(0) => return Err(self.fail(done, std::io::ErrorKind::WriteZero.into())),
                Ok(n) => done += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.fail(done, e)),
            }
        }
        self.buf.clear();
        self.row_ends.clear();
        Ok(())
    }

    /// After `done` bytes of the buffer reached the file: cuts the file back to the last whole
    /// row among them, and keeps the error.
    fn fail(&mut self, done: usize, e: std::io::Error) -> String {
        let whole = self.row_ends.iter().take_while(|end| **end <= done).count();
        let keep = whole.checked_sub(1).map_or(0, |k| self.row_ends[k]);
        let cut = match self.file.metadata() {
            Ok(m) if m.is_file() => {
                let len = m.len().saturating_sub((done - keep) as u64);
                match self.file.set_len(len) {
                    Ok(()) => String::new(),
                    Err(c) => format!("; it could not be cut back to its last whole row: {c}"),
                }
            }
            _ => String::new(),
        };
        let lost = self.row_ends.len() - whole;
        let count = if self.rows > 0 {
            format!(" (the last {lost} rows are not in it{cut})")
        } else {
            cut
        };
        let message = format!("{}: cannot write the log: {e}{count}", self.path.display());
        self.buf.clear();
        self.row_ends.clear();
        self.failed = Some(message.clone());
        message
    }
}
