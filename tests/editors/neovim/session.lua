-- What a person sees in Neovim on examples/custom_grippers.gis, collected by
-- tests/editors/test_neovim.py: it opens the copy GISDSL_SITE (the client is started by the
-- FileType autocommand of editors/neovim/gisdsl.lua), edits it as one types in normal mode,
-- asks for hover, definition, references, completion and rename, writes the badly indented
-- GISDSL_BAD (formatted on save), then writes what it saw as JSON to GISDSL_OUT and quits.
-- Every wait is vim.wait on a condition, 30 s at most: a slow machine only waits longer.
local TIMEOUT = 30000
local seen = { steps = {} }

local function wait(what, predicate)
  if not vim.wait(TIMEOUT, predicate, 10) then
    error("timed out after 30 s waiting for " .. what)
  end
end

-- every publishDiagnostics, in order: { uri, version }
local published = {}
local publish = vim.lsp.handlers["textDocument/publishDiagnostics"]
vim.lsp.handlers["textDocument/publishDiagnostics"] = function(err, result, ctx, config)
  publish(err, result, ctx, config)
  table.insert(published, { uri = result.uri, version = result.version })
end

local function client_of(buf)
  local attached
  if vim.lsp.get_clients then -- 0.10 and later
    attached = vim.lsp.get_clients({ bufnr = buf })
  elseif vim.fn.has("nvim-0.8") == 1 then
    attached = vim.lsp.get_active_clients({ bufnr = buf })
  else
    attached = vim.lsp.buf_get_clients(buf)
  end
  for _, client in pairs(attached) do
    if client.name == "gisdsl" then
      return client
    end
  end
end

-- The diagnostics shown for the buffer once the server has answered its current text.
local function diagnostics(buf)
  local uri = vim.uri_from_bufnr(buf)
  wait("the diagnostics of version " .. vim.lsp.util.buf_versions[buf], function()
    local version = vim.lsp.util.buf_versions[buf]
    for i = #published, 1, -1 do
      if published[i].uri == uri then
        return published[i].version == version
      end
    end
    return false
  end)
  local shown = {}
  for _, d in ipairs(vim.diagnostic.get(buf)) do
    table.insert(shown, { line = d.lnum, col = d.col, end_line = d.end_lnum, end_col = d.end_col,
      severity = d.severity, code = d.code, source = d.source, message = d.message })
  end
  return shown
end

local function open(path)
  vim.cmd("edit " .. vim.fn.fnameescape(path))
  local buf = vim.api.nvim_get_current_buf()
  wait("the gisdsl client to attach", function()
    local client = client_of(buf)
    return client ~= nil and client.initialized
  end)
  return buf
end

-- Put the cursor on the first letter of the nth whole word `word` of line `line` (from 1).
local function cursor_on(line, word, nth)
  local text = vim.api.nvim_buf_get_lines(0, line - 1, line, true)[1]
  local from = 1
  for _ = 1, nth or 1 do
    local a, b
    repeat
      a, b = text:find(word, from, true)
      assert(a, ("no %s on line %d"):format(word, line))
      from = b + 1
    until not text:sub(a - 1, a - 1):match("[%w_]") and not text:sub(b + 1, b + 1):match("[%w_]")
    vim.api.nvim_win_set_cursor(0, { line, a - 1 })
  end
end

local function close_floats()
  for _, win in ipairs(vim.api.nvim_list_wins()) do
    if vim.api.nvim_win_get_config(win).relative ~= "" then
      vim.api.nvim_win_close(win, true)
    end
  end
end

local function float_lines()
  for _, win in ipairs(vim.api.nvim_list_wins()) do
    if vim.api.nvim_win_get_config(win).relative ~= "" then
      return vim.api.nvim_buf_get_lines(vim.api.nvim_win_get_buf(win), 0, -1, true)
    end
  end
end

-- The hover a person gets with K: the request's answer and the floating window's lines.
local function hover(line, word, nth)
  cursor_on(line, word, nth)
  local answers = vim.lsp.buf_request_sync(0, "textDocument/hover",
    vim.lsp.util.make_position_params(), TIMEOUT)
  local result = answers and next(answers) and answers[next(answers)].result
  close_floats()
  vim.api.nvim_feedkeys("K", "x", false) -- the snippet's mapping
  wait("the hover window", function() return float_lines() ~= nil end)
  local lines = float_lines()
  close_floats()
  return { value = result and result.contents.value, range = result and result.range, window = lines }
end

-- Where gd takes the cursor.
local function definition(line, word, nth)
  cursor_on(line, word, nth)
  local before = vim.api.nvim_win_get_cursor(0)
  vim.api.nvim_feedkeys("gd", "x", false)
  wait("gd to move the cursor", function()
    local now = vim.api.nvim_win_get_cursor(0)
    return now[1] ~= before[1] or now[2] ~= before[2]
  end)
  local now = vim.api.nvim_win_get_cursor(0)
  return { line = now[1], col = now[2], word = vim.fn.expand("<cword>") }
end

-- The quickfix list gr fills.
local function references(line, word, nth)
  cursor_on(line, word, nth)
  vim.fn.setqflist({}, "r")
  vim.api.nvim_feedkeys("gr", "x", false)
  wait("gr to fill the quickfix list", function() return #vim.fn.getqflist() > 0 end)
  local found = {}
  for _, entry in ipairs(vim.fn.getqflist()) do
    table.insert(found, { line = entry.lnum, col = entry.col, text = entry.text })
  end
  vim.cmd("cclose")
  return found
end

local function step(name, fn)
  table.insert(seen.steps, name)
  seen[name] = fn()
end

local function session()
  local site = os.getenv("GISDSL_SITE")
  local buf = open(site)
  seen.filetype = vim.bo[buf].filetype
  seen.commentstring = vim.bo[buf].commentstring
  seen.omnifunc = vim.bo[buf].omnifunc
  seen.server = client_of(buf).config.cmd
  step("opened", function() return diagnostics(buf) end)

  -- a misspelt bench in a step, typed in normal mode (cw), then undone (u)
  cursor_on(91, "workbench2")
  vim.cmd("normal! cwworkbnch2")
  step("misspelt", function() return diagnostics(buf) end)
  vim.cmd("normal! u")
  step("undone", function() return diagnostics(buf) end)

  step("hover_bench", function() return hover(91, "workbench2") end)
  step("hover_step", function() return hover(91, "step2") end)
  step("definition_after_step", function() return definition(86, "step1", 2) end)
  step("definition_after_item", function() return definition(91, "connector") end)
  step("references_bench", function() return references(65, "pallet2") end)

  -- completion just after `after ` (base.step2 deleted with dE: the cursor is just after `after `)
  cursor_on(92, "base")
  vim.cmd("normal! dE")
  step("completion_after", function()
    diagnostics(buf)
    local params = vim.lsp.util.make_position_params()
    local answers = vim.lsp.buf_request_sync(0, "textDocument/completion", params, TIMEOUT)
    local result = answers[next(answers)].result
    local labels = {}
    for _, item in ipairs(result.items or result) do
      table.insert(labels, item.label)
    end
    local menu = {}
    if vim.lsp.util.text_document_completion_list_to_complete_items then
      for _, item in ipairs(vim.lsp.util.text_document_completion_list_to_complete_items(result, "")) do
        table.insert(menu, item.word)
      end
    end
    return { position = params.position, labels = labels, menu = menu }
  end)
  vim.cmd("normal! u")
  step("before_rename", function() return diagnostics(buf) end)

  -- rename the bench under the cursor (what <leader>rn does, with the name given)
  cursor_on(91, "workbench2")
  local tick = vim.api.nvim_buf_get_changedtick(buf)
  vim.lsp.buf.rename("assembly_table")
  wait("the rename to change the buffer", function()
    return vim.api.nvim_buf_get_changedtick(buf) ~= tick
  end)
  step("renamed", function()
    return { text = table.concat(vim.api.nvim_buf_get_lines(buf, 0, -1, true), "\n") .. "\n",
             diagnostics = diagnostics(buf) }
  end)

  -- a badly indented copy, formatted by the server when it is written
  local bad = open(os.getenv("GISDSL_BAD"))
  step("bad_opened", function() return diagnostics(bad) end)
  vim.cmd("write")
  step("formatted", function()
    return table.concat(vim.api.nvim_buf_get_lines(bad, 0, -1, true), "\n") .. "\n"
  end)
end

local ok, err = xpcall(session, debug.traceback)
seen.ok = ok
seen.error = err
local file = assert(io.open(os.getenv("GISDSL_OUT"), "w"))
file:write(vim.fn.json_encode(seen))
file:close()
vim.cmd(ok and "qall!" or "cquit!")
