"""GPMP2's WAM example with GPMP2's settings, as `clamp plan` runs it (README):

    clamp plan --robot wam --dataset WAMDeskDataset --start-conf=-0.8,-1.7,1.64,1.29,1.1,-0.106,2.2 \
        --goal-conf=0,0.94,0,1.6,0,-0.919,1.55 --total-time 2 --steps 10 --obs-check-inter 9 \
        --cost-sigma 0.02 --epsilon 0.2 --optimizer lm --out traj.csv

prints the lines that command prints. GPMP2's own initial graph error is 12,697,459.09.

    python python/examples/wam_gpmp2.py [--backend rust|gtsam] [--out traj.csv]
"""

import argparse

import clamp

START = [-0.8, -1.7, 1.64, 1.29, 1.1, -0.106, 2.2]
GOAL = [0, 0.94, 0, 1.6, 0, -0.919, 1.55]


def sci(value: float, digits: int) -> str:
    """`value` as Rust's `{:.6e}` writes it (1.269746e7, not Python's 1.269746e+07), so that the
    lines read as the CLI's."""
    mantissa, exponent = f"{value:.{digits}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="gtsam" if clamp.HAS_GTSAM else "rust")
    parser.add_argument("--out", help="also write the trajectory CSV, as --out")
    args = parser.parse_args()

    plan = clamp.plan(
        "wam", START, GOAL, dataset="WAMDeskDataset", total_time=2.0, steps=10,
        obs_check_inter=9, cost_sigma=0.02, epsilon=0.2, optimizer="lm", backend=args.backend,
    )
    r = plan.report
    for warning in r["warnings"]:
        print(f"warning: {warning}")
    print(
        f"planned trajectory: {r['dof']} dof, {r['support_states']} support states, "
        f"dt {r['delta_t']:.4f} s, {r['iterations']} {r['optimizer']} iterations, "
        f"error {sci(r['initial_error'], 6)} -> {sci(r['final_error'], 6)}, {r['solve_ms']:.2f} ms"
    )
    print(
        f"obstacles: min clearance {r['min_clearance']:.4f} m, penetration sum "
        f"{r['collision_cost']:.4f} m, {r['out_of_grid']} queries outside the grid"
    )
    print(f"start residual {sci(r['start_residual'], 3)}, goal residual {sci(r['goal_residual'], 3)}")
    print(f"check: {plan.check['verdict']}; failure: {plan.failure or 'none'}")
    if args.out:
        plan.trajectory.save(args.out, "wam")
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
