"""The command line: listing, running, and one clear line with a non-zero exit for bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from opspace.diagrams import cli
from opspace.diagrams.scenario import builtin_scenarios, load_scenario


def run_cli(capsys, *argv):
    code = cli.main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def error_lines(err):
    return [line for line in err.splitlines() if line.startswith("opspace: error:")]


def test_list_names_every_builtin_scenario(capsys):
    code, out, _ = run_cli(capsys, "list")
    assert code == 0
    for name in builtin_scenarios():
        assert name in out
    assert {"puma_free_motion", "puma_surface_force"} <= set(builtin_scenarios())


def test_run_writes_scenario_log_and_metrics(tmp_path, capsys):
    out = tmp_path / "run"
    code, stdout, err = run_cli(
        capsys, "run", "puma_free_motion", "--set", "duration=0.3", "--set", "estimator.rate=50", "--out", str(out)
    )
    assert code == 0, err
    metrics = json.loads((out / "metrics.json").read_text())
    for key in (
        "position_error_rms",
        "position_error_max",
        "rotation_error_max",
        "torque_ratio_max",
        "wall_time",
        "real_time_factor",
    ):
        assert np.isfinite(metrics[key]), key
    log = np.load(out / "log.npz")
    n = len(log["time"])
    assert n == pytest.approx(0.3 / 0.001 + 1, abs=1)  # by default every plant step (1 ms) is logged
    for key, width in (("q", 6), ("v", 6), ("tau", 6), ("p_desired", 3), ("p_measured", 3)):
        assert log[key].shape == (n, width), key
    assert log["rotation_error"].shape[0] == n
    # The resolved scenario reproduces the run: the overrides are in it.
    resolved = load_scenario(str(out / "scenario.yaml"))
    assert resolved.duration == 0.3 and resolved.estimator.rate == 50.0
    assert "%" in err  # progress lines


@pytest.mark.parametrize(
    "argv, named",
    [
        (["run", "no_such_scenario"], "scenario='no_such_scenario'"),
        (["run", "missing/file.yaml"], "'missing/file.yaml' does not exist"),
        (["run", "puma_free_motion", "--set", "servo.gain=3"], "['gain']"),
        (["run", "puma_free_motion", "--set", "operational_frames[0].frame=gripper"], "frame='gripper'"),
        (["run", "puma_free_motion", "--set", "servo.tasks[0].kp=[1.0, 2.0]"], "kp=[1.0, 2.0] has 2 values"),
        (["run", "puma_free_motion", "--set", "servo.rate=.nan"], "servo.rate=nan"),
        (["run", "puma_free_motion", "--set", "estimator.rate=-5"], "estimator.rate=-5.0"),
        (
            ["run", "puma_free_motion", "--set", "robots[0].file=/nonexistent/arm.urdf"],
            "'/nonexistent/arm.urdf' does not exist",
        ),
        (
            ["run", "puma_free_motion", "--set", "robots[0].initial_positions=[0.1, 0.2]"],
            "initial_positions has 2 values",
        ),
        (["run", "puma_free_motion", "--set", "duration"], "not of the form dotted.key=value"),
    ],
)
def test_bad_input_is_one_line_naming_the_value_and_exit_2(capsys, tmp_path, argv, named):
    code, _, err = run_cli(capsys, *argv, *(["--out", str(tmp_path / "out")] if argv[0] == "run" else []))
    assert code == cli.EXIT_BAD_INPUT
    lines = error_lines(err)
    assert len(lines) == 1, err
    assert named in lines[0], lines[0]
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "metrics.json").exists()  # nothing half-written


def test_unknown_key_in_a_scenario_file(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("duration: 1.0\nservo:\n  rate: 1000.0\n  gains: [1]\n")
    code, _, err = run_cli(capsys, "run", str(path))
    assert code == cli.EXIT_BAD_INPUT
    assert "['gains']" in error_lines(err)[0]


def test_nan_inside_a_scenario_file(tmp_path, capsys):
    text = builtin_scenarios()["puma_free_motion"].read_text().replace("kv: [40.0]", "kv: [.nan]")
    path = tmp_path / "nan.yaml"
    path.write_text(text)
    code, _, err = run_cli(capsys, "run", str(path))
    assert code == cli.EXIT_BAD_INPUT
    assert "servo.tasks[0].kv=[nan] is not finite" in error_lines(err)[0]


def test_a_model_file_that_is_not_xml(tmp_path, capsys):
    model = tmp_path / "arm.urdf"
    model.write_text("this is not a robot\n")
    code, _, err = run_cli(capsys, "run", "puma_free_motion", "--set", f"robots[0].file={model}")
    assert code == cli.EXIT_BAD_INPUT
    assert str(model) in error_lines(err)[0]


def test_console_script_exits_non_zero_with_one_line(tmp_path):
    """The installed `opspace` entry point, as a user runs it."""
    result = subprocess.run(
        [sys.executable, "-m", "opspace.diagrams.cli", "run", "puma_free_motion", "--set", "servo.rate=abc"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == cli.EXIT_BAD_INPUT
    assert len(error_lines(result.stderr)) == 1 and "servo.rate" in result.stderr
    assert "Traceback" not in result.stderr


def test_outputs_are_written_completely_or_not_at_all(tmp_path, monkeypatch):
    from opspace.diagrams import run

    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").write_text('{"previous": true}\n')
    scenario = load_scenario("puma_free_motion", ["duration=0.05"])

    def failing_save(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(run.np, "savez_compressed", failing_save)
    with pytest.raises(OSError):
        run.run_scenario(scenario, out)
    assert json.loads((out / "metrics.json").read_text()) == {"previous": True}  # untouched
    assert not (out / "log.npz").exists() and not (out / "scenario.yaml").exists()
    assert [p.name for p in out.iterdir()] == ["metrics.json"]  # no staging folder left behind


def test_grasps_that_do_not_meet_are_named(capsys):
    code, _, err = run_cli(
        capsys, "run", "dual_puma_object", "--set", "object.grasps[1].X_FO.translation=[0.0, 0.0, 0.25]"
    )
    assert code == cli.EXIT_BAD_INPUT
    assert "object.grasps[1] does not meet the object" in error_lines(err)[0]
    assert "100.0 mm" in error_lines(err)[0]


def test_tree_prints_the_topology_and_operation_counts(capsys):
    code, out, err = run_cli(capsys, "tree", "package://opspace_models/tree/five_link_tree.urdf")
    assert code == 0, err
    assert "Root: base_link" in out and "left_tip & right_tip: trunk_joint" in out
    assert "whole tree" in out and "sum of sub-models" in out


def test_tree_of_a_missing_file_is_one_line(capsys):
    code, _, err = run_cli(capsys, "tree", "/no/such/model.urdf")
    assert code == cli.EXIT_BAD_INPUT
    assert "'/no/such/model.urdf' does not exist" in error_lines(err)[0]


def test_a_robot_with_massless_moving_links_is_named(tmp_path, capsys):
    """Without mass or inertia beyond a joint, A is singular: refused with one line, not a crash."""
    model = tmp_path / "massless.urdf"
    model.write_text(
        '<robot name="m"><link name="base"/><link name="l1"/><link name="l2"/>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>'
        '<limit effort="10" lower="-1" upper="1" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/>'
        '<axis xyz="0 1 0"/><limit effort="10" lower="-1" upper="1" velocity="1"/></joint></robot>'
    )
    code, _, err = run_cli(
        capsys,
        "run",
        "puma_free_motion",
        "--set",
        f"robots[0].file={model}",
        "--set",
        "robots[0].initial_positions=[]",
        "--set",
        "robots[0].sensor_joint=",
        "--set",
        "operational_frames[0].frame=l2",
    )
    assert code == cli.EXIT_BAD_INPUT
    assert "mass matrix is not positive definite" in error_lines(err)[0] and str(model) in error_lines(err)[0]


def test_version_names_the_distribution_and_drake():
    from importlib import metadata

    result = subprocess.run([sys.executable, "-m", "opspace.diagrams.cli", "--version"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"opspace {metadata.version('opspace')} (drake {metadata.version('drake')})"


def test_a_reader_that_goes_away_ends_the_listing_quietly():
    """`opspace list | head -0`: the pipe is closed before the listing is written (the child takes
    a moment to start): no error line, exit 0."""
    child = subprocess.Popen(
        [sys.executable, "-m", "opspace.diagrams.cli", "list"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    child.stdout.close()
    _, err = child.communicate(timeout=120)
    assert child.returncode == 0 and err.decode() == "", err.decode()
