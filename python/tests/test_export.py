"""From solution to robot: Trajectory.sample / sample_at are the GP mean (the cubic Hermite
between support states, computed here in numpy) and equal `clamp export --rate`; retime keeps the
path and puts the binding peak on its limit; every file format round-trips; check takes a
DenseTrajectory; bad input raises clamp's exceptions with the library's words."""

import json

import numpy as np
import pytest

import clamp
from clamp import errors

ROBOT = "planar-2link"
DT = 0.15
STATES = 11  # duration 1.5 s
AMPLITUDE = np.array([1.2, -0.7])
# Limits the solution breaks (its peak |q̇| is π/1.5·1.2 ≈ 2.51 rad/s, |q̈| ≈ 5.3 rad/s²).
VEL_LIMIT = np.array([1.0, 2.0])
ACC_LIMIT = np.array([3.0, 0.8])


def _solution():
    """A smooth rest-to-rest motion of 2 joints: q = A (1 - cos(π t / T)) / 2 on support states."""
    t = np.arange(STATES) * DT
    w = np.pi / t[-1]
    q = np.outer(1 - np.cos(w * t), AMPLITUDE) / 2
    qd = np.outer(w * np.sin(w * t), AMPLITUDE) / 2
    return clamp.Trajectory(q, qd, DT)


@pytest.fixture(scope="module")
def solution():
    return _solution()


@pytest.fixture(scope="module")
def limited():
    return clamp.Robot(ROBOT).with_limits(velocity=VEL_LIMIT, acceleration=ACC_LIMIT)


def hermite(traj, times):
    """The GP mean of `traj` at `times`, by hand: per interval the cubic Hermite through its two
    states; at a support state the interval that starts there (the last one at the end)."""
    q, qd, dt = traj.positions, traj.velocities, traj.delta_t
    i = np.minimum(np.floor(np.asarray(times) / dt).astype(int), len(q) - 2)
    s = ((times - i * dt) / dt)[:, None]
    q0, v0, q1, v1 = q[i], qd[i] * dt, q[i + 1], qd[i + 1] * dt
    pos = (2 * s**3 - 3 * s**2 + 1) * q0 + (s**3 - 2 * s**2 + s) * v0 \
        + (-2 * s**3 + 3 * s**2) * q1 + (s**3 - s**2) * v1
    vel = ((6 * s**2 - 6 * s) * q0 + (3 * s**2 - 4 * s + 1) * v0
           + (-6 * s**2 + 6 * s) * q1 + (3 * s**2 - 2 * s) * v1) / dt
    acc = ((12 * s - 6) * q0 + (6 * s - 4) * v0 + (-12 * s + 6) * q1 + (6 * s - 2) * v1) / dt**2
    return pos, vel, acc


def fine_peaks(traj, rate=2000.0):
    """Each joint's largest |q̇| and |q̈| among samples at `rate` Hz."""
    dense = traj.sample(rate)
    return np.abs(dense.velocities).max(0), np.abs(dense.accelerations).max(0)


def limits_args():
    return [
        "--max-velocity", ",".join(map(str, VEL_LIMIT)),
        "--max-acceleration", ",".join(map(str, ACC_LIMIT)),
    ]


def assert_same_samples(a, b, time_tol=0.0):
    np.testing.assert_allclose(a.times, b.times, rtol=0, atol=time_tol)
    for name in ("positions", "velocities", "accelerations"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


# ---- sampling ----


def test_sample_is_the_gp_mean(solution):
    dense = solution.sample(100)
    assert isinstance(dense, clamp.DenseTrajectory)
    assert len(dense) == 151 and dense.dof == 2 and dense.joint_names == []
    np.testing.assert_allclose(dense.times, np.arange(151) / 100, rtol=0, atol=1e-12)
    assert dense.rate == pytest.approx(100) and dense.duration == solution.duration == 1.5
    pos, vel, acc = hermite(solution, dense.times)
    np.testing.assert_allclose(dense.positions, pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dense.velocities, vel, rtol=0, atol=1e-11)
    np.testing.assert_allclose(dense.accelerations, acc, rtol=0, atol=1e-9)
    # At the support states (every 15th sample) the mean is the states themselves.
    np.testing.assert_allclose(dense.positions[::15], solution.positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dense.velocities[::15], solution.velocities, rtol=0, atol=1e-12)


def test_sample_ends_on_the_last_state(solution):
    # 7 Hz over 1.5 s: t = 0, 1/7, ..., 10/7, then the last state at 1.5 s.
    dense = solution.sample(7)
    expected = np.append(np.arange(11) / 7, 1.5)
    np.testing.assert_allclose(dense.times, expected, rtol=0, atol=1e-12)
    assert dense.rate == pytest.approx(7)
    np.testing.assert_allclose(dense.positions[-1], solution.positions[-1], rtol=0, atol=1e-12)


def test_sample_at(solution):
    times = np.array([0.0, 0.01, 0.149, 0.15, 0.7, 1.2345, 1.5])
    dense = solution.sample_at(times)
    np.testing.assert_array_equal(dense.times, times)
    assert dense.rate is None
    for got, want in zip((dense.positions, dense.velocities, dense.accelerations),
                         hermite(solution, times)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    same = solution.sample_at(solution.times)
    np.testing.assert_array_equal(same.positions, solution.positions)


def test_sample_equals_clamp_export(cli, solution, tmp_path):
    csv = tmp_path / "solution.csv"
    solution.save(csv)
    out = tmp_path / "dense.json"
    cli.run("export", csv, "--robot", ROBOT, "--rate", 50, "--export", out)
    exported = clamp.DenseTrajectory.load(out)
    assert_same_samples(exported, solution.sample(50))
    assert exported.joint_names == clamp.Robot(ROBOT).joint_names


def test_peaks_of_the_gp_mean(solution):
    peaks = solution.peaks()
    vel, acc = fine_peaks(solution)
    np.testing.assert_allclose(peaks["velocity"], vel, rtol=1e-6)
    np.testing.assert_allclose(peaks["acceleration"], acc, rtol=1e-3)
    assert np.all(acc <= peaks["acceleration"] * (1 + 1e-12))
    # |q̇| peaks mid-motion.
    assert np.all(np.abs(peaks["velocity_time"] - 0.75) <= DT)
    dense = solution.sample(50).peaks()
    assert set(dense) == {"velocity", "velocity_time", "acceleration", "acceleration_time"}
    assert np.all(dense["velocity"] <= peaks["velocity"] * (1 + 1e-12))


# ---- retiming ----


def test_limits(limited):
    robot = clamp.Robot(ROBOT)
    np.testing.assert_array_equal(limited.velocity_limits, VEL_LIMIT)
    np.testing.assert_array_equal(limited.acceleration_limits, ACC_LIMIT)
    assert robot.acceleration_limits is None  # the built-in arm has none
    both = robot.with_limits(velocity=2.5)
    np.testing.assert_array_equal(both.velocity_limits, [2.5, 2.5])
    assert both.acceleration_limits is None
    assert both.name == robot.name and both.joint_names == robot.joint_names


def test_retime_holds_the_binding_peak_on_its_limit(solution, limited):
    r = solution.retime(limited)
    assert isinstance(r, clamp.Retiming)
    assert r.factor > 1 and r.shortest_factor == r.factor
    assert r.duration_before == solution.duration
    assert r.duration == pytest.approx(r.factor * solution.duration, rel=1e-12)
    # The same path: positions kept, Δt scaled, velocities divided by the factor.
    t = r.trajectory
    np.testing.assert_array_equal(t.positions, solution.positions)
    assert t.delta_t == pytest.approx(DT * r.factor, rel=1e-12)
    np.testing.assert_allclose(t.velocities, solution.velocities / r.factor, rtol=1e-12)
    # Every peak within its limit, the binding one on it.
    vel, acc = fine_peaks(t)
    assert np.all(vel <= VEL_LIMIT * (1 + 1e-9)) and np.all(acc <= ACC_LIMIT * (1 + 1e-9))
    lim = r.limiting
    assert set(lim) == {"joint", "name", "kind", "peak", "limit", "time"}
    assert lim["name"] == limited.joint_names[lim["joint"]]
    peak = (vel if lim["kind"] == "velocity" else acc)[lim["joint"]]
    limit = (VEL_LIMIT if lim["kind"] == "velocity" else ACC_LIMIT)[lim["joint"]]
    assert lim["limit"] == limit
    # A 2 kHz sample misses the exact peak by little; the exact peaks put it on the limit.
    assert peak == pytest.approx(limit, rel=1e-3)
    assert t.peaks()[lim["kind"]][lim["joint"]] == pytest.approx(limit, rel=1e-12)
    # ... and the peak before retiming is the solution's.
    before = solution.peaks()[lim["kind"]][lim["joint"]]
    assert lim["peak"] == pytest.approx(before, rel=1e-12)


def test_retime_scaling_and_speedup(solution, limited):
    half = solution.retime(limited, velocity_scaling=0.5, acceleration_scaling=0.5)
    vel, acc = fine_peaks(half.trajectory)
    assert np.all(vel <= 0.5 * VEL_LIMIT * (1 + 1e-9)) and np.all(acc <= 0.5 * ACC_LIMIT * (1 + 1e-9))
    assert half.limiting["limit"] == pytest.approx(
        0.5 * (VEL_LIMIT if half.limiting["kind"] == "velocity" else ACC_LIMIT)[half.limiting["joint"]]
    )
    # Generous limits: kept as planned unless a speed-up is allowed.
    fast = clamp.Robot(ROBOT).with_limits(velocity=100.0, acceleration=1000.0)
    kept = solution.retime(fast)
    assert kept.factor == 1 and kept.shortest_factor < 1
    np.testing.assert_array_equal(kept.trajectory.velocities, solution.velocities)
    sped = solution.retime(fast, allow_speedup=True)
    assert sped.factor == sped.shortest_factor < 1 and sped.duration < solution.duration


def test_retime_equals_clamp_export(cli, solution, limited, tmp_path):
    csv = tmp_path / "solution.csv"
    solution.save(csv)
    out = tmp_path / "retimed.yaml"
    cli.run("export", csv, "--robot", ROBOT, *limits_args(), "--retime", "--rate", 100,
            "--export", out)
    exported = clamp.DenseTrajectory.load(out)
    ours = solution.retime(limited).trajectory.sample(100)
    # ROS messages hold times to the nanosecond.
    np.testing.assert_allclose(exported.times, ours.times, rtol=0, atol=1e-9)
    for name in ("positions", "velocities", "accelerations"):
        np.testing.assert_array_equal(getattr(exported, name), getattr(ours, name), err_msg=name)


# ---- formats ----


@pytest.mark.parametrize(
    "file, fmt, time_tol",
    [("d.csv", None, 0), ("d.json", None, 0), ("d.yaml", None, 1e-9), ("d.yml", "ros-yaml", 1e-9),
     ("ros.json", "ros-json", 1e-9)],
)
def test_formats_round_trip(solution, tmp_path, file, fmt, time_tol):
    dense = solution.sample(30).with_joint_names(["shoulder", "elbow"])
    path = tmp_path / file
    dense.save(path, format=fmt)
    back = clamp.DenseTrajectory.load(path)
    assert_same_samples(back, dense, time_tol)
    assert back.joint_names == ([] if file.endswith(".csv") else ["shoulder", "elbow"])
    name = fmt or {"csv": "csv", "json": "json", "yaml": "ros-yaml"}[file.rsplit(".", 1)[1]]
    text = dense.to_string(name)
    assert path.read_text() == text
    assert_same_samples(clamp.DenseTrajectory.from_string(text, name), dense, time_tol)


def test_joint_names_given_when_saving(solution, tmp_path):
    dense = solution.sample(10)
    path = tmp_path / "named.json"
    dense.save(path, joint_names=["a", "b"])
    assert clamp.DenseTrajectory.load(path).joint_names == ["a", "b"]
    assert json.loads(path.read_text())["joint_names"] == ["a", "b"]
    ros = json.loads(dense.to_string("ros-json", joint_names=["a", "b"]))
    assert ros["joint_names"] == ["a", "b"] and len(ros["points"]) == len(dense)


def test_constructor_round_trips(solution):
    d = solution.sample(20)
    again = clamp.DenseTrajectory(d.times, d.positions, d.velocities, d.accelerations,
                                  joint_names=["a", "b"])
    assert_same_samples(again, d)
    assert again.joint_names == ["a", "b"] and again.rate == d.rate


def test_yaml_loads_with_pyyaml(solution):
    yaml = pytest.importorskip("yaml")
    times = np.array([0.0, 1e-5, 0.5])
    q = np.array([[1e-5, 2.0], [-3.5e-7, 1e20], [0.0, -1.0]])
    dense = clamp.DenseTrajectory(times, q, q * 2, q * 3, joint_names=["a", "b"])
    msg = yaml.safe_load(dense.to_string("ros-yaml"))
    assert msg["joint_names"] == ["a", "b"]
    for k, point in enumerate(msg["points"]):
        for key, want in (("positions", q[k]), ("velocities", 2 * q[k]), ("accelerations", 3 * q[k])):
            assert all(isinstance(v, float) for v in point[key]), (key, point[key])
            assert point[key] == list(want)
        stamp = point["time_from_start"]
        assert stamp["sec"] + stamp["nanosec"] * 1e-9 == pytest.approx(times[k], abs=1e-9)


# ---- check ----


def test_check_passes_the_retimed_and_fails_the_solution(solution, limited):
    before = clamp.check(limited, solution.sample(100))
    assert before["dense"] is True and before["verdict"] == "fail"
    assert before["limit_violations"]
    after = clamp.check(limited, solution.retime(limited).trajectory.sample(100))
    assert after["dense"] is True and after["verdict"] == "pass", after["reasons"]
    assert not after["limit_violations"]
    assert after["support_states"] == len(solution.retime(limited).trajectory.sample(100))


def test_check_of_dense_equals_clamp_check(cli, solution, limited, tmp_path):
    dense = solution.retime(limited, velocity_scaling=0.9).trajectory.sample(100)
    path = tmp_path / "retimed.json"
    dense.save(path, joint_names=limited.joint_names)
    expected = cli.json("check", path, "--robot", ROBOT, *limits_args())
    assert clamp.check(limited, dense) == expected
    assert clamp.check(limited, path) == expected  # the file, told apart as the CLI does
    bad = tmp_path / "solution.csv"
    solution.sample(100).save(bad)  # a dense CSV (qdd columns) is dense too
    # A failed check is the CLI's exit status 3, with the report on stdout.
    failed = cli.run("check", bad, "--robot", ROBOT, *limits_args(), "--json", check=False)
    assert failed.returncode == 3
    assert clamp.check(limited, bad) == json.loads(failed.stdout)


# ---- animation and viewer ----


def test_animate_and_view(solution, tmp_path):
    dense = solution.sample(20)
    gif = tmp_path / "motion.gif"
    summary = dense.animate(ROBOT, gif, dataset="OneObstacleDataset", fps=10, width=128, height=96)
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert summary["format"] == "gif" and summary["frames"] == 16  # 1.5 s at 10 fps, and the end
    assert (summary["width"], summary["height"]) == (128, 96)
    assert summary["duration"] == pytest.approx(1.5)
    page = tmp_path / "motion.html"
    viewed = dense.view(clamp.Robot(ROBOT), page, title="two links")
    text = page.read_text()
    assert "<html" in text.lower() and "two links" in text
    assert viewed["frames"] == len(dense) and viewed["bytes"] == len(text.encode())


# ---- errors ----


def test_bad_input(solution, limited, tmp_path):
    with pytest.raises(errors.TrajectoryError, match="the rate must be finite and > 0 Hz, got 0"):
        solution.sample(0)
    with pytest.raises(errors.TrajectoryError, match="more than the 1000000 a dense trajectory may have"):
        solution.sample(1e9)
    with pytest.raises(errors.TrajectoryError, match=r"sample time 2 is outside the trajectory's \[0, 1.5\] s"):
        solution.sample_at([0.0, 2.0])
    with pytest.raises(errors.TrajectoryError, match="no joint has a finite velocity or acceleration limit"):
        solution.retime(clamp.Robot(ROBOT))
    with pytest.raises(errors.TrajectoryError, match=r"velocity_scaling is 0; it must be in \(0, 1\]"):
        solution.retime(limited, velocity_scaling=0)
    with pytest.raises(errors.InvalidInputError, match="the trajectory has 2 joints, robot .* has 7"):
        solution.retime("wam")
    with pytest.raises(errors.InvalidInputError, match="velocity has 3 values; give one for every joint or 2"):
        clamp.Robot(ROBOT).with_limits(velocity=[1, 2, 3])
    with pytest.raises(errors.InvalidInputError, match="acceleration: -1 is not a limit; every value must be > 0"):
        clamp.Robot(ROBOT).with_limits(acceleration=-1)
    dense = solution.sample(10)
    with pytest.raises(errors.TrajectoryError, match="unknown trajectory format"):
        dense.save(tmp_path / "d.txt")
    with pytest.raises(errors.InvalidInputError, match=r'format="xml": expected one of csv, json, ros-yaml, ros-json'):
        dense.save(tmp_path / "d.csv", format="xml")
    with pytest.raises(errors.InvalidInputError, match="give joint_names="):
        dense.save(tmp_path / "d.json")
    with pytest.raises(errors.InvalidInputError, match="joint_names has 1 name"):
        dense.to_string("json", joint_names=["a"])
    with pytest.raises(errors.InvalidInputError, match="the success score"):
        clamp.check(limited, dense, skill="no-such-skill.json")
    with pytest.raises(errors.TrajectoryError, match=r"times must increase: t\[2\] = 0.1 after t\[1\] = 0.2"):
        clamp.DenseTrajectory([0, 0.2, 0.1], np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(errors.InvalidInputError, match=r"accelerations has shape \(2, 2\), expected \(3, 2\)"):
        clamp.DenseTrajectory([0, 0.1, 0.2], np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(errors.TrajectoryError, match="missing.json"):
        clamp.DenseTrajectory.load(tmp_path / "missing.json")
    with pytest.raises(errors.TrajectoryError):
        clamp.DenseTrajectory.from_string("not a trajectory", "json")
    with pytest.raises(errors.PlotError, match=r"d\.png: unknown extension"):
        dense.animate(ROBOT, tmp_path / "d.png")
    with pytest.raises(errors.PlotError, match=r"d\.gif: unknown extension"):
        dense.view(ROBOT, tmp_path / "d.gif")
    with pytest.raises(errors.InvalidInputError, match="the trajectory has 2 joints, robot .* has 7"):
        dense.view("wam", tmp_path / "d.html")
    with pytest.raises(errors.InvalidInputError, match="scene= or dataset=, not both"):
        dense.view(ROBOT, tmp_path / "d.html", scene="s.json", dataset="OneObstacleDataset")
