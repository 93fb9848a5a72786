//! Turning a loaded TIAGo description into the robot taskc simulates.
//!
//! Whatever the source (bundled URDF, Menagerie's MJCF, a user's file), the same fix-ups run on
//! the MuJoCo spec before it is compiled:
//!
//! 1. the robot's floating base, if any, is removed: its base is welded to the world (free
//!    objects of the model's own scene stay free);
//! 2. keyframes are dropped (their sizes no longer fit once the base is fixed);
//! 3. a model whose wrist link carries the gripper (Menagerie's) is split at the sensor
//!    ([`wrist`]): what hangs beyond it becomes a welded child body, [`tiago::FT_LINK`];
//! 4. the wrist F/T site and the end-effector site are added where missing, with a MuJoCo
//!    `force` and `torque` sensor on the F/T site;
//! 5. each of the 8 controlled joints gets a position actuator if it has none, with Menagerie's
//!    gains; every other hinge or slide joint without an actuator gets a weak position actuator
//!    that holds it where it starts;
//! 6. the physics timestep given (2 ms, [`TIMESTEP`], unless the control rate asks for a
//!    shorter one: [`crate::rate`]), `implicitfast` integrator, gravity on.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::MjtLimited;
use mujoco_rs::wrappers::mj_editing::PositionConfig;
use mujoco_rs::wrappers::mj_model::{MjtJoint, MjtObjBase, MjtSensor, MjtTrn};
use taskc_stdlib::tiago;

use crate::error::SimError;

pub mod wrist;

/// Site at the wrist F/T sensor's measuring frame.
pub const FT_SITE: &str = "wrist_ft";
/// Site at the end-effector (grasp) frame.
pub const EE_SITE: &str = "ee";
/// MuJoCo `force` sensor on [`FT_SITE`] (3 values, N, site frame).
pub const FORCE_SENSOR: &str = "wrist_force";
/// MuJoCo `torque` sensor on [`FT_SITE`] (3 values, N·m, site frame).
pub const TORQUE_SENSOR: &str = "wrist_torque";

/// The physics timestep, s: of `taskc sim`, and of `taskc run` at every rate that divides
/// 500 Hz (others take a shorter one, see [`crate::rate`]).
pub const TIMESTEP: f64 = 0.002;

/// Position-actuator gains of one controlled joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Joint name.
    pub joint: &'static str,
    /// Position gain kp (N/m or N·m/rad).
    pub kp: f64,
    /// Damping ratio of the servo, when it has velocity feedback.
    pub dampratio: Option<f64>,
    /// Force or torque limit (symmetric).
    pub force_limit: f64,
}

/// Menagerie's `pal_tiago/tiago_position.xml` servo gains for the 8 controlled joints.
pub const SERVOS: [ServoGains; tiago::DOF] = [
    ServoGains {
        joint: "torso_lift_joint",
        kp: 30000.0,
        dampratio: None,
        force_limit: 500.0,
    },
    ServoGains {
        joint: "arm_1_joint",
        kp: 3000.0,
        dampratio: Some(1.0),
        force_limit: 53.0,
    },
    ServoGains {
        joint: "arm_2_joint",
        kp: 3000.0,
        dampratio: Some(1.0),
        force_limit: 53.0,
    },
    ServoGains {
        joint: "arm_3_joint",
        kp: 3000.0,
        dampratio: Some(1.0),
        force_limit: 30.0,
    },
    ServoGains {
        joint: "arm_4_joint",
        kp: 3000.0,
        dampratio: Some(1.0),
        force_limit: 30.0,
    },
    ServoGains {
        joint: "arm_5_joint",
        kp: 500.0,
        dampratio: Some(1.0),
        force_limit: 3.0,
    },
    ServoGains {
        joint: "arm_6_joint",
        kp: 500.0,
        dampratio: Some(1.0),
        force_limit: 6.6,
    },
    ServoGains {
        joint: "arm_7_joint",
        kp: 500.0,
        dampratio: Some(1.0),
        force_limit: 6.6,
    },
];

/// Gain of the servos that hold the joints taskc does not control (head, fingers, wheels).
const HOLD_KP: f64 = 100.0;

/// Collision bits: robot geoms touch the scene, not each other (`contype`, `conaffinity`).
pub const ROBOT_COLLISION: (i32, i32) = (2, 1);
/// Collision bits of scene geoms: they touch the robot and each other.
pub const SCENE_COLLISION: (i32, i32) = (1, 3);

/// Applies the fix-ups listed in the module docs, with a physics step of `timestep` seconds.
/// `from_urdf` also turns off self-collision (MuJoCo's URDF import makes every geom collide with
/// every other, and URDF collision shapes of neighbouring links overlap): robot geoms then touch
/// only the scene.
pub fn prepare(
    spec: &mut MjSpec,
    model_name: &str,
    from_urdf: bool,
    timestep: f64,
) -> Result<(), SimError> {
    if !(timestep.is_finite() && timestep > 0.0) {
        return Err(SimError::Mujoco {
            model: model_name.to_owned(),
            message: format!("the physics timestep must be positive, not {timestep} s"),
        });
    }
    fix_base(spec);
    drop_keyframes(spec);
    for joint in tiago::JOINTS {
        if spec.joint(joint).is_none() {
            return Err(SimError::NotTiago {
                model: model_name.to_owned(),
                what: format!(
                    "it has no joint `{joint}` (taskc drives {})",
                    tiago::JOINTS.join(", ")
                ),
            });
        }
    }
    wrist::split_wrist(spec, model_name)?;
    add_sites(spec, model_name)?;
    add_sensors(spec);
    add_servos(spec)?;
    if from_urdf {
        for geom in spec.geom_iter_mut() {
            geom.set_contype(ROBOT_COLLISION.0);
            geom.set_conaffinity(ROBOT_COLLISION.1);
        }
    }
    let opt = spec.option_mut();
    opt.timestep = timestep;
    opt.integrator = MjtIntegrator::mjINT_IMPLICITFAST as i32;
    opt.gravity = [0.0, 0.0, -9.81];
    Ok(())
}

/// Deletes the free joint of the robot's root body (the child of the world that holds
/// `torso_lift_joint`), welding the base to the world. Free joints of other bodies (objects in a
/// user's scene) are kept.
#[allow(unsafe_code)]
fn fix_base(spec: &mut MjSpec) {
    let lift = tiago::JOINTS[0];
    let Some(root) = spec
        .world_body()
        .body_iter(false)
        .find(|b| b.joint_iter(true).any(|j| j.name() == lift))
        .map(|b| b.name().to_owned())
    else {
        return;
    };
    let Some(body) = spec.body_mut(&root) else {
        return;
    };
    while let Some(joint) = body
        .joint_iter_mut(false)
        .find(|j| j.type_() == MjtJoint::mjJNT_FREE)
    {
        // SAFETY: the handle was found just now in a fresh walk, is deleted once, and no other
        // handle into the spec is alive across the call (the iterator is dropped with `joint`).
        if unsafe { joint.delete() }.is_err() {
            break;
        }
    }
}

#[allow(unsafe_code)]
fn drop_keyframes(spec: &mut MjSpec) {
    while let Some(key) = spec.key_iter_mut().next() {
        // SAFETY: as in `fix_base`: a fresh handle, deleted once, nothing else borrowed.
        if unsafe { key.delete() }.is_err() {
            break;
        }
    }
}

fn add_sites(spec: &mut MjSpec, model_name: &str) -> Result<(), SimError> {
    let wanted = [
        (FT_SITE, tiago::FT_LINK, tiago::FT_OFFSET_Z),
        (EE_SITE, tiago::EE_LINK, tiago::EE_OFFSET_Z),
    ];
    for (site, frame_link, offset) in wanted {
        if spec.site(site).is_some() {
            continue;
        }
        // The bundled URDF has the frame as a link; Menagerie, split at the wrist, has the F/T
        // link and carries the end effector on it, beyond the sensor.
        let (body, pos) = if spec.body(frame_link).is_some() {
            (frame_link, [0.0, 0.0, 0.0])
        } else if spec.body(tiago::FT_LINK).is_some() {
            (tiago::FT_LINK, [0.0, 0.0, offset - tiago::FT_OFFSET_Z])
        } else {
            (tiago::WRIST_LINK, [0.0, 0.0, offset])
        };
        let Some(body) = spec.body_mut(body) else {
            return Err(SimError::NotTiago {
                model: model_name.to_owned(),
                what: format!("it has neither `{frame_link}` nor `{}`", tiago::WRIST_LINK),
            });
        };
        body.add_site()
            .with_name(site)
            .with_pos(pos)
            .with_size([0.01, 0.01, 0.01]);
    }
    Ok(())
}

fn add_sensors(spec: &mut MjSpec) {
    let sensors = [
        (FORCE_SENSOR, MjtSensor::mjSENS_FORCE),
        (TORQUE_SENSOR, MjtSensor::mjSENS_TORQUE),
    ];
    for (name, kind) in sensors {
        if spec.sensor(name).is_some() {
            continue;
        }
        spec.add_sensor()
            .with_name(name)
            .with_type(kind)
            .with_objtype(MjtObjBase::mjOBJ_SITE)
            .with_objname(FT_SITE);
    }
}

fn add_servos(spec: &mut MjSpec) -> Result<(), SimError> {
    let driven: Vec<String> = spec
        .actuator_iter()
        .filter(|a| a.trntype() == MjtTrn::mjTRN_JOINT)
        .map(|a| a.target().to_owned())
        .collect();
    let mut to_add: Vec<(String, ServoGains)> = Vec::new();
    for servo in SERVOS {
        if !driven.iter().any(|d| d == servo.joint) {
            to_add.push((servo.joint.to_owned(), servo));
        }
    }
    for joint in spec.joint_iter() {
        let name = joint.name().to_owned();
        let movable = matches!(joint.type_(), MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE);
        if movable
            && !name.is_empty()
            && !tiago::JOINTS.contains(&name.as_str())
            && !driven.contains(&name)
        {
            to_add.push((
                name,
                ServoGains {
                    joint: "",
                    kp: HOLD_KP,
                    dampratio: Some(1.0),
                    force_limit: f64::INFINITY,
                },
            ));
        }
    }
    for (joint, gains) in to_add {
        let actuator = spec
            .add_actuator()
            .with_trntype(MjtTrn::mjTRN_JOINT)
            .with_target(&joint);
        let name = format!("taskc_{joint}_position");
        actuator.set_name(&name).map_err(|e| SimError::Mujoco {
            model: format!("actuator `{name}`"),
            message: e.to_string(),
        })?;
        actuator
            .set_to_position(PositionConfig {
                kp: gains.kp,
                inheritrange: 0.0,
                kv: None,
                dampratio: gains.dampratio,
                timeconst: None,
            })
            .map_err(|e| SimError::Mujoco {
                model: format!("actuator for `{joint}`"),
                message: e.to_string(),
            })?;
        if gains.force_limit.is_finite() {
            *actuator.forcerange_mut() = [-gains.force_limit, gains.force_limit];
            actuator.set_forcelimited(MjtLimited::mjLIMITED_TRUE);
        }
    }
    Ok(())
}
