"""The scripts in examples/ run as written, from any folder, and do what they say."""

import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples"


def run_example(name: str, tmp_path) -> str:
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / name)], cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


def number(pattern: str, text: str) -> float:
    match = re.search(pattern, text)
    assert match, (pattern, text)
    return float(match.group(1))


def test_own_plant_reaches_its_goal(tmp_path):
    out = run_example("own_plant.py", tmp_path)
    # A rest-to-rest minimum-jerk move that ends at 1.5 s, read at 2 s: the servo holds the goal to
    # well under a millimetre (measured 0.000 mm at three decimals).
    assert number(r"tool point ([0-9.]+) mm from its goal", out) < 0.1


@pytest.mark.slow
def test_held_object_tracks_within_the_squeeze_band(tmp_path):
    out = run_example("held_object.py", tmp_path)
    assert "log.npz, metrics.json, replay.html, scenario.yaml" in out
    assert number(r"box position error: max ([0-9.]+) mm", out) < 0.2  # measured 0.036 mm
    low, high = (float(x) for x in re.search(r"squeeze between the tools: ([0-9.]+) to ([0-9.]+) N", out).groups())
    # OSQP's tolerance on the band's edges (1e-4 relative to forces of tens of N).
    assert 5.0 - 1e-2 <= low <= high <= 15.0 + 1e-2
    assert number(r"largest \|τ\|/τ_limit: ([0-9.]+)", out) < 1.0


@pytest.mark.slow
def test_tree_names_the_shared_trunk(tmp_path):
    out = run_example("tree.py", tmp_path)
    urdf = (pathlib.Path(__file__).resolve().parent.parent / "models" / "tree" / "torso_bimanual.urdf").read_text()
    shared = re.search(r"joints both hands share: (.*)", out).group(1).split(", ")
    # The file's trunk: the joints between the world and the body where the arms branch.
    assert shared == ["waist_yaw", "torso_pitch"], shared
    for joint in shared:
        assert f'<joint name="{joint}"' in urdf
    assert "whole tree" in out and "sum of sub-models" in out


def test_compose_settles_at_the_closed_form_error(tmp_path):
    out = run_example("compose.py", tmp_path)
    # At rest under a constant joint disturbance the servo's equilibrium is e = J A⁻¹ τ_d / k_p
    # exactly; the measured error differs only by the second-order difference between the
    # servo's orientation error and the rotation vector (~angle², 1.5 mrad here: ~1e-6 relative)
    # and the residual motion after 1.5 s (poles at −20/s). Measured 1.1e-11.
    assert number(r"relative difference: ([0-9.e+-]+)", out) < 1e-6
    # and the disturbance does displace the tool point by millimetres (the check is not vacuous)
    position = re.search(r"measured error: .*position \[([^\]]+)\] mm", out).group(1).split()
    assert max(abs(float(value)) for value in position) > 0.5
