//! The standard library as an editor sees it: its modules parsed once (templates and their
//! comments, the robots' frames and joints), and read-only copies of its texts for "go to
//! definition".
//!
//! The modules are embedded in the binary (`taskc_stdlib::module`); a definition inside one
//! must be a location a client can open. The server writes each module, and the bundled
//! URDF, to a cache folder under the OS temporary folder,
//! `$TMPDIR/taskc-lsp-VERSION/std/tasks.task`, and answers with `file://` URIs to those
//! copies: every client opens a file URI, a custom scheme needs client support. A copy is
//! rewritten when its text differs (another version of taskc, an edit by hand).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use taskc_lang::ast::{self, Item, RobotPropKind};
use taskc_lang::{Span, ast::TaskDecl};
use taskc_stdlib::{MODULES, module, tiago};

/// A parsed module of the standard library.
pub struct Module {
    /// Its path, `std::tasks`.
    pub path: &'static str,
    /// Its text.
    pub text: &'static str,
    /// Its AST (`None` only if it does not parse, which a `lang` test rules out).
    pub file: Option<ast::File>,
}

impl Module {
    /// The task templates of the module.
    pub fn templates(&self) -> impl Iterator<Item = &TaskDecl> {
        self.file.iter().flat_map(|f| {
            f.items.iter().filter_map(|i| match i {
                Item::Task(t) => Some(t),
                _ => None,
            })
        })
    }

    /// The robot item of the module, if it declares one.
    pub fn robot(&self) -> Option<&ast::RobotDecl> {
        self.file.as_ref().and_then(|f| {
            f.items.iter().find_map(|i| match i {
                Item::Robot(r) => Some(r),
                _ => None,
            })
        })
    }

    /// The comment lines right above `span` (a template's documentation), joined.
    pub fn doc_above(&self, span: Span) -> String {
        doc_above(self.text, span.start as usize)
    }

    /// Where the cached copy of this module is: `std/tasks.task` under [`cache_dir`].
    pub fn file_name(&self) -> PathBuf {
        PathBuf::from(self.path.replace("::", "/") + ".task")
    }
}

/// Every module, parsed once.
pub fn modules() -> &'static [Module] {
    static MODULES_PARSED: OnceLock<Vec<Module>> = OnceLock::new();
    MODULES_PARSED.get_or_init(|| {
        MODULES
            .iter()
            .enumerate()
            .filter_map(|(i, path)| {
                let text = module(path)?;
                let id = u32::try_from(i + 1).unwrap_or(1);
                Some(Module {
                    path,
                    text,
                    file: taskc_lang::parse(id, text).0,
                })
            })
            .collect()
    })
}

/// The module `path`.
pub fn find_module(path: &str) -> Option<&'static Module> {
    modules().iter().find(|m| m.path == path)
}

/// The template `name` and the module that declares it.
pub fn template(name: &str) -> Option<(&'static Module, &'static TaskDecl)> {
    modules()
        .iter()
        .find_map(|m| m.templates().find(|t| t.name.name == name).map(|t| (m, t)))
}

/// The comment lines (`// …`) directly above byte `at` of `text`, their markers removed.
pub fn doc_above(text: &str, at: usize) -> String {
    let before = text.get(..at).unwrap_or("");
    let mut lines: Vec<&str> = Vec::new();
    for line in before
        .lines()
        .rev()
        .skip(usize::from(!before.ends_with('\n')))
    {
        match line.trim_start().strip_prefix("//") {
            Some(rest) => lines.push(rest.strip_prefix(' ').unwrap_or(rest)),
            None => break,
        }
    }
    lines.reverse();
    lines.join("\n")
}

/// The comment lines at the top of `text` (a module's documentation), markers removed.
pub fn leading_comment(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map_while(|l| l.trim_start().strip_prefix("//"))
        .map(|rest| rest.strip_prefix(' ').unwrap_or(rest))
        .collect();
    lines.join("\n")
}

/// The folder of the cached copies: `taskc-lsp-VERSION` in the OS temporary folder.
pub fn cache_dir() -> PathBuf {
    std::env::temp_dir().join(format!("taskc-lsp-{}", env!("CARGO_PKG_VERSION")))
}

/// The path of the cached copy of `module`, written if missing or different.
pub fn cached_module(module: &Module) -> Option<PathBuf> {
    cached(&module.file_name(), module.text)
}

/// The path of the cached copy of the bundled TIAGo URDF.
pub fn cached_urdf() -> Option<PathBuf> {
    cached(Path::new(tiago::URDF_STDLIB_PATH), tiago::URDF)
}

/// `text` at `relative` under [`cache_dir`]: written (through a temporary file and a rename,
/// so a concurrent server never sees half a file) unless already there.
fn cached(relative: &Path, text: &str) -> Option<PathBuf> {
    let path = cache_dir().join(relative);
    if std::fs::read_to_string(&path).is_ok_and(|t| t == text) {
        return Some(path);
    }
    let dir = path.parent()?;
    std::fs::create_dir_all(dir).ok()?;
    let temp = dir.join(format!(".{}.tmp", std::process::id()));
    std::fs::write(&temp, text).ok()?;
    std::fs::rename(&temp, &path).ok()?;
    Some(path)
}

/// The robot a file's names resolve against, from its AST: its own `robot` item, else that of
/// the first standard-library module it uses that has one.
pub enum RobotSource<'a> {
    /// A `robot` item of the file itself.
    Local(&'a ast::RobotDecl),
    /// A standard-library module's robot.
    Stdlib(&'static Module, &'static ast::RobotDecl),
}

impl<'a> RobotSource<'a> {
    /// The robot of `file`, if it names one.
    pub fn of(file: &'a ast::File) -> Option<Self> {
        let local = file.items.iter().find_map(|i| match i {
            Item::Robot(r) => Some(r),
            _ => None,
        });
        if let Some(r) = local {
            return Some(RobotSource::Local(r));
        }
        file.items.iter().find_map(|i| match i {
            Item::Use(u) => {
                let m = find_module(&u.path_text())?;
                m.robot().map(|r| RobotSource::Stdlib(m, r))
            }
            _ => None,
        })
    }

    /// The robot item.
    pub fn decl(&self) -> &ast::RobotDecl {
        match self {
            RobotSource::Local(r) | RobotSource::Stdlib(_, r) => r,
        }
    }

    /// The frames: name, link, and the span of the frame's name.
    pub fn frames(&self) -> Vec<(&str, &str, Span)> {
        self.decl()
            .props
            .iter()
            .filter_map(|p| match &p.kind {
                RobotPropKind::Frame { name, link } => {
                    Some((name.name.as_str(), link.name.as_str(), name.span))
                }
                _ => None,
            })
            .collect()
    }

    /// The joints in the order of q, with their spans.
    pub fn joints(&self) -> Vec<(&str, Span)> {
        self.decl()
            .props
            .iter()
            .filter_map(|p| match &p.kind {
                RobotPropKind::Joints(js) => Some(js),
                _ => None,
            })
            .flatten()
            .map(|j| (j.name.as_str(), j.span))
            .collect()
    }

    /// The model file as written.
    pub fn model(&self) -> Option<&str> {
        self.decl().props.iter().find_map(|p| match &p.kind {
            RobotPropKind::Model(s) => Some(s.value.as_str()),
            _ => None,
        })
    }
}

/// The 0-based line of `<link name="LINK"` (or `<joint name="…"`) in a URDF text.
pub fn urdf_line(urdf: &str, element: &str, name: &str) -> Option<u32> {
    let needle = format!("<{element} name=\"{name}\"");
    let at = urdf.find(&needle)?;
    u32::try_from(urdf[..at].matches('\n').count()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_robots_and_their_docs_come_from_the_modules() {
        let (m, t) = template("posture_damping").unwrap_or_else(|| panic!("a template"));
        assert_eq!(m.path, "std::tasks");
        assert!(
            m.doc_above(t.span).contains("Eq. 2.54"),
            "{}",
            m.doc_above(t.span)
        );
        let tiago = find_module("std::tiago").and_then(Module::robot);
        assert!(tiago.is_some());
        assert!(urdf_line(tiago::URDF, "link", tiago::EE_LINK).is_some());
        assert_eq!(doc_above("// a\n// b\ntask", 10), "a\nb");
        assert_eq!(doc_above("x\ntask", 2), "");
        assert_eq!(leading_comment("// a\n//\n// b\nrobot"), "a\n\nb");
    }
}
