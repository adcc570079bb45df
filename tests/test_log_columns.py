"""log.npz names its columns (joints, frames, units) and `opspace export --csv` writes them labelled."""

import csv

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from opspace.diagrams import cli, export
from opspace.diagrams.log_columns import coordinate_names
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import load_scenario


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as stream:
        rows = list(csv.reader(stream))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.fixture(scope="module")
def surface_run(tmp_path_factory):
    """A short run of the force-controlled scenario through the command line, exported."""
    out = tmp_path_factory.mktemp("surface")
    assert cli.main(["run", "puma_surface_force", "--set", "duration=0.1", "--out", str(out), "--quiet"]) == 0
    assert cli.main(["export", str(out), "--csv"]) == 0
    return out


def test_the_log_names_the_joints_frames_and_units_of_its_columns(surface_run):
    log = np.load(surface_run / "log.npz")  # no pickles: the names are plain string arrays
    # The reference: the joints of the PUMA's URDF as Drake parses them, in position order.
    plant = make_controller_plant(load_scenario("puma_surface_force").robots)
    joints = sorted(
        (plant.get_joint(i) for i in plant.GetJointIndices() if plant.get_joint(i).num_positions() == 1),
        key=lambda joint: joint.position_start(),
    )
    names = [joint.name() for joint in joints]
    assert names == [f"joint{k}" for k in range(1, 7)]
    assert list(log["joint_names"]) == names and list(log["velocity_names"]) == names
    assert list(log["frame_names"]) == ["tool_tip"]
    columns, units = list(log["columns"]), list(log["units"])
    assert len(columns) == len(units)
    unit_of = dict(zip(columns, units))
    for name in names:  # every joint revolute: rad, rad/s, N·m
        assert (unit_of[f"q[{name}]"], unit_of[f"v[{name}]"], unit_of[f"tau[{name}]"]) == ("rad", "rad/s", "N·m")
    assert unit_of["time"] == "s"
    assert [unit_of[f"p_measured[tool_tip.{a}]"] for a in "xyz"] == ["m"] * 3
    wrench = [f"force_measured[tool_tip.{c}]" for c in ("tau_x", "tau_y", "tau_z", "f_x", "f_y", "f_z")]
    assert [unit_of[c] for c in wrench] == ["N·m"] * 3 + ["N"] * 3
    # Every column of every array is named exactly once, in order.
    widths = {key: (1 if log[key].ndim == 1 else log[key].shape[1]) for key in log.files if log[key].dtype.kind != "U"}
    assert len(columns) == len(set(columns)) == sum(widths.values())


def test_export_csv_holds_the_log_values_under_labelled_headers(surface_run):
    log = np.load(surface_run / "log.npz")
    headers, values = read_csv(surface_run / "log.csv")
    expected = [f"{c} ({u})" if u else str(c) for c, u in zip(log["columns"], log["units"])]
    assert headers == expected
    assert headers[:3] == ["time (s)", "q[joint1] (rad)", "q[joint2] (rad)"]
    assert "force_measured[tool_tip.f_z] (N)" in headers
    # Every value reads back to the same double (shortest round-trip repr): exact equality.
    column = {header: values[:, i] for i, header in enumerate(headers)}
    np.testing.assert_array_equal(column["time (s)"], log["time"])
    for k, name in enumerate(log["joint_names"]):
        np.testing.assert_array_equal(column[f"q[{name}] (rad)"], log["q"][:, k])
        np.testing.assert_array_equal(column[f"tau[{name}] (N·m)"], log["tau"][:, k])
    np.testing.assert_array_equal(column["force_measured[tool_tip.f_z] (N)"], log["force_measured"][:, 5])
    np.testing.assert_array_equal(column["status"], log["status"])


def test_several_robots_are_named_by_robot_and_the_allocator_by_component(tmp_path):
    out = tmp_path / "dual"
    assert cli.main(["run", "dual_puma_object", "--set", "duration=0.02", "--out", str(out), "--quiet"]) == 0
    log = np.load(out / "log.npz")
    assert list(log["joint_names"][:2]) == ["left/joint1", "left/joint2"]
    assert list(log["joint_names"][6:8]) == ["right/joint1", "right/joint2"]
    assert list(log["frame_names"]) == ["box"]  # the held object's operational point
    assert list(log["effector_names"]) == ["left/tool_tip", "right/tool_tip"]
    unit_of = dict(zip(log["columns"], log["units"]))
    assert unit_of["internal_wrench[squeeze_0_1]"] == "N" and unit_of["internal_wrench[twist_0_1]"] == "N·m"
    assert unit_of["effector_wrenches[right/tool_tip.f_z]"] == "N"
    assert unit_of["p_desired[box.x]"] == "m"
    headers, values = read_csv(export.export_csv(out))
    np.testing.assert_array_equal(values[:, headers.index("q[right/joint3] (rad)")], log["q"][:, 8])


SLIDER_BALL = """<?xml version="1.0"?>
<sdf version="1.7"><model name="slider_ball">
  <link name="base"/><link name="carriage"><inertial><mass>1</mass></inertial></link>
  <link name="wrist"><inertial><mass>1</mass></inertial></link>
  <link name="free"><inertial><mass>1</mass></inertial></link>
  <joint name="world_weld" type="fixed"><parent>world</parent><child>base</child></joint>
  <joint name="slide" type="prismatic"><parent>base</parent><child>carriage</child>
    <axis><xyz>1 0 0</xyz></axis></joint>
  <joint name="ball" type="ball"><parent>carriage</parent><child>wrist</child></joint>
</model></sdf>
"""


def test_coordinates_of_prismatic_ball_and_floating_joints_have_their_own_units():
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModelsFromString(SLIDER_BALL, "sdf")
    plant.Finalize()  # gives the free link a quaternion floating joint
    positions, velocities, position_kinds, velocity_kinds = coordinate_names(plant)
    # Drake's own names of the coordinates (its suffixes for joints of several coordinates).
    assert positions == plant.GetPositionNames(add_model_instance_prefix=False, always_add_suffix=False)
    assert velocities == plant.GetVelocityNames(add_model_instance_prefix=False, always_add_suffix=False)
    kind_q, kind_v = dict(zip(positions, position_kinds)), dict(zip(velocities, velocity_kinds))
    assert kind_q["slide"] == kind_v["slide"] == "length"
    # SDFormat's ball joint is Drake's BallRpyJoint: three angles, three angular rates.
    ball_q = [name for name in positions if name.startswith("ball_")]
    assert len(ball_q) == 3 and {kind_q[name] for name in ball_q} == {"angle"}
    # The floating joint: a unit quaternion (no unit) and a position; v = [ω; v].
    free_q = [kind_q[name] for name in positions if name.startswith("free_")]
    free_v = [kind_v[name] for name in velocities if name.startswith("free_")]
    assert free_q == ["unitless"] * 4 + ["length"] * 3
    assert free_v == ["angle"] * 3 + ["length"] * 3


def test_export_is_written_completely_or_not_at_all(surface_run, tmp_path, monkeypatch):
    target = tmp_path / "log.csv"
    target.write_text("previous\n")

    class FailingWriter:
        def __init__(self, stream):
            self.stream = stream

        def writerow(self, row):
            self.stream.write(",".join(row) + "\n")

        def writerows(self, rows):
            raise OSError("disk full")

    monkeypatch.setattr(export.csv, "writer", FailingWriter)
    with pytest.raises(OSError):
        export.export_csv(surface_run, target)
    assert target.read_text() == "previous\n"  # untouched
    assert [p.name for p in tmp_path.iterdir()] == ["log.csv"]  # no partial file left behind


def test_export_of_a_folder_without_a_log_is_one_line_exit_2(tmp_path, capsys):
    assert cli.main(["export", str(tmp_path), "--csv"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has no log.npz" in err
