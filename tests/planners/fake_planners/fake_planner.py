"""A fake planner for the orchestration tests: `fake_planner.py MODE [ARGS...]`.

Modes: sleep PIDFILE (starts a child, ignores SIGTERM, never ends), crash (a traceback),
segfault, garbage, broken-line, bad-plan, good-plan (the valid plan of gpp-tiny),
plan-file PATH (the same plan, written to PATH), memory, exit CODE,
escape PIDFILE [SECONDS] (a grandchild that calls setsid after a double fork and burns CPU
for SECONDS, default forever; the planner prints the good plan and exits at once, or,
with SECONDS, once the grandchild has burnt them and ended),
burn SECONDS (uses SECONDS of CPU time in the planner and in a child, then prints the plan),
chatty MEGABYTES (prints that much search progress, then the plan), long-line MEGABYTES (a
line of that many megabytes, then the plan), better-invalid (the plan, then a better plan
that VAL rejects), plan-then-hang (the plan, a line after it, then sleeps until killed).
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
    elif mode == "escape":
        if os.fork() == 0:  # the child: a new session, then the grandchild, then gone
            os.setsid()
            if os.fork() == 0:
                with open(args[0] + ".all", "a") as f:  # every escaped grandchild, one a line
                    f.write(f"{os.getpid()}\n")
                with open(args[0] + ".tmp", "w") as f:
                    f.write(f"{os.getpid()}\n")
                os.replace(args[0] + ".tmp", args[0])
                end = time.process_time() + float(args[1]) if len(args) > 1 else None
                while end is None or time.process_time() < end:
                    pass
                open(args[0] + ".done", "w").close()
                os._exit(0)
            os._exit(0)
        os.wait()
        # with SECONDS, the planner waits until the grandchild has burnt them and ended
        wanted = args[0] + ".done" if len(args) > 1 else args[0]
        while not os.path.exists(wanted):
            time.sleep(0.01)
        print(TINY_PLAN, end="")
    elif mode == "burn":
        seconds = float(args[0])
        child = subprocess.Popen([sys.executable, "-c", "import time\nend = time.process_time() + "
                                  f"{seconds}\nwhile time.process_time() < end: pass"])
        end = time.process_time() + seconds
        while time.process_time() < end:
            pass
        child.wait()
        print(TINY_PLAN, end="")
    elif mode == "chatty":
        line = "b (13.000 | 11.001) states evaluated 1000 of the search so far\n" * 16_000
        for _ in range(int(float(args[0]) * 1_000_000) // len(line) + 1):
            sys.stdout.write(line)
        print(TINY_PLAN, end="")
    elif mode == "long-line":
        for _ in range(int(args[0])):
            sys.stdout.write("x" * 1_000_000)
        print("\n" + TINY_PLAN, end="")
    elif mode == "better-invalid":
        print(TINY_PLAN + "; a better plan\n" + BAD_PLAN, end="")
    elif mode == "plan-then-hang":
        print(TINY_PLAN + "; searching on", flush=True)
        while True:
            time.sleep(1000)
    elif mode == "exit":
        sys.exit(int(args[0]))
    else:
        sys.exit(f"unknown mode {mode}")


if __name__ == "__main__":
    main(*sys.argv[1:])
