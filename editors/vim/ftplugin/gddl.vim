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

let b:undo_ftplugin = 'setlocal commentstring< comments< shiftwidth< softtabstop< expandtab<'
      \ . ' formatoptions< suffixesadd< iskeyword<'

let &cpo = s:cpo_save
unlet s:cpo_save
