"""`opspace report RUN_DIR...`: a report of a user's own runs, drawn from the run folders alone."""

import json
import re
import shutil
import zlib

import numpy as np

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


def test_report_of_a_run_of_a_robot_we_do_not_ship(tmp_path, capsys):
    run, _ = make_run(tmp_path, capsys)
    code = cli.main(["report", str(run), "--out", str(tmp_path / "report")])
    assert code == 0, capsys.readouterr().err
    pdf = tmp_path / "report" / RUN_REPORT_FILE
    assert pdf.read_bytes().startswith(b"%PDF")
    assert page_count(pdf) == 3  # overview and metrics, paths, joints (no force control)
    text = pdf_text(pdf)
    metrics = json.loads((run / "metrics.json").read_text())
    for key, value in metrics.items():
        # Each metric's row shows metrics.json's value exactly (as json writes it).
        index = text.index(key)
        assert text[index + 1] == json.dumps(value), (key, text[index + 1], value)
    # The joints are named from the user's file, with their units.
    for name in ("yaw", "pitch", "reach"):
        assert name in text
    assert any("q, m or rad" in t for t in text) and any("x, m" in t for t in text)
    assert not list((tmp_path / "report").glob(".*partial"))


def test_the_report_reads_the_run_folder_alone(tmp_path, capsys):
    """With the robot's files gone the run folder still reports: its pages come from
    scenario.yaml, log.npz and metrics.json (joints then labelled by index)."""
    run, models = make_run(tmp_path, capsys)
    shutil.rmtree(models)
    code = cli.main(["report", str(run)])
    assert code == 0, capsys.readouterr().err
    pdf = run / RUN_REPORT_FILE
    assert page_count(pdf) == 3
    text = pdf_text(pdf)
    assert "q[2]" in text and "yaw" not in text
    log = np.load(run / "log.npz")
    assert log["q"].shape[1] == 3


def test_a_folder_that_is_not_a_run_is_one_line(tmp_path, capsys):
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "scenario.yaml").write_text("robots: []\n")
    code = cli.main(["report", str(tmp_path / "half"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "has no log.npz" in err[0] and "half" in err[0]
    assert not (tmp_path / "out").exists()
