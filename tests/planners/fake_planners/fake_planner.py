"""A fake planner for the orchestration tests: `fake_planner.py MODE [ARGS...]`.

Modes: sleep PIDFILE (starts a child, ignores SIGTERM, never ends), crash (a traceback),
segfault, garbage, broken-line, bad-plan, good-plan (the valid plan of gpp-tiny),
plan-file PATH (the same plan, written to PATH), memory, exit CODE.
"""

import os
import signal
import subprocess
import sys
import time

TINY_PLAN = """; a fake planner's plan for gpp-tiny
0.000: (grasp robot1 pallet1_agentpose1 base pallet1_itempose1 robot1_thingpose1 nothing) [1.000]
1.001: (navigate robot1 pallet1_agentpose1 workbench1_agentpose1) [10.000]
11.002: (connect robot1 workbench1_agentpose1 base step1 robot1_thingpose1 workbench1_itempose1 nothing) [1.000]
"""
# The robot connects the base at once: it is neither at the workbench nor holding the base.
BAD_PLAN = """0.000: (connect robot1 workbench1_agentpose1 base step1 robot1_thingpose1 workbench1_itempose1 nothing) [1.000]
"""


def main(mode: str, *args: str) -> None:
    if mode == "sleep":
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        child = subprocess.Popen([sys.executable, "-c",
                                  "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); time.sleep(10**6)"])
        with open(args[0], "w") as f:
            f.write(f"{os.getpid()} {child.pid}\n")
        while True:
            time.sleep(1000)
    elif mode == "crash":
        raise RuntimeError("the fake planner fell over")
    elif mode == "segfault":
        print("about to crash", flush=True)
        os.kill(os.getpid(), signal.SIGSEGV)
    elif mode == "garbage":
        print("Welcome to FakePlan 0.1\n%%%% @@@ 3.14 ]]] (((\nsolution? maybe")
    elif mode == "broken-line":
        print("Plan:\n0.000: (grasp robot1 pallet1_agentpose1 [1.000]")
    elif mode == "bad-plan":
        print(BAD_PLAN, end="")
    elif mode == "good-plan":
        print(TINY_PLAN, end="")
    elif mode == "plan-file":
        with open(args[0], "w") as f:
            f.write(TINY_PLAN)
        print("plan written")
    elif mode == "memory":
        hog = []
        while True:
            hog.append(bytearray(64 * 1024 * 1024))
    elif mode == "exit":
        sys.exit(int(args[0]))
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main(*sys.argv[1:])
