//! `taskc dmp fit` and `taskc dmp show`: teach a DMP from a demonstration in a CSV file, and
//! inspect or plot a DMP library file (format: `taskc_runtime::dmp::library`).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use taskc_runtime::dmp::library::{
    self, Demonstration, DmpFile, FitRecord, Kind, Primitive, Taught, Training,
};
use taskc_runtime::dmp::{FitError, FitOptions, Sample, Scaling};
use taskc_runtime::files;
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

    /// The DMP library file to write (written atomically). It may not be the demonstration, nor,
    /// without --force, a symbolic link, a device or a FIFO.
    #[arg(short, long, value_name = "NAME.dmp.json")]
    output: PathBuf,

    /// Let --output replace a symbolic link (the link itself is replaced by the new file) or
    /// another file that is not a regular file.
    #[arg(long)]
    force: bool,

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
    let bytes = files::read_bytes(path, files::MAX_DEMO_BYTES, "a demonstration")
        .map_err(|e| format!("{shown}: cannot read the demonstration: {e}"))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(bytes.as_slice());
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
    files::check_output(&args.output, &[path], args.force, "the DMP file")?;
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
    outln!(
        "fitted {shown}: {} DMP, {}, {n} samples, τ = {} s, {} kernels (width scale {})",
        primitive.kind(),
        dof_text(primitive),
        num(primitive.tau()),
        primitive.kernels().len(),
        num(primitive.kernels().width_scale()),
    );
    outln!("RMS fit error per DoF (absolute, and % of the DoF's demonstrated range):");
    let names = dof_names(primitive, &columns);
    print_errors("  ", &names, &rms, taught.range(), primitive);
    outln!("wrote {}", args.output.display());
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
        outln!("{indent}{name}{:pad$}  {}{unit}  ({share})", "", sci(*e));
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
        files::check_output(out, &[path], false, "the plot")?;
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

    outln!(
        "{}: {} version {}, {} DMP",
        path.display(),
        file.format,
        file.version,
        file.kind
    );
    outln!("  DoF        {}", dof_detail(primitive, &names));
    outln!("  τ          {} s (demonstrated duration)", num(file.tau));
    outln!(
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
        outln!("  start      {}", named(d.demo_start()));
        outln!("  goal       {}", named(d.demo_goal()));
        let scaling: Vec<String> = d
            .scaling()
            .iter()
            .zip(&names)
            .map(|(s, n)| match s {
                Scaling::Spatial => format!("{n} spatial"),
                Scaling::Unscaled => format!("{n} unscaled (start ≈ goal)"),
            })
            .collect();
        outln!("  scaling    {}", scaling.join(", "));
    }
    if let Some(q) = primitive.orientation() {
        let (start, goal) = q.demo_ends();
        outln!("  Q start    {} [w, x, y, z]", list(&quat::to_wxyz(&start)));
        outln!("  Q goal     {} [w, x, y, z]", list(&quat::to_wxyz(&goal)));
        outln!(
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
        outln!("  training   (no record)");
    } else {
        outln!("  training   {}", trained.join("; "));
    }
    if training.rms_error.len() == primitive.dof() {
        outln!("  RMS fit error per DoF:");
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
        outln!("plotted {}", out.display());
    }
    Ok(())
}

/// One panel of the plot: a quantity per DoF over time.
mod plot;
use plot::{plot, plot_format};
