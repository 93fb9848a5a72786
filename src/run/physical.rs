//! The physical robot of a run and the physics under its control rate: MuJoCo's TIAGo with a
//! timestep that divides the control period ([`taskc_sims::rate`]), or the kinematic robot,
//! which takes one step of the control period per tick and so runs every rate the language
//! allows (1 Hz to 100 kHz).

use taskc_lang::Diagnostic;
use taskc_lang::ir::Program;
use taskc_runtime::{KinematicRobot, PhysicalRobot};
use taskc_sims::rate::{MAX_RATE_HZ, MIN_RATE_HZ};
use taskc_sims::{ModelSource, Physics, RateError, Scene, SceneParams, Simulation};
use taskc_stdlib::tiago;

/// The `--model` of the robot without physics.
pub const KINEMATIC: &str = "kinematic";

/// The physical robot of a run.
pub enum Physical {
    /// TIAGo in MuJoCo.
    Sim(Box<Simulation>),
    /// The robot that follows its command exactly.
    Kinematic(KinematicRobot),
}

impl Physical {
    /// The robot behind the boundary the loop drives.
    pub fn robot(&mut self) -> &mut dyn PhysicalRobot {
        match self {
            Physical::Sim(s) => s.as_mut(),
            Physical::Kinematic(k) => k,
        }
    }
}

/// The physics of `program`'s control rate on `model`. A rate the simulator cannot follow is a
/// `task::run::rate` diagnostic at the program's `rate` setting.
pub fn physics(program: &Program, model: &str) -> Result<Physics, Diagnostic> {
    let run = &program.run;
    if model == KINEMATIC {
        return Ok(Physics {
            substeps: 1,
            timestep: run.dt_s,
        });
    }
    Physics::for_rate(run.rate_hz).map_err(|e| {
        let label = match &e {
            RateError::TooSlow { .. } => "too slow to simulate",
            RateError::TooFast { .. } => "too fast to simulate",
            RateError::NotPositive { .. } => "not a rate",
        };
        Diagnostic::error(
            "task::run::rate",
            e.to_string(),
            run.rate_span.unwrap_or_default(),
        )
        .with_label(label)
        .with_help(format!(
            "on a simulated robot the rate must be between {MIN_RATE_HZ} Hz and {MAX_RATE_HZ} Hz \
             (the physics step is at most 2 ms and divides the control period); --model \
             kinematic runs every rate the language allows (1 Hz to 100 kHz)"
        ))
    })
}

/// Why the physical robot could not be loaded.
pub enum LoadError {
    /// The program's robot is not the simulated one (`task::run::model` at the robot).
    Robot(Box<Diagnostic>),
    /// Anything else (the simulator, the model file, settling).
    Other(String),
}

impl From<String> for LoadError {
    fn from(message: String) -> Self {
        LoadError::Other(message)
    }
}

/// Loads the physical robot of `model` with `physics`' timestep, at `start`, and lets a
/// simulated one settle there for `settle` seconds. A simulated robot whose joints are not the
/// program's is reported before settling.
pub fn load(
    model: &str,
    scene: Scene,
    params: &SceneParams,
    program: &Program,
    physics: Physics,
    start: &[f64],
    settle: f64,
) -> Result<Physical, LoadError> {
    if model == KINEMATIC {
        let robot = KinematicRobot::new(program.robot.joints.clone(), start, physics.timestep)
            .map_err(|e| e.to_string())?;
        return Ok(Physical::Kinematic(robot));
    }
    let source = ModelSource::parse(model);
    model_limits(model, program)?;
    let mut sim = Simulation::load_scene(&source, scene, params, physics.timestep)
        .map_err(|e| e.to_string())?;
    let simulated = sim.joint_names();
    if simulated != program.robot.joints.as_slice() {
        let d = Diagnostic::error(
            "task::run::model",
            format!(
                "robot `{}` has the joints [{}], but the simulated robot has [{}]",
                program.robot.name,
                program.robot.joints.join(", "),
                simulated.join(", ")
            ),
            program.robot_span,
        )
        .with_label("not the simulated robot")
        .with_help(
            "list the simulated robot's joints, in its order, or run with --model kinematic",
        );
        return Err(LoadError::Robot(Box::new(d)));
    }
    if start.len() == tiago::DOF {
        sim.set_joint_positions(start);
    }
    taskc_runtime::hold_posture(&mut sim, start, settle)
        .map_err(|e| format!("while settling at the start posture: {e}"))?;
    Ok(Physical::Sim(Box::new(sim)))
}

/// A `--model` URDF's joint limits, read as the robot item's model is: NaN, infinite or inverted
/// position limits and non-positive velocity limits are `task::run::model` at the robot, naming
/// the joint (MuJoCo would simulate them); `taskc check --model` reports them too. An MJCF
/// file is MuJoCo's to check.
pub fn model_limits(model: &str, program: &Program) -> Result<(), LoadError> {
    let ModelSource::File(path) = ModelSource::parse(model) else {
        return Ok(());
    };
    if path.extension().is_none_or(|e| e != "urdf") {
        return Ok(());
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read the model {}: {e}", path.display()))?;
    match taskc_runtime::RobotModel::from_urdf_str(&text) {
        Ok(_) => Ok(()),
        Err(e) => Err(LoadError::Robot(Box::new(
            Diagnostic::error(
                "task::run::model",
                format!(
                    "the simulated robot's model `{}` cannot be used: {e}",
                    path.display()
                ),
                program.robot_span,
            )
            .with_label("cannot be simulated")
            .with_help("fix the joint's `<limit>` in the --model file"),
        ))),
    }
}
