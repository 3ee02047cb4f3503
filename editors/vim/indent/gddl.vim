" Vim indent file for GDDL: one level per open brace, bracket or parenthesis.

if exists('b:did_indent')
  finish
endif
let b:did_indent = 1

setlocal indentexpr=GddlIndent(v:lnum)
setlocal indentkeys=0},0],0),!^F,o,O
setlocal autoindent nosmartindent nocindent
let b:undo_indent = 'setlocal indentexpr< indentkeys< autoindent< smartindent< cindent<'

if exists('*GddlIndent')
  finish
endif

" The line without strings and comments, for counting brackets.
function! s:Code(lnum) abort
  let line = substitute(getline(a:lnum), '"\%(\\.\|[^"\\]\)*"', '""', 'g')
  let line = substitute(line, '/\*.\{-}\*/', '', 'g')
  return substitute(line, '//.*$', '', '')
endfunction

function! GddlIndent(lnum) abort
  let prev = prevnonblank(a:lnum - 1)
  if prev == 0
    return 0
  endif
  let code = s:Code(prev)
  let opened = len(substitute(code, '[^{[(]', '', 'g'))
  let closed = len(substitute(code, '[^}\])]', '', 'g'))
  " A line that starts with closers already took its outdent.
  let leading = len(matchstr(code, '^\s*[}\])]\+'))
  let leading = leading ? len(substitute(matchstr(code, '^\s*[}\])]\+'), '\s', '', 'g')) : 0
  let ind = indent(prev) + shiftwidth() * (opened - (closed - leading))
  if getline(a:lnum) =~# '^\s*[}\])]'
    let ind -= shiftwidth()
  endif
  return ind < 0 ? 0 : ind
endfunction
