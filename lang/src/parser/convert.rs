//! Pest pairs → owned AST, right after a chunk parsed.
//!
//! The shapes of the pairs are fixed by the grammar, so nothing here should fail; where a
//! shape is not what the grammar promises, the item is dropped with a `task::syntax::internal`
//! diagnostic instead of a panic. The checks that need the text of one token (known units,
//! known functions, finite numbers, expression size) report here and, except for the last,
//! keep the item.

use pest::iterators::Pair;

mod expr;
mod robot;
mod source;

use super::Rule;
use super::recover::Cut;
use crate::Span;
use crate::ast::*;
use crate::diagnostic::Diagnostic;

/// The units the language knows (checking converts them to SI).
pub(crate) const KNOWN_UNITS: [&str; 27] = [
    "m", "rad", "deg", "s", "ms", "Hz", "N", "Nm", "m/s", "m/s^2", "rad/s", "rad/s^2", "deg/s",
    "deg/s^2", "N/s", "Nm/s", "1/s", "1/s^2", "1/ms", "kg", "kgm^2", "Ns/m", "Nms/rad", "m/Ns",
    "rad/Nms", "N/m", "Nm/rad",
];

/// The item could not be built; its diagnostic is already recorded.
pub(super) struct Reported;

type Conv<T> = Result<T, Reported>;

/// Pairs that carry no information past the grammar: punctuation.
fn is_punctuation(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::lbrace
            | Rule::rbrace
            | Rule::lparen
            | Rule::rparen
            | Rule::lbracket
            | Rule::rbracket
            | Rule::comma
            | Rule::colon
            | Rule::dot
            | Rule::dotdot
            | Rule::path_sep
            | Rule::gt
            | Rule::tilde
            | Rule::EOI
    )
}

/// The children of `pair` that matter, punctuation left out.
fn kids<'i>(pair: &Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> + use<'i> {
    pair.clone()
        .into_inner()
        .filter(|p| !is_punctuation(p.as_rule()))
}

/// Converts one chunk's pairs, appending to `items` and `diags`.
pub(super) struct Converter<'d> {
    file: u32,
    offset: usize,
    diags: &'d mut Vec<Diagnostic>,
    /// The properties the parser left out of this chunk (offsets in the chunk).
    cuts: &'d [Cut],
    /// The chunk's text as written (the parsed one has those properties blanked).
    text: &'d str,
}

impl<'d> Converter<'d> {
    /// A converter for a chunk that starts at byte `offset` of file `file`.
    pub(super) fn new(file: u32, offset: usize, diags: &'d mut Vec<Diagnostic>) -> Self {
        Converter {
            file,
            offset,
            diags,
            cuts: &[],
            text: "",
        }
    }

    /// The same converter, told which properties the parser left out of the chunk, whose
    /// text as written is `text`.
    pub(super) fn with_cuts(self, cuts: &'d [Cut], text: &'d str) -> Self {
        Converter { cuts, text, ..self }
    }

    /// The properties left out of the item `pair` by the parser, as [`Broken`]s.
    fn cuts_in(&self, pair: &Pair<'_, Rule>) -> Vec<Broken> {
        let (start, end) = (pair.as_span().start(), pair.as_span().end());
        self.cuts
            .iter()
            .filter(|c| start <= c.start && c.end <= end)
            .map(|c| {
                let at = |i: usize| u32::try_from(self.offset + i).unwrap_or(u32::MAX);
                Broken {
                    key: c.key.clone(),
                    span: Span::new(self.file, at(c.start), at(c.end)),
                }
            })
            .collect()
    }

    /// Converts the properties (or settings) `pairs` of a body with `convert`; one that does
    /// not convert (its diagnostic recorded) is left out and added to `broken`.
    fn body<'i, T>(
        &mut self,
        pairs: impl Iterator<Item = Pair<'i, Rule>>,
        broken: &mut Vec<Broken>,
        mut convert: impl FnMut(&mut Self, &Pair<'i, Rule>) -> Conv<T>,
    ) -> Vec<T> {
        let mut out = Vec::new();
        for p in pairs {
            match convert(self, &p) {
                Ok(v) => out.push(v),
                Err(Reported) => broken.push(Broken {
                    key: first_word(p.as_str()).to_string(),
                    span: self.span(&p),
                }),
            }
        }
        out
    }

    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        pest_span(self.file, self.offset, pair.as_span())
    }

    fn internal(&mut self, span: Span, what: &str) -> Reported {
        self.diags.push(
            Diagnostic::error(
                "task::syntax::internal",
                format!("internal parser error: {what}"),
                span,
            )
            .with_label("the parser could not build this")
            .with_help("this is a bug in taskc; please report it with the file that caused it"),
        );
        Reported
    }

    /// The next child, which must be a `rule`.
    fn next<'i>(
        &mut self,
        it: &mut impl Iterator<Item = Pair<'i, Rule>>,
        rule: Rule,
        parent: &Pair<'i, Rule>,
    ) -> Conv<Pair<'i, Rule>> {
        match it.next() {
            Some(p) if p.as_rule() == rule => Ok(p),
            Some(p) => {
                let span = self.span(&p);
                Err(self.internal(span, &format!("found {:?}, wanted {rule:?}", p.as_rule())))
            }
            None => {
                let span = self.span(parent);
                Err(self.internal(span, &format!("missing {rule:?}")))
            }
        }
    }

    /// The only child that matters.
    fn only<'i>(&mut self, pair: &Pair<'i, Rule>) -> Conv<Pair<'i, Rule>> {
        match kids(pair).next() {
            Some(p) => Ok(p),
            None => {
                let span = self.span(pair);
                Err(self.internal(span, &format!("empty {:?}", pair.as_rule())))
            }
        }
    }

    fn unexpected(&mut self, pair: &Pair<'_, Rule>) -> Reported {
        let span = self.span(pair);
        self.internal(span, &format!("unexpected {:?}", pair.as_rule()))
    }

    /// Converts a parsed `chunk`, keeping every item that converts; one that does not (its
    /// diagnostic recorded) goes to `dropped`.
    pub(super) fn chunk(
        &mut self,
        chunk: &Pair<'_, Rule>,
        items: &mut Vec<Item>,
        dropped: &mut Vec<Dropped>,
    ) {
        for item in kids(chunk) {
            match self.item(&item) {
                Ok(item) => items.push(item),
                Err(Reported) => {
                    let (start, end) = (item.as_span().start(), item.as_span().end());
                    // The text as written: the parsed one has the left-out properties blanked.
                    let text = self.text.get(start..end).unwrap_or(item.as_str());
                    dropped.push(super::recover::dropped(
                        self.file,
                        self.offset + start,
                        text,
                    ));
                }
            }
        }
    }

    fn item(&mut self, pair: &Pair<'_, Rule>) -> Conv<Item> {
        let inner = self.only(pair)?;
        let span = self.span(&inner);
        let mut it = kids(&inner);
        match inner.as_rule() {
            Rule::use_decl => {
                self.next(&mut it, Rule::kw_use, &inner)?;
                let path = it.map(|p| self.ident(&p)).collect();
                Ok(Item::Use(Use { path, span }))
            }
            Rule::dmp_decl => {
                self.next(&mut it, Rule::kw_dmp, &inner)?;
                let name = self.next(&mut it, Rule::ident, &inner)?;
                self.next(&mut it, Rule::kw_from, &inner)?;
                let path = self.next(&mut it, Rule::string, &inner)?;
                Ok(Item::Dmp(DmpDecl {
                    name: self.ident(&name),
                    path: self.string(&path),
                    span,
                }))
            }
            Rule::robot_decl => self.robot(&inner).map(Item::Robot),
            Rule::task_decl => self.task(&inner).map(Item::Task),
            Rule::priority_decl => self.priority(&inner).map(Item::Priority),
            Rule::run_block => {
                self.next(&mut it, Rule::kw_run, &inner)?;
                let mut broken = self.cuts_in(&inner);
                let settings = self.body(it, &mut broken, Self::run_setting);
                Ok(Item::Run(RunBlock {
                    settings,
                    broken,
                    span,
                }))
            }
            _ => Err(self.unexpected(&inner)),
        }
    }

    fn task(&mut self, pair: &Pair<'_, Rule>) -> Conv<TaskDecl> {
        let mut it = kids(pair);
        self.next(&mut it, Rule::kw_task, pair)?;
        let name = self.next(&mut it, Rule::ident, pair)?;
        let Some(base_pair) = it.next() else {
            return Err(self.unexpected(pair));
        };
        let base = match (base_pair.as_rule(), TaskKind::from_name(base_pair.as_str())) {
            (Rule::task_type | Rule::task_base, Some(kind)) => TaskBase::Type(kind),
            (Rule::task_base, None) => TaskBase::Template(self.ident(&base_pair)),
            _ => return Err(self.unexpected(&base_pair)),
        };
        let base_span = self.span(&base_pair);
        let mut broken = self.cuts_in(pair);
        let (props, body) = match it.next() {
            Some(b) if b.as_rule() == Rule::task_body => {
                (self.body(kids(&b), &mut broken, Self::prop), true)
            }
            Some(other) => return Err(self.unexpected(&other)),
            None => (Vec::new(), false),
        };
        let span = self.span(pair);
        Ok(TaskDecl {
            name: self.ident(&name),
            base,
            base_span,
            props,
            broken,
            body,
            // Without a body the task ends with its base (not with the space after it).
            span: if body {
                span
            } else {
                Span::new(span.file, span.start, base_span.end)
            },
        })
    }

    fn prop(&mut self, pair: &Pair<'_, Rule>) -> Conv<Prop> {
        let inner = self.only(pair)?;
        let mut it = kids(&inner);
        let keyword = match it.next() {
            Some(k) => self.span(&k),
            None => return Err(self.unexpected(&inner)),
        };
        let kind = match inner.as_rule() {
            Rule::frame_prop => {
                let name = self.next(&mut it, Rule::ident, &inner)?;
                PropKind::Frame(self.ident(&name))
            }
            Rule::axes_prop => {
                PropKind::Axes(it.map(|p| self.axes_block(&p)).collect::<Conv<_>>()?)
            }
            Rule::source_prop => {
                let source = self.next(&mut it, Rule::source, &inner)?;
                PropKind::Source(self.source(&source)?)
            }
            Rule::gains_prop => PropKind::Gains(self.gains(it)?),
            Rule::bound_prop => {
                let kind_pair = self.next(&mut it, Rule::bound_kind, &inner)?;
                let kind = match kind_pair.as_str() {
                    "position" => BoundKind::Position,
                    "velocity" => BoundKind::Velocity,
                    "acceleration" => BoundKind::Acceleration,
                    _ => return Err(self.unexpected(&kind_pair)),
                };
                let low = self.next(&mut it, Rule::quantity, &inner)?;
                let high = self.next(&mut it, Rule::quantity, &inner)?;
                PropKind::Bound(Bound {
                    kind,
                    kind_span: self.span(&kind_pair),
                    low: self.quantity(&low)?,
                    high: self.quantity(&high)?,
                })
            }
            Rule::limits_prop => {
                let kind = self.next(&mut it, Rule::limit_kind, &inner)?;
                PropKind::Limits(Limits {
                    kind: LimitKind::Joints,
                    kind_span: self.span(&kind),
                })
            }
            Rule::level_prop => {
                let n = self.next(&mut it, Rule::number, &inner)?;
                PropKind::Level(self.number(&n))
            }
            Rule::feedback_prop => {
                let kind = self.next(&mut it, Rule::feedback_kind, &inner)?;
                PropKind::Feedback(Feedback {
                    kind: if kind.as_str() == "physical" {
                        FeedbackKind::Physical
                    } else {
                        FeedbackKind::Virtual
                    },
                    kind_span: self.span(&kind),
                })
            }
            Rule::stiffness_prop | Rule::spring_prop => {
                let values = it.map(|q| self.quantity(&q)).collect::<Conv<Vec<_>>>()?;
                let s = Stiffness { values };
                if inner.as_rule() == Rule::spring_prop {
                    PropKind::Spring(s)
                } else {
                    PropKind::Stiffness(s)
                }
            }
            _ => return Err(self.unexpected(&inner)),
        };
        Ok(Prop {
            kind,
            keyword_span: keyword,
            span: self.span(&inner),
        })
    }

    fn axes_block(&mut self, pair: &Pair<'_, Rule>) -> Conv<AxesBlock> {
        let inner = self.only(pair)?;
        let mut it = kids(&inner);
        let kind = match inner.as_rule() {
            Rule::joints_block => {
                self.next(&mut it, Rule::kw_joints, &inner)?;
                let rest: Vec<_> = it.collect();
                match rest.first() {
                    Some(p) if p.as_rule() == Rule::kw_all => AxesKind::AllJoints,
                    _ => AxesKind::Joints(rest.iter().map(|p| self.ident(p)).collect()),
                }
            }
            Rule::cartesian_block => {
                let frame = self.next(&mut it, Rule::axis_frame, &inner)?;
                let comps = self.next(&mut it, Rule::axis_components, &inner)?;
                let frame = if frame.as_str() == "world" {
                    AxisFrame::World
                } else {
                    AxisFrame::Task
                };
                AxesKind::Cartesian {
                    frame,
                    components: axis_components(comps.as_str()),
                }
            }
            _ => return Err(self.unexpected(&inner)),
        };
        Ok(AxesBlock {
            kind,
            span: self.span(&inner),
        })
    }

    fn gains<'i>(&mut self, it: impl Iterator<Item = Pair<'i, Rule>>) -> Conv<Gains> {
        let mut block = None;
        let mut gains = Vec::new();
        for p in it {
            match p.as_rule() {
                Rule::gain_block => {
                    let name = self.only(&p)?;
                    block = Some(if name.as_str() == "linear" {
                        GainBlock::Linear
                    } else {
                        GainBlock::Angular
                    });
                }
                Rule::gain => {
                    let mut g = kids(&p);
                    let name = self.next(&mut g, Rule::gain_name, &p)?;
                    let value = self.next(&mut g, Rule::quantity, &p)?;
                    gains.push(Gain {
                        name: match name.as_str() {
                            "M" => GainName::M,
                            "D" => GainName::D,
                            _ => GainName::K,
                        },
                        name_span: self.span(&name),
                        value: self.quantity(&value)?,
                        span: self.span(&p),
                    });
                }
                _ => return Err(self.unexpected(&p)),
            }
        }
        Ok(Gains { block, gains })
    }

    fn priority(&mut self, pair: &Pair<'_, Rule>) -> Conv<PriorityStmt> {
        let span = self.span(pair);
        let mut it = kids(pair);
        self.next(&mut it, Rule::kw_priority, pair)?;
        let Some(inner) = it.next() else {
            return Err(self.unexpected(pair));
        };
        let mut it = kids(&inner);
        match inner.as_rule() {
            Rule::priority_chain => Ok(PriorityStmt::Chain {
                tasks: it.map(|p| self.ident(&p)).collect(),
                span,
            }),
            Rule::priority_soft => {
                let high = self.next(&mut it, Rule::ident, &inner)?;
                let low = self.next(&mut it, Rule::ident, &inner)?;
                let level = self.next(&mut it, Rule::number, &inner)?;
                Ok(PriorityStmt::Soft {
                    high: self.ident(&high),
                    low: self.ident(&low),
                    level: self.number(&level),
                    span,
                })
            }
            Rule::priority_matrix => {
                self.next(&mut it, Rule::kw_matrix, &inner)?;
                let mut rows = Vec::new();
                for row in it {
                    let mut r = kids(&row);
                    let task = self.next(&mut r, Rule::ident, &row)?;
                    let entries = self.next(&mut r, Rule::vector, &row)?;
                    rows.push(MatrixRow {
                        task: self.ident(&task),
                        entries: self.vector(&entries),
                        span: self.span(&row),
                    });
                }
                Ok(PriorityStmt::Matrix { rows, span })
            }
            _ => Err(self.unexpected(&inner)),
        }
    }

    fn run_setting(&mut self, pair: &Pair<'_, Rule>) -> Conv<RunSetting> {
        let inner = self.only(pair)?;
        let mut it = kids(&inner);
        let keyword = match it.next() {
            Some(k) => self.span(&k),
            None => return Err(self.unexpected(&inner)),
        };
        let Some(value) = it.next() else {
            return Err(self.unexpected(&inner));
        };
        let kind = match inner.as_rule() {
            Rule::rate_setting => RunSettingKind::Rate(self.quantity(&value)?),
            Rule::duration_setting => RunSettingKind::Duration(self.quantity(&value)?),
            Rule::phase_setting => RunSettingKind::Phase(self.law(&value)?),
            Rule::duration_law_setting => RunSettingKind::DurationLaw(self.law(&value)?),
            Rule::objective_setting => RunSettingKind::Objective(self.ident(&value)),
            Rule::start_setting => RunSettingKind::Start(self.quantity(&value)?),
            _ => return Err(self.unexpected(&inner)),
        };
        Ok(RunSetting {
            kind,
            keyword_span: keyword,
            span: self.span(&inner),
        })
    }

    fn law(&mut self, pair: &Pair<'_, Rule>) -> Conv<Law> {
        let mut it = kids(pair);
        let name = self.next(&mut it, Rule::law_name, pair)?;
        Ok(Law {
            name: self.ident(&name),
            args: it.map(|p| self.arg(&p)).collect::<Conv<_>>()?,
            span: self.span(pair),
        })
    }

    fn arg(&mut self, pair: &Pair<'_, Rule>) -> Conv<Arg> {
        let mut it = kids(pair);
        let key = self.next(&mut it, Rule::ident, pair)?;
        let value = self.next(&mut it, Rule::quantity, pair)?;
        Ok(Arg {
            key: self.ident(&key),
            value: self.quantity(&value)?,
            span: self.span(pair),
        })
    }

    fn quantity(&mut self, pair: &Pair<'_, Rule>) -> Conv<Quantity> {
        let mut it = kids(pair);
        let value = match it.next() {
            Some(p) if p.as_rule() == Rule::number => QuantityValue::Scalar(self.number(&p)),
            Some(p) if p.as_rule() == Rule::vector => QuantityValue::Vector(self.vector(&p)),
            _ => return Err(self.unexpected(pair)),
        };
        Ok(Quantity {
            value,
            unit: it.next().map(|u| self.unit(&u)),
            span: self.span(pair),
        })
    }

    fn vector(&mut self, pair: &Pair<'_, Rule>) -> Vector {
        Vector {
            elements: kids(pair).map(|p| self.number(&p)).collect(),
            span: self.span(pair),
        }
    }

    fn number(&mut self, pair: &Pair<'_, Rule>) -> Number {
        let span = self.span(pair);
        Number {
            value: self.float(pair.as_str(), span),
            span,
        }
    }

    /// The value of a literal the grammar accepted; reports one too large for f64.
    fn float(&mut self, text: &str, span: Span) -> f64 {
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                self.diags.push(
                    Diagnostic::error(
                        "task::syntax::number_out_of_range",
                        format!("the number `{text}` is too large"),
                        span,
                    )
                    .with_label("out of range")
                    .with_help("write a number below 1e308 in magnitude"),
                );
                0.0
            }
        }
    }

    fn unit(&mut self, pair: &Pair<'_, Rule>) -> Unit {
        let unit = Unit {
            text: pair.as_str().to_string(),
            span: self.span(pair),
        };
        if !KNOWN_UNITS.contains(&unit.text.as_str()) {
            self.diags.push(
                Diagnostic::error(
                    "task::syntax::unknown_unit",
                    format!("unknown unit `{}`", unit.text),
                    unit.span,
                )
                .with_label("not a unit taskc knows")
                .with_help(format!("write one of {}", KNOWN_UNITS.join(", "))),
            );
        }
        unit
    }

    fn ident(&mut self, pair: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(pair),
        }
    }

    fn string(&mut self, pair: &Pair<'_, Rule>) -> StrLit {
        let raw = pair.as_str();
        let body = raw
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .unwrap_or(raw);
        let mut value = String::with_capacity(body.len());
        let mut chars = body.chars();
        while let Some(c) = chars.next() {
            if c == '\\' {
                // The grammar admits only `\"` and `\\`.
                if let Some(escaped) = chars.next() {
                    value.push(escaped);
                }
            } else {
                value.push(c);
            }
        }
        StrLit {
            value,
            span: self.span(pair),
        }
    }
}

/// The axes of a component word the grammar accepted (`xyz`, `rxry`).
fn axis_components(text: &str) -> Vec<Axis> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        let (axis, len) = match (c, rest.as_bytes().get(1)) {
            ('r', Some(b'x')) => (Axis::Rx, 2),
            ('r', Some(b'y')) => (Axis::Ry, 2),
            ('r', _) => (Axis::Rz, 2),
            ('x', _) => (Axis::X, 1),
            ('y', _) => (Axis::Y, 1),
            _ => (Axis::Z, 1),
        };
        out.push(axis);
        rest = rest.get(len..).unwrap_or_default();
    }
    out
}

/// The first word of `text` (a property's keyword), or `""`.
fn first_word(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    text.get(..end).unwrap_or_default()
}

/// A pest span of a chunk starting at `offset` as a file span.
pub(super) fn pest_span(file: u32, offset: usize, span: pest::Span<'_>) -> Span {
    let at = |i: usize| u32::try_from(offset + i).unwrap_or(u32::MAX);
    Span::new(file, at(span.start()), at(span.end()))
}
