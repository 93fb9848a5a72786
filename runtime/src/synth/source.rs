//! A task's reference sources: constants, `init`, `fn(t)`, scene objects, admittance from the
//! wrench slot, DMPs and DMP-MPC on the program's phase clock (the part of [`Synth`] that maps
//! `ir::Source`).

use super::*;
use crate::reference;

impl Synth<'_> {
    pub(super) fn source(
        &mut self,
        t: &ir::Task,
        source: &Source,
        full: usize,
        which: Which,
    ) -> Option<Box<dyn Reference>> {
        let frame_axes = |s: &mut Self, what: &str| {
            s.error(
                "task::run::unsupported",
                format!(
                    "task `{}`: a {what} on axes of the task frame (`frame.…`) cannot run yet",
                    t.name
                ),
                t.span,
                "use world axes (`world.…`) for constant and function references, or `zero`/`init`",
            );
        };
        match source {
            Source::Zero => Some(Box::new(Constant(vec![0.0; full]))),
            Source::Init => Some(Box::new(Init::default())),
            Source::Constant(values) => {
                if values.iter().all(|v| *v == 0.0) {
                    return Some(Box::new(Constant(vec![0.0; full])));
                }
                let Some(rows) = Self::rows(t, which) else {
                    frame_axes(self, "constant");
                    return None;
                };
                let rows = self.block_rows(t, rows, values.len())?;
                Some(Box::new(reference::Scatter::new(
                    Box::new(Constant(values.clone())),
                    rows,
                    full,
                )))
            }
            Source::Function {
                param: _,
                body,
                si_scale,
            } => {
                let Some(rows) = Self::rows(t, which) else {
                    frame_axes(self, "function of time");
                    return None;
                };
                let exprs = fn_exprs(body, rows.len());
                let rows = self.block_rows(t, rows, exprs.len())?;
                Some(Box::new(reference::Scatter::new(
                    Box::new(reference::Function::new(exprs, *si_scale)),
                    rows,
                    full,
                )))
            }
            Source::Object { name, offset, span } => {
                if matches!(t.axes, ir::Axes::Joints(_)) {
                    self.error(
                        "task::run::unsupported",
                        format!(
                            "task `{}`: a joint task cannot take a scene object as its reference",
                            t.name
                        ),
                        *span,
                        "use `object(…)` on a Cartesian position or pose task",
                    );
                    return None;
                }
                let p = self.object(t, name, *span)?;
                Some(Box::new(reference::PositionGoal::new([
                    p[0] + offset[0],
                    p[1] + offset[1],
                    p[2] + offset[2],
                ])))
            }
            Source::Blocks {
                position,
                orientation,
            } if matches!(**position, Source::Function { .. })
                && matches!(**orientation, Source::Function { .. })
                && Self::rows(t, Which::Linear).is_some()
                && Self::rows(t, Which::Angular).is_some() =>
            {
                // Two `fn(t)` blocks: one tape for both, so what they share (a path's s(t)) is
                // computed once. The same operations on the same inputs give the same values
                // as two tapes, and one Scatter over both blocks' rows the same sample as
                // `Blocks` of two.
                let (mut exprs, mut scales, mut rows) = (Vec::new(), Vec::new(), Vec::new());
                let mut fits = true;
                for (block, which) in [(position, Which::Linear), (orientation, Which::Angular)] {
                    let Source::Function { body, si_scale, .. } = &**block else {
                        continue;
                    };
                    let block_rows = Self::rows(t, which).unwrap_or_default();
                    let e = fn_exprs(body, block_rows.len());
                    fits &= e.len() == block_rows.len();
                    scales.extend(std::iter::repeat_n(*si_scale, e.len()));
                    exprs.extend(e);
                    rows.extend(block_rows);
                }
                if !fits {
                    // A block whose values do not fit its axes: each block's own diagnostic.
                    let p = self.source(t, position, full, Which::Linear);
                    let o = self.source(t, orientation, full, Which::Angular);
                    return Some(Box::new(reference::Blocks::new(p?, o?)));
                }
                Some(Box::new(reference::Scatter::new(
                    Box::new(reference::Function::with_scales(exprs, scales)),
                    rows,
                    full,
                )))
            }
            Source::Blocks {
                position,
                orientation,
            } => {
                let p = self.source(t, position, full, Which::Linear);
                let o = self.source(t, orientation, full, Which::Angular);
                Some(Box::new(reference::Blocks::new(p?, o?)))
            }
            Source::FtSensor(a) => Some(Box::new(reference::Admittance::new(
                admittance_settings(a),
                self.wrench.clone(),
            ))),
            Source::Dmp {
                dmp,
                part,
                goal,
                span,
            } => self.dmp(
                t,
                DmpUse {
                    index: *dmp,
                    part: *part,
                    goal: goal.as_ref(),
                    mpc: None,
                    span: *span,
                },
                full,
            ),
            Source::DmpMpc {
                dmp,
                part,
                horizon,
                step_s,
                goal,
                span,
            } => self.dmp(
                t,
                DmpUse {
                    index: *dmp,
                    part: *part,
                    goal: goal.as_ref(),
                    mpc: Some((*horizon, *step_s)),
                    span: *span,
                },
                full,
            ),
        }
    }

    /// Checks that `count` values fit `rows`.
    fn block_rows(&mut self, t: &ir::Task, rows: Vec<usize>, count: usize) -> Option<Vec<usize>> {
        if count == rows.len() {
            return Some(rows);
        }
        self.error(
            "task::run::dimension",
            format!(
                "task `{}`: the reference has {count} values for {} selected axes",
                t.name,
                rows.len()
            ),
            t.span,
            "give one value per selected axis",
        );
        None
    }

    /// The position of the object `name`, referred to at `span`.
    fn object(&mut self, t: &ir::Task, name: &str, span: Span) -> Option<[f64; 3]> {
        if let Some(o) = self.inputs.objects.iter().find(|o| o.name == name) {
            return Some(o.position);
        }
        let mut names: Vec<&str> = Vec::new();
        for o in self.inputs.objects {
            if !names.contains(&o.name.as_str()) {
                names.push(&o.name);
            }
        }
        let (message, help) = if self.inputs.every_scene {
            (
                format!("task `{}`: no scene has an object `{name}`", t.name),
                format!(
                    "the scenes' objects are {}; `--scene NAME` checks against one scene",
                    names.join(", ")
                ),
            )
        } else {
            (
                format!("task `{}`: the scene has no object `{name}`", t.name),
                if names.is_empty() {
                    "this scene has no objects; pick another with --scene".to_string()
                } else {
                    format!(
                        "the scene's objects are {}; or pick another scene with --scene",
                        names.join(", ")
                    )
                },
            )
        };
        self.error("task::run::object", message, span, &help);
        None
    }

    fn dmp(&mut self, t: &ir::Task, u: DmpUse<'_>, full: usize) -> Option<Box<dyn Reference>> {
        let DmpUse {
            index,
            part,
            goal,
            mpc,
            span,
        } = u;
        let decl = self.program.dmps.get(index)?;
        let primitive = match self.inputs.dmps.get(index) {
            Some(Some(p)) => *p,
            // Its file could not be loaded: the caller has reported that at the declaration.
            Some(None) => return None,
            None => {
                self.error(
                    "task::run::dmp",
                    format!("the DMP `{}` was not loaded", decl.name),
                    decl.span,
                    "load every DMP the program declares",
                );
                return None;
            }
        };
        let clock = self.clock.clone()?;
        let joint = matches!(t.axes, ir::Axes::Joints(_));
        let wants_orientation = match part {
            DmpPart::Orientation => true,
            DmpPart::Position => false,
            DmpPart::All => !joint && primitive.orientation().is_some(),
        };
        let wants_position = match part {
            DmpPart::Position => true,
            DmpPart::Orientation => false,
            DmpPart::All => primitive.position().is_some(),
        };
        let name = &decl.name;
        let kind = primitive.kind().name();
        // Every problem of the source is reported before giving up.
        let mut ok = true;
        if wants_orientation && primitive.orientation().is_none() {
            self.error(
                "task::run::dmp",
                format!(
                    "task `{}`: the DMP `{name}` is a {kind} DMP and has no orientation",
                    t.name
                ),
                span,
                "teach it with orientation columns (`taskc dmp fit --orientation qw,qx,qy,qz`)",
            );
            ok = false;
        }
        if wants_position && primitive.position().is_none() {
            self.error(
                "task::run::dmp",
                format!(
                    "task `{}`: the DMP `{name}` is a {kind} DMP and has no position",
                    t.name
                ),
                span,
                "use `.orientation` on an orientation task",
            );
            ok = false;
        }
        if joint && wants_orientation {
            self.error(
                "task::run::dmp",
                format!(
                    "task `{}`: a joint task cannot follow the orientation of `{name}`",
                    t.name
                ),
                span,
                "use a positional DMP of the joints",
            );
            ok = false;
        }
        if mpc.is_some() && wants_orientation && !wants_position {
            self.error(
                "task::run::unsupported",
                format!("task `{}`: `dmp_mpc` plans positions only; the orientation of `{name}` cannot run under MPC", t.name),
                span,
                "use `dmp(…)` for the orientation (as in Table 3.3: `orientation: dmp(grasp.orientation)`)",
            );
            ok = false;
        }
        let mut position = primitive.position().cloned();
        if let Some(p) = position.as_ref() {
            let need = if joint { t.dim } else { 3 };
            if wants_position && p.dof() != need {
                self.error(
                    "task::run::dmp",
                    format!(
                        "task `{}`: the DMP `{name}` has {} position DoF, the task needs {need}",
                        t.name,
                        p.dof()
                    ),
                    span,
                    if joint {
                        "teach the DMP on the task's joints, one column per joint"
                    } else {
                        "a Cartesian task takes a 3-DoF (x, y, z) positional DMP"
                    },
                );
                ok = false;
            }
        }
        if let Some(g) = goal {
            if !wants_position {
                self.error(
                    "task::run::dmp",
                    format!(
                        "task `{}`: an object goal moves a position; this source uses no position",
                        t.name
                    ),
                    g.span,
                    "put `goal: object(…)` on the position DMP",
                );
                ok = false;
            }
            match self.object(t, &g.name, g.span) {
                Some(o) if ok => {
                    let target = [o[0] + g.offset[0], o[1] + g.offset[1], o[2] + g.offset[2]];
                    if let Some(p) = position.as_mut()
                        && !p.set_goal(&target)
                    {
                        self.error(
                            "task::run::dmp",
                            format!(
                                "task `{}`: the goal of `{name}` cannot be moved to `{}` at [{:.3}, {:.3}, {:.3}] m",
                                t.name, g.name, target[0], target[1], target[2]
                            ),
                            g.span,
                            "a DMP's new goal needs one finite value per position DoF",
                        );
                        return None;
                    }
                }
                _ => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let position = if wants_position { position } else { None };
        if let Some((horizon, step)) = mpc {
            let p = position?;
            let dt = self.program.run.dt_s;
            let b = &t.bounds;
            let pair =
                |b: &Option<ir::Bound>| b.as_ref().map(|b| (b.lower.clone(), b.upper.clone()));
            let config = MpcConfig {
                horizon,
                step,
                hard: Limits {
                    position: pair(&b.position),
                    velocity: pair(&b.velocity),
                    acceleration: pair(&b.acceleration),
                },
                substeps: ((step / dt).round() as usize).max(1),
                ..MpcConfig::default()
            };
            let mpc = match DmpMpc::new(p, config) {
                Ok(m) => m,
                Err(e) => {
                    self.error(
                        "task::run::dmp",
                        format!(
                            "task `{}`: the DMP-MPC of `{name}` cannot be set up: {e}",
                            t.name
                        ),
                        span,
                        "check the task's bounds and the `horizon`/`step` arguments",
                    );
                    return None;
                }
            };
            let source = DmpMpcSource::new(mpc, Arc::clone(&clock), 0, true);
            if wants_orientation {
                // A pose DMP under MPC: the MPC plans the position (it knows no orientation
                // limits); the orientation follows the DMP on the same phase.
                let orientation = primitive.orientation().cloned();
                return Some(Box::new(reference::Blocks::new(
                    Box::new(source),
                    Box::new(PoseDmpSource::new(None, orientation, clock)),
                )));
            }
            return Some(if joint {
                let rows = match &t.axes {
                    ir::Axes::Joints(j) => j.clone(),
                    ir::Axes::Cartesian { .. } => Vec::new(),
                };
                Box::new(reference::Scatter::new(Box::new(source), rows, full))
            } else {
                Box::new(source)
            });
        }
        if joint {
            let rows = match &t.axes {
                ir::Axes::Joints(j) => j.clone(),
                ir::Axes::Cartesian { .. } => Vec::new(),
            };
            let p = position?;
            return Some(Box::new(reference::Scatter::new(
                Box::new(DmpSource::new(p, clock, 0, true)),
                rows,
                full,
            )));
        }
        let orientation = if wants_orientation {
            primitive.orientation().cloned()
        } else {
            None
        };
        match (position, orientation) {
            (Some(p), None) => Some(Box::new(DmpSource::new(p, clock, 0, true))),
            (p, o) => Some(Box::new(PoseDmpSource::new(p, o, clock))),
        }
    }
}

/// A `dmp(…)` or `dmp_mpc(…)` source of a task, as synthesis reads it.
struct DmpUse<'a> {
    /// Index into the program's DMPs.
    index: usize,
    /// The part used.
    part: DmpPart,
    /// A new goal at a scene object.
    goal: Option<&'a ir::ObjectGoal>,
    /// `dmp_mpc`'s horizon (steps) and step (s).
    mpc: Option<(usize, f64)>,
    /// The source as written.
    span: Span,
}

/// The runtime's admittance settings of an IR `ft_sensor`.
fn admittance_settings(a: &ir::Admittance) -> reference::AdmittanceSettings {
    reference::AdmittanceSettings {
        level: match a.level {
            ir::AdmittanceLevel::Velocity => reference::AdmittanceLevel::Velocity,
            ir::AdmittanceLevel::Acceleration => reference::AdmittanceLevel::Acceleration,
        },
        deadband: a.deadband,
        admittance: a.admittance,
        inertia: a.inertia,
        damping: a.damping,
    }
}

/// A `fn(t)` body's expressions for `rows` selected axes: a scalar body once per axis (at least
/// once, so that a count mismatch is reported), a vector body as written.
fn fn_exprs(body: &ir::FnBody, rows: usize) -> Vec<ir::Expr> {
    match body {
        ir::FnBody::Scalar(e) => vec![e.clone(); rows.max(1)],
        ir::FnBody::Vector(v) => v.clone(),
    }
}
