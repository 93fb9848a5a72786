//! A force task's stiffness: `spring` on `force.indirect` (the spring between the virtual and
//! the physical frame, Eq. 3.4), `stiffness` on `force.measured` (the contact stiffness its
//! Jacobian assumes, ξ̇ ≈ K_c·J·q̇).
//!
//! Each property takes one value per block, its unit saying which: `N/m` the force rows,
//! `Nm/rad` the torque rows (`spring 2000 N/m`, `stiffness 500 N/m, 20 Nm/rad`); a block not
//! written keeps its default ([`ir::Stiffness::SPRING`], [`ir::Stiffness::CONTACT`]).
//!
//! | mistake | diagnostic |
//! |---|---|
//! | the property on another task type | `task::ir::property_does_not_fit`, naming the right one |
//! | no unit, or a unit of another dimension | `task::ir::missing_unit`, `task::ir::wrong_unit` |
//! | a vector | `task::ir::dimension_mismatch` |
//! | a block given twice | `task::ir::duplicate_property` |
//! | outside [`MIN_STIFFNESS`, `MAX_STIFFNESS`] (zero and negatives included) | `task::ir::out_of_range` |

use super::Checker;
use super::ranges::{MAX_STIFFNESS, MIN_STIFFNESS, num};
use super::units::{Dim, Slot, lookup, qspan};
use crate::ast::{self, PropKind};
use crate::ir::{self, TaskKind};
use crate::{Diagnostic, Span};

/// What a stiffness property is called, on which task type, and what it means there.
struct Which {
    keyword: &'static str,
    kind: TaskKind,
    meaning: &'static str,
    help: &'static str,
}

const STIFFNESS: Which = Which {
    keyword: "stiffness",
    kind: TaskKind::ForceMeasured,
    meaning: "the contact stiffness a `force.measured` task assumes",
    help: "the contact `stiffness` it assumes",
};
const SPRING: Which = Which {
    keyword: "spring",
    kind: TaskKind::ForceIndirect,
    meaning: "the spring of a `force.indirect` task",
    help: "its `spring` (between the virtual and the physical frame)",
};

impl Checker<'_> {
    /// The task's stiffness in SI with the defaults filled (`None` for a motion task), after
    /// checking its `stiffness` and `spring` properties; `None` too after an error.
    pub(super) fn stiffness(
        &mut self,
        kind: TaskKind,
        stiffness: Option<&ast::Prop>,
        spring: Option<&ast::Prop>,
    ) -> Option<ir::Stiffness> {
        let mut out = ir::Stiffness::default_for(kind);
        for (which, prop) in [(&STIFFNESS, stiffness), (&SPRING, spring)] {
            let Some(prop) = prop else { continue };
            let (PropKind::Stiffness(values) | PropKind::Spring(values)) = &prop.kind else {
                continue;
            };
            if kind != which.kind {
                // From the keyword to the last value (the property's span takes the blanks
                // after it).
                let end = values
                    .values
                    .last()
                    .map_or(prop.keyword_span.end, |q| qspan(q).end);
                let span = Span::new(prop.keyword_span.file, prop.keyword_span.start, end);
                self.does_not_fit(which, kind, span);
                continue;
            }
            if let Some(s) = out.as_mut() {
                self.values(which, values, s);
            }
        }
        out
    }

    fn does_not_fit(&mut self, which: &Which, kind: TaskKind, span: Span) {
        let other = if which.keyword == "stiffness" {
            &SPRING
        } else {
            &STIFFNESS
        };
        let help = if kind == other.kind {
            format!(
                "a `{}` task's stiffness is {}: write `{}` in place of `{}`",
                kind.as_str(),
                other.help,
                other.keyword,
                which.keyword
            )
        } else {
            format!(
                "only `{}` tasks have a `{}`; delete the line",
                which.kind.as_str(),
                which.keyword
            )
        };
        self.push(
            Diagnostic::error(
                "task::ir::property_does_not_fit",
                format!(
                    "`{}` is {}, but this task is a `{}`",
                    which.keyword,
                    which.meaning,
                    kind.as_str()
                ),
                span,
            )
            .with_label("does not fit this task")
            .with_help(help),
        );
    }

    /// The written values into `s`, each by its unit's block.
    fn values(&mut self, which: &Which, values: &ast::Stiffness, s: &mut ir::Stiffness) {
        let what = format!("`{}`", which.keyword);
        let slot = Slot {
            what: &what,
            dims: &[Dim::LinStiffness, Dim::AngStiffness],
            required: true,
        };
        let mut seen = [false; 2];
        for q in &values.values {
            let Some(v) = self.scalar(q, &slot) else {
                continue;
            };
            // The parser reported a unit it does not know; nothing to tell the block by.
            let Some((dim, _)) = q.unit.as_ref().and_then(|u| lookup(&u.text)) else {
                continue;
            };
            let (block, unit, rows) = if dim == Dim::AngStiffness {
                (1, "Nm/rad", "torque rows")
            } else {
                (0, "N/m", "force rows")
            };
            if std::mem::replace(&mut seen[block], true) {
                self.push(
                    Diagnostic::error(
                        "task::ir::duplicate_property",
                        format!("{what} gives the {rows} twice"),
                        qspan(q),
                    )
                    .with_label("given again here")
                    .with_help(format!(
                        "write one value in `N/m` (force rows) and at most one in `Nm/rad` \
                         (torque rows), as in `{} 1000 N/m, 1000 Nm/rad`",
                        which.keyword
                    )),
                );
                continue;
            }
            let ok = (MIN_STIFFNESS..=MAX_STIFFNESS).contains(&v);
            let range = format!(
                "from {} to {} {unit}",
                num(MIN_STIFFNESS),
                num(MAX_STIFFNESS)
            );
            let shown = format!("{} {unit}", num(v));
            if !self.in_range(ok, &what, &shown, &range, qspan(q)) {
                continue;
            }
            if block == 0 {
                s.force = v;
            } else {
                s.torque = v;
            }
        }
    }
}
