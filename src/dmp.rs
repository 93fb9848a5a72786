//! `taskc dmp fit` and `taskc dmp show`: teach a DMP from a demonstration in a CSV file, and
//! inspect or plot a DMP library file (format: `taskc_runtime::dmp::library`).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use plotters::coord::Shift;
use plotters::prelude::*;
use taskc_runtime::dmp::library::{
    self, Demonstration, DmpFile, FitRecord, Kind, Primitive, Taught, Training,
};
use taskc_runtime::dmp::{FitError, FitOptions, Sample, Scaling};
use taskc_runtime::quat;

/// Arguments of `taskc dmp`.
#[derive(Debug, Args)]
pub struct DmpArgs {
    #[command(subcommand)]
    command: DmpCommand,
}

#[derive(Debug, Subcommand)]
enum DmpCommand {
    /// Fit a DMP to a demonstration in a CSV file and write it as a DMP library file.
    Fit(FitArgs),
    /// Print a summary of a DMP library file and optionally plot its reference.
    Show(ShowArgs),
}

/// Arguments of `taskc dmp fit`.
#[derive(Debug, Args)]
struct FitArgs {
    /// The demonstration: a CSV file with a header row and one sample per row.
    #[arg(value_name = "DEMO.csv")]
    demo: PathBuf,

    /// The DMP library file to write (written atomically).
    #[arg(short, long, value_name = "NAME.dmp.json")]
    output: PathBuf,

    /// Number of Gaussian kernels N.
    #[arg(long, default_value_t = 30)]
    kernels: usize,

    /// Kernel width scale (1 = thesis Eq. 2.16; 1.5–2 fits smoother).
    #[arg(long, default_value_t = 1.5)]
    width: f64,

    /// Position columns to fit, comma-separated (default: every column but the time and
    /// orientation columns; `--columns ''` for none).
    #[arg(long, value_delimiter = ',', value_name = "a,b,c")]
    columns: Option<Vec<String>>,

    /// Four columns holding a unit quaternion w,x,y,z: fits a quaternion DMP, or a pose DMP
    /// when there are also (exactly 3) position columns.
    #[arg(long, value_delimiter = ',', value_name = "qw,qx,qy,qz")]
    orientation: Option<Vec<String>>,

    /// The time column, in seconds (default: `time`, or else `t`).
    #[arg(long, value_name = "COLUMN")]
    time: Option<String>,
}

/// Arguments of `taskc dmp show`.
#[derive(Debug, Args)]
struct ShowArgs {
    /// The DMP library file.
    #[arg(value_name = "FILE")]
    file: PathBuf,

    /// Draw the reference over the demonstrated duration into a PNG or SVG file (by extension).
    #[arg(long, value_name = "OUT.png|OUT.svg")]
    plot: Option<PathBuf>,

    /// Number of points per curve in the plot.
    #[arg(long, default_value_t = 500)]
    samples: usize,
}

/// Runs `taskc dmp …`.
pub fn run(args: &DmpArgs) -> Result<(), String> {
    match &args.command {
        DmpCommand::Fit(a) => fit(a),
        DmpCommand::Show(a) => show(a),
    }
}

// ---------------------------------------------------------------------------------------------
// fit

/// The CSV demonstration, as numbers, with the line of each sample.
struct Table {
    /// Header names.
    headers: Vec<String>,
    /// Rows of fields, trimmed.
    rows: Vec<csv::StringRecord>,
    /// The 1-based line of each row.
    lines: Vec<u64>,
}

fn read_table(path: &Path) -> Result<Table, String> {
    let shown = path.display();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| {
            format!(
                "{shown}: cannot read the demonstration: {}",
                csv_message(&e)
            )
        })?;
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| format!("{shown}: line 1: {}", csv_message(&e)))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.iter().all(String::is_empty) {
        return Err(format!(
            "{shown}: line 1: no header row (the first line must name the columns)"
        ));
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e
                .position()
                .map_or(String::new(), |p| format!("line {}: ", p.line()));
            format!("{shown}: {line}{}", csv_message(&e))
        })?;
        lines.push(record.position().map_or(0, csv::Position::line));
        rows.push(record);
    }
    Ok(Table {
        headers,
        rows,
        lines,
    })
}

/// A csv error without its own position prefix.
fn csv_message(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("{len} fields, but the header has {expected_len}"),
        csv::ErrorKind::Io(io) => io.to_string(),
        csv::ErrorKind::Utf8 { err, .. } => format!("not UTF-8 text: {err}"),
        _ => e.to_string(),
    }
}

impl Table {
    fn column(&self, path: &Path, name: &str, what: &str) -> Result<usize, String> {
        self.headers.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "{}: line 1: no {what} column `{name}` (the columns are {})",
                path.display(),
                self.headers.join(", ")
            )
        })
    }

    /// The number at row `r`, column `c`, or an error naming the line and column.
    fn number(&self, path: &Path, r: usize, c: usize) -> Result<f64, String> {
        let field = self.rows[r].get(c).unwrap_or("");
        let at = || {
            format!(
                "{}: line {}, column {} (`{}`)",
                path.display(),
                self.lines[r],
                c + 1,
                self.headers[c]
            )
        };
        match field.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(format!("{}: `{field}` is not a finite number", at())),
            Err(_) if field.is_empty() => {
                Err(format!("{}: the field is empty, not a number", at()))
            }
            Err(_) => Err(format!("{}: `{field}` is not a number", at())),
        }
    }
}

/// Position and orientation column indices, and the time column.
struct Columns {
    time: usize,
    position: Vec<usize>,
    orientation: Option<[usize; 4]>,
}

fn pick_columns(path: &Path, table: &Table, args: &FitArgs) -> Result<Columns, String> {
    let shown = path.display();
    let time = match &args.time {
        Some(name) => table.column(path, name, "time")?,
        None => table
            .headers
            .iter()
            .position(|h| h == "time")
            .or_else(|| table.headers.iter().position(|h| h == "t"))
            .ok_or_else(|| {
                format!(
                    "{shown}: line 1: no time column `time` or `t` (the columns are {}); \
                     name it with --time",
                    table.headers.join(", ")
                )
            })?,
    };
    let orientation = match &args.orientation {
        Some(names) => {
            if names.len() != 4 {
                return Err(format!(
                    "--orientation needs four columns w,x,y,z of a unit quaternion, got {} ({})",
                    names.len(),
                    names.join(",")
                ));
            }
            let mut idx = [0; 4];
            for (slot, name) in idx.iter_mut().zip(names) {
                *slot = table.column(path, name, "orientation")?;
            }
            Some(idx)
        }
        None => None,
    };
    let position: Vec<usize> = match &args.columns {
        Some(names) => names
            .iter()
            .filter(|n| !n.is_empty())
            .map(|name| table.column(path, name, "position"))
            .collect::<Result<_, _>>()?,
        None => (0..table.headers.len())
            .filter(|c| *c != time && !orientation.is_some_and(|o| o.contains(c)))
            .collect(),
    };
    if position.contains(&time) {
        return Err(format!(
            "{shown}: the time column `{}` cannot also be a position column",
            table.headers[time]
        ));
    }
    if position.is_empty() && orientation.is_none() {
        return Err(format!(
            "{shown}: no value columns to fit besides the time column `{}`",
            table.headers[time]
        ));
    }
    if orientation.is_some() && !position.is_empty() && position.len() != 3 {
        let names: Vec<&str> = position
            .iter()
            .map(|c| table.headers[*c].as_str())
            .collect();
        return Err(format!(
            "{shown}: a pose DMP needs exactly 3 position columns besides the orientation, got {} \
             ({}); pick them with --columns x,y,z, or --columns '' for an orientation only",
            position.len(),
            names.join(", ")
        ));
    }
    Ok(Columns {
        time,
        position,
        orientation,
    })
}

/// A unit quaternion's norm may be off by this much in a CSV (it is normalized).
const CSV_NORM_TOLERANCE: f64 = 1e-2;

fn fit(args: &FitArgs) -> Result<(), String> {
    let path = args.demo.as_path();
    let shown = path.display();
    let table = read_table(path)?;
    let cols = pick_columns(path, &table, args)?;
    let n = table.rows.len();
    let mut times = Vec::with_capacity(n);
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(n);
    let mut orientations = Vec::with_capacity(n);
    for r in 0..n {
        times.push(table.number(path, r, cols.time)?);
        let row = cols
            .position
            .iter()
            .map(|c| table.number(path, r, *c))
            .collect::<Result<Vec<f64>, String>>()?;
        values.push(row);
        if let Some(o) = cols.orientation {
            let mut q = [0.0; 4];
            for (v, c) in q.iter_mut().zip(o) {
                *v = table.number(path, r, c)?;
            }
            let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > CSV_NORM_TOLERANCE {
                let names: Vec<&str> = o.iter().map(|c| table.headers[*c].as_str()).collect();
                return Err(format!(
                    "{shown}: line {}, columns {} (`{}`): the quaternion has norm {norm:.4}; the \
                     orientation columns must hold a unit quaternion w,x,y,z",
                    table.lines[r],
                    o.iter()
                        .map(|c| (c + 1).to_string())
                        .collect::<Vec<_>>()
                        .join(","),
                    names.join("`, `")
                ));
            }
            orientations.push(quat::from_wxyz(q));
        }
    }
    let positions3: Vec<[f64; 3]> = if cols.orientation.is_some() && cols.position.len() == 3 {
        values.iter().map(|v| [v[0], v[1], v[2]]).collect()
    } else {
        Vec::new()
    };
    let demo = match (cols.position.is_empty(), cols.orientation.is_some()) {
        (false, false) => Demonstration::Position {
            times: &times,
            values: &values,
        },
        (true, _) => Demonstration::Quaternion {
            times: &times,
            orientations: &orientations,
        },
        (false, true) => Demonstration::Pose {
            times: &times,
            positions: &positions3,
            orientations: &orientations,
        },
    };
    let options = FitOptions {
        kernels: args.kernels,
        width_scale: args.width,
        ..FitOptions::default()
    };
    let taught =
        library::fit(&demo, options).map_err(|e| fit_error_message(path, &table, &cols, &e))?;
    let rms = taught.rms_error(&demo);

    let mut columns: Vec<String> = cols
        .position
        .iter()
        .map(|c| table.headers[*c].clone())
        .collect();
    if let Some(o) = cols.orientation {
        columns.extend(o.iter().map(|c| table.headers[*c].clone()));
    }
    let training = Training {
        source: Some(shown.to_string()),
        date: Some(library::now_rfc3339()),
        samples: Some(n),
        columns: columns.clone(),
        rms_error: rms.clone(),
        fit_options: Some(FitRecord::from(options)),
    };
    let file = DmpFile::from_taught(&taught, training);
    library::save(&args.output, &file).map_err(|e| e.to_string())?;

    let primitive = taught.primitive();
    println!(
        "fitted {shown}: {} DMP, {}, {n} samples, τ = {} s, {} kernels (width scale {})",
        primitive.kind(),
        dof_text(primitive),
        num(primitive.tau()),
        primitive.kernels().len(),
        num(primitive.kernels().width_scale()),
    );
    println!("RMS fit error per DoF (absolute, and % of the DoF's demonstrated range):");
    let names = dof_names(primitive, &columns);
    print_errors("  ", &names, &rms, taught.range(), primitive);
    println!("wrote {}", args.output.display());
    Ok(())
}

/// A fit error with the CSV line and column instead of the sample index.
fn fit_error_message(path: &Path, table: &Table, cols: &Columns, e: &FitError) -> String {
    let shown = path.display();
    let line = |i: usize| table.lines.get(i).copied().unwrap_or(0);
    match e {
        FitError::TimeNotIncreasing {
            index,
            previous,
            time,
        } => format!(
            "{shown}: line {}, column {} (`{}`): time does not increase: {} s on line {}, then {} s",
            line(*index),
            cols.time + 1,
            table.headers[cols.time],
            num(*previous),
            line(index.saturating_sub(1)),
            num(*time)
        ),
        FitError::NotFinite { index, value, .. } => {
            format!(
                "{shown}: line {}: a value is {value}, not a finite number",
                line(*index)
            )
        }
        FitError::BadKernels { n, width_scale } => format!(
            "--kernels {n} --width {width_scale}: need at least 2 kernels and a positive width"
        ),
        other => format!("{shown}: {other}"),
    }
}

/// "N DoF" and what they are.
fn dof_text(p: &Primitive) -> String {
    match p {
        Primitive::Position(d) => format!("{} DoF", d.dof()),
        Primitive::Quaternion(_) => "3 DoF (η = log(Q·Q₀⁻¹))".to_string(),
        Primitive::Pose { .. } => "6 DoF (3 position + 3 orientation)".to_string(),
    }
}

/// The DoF count and their names.
fn dof_detail(p: &Primitive, names: &[String]) -> String {
    match p {
        Primitive::Position(d) => format!("{} ({})", d.dof(), names.join(", ")),
        Primitive::Quaternion(_) => "3 (η = log(Q·Q₀⁻¹))".to_string(),
        Primitive::Pose { .. } => format!(
            "6 (position {}, orientation η = log(Q·Q₀⁻¹))",
            names[..3].join(", ")
        ),
    }
}

/// Names of the DoF: position columns, then η's components.
fn dof_names(p: &Primitive, columns: &[String]) -> Vec<String> {
    let pos = p.position().map_or(0, |d| d.dof());
    // The columns name the position DoF, then the quaternion's four coefficients.
    let expected = pos + if p.orientation().is_some() { 4 } else { 0 };
    let mut names: Vec<String> = (0..pos)
        .map(|d| {
            columns
                .get(d)
                .filter(|_| columns.len() == expected)
                .cloned()
                .unwrap_or_else(|| format!("DoF {}", d + 1))
        })
        .collect();
    if p.orientation().is_some() {
        names.extend(["η_x", "η_y", "η_z"].map(String::from));
    }
    names
}

fn print_errors(indent: &str, names: &[String], rms: &[f64], range: &[f64], p: &Primitive) {
    let pos = p.position().map_or(0, |d| d.dof());
    let width = names.iter().map(|n| n.chars().count()).max().unwrap_or(0);
    for (d, name) in names.iter().enumerate() {
        let (Some(e), Some(r)) = (rms.get(d), range.get(d)) else {
            continue;
        };
        let unit = if d >= pos { " rad" } else { "" };
        let pad = width - name.chars().count();
        let share = if *r > 0.0 {
            format!("{:.4} % of range {}{unit}", 100.0 * e / r, num(*r))
        } else {
            "constant in the demonstration".to_string()
        };
        println!("{indent}{name}{:pad$}  {}{unit}  ({share})", "", sci(*e));
    }
}

/// A number, compactly: up to 6 significant digits, scientific when very small or large.
fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// A number in scientific notation with 4 significant digits (0 as `0`).
fn sci(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// A tick label with `digits` decimals, trailing zeros trimmed, never `-0`.
fn tick(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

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

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")
    )
}

// ---------------------------------------------------------------------------------------------
// show

fn show(args: &ShowArgs) -> Result<(), String> {
    let path = args.file.as_path();
    if let Some(out) = &args.plot {
        plot_format(out)?;
        if args.samples < 2 {
            return Err(format!(
                "--samples {}: need at least 2 points",
                args.samples
            ));
        }
    }
    let (file, taught) = library::load_taught(path).map_err(|e| e.to_string())?;
    let primitive = taught.primitive();
    let training = file.training.clone().unwrap_or_default();
    let names = dof_names(primitive, &training.columns);

    println!(
        "{}: {} version {}, {} DMP",
        path.display(),
        file.format,
        file.version,
        file.kind
    );
    println!("  DoF        {}", dof_detail(primitive, &names));
    println!("  τ          {} s (demonstrated duration)", num(file.tau));
    println!(
        "  kernels    {}, width scale {}",
        file.kernels.count,
        num(file.kernels.width_scale)
    );
    if let Some(d) = primitive.position() {
        let named = |v: &[f64]| {
            v.iter()
                .zip(&names)
                .map(|(x, n)| format!("{n} {}", num(*x)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!("  start      {}", named(d.demo_start()));
        println!("  goal       {}", named(d.demo_goal()));
        let scaling: Vec<String> = d
            .scaling()
            .iter()
            .zip(&names)
            .map(|(s, n)| match s {
                Scaling::Spatial => format!("{n} spatial"),
                Scaling::Unscaled => format!("{n} unscaled (start ≈ goal)"),
            })
            .collect();
        println!("  scaling    {}", scaling.join(", "));
    }
    if let Some(q) = primitive.orientation() {
        let (start, goal) = q.demo_ends();
        println!("  Q start    {} [w, x, y, z]", list(&quat::to_wxyz(&start)));
        println!("  Q goal     {} [w, x, y, z]", list(&quat::to_wxyz(&goal)));
        println!(
            "  rotation   {} rad ({}°) from start to goal",
            num(start.angle_to(&goal)),
            num(start.angle_to(&goal).to_degrees())
        );
    }
    let mut trained = Vec::new();
    if let Some(s) = &training.source {
        trained.push(format!("from {s}"));
    }
    if let Some(d) = &training.date {
        trained.push(format!("on {d}"));
    }
    if let Some(n) = training.samples {
        trained.push(format!("{n} samples"));
    }
    if !training.columns.is_empty() {
        trained.push(format!("columns {}", training.columns.join(", ")));
    }
    if let Some(o) = training.fit_options {
        trained.push(format!(
            "fit with {} kernels, width scale {}, regularization {:e}",
            o.kernels,
            num(o.width_scale),
            o.regularization
        ));
    }
    if trained.is_empty() {
        println!("  training   (no record)");
    } else {
        println!("  training   {}", trained.join("; "));
    }
    if training.rms_error.len() == primitive.dof() {
        println!("  RMS fit error per DoF:");
        print_errors(
            "    ",
            &names,
            &training.rms_error,
            taught.range(),
            primitive,
        );
    }
    if let Some(out) = &args.plot {
        plot(out, path, &taught, &names, args.samples)?;
        println!("plotted {}", out.display());
    }
    Ok(())
}

/// One panel of the plot: a quantity per DoF over time.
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
enum PlotFormat {
    Png,
    Svg,
}

/// The format of a plot file, by its extension.
fn plot_format(out: &Path) -> Result<PlotFormat, String> {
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

fn plot(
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
