-- Starts the GDDL language server for `gddl` buffers on any Neovim from 0.7 on.
--
--     require('gddl.lsp').setup()                         -- defaults from lsp/gddl.lua
--     require('gddl.lsp').setup({ cmd = { '/path/to/.venv/bin/gddl-lsp', '--stdio' } })
--
-- On 0.11+ this is vim.lsp.config('gddl', opts) + vim.lsp.enable('gddl'); on 0.8-0.10
-- it calls vim.lsp.start() from a FileType autocommand; on 0.7 it uses
-- vim.lsp.start_client() and vim.lsp.buf_attach_client(), one client per root folder.

local M = {}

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

-- The server opens a plan's Markdown report with window/showDocument; Neovim before 0.8
-- has no handler for it, so give one (and tell the server it is supported).
local function show_document(_, result)
  if result and result.uri then
    vim.cmd('split ' .. vim.fn.fnameescape(vim.uri_to_fname(result.uri)))
    return { success = true }
  end
  return { success = false }
end

local function with_show_document(config)
  if vim.lsp.handlers['window/showDocument'] then
    return config
  end
  config.handlers = vim.tbl_extend('keep', config.handlers or {}, { ['window/showDocument'] = show_document })
  local caps = config.capabilities or vim.lsp.protocol.make_client_capabilities()
  caps.window = caps.window or {}
  caps.window.showDocument = { support = true }
  config.capabilities = caps
  return config
end

local function attach(bufnr, config)
  local path = vim.api.nvim_buf_get_name(bufnr)
  if path == '' then
    path = vim.fn.getcwd() .. '/untitled.gddl'
  end
  local root = M.find_root(path, config.root_markers or {})
  local client_config = with_show_document({
    name = 'gddl',
    cmd = config.cmd,
    root_dir = root,
    init_options = config.init_options,
    settings = config.settings,
    on_attach = config.on_attach,
    capabilities = config.capabilities,
    handlers = config.handlers,
  })
  if vim.lsp.start then -- 0.8+
    return vim.lsp.start(client_config, { bufnr = bufnr })
  end
  local id = clients_by_root[root]
  if not id or not vim.lsp.get_client_by_id(id) then
    id = vim.lsp.start_client(client_config)
    clients_by_root[root] = id
  end
  if id then
    vim.lsp.buf_attach_client(bufnr, id)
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
