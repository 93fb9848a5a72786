" `.task` files are taskc's task hierarchies. Neovim's own rules call `*.task` `taskedit`
" (Taskwarrior's edit files), so this sets the type rather than `setfiletype`.
autocmd BufRead,BufNewFile *.task set filetype=task
