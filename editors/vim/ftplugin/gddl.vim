" Vim filetype plugin for GDDL (Grasp Domain Definition Language)

if exists('b:did_ftplugin')
  finish
endif
let b:did_ftplugin = 1

let s:cpo_save = &cpo
set cpo&vim

setlocal commentstring=//\ %s
setlocal comments=s1:/*,mb:*,ex:*/,://
setlocal shiftwidth=2 softtabstop=2 expandtab
setlocal formatoptions-=t formatoptions+=croql
setlocal suffixesadd=.gddl
setlocal iskeyword=@,48-57,_,181,192-255
" `gf` on `import "robots/sdh.urdf"` finds the file next to this one ('path' has `.`).

if has('nvim-0.7')
  " Stop the running plans (or the one of a specification): lua/gddl/lsp.lua.
  command! -buffer -nargs=? GddlPlanCancel lua require('gddl.lsp').cancel(<q-args>)
  " <C-x><C-o> from the language server, replacing what its items say they replace.
  setlocal omnifunc=v:lua.require'gddl.lsp'.omnifunc
endif

let b:undo_ftplugin = 'setlocal commentstring< comments< shiftwidth< softtabstop< expandtab<'
      \ . ' formatoptions< suffixesadd< iskeyword<'
      \ . (has('nvim-0.7') ? ' omnifunc< | delcommand -buffer GddlPlanCancel' : '')

let &cpo = s:cpo_save
unlet s:cpo_save
