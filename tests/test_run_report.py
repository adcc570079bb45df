"""`opspace report RUN_DIR...`: a report of a user's own runs, drawn from the run folders alone."""

import json
import pathlib
import re
import shutil
import zlib

import numpy as np
import pytest

from opspace.diagrams import cli
from opspace.reports.run_report import RUN_REPORT_FILE

INERTIA = '<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>'
# A robot this repository does not ship: a 3-DoF arm written here, without transmissions.
ARM = f"""<?xml version="1.0"?>
<robot name="my_arm">
  <link name="base">{INERTIA.format(m=3.0, i=0.02)}</link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="80" velocity="2"/></joint>
  <link name="l1">{INERTIA.format(m=2.0, i=0.01)}</link>
  <joint name="pitch" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="80" velocity="2"/></joint>
  <link name="l2">{INERTIA.format(m=1.5, i=0.01)}</link>
  <joint name="reach" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.3" rpy="0 1.5708 0"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.3" effort="200" velocity="1"/></joint>
  <link name="l3">{INERTIA.format(m=0.8, i=0.005)}</link>
</robot>
"""
SCENARIO = """description: my own 3-DoF arm (yaw, pitch, prismatic reach) moving its tip
duration: 0.6
robots:
- name: mine
  file: {urdf}
  initial_positions: [0.0, 0.3, 0.1]
operational_frames:
- frame: l3
  directions: [vx, vy, vz]
trajectories:
- key_poses:
  - {{time: 0.5, xyz: [0.35, 0.05, 0.25], rpy: null}}
"""


def pdf_text(path) -> list[str]:
    """Text blocks of the PDF (matplotlib writes each Text artist as one BT…ET block)."""
    runs = []
    for stream in re.findall(rb"stream\r?\n(.*?)endstream", path.read_bytes(), re.S):
        try:
            content = zlib.decompressobj().decompress(stream)
        except zlib.error:
            continue
        for block in re.findall(rb"\bBT\b(.*?)\bET\b", content, re.S):
            strings = re.findall(rb"\(((?:\\.|[^\\)])*)\)", block, re.S)
            runs.append(b"".join(strings).decode("latin-1"))
    return runs


def page_count(path) -> int:
    return len(re.findall(rb"/Type\s*/Page(?![A-Za-z])", path.read_bytes()))


def make_run(tmp_path, capsys):
    models = tmp_path / "my_description"
    models.mkdir()
    (models / "my_arm.urdf").write_text(ARM)
    scenario = tmp_path / "my_arm.yaml"
    scenario.write_text(SCENARIO.format(urdf=models / "my_arm.urdf"))
    # The tip's start: the scenario's key pose is near it (a 5 cm move).
    code = cli.main(["run", str(scenario), "--out", str(tmp_path / "run"), "--quiet"])
    assert code == 0, capsys.readouterr().err
    return tmp_path / "run", models


RUN_PAGES = 5  # overview and block diagram, tracking (path and errors), joint positions, torques, metrics


@pytest.mark.slow
def test_report_of_a_run_of_a_robot_we_do_not_ship(tmp_path, capsys):
    run, _ = make_run(tmp_path, capsys)
    code = cli.main(["report", str(run), "--out", str(tmp_path / "report")])
    assert code == 0, capsys.readouterr().err
    pdf = tmp_path / "report" / RUN_REPORT_FILE
    assert pdf.read_bytes().startswith(b"%PDF")
    assert page_count(pdf) == RUN_PAGES  # no force control: no force panel, same pages
    text = pdf_text(pdf)
    metrics = json.loads((run / "metrics.json").read_text())
    for key, value in metrics.items():
        # Each metric's row shows metrics.json's value exactly (as json writes it).
        index = text.index(key)
        assert text[index + 1] == json.dumps(value), (key, text[index + 1], value)
    # The joints are named from the user's file, each axis with its unit: rad for the revolute
    # joints, m for the prismatic one; the path in metres.
    for name in ("yaw", "pitch", "reach"):
        assert any(t.startswith(f"{name}: limits") for t in text), name
    assert text.count("q, rad") == 2 and text.count("q, m") == 1
    assert all(axis in text for axis in ("x, m", "y, m", "z, m"))
    assert any(t.startswith("reach: max") and "of the limit" in t and "200 N" in t for t in text)  # the slide: N
    assert not list((tmp_path / "report").glob(".*partial"))


@pytest.mark.slow
def test_the_report_reads_the_run_folder_alone(tmp_path, capsys):
    """With the robot's files gone the run folder still reports: its pages come from
    scenario.yaml, log.npz and metrics.json; the log names the joints, and what needs the model
    (limits, the block diagram) says it is missing."""
    run, models = make_run(tmp_path, capsys)
    shutil.rmtree(models)
    code = cli.main(["report", str(run)])
    assert code == 0, capsys.readouterr().err
    pdf = run / RUN_REPORT_FILE
    assert page_count(pdf) == RUN_PAGES
    text = pdf_text(pdf)
    assert "yaw" in text and "reach" in text  # panel titles: the log's names, without limits
    assert any("not shown: the robots" in t and "could not be loaded" in t for t in text)  # (fi: a ligature)
    assert any(t.startswith("No block diagram: the Diagram could not be built again") for t in text)
    log = np.load(run / "log.npz")
    assert log["q"].shape[1] == 3


def test_a_folder_that_is_not_a_run_is_one_line(tmp_path, capsys):
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "scenario.yaml").write_text("robots: []\n")
    code = cli.main(["report", str(tmp_path / "half"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "has no log.npz" in err[0] and "half" in err[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_pages_from_a_copied_run_folder_need_no_built_systems(tmp_path, monkeypatch):
    """A run made by another process, its folder copied: the tracking, joint and metrics pages are
    drawn with `build_diagram` unavailable, and show what the run computed from its live systems
    (metrics.json) and what the robot's file gives."""
    import subprocess
    import sys

    import opspace.diagrams.builder
    import opspace.reports.runs
    from opspace.reports.runs import read_run
    from opspace.reports.sections import scenario as pages

    models = tmp_path / "my_description"
    models.mkdir()
    (models / "my_arm.urdf").write_text(ARM)
    (tmp_path / "my_arm.yaml").write_text(SCENARIO.format(urdf=models / "my_arm.urdf"))
    command = [
        sys.executable,
        "-m",
        "opspace.diagrams.cli",
        "run",
        str(tmp_path / "my_arm.yaml"),
        "--out",
        str(tmp_path / "run"),
    ]
    subprocess.run(command, check=True, capture_output=True, cwd=pathlib.Path(__file__).resolve().parents[1])
    shutil.copytree(tmp_path / "run", tmp_path / "copy")

    def no_build(*args, **kwargs):
        raise AssertionError("a page built the run's systems")

    monkeypatch.setattr(opspace.diagrams.builder, "build_diagram", no_build)
    monkeypatch.setattr(opspace.reports.runs, "build_diagram", no_build)
    run = read_run(tmp_path / "copy")
    metrics, log = run.metrics, run.log

    # Tracking: the plotted position error is the one run.py measured with the live servo (all
    # three translations are motion controlled: Ω = I); the same arithmetic, so to rounding.
    tracking = pages.tracking_page(run, 1)
    error_axes = [ax for ax in tracking.axes if ax.get_ylabel() == "position error, mm"]
    line = error_axes[0].get_lines()[0]  # then the key-pose marks
    np.testing.assert_allclose(line.get_ydata().max(), 1e3 * metrics["position_error_max"], rtol=1e-12)
    np.testing.assert_allclose(np.sqrt(np.mean(line.get_ydata() ** 2)), 1e3 * metrics["position_error_rms"], rtol=1e-12)
    # The 3-D path: the desired and actual points of the log, in metres.
    path = [ax for ax in tracking.axes if ax.name == "3d"][0]
    desired, actual = path.get_lines()[:2]
    np.testing.assert_array_equal(np.array(desired.get_data_3d()).T, log["p_desired"])
    np.testing.assert_array_equal(np.array(actual.get_data_3d()).T, log["p_measured"])

    # Torques: each panel's ratio to the effort limit of the URDF (80, 80, 200), and their largest
    # is metrics.json's torque_ratio_max (computed from the live servo's limits).
    limits = np.array([80.0, 80.0, 200.0])
    ratios = np.max(np.abs(log["tau"]), axis=0) / limits
    torque = pages.torque_page(run, 1)
    titles = [ax.get_title() for ax in torque.axes if ax.axison]
    for name, ratio, limit, unit, title in zip(("yaw", "pitch", "reach"), ratios, limits, ("N·m", "N·m", "N"), titles):
        assert title == f"{name}: max |τ| = {100 * ratio:.3g} % of the limit ({limit:g} {unit})"
    np.testing.assert_allclose(ratios.max(), metrics["torque_ratio_max"], rtol=1e-12)

    # Joint positions: the closest approach to the URDF's limits, per joint.
    lower, upper = np.array([-3.0, -2.0, 0.0]), np.array([3.0, 2.0, 0.3])
    margins = np.min(np.minimum(log["q"] - lower, upper - log["q"]), axis=0)
    positions = pages.joint_position_page(run, 1)
    titles = [ax.get_title() for ax in positions.axes if ax.axison]
    for title, margin, unit in zip(titles, margins, ("rad", "rad", "m")):
        assert title.endswith(f"closest {margin:.3g} {unit}"), title
    assert [ax.get_ylabel() for ax in positions.axes if ax.axison] == ["q, rad", "q, rad", "q, m"]

    # Metrics: metrics.json's values, exactly as json writes them.
    (page,) = pages.metrics_pages(run, 1)
    from matplotlib.table import Table

    (table,) = page.findobj(Table)
    cells = table.get_celld()
    shown = {cells[row, 0].get_text().get_text(): cells[row, 1].get_text().get_text() for row, _ in cells if row > 0}
    assert shown == {key: json.dumps(value) for key, value in metrics.items()}


def test_metric_tables_are_not_clipped(tmp_path, capsys):
    """Every cell's text of the metrics page of a real run lies inside its cell and inside the page
    (as matplotlib lays the text out); long cells wrap, identifiers and values stay whole."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.table import Table

    from opspace.reports.runs import read_run
    from opspace.reports.sections import scenario as pages

    run, _ = make_run(tmp_path, capsys)
    figures = list(pages.metrics_pages(read_run(run), 1))
    assert len(figures) == 1
    checked = 0
    for figure in figures:
        canvas = FigureCanvasAgg(figure)
        canvas.draw()
        renderer = canvas.get_renderer()
        page = figure.bbox
        for table in figure.findobj(Table):
            for (row, column), cell in table.get_celld().items():
                text = cell.get_text()
                extent, box = text.get_window_extent(renderer), cell.get_window_extent(renderer)
                # Inside the page and inside its own cell, to half a pixel of rounding (100 dpi).
                assert page.x0 - 0.5 <= extent.x0 and extent.x1 <= page.x1 + 0.5, text.get_text()
                assert page.y0 - 0.5 <= extent.y0 and extent.y1 <= page.y1 + 0.5, text.get_text()
                assert box.x0 - 0.5 <= extent.x0 and extent.x1 <= box.x1 + 0.5, (row, column, text.get_text())
                assert box.y0 - 0.5 <= extent.y0 and extent.y1 <= box.y1 + 0.5, (row, column, text.get_text())
                checked += 1
    metrics = json.loads((run / "metrics.json").read_text())
    assert checked == 5 * (len(metrics) + 1)  # every cell of the header and of each metric's row


def test_the_saved_scenario_gives_the_servo_s_directions_and_specification():
    """The tracking pages' rows and Ω, derived from a scenario alone (no plant), are the servo's:
    the servo the builder constructs from the same scenario, on every built-in scenario."""
    from opspace.diagrams.builder import controller_systems
    from opspace.diagrams.robot import make_controller_plant
    from opspace.diagrams.scenario import builtin_scenarios, load_scenario
    from opspace.reports.runs import RunModel

    for name in builtin_scenarios():
        scenario = load_scenario(name)
        model = RunModel(scenario)
        servo = controller_systems(scenario, make_controller_plant(scenario.robots)).servo
        assert model.task_frame_count == servo.task_frame_count, name
        assert model.augmented_object == servo.augmented_object, name
        for k in range(servo.operational_frames.num_frames):
            np.testing.assert_array_equal(model.operational_frames.rows(k), servo.operational_frames.rows(k))
            assert model.operational_frames.slices[k] == servo.operational_frames.slices[k], name
        # The same function on the same task-frame rotations: equal to rounding.
        for ours, theirs in zip(model.specification(), servo.specification()):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-15, err_msg=name)
