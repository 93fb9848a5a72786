//! The teaching's own figures (PNG and SVG), beside `taskc run`'s (every task's reference,
//! virtual and physical state and rate — Fig. 3.7 — and the joints against their limits —
//! Figs. 3.8–3.9):
//!
//! - `teach_wrench`: the external wrench estimate the admittance read, against the wrench the
//!   simulated operator applied (its ground truth), and the estimate's norms against the
//!   dead-bands (Fig. 3.5);
//! - `teach_demo`: the end-effector's physical position and orientation (η = log(Q·Q₀⁻¹)) over
//!   the teaching, the operator's hand target, the trimmed window and the fitted DMP rolled out
//!   over it.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use taskc_runtime::dmp::library::Taught;
use taskc_runtime::quat;

use super::demo::{self, Sample};

/// One tick of the wrenches.
#[derive(Debug, Clone, Copy)]
pub struct WrenchRow {
    /// Time, s.
    pub time: f64,
    /// The estimate the admittance read: `[fx fy fz τx τy τz]`, world frame.
    pub estimate: [f64; 6],
    /// What the operator applied (force, and torque about the grasp point), world frame.
    pub applied: Option<[f64; 6]>,
}

/// What the figures show.
pub struct TeachView<'a> {
    /// Every tick.
    pub samples: &'a [Sample],
    /// The trimmed window.
    pub kept: std::ops::Range<usize>,
    /// The wrenches of every tick.
    pub wrenches: &'a [WrenchRow],
    /// The force (N) and torque (N·m) dead-bands.
    pub deadband: [f64; 2],
    /// The fitted DMP.
    pub taught: &'a Taught,
    /// The recorded frame's name.
    pub frame: &'a str,
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const RED: RGBColor = RGBColor(214, 39, 40);
const STEMS: [&str; 2] = ["teach_wrench", "teach_demo"];
/// At most this many points per curve.
const POINTS: usize = 2000;

struct Curve {
    label: &'static str,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

struct Panel {
    caption: String,
    unit: &'static str,
    curves: Vec<Curve>,
    /// Vertical lines (the trimmed window), s.
    marks: Vec<f64>,
}

/// The files [`write()`] writes into `dir`.
pub fn figure_files(dir: &Path) -> Vec<PathBuf> {
    STEMS
        .iter()
        .flat_map(|s| ["png", "svg"].map(|e| dir.join(format!("{s}.{e}"))))
        .collect()
}

/// Draws the teaching's figures into `dir`.
pub fn write(dir: &Path, view: &TeachView<'_>) -> Result<Vec<PathBuf>, String> {
    let figures = [
        (
            STEMS[0],
            "Kinesthetic teaching: the external wrench (Fig. 3.5)".to_string(),
            wrench_panels(view),
        ),
        (
            STEMS[1],
            format!(
                "Kinesthetic teaching: the demonstration ({} physical) and its DMP",
                view.frame
            ),
            demo_panels(view),
        ),
    ];
    let mut out = Vec::new();
    for (stem, title, panels) in &figures {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{stem}.{ext}"));
            let size = (3 * 440, 60 + panels.len().div_ceil(3) as u32 * 290);
            let result = if ext == "png" {
                draw(
                    BitMapBackend::new(&path, size).into_drawing_area(),
                    title,
                    panels,
                )
                .map_err(|e| e.to_string())
            } else {
                draw(
                    SVGBackend::new(&path, size).into_drawing_area(),
                    title,
                    panels,
                )
                .map_err(|e| e.to_string())
            };
            result.map_err(|e| format!("{}: cannot draw the plot: {e}", path.display()))?;
            out.push(path);
        }
    }
    Ok(out)
}

/// Every k-th point, so that a curve has at most [`POINTS`].
fn thin<T>(rows: &[T], f: impl Fn(&T) -> Option<(f64, f64)>) -> Vec<(f64, f64)> {
    let step = rows.len().div_ceil(POINTS).max(1);
    rows.iter().step_by(step).filter_map(f).collect()
}

fn wrench_panels(view: &TeachView<'_>) -> Vec<Panel> {
    let names = ["f_x", "f_y", "f_z", "τ_x", "τ_y", "τ_z"];
    let w = view.wrenches;
    let mut panels: Vec<Panel> = (0..6)
        .map(|c| Panel {
            caption: names[c].to_string(),
            unit: if c < 3 { "N" } else { "N·m" },
            curves: vec![
                Curve {
                    label: "applied by the operator",
                    color: ORANGE,
                    dashed: false,
                    points: thin(w, |r| r.applied.map(|a| (r.time, a[c]))),
                },
                Curve {
                    label: "estimate (admittance input)",
                    color: BLUE,
                    dashed: false,
                    points: thin(w, |r| Some((r.time, r.estimate[c]))),
                },
            ],
            marks: Vec::new(),
        })
        .collect();
    for (part, name, unit) in [(0, "|f| estimate", "N"), (1, "|τ| estimate", "N·m")] {
        let norm = |v: &[f64; 6]| {
            (v[3 * part].powi(2) + v[3 * part + 1].powi(2) + v[3 * part + 2].powi(2)).sqrt()
        };
        let (t0, t1) = (
            w.first().map_or(0.0, |r| r.time),
            w.last().map_or(0.0, |r| r.time),
        );
        panels.push(Panel {
            caption: name.to_string(),
            unit,
            curves: vec![
                Curve {
                    label: "estimate (admittance input)",
                    color: BLUE,
                    dashed: false,
                    points: thin(w, |r| Some((r.time, norm(&r.estimate)))),
                },
                Curve {
                    label: "dead-band",
                    color: RED,
                    dashed: true,
                    points: vec![(t0, view.deadband[part]), (t1, view.deadband[part])],
                },
            ],
            marks: Vec::new(),
        });
    }
    panels
}

fn demo_panels(view: &TeachView<'_>) -> Vec<Panel> {
    let s = view.samples;
    let kept = &s[view.kept.clone()];
    let (t0, t1) = (
        kept.first().map_or(0.0, |x| x.time),
        kept.last().map_or(0.0, |x| x.time),
    );
    let roll = demo::rollout(view.taught.primitive(), 400);
    let n = roll.len().max(2) - 1;
    let at = |k: usize| t0 + (t1 - t0) * k as f64 / n as f64;
    let q0 = quat::from_wxyz(s.first().map_or([1.0, 0.0, 0.0, 0.0], |x| x.orientation));
    let eta = |q: [f64; 4]| quat::log(&(quat::from_wxyz(q) * q0.inverse()));
    let mut panels = Vec::new();
    for c in 0..3 {
        panels.push(Panel {
            caption: ["x", "y", "z"][c].to_string(),
            unit: "m",
            curves: vec![
                Curve {
                    label: "operator's hand target",
                    color: BLACK,
                    dashed: true,
                    points: thin(s, |x| x.target.map(|p| (x.time, p[c]))),
                },
                Curve {
                    label: "physical (recorded)",
                    color: ORANGE,
                    dashed: false,
                    points: thin(s, |x| Some((x.time, x.position[c]))),
                },
                Curve {
                    label: "DMP rolled out",
                    color: GREEN,
                    dashed: false,
                    points: roll
                        .iter()
                        .enumerate()
                        .map(|(k, (p, _))| (at(k), p[c]))
                        .collect(),
                },
            ],
            marks: vec![t0, t1],
        });
    }
    for c in 0..3 {
        panels.push(Panel {
            caption: ["η_x", "η_y", "η_z"][c].to_string(),
            unit: "rad",
            curves: vec![
                Curve {
                    label: "physical (recorded)",
                    color: ORANGE,
                    dashed: false,
                    points: thin(s, |x| Some((x.time, eta(x.orientation)[c]))),
                },
                Curve {
                    label: "DMP rolled out",
                    color: GREEN,
                    dashed: false,
                    points: roll
                        .iter()
                        .enumerate()
                        .map(|(k, (_, q))| (at(k), eta(*q)[c]))
                        .collect(),
                },
            ],
            marks: vec![t0, t1],
        });
    }
    panels
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (top, grid) = root.split_vertically(60);
    top.draw(&Text::new(
        title.to_string(),
        (16, 8),
        ("sans-serif", 22).into_font().color(&BLACK),
    ))?;
    // The legend: every label once.
    let mut seen: Vec<(&str, RGBColor, bool)> = Vec::new();
    for c in panels.iter().flat_map(|p| &p.curves) {
        if !seen.iter().any(|(l, _, _)| *l == c.label) {
            seen.push((c.label, c.color, c.dashed));
        }
    }
    let font = ("sans-serif", 15).into_font().color(&BLACK);
    let mut x = 18;
    for (label, color, dashed) in seen {
        let seg = vec![(x, 44), (x + 28, 44)];
        if dashed {
            top.draw(&plotters::element::DashedPathElement::new(
                seg,
                7,
                4,
                color.stroke_width(2),
            ))?;
        } else {
            top.draw(&PathElement::new(seg, color.stroke_width(3)))?;
        }
        top.draw(&Text::new(label.to_string(), (x + 34, 36), font.clone()))?;
        let (w, _) = top.estimate_text_size(label, &font)?;
        x += 34 + w as i32 + 24;
    }
    let rows = panels.len().div_ceil(3);
    for (area, panel) in grid.split_evenly((rows, 3)).iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    root.present()
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let all = || panel.curves.iter().flat_map(|c| &c.points);
    let (mut t0, mut t1, mut lo, mut hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(t, v) in all() {
        if t.is_finite() && v.is_finite() {
            (t0, t1, lo, hi) = (t0.min(t), t1.max(t), lo.min(v), hi.max(v));
        }
    }
    if !t0.is_finite() {
        (t0, t1, lo, hi) = (0.0, 1.0, -1.0, 1.0);
    }
    if t1 - t0 < 1e-9 {
        t1 = t0 + 1.0;
    }
    let pad = ((hi - lo) * 0.08).max(1e-4);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 17))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(t0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_desc("time [s]")
        .y_desc(panel.unit)
        .label_style(("sans-serif", 13))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.08))
        .draw()?;
    for &m in &panel.marks {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(m, lo), (m, hi)],
            BLACK.mix(0.35).stroke_width(1),
        )))?;
    }
    for c in &panel.curves {
        if c.points.len() < 2 {
            continue;
        }
        if c.dashed {
            chart.draw_series(DashedLineSeries::new(
                c.points.clone(),
                8,
                5,
                c.color.stroke_width(2),
            ))?;
        } else {
            chart.draw_series(LineSeries::new(c.points.clone(), c.color.stroke_width(2)))?;
        }
    }
    Ok(())
}
