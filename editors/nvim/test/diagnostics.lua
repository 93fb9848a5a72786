-- Headless test of the plugin against a real `taskc lsp` (tests/editor_nvim.rs runs it):
--
--   TASKC_BIN=target/debug/taskc TASKC_NVIM_FILE=bad.task TASKC_NVIM_OUT=out.json \
--     nvim --headless --clean -u editors/nvim/test/diagnostics.lua
--
-- Opens TASKC_NVIM_FILE, starts `$TASKC_BIN lsp` through the plugin, waits (at most
-- TASKC_NVIM_TIMEOUT_MS, default 20000) for a `textDocument/publishDiagnostics` with at least one
-- diagnostic for the file, writes what arrived to TASKC_NVIM_OUT as JSON and quits: `published`
-- holds each notification as the server sent it, `diagnostics` what Neovim made of them
-- (`vim.diagnostic.get`), `timed_out` whether none came in time. With TASKC_NVIM_HOVER=LINE:COL
-- (0-based) it also asks for the hover there: `hover` is its text.
local here = vim.fn.fnamemodify(debug.getinfo(1, 'S').source:sub(2), ':p:h')
local plugin = vim.fn.fnamemodify(here, ':h')
vim.opt.runtimepath:prepend(plugin)
vim.cmd('filetype plugin on')

local bin = os.getenv('TASKC_BIN') or 'taskc'
local file = assert(os.getenv('TASKC_NVIM_FILE'), 'TASKC_NVIM_FILE is not set')
local out = assert(os.getenv('TASKC_NVIM_OUT'), 'TASKC_NVIM_OUT is not set')
local timeout = tonumber(os.getenv('TASKC_NVIM_TIMEOUT_MS') or '20000')

local result = {
  nvim = tostring(vim.version().major) .. '.' .. vim.version().minor .. '.' .. vim.version().patch,
  filetype = '',
  published = {},
  diagnostics = {},
  timed_out = false,
  hover = vim.NIL,
  errors = {},
}

local function write_result()
  local f = assert(io.open(out, 'w'))
  f:write(vim.fn.json_encode(result))
  f:close()
end

local uri = vim.uri_from_fname(vim.fn.fnamemodify(file, ':p'))
local publish = 'textDocument/publishDiagnostics'

local function run()
  local ok, err = pcall(function()
    require('taskc').setup({
      cmd = { bin, 'lsp' },
      handlers = {
        [publish] = function(e, res, ctx, config)
          table.insert(result.published, res)
          return vim.lsp.handlers[publish](e, res, ctx, config)
        end,
      },
    })
    vim.cmd('edit ' .. vim.fn.fnameescape(file))
    result.filetype = vim.bo.filetype
    result.timed_out = not vim.wait(timeout, function()
      for _, p in ipairs(result.published) do
        if p.uri == uri and #p.diagnostics > 0 then
          return true
        end
      end
      return false
    end, 20)
    -- Neovim's own view of them (its handler has run by now).
    vim.wait(200)
    for _, d in ipairs(vim.diagnostic.get(0)) do
      table.insert(result.diagnostics, {
        lnum = d.lnum,
        col = d.col,
        end_lnum = d.end_lnum,
        end_col = d.end_col,
        severity = d.severity,
        message = d.message,
        code = d.code,
        source = d.source,
      })
    end
    local at = os.getenv('TASKC_NVIM_HOVER')
    if at then
      local line, col = at:match('^(%d+):(%d+)$')
      local params = {
        textDocument = { uri = uri },
        position = { line = tonumber(line), character = tonumber(col) },
      }
      local replies = vim.lsp.buf_request_sync(0, 'textDocument/hover', params, 10000) or {}
      for _, reply in pairs(replies) do
        if reply.result and reply.result.contents then
          local lines = vim.lsp.util.convert_input_to_markdown_lines(reply.result.contents)
          result.hover = table.concat(lines, '\n')
        elseif reply.err then
          table.insert(result.errors, 'hover: ' .. vim.inspect(reply.err))
        end
      end
    end
  end)
  if not ok then
    table.insert(result.errors, tostring(err))
  end
  write_result()
  -- A clean shutdown: `shutdown` and `exit` to the server, then quit.
  local clients = vim.lsp.get_active_clients()
  for _, c in ipairs(clients) do
    c.stop()
  end
  vim.wait(3000, function()
    return #vim.lsp.get_active_clients() == 0
  end, 20)
  vim.cmd(ok and 'qall!' or 'cquit!')
end

-- `nested`: the `edit` in it must fire BufRead and FileType.
vim.api.nvim_create_autocmd('VimEnter', { callback = run, once = true, nested = true })
