"""Learning from demonstrations from Python (`clamp.learn`, `Skill`, `Demonstration`): the same
skill, to the byte, as `clamp learn` writes, and a skill whose arrays agree with its file."""

import json

import numpy as np
import pytest

import clamp

README_FLAGS = ("--align", "none", "--dt", "0.16")


@pytest.fixture(scope="module")
def cli_skill_file(cli, data, tmp_path_factory):
    """The README's skill as `clamp learn --out` writes it, and what `--json` printed."""
    out = tmp_path_factory.mktemp("cli") / "box_closing.skill.json"
    printed = cli.json("learn", data / "box_closing", *README_FLAGS, "--out", out)
    return out, printed


def test_skill_file_is_the_clis_to_the_byte(box_closing_skill, cli_skill_file, tmp_path):
    out, _ = cli_skill_file
    mine = tmp_path / "py.skill.json"
    box_closing_skill.save(mine)
    assert mine.read_bytes() == out.read_bytes()
    assert box_closing_skill.to_json() + "\n" == out.read_text()


def test_summary_is_learn_json_and_prior_json(box_closing_skill, cli_skill_file, cli):
    out, printed = cli_skill_file
    summary = box_closing_skill.summary()
    assert summary == printed["skill"]
    assert summary == cli.json("prior", out)
    assert summary["demonstrations"] == 6 and summary["coupling"] == "per-axis"


def test_getters_are_the_files_values(box_closing_skill, cli_skill_file):
    out, _ = cli_skill_file
    f = json.loads(out.read_text())
    s = box_closing_skill
    k = f["dims"]
    n = f["num_intervals"]
    assert (s.dims, s.num_intervals, s.num_states, s.num_demos) == (k, n, n + 1, f["num_demos"])
    assert s.delta_t == f["delta_t"] and s.lambda_ == f["lambda"] and s.coupling == f["coupling"]
    assert s.duration == pytest.approx(n * f["delta_t"], rel=1e-15)
    np.testing.assert_array_equal(s.times, np.arange(n + 1) * f["delta_t"])
    np.testing.assert_array_equal(s.initial_mean, f["initial_mean"])
    np.testing.assert_array_equal(s.initial_covariance, f["initial_covariance"])
    np.testing.assert_array_equal(s.transitions, [iv["phi"] for iv in f["intervals"]])
    np.testing.assert_array_equal(s.biases, [iv["u"] for iv in f["intervals"]])
    np.testing.assert_array_equal(s.noise_covariances, [iv["q"] for iv in f["intervals"]])
    np.testing.assert_array_equal(
        s.demonstrations.states, [d["states"] for d in f["demonstrations"]]
    )
    assert s.demonstrations.names == [d["name"] for d in f["demonstrations"]]
    assert s.demo_scores == f["demo_scores"]
    assert s.warnings == f["warnings"]


def test_mean_and_covariances_follow_the_sde(box_closing_skill):
    """μ_{i+1} = Φ_i μ_i + u_i and P_{i+1} = Φ_i P_i Φ_iᵀ + Q_i from the file's parameters; the
    marginal covariances are the diagonal blocks of the precision's inverse."""
    s = box_closing_skill
    phi, u, q = s.transitions, s.biases, s.noise_covariances
    mean = [s.initial_mean]
    cov = [s.initial_covariance]
    for i in range(s.num_intervals):
        mean.append(phi[i] @ mean[-1] + u[i])
        cov.append(phi[i] @ cov[-1] @ phi[i].T + q[i])
    np.testing.assert_allclose(s.mean, mean, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(s.mean_positions, s.mean[:, : s.dims])
    marginals = s.marginal_covariances()
    assert marginals.shape == (s.num_states, 2 * s.dims, 2 * s.dims)
    scale = np.abs(cov).max()
    np.testing.assert_allclose(marginals, cov, rtol=1e-6, atol=1e-9 * scale)
    d = 2 * s.dims
    precision = s.precision()
    assert precision.shape == (d * s.num_states, d * s.num_states)
    np.testing.assert_allclose(precision, precision.T, atol=1e-9 * np.abs(precision).max())
    # The precision's inverse is the joint covariance: a few of its diagonal blocks. The
    # precision of the box-closing skill is ill-conditioned (noise covariances near 1e-10), so
    # a dense inverse agrees only to a few digits.
    joint = np.linalg.inv(precision)
    for i in (0, s.num_states // 2, s.num_states - 1):
        block = joint[i * d : (i + 1) * d, i * d : (i + 1) * d]
        np.testing.assert_allclose(block, marginals[i], rtol=1e-3, atol=1e-6 * scale)


def test_samples_shapes_determinism_and_statistics(box_closing_skill):
    s = box_closing_skill
    draws = s.sample(3, seed=7)
    assert draws.shape == (3, s.num_states, 2 * s.dims)
    np.testing.assert_array_equal(draws, s.sample(3, seed=7))
    assert not np.array_equal(draws, s.sample(3, seed=8))
    # Draws come from one stream: the first of three is the one draw of the same seed.
    np.testing.assert_array_equal(draws[0], s.sample(1, seed=7)[0])
    assert s.sample(0).shape == (0, s.num_states, 2 * s.dims)
    # Many draws: their mean is the prior mean, within five standard errors per coordinate.
    many = s.sample(2000, seed=3)
    sd = np.sqrt(np.einsum("ijj->ij", s.marginal_covariances()))
    error = np.abs(many.mean(axis=0) - s.mean) / (sd / np.sqrt(len(many)))
    assert error.max() < 5.0


def test_samples_are_the_ones_clamp_prior_draws(box_closing_skill, cli_skill_file, cli, tmp_path):
    """`clamp prior` cannot print its samples, but it draws them into its figure: the SVGs of
    the same samples and seed are the same file, and another seed's is not."""
    out, _ = cli_skill_file
    theirs = tmp_path / "cli.svg"
    cli.run("prior", out, "--plot", theirs, "--samples", 2, "--seed", 5)
    mine = tmp_path / "py.svg"
    box_closing_skill.plot(mine, samples=2, seed=5)
    assert mine.read_bytes() == theirs.read_bytes()
    other = tmp_path / "other.svg"
    box_closing_skill.plot(other, samples=2, seed=6)
    assert other.read_bytes() != theirs.read_bytes()


def test_log_likelihood_of_the_demonstrations_is_demo_scores(box_closing_skill):
    s = box_closing_skill
    for states, score in zip(s.demonstrations.states, s.demo_scores):
        assert s.log_likelihood(states) == pytest.approx(score["log_likelihood"], rel=1e-12)
    # The motion's score leaves out the first state's term: it differs, and is finite.
    first = s.demonstrations.states[0]
    assert np.isfinite(s.transition_log_likelihood(first))
    assert s.transition_log_likelihood(first) != s.log_likelihood(first)
    # A trajectory far from the demonstrations is much less likely.
    assert s.log_likelihood(first + 0.1) < s.log_likelihood(first) - 100


def test_save_load_and_json_round_trip(box_closing_skill, tmp_path):
    path = tmp_path / "skill.json"
    box_closing_skill.save(path)
    loaded = clamp.Skill.load(path)
    assert loaded.to_json() == box_closing_skill.to_json()
    again = clamp.Skill.from_json(box_closing_skill.to_json())
    np.testing.assert_array_equal(again.mean, box_closing_skill.mean)
    assert again.summary() == box_closing_skill.summary()
    # Also through str paths.
    loaded_str = clamp.Skill.load(str(path))
    assert loaded_str.to_json() == box_closing_skill.to_json()


def _curves(m=4, t=30, k=2):
    """M smooth, distinct demonstrations of T samples in k dimensions, deterministic."""
    s = np.linspace(0.0, 1.0, t)
    demos = []
    for d in range(m):
        cols = [np.sin(np.pi * s * (1 + 0.1 * d) + j) * (0.3 + 0.02 * d) + 0.05 * j for j in range(k)]
        demos.append(np.stack(cols, axis=1))
    return np.array(demos)


def _write_csv(path, times, positions, velocities=None):
    k = positions.shape[1]
    names = ["px", "py", "pz"][:k]
    header = ["t", *names] + ([f"v{n[1]}" for n in names] if velocities is not None else [])
    lines = [",".join(header)]
    for j, t in enumerate(times):
        row = [t, *positions[j]] + (list(velocities[j]) if velocities is not None else [])
        lines.append(",".join(repr(float(v)) for v in row))
    path.write_text("\n".join(lines) + "\n")


def test_arrays_learn_what_the_same_csv_files_learn(tmp_path, cli):
    positions = _curves()
    dt = 0.1
    folder = tmp_path / "demos"
    folder.mkdir()
    for d, p in enumerate(positions):
        _write_csv(folder / f"demo_{d}.csv", [j * dt for j in range(len(p))], p)
    from_arrays = clamp.learn(positions, dt=dt, align="none")
    from_files = clamp.learn(folder, align="none")
    # Only the names differ ("demo 0" against the file names): compare the numbers.
    np.testing.assert_array_equal(from_arrays.mean, from_files.mean)
    np.testing.assert_array_equal(from_arrays.transitions, from_files.transitions)
    np.testing.assert_array_equal(from_arrays.noise_covariances, from_files.noise_covariances)
    np.testing.assert_array_equal(
        from_arrays.demonstrations.states, from_files.demonstrations.states
    )
    assert from_arrays.demonstrations.names == ["demo 0", "demo 1", "demo 2", "demo 3"]
    # The files learned by the CLI and by the package are the same file.
    out = tmp_path / "cli.json"
    cli.run("learn", folder, "--align", "none", "--out", out)
    assert from_files.to_json() + "\n" == out.read_text()
    # dtw (the default) on the same inputs: also the same.
    np.testing.assert_array_equal(
        clamp.learn(positions, dt=dt).mean, clamp.learn(folder).mean
    )


def test_demonstration_objects_from_arrays():
    positions = _curves(m=1)[0]
    times = np.arange(len(positions)) * 0.05
    demo = clamp.Demonstration(positions, times=times, name="mine")
    assert demo.name == "mine" and demo.dims == 2 and demo.num_samples == len(positions)
    assert len(demo) == len(positions) and demo.velocities is None
    np.testing.assert_array_equal(demo.positions, positions)
    np.testing.assert_array_equal(demo.times, times)
    assert demo.duration == pytest.approx(times[-1])
    by_dt = clamp.Demonstration(positions, dt=0.05)
    np.testing.assert_array_equal(by_dt.times, np.arange(len(positions)) * 0.05)
    velocities = np.gradient(positions, 0.05, axis=0)
    with_v = clamp.Demonstration(positions, dt=0.05, velocities=velocities)
    np.testing.assert_array_equal(with_v.velocities, velocities)
    # Lists are arrays too.
    assert clamp.Demonstration(positions.tolist(), dt=0.05).num_samples == len(positions)


def test_demonstrations_from_a_stack_with_times_and_velocities(tmp_path):
    positions = _curves(m=3, t=25)
    shared = np.arange(25) * 0.1
    demos = clamp.demonstrations(positions, times=shared)
    assert [d.name for d in demos] == ["demo 0", "demo 1", "demo 2"]
    for d, p in zip(demos, positions):
        np.testing.assert_array_equal(d.positions, p)
        np.testing.assert_array_equal(d.times, shared)
    per_demo = np.array([shared * (1 + 0.1 * m) for m in range(3)])
    demos = clamp.demonstrations(positions, times=per_demo, names=["a", "b", "c"])
    assert [d.name for d in demos] == ["a", "b", "c"]
    np.testing.assert_array_equal(demos[2].times, per_demo[2])

    # Recorded velocities are used: learning with them equals learning the CSV files that hold
    # them, and differs from learning without them (velocities from splines).
    velocities = np.array([np.gradient(p, 0.1, axis=0) * 1.5 for p in positions])
    with_v = clamp.demonstrations(positions, dt=0.1, velocities=velocities)
    np.testing.assert_array_equal(with_v[1].velocities, velocities[1])
    folder = tmp_path / "with_v"
    folder.mkdir()
    for m in range(3):
        _write_csv(folder / f"d{m}.csv", [j * 0.1 for j in range(25)], positions[m], velocities[m])
    learned = clamp.learn(with_v, align="none")
    np.testing.assert_array_equal(learned.mean, clamp.learn(folder, align="none").mean)
    without = clamp.learn(positions, dt=0.1, align="none")
    assert not np.allclose(learned.mean, without.mean)


def test_load_demonstrations_and_prepare(data):
    demos = clamp.load_demonstrations(data / "box_closing")
    assert len(demos) == 6 and all(d.dims == 3 for d in demos)
    assert demos[0].name.endswith("demo_01.csv") and demos[0].velocities is not None
    prepared = clamp.prepare(demos, align="none", dt=None)
    assert prepared.num_demos == 6 and prepared.dims == 3
    assert prepared.states.shape == (6, prepared.num_states, 6)
    # Learning the prepared set is learning the demonstrations.
    skill = clamp.learn(prepared)
    assert skill.to_json() == clamp.learn(demos, align="none").to_json()
    # A TrainingSet from its own states is the same set; only how it was aligned is not known.
    again = clamp.TrainingSet(prepared.states, prepared.delta_t, names=prepared.names)

    def without_alignment(learned):
        contents = json.loads(learned.to_json())
        contents["learning"].pop("alignment", None)
        return contents

    assert "alignment" not in json.loads(clamp.learn(again).to_json())["learning"]
    assert without_alignment(clamp.learn(again)) == without_alignment(skill)
    # --states resamples.
    assert clamp.prepare(demos, align="none", states=40).num_states == 40


def test_learning_settings_are_the_clis(data, cli, tmp_path):
    out = tmp_path / "full.json"
    cli.run(
        "learn", data / "box_closing", *README_FLAGS, "--coupling", "full", "--lambda", "1e-6",
        "--variance-floor", "0", "--no-leave-one-out", "--out", out,
    )
    skill = clamp.learn(
        data / "box_closing", align="none", dt=0.16, coupling="full", lambda_=1e-6,
        variance_floor=0.0, leave_one_out=False,
    )
    assert skill.to_json() + "\n" == out.read_text()
    assert skill.coupling == "full" and skill.lambda_ == 1e-6
    assert np.isnan(skill.leave_one_out).all()


def test_auto_is_learn_auto(data, cli, tmp_path):
    out = tmp_path / "auto.json"
    printed = cli.json("learn", data / "box_closing", *README_FLAGS, "--auto", "--out", out)
    skill = clamp.learn(data / "box_closing", align="none", dt=0.16, auto=True)
    assert skill.to_json() + "\n" == out.read_text()
    assert skill.lambda_ == printed["auto"]["best"]["lambda"]
    assert skill.coupling == printed["auto"]["best"]["coupling"]


def test_update_adds_demonstrations_as_learning_from_all_does(data, cli, tmp_path):
    demos = sorted((data / "box_closing").glob("demo_*.csv"))
    first = clamp.learn(demos[:3], align="none", dt=0.16)
    updated = first.update(demos[3:], dt=0.16)
    batch = clamp.learn(demos, align="none", dt=0.16)
    assert (first.num_demos, updated.num_demos) == (3, 6)
    for got, want in [
        (updated.transitions, batch.transitions),
        (updated.noise_covariances, batch.noise_covariances),
        (updated.biases, batch.biases),
        (updated.initial_covariance, batch.initial_covariance),
    ]:
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())
    # The same skill as `clamp learn --update` writes.
    first.save(tmp_path / "3.json")
    out = tmp_path / "6.json"
    cli.run("learn", "--update", tmp_path / "3.json", *demos[3:], "--dt", "0.16", "--out", out)
    assert updated.to_json() + "\n" == out.read_text()
    with pytest.raises(clamp.ClampError, match="weights"):
        first.update(demos[3:], dt=0.16, weights=np.ones((2, first.num_intervals)))
    with pytest.raises(clamp.ClampError, match="version-1 skill file"):
        clamp.Skill.load(data.parent / "tests" / "fixtures" / "small.skill.json").update(demos[3:])


def test_demo_scenes_weigh_samples_near_obstacles_as_clamp_learn_does(tmp_path, cli):
    positions = _curves(m=6)
    dt = 0.1
    # A disc on the first demonstrations' start, far from the others.
    scene = tmp_path / "disc.json"
    x, y = positions[0, 0]
    scene.write_text(json.dumps({"spheres": [{"center": [float(x), float(y)], "radius": 0.02}]}))
    plain = clamp.learn(positions, dt=dt, align="none")
    weighted = clamp.learn(positions, dt=dt, align="none", demo_scenes=scene)
    assert not np.allclose(plain.mean, weighted.mean)
    assert any(w.startswith("obstacle-weighted learning") for w in weighted.summary()["warnings"])
    # One scene per demonstration, all the same, is the shared scene; ε and σ are passed on.
    per_demo = clamp.learn(positions, dt=dt, align="none", demo_scenes=[scene] * 6)
    np.testing.assert_array_equal(per_demo.mean, weighted.mean)
    narrow = clamp.learn(
        positions, dt=dt, align="none", demo_scenes=scene, obstacle_epsilon=0.05, obstacle_sigma=0.01
    )
    assert not np.allclose(narrow.mean, weighted.mean)
    # The same skill as the command line's.
    folder = tmp_path / "demos"
    folder.mkdir()
    for d, p in enumerate(positions):
        _write_csv(folder / f"demo_{d}.csv", [j * dt for j in range(len(p))], p)
    out = tmp_path / "cli.json"
    cli.run("learn", folder, "--align", "none", "--demo-scene", scene, "--out", out)
    np.testing.assert_allclose(clamp.Skill.load(out).mean, weighted.mean, rtol=0, atol=1e-12)
    # Bad input is refused by name.
    with pytest.raises(clamp.errors.SkillError, match=r"2 scene\(s\): expected one per demonstration \(6\)"):
        clamp.learn(positions, dt=dt, align="none", demo_scenes=[scene, scene])
    with pytest.raises(clamp.errors.InvalidInputError, match="give demo_scenes"):
        clamp.learn(positions, dt=dt, align="none", obstacle_epsilon=0.1)
