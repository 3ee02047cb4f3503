-- Shared by the headless Neovim tests: TAP-like results written to $GDDL_VIM_TEST_OUT
-- (read by report.sh), and the clients attached to a buffer on any Neovim from 0.7.
local M = { results = {}, failed = 0 }

function M.check(ok, what)
  table.insert(M.results, (ok and 'ok ' or 'not ok ') .. what)
  if not ok then
    M.failed = M.failed + 1
  end
end

function M.clients(bufnr)
  if vim.lsp.get_clients then
    return vim.lsp.get_clients({ bufnr = bufnr })
  end
  return vim.tbl_values(vim.lsp.buf_get_clients(bufnr))
end

--- Runs `body` (a function), records an error in it as a failure, writes the results
--- and quits Neovim with a non-zero status when anything failed.
function M.run(out, body)
  local ok, err = pcall(body)
  if not ok then
    M.check(false, 'no error in the test: ' .. tostring(err))
  end
  table.insert(M.results, string.format('%d passed, %d failed', #M.results - M.failed, M.failed))
  vim.fn.writefile(M.results, out)
  vim.cmd(M.failed == 0 and 'qall!' or 'cquit!')
end

return M
