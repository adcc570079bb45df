"""Robot files as vendors write them: a `world` link welding the file to the world, `drake:` tags.

The placement tests load world-joined files the way a scenario does and compare the bodies' poses
with X_WB composed by hand; the tag tests compare what the simulated plant (which loads a
rewritten copy whenever SceneGraph cannot take a mesh) read with what the controller's model
(which reads the user's file itself) read.
"""

import pathlib
import subprocess
import sys

import numpy as np
import pytest
from pydrake.common.schema import Rotation, Transform
from pydrake.geometry import Role
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from opspace.diagrams import meshes, model_xml
from opspace.diagrams.robot import add_robot, make_controller_plant
from opspace.diagrams.scenario import RobotConfig

INERTIA = '<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>'


def world_joined_arm(*, origin="0 0 0.2", world_joint="fixed") -> str:
    """A two-link arm whose file welds its base to a `world` link, as many vendors' URDFs do."""
    return f"""<?xml version="1.0"?>
<robot name="arm">
  <link name="world"/>
  <joint name="world_joint" type="{world_joint}">
    <parent link="world"/><child link="base_link"/><origin xyz="{origin}" rpy="0 0 0.3"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/>
  </joint>
  <link name="base_link">{INERTIA.format(m=2.0, i=0.02)}</link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/>
  </joint>
  <link name="upper">{INERTIA.format(m=1.0, i=0.01)}</link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="2"/>
  </joint>
  <link name="fore">{INERTIA.format(m=0.5, i=0.005)}</link>
  <joint name="flange_joint" type="fixed"><parent link="fore"/><child link="flange"/><origin xyz="0 0 0.3"/></joint>
  <link name="flange"/>
</robot>
"""


def transform(xyz, rpy_deg=(0.0, 0.0, 0.0)) -> Transform:
    value = Transform()
    value.translation = list(xyz)
    value.rotation = Rotation(RollPitchYaw(np.radians(rpy_deg)))
    return value


def body_pose(plant, context, instance_prefix: str, body: str) -> RigidTransform:
    instance = next(
        plant.GetModelInstanceByName(plant.GetModelInstanceName(i))
        for i in map(type(plant.world_body().model_instance()), range(plant.num_model_instances()))
        if plant.GetModelInstanceName(i).startswith(instance_prefix + "::")
    )
    return plant.GetBodyByName(body, instance).EvalPoseInWorld(context)


def simulated_plant(configs):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    for k, config in enumerate(configs):
        add_robot(plant, config, with_geometry=True, setting=f"robots[{k}]")
    plant.Finalize()
    return plant


# The file's own pose of base_link in its world: the world joint's origin.
X_FILE = RigidTransform(RollPitchYaw(0.0, 0.0, 0.3), [0.0, 0.0, 0.2])


@pytest.mark.parametrize("which", ["controller", "simulated"])
def test_two_world_joined_arms_stand_where_their_X_WB_puts_them(tmp_path, which):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(world_joined_arm())
    placements = [transform([0.5, -0.4, 0.0], [0, 0, 90]), transform([-0.5, 0.4, 0.1], [0, 10, -90])]
    configs = [RobotConfig(name=f"arm{k}", file=str(urdf), X_WB=X_WB) for k, X_WB in enumerate(placements)]
    plant = make_controller_plant(configs) if which == "controller" else simulated_plant(configs)
    context = plant.CreateDefaultContext()
    for k, X_WB in enumerate(placements):
        # X_WB places the file's own world frame: base_link at X_WB · X_file, exactly (a weld).
        expected = X_WB.GetDeterministicValue() @ X_FILE
        actual = body_pose(plant, context, f"arm{k}", "base_link")
        np.testing.assert_allclose(actual.GetAsMatrix4(), expected.GetAsMatrix4(), atol=1e-14)
    # Today's code ignored X_WB: both arms stood at X_file, one on top of the other.
    first, second = (body_pose(plant, context, f"arm{k}", "flange").translation() for k in range(2))
    assert np.linalg.norm(first - second) > 0.5


def test_base_frame_of_a_world_joined_file_lands_at_X_WB(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(world_joined_arm())
    X_WB = transform([0.3, 0.2, 0.75], [0, 0, 45])
    plant = make_controller_plant(RobotConfig(name="arm", file=str(urdf), base_frame="base_link", X_WB=X_WB))
    actual = body_pose(plant, plant.CreateDefaultContext(), "arm", "base_link")
    np.testing.assert_allclose(actual.GetAsMatrix4(), X_WB.GetDeterministicValue().GetAsMatrix4(), atol=1e-14)


def test_without_X_WB_a_world_joined_file_keeps_its_own_placement(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(world_joined_arm())
    plant = make_controller_plant(RobotConfig(name="arm", file=str(urdf)))
    actual = body_pose(plant, plant.CreateDefaultContext(), "arm", "base_link")
    np.testing.assert_allclose(actual.GetAsMatrix4(), X_FILE.GetAsMatrix4(), atol=1e-14)


def test_a_file_joined_to_the_world_by_a_moving_joint_is_not_silently_placed(tmp_path):
    urdf = tmp_path / "rail.urdf"
    urdf.write_text(world_joined_arm(world_joint="prismatic"))
    with pytest.raises(ValueError, match=r"^robots\[0\]\.X_WB: .*prismatic joint 'world_joint'") as error:
        make_controller_plant(RobotConfig(name="arm", file=str(urdf), X_WB=transform([1.0, 0.0, 0.0])))
    assert "\n" not in str(error.value)
    # Without a placement to honour, the rail is the robot's first joint, as the file says.
    plant = make_controller_plant(RobotConfig(name="arm", file=str(urdf)))
    assert plant.num_velocities() == 3


def test_base_frame_on_a_moving_link_of_a_world_joined_file_is_refused(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(world_joined_arm())
    with pytest.raises(ValueError, match=r"^robots\[0\]\.base_frame='upper' moves"):
        make_controller_plant(RobotConfig(name="arm", file=str(urdf), base_frame="upper"))


def test_an_sdformat_wrapper_including_a_world_joined_urdf_is_one_line(tmp_path):
    # Drake's SDFormat parser ends the process on an internal check for this include; the run
    # must refuse it before Drake sees it: one line, exit 2 (a subprocess, since a regression
    # would take the test process down).
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(world_joined_arm())
    wrapper = tmp_path / "wrapper.sdf"
    wrapper.write_text(
        '<?xml version="1.0"?><sdf version="1.9"><model name="cell">'
        "<include><uri>arm.urdf</uri><name>arm</name></include></model></sdf>"
    )
    scenario = tmp_path / "cell.yaml"
    scenario.write_text(f"robots:\n- file: {wrapper}\noperational_frames:\n- frame: flange\n")
    result = subprocess.run(
        [sys.executable, "-m", "opspace.diagrams.cli", "run", str(scenario), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "robots[0].file=" in lines[0] and "`world` link" in lines[0], lines
    assert not (tmp_path / "out").exists()


# --- drake: tags survive the rewrite the simulated plant loads ------------------------------------


def binary_stl(path: pathlib.Path) -> None:
    """A small tetrahedron as a binary STL (an STL collision mesh makes the simulated plant rewrite)."""
    v = np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]], dtype="<f4")
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    record = np.zeros(len(faces), dtype=[("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
    for k, face in enumerate(faces):
        record["vertices"][k] = v[list(face)]
    path.write_bytes(b"\0" * 80 + np.uint32(len(faces)).tobytes() + record.tobytes())


def tool_arm(*, declare_namespace: bool) -> str:
    xmlns = ' xmlns:drake="http://drake.mit.edu"' if declare_namespace else ""
    return f"""<?xml version="1.0"?>
<robot name="tool_arm"{xmlns}>
  <link name="base_link">{INERTIA.format(m=2.0, i=0.02)}
    <collision><geometry><mesh filename="base.stl"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="tool"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/>
  </joint>
  <link name="tool">{INERTIA.format(m=1.0, i=0.01)}
    <collision name="tip">
      <origin xyz="0 0 0.3"/><geometry><sphere radius="0.02"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="0.2"/>
        <drake:mu_static value="0.25"/>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="3e6"/>
        <drake:mesh_resolution_hint value="0.01"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <transmission name="shoulder_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_motor">
      <drake:rotor_inertia value="0.5"/>
      <drake:gear_ratio value="1.0"/>
    </actuator>
  </transmission>
</robot>
"""


@pytest.mark.parametrize("declare_namespace", [True, False])
def test_drake_tags_reach_the_simulated_plant(tmp_path, declare_namespace):
    binary_stl(tmp_path / "base.stl")
    urdf = tmp_path / "tool_arm.urdf"
    urdf.write_text(tool_arm(declare_namespace=declare_namespace))
    config = RobotConfig(name="arm", file=str(urdf))
    assert meshes.needs_rewrite(urdf, _package_map()), "the STL collision mesh must make the plant load a copy"

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    add_robot(plant, config, with_geometry=True)
    plant.Finalize()
    controller = make_controller_plant(config)

    # drake:rotor_inertia (reflected inertia ρ²·I_r = 0.5) is in both models' mass matrices.
    A_simulated = plant.CalcMassMatrix(plant.CreateDefaultContext())
    A_controller = controller.CalcMassMatrix(controller.CreateDefaultContext())
    np.testing.assert_allclose(A_simulated, A_controller, rtol=0, atol=1e-14)
    # The link's own inertia about the joint axis: I_yy + m·d² = 0.01 + 1·0 (the CoM is on the
    # joint's origin), so the reflected 0.5 stands out.
    np.testing.assert_allclose(A_simulated[0, 0], 0.01 + 0.5, atol=1e-14)

    # drake:proximity_properties: friction 0.2/0.25 and the compliant hydroelastic modulus.
    inspector = scene_graph.model_inspector()
    tip = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("tool"))
    assert len(tip) == 1
    properties = inspector.GetProximityProperties(tip[0])
    friction = properties.GetProperty("material", "coulomb_friction")
    assert (friction.dynamic_friction(), friction.static_friction()) == (0.2, 0.25)
    assert properties.GetProperty("hydroelastic", "hydroelastic_modulus") == 3e6
    assert properties.HasProperty("hydroelastic", "compliance_type")
    # The STL collision mesh was converted, not dropped.
    assert len(plant.GetCollisionGeometriesForBody(plant.GetBodyByName("base_link"))) == 1
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 2


def test_model_xml_round_trip_keeps_every_prefixed_name(tmp_path):
    source = tmp_path / "in.urdf"
    source.write_text(tool_arm(declare_namespace=True))
    copy = tmp_path / "out.urdf"
    model_xml.write(model_xml.parse(source), copy)
    text = copy.read_text()
    for name in ("drake:proximity_properties", "drake:mu_dynamic", "drake:rotor_inertia", 'xmlns:drake="'):
        assert text.count(name) == source.read_text().count(name), name
    assert "ns0:" not in text


def _package_map():
    from pydrake.multibody.parsing import PackageMap

    return PackageMap()
