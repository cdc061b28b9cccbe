"""The language server in a real editor: a headless Neovim with the shipped snippet
(editors/neovim/gisdsl.lua) as its config opens a copy of examples/custom_grippers.gis,
starts `gisdsl lsp` of this environment through the snippet's FileType autocommand, and
collects what a person sees (tests/editors/neovim/session.lua): the diagnostics after a typo
typed in normal mode and after its undo, the hover windows of K, where gd lands, the
quickfix list of gr, the completion after `after `, a rename, and a badly indented copy
formatted on :write.

They need `nvim` (0.7 or later, Debian's `neovim`); without it they are skipped, unless
GISDSL_REQUIRE_EDITOR_TESTS=1 (CI sets it) makes that a failure."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent / "neovim"
SNIPPET = ROOT / "editors" / "neovim" / "gisdsl.lua"
EXAMPLE = ROOT / "examples" / "custom_grippers.gis"
TEXT = EXAMPLE.read_text()
LINES = TEXT.split("\n")
REQUIRED = os.environ.get("GISDSL_REQUIRE_EDITOR_TESTS") == "1"
GISDSL = Path(sys.executable).parent / "gisdsl"


def _nvim() -> str:
    nvim = shutil.which("nvim")
    why = None
    if nvim is None:
        why = "nvim is not installed (Debian: apt-get install neovim)"
    else:
        version = subprocess.run([nvim, "--version"], capture_output=True, text=True).stdout
        found = re.match(r"NVIM v(\d+)\.(\d+)", version)
        if not found or tuple(map(int, found.groups())) < (0, 7):
            why = f"Neovim 0.7 or later is needed, found {version.splitlines()[:1]}"
    if why is not None:
        if REQUIRED:
            pytest.fail(f"GISDSL_REQUIRE_EDITOR_TESTS=1 but the Neovim tests cannot run: {why}")
        pytest.skip(why)
    return nvim


def badly_indented(text: str) -> str:
    """The same site with every indentation and alignment gone and trailing spaces added
    (comments kept as written)."""
    out = []
    for line in text.split("\n")[:-1]:
        code, hash_, comment = line.partition("#")
        code = re.sub(" +", " ", code.strip())
        out.append(" ".join(part for part in (code, hash_ + comment) if part) + "  ")
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def seen(tmp_path_factory) -> dict:
    """What the Neovim session saw, once for the module (a few seconds)."""
    nvim = _nvim()
    tmp = tmp_path_factory.mktemp("neovim")
    site, bad, out = tmp / "custom_grippers.gis", tmp / "badly_indented.gis", tmp / "seen.json"
    site.write_text(TEXT)
    bad.write_text(badly_indented(TEXT))
    env = dict(os.environ, GISDSL_ROOT=str(ROOT), GISDSL_SITE=str(site), GISDSL_BAD=str(bad),
               GISDSL_OUT=str(out), PATH=f"{GISDSL.parent}{os.pathsep}{os.environ['PATH']}",
               XDG_STATE_HOME=str(tmp / "state"), XDG_CACHE_HOME=str(tmp / "cache"),
               XDG_DATA_HOME=str(tmp / "data"), XDG_CONFIG_HOME=str(tmp / "config"))
    result = subprocess.run(
        [nvim, "--headless", "--clean", "-u", str(HERE / "init.lua"),
         "-c", f"luafile {HERE / 'session.lua'}"],
        cwd=tmp, env=env, capture_output=True, text=True, timeout=300)
    assert out.exists(), f"nvim wrote nothing (exit {result.returncode}): {result.stderr}"
    seen = json.loads(out.read_text())
    assert seen["ok"], seen.get("error")
    assert result.returncode == 0, result.stderr
    seen["written"] = bad.read_text()
    seen["bad"] = badly_indented(TEXT)
    return seen


def spot(line: int, word: str, nth: int = 1) -> tuple[int, int, int]:
    """(line, start, end) from 0 of the nth whole word `word` on `line` (from 1)."""
    found = [m.start() for m in re.finditer(rf"(?<![a-z0-9_]){re.escape(word)}(?![a-z0-9_])",
                                            LINES[line - 1])]
    column = found[nth - 1]
    return line - 1, column, column + len(word)


def lsp_range(line: int, word: str, nth: int = 1) -> dict:
    at, a, b = spot(line, word, nth)
    return {"start": {"line": at, "character": a}, "end": {"line": at, "character": b}}


def test_the_session_uses_the_shipped_snippet_as_its_header_says():
    code = [line for line in (HERE / "init.lua").read_text().splitlines()
            if line.strip() and not line.lstrip().startswith("--")]
    assert code == ['dofile(os.getenv("GISDSL_ROOT") .. "/editors/neovim/gisdsl.lua").setup({',
                    "  format_on_save = true,", "  format_timeout_ms = 30000,", "})"]
    header = SNIPPET.read_text()
    assert 'dofile("/path/to/gisdsl/editors/neovim/gisdsl.lua").setup()' in header
    assert 'require("gisdsl").setup()' in header


def test_a_gis_file_gets_its_filetype_comments_and_the_gisdsl_server(seen):
    assert seen["filetype"] == "gis"
    assert seen["commentstring"] == "# %s"
    assert seen["omnifunc"] == "v:lua.vim.lsp.omnifunc"  # <C-x><C-o> asks the server
    assert seen["server"] == ["gisdsl", "lsp"]
    assert seen["opened"] == []  # the published site checks clean


def test_a_misspelt_bench_typed_in_a_step_is_shown_at_once_and_goes_with_undo(seen):
    line, start, _ = spot(91, "workbench2")
    assert seen["misspelt"] == [{
        "line": line, "col": start, "end_line": line, "end_col": start + len("workbnch2"),
        "severity": 1, "code": "unknown-name", "source": "gisdsl",
        "message": "unknown bench `workbnch2`; did you mean `workbench2`?\nhint: the benches "
                   "are `workbench1`, `workbench2`, `pallet1`, `pallet2`, `itembench1`, "
                   "`itembench2`, `toolsbench1`"}]
    assert seen["undone"] == []


def test_k_on_a_bench_shows_its_kind_room_and_poses(seen):
    hover = seen["hover_bench"]
    assert hover["range"] == lsp_range(91, "workbench2")
    assert hover["window"] == [
        "**workbench** `workbench2` in room `assembly_hall`",
        "- 2 agent poses: `workbench2_agentpose1`, `workbench2_agentpose2`",
        "- 1 item pose: `workbench2_itempose1`",
        "- 0 tool poses: none",
        "- stored here: none",
    ]
    assert hover["value"].split("\n") == hover["window"]


def test_k_on_a_step_shows_its_action_agent_tool_place_and_parents(seen):
    hover = seen["hover_step"]
    assert hover["range"] == lsp_range(91, "step2")
    assert hover["window"] == [
        "**step** `base.step2`: screw (manipulate)", "- with: `tool_for_robot`",
        "- by: `robot1`", "- at: `workbench2`",
        "- after: `connector1.step1`, `connector2.step1`, `connector3.step1`, `connector4.step1`"]


def test_gd_on_the_names_of_an_after_lands_on_their_declarations(seen):
    # `after base.step1` (line 86): step1 is base's step line, line 83
    line, start, _ = spot(83, "step1")
    assert seen["definition_after_step"] == {"line": line + 1, "col": start, "word": "step1"}
    # `after connector[1..4].step1` (line 91): the item line of the range
    line, start, _ = spot(67, "connector")
    assert seen["definition_after_item"] == {"line": line + 1, "col": start, "word": "connector"}


def test_gr_on_a_bench_lists_its_declaration_and_every_use(seen):
    expected = [spot(53, "pallet2"), spot(65, "pallet2", 1), spot(65, "pallet2", 2)]
    assert seen["references_bench"] == [
        {"line": line + 1, "col": start + 1, "text": LINES[line]} for line, start, _ in expected]


def test_completion_after_after_offers_every_step_the_item_block_may_follow(seen):
    completion = seen["completion_after"]
    line, start, _ = spot(92, "base")
    assert completion["position"] == {"line": line, "character": start}
    assert completion["labels"] == [
        "step1", "base.step1", "profile_big1.step1", "profile_big2.step1", "connector1.step1",
        "connector2.step1", "connector3.step1", "connector4.step1", "base.step2", "base.step3"]
    assert completion["menu"] == sorted(completion["labels"])  # Neovim sorts by label


def test_a_rename_changes_every_use_of_the_bench_and_the_site_still_checks(seen):
    expected = []
    for line in LINES:
        code, hash_, comment = line.partition("#")
        expected.append(re.sub(r"\bworkbench2\b", "assembly_table", code) + hash_ + comment)
    assert seen["renamed"]["text"] == "\n".join(expected)
    assert seen["renamed"]["text"].count("assembly_table") == 7
    assert seen["renamed"]["diagnostics"] == []


def test_writing_a_badly_indented_copy_formats_it_as_gisdsl_fmt_does(seen):
    fmt = subprocess.run([str(GISDSL), "fmt", "-"], input=seen["bad"], capture_output=True,
                         text=True, check=True).stdout
    assert seen["bad"] != TEXT
    assert seen["bad_opened"] == []
    assert seen["written"] == fmt == TEXT
    assert seen["formatted"] == TEXT


def test_a_server_that_cannot_start_is_named_with_how_to_give_its_path(tmp_path):
    nvim = _nvim()
    messages = tmp_path / "messages.txt"
    setup = (f'dofile("{SNIPPET}").setup({{ cmd = {{ "{tmp_path}/no/gisdsl", "lsp" }} }})')
    subprocess.run(
        [nvim, "--headless", "--clean", "-c", f"lua {setup}", "-c", "edit site.gis",
         "-c", f"lua io.open('{messages}', 'w'):write(vim.fn.execute('messages'))", "-c", "qall!"],
        cwd=tmp_path, env=dict(os.environ, XDG_STATE_HOME=str(tmp_path / "state")),
        capture_output=True, text=True, timeout=120, check=True)
    assert messages.read_text().strip() == (
        f"gisdsl: cannot start the language server: `{tmp_path}/no/gisdsl` is not an "
        'executable; install gisdsl or give its path: require("gisdsl").setup({ cmd = '
        '{ "/path/to/.venv/bin/gisdsl", "lsp" } })')
