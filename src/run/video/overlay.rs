//! What a frame shows besides the scene: the overlay text (time, each task's error), drawn into
//! the frame with plotters, and the scene markers of the task frames, references and active
//! bounds.

use plotters::prelude::*;
use taskc_lang::ir::{self, Program};
use taskc_runtime::runner::TickRecord;
use taskc_sims::render::Marker;

use super::super::record::RunMeta;

/// Text in the top left corner of an RGB frame, on a dark band.
pub(super) fn draw_text(rgb: &mut [u8], w: u32, h: u32, lines: &[String]) -> Result<(), String> {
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
pub(super) fn rotation(q: &[f64; 4]) -> [f64; 9] {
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
