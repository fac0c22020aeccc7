"""Obstacles: fields built by the package answer `clamp sdf --probe --json`'s numbers to the last
bit (scenes, scene dicts and datasets), saved fields load back equal and are read by the CLI,
a field made from an array interpolates as computed by hand, and bad input raises the documented
exceptions naming the argument, file or entry."""

import json

import numpy as np
import pytest

import clamp
from clamp.errors import ClampError, InvalidInputError, SceneError

REACHING = "data/scenes/reaching_boxes.json"
PROBES_3D = [[0.3, 0.0, 0.1], [0.45, 0.0, 0.15], [0.62, -0.3, 0.05], [2.0, 2.0, 2.0]]
PROBES_2D = [[0.3, 0.1], [0.5, 0.5], [-0.9, 0.95], [5.0, -5.0]]


def cli_probes(cli, *source, points):
    args = ["sdf", *source]
    for p in points:
        args += ["--probe", ",".join(repr(float(v)) for v in p)]
    return cli.json(*args)


def assert_probes_equal(field, summary, points):
    distances = field.distance(points)
    gradients = field.gradient(points)
    assert distances.tolist() == [p["distance"] for p in summary["probes"]]
    assert gradients.tolist() == [p["gradient"] for p in summary["probes"]]
    for point, expected in zip(points, summary["probes"]):
        assert field.probe(point) == expected
        assert field.distance(point) == expected["distance"]
    assert field.shape == summary["dims"]
    assert field.origin.tolist() == summary["origin"]
    assert field.cell_size == summary["cell_size"]
    assert field.values.min() == summary["min"] and field.values.max() == summary["max"]


def test_a_scene_file_s_field_is_clamp_sdf_s(cli, repo):
    summary = cli_probes(cli, "--scene", repo / REACHING, points=PROBES_3D)
    scene = clamp.Scene.load(repo / REACHING)
    assert scene.dims == 3 and scene.num_shapes == 3 and scene.method == "exact"
    assert scene.grid == {"origin": [-0.2, -0.8, -0.1], "cell_size": 0.01, "dims": [110, 160, 100]}
    field = scene.field()
    assert_probes_equal(field, summary, PROBES_3D)
    assert summary["probes"][-1]["in_range"] is False  # outside: the nearest grid point's value


def test_a_scene_dict_is_read_as_the_file_is(repo):
    text = json.loads((repo / REACHING).read_text())
    from_file = clamp.Scene.load(repo / REACHING)
    from_dict = clamp.Scene.from_dict(text)
    assert np.array_equal(from_dict.field().values, from_file.field().values)
    assert np.array_equal(clamp.Scene(text).bounds, from_file.bounds)
    lo, hi = from_file.bounds
    assert lo.tolist() == pytest.approx([0.23, -0.3, 0.0]) and hi.tolist() == pytest.approx([0.67, 0.27, 0.3])


def test_an_automatic_grid_follows_clamp_sdf_s_flags(cli, tmp_path):
    scene = {"spheres": [{"center": [0.5, 0.29], "radius": 0.05}], "boxes": [{"center": [0.0, 0.0], "size": [0.2, 0.4]}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    points = [[0.5, 0.3], [0.1, 0.0], [-0.3, 0.1]]
    summary = cli_probes(
        cli, "--scene", path, "--cell-size", "0.02", "--margin", "0.1", "--include", "-1,-1,1,1", points=points
    )
    field = clamp.Scene(scene).field(cell_size=0.02, margin=0.1, include=[[-1, -1], [1, 1]])
    assert_probes_equal(field, summary, points)
    default = cli_probes(cli, "--scene", path, points=points)
    assert_probes_equal(clamp.Scene(scene).field(), default, points)


@pytest.mark.parametrize("name, points", [("OneObstacleDataset", PROBES_2D), ("SmallDemo", PROBES_3D)])
def test_a_dataset_s_field_is_clamp_sdf_s(cli, name, points):
    summary = cli_probes(cli, "--dataset", name, points=points)
    scene = clamp.Scene.dataset(name)
    assert scene.dataset_name == name and name in clamp.dataset_names()
    field = scene.field()
    assert_probes_equal(field, summary, points)
    environment = clamp.Environment.load(dataset=name)
    assert np.array_equal(environment.field.values, field.values)
    assert environment.scene.num_shapes == scene.num_shapes


@pytest.mark.parametrize("suffix", [".sdf", ".npy", ".vol"])
def test_save_then_load_gives_the_same_field_and_the_cli_reads_it(cli, repo, tmp_path, suffix):
    field = clamp.Scene.load(repo / REACHING).field()
    path = tmp_path / f"field{suffix}"
    field.save(path)
    loaded = clamp.Field.load(path)
    assert np.array_equal(loaded.values, field.values)
    assert loaded.origin.tolist() == field.origin.tolist()
    assert loaded.cell_size == field.cell_size and loaded.shape == field.shape
    summary = cli_probes(cli, path, points=PROBES_3D)
    assert_probes_equal(loaded, summary, PROBES_3D)


def test_a_field_the_cli_saved_loads_equal(cli, repo, tmp_path):
    path = tmp_path / "cli.sdf"
    cli.run("sdf", "--scene", repo / REACHING, "--out", path)
    assert np.array_equal(clamp.Field.load(path).values, clamp.Scene.load(repo / REACHING).field().values)


def test_from_array_interpolates_as_computed_by_hand():
    # v[i, j] = i + 10 j on nodes (1 + 0.5 i, 2 + 0.5 j): bilinear interpolation is exact.
    values = np.array([[i + 10.0 * j for j in range(4)] for i in range(3)])
    field = clamp.Field.from_array(values, origin=[1.0, 2.0], cell_size=0.5)
    assert field.dims == 2 and field.shape == [3, 4]
    assert field.values.tolist() == values.tolist()
    assert field.upper.tolist() == [2.0, 3.5]
    # (1.25, 2.75) is i = 0.5, j = 1.5: 0.5 + 15.
    assert field.distance([1.25, 2.75]) == pytest.approx(15.5, abs=1e-12)
    # d/dx = 1 / 0.5, d/dy = 10 / 0.5.
    np.testing.assert_allclose(field.gradient([1.25, 2.75]), [2.0, 20.0], atol=1e-12)
    np.testing.assert_allclose(field.distance([[1.0, 2.0], [2.0, 3.5]]), [0.0, 32.0], atol=1e-12)
    # 3D: v = x-index + 2·y-index + 3·z-index at cell 0.1.
    grid = np.fromfunction(lambda i, j, k: i + 2 * j + 3 * k, (2, 3, 4))
    field3 = clamp.Field.from_array(grid, [0, 0, 0], 0.1)
    assert field3.values.tolist() == grid.tolist()
    assert field3.distance([0.05, 0.15, 0.25]) == pytest.approx(0.5 + 3.0 + 7.5, abs=1e-12)
    np.testing.assert_allclose(field3.gradient([[0.05, 0.15, 0.25]]), [[10.0, 20.0, 30.0]], atol=1e-9)


def test_environment_from_a_field_and_a_scene(repo):
    scene = clamp.Scene.load(repo / REACHING)
    field = scene.field()
    environment = clamp.Environment(field, scene)
    assert environment.field.shape == field.shape and environment.scene.num_shapes == 3
    assert clamp.Environment(field).scene is None
    planar = clamp.Field.from_array(np.zeros((2, 2)), [0, 0], 1.0)
    with pytest.raises(InvalidInputError, match="scene is 3-D, field 2-D"):
        clamp.Environment(planar, scene)


def test_bad_arrays_raise_naming_the_argument():
    field = clamp.Field.from_array(np.zeros((3, 3)), [0, 0], 0.5)
    with pytest.raises(InvalidInputError, match=r"points has shape \(3,\), expected \(2,\) or \(P, 2\)"):
        field.distance([0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"points has shape \(4, 3\)"):
        field.gradient(np.zeros((4, 3)))
    with pytest.raises(InvalidInputError, match=r"values has shape \(5,\), expected \(nx, ny\)"):
        clamp.Field.from_array(np.zeros(5), [0], 0.1)
    with pytest.raises(InvalidInputError, match=r"origin has shape \(3,\), expected \(2,\)"):
        clamp.Field.from_array(np.zeros((3, 3)), [0, 0, 0], 0.1)
    with pytest.raises(SceneError, match="cell size -0.1 is not a positive finite number"):
        clamp.Field.from_array(np.zeros((3, 3)), [0, 0], -0.1)
    with pytest.raises(SceneError, match="at least 2 nodes"):
        clamp.Field.from_array(np.zeros((1, 3)), [0, 0], 0.1)
    with pytest.raises(InvalidInputError, match="values has a value that is not finite"):
        clamp.Field.from_array(np.full((2, 2), np.inf), [0, 0], 0.1)
    scene = clamp.Scene({"boxes": [{"center": [0, 0], "size": [1, 1]}]})
    with pytest.raises(InvalidInputError, match=r"include has shape \(2, 3\), expected \(T, 2"):
        scene.field(include=np.zeros((2, 3)))
    with pytest.raises(InvalidInputError, match=r"include has shape \(3, 2\), expected \(2, 2\)"):
        scene.field(include=np.zeros((3, 2)))


def test_bad_scenes_and_files_raise_naming_them(tmp_path):
    with pytest.raises(SceneError, match=r"scene: JSON: unknown field `centre`"):
        clamp.Scene({"boxes": [{"centre": [0, 0, 0], "size": [1, 1, 1]}]})
    with pytest.raises(SceneError, match=r"scene: boxes\[1\]\.size"):
        clamp.Scene({"boxes": [{"center": [0, 0], "size": [1, 1]}, {"center": [0, 0], "size": [1, -1]}]})
    with pytest.raises(SceneError, match=r'unknown dataset "Nowhere"; known datasets: OneObstacleDataset'):
        clamp.Scene.dataset("Nowhere")
    with pytest.raises(InvalidInputError, match=r"scene is a path, not a dict: .*Scene.load"):
        clamp.Scene(REACHING)
    with pytest.raises(InvalidInputError, match="scene is not a JSON-like dict"):
        clamp.Scene({"boxes": object()})
    missing = tmp_path / "missing.sdf"
    with pytest.raises(ClampError, match="missing.sdf"):
        clamp.Field.load(missing)
    junk = tmp_path / "junk.sdf"
    junk.write_bytes(b"not a field at all")
    with pytest.raises(SceneError, match="junk.sdf: not a field file"):
        clamp.Field.load(junk)
    with pytest.raises(ClampError, match="missing.json"):
        clamp.Scene.load(tmp_path / "missing.json")
    planar = clamp.Field.from_array(np.zeros((2, 2)), [0, 0], 1.0)
    with pytest.raises(SceneError, match=".vol format holds 3D fields only"):
        planar.save(tmp_path / "planar.vol")
