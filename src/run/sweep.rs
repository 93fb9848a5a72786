//! `taskc run FILE --sweep A,B`: the priority between two tasks swept from `B > A` through every
//! soft level in both directions to `A > B`, one run per level, and the final errors of both
//! against the level — the compromise the generalized projector gives at each level.
//!
//! Level s ∈ [−1, 1]: for s > 0, `A ~ B : s` (`A[B][A] = s`, `A[A][B] = 0`); for s < 0, `B ~ A : −s`;
//! 0 is no priority between the two; ±1 the strict orders. Every other entry of the priority
//! matrix stays as the file writes it.

use std::path::Path;

use plotters::prelude::*;
use taskc_lang::ir::Program;

use super::summary::Summary;
use super::{Executed, Loaded, RunArgs, execute};

/// The priority lines of level `s` between `a` and `b`, as a user would write them.
fn describe(a: &str, b: &str, s: f64) -> String {
    if s >= 1.0 {
        format!("{a} > {b}")
    } else if s <= -1.0 {
        format!("{b} > {a}")
    } else if s > 0.0 {
        format!("{a} ~ {b} : {s:.2}")
    } else if s < 0.0 {
        format!("{b} ~ {a} : {:.2}", -s)
    } else {
        "none".to_string()
    }
}

/// The final virtual error of each unit group of `task` (e.g. m and rad of a pose task).
fn finals(summary: &Summary, task: &str) -> Vec<(f64, &'static str)> {
    summary
        .tasks
        .iter()
        .find(|t| t.name == task)
        .map(|t| {
            t.tracking
                .iter()
                .map(|g| (g.final_virtual, g.unit))
                .collect()
        })
        .unwrap_or_default()
}

/// One point of the sweep.
struct Point {
    level: f64,
    a: Vec<(f64, &'static str)>,
    b: Vec<(f64, &'static str)>,
}

/// Runs the sweep. `Ok(false)` when the spec or a level cannot run (printed).
pub(super) fn sweep(
    args: &RunArgs,
    program: &Program,
    loaded: &Loaded,
    pair: &str,
) -> Result<bool, String> {
    let names: Vec<&str> = pair.split(',').map(str::trim).collect();
    let index = |n: &str| program.tasks.iter().position(|t| t.name == n);
    let all = || {
        program
            .tasks
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (ia, ib) = match names.as_slice() {
        [a, b] if a != b => match (index(a), index(b)) {
            (Some(ia), Some(ib)) => (ia, ib),
            _ => {
                return Err(format!(
                    "--sweep {pair}: the spec's tasks are {}; name two of them, e.g. --sweep A,B",
                    all()
                ));
            }
        },
        _ => {
            return Err(format!(
                "--sweep {pair}: give two different tasks as A,B (the spec's tasks are {})",
                all()
            ));
        }
    };
    if args.log.is_some() {
        return Err("--sweep makes one run per level; it writes no --log".into());
    }
    let (a, b) = (names[0], names[1]);
    let n = args.levels as usize;
    let mut points = Vec::with_capacity(n);
    let mut stopped_any = None;
    for k in 0..n {
        let s = -1.0 + 2.0 * k as f64 / (n - 1) as f64;
        let s = if s.abs() < 1e-12 { 0.0 } else { s };
        let mut p = program.clone();
        p.priority.set(ib, ia, s.max(0.0));
        p.priority.set(ia, ib, (-s).max(0.0));
        let Some(Executed {
            summary, stopped, ..
        }) = execute(args, &p, loaded, None, None)?
        else {
            return Ok(false);
        };
        if let Some(why) = stopped {
            stopped_any = Some(format!("at level {}: {why}", describe(a, b, s)));
        }
        eprintln!(
            "taskc run --sweep: {:>14}  done ({} of {n})",
            describe(a, b, s),
            k + 1
        );
        points.push(Point {
            level: s,
            a: finals(&summary, a),
            b: finals(&summary, b),
        });
    }
    out!("{}", table(&args.file.display().to_string(), a, b, &points));
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        let stem = format!("sweep_{a}_{b}");
        for ext in ["png", "svg"] {
            let file = dir.join(format!("{stem}.{ext}"));
            draw(&file, &args.file.display().to_string(), a, b, &points)?;
        }
        eprintln!(
            "taskc run: wrote {stem}.png and {stem}.svg to {}",
            dir.display()
        );
    }
    match stopped_any {
        Some(why) => Err(format!("a run of the sweep stopped early {why}")),
        None => Ok(true),
    }
}

fn table(spec: &str, a: &str, b: &str, points: &[Point]) -> String {
    let mut out = format!("taskc run --sweep {a},{b}: {spec}, final virtual errors\n");
    out += &format!("  {:<18}", "priority");
    let head = |name: &str, groups: &[(f64, &str)]| {
        groups
            .iter()
            .map(|(_, u)| format!("{:>14}", format!("{name} [{u}]")))
            .collect::<String>()
    };
    if let Some(p) = points.first() {
        out += &head(a, &p.a);
        out += &head(b, &p.b);
    }
    out += "\n";
    for p in points {
        out += &format!("  {:<18}", describe(a, b, p.level));
        for (e, _) in p.a.iter().chain(&p.b) {
            out += &format!("{:>14.3e}", e);
        }
        out += "\n";
    }
    out
}

fn draw(file: &Path, spec: &str, a: &str, b: &str, points: &[Point]) -> Result<(), String> {
    let result = if file.extension().is_some_and(|e| e == "png") {
        chart(
            BitMapBackend::new(file, (900, 520)).into_drawing_area(),
            spec,
            a,
            b,
            points,
        )
    } else {
        chart(
            SVGBackend::new(file, (900, 520)).into_drawing_area(),
            spec,
            a,
            b,
            points,
        )
    };
    result.map_err(|e| {
        format!(
            "{}: cannot draw the plot: {e} (text needs a sans-serif font, e.g. Debian's \
             fonts-dejavu-core)",
            file.display()
        )
    })
}

/// One curve: its legend label, colour and (level, error) points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

fn chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    spec: &str,
    a: &str,
    b: &str,
    points: &[Point],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    // Every unit group of a and b, as (label, colour, values).
    let mut series: Vec<Series> = Vec::new();
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
    ];
    let side = |p: &Point, first: bool| if first { p.a.clone() } else { p.b.clone() };
    for (name, first) in [(a, true), (b, false)] {
        let groups = points.first().map_or_else(Vec::new, |p| side(p, first));
        for (g, (_, unit)) in groups.iter().enumerate() {
            let values = points
                .iter()
                .map(|p| (p.level, side(p, first).get(g).map_or(0.0, |x| x.0)))
                .collect();
            let colour = colours[series.len() % colours.len()];
            series.push((format!("{name} [{unit}]"), colour, values));
        }
    }
    let top = series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1))
        .fold(0.0_f64, f64::max)
        .max(1e-9)
        * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("final errors of {a} and {b} against their priority ({spec})"),
            ("sans-serif", 20),
        )
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(72)
        .build_cartesian_2d(-1.05..1.05, 0.0..top)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(format!(
            "←  {b} above {a} (−1: {b} > {a})        level        {a} above {b} (1: {a} > {b})  →"
        ))
        .y_desc("final virtual error")
        .x_label_formatter(&|x: &f64| format!("{:.1}", if x.abs() < 1e-9 { 0.0 } else { *x }))
        .draw()
        .map_err(e)?;
    for (label, colour, values) in &series {
        let c = *colour;
        chart
            .draw_series(LineSeries::new(values.clone(), c.stroke_width(2)))
            .map_err(e)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(
                values
                    .iter()
                    .map(|&(x, y)| Circle::new((x, y), 4, c.filled())),
            )
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperMiddle)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)
}
