//! SIGINT, SIGTERM and SIGHUP during `taskc run`: the first one stops the run at the next tick
//! boundary (the log is written to that tick, the summary says where it was interrupted) and
//! `taskc run` then exits with 128 + the signal's number (130, 143, 129), as a shell reports a
//! process killed by it; a second one ends the process at once (the signal's default action).
//! SIGXFSZ (a write over the file-size limit, `ulimit -f`) is caught too, so that the write
//! fails with an error the log reports instead of killing the process.
//!
//! With `signal-hook`: its handlers only set atomics (async-signal-safe), it tells which signal
//! came (the exit status needs it; `ctrlc`'s `termination` feature covers SIGTERM and SIGHUP
//! but runs one handler for all and does not say which), and it can restore the default action
//! for a second signal.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGXFSZ};
use signal_hook::flag;

/// The signals that stop a run.
pub const STOP: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// The signals caught for a run.
#[derive(Debug, Clone)]
pub struct Signals {
    got: Arc<AtomicUsize>,
}

impl Signals {
    /// Catches [`STOP`] (and SIGXFSZ) from now on.
    pub fn install() -> Result<Self, String> {
        let got = Arc::new(AtomicUsize::new(0));
        let armed = Arc::new(AtomicBool::new(false));
        let fail = |e: std::io::Error| format!("cannot catch signals: {e}");
        for sig in STOP {
            // In this order: a second signal (armed) takes the default action.
            flag::register_conditional_default(sig, Arc::clone(&armed)).map_err(fail)?;
            flag::register_usize(sig, Arc::clone(&got), sig as usize).map_err(fail)?;
            flag::register(sig, Arc::clone(&armed)).map_err(fail)?;
        }
        flag::register(SIGXFSZ, Arc::new(AtomicBool::new(false))).map_err(fail)?;
        Ok(Signals { got })
    }

    /// The signal that came, if one did.
    pub fn received(&self) -> Option<i32> {
        match self.got.load(Ordering::Relaxed) {
            0 => None,
            s => i32::try_from(s).ok(),
        }
    }
}

/// The signal's name.
pub fn name(sig: i32) -> &'static str {
    match sig {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}
