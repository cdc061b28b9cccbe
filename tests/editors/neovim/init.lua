-- The user's init.lua of tests/editors/test_neovim.py: the shipped snippet, used as its
-- header says (with `gisdsl` on PATH, the .venv of the checkout), and format on save (with
-- time to spare on a shared machine).
dofile(os.getenv("GISDSL_ROOT") .. "/editors/neovim/gisdsl.lua").setup({
  format_on_save = true,
  format_timeout_ms = 30000,
})
