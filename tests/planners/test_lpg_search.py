"""LPG-td's search on the published site: the additive-effect mutexes left out.

With its default search LPG-td found no plan on the published site (examples/
custom_grippers.gis): it gave up after its restarts on the main problem and on every
situation of a sample of 12. Reduced by hand, the smallest problem found that it gives up
on (seeds 1-3; 8 of seeds 1-9) is two connects by one agent onto one pose, with a second,
idle agent (tests/planners/fixtures/lpg_two_corners), 8 actions, which kairos plans at once. The cause is in its search, not in the PDDL: its default
(`mutex_and_additive_effects`) counts a candidate action's mutexes with the no-ops of facts
the action adds itself, which scores the navigations that plan needs as unreachable (1e7);
`-no_mutex_with_additive_effects` leaves them out (docs/planners.md, "lpg").

"Gave up after its restarts" is a count of search steps, not a time: with a seed the
outcome is the same on a loaded machine (the CPU limit below is far from being reached).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from gisdsl.check.load import load
from gisdsl.planners import PlanTask, Status, get_backend, run_task
from gisdsl.planners.forms import compile_for
from gisdsl.planners.lpg import SEARCH_OPTIONS, LpgBackend

ROOT = Path(__file__).resolve().parents[2]
TWO_CORNERS = Path(__file__).parent / "fixtures" / "lpg_two_corners"


def _require_lpg() -> LpgBackend:
    backend = get_backend("lpg")
    ok, reason = backend.available()
    if not ok:
        pytest.skip(f"lpg is not available: {reason}")
    return backend


def test_the_lpg_command_leaves_out_the_mutexes_of_an_action_with_its_own_added_facts(
        tmp_path):
    command = LpgBackend().command(Path("d.pddl"), Path("p.pddl"), 10, 3, tmp_path,
                                   anytime=False, memory_mb=None)
    assert "-no_mutex_with_additive_effects" in command
    assert command[-len(SEARCH_OPTIONS):] == list(SEARCH_OPTIONS)
    assert command[command.index("-seed") + 1] == "3"


@pytest.mark.slow
def test_lpg_with_its_default_search_gives_up_on_two_connects_onto_one_pose(tmp_path):
    """The reduced problem, kept as a fixture: the cause, measured, of the published site's
    `error` before the option."""
    backend = _require_lpg()
    domain, problem = backend.prepare(TWO_CORNERS / "domain.pddl",
                                      TWO_CORNERS / "problem.pddl", tmp_path)  # narrow form
    run = subprocess.run(
        [backend.executable(), "-o", str(domain), "-f", str(problem), "-n", "1", "-seed", "1",
         "-cputime", "120", "-out", "plan.txt"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert "search limit exceeded." in run.stdout
    assert "Max time exceeded" not in run.stdout  # gave up by its step count, not the clock
    assert not (tmp_path / "plan.txt_1.SOL").exists()


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_lpg_plans_two_connects_onto_one_pose_and_val_accepts_the_plan(seed):
    _require_lpg()
    result = run_task(PlanTask("lpg", (TWO_CORNERS / "domain.pddl").read_text(),
                               (TWO_CORNERS / "problem.pddl").read_text(), timeout=60,
                               seed=seed))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True and result.validator == "VAL", result.val_reason
    connects = [a.args[2] for a in result.plan.actions if a.name == "connect"]
    assert sorted(connects) == ["corner1", "corner3"]


@pytest.mark.slow
def test_lpg_plans_the_published_sites_main_problem_and_the_plan_passes_val_and_the_floor():
    backend = _require_lpg()
    site = load(ROOT / "examples" / "custom_grippers.gis")
    pddl = compile_for(site, backend.capabilities)
    result = run_task(PlanTask("lpg", pddl.domain, pddl.problem, timeout=60, seed=1,
                               families=tuple(sorted(site.families.items()))))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True and result.floor_ok is True, (result.val_reason,
                                                               result.floor_reason)
    assert result.n_updates == 12  # every activation of the 13 steps
