//! `taskc repl --view`: MuJoCo's viewer on the REPL's simulation ([`taskc_sims::view`]), fed a
//! snapshot every 1/60 s of simulated time as the REPL's runs go (at the REPL's own pace,
//! `--speed`). One window serves every spec loaded: winit opens one event loop a process.
//!
//! The window lives here, on the REPL's thread, beside the session rather than in it: a session
//! is replaced on `load`, the window stays.

use std::cell::RefCell;
use std::rc::Rc;

use taskc_lang::ir::Program;
use taskc_runtime::PhysicalRobot;
use taskc_runtime::runner::TickRecord;
use taskc_sims::render::{Shots, Tap};
use taskc_sims::view::{VIEW_FPS, Window, available};

use crate::run::physical::Physical;
use crate::run::record::RunMeta;
use crate::run::video::{markers, task_marks};

#[derive(Default)]
struct Live {
    wanted: bool,
    window: Option<Window>,
    shots: Option<Rc<RefCell<Shots>>>,
}

thread_local! {
    static LIVE: RefCell<Live> = RefCell::new(Live::default());
}

/// `--view` was given: every simulated robot loaded from now on is shown. Fails, with the fix,
/// where no window can open.
pub fn want() -> Result<(), String> {
    available().map_err(|e| e.to_string())?;
    LIVE.with(|l| l.borrow_mut().wanted = true);
    Ok(())
}

/// The robot a session drives: with `--view`, a simulated one tapped for the viewer (the window
/// opens at the first).
pub fn robot(physical: Physical) -> Result<Box<dyn PhysicalRobot>, String> {
    let sim = match physical {
        Physical::Sim(s) => s,
        Physical::Kinematic(k) => return Ok(Box::new(k)),
    };
    LIVE.with(|l| {
        let mut live = l.borrow_mut();
        if !live.wanted {
            return Ok(sim as Box<dyn PhysicalRobot>);
        }
        if live.window.is_none() {
            live.window = Some(Window::open(&sim).map_err(|e| e.to_string())?);
        }
        let shots = Shots::every(1.0 / VIEW_FPS);
        live.shots = Some(Rc::clone(&shots));
        Ok(Box::new(Tap::new(sim, shots)) as Box<dyn PhysicalRobot>)
    })
}

/// Shows the snapshot the tick took, if it took one. A note when the window was closed (the
/// REPL goes on without it).
pub fn show(program: &Program, meta: &RunMeta, row: &TickRecord) -> Option<String> {
    LIVE.with(|l| {
        let mut live = l.borrow_mut();
        let snap = live.shots.as_ref()?.borrow_mut().taken.pop()?.1;
        let marks = markers(&task_marks(program), meta, row);
        if live.window.as_mut()?.show_now(&snap, &marks) {
            return None;
        }
        *live = Live::default();
        Some(format!(
            "t = {:.3} s: the viewer was closed; the run goes on",
            row.time
        ))
    })
}
