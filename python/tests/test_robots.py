"""Robots: the package's kinematics give `clamp fk --json`'s numbers to the last bit (the same
code), the Jacobians are the derivatives of what fk returns, the IK reaches what it is asked,
and bad input raises the documented exceptions naming the argument."""

import numpy as np
import pytest

import clamp
from clamp.errors import InvalidInputError, RobotError

ERD = "tests/fixtures/robots/example-robot-data"
UR5 = f"{ERD}/robots/ur_description/urdf/ur5_robot.urdf"
PANDA = f"{ERD}/robots/panda_description/urdf/panda.urdf"

Q_JACO2 = [0.1, -0.4, 0.7, 1.2, -0.3, 0.5]
QD_JACO2 = [0.2, 0.1, -0.3, 0.0, 0.4, -0.1]
Q_WAM = [0.3, -0.8, 0.2, 1.9, -0.4, 0.6, 0.1]
Q_UR5 = [0.1, -0.5, 0.3, 0.2, 0.1, 0.4]
Q_PANDA = [0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398]


def conf(q):
    # repr round-trips a float, so the CLI parses the same numbers the package gets.
    return ",".join(repr(float(v)) for v in q)


def test_builtin_robots_are_the_ones_the_help_lists(cli):
    help_text = cli.run("fk", "--help").stdout
    listed = help_text.split("Built-in robots")[1].splitlines()[1:]
    expected = {}
    for line in listed:
        if not line.startswith("  "):
            break
        name, description = line.strip().split(None, 1)
        expected[name] = description.strip()
    robots = clamp.builtin_robots()
    assert robots == expected
    assert list(robots) == list(expected)
    assert {"wam", "jaco2", "point2d"} <= set(robots)


@pytest.mark.parametrize(
    "name, q, qd",
    [("jaco2", Q_JACO2, QD_JACO2), ("wam", Q_WAM, None), ("planar-3link", [0.3, -0.2, 0.5], [1.0, 0.5, -0.5])],
)
def test_fk_report_is_clamp_fk_json_exactly(cli, name, q, qd):
    args = ["fk", "--robot", name, "--conf", conf(q)] + (["--vel", conf(qd)] if qd else [])
    expected = cli.json(*args)
    robot = clamp.Robot(name)
    assert robot.fk_report(q, vel=qd) == expected
    assert ("end_effector_velocity" in robot.fk_report(q)) is False


def test_urdf_with_tip_link_and_package_is_clamp_fk_json_exactly(cli, repo):
    root = repo / ERD
    urdf = repo / UR5
    expected = cli.json(
        "fk", "--robot", urdf, "--tip-link", "tool0", "--package", f"example-robot-data={root}",
        "--conf", conf(Q_UR5),
    )
    robot = clamp.Robot(urdf, tip_link="tool0", package={"example-robot-data": root})
    report = robot.fk_report(Q_UR5)
    assert report == expected
    assert report["tool"]["link"] == "tool0"
    assert robot.dof == 6 and robot.joint_names[0] == "shoulder_pan_joint"
    assert robot.warnings  # the base link's shape is left out, as the CLI warns


def test_panda_holds_its_fingers_and_reports_its_urdf_limits(cli, repo):
    expected = cli.json("fk", "--robot", repo / PANDA, "--conf", conf(Q_PANDA))
    robot = clamp.Robot(repo / PANDA)
    assert robot.fk_report(Q_PANDA) == expected
    assert robot.held_joints == {h["joint"]: h["value"] for h in expected["held_joints"]}
    assert robot.held_joints  # the finger joints branch off the chain
    assert robot.lower_limits[0] == -2.8973 and robot.upper_limits[1] == 1.7628
    assert robot.velocity_limits[0] == 2.175
    assert robot.joint_kinds == ["revolute"] * 7
    # The built-in DH arms have no limits at all.
    jaco2 = clamp.Robot("jaco2")
    assert jaco2.lower_limits is None and jaco2.upper_limits is None
    assert jaco2.velocity_limits is None


def test_the_pieces_are_the_report_s_numbers():
    robot = clamp.Robot("jaco2")
    report = robot.fk_report(Q_JACO2)
    assert robot.fk(Q_JACO2).tolist() == report["end_effector_position"]
    assert robot.link_origins(Q_JACO2).tolist() == [l["origin"] for l in report["links"]]
    assert robot.link_names == [l["name"] for l in report["links"]]
    assert robot.sphere_centers(Q_JACO2).tolist() == [s["center"] for s in report["spheres"]]
    assert robot.sphere_radii.tolist() == [s["radius"] for s in report["spheres"]]
    assert robot.sphere_links.tolist() == [s["link"] for s in report["spheres"]]
    assert robot.num_spheres == len(report["spheres"]) == robot.sphere_centers(Q_JACO2).shape[0]
    assert robot.tool_pose(Q_JACO2) == report["tool"]
    q = np.array(robot.tool_pose(Q_JACO2)["quaternion_xyzw"])
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12


def central_differences(f, q, h=1e-6):
    q = np.asarray(q, dtype=float)
    columns = []
    for i in range(len(q)):
        step = np.zeros_like(q)
        step[i] = h
        columns.append((f(q + step) - f(q - step)) / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("name, q", [("jaco2", Q_JACO2), ("wam", Q_WAM), ("planar-2link", [0.4, -1.1])])
def test_jacobians_are_the_derivatives_of_fk(name, q):
    robot = clamp.Robot(name)
    jac = robot.jacobian(q)
    assert jac.shape == (robot.workspace_dim, robot.dof)
    np.testing.assert_allclose(jac, central_differences(robot.fk, q), atol=1e-8)
    spheres = robot.sphere_jacobians(q)
    assert spheres.shape == (robot.num_spheres, 3, robot.dof)
    np.testing.assert_allclose(spheres, central_differences(robot.sphere_centers, q), atol=1e-8)


def test_ik_reaches_a_reachable_position_within_the_limits(repo):
    robot = clamp.Robot(repo / PANDA)
    target = robot.fk(Q_PANDA)
    seed = np.array(Q_PANDA) + 0.05
    q = robot.ik(target, seed=seed)
    assert q.shape == (7,)
    assert np.linalg.norm(robot.fk(q) - target) < 1e-6
    assert np.all(q >= robot.lower_limits) and np.all(q <= robot.upper_limits)
    # Without a seed it starts from zeros moved inside the limits; the result is deterministic.
    assert robot.ik(target).tolist() == robot.ik(target).tolist()


def test_wrong_shapes_raise_naming_the_argument_and_both_shapes():
    robot = clamp.Robot("jaco2")
    with pytest.raises(InvalidInputError, match=r"q has shape \(2,\), expected \(6,\): robot jaco2 has 6 joints"):
        robot.fk([0.0, 0.0])
    with pytest.raises(InvalidInputError, match=r"vel has shape \(7,\), expected \(6,\)"):
        robot.fk_report(Q_JACO2, vel=[0.0] * 7)
    with pytest.raises(InvalidInputError, match=r"q has shape \(2, 3\)"):
        robot.jacobian(np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match=r"position has shape \(2,\), expected \(3,\)"):
        robot.ik([0.1, 0.2])
    with pytest.raises(InvalidInputError, match=r"seed has shape \(3,\), expected \(6,\)"):
        robot.ik([0.1, 0.2, 0.3], seed=[0, 0, 0])
    with pytest.raises(InvalidInputError, match="q has a value that is not finite"):
        robot.sphere_centers([0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(ValueError):  # InvalidInputError is a ValueError
        robot.link_origins("not numbers")


def test_bad_robots_raise_robot_errors_naming_them(repo, tmp_path):
    with pytest.raises(RobotError, match=r'unknown robot "wam8"; built-in robots are: wam, '):
        clamp.Robot("wam8")
    with pytest.raises(RobotError, match=r'tip link "nowhere" does not exist'):
        clamp.Robot(repo / UR5, tip_link="nowhere")
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(RobotError, match="broken.urdf"):
        clamp.Robot(broken)
