//! Pest's syntax errors → diagnostics in the user's words.
//!
//! pest reports the rules it tried at the furthest point it reached. Each rule has a phrase
//! ("a task type such as `cartesian.pose`"); the message lists the phrases and what was found
//! instead, and the help comes from the most telling rule.

use pest::error::{Error, ErrorVariant, InputLocation};

use super::Rule;
use crate::Span;
use crate::diagnostic::Diagnostic;

/// What the user should have written where `rule` was tried.
fn phrase(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "the end of the item",
        Rule::chunk | Rule::item => "an item (`use`, `robot`, `dmp`, `task`, `priority` or `run`)",
        Rule::ident | Rule::name => "a name",
        Rule::kw_use => "`use`",
        Rule::kw_robot => "`robot`",
        Rule::kw_model => "`model`",
        Rule::kw_base => "`base`",
        Rule::kw_home => "`home`",
        Rule::robot_decl => "a `robot` item",
        Rule::robot_prop => "a robot property (`model`, `base`, `joints`, `frame` or `home`)",
        Rule::model_prop => "a `model` property",
        Rule::base_prop => "a `base` property",
        Rule::robot_joints => "a `joints` list such as `[torso_lift_joint, arm_1_joint]`",
        Rule::robot_frame => "a frame such as `frame ee: ee_link`",
        Rule::home_prop => "a `home` posture such as `[0.15, 0.2]`",
        Rule::task_body => "a task body `{ … }`",
        Rule::kw_dmp => "`dmp`",
        Rule::kw_from => "`from`",
        Rule::kw_task => "`task`",
        Rule::kw_priority => "`priority`",
        Rule::kw_matrix => "`matrix`",
        Rule::kw_run => "`run`",
        Rule::kw_frame => "`frame`",
        Rule::kw_axes => "`axes`",
        Rule::kw_source => "`source`",
        Rule::kw_gains => "`gains`",
        Rule::kw_bound => "`bound`",
        Rule::kw_limits => "`limits`",
        Rule::kw_feedback => "`feedback`",
        Rule::kw_level => "`level`",
        Rule::kw_stiffness => "`stiffness`",
        Rule::kw_spring => "`spring`",
        Rule::kw_joints => "`joints`",
        Rule::kw_all => "`all`",
        Rule::kw_rate => "`rate`",
        Rule::kw_duration => "`duration`",
        Rule::kw_duration_law => "`duration_law`",
        Rule::kw_objective => "`objective`",
        Rule::kw_start => "`start`",
        Rule::objective_name => "an objective (`coupled`, `thesis` or `projected`)",
        Rule::kw_phase => "`phase`",
        Rule::kw_dmp_mpc => "`dmp_mpc`",
        Rule::kw_object => "`object`",
        Rule::kw_fn => "`fn`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbracket => "`[`",
        Rule::rbracket => "`]`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::dot => "`.`",
        Rule::dotdot => "`..`",
        Rule::path_sep => "`::`",
        Rule::gt => "`>`",
        Rule::tilde => "`~`",
        Rule::number | Rule::expr_number => "a number",
        Rule::string | Rule::string_inner => "a string in double quotes",
        Rule::unit => "a unit such as `m` or `rad/s`",
        Rule::vector => "a vector such as `[0.5, 0, 0.8]`",
        Rule::quantity => "a value (a number or a vector such as `[0.5, 0, 0.8]`, with a unit)",
        Rule::arg => "an argument such as `tau: 6 s`",
        Rule::use_decl => "a `use` item",
        Rule::dmp_decl => "a `dmp` item",
        Rule::task_decl => "a `task` item",
        // One phrase for both, so "expected" lists it once.
        Rule::task_type | Rule::task_base => {
            "a task type such as `cartesian.pose` or `joint.position` (or a template)"
        }
        Rule::prop => {
            "a property (`frame`, `axes`, `source`, `gains`, `bound`, `limits`, `level`, `stiffness`, `spring` or `feedback`)"
        }
        Rule::frame_prop => "a `frame` property",
        Rule::axes_prop => "an `axes` property",
        Rule::source_prop => "a `source` property",
        Rule::gains_prop => "a `gains` property",
        Rule::bound_prop => "a `bound` property",
        Rule::limits_prop => "a `limits` property",
        Rule::feedback_prop => "a `feedback` property",
        Rule::level_prop => "a `level` property",
        Rule::stiffness_prop => "a `stiffness` property",
        Rule::spring_prop => "a `spring` property",
        Rule::axes_block | Rule::joints_block | Rule::cartesian_block => {
            "axes such as `world.xyz`, `frame.rz` or `joints.all`"
        }
        Rule::axis_frame => "`world` or `frame`",
        Rule::axis_components => "axis components such as `xyz`, `z` or `rxryrz`",
        Rule::source | Rule::block_sources | Rule::simple_source => {
            "a source (`zero`, `init`, `ft_sensor`, a constant, `dmp(…)`, `dmp_mpc(…)`, \
             `object(…)` or `fn(t) …`)"
        }
        Rule::block_source | Rule::block_name => "a block such as `position:`",
        Rule::src_zero => "`zero`",
        Rule::src_init => "`init`",
        Rule::src_ft_sensor | Rule::kw_ft_sensor => "`ft_sensor`",
        Rule::ft_arg => "an `ft_sensor` setting such as `force_deadband: 2 N` or `level: velocity`",
        Rule::word_arg => "a setting such as `level: acceleration`",
        Rule::src_dmp => "`dmp(…)`",
        Rule::src_dmp_mpc => "`dmp_mpc(…)`",
        Rule::src_object => "`object(…)`",
        Rule::goal_arg => "`goal: object(…)`",
        Rule::kw_goal => "`goal`",
        Rule::src_fn => "`fn(t) …`",
        Rule::dmp_ref => "a DMP name such as `grasp` or `grasp.position`",
        Rule::expr_vector => "a vector of expressions such as `[cos(t), sin(t), 0.8]`",
        Rule::gain_block | Rule::gain_block_name => "`.linear` or `.angular`",
        Rule::gain | Rule::gain_name => "a gain (`M`, `D` or `K`) with its value",
        Rule::bound_kind => "`position`, `velocity` or `acceleration`",
        Rule::limit_kind => "`joints`",
        Rule::feedback_kind => "`physical` or `virtual`",
        Rule::priority_decl => "a `priority` item",
        Rule::priority_matrix => "`matrix {`",
        Rule::matrix_row => "a matrix row such as `reach: [0, 0, 0]`",
        Rule::priority_soft | Rule::priority_chain => "task names joined by `>` or `~`",
        Rule::run_block => "a `run` item",
        Rule::run_setting
        | Rule::rate_setting
        | Rule::duration_setting
        | Rule::phase_setting
        | Rule::duration_law_setting
        | Rule::objective_setting
        | Rule::start_setting => {
            "a run setting (`rate`, `duration`, `phase`, `duration_law`, `objective` or `start`)"
        }
        Rule::law | Rule::law_name => "a law such as `linear` or `hold(x: 0.5)`",
        Rule::expr | Rule::call | Rule::paren => "an expression",
        Rule::neg | Rule::sub => "`-`",
        Rule::add => "`+`",
        Rule::mul => "`*`",
        Rule::div => "`/`",
        Rule::pow => "`^`",
        // Silent rules: pest never reports them.
        Rule::WHITESPACE | Rule::COMMENT => "whitespace",
        Rule::ident_char | Rule::reserved | Rule::keyword | Rule::unit_factor => "a word",
        Rule::sep => "`,`",
        Rule::prefix | Rule::infix => "an operator",
        Rule::primary => "an expression",
    }
}

/// How to fix an error where `rule` was expected, for the rules worth a hint.
fn hint(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::task_type | Rule::task_base => {
            "write the type after the colon: `task reach: cartesian.position { … }`; the types \
             are joint.position, cartesian.position, cartesian.orientation, cartesian.pose, \
             force.indirect and force.measured (or a template of `std::tasks`, such as \
             `task rest: posture_damping`)"
        }
        Rule::robot_prop => {
            "a robot body lists `model \"FILE.urdf\"`, `base LINK`, `joints [a, b]`, \
             `frame NAME: LINK` and `home [values]`, and ends with `}`"
        }
        Rule::axis_components | Rule::axis_frame | Rule::axes_block => {
            "axes are `world.` or `frame.` followed by components from x y z rx ry rz (e.g. \
             `world.xyz`, `frame.rxry`), or `joints.all`, or `joints[name, …]`"
        }
        Rule::gain | Rule::gain_name => {
            "write each gain as a letter and a value: `gains M 1, D 80, K 300`"
        }
        Rule::quantity | Rule::number | Rule::vector => {
            "write a number such as `80`, `-0.5` or `1e-3`, or a vector such as `[0.5, 0, 0.8]`, \
             optionally followed by a unit such as `m/s`"
        }
        Rule::source | Rule::simple_source => {
            "a source is `zero`, `init`, `ft_sensor`, a constant (`-1 N`), `dmp(grasp.position)`, \
             `dmp_mpc(grasp.position, horizon: 10)`, `object(cube_A)`, `fn(t) [...] m`, or one \
             per block: `position: …, orientation: …`"
        }
        Rule::bound_kind | Rule::dotdot => {
            "write a bound as `bound KIND LOW .. HIGH`, e.g. `bound velocity -0.5 m/s .. 0.5 m/s`"
        }
        Rule::limit_kind => "the only limits are the joint limits: `limits joints`",
        Rule::feedback_kind => {
            "`feedback physical` reads the task's error from the physical robot; `feedback \
             virtual` (the default) from the virtual one"
        }
        Rule::gain_block | Rule::gain_block_name => "write `gains.linear …` or `gains.angular …`",
        Rule::prop => {
            "a task body lists properties such as `axes world.xyz`, `source zero` or `gains D 80`, \
             and ends with `}`"
        }
        Rule::run_setting => {
            "a run block lists settings such as `rate 500 Hz`, `duration 10 s` or \
             `phase linear(tau: 6 s)`, and ends with `}`"
        }
        Rule::law | Rule::law_name => {
            "name a law, with arguments in parentheses if it takes any: `hold(x: 0.5)`"
        }
        Rule::matrix_row => "write one row per task: `reach: [0, 0, 0]`, and end with `}`",
        Rule::priority_soft
        | Rule::priority_chain
        | Rule::priority_matrix
        | Rule::gt
        | Rule::tilde => {
            "write `priority a > b > c`, `priority a ~ b : 0.5`, or `priority matrix { a: [0, 1] … }`"
        }
        Rule::string | Rule::string_inner => {
            "write the path in double quotes: `\"demos/grasp.dmp.json\"`"
        }
        Rule::expr | Rule::expr_number | Rule::name | Rule::call | Rule::paren => {
            "an expression combines numbers, the parameter `t`, `pi`, `+ - * / ^`, parentheses \
             and calls such as `sin(2*pi*t)`"
        }
        Rule::dmp_ref => "name a declared DMP, optionally with its part: `grasp.position`",
        Rule::arg => "write arguments as `key: value`, separated by commas",
        Rule::item | Rule::chunk => {
            "a file holds `use`, `robot`, `dmp`, `task`, `priority` and `run` items; start each on its own line"
        }
        Rule::ident => "names start with a letter or `_` and go on with letters, digits and `_`",
        Rule::rbrace => "close the block with `}`",
        Rule::rparen => "close the parentheses with `)`",
        Rule::rbracket => "close the brackets with `]`",
        Rule::colon => "a colon is missing here",
        _ => return None,
    })
}

/// The characters that may appear outside strings and comments.
fn is_language_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c.is_ascii_whitespace() || "_{}[]():,.~>+-*/^\"".contains(c)
}

fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// `a`, `a or b`, `a, b or c`.
fn join(phrases: &[&str]) -> String {
    match phrases {
        [] => String::from("something else"),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Where pest's `error` is, in bytes from the start of the text it parsed.
pub(super) fn position(error: &Error<Rule>) -> usize {
    match error.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((p, _)) => p,
    }
}

/// Whether pest would have taken a new property (or run setting) where `error` is.
pub(super) fn property_may_start(error: &Error<Rule>) -> bool {
    match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => positives
            .iter()
            .any(|r| matches!(r, Rule::prop | Rule::robot_prop | Rule::run_setting)),
        ErrorVariant::CustomError { .. } => false,
    }
}

/// The diagnostic for `error`, which pest raised on the chunk `chunk` that starts at byte
/// `offset` of file `file`; `at_file_end` says whether the chunk ends the file.
pub(super) fn syntax_error(
    file: u32,
    chunk: &str,
    offset: usize,
    at_file_end: bool,
    error: &Error<Rule>,
) -> Diagnostic {
    let end = chunk.len();
    let pos = position(error).min(end);
    let span32 = |a: usize, b: usize| {
        let c = |i: usize| u32::try_from(offset + i).unwrap_or(u32::MAX);
        Span::new(file, c(a), c(b))
    };
    let mut positives: Vec<Rule> = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => positives.clone(),
        ErrorVariant::CustomError { message } => {
            // pest's own guards (stack or call limit) stopped the parse.
            let next = chunk.get(pos..end).and_then(|r| r.chars().next());
            let len = next.map_or(0, char::len_utf8);
            return Diagnostic::error(
                "task::syntax::too_complex",
                format!("this item is too complex to parse ({message})"),
                span32(pos, pos + len),
            )
            .with_label("the parser gave up here")
            .with_help("simplify the item: fewer nested parentheses or shorter expressions");
        }
    };
    let rest = chunk.get(pos..end).unwrap_or_default();
    let Some(c) = rest.chars().next() else {
        // At the end of the chunk: point just after the last token of the item.
        let before = chunk.get(..pos).unwrap_or_default();
        let last = before.trim_end().len();
        let found = if at_file_end {
            "the end of the file"
        } else {
            "the start of the next item"
        };
        positives.retain(|r| *r != Rule::EOI);
        let d = unexpected(&positives, found, span32(last, last), "missing here");
        return if positives.contains(&Rule::rbrace) {
            d.with_help("close the block with `}` before the item ends")
        } else {
            d
        };
    };
    if !is_language_char(c) {
        return Diagnostic::error(
            "task::syntax::invalid_character",
            format!("unexpected character `{}`", c.escape_debug()),
            span32(pos, pos + c.len_utf8()),
        )
        .with_label("not part of the language")
        .with_help(format!(
            "remove it; outside strings and comments, taskc uses ASCII letters, digits, `_` and \
             the symbols {{ }} [ ] ( ) : , . ~ > + - * / ^ (expected here: {})",
            join(&phrases(&positives))
        ));
    }
    let word_len = if c.is_ascii_alphabetic() || c == '_' {
        // A dotted word such as `cartesian.posit` is shown whole.
        let bytes = rest.as_bytes();
        let mut n = 0;
        while n < bytes.len() {
            let b = bytes[n];
            let dotted = b == b'.' && bytes.get(n + 1).is_some_and(|b| b.is_ascii_alphabetic());
            if b.is_ascii_alphanumeric() || b == b'_' || dotted {
                n += 1;
            } else {
                break;
            }
        }
        n
    } else if is_word_char(c) {
        rest.find(|ch: char| !is_word_char(ch))
            .unwrap_or(rest.len())
    } else {
        c.len_utf8()
    };
    let word = rest.get(..word_len).unwrap_or_default();
    let span = span32(pos, pos + word_len);
    if positives.contains(&Rule::ident)
        && ["use", "robot", "dmp", "task", "priority", "run"].contains(&word)
    {
        return Diagnostic::error(
            "task::syntax::keyword_as_name",
            format!("expected a name, found the keyword `{word}`"),
            span,
        )
        .with_label("a keyword, not a name")
        .with_help(format!(
            "`{word}` starts an item and cannot be used as a name; choose another name"
        ));
    }
    unexpected(&positives, &format!("`{word}`"), span, "unexpected here")
}

/// The rules that make up the start of an expression, reported together as "an expression".
fn starts_expression(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::expr_number
            | Rule::name
            | Rule::ident
            | Rule::lparen
            | Rule::neg
            | Rule::call
            | Rule::paren
    )
}

/// The hints that say least about the place, tried after all the others.
fn is_generic(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::ident | Rule::rbrace | Rule::rparen | Rule::rbracket | Rule::colon | Rule::comma
    )
}

fn phrases(positives: &[Rule]) -> Vec<&'static str> {
    let in_expression = positives.contains(&Rule::expr_number);
    let mut out: Vec<&'static str> = Vec::new();
    for p in positives.iter().map(|r| {
        if in_expression && starts_expression(*r) {
            phrase(Rule::expr)
        } else {
            phrase(*r)
        }
    }) {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

fn unexpected(positives: &[Rule], found: &str, span: Span, label: &str) -> Diagnostic {
    let list = phrases(positives);
    let in_expression = positives.contains(&Rule::expr_number);
    let help = positives
        .iter()
        .filter(|r| !is_generic(**r))
        .map(|r| if in_expression && starts_expression(*r) { Rule::expr } else { *r })
        .chain(positives.iter().copied())
        .find_map(hint)
        .unwrap_or(
        "check the syntax here; what holds the error was skipped, and the rest of the file is still checked",
    );
    let label = if list.len() == 1 {
        format!("expected {}", list[0])
    } else {
        label.to_string()
    };
    Diagnostic::error(
        "task::syntax::unexpected",
        format!("expected {}, found {found}", join(&list)),
        span,
    )
    .with_label(label)
    .with_help(help)
}
