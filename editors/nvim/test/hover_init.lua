-- An interactive Neovim for editors/nvim/test/hover_screenshot.sh: the plugin of this folder's
-- parent on `$TASKC_BIN lsp`, no user configuration, a 256-colour look that reads in a picture.
local here = vim.fn.fnamemodify(debug.getinfo(1, 'S').source:sub(2), ':p:h')
vim.opt.runtimepath:prepend(vim.fn.fnamemodify(here, ':h'))
vim.cmd('filetype plugin on')
vim.cmd('syntax on')
vim.o.termguicolors = false
vim.o.number = true
vim.o.signcolumn = 'yes'
vim.o.laststatus = 2
vim.o.showmode = false
vim.o.shortmess = vim.o.shortmess .. 'I'
vim.cmd([[
  highlight Normal ctermfg=252 ctermbg=235
  highlight LineNr ctermfg=242 ctermbg=235
  highlight SignColumn ctermbg=235
  highlight StatusLine cterm=NONE ctermfg=235 ctermbg=110
  highlight NormalFloat ctermfg=252 ctermbg=238
  highlight FloatBorder ctermfg=110 ctermbg=238
  highlight Comment ctermfg=244
  highlight Keyword ctermfg=176 cterm=bold
  highlight Identifier ctermfg=110
  highlight Type ctermfg=179
  highlight Function ctermfg=114
  highlight Constant ctermfg=173
  highlight Number ctermfg=173
  highlight Operator ctermfg=81
  highlight Include ctermfg=176
  highlight String ctermfg=114
  highlight DiagnosticError ctermfg=203
  highlight DiagnosticUnderlineError cterm=underline ctermfg=203
]])
vim.o.statusline = ' %f  %= taskc lsp: %{luaeval("#vim.lsp.buf_get_clients(0)") > 0 ? "attached" : "starting"} '

require('taskc').setup({ cmd = { os.getenv('TASKC_BIN') or 'taskc', 'lsp' } })
vim.lsp.handlers['textDocument/hover'] = vim.lsp.with(vim.lsp.handlers.hover, { border = 'rounded' })
