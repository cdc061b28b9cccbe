"""Run Temporal Fast Downward's three stages (translate, preprocess, search) as one planner
run under one deadline.

TFD is three programs that hand files to each other: the Python translator writes
`output.sas`, `preprocess` reads it and writes `output`, `search` reads that and writes the
plan (`plan`, or `plan.1`, `plan.2`, ... in anytime mode). gisdsl's isolation runs one
command with one hard limit, so this driver is that command: each stage gets what is left
of the deadline, and a stage still running at the deadline is ended (SIGTERM, then
SIGKILL). The stages stay in the driver's process group, so the isolation's group kill
ends them too.

    python tfd_driver.py --translate T.py --preprocess PRE --search SEARCH --deadline S
                         [--anytime] [--option O ...] DOMAIN PROBLEM

It imports nothing from gisdsl: the backend runs it by path with the interpreter that runs
gisdsl, which also runs the translator. Exit codes: 0 a plan file was written; 3 the
search ended without a plan; 4 the deadline came first; 5 a stage failed; 2 bad
arguments. The last line on stderr says which stage and why.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

# The published study's search settings (as TFD's own `plan` script): the cyclic causal
# graph heuristic with preferred operators (y Y), internal epsilonizing (e), rescheduling
# of plans (r), ordered and cheapest preferred-operator modes with one operator each
# (O 1 C 1) and tie-breaking by subgoals (b). Without `a` the search stops at its first plan.
STUDY_OPTIONS = ("y", "Y", "e", "r", "O", "1", "C", "1", "b")
PLAN_PREFIX = "plan"
TERM_GRACE = 1.0

EXIT_PLAN, EXIT_USAGE, EXIT_NO_PLAN, EXIT_DEADLINE, EXIT_STAGE_FAILED = 0, 2, 3, 4, 5


def search_argv(search: str, options: tuple[str, ...], anytime: bool) -> list[str]:
    """The search command: TFD reads its options as separate characters and arguments;
    `a` turns on anytime search, `p PREFIX` names the plan files."""
    return [search, *options, *(("a",) if anytime else ()), "p", PLAN_PREFIX]


def plan_files(workdir: Path) -> list[Path]:
    """The plan files the search wrote, oldest first: `plan` (first-plan mode) or
    `plan.1`, `plan.2`, ... (anytime mode: each better than the one before)."""
    numbered = []
    for path in workdir.glob(PLAN_PREFIX + ".*"):
        suffix = path.name[len(PLAN_PREFIX) + 1:]
        if suffix.isdigit():
            numbered.append((int(suffix), path))
    found = [p for _, p in sorted(numbered)]
    single = workdir / PLAN_PREFIX
    if single.is_file():
        found.insert(0, single)
    return found


def _stop(proc: subprocess.Popen) -> None:
    """End one stage: SIGTERM, then SIGKILL after a grace period."""
    if proc.poll() is not None:
        return
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=TERM_GRACE)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def run_stage(argv: list[str], deadline: float, cwd: Path, stdin_path: Path | None = None,
              env: dict | None = None) -> int | None:
    """Run one stage until it exits or the deadline (a `time.monotonic()` value) passes;
    its exit code, or None when the deadline ended it."""
    remaining = deadline - time.monotonic()
    if remaining <= 0:
        return None
    stdin = open(stdin_path, "rb") if stdin_path is not None else subprocess.DEVNULL
    try:
        proc = subprocess.Popen(argv, cwd=cwd, stdin=stdin, env=env)
    finally:
        if stdin_path is not None:
            stdin.close()
    try:
        return proc.wait(timeout=remaining)
    except subprocess.TimeoutExpired:
        _stop(proc)
        return None
    finally:
        _stop(proc)  # interrupted (SIGTERM from the isolation): never leave a stage behind


def _report(message: str) -> None:
    print(f"gisdsl-tfd: {message}", file=sys.stderr, flush=True)


def _on_term(signum, frame):  # pragma: no cover - exercised through a real kill
    raise KeyboardInterrupt


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tfd_driver", description=__doc__.split("\n\n")[0])
    parser.add_argument("--translate", required=True, help="TFD's translate/translate.py")
    parser.add_argument("--preprocess", required=True)
    parser.add_argument("--search", required=True)
    parser.add_argument("--deadline", required=True, type=float,
                        help="seconds for all three stages together")
    parser.add_argument("--anytime", action="store_true",
                        help="keep searching for better plans until the deadline")
    parser.add_argument("--option", action="append", dest="options",
                        help="a search option (repeat it); default: the study's settings")
    parser.add_argument("--python", default=sys.executable, help="runs the translator")
    parser.add_argument("domain")
    parser.add_argument("problem")
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:
        return EXIT_USAGE if exc.code else 0
    start = time.monotonic()
    deadline = start + args.deadline
    workdir = Path.cwd()
    signal.signal(signal.SIGTERM, _on_term)
    # A fixed hash seed: the translator's output does not depend on the run.
    env = dict(os.environ, PYTHONHASHSEED="0")
    options = tuple(args.options) if args.options else STUDY_OPTIONS
    stages = [
        ("translate", [args.python, "-B", args.translate, os.path.abspath(args.domain),
                       os.path.abspath(args.problem)], None, "output.sas"),
        ("preprocess", [args.preprocess], workdir / "output.sas", "output"),
        ("search", search_argv(args.search, options, args.anytime), workdir / "output", None),
    ]
    try:
        for name, command, stdin_path, product in stages:
            began = time.monotonic()
            code = run_stage(command, deadline, workdir, stdin_path, env)
            took = time.monotonic() - began
            if code is None:
                plans = plan_files(workdir)
                if name == "search" and plans:  # anytime: the best plan so far counts
                    _report(f"deadline after {len(plans)} plan(s); search {took:.2f} s")
                    return EXIT_PLAN
                _report(f"deadline reached in the {name} stage "
                        f"({args.deadline:g} s in all, {took:.2f} s in {name})")
                return EXIT_DEADLINE
            _report(f"{name} exited {code} after {took:.2f} s")
            if name == "search":
                if plan_files(workdir):
                    return EXIT_PLAN
                if code == 1:
                    _report("search ended without a plan (its search space exhausted)")
                    return EXIT_NO_PLAN
                _report(f"search failed with exit code {code} and wrote no plan")
                return EXIT_STAGE_FAILED
            if code != 0 or not (workdir / product).is_file():
                _report(f"the {name} stage failed with exit code {code}"
                        + ("" if (workdir / product).is_file() else f" and wrote no {product}"))
                return EXIT_STAGE_FAILED
    except KeyboardInterrupt:
        _report("ended by a signal")
        return 128 + signal.SIGTERM
    return EXIT_STAGE_FAILED  # pragma: no cover - the loop always returns


if __name__ == "__main__":
    sys.exit(main())
