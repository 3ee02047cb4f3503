-- Starts the GDDL language server for `gddl` buffers on any Neovim from 0.7 on.
--
--     require('gddl.lsp').setup()                         -- defaults from lsp/gddl.lua
--     require('gddl.lsp').setup({ cmd = { '/path/to/.venv/bin/gddl-lsp', '--stdio' } })
--
-- On 0.11+ this is vim.lsp.config('gddl', opts) + vim.lsp.enable('gddl'); on 0.8-0.10
-- it calls vim.lsp.start() from a FileType autocommand; on 0.7 it uses
-- vim.lsp.start_client() and vim.lsp.buf_attach_client(), one client per root folder.
--
-- On every version it also gives (`M.handlers`, used by lsp/gddl.lua too): the plan's
-- report opened in a split (window/showDocument), server messages cut to one line (no
-- "Press ENTER" prompt), `$/progress` kept for the statusline (`M.status()`), and
-- `M.cancel()` (`:GddlPlanCancel`). gddl buffers complete with `M.omnifunc` (set by
-- ftplugin/gddl.vim), which honours the completion items' text edits (0.7's
-- vim.lsp.omnifunc inserts the whole `spray_bottle.base_link` after `spray_bottle.`)
-- and answers at once (0.11's asks asynchronously).

local M = {}
M.progress = {} -- token -> { title, message, percentage, done } of the server's work

--- The configuration in lsp/gddl.lua (found on 'runtimepath').
function M.defaults()
  local file = vim.api.nvim_get_runtime_file('lsp/gddl.lua', false)[1]
  if not file then
    error('gddl.lsp: lsp/gddl.lua is not on runtimepath')
  end
  return dofile(file)
end

--- The closest folder above `path` that holds one of `markers`, else `path`'s folder.
function M.find_root(path, markers)
  local dir = vim.fn.fnamemodify(path, ':p:h')
  while true do
    for _, marker in ipairs(markers) do
      if vim.loop.fs_stat(dir .. '/' .. marker) then
        return dir
      end
    end
    local parent = vim.fn.fnamemodify(dir, ':h')
    if parent == dir then
      return vim.fn.fnamemodify(path, ':p:h')
    end
    dir = parent
  end
end

local clients_by_root = {} -- Neovim 0.7: root folder -> client id

--- The server opens a plan's Markdown report with window/showDocument: in a split (the
--- window that shows it already, reloaded), and back to the editing window unless the
--- server asks for focus. Neovim before 0.8 has no handler for it at all.
local function show_document(_, result)
  if not (result and result.uri) then
    return { success = false }
  end
  local fname = vim.uri_to_fname(result.uri)
  local from = vim.api.nvim_get_current_win()
  local shown
  for _, win in ipairs(vim.api.nvim_tabpage_list_wins(0)) do
    if vim.api.nvim_buf_get_name(vim.api.nvim_win_get_buf(win)) == fname then
      shown = win
    end
  end
  if shown then
    vim.api.nvim_set_current_win(shown)
    vim.cmd('silent edit!')
  else
    vim.cmd('silent split ' .. vim.fn.fnameescape(fname))
  end
  if result.takeFocus == false and vim.api.nvim_win_is_valid(from) then
    vim.api.nvim_set_current_win(from)
  end
  return { success = true }
end

--- window/showMessage on one line, so that no "Press ENTER" prompt stops the editor
--- (the whole text stays in :messages).
local function show_message(_, result)
  if not (result and result.message) then
    return vim.NIL
  end
  local text = ('gddl: ' .. result.message):gsub('%s+', ' ')
  local room = math.max((vim.v.echospace or vim.o.columns - 12) - 1, 10)
  if vim.fn.strdisplaywidth(text) > room then
    text = vim.fn.strcharpart(text, 0, room - 1) .. '…'
  end
  M.last_message = text
  local level = ({ 'ErrorMsg', 'WarningMsg' })[result.type] or 'None'
  vim.schedule(function()
    vim.api.nvim_echo({ { text, level } }, false, {})
    vim.cmd('redraw')
  end)
  return vim.NIL
end

--- `$/progress` of the server's work (a plan): kept in M.progress for M.status(), then
--- passed to Neovim's own handler.
local function progress(err, result, ctx, config)
  local value = result and result.value
  if type(value) == 'table' and result.token ~= nil then
    local p = M.progress[result.token] or {}
    p.title = value.title or p.title
    p.message = value.message or p.message
    p.percentage = value.percentage or p.percentage
    p.done = value.kind == 'end'
    M.progress[result.token] = p
    vim.cmd('redrawstatus')
  end
  local default = vim.lsp.handlers['$/progress']
  if default and default ~= progress then
    return default(err, result, ctx, config)
  end
end

M.handlers = {
  ['window/showDocument'] = show_document,
  ['window/showMessage'] = show_message,
  ['$/progress'] = progress,
}

--- The running work of the server for a statusline, e.g.
--- `set statusline=%f\ %{v:lua.require'gddl.lsp'.status()}`: "Plan grasp: x 40%".
function M.status()
  local parts = {}
  for _, p in pairs(M.progress) do
    if not p.done then
      local pct = p.percentage and (' ' .. p.percentage .. '%') or ''
      table.insert(parts, (p.title or 'gddl') .. pct)
    end
  end
  table.sort(parts)
  return table.concat(parts, ', ')
end

local function gddl_clients(bufnr)
  local list = {}
  local all = vim.lsp.get_clients and vim.lsp.get_clients({ name = 'gddl' }) or vim.lsp.get_active_clients()
  for _, c in ipairs(all) do
    if c.name == 'gddl' and (not bufnr or not vim.lsp.buf_is_attached or vim.lsp.buf_is_attached(bufnr, c.id)) then
      table.insert(list, c)
    end
  end
  return list
end

--- Stops the running plans (`:GddlPlanCancel`); `name` limits it to one specification.
function M.cancel(name)
  local arg = (name and name ~= '') and { name = name } or vim.empty_dict()
  local sent = false
  for _, client in ipairs(gddl_clients()) do
    sent = true
    local params = { command = 'gddl.cancelPlan', arguments = { arg } }
    local function done(_, result)
      local n = result and result.cancelled and #result.cancelled or 0
      M.last_message = n > 0 and ('gddl: cancelling ' .. table.concat(result.cancelled, ', '))
        or 'gddl: no plan is running'
      vim.api.nvim_echo({ { M.last_message } }, false, {})
    end
    if vim.fn.has('nvim-0.11') == 1 then
      client:request('workspace/executeCommand', params, done)
    else
      client.request('workspace/executeCommand', params, done)
    end
  end
  if not sent then
    vim.api.nvim_echo({ { 'gddl: the language server is not running', 'WarningMsg' } }, false, {})
  end
end

--- An 'omnifunc' for gddl buffers that replaces the range each item's textEdit gives
--- (all items of one answer share it), as a Vim complete-function must.
M.omnifunc_items = {}
function M.omnifunc(findstart, base)
  local bufnr = vim.api.nvim_get_current_buf()
  if findstart == 1 then
    local cursor = vim.api.nvim_win_get_cursor(0)
    local line = vim.api.nvim_get_current_line()
    local params = vim.lsp.util.make_position_params()
    local responses = vim.lsp.buf_request_sync(bufnr, 'textDocument/completion', params, 3000) or {}
    local items = {}
    for _, r in pairs(responses) do
      local result = r.result or {}
      for _, item in ipairs(result.items or result) do
        table.insert(items, item)
      end
    end
    M.omnifunc_items = items
    local start = vim.fn.match(line:sub(1, cursor[2]), '\\k*$')
    local edit = items[1] and items[1].textEdit
    if edit and (edit.range or edit.replace) then
      local range = edit.range or edit.replace
      local ok, col = pcall(vim.str_byteindex, line, range.start.character, true)
      start = ok and col or start
    end
    return start
  end
  local out = {}
  for _, item in ipairs(M.omnifunc_items) do
    local word = (item.textEdit and item.textEdit.newText) or item.insertText or item.label
    if item.insertTextFormat == 2 then
      word = vim.lsp.util.parse_snippet and vim.lsp.util.parse_snippet(word) or word
    end
    if vim.startswith(word, base) then
      table.insert(out, {
        word = word,
        abbr = item.label,
        menu = item.detail or '',
        kind = vim.lsp.protocol.CompletionItemKind[item.kind] or '',
        icase = 1,
        dup = 1,
        empty = 1,
        sort = item.sortText or item.label,
      })
    end
  end
  table.sort(out, function(a, b) return a.sort < b.sort end)
  return out
end

local function with_client_features(config)
  config.handlers = vim.tbl_extend('keep', config.handlers or {}, M.handlers)
  local caps = config.capabilities or vim.lsp.protocol.make_client_capabilities()
  caps.window = caps.window or {}
  caps.window.showDocument = { support = true }
  caps.window.workDoneProgress = true
  config.capabilities = caps
  return config
end

local function attach(bufnr, config)
  local path = vim.api.nvim_buf_get_name(bufnr)
  if path == '' then
    path = vim.fn.getcwd() .. '/untitled.gddl'
  end
  local root = M.find_root(path, config.root_markers or {})
  local client_config = with_client_features({
    name = 'gddl',
    cmd = config.cmd,
    root_dir = root,
    init_options = config.init_options,
    settings = config.settings,
    on_attach = config.on_attach,
    capabilities = config.capabilities,
    handlers = config.handlers,
  })
  local id
  if vim.lsp.start then -- 0.8+
    id = vim.lsp.start(client_config, { bufnr = bufnr })
  else
    id = clients_by_root[root]
    if not id or not vim.lsp.get_client_by_id(id) then
      id = vim.lsp.start_client(client_config)
      clients_by_root[root] = id
    end
    if id then
      vim.lsp.buf_attach_client(bufnr, id)
    end
  end
  return id
end

function M.setup(opts)
  opts = opts or {}
  if vim.lsp.config and vim.lsp.enable then -- 0.11+
    vim.lsp.config('gddl', opts)
    vim.lsp.enable('gddl')
    return
  end
  local config = vim.tbl_deep_extend('force', M.defaults(), opts)
  local group = vim.api.nvim_create_augroup('gddl_lsp', { clear = true })
  vim.api.nvim_create_autocmd('FileType', {
    group = group,
    pattern = config.filetypes or { 'gddl' },
    callback = function(args)
      attach(args.buf, config)
    end,
  })
  for _, bufnr in ipairs(vim.api.nvim_list_bufs()) do
    if vim.api.nvim_buf_is_loaded(bufnr) and vim.bo[bufnr].filetype == 'gddl' then
      attach(bufnr, config)
    end
  end
end

return M
