"""What reading a large hand-written PDDL problem costs gisdsl before any planner starts:
`emit.reader.read_problem` (what `gisdsl plan --problem` and every task read) and, for
comparison, `read_sexpr` with every symbol located (what `situations` reads files with).

Problems of a few sizes are compiled from generated sites (deterministic), each read in a
fresh process. Prints per size the megabytes of the file, the CPU seconds of the read, the
megabytes read per second, the resident peak of the process (RSS, the text included), the
peak of what the read allocated (`read MB`, by tracemalloc in a second run) and that per
megabyte of the file; then the growth exponent of time and memory against the size (1 means
linear).

    .venv/bin/python bench/reader.py            # up to a 32 MB problem, about two minutes
    .venv/bin/python bench/reader.py --quick    # up to 8 MB

Issue 22 measured a 30 MB problem at 25 s and 3.4 GB (of the whole `plan`). Measured on the
shared 2 cores, read_problem on the 31.9 MB problem, before the lean reader and after:
12.5 s -> 3.0 s of CPU (4.2 times faster), RSS 1,707 MB -> 232 MB, allocated 1,584 MB ->
152 MB (49.6 -> 4.8 bytes a byte read, 10.4 times less); read_sexpr located 9.3 s -> 9.2 s,
1,388 MB -> 1,199 MB (its lists lost their dict). Both stay linear (exponents 1.0).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from sites import generated_site  # noqa: E402

# (items, agents, benches) of the generated sites: problems of about 1, 3, 8, 12 and 32 MB
SIZES = [(150, 10, 30), (300, 20, 60), (500, 30, 100), (1000, 50, 200), (2000, 60, 400)]
QUICK = SIZES[:3]

# One read in a fresh process: CPU seconds and the resident peak of the whole process
# (what `time -v` shows; the text itself included), or, with `traced`, the peak of what
# Python allocated during the read (tracemalloc: exact, but it slows the read down).
_MEASURE = """
import json, resource, sys, time, tracemalloc
from gisdsl.emit.reader import read_problem, read_sexpr
text = open(sys.argv[1], encoding="utf-8").read()
traced = sys.argv[3] == "traced"
if traced:
    tracemalloc.start()
start = time.process_time()
if sys.argv[2] == "read_problem":
    found = read_problem(text, sys.argv[1])
else:
    found = read_sexpr(text, sys.argv[1], comments=True)
seconds = time.process_time() - start
peak = tracemalloc.get_traced_memory()[1] if traced else 0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"seconds": seconds, "traced": peak / 1e6, "rss": rss / 1e6}))
"""


def problem_file(folder: Path, items: int, agents: int, benches: int) -> Path:
    from gisdsl.check import load_text
    from gisdsl.emit.pddl import compile_problem

    path = folder / f"problem-{items}.pddl"
    site = load_text(generated_site(items, agents, benches), "generated.gis")
    path.write_text(compile_problem(site), encoding="utf-8")
    return path


def measure(path: Path, how: str, traced: bool = False) -> dict:
    done = subprocess.run([sys.executable, "-c", _MEASURE, str(path), how,
                           "traced" if traced else "timed"], check=True, capture_output=True,
                          text=True)
    return json.loads(done.stdout)


def exponent(sizes: list[float], values: list[float]) -> float:
    points = [(math.log(s), math.log(v)) for s, v in zip(sizes, values) if s > 0 and v > 0]
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    return sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x, _ in points)


def main() -> None:
    sizes = QUICK if "--quick" in sys.argv else SIZES
    with tempfile.TemporaryDirectory() as folder:
        files = [problem_file(Path(folder), *size) for size in sizes]
        for how in ("read_problem", "read_sexpr located"):
            print(f"\n{how}")
            print(f"{'MB':>6} {'CPU s':>7} {'MB/s':>6} {'RSS MB':>7} {'read MB':>8} "
                  f"{'read/MB':>8}")
            mbs, times, peaks = [], [], []
            for path in files:
                mb = path.stat().st_size / 1e6
                got = measure(path, how.split()[0])
                traced = measure(path, how.split()[0], traced=True)["traced"]
                mbs.append(mb)
                times.append(got["seconds"])
                peaks.append(traced)
                print(f"{mb:6.1f} {got['seconds']:7.2f} {mb / got['seconds']:6.1f} "
                      f"{got['rss']:7.0f} {traced:8.0f} {traced / mb:8.1f}")
            print(f"growth exponent (1 = linear): time {exponent(mbs, times):.2f}, "
                  f"memory {exponent(mbs, peaks):.2f}")


if __name__ == "__main__":
    main()
