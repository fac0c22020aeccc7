"""plan against `clamp plan`: GPMP2's WAM example with GPMP2's settings gives the CLI's numbers
and trajectory; bad input raises the documented exceptions."""

import subprocess
import sys

import numpy as np
import pytest

import clamp

# GPMP2's WAM example (README, `clamp plan`): WAMDeskDataset, GPMP2's start and goal.
START = [-0.8, -1.7, 1.64, 1.29, 1.1, -0.106, 2.2]
GOAL = [0, 0.94, 0, 1.6, 0, -0.919, 1.55]
WAM = dict(total_time=2, steps=10, obs_check_inter=9, cost_sigma=0.02, epsilon=0.2, optimizer="lm")
WAM_FLAGS = [
    "--total-time", "2", "--steps", "10", "--obs-check-inter", "9", "--cost-sigma", "0.02",
    "--epsilon", "0.2", "--optimizer", "lm",
]
BACKENDS = ["rust"] + (["gtsam"] if clamp.HAS_GTSAM else [])


def csv_list(values):
    return ",".join(repr(float(v)) for v in values)


def without_timings(report):
    report = {k: v for k, v in report.items() if k != "solve_ms"}
    if report.get("cross_check"):
        report["cross_check"] = {
            k: v for k, v in report["cross_check"].items() if not k.endswith("_solve_ms")
        }
    return report


@pytest.mark.parametrize("backend", BACKENDS)
def test_wam_equals_the_cli(cli, tmp_path, backend):
    out = tmp_path / "traj.csv"
    report = cli.json(
        "plan", "--robot", "wam", "--dataset", "WAMDeskDataset",
        f"--start-conf={csv_list(START)}", f"--goal-conf={csv_list(GOAL)}", *WAM_FLAGS,
        "--backend", backend, "--out", out,
    )
    p = clamp.plan("wam", START, GOAL, dataset="WAMDeskDataset", backend=backend, **WAM)
    # The same code path (Planner::run) on the same inputs: equal to the last bit.
    assert without_timings(p.report) == without_timings(report)
    assert p.initial_error == report["initial_error"]
    assert p.final_error == report["final_error"]
    assert p.iterations == report["iterations"]
    assert round(p.initial_error, 2) == 12697459.09  # GPMP2's own initial graph error
    assert round(p.final_error, 6) == 1808.356641  # GPMP2's, with its LM from λ = 100
    assert p.failure is None and p.converged
    written = clamp.Trajectory.load(out)
    assert np.array_equal(written.positions, p.trajectory.positions)
    assert np.array_equal(written.velocities, p.trajectory.velocities)
    mine = tmp_path / "mine.csv"
    p.trajectory.save(mine, "wam")
    assert mine.read_bytes() == out.read_bytes()
    # GPMP2 starts from the straight line between the two configurations.
    expected = np.linspace(START, GOAL, 11)
    assert np.allclose(p.initial.positions, expected, atol=1e-12)
    assert p.trajectory.delta_t == pytest.approx(0.2)
    assert p.check["verdict"] == "pass"


def test_defaults_are_gpmp2s(cli, tmp_path):
    out = tmp_path / "traj.csv"
    report = cli.json(
        "plan", "--robot", "wam", f"--start-conf={csv_list(START)}",
        f"--goal-conf={csv_list(GOAL)}", "--backend", "rust", "--out", out,
    )
    p = clamp.plan("wam", START, GOAL, backend="rust")
    assert without_timings(p.report) == without_timings(report)
    assert p.report["optimizer"] == "dogleg"


def test_bare_joint_space_with_velocities_and_qc(cli, tmp_path):
    out = tmp_path / "traj.csv"
    report = cli.json(
        "plan", "--start-conf=0,0", "--goal-conf=1,2", "--start-vel=0.1,0", "--qc", "1,4",
        "--steps", "5", "--backend", "rust", "--out", out,
    )
    p = clamp.plan(None, [0, 0], [1, 2], start_vel=[0.1, 0], qc=[1, 4], steps=5, backend="rust")
    assert without_timings(p.report) == without_timings(report)
    assert p.end_effector is None and p.check is None
    assert np.array_equal(clamp.Trajectory.load(out).positions, p.trajectory.positions)


@pytest.fixture(scope="module")
def desk():
    return clamp.Environment.load(dataset="WAMDeskDataset")


def test_max_iter_is_returned_as_not_converged(desk):
    # After 2 of LM's iterations from GPMP2's λ = 100 the arm still touches the desk (failure
    # in_collision); after 3 it is clear but the error has not settled.
    p = clamp.plan("wam", START, GOAL, desk, backend="rust", max_iter=3, **WAM)
    assert p.failure == "not_converged" and not p.converged and p.iterations == 3
    assert "did not converge within 3 iterations" in p.failure_message


def test_bad_input(desk):
    with pytest.raises(clamp.InvalidInputError, match=r"start_conf has shape \(6,\), expected \(7,\): robot wam has 7 joints"):
        clamp.plan("wam", START[:6], GOAL)
    with pytest.raises(clamp.InvalidInputError, match=r"goal_conf has shape \(6,\), expected \(7,\)"):
        clamp.plan("wam", START, GOAL[:6])
    with pytest.raises(clamp.InvalidInputError, match=r"start_vel has shape \(2,\)"):
        clamp.plan("wam", START, GOAL, start_vel=[0, 0])
    with pytest.raises(clamp.InvalidInputError, match="qc has 3 values"):
        clamp.plan("wam", START, GOAL, qc=[1, 1, 1])
    with pytest.raises(clamp.InvalidInputError, match="must be > 0"):
        clamp.plan("wam", START, GOAL, qc=-1)
    with pytest.raises(clamp.InvalidInputError, match='backend="cuda"'):
        clamp.plan("wam", START, GOAL, backend="cuda")
    with pytest.raises(clamp.InvalidInputError, match='optimizer="adam"'):
        clamp.plan("wam", START, GOAL, optimizer="adam")
    env = desk
    with pytest.raises(clamp.InvalidInputError, match="not both"):
        clamp.plan("wam", START, GOAL, env, dataset="WAMDeskDataset")
    with pytest.raises(clamp.InvalidInputError, match="at most one"):
        clamp.plan("wam", START, GOAL, dataset="WAMDeskDataset", sdf="x.sdf")
    with pytest.raises(clamp.InvalidInputError, match="--robot"):
        clamp.plan(None, START, GOAL, env)
    with pytest.raises(clamp.InvalidInputError, match="steps"):
        clamp.plan("wam", START, GOAL, steps=0)
    with pytest.raises(clamp.RobotError):
        clamp.plan("no-such-robot", START, GOAL)


def test_start_in_collision_is_refused(desk):
    # The WAM folded down into the desk of WAMDeskDataset.
    inside = [0.0, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(clamp.ProblemError, match="in collision"):
        clamp.plan("wam", inside, GOAL, desk, backend="rust")


def test_wam_example_runs(repo):
    script = repo / "python" / "examples" / "wam_gpmp2.py"
    result = subprocess.run(
        [sys.executable, str(script), "--backend", "rust"], capture_output=True, text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "error 1.269746e7" in result.stdout


# A goal position for the WAM's tool (tests/check_cli.rs uses the same).
TOOL_GOAL = [0.5, 0.3, 0.2]


@pytest.mark.parametrize("backend", BACKENDS)
def test_goal_pos_and_keep_orientation(backend):
    held = clamp.plan("wam", START, goal_pos=TOOL_GOAL, keep_orientation="z", backend=backend)
    assert held.failure is None, held.failure_message
    assert held.report["goal_position_error"] < 1e-3
    assert held.report["orientation"]["pass"]
    assert held.check["orientation"]["max_deg"] < 5.0
    assert held.check["verdict"] == "pass"
    # Without the hold the tool turns; check with the hold fails it.
    free = clamp.plan("wam", START, goal_pos=TOOL_GOAL, backend=backend)
    assert free.report["goal_position_error"] < 1e-3
    checked = clamp.check("wam", free.trajectory, keep_orientation="z")
    assert checked["verdict"] == "fail"
    assert checked["orientation"]["max_deg"] > 5.0
    assert any(r.startswith("orientation:") for r in checked["reasons"])


def test_tool_goal_bad_input():
    with pytest.raises(clamp.InvalidInputError, match="keep_orientation: unknown orientation hold"):
        clamp.plan("wam", START, goal_pos=TOOL_GOAL, keep_orientation="w")
    with pytest.raises(clamp.InvalidInputError, match=r"orientation_tolerance must be in \(0, 180\)"):
        clamp.plan("wam", START, goal_pos=TOOL_GOAL, keep_orientation="z", orientation_tolerance=0)
    with pytest.raises(clamp.InvalidInputError, match="goal_conf=, goal_pos= or goal_pose="):
        clamp.plan("wam", START)
    with pytest.raises(clamp.InvalidInputError, match="goal_pose has shape"):
        clamp.plan("wam", START, goal_pose=[0.5, 0.3, 0.2])
    with pytest.raises(clamp.InvalidInputError, match="give a robot"):
        clamp.plan(None, [0, 0], goal_pos=[1, 1])


@pytest.mark.parametrize("backend", BACKENDS)
def test_gpmp2s_mobile_base_example_equals_the_cli(cli, tmp_path, backend):
    # GPMP2's MobileBaseFactorGraphExample (docs/mobile.md): a differential-drive base around
    # MobileMap1's wall; configurations are (x, y, θ).
    start, goal = [-1, 0, np.pi / 2], [1, 0, np.pi / 2]
    out = tmp_path / "base.csv"
    report = cli.json(
        "plan", "--robot", "mobile-base", "--dataset", "MobileMap1",
        f"--start-conf={csv_list(start)}", f"--goal-conf={csv_list(goal)}",
        "--total-time", "2", "--cost-sigma", "0.01", "--vehicle-dynamics", "0.001",
        "--backend", backend, "--out", out,
    )
    p = clamp.plan(
        "mobile-base", start, goal, dataset="MobileMap1", total_time=2, cost_sigma=0.01,
        vehicle_dynamics=0.001, backend=backend,
    )
    assert without_timings(p.report) == without_timings(report)
    assert p.check["verdict"] == "pass"
    positions, velocities = p.trajectory.positions, p.trajectory.velocities
    # Around the wall, below it, and never sideways: the body's lateral speed stays near zero.
    assert positions[:, 1].min() < -2.5
    theta = positions[:, 2]
    lateral = -np.sin(theta) * velocities[:, 0] + np.cos(theta) * velocities[:, 1]
    assert np.abs(lateral).max() < 0.05
    with pytest.raises(clamp.ProblemError, match="has no mobile base"):
        clamp.plan("planar-2link", [0, 0], [1, 0], vehicle_dynamics=0.001, backend="rust")
