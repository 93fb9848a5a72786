//! `taskc teach SPEC --operator OP -o NAME.dmp.json`: kinesthetic teaching in simulation
//! (thesis Sec. 3.2, Table 3.1). The teaching spec runs on the simulated TIAGo while a simulated
//! operator ([`taskc_sims::Operator`]) guides the gripper by the wrist; the spec's one
//! `ft_sensor` task turns the sensed push into motion (admittance, Alg. 4). The end-effector's
//! physical pose is recorded every tick, trimmed to rest-to-rest ([`demo::trim`]), fitted as a
//! pose DMP (position and quaternion, Eq. 2.27) and written atomically to the DMP library file.
//! With `--video`, `--storyboard` or `--view` the teaching is drawn as `taskc run` draws a run
//! ([`crate::run::video`]), from snapshots a tap takes, so the demonstration is the same.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | arguments, checking the spec, loading, the loop, the fit, the report |
//! | `demo.rs` | the recorded samples, the rest-to-rest trim, the operator's targets reached |
//! | `plot.rs` | the teaching figures: the external wrench (Fig. 3.5), the demonstration and its DMP |

pub mod demo;
mod plot;

use std::path::PathBuf;

use clap::Args;
use taskc_lang::ir::{self, Program, Source};
use taskc_lang::{Diagnostic, render};
use taskc_runtime::PhysicalRobot;
use taskc_runtime::dmp::FitOptions;
use taskc_runtime::dmp::library::{self, Demonstration, DmpFile, FitRecord, Training};
use taskc_runtime::quat;
use taskc_runtime::reference::lock_wrench;
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{self, Inputs};
use taskc_sims::render::{Shots, Tap};
use taskc_sims::{Operator, Scene};

use crate::run::log::CsvLog;
use crate::run::outcome::Sink;
use crate::run::physical::{self, LoadError, Physical};
use crate::run::signals::{self, Signals};
use crate::run::video::{self, Film, PictureArgs};
use crate::run::{MetaOf, meta_of};
use demo::Sample;

/// Arguments of `taskc teach`.
#[derive(Debug, Args)]
pub struct TeachArgs {
    /// The teaching spec: exactly one `cartesian.pose` or `cartesian.position` task with
    /// `source ft_sensor` (the task that follows the hand), e.g. `examples/teach.task` (Table
    /// 3.1 tuned for the simulation) or `examples/table_3_1.task`.
    #[arg(value_name = "SPEC")]
    spec: PathBuf,

    /// The simulated operator's script (`.op`, see `examples/operators/README.md`).
    #[arg(long, value_name = "OP")]
    operator: PathBuf,

    /// The DMP library file to write (atomically). Never one the command reads; an existing
    /// file only with --force.
    #[arg(short, long, value_name = "NAME.dmp.json")]
    output: PathBuf,

    /// The simulated robot: `bundled`, `menagerie` or the path of an MJCF or URDF file
    /// (`kinematic` has no physics: nothing can push it).
    #[arg(long, default_value = "bundled", value_name = "bundled|menagerie|PATH")]
    model: String,

    /// The scene the operator's script was written for (its `move to cube_…` targets).
    #[arg(long, default_value = "grasp", value_parser = crate::run::parse_scene)]
    scene: Scene,

    /// The longest the teaching may run (default: the spec's `run { duration … }`, else the
    /// operator's script and 5 s more); it ends earlier once the script is done and the
    /// end-effector has rested for 0.5 s.
    #[arg(long, value_parser = crate::sim::parse_positive_duration)]
    duration: Option<f64>,

    /// Let the robot settle at its start posture this long before the operator takes it.
    #[arg(long, default_value = "0.5s", value_parser = crate::sim::parse_settle)]
    settle: f64,

    /// Number of Gaussian kernels N of the DMPs (as `taskc dmp fit`).
    #[arg(long, default_value_t = 30)]
    kernels: usize,

    /// Kernel width scale (as `taskc dmp fit`).
    #[arg(long, default_value_t = 1.5)]
    width: f64,

    /// Write one CSV row per control tick to this file (the columns of `taskc run --log`).
    #[arg(long, value_name = "FILE.csv")]
    log: Option<PathBuf>,

    /// Write figures (PNG and SVG) into this folder: `taskc run`'s (every task, the joints
    /// against their limits) and the teaching's (`teach_wrench`, `teach_demo`).
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,

    /// Replace an existing --output file, and let --log and --plot write through a symbolic
    /// link (never over a file the command reads).
    #[arg(long)]
    force: bool,

    #[command(flatten)]
    ft: crate::ft_args::FtArgs,

    #[command(flatten)]
    pictures: PictureArgs,
}

/// The end-effector at rest for this long after the script's end ends the teaching, s.
const REST_TO_STOP: f64 = 0.5;
/// Without a duration, the teaching runs at most this long past the script's end, s.
const AFTER_SCRIPT: f64 = 5.0;

/// Runs `taskc teach`. `Ok(1)` when the spec has errors (printed).
pub fn run(args: &TeachArgs) -> Result<u8, String> {
    if args.model == physical::KINEMATIC {
        return Err(
            "--model kinematic cannot be taught: the kinematic robot has no physics and no F/T \
             sensor, so nothing can push it; teach on `bundled`, `menagerie` or a model file"
                .into(),
        );
    }
    let path = args.spec.as_path();
    let against = crate::preflight::Against {
        scene: Some(args.scene),
        model: &args.model,
    };
    let checked = crate::check::check_file(path, Some(&against))?;
    eprint!("{}", checked.rendered);
    let Some(program) = checked.program else {
        return Ok(1);
    };
    let shown = path.display().to_string();
    let follow = match follow_task(&program) {
        Ok(k) => k,
        Err(d) => {
            eprint!("{}", render(&[*d], &shown, &checked.source));
            return Ok(1);
        }
    };
    let operator = Operator::load(&args.operator).map_err(|e| e.to_string())?;

    // Nothing read is written over; an existing DMP file only with --force.
    let mut inputs = crate::files::run_inputs(path, &program);
    inputs.push(args.operator.clone());
    crate::files::check_output(&args.output, &inputs, args.force, "the DMP file")?;
    if args.output.exists() && !args.force {
        return Err(format!(
            "{}: the file exists; give another -o, or --force to replace it",
            args.output.display()
        ));
    }
    if let Some(log) = &args.log {
        crate::files::check_output(log, &inputs, args.force, "the log")?;
    }
    if let Some(dir) = &args.plot {
        crate::run::plot::prepare_dir(dir)?;
    }
    video::check_pictures(&args.pictures, &args.model, &inputs, args.force)?;
    for picture in [&args.pictures.video, &args.pictures.storyboard]
        .into_iter()
        .flatten()
    {
        if picture == &args.output || args.log.as_ref() == Some(picture) {
            return Err(format!(
                "{}: the pictures need a file of their own (it is also the DMP file or the log)",
                picture.display()
            ));
        }
    }

    let urdf = crate::preflight::robot_model(path, &program)?;
    let start = program
        .run
        .start
        .clone()
        .unwrap_or_else(|| program.robot.home.clone());
    let physics = match physical::physics(&program, &args.model) {
        Ok(p) => p,
        Err(d) => {
            eprint!("{}", render(&[d], &shown, &checked.source));
            return Ok(1);
        }
    };
    let loaded = physical::load(
        &args.model,
        args.scene,
        &taskc_sims::SceneParams::default(),
        &program,
        physics,
        &start,
        args.settle,
    );
    let mut sim = match loaded {
        Ok(Physical::Sim(sim)) => sim,
        Ok(Physical::Kinematic(_)) => return Err("internal: a kinematic robot to teach".into()),
        Err(LoadError::Robot(d)) => {
            eprint!("{}", render(&[*d], &shown, &checked.source));
            return Ok(1);
        }
        Err(LoadError::Other(message)) => return Err(message),
    };
    let objects = crate::preflight::scene_objects(Some(args.scene));
    let q0 = sim.state().q.clone();
    let synthesized = match synth::synthesize(
        &program,
        &Inputs {
            urdf: &urdf,
            dmps: &checked.dmps,
            objects: &objects,
            q0: &q0,
        },
    ) {
        Ok(s) => s,
        Err(d) => {
            eprint!("{}", render(&d, &shown, &checked.source));
            return Ok(1);
        }
    };
    let of = MetaOf {
        spec: shown.clone(),
        model: &args.model,
        scene: args.scene,
    };
    let ft = args.ft.settings()?;
    let mut meta = meta_of(&of, &program, &synthesized, physics, &urdf);
    meta.ft = Some(ft.describe());
    if let Some(dir) = &args.plot {
        for figure in crate::run::plot::figure_files(&meta, dir)
            .into_iter()
            .chain(plot::figure_files(dir))
        {
            crate::files::check_output(&figure, &inputs, args.force, "a figure")?;
        }
    }
    let script_end = operator.script().duration();
    let limit = args
        .duration
        .or(program.run.duration_s)
        .unwrap_or(script_end + AFTER_SCRIPT);

    // The operator takes the gripper now: its script's time zero is the first tick.
    sim.set_operator(Some(operator))
        .map_err(|e| e.to_string())?;
    let frame = program.tasks[follow].frame.unwrap_or(0);
    let frame_name = program
        .robot
        .frames
        .get(frame)
        .cloned()
        .unwrap_or_else(|| "ee".into());
    let mut csv = match &args.log {
        Some(p) => Some(CsvLog::create(p, &meta, &program.robot.frames)?),
        None => None,
    };
    let planned = (limit / meta.dt).round().max(0.0) as u64;
    let mut sink = Sink::new(&meta, Some(planned), args.plot.is_some());
    let signals = Signals::install()?;
    // The pictures (after the robot has loaded and settled): frames are snapshots a tap takes
    // as the physics passes their times, so the teaching is the same with and without them.
    // Without pictures the tap takes none.
    let mut film = match args.pictures.any() {
        true => Some(Film::open_ended(&args.pictures, &sim, &program, limit)?),
        false => None,
    };
    let tapped = match &film {
        Some(f) => f.tap(&mut sim),
        None => Tap::new(&mut *sim, Shots::at(Vec::new())),
    };

    let mut runner =
        Runner::from_synthesized(synthesized, tapped).map_err(|e| format!("internal: {e}"))?;
    // The wrist sensor through the F/T signal path (sensor model, low-pass, compensation with
    // --calibration), as `taskc run` reads it.
    runner
        .set_ft(ft)
        .map_err(|e| format!("{e} (see --ft-cutoff and --ft-sensor)"))?;
    let mut samples: Vec<Sample> = Vec::new();
    let mut wrenches: Vec<plot::WrenchRow> = Vec::new();
    let mut rest_since: Option<f64> = None;
    let mut stopped: Option<String> = None;
    // When the viewer's window was closed (it ends the teaching), s; a signal's message.
    let mut closed: Option<f64> = None;
    let mut interrupted: Option<String> = None;
    let mut contacts: Vec<(String, String, f64)> = Vec::new();
    let deadband = match &program.tasks[follow].source {
        Source::FtSensor(a) => a.deadband,
        Source::Blocks { position, .. } => match position.as_ref() {
            Source::FtSensor(a) => a.deadband,
            _ => ir::Admittance::DEFAULT.deadband,
        },
        _ => ir::Admittance::DEFAULT.deadband,
    };
    loop {
        let row = match runner.step() {
            Ok(row) => row,
            Err(e) => {
                stopped = Some(e.to_string());
                break;
            }
        };
        sink.add(&meta, &row);
        for (body, object) in &row.contacts {
            if !contacts.iter().any(|(b, o, _)| b == body && o == object) {
                contacts.push((body.clone(), object.clone(), row.time));
            }
        }
        if let Some(c) = csv.as_mut() {
            c.write(&meta, &row)?;
        }
        let estimate = runner
            .wrench_slot()
            .map(|slot| lock_wrench(slot).wrench)
            .unwrap_or_default();
        let applied = runner.robot().sim().operator_wrench().copied();
        let pose = row.physical_frames.get(frame).copied().unwrap_or_default();
        let sample = Sample {
            time: row.time,
            position: [pose[0], pose[1], pose[2]],
            orientation: [pose[3], pose[4], pose[5], pose[6]],
            target: applied.and_then(|a| a.target),
        };
        wrenches.push(plot::WrenchRow {
            time: row.time,
            estimate,
            applied: applied.map(|a| {
                [
                    a.force[0],
                    a.force[1],
                    a.force[2],
                    a.torque[0],
                    a.torque[1],
                    a.torque[2],
                ]
            }),
        });
        if let Some(last) = samples.last() {
            let (v, w) = demo::speeds(last, &sample);
            let resting = v <= demo::LINEAR_SPEED && w <= demo::ANGULAR_SPEED;
            rest_since = match (resting, rest_since) {
                (true, Some(t)) => Some(t),
                (true, None) => Some(sample.time),
                (false, _) => None,
            };
        }
        samples.push(sample);
        match film.as_mut().map(|f| f.tick(&meta, &row)) {
            Some(Err(e)) => {
                stopped = Some(e);
                break;
            }
            Some(Ok(false)) => {
                eprintln!(
                    "taskc teach: the viewer was closed at t = {:.3} s",
                    row.time
                );
                closed = Some(row.time);
                break;
            }
            _ => {}
        }
        if let Some(why) = runner.stopped() {
            stopped = Some(why.to_string());
            break;
        }

        let t = row.time + meta.dt;
        let at_rest = rest_since.is_some_and(|r| t - r >= REST_TO_STOP);
        if (t >= script_end && at_rest) || t >= limit - 1e-9 {
            break;
        }
        if let Some(sig) = signals.received() {
            interrupted = Some(format!(
                "interrupted by {} at t = {t:.3} s; nothing was written to {}",
                signals::name(sig),
                args.output.display()
            ));
            break;
        }
    }
    drop(runner);
    if let Some(c) = csv.as_mut() {
        c.finish()?;
    }
    // The pictures, also of a teaching that stopped (they show how far it came).
    if let Some(film) = film {
        let lines = film.finish(&sim, &meta)?;
        lines.iter().for_each(|l| eprintln!("taskc teach: {l}"));
    }
    if let Some(message) = interrupted {
        return Err(message);
    }
    if let Some(t) = closed.filter(|t| t + meta.dt < script_end) {
        return Err(format!(
            "the viewer was closed at t = {t:.3} s, before the operator's script ended (at \
             {script_end:.3} s); nothing was written to {}",
            args.output.display()
        ));
    }
    if let Some(why) = stopped {
        return Err(format!(
            "the teaching stopped at t = {:.3} s: {why}; nothing was written to {}",
            samples.last().map_or(0.0, |s| s.time),
            args.output.display()
        ));
    }
    let recorded = samples.last().map_or(0.0, |s| s.time + meta.dt);
    if let Some(message) = sink.held.failure(sink.summary.ticks()) {
        eprintln!("warning: {message}");
    }

    // Rest to rest, then the fit.
    let range = demo::trim(&samples).map_err(|e| format!("{}: {e}", args.operator.display()))?;
    let kept = &samples[range.clone()];
    let t0 = kept.first().map_or(0.0, |s| s.time);
    let times: Vec<f64> = kept.iter().map(|s| s.time - t0).collect();
    let positions: Vec<[f64; 3]> = kept.iter().map(|s| s.position).collect();
    let orientations: Vec<_> = kept
        .iter()
        .map(|s| quat::from_wxyz(s.orientation))
        .collect();
    let demonstration = Demonstration::Pose {
        times: &times,
        positions: &positions,
        orientations: &orientations,
    };
    let options = FitOptions {
        kernels: args.kernels,
        width_scale: args.width,
        ..FitOptions::default()
    };
    let taught = library::fit(&demonstration, options).map_err(|e| match e {
        taskc_runtime::dmp::FitError::BadKernels { n, width_scale } => format!(
            "--kernels {n} --width {width_scale}: need at least 2 kernels and a positive width"
        ),
        other => format!("the demonstration cannot be fitted: {other}"),
    })?;
    let rms = taught.rms_error(&demonstration);
    let columns: Vec<String> = ["x", "y", "z", "qw", "qx", "qy", "qz"]
        .iter()
        .map(|c| format!("{frame_name}.physical.{c}"))
        .collect();
    let training = Training {
        source: Some(format!(
            "taskc teach {} --operator {} --scene {}",
            shown,
            args.operator.display(),
            args.scene.name()
        )),
        date: Some(library::now_rfc3339()),
        samples: Some(kept.len()),
        columns,
        rms_error: rms.clone(),
        fit_options: Some(FitRecord::from(options)),
    };
    let file = DmpFile::from_taught(&taught, training);
    library::save(&args.output, &file).map_err(|e| e.to_string())?;

    // The report.
    let first = kept.first().copied().unwrap_or(samples[0]);
    let last = kept.last().copied().unwrap_or(samples[0]);
    outln!(
        "taught {} from {} ({} scene, {}): recorded {:.3} s, trimmed to {:.3} s from t = {:.3} s \
         to {:.3} s (moving: faster than {} mm/s or {} rad/s for {} ticks, in stretches that \
         go {} mm or {} rad; {} s of rest kept on each side)",
        args.output.display(),
        args.operator.display(),
        args.scene.name(),
        args.model,
        recorded,
        last.time - first.time,
        first.time,
        last.time,
        demo::LINEAR_SPEED * 1e3,
        demo::ANGULAR_SPEED,
        demo::MOVING_TICKS,
        demo::MIN_TRAVEL * 1e3,
        demo::MIN_TURN,
        demo::PADDING
    );
    outln!(
        "  start  [{}] m   goal [{}] m",
        vec3(first.position),
        vec3(last.position)
    );
    let qs = quat::from_wxyz(first.orientation);
    let qg = quat::from_wxyz(last.orientation);
    outln!(
        "  orientation: start [{}], goal [{}] (w, x, y, z), {:.4} rad apart",
        vec4(first.orientation),
        vec4(last.orientation),
        qs.angle_to(&qg)
    );
    let names = ["x", "y", "z", "η_x", "η_y", "η_z"];
    let parts: Vec<String> = names
        .iter()
        .zip(&rms)
        .zip(taught.range())
        .enumerate()
        .map(|(d, ((n, e), r))| {
            let unit = if d < 3 { "mm" } else { "mrad" };
            format!(
                "{n} {:.3} {unit} ({:.2} % of {:.1} {unit})",
                e * 1e3,
                if *r > 0.0 { 100.0 * e / r } else { 0.0 },
                r * 1e3
            )
        })
        .collect();
    outln!(
        "  pose DMP, {} kernels (width scale {}), {} samples; RMS fit error: {}",
        args.kernels,
        args.width,
        kept.len(),
        parts.join(", ")
    );
    let reached = demo::targets(&samples);
    for (i, r) in reached.iter().enumerate() {
        outln!(
            "  target {} [{}] m (held {:.2}–{:.2} s): end-effector {:.1} mm from it at {:.2} s, \
             closest {:.1} mm",
            i + 1,
            vec3(r.target),
            r.at,
            r.until,
            r.final_distance * 1e3,
            r.until,
            r.closest * 1e3
        );
    }
    if let Some(r) = reached.last() {
        outln!(
            "  the DMP's goal is {:.1} mm from the operator's last target",
            demo::dist(last.position, r.target) * 1e3
        );
    }
    if !contacts.is_empty() {
        let list: Vec<String> = contacts
            .iter()
            .map(|(b, o, t)| format!("{b}–{o} from {t:.2} s"))
            .collect();
        outln!("  contacts with the scene: {}", list.join(", "));
    }
    if let Some(log) = &args.log {
        eprintln!("taskc teach: log written to {}", log.display());
    }
    if let Some(dir) = &args.plot {
        let mut files = match &sink.history {
            Some(h) => crate::run::plot::write_plots(&meta, h, dir)?,
            None => Vec::new(),
        };
        let view = plot::TeachView {
            samples: &samples,
            kept: range,
            wrenches: &wrenches,
            deadband,
            taught: &taught,
            frame: &frame_name,
        };
        files.extend(plot::write(dir, &view)?);
        eprintln!(
            "taskc teach: wrote {} figures to {}",
            files.len(),
            dir.display()
        );
    }
    outln!("wrote {}", args.output.display());
    Ok(0)
}

/// The task that follows the hand: the one `cartesian.pose` or `cartesian.position` task whose
/// (position) source is `ft_sensor`. None or several is a diagnostic naming the fix.
fn follow_task(program: &Program) -> Result<usize, Box<Diagnostic>> {
    let is_ft = |s: &Source| match s {
        Source::FtSensor(_) => true,
        Source::Blocks { position, .. } => matches!(position.as_ref(), Source::FtSensor(_)),
        _ => false,
    };
    let found: Vec<usize> = program
        .tasks
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            matches!(
                t.kind,
                ir::TaskKind::CartesianPose | ir::TaskKind::CartesianPosition
            ) && is_ft(&t.source)
        })
        .map(|(k, _)| k)
        .collect();
    match found.as_slice() {
        [k] => Ok(*k),
        [] => {
            let span = program.tasks.first().map(|t| t.span).unwrap_or_default();
            Err(Box::new(
                Diagnostic::error(
                    "task::teach::no_follow_task",
                    "the spec has no task that follows the hand: teaching needs one \
                     `cartesian.pose` or `cartesian.position` task with `source ft_sensor`",
                    span,
                )
                .with_label("no task here follows the operator's push")
                .with_help(
                    "add a task like Table 3.1's: `task follow: cartesian.pose { axes world.xyz, \
                     world.rxryrz  source ft_sensor  gains D 80 }` above the others (see \
                     examples/table_3_1.task)",
                ),
            ))
        }
        [first, second, ..] => Err(Box::new(
            Diagnostic::error(
                "task::teach::two_follow_tasks",
                format!(
                    "the spec has more than one task that follows the hand (`{}` and `{}`): \
                     teaching records one end-effector",
                    program.tasks[*first].name, program.tasks[*second].name
                ),
                program.tasks[*second].span,
            )
            .with_label("a second `ft_sensor` task")
            .with_help(
                "keep one `ft_sensor` pose or position task; give the others another source",
            ),
        )),
    }
}

fn vec3(v: [f64; 3]) -> String {
    format!("{:.4}, {:.4}, {:.4}", v[0], v[1], v[2])
}

fn vec4(v: [f64; 4]) -> String {
    format!("{:.4}, {:.4}, {:.4}, {:.4}", v[0], v[1], v[2], v[3])
}
