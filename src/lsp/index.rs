//! The names and quantities of one parsed file, each at its span: what hover, go to
//! definition, references and rename-free navigation look up by offset.
//!
//! Built from the AST (not the IR), so it works on a file with errors: every item that parsed
//! is indexed.

use taskc_lang::Span;
use taskc_lang::ast::{
    self, Arg, AxesKind, DmpRef, FtValue, Item, PriorityStmt, PropKind, Quantity, QuantityValue,
    RobotPropKind, RunSettingKind, SourceKind,
};

/// What a name names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymKind {
    /// A task (declared by `task NAME: …`).
    Task,
    /// A DMP (`dmp NAME from "…"`).
    Dmp,
    /// A standard-library task template, the base of a task.
    Template,
    /// A robot frame (`frame ee`, `frame ee: ee_link`).
    Frame,
    /// A robot joint (`joints[…]`, a robot's `joints [...]`).
    Joint,
    /// A scene object (`object(cube_A)`).
    Object,
    /// A standard-library module (`use std::tasks`).
    Module,
    /// A file path literal: a DMP's file, a robot's model (the name is the path as written).
    File,
}

/// One name as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occurrence {
    /// What it names.
    pub kind: SymKind,
    /// The name (a module's path: `std::tasks`).
    pub name: String,
    /// Where it is written.
    pub span: Span,
    /// Whether this is the declaration (a task's or DMP's name, a robot item's frame).
    pub def: bool,
}

/// One quantity as written: its values and unit.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantityAt {
    /// The whole quantity.
    pub span: Span,
    /// The numbers as written.
    pub values: Vec<f64>,
    /// The unit as written and its span.
    pub unit: Option<(String, Span)>,
}

/// Everything indexed of one file.
#[derive(Debug, Clone, Default)]
pub struct Index {
    /// The names, in source order.
    pub names: Vec<Occurrence>,
    /// The quantities, in source order.
    pub quantities: Vec<QuantityAt>,
}

impl Index {
    /// The index of `file`.
    pub fn new(file: &ast::File) -> Self {
        let mut ix = Index::default();
        for item in &file.items {
            ix.item(item);
        }
        ix.names.sort_by_key(|o| o.span.start);
        ix.quantities.sort_by_key(|q| q.span.start);
        ix
    }

    /// The name whose span holds byte `at` (its end included, where a cursor after a word is).
    pub fn name_at(&self, at: usize) -> Option<&Occurrence> {
        // Sorted by start and never overlapping: the last name starting at or before `at`.
        let i = self.names.partition_point(|o| o.span.start as usize <= at);
        let o = self.names.get(i.checked_sub(1)?)?;
        (at <= o.span.end as usize).then_some(o)
    }

    /// The quantity whose span holds byte `at`.
    pub fn quantity_at(&self, at: usize) -> Option<&QuantityAt> {
        let i = self
            .quantities
            .partition_point(|q| q.span.start as usize <= at);
        let q = self.quantities.get(i.checked_sub(1)?)?;
        (at < q.span.end as usize).then_some(q)
    }

    /// Every occurrence of `name` as a `kind`, declarations first.
    pub fn occurrences(&self, kind: SymKind, name: &str) -> Vec<&Occurrence> {
        let mut found: Vec<&Occurrence> = self
            .names
            .iter()
            .filter(|o| o.kind == kind && o.name == name)
            .collect();
        found.sort_by_key(|o| (!o.def, o.span.start));
        found
    }

    fn name(&mut self, kind: SymKind, id: &ast::Ident, def: bool) {
        self.names.push(Occurrence {
            kind,
            name: id.name.clone(),
            span: id.span,
            def,
        });
    }

    fn file(&mut self, path: &ast::StrLit) {
        self.names.push(Occurrence {
            kind: SymKind::File,
            name: path.value.clone(),
            span: path.span,
            def: false,
        });
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Use(u) => self.names.push(Occurrence {
                kind: SymKind::Module,
                name: u.path_text(),
                span: u.path_span(),
                def: false,
            }),
            Item::Robot(r) => {
                for p in &r.props {
                    match &p.kind {
                        RobotPropKind::Frame { name, .. } => self.name(SymKind::Frame, name, true),
                        RobotPropKind::Joints(js) => {
                            for j in js {
                                self.name(SymKind::Joint, j, true);
                            }
                        }
                        RobotPropKind::Home(v) => self.vector(v, None, v.span),
                        RobotPropKind::Model(path) => self.file(path),
                        RobotPropKind::Base(_) => {}
                    }
                }
            }
            Item::Dmp(d) => {
                self.name(SymKind::Dmp, &d.name, true);
                self.file(&d.path);
            }
            Item::Task(t) => {
                self.name(SymKind::Task, &t.name, true);
                if let ast::TaskBase::Template(id) = &t.base {
                    self.name(SymKind::Template, id, false);
                }
                for p in &t.props {
                    self.prop(&p.kind);
                }
            }
            Item::Priority(p) => match p {
                PriorityStmt::Chain { tasks, .. } => {
                    for t in tasks {
                        self.name(SymKind::Task, t, false);
                    }
                }
                PriorityStmt::Soft {
                    high, low, level, ..
                } => {
                    self.name(SymKind::Task, high, false);
                    self.name(SymKind::Task, low, false);
                    self.number(level);
                }
                PriorityStmt::Matrix { rows, .. } => {
                    for r in rows {
                        self.name(SymKind::Task, &r.task, false);
                    }
                }
            },
            Item::Run(r) => {
                for s in &r.settings {
                    match &s.kind {
                        RunSettingKind::Rate(q)
                        | RunSettingKind::Duration(q)
                        | RunSettingKind::Start(q) => self.quantity(q),
                        RunSettingKind::Phase(law) | RunSettingKind::DurationLaw(law) => {
                            self.args(&law.args);
                        }
                        RunSettingKind::Objective(_) => {}
                    }
                }
            }
        }
    }

    fn prop(&mut self, kind: &PropKind) {
        match kind {
            PropKind::Frame(id) => self.name(SymKind::Frame, id, false),
            PropKind::Axes(blocks) => {
                for b in blocks {
                    if let AxesKind::Joints(js) = &b.kind {
                        for j in js {
                            self.name(SymKind::Joint, j, false);
                        }
                    }
                }
            }
            PropKind::Source(s) => self.source(&s.kind),
            PropKind::Gains(g) => {
                for gain in &g.gains {
                    self.quantity(&gain.value);
                }
            }
            PropKind::Bound(b) => {
                self.quantity(&b.low);
                self.quantity(&b.high);
            }
            PropKind::Limits(_) | PropKind::Feedback(_) => {}
            PropKind::Level(n) => self.number(n),
            PropKind::Stiffness(s) | PropKind::Spring(s) => {
                for q in &s.values {
                    self.quantity(q);
                }
            }
        }
    }

    fn source(&mut self, kind: &SourceKind) {
        match kind {
            SourceKind::Zero | SourceKind::Init => {}
            SourceKind::FtSensor(args) => {
                for a in args {
                    if let FtValue::Quantity(q) = &a.value {
                        self.quantity(q);
                    }
                }
            }
            SourceKind::Constant(q) => self.quantity(q),
            SourceKind::Dmp(r) => self.dmp_ref(r),
            SourceKind::DmpMpc { dmp, args } => {
                self.dmp_ref(dmp);
                self.args(args);
            }
            SourceKind::Object { name, args } => {
                self.name(SymKind::Object, name, false);
                self.args(args);
            }
            SourceKind::Function(f) => {
                if let Some(u) = &f.unit {
                    self.quantities.push(QuantityAt {
                        span: u.span,
                        values: Vec::new(),
                        unit: Some((u.text.clone(), u.span)),
                    });
                }
            }
            SourceKind::Blocks(blocks) => {
                for b in blocks {
                    self.source(&b.source.kind);
                }
            }
        }
    }

    fn dmp_ref(&mut self, r: &DmpRef) {
        self.name(SymKind::Dmp, &r.name, false);
        for g in &r.goals {
            self.name(SymKind::Object, &g.name, false);
            self.args(&g.args);
        }
    }

    fn args(&mut self, args: &[Arg]) {
        for a in args {
            self.quantity(&a.value);
        }
    }

    fn number(&mut self, n: &ast::Number) {
        self.quantities.push(QuantityAt {
            span: n.span,
            values: vec![n.value],
            unit: None,
        });
    }

    fn vector(&mut self, v: &ast::Vector, unit: Option<&ast::Unit>, span: Span) {
        self.quantities.push(QuantityAt {
            span,
            values: v.elements.iter().map(|e| e.value).collect(),
            unit: unit.map(|u| (u.text.clone(), u.span)),
        });
    }

    fn quantity(&mut self, q: &Quantity) {
        match &q.value {
            QuantityValue::Scalar(n) => self.quantities.push(QuantityAt {
                span: q.span,
                values: vec![n.value],
                unit: q.unit.as_ref().map(|u| (u.text.clone(), u.span)),
            }),
            QuantityValue::Vector(v) => self.vector(v, q.unit.as_ref(), q.span),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_quantities_are_found_by_offset() {
        let text = "use std::tiago\ndmp g from \"g.json\"\ntask a: cartesian.position {\n    source dmp(g.position)\n    gains D 80, K 300\n    bound velocity -0.5 m/s .. 0.5 m/s\n}\ntask b: posture_damping\npriority a > b\nrun { duration 500 ms }\n";
        let (file, _) = taskc_lang::parse(0, text);
        let ix = file.as_ref().map(Index::new).unwrap_or_default();
        let at = |s: &str| text.find(s).unwrap_or(0);
        let a = ix.occurrences(SymKind::Task, "a");
        assert_eq!(a.len(), 2);
        assert!(a[0].def && !a[1].def);
        assert_eq!(a[1].span.start as usize, at("a > b"));
        assert_eq!(
            ix.name_at(at("g.position")).map(|o| o.kind),
            Some(SymKind::Dmp)
        );
        assert_eq!(
            ix.name_at(at("posture")).map(|o| o.kind),
            Some(SymKind::Template)
        );
        assert_eq!(
            ix.name_at(at("std::")).map(|o| o.name.as_str()),
            Some("std::tiago")
        );
        let q = ix.quantity_at(at("500 ms") + 4);
        assert_eq!(q.map(|q| q.values.clone()), Some(vec![500.0]));
        assert_eq!(
            q.and_then(|q| q.unit.clone()).map(|u| u.0).as_deref(),
            Some("ms")
        );
    }
}
