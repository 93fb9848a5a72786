//! Pictures of a run: `--video FILE` (GIF, animated PNG, MP4 through `ffmpeg`) and
//! `--storyboard FILE.png` (N evenly spaced frames in one image), rendered offscreen by
//! [`taskc_sims::render`] from snapshots of the simulation, so the control is untouched.
//!
//! The snapshots are taken by a [`Tap`] around the simulation as its physics steps pass the
//! frame times (every 1/fps of simulated time, not every tick); the run's observer draws them
//! with the tick's record: the overlay text (time, each task's error) goes into the frame with
//! plotters, the task frames, references and active bounds are scene markers ([`markers`]).
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | the arguments, their checks, the [`Film`] of a run (which frames are due, drawing them) |
//! | `overlay.rs` | the overlay text and the markers of a tick |
//! | `encode.rs` | the GIF, animated PNG and ffmpeg encoders; the storyboard's grid |

mod encode;
mod overlay;

use std::cell::RefCell;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use clap::Args;
use taskc_lang::ir::Program;
use taskc_runtime::runner::TickRecord;
use taskc_sims::Simulation;
use taskc_sims::render::{Renderer, Shots, Tap, View};
use taskc_sims::view::{VIEW_FPS, Window};

use super::RunArgs;
use super::physical::Physical;
use super::record::RunMeta;
use encode::{Encoder, half, write_storyboard};
use overlay::draw_text;
pub use overlay::{TaskMarks, markers, overlay_lines, task_marks};

/// Before anything runs: the pictures' files may be written, their formats can be written, and
/// there is a simulation to draw.
pub fn check(args: &RunArgs, inputs: &[PathBuf]) -> Result<(), String> {
    let p = &args.pictures;
    if !p.any() {
        return Ok(());
    }
    if args.sweep.is_some() {
        return Err("--video, --storyboard and --view show one run, not a --sweep".into());
    }
    check_pictures(p, &args.model, inputs, args.force)
}

/// The checks of [`check`] that do not depend on the command (`taskc run` and `taskc teach`):
/// a simulated `model`, a `--camera`, formats that can be written, files that are not `inputs` (and
/// exist only with `force`), two different files.
pub fn check_pictures(
    p: &PictureArgs,
    model: &str,
    inputs: &[PathBuf],
    force: bool,
) -> Result<(), String> {
    if !p.any() {
        return Ok(());
    }
    if model == super::physical::KINEMATIC {
        return Err(
            "--video, --storyboard and --view show the simulated robot: run with a MuJoCo \
             --model (bundled, menagerie or a file), not kinematic"
                .into(),
        );
    }
    p.camera.parse::<View>()?;
    if let Some(path) = &p.video {
        format_of(path)?;
        crate::files::check_output(path, inputs, force, "the video")?;
    }
    if let Some(path) = &p.storyboard {
        check_png(path)?;
        crate::files::check_output(path, inputs, force, "the storyboard")?;
    }
    if let (Some(a), Some(b)) = (&p.video, &p.storyboard)
        && a == b
    {
        return Err(format!(
            "{}: the video and the storyboard need two files",
            a.display()
        ));
    }
    Ok(())
}

/// The film of a run, when pictures are asked for (the robot is simulated: [`check`]).
pub fn film(
    args: &PictureArgs,
    physical: &mut Physical,
    program: &Program,
    duration: f64,
) -> Result<Option<Film>, String> {
    match physical {
        Physical::Sim(sim) if args.any() => Film::new(args, sim, program, duration).map(Some),
        _ => Ok(None),
    }
}

/// The pictures' arguments of `taskc run` and `taskc teach`.
#[derive(Debug, Args, Clone, Default)]
pub struct PictureArgs {
    /// Render the run offscreen (EGL) into a video: `.gif`, `.png` (animated PNG) or `.mp4`
    /// (needs `ffmpeg` on PATH). Overlaid: the time and each task's error; the task frames
    /// (axes), their references (orange spheres) and active Cartesian bounds (red boxes).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,

    /// Frames per second of simulated time of --video (1 to 120).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=120))]
    pub fps: u32,

    /// Frame size of --video and of --storyboard's frames, `WxH` in pixels (16 to 4096 each).
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    pub size: Size,

    /// Where --video and --storyboard look from: `default` (a fixed view of the arm and the
    /// table), `track` (following the end effector) or the name of a camera of the MJCF model.
    #[arg(long, default_value = "default", value_name = "default|track|NAME")]
    pub camera: String,

    /// Write one PNG of --frames evenly spaced frames of the run (the first at 0 s, the last
    /// at the end), each labelled with its time, at half the --size.
    #[arg(long, value_name = "FILE.png")]
    pub storyboard: Option<PathBuf>,

    /// Frames of --storyboard (2 to 32).
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(2..=32))]
    pub frames: u32,

    /// Show the run in MuJoCo's interactive viewer, at wall-clock pace, with the task frames,
    /// their references and active Cartesian bounds drawn; closing the window ends the run
    /// (the log is kept). Needs a display and a taskc built with `--features viewer`.
    #[arg(long)]
    pub view: bool,
}

impl PictureArgs {
    /// Whether any picture is asked for.
    pub fn any(&self) -> bool {
        self.video.is_some() || self.storyboard.is_some() || self.view
    }

    /// Whether frames are rendered offscreen.
    fn offscreen(&self) -> bool {
        self.video.is_some() || self.storyboard.is_some()
    }
}

/// A frame size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
}

impl Default for Size {
    fn default() -> Self {
        Size {
            width: 640,
            height: 480,
        }
    }
}

/// `--size WxH`.
pub fn parse_size(text: &str) -> Result<Size, String> {
    let bad = || format!("`{text}` is not a size: write WIDTHxHEIGHT in pixels, e.g. 640x480");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (width, height) = (
        w.trim().parse::<u32>().map_err(|_| bad())?,
        h.trim().parse::<u32>().map_err(|_| bad())?,
    );
    let max = taskc_sims::render::MAX_SIDE;
    if !(16..=max).contains(&width) || !(16..=max).contains(&height) {
        return Err(format!(
            "{width}x{height}: each side must be 16 to {max} px"
        ));
    }
    Ok(Size { width, height })
}

/// What a video file is written as, by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Animated GIF (256 colours a frame, NeuQuant).
    Gif,
    /// Animated PNG (APNG), full colour.
    Apng,
    /// H.264 in MP4, through `ffmpeg`.
    Mp4,
}

/// The format of `path`, or a sentence saying which there are.
pub fn format_of(path: &Path) -> Result<Format, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("gif") => Ok(Format::Gif),
        Some("png" | "apng") => Ok(Format::Apng),
        Some("mp4") => {
            if find_on_path("ffmpeg").is_none() {
                return Err(format!(
                    "{}: writing MP4 needs `ffmpeg` on PATH (Debian: apt-get install ffmpeg); or \
                     write a .gif or an animated .png, which taskc encodes itself",
                    path.display()
                ));
            }
            Ok(Format::Mp4)
        }
        Some("webp") => Err(format!(
            "{}: animated WebP has no pure-Rust encoder taskc can use; write a .gif, an animated \
             .png or (with ffmpeg) an .mp4",
            path.display()
        )),
        _ => Err(format!(
            "{}: a video is a .gif, an animated .png (.png or .apng) or an .mp4 (with ffmpeg)",
            path.display()
        )),
    }
}

fn find_on_path(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

/// Per due time: which frame of the video and of the storyboard it is.
#[derive(Debug, Clone, Copy, Default)]
struct Use {
    video: bool,
    view: bool,
    story: Option<usize>,
    time: f64,
}

/// A storyboard frame: its time, s, and its pixels (RGB, half the frame size).
type Tile = (f64, Vec<u8>);

/// The pictures of one run: the renderer, the shots the [`Tap`] takes, and where they go.
pub struct Film {
    renderer: Option<Renderer>,
    window: Option<Window>,
    shots: Rc<RefCell<Shots>>,
    uses: Vec<Use>,
    video: Option<(PathBuf, Encoder)>,
    story: Option<(PathBuf, Vec<Tile>)>,
    frame: Vec<u8>,
    /// Wall time spent rendering (MuJoCo, overlay) and encoding, s.
    render_s: f64,
    encode_s: f64,
    rendered: usize,
    tasks: Vec<TaskMarks>,
    last: Option<TickRecord>,
    /// The run may end before its duration (`taskc teach`): the storyboard's candidates are
    /// taken [`OPEN_STORY_FPS`] times a second and its frames chosen from them at the end.
    open: bool,
    /// Frames of the storyboard (of an open-ended film: chosen at the end).
    story_frames: usize,
    /// The run is over: storyboard candidates due after it are not drawn.
    over: bool,
}

/// Storyboard candidates a second of a run that may end early ([`Film::open_ended`])...
const OPEN_STORY_FPS: f64 = 10.0;
/// ... and at most this many spaces between them (a long limit spaces them wider).
const OPEN_STORY_MAX: f64 = 240.0;

impl std::fmt::Debug for Film {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Film").finish_non_exhaustive()
    }
}

impl Film {
    /// Sets the pictures of a run of `duration` seconds up: opens the renderer (failing where
    /// EGL is missing or the camera is unknown) and the output files.
    pub fn new(
        args: &PictureArgs,
        sim: &Simulation,
        program: &Program,
        duration: f64,
    ) -> Result<Film, String> {
        let view: View = args.camera.parse()?;
        let Size { width, height } = args.size;
        let renderer = match args.offscreen() {
            true => Some(Renderer::new(sim, width, height, &view).map_err(|e| e.to_string())?),
            false => None,
        };
        let window = match args.view {
            true => Some(Window::open(sim).map_err(|e| e.to_string())?),
            false => None,
        };
        let mut uses: Vec<Use> = Vec::new();
        let mut every = |fps: f64, video: bool, view: bool| {
            let n = (duration * fps + 1e-9).floor() as usize;
            for k in 0..=n {
                let time = k as f64 / fps;
                match uses.iter_mut().find(|u| (u.time - time).abs() < 1e-9) {
                    Some(u) => {
                        u.video |= video;
                        u.view |= view;
                    }
                    None => uses.push(Use {
                        video,
                        view,
                        story: None,
                        time,
                    }),
                }
            }
        };
        if args.video.is_some() {
            every(f64::from(args.fps), true, false);
        }
        if args.view {
            every(VIEW_FPS, false, true);
        }
        if args.storyboard.is_some() {
            let n = args.frames as usize;
            for i in 0..n {
                let time = duration * i as f64 / (n - 1) as f64;
                match uses.iter_mut().find(|u| (u.time - time).abs() < 1e-9) {
                    Some(u) => u.story = Some(i),
                    None => uses.push(Use {
                        video: false,
                        view: false,
                        story: Some(i),
                        time,
                    }),
                }
            }
        }
        uses.sort_by(|a, b| a.time.total_cmp(&b.time));
        let video_frames = uses.iter().filter(|u| u.video).count() as u32;
        let video = match &args.video {
            Some(path) => Some((
                path.clone(),
                Encoder::create(
                    path,
                    format_of(path)?,
                    args.size,
                    args.fps,
                    video_frames.max(1),
                )?,
            )),
            None => None,
        };
        let story = match &args.storyboard {
            Some(path) => {
                check_png(path)?;
                // Fail now, not after the run, when it cannot be written.
                File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
                Some((path.clone(), Vec::new()))
            }
            None => None,
        };
        let shots = Shots::at(uses.iter().map(|u| u.time).collect());
        Ok(Film {
            story_frames: args.frames as usize,
            open: false,
            over: false,
            renderer,
            window,
            shots,
            uses,
            video,
            story,
            frame: Vec::new(),
            render_s: 0.0,
            encode_s: 0.0,
            rendered: 0,
            tasks: task_marks(program),
            last: None,
        })
    }

    /// As [`Film::new`], for a run that may end before `limit` seconds (`taskc teach`): the
    /// storyboard's frames are evenly spaced over the time it ran, the last at its end, each
    /// the nearest of frames taken every 0.1 s (every `limit`/240 s past a 24 s limit). A
    /// video keeps its frames to `limit`, those after the end showing the last state.
    pub fn open_ended(
        args: &PictureArgs,
        sim: &Simulation,
        program: &Program,
        limit: f64,
    ) -> Result<Film, String> {
        let frames = (limit * OPEN_STORY_FPS + 1e-9).floor().min(OPEN_STORY_MAX) as u32 + 1;
        let dense = PictureArgs {
            frames: frames.max(2),
            ..args.clone()
        };
        let mut film = Film::new(&dense, sim, program, limit)?;
        film.open = true;
        film.story_frames = args.frames as usize;
        Ok(film)
    }

    /// The simulation, tapped for this film's shots.
    pub fn tap<'a>(&self, sim: &'a mut Simulation) -> Tap<&'a mut Simulation> {
        Tap::new(sim, Rc::clone(&self.shots))
    }

    /// Frames still to be taken.
    pub fn left(&self) -> usize {
        self.shots.borrow().left()
    }

    /// Draws the shots taken since the last call, with `row`'s errors and markers. `Ok(false)`
    /// when the viewer's window was closed: the run should end.
    pub fn tick(&mut self, meta: &RunMeta, row: &TickRecord) -> Result<bool, String> {
        match &mut self.last {
            Some(last) => last.clone_from(row),
            None => self.last = Some(row.clone()),
        }
        self.draw(meta, row)
    }

    fn draw(&mut self, meta: &RunMeta, row: &TickRecord) -> Result<bool, String> {
        let taken = std::mem::take(&mut self.shots.borrow_mut().taken);
        if taken.is_empty() {
            return Ok(true);
        }
        let marks = markers(&self.tasks, meta, row);
        let lines = overlay_lines(meta, row);
        for (index, snap) in taken {
            let u = self.uses.get(index).copied().unwrap_or_default();
            if let (true, Some(window)) = (u.view, self.window.as_mut())
                && !window.show(&snap, &marks)
            {
                self.window = None;
                return Ok(false);
            }
            let Some(renderer) = self.renderer.as_mut() else {
                continue;
            };
            if !u.video && (u.story.is_none() || self.over) {
                continue;
            }
            let start = std::time::Instant::now();
            let rgb = renderer.render(&snap, &marks).map_err(|e| e.to_string())?;
            self.frame.clear();
            self.frame.extend_from_slice(rgb);
            let (w, h) = (renderer.width(), renderer.height());
            if let (Some(_), Some((_, tiles))) = (u.story, self.story.as_mut()) {
                tiles.push((u.time, half(&self.frame, w, h)));
            }
            if u.video {
                let mut text = vec![format!("t = {:.2} s", u.time)];
                text.extend(lines.iter().cloned());
                draw_text(&mut self.frame, w, h, &text)?;
            }
            self.render_s += start.elapsed().as_secs_f64();
            self.rendered += 1;
            let start = std::time::Instant::now();
            if let (true, Some((path, enc))) = (u.video, self.video.as_mut()) {
                enc.frame(&self.frame)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
            self.encode_s += start.elapsed().as_secs_f64();
        }
        Ok(true)
    }

    /// After the run: the frames still due (a run that stopped early) show its last state;
    /// then the files are finished. Returns a line saying what was written.
    pub fn finish(mut self, sim: &Simulation, meta: &RunMeta) -> Result<Vec<String>, String> {
        self.shots.borrow_mut().finish(sim);
        let ticked = self.last.is_some();
        let row = self.last.take().unwrap_or_default();
        // The viewer shows no more frames once the run is over.
        self.window = None;
        self.over = self.open;
        self.draw(meta, &row)?;
        if self.open {
            self.choose_story(sim, meta, &row, ticked)?;
        }
        let mut said = Vec::new();
        let per_frame = |s: f64, n: usize| 1e3 * s / n.max(1) as f64;
        if let Some((path, enc)) = self.video.take() {
            let n = self.uses.iter().filter(|u| u.video).count();
            let start = std::time::Instant::now();
            enc.finish()
                .map_err(|e| format!("{}: {e}", path.display()))?;
            self.encode_s += start.elapsed().as_secs_f64();
            said.push(format!("video ({n} frames) written to {}", path.display()));
        }
        let Some(renderer) = self.renderer.as_ref() else {
            return Ok(said);
        };
        if let Some((path, tiles)) = self.story.take() {
            let (w, h) = (renderer.width() / 2, renderer.height() / 2);
            write_storyboard(&path, &tiles, w, h)?;
            said.push(format!(
                "storyboard ({} frames) written to {}",
                tiles.len(),
                path.display()
            ));
        }
        said.push(format!(
            "rendering {:.1} ms a frame, encoding {:.1} ms a frame ({} frames of {}x{})",
            per_frame(self.render_s, self.rendered),
            per_frame(self.encode_s, self.rendered),
            self.rendered,
            renderer.width(),
            renderer.height()
        ));
        Ok(said)
    }
}

impl Film {
    /// The storyboard of an open-ended film: the candidates taken before the end and the state
    /// at the end, of which `story_frames` evenly spaced over the time the run took.
    fn choose_story(
        &mut self,
        sim: &Simulation,
        meta: &RunMeta,
        row: &TickRecord,
        ticked: bool,
    ) -> Result<(), String> {
        let (Some(renderer), Some((_, tiles))) = (self.renderer.as_mut(), self.story.as_mut())
        else {
            return Ok(());
        };
        // The state after the last tick.
        let end = if ticked { row.time + meta.dt } else { 0.0 };
        tiles.retain(|(t, _)| *t < end - 1e-9);
        let start = std::time::Instant::now();
        let marks = markers(&self.tasks, meta, row);
        let (w, h) = (renderer.width(), renderer.height());
        let rgb = renderer
            .render(&sim.snapshot(), &marks)
            .map_err(|e| e.to_string())?;
        tiles.push((end, half(rgb, w, h)));
        self.render_s += start.elapsed().as_secs_f64();
        self.rendered += 1;
        let n = self.story_frames.max(2);
        let mut chosen: Vec<usize> = Vec::with_capacity(n);
        for k in 0..n {
            let want = end * k as f64 / (n - 1) as f64;
            let nearest = (0..tiles.len()).min_by(|&a, &b| {
                (tiles[a].0 - want)
                    .abs()
                    .total_cmp(&(tiles[b].0 - want).abs())
            });
            if let Some(i) = nearest
                && !chosen.contains(&i)
            {
                chosen.push(i);
            }
        }
        let mut kept: Vec<Tile> = Vec::with_capacity(chosen.len());
        for i in chosen {
            kept.push(std::mem::take(&mut tiles[i]));
        }
        *tiles = kept;
        Ok(())
    }
}

fn check_png(path: &Path) -> Result<(), String> {
    let png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        Ok(())
    } else {
        Err(format!("{}: a storyboard is a .png", path.display()))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;
    use overlay::rotation;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(
            parse_size("320x240").unwrap(),
            Size {
                width: 320,
                height: 240
            }
        );
        assert!(parse_size("320").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("0x240").unwrap_err().contains("16 to"));
        assert!(parse_size("axb").is_err());
    }

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(format_of(Path::new("a.gif")).unwrap(), Format::Gif);
        assert_eq!(format_of(Path::new("a.PNG")).unwrap(), Format::Apng);
        assert!(format_of(Path::new("a.webp")).unwrap_err().contains("WebP"));
        assert!(format_of(Path::new("a.avi")).unwrap_err().contains(".gif"));
    }

    #[test]
    fn halving_averages_blocks() {
        let rgb = [0u8, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0];
        assert_eq!(half(&rgb, 2, 2), vec![128, 128, 128]);
    }

    #[test]
    fn a_quaternion_of_a_quarter_turn_about_z() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let r = rotation(&[s, 0.0, 0.0, s]);
        let want = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        for (a, b) in r.iter().zip(want) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
