#!/usr/bin/env python3
"""Writes the seed corpora fuzz/corpus/<target>/seed_* from the repository's own files (data/,
the test fixtures, the built-in robot models) and small files made here in each format. Seeds are
kept to a few KB: the fuzzer grows the corpus itself. Run from the repository root."""
import json
import os
import re
import struct

ROOT = os.getcwd()
OUT = os.path.join(ROOT, "fuzz", "corpus")


def seed(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


def read(path):
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        return f.read()


def rust_raw_strings(path):
    """The r#"..."# literals of a test file."""
    return re.findall(r'r#"(.*?)"#', read(path), re.S)


def npy(descr, fortran, shape, values, fmt):
    header = "{'descr': '%s', 'fortran_order': %s, 'shape': (%s), }" % (
        descr,
        "True" if fortran else "False",
        ", ".join(str(n) for n in shape) + ("," if len(shape) == 1 else ""),
    )
    h = header.encode()
    while (10 + len(h) + 1) % 64:
        h += b" "
    h += b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(h)) + h + b"".join(
        struct.pack(fmt, v) for v in values
    )


# Demonstration CSV: the first samples of the box-closing demonstrations, and the test fixtures.
for i in (1, 4):
    lines = read(f"data/box_closing/demo_0{i}.csv").splitlines()
    seed("demo_csv", f"box_closing_{i}.csv", "\n".join(lines[:25]) + "\n")
seed("demo_csv", "velocities.csv", "t,px,py,vx,vy\n0,0,0,1,1\n0.1,0.1,0.1,1,1\n0.2,0.2,0.2,1,1\n")
seed("demo_csv", "no_time.csv", "# comment\nx,y,x_dot,y_dot\n0,1,0,0\n1,2,1,1\n")

# Demonstration JSON (the format's test fixture).
seed(
    "demo_json",
    "two.json",
    '{"dt": 0.1, "demos": [{"pos": [[0, 0], [1, 1], [2, 4]]},'
    ' {"t": [0, 0.2, 0.3], "pos": [[0, 1], [1, 2], [2, 3]], "vel": [[1, 1], [1, 1], [1, 1]]}]}',
)

# Demonstration NPY: M × T × D f8 in C order, T × D f4 in Fortran order.
seed("demo_npy", "m_t_d.npy", npy("<f8", False, (2, 4, 2), [float(i) for i in range(16)], "<d"))
seed("demo_npy", "t_d_f4.npy", npy("<f4", True, (3, 2), [0.0, 1.0, 2.0, 5.0, 6.0, 7.0], "<f"))

# Skill file: a 1-D skill over two intervals with two demonstrations.
phi = [[1.0, 0.1], [0.0, 1.0]]
q = [[1e-3, 0.0], [0.0, 1e-3]]
skill = {
    "format": "clamp-skill", "version": 1, "dims": 1, "delta_t": 0.1, "num_intervals": 2,
    "lambda": 1e-10, "coupling": "per-axis", "num_demos": 2, "state": "[p; pdot]",
    "initial_mean": [0.0, 1.0], "initial_covariance": [[0.01, 0.0], [0.0, 0.01]],
    "intervals": [{"phi": phi, "u": [0.0, 0.0], "q": q}, {"phi": phi, "u": [0.0, 0.0], "q": q}],
    "demo_scores": [{"name": "a", "log_likelihood": 1.5, "leave_one_out": 1.0},
                    {"name": "b", "log_likelihood": 1.25, "leave_one_out": None}],
    "demonstrations": [{"name": "a", "states": [[0, 1], [0.1, 1], [0.2, 1]]},
                       {"name": "b", "states": [[0, 1.1], [0.11, 1.1], [0.22, 1.1]]}],
    "warnings": [],
}
seed("skill_file", "one_dim.json", json.dumps(skill))
del skill["demonstrations"]
skill["coupling"] = "full"
seed("skill_file", "no_demos.json", json.dumps(skill))

# Robot files: the test fixtures and the built-in arms written as robot files.
for i, text in enumerate(t for t in rust_raw_strings("tests/robot_files.rs") if t.startswith("{")):
    seed("robot_json", f"tests_{i}.json", text)
arms = json.load(open(os.path.join(ROOT, "src/robot/builtin_models.json")))["arms"]
for name in ("SimpleTwoLinksArm", "WAMArm", "JACO2Arm"):
    arm = arms[name]
    ee = arm["end_effector"][0] if isinstance(arm["end_effector"], list) else arm["end_effector"]
    robot = {"name": name, "dh": arm["dh"], "spheres": arm["spheres"][:6],
             "end_effector": {"link": ee["link"], "point": ee.get("center", [0, 0, 0])}}
    seed("robot_json", f"builtin_{name}.json", json.dumps(robot))

# URDF: the test fixtures.
for path in ("tests/check_cli.rs", "tests/check_engines.rs", "tests/robot_files.rs"):
    for i, text in enumerate(t for t in rust_raw_strings(path) if t.lstrip().startswith("<robot")):
        seed("urdf", f"{os.path.basename(path)[:-3]}_{i}.urdf", text)

# Scene JSON: data/ and the primitives the format has.
for path in ("data/box_closing_obstacle.json", "data/scenes/box_closing_blocked.json"):
    seed("scene_json", os.path.basename(path), read(path))
seed("scene_json", "planar.json", '{"grid": {"origin": [0, 0], "cell_size": 0.25, "dims": [8, 8]},'
     ' "boxes": [{"center": [1, 1], "size": [0.5, 0.5], "rpy": [0.3]}],'
     ' "spheres": [{"center": [0.5, 1.5], "radius": 0.2}], "clamp_boxes": [[1.5, 0.5, 0.2, 0.2]]}')
seed("scene_json", "spatial.json", '{"grid": {"origin": [0, 0, 0], "cell_size": 0.25, "dims": [8, 8, 8]},'
     ' "method": "occupancy", "cylinders": [{"center": [1, 1, 1], "radius": 0.2, "length": 0.5,'
     ' "rpy": [0, 1, 0]}], "meshes": [{"path": "cube.stl", "xyz": [1, 1, 1], "scale": [0.5]}]}')

# Fields: clamp's binary format, NPY and GPMP2's .vol.
def binary_field(dim, n, origin, cell, values):
    return (b"CLAMPSDF" + struct.pack("<II", 1, dim) + struct.pack("<3Q", *n)
            + struct.pack("<3d", *origin) + struct.pack("<d", cell)
            + b"".join(struct.pack("<d", v) for v in values))

seed("field_binary", "planar.sdf", binary_field(2, (3, 3, 1), (0, 0, 0), 0.1, [0.1 * i - 0.4 for i in range(9)]))
seed("field_binary", "spatial.sdf", binary_field(3, (2, 2, 2), (-1, -1, -1), 0.5, [float(i) for i in range(8)]))
seed("field_npy", "planar_f8_fortran.npy", npy("<f8", True, (3, 3), [0.1 * i for i in range(9)], "<d"))
seed("field_npy", "spatial_f4_c.npy", npy("<f4", False, (2, 2, 2), [float(i) for i in range(8)], "<f"))
seed("field_vol", "cube.vol", "2 2 2\n0 0 0\n0.5\n\0" + "\n".join(str(0.1 * i) for i in range(8)) + "\n")

# Meshes: a cube as binary STL, a tetrahedron as ASCII STL, the cube as OBJ.
corners = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
faces = [(0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
         (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5)]
stl = bytearray(b"clamp fuzz seed".ljust(80, b" ")) + struct.pack("<I", len(faces))
for f in faces:
    stl += struct.pack("<3f", 0, 0, 0)
    for v in f:
        stl += struct.pack("<3f", *corners[v])
    stl += b"\0\0"
seed("mesh_stl", "cube_binary.stl", bytes(stl))
tetra = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
ascii_stl = "solid tetra\n"
for f in [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]:
    ascii_stl += "  facet normal 0 0 0\n    outer loop\n"
    ascii_stl += "".join("      vertex %g %g %g\n" % tetra[v] for v in f)
    ascii_stl += "    endloop\n  endfacet\n"
seed("mesh_stl", "tetra_ascii.stl", ascii_stl + "endsolid tetra\n")
obj = "# cube\n" + "".join("v %g %g %g\n" % c for c in corners)
obj += "".join("f %d/1/1 %d %d\n" % tuple(i + 1 for i in f) for f in faces[:10])
obj += "f -8 -7 -5 -6\n"
seed("mesh_obj", "cube.obj", obj)

# Trajectory CSV as `clamp reproduce` writes it (with end-effector columns, which are ignored).
rows = ["t,q1,q2,qd1,qd2,ee_x,ee_y"]
for i in range(5):
    rows.append("%r,%r,%r,1.0,0.5,0,0" % (0.25 * i, 0.25 * i, 0.125 * i))
seed("trajectory_csv", "two_joints.csv", "\n".join(rows) + "\n")

# Batch files: the CLI test's scenarios and the format's documented keys.
seed("batch_file", "cli_test.json", """{"scenarios": [
  {"name": "clamp-start", "start_pos": [0.2054, -0.4722, 0.2625],
    "seed_conf": [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]},
  {"name": "blocked", "start_pos": [0.2054, -0.4722, 0.2625],
    "scene": "box_closing_blocked.json", "cost_sigma": 0.01},
  {"name": "unreachable", "start_pos": [3, 3, 3]}]}""")
seed("batch_file", "all_keys.json", """{"scenarios": [
  {"name": "from-conf", "start_conf": [0, 0, 0, 0, 0, 0], "goal_pos": [0.3, 0, 0.4],
   "via": [{"t": 2.0, "pos": [0.2, 0.1, 0.3]}], "dataset": "ClampBoxClosing", "epsilon": 0.08},
  {"name": "planar.1", "start_conf": [0.1, 0.2], "goal_conf": [1, 1], "sdf": "field.sdf"},
  {"name": "planar.2", "start_pos": [0.5, 0.5], "goal_pos": [1, 0]}]}""")
