"""check against `clamp check --json`: the same report for a CLI-written trajectory, a
Trajectory object and the obstacles given three ways."""

import json

import numpy as np
import pytest

import clamp

START_POS = [0.2054, -0.4722, 0.2625]
SEED_CONF = [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]
WAM_START = [-0.8, -1.7, 1.64, 1.29, 1.1, -0.106, 2.2]
WAM_GOAL = [0, 0.94, 0, 1.6, 0, -0.919, 1.55]


@pytest.fixture(scope="module")
def box_files(box_closing_skill, data, tmp_path_factory, cli):
    """The README's reproduction written by the CLI, and its skill file."""
    folder = tmp_path_factory.mktemp("check")
    skill = folder / "box_closing.json"
    box_closing_skill.save(skill)
    traj = folder / "reproduction.csv"
    cli.run(
        "reproduce", "--skill", skill, "--robot", "jaco2",
        "--start-pos=" + ",".join(map(str, START_POS)),
        "--seed-conf=" + ",".join(map(str, SEED_CONF)),
        "--scene", data / "scenes" / "box_closing_obstacle.json", "--backend", "rust",
        "--out", traj,
    )
    return skill, traj


def test_equals_the_cli(cli, box_files, box_closing_skill, data):
    skill, traj = box_files
    scene = data / "scenes" / "box_closing_obstacle.json"
    expected = cli.json("check", traj, "--robot", "jaco2", "--scene", scene, "--skill", skill)
    assert clamp.check("jaco2", traj, scene=scene, skill=skill) == expected
    # The same from objects: a Trajectory, the Skill, the scene of an Environment.
    env = clamp.Environment.load(scene=scene)
    loaded = clamp.Trajectory.load(traj)
    assert clamp.check(clamp.Robot("jaco2"), loaded, environment=env, skill=box_closing_skill) == expected
    assert expected["verdict"] == "pass"


def test_settings_equal_the_cli(cli, box_files, data):
    _, traj = box_files
    scene = data / "scenes" / "box_closing_obstacle.json"
    expected = cli.json(
        "check", traj, "--robot", "jaco2", "--scene", scene, "--min-clearance", "0.05",
        "--states-per-interval", "3", "--engine", "rust", check=False,
    )
    got = clamp.check(
        "jaco2", traj, scene=scene, min_clearance=0.05, states_per_interval=3, engine="rust"
    )
    assert got == expected
    # 1.9 cm clear is not 5 cm: a failed check is a result, not an exception.
    assert got["verdict"] == "fail" and got["reasons"]


def test_dataset_equals_the_cli(cli, tmp_path):
    p = clamp.plan("wam", WAM_START, WAM_GOAL, dataset="WAMDeskDataset", backend="rust",
                   total_time=2, steps=10, obs_check_inter=9, cost_sigma=0.02, epsilon=0.2,
                   optimizer="lm")
    path = tmp_path / "wam.csv"
    p.trajectory.save(path, "wam")
    expected = cli.json("check", path, "--robot", "wam", "--dataset", "WAMDeskDataset")
    assert clamp.check("wam", p.trajectory, dataset="WAMDeskDataset") == expected
    # plan's own check is the default check against the same obstacles.
    assert p.check == expected


def test_reproduce_check_is_check(box_closing_skill, data):
    scene = data / "scenes" / "box_closing_obstacle.json"
    r = clamp.reproduce(box_closing_skill, "jaco2", start_pos=START_POS, seed_conf=SEED_CONF,
                        scene=scene, backend="rust")
    assert r.check == clamp.check("jaco2", r.trajectory, scene=scene, skill=box_closing_skill)


def test_no_obstacles_no_skill():
    t = clamp.Trajectory(np.zeros((3, 2)), np.zeros((3, 2)), 0.1)
    report = clamp.check("point2d", t)
    assert report["collision"] is None and report["success"] is None
    assert report["verdict"] == "pass"


def test_bad_input(box_files, data, tmp_path):
    _, traj = box_files
    scene = data / "scenes" / "box_closing_obstacle.json"
    with pytest.raises(clamp.InvalidInputError, match="at most one"):
        clamp.check("jaco2", traj, scene=scene, dataset="WAMDeskDataset")
    with pytest.raises(clamp.InvalidInputError, match='engine="ode"'):
        clamp.check("jaco2", traj, engine="ode")
    with pytest.raises(clamp.InvalidInputError, match="Trajectory or the path"):
        clamp.check("jaco2", 3)
    with pytest.raises(clamp.TrajectoryError, match="missing.csv"):
        clamp.check("jaco2", tmp_path / "missing.csv")
    with pytest.raises(clamp.SceneError):
        clamp.check("jaco2", traj, dataset="NoSuchDataset")
    with pytest.raises(clamp.ClampError, match="joints"):
        clamp.check("wam", traj)
    bad = tmp_path / "skill.json"
    bad.write_text(json.dumps({"format": "gpmp2-traj"}))
    with pytest.raises(clamp.SkillError, match="format"):
        clamp.check("jaco2", traj, skill=bad)
