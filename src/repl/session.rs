//! The REPL's session engine, pure of terminal IO: the spec's text and IR, the [`Runner`] on
//! the physical robot, the undo and redo stacks of the spec's texts, and a priority blend in
//! progress. Every edit is a new text: it is checked as `taskc check --scene` checks a file
//! (the language and the run-time pre-flight), formatted, synthesized on the running phase
//! clock ([`Runner::synthesize_plan`]) and swapped in at a tick boundary
//! ([`Runner::swap_plan`]); an edit that fails any of these leaves the running plan untouched.

use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::DMatrix;
use taskc_lang::ir::Program;
use taskc_lang::{Diagnostic, render};
use taskc_runtime::PhysicalRobot;
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_runtime::synth::{self, Inputs, SceneObject};
use taskc_sims::Scene;

use crate::preflight::Against;
use crate::run::log::CsvLog;
use crate::run::physical::{self, Physical};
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
}

/// A priority matrix moving from `from` to `to` over `ticks` ticks.
#[derive(Debug)]
struct Blend {
    from: DMatrix<f64>,
    to: DMatrix<f64>,
    ticks: u64,
    done: u64,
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
    blend: Option<Blend>,
    /// The last tick's record.
    pub(super) last: Option<TickRecord>,
    pub(super) times: TickTimes,
    /// When the last edit was typed, until the first tick under its plan.
    edit_started: Option<Instant>,
    /// From the last edit to the end of the first tick under its plan, µs.
    pub(super) swap_latency_us: Option<f64>,
    /// The physics of the robot (for the log's description of the run).
    physics: Physics,
    /// What the run is, as the log describes it (the running plan's).
    meta: RunMeta,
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
    scene
        .cubes()
        .into_iter()
        .map(|(name, position)| SceneObject {
            name: name.to_string(),
            position,
        })
        .collect()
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
        let physical = physical::load(&opts.model, opts.scene, &program, physics, &start, 0.5)
            .map_err(|e| match e {
                physical::LoadError::Robot(d) => show(path, &text, &[*d]),
                physical::LoadError::Other(m) => m,
            })?;
        let robot: Box<dyn PhysicalRobot> = match physical {
            Physical::Sim(s) => s,
            Physical::Kinematic(k) => Box::new(k),
        };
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
        let meta = meta_of(&meta_names(&opts, path), &program, &s, physics, &urdf);
        let runner = Runner::from_synthesized(s, robot).map_err(|e| format!("internal: {e}"))?;
        let session = Session {
            opts,
            path: path.to_path_buf(),
            text,
            program,
            runner,
            undo: Vec::new(),
            redo: Vec::new(),
            blend: None,
            last: None,
            times: TickTimes::default(),
            edit_started: None,
            swap_latency_us: None,
            physics,
            plots: Plots::new(&meta),
            meta,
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

    /// Whether a priority blend is under way.
    pub fn blending(&self) -> bool {
        self.blend.is_some()
    }

    /// One tick: the blend's next matrix, then [`Runner::step`].
    pub fn tick(&mut self) -> Result<(), String> {
        if let Some(b) = &mut self.blend {
            b.done += 1;
            let s = (b.done as f64 / b.ticks as f64).min(1.0);
            let a = &b.from * (1.0 - s) + &b.to * s;
            let finished = b.done >= b.ticks;
            self.runner
                .controller_mut()
                .set_priority(a)
                .map_err(|e| format!("internal: {e}"))?;
            if finished {
                self.blend = None;
            }
        }
        let record = self.runner.step().map_err(|e| e.to_string())?;
        self.plots
            .add(&self.meta, &record, self.edit_started.is_some());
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
        self.last = Some(record);
        match stopped {
            Some(why) => Err(format!("the run stopped: {why}")),
            None => Ok(()),
        }
    }

    /// Runs `seconds` of simulated time (whole ticks).
    pub fn run_for(&mut self, seconds: f64) -> Result<u64, String> {
        let ticks = (seconds / self.runner.controller().dt()).round().max(0.0) as u64;
        for _ in 0..ticks {
            self.tick()?;
        }
        Ok(ticks)
    }

    /// Applies a new text of the spec as an edit: on success the old text goes on the undo
    /// stack (the redo stack is cleared) and the message says what changed.
    pub fn edit(&mut self, text: &str) -> Result<String, Refused> {
        self.edit_typed(text, None)
    }

    /// [`edit`](Session::edit), showing the diagnostics inside `typed` in the line as typed.
    pub fn edit_typed(&mut self, text: &str, typed: Option<&Typed>) -> Result<String, Refused> {
        let old = self.text.clone();
        let message = self.swap_to(text, typed)?;
        self.undo.push(old);
        self.redo.clear();
        Ok(message)
    }

    /// Goes back to the text before the last edit.
    pub fn undo(&mut self) -> Result<String, Refused> {
        let Some(previous) = self.undo.pop() else {
            return Err("nothing to undo".into());
        };
        let current = self.text.clone();
        match self.swap_to(&previous, None) {
            Ok(m) => {
                self.redo.push(current);
                Ok(m)
            }
            Err(e) => {
                self.undo.push(previous);
                Err(e)
            }
        }
    }

    /// Goes forward to the text the last undo left.
    pub fn redo(&mut self) -> Result<String, Refused> {
        let Some(next) = self.redo.pop() else {
            return Err("nothing to redo".into());
        };
        let current = self.text.clone();
        match self.swap_to(&next, None) {
            Ok(m) => {
                self.undo.push(current);
                Ok(m)
            }
            Err(e) => {
                self.redo.push(next);
                Err(e)
            }
        }
    }

    /// Checks, formats and synthesizes `text`, and swaps its plan in. A change of the priority
    /// matrix alone (the same tasks in the same order) is blended over `--blend`.
    fn swap_to(&mut self, text: &str, typed: Option<&Typed>) -> Result<String, Refused> {
        let started = Instant::now();
        let (program, text, warnings) = check(&self.opts, &self.path, text, typed)?;
        let urdf = crate::preflight::robot_model(&self.path, &program)?;
        let dmps = crate::run::load_dmps(&self.path, &program)?;
        let objects = objects(self.opts.scene);
        let inputs = Inputs {
            urdf: &urdf,
            dmps: &dmps,
            objects: &objects,
            q0: &[],
        };
        let next = self
            .runner
            .synthesize_plan(&program, &inputs)
            .map_err(|d| show(&self.path, &text, &d))?;
        let meta = meta_of(
            &meta_names(&self.opts, &self.path),
            &program,
            &next,
            self.physics,
            &urdf,
        );
        let from = self.runner.controller().priority().clone();
        let names = |p: &Program| p.tasks.iter().map(|t| t.name.clone()).collect::<Vec<_>>();
        let same_tasks = names(&self.program) == names(&program);
        let reuse = self
            .runner
            .swap_plan(next)
            .map_err(|e| format!("the plan cannot be swapped in: {e}"))?;
        let to = self.runner.controller().priority().clone();
        let kept = reuse.iter().filter(|r| r.is_some()).count();
        let mut message = format!(
            "{}swapped in at t = {:.3} s: {kept} of {} tasks kept",
            warnings,
            self.time(),
            reuse.len()
        );
        self.blend = None;
        if same_tasks && from.shape() == to.shape() && from != to {
            let ticks = (self.opts.blend / self.runner.controller().dt()).round() as u64;
            if ticks > 0 {
                self.runner
                    .controller_mut()
                    .set_priority(from.clone())
                    .map_err(|e| format!("internal: {e}"))?;
                self.blend = Some(Blend {
                    from,
                    to,
                    ticks,
                    done: 0,
                });
                message.push_str(&format!(
                    ", priorities blended over {:.3} s",
                    self.opts.blend
                ));
            }
        }
        if !same_columns(&self.meta, &meta)
            && let Some(file) = self.log_stop()?
        {
            message.push_str(&format!(
                "; the log {file} ends here (the new plan logs other columns)"
            ));
        }
        self.meta = meta;
        self.program = program;
        self.text = text;
        self.edit_started = Some(started);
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
        run: true,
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
