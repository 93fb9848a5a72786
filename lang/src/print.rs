//! The IR as stable, human-readable text (`taskc compile --emit ir`, the golden IR files).
//!
//! The same program gives the same bytes on every run and machine: no hash-map order, no
//! addresses, and every float goes through [`num`]. The layout:
//!
//! ```text
//! robot tiago (n = 8 DoF)
//!   joints  q0 torso_lift_joint, q1 arm_1_joint, …
//!
//! dmps (1)
//!   [0] grasp from "demos/grasp.dmp.json"
//!
//! tasks (2), in hierarchy order
//!
//! task [0] reach
//!   kind        cartesian.pose
//!   frame       ee
//!   axes        world.xy, frame.rz
//!   dimension   m = 3
//!   F (6×3)
//!              x    y    rz
//!     linear   e_x  e_y  0
//!     angular  0    0    R_ee·e_z
//!   …
//! ```
//!
//! - Tasks are listed in hierarchy order: a task comes after every task above it (an entry
//!   A\[i\]\[j\] > 0, j ≠ i, puts j above i), ties in declaration order; `[i]` is the task's
//!   index in the IR (declaration order), which the priority matrix uses too.
//! - The selection matrix F of a Cartesian task is 6×m: one column per selected axis, its top
//!   three rows (linear) and bottom three (angular) written as 3-vectors, `e_x` a unit vector of
//!   the world frame and `R_ee·e_x` the same axis of the task's frame `ee`; `0` is the zero
//!   3-vector. A joint task's F is n×m with 0/1 entries: rows the robot's joints, columns the
//!   selected joints.
//! - Every value is in SI (m, rad, s, Hz; gains D in 1/s and K in 1/s²).

use std::fmt::Write as _;

use crate::RobotProfile;
use crate::expr::ir_text;
use crate::ir::{
    Axes, AxisBlock, Bound, DmpPart, Expressed, FnBody, Program, Source, Task, TaskKind,
};

pub use crate::num::num;

/// `[a, b, c]` through [`num`].
fn list(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| num(*v)).collect();
    format!("[{}]", parts.join(", "))
}

fn expressed_name(e: Expressed) -> &'static str {
    match e {
        Expressed::World => "world",
        Expressed::Frame => "frame",
    }
}

/// A name from a list by index, or `#i` when the index is out of range.
fn name_at(names: &[String], i: usize) -> String {
    names.get(i).cloned().unwrap_or_else(|| format!("#{i}"))
}

/// One selected axis: its label and its column of F.
struct Column {
    label: String,
    /// The rows of the column as text (2 blocks for Cartesian, n entries for joints).
    rows: Vec<String>,
}

const XYZ: [&str; 3] = ["x", "y", "z"];

/// The selected axes of a task as columns of F.
fn columns(task: &Task, robot: &RobotProfile) -> Vec<Column> {
    let frame = task
        .frame
        .map_or_else(|| "frame".to_string(), |f| name_at(&robot.frames, f));
    match &task.axes {
        Axes::Cartesian { linear, angular } => {
            let mut cols = Vec::new();
            let mut block = |b: &AxisBlock, angular: bool| {
                for (k, axis) in XYZ.iter().enumerate() {
                    if !b.select.get(k).copied().unwrap_or(false) {
                        continue;
                    }
                    let e = match b.expressed {
                        Expressed::World => format!("e_{axis}"),
                        Expressed::Frame => format!("R_{frame}·e_{axis}"),
                    };
                    let (lin, ang) = if angular {
                        ("0".to_string(), e)
                    } else {
                        (e, "0".to_string())
                    };
                    let label = if angular {
                        format!("r{axis}")
                    } else {
                        (*axis).to_string()
                    };
                    cols.push(Column {
                        label,
                        rows: vec![lin, ang],
                    });
                }
            };
            block(linear, false);
            block(angular, true);
            cols
        }
        Axes::Joints(js) => js
            .iter()
            .map(|j| Column {
                label: format!("q{j}"),
                rows: (0..robot.dof())
                    .map(|r| if r == *j { "1" } else { "0" }.to_string())
                    .collect(),
            })
            .collect(),
    }
}

/// Writes a table: a header row of column labels, then labelled rows; every column padded to
/// its widest cell.
fn table(
    out: &mut String,
    indent: &str,
    corner: &str,
    header: &[String],
    rows: &[(String, Vec<String>)],
) {
    let label_w = rows
        .iter()
        .map(|(l, _)| l.chars().count())
        .chain([corner.chars().count()])
        .max()
        .unwrap_or(0);
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .filter_map(|(_, cells)| cells.get(c))
                .chain(header.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |label: &str, cells: &[String]| {
        let mut s = format!(
            "{indent}{label}{}",
            " ".repeat(label_w - label.chars().count())
        );
        for (c, w) in widths.iter().enumerate() {
            let cell = cells.get(c).map_or("", String::as_str);
            let _ = write!(s, "  {cell}{}", " ".repeat(w - cell.chars().count()));
        }
        s.trim_end().to_string()
    };
    let _ = writeln!(out, "{}", line(corner, header));
    for (label, cells) in rows {
        let _ = writeln!(out, "{}", line(label, cells));
    }
}

/// The axes as written: `world.xyz, frame.rz` or `joints[a, b]`.
fn axes_text(axes: &Axes, robot: &RobotProfile) -> String {
    match axes {
        Axes::Cartesian { linear, angular } => {
            let mut parts = Vec::new();
            for (b, prefix) in [(linear, ""), (angular, "r")] {
                if b.count() == 0 {
                    continue;
                }
                let letters: String = XYZ
                    .iter()
                    .zip(b.select)
                    .filter(|(_, s)| *s)
                    .map(|(a, _)| format!("{prefix}{a}"))
                    .collect();
                parts.push(format!("{}.{letters}", expressed_name(b.expressed)));
            }
            if parts.is_empty() {
                "none".to_string()
            } else {
                parts.join(", ")
            }
        }
        Axes::Joints(js) => {
            let names: Vec<String> = js.iter().map(|j| name_at(&robot.joints, *j)).collect();
            format!("joints[{}]", names.join(", "))
        }
    }
}

fn part_text(part: DmpPart) -> &'static str {
    match part {
        DmpPart::All => "",
        DmpPart::Position => ".position",
        DmpPart::Orientation => ".orientation",
    }
}

/// A source as text, values in SI.
fn source_text(source: &Source, program: &Program) -> String {
    let dmp_name = |i: usize| {
        program
            .dmps
            .get(i)
            .map_or_else(|| format!("#{i}"), |d| d.name.clone())
    };
    match source {
        Source::Zero => "zero".to_string(),
        Source::Init => "init".to_string(),
        Source::FtSensor(a) => match a.level {
            crate::ir::AdmittanceLevel::Velocity => format!(
                "ft_sensor(level: velocity, deadband: {} N {} N·m, admittance: {} m/(N·s) {} rad/(N·m·s))",
                num(a.deadband[0]),
                num(a.deadband[1]),
                num(a.admittance[0]),
                num(a.admittance[1])
            ),
            crate::ir::AdmittanceLevel::Acceleration => format!(
                "ft_sensor(level: acceleration, deadband: {} N {} N·m, inertia: {} kg {} kg·m², damping: {} N·s/m {} N·m·s/rad)",
                num(a.deadband[0]),
                num(a.deadband[1]),
                num(a.inertia[0]),
                num(a.inertia[1]),
                num(a.damping[0]),
                num(a.damping[1])
            ),
        },
        Source::Constant(v) => format!("constant {}", list(v)),
        Source::Dmp {
            dmp, part, goal, ..
        } => format!(
            "dmp({}{}{})",
            dmp_name(*dmp),
            part_text(*part),
            goal_text(goal.as_ref())
        ),
        Source::DmpMpc {
            dmp,
            part,
            horizon,
            step_s,
            goal,
            ..
        } => format!(
            "dmp_mpc({}{}, horizon: {horizon}, step: {} s{})",
            dmp_name(*dmp),
            part_text(*part),
            num(*step_s),
            goal_text(goal.as_ref())
        ),
        Source::Object { name, offset, .. } => {
            format!("object({name}, offset: {} m)", list(offset))
        }
        Source::Function {
            param,
            body,
            si_scale,
        } => {
            let body = match body {
                FnBody::Scalar(e) => ir_text(e, param),
                FnBody::Vector(es) => {
                    let parts: Vec<String> = es.iter().map(|e| ir_text(e, param)).collect();
                    format!("[{}]", parts.join(", "))
                }
            };
            if *si_scale == 1.0 {
                format!("fn({param}) {body}")
            } else {
                format!("fn({param}) {body}, times {} for SI", num(*si_scale))
            }
        }
        Source::Blocks {
            position,
            orientation,
        } => format!(
            "position: {}; orientation: {}",
            source_text(position, program),
            source_text(orientation, program)
        ),
    }
}

/// The largest matrix printed densely; a larger one is printed as its runs.
pub const DENSE_PRIORITY_MAX: usize = 32;

/// The priority matrix: a table up to [`DENSE_PRIORITY_MAX`] tasks, else per row its runs of
/// equal non-zero entries (the output stays linear in the tasks for chains in declaration order).
fn print_priority(out: &mut String, program: &Program) {
    let n = program.tasks.len();
    let names: Vec<String> = program.tasks.iter().map(|t| t.name.clone()).collect();
    let a = &program.priority;
    if n <= DENSE_PRIORITY_MAX {
        let _ = writeln!(
            out,
            "priority matrix A ({n}×{n}; row i: how strictly task i is projected into the null space of each column's task; diagonal: level)"
        );
        let rows: Vec<(String, Vec<String>)> = names
            .iter()
            .enumerate()
            .map(|(i, name)| (name.clone(), (0..n).map(|j| num(a.get(i, j))).collect()))
            .collect();
        table(out, "  ", "", &names, &rows);
        return;
    }
    let _ = writeln!(
        out,
        "priority matrix A ({n}×{n}, over {DENSE_PRIORITY_MAX} tasks: sparse; row i: how strictly task i is projected into the null space of each column's task; diagonal: level)"
    );
    let _ = writeln!(
        out,
        "  per row, its non-zero entries as runs of columns in declaration order, `[j] name … [k] name: value`; every other entry is 0"
    );
    let col = |j: usize| format!("[{j}] {}", names.get(j).map_or("?", String::as_str));
    for (i, name) in names.iter().enumerate() {
        let runs: Vec<String> = a
            .row(i)
            .iter()
            .map(|r| {
                if r.end - r.start == 1 {
                    format!("{}: {}", col(r.start), num(r.value))
                } else {
                    format!("{} … {}: {}", col(r.start), col(r.end - 1), num(r.value))
                }
            })
            .collect();
        if !runs.is_empty() {
            let _ = writeln!(out, "  [{i}] {name}  {}", runs.join(", "));
        }
    }
}

/// Task indices in hierarchy order: by rank ([`crate::ir::Priority::ranks`]), then by
/// declaration.
fn hierarchy_order(priority: &crate::ir::Priority, n: usize) -> Vec<usize> {
    let rank = priority.ranks();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|i| (rank.get(*i).copied().unwrap_or(0), *i));
    order
}

fn print_task(
    out: &mut String,
    index: usize,
    task: &Task,
    program: &Program,
    robot: &RobotProfile,
) {
    let _ = writeln!(out, "task [{index}] {}", task.name);
    let _ = writeln!(out, "  kind        {}", task.kind.as_str());
    let frame = task
        .frame
        .map_or_else(|| "none".to_string(), |f| name_at(&robot.frames, f));
    let _ = writeln!(out, "  frame       {frame}");
    let _ = writeln!(out, "  axes        {}", axes_text(&task.axes, robot));
    let _ = writeln!(out, "  dimension   m = {}", task.dim);
    let cols = columns(task, robot);
    let header: Vec<String> = cols.iter().map(|c| c.label.clone()).collect();
    let cell = |c: &Column, r: usize| c.rows.get(r).cloned().unwrap_or_default();
    match &task.axes {
        Axes::Cartesian { .. } => {
            let _ = writeln!(out, "  F (6×{})", cols.len());
            let rows: Vec<(String, Vec<String>)> = ["linear", "angular"]
                .iter()
                .enumerate()
                .map(|(r, l)| (l.to_string(), cols.iter().map(|c| cell(c, r)).collect()))
                .collect();
            table(out, "    ", "", &header, &rows);
        }
        Axes::Joints(_) => {
            let _ = writeln!(out, "  F ({}×{})", robot.dof(), cols.len());
            let rows: Vec<(String, Vec<String>)> = robot
                .joints
                .iter()
                .enumerate()
                .map(|(r, j)| {
                    (
                        format!("q{r} {j}"),
                        cols.iter().map(|c| cell(c, r)).collect(),
                    )
                })
                .collect();
            table(out, "    ", "", &header, &rows);
        }
    }
    let _ = writeln!(out, "  source      {}", source_text(&task.source, program));
    let _ = writeln!(out, "  gains");
    let gain_rows: Vec<(String, Vec<String>)> = [
        ("M", &task.gains.m),
        ("D", &task.gains.d),
        ("K", &task.gains.k),
    ]
    .iter()
    .map(|(l, v)| (l.to_string(), v.iter().map(|x| num(*x)).collect()))
    .collect();
    table(out, "    ", "", &header, &gain_rows);
    let bounds = [
        ("position", &task.bounds.position),
        ("velocity", &task.bounds.velocity),
        ("acceleration", &task.bounds.acceleration),
    ];
    if bounds.iter().all(|(_, b)| b.is_none()) {
        let _ = writeln!(out, "  bounds      none");
    } else {
        let _ = writeln!(out, "  bounds");
        for (name, b) in bounds {
            if let Some(Bound { lower, upper, .. }) = b {
                let _ = writeln!(out, "    {name:<12}  {} .. {}", list(lower), list(upper));
            }
        }
    }
    let limits = if task.joint_limits { "joints" } else { "none" };
    let _ = writeln!(out, "  limits      {limits}");
    let _ = writeln!(out, "  level       {}", num(task.level));
    // Only when written: the IR of every spec without it stays as it was.
    if task.feedback == crate::ir::Feedback::Physical {
        let _ = writeln!(out, "  feedback    physical");
    }
    if let Some(k) = task.stiffness {
        let keyword = if task.kind == TaskKind::ForceIndirect {
            "spring"
        } else {
            "stiffness"
        };
        let _ = writeln!(
            out,
            "  {keyword:<10}  {} N/m, {} N·m/rad",
            num(k.force),
            num(k.torque)
        );
    }
}

/// `, goal: object(cube_A, offset: [0, 0, 0.1] m)`, or nothing for the demonstrated goal.
fn goal_text(goal: Option<&crate::ir::ObjectGoal>) -> String {
    goal.map_or_else(String::new, |g| {
        format!(", goal: object({}, offset: {} m)", g.name, list(&g.offset))
    })
}

/// Prints `program` as stable text (see the module docs).
pub fn print_ir(program: &Program) -> String {
    let mut out = String::new();
    let r = &program.robot;
    let robot = r;
    let _ = writeln!(out, "robot {} (n = {} DoF)", r.name, program.dof);
    let place = if r.model_in_stdlib { "stdlib" } else { "file" };
    let _ = writeln!(out, "  model   {:?} ({place}), base {}", r.model, r.base);
    let joints: Vec<String> = robot
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| format!("q{i} {j}"))
        .collect();
    let _ = writeln!(out, "  joints  {}", joints.join(", "));
    let frames: Vec<String> = robot
        .frames
        .iter()
        .zip(&robot.frame_links)
        .map(|(f, l)| format!("{f} = {l}"))
        .collect();
    let _ = writeln!(out, "  frames  {}", frames.join(", "));
    let _ = writeln!(out, "  home    {}", list(&r.home));
    let _ = writeln!(out);
    let _ = writeln!(out, "dmps ({})", program.dmps.len());
    for (i, d) in program.dmps.iter().enumerate() {
        let _ = writeln!(out, "  [{i}] {} from {:?}", d.name, d.path);
    }
    let _ = writeln!(out);
    let n = program.tasks.len();
    let _ = writeln!(out, "tasks ({n}), in hierarchy order");
    for i in hierarchy_order(&program.priority, n) {
        if let Some(task) = program.tasks.get(i) {
            let _ = writeln!(out);
            print_task(&mut out, i, task, program, robot);
        }
    }
    let _ = writeln!(out);
    print_priority(&mut out, program);
    let _ = writeln!(out);
    let run = &program.run;
    let _ = writeln!(out, "run");
    let _ = writeln!(out, "  rate          {} Hz", num(run.rate_hz));
    let _ = writeln!(out, "  dt            {} s", num(run.dt_s));
    let duration = run
        .duration_s
        .map_or_else(|| "none".to_string(), |d| format!("{} s", num(d)));
    let _ = writeln!(out, "  duration      {duration}");
    let args = |args: &[(&str, f64)]| {
        let parts: Vec<String> = args
            .iter()
            .map(|(k, v)| format!("{k}: {}", num(*v)))
            .collect();
        if parts.is_empty() {
            String::new()
        } else {
            format!("({})", parts.join(", "))
        }
    };
    let tau = run
        .phase
        .tau_s
        .map_or_else(|| "none".to_string(), |t| format!("{} s", num(t)));
    let _ = writeln!(
        out,
        "  phase         {}{}, tau {tau}",
        run.phase.law.name(),
        args(&run.phase.law.args())
    );
    let _ = writeln!(
        out,
        "  duration law  {}{}",
        run.duration_law.name(),
        args(&run.duration_law.args())
    );
    let objective = match run.objective {
        crate::ir::Objective::Coupled => "coupled",
        crate::ir::Objective::Thesis => "thesis",
        crate::ir::Objective::Projected => "projected",
    };
    let _ = writeln!(out, "  objective     {objective}");
    let start = run
        .start
        .as_ref()
        .map_or_else(|| "home".to_string(), |q| list(q));
    let _ = writeln!(out, "  start         {start}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_trimmed_and_capped() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-1e-9), "0");
        assert_eq!(num(300.0), "300");
        assert_eq!(num(0.002), "0.002");
        assert_eq!(num(-0.15), "-0.15");
        assert_eq!(num(1.0 / 3.0), "0.333333");
        assert_eq!(num(std::f64::consts::PI / 180.0), "0.017453");
        assert_eq!(num(1e7), "10000000");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn prints_a_small_program() {
        let src = "use std::tiago\ntask reach: cartesian.pose { axes world.xy, frame.rz  source init  gains D 80, K 300 }\n\
                   task rest: joint.position { axes joints[arm_1_joint]  source zero  gains D 2  limits joints }\n\
                   priority reach > rest\nrun { rate 250 Hz }";
        let (program, diags) = crate::compile(0, src);
        assert!(diags.is_empty(), "{diags:?}");
        let Some(program) = program else {
            panic!("no program");
        };
        let text = print_ir(&program);
        assert_eq!(text, print_ir(&program), "deterministic");
        assert!(text.starts_with("robot tiago (n = 8 DoF)\n"), "{text}");
        assert!(text.contains("  F (6×3)\n"), "{text}");
        assert!(text.contains("    linear   e_x  e_y  0\n"), "{text}");
        assert!(text.contains("    angular  0    0    R_ee·e_z\n"), "{text}");
        assert!(text.contains("  F (8×1)\n"), "{text}");
        assert!(text.contains("    q1 arm_1_joint       1\n"), "{text}");
        assert!(text.contains("    D  80   80   80\n"), "{text}");
        assert!(text.contains("  source      init\n"), "{text}");
        assert!(
            text.contains("  rate          250 Hz\n  dt            0.004 s\n"),
            "{text}"
        );
        assert!(
            text.contains("\n  reach  0      0\n  rest   1      0\n"),
            "{text}"
        );
        let reach = text.find("task [0] reach").unwrap_or(usize::MAX);
        let rest = text.find("task [1] rest").unwrap_or(0);
        assert!(reach < rest, "{text}");
    }

    #[test]
    fn a_matrix_over_32_tasks_is_printed_as_runs() {
        let mut src = String::from("use std::tiago\n");
        for i in 0..=DENSE_PRIORITY_MAX {
            src += &format!("task t{i}: joint.position {{ axes joints[arm_1_joint] }}\n");
        }
        // Declared t0 … t32; the chain runs t0 > t2 > t1 > t3 > … > t32.
        let chain: Vec<String> = [0, 2, 1]
            .into_iter()
            .chain(3..=DENSE_PRIORITY_MAX)
            .map(|i| format!("t{i}"))
            .collect();
        src += &format!("priority {}\npriority t1 ~ t2 : 0.5\n", chain.join(" > "));
        let (program, diags) = crate::compile(0, &src);
        assert!(diags.iter().all(|d| !d.is_error()), "{diags:?}");
        let Some(program) = program else {
            panic!("no program");
        };
        let text = print_ir(&program);
        assert!(
            text.contains("priority matrix A (33×33, over 32 tasks: sparse;"),
            "{text}"
        );
        assert!(!text.contains("\n  [0] t0  "), "row t0 is empty: {text}");
        assert!(
            text.contains("\n  [1] t1  [0] t0: 1, [2] t2: 1\n"),
            "{text}"
        );
        assert!(
            text.contains("\n  [2] t2  [0] t0: 1, [1] t1: 0.5\n"),
            "{text}"
        );
        assert!(
            text.contains("\n  [32] t32  [0] t0 … [31] t31: 1\n"),
            "{text}"
        );
        // Hierarchy order follows the chain, not the declarations.
        let at = |name: &str| text.find(&format!("task {name}\n")).unwrap_or(usize::MAX);
        assert!(at("[2] t2") < at("[1] t1"), "{text}");
    }

    #[test]
    fn expressions_keep_only_needed_parentheses() {
        let src = "use std::tiago\ntask a: cartesian.position { source fn(t) [0.6 + 0.1*sin(2*pi*t/5), (1 - t)^2 - (t - 1), -t^2] m }";
        let (program, diags) = crate::compile(0, src);
        assert!(diags.is_empty(), "{diags:?}");
        let Some(program) = program else {
            panic!("no program");
        };
        let text = print_ir(&program);
        assert!(
            text.contains("source      fn(t) [0.6 + 0.1 * sin(2 * pi * t / 5), (1 - t) ^ 2 - (t - 1), -t ^ 2]\n"),
            "{text}"
        );
    }

    #[test]
    fn law_defaults_are_shown() {
        let src = "use std::tiago\ntask a: joint.position { gains K 1 }\n\
                   run { phase second_order(tau: 2 s), duration_law stretch(gain: 5) }";
        let (program, diags) = crate::compile(0, src);
        assert!(diags.is_empty(), "{diags:?}");
        let Some(program) = program else {
            panic!("no program");
        };
        let text = print_ir(&program);
        assert!(
            text.contains("  phase         second_order(alpha: 4), tau 2 s\n"),
            "{text}"
        );
        assert!(
            text.contains(
                "  duration law  stretch(gain: 5, threshold: 0.01, relax: 1, max_factor: 3)\n"
            ),
            "{text}"
        );
    }

    #[test]
    fn hierarchy_puts_lower_tasks_after() {
        // c above a, a above b.
        let a = vec![
            vec![0.0, 0.0, 1.0],
            vec![1.0, 0.0, 1.0],
            vec![0.0, 0.0, 0.0],
        ];
        assert_eq!(
            hierarchy_order(&crate::ir::Priority::from_dense(&a), 3),
            [2, 0, 1]
        );
    }
}
