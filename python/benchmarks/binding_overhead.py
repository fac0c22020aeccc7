"""What the Python binding adds to a solve: GPMP2's WAM example in the WAMDeskDataset, planned
with the Rust backend through `clamp.plan` and through the Rust library's `Planner::run`
(examples/plan_timing.rs), the same problem and settings, in one run.

    cargo build --release --example plan_timing
    pip install ./python          # a release build, as the README installs it
    python python/benchmarks/binding_overhead.py [--runs 50] [--backend rust]

Prints both medians and the ratio; BENCHMARKS.md records the figures measured.
"""

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import clamp

REPO = Path(__file__).resolve().parents[2]
START = [-0.8, -1.70, 1.64, 1.29, 1.1, -0.106, 2.2]
GOAL = [0.0, 0.94, 0.0, 1.6, 0.0, -0.919, 1.55]


def python_side(runs, backend):
    robot = clamp.Robot("wam")
    desk = clamp.Environment.load(dataset="WAMDeskDataset", robot=robot)
    times, solve_times, final_error = [], [], None
    for _ in range(runs):
        started = time.perf_counter()
        solve = clamp.plan(
            robot, START, GOAL, desk, total_time=2.0, steps=10, obs_check_inter=9,
            cost_sigma=0.02, epsilon=0.2, backend=backend, check=False,
        )
        times.append((time.perf_counter() - started) * 1e3)
        final_error = solve.final_error
        solve_times.append(solve.report["solve_ms"])
    return statistics.median(times), min(times), final_error, statistics.median(solve_times)


def rust_side(runs, backend, binary):
    out = subprocess.run([str(binary), str(runs), backend], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--backend", default="rust", choices=["rust", "gtsam"])
    parser.add_argument(
        "--binary", default=REPO / "target" / "release" / "examples" / "plan_timing", type=Path
    )
    args = parser.parse_args()
    # Alternate the two sides so that a change in the machine's load hits both alike.
    py, rs = [], []
    for _ in range(3):
        py.append(python_side(args.runs, args.backend))
        rs.append(rust_side(args.runs, args.backend, args.binary))
    py_median = statistics.median(p[0] for p in py)
    rs_median = statistics.median(r["median_ms"] for r in rs)
    assert py[0][2] == rs[0]["final_error"], "the two sides solved different problems"
    print(
        json.dumps(
            {
                "backend": args.backend,
                "runs": args.runs,
                "python_median_ms": py_median,
                "rust_median_ms": rs_median,
                "python_min_ms": min(p[1] for p in py),
                "rust_min_ms": min(r["min_ms"] for r in rs),
                "overhead_percent": 100.0 * (py_median / rs_median - 1.0),
                # The optimiser's own time on each side: what of the difference is the solve's.
                "python_solve_median_ms": statistics.median(p[3] for p in py),
                "rust_solve_median_ms": statistics.median(r["solve_median_ms"] for r in rs),
                "final_error": py[0][2],
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
