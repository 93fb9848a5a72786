; Highlighting of `.task` files. Capture names follow the common set (nvim-treesitter, Helix,
; Zed, the tree-sitter CLI's theme), most specific first where editors fall back by prefix.

(comment) @comment
(string) @string
(number) @number
(expr_number) @number
(unit) @type.builtin
(unit_power) @type.builtin

; Items.
["use" "robot" "task" "priority" "run" "from" "matrix"] @keyword
(dmp_decl "dmp" @keyword)

; Properties of tasks and robots, and run settings.
; (`frame` and `joints` only where they are properties: `axes frame.x`, `axes joints.all` and
; `limits joints` are not.)
[
  "axes" "source" "gains" "bound" "limits" "level" "stiffness" "spring" "feedback"
  "model" "base" "home"
  "rate" "duration" "duration_law" "phase" "objective" "start"
] @property
(frame_prop "frame" @property)
(robot_frame "frame" @property)
(robot_joints "joints" @property)

; Types: the built-in task types, a template or misspelt type as a base.
(task_type) @type.builtin
(task_base (identifier) @type)

; Definitions.
(task_decl name: (identifier) @function)
(dmp_decl name: (identifier) @function)
(robot_decl name: (identifier) @function)
(robot_frame name: (identifier) @variable.member)
(matrix_row task: (identifier) @function.call)
(priority_chain (identifier) @function.call)
(priority_soft (identifier) @function.call)

; `use std::tasks`.
(path (identifier) @module)

; Sources.
(src_zero) @constant.builtin
(src_init) @constant.builtin
["ft_sensor" "dmp_mpc" "object" "fn" "goal"] @function.builtin
(src_dmp "dmp" @function.builtin)
(dmp_ref dmp: (identifier) @function.call)
(dmp_ref part: (identifier) @variable.member)
(src_object name: (identifier) @constant)
(block_name) @variable.member
(src_fn parameter: (identifier) @variable.parameter)

; Axes, gains, bounds.
(axis_frame) @variable.builtin
(joints_block "joints" @variable.builtin)
(axis_components) @constant
(joints_block "all" @constant.builtin)
(gain_name) @constant
(gain_block_name) @variable.member
(bound_kind) @variable.member
(limit_kind) @constant.builtin
(feedback_kind) @constant.builtin

; `key: value` arguments, laws and objectives.
(arg key: (identifier) @variable.parameter)
(word_arg key: (identifier) @variable.parameter)
(word_arg value: (identifier) @constant)
(law_name) @function.builtin
(objective_name) @constant.builtin

; Expressions of time.
(call function: (identifier) @function.builtin)
(name (identifier) @variable)

["+" "-" "*" "/" "^" ">" "~" ".."] @operator
["{" "}" "[" "]" "(" ")"] @punctuation.bracket
["," ":" "::" "."] @punctuation.delimiter
