//! The simulated TIAGo: a MuJoCo model and its data behind [`PhysicalRobot`].

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::{MjtObjBase, MjtTrn};
use taskc_runtime::{PhysicalRobot, RobotError, RobotState, Wrench, robot::check_command};
use taskc_stdlib::tiago;

use crate::error::SimError;
use crate::operator::{AppliedWrench, GripperState, Operator, OperatorError, cross};
use crate::scene::{Scene, SceneParams};
use crate::source::ModelSource;
use crate::tiago::{EE_SITE, FORCE_SENSOR, FT_SITE, TIMESTEP, TORQUE_SENSOR, prepare};

/// A pose read from MuJoCo: position (m) and rotation matrix (row-major), world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, m.
    pub pos: [f64; 3],
    /// Rotation matrix, row-major.
    pub rot: [f64; 9],
}

/// TIAGo simulated in MuJoCo, driven through its position actuators.
pub struct Simulation {
    data: MjData<Box<MjModel>>,
    source: ModelSource,
    scene: Scene,
    joints: Vec<String>,
    qpos_adr: Vec<usize>,
    dof_adr: Vec<usize>,
    actuators: Vec<usize>,
    force_adr: usize,
    torque_adr: usize,
    ee_site: usize,
    ft_site: usize,
    state: RobotState,
    /// Per geom: scene object, moving robot part, or still robot part.
    geom_roles: Vec<GeomRole>,
    /// Per geom: whether it is beyond the wrist sensor (on the hand's subtree).
    beyond_sensor: Vec<bool>,
    /// The scene's force on the hand after the last step (world frame, N), read right after it
    /// (rendering runs MuJoCo's forward pass on the same data, which would change it).
    hand_contact: [f64; 3],
    /// The simulated person's hand, applied every physics step.
    operator: Option<Operator>,
    /// Simulated time when the operator was attached, s (its script's zero).
    operator_start: f64,
    /// The body the hand pushes: the one holding the F/T site, beyond the sensor.
    hand_body: usize,
    /// The operator's wrench of the last step.
    operator_wrench: Option<AppliedWrench>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("source", &self.source)
            .field("scene", &self.scene)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// Loads a TIAGo, fixes it up for taskc (see [`crate::tiago`]), adds the scene and puts the
    /// arm at the home posture with the servos holding it there. The physics step is
    /// [`TIMESTEP`] (2 ms).
    pub fn load(source: &ModelSource, scene: Scene) -> Result<Self, SimError> {
        Simulation::load_with_timestep(source, scene, TIMESTEP)
    }

    /// As [`Simulation::load`], with a physics step of `timestep` seconds (for a control rate
    /// whose period 2 ms does not divide: [`crate::rate::Physics`]).
    pub fn load_with_timestep(
        source: &ModelSource,
        scene: Scene,
        timestep: f64,
    ) -> Result<Self, SimError> {
        Simulation::load_scene(source, scene, &SceneParams::default(), timestep)
    }

    /// As [`Simulation::load_with_timestep`], with the table's height and friction of `params`.
    pub fn load_scene(
        source: &ModelSource,
        scene: Scene,
        params: &SceneParams,
        timestep: f64,
    ) -> Result<Self, SimError> {
        let model = load_model(source, scene, params, timestep)?;
        Simulation::from_model(model, source.clone(), scene)
    }

    fn from_model(model: MjModel, source: ModelSource, scene: Scene) -> Result<Self, SimError> {
        let name = source.to_string();
        let missing = |what: String| SimError::NotTiago {
            model: name.clone(),
            what,
        };
        let mut qpos_adr = Vec::new();
        let mut dof_adr = Vec::new();
        let mut actuators = Vec::new();
        for joint in tiago::JOINTS {
            let id = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, joint)
                .ok_or_else(|| missing(format!("no joint `{joint}`")))?;
            qpos_adr.push(model.jnt_qposadr()[id] as usize);
            dof_adr.push(model.jnt_dofadr()[id] as usize);
            let driving: Vec<usize> = (0..model.ffi().nu as usize)
                .filter(|&a| {
                    model.actuator_trntype()[a] == MjtTrn::mjTRN_JOINT
                        && model.actuator_trnid()[a][0] as usize == id
                })
                .collect();
            let act = driving
                .iter()
                .copied()
                .find(|&a| is_position_servo(&model, a))
                .ok_or_else(|| match driving.first() {
                    Some(&a) => missing(format!(
                        "`{joint}` is driven by actuator `{}`, which is not a position servo; taskc \
                         commands joint positions: use a model with position actuators (Menagerie's \
                         tiago_position.xml) or one without actuators (taskc adds them)",
                        model.id_to_name(MjtObjBase::mjOBJ_ACTUATOR, a).unwrap_or("(unnamed)")
                    )),
                    None => missing(format!("no actuator drives `{joint}`")),
                })?;
            actuators.push(act);
        }
        let sensor = |name: &str| {
            model
                .name_to_id(MjtObjBase::mjOBJ_SENSOR, name)
                .map(|id| model.sensor_adr()[id] as usize)
                .ok_or_else(|| missing(format!("no sensor `{name}`")))
        };
        let force_adr = sensor(FORCE_SENSOR)?;
        let torque_adr = sensor(TORQUE_SENSOR)?;
        let site = |name: &str| {
            model
                .name_to_id(MjtObjBase::mjOBJ_SITE, name)
                .ok_or_else(|| missing(format!("no site `{name}`")))
        };
        let ee_site = site(EE_SITE)?;
        let ft_site = site(FT_SITE)?;
        let hand_body = usize::try_from(model.site_bodyid()[ft_site]).unwrap_or(0);

        let first_joint = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, tiago::JOINTS[0])
            .unwrap_or(0);
        let geom_roles = geom_roles(&model, scene, first_joint);
        let beyond_sensor = subtree_geoms(&model, hand_body);
        let data = MjData::new(Box::new(model));
        let mut sim = Simulation {
            data,
            source,
            scene,
            joints: tiago::JOINTS.map(String::from).to_vec(),
            qpos_adr,
            dof_adr,
            actuators,
            force_adr,
            torque_adr,
            ee_site,
            ft_site,
            state: RobotState::at_rest(&tiago::HOME),
            geom_roles,
            beyond_sensor,
            hand_contact: [0.0; 3],
            operator: None,
            operator_start: 0.0,
            hand_body,
            operator_wrench: None,
        };
        sim.hold_other_joints_where_they_are();
        sim.set_joint_positions(&tiago::HOME);
        sim.command_positions(&tiago::HOME)
            .map_err(|e| missing(e.to_string()))?;
        Ok(sim)
    }

    /// Servos that taskc does not command (head, fingers, ...) hold their joint's start position.
    fn hold_other_joints_where_they_are(&mut self) {
        let model = self.data.model();
        let nu = model.ffi().nu as usize;
        let mut targets = Vec::new();
        for a in 0..nu {
            if self.actuators.contains(&a) || model.actuator_trntype()[a] != MjtTrn::mjTRN_JOINT {
                continue;
            }
            if is_position_servo(model, a) {
                let joint = model.actuator_trnid()[a][0] as usize;
                targets.push((a, self.data.qpos()[model.jnt_qposadr()[joint] as usize]));
            }
        }
        for (a, q) in targets {
            self.data.ctrl_mut()[a] = q;
        }
    }

    /// Where the model came from.
    pub fn source(&self) -> &ModelSource {
        &self.source
    }

    /// The scene around the robot.
    pub fn scene(&self) -> Scene {
        self.scene
    }

    /// The compiled MuJoCo model.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// MuJoCo's data, read-only: what [`crate::render`] mirrors into its own copy.
    pub(crate) fn data(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }

    /// Places the controlled joints at `q` (at rest) and recomputes the kinematics, without
    /// stepping the physics. For setting up a run and for kinematic comparisons.
    pub fn set_joint_positions(&mut self, q: &[f64]) {
        for (&adr, &value) in self.qpos_adr.iter().zip(q) {
            self.data.qpos_mut()[adr] = value;
        }
        for &adr in &self.dof_adr {
            self.data.qvel_mut()[adr] = 0.0;
        }
        self.data.forward();
        self.read_state();
    }

    /// One `mj_step` and nothing else: no stability check, no state read back (so
    /// [`PhysicalRobot::state`] goes stale). The baseline a run's loop is measured against
    /// (`sims/examples/step_alone.rs`); a run steps through [`PhysicalRobot::step`].
    pub fn step_mujoco_only(&mut self) {
        self.data.step();
    }

    /// Pose of a site, from MuJoCo's kinematics of the current state.
    pub fn site_pose(&self, site: usize) -> Pose {
        Pose {
            pos: self.data.site_xpos()[site],
            rot: self.data.site_xmat()[site],
        }
    }

    /// Pose of a body frame, from MuJoCo's kinematics of the current state.
    pub fn body_pose(&self, body: usize) -> Pose {
        Pose {
            pos: self.data.xpos()[body],
            rot: self.data.xmat()[body],
        }
    }

    /// MuJoCo's Jacobian of a site (`mj_jacSite`) restricted to the 8 controlled joints: rows 0–2
    /// linear, 3–5 angular, world frame; column j is joint j of [`tiago::JOINTS`].
    pub fn site_jacobian(&self, site: usize) -> [[f64; tiago::DOF]; 6] {
        let (jacp, jacr) = self.data.jac_site(true, true, site);
        let nv = self.data.model().ffi().nv as usize;
        let mut out = [[0.0; tiago::DOF]; 6];
        for (j, &dof) in self.dof_adr.iter().enumerate() {
            for r in 0..3 {
                out[r][j] = jacp[r * nv + dof];
                out[r + 3][j] = jacr[r * nv + dof];
            }
        }
        out
    }

    /// Index of the end-effector site.
    pub fn ee_site(&self) -> usize {
        self.ee_site
    }

    /// Index of the wrist F/T site.
    pub fn ft_site(&self) -> usize {
        self.ft_site
    }

    /// Pose of the end-effector site.
    pub fn ee_pose(&self) -> Pose {
        self.site_pose(self.ee_site)
    }

    /// Pose of the wrist F/T sensor site.
    pub fn ft_pose(&self) -> Pose {
        self.site_pose(self.ft_site)
    }

    /// Attaches a simulated operator (or, with `None`, removes it and clears the force it
    /// applied). Its script's time zero is now. Every physics step from here on applies its
    /// wrench before `mj_step` (see [`crate::operator`]). A script that names an object the
    /// model lacks is refused, naming its line.
    pub fn set_operator(&mut self, mut operator: Option<Operator>) -> Result<(), OperatorError> {
        if let Some(op) = operator.as_mut() {
            let data = &self.data;
            let object = |name: &str| {
                data.model()
                    .name_to_id(MjtObjBase::mjOBJ_BODY, name)
                    .map(|b| data.xpos()[b])
            };
            let scene = self.scene;
            op.bind(&object).map_err(|mut e| {
                e.message = format!("{} (scene `{}`)", e.message, scene.name());
                e.help = format!(
                    "the scene's objects are: {}; run the script in the scene it was written for, or give a point [x, y, z] m",
                    object_list(scene)
                );
                e
            })?;
        }
        self.data.xfrc_applied_mut()[self.hand_body] = [0.0; 6];
        self.operator = operator;
        self.operator_start = self.data.time();
        self.operator_wrench = None;
        Ok(())
    }

    /// The attached operator, if any.
    pub fn operator(&self) -> Option<&Operator> {
        self.operator.as_ref()
    }

    /// The operator's wrench of the last physics step: at the grasp point (`ee` site), world
    /// frame. `None` without an operator or before its first step.
    pub fn operator_wrench(&self) -> Option<&AppliedWrench> {
        self.operator_wrench.as_ref()
    }

    /// The index of the body the operator pushes (the one holding the F/T site).
    pub fn hand_body(&self) -> usize {
        self.hand_body
    }

    /// What `xfrc_applied` holds for the hand's body now: force (N) and torque about the body's
    /// centre of mass (N·m), world frame.
    pub fn hand_xfrc(&self) -> [f64; 6] {
        self.data.xfrc_applied()[self.hand_body]
    }

    /// Applies the operator's wrench for the coming step through `xfrc_applied`, from the
    /// kinematics `mj_step1` just computed.
    fn apply_operator(&mut self) {
        let Some(op) = self.operator.as_mut() else {
            return;
        };
        let data = &self.data;
        let ee = self.ee_site;
        let [wx, wy, wz, vx, vy, vz] = data
            .try_object_velocity(MjtObjBase::mjOBJ_SITE, ee, false)
            .unwrap_or([0.0; 6]);
        let gripper = GripperState {
            pos: data.site_xpos()[ee],
            rot: data.site_xmat()[ee],
            vel: [vx, vy, vz],
            omega: [wx, wy, wz],
        };
        let w = op.wrench(data.time() - self.operator_start, &gripper);
        let com = data.xipos()[self.hand_body];
        let arm = [
            gripper.pos[0] - com[0],
            gripper.pos[1] - com[1],
            gripper.pos[2] - com[2],
        ];
        let moment = cross(arm, w.force);
        self.data.xfrc_applied_mut()[self.hand_body] = [
            w.force[0],
            w.force[1],
            w.force[2],
            w.torque[0] + moment[0],
            w.torque[1] + moment[1],
            w.torque[2] + moment[2],
        ];
        self.operator_wrench = Some(w);
    }

    fn read_state(&mut self) {
        let qpos = self.data.qpos();
        let qvel = self.data.qvel();
        for (i, (&qa, &va)) in self.qpos_adr.iter().zip(&self.dof_adr).enumerate() {
            self.state.q[i] = qpos[qa];
            self.state.qd[i] = qvel[va];
        }
        let s = self.data.sensordata();
        let f = self.force_adr;
        let t = self.torque_adr;
        self.state.wrench = Some(Wrench {
            force: [s[f], s[f + 1], s[f + 2]],
            torque: [s[t], s[t + 1], s[t + 2]],
        });
        self.state.time = self.data.time();
        self.hand_contact = self.contact_force_on_hand();
    }

    /// The force the scene's contacts exert on the geoms beyond the sensor, world frame, N.
    fn contact_force_on_hand(&self) -> [f64; 3] {
        let mut total = [0.0; 3];
        for (i, c) in self.data.contact().iter().enumerate() {
            let [a, b] = c.geom.map(|g| usize::try_from(g).ok());
            let (Some(a), Some(b)) = (a, b) else { continue };
            let hand = |g: usize| self.beyond_sensor.get(g).copied().unwrap_or(false);
            let scene = |g: usize| matches!(self.geom_roles.get(g), Some(GeomRole::Scene(_)));
            // MuJoCo's contact force (contact frame, normal first, the normal pointing from
            // geom 1 to geom 2) is the force geom 1 exerts on geom 2: the hand as geom 2 takes
            // it as it is, as geom 1 its opposite. `tests/wipe.rs` checks it against the sensor.
            let sign = match (scene(a) && hand(b), hand(a) && scene(b)) {
                (true, _) => 1.0,
                (_, true) => -1.0,
                _ => continue,
            };
            let Ok(f) = self.data.try_contact_force(i) else {
                continue;
            };
            // The frame's rows are the contact's axes in the world: world = frameᵀ · f.
            for (k, t) in total.iter_mut().enumerate() {
                *t += sign * (0..3).map(|r| c.frame[3 * r + k] * f[r]).sum::<f64>();
            }
        }
        total
    }

    fn check_stable(&self) -> Result<(), RobotError> {
        // MuJoCo resets the data when it detects a bad state, so take the time from before.
        let time = self.state.time + self.data.model().opt().timestep;
        let warnings = self.data.warning();
        let bad = [
            (
                MjtWarning::mjWARN_BADQACC,
                "MuJoCo reported a bad acceleration (mjWARN_BADQACC)",
            ),
            (
                MjtWarning::mjWARN_BADQVEL,
                "MuJoCo reported a bad velocity (mjWARN_BADQVEL)",
            ),
            (
                MjtWarning::mjWARN_BADQPOS,
                "MuJoCo reported a bad position (mjWARN_BADQPOS)",
            ),
        ];
        for (warning, what) in bad {
            if warnings[warning as usize].number > 0 {
                return Err(RobotError::Unstable {
                    time,
                    what: what.to_owned(),
                });
            }
        }
        if self
            .data
            .qpos()
            .iter()
            .chain(self.data.qvel())
            .any(|v| !v.is_finite())
        {
            return Err(RobotError::Unstable {
                time,
                what: "the state holds NaN or infinity".to_owned(),
            });
        }
        Ok(())
    }
}

/// The scene's object names, for messages.
fn object_list(scene: Scene) -> String {
    let names: Vec<&str> = scene.cubes().iter().map(|(n, _)| *n).collect();
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// Whether actuator `a` is a position servo: force = kp·(ctrl − q) − kv·q̇, i.e. gain kp > 0 and
/// bias[1] = −kp.
fn is_position_servo(model: &MjModel, a: usize) -> bool {
    let gain = model.actuator_gainprm()[a][0];
    let bias = model.actuator_biasprm()[a][1];
    gain > 0.0 && (gain + bias).abs() <= 1e-9 * gain
}

/// Loads and fixes up the model of `source`, with `scene` around it and a physics step of
/// `timestep` seconds.
pub fn load_model(
    source: &ModelSource,
    scene: Scene,
    params: &SceneParams,
    timestep: f64,
) -> Result<MjModel, SimError> {
    let path = source.resolve()?;
    let name = source.to_string();
    let mujoco_error = |e: MjEditError| SimError::Mujoco {
        model: name.clone(),
        message: e.to_string(),
    };
    let mut spec = MjSpec::from_xml(&path).map_err(mujoco_error)?;
    let from_urdf = path.extension().is_some_and(|e| e == "urdf");
    prepare(&mut spec, &name, from_urdf, timestep)?;
    scene.add_with(&mut spec, params)?;
    spec.compile().map_err(mujoco_error)
}

impl PhysicalRobot for Simulation {
    fn joint_names(&self) -> &[String] {
        &self.joints
    }

    fn timestep(&self) -> f64 {
        self.data.model().opt().timestep
    }

    fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError> {
        check_command(&self.joints, q)?;
        for (&a, &value) in self.actuators.iter().zip(q) {
            self.data.ctrl_mut()[a] = value;
        }
        Ok(())
    }

    fn step(&mut self) -> Result<(), RobotError> {
        if self.operator.is_some() {
            // The hand feels the current state: kinematics and velocities first (mj_step1),
            // then its wrench, then dynamics and integration (mj_step2).
            self.data.step1();
            self.apply_operator();
            self.data.step2();
        } else {
            self.data.step();
        }
        self.check_stable()?;
        self.read_state();
        Ok(())
    }

    fn state(&self) -> &RobotState {
        &self.state
    }

    /// Contacts between the parts of the robot that the controlled joints move and the scene
    /// (floor, table, cubes); the base resting on the floor is not reported.
    fn scene_contacts(&self) -> Vec<(String, String)> {
        let model = self.data.model();
        let mut pairs: Vec<(String, String)> = Vec::new();
        for c in self.data.contact() {
            let [a, b] = c.geom.map(|g| usize::try_from(g).ok());
            let (Some(a), Some(b)) = (a, b) else { continue };
            let role = |g: usize| self.geom_roles.get(g);
            let (robot, object) = match (role(a), role(b)) {
                (Some(GeomRole::Moving), Some(GeomRole::Scene(o))) => (a, o.clone()),
                (Some(GeomRole::Scene(o)), Some(GeomRole::Moving)) => (b, o.clone()),
                _ => continue,
            };
            let body = model.geom_bodyid().get(robot).copied().unwrap_or(0);
            let name = usize::try_from(body)
                .ok()
                .and_then(|b| model.id_to_name(MjtObjBase::mjOBJ_BODY, b))
                .unwrap_or("(unnamed body)")
                .to_string();
            if !pairs.iter().any(|(r, o)| *r == name && *o == object) {
                pairs.push((name, object));
            }
        }
        pairs
    }

    fn hand_contact_force(&self) -> Option<[f64; 3]> {
        Some(self.hand_contact)
    }
}

/// Per geom: whether its body is `root` or below it.
fn subtree_geoms(model: &MjModel, root: usize) -> Vec<bool> {
    let parent = model.body_parentid();
    let below = |b: i32| {
        let mut b = b;
        // Bodies form a tree: at most as many steps up as there are bodies.
        for _ in 0..=parent.len() {
            match usize::try_from(b) {
                Ok(i) if i == root => return true,
                Ok(i) if i > 0 => b = parent.get(i).copied().unwrap_or(0),
                _ => return false,
            }
        }
        false
    };
    model.geom_bodyid().iter().map(|&b| below(b)).collect()
}

/// What a geom is, for contact reports.
#[derive(Debug, Clone, PartialEq)]
enum GeomRole {
    /// Part of the scene: the object's name (`floor`, `table`, `table_leg_1`, `cube_A`).
    Scene(String),
    /// A robot geom that the controlled joints move (the torso and the arm with what they carry).
    Moving,
    /// A robot geom that stays put (the base, wheels and casters resting on the floor).
    Still,
}

/// The role of every geom: world-body geoms and those of the scene's bodies (cubes) are the
/// scene; robot geoms at or below the first controlled joint's body move.
fn geom_roles(model: &MjModel, scene: Scene, first_joint: usize) -> Vec<GeomRole> {
    let cubes: Vec<&str> = scene.cubes().iter().map(|(n, _)| *n).collect();
    let moving_root = model.jnt_bodyid().get(first_joint).copied().unwrap_or(-1);
    let parent = model.body_parentid();
    let moves = |mut b: i32| {
        // Walk up to the world (body 0); bodies form a tree, so this ends.
        for _ in 0..parent.len() {
            if b == moving_root {
                return true;
            }
            if b <= 0 {
                return false;
            }
            b = usize::try_from(b)
                .ok()
                .and_then(|i| parent.get(i).copied())
                .unwrap_or(0);
        }
        false
    };
    let ngeom = usize::try_from(model.ffi().ngeom).unwrap_or(0);
    (0..ngeom)
        .map(|g| {
            let body = model.geom_bodyid().get(g).copied().unwrap_or(-1);
            if body == 0 {
                let name = model
                    .id_to_name(MjtObjBase::mjOBJ_GEOM, g)
                    .unwrap_or("world");
                return GeomRole::Scene(name.to_string());
            }
            let name = usize::try_from(body)
                .ok()
                .and_then(|b| model.id_to_name(MjtObjBase::mjOBJ_BODY, b))
                .unwrap_or("");
            if let Some(c) = cubes.iter().find(|c| **c == name) {
                GeomRole::Scene((*c).to_string())
            } else if moves(body) {
                GeomRole::Moving
            } else {
                GeomRole::Still
            }
        })
        .collect()
}
