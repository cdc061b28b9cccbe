"""What the parse and check tests share: the fixture folders, the action kinds they assume
(independent of the plugins installed), and the `# expect:` header of a fixture."""

from __future__ import annotations

import re
from pathlib import Path

from gisdsl.check import load
from gisdsl.diagnostics import Diagnostic, GisError
from gisdsl.model import ActionKind
from gisdsl.vocabulary import DEFAULT_DURATIONS, KIND_FAMILIES

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "fixtures"
GOOD = sorted((FIXTURES / "good").glob("*.gis"))
BAD = sorted((FIXTURES / "bad").glob("*.gis"))
WARN = sorted((FIXTURES / "warn").glob("*.gis"))
EXAMPLES = HERE.parent.parent / "examples"

# The built-in families plus the assembly plugin's kinds, registered here so the tests do
# not depend on which plugins the environment has installed.
KINDS: dict[str, ActionKind] = {f: ActionKind(f, f, DEFAULT_DURATIONS[f]) for f in KIND_FAMILIES}
KINDS.update({
    "screw": ActionKind("screw", "manipulate", 3.0, source="test"),
    "press_button": ActionKind("press_button", "manipulate", 1.0, source="test"),
    "drill": ActionKind("drill", "manipulate", 4.0, source="test"),
})

_EXPECT = re.compile(r"#\s*expect:\s*(.*)")


def expectations(path: Path) -> set[tuple[str, int, int]]:
    """`# expect: unknown-name 7:18, cycle 9:3` -> {("unknown-name", 7, 18), ("cycle", 9, 3)}."""
    first = path.read_text(errors="replace").splitlines()[0]
    match = _EXPECT.match(first)
    assert match, f"{path.name}: the first line must be `# expect: CODE LINE:COL, ...`"
    out = set()
    for part in match.group(1).split(","):
        code, where = part.split()
        line, column = where.split(":")
        out.add((code, int(line), int(column)))
    return out


def located(diagnostics: list[Diagnostic], severity: str) -> set[tuple[str, int, int]]:
    return {(d.code, d.pos.line, d.pos.column) for d in diagnostics if d.severity == severity}


def errors_of(path: Path) -> GisError:
    """The GisError that checking a bad fixture raises (fails the test when it raises none)."""
    try:
        load(path, kinds=KINDS)
    except GisError as exc:
        return exc
    raise AssertionError(f"{path.name} checked clean")


def bad(name: str) -> GisError:
    return errors_of(FIXTURES / "bad" / f"{name}.gis")


def only_error(name: str) -> Diagnostic:
    """The single error of a bad fixture."""
    errors = [d for d in bad(name).diagnostics if d.is_error]
    assert len(errors) == 1, [d.message for d in errors]
    return errors[0]


def warnings_of(name: str) -> list[Diagnostic]:
    warnings = list(load(FIXTURES / "warn" / f"{name}.gis", kinds=KINDS).warnings)
    return warnings


SMALL_SITE = (FIXTURES / "good" / "small_site.gis").read_text()


def small_site(*replacements: tuple[str, str]) -> str:
    """The small site with some text replaced (each `old` must occur)."""
    text = SMALL_SITE
    for old, new in replacements:
        assert old in text, old
        text = text.replace(old, new)
    return text
