" Headless checks of editors/vim: filetype detection, ftplugin options, indentation,
" and the syntax group at every asserted token of cases.gddl (see its header).
" Run by syntax_test.sh:  nvim --headless -u NONE -i NONE -S syntax_test.vim
"                     or  vim -N -u NONE -i NONE -es -S syntax_test.vim
" Writes one line per check to $GDDL_VIM_TEST_OUT and exits non-zero on any failure.

let s:here = expand('<sfile>:p:h')
let s:root = fnamemodify(s:here, ':h')
let s:out = empty($GDDL_VIM_TEST_OUT) ? s:here . '/syntax_test.out' : $GDDL_VIM_TEST_OUT
let s:results = []
let s:failed = 0

function! s:Check(ok, what) abort
  call add(s:results, (a:ok ? 'ok ' : 'not ok ') . a:what)
  if !a:ok
    let s:failed += 1
  endif
endfunction

function! s:Finish() abort
  let passed = len(s:results) - s:failed
  call add(s:results, printf('%d passed, %d failed', passed, s:failed))
  call writefile(s:results, s:out)
  if s:failed
    cquit!
  endif
  qall!
endfunction

try
  execute 'set runtimepath^=' . fnameescape(s:root)
  set nomore shortmess+=F
  filetype plugin indent on
  syntax on

  " ---- filetype and ftplugin ------------------------------------------------------
  execute 'edit ' . fnameescape(s:here . '/cases.gddl')
  call s:Check(&filetype ==# 'gddl', 'ftdetect: *.gddl has filetype gddl (got "' . &filetype . '")')
  call s:Check(&commentstring ==# '// %s', 'ftplugin: commentstring is "// %s" (got "' . &commentstring . '")')
  call s:Check(&shiftwidth == 2, 'ftplugin: shiftwidth is 2')
  call s:Check(&expandtab, 'ftplugin: expandtab')
  call s:Check(exists('b:current_syntax') && b:current_syntax ==# 'gddl', 'syntax: b:current_syntax is gddl')

  " ---- highlight links to standard groups -----------------------------------------
  let s:links = {
        \ 'gddlLineComment': 'Comment', 'gddlBlockComment': 'Comment', 'gddlString': 'String',
        \ 'gddlNumber': 'Number', 'gddlUnit': 'Float', 'gddlFrame': 'Identifier',
        \ 'gddlOrientationFrame': 'PreProc', 'gddlBody': 'Tag', 'gddlAttachment': 'Operator',
        \ 'gddlElementType': 'Type', 'gddlBlockKeyword': 'Structure', 'gddlCriterion': 'Constant',
        \ 'gddlEnum': 'Boolean', 'gddlMotionMode': 'Keyword', 'gddlField': 'Label',
        \ 'gddlDeclaration': 'Function', 'gddlImport': 'Include',
        \ }
  for [s:group, s:target] in items(s:links)
    " synIDtrans follows links to the end; compare with where the target itself ends.
    let s:got = synIDattr(synIDtrans(hlID(s:group)), 'name')
    let s:want = synIDattr(synIDtrans(hlID(s:target)), 'name')
    call s:Check(s:got ==# s:want, printf('link: %s -> %s (%s, got %s)', s:group, s:target, s:want, s:got))
  endfor

  " ---- syntax assertions ----------------------------------------------------------
  let s:source = 0
  for s:lnum in range(1, line('$'))
    let s:line = getline(s:lnum)
    let s:m = matchlist(s:line, '^//@ \(\S\+\) \(!\=\)\(\w\+\)\s*$')
    if empty(s:m)
      if s:line !~# '^//@'
        let s:source = s:lnum
      else
        call s:Check(0, printf('line %d: malformed assertion: %s', s:lnum, s:line))
      endif
      continue
    endif
    let [s:token, s:negate, s:group] = [s:m[1], s:m[2] ==# '!', s:m[3]]
    let s:nth = 1
    let s:mm = matchlist(s:token, '^\(.\+\)#\(\d\+\)$')
    if !empty(s:mm)
      let [s:token, s:nth] = [s:mm[1], str2nr(s:mm[2])]
    endif
    let s:token = substitute(s:token, '\\s', ' ', 'g')
    let s:text = getline(s:source)
    let s:col = -1
    for s:i in range(s:nth)
      let s:col = stridx(s:text, s:token, s:col + 1)
    endfor
    let s:what = printf('line %d: %s%s is %s%s', s:source, s:token, s:nth > 1 ? '#' . s:nth : '', s:negate ? 'not ' : '', s:group)
    if s:col < 0
      call s:Check(0, s:what . ' (token not found)')
      continue
    endif
    let s:bad = []
    for s:c in range(s:col + 1, s:col + len(s:token))
      let s:name = synIDattr(synID(s:source, s:c, 1), 'name')
      if (s:name ==# s:group) == s:negate
        call add(s:bad, printf('col %d: %s', s:c, empty(s:name) ? '(none)' : s:name))
      endif
    endfor
    call s:Check(empty(s:bad), s:what . (empty(s:bad) ? '' : ' -- ' . join(uniq(s:bad)[:2], ', ')))
  endfor

  " ---- indentation ----------------------------------------------------------------
  enew
  setfiletype gddl
  let s:expected = [
        \ 'spray_task: ManipulationTask {',
        \ '  required_affordances: [transport_affordance]',
        \ '  Decomposition {',
        \ '    carry: DirectManipulationTask {',
        \ '      Evaluation { ForceClosure }',
        \ '      task_frame: {grasp}  // a {comment',
        \ '      motion: [',
        \ '        move_left,',
        \ '        move_right',
        \ '      ]',
        \ '    }',
        \ '  }',
        \ '}',
        \ 'pose: Pose(',
        \ '  {a}|ABody,',
        \ '  PositionVector(0 m, 0 m, 0 m))',
        \ 'next: Point',
        \ ]
  call setline(1, map(copy(s:expected), 'substitute(v:val, "^\\s*", "", "")'))
  silent normal! gg=G
  let s:got = getline(1, '$')
  for s:i in range(len(s:expected))
    call s:Check(get(s:got, s:i, '<missing>') ==# s:expected[s:i],
          \ printf('indent line %d: "%s" (got "%s")', s:i + 1, s:expected[s:i], get(s:got, s:i, '<missing>')))
  endfor

  " ---- Neovim: the LSP configuration files ------------------------------------------
  if has('nvim')
    let s:cfg = luaeval('dofile(_A)', s:root . '/lsp/gddl.lua')
    call s:Check(s:cfg.cmd ==# ['gddl-lsp', '--stdio'], 'lsp/gddl.lua: cmd is gddl-lsp --stdio')
    call s:Check(s:cfg.filetypes ==# ['gddl'], 'lsp/gddl.lua: filetypes is gddl')
    call s:Check(index(s:cfg.root_markers, '.git') >= 0, 'lsp/gddl.lua: root_markers has .git')
    call s:Check(s:cfg.init_options.plan ==# {'samples': 200, 'seed': 0}, 'lsp/gddl.lua: plan defaults')
    call s:Check(s:cfg.settings.gddl.diagnostics ==# {'debounceMs': 300}, 'lsp/gddl.lua: diagnostics defaults')
    call s:Check(luaeval('type(require("gddl.lsp").setup)') ==# 'function', 'lua/gddl/lsp.lua: setup() exists')
  endif
catch
  call s:Check(0, 'exception: ' . v:exception . ' at ' . v:throwpoint)
endtry
call s:Finish()
