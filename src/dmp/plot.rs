//! `taskc dmp show --plot`: the primitive's reference drawn with plotters, as PNG or SVG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::*;

/// Line colours (Tableau 10): strong enough on white.
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

struct Panel {
    caption: String,
    y_label: String,
    series: Vec<(String, Vec<f64>)>,
}

fn panels(taught: &Taught, names: &[String], times: &[f64]) -> Vec<Panel> {
    let p = taught.primitive();
    let tau = p.tau();
    let xd = 1.0 / tau;
    let mut out = Vec::new();
    if let Some(d) = p.position() {
        let mut d = d.clone();
        let dof = d.dof();
        let mut s = Sample::zeros(dof);
        let (mut y, mut yd) = (vec![Vec::new(); dof], vec![Vec::new(); dof]);
        for t in times {
            d.eval(t / tau, xd, 0.0, &mut s);
            for k in 0..dof {
                y[k].push(s.y[k]);
                yd[k].push(s.yd[k]);
            }
        }
        let (unit, rate) = if p.kind() == Kind::Pose {
            ("[m]", "[m/s]")
        } else {
            ("[demo units]", "[demo units/s]")
        };
        out.push(Panel {
            caption: "position y".into(),
            y_label: format!("y {unit}"),
            series: names.iter().cloned().zip(y).collect(),
        });
        out.push(Panel {
            caption: "velocity dy/dt".into(),
            y_label: format!("dy/dt {rate}"),
            series: names.iter().cloned().zip(yd).collect(),
        });
    }
    if let Some(q) = p.orientation() {
        let mut q = q.clone();
        let (mut e, mut ed) = (vec![Vec::new(); 3], vec![Vec::new(); 3]);
        for t in times {
            let s = q.eval(t / tau, xd, 0.0);
            for k in 0..3 {
                e[k].push(s.eta[k]);
                ed[k].push(s.eta_dot[k]);
            }
        }
        let eta_names = names.iter().skip(p.dof() - 3).cloned();
        out.push(Panel {
            caption: "orientation η = log(Q·Q₀⁻¹)".into(),
            y_label: "η [rad]".into(),
            series: eta_names.clone().zip(e).collect(),
        });
        out.push(Panel {
            caption: "orientation rate dη/dt".into(),
            y_label: "dη/dt [rad/s]".into(),
            series: eta_names.zip(ed).collect(),
        });
    }
    out
}

/// The image formats of `--plot`.
pub(super) enum PlotFormat {
    Png,
    Svg,
}

/// The format of a plot file, by its extension.
pub(super) fn plot_format(out: &Path) -> Result<PlotFormat, String> {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => Ok(PlotFormat::Png),
        Some("svg") => Ok(PlotFormat::Svg),
        _ => Err(format!(
            "--plot {}: the file must end in .png or .svg",
            out.display()
        )),
    }
}

pub(super) fn plot(
    out: &Path,
    file: &Path,
    taught: &Taught,
    names: &[String],
    samples: usize,
) -> Result<(), String> {
    if samples < 2 {
        return Err(format!("--samples {samples}: need at least 2 points"));
    }
    let p = taught.primitive();
    let tau = p.tau();
    let times: Vec<f64> = (0..samples)
        .map(|k| tau * k as f64 / (samples - 1) as f64)
        .collect();
    let panels = panels(taught, names, &times);
    let title = format!(
        "{}: {} DMP, τ = {} s, {} kernels",
        file.file_name().map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        ),
        p.kind(),
        num(tau),
        p.kernels().len()
    );
    let size = (1100, 60 + 320 * panels.len() as u32);
    let result = match plot_format(out)? {
        PlotFormat::Png => draw(
            BitMapBackend::new(out, size).into_drawing_area(),
            &title,
            &times,
            &panels,
        )
        .map_err(|e| e.to_string()),
        PlotFormat::Svg => draw(
            SVGBackend::new(out, size).into_drawing_area(),
            &title,
            &times,
            &panels,
        )
        .map_err(|e| e.to_string()),
    };
    result.map_err(|e| {
        format!(
            "{}: cannot draw the plot: {e} (text needs a sans-serif font, e.g. Debian's \
             fonts-dejavu-core)",
            out.display()
        )
    })
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    times: &[f64],
    panels: &[Panel],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let body = root.titled(title, ("sans-serif", 28))?;
    let tau = times.last().copied().unwrap_or(1.0);
    for (area, panel) in body.split_evenly((panels.len(), 1)).iter().zip(panels) {
        let (w, _) = area.dim_in_pixel();
        let (chart_area, legend_area) = area.split_horizontally(w.saturating_sub(150));
        let (lo, hi) = bounds(panel);
        let mut chart = ChartBuilder::on(&chart_area)
            .caption(&panel.caption, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..tau, lo..hi)?;
        let digits = (1.0 - ((hi - lo) / 10.0).log10().floor()).clamp(0.0, 12.0) as usize;
        let y_tick = move |v: &f64| tick(*v, digits);
        chart
            .configure_mesh()
            .y_label_formatter(&y_tick)
            .x_desc("time [s]")
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()?;
        for (i, (_, ys)) in panel.series.iter().enumerate() {
            chart.draw_series(LineSeries::new(
                times.iter().copied().zip(ys.iter().copied()),
                color(i).stroke_width(2),
            ))?;
        }
        // The legend beside the chart, so that it never hides a curve.
        for (i, (name, _)) in panel.series.iter().enumerate() {
            let y = 50 + 26 * i as i32;
            let style = color(i).stroke_width(3);
            legend_area.draw(&PathElement::new(vec![(10, y), (40, y)], style))?;
            legend_area.draw(&Text::new(
                name.clone(),
                (48, y - 9),
                ("sans-serif", 17).into_font().color(&BLACK),
            ))?;
        }
    }
    root.present()
}

/// y bounds of a panel with a margin; a flat panel gets a visible band.
fn bounds(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|(_, ys)| ys.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let pad = 0.1 * lo.abs().max(1e-3);
        return (lo - pad, hi + pad);
    }
    (lo - 0.06 * span, hi + 0.06 * span)
}
