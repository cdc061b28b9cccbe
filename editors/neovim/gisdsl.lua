-- gisdsl in Neovim (0.7 and later): `.gis` files get the filetype `gis`, `#` comments and
-- the language server `gisdsl lsp`: live diagnostics, hover, go to definition, references,
-- completion, rename and formatting (the layout of `gisdsl fmt`).
--
-- Install: copy this file to ~/.config/nvim/lua/gisdsl.lua and put in your init.lua
--
--     require("gisdsl").setup()          -- `gisdsl` on PATH
--     require("gisdsl").setup({ cmd = { "/path/to/.venv/bin/gisdsl", "lsp" },
--                               format_on_save = true })
--
-- or use it from a clone of gisdsl without copying:
--
--     dofile("/path/to/gisdsl/editors/neovim/gisdsl.lua").setup()
--
-- tests/editors/test_neovim.py starts a headless Neovim with exactly this file.
local M = {}

M.defaults = {
  cmd = { "gisdsl", "lsp" },                  -- the server, as `gisdsl lsp` is started
  root_markers = { "pyproject.toml", ".git" }, -- the project folder of a file: its server
  format_on_save = false,                      -- format the buffer with the server on :write
  format_timeout_ms = 5000,                    -- how long a save waits for the formatting
  keymaps = true,                              -- K, gd, gr, <leader>rn, <leader>f in .gis buffers
}

local options = vim.deepcopy(M.defaults)
local clients = {} -- root folder -> client id (Neovim 0.7, which has no vim.lsp.start)
local warned = false

-- The folder of the nearest root marker above `path`, else the file's own folder.
local function root_dir(path)
  local dir = vim.fn.fnamemodify(path, ":p:h")
  local folder = dir
  while true do
    for _, marker in ipairs(options.root_markers) do
      if vim.loop.fs_stat(folder .. "/" .. marker) then
        return folder
      end
    end
    local parent = vim.fn.fnamemodify(folder, ":h")
    if parent == folder then
      return dir
    end
    folder = parent
  end
end

-- Format the buffer with gisdsl's server only (synchronously: on save, before the write).
function M.format(bufnr)
  bufnr = bufnr or vim.api.nvim_get_current_buf()
  if vim.lsp.buf.format then -- Neovim 0.8 and later
    vim.lsp.buf.format({ bufnr = bufnr, name = "gisdsl", timeout_ms = options.format_timeout_ms })
    return
  end
  for _, client in pairs(vim.lsp.buf_get_clients(bufnr)) do
    if client.name == "gisdsl" then
      local params = vim.api.nvim_buf_call(bufnr, vim.lsp.util.make_formatting_params)
      local answer, err = client.request_sync("textDocument/formatting", params,
        options.format_timeout_ms, bufnr)
      if answer and answer.result then
        vim.lsp.util.apply_text_edits(answer.result, bufnr, client.offset_encoding)
      elseif err or (answer and answer.err) then
        vim.notify("gisdsl: formatting failed: " .. tostring(err or answer.err.message),
          vim.log.levels.WARN)
      end
    end
  end
end

local function on_attach(_, bufnr)
  if vim.bo[bufnr].omnifunc == "" then -- <C-x><C-o> completes (0.8+ sets it itself)
    vim.bo[bufnr].omnifunc = "v:lua.vim.lsp.omnifunc"
  end
  if options.keymaps then
    local function map(lhs, rhs, desc)
      vim.keymap.set("n", lhs, rhs, { buffer = bufnr, desc = desc })
    end
    map("K", vim.lsp.buf.hover, "gisdsl: hover")
    map("gd", vim.lsp.buf.definition, "gisdsl: go to definition")
    if vim.fn.has("nvim-0.11") == 0 then -- 0.11 has grr (and grn, gra) of its own
      map("gr", vim.lsp.buf.references, "gisdsl: references")
    end
    map("<leader>rn", vim.lsp.buf.rename, "gisdsl: rename")
    map("<leader>f", function() M.format(bufnr) end, "gisdsl: format")
  end
  local group = vim.api.nvim_create_augroup("gisdsl_format", { clear = false })
  vim.api.nvim_clear_autocmds({ group = group, buffer = bufnr })
  if options.format_on_save then
    vim.api.nvim_create_autocmd("BufWritePre", {
      group = group,
      buffer = bufnr,
      callback = function() M.format(bufnr) end,
    })
  end
end

-- Start (or reuse) the server of the buffer's project and attach the buffer to it.
function M.attach(bufnr)
  bufnr = bufnr or vim.api.nvim_get_current_buf()
  if vim.fn.executable(options.cmd[1]) ~= 1 then
    if not warned then
      warned = true
      vim.notify(("gisdsl: cannot start the language server: `%s` is not an executable; "
        .. "install gisdsl or give its path: require(\"gisdsl\").setup({ cmd = "
        .. "{ \"/path/to/.venv/bin/gisdsl\", \"lsp\" } })"):format(options.cmd[1]),
        vim.log.levels.WARN)
    end
    return nil
  end
  local root = root_dir(vim.api.nvim_buf_get_name(bufnr))
  local config = { name = "gisdsl", cmd = options.cmd, root_dir = root, on_attach = on_attach }
  if vim.lsp.start then -- Neovim 0.8 and later: reuses the client of the same name and root
    return vim.lsp.start(config, { bufnr = bufnr })
  end
  local id = clients[root]
  local client = id and vim.lsp.get_client_by_id(id)
  if not client or client.is_stopped() then
    id = vim.lsp.start_client(config)
    clients[root] = id
  end
  if id then
    vim.lsp.buf_attach_client(bufnr, id)
  end
  return id
end

function M.setup(opts)
  options = vim.tbl_deep_extend("force", vim.deepcopy(M.defaults), opts or {})
  if vim.fn.has("nvim-0.8") == 1 then
    vim.filetype.add({ extension = { gis = "gis" } })
  else -- 0.7 detects filetypes with filetype.vim unless filetype.lua is turned on
    vim.api.nvim_create_autocmd({ "BufRead", "BufNewFile" }, {
      group = vim.api.nvim_create_augroup("gisdsl_filetype", { clear = true }),
      pattern = "*.gis",
      command = "setfiletype gis",
    })
  end
  vim.api.nvim_create_autocmd("FileType", {
    group = vim.api.nvim_create_augroup("gisdsl", { clear = true }),
    pattern = "gis",
    callback = function(args)
      vim.bo[args.buf].commentstring = "# %s"
      vim.bo[args.buf].comments = ":#"
      M.attach(args.buf)
    end,
  })
  return M
end

return M
