"""Solves from Python threads: results identical to sequential ones, and the GIL released while
the library works."""

import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import clamp

WAM_START = [-0.8, -1.7, 1.64, 1.29, 1.1, -0.106, 2.2]
WAM_GOAL = [0, 0.94, 0, 1.6, 0, -0.919, 1.55]
STARTS = [[0.2054, -0.4722, 0.2625], [0.22, -0.46, 0.27], [0.19, -0.48, 0.25]]
SEED_CONF = [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]


def fingerprint(result):
    """Everything but wall-clock time."""
    report = {k: v for k, v in result.report.items() if k != "solve_ms"}
    trajectory = result.trajectory
    return (report, trajectory.positions.tobytes(), trajectory.velocities.tobytes(),
            repr(result.check))


def test_parallel_equals_sequential(box_closing_skill, data):
    # Each obstacle field loaded once and shared by the threads, as a program would.
    box = clamp.Environment.load(scene=data / "scenes" / "box_closing_obstacle.json")
    desk = clamp.Environment.load(dataset="WAMDeskDataset")

    def job(i):
        if i % 2 == 0:
            return clamp.reproduce(box_closing_skill, "jaco2", box, start_pos=STARTS[i // 2],
                                   seed_conf=SEED_CONF, backend="rust", check=False)
        goal = np.array(WAM_GOAL) + 0.01 * i
        return clamp.plan("wam", WAM_START, goal, desk, backend="rust")

    jobs = range(4)
    sequential = [fingerprint(job(i)) for i in jobs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = [fingerprint(r) for r in pool.map(job, jobs)]
    assert parallel == sequential
    # ...and the jobs differ from each other, so the comparison means something.
    assert len({s[1] for s in sequential}) == len(sequential)


def test_gil_is_released_during_a_solve(box_closing_skill):
    # With a switch interval far longer than the solve, a thread that held the GIL through the
    # solve would never be interrupted: the main thread could look only before the solve or
    # after it. It sees the solve still running only if the solve let go of the GIL.
    # The robot is built beforehand (building one releases the GIL too) and there are no
    # obstacles to load, so the solve is the only place the call can let go of the GIL.
    robot = clamp.Robot("jaco2")
    started, finished = threading.Event(), threading.Event()
    seen_running = []

    def solve():
        started.set()
        clamp.reproduce(box_closing_skill, robot, start_pos=STARTS[0], seed_conf=SEED_CONF,
                        backend="rust", check=False)
        finished.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        worker = threading.Thread(target=solve)
        worker.start()
        started.wait()
        seen_running.append(not finished.is_set())
        worker.join()
    finally:
        sys.setswitchinterval(old)
    assert seen_running == [True]
