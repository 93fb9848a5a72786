//! `taskc run` figures, drawn with plotters as PNG and SVG: per task, the reference against the
//! virtual and the physical robot over time (position level above, velocity level below, as in
//! the result figures of the thesis, Ch. 3); the joints against their limits; the tick time.
//! They are drawn from a [`History`] kept as the run goes (min/max-decimated, bounded in size).

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::record::{RunMeta, TaskMeta};

mod draw;
pub mod history;
pub use history::History;

#[cfg(test)]
use draw::{pixel_runs, y_range};
use draw::{render, short};

/// At most this many panels side by side; more axes wrap.
const MAX_COLS: usize = 4;
const PANEL: (u32, u32) = (440, 290);
const TITLE_H: u32 = 44;
const LEGEND_H: u32 = 34;

const VIRTUAL: RGBColor = RGBColor(31, 119, 180);
const PHYSICAL: RGBColor = RGBColor(255, 127, 14);
const BOUND: RGBColor = RGBColor(214, 39, 40);
const PERIOD: RGBColor = RGBColor(110, 110, 110);
/// The REPL's edits on the time axes.
const MARK: RGBColor = RGBColor(44, 160, 44);

/// What a curve is; decides its style and its legend entry.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Line {
    Reference,
    Virtual,
    Physical,
    TickTime,
}

impl Line {
    fn label(self) -> &'static str {
        match self {
            Line::Reference => "reference",
            Line::Virtual => "virtual",
            Line::Physical => "physical",
            Line::TickTime => "tick wall time",
        }
    }
}

struct Panel {
    caption: String,
    y_label: String,
    /// Curves in drawing order: the reference below, the virtual robot on top.
    series: Vec<(Line, Vec<f64>)>,
    /// Horizontal lines (bounds, limits), drawn only when near the data.
    bounds: Vec<f64>,
    /// Time intervals to shade (a bound or a limit is active).
    active: Vec<(f64, f64)>,
    /// A horizontal band to shade (a force task's ±1 N about its reference), low and high.
    band: Option<(f64, f64)>,
    /// The y axis starts at 0 (tick time).
    from_zero: bool,
}

struct Figure {
    stem: String,
    title: String,
    /// The time of each plotted point.
    times: Vec<f64>,
    cols: usize,
    /// Grid cells, row by row; `None` leaves a cell empty.
    panels: Vec<Option<Panel>>,
    /// Colour and legend text of the bound lines; legend text of the shading.
    bound_color: RGBColor,
    bound_label: &'static str,
    active_label: &'static str,
    /// What the caption calls off-scale lines (`bounds`, `limits`); `None`: only "off-scale".
    off_word: Option<&'static str>,
}

/// Makes `dir` (and its parents) and checks that a file can be written in it, so that a bad
/// `--plot` folder fails before the run rather than after it.
pub fn prepare_dir(dir: &Path) -> Result<(), String> {
    let fail = |e: std::io::Error| {
        format!(
            "--plot {}: the folder cannot be created or written to: {e}",
            dir.display()
        )
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let probe = dir.join(format!(".taskc-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(fail)?;
    std::fs::remove_file(&probe).map_err(fail)
}

/// Writes the figures of a run into `dir` (created if needed), each as PNG and SVG:
/// `task_<name>`, `joints`, `joint_velocities` and `tick_time`. Returns the files written.
pub fn write_plots(meta: &RunMeta, h: &History, dir: &Path) -> Result<Vec<PathBuf>, String> {
    write_figures(meta, h, dir, Select::default())
}

/// Which of a run's figures [`write_figures`] draws, and what it marks on their time axes.
#[derive(Debug, Default, Clone, Copy)]
pub struct Select<'a> {
    /// Only the figure of the task of this name (else every figure).
    pub task: Option<&'a str>,
    /// Times drawn as vertical lines on every time axis (the REPL's edits), s.
    pub marks: &'a [f64],
    /// Per task name, its priority as a task figure's title shows it (e.g. `2 → 1` after the
    /// REPL's swaps); a task not in it shows its rank.
    pub priorities: &'a [(String, String)],
}

/// [`write_plots`] of the figures `select` picks, its marks drawn.
pub fn write_figures(
    meta: &RunMeta,
    h: &History,
    dir: &Path,
    select: Select<'_>,
) -> Result<Vec<PathBuf>, String> {
    if h.is_empty() {
        return Err(format!(
            "{}: nothing to plot, the run recorded no ticks",
            dir.display()
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let span = time_span(h.span(), meta.dt);
    let mut figures: Vec<Figure> = meta
        .tasks
        .iter()
        .enumerate()
        .filter(|(_, task)| select.task.is_none_or(|name| task.name == name))
        .map(|(k, task)| {
            let priority = select
                .priorities
                .iter()
                .find(|(name, _)| *name == task.name)
                .map_or_else(|| task.rank.to_string(), |(_, p)| p.clone());
            task_figure(k, task, h, &priority)
        })
        .collect();
    if select.task.is_none() {
        if !meta.joints.is_empty() {
            figures.push(joint_figure(meta, h, false));
            figures.push(joint_figure(meta, h, true));
        }
        figures.push(tick_figure(meta, h));
    }
    let marks: Vec<f64> = select
        .marks
        .iter()
        .copied()
        .filter(|t| t.is_finite() && (span.0..=span.1).contains(t))
        .collect();
    let mut written = Vec::new();
    for fig in &figures {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{}.{ext}", fig.stem));
            render(&path, fig, span, &marks)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The files [`write_plots`] writes into `dir` for a run described by `meta` (so that they can
/// be checked before the run).
pub fn figure_files(meta: &RunMeta, dir: &Path) -> Vec<PathBuf> {
    figure_files_of(meta, dir, None)
}

/// The files [`write_figures`] writes into `dir` with [`Select::task`] `task`.
pub fn figure_files_of(meta: &RunMeta, dir: &Path, task: Option<&str>) -> Vec<PathBuf> {
    let mut stems: Vec<String> = meta
        .tasks
        .iter()
        .filter(|t| task.is_none_or(|name| t.name == name))
        .map(|t| format!("task_{}", file_stem(&t.name)))
        .collect();
    if task.is_none() {
        if !meta.joints.is_empty() {
            stems.extend(["joints".into(), "joint_velocities".into()]);
        }
        stems.push("tick_time".into());
    }
    stems
        .iter()
        .flat_map(|s| ["png", "svg"].map(|ext| dir.join(format!("{s}.{ext}"))))
        .collect()
}

/// The time axis: the finite times' range, widened to a tick when it is a single instant.
fn time_span((lo, hi): (f64, f64), dt: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= 0.0 {
        let pad = if dt.is_finite() && dt > 0.0 { dt } else { 1e-3 };
        return (lo, lo + pad);
    }
    (lo, hi)
}

/// Merged time intervals of the buckets flagged in `active` (a bucket is flagged when the flag
/// held at one of its ticks).
fn intervals(h: &History, active: &[bool]) -> Vec<(f64, f64)> {
    let (t0, t1) = time_span(h.span(), 0.0);
    let gap = (t1 - t0) / 800.0;
    let buckets = h.buckets();
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (i, b) in buckets.iter().enumerate() {
        if !active.get(i).copied().unwrap_or(false) || !b.first.is_finite() {
            continue;
        }
        let end = buckets.get(i + 1).map_or(b.last + gap, |n| n.first);
        match out.last_mut() {
            Some(last) if b.first - last.1 <= gap => last.1 = last.1.max(end),
            _ => out.push((b.first, end)),
        }
    }
    out
}

/// The label of an axis's rate: `ẋ` for a one-letter axis, `d/dt name` otherwise.
fn rate_name(axis: &str) -> String {
    // Precomposed letters: the bitmap text renderer does not place combining marks.
    match axis {
        "x" => "ẋ".into(),
        "y" => "ẏ".into(),
        "z" => "ż".into(),
        _ => format!("d/dt {axis}"),
    }
}

fn pair(b: Option<(f64, f64)>) -> Vec<f64> {
    b.map_or_else(Vec::new, |(lo, hi)| vec![lo, hi])
}

/// Task `k`'s figure; `priority` is its title's.
fn task_figure(k: usize, task: &TaskMeta, h: &History, priority: &str) -> Figure {
    let n = task.axes.len();
    // A force task's figure draws the band the summary judges it on (`summary::contact`).
    let force = matches!(
        task.kind,
        taskc_lang::ir::TaskKind::ForceIndirect | taskc_lang::ir::TaskKind::ForceMeasured
    );
    let blocks = n.div_ceil(MAX_COLS).max(1);
    let cols = n.div_ceil(blocks).max(1);
    let active = intervals(h, &h.bound_active(k));
    let mut panels = Vec::new();
    for b in 0..blocks {
        for level in 0..2 {
            for c in 0..cols {
                let a = b * cols + c;
                let Some(axis) = task.axes.get(a) else {
                    panels.push(None);
                    continue;
                };
                let unit = task.units.get(a).copied().unwrap_or("?");
                let get = |v: usize| h.task_curve(k, a, v);
                let panel = if level == 0 {
                    // A velocity-controlled axis (K = 0) tracks no position: its reference
                    // position is not a reference of anything, so it is not drawn.
                    let tracked = !task.velocity_controlled.get(a).copied().unwrap_or(false);
                    let mut series = Vec::with_capacity(3);
                    let reference = get(0);
                    let band = if force && unit == "N" {
                        force_band(&reference)
                    } else {
                        None
                    };
                    if tracked {
                        series.push((Line::Reference, reference));
                    }
                    series.push((Line::Physical, get(2)));
                    series.push((Line::Virtual, get(1)));
                    Panel {
                        caption: axis.clone(),
                        y_label: format!("{axis} [{unit}]"),
                        series,
                        bounds: pair(task.position_bounds.get(a).copied().flatten()),
                        active: active.clone(),
                        band,
                        from_zero: false,
                    }
                } else {
                    let rate = rate_name(axis);
                    Panel {
                        caption: rate.clone(),
                        y_label: format!("{rate} [{unit}/s]"),
                        series: vec![
                            (Line::Reference, get(3)),
                            (Line::Physical, get(5)),
                            (Line::Virtual, get(4)),
                        ],
                        bounds: pair(task.velocity_bounds.get(a).copied().flatten()),
                        active: active.clone(),
                        band: None,
                        from_zero: false,
                    }
                };
                panels.push(Some(panel));
            }
        }
    }
    Figure {
        stem: format!("task_{}", file_stem(&task.name)),
        title: format!(
            "task {} ({}, priority {priority})",
            task.name,
            task.kind.as_str(),
        ),
        times: h.times(),
        cols,
        panels,
        bound_color: BOUND,
        bound_label: "bound",
        active_label: "bound active",
        off_word: Some("bounds"),
    }
}

/// The summary's band about a constant force reference (none about a varying one).
fn force_band(reference: &[f64]) -> Option<(f64, f64)> {
    let finite = || reference.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo.is_finite() && hi - lo <= 1e-9 * (1.0 + lo.abs()) {
        let band = super::summary::contact::BAND_N;
        Some((lo - band, lo + band))
    } else {
        None
    }
}

fn joint_figure(meta: &RunMeta, h: &History, velocity: bool) -> Figure {
    let n = meta.joints.len();
    let cols = n.div_ceil(n.div_ceil(MAX_COLS)).max(1);
    let panels = meta
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let get = |v: usize| h.joint_curve(j, v);
            let name = &joint.name;
            let unit = joint.unit;
            let (y_label, series, bounds) = if velocity {
                (
                    format!("{} [{unit}/s]", rate_name(name)),
                    vec![(Line::Physical, get(2)), (Line::Virtual, get(3))],
                    vec![-joint.velocity, joint.velocity],
                )
            } else {
                (
                    format!("{name} [{unit}]"),
                    vec![(Line::Physical, get(0)), (Line::Virtual, get(1))],
                    vec![joint.lower, joint.upper],
                )
            };
            Some(Panel {
                caption: name.clone(),
                y_label,
                series,
                bounds,
                active: intervals(h, &h.limit_active(j, meta.tasks.len())),
                band: None,
                from_zero: false,
            })
        })
        .collect();
    let (stem, what, bound_label) = if velocity {
        ("joint_velocities", "joint velocities", "±velocity limit")
    } else {
        ("joints", "joint positions", "position limit")
    };
    Figure {
        stem: stem.into(),
        title: format!("{what}: virtual (command) vs physical, {}", meta.spec),
        times: h.times(),
        cols,
        panels,
        bound_color: BOUND,
        bound_label,
        active_label: "limit row active",
        off_word: Some("limits"),
    }
}

/// Tick time: the maximum of each bucket of ticks, so that no spike is lost to decimation.
fn tick_figure(meta: &RunMeta, h: &History) -> Figure {
    let ys = h.buckets().iter().map(|b| b.tick_us).collect();
    let period = meta.dt * 1e6;
    Figure {
        stem: "tick_time".into(),
        title: format!("controller tick wall time, {}", meta.spec),
        times: h.buckets().iter().map(|b| b.first).collect(),
        cols: 1,
        panels: vec![Some(Panel {
            caption: format!("control period {} µs", short(period)),
            y_label: "tick time [µs]".into(),
            series: vec![(Line::TickTime, ys)],
            bounds: vec![period],
            active: Vec::new(),
            band: None,
            from_zero: true,
        })],
        bound_color: PERIOD,
        bound_label: "control period",
        active_label: "",
        off_word: None,
    }
}

/// A task name as a file name: letters, digits, `-` and `_`; anything else becomes `_`.
fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
