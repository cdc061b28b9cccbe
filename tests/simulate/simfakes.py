"""A test double of the simulator, for the orchestration tests only (store, resume, parallel
runs, the report): a trace drawn from the run's seed alone, so that a run is reproducible
whoever computes it. The real simulator is exercised with kairos in test_cli_kairos.py."""

from __future__ import annotations

import os
import random
import time

from gisdsl.simulate.trace import ExecutedAction, PlanCall, Trace

SLOW = 0.2  # seconds a run of planner `slow` takes (a test that reruns it in-process sets 0)


def fake_simulate(task) -> Trace:
    """Planner `boom` raises; `die` kills its worker on run 2; others execute a plan of
    four actions of two agents, each failing with probability 0.2 (then one re-plan)."""
    if task.planner == "boom":
        raise RuntimeError("the planner's wrapper broke")
    if task.planner == "die" and task.label.endswith("#2"):
        os._exit(9)
    if task.planner == "slow":
        time.sleep(SLOW)
    rng = random.Random(task.seed)
    t, plan, executed, calls, failures = 0.0, 0, [], [PlanCall(0, 0.0, "solved", 4.0, 4, 0.01, True)], 0
    for k in range(4):
        agent = ("robot1", "human1")[k % 2]
        duration = 1.0 * rng.lognormvariate(0, 0.2)
        failed = rng.random() < 0.2 and plan < task.max_replans
        executed.append(ExecutedAction("grasp", (agent, "x"), (agent,), plan, float(k),
                                       1.0, t, duration, failed))
        t += duration
        if failed:
            failures += 1
            plan += 1
            status = "unsolvable" if task.planner == "weak" else "solved"
            calls.append(PlanCall(plan, t, status, 4.0 - k, 4 - k, 0.01, True))
            if status != "solved":
                return Trace(False, "unsolvable", tuple(executed), tuple(calls), failures)
            executed.append(ExecutedAction("grasp", (agent, "x"), (agent,), plan, t, 1.0, t,
                                           duration, False))
            t += duration
    executed.append(ExecutedAction("update_type2", ("x", "step1"), (), plan, t, 0.1, t, 0.1))
    return Trace(True, "completed", tuple(executed), tuple(calls), failures)


class InlineExecutor:
    """Runs each task in this process, through the executors' own `attempt` (an exception is
    an error reply, as in a worker): the serial reference the pools are compared with."""

    jobs = 1
    name = "inline"

    def __init__(self, stop_after: int | None = None):
        self.stop_after = stop_after  # raise KeyboardInterrupt after this many replies

    def describe(self) -> str:
        return "inline"

    def map(self, solve, items):
        from gisdsl.campaign.executors import attempt

        for n, (key, task) in enumerate(items):
            if self.stop_after is not None and n == self.stop_after:
                raise KeyboardInterrupt
            yield key, attempt(solve, task)
