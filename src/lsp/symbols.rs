//! Document symbols (the outline: tasks with their type, DMPs, priority statements, the robot
//! and the run block) and inlay hints (each task's priority rank after its name).

use std::collections::HashMap;

use lsp_types::{DocumentSymbol, InlayHint, InlayHintKind, InlayHintLabel, SymbolKind};
use taskc_lang::ast::{self, Item, PriorityStmt};

use super::document::Analysis;

/// The outline of the file, in source order.
#[allow(deprecated)] // `DocumentSymbol::deprecated` must be written; `tags` replaces it.
pub fn document_symbols(text: &str, analysis: &Analysis) -> Vec<DocumentSymbol> {
    let Some(file) = &analysis.ast else {
        return Vec::new();
    };
    let symbol = |name: String, detail: Option<String>, kind, span, selection| DocumentSymbol {
        name,
        detail,
        kind,
        tags: None,
        deprecated: None,
        range: analysis.lines.range(text, span),
        selection_range: analysis.lines.range(text, selection),
        children: None,
    };
    file.items
        .iter()
        .filter_map(|item| {
            Some(match item {
                Item::Task(t) => symbol(
                    t.name.name.clone(),
                    Some(match &t.base {
                        ast::TaskBase::Type(k) => k.as_str().to_string(),
                        ast::TaskBase::Template(id) => id.name.clone(),
                    }),
                    SymbolKind::OBJECT,
                    t.span,
                    t.name.span,
                ),
                Item::Dmp(d) => symbol(
                    d.name.name.clone(),
                    Some(d.path.value.clone()),
                    SymbolKind::FUNCTION,
                    d.span,
                    d.name.span,
                ),
                Item::Priority(p) => {
                    let span = p.span();
                    let written = text
                        .get(span.start as usize..span.end as usize)
                        .unwrap_or("priority");
                    let first_line = written.lines().next().unwrap_or(written).trim();
                    let name = match p {
                        PriorityStmt::Matrix { .. } => "priority matrix".to_string(),
                        _ => first_line.to_string(),
                    };
                    symbol(name, None, SymbolKind::OPERATOR, span, span)
                }
                Item::Robot(r) => symbol(
                    format!("robot {}", r.name.name),
                    None,
                    SymbolKind::MODULE,
                    r.span,
                    r.name.span,
                ),
                Item::Run(r) => symbol(
                    "run".to_string(),
                    None,
                    SymbolKind::NAMESPACE,
                    r.span,
                    r.span,
                ),
                Item::Use(_) => return None,
            })
        })
        .collect()
}

/// After each task's name: `priority N` (its rank, 1 the highest) and its own level when not 0,
/// for the tasks declared in `range` (bytes). Needs the IR: none while the file has errors.
pub fn inlay_hints(text: &str, analysis: &Analysis, range: (usize, usize)) -> Vec<InlayHint> {
    let Some(program) = &analysis.program else {
        return Vec::new();
    };
    let Some(file) = &analysis.ast else {
        return Vec::new();
    };
    let ranks = program.priority.ranks();
    // The IR holds each name once, in declaration order.
    let by_name: HashMap<&str, usize> = program
        .tasks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.name.as_str(), i))
        .collect();
    let decls = file.items.iter().filter_map(|i| match i {
        Item::Task(t) => Some(t),
        _ => None,
    });
    decls
        .filter(|t| {
            (t.name.span.end as usize) >= range.0 && (t.name.span.start as usize) <= range.1
        })
        .filter_map(|t| {
            let i = *by_name.get(t.name.name.as_str())?;
            let level = program.tasks[i].level;
            let mut label = format!("priority {}", ranks.get(i).copied().unwrap_or(0));
            if level != 0.0 {
                label.push_str(&format!(", level {level}"));
            }
            Some(InlayHint {
                position: analysis.lines.position(text, t.name.span.end as usize),
                label: InlayHintLabel::String(label),
                kind: Some(InlayHintKind::TYPE),
                text_edits: None,
                tooltip: None,
                padding_left: Some(true),
                padding_right: Some(false),
                data: None,
            })
        })
        .collect()
}
