"""The VS Code extension's own tests (editors/vscode: `npm test`): the TextMate grammar
against the annotated files of tests/grammar with vscode-tmgrammar-test, the grammar on every
shipped example, and the client's choice of server command.

They need node and `npm ci --prefix editors/vscode`; without node_modules they are skipped,
unless GISDSL_REQUIRE_EDITOR_TESTS=1 (CI sets it) makes that a failure."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

EXTENSION = Path(__file__).resolve().parents[2] / "editors" / "vscode"
REQUIRED = os.environ.get("GISDSL_REQUIRE_EDITOR_TESTS") == "1"


def _npm() -> str:
    npm = shutil.which("npm")
    ready = npm is not None and (EXTENSION / "node_modules" / ".bin" / "vscode-tmgrammar-test").exists()
    if not ready:
        why = ("npm is not installed" if npm is None else
               "run `npm ci --prefix editors/vscode` first")
        if REQUIRED:
            pytest.fail(f"GISDSL_REQUIRE_EDITOR_TESTS=1 but the editor tests cannot run: {why}")
        pytest.skip(why)
    return npm


@pytest.mark.parametrize("script", ["test:grammar", "test:examples", "test:client"])
def test_the_vscode_extension_passes_its_npm_test(script):
    result = subprocess.run([_npm(), "run", "--silent", script], cwd=EXTENSION,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr


def test_every_construct_has_an_annotated_grammar_test():
    files = {p.name for p in (EXTENSION / "tests" / "grammar").glob("*.test.gis")}
    assert files >= {"scenario_and_comments.test.gis", "agents_and_things.test.gis",
                     "rooms.test.gis", "blocks.test.gis", "process.test.gis",
                     "invalid.test.gis"}


def test_the_extension_contributes_the_language_the_grammar_and_the_server_settings():
    manifest = json.loads((EXTENSION / "package.json").read_text())
    contributes = manifest["contributes"]
    assert contributes["languages"][0]["extensions"] == [".gis"]
    grammar = contributes["grammars"][0]
    assert (grammar["language"], grammar["scopeName"]) == ("gis", "source.gis")
    assert (EXTENSION / grammar["path"]).is_file()
    settings = contributes["configuration"]["properties"]
    assert settings["gisdsl.server.path"]["default"] == "gisdsl"
    assert settings["gisdsl.server.args"]["default"] == ["lsp"]
    config = json.loads((EXTENSION / "language-configuration.json").read_text())
    assert config["comments"] == {"lineComment": "#"}
