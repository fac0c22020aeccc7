"""python/examples/planar_skill.py: runs, avoids the disc, passes the check, and gives the numbers
`clamp learn` and `clamp reproduce` give on the same data written as files."""

import json
import subprocess
import sys

from conftest import REPO

EXAMPLE = REPO / "python" / "examples" / "planar_skill.py"


def test_planar_example_equals_the_cli(cli, tmp_path):
    out = tmp_path / "planar"
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), "--out", str(out)], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "check: pass" in run.stdout
    report = json.loads((out / "report.json").read_text())
    assert report["converged"] and report["collision_cost"] == 0.0
    assert json.loads((out / "check.json").read_text())["verdict"] == "pass"

    # The same demonstrations, field and settings through the command line.
    cli.run("learn", out / "demos", "--align", "none", "--dt", "0.05", "--out", tmp_path / "skill.json")
    result = cli.run(
        "reproduce", "--skill", tmp_path / "skill.json", "--robot", "point2d",
        "--start-pos=0,-0.12", "--sdf", out / "disc.sdf", "--cost-sigma", "0.02",
        "--obs-check-inter", "4", "--backend", "rust", "--out", tmp_path / "cli.csv", "--json",
    )
    cli_report = json.loads(result.stdout)
    for key in ("iterations", "initial_error", "final_error", "errors", "min_clearance", "clearance"):
        assert report[key] == cli_report[key], key
    assert (out / "reproduction.csv").read_text() == (tmp_path / "cli.csv").read_text()


def test_planar_example_figure(tmp_path):
    figure = tmp_path / "planar.png"
    run = subprocess.run(
        [sys.executable, str(EXAMPLE), "--plot", str(figure)], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
