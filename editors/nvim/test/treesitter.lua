-- Headless check of editors/tree-sitter-task in Neovim's own tree-sitter (tests/editor_nvim.rs):
--
--   TASKC_TS_PARSER=task.so TASKC_TS_QUERY=highlights.scm TASKC_TS_FILES=list.txt \
--     TASKC_NVIM_OUT=out.json nvim --headless --clean -u editors/nvim/test/treesitter.lua
--
-- Loads the compiled parser, compiles the highlight query, and parses each file named in
-- TASKC_TS_FILES (one path a line): `files[path]` is whether its tree has an error and how many
-- highlight captures it has.
local result = { files = {}, errors = {} }
local ok, err = pcall(function()
  local parser = assert(os.getenv('TASKC_TS_PARSER'), 'TASKC_TS_PARSER is not set')
  local query_file = assert(os.getenv('TASKC_TS_QUERY'), 'TASKC_TS_QUERY is not set')
  local list = assert(os.getenv('TASKC_TS_FILES'), 'TASKC_TS_FILES is not set')
  -- `require_language` before 0.9, `language.add` after.
  if vim.treesitter.language.add then
    vim.treesitter.language.add('task', { path = parser })
  else
    vim.treesitter.require_language('task', parser)
  end
  local source = table.concat(vim.fn.readfile(query_file), '\n')
  local parse_query = vim.treesitter.query.parse or vim.treesitter.query.parse_query
  local query = parse_query('task', source)
  for _, path in ipairs(vim.fn.readfile(list)) do
    local text = table.concat(vim.fn.readfile(path), '\n')
    local tree = vim.treesitter.get_string_parser(text, 'task'):parse()[1]
    local captures = 0
    for _ in query:iter_captures(tree:root(), text, 0, -1) do
      captures = captures + 1
    end
    result.files[path] = { error = tree:root():has_error(), captures = captures }
  end
end)
if not ok then
  table.insert(result.errors, tostring(err))
end
local f = assert(io.open(assert(os.getenv('TASKC_NVIM_OUT')), 'w'))
f:write(vim.fn.json_encode(result))
f:close()
vim.cmd(ok and 'qall!' or 'cquit!')
