//! `show …`: the session's tasks, priorities, IR, status and declarations as text. Numbers go
//! through [`num`] (fixed decimals), so a scripted session's transcript is stable.

use super::commands::Reply;
use super::edit;
use super::session::{Session, TickTimes};
use taskc_runtime::runner::{TaskRecord, TickRecord};

/// A number as the transcript prints it.
fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    // No `-0.0000`.
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0.0000".into()
    } else {
        s
    }
}

/// `show WHAT…`.
pub fn show(s: &mut Session, what: &[&str]) -> Reply {
    let text = match what {
        ["tasks"] => tasks(s),
        ["priorities"] => priorities(s),
        ["ir"] => taskc_lang::print::print_ir(s.program()),
        ["status"] => status(s),
        ["spec"] => s.text().to_string(),
        ["task", name] => {
            let Some(file) = taskc_lang::parse(0, s.text()).0 else {
                return Reply::failed("internal: the running spec does not parse");
            };
            match edit::task(&file, name) {
                Some(t) => format!(
                    "{}\n",
                    &s.text()[t.span.start as usize..t.span.end as usize]
                ),
                None => return Reply::failed(format!("the spec has no task `{name}`")),
            }
        }
        _ => {
            return Reply::failed(
                "usage: show tasks | priorities | ir | status | spec | task NAME",
            );
        }
    };
    Reply::text(text)
}

/// The tasks: header line as written, and the own level when it is not 0.
fn tasks(s: &Session) -> String {
    let Some(file) = taskc_lang::parse(0, s.text()).0 else {
        return String::new();
    };
    // The level as written (a blend may still be moving the running one towards it).
    let a = s.program().priority.to_dense();
    let mut out = String::new();
    for (i, t) in s.program().tasks.iter().enumerate() {
        let header = edit::task(&file, &t.name)
            .map(|d| {
                s.text()[d.header_span().start as usize..d.header_span().end as usize].to_string()
            })
            .unwrap_or_else(|| t.name.clone());
        let level = a.get(i).and_then(|r| r.get(i)).copied().unwrap_or(0.0);
        out.push_str(&header);
        if level >= 1.0 {
            out.push_str("  (disabled)");
        } else if level > 0.0 {
            out.push_str(&format!("  (level {})", num(level)));
        }
        out.push('\n');
    }
    out
}

/// The priority matrix the controller runs, row i being task i's A_i.
fn priorities(s: &Session) -> String {
    // The running plan's tasks (a task fading out is still in it).
    let names: Vec<&str> = s.runner().plan().iter().map(|t| t.name.as_str()).collect();
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
    let column = |n: &str| n.len().max(4);
    let a = s.runner().controller().priority();
    let header: Vec<String> = names
        .iter()
        .map(|n| format!("{n:>w$}", w = column(n)))
        .collect();
    let mut out = format!("{:width$}  {}\n", "A", header.join("  "));
    for (i, name) in names.iter().enumerate() {
        let row: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(j, n)| {
                let v = a.get((i, j)).copied().unwrap_or(0.0);
                format!("{v:>w$.2}", w = column(n))
            })
            .collect();
        out.push_str(&format!("{name:width$}  {}\n", row.join("  ")));
    }
    if s.blending() {
        out.push_str("(blending)\n");
    }
    out
}

/// Per task of the running `plan`, its record in `last`, whether it is judged on its rate,
/// and its error: the reference less the physical state (Euclidean norm over its axes), of the
/// rates for a velocity-controlled task (K = 0 on every axis: the joint damping), as the run's
/// summary judges it.
pub fn task_errors<'a>(
    plan: &'a [taskc_lang::ir::Task],
    last: &'a TickRecord,
) -> Vec<(&'a taskc_lang::ir::Task, &'a TaskRecord, bool, f64)> {
    // The record is of the plan its tick ran; the plan is the runner's, so they agree.
    plan.iter()
        .zip(&last.tasks)
        .map(|(t, r)| {
            let by_rate = !t.gains.k.is_empty() && t.gains.k.iter().all(|k| *k == 0.0);
            let (reference, state) = if by_rate {
                (&r.reference_rate, &r.physical_rate)
            } else {
                (&r.reference, &r.physical_state)
            };
            let error = reference
                .iter()
                .zip(state)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            (t, r, by_rate, error)
        })
        .collect()
}

/// One line: the time and each task's error (`'` after a rate error), for `watch`.
pub fn watch_line(plan: &[taskc_lang::ir::Task], last: &TickRecord, time: f64) -> String {
    let errors: Vec<String> = task_errors(plan, last)
        .into_iter()
        .map(|(t, _, by_rate, e)| {
            format!("{} {}{}", t.name, num(e), if by_rate { "'" } else { "" })
        })
        .collect();
    format!("t = {time:.3} s  {}", errors.join("  "))
}

/// Time, each task's error (reference less physical state, Euclidean norm over its axes; of
/// the rates for a velocity-controlled task), the directions the projector kept for it and an
/// active bound, the joints at a limit, and the tick times since the last status.
fn status(s: &mut Session) -> String {
    let mut out = format!(
        "t = {:.3} s, {} ticks, {} tasks{}\n",
        s.time(),
        s.runner().ticks(),
        s.runner().plan().len(),
        if s.blending() { ", blending" } else { "" }
    );
    let Some(last) = s.last() else {
        out.push_str("  no tick run yet\n");
        return out;
    };
    for (t, r, by_rate, error) in task_errors(s.runner().plan(), last) {
        out.push_str(&format!(
            "  {:12} {} {}  {} of {} directions kept{}\n",
            t.name,
            if by_rate { "rate error" } else { "error     " },
            num(error),
            r.rank,
            t.dim,
            if r.bound_active { "  bound active" } else { "" }
        ));
    }
    let limits: Vec<&str> = s
        .program()
        .robot
        .joints
        .iter()
        .zip(&last.limit_active)
        .filter(|(_, on)| **on)
        .map(|(j, _)| j.as_str())
        .collect();
    out.push_str(&format!(
        "  limits active: {}\n",
        if limits.is_empty() {
            "none".to_string()
        } else {
            limits.join(", ")
        }
    ));
    let TickTimes { count, sum, max } = std::mem::take(&mut s.times);
    if count > 0 {
        out.push_str(&format!(
            "  tick time: mean {:.0} µs, max {:.0} µs over {count} ticks\n",
            sum / count as f64,
            max
        ));
    }
    if let Some(lag) = s.lag_max.take() {
        out.push_str(&format!(
            "  pacing: at most {:.1} ms behind the wall clock\n",
            lag * 1e3
        ));
    }
    if let Some(us) = s.swap_latency_us {
        out.push_str(&format!(
            "  last swap: {us:.0} µs from the edit to the end of its first tick\n"
        ));
    }
    out
}
