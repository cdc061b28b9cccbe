"""Every fixture: the good ones check clean, the bad ones give exactly the located errors
their `# expect:` line names, the warn ones exactly the warnings."""

from __future__ import annotations

import pytest

from gisdsl.check import ERROR_CODES, WARNING_CODES, load
from gisdsl.diagnostics import render
from gisdsl.parse import PARSE_CODES

from parse_support import BAD, EXAMPLES, GOOD, KINDS, WARN, errors_of, expectations, located


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.stem)
def test_a_good_fixture_parses_and_checks_clean(path):
    site = load(path, kinds=KINDS)
    assert site.warnings == ()
    assert site.scenario.steps


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_a_bad_fixture_gives_exactly_the_expected_located_errors(path):
    exc = errors_of(path)
    assert located(exc.diagnostics, "error") == expectations(path)
    assert exc.sources.get(str(path)) is not None
    for d in exc.diagnostics:
        shown = render(d, exc.sources)
        assert shown.startswith(f"{path}:{d.pos.line}:{d.pos.column}: {d.severity}: ")
        assert "^" in shown, shown  # the source line with a caret under the spot
        assert d.hint, f"{d.code} has no hint"


@pytest.mark.parametrize("path", WARN, ids=lambda p: p.stem)
def test_a_warn_fixture_checks_with_exactly_the_expected_warnings(path):
    warnings = list(load(path, kinds=KINDS).warnings)
    assert located(warnings, "warning") == expectations(path)
    assert all(w.hint for w in warnings)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.gis")), ids=lambda p: p.stem)
def test_an_example_checks_clean_with_the_installed_plugins(path):
    import gisdsl_assembly  # noqa: F401  (make install installs it: its absence is a failure)

    warnings = list(load(path).warnings)
    assert [w for w in warnings if not w.code.startswith("plugin")] == []


def test_product_a_needs_no_plugin():
    builtin = {name: kind for name, kind in KINDS.items() if not kind.derived}
    site = load(EXAMPLES / "product_a.gis", kinds=builtin)
    kinds = site.kinds
    warnings = list(site.warnings)
    assert warnings == [] and set(kinds) == set(builtin)


def test_every_error_code_has_a_bad_fixture():
    seen = {code for path in BAD for code, _, _ in expectations(path)}
    missing = (set(ERROR_CODES) | set(PARSE_CODES)) - {"io", "internal"} - seen
    assert not missing


def test_every_warning_code_but_plugin_problems_has_a_warn_fixture():
    seen = {code for path in WARN for code, _, _ in expectations(path)}
    assert set(WARNING_CODES) - {"plugin-broken"} <= seen


def test_error_codes_of_parse_and_check_do_not_overlap_in_meaning():
    # (`more-errors` counts the errors past the first 50 of either pass)
    assert not (set(PARSE_CODES) & set(ERROR_CODES)) - {"unknown-name", "too-large", "more-errors"}
