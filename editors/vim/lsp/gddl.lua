-- GDDL language server configuration for Neovim 0.11+ (`:h lsp-config`).
--
-- With editors/vim on 'runtimepath', enable it with
--     vim.lsp.enable('gddl')
-- and override any field with vim.lsp.config('gddl', { ... }), e.g. a server in the
-- project's virtual environment:
--     vim.lsp.config('gddl', { cmd = { vim.fn.getcwd() .. '/.venv/bin/gddl-lsp', '--stdio' } })
--
-- `init_options` and `settings.gddl` have the shape the VS Code extension sends
-- (`initializationOptions` and the `gddl` section of `workspace/configuration`).

local gddl = {
  trace = { server = 'off' },
  plan = { samples = 200, seed = 0 },
  diagnostics = { debounceMs = 300 },
}

-- The plan report in a split, one-line messages, progress for require('gddl.lsp').status()
local ok, gddl_lsp = pcall(require, 'gddl.lsp')

---@type vim.lsp.Config
return {
  handlers = ok and gddl_lsp.handlers or nil,
  cmd = { 'gddl-lsp', '--stdio' },
  filetypes = { 'gddl' },
  root_markers = { 'pyproject.toml', '.git' },
  init_options = vim.deepcopy(gddl),
  settings = { gddl = vim.deepcopy(gddl) },
}
