"""reproduce and batch against `clamp reproduce` (and `--batch`): the same reports, trajectories
and files; bad input raising the documented exceptions."""

import json
import subprocess
import sys

import numpy as np
import pytest

import clamp

# The README's box-closing reproduction: a new start around an obstacle the demonstrations never
# saw. The Rust backend, which solves it faster than GTSAM does.
START_POS = [0.2054, -0.4722, 0.2625]
SEED_CONF = [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]
# Wall-clock times are the only numbers two runs do not share.
TIMINGS = {"solve_ms"}


def without_timings(report):
    report = {k: v for k, v in report.items() if k not in TIMINGS}
    if report.get("cross_check"):
        report["cross_check"] = {
            k: v for k, v in report["cross_check"].items() if not k.endswith("_solve_ms")
        }
    return report


def csv_list(values):
    return ",".join(repr(float(v)) for v in values)


@pytest.fixture(scope="module")
def box_skill_file(box_closing_skill, tmp_path_factory):
    path = tmp_path_factory.mktemp("skill") / "box_closing.json"
    box_closing_skill.save(path)
    return path


@pytest.fixture(scope="module")
def obstacle_scene(data):
    return data / "scenes" / "box_closing_obstacle.json"


@pytest.fixture(scope="module")
def box_reproduction(box_closing_skill, obstacle_scene):
    return clamp.reproduce(
        box_closing_skill,
        "jaco2",
        start_pos=START_POS,
        seed_conf=SEED_CONF,
        scene=obstacle_scene,
        backend="rust",
    )


def synthetic_2d_demos(count=5, samples=40, dt=0.05):
    """A reach along x with a sideways arc, each demonstration with its own start, arc height
    and small jitter (a fixed seed), `(M, T, 2)`."""
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 1.0, samples)
    demos = []
    for m in range(count):
        x0, y0, height = 0.02 * (m - 2), 0.015 * ((3 * m) % 5 - 2), 0.3 + 0.02 * ((2 * m) % 5 - 2)
        x = x0 + s + rng.normal(0, 1e-4, samples)
        y = y0 * (1 - s) + height * np.sin(np.pi * s) + rng.normal(0, 1e-4, samples)
        demos.append(np.stack([x, y], axis=1))
    return np.array(demos), dt


@pytest.fixture(scope="module")
def skill_2d(tmp_path_factory):
    demos, dt = synthetic_2d_demos()
    skill = clamp.learn(demos, dt=dt, align="none")
    path = tmp_path_factory.mktemp("skill2d") / "skill2d.json"
    skill.save(path)
    return skill, path


def test_box_closing_equals_the_cli(cli, box_reproduction, box_skill_file, obstacle_scene, tmp_path):
    out = tmp_path / "r.csv"
    report = cli.json(
        "reproduce", "--skill", box_skill_file, "--robot", "jaco2",
        f"--start-pos={csv_list(START_POS)}", f"--seed-conf={csv_list(SEED_CONF)}",
        "--scene", obstacle_scene, "--backend", "rust", "--out", out,
    )
    r = box_reproduction
    # The same code path (Reproducer::run) on the same inputs: equal to the last bit.
    assert without_timings(r.report) == without_timings(report)
    assert r.failure is None and r.converged
    assert r.iterations == report["iterations"] == 44
    assert r.final_error == report["final_error"]
    assert round(r.final_error, 2) == 14.93  # the README's number
    written = clamp.Trajectory.load(out)
    assert np.array_equal(written.positions, r.trajectory.positions)
    assert np.array_equal(written.velocities, r.trajectory.velocities)
    # save(robot) writes exactly what --out writes, end-effector columns included.
    mine = tmp_path / "mine.csv"
    r.trajectory.save(mine, "jaco2")
    assert mine.read_bytes() == out.read_bytes()
    assert np.array_equal(r.end_effector, r.trajectory.end_effector("jaco2"))
    assert r.end_effector.shape == (r.trajectory.num_states, 3)
    assert np.allclose(r.end_effector[0], START_POS, atol=1e-4)
    # The initial trajectory is prior tracking from the seed, not the solution.
    assert r.initial.num_states == r.trajectory.num_states
    assert not np.array_equal(r.initial.positions, r.trajectory.positions)


def test_box_closing_check_is_the_batch_check(box_reproduction):
    check = box_reproduction.check
    assert check["verdict"] == "pass"
    assert check["collision"]["closest"]["distance"] == pytest.approx(0.0185, abs=5e-4)
    assert check["success"] is not None


def test_check_false_and_environment_object(box_closing_skill, obstacle_scene, box_reproduction):
    env = clamp.Environment.load(scene=obstacle_scene, robot="jaco2")
    r = clamp.reproduce(
        box_closing_skill, clamp.Robot("jaco2"), env,
        start_pos=START_POS, seed_conf=SEED_CONF, backend="rust", check=False,
    )
    assert r.check is None
    assert np.array_equal(r.trajectory.positions, box_reproduction.trajectory.positions)


def test_2d_skill_equals_the_cli(cli, skill_2d, data, tmp_path):
    skill, path = skill_2d
    scene = data / "scenes" / "point2d_obstacle.json"
    start = [0.03, -0.04]
    goal = [1.0, 0.02]
    via = (1.0, [0.55, 0.2])
    out = tmp_path / "r.csv"
    # The via-point next to the obstacle pulls the path into it: the CLI writes everything and
    # exits 3; the package returns the result with its failure named.
    result = cli.run(
        "reproduce", "--skill", path, "--robot", "point2d", f"--start-conf={csv_list(start)}",
        f"--goal-pos={csv_list(goal)}", f"--via={via[0]}:{csv_list(via[1])}",
        "--scene", scene, "--backend", "rust", "--epsilon", "0.05", "--out", out, "--json",
        check=False,
    )
    assert result.returncode == 3
    report = json.loads(result.stdout)
    r = clamp.reproduce(
        skill, "point2d", start_conf=start, goal_pos=goal, via=[via], scene=scene,
        backend="rust", epsilon=0.05,
    )
    assert without_timings(r.report) == without_timings(report)
    assert r.failure == "in_collision"
    assert "inside an obstacle" in r.failure_message
    assert r.check["verdict"] == "fail"
    assert r.report["goal_residual"] is not None
    written = clamp.Trajectory.load(out)
    assert np.array_equal(written.positions, r.trajectory.positions)
    assert r.trajectory.dof == 2 and r.end_effector.shape == (skill.num_states, 2)


def test_straight_init_and_clamp_solver_equal_the_cli(cli, skill_2d, tmp_path):
    skill, path = skill_2d
    qa, qb = [0.0, 0.0], [1.0, 0.0]
    out = tmp_path / "r.csv"
    report = cli.json(
        "reproduce", "--skill", path, "--robot", "point2d", "--start-conf=0.01,0.02",
        f"--init=straight:{csv_list(qa)}:{csv_list(qb)}", "--solver", "clamp",
        "--max-iter", "7", "--backend", "rust", "--out", out, check=False,
    )
    # The skill as its file, which reproduce also takes.
    r = clamp.reproduce(
        path, "point2d", start_conf=[0.01, 0.02], init=("straight", qa, qb),
        solver="clamp", max_iter=7, backend="rust",
    )
    assert without_timings(r.report) == without_timings(report)
    assert np.allclose(r.initial.positions[0], qa) and np.allclose(r.initial.positions[-1], qb)


def test_not_converged_is_returned_not_raised(cli, skill_2d, data, tmp_path):
    skill, path = skill_2d
    result = cli.run(
        "reproduce", "--skill", path, "--robot", "point2d", "--start-conf=0.03,-0.04",
        "--max-iter", "1", "--backend", "rust", "--out", tmp_path / "r.csv", check=False,
    )
    assert result.returncode == 4
    r = clamp.reproduce(skill, "point2d", start_conf=[0.03, -0.04], max_iter=1, backend="rust")
    assert r.failure == "not_converged" and not r.converged and r.iterations == 1
    assert "did not converge within 1 iterations" in r.failure_message


def test_plot(skill_2d, tmp_path):
    skill, _ = skill_2d
    path = tmp_path / "r.png"
    clamp.reproduce(skill, "point2d", start_conf=[0.03, -0.04], backend="rust", plot=path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(clamp.PlotError, match="r.gif"):
        clamp.reproduce(skill, "point2d", start_conf=[0.03, -0.04], plot=tmp_path / "r.gif")


def test_bad_input(skill_2d, box_closing_skill, obstacle_scene, data):
    skill, _ = skill_2d
    with pytest.raises(clamp.InvalidInputError, match=r"start_pos has shape \(3,\), expected \(2,\)"):
        clamp.reproduce(skill, "point2d", start_pos=[0.0, 0.0, 0.0])
    with pytest.raises(clamp.InvalidInputError, match=r"start_conf has shape \(2, 1\)"):
        clamp.reproduce(skill, "point2d", start_conf=[[0.0], [0.0]])
    with pytest.raises(clamp.InvalidInputError, match="start_conf= or start_pos="):
        clamp.reproduce(skill, "point2d", start_conf=[0, 0], start_pos=[0, 0])
    with pytest.raises(clamp.InvalidInputError, match="start_conf= or start_pos="):
        clamp.reproduce(skill, "point2d")
    with pytest.raises(clamp.InvalidInputError, match=r"via\[0\] position has shape \(3,\)"):
        clamp.reproduce(skill, "point2d", start_conf=[0, 0], via=[(1.0, [0, 0, 0])])
    with pytest.raises(clamp.InvalidInputError, match='backend="cuda"'):
        clamp.reproduce(skill, "point2d", start_conf=[0, 0], backend="cuda")
    with pytest.raises(clamp.InvalidInputError, match="skill must be a Skill"):
        clamp.reproduce(3, "point2d", start_conf=[0, 0])
    with pytest.raises(ValueError, match='init="zero"'):
        clamp.reproduce(skill, "point2d", start_conf=[0, 0], init="zero")
    with pytest.raises(clamp.InvalidInputError, match='self_collision="maybe"'):
        clamp.reproduce(skill, "point2d", start_conf=[0, 0], self_collision="maybe")
    env = clamp.Environment.load(scene=data / "scenes" / "point2d_obstacle.json")
    with pytest.raises(clamp.InvalidInputError, match="not both"):
        clamp.reproduce(skill, "point2d", env, start_conf=[0, 0], scene=obstacle_scene)
    # A 3-D skill on a planar robot: the library's SkillError... or ProblemError, as it says.
    with pytest.raises(clamp.ClampError, match="2 dimensions"):
        clamp.reproduce(box_closing_skill, "point2d", start_conf=[0, 0], backend="rust")
    # A start inside the obstacle: refused before solving, as by the CLI.
    with pytest.raises(clamp.ProblemError, match="inside an obstacle"):
        clamp.reproduce(skill, "point2d", env, start_conf=[0.5, 0.29], backend="rust")


def test_no_gtsam_build_says_so(skill_2d):
    skill, _ = skill_2d
    if clamp.HAS_GTSAM:
        r = clamp.reproduce(skill, "point2d", start_conf=[0.03, -0.04])
        assert r.report["backend"] == "gtsam"
    else:
        with pytest.raises(clamp.SolverError, match="Rust backend"):
            clamp.reproduce(skill, "point2d", start_conf=[0.03, -0.04])


def test_trajectory_class(tmp_path):
    q = np.array([[0.0, 0.0], [0.5, 0.1], [1.0, 0.2]])
    qd = np.zeros((3, 2))
    t = clamp.Trajectory(q, qd, 0.5)
    assert t.num_states == 3 == len(t) and t.dof == 2 and t.delta_t == 0.5
    assert np.array_equal(t.times, [0.0, 0.5, 1.0])
    assert np.array_equal(t.positions, q) and np.array_equal(t.velocities, qd)
    assert np.array_equal(t.end_effector("point2d"), q)
    path = tmp_path / "t.csv"
    t.save(path)
    back = clamp.Trajectory.load(path)
    assert np.array_equal(back.positions, q)
    with pytest.raises(clamp.InvalidInputError, match=r"velocities has shape \(2, 2\)"):
        clamp.Trajectory(q, qd[:2], 0.5)
    with pytest.raises(clamp.InvalidInputError, match=r"velocities has shape \(3, 3\)"):
        clamp.Trajectory(q, np.zeros((3, 3)), 0.5)
    with pytest.raises(clamp.TrajectoryError, match="delta_t"):
        clamp.Trajectory(q, qd, 0.0)
    with pytest.raises(clamp.InvalidInputError, match="robot jaco2 has 6"):
        t.end_effector("jaco2")
    with pytest.raises(clamp.TrajectoryError, match="missing.csv"):
        clamp.Trajectory.load(tmp_path / "missing.csv")


def scenarios_for(data):
    return [
        {"name": "obstacle", "start_pos": START_POS, "seed_conf": SEED_CONF,
         "scene": str(data / "scenes" / "box_closing_obstacle.json")},
        {"name": "free", "start_pos": START_POS, "seed_conf": SEED_CONF},
        {"name": "bad", "start_pos": [0.32, -0.32, 0.2], "seed_conf": SEED_CONF,
         "scene": str(data / "scenes" / "box_closing_obstacle.json")},
    ]


def test_batch_equals_the_cli(cli, box_closing_skill, box_skill_file, data, tmp_path):
    file = tmp_path / "scenarios.json"
    file.write_text(json.dumps({"scenarios": scenarios_for(data)}))
    cli_dir, py_dir, list_dir = tmp_path / "cli", tmp_path / "py", tmp_path / "list"
    result = cli.run(
        "reproduce", "--skill", box_skill_file, "--robot", "jaco2", "--batch", file,
        "--out-dir", cli_dir, "--backend", "rust", "--json", check=False,
    )
    expected = json.loads(result.stdout)
    summary = clamp.batch(box_closing_skill, "jaco2", file, py_dir, backend="rust")
    from_list = clamp.batch(box_closing_skill, "jaco2", scenarios_for(data), list_dir, backend="rust")

    def comparable(s):
        s = {k: v for k, v in s.items() if k not in ("wall_ms", "threads", "scenarios_file")}
        s["scenarios"] = [{k: v for k, v in o.items() if k != "solve_ms"} for o in s["scenarios"]]
        return s

    assert comparable(summary) == comparable(expected) == comparable(from_list)
    assert summary["scenarios_file"] == expected["scenarios_file"] == str(file)
    assert [o["verdict"] for o in summary["scenarios"]] == ["pass", "pass", "error"]
    assert json.loads((py_dir / "summary.json").read_text())["passed"] == 2
    for name in ("obstacle", "free"):
        assert (py_dir / f"{name}.csv").read_bytes() == (cli_dir / f"{name}.csv").read_bytes()
        assert json.loads((py_dir / f"{name}.check.json").read_text()) == json.loads(
            (cli_dir / f"{name}.check.json").read_text()
        )
    with pytest.raises(clamp.InvalidInputError, match="appears twice"):
        clamp.batch(box_closing_skill, "jaco2", scenarios_for(data)[:1] * 2, tmp_path / "x")
    with pytest.raises(clamp.InvalidInputError, match="start_pos has 2 values"):
        clamp.batch(box_closing_skill, "jaco2", [{"name": "a", "start_pos": [0, 0]}], tmp_path / "x")


def test_box_closing_example_runs(repo, tmp_path):
    args = [sys.executable, repo / "python" / "examples" / "box_closing.py", "--backend", "rust"]
    try:
        import matplotlib  # noqa: F401

        args += ["--plot", tmp_path / "box.png"]
    except ImportError:
        pass
    result = subprocess.run(list(map(str, args)), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "44 iterations" in result.stdout and "verdict pass" in result.stdout


def test_keep_orientation_is_reported_and_needs_a_start_configuration(box_closing_skill):
    r = clamp.reproduce(
        box_closing_skill, "jaco2", start_conf=[0.5, 3.5, 1.5, -1.0, 1.0, 0.5],
        keep_orientation="z", orientation_tolerance=170, max_iter=5,
    )
    assert r.report["orientation"]["keep"] == "z"
    assert len(r.report["orientation"]["per_state_deg"]) == 250
    assert r.check["orientation"]["tolerance_deg"] == 170
    assert "WorkspaceAxisPrior" in r.report["errors"]
    with pytest.raises(clamp.ProblemError, match="needs the start as a configuration"):
        clamp.reproduce(box_closing_skill, "jaco2", start_pos=[0.3, 0.2, 0.4], keep_orientation="z")
