//! The files of `--video` and `--storyboard`: the GIF (NeuQuant colours), animated PNG and
//! ffmpeg (H.264) encoders, and the storyboard's grid of half-size frames.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};

use plotters::prelude::*;

use super::{Format, Size, Tile};

/// A video being written.
pub(super) enum Encoder {
    Gif(gif::Encoder<BufWriter<File>>, u16, (u16, u16)),
    Apng(png::Writer<BufWriter<File>>),
    Mp4(Child),
}

impl Encoder {
    pub(super) fn create(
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

    pub(super) fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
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

    pub(super) fn finish(self) -> Result<(), String> {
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
pub(super) fn half(rgb: &[u8], w: u32, h: u32) -> Vec<u8> {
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

/// One PNG of the tiles (half-size frames) in a grid, each labelled with its time.
pub(super) fn write_storyboard(path: &Path, tiles: &[Tile], w: u32, h: u32) -> Result<(), String> {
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
