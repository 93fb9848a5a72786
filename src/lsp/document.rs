//! An open document and its analysis: the text, and what `taskc check` finds in it.
//!
//! The analysis runs [`crate::check::check_source`], the function `taskc check` and
//! `taskc repl` run (the language's checks, the DMP files, and for a file that checks clean
//! the run-time pre-flight of [`crate::preflight`]), against the scene and model the client
//! configured (default: any scene's objects, the bundled model). It is computed lazily: an
//! edit drops it, the next request or the idle loop recomputes it once, and the idle loop
//! publishes its diagnostics.

use std::path::{Path, PathBuf};

use lsp_types::Uri;
use taskc_lang::ast;
use taskc_lang::ir::Program;
use taskc_sims::Scene;

use super::index::Index;
use super::position::LineIndex;
use crate::preflight::Against;

/// What the run-time checks are against (`initializationOptions`: `scene`, `model`).
#[derive(Debug, Clone)]
pub struct Config {
    /// `taskc check --scene`.
    pub scene: Option<Scene>,
    /// `taskc check --model`.
    pub model: String,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            scene: None,
            model: "bundled".to_string(),
        }
    }
}

impl Config {
    /// The configuration in `initializationOptions` (`{"scene": "grasp", "model": "kinematic"}`);
    /// what is missing or invalid keeps its default.
    pub fn from_options(options: Option<&serde_json::Value>) -> Self {
        let mut config = Config::default();
        if let Some(o) = options {
            if let Some(scene) = o.get("scene").and_then(|s| s.as_str()) {
                config.scene = scene.parse().ok();
            }
            if let Some(model) = o.get("model").and_then(|s| s.as_str()) {
                config.model = model.to_string();
            }
        }
        config
    }
}

/// One open document.
pub struct Document {
    /// Its URI.
    pub uri: Uri,
    /// The client's version of the text.
    pub version: i32,
    /// The text.
    pub text: String,
    /// The file's path (relative paths in it resolve against its folder); a document that is
    /// not a file gets `untitled.task` in the server's folder.
    pub path: PathBuf,
    /// The analysis of [`Document::text`]; `None` after an edit until recomputed.
    analysis: Option<Analysis>,
    /// The IR of the last text that had one, kept while the text has errors (hover tells the
    /// reader it is that version's).
    last_program: Option<Program>,
    /// Whether the diagnostics of this text are still to be published.
    pub unpublished: bool,
}

/// What the checks found in one text.
pub struct Analysis {
    /// Its line starts.
    pub lines: LineIndex,
    /// Its AST, when it parsed.
    pub ast: Option<ast::File>,
    /// The IR, when the language's checks passed (run-time problems may remain).
    pub program: Option<Program>,
    /// Every diagnostic, in source order.
    pub diagnostics: Vec<taskc_lang::Diagnostic>,
    /// The names and quantities.
    pub index: Index,
}

impl Document {
    /// A document with `text`, not yet analysed.
    pub fn new(uri: Uri, version: i32, text: String) -> Self {
        let path = super::uri::to_path(&uri).unwrap_or_else(|| PathBuf::from("untitled.task"));
        Document {
            uri,
            version,
            text,
            path,
            analysis: None,
            last_program: None,
            unpublished: true,
        }
    }

    /// Replaces the text (full-text sync); the analysis is recomputed on demand, the IR of the
    /// old one kept as the last program.
    pub fn set_text(&mut self, version: i32, text: String) {
        self.version = version;
        self.text = text;
        if let Some(program) = self.analysis.take().and_then(|a| a.program) {
            self.last_program = Some(program);
        }
        self.unpublished = true;
    }

    /// The document with the analysis of its current text, computed if stale.
    pub fn analysis(&mut self, config: &Config) -> View<'_> {
        let (text, path) = (&self.text, &self.path);
        let analysis = self
            .analysis
            .get_or_insert_with(|| analyse(path, text, config));
        View {
            uri: &self.uri,
            version: self.version,
            path,
            text,
            analysis,
            last_program: self.last_program.as_ref(),
        }
    }
}

/// An analysed document.
pub struct View<'a> {
    /// Its URI.
    pub uri: &'a Uri,
    /// The client's version of the text.
    pub version: i32,
    /// Its path.
    pub path: &'a Path,
    /// The text.
    pub text: &'a str,
    /// What the checks found in it.
    pub analysis: &'a Analysis,
    /// The IR of the last text that had one (see [`Document::set_text`]).
    pub last_program: Option<&'a Program>,
}

/// Checks `text` (the file at `path`) as `taskc check` does.
pub fn analyse(path: &Path, text: &str, config: &Config) -> Analysis {
    let against = Against {
        scene: config.scene,
        model: &config.model,
    };
    let mut checked = crate::check::check_source(path, text, Some(&against));
    // A standard-library module opened from its read-only copy (go to definition) is not a
    // program: it names no robot and its tasks are templates. Its text is the library's.
    if path.starts_with(super::stdlib::cache_dir())
        && super::stdlib::modules().iter().any(|m| m.text == text)
    {
        checked.diagnostics.clear();
    }
    let (ast, _) = taskc_lang::parse(0, text);
    // A file whose only errors are run-time ones still has an IR to hover.
    let program = match checked.program {
        Some(p) => Some(p),
        None if ast.is_some() && !checked.diagnostics.iter().any(is_language_error) => {
            taskc_lang::compile(0, text).0
        }
        None => None,
    };
    let index = ast.as_ref().map(Index::new).unwrap_or_default();
    Analysis {
        lines: LineIndex::new(text),
        ast,
        program,
        diagnostics: checked.diagnostics,
        index,
    }
}

/// Whether `d` is an error of the language's checks (not of the run-time pre-flight or of a DMP
/// file, which leave the IR).
fn is_language_error(d: &taskc_lang::Diagnostic) -> bool {
    d.is_error() && !d.code.starts_with("task::run::") && d.code != "task::ir::dmp_file"
}
