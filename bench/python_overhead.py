#!/usr/bin/python3
"""Python overhead of smg.solve on scenarios/synthetic_1m.toml (10^6 users), and zero-copy
access to its demands.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--rounds 5]

Each round times one smg.solve(scenario) in this process (wall clock around the call: argument
conversion, the GIL released, app::solve, the result wrapped) and one app::solve in C++
(build/smg_bench --benchmark_filter=BM_AppSolveSynthetic1M, what `smg solve` runs between
reading the file and writing), alternately, so that both see the same load. The scenario is
read once, outside the timing, in both. Then it reads the demands and measures what that
allocates (tracemalloc sees numpy's allocations) and the resident memory it adds.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BUILD = Path(os.environ.get("SMG_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(BUILD / "python"))
import smg  # noqa: E402

SCENARIO = ROOT / "scenarios" / "synthetic_1m.toml"


def cpp_solve_seconds():
    done = subprocess.run([str(BUILD / "smg_bench"), "--benchmark_filter=BM_AppSolveSynthetic1M",
                           "--benchmark_format=json"], capture_output=True, text=True, check=True)
    (run,) = json.loads(done.stdout)["benchmarks"]
    assert run["time_unit"] == "ms"
    return run["real_time"] / 1000


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()

    scenario = smg.load_scenario(SCENARIO)
    python, cpp, solver = [], [], []
    for _ in range(args.rounds):
        start = time.perf_counter()
        solution = smg.solve(scenario)
        python.append(time.perf_counter() - start)
        solver.append(solution.seconds)
        del solution
        cpp.append(cpp_solve_seconds())

    py_median, cpp_median = statistics.median(python), statistics.median(cpp)
    print(f"scenario: {scenario}")
    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}; OMP_NUM_THREADS="
          f"{os.environ.get('OMP_NUM_THREADS', 'unset')}")
    print(f"smg.solve (Python, wall)      : median {py_median:.3f} s, min {min(python):.3f} s  "
          f"({', '.join(f'{x:.3f}' for x in python)})")
    print(f"app::solve (C++, smg_bench)   : median {cpp_median:.3f} s, min {min(cpp):.3f} s  "
          f"({', '.join(f'{x:.3f}' for x in cpp)})")
    print(f"  of which the solver (the CLI's stderr line, Solution.seconds): median {statistics.median(solver):.3f} s")
    print(f"Python / C++: median {py_median / cpp_median:.3f}, min {min(python) / min(cpp):.3f}")

    solution = smg.solve(scenario)
    rss = resident_bytes()
    tracemalloc.start()
    demands = solution.demands
    corner = int(demands[-1, -1, -1])
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"demands: shape {demands.shape}, dtype {demands.dtype}, {demands.nbytes / 1e6:.0f} MB; base is the "
          f"Solution: {demands.base is solution}; owns its data: {demands.flags.owndata}; writeable: "
          f"{demands.flags.writeable}")
    print(f"reading them allocated {peak} bytes (tracemalloc peak) and added "
          f"{(resident_bytes() - rss) / 1e6:.1f} MB resident; a copy would be {demands.nbytes / 1e6:.0f} MB")
    del solution
    assert int(demands[-1, -1, -1]) == corner  # the view keeps the result alive


if __name__ == "__main__":
    main()
