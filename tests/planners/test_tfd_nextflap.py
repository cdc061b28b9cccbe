"""What is special to TFD and NextFLAP as gisdsl builds them (what every installable planner
does is in test_installed_planners.py): anytime as an explicit setting, TFD's patched
translator in the install, NextFLAP's libz3 inside its install. Skipped where they are not
installed, failed when GISDSL_REQUIRE_PLANNERS names them (CI)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners.install import installed
from test_installed_planners import ROOT, compiled


@pytest.mark.slow  # each anytime run takes its whole timeout
@pytest.mark.parametrize("planner", ["tfd", "nextflap"])
def test_anytime_is_an_explicit_setting_and_still_gives_a_valid_plan(planner, study_planner,
                                                                    tmp_path):
    backend = study_planner(planner)
    assert backend.capabilities.anytime is True
    domain, problem = compiled(ROOT / "examples" / "product_a.gis", tmp_path)
    first = run_task(PlanTask(planner, domain, problem, timeout=3))
    anytime = run_task(PlanTask(planner, domain, problem, timeout=3, anytime=True))
    assert first.status is Status.SOLVED and first.anytime is False, first.message
    assert anytime.status is Status.SOLVED and anytime.anytime is True, anytime.message
    assert anytime.val_ok is True
    assert anytime.makespan <= first.makespan + 1e-6  # it keeps the best plan it found


def test_the_installed_tfd_translator_reads_a_domain_with_a_non_ascii_comment(study_planner,
                                                                            tmp_path):
    """The Python 3 port crashed on it (tfd-01-utf8-pddl-files.patch)."""
    study_planner("tfd")
    domain, problem = compiled(ROOT / "examples" / "product_a.gis", tmp_path)
    result = run_task(PlanTask("tfd", "; Zelle für Greifer – Prüfung\n" + domain, problem,
                               timeout=60))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True
    assert "tfd-01-utf8-pddl-files.patch" in installed("tfd").patches


def test_nextflap_loads_the_libz3_inside_its_install(study_planner):
    backend = study_planner("nextflap")
    manifest = installed("nextflap")
    libz3 = Path(manifest.paths["libz3"])
    assert libz3.is_file() and manifest.folder in libz3.parents
    linked = subprocess.run(["ldd", backend.executable()], capture_output=True, text=True).stdout
    line = next(ln for ln in linked.splitlines() if "libz3" in ln)
    assert Path(line.split("=>")[1].split("(")[0].strip()).resolve() == libz3.resolve()


@pytest.mark.parametrize("planner", ["tfd", "nextflap"])
def test_a_goal_that_relaxed_reachability_rules_out_is_unsolvable(planner, study_planner,
                                                                  tmp_path):
    """product_a with item1 nowhere: nothing can grasp it, so its steps can never be done
    (TFD's translator and NextFLAP's grounder both prove it before searching)."""
    study_planner(planner)
    domain, problem = compiled(ROOT / "examples" / "product_a.gis", tmp_path)
    lost = "\n".join(ln for ln in problem.splitlines() if not ln.strip().startswith("(at item1 "))
    assert lost != problem
    result = run_task(PlanTask(planner, domain, lost, timeout=60))
    assert result.status is Status.UNSOLVABLE, result.message
    assert "relaxed reachability" in result.message
