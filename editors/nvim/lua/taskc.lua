-- taskc's language server (`taskc lsp`) for `.task` buffers, on Neovim's built-in LSP client.
--
--   require('taskc').setup({ cmd = { 'taskc', 'lsp' } })
--
-- Works on Neovim 0.7 (`vim.lsp.start_client` + `vim.lsp.buf_attach_client`, one client per
-- root folder) and on 0.8 and newer (`vim.lsp.start`, which reuses a running client itself).
local M = {}

M.config = {
  -- The server's command line.
  cmd = { 'taskc', 'lsp' },
  -- `initializationOptions`: the run-time checks' scene and model, as `taskc check --scene
  -- --model`, e.g. { scene = 'grasp', model = 'kinematic' } (default: any scene, bundled model).
  init_options = nil,
  -- Show the server's inlay hints (each task's priority) where Neovim has them (0.10+).
  inlay_hints = true,
  -- Handlers merged over Neovim's (the headless test records the diagnostics this way).
  handlers = nil,
  -- Called with (client, bufnr) when a buffer attaches, after the key maps.
  on_attach = nil,
  -- Buffer-local maps set on attach (Neovim before 0.10 maps none itself); `false` for none.
  keymaps = {
    K = function() vim.lsp.buf.hover() end,
    gd = function() vim.lsp.buf.definition() end,
    gr = function() vim.lsp.buf.references() end,
    ['<localleader>f'] = function()
      -- `format` from 0.8, `formatting` before.
      (vim.lsp.buf.format or vim.lsp.buf.formatting)()
    end,
  },
}

local function on_attach(client, bufnr)
  for lhs, rhs in pairs(M.config.keymaps or {}) do
    vim.keymap.set('n', lhs, rhs, { buffer = bufnr, silent = true })
  end
  if M.config.inlay_hints and vim.lsp.inlay_hint and vim.lsp.inlay_hint.enable then
    pcall(vim.lsp.inlay_hint.enable, true, { bufnr = bufnr })
  end
  if M.config.on_attach then
    M.config.on_attach(client, bufnr)
  end
end

-- Client ids by root folder (Neovim 0.7, which has no `vim.lsp.start`).
local clients = {}

-- The folder of `bufnr`'s file: the nearest parent with a `.git`, else the file's own folder.
local function root_dir(bufnr)
  local file = vim.api.nvim_buf_get_name(bufnr)
  local dir = vim.fn.fnamemodify(file, ':p:h')
  local git = vim.fn.finddir('.git', dir .. ';')
  if git ~= '' then
    return vim.fn.fnamemodify(git, ':p:h:h')
  end
  return dir
end

--- Starts (or reuses) the server for `bufnr` and attaches it.
function M.attach(bufnr)
  bufnr = bufnr or vim.api.nvim_get_current_buf()
  local root = root_dir(bufnr)
  local config = {
    name = 'taskc',
    cmd = M.config.cmd,
    root_dir = root,
    init_options = M.config.init_options,
    handlers = M.config.handlers,
    on_attach = on_attach,
  }
  if vim.lsp.start then
    return vim.lsp.start(config, { bufnr = bufnr })
  end
  local id = clients[root]
  if id == nil or vim.lsp.get_client_by_id(id) == nil then
    id = vim.lsp.start_client(config)
    if id == nil then
      vim.notify('taskc: could not start ' .. table.concat(M.config.cmd, ' '), vim.log.levels.ERROR)
      return nil
    end
    clients[root] = id
  end
  vim.lsp.buf_attach_client(bufnr, id)
  return id
end

--- Sets the options and starts the server for every `task` buffer, now and later.
function M.setup(opts)
  M.config = vim.tbl_extend('force', M.config, opts or {})
  local group = vim.api.nvim_create_augroup('taskc_lsp', { clear = true })
  vim.api.nvim_create_autocmd('FileType', {
    group = group,
    pattern = 'task',
    callback = function(args)
      M.attach(args.buf)
    end,
  })
  for _, buf in ipairs(vim.api.nvim_list_bufs()) do
    if vim.api.nvim_buf_is_loaded(buf) and vim.bo[buf].filetype == 'task' then
      M.attach(buf)
    end
  end
end

return M
