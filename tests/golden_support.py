"""The golden files of the structure work (issue 10): every example and parse fixture compiled
in every PDDL form, and what `gisdsl check` says of every fixture. They are written from the
code as it is, so a redesign that changes one byte of PDDL or one word of a message fails.

Regenerate (only when a change of output is intended): `python tests/golden_support.py`, or
`GISDSL_REGOLD=1 pytest tests/emit/test_golden_forms.py tests/parse/test_golden_check.py`.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FORMS_DIR = ROOT / "tests" / "emit" / "golden" / "forms"
CHECK_DIR = ROOT / "tests" / "parse" / "golden"
FIXTURES = ROOT / "tests" / "parse" / "fixtures"

# form name -> (time_scale, max_join)
FORMS = {"reference": (None, None), "join3": (None, 3), "scale10": (10, None),
         "scale10-join3": (10, 3)}


def regold() -> bool:
    return os.environ.get("GISDSL_REGOLD") == "1"


def compiled_sources() -> list[Path]:
    """Every example and every good or warn fixture that checks (the bad ones do not compile)."""
    found = sorted((ROOT / "examples").rglob("*.gis"))
    found += sorted((FIXTURES / "good").glob("*.gis")) + sorted((FIXTURES / "warn").glob("*.gis"))
    return [p for p in found if _compiles(p)]


def golden_name(path: Path) -> str:
    return "__".join(path.relative_to(ROOT).with_suffix("").parts)


def _compiles(path: Path) -> bool:
    from gisdsl.check import load
    from gisdsl.diagnostics import GisError

    try:
        load(path)
    except GisError:
        return False
    return True


def forms_of(path: Path) -> dict[str, str]:
    """file name -> text, for the domain and problem of every form."""
    from gisdsl.check import load
    from gisdsl.emit.pddl import compile_scenario

    site = load(path)
    out = {}
    # the domain as published keeps the golden files of before the floor-sound domain
    # (byte for byte); the default, floor-sound domain has its own, prefixed `floor-`
    for prefix, published in (("", True), ("floor-", False)):
        for form, (scale, join) in FORMS.items():
            compiled = compile_scenario(site, scale, join, published=published)
            name = f"{golden_name(path)}.{prefix}{form}"
            out[f"{name}.domain.pddl"] = compiled.domain
            out[f"{name}.problem.pddl"] = compiled.problem
            out[f"{name}.facts.txt"] = f"{compiled.init_facts}\n"
    return out


def checked_sources() -> list[Path]:
    """Every fixture (bad, warn, good) and every example: what `gisdsl check` says of each."""
    found = [*sorted((FIXTURES / "bad").glob("*.gis")), *sorted((FIXTURES / "warn").glob("*.gis")),
             *sorted((FIXTURES / "good").glob("*.gis")), *sorted((ROOT / "examples").rglob("*.gis"))]
    return found


def check_output(path: Path) -> str:
    """`gisdsl check`, `--strict` and `--json` on a file (run from the project root with a
    relative path, so the golden text does not depend on where the project lives)."""
    from click.testing import CliRunner

    from gisdsl.cli import cli

    rel = str(path.relative_to(ROOT))
    parts = []
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for extra in ([], ["--strict"], ["--json"]):
            result = CliRunner().invoke(cli, ["check", rel, *extra])
            parts.append(f"$ gisdsl check {rel} {' '.join(extra)}".rstrip()
                         + f"\n[exit {result.exit_code}]\n{result.output}")
    finally:
        os.chdir(cwd)
    return "\n".join(parts)


def write_all() -> None:
    FORMS_DIR.mkdir(parents=True, exist_ok=True)
    CHECK_DIR.mkdir(parents=True, exist_ok=True)
    for path in compiled_sources():
        for name, text in forms_of(path).items():
            (FORMS_DIR / name).write_text(text)
    for path in checked_sources():
        (CHECK_DIR / f"{golden_name(path)}.txt").write_text(check_output(path))
    write_mutations()



# ---- mutations: many small wrong files, for the wording of parse and check ---------------------

MUTATIONS_FILE = CHECK_DIR / "mutations.json"
_MUTATED = [FIXTURES / "good" / "small_site.gis", FIXTURES / "good" / "language_page.gis",
            FIXTURES / "good" / "execution_block.gis"]


def _variants(lines: list[str]) -> list[tuple[str, str]]:
    """(label, text): each line dropped, doubled, its numbers made wrong, its first word
    misspelt, its ranges reversed, its last clause doubled, a stray comma or brace."""
    import re

    out = []
    for i, line in enumerate(lines):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        edits = {
            "drop": [],
            "double": [line, line],
            "half": [re.sub(r"[0-9]+", "0.5", line)],
            "huge": [re.sub(r"[0-9]+", "99999999999", line)],
            "zero": [re.sub(r"\b[0-9]+\b", "0", line)],
            "misspelt": [re.sub(r"^(\s*)(\w)(\w)", r"\1\3\2", line)],
            "reversed": [re.sub(r"\[([0-9]+)\.\.([0-9]+)\]", r"[\2..\1]", line)],
            "clause-twice": [line.rstrip() + " " + " ".join(line.split()[-2:])],
            "comma": [line.rstrip() + ","],
            "brace": [line.replace("{", "", 1) if "{" in line else line.replace("}", "", 1)],
        }
        for label, new in edits.items():
            text = "\n".join(lines[:i] + new + lines[i + 1:]) + "\n"
            out.append((f"{i + 1}:{label}", text))
    return out


def mutation_outcomes() -> dict[str, list]:
    """label -> the diagnostics (severity, code, position, message, hint, related) of each
    variant, checked with the kinds of the parse tests."""
    from gisdsl.check import load_text
    from gisdsl.diagnostics import GisError
    from gisdsl.model import ActionKind
    from gisdsl.vocabulary import DEFAULT_DURATIONS, KIND_FAMILIES

    kinds = {f: ActionKind(f, f, DEFAULT_DURATIONS[f]) for f in KIND_FAMILIES}
    kinds["screw"] = ActionKind("screw", "manipulate", 3.0, source="test")
    out = {}
    for path in _MUTATED:
        lines = path.read_text().splitlines()
        for label, text in _variants(lines):
            try:
                diagnostics = load_text(text, "f.gis", kinds=kinds).warnings
            except GisError as exc:
                diagnostics = exc.diagnostics
            out[f"{path.stem}:{label}"] = [d.as_json() for d in diagnostics]
    return out


def write_mutations() -> None:
    import json

    MUTATIONS_FILE.write_text(json.dumps(mutation_outcomes(), indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(ROOT / "src"))
    write_all()
