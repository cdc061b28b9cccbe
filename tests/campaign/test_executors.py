"""The executors with stand-in solve functions: what comes back, and what survives failures."""

from __future__ import annotations

import time

import pytest

from gisdsl.campaign.executors import DaskExecutor, LocalExecutor, attempt

import fakes


def run_all(executor, solve, tasks):
    return dict(executor.map(solve, ((f"k{t}", t) for t in tasks)))


def test_the_local_pool_answers_every_task_once():
    out = run_all(LocalExecutor(2), fakes.echo, range(20))
    assert sorted(out) == sorted(f"k{t}" for t in range(20))
    assert all(o.ok and o.result == 2 * int(k[1:]) for k, o in out.items())


def test_an_exception_in_one_task_is_recorded_and_the_others_go_on():
    out = run_all(LocalExecutor(2), fakes.raising, range(6))
    assert not out["k3"].ok and "RuntimeError" in out["k3"].error
    assert [out[f"k{t}"].result for t in (0, 1, 2, 4, 5)] == [0, 2, 4, 8, 10]


def test_a_worker_that_dies_is_replaced_and_only_its_task_is_crashed():
    out = run_all(LocalExecutor(2), fakes.dying, range(8))
    assert len(out) == 8
    assert not out["k3"].ok and "died" in out["k3"].error
    assert all(out[f"k{t}"].result == 2 * t for t in range(8) if t != 3)


def test_closing_the_stream_stops_the_running_work_at_once():
    stream = LocalExecutor(2).map(fakes.sleeping, ((i, s) for i, s in enumerate([0.1, 30, 30, 30])))
    assert next(stream)[0] == 0
    start = time.monotonic()
    stream.close()
    assert time.monotonic() - start < 10


def test_attempt_turns_an_exception_into_an_error():
    assert attempt(fakes.raising, 3).error.startswith("RuntimeError")
    assert attempt(fakes.raising, 2).result == 4


@pytest.mark.slow
def test_a_dask_local_cluster_answers_like_the_local_pool():
    assert {k: o.result for k, o in run_all(DaskExecutor(None, 2), fakes.raising, range(8)).items()} == \
        {k: o.result for k, o in run_all(LocalExecutor(2), fakes.raising, range(8)).items()}


def test_workers_that_can_never_finish_a_task_stop_the_campaign_instead_of_crashing_every_run():
    from gisdsl.campaign.executors import WorkersFailing

    with pytest.raises(WorkersFailing):
        run_all(LocalExecutor(2), fakes.always_dying, range(10))


def test_a_last_run_that_kills_its_worker_before_any_answer_is_recorded_not_dropped():
    out = run_all(LocalExecutor(2), fakes.always_dying, range(2))
    assert sorted(out) == ["k0", "k1"]
    assert all(not o.ok and "died" in o.error for o in out.values())


def test_the_resume_command_repeats_the_timeout_exactly():
    from gisdsl.campaign.run import CampaignConfig
    from gisdsl.cli.runs import resume_command

    config = CampaignConfig(("kairos",), (4,), 2, 1, 12.345678, None, None)
    assert "--timeout 12.345678 " in resume_command("site.gis", config, "r.sqlite", "local", None) + " "
