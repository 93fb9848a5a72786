//! Checking: AST → typed IR ([`crate::ir`]), accumulating every diagnostic.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | the driver: the robot, DMPs, task names, the run block |
//! | `modules.rs` | standard-library modules: `use` items, the robots and templates they import |
//! | `robot.rs` | `robot` items → [`RobotProfile`], one robot per program |
//! | `units.rs` | the units table and unit checks (every value finite in SI, lengths ≤ 1000 m) |
//! | `ranges.rs` | the ranges of run settings, law arguments and DMP-MPC arguments (LANGUAGE.md, "Ranges") |
//! | `names.rs` | edit distance, "did you mean" |
//! | `templates.rs` | a task's base: a type, or a template whose properties the task replaces |
//! | `tasks.rs` | one task: frame, axes, gains, bounds, level |
//! | `gains.rs` | a task's gains: plain `gains`, `gains.linear` / `gains.angular` overriding |
//! | `stability.rs` | gains against the control rate: unstable or chattering discrete loops |
//! | `sources.rs` | a task's reference source |
//! | `ft_sensor.rs` | the settings of an `ft_sensor` source (admittance) |
//! | `stiffness.rs` | a force task's `stiffness` (`force.measured`) or `spring` (`force.indirect`) |
//! | `priority.rs` | the priority matrix, cycles, DoF warnings |
//!
//! Decisions: a constant or function source gives one value per *selected* axis (a scalar
//! applies to every selected axis); bounds and vector gains give one value per component of
//! their block (3, or one per selected joint). Unitless values are taken as SI, except where a
//! unit is required (durations, rates, `tau`, `step`).

mod ft_sensor;
mod gains;
mod modules;
mod names;
mod priority;
mod ranges;

/// The limits of the values a file can write (LANGUAGE.md, "Ranges").
pub mod limits {
    pub use super::ranges::{
        MAX_ALPHA, MAX_ALPHA_DT_PER_TAU, MAX_HORIZON, MAX_LENGTH_M, MAX_LOOKAHEAD_S,
        MAX_MPC_POINTS, MAX_RATE_HZ, MAX_REALTIME_MPC_POINTS, MAX_STIFFNESS, MAX_TIME_S,
        MIN_RATE_HZ, MIN_STIFFNESS,
    };
}

/// What the language knows by name, for editors (completion and hover in `taskc lsp`): the
/// units with their SI factors, the phase and duration laws with their arguments, the
/// settings of the sources. The checker reads the same tables.
pub mod vocab {
    pub use super::ft_sensor::KEYS as FT_SENSOR_KEYS;
    pub use super::{DURATION_LAWS, PHASE_LAWS};

    /// The values of `objective` in `run`.
    pub const OBJECTIVES: [&str; 3] = ["coupled", "thesis", "projected"];
    /// The arguments of `dmp_mpc(…)` after the DMP.
    pub const DMP_MPC_ARGS: [&str; 2] = ["horizon", "step"];
    /// The arguments of `object(…)` after the name.
    pub const OBJECT_ARGS: [&str; 1] = ["offset"];

    /// A unit as written (`ms`): its factor to SI, the SI unit of its dimension as written
    /// and the dimension in words (`0.001`, `s`, "a time"); `None` for a unit the language
    /// does not know.
    pub fn unit(text: &str) -> Option<(f64, &'static str, &'static str)> {
        let (dim, factor) = super::units::lookup(text)?;
        let si = super::units::UNITS
            .iter()
            .find(|(_, d, f)| *d == dim && *f == 1.0)
            .map_or("", |(t, _, _)| *t);
        Some((factor, si, dim.name()))
    }

    /// Every unit, as written, in the table's order.
    pub fn units() -> impl Iterator<Item = &'static str> {
        super::units::UNITS.iter().map(|(text, _, _)| *text)
    }
}
mod robot;
mod sources;
mod stability;
mod stiffness;
mod tasks;
mod templates;
mod units;

use crate::ast::{self, Item, RunSettingKind};
use crate::{Diagnostic, RobotProfile, Span, ir};
use units::{Dim, Slot, qspan};

/// The control rate when `run` gives none.
const DEFAULT_RATE_HZ: f64 = 500.0;

/// The canonical systems (`phase`) and their arguments.
pub const PHASE_LAWS: &[(&str, &[&str])] = &[
    ("linear", &["tau"]),
    ("reverse", &["tau"]),
    ("at_goal", &[]),
    ("hold", &["x"]),
    ("second_order", &["alpha", "tau"]),
];

/// The duration systems (`duration_law`) and their arguments.
pub const DURATION_LAWS: &[(&str, &[&str])] = &[
    ("constant", &[]),
    ("stretch", &["gain", "threshold", "relax", "max_factor"]),
];

/// The first robot of the standard-library module `path`, lowered, with the diagnostics of
/// lowering it (spans in the module's text); `None` if the module declares no robot.
pub(crate) fn stdlib_robot(path: &str) -> Option<(RobotProfile, Vec<Diagnostic>)> {
    let module = modules::module(path)?;
    module.file.items.iter().find_map(|item| match item {
        Item::Robot(r) => {
            let mut diags = Vec::new();
            let profile = robot::lower(r, true, &mut diags);
            Some((profile, diags))
        }
        _ => None,
    })
}

/// The state of one check: the robot, the declarations seen so far and the diagnostics.
pub(crate) struct Checker<'a> {
    robot: &'a RobotProfile,
    /// Whether the program names a robot; without one, names of joints and frames are not
    /// reported (`task::ir::no_robot` is).
    robot_known: bool,
    templates: &'a [modules::Template],
    dmps: Vec<ir::DmpRef>,
    task_names: Vec<String>,
    /// Each task name's index in `task_names` (lookups stay O(1) with thousands of tasks).
    task_index: std::collections::HashMap<String, usize>,
    /// The control rate the gains are checked against (`stability.rs`); `None` when the
    /// `rate` written is invalid or did not parse.
    rate_hz: Option<f64>,
    /// The items the parser left out ([`ast::File::dropped`]).
    dropped: &'a [ast::Dropped],
    diags: Vec<Diagnostic>,
}

impl<'a> Checker<'a> {
    fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// Whether an item the parser left out may have been a `keyword` item (`use`, `priority`,
    /// …): what such an item gives is then not reported missing.
    fn may_be_lost(&self, keyword: &str) -> bool {
        self.dropped.iter().any(|d| d.may_hold(keyword))
    }

    /// Whether an item the parser left out may have declared `name`: it is then not reported
    /// unknown.
    fn may_be_declared(&self, name: &str) -> bool {
        self.dropped.iter().any(|d| d.may_declare(name))
    }

    fn duplicate(&mut self, what: &str, span: Span) {
        self.push(
            Diagnostic::error(
                "task::ir::duplicate_property",
                format!("`{what}` is given twice"),
                span,
            )
            .with_label("given again here")
            .with_help(format!("keep one `{what}` and delete the other")),
        );
    }

    /// Broadcasts a scalar to `len` values or checks a vector's length.
    fn fit(&mut self, values: Vec<f64>, len: usize, span: Span, what: &str) -> Option<Vec<f64>> {
        if values.len() == 1 && len != 1 {
            return Some(vec![values[0]; len]);
        }
        if values.len() == len {
            return Some(values);
        }
        self.push(
            Diagnostic::error(
                "task::ir::dimension_mismatch",
                format!("{what} has {} values, but {len} are needed", values.len()),
                span,
            )
            .with_label(format!("{} values", values.len()))
            .with_help(format!("give {len} values, or one value for all of them")),
        );
        None
    }
}

/// Checks a parsed file and lowers it to the IR; the robot comes from the file.
pub(crate) fn check(file: &ast::File) -> (Option<ir::Program>, Vec<Diagnostic>) {
    let user_file = file
        .items
        .first()
        .map(|i| i.span().file)
        .or(file.dropped.first().map(|d| d.span.file))
        .unwrap_or(0);
    let mut diags = Vec::new();
    let imports = modules::resolve(file, &mut diags);
    let mut robots = imports.robots.iter();
    let selected = robots.next();
    for extra in robots {
        let first = selected.map_or("", |s| s.profile.name.as_str());
        diags.push(robot::two_robots(first, &extra.profile.name, extra.span));
    }
    let robot_lost = file
        .dropped
        .iter()
        .any(|d| d.may_hold("use") || d.may_hold("robot"));
    if selected.is_none() && !robot_lost {
        let span = file.items.first().map_or(Span::new(user_file, 0, 0), |i| {
            let s = i.span();
            Span::new(s.file, s.start, s.start)
        });
        diags.push(robot::no_robot(span));
    }
    let empty = RobotProfile {
        name: String::new(),
        model: String::new(),
        model_in_stdlib: false,
        base: String::new(),
        joints: Vec::new(),
        frames: Vec::new(),
        frame_links: Vec::new(),
        home: Vec::new(),
    };
    let robot = selected.map_or(&empty, |s| &s.profile);
    let mut c = Checker {
        robot,
        // A robot item left out by the parser may have been the program's robot.
        robot_known: selected.is_some_and(|s| !s.partial) && !robot_lost,
        templates: &imports.templates,
        dmps: Vec::new(),
        task_names: Vec::new(),
        task_index: std::collections::HashMap::new(),
        rate_hz: Some(DEFAULT_RATE_HZ),
        dropped: &file.dropped,
        diags,
    };
    let mut decls: Vec<&ast::TaskDecl> = Vec::new();
    let mut run: Option<&ast::RunBlock> = None;
    let mut stmts: Vec<&ast::PriorityStmt> = Vec::new();
    for item in &file.items {
        match item {
            Item::Use(_) | Item::Robot(_) => {}
            Item::Dmp(d) => {
                if c.dmps.iter().any(|x| x.name == d.name.name) {
                    c.push(
                        Diagnostic::error(
                            "task::ir::duplicate_dmp",
                            format!("the DMP `{}` is declared twice", d.name.name),
                            d.name.span,
                        )
                        .with_label("declared again here")
                        .with_help("rename one of the DMPs"),
                    );
                } else {
                    c.dmps.push(ir::DmpRef {
                        name: d.name.name.clone(),
                        path: d.path.value.clone(),
                        span: d.path.span,
                    });
                }
            }
            Item::Task(t) => {
                if c.task_index.contains_key(&t.name.name) {
                    c.push(
                        Diagnostic::error(
                            "task::ir::duplicate_task",
                            format!("the task `{}` is declared twice", t.name.name),
                            t.name.span,
                        )
                        .with_label("declared again here")
                        .with_help("rename one of the tasks: priorities refer to tasks by name"),
                    );
                } else {
                    c.task_index.insert(t.name.name.clone(), c.task_names.len());
                    c.task_names.push(t.name.name.clone());
                    decls.push(t);
                }
            }
            Item::Priority(p) => stmts.push(p),
            Item::Run(r) => {
                if run.is_some() {
                    c.duplicate("run", r.span);
                } else {
                    run = Some(r);
                }
            }
        }
    }
    // The run block first: the tasks' gains are checked against its rate.
    let run = c.run(run);
    if c.may_be_lost("run") {
        c.rate_hz = None;
    }
    let resolved: Vec<Option<templates::Resolved<'_>>> =
        decls.iter().map(|t| c.resolve(t)).collect();
    let tasks: Vec<Option<ir::Task>> = decls
        .iter()
        .zip(&resolved)
        .map(|(t, r)| r.as_ref().and_then(|r| c.task(t, r)))
        .collect();
    let dims: Vec<usize> = tasks
        .iter()
        .map(|t| t.as_ref().map_or(0, |t| t.dim))
        .collect();
    let levels: Vec<Option<f64>> = resolved
        .iter()
        .map(|r| r.as_ref().and_then(templates::level_of))
        .collect();
    let priority = c.priority(&stmts, &decls, &dims, &levels);
    // The safety net: nothing may point into a module's text.
    let fallback = file
        .items
        .first()
        .map_or(Span::new(user_file, 0, 0), |i| i.span());
    let mut diags: Vec<Diagnostic> = std::mem::take(&mut c.diags)
        .into_iter()
        .map(|d| modules::repoint(d, fallback, "the standard library"))
        .collect();
    // A file the parser recovered from has syntax errors of its own, and some of the checks
    // above kept quiet about what it left out: no program.
    let failed = diags.iter().any(|d| d.is_error()) || !file.is_complete();
    let tasks: Option<Vec<ir::Task>> = tasks.into_iter().collect();
    let program = match (failed, tasks, run, priority) {
        (false, Some(tasks), Some(run), Some(priority)) => Some(ir::Program {
            robot: robot.clone(),
            dof: robot.dof(),
            dmps: c.dmps,
            tasks,
            priority,
            run,
            robot_span: selected.map_or(fallback, |s| s.span),
            frame_spans: selected.map_or_else(Vec::new, |s| s.frame_spans.clone()),
        }),
        _ => None,
    };
    // Report in source order, whatever order the checks ran in.
    diags.sort_by_key(|d| (d.span.file, d.span.start));
    (program, diags)
}

impl Checker<'_> {
    fn scalar(&mut self, q: &ast::Quantity, slot: &Slot) -> Option<f64> {
        let v = self.quantity(q, slot)?;
        if let [x] = v.as_slice() {
            return Some(*x);
        }
        self.push(
            Diagnostic::error(
                "task::ir::dimension_mismatch",
                format!("{} is one number, not a vector", slot.what),
                qspan(q),
            )
            .with_label("a vector")
            .with_help("write a single number"),
        );
        None
    }

    /// Checks a law's name and its arguments' names against `known` (name, arguments).
    fn law_name(&mut self, law: &ast::Law, known: &[(&str, &[&str])], what: &str) -> bool {
        let names: Vec<&str> = known.iter().map(|(n, _)| *n).collect();
        let Some((_, args)) = known.iter().find(|(n, _)| *n == law.name.name) else {
            self.push(names::unknown(what, &law.name, &names));
            return false;
        };
        let mut ok = true;
        for a in &law.args {
            if !args.contains(&a.key.name.as_str()) {
                let d = names::unknown(&format!("`{}` argument", law.name.name), &a.key, args);
                self.push(d);
                ok = false;
            }
        }
        ok
    }

    /// A law's arguments in SI with their spans, in written order (repeats reported), and its
    /// `tau`. Each argument's unit is checked against [`law_arg_dims`].
    fn law(&mut self, law: &ast::Law) -> (Vec<(String, f64, Span)>, Option<f64>) {
        let mut args: Vec<(String, f64, Span)> = Vec::new();
        let mut tau = None;
        let mut seen_tau = false;
        for a in &law.args {
            if args.iter().any(|(k, _, _)| *k == a.key.name) || (seen_tau && a.key.name == "tau") {
                self.duplicate(&a.key.name, a.key.span);
                continue;
            }
            let what = format!("`{}`", a.key.name);
            if a.key.name == "tau" {
                seen_tau = true;
                let slot = Slot {
                    what: &what,
                    dims: &[Dim::Time],
                    required: true,
                };
                tau = self
                    .scalar(&a.value, &slot)
                    .filter(|v| self.time(*v, "`tau`", &a.value));
                continue;
            }
            let slot = Slot {
                what: &what,
                dims: law_arg_dims(&a.key.name),
                required: false,
            };
            if let Some(v) = self.scalar(&a.value, &slot) {
                args.push((a.key.name.clone(), v, qspan(&a.value)));
            }
        }
        (args, tau)
    }

    /// Checks the argument `key` of `args` with `ok`, else gives `default`.
    fn law_arg(
        &mut self,
        args: &[(String, f64, Span)],
        key: &str,
        default: f64,
        ok: impl Fn(f64) -> bool,
        range: &str,
    ) -> f64 {
        match args.iter().find(|(k, _, _)| k == key) {
            Some((_, v, span)) => {
                let what = format!("`{key}`");
                if self.in_range(ok(*v), &what, &ranges::num(*v), range, *span) {
                    *v
                } else {
                    default
                }
            }
            None => default,
        }
    }

    /// The phase law `law`, defaults filled; `None` for a name not in [`PHASE_LAWS`].
    fn phase_law(&mut self, law: &ast::Law) -> (Option<ir::PhaseLaw>, Option<f64>) {
        let (args, tau) = self.law(law);
        let lowered = match law.name.name.as_str() {
            "linear" => Some(ir::PhaseLaw::Linear),
            "reverse" => Some(ir::PhaseLaw::Reverse),
            "at_goal" => Some(ir::PhaseLaw::AtGoal),
            "hold" => Some(ir::PhaseLaw::Hold {
                x: self.law_arg(&args, "x", 0.0, |v| (0.0..=1.0).contains(&v), "in [0, 1]"),
            }),
            "second_order" => Some(ir::PhaseLaw::SecondOrder {
                alpha: self.law_arg(
                    &args,
                    "alpha",
                    4.0,
                    |v| v > 0.0 && v <= ranges::MAX_ALPHA,
                    &format!("positive and at most {}", ranges::MAX_ALPHA),
                ),
            }),
            _ => None,
        };
        (lowered, tau)
    }

    /// The duration law `law`, defaults filled; `None` for a name not in [`DURATION_LAWS`].
    fn duration_law(&mut self, law: &ast::Law) -> Option<ir::DurationLaw> {
        let (args, _) = self.law(law);
        let non_negative = |v: f64| v >= 0.0;
        match law.name.name.as_str() {
            "constant" => Some(ir::DurationLaw::Constant),
            "stretch" => Some(ir::DurationLaw::Stretch {
                gain: self.law_arg(&args, "gain", 10.0, non_negative, "at least 0"),
                threshold: self.law_arg(&args, "threshold", 0.01, non_negative, "at least 0"),
                relax: self.law_arg(&args, "relax", 1.0, non_negative, "at least 0"),
                max_factor: self.law_arg(&args, "max_factor", 3.0, |v| v >= 1.0, "at least 1"),
            }),
            _ => None,
        }
    }

    fn run(&mut self, block: Option<&ast::RunBlock>) -> Option<ir::Run> {
        let mut rate = None;
        let mut rate_span = None;
        let mut duration = None;
        let mut phase: Option<(Option<ir::PhaseLaw>, Option<f64>)> = None;
        let mut phase_span = None;
        let mut law = None;
        let mut objective = ir::Objective::Coupled;
        let mut start = None;
        let mut start_spans = Vec::new();
        let mut seen: Vec<&str> = Vec::new();
        let mut ok = true;
        for s in block.map_or(&[][..], |b| &b.settings[..]) {
            let key = match &s.kind {
                RunSettingKind::Rate(_) => "rate",
                RunSettingKind::Duration(_) => "duration",
                RunSettingKind::Phase(_) => "phase",
                RunSettingKind::DurationLaw(_) => "duration_law",
                RunSettingKind::Objective(_) => "objective",
                RunSettingKind::Start(_) => "start",
            };
            if seen.contains(&key) {
                self.duplicate(key, s.keyword_span);
                continue;
            }
            seen.push(key);
            match &s.kind {
                RunSettingKind::Rate(q) => {
                    let slot = Slot {
                        what: "`rate`",
                        dims: &[Dim::PerTime],
                        required: true,
                    };
                    rate = self.scalar(q, &slot).filter(|v| self.rate(*v, q));
                    rate_span = Some(s.span);
                    ok &= rate.is_some();
                    self.rate_hz = rate;
                }
                RunSettingKind::Duration(q) => {
                    let slot = Slot {
                        what: "`duration`",
                        dims: &[Dim::Time],
                        required: true,
                    };
                    duration = self
                        .scalar(q, &slot)
                        .filter(|v| self.time(*v, "`duration`", q));
                    ok &= duration.is_some();
                }
                RunSettingKind::Phase(l) => {
                    ok &= self.law_name(l, PHASE_LAWS, "phase law");
                    phase = Some(self.phase_law(l));
                    phase_span = Some(l.span);
                }
                RunSettingKind::DurationLaw(l) => {
                    ok &= self.law_name(l, DURATION_LAWS, "duration law");
                    law = self.duration_law(l);
                }
                RunSettingKind::Start(q) => {
                    let slot = Slot {
                        what: "`start`",
                        dims: &[],
                        required: false,
                    };
                    let n = self.robot.dof();
                    match self.quantity(q, &slot) {
                        Some(v) if v.len() == n || n == 0 => {
                            start_spans = match &q.value {
                                ast::QuantityValue::Vector(vector)
                                    if vector.elements.len() == v.len() =>
                                {
                                    vector.elements.iter().map(|e| e.span).collect()
                                }
                                _ => vec![qspan(q); v.len()],
                            };
                            start = Some(v);
                        }
                        Some(v) => {
                            self.push(
                                Diagnostic::error(
                                    "task::ir::dimension_mismatch",
                                    format!(
                                        "`start` has {} values, but the robot has {n} joints",
                                        v.len()
                                    ),
                                    qspan(q),
                                )
                                .with_label(format!("{} values", v.len()))
                                .with_help(format!(
                                    "give one position per joint, in the robot's joint order ({})",
                                    self.robot.joints.join(", ")
                                )),
                            );
                            ok = false;
                        }
                        None => ok = false,
                    }
                }
                RunSettingKind::Objective(name) => match name.name.as_str() {
                    "coupled" => objective = ir::Objective::Coupled,
                    "thesis" => objective = ir::Objective::Thesis,
                    "projected" => objective = ir::Objective::Projected,
                    _ => {
                        self.push(names::unknown("objective", name, &vocab::OBJECTIVES));
                        ok = false;
                    }
                },
            }
        }
        if block.is_some_and(|b| ast::any_may_be(&b.broken, "rate", &ast::RUN_KEYWORDS)) {
            // The rate written did not parse: gains are not checked against a default.
            self.rate_hz = None;
        }
        let rate_hz = rate.unwrap_or(DEFAULT_RATE_HZ);
        let (law_of_phase, tau) = phase.unwrap_or((Some(ir::PhaseLaw::Linear), None));
        let phase = ir::Phase {
            law: law_of_phase.unwrap_or(ir::PhaseLaw::Linear),
            tau_s: tau.or(duration),
        };
        if let (ir::PhaseLaw::SecondOrder { alpha }, Some(tau), Some(span), Some(hz)) =
            (&phase.law, phase.tau_s, phase_span, self.rate_hz)
        {
            self.second_order_step(*alpha, tau, 1.0 / hz, span);
        }
        ok.then(|| ir::Run {
            rate_hz,
            rate_span,
            dt_s: 1.0 / rate_hz,
            duration_s: duration,
            phase,
            duration_law: law.unwrap_or(ir::DurationLaw::Constant),
            objective,
            start,
            start_spans,
        })
    }
}

/// The dimensions a law argument other than `tau` may be written in (empty: no unit).
/// `threshold` is a tracking error, in the task's unit (m or rad); `relax` a rate.
fn law_arg_dims(key: &str) -> &'static [Dim] {
    match key {
        "threshold" => &[Dim::Length, Dim::Angle],
        "relax" => &[Dim::PerTime],
        _ => &[],
    }
}
