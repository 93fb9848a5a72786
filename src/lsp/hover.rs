//! Hover: what the name or quantity under the cursor is, in Markdown.
//!
//! - a task: its kind, dimension m, frame, the selection matrix F (Eq. 2.39), the gains in SI
//!   (and `feedback physical` when written) and its row of the priority matrix A with its rank,
//!   from the IR (a file with language errors has none: then the last text's IR, said so, or
//!   the kind as written);
//! - a quantity (its number or its unit): the value in SI (`50 ms` → `0.05 s`);
//! - a DMP: its file, and from the file when it loads: kind, DoF, τ, kernels;
//! - a template: its comment and text in the standard library;
//! - a frame: its link; a joint: its index in q; a module: what it gives; a DMP's path: the
//!   DMP.

use std::fmt::Write as _;
use std::path::Path;

use taskc_lang::ir::{Axes, Expressed, Feedback, Program};
use taskc_lang::{ast, vocab};

use super::document::{Analysis, View};
use super::index::{Occurrence, QuantityAt, SymKind};
use super::stdlib::{self, RobotSource};

/// At most this many tasks are written out in a dense priority row; larger programs list the
/// row's non-zero entries.
const DENSE_ROW_MAX: usize = 12;

/// The hover text at byte `at`, with the span it describes.
pub fn hover(view: &View<'_>, at: usize) -> Option<(String, taskc_lang::Span)> {
    let (path, text, analysis) = (view.path, view.text, view.analysis);
    if let Some(o) = analysis.index.name_at(at) {
        let body = match o.kind {
            SymKind::Task => task(analysis, view.last_program, &o.name),
            _ => name(path, analysis, o)?,
        };
        return Some((body, o.span));
    }
    let q = analysis.index.quantity_at(at)?;
    Some((quantity(text, q)?, q.span))
}

fn name(path: &Path, analysis: &Analysis, o: &Occurrence) -> Option<String> {
    match o.kind {
        SymKind::Task => Some(task(analysis, None, &o.name)),
        SymKind::Dmp => Some(dmp(path, analysis, &o.name)),
        SymKind::Template => {
            let (m, t) = stdlib::template(&o.name)?;
            let source = m
                .text
                .get(t.span.start as usize..t.span.end as usize)
                .unwrap_or("");
            Some(format!(
                "**template `{}`** (`{}`)\n\n{}\n\n```task\n{source}\n```",
                o.name,
                m.path,
                m.doc_above(t.span)
            ))
        }
        SymKind::Frame => {
            let file = analysis.ast.as_ref()?;
            let robot = RobotSource::of(file)?;
            let (_, link, _) = robot.frames().into_iter().find(|f| f.0 == o.name)?;
            Some(format!(
                "**frame `{}`** of robot `{}`: link `{link}` of `{}`",
                o.name,
                robot.decl().name.name,
                robot.model().unwrap_or("?")
            ))
        }
        SymKind::Joint => {
            let file = analysis.ast.as_ref()?;
            let robot = RobotSource::of(file)?;
            let i = robot.joints().iter().position(|j| j.0 == o.name)?;
            Some(format!(
                "**joint `{}`**: q[{i}] of robot `{}`",
                o.name,
                robot.decl().name.name
            ))
        }
        SymKind::Object => Some(format!("**scene object `{}`**", o.name)),
        SymKind::File => {
            let file = analysis.ast.as_ref()?;
            // A DMP's file: the DMP's hover; a model: where it is.
            let dmp_name = file.items.iter().find_map(|i| match i {
                ast::Item::Dmp(d) if d.path.span == o.span => Some(d.name.name.as_str()),
                _ => None,
            });
            match dmp_name {
                Some(n) => Some(dmp(path, analysis, n)),
                None => Some(format!(
                    "**model** `{}`, relative to this file's folder",
                    o.name
                )),
            }
        }
        SymKind::Module => {
            let m = stdlib::find_module(&o.name)?;
            Some(format!(
                "**module `{}`**\n\n{}",
                m.path,
                stdlib::leading_comment(m.text)
            ))
        }
    }
}

/// The hover of the task `name`: from the IR, else from the last text's IR (said so), else
/// from the AST.
fn task(analysis: &Analysis, last: Option<&Program>, name: &str) -> String {
    if analysis.program.is_none()
        && let Some(program) = last
        && program.tasks.iter().any(|t| t.name == name)
    {
        return format!(
            "{}\n\n_(the file has errors now: this is the last version that checked)_",
            task_of(program, name)
        );
    }
    let Some(program) = &analysis.program else {
        let written = analysis.ast.as_ref().and_then(|f| {
            f.items.iter().find_map(|i| match i {
                ast::Item::Task(t) if t.name.name == name => Some(match &t.base {
                    ast::TaskBase::Type(k) => k.as_str().to_string(),
                    ast::TaskBase::Template(id) => format!("template `{}`", id.name),
                }),
                _ => None,
            })
        });
        return format!(
            "**task `{name}`**: {}\n\n_(the file has errors: dimension, gains and priorities appear once it checks)_",
            written.unwrap_or_else(|| "not declared".to_string())
        );
    };
    task_of(program, name)
}

/// The hover of the task `name` of `program`.
fn task_of(program: &Program, name: &str) -> String {
    let Some(i) = program.tasks.iter().position(|t| t.name == name) else {
        return format!("**task `{name}`**: not declared");
    };
    let t = &program.tasks[i];
    let mut s = format!(
        "**task `{name}`**: `{}`, dimension {}",
        t.kind.as_str(),
        t.dim
    );
    if let Some(f) = t.frame.and_then(|f| program.robot.frames.get(f)) {
        let _ = write!(s, ", frame `{f}`");
    }
    s.push_str("\n\n");
    s.push_str(&selection(program, &t.axes));
    let _ = write!(
        s,
        "\n\ngains (SI, per axis): M {}, D {} 1/s, K {} 1/s²",
        list(&t.gains.m),
        list(&t.gains.d),
        list(&t.gains.k)
    );
    if let Some(k) = t.stiffness {
        let _ = write!(
            s,
            "\n\nstiffness {} N/m, {} N·m/rad",
            ir_num(k.force),
            ir_num(k.torque)
        );
    }
    if t.feedback == Feedback::Physical {
        s.push_str("\n\nfeedback `physical`: the error is read from the physical robot");
    }
    s.push_str("\n\n");
    s.push_str(&priority_row(program, i));
    s
}

/// F as a Markdown code block: one row per selected axis over the columns x y z rx ry rz (or
/// the robot's joints).
fn selection(program: &Program, axes: &Axes) -> String {
    let mut s = String::new();
    match axes {
        Axes::Cartesian { linear, angular } => {
            let blocks = [(linear, 0usize), (angular, 3usize)];
            let mut frames: Vec<&str> = blocks
                .iter()
                .filter(|(b, _)| b.count() > 0)
                .map(|(b, _)| match b.expressed {
                    Expressed::World => "world",
                    Expressed::Frame => "task frame",
                })
                .collect();
            frames.dedup();
            let _ = writeln!(
                s,
                "F ({}×6, expressed in the {}):\n```text\n      x  y  z rx ry rz",
                axes.dim(),
                frames.join(" / ")
            );
            let names = ["x", "y", "z", "rx", "ry", "rz"];
            for (b, offset) in blocks {
                for (k, _) in b.select.iter().enumerate().filter(|(_, on)| **on) {
                    let col = offset + k;
                    let row: Vec<&str> = (0..6).map(|c| if c == col { "1" } else { "0" }).collect();
                    let _ = writeln!(s, "{:>4}  {}", names[col], row.join("  "));
                }
            }
            s.push_str("```");
        }
        Axes::Joints(joints) => {
            let n = program.dof;
            let _ = writeln!(s, "F ({}×{n}, joint space):\n```text", joints.len());
            for &j in joints {
                let row: Vec<&str> = (0..n).map(|c| if c == j { "1" } else { "0" }).collect();
                let joint = program.robot.joints.get(j).map_or("?", String::as_str);
                let _ = writeln!(s, "{}   {joint}", row.join(" "));
            }
            s.push_str("```");
        }
    }
    s
}

/// Task `i`'s row of A and its rank.
fn priority_row(program: &Program, i: usize) -> String {
    let p = &program.priority;
    let rank = p.ranks().get(i).copied().unwrap_or(0);
    let n = p.len();
    let mut s = format!(
        "priority: rank {rank} of {n} tasks; row A[{}]",
        program.tasks[i].name
    );
    if n <= DENSE_ROW_MAX {
        let names: Vec<&str> = program.tasks.iter().map(|t| t.name.as_str()).collect();
        let values: Vec<String> = (0..n).map(|j| ir_num(p.get(i, j))).collect();
        let _ = write!(
            s,
            ":\n```text\n{}\n{}\n```",
            names.join("  "),
            values
                .iter()
                .zip(&names)
                .map(|(v, n)| format!("{v:>w$}", w = n.chars().count()))
                .collect::<Vec<_>>()
                .join("  ")
        );
    } else {
        let entries: Vec<String> = p
            .row(i)
            .iter()
            .map(|r| {
                let first = &program.tasks[r.start].name;
                if r.end - r.start == 1 {
                    format!("{first}: {}", ir_num(r.value))
                } else {
                    let last = &program.tasks[r.end - 1].name;
                    format!(
                        "{first} … {last} ({} tasks): {}",
                        r.end - r.start,
                        ir_num(r.value)
                    )
                }
            })
            .collect();
        if entries.is_empty() {
            s.push_str(": all zero");
        } else {
            let _ = write!(s, " (non-zero entries): {}", entries.join(", "));
        }
    }
    s
}

/// The DMP `name`'s hover: its path, and what its file holds when it loads.
fn dmp(path: &Path, analysis: &Analysis, name: &str) -> String {
    let Some(file) = &analysis.ast else {
        return format!("**DMP `{name}`**");
    };
    let Some(decl) = file.items.iter().find_map(|i| match i {
        ast::Item::Dmp(d) if d.name.name == name => Some(d),
        _ => None,
    }) else {
        return format!("**DMP `{name}`**: not declared");
    };
    let mut s = format!("**DMP `{name}`** from `{}`", decl.path.value);
    let (loaded, _) = crate::preflight::dmp_files(path, file);
    match loaded
        .iter()
        .find(|l| l.span == decl.path.span)
        .and_then(|l| l.primitive.as_ref())
    {
        Some(p) => {
            let k = p.kernels();
            let parts = match (p.position().is_some(), p.orientation().is_some()) {
                (true, true) => "position, orientation",
                (true, false) => "position",
                (false, true) => "orientation",
                (false, false) => "none",
            };
            let _ = write!(
                s,
                "\n\n{}: {} DoF, τ = {} s, {} kernels (width scale {}); parts: {parts}",
                p.kind().name(),
                p.dof(),
                ir_num(p.tau()),
                k.len(),
                ir_num(k.width_scale())
            );
        }
        None => s.push_str("\n\n_(the file does not load: see the diagnostic)_"),
    }
    s
}

/// A quantity's hover: its values in SI.
fn quantity(text: &str, q: &QuantityAt) -> Option<String> {
    let written = text
        .get(q.span.start as usize..q.span.end as usize)
        .unwrap_or("")
        .trim();
    let Some((unit, _)) = &q.unit else {
        return Some(format!("`{written}`: no unit, taken as SI"));
    };
    let (factor, si, dim) = vocab::unit(unit)?;
    if q.values.is_empty() {
        return Some(format!(
            "`{unit}`: {dim}; 1 {unit} = {} {si}",
            ir_num(factor)
        ));
    }
    let values: Vec<String> = q.values.iter().map(|v| ir_num(v * factor)).collect();
    let value = if values.len() == 1 {
        values[0].clone()
    } else {
        format!("[{}]", values.join(", "))
    };
    Some(format!("`{written}` = {value} {si} ({dim})"))
}

/// A number for the reader: six significant digits, without trailing zeros (`0.05`,
/// `1.5708`, `8.202`, `1e-9`).
fn ir_num(v: f64) -> String {
    let rounded: f64 = format!("{v:.5e}").parse().unwrap_or(v);
    if rounded != 0.0 && !(1e-4..1e9).contains(&rounded.abs()) {
        format!("{rounded:e}")
    } else {
        format!("{rounded}")
    }
}

fn list(values: &[f64]) -> String {
    match values {
        [] => "—".to_string(),
        [first, rest @ ..] if rest.iter().all(|v| v == first) => ir_num(*first),
        _ => format!(
            "[{}]",
            values
                .iter()
                .map(|v| ir_num(*v))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_show_their_si_value() {
        let text = "50 ms";
        let q = QuantityAt {
            span: taskc_lang::Span::new(0, 0, 5),
            values: vec![50.0],
            unit: Some(("ms".into(), taskc_lang::Span::new(0, 3, 5))),
        };
        assert_eq!(
            quantity(text, &q).as_deref(),
            Some("`50 ms` = 0.05 s (a time)")
        );
        assert_eq!(list(&[80.0, 80.0]), "80");
        assert_eq!(ir_num(8.20199999999958), "8.202");
        assert_eq!(ir_num(90.0 * std::f64::consts::PI / 180.0), "1.5708");
        assert_eq!(ir_num(1e-9), "1e-9");
        assert_eq!(ir_num(-1e300), "-1e300");
        assert_eq!(ir_num(f64::INFINITY), "inf");
        assert_eq!(list(&[1.0, 2.0]), "[1, 2]");
    }
}
