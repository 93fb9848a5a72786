" Syntax highlighting for taskc's `.task` files, by regular expressions (for Neovim without
" tree-sitter; editors/tree-sitter-task has the grammar). The words are those of
" lang/src/grammar.pest, as in the VS Code grammar.
if exists('b:current_syntax')
  finish
endif

syntax keyword taskItem use robot dmp task priority run from matrix
syntax keyword taskProperty frame axes source gains bound limits level stiffness spring feedback
syntax keyword taskProperty model base joints home
syntax keyword taskSetting rate duration duration_law phase objective start
syntax match taskType /\<\%(joint\.position\|cartesian\.position\|cartesian\.orientation\|cartesian\.pose\|force\.indirect\|force\.measured\)\>/
syntax keyword taskSource zero init ft_sensor dmp_mpc object fn goal
syntax keyword taskBlock position orientation velocity acceleration linear angular all
syntax keyword taskBlock physical virtual
syntax match taskAxes /\<\%(world\|frame\)\.\%(rx\|ry\|rz\|x\|y\|z\)\+\>/
syntax match taskGain /\<[MDK]\>/
syntax match taskPath /\<std\%(::\w\+\)\+/
syntax match taskNumber /-\?\<\d\+\%(\.\d\+\)\?\%([eE][+-]\?\d\+\)\?/ nextgroup=taskUnit skipwhite
syntax match taskUnit /\%(1\/\)\?\a\+\%(^\d\+\)\?\%(\/\a\+\%(^\d\+\)\?\)\?/ contained
syntax match taskOperator /[>~^*+]\|\.\./
syntax region taskString start=/"/ skip=/\\[\\"]/ end=/"/ oneline
syntax keyword taskTodo TODO FIXME XXX contained
syntax match taskComment /\/\/.*$/ contains=taskTodo
syntax region taskComment start=/\/\*/ end=/\*\// contains=taskTodo

highlight default link taskItem Keyword
highlight default link taskProperty Identifier
highlight default link taskSetting Identifier
highlight default link taskType Type
highlight default link taskSource Function
highlight default link taskBlock Constant
highlight default link taskAxes Constant
highlight default link taskGain Constant
highlight default link taskPath Include
highlight default link taskNumber Number
highlight default link taskUnit Type
highlight default link taskOperator Operator
highlight default link taskString String
highlight default link taskTodo Todo
highlight default link taskComment Comment

let b:current_syntax = 'task'
