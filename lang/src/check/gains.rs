//! A task's gains: plain `gains` for every block, `gains.linear` / `gains.angular` overriding.

use super::Checker;
use super::stability::Written;
use super::tasks::{block_len, gain_index};
use super::units::{Dim, Slot, qspan};
use crate::Diagnostic;
use crate::ast::{self, GainName};
use crate::ir::{self, TaskKind};

/// Defaults of M, D, K: an omitted gain is 0, as the thesis's tables read (`(0, 80, 0)` is
/// written `gains D 80`).
const DEFAULTS: [f64; 3] = [0.0, 0.0, 0.0];

/// M, D, K of one property, each with the span of the gain (`D 80`) that gave it.
type Triple = [Option<(Vec<f64>, crate::Span)>; 3];

impl Checker<'_> {
    /// Evaluates one gains property: M, D, K each with `len` values, if given.
    fn gain_prop(&mut self, g: &ast::Gains, len: usize) -> Triple {
        let mut out: Triple = [None, None, None];
        let mut seen = [false; 3];
        for gain in &g.gains {
            let i = gain_index(gain.name);
            let letter = ["M", "D", "K"][i];
            if std::mem::replace(&mut seen[i], true) {
                self.duplicate(letter, gain.name_span);
                continue;
            }
            let dims: &[Dim] = match gain.name {
                GainName::M => &[],
                GainName::D => &[Dim::PerTime],
                GainName::K => &[Dim::PerTime2],
            };
            let what = format!("the gain `{letter}`");
            let slot = Slot {
                what: &what,
                dims,
                required: false,
            };
            let Some(v) = self.quantity(&gain.value, &slot) else {
                continue;
            };
            let Some(v) = self.fit(v, len, qspan(&gain.value), &what) else {
                continue;
            };
            let bad = v.iter().any(|x| *x < 0.0 || !x.is_finite());
            if bad {
                // Eq. 2.36: M, D and K are non-negative.
                let need = "zero or positive";
                self.push(
                    Diagnostic::error(
                        "task::ir::negative_gain",
                        format!("the gain `{letter}` must be {need}"),
                        qspan(&gain.value),
                    )
                    .with_label(format!("not {need}"))
                    .with_help(format!("give `{letter}` a {need} value")),
                );
                continue;
            }
            // From the letter to the value's end (`gain.span` takes the whitespace after it).
            let span = qspan(&gain.value);
            out[i] = Some((
                v,
                crate::Span::new(span.file, gain.name_span.start, span.end),
            ));
        }
        out
    }

    /// The task's gains, one value per selected axis, and where each axis's D and K were
    /// written (for [`Checker::gains_at_rate`]).
    pub(crate) fn gains(
        &mut self,
        kind: TaskKind,
        axes: &ir::Axes,
        props: [Option<&ast::Gains>; 3],
    ) -> (ir::Gains, Vec<Written>) {
        let len = block_len(axes);
        let [plain, lin, ang] = props;
        let plain = plain.map(|g| self.gain_prop(g, len));
        let mut blocks: Vec<Option<Triple>> = Vec::new();
        for (b, g) in [
            (ast::GainBlock::Linear, lin),
            (ast::GainBlock::Angular, ang),
        ] {
            let Some(g) = g else {
                blocks.push(None);
                continue;
            };
            let fits = match kind {
                TaskKind::JointPosition => false,
                TaskKind::CartesianPosition => b == ast::GainBlock::Linear,
                TaskKind::CartesianOrientation => b == ast::GainBlock::Angular,
                _ => true,
            };
            if !fits {
                let name = if b == ast::GainBlock::Linear {
                    "gains.linear"
                } else {
                    "gains.angular"
                };
                let span = match (g.gains.first(), g.gains.last()) {
                    (Some(a), Some(b)) => {
                        crate::Span::new(a.span.file, a.name_span.start, qspan(&b.value).end)
                    }
                    _ => crate::Span::default(),
                };
                self.push(
                    Diagnostic::error(
                        "task::ir::gains_do_not_fit",
                        format!(
                            "a `{}` task has no block for `{name}`: these gains are ignored",
                            kind.as_str()
                        ),
                        span,
                    )
                    .with_label("ignored")
                    .with_help("delete them, or use plain `gains`, which applies to every block")
                    .with_severity(crate::Severity::Warning),
                );
                blocks.push(None);
                continue;
            }
            blocks.push(Some(self.gain_prop(g, len)));
        }
        // A gain of the block's own property, else of plain `gains`, else the default; with
        // the property it came from (0 plain, 1 linear, 2 angular) and its span.
        let pick = |block: Option<(usize, &Triple)>, i: usize| {
            block
                .and_then(|(p, b)| b[i].clone().map(|(v, s)| (v, Some((p, s)))))
                .or_else(|| {
                    let p = plain.as_ref()?;
                    p[i].clone().map(|(v, s)| (v, Some((0, s))))
                })
                .unwrap_or_else(|| (vec![DEFAULTS[i]; len], None))
        };
        let mut out = ir::Gains {
            m: Vec::new(),
            d: Vec::new(),
            k: Vec::new(),
        };
        let mut written = Vec::new();
        let mut add = |block: Option<(usize, &Triple)>, select: &[bool]| {
            let [m, d, k] = [pick(block, 0), pick(block, 1), pick(block, 2)];
            for (j, on) in select.iter().enumerate() {
                if *on {
                    out.m.push(m.0.get(j).copied().unwrap_or(DEFAULTS[0]));
                    out.d.push(d.0.get(j).copied().unwrap_or(DEFAULTS[1]));
                    out.k.push(k.0.get(j).copied().unwrap_or(DEFAULTS[2]));
                    written.push(Written { d: d.1, k: k.1 });
                }
            }
        };
        let block = |b: usize| blocks.get(b).and_then(Option::as_ref).map(|t| (b + 1, t));
        match axes {
            ir::Axes::Cartesian { linear, angular } => {
                add(block(0), &linear.select);
                add(block(1), &angular.select);
            }
            ir::Axes::Joints(j) => add(None, &vec![true; j.len()]),
        }
        (out, written)
    }
}
