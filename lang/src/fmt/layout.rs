//! Layout: each item, property, source and expression as the lines of the canonical layout
//! (the rules are in the module docs of [`super`]).

use super::{
    INDENT, LONG_PROP_COLUMN, LONG_RUN_COLUMN, MAX_SOURCE_COLUMN, PROP_COLUMN, Printer, RUN_COLUMN,
    pad, usize_of,
};
use crate::Span;
use crate::ast::{
    self, AxesKind, AxisFrame, FnBody, Item, PriorityStmt, PropKind, QuantityValue, RunSettingKind,
    SourceKind,
};

impl Printer<'_> {
    pub(super) fn item(&mut self, item: &Item) {
        match item {
            Item::Use(u) => {
                let path: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
                self.push(u.span.start, 0, 0, vec![format!("use {}", path.join("::"))]);
            }
            Item::Dmp(d) => {
                let line = format!("dmp {} from {}", d.name.name, self.text(d.path.span));
                self.push(d.span.start, 0, 0, vec![line]);
            }
            Item::Robot(r) => {
                self.push(
                    r.span.start,
                    0,
                    0,
                    vec![format!("robot {} {{", r.name.name)],
                );
                for (n, prop) in r.props.iter().enumerate() {
                    let line = self.robot_prop(&prop.kind);
                    self.push(prop.span.start, INDENT, INDENT, vec![line]);
                    self.keep_blank(n);
                }
                self.close(r.span);
            }
            Item::Task(t) => {
                let base = match &t.base {
                    ast::TaskBase::Type(kind) => kind.as_str(),
                    ast::TaskBase::Template(id) => id.name.as_str(),
                };
                let header = format!("task {}: {base}", t.name.name);
                if !t.body {
                    self.push(t.span.start, 0, 0, vec![header]);
                    return;
                }
                self.push(t.span.start, 0, 0, vec![format!("{header} {{")]);
                for (n, prop) in t.props.iter().enumerate() {
                    let lines = self.prop(&prop.kind);
                    self.push(prop.span.start, INDENT, INDENT, lines);
                    self.keep_blank(n);
                    if let PropKind::Source(source) = &prop.kind {
                        let starts: Vec<u32> =
                            self.source(source).into_iter().map(|(_, at)| at).collect();
                        if let Some(unit) = self.units.last_mut() {
                            for (line_start, at) in unit.line_starts.iter_mut().zip(starts).skip(1)
                            {
                                *line_start = usize_of(at);
                            }
                        }
                    }
                }
                self.close(t.span);
            }
            Item::Priority(p) => self.priority(p),
            Item::Run(r) => {
                self.push(r.span.start, 0, 0, vec!["run {".to_string()]);
                // One value column for the block: the wide one if any keyword needs it.
                let wide = r.settings.iter().any(|setting| {
                    matches!(
                        setting.kind,
                        RunSettingKind::DurationLaw(_) | RunSettingKind::Objective(_)
                    )
                });
                let width = if wide { LONG_RUN_COLUMN } else { RUN_COLUMN };
                for setting in &r.settings {
                    let (keyword, value) = match &setting.kind {
                        RunSettingKind::Rate(q) => ("rate", self.quantity(q)),
                        RunSettingKind::Duration(q) => ("duration", self.quantity(q)),
                        RunSettingKind::Phase(law) => ("phase", self.law(law)),
                        RunSettingKind::DurationLaw(law) => ("duration_law", self.law(law)),
                        RunSettingKind::Objective(name) => ("objective", name.name.clone()),
                        RunSettingKind::Start(q) => ("start", self.quantity(q)),
                    };
                    let line = format!("{}{value}", pad(keyword, width));
                    self.push(setting.span.start, INDENT, INDENT, vec![line]);
                }
                self.close(r.span);
            }
        }
    }

    /// Marks the unit just pushed, the `n`th of a body, to keep one blank line before it when
    /// the source has one (never before the first).
    fn keep_blank(&mut self, n: usize) {
        if let Some(unit) = self.units.last_mut() {
            unit.keep_blank = n > 0;
        }
    }

    fn robot_prop(&self, kind: &ast::RobotPropKind) -> String {
        let (keyword, value) = match kind {
            ast::RobotPropKind::Model(path) => ("model", self.text(path.span).to_string()),
            ast::RobotPropKind::Base(link) => ("base", link.name.clone()),
            ast::RobotPropKind::Joints(joints) => {
                let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
                ("joints", format!("[{}]", names.join(", ")))
            }
            ast::RobotPropKind::Frame { name, link } => {
                ("frame", format!("{}: {}", name.name, link.name))
            }
            ast::RobotPropKind::Home(v) => ("home", self.vector(v)),
        };
        format!("{}{value}", pad(keyword, PROP_COLUMN))
    }

    /// The closing `}` of a block whose span ends with it.
    fn close(&mut self, span: Span) {
        self.push(span.end.saturating_sub(1), 0, INDENT, vec!["}".to_string()]);
    }

    fn priority(&mut self, p: &PriorityStmt) {
        match p {
            PriorityStmt::Chain { tasks, span } => {
                let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
                let line = format!("priority {}", names.join(" > "));
                self.push(span.start, 0, 0, vec![line]);
            }
            PriorityStmt::Soft {
                high,
                low,
                level,
                span,
            } => {
                let line = format!(
                    "priority {} ~ {} : {}",
                    high.name,
                    low.name,
                    self.text(level.span)
                );
                self.push(span.start, 0, 0, vec![line]);
            }
            PriorityStmt::Matrix { rows, span } => {
                self.push(span.start, 0, 0, vec!["priority matrix {".to_string()]);
                for row in rows {
                    let line = format!("{}: {}", row.task.name, self.vector(&row.entries));
                    self.push(row.span.start, INDENT, INDENT, vec![line]);
                }
                self.close(*span);
            }
        }
    }

    fn prop(&self, kind: &PropKind) -> Vec<String> {
        let (keyword, value): (String, Vec<String>) = match kind {
            PropKind::Frame(f) => ("frame".into(), vec![f.name.clone()]),
            PropKind::Axes(blocks) => {
                let blocks: Vec<String> = blocks.iter().map(|b| axes_block(&b.kind)).collect();
                ("axes".into(), vec![blocks.join(", ")])
            }
            PropKind::Source(s) => (
                "source".into(),
                self.source(s).into_iter().map(|(line, _)| line).collect(),
            ),
            PropKind::Gains(g) => {
                let keyword = match g.block {
                    None => "gains",
                    Some(ast::GainBlock::Linear) => "gains.linear",
                    Some(ast::GainBlock::Angular) => "gains.angular",
                };
                let gains: Vec<String> = g
                    .gains
                    .iter()
                    .map(|gain| {
                        let name = match gain.name {
                            ast::GainName::M => "M",
                            ast::GainName::D => "D",
                            ast::GainName::K => "K",
                        };
                        format!("{name} {}", self.quantity(&gain.value))
                    })
                    .collect();
                (keyword.into(), vec![gains.join(", ")])
            }
            PropKind::Bound(b) => {
                let kind = match b.kind {
                    ast::BoundKind::Position => "position",
                    ast::BoundKind::Velocity => "velocity",
                    ast::BoundKind::Acceleration => "acceleration",
                };
                let line = format!(
                    "{kind} {} .. {}",
                    self.quantity(&b.low),
                    self.quantity(&b.high)
                );
                ("bound".into(), vec![line])
            }
            PropKind::Limits(_) => ("limits".into(), vec!["joints".into()]),
            PropKind::Level(n) => ("level".into(), vec![self.text(n.span).to_string()]),
            PropKind::Feedback(fb) => {
                let kind = match fb.kind {
                    ast::FeedbackKind::Physical => "physical",
                    ast::FeedbackKind::Virtual => "virtual",
                };
                ("feedback".into(), vec![kind.into()])
            }
            PropKind::Stiffness(k) | PropKind::Spring(k) => {
                let values: Vec<String> = k.values.iter().map(|q| self.quantity(q)).collect();
                (kind.keyword().into(), vec![values.join(", ")])
            }
        };
        let width = if keyword.len() + 2 > PROP_COLUMN {
            LONG_PROP_COLUMN
        } else {
            PROP_COLUMN
        };
        let head = pad(&keyword, width);
        let continuation = " ".repeat(INDENT + width);
        value
            .into_iter()
            .enumerate()
            .map(|(n, v)| {
                if n == 0 {
                    format!("{head}{v}")
                } else {
                    format!("{continuation}{v}")
                }
            })
            .collect()
    }

    /// A source's lines in the value column, each with the source offset it starts at: one line,
    /// or one per block of a per-block source; a `fn` vector that would pass column
    /// [`MAX_SOURCE_COLUMN`] puts one element per line, aligned after its `[`.
    fn source(&self, s: &ast::Source) -> Vec<(String, u32)> {
        match &s.kind {
            SourceKind::Blocks(blocks) => {
                let count = blocks.len();
                let mut out = Vec::new();
                for (n, b) in blocks.iter().enumerate() {
                    let name = match b.block {
                        ast::Block::Position => "position: ",
                        ast::Block::Orientation => "orientation: ",
                    };
                    let mut lines = self.simple_lines(&b.source, name.len());
                    for (k, (line, _)) in lines.iter_mut().enumerate() {
                        let lead = if k == 0 {
                            name.to_string()
                        } else {
                            " ".repeat(name.len())
                        };
                        *line = format!("{lead}{line}");
                    }
                    if let Some(first) = lines.first_mut() {
                        first.1 = b.span.start;
                    }
                    if n + 1 < count
                        && let Some(last) = lines.last_mut()
                    {
                        last.0.push(',');
                    }
                    out.extend(lines);
                }
                out
            }
            _ => self.simple_lines(s, 0),
        }
    }

    /// One simple source as lines (see [`Printer::source`]); `indent` is how far right of the
    /// value column it starts.
    fn simple_lines(&self, src: &ast::Source, indent: usize) -> Vec<(String, u32)> {
        let one = self.simple_source(&src.kind);
        if let SourceKind::Function(f) = &src.kind
            && let FnBody::Vector(es) = &f.body
            && es.len() > 1
            && INDENT + PROP_COLUMN + indent + one.len() > MAX_SOURCE_COLUMN
        {
            let head = format!("fn({}) [", f.param.name);
            let pad = " ".repeat(head.len());
            let unit = f
                .unit
                .as_ref()
                .map_or(String::new(), |u| format!(" {}", u.text));
            let last = es.len() - 1;
            return es
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    let text = self.expr(e);
                    let line = match k {
                        0 => format!("{head}{text},"),
                        k if k == last => format!("{pad}{text}]{unit}"),
                        _ => format!("{pad}{text},"),
                    };
                    (line, if k == 0 { src.span.start } else { e.span.start })
                })
                .collect();
        }
        vec![(one, src.span.start)]
    }

    fn simple_source(&self, kind: &SourceKind) -> String {
        match kind {
            SourceKind::Zero => "zero".into(),
            SourceKind::Init => "init".into(),
            SourceKind::FtSensor(args) if args.is_empty() => "ft_sensor".into(),
            SourceKind::FtSensor(args) => {
                let args: Vec<String> = args
                    .iter()
                    .map(|a| match &a.value {
                        ast::FtValue::Quantity(q) => {
                            format!("{}: {}", a.key.name, self.quantity(q))
                        }
                        ast::FtValue::Word(w) => format!("{}: {}", a.key.name, w.name),
                    })
                    .collect();
                format!("ft_sensor({})", args.join(", "))
            }
            SourceKind::Constant(q) => self.quantity(q),
            SourceKind::Dmp(r) => format!("dmp({}{})", dmp_ref(r), self.goals(r)),
            SourceKind::DmpMpc { dmp, args } => format!(
                "dmp_mpc({}{}{})",
                dmp_ref(dmp),
                self.trailing_args(args),
                self.goals(dmp)
            ),
            SourceKind::Object { name, args } => {
                format!("object({}{})", name.name, self.trailing_args(args))
            }
            SourceKind::Function(f) => {
                let body = match &f.body {
                    FnBody::Scalar(e) => self.expr(e),
                    FnBody::Vector(es) => {
                        let es: Vec<String> = es.iter().map(|e| self.expr(e)).collect();
                        format!("[{}]", es.join(", "))
                    }
                };
                match &f.unit {
                    Some(u) => format!("fn({}) {body} {}", f.param.name, u.text),
                    None => format!("fn({}) {body}", f.param.name),
                }
            }
            // Blocks do not nest; print them on one line should one ever appear here.
            SourceKind::Blocks(_) => String::new(),
        }
    }

    /// `, goal: object(NAME, args…)` for every goal of a DMP source.
    fn goals(&self, r: &ast::DmpRef) -> String {
        r.goals
            .iter()
            .map(|g| {
                format!(
                    ", goal: object({}{})",
                    g.name.name,
                    self.trailing_args(&g.args)
                )
            })
            .collect()
    }

    /// `, key: value` for every argument.
    fn trailing_args(&self, args: &[ast::Arg]) -> String {
        args.iter().map(|a| format!(", {}", self.arg(a))).collect()
    }

    fn arg(&self, a: &ast::Arg) -> String {
        format!("{}: {}", a.key.name, self.quantity(&a.value))
    }

    fn law(&self, law: &ast::Law) -> String {
        if law.args.is_empty() {
            law.name.name.clone()
        } else {
            let args: Vec<String> = law.args.iter().map(|a| self.arg(a)).collect();
            format!("{}({})", law.name.name, args.join(", "))
        }
    }

    fn quantity(&self, q: &ast::Quantity) -> String {
        let value = match &q.value {
            QuantityValue::Scalar(n) => self.text(n.span).to_string(),
            QuantityValue::Vector(v) => self.vector(v),
        };
        match &q.unit {
            Some(u) => format!("{value} {}", u.text),
            None => value,
        }
    }

    fn vector(&self, v: &ast::Vector) -> String {
        let elements: Vec<&str> = v.elements.iter().map(|n| self.text(n.span)).collect();
        format!("[{}]", elements.join(", "))
    }

    fn expr(&self, e: &ast::Expr) -> String {
        crate::expr::text(e, "", &|e, _| number_literal(self.text(e.span)).to_string())
    }
}

/// The number literal inside the text of a number expression's span, which may be wrapped in
/// parentheses, whitespace and comments.
fn number_literal(text: &str) -> &str {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes.get(i) {
            Some(b'/') if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes.get(i) != Some(&b'\n') {
                    i += 1;
                }
            }
            Some(b'/') if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i < bytes.len()
                    && !(bytes.get(i) == Some(&b'*') && bytes.get(i + 1) == Some(&b'/'))
                {
                    i += 1;
                }
                i += 2;
            }
            Some(b) if b.is_ascii_digit() => break,
            _ => i += 1,
        }
    }
    let start = i.min(bytes.len());
    let mut end = start;
    while let Some(&b) = bytes.get(end) {
        let exponent_sign = (b == b'+' || b == b'-')
            && end > start
            && matches!(bytes.get(end - 1), Some(b'e' | b'E'));
        if b.is_ascii_digit() || b == b'.' || b == b'e' || b == b'E' || exponent_sign {
            end += 1;
        } else {
            break;
        }
    }
    text.get(start..end).unwrap_or(text)
}

fn dmp_ref(r: &ast::DmpRef) -> String {
    match &r.part {
        Some(part) => format!("{}.{}", r.name.name, part.name),
        None => r.name.name.clone(),
    }
}

fn axes_block(kind: &AxesKind) -> String {
    match kind {
        AxesKind::Cartesian { frame, components } => {
            let frame = match frame {
                AxisFrame::World => "world",
                AxisFrame::Task => "frame",
            };
            let components: String = components
                .iter()
                .map(|a| match a {
                    ast::Axis::X => "x",
                    ast::Axis::Y => "y",
                    ast::Axis::Z => "z",
                    ast::Axis::Rx => "rx",
                    ast::Axis::Ry => "ry",
                    ast::Axis::Rz => "rz",
                })
                .collect();
            format!("{frame}.{components}")
        }
        AxesKind::AllJoints => "joints.all".into(),
        AxesKind::Joints(names) => {
            let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
            format!("joints[{}]", names.join(", "))
        }
    }
}
