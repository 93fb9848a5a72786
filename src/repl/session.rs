//! The REPL's session engine, pure of terminal IO: the spec's text and IR, the [`Runner`] on
//! the physical robot, the undo and redo stacks of the spec's texts. Every edit is a new text:
//! a [`Job`] taken from the session between two ticks checks it as `taskc check --scene` checks
//! a file (the language and the run-time pre-flight), formats it and synthesizes its plan on
//! the running phase clock, on any thread ([`Job::prepare`]); [`Session::commit`] then swaps it
//! in at a tick boundary, blended over `--blend` ([`Runner::swap_plan_blended`]: priorities
//! move, tasks fade in and out through their level, a changed gain or source fades the task's
//! command). An edit that fails any of these leaves the running plan untouched.

use std::path::{Path, PathBuf};
use std::time::Instant;

use taskc_lang::ir::Program;
use taskc_lang::{Diagnostic, render};
use taskc_runtime::PhysicalRobot;
use taskc_runtime::runner::{BlendedSwap, Runner, TickRecord};
use taskc_runtime::synth::{self, Inputs, SceneObject, Synthesized};
use taskc_sims::Scene;

use crate::preflight::Against;
use crate::run::log::CsvLog;
use crate::run::physical;
use crate::run::record::RunMeta;
use crate::run::{MetaOf, meta_of};
use taskc_sims::Physics;

use super::plot::Plots;

/// How the session's robot is built and edits blend.
#[derive(Debug, Clone)]
pub struct Options {
    /// `--model` of `taskc run`.
    pub model: String,
    /// `--scene` of `taskc run`.
    pub scene: Scene,
    /// Seconds over which a priority change is blended (0: at once).
    pub blend: f64,
    /// How a simulated robot's wrist F/T sensor is read (`--ft-sensor`, `--calibration`, …).
    pub ft: taskc_runtime::ft::FtSettings,
}

/// Tick times of the ticks run since the last `show status`, µs.
#[derive(Debug, Default, Clone, Copy)]
pub struct TickTimes {
    /// Ticks.
    pub count: u64,
    /// Sum of their times.
    pub sum: f64,
    /// The largest.
    pub max: f64,
}

/// A loaded spec and its run.
pub struct Session {
    pub(super) opts: Options,
    /// The spec's file (DMP and model paths are relative to it; `save` writes elsewhere).
    pub(super) path: PathBuf,
    /// The running spec, formatted.
    pub(super) text: String,
    /// Its IR.
    pub(super) program: Program,
    pub(super) runner: Runner<Box<dyn PhysicalRobot>>,
    pub(super) undo: Vec<String>,
    pub(super) redo: Vec<String>,
    /// The last tick's record.
    pub(super) last: Option<TickRecord>,
    pub(super) times: TickTimes,
    /// Interactive mode: the longest the background run was behind the wall clock since the
    /// last status, s (beyond the tick due).
    pub(super) lag_max: Option<f64>,
    /// When the last edit was typed, until the first tick under its plan.
    edit_started: Option<Instant>,
    /// From the last edit to the end of the first tick under its plan, µs.
    pub(super) swap_latency_us: Option<f64>,
    /// The physics of the robot (for the log's description of the run).
    physics: Physics,
    /// What the run is, as the log describes it (the running plan's).
    meta: RunMeta,
    /// The description of a plan the runner swaps in once its leaving tasks are out.
    pending_meta: Option<RunMeta>,
    /// What happened during ticks that the next reply says (a log ended at a swap, `watch`).
    notes: Vec<String>,
    /// `watch PERIOD`: a line of errors every this many seconds of the run, and when the next
    /// is due.
    watch: Option<(f64, f64)>,
    /// The CSV log being written, and its file.
    log: Option<(PathBuf, CsvLog)>,
    /// What ran since the load, for `plot`.
    plots: Plots,
}

/// Whether two plans log the same columns: the same tasks and axes, joints and frames.
fn same_columns(a: &RunMeta, b: &RunMeta) -> bool {
    let tasks = |m: &RunMeta| -> Vec<(String, Vec<String>)> {
        m.tasks
            .iter()
            .map(|t| (t.name.clone(), t.axes.clone()))
            .collect()
    };
    let joints = |m: &RunMeta| -> Vec<String> { m.joints.iter().map(|j| j.name.clone()).collect() };
    tasks(a) == tasks(b) && joints(a) == joints(b)
}

/// The scene's objects, for synthesis.
fn objects(scene: Scene) -> Vec<SceneObject> {
    crate::preflight::scene_objects(Some(scene))
}

/// What an edit or a load did not accept: the rendered diagnostics or a message.
pub type Refused = String;

/// Where the typed text of an edit is, in the edited spec and in the line as typed: a
/// diagnostic that falls inside it is shown in the line.
#[derive(Debug, Clone)]
pub struct Typed {
    /// Where it starts in the edited spec.
    pub at: usize,
    /// Its length.
    pub len: usize,
    /// The line (or `add` block) as typed.
    pub line: String,
    /// Where it starts in the line.
    pub line_at: usize,
}

/// Which stack an edit moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A new edit: the old text goes on the undo stack, the redo stack is cleared.
    Edit,
    /// Back to the top of the undo stack.
    Undo,
    /// Forward to the top of the redo stack.
    Redo,
}

/// An edit to check and synthesize, with everything it needs from the session (taken between
/// two ticks): it runs on any thread ([`Job::prepare`]) while the robot moves.
pub struct Job {
    opts: Options,
    path: PathBuf,
    physics: Physics,
    text: String,
    typed: Option<Typed>,
    /// The virtual robot's position when the edit was typed (where new references start; the
    /// swap starts them again from the state it swaps at).
    q: Vec<f64>,
    /// The running phase clock and wrench slot the edit is synthesized on.
    running: synth::Running,
    /// The session's text the edit was made on.
    base: String,
    kind: Kind,
    started: Instant,
    /// What to add to the diagnostics when the edit is refused with this code.
    hint: Option<(&'static str, String)>,
}

/// A checked and synthesized edit, to [`Session::commit`].
pub struct Prepared {
    base: String,
    kind: Kind,
    program: Program,
    text: String,
    warnings: String,
    next: Synthesized,
    meta: RunMeta,
    started: Instant,
}

impl Job {
    /// The job, with `hint` after the diagnostics if it is refused with the diagnostic `code`.
    pub fn with_hint(mut self, code: &'static str, hint: impl Into<String>) -> Job {
        self.hint = Some((code, hint.into()));
        self
    }

    /// Checks, formats and synthesizes the edit on the running phase clock.
    pub fn prepare(self) -> Result<Prepared, Refused> {
        let hint = self.hint.clone();
        self.prepare_inner().map_err(|e| match hint {
            Some((code, h)) if e.contains(code) => format!("{}\n{h}", e.trim_end()),
            _ => e,
        })
    }

    fn prepare_inner(self) -> Result<Prepared, Refused> {
        let (program, text, warnings) =
            check(&self.opts, &self.path, &self.text, self.typed.as_ref())?;
        let urdf = crate::preflight::robot_model(&self.path, &program)?;
        let dmps = crate::run::load_dmps(&self.path, &program)?;
        let objects = objects(self.opts.scene);
        let inputs = Inputs {
            urdf: &urdf,
            dmps: &dmps,
            objects: &objects,
            q0: &self.q,
        };
        let next = synth::synthesize_running(&program, &inputs, self.running.clone())
            .map_err(|d| show(&self.path, &text, &d))?;
        let meta = meta_of(
            &meta_names(&self.opts, &self.path),
            &program,
            &next,
            self.physics,
            &urdf,
        );
        Ok(Prepared {
            base: self.base,
            kind: self.kind,
            program,
            text,
            warnings,
            next,
            meta,
            started: self.started,
        })
    }
}

/// What a blended swap did, for the reply.
fn describe(r: &BlendedSwap, now: f64) -> String {
    let kept = r.kept.iter().filter(|k| k.is_some()).count();
    let names = |v: &[String]| {
        v.iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut parts = Vec::new();
    if !r.leaving.is_empty() {
        parts.push(format!("{} fading out", names(&r.leaving)));
    }
    if !r.entering.is_empty() {
        parts.push(format!("{} fading in", names(&r.entering)));
    }
    if !r.faded.is_empty() {
        parts.push(format!("{} fading to the new command", names(&r.faded)));
    }
    if r.priorities {
        parts.push("priorities blended".to_string());
    }
    let head = if r.leaving.is_empty() {
        format!("swapped in at t = {now:.3} s")
    } else {
        format!("swapping in from t = {now:.3} s (the leaving tasks first)")
    };
    let mut out = format!("{head}: {kept} of {} tasks kept", r.kept.len());
    if !parts.is_empty() {
        out.push_str(&format!(", {} over {:.3} s", parts.join(", "), r.seconds));
    }
    out
}

impl Session {
    /// Checks `text` (the file at `path`), builds the physical robot at the spec's start, and
    /// synthesizes its plan.
    pub fn load(opts: Options, path: &Path, text: &str) -> Result<(Session, String), Refused> {
        let (program, text, warnings) = check(&opts, path, text, None)?;
        let physics =
            physical::physics(&program, &opts.model).map_err(|d| show(path, &text, &[d]))?;
        let start = program
            .run
            .start
            .clone()
            .unwrap_or_else(|| program.robot.home.clone());
        let physical = physical::load(
            &opts.model,
            opts.scene,
            &taskc_sims::SceneParams::default(),
            &program,
            physics,
            &start,
            0.5,
        )
        .map_err(|e| match e {
            physical::LoadError::Robot(d) => show(path, &text, &[*d]),
            physical::LoadError::Other(m) => m,
        })?;
        let simulated = matches!(physical, physical::Physical::Sim(_));
        let robot: Box<dyn PhysicalRobot> = super::view::robot(physical)?;
        let urdf = crate::preflight::robot_model(path, &program)?;
        let dmps = crate::run::load_dmps(path, &program)?;
        let objects = objects(opts.scene);
        let q0 = robot.state().q.clone();
        let inputs = Inputs {
            urdf: &urdf,
            dmps: &dmps,
            objects: &objects,
            q0: &q0,
        };
        let s = synth::synthesize(&program, &inputs).map_err(|d| show(path, &text, &d))?;
        let mut meta = meta_of(&meta_names(&opts, path), &program, &s, physics, &urdf);
        meta.ft = simulated.then(|| opts.ft.describe());
        let mut runner =
            Runner::from_synthesized(s, robot).map_err(|e| format!("internal: {e}"))?;
        if simulated {
            runner.set_ft(opts.ft.clone()).map_err(|e| e.to_string())?;
        }
        let session = Session {
            opts,
            path: path.to_path_buf(),
            text,
            program,
            runner,
            undo: Vec::new(),
            redo: Vec::new(),
            last: None,
            times: TickTimes::default(),
            lag_max: None,
            edit_started: None,
            swap_latency_us: None,
            physics,
            plots: Plots::new(&meta),
            meta,
            pending_meta: None,
            notes: Vec::new(),
            watch: None,
            log: None,
        };
        Ok((session, warnings))
    }

    /// The running spec, formatted.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The running IR.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The runner (its controller, robot and plan).
    pub fn runner(&self) -> &Runner<Box<dyn PhysicalRobot>> {
        &self.runner
    }

    /// The last tick's record.
    pub fn last(&self) -> Option<&TickRecord> {
        self.last.as_ref()
    }

    /// What ran since the load, for `plot`.
    pub fn plots(&self) -> &Plots {
        &self.plots
    }

    /// Whether a blended swap is under way.
    pub fn blending(&self) -> bool {
        self.runner.blending()
    }

    /// One tick ([`Runner::step`], which moves a blend on), logged.
    pub fn tick(&mut self) -> Result<(), String> {
        let record = self
            .runner
            .step()
            .map_err(|e| stopped_message(&e.to_string()))?;
        // A plan that waited for its leaving tasks came in at this tick: the log follows it.
        let mut replanned = false;
        if !self.runner.swap_pending()
            && let Some(meta) = self.pending_meta.take()
        {
            replanned = true;
            if let Some(note) = self.follow(meta)? {
                self.notes.push(format!(
                    "t = {:.3} s: the new plan is in; {note}",
                    record.time
                ));
            }
        }
        self.plots
            .add(&self.meta, &record, self.edit_started.is_some(), replanned);
        if let Some((file, log)) = &mut self.log
            && let Err(e) = log.write(&self.meta, &record)
        {
            let file = file.display().to_string();
            self.log = None;
            return Err(format!("the log {file} stopped: {e}"));
        }
        if let Some(started) = self.edit_started.take() {
            self.swap_latency_us = Some(started.elapsed().as_secs_f64() * 1e6);
        }
        self.times.count += 1;
        self.times.sum += record.tick_us;
        self.times.max = self.times.max.max(record.tick_us);
        let stopped = self.runner.stopped().map(|e| e.to_string());
        if let Some((period, next)) = &mut self.watch
            && record.time + 1e-9 >= *next
        {
            *next += *period * ((record.time - *next) / *period + 1.0).floor().max(1.0);
            self.notes.push(super::show::watch_line(
                self.runner.plan(),
                &record,
                record.time,
            ));
        }
        if let Some(note) = super::view::show(&self.program, &self.meta, &record) {
            self.notes.push(note);
        }
        self.last = Some(record);
        match stopped {
            Some(why) => Err(stopped_message(&why)),
            None => Ok(()),
        }
    }

    /// Interactive mode: the background run is `seconds` of wall time behind its pace.
    pub fn note_lag(&mut self, seconds: f64) {
        self.lag_max = Some(self.lag_max.map_or(seconds, |m| m.max(seconds)));
    }

    /// `watch PERIOD` (seconds of the run between lines) or `watch off` (`None`).
    pub fn set_watch(&mut self, period: Option<f64>) {
        self.watch = period.map(|p| (p, self.time()));
    }

    /// What happened during the ticks since the last call (each a line).
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    /// The running plan is now the one `meta` describes: a log of other columns ends. What
    /// the reply says of it.
    fn follow(&mut self, meta: RunMeta) -> Result<Option<String>, String> {
        let mut note = None;
        if !same_columns(&self.meta, &meta)
            && let Some(file) = self.log_stop()?
        {
            note = Some(format!(
                "the log {file} ends here (the new plan logs other columns)"
            ));
        }
        self.meta = meta;
        Ok(note)
    }

    /// Runs `seconds` of simulated time (whole ticks).
    pub fn run_for(&mut self, seconds: f64) -> Result<u64, String> {
        let ticks = (seconds / self.runner.controller().dt()).round().max(0.0) as u64;
        for _ in 0..ticks {
            self.tick()?;
        }
        Ok(ticks)
    }

    /// Applies a new text of the spec as an edit, here and now (a [`Job`] prepared on this
    /// thread): on success the old text goes on the undo stack (the redo stack is cleared) and
    /// the message says what changed.
    #[cfg(test)]
    pub fn edit(&mut self, text: &str) -> Result<String, Refused> {
        let job = self.job(text, None, Kind::Edit);
        self.commit(job.prepare())
    }

    /// The job of an edit to `text`.
    pub fn job(&self, text: &str, typed: Option<Typed>, kind: Kind) -> Job {
        Job {
            opts: self.opts.clone(),
            path: self.path.clone(),
            physics: self.physics,
            text: text.to_string(),
            typed,
            q: self.runner.controller().output().q.clone(),
            running: self.runner.running(),
            base: self.text.clone(),
            kind,
            started: Instant::now(),
            hint: None,
        }
    }

    /// The job of going back to the text before the last edit.
    pub fn undo_job(&self) -> Result<Job, Refused> {
        match self.undo.last() {
            Some(previous) => Ok(self.job(previous, None, Kind::Undo)),
            None => Err("nothing to undo".into()),
        }
    }

    /// The job of going forward to the text the last undo left.
    pub fn redo_job(&self) -> Result<Job, Refused> {
        match self.redo.last() {
            Some(next) => Ok(self.job(next, None, Kind::Redo)),
            None => Err("nothing to redo".into()),
        }
    }

    /// Swaps a prepared edit in at this tick boundary, blended over `--blend`, and moves the
    /// undo and redo stacks; a refused one changes nothing. The message says what changed.
    pub fn commit(&mut self, prepared: Result<Prepared, Refused>) -> Result<String, Refused> {
        let mut p = prepared?;
        // The run reads its sensor as it did: the log keeps its F/T columns.
        p.meta.ft = self.meta.ft.clone();
        if p.base != self.text {
            return Err("the spec changed while the edit was checked: type it again".into());
        }
        let report = self
            .runner
            .swap_plan_blended(p.next, self.opts.blend)
            .map_err(|e| format!("the plan cannot be swapped in: {e}"))?;
        let mut message = format!("{}{}", p.warnings, describe(&report, self.time()));
        // A plan still waiting for an earlier edit's leaving tasks came in with this swap.
        if let Some(earlier) = self.pending_meta.take()
            && let Some(note) = self.follow(earlier)?
        {
            message.push_str(&format!("; {note}"));
        }
        if self.runner.swap_pending() {
            if !same_columns(&self.meta, &p.meta) && self.log.is_some() {
                message.push_str("; the log ends when the leaving tasks are out (the new plan logs other columns)");
            }
            self.pending_meta = Some(p.meta);
        } else if let Some(note) = self.follow(p.meta)? {
            message.push_str(&format!("; {note}"));
        }
        match p.kind {
            Kind::Edit => {
                self.undo.push(std::mem::take(&mut self.text));
                self.redo.clear();
            }
            Kind::Undo => {
                self.undo.pop();
                self.redo.push(std::mem::take(&mut self.text));
            }
            Kind::Redo => {
                self.redo.pop();
                self.undo.push(std::mem::take(&mut self.text));
            }
        }
        self.program = p.program;
        self.text = p.text;
        self.edit_started = Some(p.started);
        Ok(message)
    }

    /// Starts a CSV log of every tick to `file` (as `taskc run --log` writes it; never over a
    /// file the run reads), ending one being written.
    pub fn log_start(&mut self, file: &Path) -> Result<String, String> {
        let ended = self.log_stop()?;
        let inputs = crate::files::run_inputs(&self.path, &self.program);
        crate::files::check_output(file, &inputs, false, "the log")?;
        let log = CsvLog::create(file, &self.meta, &self.program.robot.frames)?;
        self.log = Some((file.to_path_buf(), log));
        Ok(match ended {
            Some(old) => format!("the log {old} ends; logging to {}", file.display()),
            None => format!("logging to {}", file.display()),
        })
    }

    /// Ends the log being written, if one is: its file.
    pub fn log_stop(&mut self) -> Result<Option<String>, String> {
        match self.log.take() {
            Some((file, mut log)) => {
                log.finish()?;
                Ok(Some(file.display().to_string()))
            }
            None => Ok(None),
        }
    }

    /// The controller's time, s.
    pub fn time(&self) -> f64 {
        self.runner.ticks() as f64 * self.runner.controller().dt()
    }
}

/// Checks `text` as the file `path` (language and run-time pre-flight, as `taskc run` does)
/// and formats it: the IR of the formatted text, the formatted text and the rendered warnings.
fn check(
    opts: &Options,
    path: &Path,
    text: &str,
    typed: Option<&Typed>,
) -> Result<(Program, String, String), Refused> {
    let against = Against {
        scene: Some(opts.scene),
        model: &opts.model,
    };
    let checked = crate::check::check_source(path, text, Some(&against));
    if checked.program.is_none() {
        return Err(match typed {
            Some(typed) => show_typed(path, text, &checked.diagnostics, typed),
            None => checked.rendered,
        });
    }
    let formatted = taskc_lang::fmt::format(text).unwrap_or_else(|_| text.to_string());
    let (program, diags) = taskc_lang::compile(0, &formatted);
    match program {
        Some(p) if !diags.iter().any(Diagnostic::is_error) => Ok((p, formatted, checked.rendered)),
        _ => Err(format!(
            "internal: the formatted spec does not check:\n{}",
            show(path, &formatted, &diags)
        )),
    }
}

/// Renders `diags` into `text`, the file `path`.
fn show(path: &Path, text: &str, diags: &[Diagnostic]) -> String {
    render(diags, &path.display().to_string(), text)
}

/// Renders `diags` of the edited spec `text`: those inside the typed text in the line as typed
/// (`<input>`), the others in the spec.
fn show_typed(path: &Path, text: &str, diags: &[Diagnostic], typed: &Typed) -> String {
    let inside = |d: &Diagnostic| {
        d.span.file == 0
            && d.span.start as usize >= typed.at
            && d.span.end as usize <= typed.at + typed.len
    };
    let mut parts = Vec::new();
    for d in diags {
        if inside(d) {
            let mut d = d.clone();
            let shift = |x: u32| (x as usize - typed.at + typed.line_at) as u32;
            d.span = taskc_lang::Span::new(0, shift(d.span.start), shift(d.span.end));
            parts.push(render(&[d], "<input>", &typed.line));
        } else {
            parts.push(show(path, text, std::slice::from_ref(d)));
        }
    }
    parts.join("\n")
}

/// Why the run stopped, and what to do.
fn stopped_message(why: &str) -> String {
    format!("the run stopped: {why} (`reset` builds the robot again; the log keeps every tick run)")
}

/// How the log names the run.
fn meta_names<'a>(opts: &'a Options, path: &Path) -> MetaOf<'a> {
    MetaOf {
        spec: path.display().to_string(),
        model: &opts.model,
        scene: opts.scene,
    }
}

impl Drop for Session {
    /// A log being written is finished (its last row whole).
    fn drop(&mut self) {
        let _ = self.log_stop();
    }
}
