//! MuJoCo's interactive viewer (mujoco-rs's Rust-native `MjViewer`, a winit window) on a
//! [`Mirror`](crate::render::Mirror) of the simulation, paced to the wall clock. Built with the cargo feature
//! `viewer`; without it [`Window::open`] says how to build it.
//!
//! Like [`crate::render`], it draws snapshots into its own copy of the model and data: what the
//! user does in the window (dragging the camera, toggling flags) never reaches the control.

use std::time::{Duration, Instant};

use crate::Simulation;
use crate::render::{Marker, Snapshot};

/// What keeps a window from opening.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// Neither `DISPLAY` nor `WAYLAND_DISPLAY` is set.
    #[error(
        "cannot open the viewer: there is no display (DISPLAY and WAYLAND_DISPLAY are unset): run \
         under a desktop session or `xvfb-run`, or use --video"
    )]
    NoDisplay,
    /// taskc was built without the feature `viewer`.
    #[error(
        "this taskc was built without the viewer: build it with `cargo build --release --features \
         viewer` (or `cargo run --release --features viewer -- run … --view`), or use --video"
    )]
    NotBuilt,
    /// The window system refused.
    #[error(
        "cannot open the viewer: {0}; run under a desktop session or `xvfb-run`, or use --video"
    )]
    Failed(String),
}

/// Whether a display is named in the environment.
fn have_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|d| !d.is_empty()))
}

/// Whether a window could open here: the feature is built and a display is named. The same
/// checks as [`Window::open`], before there is a simulation.
pub fn available() -> Result<(), ViewError> {
    if !cfg!(feature = "viewer") {
        return Err(ViewError::NotBuilt);
    }
    if !have_display() {
        return Err(ViewError::NoDisplay);
    }
    Ok(())
}

/// Frames a second the viewer is sent (of simulated time, shown at wall-clock pace).
pub const VIEW_FPS: f64 = 60.0;

/// The viewer's window.
pub struct Window {
    #[cfg(feature = "viewer")]
    viewer: mujoco_rs::viewer::MjViewer,
    #[cfg(feature = "viewer")]
    mirror: crate::render::Mirror,
    /// Wall clock and simulated time of the first frame.
    start: Option<(Instant, f64)>,
    /// When a frame was last drawn.
    drawn: Option<Instant>,
}

impl std::fmt::Debug for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Window").finish_non_exhaustive()
    }
}

impl Window {
    /// Opens the viewer on `sim`'s model. Fails, with the fix in the message, where there is no
    /// display or the feature is not built.
    pub fn open(sim: &Simulation) -> Result<Window, ViewError> {
        available()?;
        Window::open_built(sim)
    }

    #[cfg(feature = "viewer")]
    fn open_built(sim: &Simulation) -> Result<Window, ViewError> {
        use mujoco_rs::viewer::MjViewer;
        let mirror = crate::render::Mirror::of(sim);
        // winit panics on some failures (no usable GL configuration): report those as errors.
        let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            MjViewer::builder()
                .window_name(format!("taskc: {}", sim.source()))
                .max_user_geoms(crate::render::MAX_MARKERS)
                .build_passive(sim.model())
        }));
        let viewer = match built {
            Ok(Ok(v)) => v,
            Ok(Err(e)) => return Err(ViewError::Failed(describe(&e))),
            Err(_) => return Err(ViewError::Failed("the window system failed".into())),
        };
        Ok(Window {
            viewer,
            mirror,
            start: None,
            drawn: None,
        })
    }

    #[cfg(not(feature = "viewer"))]
    fn open_built(_: &Simulation) -> Result<Window, ViewError> {
        Err(ViewError::NotBuilt)
    }

    /// Shows `snap` with `markers`, once the wall clock has caught up with its time. `false`
    /// when the window was closed (or cannot draw any more): the run should end.
    ///
    /// When drawing is slower than the frames come (software OpenGL, a large window), a frame
    /// more than one frame late is skipped, but one is drawn at least every 0.1 s: the run keeps
    /// the wall clock's pace and the window stays responsive.
    pub fn show(&mut self, snap: &Snapshot, markers: &[Marker]) -> bool {
        let now = Instant::now();
        let (wall0, sim0) = *self.start.get_or_insert((now, snap.time));
        let due = wall0 + Duration::from_secs_f64((snap.time - sim0).max(0.0));
        match due.checked_duration_since(now) {
            Some(wait) => std::thread::sleep(wait),
            None => {
                let late = now.duration_since(due) > Duration::from_secs_f64(1.0 / VIEW_FPS);
                let drawn = self
                    .drawn
                    .is_some_and(|d| d.elapsed() < Duration::from_millis(100));
                if late && drawn {
                    return true;
                }
            }
        }
        self.drawn = Some(Instant::now());
        self.draw(snap, markers)
    }

    /// Shows `snap` with `markers` at once, unless a frame was drawn less than 1/60 s ago (the
    /// REPL paces its runs itself). `false` when the window was closed.
    pub fn show_now(&mut self, snap: &Snapshot, markers: &[Marker]) -> bool {
        let frame = Duration::from_secs_f64(1.0 / VIEW_FPS);
        if self.drawn.is_some_and(|d| d.elapsed() < frame) {
            return true;
        }
        self.drawn = Some(Instant::now());
        self.draw(snap, markers)
    }

    #[cfg(feature = "viewer")]
    fn draw(&mut self, snap: &Snapshot, markers: &[Marker]) -> bool {
        if !self.viewer.running() {
            return false;
        }
        self.mirror.set(snap);
        let data = self.mirror.data_mut();
        let synced = self
            .viewer
            .with_state_lock(|mut state| {
                state.sync_data(data);
                crate::render::draw_markers(state.user_scene_mut(), markers);
            })
            .is_ok();
        synced && self.viewer.render().is_ok() && self.viewer.running()
    }

    #[cfg(not(feature = "viewer"))]
    fn draw(&mut self, _: &Snapshot, _: &[Marker]) -> bool {
        false
    }
}

#[cfg(feature = "viewer")]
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
