//! Drawing a [`Figure`] with plotters: the title, the legend, each panel's mesh, shading, bound
//! lines and curves, and the y range and tick labels they need.

use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::{BOUND, Figure, LEGEND_H, Line, MARK, PANEL, PHYSICAL, Panel, TITLE_H, VIRTUAL};

pub(super) fn render(
    path: &Path,
    fig: &Figure,
    span: (f64, f64),
    marks: &[f64],
) -> Result<(), String> {
    let rows = fig.panels.len().div_ceil(fig.cols).max(1) as u32;
    let cols = fig.cols as u32;
    let width = if cols == 1 { 1000 } else { cols * PANEL.0 };
    let size = (width, TITLE_H + LEGEND_H + rows * PANEL.1);
    let is_png = path.extension().is_some_and(|e| e == "png");
    let result = if is_png {
        draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            fig,
            span,
            marks,
            true,
        )
        .map_err(|e| e.to_string())
    } else {
        draw(
            SVGBackend::new(path, size).into_drawing_area(),
            fig,
            span,
            marks,
            false,
        )
        .map_err(|e| e.to_string())
    };
    result.map_err(|e| {
        format!(
            "{}: cannot draw the plot: {e} (text needs a sans-serif font, e.g. Debian's \
             fonts-dejavu-core)",
            path.display()
        )
    })
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    span: (f64, f64),
    marks: &[f64],
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (top, grid) = root.split_vertically(TITLE_H + LEGEND_H);
    let (title, legend) = top.split_vertically(TITLE_H);
    title.draw(&Text::new(
        fig.title.clone(),
        (16, 10),
        ("sans-serif", 24).into_font().color(&BLACK),
    ))?;
    draw_legend(&legend, fig, !marks.is_empty())?;
    let rows = fig.panels.len().div_ceil(fig.cols).max(1);
    for (area, panel) in grid.split_evenly((rows, fig.cols)).iter().zip(&fig.panels) {
        if let Some(panel) = panel {
            draw_panel(area, panel, fig, span, marks, bitmap)?;
        }
    }
    root.present()
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
    marked: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let panels = || fig.panels.iter().flatten();
    let mut lines: Vec<Line> = Vec::new();
    for (line, _) in panels().flat_map(|p| &p.series) {
        if !lines.contains(line) {
            lines.push(*line);
        }
    }
    lines.sort_by_key(|l| *l as u8);
    let font = ("sans-serif", 16).into_font().color(&BLACK);
    let y = (LEGEND_H / 2) as i32;
    let mut x = 18;
    let label = |x: &mut i32, text: &str| -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        area.draw(&Text::new(text.to_string(), (*x + 36, y - 9), font.clone()))?;
        let (w, _) = area.estimate_text_size(text, &font)?;
        *x += 36 + w as i32 + 28;
        Ok(())
    };
    for line in lines {
        let seg = vec![(x, y), (x + 28, y)];
        match line {
            Line::Reference => {
                area.draw(&DashedPathElement::new(seg, 7, 4, BLACK.stroke_width(2)))?
            }
            _ => area.draw(&PathElement::new(seg, color(line).stroke_width(3)))?,
        }
        label(&mut x, line.label())?;
    }
    if panels().any(|p| !y_range(p).shown.is_empty()) {
        let style = fig.bound_color.stroke_width(2);
        area.draw(&DashedPathElement::new(
            vec![(x, y), (x + 28, y)],
            7,
            4,
            style,
        ))?;
        label(&mut x, fig.bound_label)?;
    }
    if panels().any(|p| p.band.is_some()) {
        area.draw(&Rectangle::new(
            [(x + 4, y - 8), (x + 24, y + 8)],
            band_shade().filled(),
        ))?;
        let text = format!(
            "reference ± {} N (the summary's band)",
            super::super::summary::contact::BAND_N
        );
        label(&mut x, &text)?;
    }
    if panels().any(|p| !p.active.is_empty()) {
        area.draw(&Rectangle::new(
            [(x + 4, y - 8), (x + 24, y + 8)],
            shade().filled(),
        ))?;
        label(&mut x, fig.active_label)?;
    }
    if marked {
        area.draw(&PathElement::new(
            vec![(x + 14, y - 10), (x + 14, y + 10)],
            MARK.stroke_width(2),
        ))?;
        label(&mut x, "edit")?;
    }
    Ok(())
}

fn color(line: Line) -> RGBColor {
    match line {
        Line::Reference => BLACK,
        Line::Virtual | Line::TickTime => VIRTUAL,
        Line::Physical => PHYSICAL,
    }
}

fn shade() -> RGBAColor {
    BOUND.mix(0.13)
}

fn band_shade() -> RGBAColor {
    RGBColor(44, 160, 44).mix(0.18)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    fig: &Figure,
    (t0, t1): (f64, f64),
    marks: &[f64],
    bitmap: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let range = y_range(panel);
    let (lo, hi) = (range.lo, range.hi);
    let no_data = panel
        .series
        .iter()
        .all(|(_, ys)| ys.iter().all(|v| !v.is_finite()));
    let caption = if no_data {
        format!("{}  (no data)", panel.caption)
    } else if range.off.is_empty() {
        panel.caption.clone()
    } else {
        let vals: Vec<String> = range.off.iter().map(|v| short(*v)).collect();
        match fig.off_word {
            Some(word) => format!("{}  ({word} {} off-scale)", panel.caption, vals.join(", ")),
            None => format!("{}  (off-scale)", panel.caption),
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 17))
        .margin(8)
        .margin_right(16)
        .x_label_area_size(38)
        .y_label_area_size(72)
        .build_cartesian_2d(t0..t1, lo..hi)?;
    let y_digits = digits(hi - lo);
    let x_digits = digits(t1 - t0);
    let y_tick = move |v: &f64| tick(*v, y_digits);
    let x_tick = move |v: &f64| tick(*v, x_digits);
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .x_desc("time [s]")
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.08))
        .draw()?;
    if let Some((blo, bhi)) = panel.band {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(t0, blo.max(lo)), (t1, bhi.min(hi))],
            band_shade().filled(),
        )))?;
    }
    for &(a, b) in &panel.active {
        let (a, b) = (a.max(t0), b.min(t1));
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, lo), (b, hi)],
            shade().filled(),
        )))?;
    }
    for &t in marks {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(t, lo), (t, hi)],
            MARK.mix(0.7).stroke_width(2),
        )))?;
    }
    for &b in &range.shown {
        chart.draw_series(DashedLineSeries::new(
            vec![(t0, b), (t1, b)],
            8,
            5,
            fig.bound_color.stroke_width(2),
        ))?;
    }
    for (line, ys) in &panel.series {
        for seg in segments(&fig.times, ys) {
            for run in pixel_runs(&seg, bitmap, |p| chart.backend_coord(p)) {
                if *line == Line::Reference {
                    chart.draw_series(DashedLineSeries::new(run, 9, 5, BLACK.stroke_width(2)))?;
                } else {
                    chart.draw_series(LineSeries::new(run, color(*line).stroke_width(2)))?;
                }
            }
        }
    }
    Ok(())
}

/// A curve without the points that fall on the pixel of their predecessor (they change nothing
/// and make SVG files large), and, if `split` (the bitmap backend), cut where in pixels it turns
/// back on itself by more than 120°: plotters' rasterizer joins the segments of a wide line with
/// miters, which shoot far out of the panel at such turns (noisy velocities have many) and are
/// undefined for a segment of length zero.
pub(super) fn pixel_runs(
    seg: &[(f64, f64)],
    split: bool,
    pixel: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut px: Vec<(i32, i32)> = Vec::new();
    for p in seg {
        let q = pixel(p);
        if px.last() == Some(&q) {
            continue;
        }
        if let (true, &[.., a, b]) = (split, &px[..]) {
            // In f64: far off-panel points map to saturated i32 pixels.
            let d = |from: (i32, i32), to: (i32, i32)| {
                (
                    f64::from(to.0) - f64::from(from.0),
                    f64::from(to.1) - f64::from(from.1),
                )
            };
            let (u, v) = (d(a, b), d(b, q));
            if u.0 * v.0 + u.1 * v.1 < -0.5 * u.0.hypot(u.1) * v.0.hypot(v.1) {
                let last = run.last().copied();
                out.push(std::mem::take(&mut run));
                px.clear();
                if let Some(last) = last {
                    run.push(last);
                    px.push(b);
                }
            }
        }
        run.push(*p);
        px.push(q);
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Runs of finite points: a NaN (missing value) breaks the curve.
fn segments(times: &[f64], ys: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (&t, &y) in times.iter().zip(ys) {
        if t.is_finite() && y.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((t, y));
            }
        } else if out.last().is_some_and(|s| !s.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

pub(super) struct YRange {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// Bound lines within reach of the data, drawn.
    pub(super) shown: Vec<f64>,
    /// Finite bound lines far from the data, named in the caption instead.
    pub(super) off: Vec<f64>,
}

/// The y range of a panel: the data with a margin, widened to the bounds that lie within the
/// data's range expanded by 50 %; farther bounds are off-scale.
pub(super) fn y_range(panel: &Panel) -> YRange {
    let (mut lo, mut hi) = panel
        .series
        .iter()
        .flat_map(|(_, ys)| ys.iter().copied())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if panel.from_zero && lo.is_finite() {
        lo = lo.min(0.0);
    }
    let bounds: Vec<f64> = panel
        .bounds
        .iter()
        .copied()
        .filter(|b| b.is_finite())
        .collect();
    if !(lo.is_finite() && hi.is_finite()) {
        // No data: show the bounds if there are any.
        let (blo, bhi) = bounds
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        (lo, hi) = if blo.is_finite() {
            (blo, bhi)
        } else {
            (-1.0, 1.0)
        };
    }
    if hi - lo <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let pad = 0.1 * lo.abs().max(1e-3);
        (lo, hi) = (lo - pad, hi + pad);
    }
    let span = hi - lo;
    let (reach_lo, reach_hi) = (lo - 0.5 * span, hi + 0.5 * span);
    let (shown, off): (Vec<f64>, Vec<f64>) = bounds
        .into_iter()
        .partition(|b| (reach_lo..=reach_hi).contains(b));
    for &b in &shown {
        (lo, hi) = (lo.min(b), hi.max(b));
    }
    if let Some((blo, bhi)) = panel.band {
        (lo, hi) = (lo.min(blo), hi.max(bhi));
    }
    let span = hi - lo;
    let bottom = if panel.from_zero && lo >= 0.0 {
        lo
    } else {
        lo - 0.06 * span
    };
    YRange {
        lo: bottom,
        hi: hi + 0.06 * span,
        shown,
        off,
    }
}

/// Decimals for tick labels over a range: about two significant digits per step.
fn digits(range: f64) -> usize {
    if !(range.is_finite() && range > 0.0) {
        return 3;
    }
    (1.0 - (range / 10.0).log10().floor()).clamp(0.0, 12.0) as usize
}

fn tick(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

/// A number with four significant digits, for captions.
pub(super) fn short(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let d = (3 - a.log10().floor() as i32).max(0) as usize;
        tick(v, d)
    } else {
        format!("{v:.2e}")
    }
}
