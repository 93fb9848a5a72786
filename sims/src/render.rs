//! Pictures of a simulation: MuJoCo's offscreen renderer (mujoco-rs's `MjRenderer`, headless
//! through EGL) drawing a *mirror* of the simulation.
//!
//! Rendering never touches the simulation the controller drives: a [`Tap`] wraps it behind
//! [`PhysicalRobot`], and at the times it is asked for copies the simulation's `qpos` into a
//! [`Snapshot`]; the [`Renderer`] puts a snapshot into its own `MjData` (of its own copy of the
//! model), runs the kinematics there and draws it. So the control, and the log, are the same with
//! and without pictures (`tests/render.rs` checks the log).
//!
//! Overlays are user scene geoms ([`Marker`]): the task frames and their references as small
//! spheres and axes, active Cartesian bounds as translucent boxes. The viewer
//! (`crate::view`, feature `viewer`) draws the same markers.

use std::borrow::{Borrow, BorrowMut};
use std::cell::RefCell;
use std::rc::Rc;

use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use taskc_runtime::{PhysicalRobot, RobotError, RobotState};

use crate::Simulation;
use crate::scene::{TABLE_CENTRE, TABLE_HEIGHT};

/// Largest frame side, px (MuJoCo's offscreen buffer is sized to the frame).
pub const MAX_SIDE: u32 = 4096;
/// User geoms a frame may hold (markers beyond it are not drawn).
pub const MAX_MARKERS: usize = 256;

/// Where the picture is taken from.
#[derive(Debug, Clone, PartialEq)]
pub enum View {
    /// A fixed view from the robot's front right, showing the arm and the table.
    Default,
    /// Follows the end effector.
    Track,
    /// A camera of the MJCF model, by name.
    Named(String),
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "" => Err("a camera: `default`, `track` or the name of an MJCF camera".into()),
            "default" => Ok(View::Default),
            "track" => Ok(View::Track),
            name => Ok(View::Named(name.to_owned())),
        }
    }
}

/// What can go wrong making pictures.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No OpenGL context could be made offscreen.
    #[error(
        "cannot render offscreen: {0}; install Mesa's EGL and software OpenGL (Debian: \
         libegl-mesa0 libgl1-mesa-dri) or a GPU driver with EGL"
    )]
    NoEgl(String),
    /// `--camera NAME` names no camera of the model.
    #[error("the model has no camera `{name}`; {known}")]
    NoCamera {
        /// The name asked for.
        name: String,
        /// The cameras there are, as a phrase.
        known: String,
    },
    /// A frame size out of range.
    #[error("a frame of {0}x{1} px cannot be rendered: each side must be 16 to {MAX_SIDE} px")]
    Size(u32, u32),
    /// Anything else MuJoCo's renderer reports.
    #[error("rendering failed: {0}")]
    Other(String),
}

/// The state a picture is drawn from: the simulation's joint positions at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time: f64,
    /// MuJoCo's `qpos` (every joint of the model, the cubes' free joints too).
    pub qpos: Vec<f64>,
}

impl Simulation {
    /// The state to draw now.
    pub fn snapshot(&self) -> Snapshot {
        let data = self.data();
        Snapshot {
            time: data.time(),
            qpos: data.qpos().to_vec(),
        }
    }
}

/// A visual-only overlay geom, in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Marker {
    /// A small sphere (a reference point).
    Sphere {
        /// Centre, m.
        pos: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Colour, RGBA in 0..1.
        rgba: [f32; 4],
    },
    /// A frame's axes: red x, green y, blue z.
    Axes {
        /// Origin, m.
        pos: [f64; 3],
        /// Rotation matrix, row-major (columns are the axes).
        rot: [f64; 9],
        /// Axis length, m.
        length: f64,
    },
    /// A box between two corners (an active Cartesian bound).
    Box {
        /// Lower corner, m.
        lower: [f64; 3],
        /// Upper corner, m.
        upper: [f64; 3],
        /// Colour, RGBA in 0..1.
        rgba: [f32; 4],
    },
}

/// Draws markers into a user scene (the renderer's or the viewer's). Markers beyond the scene's
/// capacity are dropped; a box is clipped to 3 m around the robot so that a bound that is open
/// on one side stays a box one can see.
pub fn draw_markers(scene: &mut MjvScene, markers: &[Marker]) {
    scene.clear_geom();
    for m in markers {
        match m {
            Marker::Sphere { pos, radius, rgba } => {
                add(
                    scene,
                    MjtGeom::mjGEOM_SPHERE,
                    [*radius; 3],
                    *pos,
                    None,
                    *rgba,
                );
            }
            Marker::Axes { pos, rot, length } => {
                for (axis, rgba) in [
                    [1.0, 0.1, 0.1, 1.0],
                    [0.1, 0.9, 0.1, 1.0],
                    [0.2, 0.3, 1.0, 1.0],
                ]
                .into_iter()
                .enumerate()
                {
                    let to = [
                        pos[0] + length * rot[axis],
                        pos[1] + length * rot[3 + axis],
                        pos[2] + length * rot[6 + axis],
                    ];
                    if let Some(g) = add(scene, MjtGeom::mjGEOM_CAPSULE, [0.0; 3], *pos, None, rgba)
                    {
                        g.connect(length * 0.06, *pos, to);
                    }
                }
            }
            Marker::Box { lower, upper, rgba } => {
                let clip = |v: f64, k: usize| {
                    let c = [0.5, 0.0, 1.0][k];
                    v.clamp(c - 1.5, c + 1.5)
                };
                let (mut centre, mut half) = ([0.0; 3], [0.0; 3]);
                for k in 0..3 {
                    let (lo, hi) = (clip(lower[k], k), clip(upper[k], k));
                    centre[k] = 0.5 * (lo + hi);
                    half[k] = (0.5 * (hi - lo)).max(1e-3);
                }
                add(scene, MjtGeom::mjGEOM_BOX, half, centre, None, *rgba);
            }
        }
    }
}

/// One user geom, `None` when the scene is full.
#[allow(unsafe_code)]
fn add(
    scene: &mut MjvScene,
    kind: MjtGeom,
    size: [f64; 3],
    pos: [f64; 3],
    rot: Option<[f64; 9]>,
    rgba: [f32; 4],
) -> Option<&mut MjvGeom> {
    // SAFETY: the geom keeps the "none" material, texture and object ids that `try_create_geom`
    // gives it (it is a sphere, capsule or box: neither flex nor skin).
    unsafe { scene.try_create_geom(kind, Some(size), Some(pos), rot, Some(rgba)) }.ok()
}

/// The free camera of [`View::Default`]: from the robot's front right, above the table, looking
/// at the space between the shoulder and the table.
fn default_camera() -> MjvCamera {
    let mut cam = MjvCamera::new_user();
    cam.type_ = MjtCamera::mjCAMERA_FREE as i32;
    cam.lookat = [
        TABLE_CENTRE[0] * 0.55,
        TABLE_CENTRE[1] - 0.05,
        TABLE_HEIGHT + 0.15,
    ];
    cam.distance = 2.2;
    cam.azimuth = 135.0;
    cam.elevation = -20.0;
    cam
}

/// The MuJoCo camera of `view` on `model`.
pub fn camera(model: &MjModel, view: &View, ee_body: usize) -> Result<MjvCamera, RenderError> {
    Ok(match view {
        View::Default => default_camera(),
        View::Track => {
            let mut cam = MjvCamera::new_tracking(ee_body);
            cam.distance = 1.2;
            cam.azimuth = 135.0;
            cam.elevation = -25.0;
            cam
        }
        View::Named(name) => match model.name_to_id(MjtObjBase::mjOBJ_CAMERA, name) {
            Some(id) => MjvCamera::new_fixed(id),
            None => {
                let names: Vec<String> = (0..model.ffi().ncam as usize)
                    .filter_map(|c| model.id_to_name(MjtObjBase::mjOBJ_CAMERA, c))
                    .map(|n| format!("`{n}`"))
                    .collect();
                let known = if names.is_empty() {
                    "it has no cameras: use `default` or `track`".to_owned()
                } else {
                    format!(
                        "its cameras are {}, besides `default` and `track`",
                        names.join(", ")
                    )
                };
                return Err(RenderError::NoCamera {
                    name: name.clone(),
                    known,
                });
            }
        },
    })
}

/// The body the end-effector site is on.
pub fn ee_body(sim: &Simulation) -> usize {
    let model = sim.model();
    model
        .site_bodyid()
        .get(sim.ee_site())
        .and_then(|&b| usize::try_from(b).ok())
        .unwrap_or(0)
}

/// A model and data of their own, set from [`Snapshot`]s.
pub struct Mirror {
    data: MjData<Box<MjModel>>,
}

impl std::fmt::Debug for Mirror {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mirror").finish_non_exhaustive()
    }
}

impl Mirror {
    /// A copy of `sim`'s model and state.
    pub fn of(sim: &Simulation) -> Mirror {
        let mut mirror = Mirror {
            data: MjData::new(Box::new(sim.model().clone())),
        };
        mirror.set(&sim.snapshot());
        mirror
    }

    /// Puts the mirror at `snap` and computes its kinematics.
    pub fn set(&mut self, snap: &Snapshot) {
        let qpos = self.data.qpos_mut();
        for (to, from) in qpos.iter_mut().zip(&snap.qpos) {
            *to = *from;
        }
        self.data.forward();
    }

    /// The mirror's data (for a viewer to sync from).
    pub fn data_mut(&mut self) -> &mut MjData<Box<MjModel>> {
        &mut self.data
    }
}

/// MuJoCo's offscreen renderer on a [`Mirror`] of a simulation: RGB frames of a fixed size.
pub struct Renderer {
    mirror: Mirror,
    inner: MjRenderer,
    width: u32,
    height: u32,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl Renderer {
    /// A renderer of `width`×`height` frames of `sim` seen from `view`. Fails with
    /// [`RenderError::NoEgl`] where no EGL display can be opened.
    pub fn new(
        sim: &Simulation,
        width: u32,
        height: u32,
        view: &View,
    ) -> Result<Self, RenderError> {
        if !(16..=MAX_SIDE).contains(&width) || !(16..=MAX_SIDE).contains(&height) {
            return Err(RenderError::Size(width, height));
        }
        let mut mirror = Mirror::of(sim);
        let cam = camera(sim.model(), view, ee_body(sim))?;
        {
            // The offscreen buffer MuJoCo renders into is the model's `offwidth × offheight`.
            let global = &mut mirror.data.model_vis_mut().global;
            global.offwidth = global.offwidth.max(width as i32);
            global.offheight = global.offheight.max(height as i32);
            // A brighter headlight than MuJoCo's default: the bundled model has no lights.
            let head = &mut mirror.data.model_vis_mut().headlight;
            head.ambient = [0.35, 0.35, 0.35];
            head.diffuse = [0.75, 0.75, 0.75];
            head.specular = [0.2, 0.2, 0.2];
        }
        let inner = MjRenderer::builder()
            .width(width)
            .height(height)
            .num_visual_user_geom(MAX_MARKERS as u32)
            .camera(cam)
            .build(mirror.data.model())
            .map_err(|e| match e {
                RendererError::GlutinError(g) => RenderError::NoEgl(g.to_string()),
                other => RenderError::Other(describe(&other)),
            })?;
        Ok(Renderer {
            mirror,
            inner,
            width,
            height,
        })
    }

    /// Frame width, px.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Frame height, px.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Draws `snap` with `markers`: RGB, 3 bytes a pixel, rows top to bottom.
    pub fn render(&mut self, snap: &Snapshot, markers: &[Marker]) -> Result<&[u8], RenderError> {
        self.mirror.set(snap);
        self.inner
            .sync_data(&mut self.mirror.data)
            .map_err(|e| RenderError::Other(describe(&e)))?;
        draw_markers(self.inner.user_scene_mut(), markers);
        self.inner
            .render()
            .map_err(|e| RenderError::Other(describe(&e)))?;
        self.inner
            .rgb_flat()
            .ok_or_else(|| RenderError::Other("no RGB image".into()))
    }
}

/// An error with its causes.
fn describe(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}

/// Times at which to take pictures, and the snapshots taken (shared with whoever draws them).
#[derive(Debug, Default)]
pub struct Shots {
    /// Due times, s, ascending, from the simulation's time when the [`Tap`] was put on.
    due: Vec<f64>,
    /// The simulation's time when the [`Tap`] was put on (settling runs the clock before).
    origin: Option<f64>,
    next: usize,
    /// Taken and not yet drawn: (index of the due time, snapshot).
    pub taken: Vec<(usize, Snapshot)>,
    /// Besides `due`, one every this many seconds without end (the REPL's viewer).
    period: Option<f64>,
}

impl Shots {
    /// Pictures at `due` (s, ascending, from when the [`Tap`] is put on).
    pub fn at(due: Vec<f64>) -> Rc<RefCell<Shots>> {
        Rc::new(RefCell::new(Shots {
            due,
            ..Shots::default()
        }))
    }

    /// A picture every `period` seconds, without end; only the latest one is kept.
    pub fn every(period: f64) -> Rc<RefCell<Shots>> {
        Rc::new(RefCell::new(Shots {
            period: Some(period),
            ..Shots::default()
        }))
    }

    /// How many are due in all.
    pub fn len(&self) -> usize {
        self.due.len()
    }

    /// Whether none is due.
    pub fn is_empty(&self) -> bool {
        self.due.is_empty()
    }

    /// How many are still to be taken.
    pub fn left(&self) -> usize {
        self.due.len() - self.next
    }

    /// Takes the pictures due by `sim`'s time (within half a physics step).
    fn take(&mut self, sim: &Simulation) {
        let now = sim.data().time() - *self.origin.get_or_insert(sim.data().time());
        let slack = 0.5 * sim.model().opt().timestep;
        if let Some(p) = self.period {
            if self.next as f64 * p <= now + slack {
                self.next = (now / p).floor() as usize + 1;
                self.taken.clear();
                self.taken.push((0, sim.snapshot()));
            }
            return;
        }
        let mut snap = None;
        while self.next < self.due.len() && self.due[self.next] <= now + slack {
            let s = snap.get_or_insert_with(|| sim.snapshot()).clone();
            self.taken.push((self.next, s));
            self.next += 1;
        }
    }

    /// Takes the pictures still due now (at the end of a run that stopped early or short).
    pub fn finish(&mut self, sim: &Simulation) {
        let snap = sim.snapshot();
        while self.next < self.due.len() {
            self.taken.push((self.next, snap.clone()));
            self.next += 1;
        }
    }
}

/// A simulation (`&mut Simulation` or `Box<Simulation>`) behind [`PhysicalRobot`] that takes
/// [`Shots`] as its physics steps pass their times; it changes nothing in the simulation.
pub struct Tap<S> {
    sim: S,
    shots: Rc<RefCell<Shots>>,
}

impl<S> std::fmt::Debug for Tap<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tap").finish_non_exhaustive()
    }
}

impl<S: BorrowMut<Simulation>> Tap<S> {
    /// Taps `sim` for `shots` (the ones due now are taken at once).
    pub fn new(sim: S, shots: Rc<RefCell<Shots>>) -> Self {
        RefCell::borrow_mut(&shots).take(Borrow::borrow(&sim));
        Tap { sim, shots }
    }

    /// The simulation.
    pub fn sim(&self) -> &Simulation {
        Borrow::borrow(&self.sim)
    }

    fn sim_mut(&mut self) -> &mut Simulation {
        BorrowMut::borrow_mut(&mut self.sim)
    }
}

impl<S: BorrowMut<Simulation>> PhysicalRobot for Tap<S> {
    fn joint_names(&self) -> &[String] {
        self.sim().joint_names()
    }

    fn timestep(&self) -> f64 {
        self.sim().timestep()
    }

    fn command_positions(&mut self, q: &[f64]) -> Result<(), RobotError> {
        self.sim_mut().command_positions(q)
    }

    fn step(&mut self) -> Result<(), RobotError> {
        let stepped = self.sim_mut().step();
        RefCell::borrow_mut(&self.shots).take(Borrow::borrow(&self.sim));
        stepped
    }

    fn state(&self) -> &RobotState {
        self.sim().state()
    }

    fn scene_contacts(&self) -> Vec<(String, String)> {
        self.sim().scene_contacts()
    }

    fn hand_contact_force(&self) -> Option<[f64; 3]> {
        self.sim().hand_contact_force()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use crate::{ModelSource, Scene};

    #[test]
    fn shots_are_timed_from_the_tap_and_leave_the_simulation_as_it_is() {
        let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).unwrap();
        let mut twin = Simulation::load(&ModelSource::Bundled, Scene::Grasp).unwrap();
        // Settling runs the clock before the tap is put on.
        for _ in 0..50 {
            sim.step().unwrap();
            twin.step().unwrap();
        }
        let start = sim.state().time;
        let shots = Shots::at(vec![0.0, 0.01, 0.025]);
        {
            let mut tap = Tap::new(&mut sim, Rc::clone(&shots));
            for _ in 0..10 {
                tap.step().unwrap();
            }
        }
        for _ in 0..10 {
            twin.step().unwrap();
        }
        let taken: Vec<f64> = RefCell::borrow(&shots)
            .taken
            .iter()
            .map(|(_, s)| s.time)
            .collect();
        assert_eq!(taken.len(), 2, "0 and 10 ms are due after 10 steps of 2 ms");
        assert!((taken[0] - start).abs() < 1e-12);
        assert!(
            (taken[1] - start - 0.01).abs() < 1e-9,
            "{taken:?} from {start}"
        );
        assert_eq!(RefCell::borrow(&shots).left(), 1);
        assert_eq!(
            sim.snapshot(),
            twin.snapshot(),
            "the tap changed the simulation"
        );
        RefCell::borrow_mut(&shots).finish(&sim);
        assert_eq!(RefCell::borrow(&shots).left(), 0);
        assert_eq!(RefCell::borrow(&shots).taken.len(), 3);
    }

    #[test]
    fn views_parse() {
        assert_eq!("default".parse::<View>().unwrap(), View::Default);
        assert_eq!("track".parse::<View>().unwrap(), View::Track);
        assert_eq!("head".parse::<View>().unwrap(), View::Named("head".into()));
        assert!("".parse::<View>().is_err());
    }
}
