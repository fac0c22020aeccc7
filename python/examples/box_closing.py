"""CLAMP's box closing, end to end: learn the skill from the six demonstrations, reproduce it
with a JACO2 from a new start around an obstacle the demonstrations never saw, and check the
result before a robot would run it (README, steps 1 to 3).

    python python/examples/box_closing.py [--backend rust|gtsam] [--plot FILE]

--plot draws the end effector's path with the demonstrations and the learned mean (matplotlib;
without it the example still runs and says the figure was skipped).
"""

import argparse
from pathlib import Path

import clamp

DATA = Path(__file__).resolve().parents[2] / "data"
START_POS = [0.2054, -0.4722, 0.2625]
SEED_CONF = [-1.24, 2.70, 5.26, -1.10, -0.09, -1.83]


def plot(path, skill, reproduction) -> bool:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    # The skill keeps its demonstrations as aligned states [p; ṗ]: the first k columns.
    demos = skill.demonstrations
    paths = [] if demos is None else demos.states[:, :, : skill.dims]
    for (a, b), ax in zip([(0, 1), (0, 2)], axes):
        for demo in paths:
            ax.plot(demo[:, a], demo[:, b], color="0.7", lw=1)
        mean = skill.mean_positions
        ax.plot(mean[:, a], mean[:, b], color="tab:blue", label="learned mean")
        ee = reproduction.end_effector
        ax.plot(ee[:, a], ee[:, b], color="tab:red", label="reproduction")
        ax.plot(ee[0, a], ee[0, b], "o", color="tab:red")
        ax.set_xlabel("xyz"[a] + " (m)")
        ax.set_ylabel("xyz"[b] + " (m)")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend()
    figure.suptitle("box closing reproduced by jaco2 around an obstacle")
    figure.savefig(path, dpi=100)
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="gtsam" if clamp.HAS_GTSAM else "rust")
    parser.add_argument("--plot", help="draw the reproduction to this file (needs matplotlib)")
    args = parser.parse_args()

    skill = clamp.learn(DATA / "box_closing", align="none", dt=0.16)
    print(f"learned: {skill.num_demos} demonstrations, {skill.num_states} states, dt {skill.delta_t} s")
    r = clamp.reproduce(
        skill, "jaco2", start_pos=START_POS, seed_conf=SEED_CONF,
        scene=DATA / "scenes" / "box_closing_obstacle.json", backend=args.backend,
    )
    print(
        f"reproduced: {r.iterations} iterations, error {r.initial_error:.6g} -> "
        f"{r.final_error:.4f}, min clearance {r.report['min_clearance']:.4f} m, "
        f"failure: {r.failure or 'none'}"
    )
    c = r.check
    closest = c["collision"]["closest"]
    print(
        f"check: closest {closest['distance']:+.4f} m ({closest['robot_shape']} of link "
        f"{closest['link']}), success score {c['success']['trajectory']['score']:.2f}, "
        f"verdict {c['verdict']}"
    )
    for reason in c["reasons"]:
        print(f"  - {reason}")
    if args.plot:
        if plot(args.plot, skill, r):
            print(f"wrote {args.plot}")
        else:
            print("matplotlib is not installed: no figure")


if __name__ == "__main__":
    main()
