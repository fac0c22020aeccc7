"""A 2-D skill from arrays made in Python: demonstrations drawn with numpy, learned, and
reproduced by a point robot from a new start around an obstacle whose signed distance field is
also computed with numpy, then checked before it would run.

    python python/examples/planar_skill.py [--out DIR] [--plot FIGURE.png]

With --out, the inputs are also written as the command line reads them (demonstrations as CSV,
the field, the scene) together with the solution, so that `clamp learn` and `clamp reproduce`
can be run on the same data (the test suite does, and gets the same numbers).
"""

import argparse
import json
from pathlib import Path

import numpy as np

import clamp

DT = 0.05
SAMPLES = 60
# The disc the demonstrations never saw, centre and radius (m), right on their mean path.
OBSTACLE = (np.array([0.5, 0.29]), 0.06)
# The new start: below every demonstration's.
START = np.array([0.0, -0.12])
# The field's grid: origin, cell size and nodes per axis, covering the whole motion.
GRID_ORIGIN = np.array([-0.3, -0.5])
GRID_CELL = 0.005
GRID_NODES = (321, 201)


def make_demonstrations(count=6):
    """`count` reaches along x with a sideways arc, `(count, SAMPLES, 2)` positions sampled every
    DT: each starts a little elsewhere, arcs a little higher or lower and runs at its own pace.
    Deterministic, so the example prints the same numbers every time."""
    s = np.linspace(0.0, 1.0, SAMPLES)
    demos = []
    for m in range(count):
        phase = 0.9 * m + 0.3
        pace = s + 0.04 * np.sin(np.pi * s) * np.cos(phase)  # time warp, still increasing
        start = np.array([0.02 * np.cos(phase), 0.02 * np.sin(1.3 * phase)])
        height = 0.22 + 0.03 * np.sin(2.1 * phase)
        x = start[0] + 1.0 * pace
        y = start[1] + height * np.sin(np.pi * pace)
        demos.append(np.stack([x, y], axis=1))
    return np.stack(demos)


def make_field():
    """The disc's exact signed distance on the grid, `values[i, j]` at node (i, j), x first."""
    (centre, radius) = OBSTACLE
    x = GRID_ORIGIN[0] + GRID_CELL * np.arange(GRID_NODES[0])
    y = GRID_ORIGIN[1] + GRID_CELL * np.arange(GRID_NODES[1])
    X, Y = np.meshgrid(x, y, indexing="ij")
    values = np.hypot(X - centre[0], Y - centre[1]) - radius
    return clamp.Field.from_array(values, GRID_ORIGIN, GRID_CELL)


def make_scene():
    """The same disc as a scene, for the exact collision check."""
    (centre, radius) = OBSTACLE
    return clamp.Scene(
        {
            "grid": {
                "origin": GRID_ORIGIN.tolist(),
                "cell_size": GRID_CELL,
                "dims": list(GRID_NODES),
            },
            "spheres": [{"center": centre.tolist(), "radius": radius}],
        }
    )


def run(out=None):
    positions = make_demonstrations()
    demos = clamp.demonstrations(positions, dt=DT)
    skill = clamp.learn(demos, align="none")
    robot = clamp.Robot("point2d")
    environment = clamp.Environment(make_field(), make_scene())
    # σ_obs 0.02 and 4 interpolated checks per interval: the defaults (CLAMP's 0.05 and none, set
    # for its JACO2 scene) leave this prior, tight around demonstrations that agree to a few
    # centimetres, stronger than the obstacle, and the motion grazes the disc.
    solve = clamp.reproduce(
        skill, robot, environment, start_pos=START, cost_sigma=0.02, obs_check_inter=4, backend="rust"
    )
    check = clamp.check(robot, solve.trajectory, environment=environment, skill=skill)
    path = solve.end_effector
    clearance = environment.field.distance(path)
    print(f"learned: {skill}")
    print(
        f"reproduced from {START.tolist()}: {solve.iterations} iterations, "
        f"error {solve.initial_error:.6g} -> {solve.final_error:.6g}, "
        f"converged {solve.converged}, failure {solve.failure}"
    )
    print(f"closest approach to the disc along the support states: {clearance.min():.4f} m")
    print(f"check: {check['verdict']}")
    if out is not None:
        out = Path(out)
        (out / "demos").mkdir(parents=True, exist_ok=True)
        for m, p in enumerate(positions):
            rows = np.column_stack([DT * np.arange(len(p)), p])
            np.savetxt(out / "demos" / f"demo_{m}.csv", rows, delimiter=",", header="t,x,y",
                       comments="", fmt="%.17g")
        environment.field.save(out / "disc.sdf")
        solve.trajectory.save(out / "reproduction.csv", robot)
        (out / "report.json").write_text(json.dumps(solve.report, indent=2))
        (out / "check.json").write_text(json.dumps(check, indent=2))
    return skill, solve, check, positions


def plot(figure, skill, solve, positions):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for p in positions:
        ax.plot(p[:, 0], p[:, 1], color="0.7", lw=1)
    mean = skill.mean_positions
    ax.plot(mean[:, 0], mean[:, 1], color="tab:blue", label="prior mean")
    path = solve.end_effector
    ax.plot(path[:, 0], path[:, 1], color="tab:red", label="reproduction")
    ax.plot(*path[0], "o", color="tab:red")
    ax.add_patch(plt.Circle(OBSTACLE[0], OBSTACLE[1], color="gold", alpha=0.8, label="obstacle"))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(figure)
    print(f"wrote {figure}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="also write the inputs and the solution into this folder")
    parser.add_argument("--plot", help="draw the demonstrations and the reproduction (needs matplotlib)")
    args = parser.parse_args()
    skill, solve, check, positions = run(args.out)
    if args.plot:
        plot(args.plot, skill, solve, positions)
    if solve.failure is not None or check["verdict"] != "pass":
        raise SystemExit(1)


if __name__ == "__main__":
    main()
