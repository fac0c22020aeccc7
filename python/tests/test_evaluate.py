"""`clamp.evaluate` is `clamp evaluate --json` (same keys, same numbers) and `clamp.demo` is
`clamp demo`: the same summary and files."""

import json

import numpy as np
import pytest

import clamp
from clamp import errors

README_FLAGS = ("--align", "none", "--dt", "0.16")
README = dict(align="none", dt=0.16)


@pytest.fixture(scope="module")
def default_evaluation(cli, data):
    return cli.json("evaluate", data / "box_closing", *README_FLAGS)


def test_evaluate_is_the_clis_json(data, default_evaluation):
    result = clamp.evaluate(data / "box_closing", **README)
    assert result == default_evaluation
    assert set(result) == {"robot", "goal", "promp_basis", "evaluations", "default", "best"}
    assert result["robot"] == "point3d" and result["goal"] is False
    (only,) = result["evaluations"]
    folds = only["evaluation"]["folds"]
    assert len(folds) == 6
    for fold in folds:
        for method in ("clamp", "mean", "promp"):
            assert fold[method]["mean_position_error"] > 0
    # 3-D demonstrations: no swept area.
    assert "swept_area" not in folds[0]["clamp"]


def test_loo_and_defaults_change_nothing(data, default_evaluation):
    assert clamp.evaluate(data / "box_closing", loo=True, **README) == default_evaluation
    assert (
        clamp.evaluate(data / "box_closing", robot="point3d", basis=30, **README)
        == default_evaluation
    )
    assert (
        clamp.evaluate(data / "box_closing", robot=clamp.Robot("point3d"), **README)
        == default_evaluation
    )


def test_goal_basis_and_learning_flags(data, cli, default_evaluation):
    flags = ("--goal", "--basis", "12", "--lambda", "1e-6", "--coupling", "full")
    theirs = cli.json("evaluate", data / "box_closing", *README_FLAGS, *flags)
    mine = clamp.evaluate(
        data / "box_closing", goal=True, basis=12, lambda_=1e-6, coupling="full", **README
    )
    assert mine == theirs
    assert mine["goal"] is True and mine["promp_basis"] == 12
    assert mine["best"] == {"lambda": 1e-6, "coupling": "full", "states": None}
    assert mine != default_evaluation


def test_grid_as_dict_and_as_strings_is_the_clis(data, cli):
    axes = ["lambda=1e-10,1e-3", "coupling=per-axis,full", "states=20,30"]
    theirs = cli.json(
        "evaluate", data / "box_closing", *README_FLAGS, *[a for x in axes for a in ("--grid", x)]
    )
    as_strings = clamp.evaluate(data / "box_closing", grid=axes, **README)
    as_dict = clamp.evaluate(
        data / "box_closing",
        grid={"lambda": [1e-10, 1e-3], "coupling": ["per-axis", "full"], "states": [20, 30]},
        **README,
    )
    assert as_strings == theirs
    assert as_dict == theirs
    # The 8 combinations and the default (lambda 1e-10, per-axis, no --states), always searched.
    assert len(theirs["evaluations"]) == 9
    default = {"lambda": 1e-10, "coupling": "per-axis", "states": None}
    assert theirs["default"] == default
    error = {
        json.dumps(e["settings"], sort_keys=True): e["evaluation"]["clamp"]["mean_position_error"]
        for e in theirs["evaluations"]
    }
    key = lambda c: json.dumps(c, sort_keys=True)  # noqa: E731
    # The default stays unless another setting is clearly (at least 5 %) better.
    assert theirs["best"] == default or error[key(theirs["best"])] <= 0.95 * error[key(default)]
    # One value alone is a one-value axis; numpy numbers are numbers.
    single = clamp.evaluate(data / "box_closing", grid={"lambda": np.float64(1e-3)}, **README)
    assert [e["settings"]["lambda"] for e in single["evaluations"]] == [1e-10, 1e-3]


def test_nested_is_the_clis(data, cli):
    flags = ("--states", "12", "--grid", "lambda=1e-10,1e-3")
    theirs = cli.json("evaluate", data / "box_closing", "--nested", *flags)
    mine = clamp.evaluate(data / "box_closing", states=12, grid=["lambda=1e-10,1e-3"], nested=True)
    assert mine == theirs
    assert set(mine) == {
        "default",
        "candidates",
        "margin",
        "folds",
        "auto_mean",
        "default_mean",
        "relative_difference",
    }
    assert len(mine["folds"]) == 6 and mine["margin"] == 0.05
    assert {f["chosen"]["lambda"] for f in mine["folds"]} <= {1e-10, 1e-3}


def _curves_2d(m=4, t=30):
    s = np.linspace(0.0, 1.0, t)
    return np.array(
        [
            np.stack(
                [s * (1 + 0.05 * d), 0.2 * np.sin(np.pi * s) * (1 + 0.1 * d) + 0.01 * d], axis=1
            )
            for d in range(m)
        ]
    )


def test_arrays_evaluate_as_csv_files(tmp_path, cli):
    """2-D demonstrations from arrays: the point2d robot, the swept area, and the numbers of the
    same demonstrations in CSV files."""
    positions = _curves_2d()
    folder = tmp_path / "demos"
    folder.mkdir()
    for d, p in enumerate(positions):
        lines = ["t,px,py"] + [
            f"{repr(j * 0.1)},{repr(float(p[j, 0]))},{repr(float(p[j, 1]))}" for j in range(len(p))
        ]
        (folder / f"demo {d}.csv").write_text("\n".join(lines) + "\n")
    theirs = cli.json("evaluate", folder, "--align", "none")
    mine = clamp.evaluate(positions, dt=0.1, align="none")
    assert mine["robot"] == "point2d"
    # The names differ (file paths against "demo 0"): compare all but the names.
    for fold in theirs["evaluations"][0]["evaluation"]["folds"]:
        fold["held_out"] = fold["held_out"].rsplit("/", 1)[-1].removesuffix(".csv")
    assert mine == theirs
    assert "swept_area" in mine["evaluations"][0]["evaluation"]["clamp"]
    # Demonstration objects are the same input.
    demos = clamp.demonstrations(positions, dt=0.1)
    assert clamp.evaluate(demos, align="none") == mine


def test_evaluate_on_an_arm_is_the_clis(cli, tmp_path):
    """--robot with --seed-conf: the reproduction runs on a planar arm's end effector."""
    positions = _curves_2d(m=3, t=12) * 0.5 + np.array([0.6, 0.3])
    folder = tmp_path / "arm"
    folder.mkdir()
    for d, p in enumerate(positions):
        lines = ["t,px,py"] + [
            f"{repr(j * 0.2)},{repr(float(p[j, 0]))},{repr(float(p[j, 1]))}" for j in range(len(p))
        ]
        (folder / f"d{d}.csv").write_text("\n".join(lines) + "\n")
    theirs = cli.json(
        "evaluate", folder, "--align", "none", "--robot", "planar-2link", "--seed-conf", "0.3,0.6"
    )
    mine = clamp.evaluate(folder, align="none", robot="planar-2link", seed_conf=[0.3, 0.6])
    assert mine == theirs and mine["robot"] == "planar-2link"


def test_evaluate_refusals(data):
    with pytest.raises(errors.EvaluationError, match="at least 3 demonstrations"):
        clamp.evaluate(_curves_2d(m=2), dt=0.1)
    with pytest.raises(errors.EvaluationError, match="basis functions, got 1"):
        clamp.evaluate(data / "box_closing", basis=1, **README)
    with pytest.raises(errors.EvaluationError, match="3-D but robot point2d works in 2-D"):
        clamp.evaluate(data / "box_closing", robot="point2d", **README)
    with pytest.raises(errors.EvaluationError, match="the point robots are 2-D or 3-D"):
        clamp.evaluate(np.zeros((3, 10, 4)) + np.arange(10)[None, :, None], dt=0.1)
    with pytest.raises(errors.InvalidInputError, match=r"seed_conf has shape \(3,\), expected \(2,\)"):
        clamp.evaluate(_curves_2d(), dt=0.1, robot="planar-2link", seed_conf=[0.1, 0.2, 0.3])
    with pytest.raises(errors.InvalidInputError, match=r'--grid lambda: "-1" is not a finite number'):
        clamp.evaluate(data / "box_closing", grid={"lambda": [-1]}, **README)
    with pytest.raises(errors.InvalidInputError, match='--grid coupling: "diagonal" is not'):
        clamp.evaluate(data / "box_closing", grid=["coupling=diagonal"], **README)
    with pytest.raises(errors.InvalidInputError, match='--grid states: "1" is not a count'):
        clamp.evaluate(data / "box_closing", grid={"states": [1]}, **README)
    with pytest.raises(errors.InvalidInputError, match='--grid "gamma": unknown setting'):
        clamp.evaluate(data / "box_closing", grid={"gamma": [1]}, **README)
    with pytest.raises(errors.InvalidInputError, match="expected KEY=V1,V2"):
        clamp.evaluate(data / "box_closing", grid=["lambda"], **README)
    with pytest.raises(errors.InvalidInputError, match="grid must be a dict"):
        clamp.evaluate(data / "box_closing", grid="lambda=1", **README)
    with pytest.raises(errors.InvalidInputError, match="has no values"):
        clamp.evaluate(data / "box_closing", grid={"lambda": []}, **README)
    with pytest.raises(errors.InvalidInputError, match="dt must be finite and > 0"):
        clamp.evaluate(data / "box_closing", dt=0.0)
    with pytest.raises(errors.InvalidInputError, match="not a TrainingSet"):
        clamp.evaluate(clamp.prepare(data / "box_closing", **README))
    with pytest.raises(errors.InvalidInputError, match="coupling="):
        clamp.evaluate(data / "box_closing", coupling="diagonal", **README)


@pytest.fixture(scope="module")
def demo_runs(cli, tmp_path_factory):
    """`clamp demo --json` and `clamp.demo`, each into its own folder."""
    theirs_dir = tmp_path_factory.mktemp("demo_cli")
    theirs = cli.json("demo", "--out", theirs_dir)
    mine_dir = tmp_path_factory.mktemp("demo_py")
    mine = clamp.demo(mine_dir)
    return (theirs_dir, theirs), (mine_dir, mine)


def _without_timings_and_folder(summary, folder):
    text = json.dumps(summary).replace(str(folder), "OUT")
    out = json.loads(text)
    for scene in out["scenes"]:
        assert scene.pop("solve_ms") > 0
    return out


def test_demo_is_clamp_demo(demo_runs):
    (theirs_dir, theirs), (mine_dir, mine) = demo_runs
    assert _without_timings_and_folder(mine, mine_dir) == _without_timings_and_folder(
        theirs, theirs_dir
    )
    assert mine == json.loads((mine_dir / "summary.json").read_text())
    assert mine["all_as_expected"] is True
    assert [s["scene"] for s in mine["scenes"]] == ["free", "obstacle", "blocked"]
    assert [s["verdict"] for s in mine["scenes"]] == ["pass", "pass", "fail"]
    assert mine["backend"] == "rust" and mine["solver"] == "corrected"


def test_demo_writes_the_clis_files(demo_runs):
    (theirs_dir, _), (mine_dir, mine) = demo_runs
    names = sorted(p.name for p in theirs_dir.iterdir())
    assert sorted(p.name for p in mine_dir.iterdir()) == names
    assert len(names) == 2 + 3 * 5 + 1  # per scene: csv, report, check, figure, viewer
    for scene in mine["scenes"]:
        for f in scene["files"]:
            assert (mine_dir / f.rsplit("/", 1)[-1]).stat().st_size > 0
    # The skill and the trajectories are the same files; reports hold timings.
    for name in ["box_closing.skill.json"] + [n for n in names if n.endswith(".csv")]:
        assert (mine_dir / name).read_bytes() == (theirs_dir / name).read_bytes(), name
    # The skill is the one the README learns.
    skill = clamp.Skill.load(mine_dir / "box_closing.skill.json")
    assert skill.num_demos == 6 and skill.dims == 3


def test_demo_refusals(tmp_path):
    with pytest.raises(errors.InvalidInputError, match='backend="julia"'):
        clamp.demo(tmp_path, backend="julia")
    with pytest.raises(errors.InvalidInputError, match='solver="fast"'):
        clamp.demo(tmp_path, solver="fast")
    blocker = tmp_path / "a file"
    blocker.write_text("")
    with pytest.raises(errors.FileError, match="cannot create the output directory"):
        clamp.demo(blocker / "inside")
