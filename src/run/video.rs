//! Pictures of a run: `--video FILE` (GIF, animated PNG, MP4 through `ffmpeg`) and
//! `--storyboard FILE.png` (N evenly spaced frames in one image), rendered offscreen by
//! [`taskc_sims::render`] from snapshots of the simulation, so the control is untouched.
//!
//! The snapshots are taken by a [`Tap`] around the simulation as its physics steps pass the
//! frame times (every 1/fps of simulated time, not every tick); the run's observer draws them
//! with the tick's record: the overlay text (time, each task's error) goes into the frame with
//! plotters, the task frames, references and active bounds are scene markers ([`markers`]).

use std::cell::RefCell;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::rc::Rc;

use clap::Args;
use plotters::prelude::*;
use taskc_lang::ir::{self, Program};
use taskc_runtime::runner::TickRecord;
use taskc_sims::Simulation;
use taskc_sims::render::{Marker, Renderer, Shots, Tap, View};
use taskc_sims::view::{VIEW_FPS, Window};

use super::RunArgs;
use super::physical::Physical;
use super::record::RunMeta;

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
    if args.model == super::physical::KINEMATIC {
        return Err(
            "--video, --storyboard and --view show the simulated robot: run with a MuJoCo \
             --model (bundled, menagerie or a file), not kinematic"
                .into(),
        );
    }
    p.camera.parse::<View>()?;
    if let Some(path) = &p.video {
        format_of(path)?;
        crate::files::check_output(path, inputs, args.force, "the video")?;
    }
    if let Some(path) = &p.storyboard {
        check_png(path)?;
        crate::files::check_output(path, inputs, args.force, "the storyboard")?;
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

/// The pictures' arguments of `taskc run`.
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
}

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

    /// The simulation, tapped for this film's shots.
    pub fn tap<'a>(&self, sim: &'a mut Simulation) -> Tap<'a> {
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
            if !u.video && u.story.is_none() {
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
        let row = self.last.take().unwrap_or_default();
        // The viewer shows no more frames once the run is over.
        self.window = None;
        self.draw(meta, &row)?;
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

/// A video being written.
enum Encoder {
    Gif(gif::Encoder<BufWriter<File>>, u16, (u16, u16)),
    Apng(png::Writer<BufWriter<File>>),
    Mp4(Child),
}

impl Encoder {
    fn create(
        path: &Path,
        format: Format,
        size: Size,
        fps: u32,
        frames: u32,
    ) -> Result<Self, String> {
        let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let (w, h) = (size.width, size.height);
        Ok(match format {
            Format::Gif => {
                let file = BufWriter::new(File::create(path).map_err(|e| at(&e))?);
                let (w16, h16) = (
                    u16::try_from(w).map_err(|_| at(&"a GIF is at most 65535 px wide"))?,
                    u16::try_from(h).map_err(|_| at(&"a GIF is at most 65535 px high"))?,
                );
                let mut enc = gif::Encoder::new(file, w16, h16, &[]).map_err(|e| at(&e))?;
                enc.set_repeat(gif::Repeat::Infinite).map_err(|e| at(&e))?;
                // GIF delays are in hundredths of a second.
                let delay = (100.0 / f64::from(fps)).round().max(1.0) as u16;
                Encoder::Gif(enc, delay, (w16, h16))
            }
            Format::Apng => {
                let file = BufWriter::new(File::create(path).map_err(|e| at(&e))?);
                let mut enc = png::Encoder::new(file, w, h);
                enc.set_color(png::ColorType::Rgb);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_compression(png::Compression::Fast);
                enc.set_animated(frames, 0).map_err(|e| at(&e))?;
                enc.set_frame_delay(1, fps as u16).map_err(|e| at(&e))?;
                Encoder::Apng(enc.write_header().map_err(|e| at(&e))?)
            }
            Format::Mp4 => {
                // Fail now, not after the run, when the file cannot be written.
                File::create(path).map_err(|e| at(&e))?;
                let child = Command::new("ffmpeg")
                    .args([
                        "-loglevel",
                        "error",
                        "-y",
                        "-f",
                        "rawvideo",
                        "-pix_fmt",
                        "rgb24",
                    ])
                    .args(["-s", &format!("{w}x{h}"), "-r", &fps.to_string(), "-i", "-"])
                    .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p"])
                    .arg(path)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| at(&format!("cannot start ffmpeg: {e}")))?;
                Encoder::Mp4(child)
            }
        })
    }

    fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        match self {
            Encoder::Gif(enc, delay, (w, h)) => {
                let (w, h) = (*w, *h);
                let mut frame = gif::Frame::from_rgb_speed(w, h, rgb, 10);
                frame.delay = *delay;
                enc.write_frame(&frame).map_err(|e| e.to_string())
            }
            Encoder::Apng(w) => w.write_image_data(rgb).map_err(|e| e.to_string()),
            Encoder::Mp4(child) => match child.stdin.as_mut() {
                Some(stdin) => stdin
                    .write_all(rgb)
                    .map_err(|e| format!("ffmpeg stopped reading frames: {e}")),
                None => Err("ffmpeg has no input".into()),
            },
        }
    }

    fn finish(self) -> Result<(), String> {
        match self {
            Encoder::Gif(enc, _, _) => {
                let mut file = enc.into_inner().map_err(|e| e.to_string())?;
                file.flush().map_err(|e| e.to_string())
            }
            Encoder::Apng(w) => w.finish().map_err(|e| e.to_string()),
            Encoder::Mp4(mut child) => {
                drop(child.stdin.take());
                let out = child.wait_with_output().map_err(|e| e.to_string())?;
                if out.status.success() {
                    Ok(())
                } else {
                    Err(format!(
                        "ffmpeg failed: {}",
                        String::from_utf8_lossy(&out.stderr).trim()
                    ))
                }
            }
        }
    }
}

/// The frame at half its size (2×2 box filter).
fn half(rgb: &[u8], w: u32, h: u32) -> Vec<u8> {
    let (w, h) = (w as usize, h as usize);
    let (hw, hh) = (w / 2, h / 2);
    let mut out = vec![0u8; hw * hh * 3];
    for y in 0..hh {
        for x in 0..hw {
            for c in 0..3 {
                let at =
                    |dx: usize, dy: usize| u32::from(rgb[((2 * y + dy) * w + 2 * x + dx) * 3 + c]);
                let sum = at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1);
                out[(y * hw + x) * 3 + c] = ((sum + 2) / 4) as u8;
            }
        }
    }
    out
}

/// Text in the top left corner of an RGB frame, on a dark band.
fn draw_text(rgb: &mut [u8], w: u32, h: u32, lines: &[String]) -> Result<(), String> {
    let px = (h as f64 / 480.0 * 15.0).round().max(9.0) as u32;
    let area = BitMapBackend::with_buffer(rgb, (w, h)).into_drawing_area();
    let font = ("sans-serif", px).into_font().color(&WHITE);
    let fail = |e: &dyn std::fmt::Display| {
        format!(
            "cannot draw the overlay: {e} (text needs a sans-serif font, e.g. Debian's fonts-dejavu-core)"
        )
    };
    let widest = lines
        .iter()
        .filter_map(|l| area.estimate_text_size(l, &font).ok())
        .map(|(tw, _)| tw)
        .max()
        .unwrap_or(0);
    let band = (
        widest as i32 + 12,
        (lines.len() as u32 * (px + 3) + 8) as i32,
    );
    area.draw(&Rectangle::new([(0, 0), band], BLACK.mix(0.45).filled()))
        .map_err(|e| fail(&e))?;
    for (i, line) in lines.iter().enumerate() {
        let y = 5 + i as i32 * (px as i32 + 3);
        area.draw(&Text::new(line.clone(), (6, y), font.clone()))
            .map_err(|e| fail(&e))?;
    }
    area.present().map_err(|e| fail(&e))
}

/// One PNG of the tiles (half-size frames) in a grid, each labelled with its time.
fn write_storyboard(path: &Path, tiles: &[Tile], w: u32, h: u32) -> Result<(), String> {
    let n = tiles.len().max(1) as u32;
    let cols = match n {
        0..=3 => n.max(1),
        4 => 2,
        5..=9 => 3,
        _ => 4,
    };
    let rows = n.div_ceil(cols);
    let gap = 4;
    let (cw, ch) = (cols * w + (cols + 1) * gap, rows * h + (rows + 1) * gap);
    let mut canvas = vec![255u8; (cw * ch * 3) as usize];
    for (i, (_, tile)) in tiles.iter().enumerate() {
        let (c, r) = (i as u32 % cols, i as u32 / cols);
        let (x0, y0) = (gap + c * (w + gap), gap + r * (h + gap));
        for y in 0..h {
            let src = (y * w * 3) as usize;
            let dst = (((y0 + y) * cw + x0) * 3) as usize;
            if let (Some(s), Some(d)) = (
                tile.get(src..src + (w * 3) as usize),
                canvas.get_mut(dst..dst + (w * 3) as usize),
            ) {
                d.copy_from_slice(s);
            }
        }
    }
    {
        let px = (h as f64 / 240.0 * 15.0).round().max(9.0) as u32;
        let area = BitMapBackend::with_buffer(&mut canvas, (cw, ch)).into_drawing_area();
        let font = ("sans-serif", px).into_font().color(&WHITE);
        let fail =
            |e: &dyn std::fmt::Display| format!("{}: cannot draw a label: {e}", path.display());
        for (i, (t, _)) in tiles.iter().enumerate() {
            let (c, r) = (i as u32 % cols, i as u32 / cols);
            let (x0, y0) = ((gap + c * (w + gap)) as i32, (gap + r * (h + gap)) as i32);
            let label = format!("t = {t:.1} s");
            let tw = area
                .estimate_text_size(&label, &font)
                .map(|s| s.0 as i32)
                .unwrap_or(60);
            area.draw(&Rectangle::new(
                [(x0, y0), (x0 + tw + 10, y0 + px as i32 + 8)],
                BLACK.mix(0.5).filled(),
            ))
            .map_err(|e| fail(&e))?;
            area.draw(&Text::new(label, (x0 + 5, y0 + 4), font.clone()))
                .map_err(|e| fail(&e))?;
        }
        area.present().map_err(|e| fail(&e))?;
    }
    let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut enc = png::Encoder::new(BufWriter::new(file), cw, ch);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    let mut writer = enc
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writer
        .write_image_data(&canvas)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writer
        .finish()
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A line per task: its name and error, per unit (the Euclidean norm over its axes of that
/// unit), of the physical robot; a velocity-controlled axis's error is of its rate.
pub fn overlay_lines(meta: &RunMeta, row: &TickRecord) -> Vec<String> {
    meta.tasks
        .iter()
        .zip(&row.tasks)
        .map(|(t, r)| {
            let mut groups: Vec<(String, f64)> = Vec::new();
            for (k, unit) in t.units.iter().enumerate() {
                let rate = t.velocity_controlled.get(k).copied().unwrap_or(false);
                let e = if rate {
                    r.reference_rate.get(k).zip(r.physical_rate.get(k))
                } else {
                    r.reference.get(k).zip(r.physical_state.get(k))
                }
                .map_or(0.0, |(a, b)| a - b);
                let unit = if rate {
                    format!("{unit}/s")
                } else {
                    unit.to_string()
                };
                match groups.iter_mut().find(|(u, _)| *u == unit) {
                    Some((_, sq)) => *sq += e * e,
                    None => groups.push((unit, e * e)),
                }
            }
            let errors: Vec<String> = groups
                .iter()
                .map(|(unit, sq)| quantity(sq.sqrt(), unit))
                .collect();
            let bound = if r.bound_active { "  [bound]" } else { "" };
            format!("{}: {}{bound}", t.name, errors.join(", "))
        })
        .collect()
}

/// `value` in `unit` with an SI prefix that keeps 1–999.
fn quantity(value: f64, unit: &str) -> String {
    let (scaled, prefix) = if value == 0.0 || value >= 1.0 {
        (value, "")
    } else if value >= 1e-3 {
        (value * 1e3, "m")
    } else {
        (value * 1e6, "µ")
    };
    format!("{scaled:.1} {prefix}{unit}")
}

/// What a task shows: its frame, and which world axes its reference sets.
#[derive(Debug, Clone)]
pub struct TaskMarks {
    frame: Option<usize>,
    /// Per selected axis in record order: the world position axis it sets (0–2), if any.
    position_axes: Vec<Option<usize>>,
}

/// The markers of each task of `program`.
pub fn task_marks(program: &Program) -> Vec<TaskMarks> {
    program
        .tasks
        .iter()
        .map(|t| {
            let mut position_axes = Vec::new();
            let force = matches!(
                t.kind,
                ir::TaskKind::ForceIndirect | ir::TaskKind::ForceMeasured
            );
            match &t.axes {
                ir::Axes::Joints(js) => position_axes.extend(js.iter().map(|_| None)),
                ir::Axes::Cartesian { linear, angular } => {
                    let world = linear.expressed == ir::Expressed::World && !force;
                    for k in 0..3 {
                        if linear.select[k] {
                            position_axes.push(world.then_some(k));
                        }
                    }
                    for k in 0..3 {
                        if angular.select[k] {
                            position_axes.push(None);
                        }
                    }
                }
            }
            let cartesian = matches!(t.axes, ir::Axes::Cartesian { .. });
            TaskMarks {
                frame: t.frame.filter(|_| cartesian),
                position_axes,
            }
        })
        .collect()
}

/// The markers of a tick: each Cartesian task's frame as axes at its physical pose, its
/// reference position as an orange sphere (the axes it does not set taken from the frame), and
/// its position bounds as a red box while one is active.
pub fn markers(tasks: &[TaskMarks], meta: &RunMeta, row: &TickRecord) -> Vec<Marker> {
    let mut out = Vec::new();
    for (i, (marks, rec)) in tasks.iter().zip(&row.tasks).enumerate() {
        let Some(pose) = marks.frame.and_then(|f| row.physical_frames.get(f)) else {
            continue;
        };
        let pos = [pose[0], pose[1], pose[2]];
        out.push(Marker::Axes {
            pos,
            rot: rotation(&[pose[3], pose[4], pose[5], pose[6]]),
            length: 0.08,
        });
        let mut target = pos;
        let mut sets = false;
        for (k, axis) in marks.position_axes.iter().enumerate() {
            if let (Some(a), Some(v)) = (axis, rec.reference.get(k)) {
                target[*a] = *v;
                sets = true;
            }
        }
        if sets {
            out.push(Marker::Sphere {
                pos: target,
                radius: 0.018,
                rgba: [1.0, 0.55, 0.0, 0.9],
            });
        }
        if rec.bound_active
            && let Some(meta) = meta.tasks.get(i)
        {
            let (mut lower, mut upper) = ([-10.0; 3], [10.0; 3]);
            let mut any = false;
            for (k, axis) in marks.position_axes.iter().enumerate() {
                if let (Some(a), Some(Some((lo, hi)))) = (axis, meta.position_bounds.get(k)) {
                    lower[*a] = *lo;
                    upper[*a] = *hi;
                    any = true;
                }
            }
            if any {
                out.push(Marker::Box {
                    lower,
                    upper,
                    rgba: [1.0, 0.1, 0.1, 0.12],
                });
            }
        }
    }
    out
}

/// The row-major rotation matrix of a unit quaternion `[w, x, y, z]`.
fn rotation(q: &[f64; 4]) -> [f64; 9] {
    let [w, x, y, z] = *q;
    [
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]
    use super::*;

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
