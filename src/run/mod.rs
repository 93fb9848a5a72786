//! `taskc run FILE`: check a `.task` file, synthesize its controller from the IR, and run it
//! against TIAGo simulated in MuJoCo (thesis Alg. 3): at the spec's rate the controller integrates
//! the virtual robot, whose joint positions are the position commands of the simulated robot;
//! MuJoCo steps its physics, and the physical joint state and F/T reading come back as the robot
//! state of the next tick.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | arguments, loading, driving the library's `Runner`, progress, errors |
//! | `physical.rs` | the physical robot, and the physics timestep and substeps of the rate |
//! | `record.rs` | what is recorded about the run; per tick the library's record ([`record::TickRow`]) |
//! | `log.rs` | the CSV log, streamed as the run goes |
//! | `summary.rs` | RMS/final errors, limits, chattering, causes of large errors, tick times (streamed) |
//! | `outcome.rs` | where every tick goes (summary, plot history, held ticks) and the exit status |
//! | `signals.rs` | SIGINT, SIGTERM, SIGHUP stop the run at a tick boundary |
//! | `reach.rs` | the arm's shoulder and span from the model (evidence of "out of reach") |
//! | `plot/` | figures in the thesis's style (PNG and SVG); its tests in `plot/tests.rs` |
//! | `video/` | `--video`, `--storyboard`, `--view`: frames rendered offscreen or shown, overlays, encoders |

pub mod log;
pub mod outcome;
pub mod physical;
pub mod plot;
pub mod reach;
pub mod record;
pub mod signals;
pub mod summary;
mod sweep;
pub mod video;

use std::io::IsTerminal as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::color::render;
use clap::Args;
use taskc_lang::Diagnostic;
use taskc_lang::ir::{self, Program};
use taskc_runtime::PhysicalRobot;
use taskc_runtime::dmp::library::{self, Primitive};
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{self, Inputs, Synthesized};
use taskc_sims::{Physics, Scene, SceneParams};

use crate::SummaryFormat;
use log::CsvLog;
use outcome::Sink;
use record::{JointMeta, RunMeta, TaskMeta};
use signals::Signals;

/// Arguments of `taskc run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The `.task` file to run.
    #[arg(value_name = "FILE")]
    file: PathBuf,

    /// The physical robot: `bundled` (taskc's TIAGo in MuJoCo), `menagerie` (MuJoCo Menagerie's
    /// pal_tiago, found through TASKC_MENAGERIE), the path of an MJCF or URDF file, or
    /// `kinematic` (no physics: the physical robot follows the command exactly).
    #[arg(
        long,
        default_value = "bundled",
        value_name = "bundled|menagerie|kinematic|PATH"
    )]
    model: String,

    /// Objects around the robot, resolvable by name in the spec (`object(cube_A)`): grasp
    /// (cube A), stack (A on B), rectangle (A-D), table (the table alone), empty (floor only).
    #[arg(long, default_value = "grasp", value_parser = parse_scene)]
    scene: Scene,

    /// Height of the table top above the floor in m (0.2–1.5; default 0.60): the scene differs
    /// from what the spec assumes (the wiping robustness cases, README "Wiping").
    #[arg(long, value_name = "M")]
    table_height: Option<f64>,

    /// Sliding friction coefficient of every contact with the table (default 1, MuJoCo's).
    #[arg(long, value_name = "MU")]
    table_friction: Option<f64>,

    /// Time constant of the table's contacts in s (MuJoCo's solref; default 0.02; larger is
    /// softer, like a mat on the table).
    #[arg(long, value_name = "S")]
    table_softness: Option<f64>,

    /// The longest physics step, e.g. `0.25ms` (0.1–2 ms; default: 2 ms, or less where the control
    /// period needs it): each tick then takes ⌈Δt / step⌉ MuJoCo steps of equal length. Contact
    /// that slides (wiping) needs a finer step than free motion.
    #[arg(long, value_name = "TIME", value_parser = crate::sim::parse_physics_step)]
    physics_step: Option<f64>,

    /// How long to run, e.g. `10s` or `500ms` (positive); overrides the spec's
    /// `run { duration … }`.
    #[arg(long, value_parser = crate::sim::parse_positive_duration)]
    duration: Option<f64>,

    /// Before the controller starts, let the simulated robot settle for this long holding its
    /// start posture (`run { start … }`, else home; the servos sag a few millimetres under
    /// gravity); the controller then starts from the settled state. `0s` starts at once; at most 60 s.
    #[arg(long, default_value = "0.5s", value_parser = crate::sim::parse_settle)]
    settle: f64,

    /// Write one CSV row per control tick to this file. It may not be a file the run reads
    /// (the spec, its DMP files, its model), nor, without --force, a symbolic link, a device or
    /// a FIFO.
    #[arg(long, value_name = "FILE.csv")]
    log: Option<PathBuf>,

    /// Let --log and --plot write through a symbolic link or into a device or FIFO (never over
    /// a file the run reads).
    #[arg(long)]
    force: bool,

    /// Write figures (PNG and SVG) of every task and of the joints into this folder.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,

    /// Instead of one run, sweep the priority between two tasks `A,B` from `B > A` through
    /// every soft level in both directions to `A > B` (`--levels` points), one run each, and
    /// print (and with `--plot`, draw) the final errors of both against the level.
    #[arg(long, value_name = "A,B")]
    sweep: Option<String>,

    /// Points of `--sweep`, from one strict order to the other (odd: the middle is no
    /// priority between the two).
    #[arg(long, default_value_t = 11, value_parser = clap::value_parser!(u32).range(3..=101))]
    levels: u32,

    /// Print the summary as text (a header, then a line per task and axis) or as one JSON
    /// object (on standard output).
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    summary: SummaryFormat,

    #[command(flatten)]
    ft: crate::ft_args::FtArgs,

    #[command(flatten)]
    pictures: video::PictureArgs,
}

/// `--scene` of `taskc run` and `taskc sim`.
pub(crate) fn parse_scene(text: &str) -> Result<Scene, String> {
    text.parse::<Scene>().map_err(|e| e.to_string())
}

/// Runs `taskc run`. `Ok` with the exit status (0 done; 1 the spec has errors, printed; 3 the
/// robot was held too often; 128 + a signal: see [`outcome`]), `Err` for other failures.
pub fn run(args: &RunArgs) -> Result<u8, String> {
    let path = args.file.as_path();
    // The run-time checks too, before the simulated robot is loaded and settled: what cannot
    // run is reported as `taskc check --scene` reports it, quoting what was written.
    let against = crate::preflight::Against {
        scene: Some(args.scene),
        model: &args.model,
    };
    let checked = crate::check::check_file(path, Some(&against))?;
    checked.eprint(path);
    let Some(program) = checked.program else {
        return Ok(1);
    };
    // What the run reads, read once (a sweep runs it many times).
    let loaded = Loaded {
        urdf: crate::preflight::robot_model(path, &program)?,
        source: checked.source,
        dmps: checked.dmps,
    };
    // Nothing the run reads may be written over.
    let inputs = crate::files::run_inputs(path, &program);
    if let Some(log) = &args.log {
        crate::files::check_output(log, &inputs, args.force, "the log")?;
    }
    if let Some(dir) = &args.plot {
        plot::prepare_dir(dir)?;
    }
    video::check(args, &inputs)?;
    if let Some(pair) = &args.sweep {
        return sweep::sweep(args, &program, &loaded, pair).map(|ok| if ok { 0 } else { 1 });
    }
    let signals = Signals::install()?;
    let Some(done) = execute(args, &program, &loaded, args.log.as_deref(), Some(&signals))? else {
        return Ok(1);
    };
    let Executed {
        meta,
        sink,
        summary,
        stopped,
        ended,
    } = done;
    match args.summary {
        SummaryFormat::Json => outln!(
            "{}",
            serde_json::to_string(&summary).map_err(|e| e.to_string())?
        ),
        SummaryFormat::Text => out!("{}", summary::text(&summary)),
    }
    if let Some(log) = &args.log {
        match &ended {
            Ended::LogFailed(_) => eprintln!(
                "taskc run: the log {} ends at its last whole row",
                log.display()
            ),
            _ => eprintln!("taskc run: log written to {}", log.display()),
        }
    }
    if let (Some(dir), Some(history)) = (&args.plot, &sink.history) {
        let files = plot::write_plots(&meta, history, dir)?;
        eprintln!(
            "taskc run: wrote {} figures to {}",
            files.len(),
            dir.display()
        );
    }
    let at = summary.ticks as f64 * meta.dt;
    match ended {
        Ended::Signal(sig) => {
            eprintln!(
                "taskc run: interrupted by {} at t = {at:.3} s",
                signals::name(sig)
            );
            Ok(outcome::signal_exit(sig))
        }
        Ended::LogFailed(e) | Ended::Failed(e) => {
            Err(format!("the run stopped at t = {at:.3} s: {e}"))
        }
        Ended::Done => match stopped {
            Some(why) => Err(format!("the run stopped early at {at:.3} s: {why}")),
            None => match sink.held.failure(summary.ticks) {
                Some(message) => {
                    eprintln!("{}: {message}", crate::color::error_word());
                    Ok(outcome::EXIT_HELD)
                }
                None => Ok(0),
            },
        },
    }
}

/// How the loop ended, besides a run-time error.
#[derive(Debug, Clone, PartialEq)]
enum Ended {
    /// At its duration, or on a run-time error (in `stopped`).
    Done,
    /// A signal stopped it.
    Signal(i32),
    /// The log could not be written.
    LogFailed(String),
    /// The pictures could not be drawn or written.
    Failed(String),
}

/// What one run of a program gives.
struct Executed {
    meta: RunMeta,
    sink: Sink,
    summary: summary::Summary,
    stopped: Option<String>,
    ended: Ended,
}

/// Runs `program` (checked) as `args` say, streaming the log to `log`, stopping at a tick
/// boundary when one of `signals` comes. `Ok(None)` when it cannot run as written (the
/// diagnostics are printed).
/// What a run reads from its files: the spec's text, its DMPs and its robot's model.
struct Loaded {
    source: String,
    dmps: Vec<Primitive>,
    urdf: String,
}

fn execute(
    args: &RunArgs,
    program: &Program,
    loaded: &Loaded,
    log: Option<&Path>,
    signals: Option<&Signals>,
) -> Result<Option<Executed>, String> {
    let path = args.file.as_path();
    let Loaded { source, dmps, urdf } = loaded;
    let render_diags = |d: &[Diagnostic]| render(d, &path.display().to_string(), source);

    let duration = match args.duration.or(program.run.duration_s) {
        Some(d) => d,
        None => {
            return Err(format!(
                "{}: the spec has no `run {{ duration … }}`; give one, or run with --duration",
                path.display()
            ));
        }
    };

    // Where the run starts: `run { start … }`, else the robot's home.
    let start = program
        .run
        .start
        .clone()
        .unwrap_or_else(|| program.robot.home.clone());
    // The physics follows the control rate: steps of at most 2 ms that divide the period.
    let physics = match physical::physics(program, &args.model, args.physics_step) {
        Ok(p) => p,
        Err(d) => {
            eprint!("{}", render_diags(&[d]));
            return Ok(None);
        }
    };
    let defaults = SceneParams::default();
    let params = SceneParams {
        table_height: args.table_height.unwrap_or(defaults.table_height),
        table_friction: args.table_friction.unwrap_or(defaults.table_friction),
        table_softness: args.table_softness.unwrap_or(defaults.table_softness),
    };
    if let Err(e) = params.check() {
        return Err(format!(
            "--table-height, --table-friction, --table-softness: {e}"
        ));
    }
    let mut physical = match physical::load(
        &args.model,
        args.scene,
        &params,
        program,
        physics,
        &start,
        args.settle,
    ) {
        Ok(p) => p,
        Err(physical::LoadError::Robot(d)) => {
            eprint!("{}", render_diags(&[*d]));
            return Ok(None);
        }
        Err(physical::LoadError::Other(message)) => return Err(message),
    };
    let robot = physical.robot();
    let objects = crate::preflight::scene_objects(Some(args.scene));
    let q0 = robot.state().q.clone();
    let synthesized = synth::synthesize(
        program,
        &Inputs {
            urdf,
            dmps,
            objects: &objects,
            q0: &q0,
        },
    );
    let synthesized = match synthesized {
        Ok(s) => s,
        Err(d) => {
            // What cannot run is reported like a spec error, at its task.
            eprint!("{}", render_diags(&d));
            return Ok(None);
        }
    };

    // The simulated wrist sensor is read through the F/T signal path (the kinematic robot has
    // no sensor).
    let ft = match &physical {
        physical::Physical::Sim(_) => Some(args.ft.settings()?),
        physical::Physical::Kinematic(_) => None,
    };
    let mut meta = run_meta(args, program, &synthesized, physics, urdf);
    meta.ft = ft.as_ref().map(|f| f.describe());
    if let Some(dir) = args.plot.as_deref().filter(|_| args.sweep.is_none()) {
        let inputs = crate::files::run_inputs(path, program);
        for figure in plot::figure_files(&meta, dir) {
            crate::files::check_output(&figure, &inputs, args.force, "a figure")?;
        }
    }
    let frames: Vec<String> = program.robot.frames.clone();
    let mut csv = match log {
        Some(p) => Some(CsvLog::create(p, &meta, &frames)?),
        None => None,
    };
    let planned = (duration / meta.dt).round().max(0.0) as u64;
    let plot = args.plot.is_some() && args.sweep.is_none();
    let mut sink = Sink::new(&meta, Some(planned), plot);
    let mut film = video::film(&args.pictures, &mut physical, program, duration)?;
    let outcome = match (&mut physical, film.as_mut()) {
        (physical::Physical::Sim(sim), Some(film)) => control_loop(
            synthesized,
            &mut film.tap(sim),
            LoopSettings {
                duration,
                ft,
                film: Some(film),
            },
            &meta,
            csv.as_mut(),
            &mut sink,
            signals,
        ),
        _ => control_loop(
            synthesized,
            physical.robot(),
            LoopSettings {
                duration,
                ft,
                film: None,
            },
            &meta,
            csv.as_mut(),
            &mut sink,
            signals,
        ),
    };
    let Looped {
        wall,
        physics_steps,
        physics_time,
        stopped,
        mut ended,
    } = outcome?;
    if let Some(c) = csv.as_mut()
        && let Err(e) = c.finish()
        && ended == Ended::Done
    {
        ended = Ended::LogFailed(e);
    }
    if let (Some(film), physical::Physical::Sim(sim)) = (film, &physical) {
        match film.finish(sim, &meta) {
            Ok(lines) => lines.iter().for_each(|l| eprintln!("taskc run: {l}")),
            Err(e) if ended == Ended::Done => ended = Ended::Failed(e),
            Err(e) => eprintln!("{}: {e}", crate::color::error_word()),
        }
    }
    let stopped = match &ended {
        Ended::Done => stopped,
        Ended::Signal(sig) => Some(format!(
            "interrupted at t = {:.3} s ({})",
            sink.summary.ticks() as f64 * meta.dt,
            signals::name(*sig)
        )),
        Ended::LogFailed(e) | Ended::Failed(e) => Some(e.clone()),
    };
    // The summary first: a failing plot must not cost the user the run's numbers.
    let physics_run = summary::PhysicsRun {
        steps: physics_steps,
        time_s: physics_time,
    };
    let summary = sink
        .summary
        .finish(&meta, wall, physics_run, stopped.clone());
    Ok(Some(Executed {
        meta,
        sink,
        summary,
        stopped,
        ended,
    }))
}

/// Loads the program's DMPs (paths relative to the `.task` file's folder; `taskc check` has
/// already reported missing or invalid files).
pub(crate) fn load_dmps(task_file: &Path, program: &Program) -> Result<Vec<Primitive>, String> {
    let base = task_file.parent().unwrap_or_else(|| Path::new("."));
    program
        .dmps
        .iter()
        .map(|d| {
            let file = base.join(&d.path);
            let (_, taught) = library::load_taught(&file)
                .map_err(|e| format!("{}: DMP `{}`: {e}", file.display(), d.name))?;
            Ok(taught.into_primitive())
        })
        .collect()
}

/// What a run is, for its log, summary and figures: `spec`, `model` and `scene` as the run
/// names them, and the program as synthesized.
pub(crate) struct MetaOf<'a> {
    pub spec: String,
    pub model: &'a str,
    pub scene: Scene,
}

fn run_meta(
    args: &RunArgs,
    program: &Program,
    s: &Synthesized,
    physics: Physics,
    urdf: &str,
) -> RunMeta {
    let of = MetaOf {
        spec: args.file.display().to_string(),
        model: &args.model,
        scene: args.scene,
    };
    meta_of(&of, program, s, physics, urdf)
}

/// [`run_meta`] for another caller than `taskc run` (the REPL's log).
pub(crate) fn meta_of(
    of: &MetaOf<'_>,
    program: &Program,
    s: &Synthesized,
    physics: Physics,
    urdf: &str,
) -> RunMeta {
    let names = ["x", "y", "z", "rx", "ry", "rz"];
    let model = taskc_runtime::RobotModel::from_urdf_str(urdf).ok();
    let tasks = program
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let force = matches!(
                t.kind,
                ir::TaskKind::ForceIndirect | ir::TaskKind::ForceMeasured
            );
            let (mut axes, mut units, mut pb, mut vb, mut world_axes) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            match &t.axes {
                ir::Axes::Joints(js) => {
                    for &j in js {
                        axes.push(program.robot.joints.get(j).cloned().unwrap_or_default());
                        units.push(if s.prismatic.get(j).copied().unwrap_or(false) {
                            "m"
                        } else {
                            "rad"
                        });
                        pb.push(None);
                        vb.push(None);
                        world_axes.push(false);
                    }
                }
                ir::Axes::Cartesian { linear, angular } => {
                    for (offset, block) in [(0, linear), (3, angular)] {
                        for k in 0..3 {
                            if !block.select[k] {
                                continue;
                            }
                            axes.push(names[offset + k].to_string());
                            units.push(match (force, offset) {
                                (true, 0) => "N",
                                (true, _) => "Nm",
                                (false, 0) => "m",
                                (false, _) => "rad",
                            });
                            let world = block.expressed == ir::Expressed::World;
                            world_axes.push(world);
                            let bound = |b: &Option<ir::Bound>| {
                                b.as_ref()
                                    .filter(|_| offset == 0 && world && !force)
                                    .and_then(|b| Some((*b.lower.get(k)?, *b.upper.get(k)?)))
                            };
                            pb.push(bound(&t.bounds.position));
                            vb.push(bound(&t.bounds.velocity));
                        }
                    }
                }
            }
            TaskMeta {
                name: t.name.clone(),
                kind: t.kind,
                rank: s.ranks.get(i).copied().unwrap_or(1),
                axes,
                units,
                position_bounds: pb,
                velocity_bounds: vb,
                velocity_controlled: t.gains.k.iter().map(|k| *k == 0.0).collect(),
                world: world_axes,
                reach: reach::of_task(program, t, model.as_ref()),
            }
        })
        .collect();
    let joints = program
        .robot
        .joints
        .iter()
        .zip(&s.limits)
        .enumerate()
        .map(|(j, (name, l))| JointMeta {
            name: name.clone(),
            unit: if s.prismatic.get(j).copied().unwrap_or(false) {
                "m"
            } else {
                "rad"
            },
            lower: l.lower,
            upper: l.upper,
            velocity: l.velocity,
            acceleration: l.acceleration,
        })
        .collect();
    RunMeta {
        spec: of.spec.clone(),
        model: of.model.to_string(),
        scene: of.scene.name().to_string(),
        dt: s.dt,
        physics_timestep: physics.timestep,
        substeps: physics.substeps,
        objective: match program.run.objective {
            ir::Objective::Coupled => "coupled",
            ir::Objective::Thesis => "thesis",
            ir::Objective::Projected => "projected",
        },
        tasks,
        joints,
        ft: None,
        contact: of.model != crate::run::physical::KINEMATIC,
    }
}

/// A progress line on standard error, when it is a terminal and the run is long enough.
struct Progress {
    on: bool,
    total: f64,
    start: Instant,
    last: Instant,
}

impl Progress {
    fn new(total: f64) -> Self {
        let now = Instant::now();
        Progress {
            on: std::io::stderr().is_terminal() && total > 1.0,
            total,
            start: now,
            last: now,
        }
    }

    fn show(&mut self, t: f64, frames_left: Option<usize>) {
        if !self.on || self.last.elapsed().as_secs_f64() < 0.1 {
            return;
        }
        self.last = Instant::now();
        let width = 30;
        let done = ((t / self.total).clamp(0.0, 1.0) * width as f64) as usize;
        let wall = self.start.elapsed().as_secs_f64().max(1e-9);
        eprint!(
            "\r[{}{}] {:.1}/{:.1} s  {:.0}x real time ",
            "=".repeat(done),
            " ".repeat(width - done),
            t,
            self.total,
            t / wall
        );
        if let Some(n) = frames_left {
            eprint!(" {n} frames left ");
        }
    }

    fn clear(&self) {
        if self.on {
            eprint!("\r{}\r", " ".repeat(90));
        }
    }
}

/// What the loop ran (its ticks went to the [`Sink`]).
struct Looped {
    /// Wall time of the loop, s.
    wall: f64,
    /// Physics steps taken.
    physics_steps: u64,
    /// The physical robot's clock over the loop, s.
    physics_time: f64,
    /// Why it stopped early on a run-time error, if it did.
    stopped: Option<String>,
    /// Whether a signal or the log stopped it.
    ended: Ended,
}

/// How long the loop runs, how it reads the wrist F/T sensor (`None`: as the robot gives it),
/// and the film the frames its tap took are drawn into after each tick.
struct LoopSettings<'f> {
    duration: f64,
    ft: Option<taskc_runtime::ft::FtSettings>,
    film: Option<&'f mut video::Film>,
}

/// The loop ([`Runner`]) with the progress line and the CSV log: every tick goes to `sink` and
/// the log; an error (instability, a refused command, a non-finite value) stops it after that
/// tick, and so do a signal and a log that cannot be written. Nothing here grows with the run.
/// With a `film`, the frames its tap took are drawn after each tick.
fn control_loop(
    s: Synthesized,
    robot: &mut dyn PhysicalRobot,
    how: LoopSettings<'_>,
    meta: &RunMeta,
    mut csv: Option<&mut CsvLog>,
    sink: &mut Sink,
    signals: Option<&Signals>,
) -> Result<Looped, String> {
    let LoopSettings {
        duration,
        ft,
        mut film,
    } = how;
    let dt = s.dt;
    let mut runner = Runner::from_synthesized(s, robot)
        .map_err(|e| format!("internal: {e}"))?
        .with_duration(duration);
    if let Some(ft) = ft {
        runner
            .set_ft(ft)
            .map_err(|e| format!("{e} (see --ft-cutoff and --ft-sensor)"))?;
    }
    // `physical::physics` chose the robot's timestep to divide the period; check it was used.
    if runner.substeps() != meta.substeps {
        return Err(format!(
            "internal: {} robot steps of {} s do not make the control period {dt} s",
            meta.substeps,
            runner.robot().timestep()
        ));
    }
    let mut progress = Progress::new(duration);
    let mut ended = Ended::Done;
    // Each step of the whole loop is timed from the end of the last one (the first from here).
    let mut step_start = Instant::now();
    let stats = runner.run(|row| {
        sink.add(meta, row);
        if let Some(c) = csv.as_deref_mut()
            && let Err(e) = c.write(meta, row)
        {
            ended = Ended::LogFailed(e);
            return ControlFlow::Break(());
        }
        if let Some(sig) = signals.and_then(Signals::received) {
            ended = Ended::Signal(sig);
            return ControlFlow::Break(());
        }
        match film.as_deref_mut().map(|f| f.tick(meta, row)) {
            Some(Err(e)) => {
                ended = Ended::Failed(e);
                return ControlFlow::Break(());
            }
            Some(Ok(false)) => {
                eprintln!(
                    "\ntaskc run: the viewer was closed at t = {:.3} s",
                    row.time
                );
                return ControlFlow::Break(());
            }
            _ => {}
        }
        progress.show(
            sink.summary.ticks() as f64 * dt,
            film.as_deref().map(video::Film::left),
        );
        let now = Instant::now();
        sink.summary
            .add_step_time((now - step_start).as_secs_f64() * 1e6);
        step_start = now;
        ControlFlow::Continue(())
    });
    progress.clear();
    Ok(Looped {
        wall: stats.wall_time,
        physics_steps: stats.physics_steps,
        physics_time: stats.sim_time,
        stopped: stats.stopped.map(|e| e.to_string()),
        ended,
    })
}

#[cfg(test)]
mod tests;
