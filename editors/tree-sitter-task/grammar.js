/**
 * @file tree-sitter grammar for taskc's `.task` files (robot task hierarchies).
 *
 * The source of truth is the pest grammar `lang/src/grammar.pest`; this file follows it rule by
 * rule (same names where a node is kept, `_`-prefixed where pest's rule is only punctuation or
 * an alternative). Where the two differ on purpose:
 *  - Item keywords are not required to start a line (pest cuts the file into chunks before
 *    every item keyword at column 0 for its error recovery; tree-sitter recovers by itself).
 *  - Keywords are contextual (`word`): `level` in `ft_sensor(level: acceleration)` is a name,
 *    as pest's `ident` allows, because the keyword is not valid there.
 *  - Whitespace is accepted inside a few of pest's atomic tokens (`m / s`, `gains . linear`):
 *    an editor grammar may accept a little more than the compiler, never less.
 *
 * `taskc check` stays the judge of what is valid; this grammar is for highlighting, folding,
 * outlines and text objects.
 */

/// <reference types="tree-sitter-cli/dsl" />
// @ts-check

/** `rule (, rule)*` */
function commaSep1(rule) {
  return seq(rule, repeat(seq(',', rule)));
}

const PREC = {
  add: 1,
  mul: 2,
  neg: 3,
  pow: 4,
  call: 5,
};

module.exports = grammar({
  name: 'task',

  word: $ => $.identifier,

  extras: $ => [/\s/, /\uFEFF/, $.comment],

  // A comma after an axes block, a gain, a source block or a stiffness value may continue its
  // list or be the optional separator before the next property (pest tries the list first and
  // backtracks); the GLR parser keeps both until the next token decides.
  conflicts: $ => [
    [$.axes_prop],
    [$.gains_prop],
    [$.block_sources],
    [$.stiffness_prop],
    [$.spring_prop],
  ],

  rules: {
    source_file: $ => repeat($._item),

    _item: $ => choice(
      $.use_decl,
      $.robot_decl,
      $.dmp_decl,
      $.task_decl,
      $.priority_decl,
      $.run_block,
    ),

    // -----------------------------------------------------------------------------------------
    // Words and literals

    identifier: _ => /[A-Za-z_][A-Za-z0-9_]*/,

    comment: _ => token(choice(
      seq('//', /[^\n]*/),
      seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/'),
    )),

    // A signed number outside expressions: `80`, `-0.5`, `1e-3`.
    number: _ => /-?[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?/,

    string: $ => seq('"', optional($.string_content), '"'),
    string_content: _ => token.immediate(prec(1, /([^"\\\n]|\\["\\])+/)),

    // `m`, `m/s^2`, `1/s`, `Nm/rad`. Built from names, so that a keyword where one is valid
    // (`level 0.3` then `frame ee`) is the keyword, as pest's `!keyword`.
    unit: $ => choice(
      seq('1/', $._unit_factor),
      seq($._unit_factor, optional(seq(token.immediate('/'), $._unit_factor))),
    ),
    _unit_factor: $ => seq($.identifier, optional($.unit_power)),
    unit_power: _ => token.immediate(/\^[0-9]+/),

    vector: $ => seq('[', commaSep1($.number), ']'),

    // A number or a vector, with an optional unit.
    quantity: $ => seq(choice($.vector, $.number), optional($.unit)),

    // `key: value` inside parentheses.
    arg: $ => seq(field('key', $.identifier), ':', field('value', $.quantity)),

    // -----------------------------------------------------------------------------------------
    // Items

    path: $ => seq($.identifier, repeat(seq('::', $.identifier))),
    use_decl: $ => seq('use', $.path),

    dmp_decl: $ => seq('dmp', field('name', $.identifier), 'from', field('file', $.string)),

    robot_decl: $ => seq(
      'robot',
      field('name', $.identifier),
      '{',
      repeat(seq($._robot_prop, optional(','))),
      '}',
    ),
    _robot_prop: $ => choice(
      $.model_prop,
      $.base_prop,
      $.robot_joints,
      $.robot_frame,
      $.home_prop,
    ),
    model_prop: $ => seq('model', $.string),
    base_prop: $ => seq('base', $.identifier),
    robot_joints: $ => seq('joints', '[', commaSep1($.identifier), ']'),
    robot_frame: $ => seq('frame', field('name', $.identifier), ':', field('link', $.identifier)),
    home_prop: $ => seq('home', $.vector),

    task_decl: $ => seq(
      'task',
      field('name', $.identifier),
      ':',
      field('type', choice($.task_type, $.task_base)),
      optional(field('body', $.task_body)),
    ),
    task_body: $ => seq('{', repeat(seq($._prop, optional(','))), '}'),
    // A template's name, or a dotted name (`joint.positon`) kept for the checker's suggestion.
    task_base: $ => seq(
      $.identifier,
      repeat(seq(token.immediate('.'), alias(token.immediate(/[A-Za-z_][A-Za-z0-9_]*/), $.identifier))),
    ),
    task_type: _ => choice(
      'joint.position',
      'cartesian.position',
      'cartesian.orientation',
      'cartesian.pose',
      'force.indirect',
      'force.measured',
    ),

    _prop: $ => choice(
      $.frame_prop,
      $.axes_prop,
      $.source_prop,
      $.gains_prop,
      $.bound_prop,
      $.limits_prop,
      $.level_prop,
      $.stiffness_prop,
      $.spring_prop,
      $.feedback_prop,
    ),

    frame_prop: $ => seq('frame', $.identifier),

    axes_prop: $ => seq('axes', commaSep1($._axes_block)),
    _axes_block: $ => choice($.joints_block, $.cartesian_block),
    joints_block: $ => seq(
      'joints',
      choice(seq('.', 'all'), seq('[', commaSep1($.identifier), ']')),
    ),
    cartesian_block: $ => seq(
      field('frame', $.axis_frame),
      '.',
      field('components', $.axis_components),
    ),
    axis_frame: _ => choice('world', 'frame'),
    axis_components: _ => /(rx|ry|rz|x|y|z)+/,

    source_prop: $ => seq('source', choice($.block_sources, $._simple_source)),
    // Table 3.5: `position: fn(t) [...] m, orientation: init`.
    block_sources: $ => commaSep1($.block_source),
    block_source: $ => seq(field('block', $.block_name), ':', $._simple_source),
    block_name: _ => choice('position', 'orientation'),
    _simple_source: $ => choice(
      $.src_zero,
      $.src_init,
      $.src_ft_sensor,
      $.src_dmp_mpc,
      $.src_dmp,
      $.src_object,
      $.src_fn,
      $.quantity,
    ),
    src_zero: _ => 'zero',
    src_init: _ => 'init',
    src_ft_sensor: $ => seq(
      'ft_sensor',
      optional(seq('(', optional(commaSep1(choice($.arg, $.word_arg))), ')')),
    ),
    // `key: word` inside parentheses (`level: acceleration`).
    word_arg: $ => seq(field('key', $.identifier), ':', field('value', $.identifier)),
    src_dmp: $ => seq('dmp', '(', $.dmp_ref, repeat(seq(',', $.goal_arg)), ')'),
    src_dmp_mpc: $ => seq(
      'dmp_mpc',
      '(',
      $.dmp_ref,
      repeat(seq(',', choice($.goal_arg, $.arg))),
      ')',
    ),
    goal_arg: $ => seq('goal', ':', $.src_object),
    dmp_ref: $ => seq(field('dmp', $.identifier), optional(seq('.', field('part', $.identifier)))),
    src_object: $ => seq('object', '(', field('name', $.identifier), repeat(seq(',', $.arg)), ')'),
    src_fn: $ => seq(
      'fn',
      '(',
      field('parameter', $.identifier),
      ')',
      field('body', choice($.expr_vector, $._expr)),
      optional($.unit),
    ),
    expr_vector: $ => seq('[', commaSep1($._expr), ']'),

    gains_prop: $ => seq('gains', optional($.gain_block), commaSep1($.gain)),
    gain_block: $ => seq('.', $.gain_block_name),
    gain_block_name: _ => choice('linear', 'angular'),
    gain: $ => seq(field('name', $.gain_name), field('value', $.quantity)),
    gain_name: _ => choice('M', 'D', 'K'),

    bound_prop: $ => seq(
      'bound',
      field('kind', $.bound_kind),
      field('low', $.quantity),
      '..',
      field('high', $.quantity),
    ),
    bound_kind: _ => choice('position', 'velocity', 'acceleration'),

    limits_prop: $ => seq('limits', $.limit_kind),
    limit_kind: _ => 'joints',

    level_prop: $ => seq('level', $.number),

    stiffness_prop: $ => seq('stiffness', commaSep1($.quantity)),
    spring_prop: $ => seq('spring', commaSep1($.quantity)),

    // `feedback physical`: the task's error from the physical robot; `virtual` is the default.
    feedback_prop: $ => seq('feedback', $.feedback_kind),
    feedback_kind: _ => choice('physical', 'virtual'),

    priority_decl: $ => seq(
      'priority',
      choice($.priority_matrix, $.priority_soft, $.priority_chain),
    ),
    priority_matrix: $ => seq('matrix', '{', repeat(seq($.matrix_row, optional(','))), '}'),
    matrix_row: $ => seq(field('task', $.identifier), ':', $.vector),
    priority_soft: $ => seq($.identifier, '~', $.identifier, ':', $.number),
    priority_chain: $ => seq($.identifier, repeat1(seq('>', $.identifier))),

    run_block: $ => seq('run', '{', repeat(seq($._run_setting, optional(','))), '}'),
    _run_setting: $ => choice(
      $.rate_setting,
      $.duration_law_setting,
      $.duration_setting,
      $.phase_setting,
      $.objective_setting,
      $.start_setting,
    ),
    rate_setting: $ => seq('rate', $.quantity),
    duration_setting: $ => seq('duration', $.quantity),
    phase_setting: $ => seq('phase', $.law),
    duration_law_setting: $ => seq('duration_law', $.law),
    // `objective coupled` (the default), `objective thesis` or `objective projected`.
    objective_setting: $ => seq('objective', alias($.identifier, $.objective_name)),
    start_setting: $ => seq('start', $.quantity),
    // `linear`, `hold(x: 0.5)`, `stretch(gain: 2, threshold: 0.01)`.
    law: $ => seq(
      alias($.identifier, $.law_name),
      optional(seq('(', optional(commaSep1($.arg)), ')')),
    ),

    // -----------------------------------------------------------------------------------------
    // Expressions of time: `^` binds tighter than unary minus, which binds tighter than `*` `/`,
    // then `+` `-` (as the parser's PrattParser).

    _expr: $ => choice(
      $.expr_number,
      $.call,
      $.name,
      $.paren,
      $.unary,
      $.binary,
    ),
    expr_number: _ => /[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?/,
    call: $ => prec(PREC.call, seq(field('function', $.identifier), '(', $._expr, ')')),
    name: $ => $.identifier,
    paren: $ => seq('(', $._expr, ')'),
    unary: $ => prec(PREC.neg, seq('-', $._expr)),
    binary: $ => choice(
      prec.left(PREC.add, seq(field('left', $._expr), field('operator', choice('+', '-')), field('right', $._expr))),
      prec.left(PREC.mul, seq(field('left', $._expr), field('operator', choice('*', '/')), field('right', $._expr))),
      prec.right(PREC.pow, seq(field('left', $._expr), field('operator', '^'), field('right', $._expr))),
    ),
  },
});
