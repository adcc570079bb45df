"""Tools and wrist force sensors on a robot as downloaded (`robots[k].tool`), the refusal of force
control without a usable sensor, and force-loop chatter: its metric and the bound on k_f.

The user's arm is Universal Robots' UR5 URDF, unedited (tests/data/third_party/ur_description,
placeholder meshes as in test_user_robots.py); the tool (a 0.2 kg probe with a 15 mm tip sphere) is
mounted on its `ee_link` through `tool:` only.
"""

import dataclasses
import hashlib
import importlib.util
import pathlib

import numpy as np
import pytest
from pydrake.geometry import AddCompliantHydroelasticProperties, ProximityProperties, Role
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from opspace.diagrams import cli
from opspace.diagrams.builder import build_diagram
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import collect_log, compute_metrics, run_scenario, torque_sign_flip_fraction
from opspace.diagrams.scenario import load_scenario
from opspace.systems.operational_space import force_gain_limit

THIRD_PARTY = pathlib.Path(__file__).parent / "data" / "third_party"
UR5_URDF = "urdf/ur5_robot.urdf"
NORMAL = 5  # world z row of a [τ; f] wrench: the table's normal, force controlled
FORCE_TOLERANCE = 0.05  # the specification: the normal force within 5 % of its set-point
PATH_TOLERANCE = 0.010  # the specification: in-plane path error under 10 mm

# The probe: a uniform cylinder r = 0.03 m, L = 0.10 m, 0.2 kg along the tool's z (as the PUMA's):
# Ixx = Iyy = m (3r² + L²)/12, Izz = m r²/2 about its centre (0, 0, 0.05). Its tip sphere has the
# table's contact properties (combined point stiffness 1e5 N/m, Hunt–Crossley 10 s/m, μ = 0.2).
TOOL = """
  tool:
    name: probe
    parent_frame: ee_link
    X_PT: {rotation: !Rpy {deg: [0.0, 90.0, 0.0]}}
    mass: 0.2
    center_of_mass: [0.0, 0.0, 0.05]
    inertia: [2.11667e-4, 2.11667e-4, 9.0e-5, 0.0, 0.0, 0.0]
    geometries:
    - {name: probe_stem, shape: cylinder, size: [0.008, 0.085], X_TG: {translation: [0.0, 0.0, 0.0425]}}
    - name: probe_tip_sphere
      shape: sphere
      size: [0.015]
      X_TG: {translation: [0.0, 0.0, 0.1]}
      collision: __TIP_COLLISION__
      color: [0.85, 0.1, 0.1, 1.0]
      mu_static: 0.2
      mu_dynamic: 0.2
      point_contact_stiffness: 2.0e5
      hunt_crossley_dissipation: 10.0
      relaxation_time: 0.01
    X_TO: {translation: [0.0, 0.0, 0.1]}
"""

# The UR5 (world-joined by its own file, at the origin) presses its probe on the table (top at
# z = 0, x 0.15..0.95, y −0.6..0.6) and slides 0.2 m in +y, then 0.1 m in +x with a 10 -> 15 -> 10 N
# step. Initial configuration (Drake's InverseKinematics): tip 3 mm above contact at (0.45, −0.1),
# tool straight down; along the path σ_min(J) ≥ 0.24 and every joint ≥ 3.8 rad from its ±2π limits.
# Gains: k_p, k_v, k_vf as puma_surface_force; k_f = 10, half the sampled loop's limit (≈ 19.5 here,
# `force_gain_limit`; the PUMA scenario's 14 would leave a margin of 1.4 only).
UR5_SCENARIO = """
description: UR5 as downloaded, a probe on a wrist sensor added by `tool:`, pressing on a table
duration: __DURATION__
plant:
  time_step: 0.001
  discrete_contact_approximation: lagged
  contact_model: point
robots:
- name: ur5
  file: __URDF__
  package_paths: {ur_description: __ROOT__}
  initial_positions: [-0.457718, -1.3280007, 2.2042911, -2.4470816, -1.5707983, -0.4577161]
__TOOL__
directives:
- add_model:
    name: table
    file: package://opspace_models/table/table.sdf
- add_weld:
    parent: world
    child: table::top_surface
    X_PC:
      translation: [0.55, 0.0, 0.0]
operational_frames:
- frame: probe_tip
servo:
  tasks:
  - kp: [900.0]
    kv: [60.0]
    kf: [10.0]
    kvf: [80.0]
    force_directions: [vz]
trajectories:
- key_poses:
  - {time: 1.0, xyz: [0.45, -0.1, 0.015], rpy: [0.0, 3.141592653589793, 0.0]}
  - {time: 2.2, xyz: [0.45, 0.1, 0.015]}
  - {time: 2.6, xyz: [0.45, 0.1, 0.015]}
  - {time: 3.8, xyz: [0.55, 0.1, 0.015]}
forces:
- setpoints:
  - {time: 0.0, wrench: [0, 0, 0, 0, 0, 0.0]}
  - {time: 0.4, wrench: [0, 0, 0, 0, 0, -10.0]}
  - {time: 3.0, wrench: [0, 0, 0, 0, 0, -10.0]}
  - {time: 3.001, wrench: [0, 0, 0, 0, 0, -15.0]}
  - {time: 3.4, wrench: [0, 0, 0, 0, 0, -15.0]}
  - {time: 3.401, wrench: [0, 0, 0, 0, 0, -10.0]}
metrics:
  force_settle_time: 0.05
"""


def _placeholder_module():
    spec = importlib.util.spec_from_file_location("make_placeholder_meshes", THIRD_PARTY / "make_placeholder_meshes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def ur5(tmp_path_factory):
    """(package root, URDF) of the vendor's UR5 package with placeholder meshes, URDF unedited."""
    source = THIRD_PARTY / "ur_description"
    root = _placeholder_module().write_placeholder_meshes(source, source / UR5_URDF, tmp_path_factory.mktemp("ur5"))
    urdf = root / UR5_URDF
    assert hashlib.sha256(urdf.read_bytes()).digest() == hashlib.sha256((source / UR5_URDF).read_bytes()).digest()
    return root, urdf


def ur5_scenario(ur5, tmp_path, *, overrides=(), duration=4.3, tool=True, tip_collision=True, extra_directives=""):
    root, urdf = ur5
    text = UR5_SCENARIO.replace("__URDF__", str(urdf)).replace("__ROOT__", str(root))
    text = text.replace("__DURATION__", str(duration)).replace(
        "operational_frames:", extra_directives + "operational_frames:"
    )
    text = text.replace("__TOOL__", TOOL.replace("__TIP_COLLISION__", str(tip_collision).lower()) if tool else "")
    path = tmp_path / "ur5_probe.yaml"
    path.write_text(text)
    return load_scenario(str(path), list(overrides))


# ------------------------------------------------------------------------- the tool in both models


def test_tool_joins_the_controller_model_with_its_spatial_inertia(ur5, tmp_path):
    """The controller's model with the tool has the mass matrix of the bare arm plus the tool's
    J_Tᵀ M_T J_T (M_T its spatial inertia about the tool origin, from mass, centre of mass and
    central inertia by the parallel-axis theorem written out here), and the simulated plant has
    the same mass matrix: one function builds the tool into both. 1e-12: rounding only."""
    scenario = ur5_scenario(ur5, tmp_path)
    config = scenario.robots[0]
    with_tool = make_controller_plant(config)
    bare = make_controller_plant(dataclasses.replace(config, tool=None))
    q = np.asarray(config.initial_positions)
    context, bare_context = with_tool.CreateDefaultContext(), bare.CreateDefaultContext()
    with_tool.SetPositions(context, q)
    bare.SetPositions(bare_context, q)
    tool = with_tool.GetBodyByName("probe")
    X_WT = tool.EvalPoseInWorld(context)
    R = X_WT.rotation().matrix()
    m, c = 0.2, R @ np.array([0.0, 0.0, 0.05])
    I_cm = R @ np.diag([2.11667e-4, 2.11667e-4, 9.0e-5]) @ R.T
    skew = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M_T = np.block([[I_cm - m * skew @ skew, m * skew], [-m * skew, m * np.eye(3)]])  # about To, in W
    J_T = with_tool.CalcJacobianSpatialVelocity(
        context,
        JacobianWrtVariable.kV,
        tool.body_frame(),
        np.zeros(3),
        with_tool.world_frame(),
        with_tool.world_frame(),
    )
    expected = bare.CalcMassMatrix(bare_context) + J_T.T @ M_T @ J_T
    np.testing.assert_allclose(with_tool.CalcMassMatrix(context), expected, atol=1e-12)

    built = build_diagram(scenario=scenario)
    plant = built.plant
    plant_context = plant.CreateDefaultContext()
    np.testing.assert_allclose(
        plant.CalcMassMatrix(plant_context)[:6, :6], with_tool.CalcMassMatrix(context), atol=1e-12
    )


def _inspector(built):
    """SceneGraph's inspector of a built diagram's simulated plant."""
    context = built.plant.GetMyContextFromRoot(built.diagram.CreateDefaultContext())
    return built.plant.get_geometry_query_input_port().Eval(context).inspector()


def test_tool_frames_and_geometry(ur5, tmp_path):
    """The operational frame is at X_W,ee_link · X_PT · X_TO (rounding); the simulated plant has the
    tool's two collision shapes with the friction and stiffness of the config (read back from
    SceneGraph), the controller model no geometry at all; the sensor is the tool's weld."""
    scenario = ur5_scenario(ur5, tmp_path)
    built = build_diagram(scenario=scenario)
    plant, controller = built.plant, built.controller_plant
    context = controller.CreateDefaultContext()
    X_WP = controller.GetFrameByName("ee_link").CalcPoseInWorld(context)
    tool = scenario.robots[0].tool
    expected = X_WP @ tool.X_PT.GetDeterministicValue() @ tool.X_TO.GetDeterministicValue()
    X_WO = controller.GetFrameByName("probe_tip").CalcPoseInWorld(context)
    np.testing.assert_allclose(X_WO.GetAsMatrix4(), expected.GetAsMatrix4(), atol=1e-12)
    np.testing.assert_allclose(X_WO.rotation().matrix()[:, 2], [0, 0, -1], atol=1e-5)  # IK: pointing down
    assert not controller.geometry_source_is_registered()

    inspector = _inspector(built)
    probe = plant.GetBodyByName("probe")
    shapes = {inspector.GetName(g).split("::")[-1]: g for g in plant.GetCollisionGeometriesForBody(probe)}
    assert set(shapes) == {"probe_stem", "probe_tip_sphere"}
    tip = shapes["probe_tip_sphere"]
    properties = inspector.GetProximityProperties(tip)
    assert properties.GetProperty("material", "point_contact_stiffness") == 2.0e5
    assert properties.GetProperty("material", "relaxation_time") == 0.01
    friction = properties.GetProperty("material", "coulomb_friction")
    assert (friction.static_friction(), friction.dynamic_friction()) == (0.2, 0.2)
    assert inspector.GetShape(tip).radius() == 0.015
    visuals = inspector.GetGeometries(plant.GetBodyFrameIdOrThrow(probe.index()), Role.kIllustration)
    assert len(visuals) == 2
    joint = plant.GetJointByName("probe_sensor")
    assert joint.type_name() == "weld" and joint.parent_body().name() == "ee_link"


def test_a_tool_shape_can_be_compliant_hydroelastic(ur5, tmp_path):
    """`hydroelastic_modulus` makes the shape compliant-hydroelastic with that modulus and its
    resolution hint, as Drake's AddCompliantHydroelasticProperties writes them (compared with that
    function's own output on an empty property set)."""
    tip = "robots[0].tool.geometries[1]"
    overrides = [f"{tip}.hydroelastic_modulus=5.0e6", f"{tip}.resolution_hint=0.005"]
    built = build_diagram(scenario=ur5_scenario(ur5, tmp_path, overrides=overrides))
    inspector = _inspector(built)
    (tip,) = [
        g
        for g in built.plant.GetCollisionGeometriesForBody(built.plant.GetBodyByName("probe"))
        if inspector.GetName(g).endswith("probe_tip_sphere")
    ]
    properties = inspector.GetProximityProperties(tip)
    reference = ProximityProperties()
    AddCompliantHydroelasticProperties(0.005, 5.0e6, reference)
    for name in reference.GetPropertiesInGroup("hydroelastic"):
        assert properties.HasProperty("hydroelastic", name)
    assert properties.GetProperty("hydroelastic", "hydroelastic_modulus") == 5.0e6
    assert properties.GetProperty("hydroelastic", "resolution_hint") == 0.005


@pytest.mark.parametrize(
    "override, named",
    [
        ("robots[0].tool.parent_frame=tool0", "robots[0].tool.parent_frame='tool0' is not a frame of the robot"),
        ("robots[0].tool.name=ee_link", "robots[0].tool.name='ee_link' is empty or already a frame"),
        ("robots[0].tool.inertia=[1.0, 1.0, 3.0, 0.0, 0.0, 0.0]", "robots[0].tool.inertia=[1.0, 1.0, 3.0"),
        ("robots[0].tool.mass=-1.0", "robots[0].tool.mass=-1.0 must be >= 0"),
        (
            "robots[0].tool.center_of_mass=[0.0, .nan, 0.0]",
            "robots[0].tool.center_of_mass=[0.0, nan, 0.0] is not finite",
        ),
        ("robots[0].tool.geometries[0].shape=cone", "robots[0].tool.geometries[0].shape='cone'"),
        ("robots[0].tool.geometries[0].size=[0.01]", "robots[0].tool.geometries[0].size=[0.01]: a cylinder takes 2"),
        ("robots[0].tool.geometries[1].mu_static=-0.2", "robots[0].tool.geometries[1].mu_static=-0.2 must be >= 0"),
    ],
)
def test_bad_tool_settings_are_named(ur5, tmp_path, override, named):
    """Each bad tool setting is one ValueError naming it as written (a non-physical inertia:
    Izz > Ixx + Iyy breaks the triangle inequality)."""
    with pytest.raises(ValueError) as error:
        build_diagram(scenario=ur5_scenario(ur5, tmp_path, overrides=[override]))
    assert named in str(error.value) and "\n" not in str(error.value).strip()


# ------------------------------------------------------------------------- refusals of the sensor


def _stripped_puma(tmp_path) -> pathlib.Path:
    """The PUMA 560 with its tool and tip kept (mass, frames) but their collision shapes removed:
    the ft_sensor weld then has no contact geometry beyond it."""
    import re

    from opspace import models

    text = (pathlib.Path(models.PACKAGE_XML).parent / "puma560" / "puma560.urdf").read_text()
    for name in ("tool_sensor", "tool_stem", "tool_tip_sphere"):
        text, count = re.subn(rf'<collision name="{name}">.*?</collision>', "", text, flags=re.S)
        assert count == 1
    path = tmp_path / "puma_without_tool_collision.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "scenario, overrides, named",
    [
        # No sensor: today a zero measured wrench is wired in and the arm pushes (1 + k_f) F_d.
        ("puma_surface_force", ["robots[0].sensor_joint="], "robots[0].sensor_joint='' and no robots[0].tool"),
        # A moving joint's reaction is not the tool's wrench.
        ("puma_surface_force", ["robots[0].sensor_joint=joint6"], "robots[0].sensor_joint='joint6' is a revolute"),
        # Refused even without force control.
        ("puma_free_motion", ["robots[0].sensor_joint=nosuch"], "robots[0].sensor_joint='nosuch' is not a joint"),
        ("puma_surface_force", ["robots[0].sensor_joint=nosuch"], "robots[0].sensor_joint='nosuch' is not a joint"),
        # Contact would land before the sensor: it reads 0 while the table is pushed.
        ("puma_surface_force", ["robots[0].file=__STRIPPED__"], "robots[0].sensor_joint='ft_sensor': no contact"),
    ],
)
def test_force_control_without_a_usable_wrist_sensor_is_refused(tmp_path, capsys, scenario, overrides, named):
    """Each is one line on stderr naming the setting, exit status 2, nothing written."""
    overrides = [o.replace("__STRIPPED__", str(_stripped_puma(tmp_path))) for o in overrides]
    with pytest.raises(ValueError) as error:
        build_diagram(scenario=load_scenario(scenario, overrides))
    assert named in str(error.value)
    argv = ["run", scenario, "--out", str(tmp_path / "out")] + [a for o in overrides for a in ("--set", o)]
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("opspace: error:")]
    assert len(lines) == 1 and named in lines[0]
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_a_user_arm_needs_a_tool_with_contact_geometry(ur5, tmp_path):
    """The UR5 as downloaded has no sensor: its force task is refused without `tool:`, and with a
    tool none of whose shapes is a collision shape (contact would land on the arm, before the
    sensor); one line each, naming the setting."""
    with pytest.raises(ValueError, match=r"^robots\[0\]\.sensor_joint='' and no robots\[0\]\.tool: servo"):
        build_diagram(
            scenario=ur5_scenario(ur5, tmp_path, tool=False, overrides=["operational_frames[0].frame=ee_link"])
        )
    visual_only = ["robots[0].tool.geometries[0].collision=false"]
    with pytest.raises(ValueError, match=r"^robots\[0\]\.tool\.geometries: no contact geometry beyond the sensor"):
        build_diagram(scenario=ur5_scenario(ur5, tmp_path, tip_collision=False, overrides=visual_only))


# ------------------------------------------------------------------------- the user's arm pressing


def simulate_reading_contact(scenario):
    """Runs `scenario` step by step, reading the plant's contact results: (log, metrics, contact)
    with contact = time, the force the robot exerts on the table (world), the force the
    environment applies to the arm's bodies other than the probe (world), the contact pairs met."""
    built = build_diagram(scenario=scenario)
    plant = built.plant
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    root = simulator.get_mutable_context()
    plant_context = plant.GetMyContextFromRoot(root)
    table = plant.GetBodyByName("table_top", plant.GetModelInstanceByName("table")).index()
    h = scenario.plant.time_step
    arm = set(plant.GetBodyIndices(built.robots[0])) - {plant.GetBodyByName("probe").index()}
    robot = arm | {plant.GetBodyByName("probe").index()}
    time, force, on_arm, pairs = [], [], [], set()
    for k in range(1, int(round(scenario.duration / h)) + 1):
        simulator.AdvanceTo(k * h)
        results = plant.get_contact_results_output_port().Eval(plant_context)
        f, f_arm = np.zeros(3), np.zeros(3)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            pairs.add(frozenset((plant.get_body(a).name(), plant.get_body(b).name())))
            # contact_force() acts on body B; the robot's force on the table is that on the table.
            f += info.contact_force() if b == table else -info.contact_force() if a == table else 0.0
            if b in arm and a not in robot:
                f_arm += info.contact_force()
            elif a in arm and b not in robot:
                f_arm -= info.contact_force()
        time.append(root.get_time())
        force.append(f)
        on_arm.append(f_arm)
    built.simulator = simulator
    log = collect_log(built, scenario)
    metrics = compute_metrics(log, built, scenario, wall_time=1.0)
    contact = {"time": np.array(time), "force_on_table": np.array(force), "force_on_arm": np.array(on_arm)}
    return log, metrics, contact | {"pairs": pairs}


def constant_force_phases(scenario):
    """(start, end, normal force set-point) of each constant, non-zero set-point interval."""
    setpoints = scenario.forces[0].setpoints
    phases = [
        (a.time, b.time, -a.wrench[NORMAL])
        for a, b in zip(setpoints[:-1], setpoints[1:])
        if np.allclose(a.wrench, b.wrench) and a.wrench[NORMAL] != 0
    ]
    return phases + [(setpoints[-1].time, scenario.duration, -setpoints[-1].wrench[NORMAL])]


@pytest.fixture(scope="module")
def ur5_pressing(ur5, tmp_path_factory):
    scenario = ur5_scenario(ur5, tmp_path_factory.mktemp("pressing"))
    return scenario, *simulate_reading_contact(scenario)


@pytest.mark.slow
def test_user_arm_holds_the_normal_force_within_5_percent_against_contact_results(ur5_pressing):
    """Surface force control on the unedited UR5 with its `tool:`: in each constant set-point phase
    (10 N, the 15 N step, 10 N again), from `force_settle_time` = 50 ms on, the force the probe
    exerts on the table (the plant's contact results) is within the specification's 5 %, and so is
    the wrist sensor's reading the servo regulates. The probe tip is the only contact, so the
    sensor sees all of it (measured: ≤ 1.4 % error)."""
    scenario, log, metrics, contact = ur5_pressing
    assert contact["pairs"] == {frozenset(("probe", "table_top"))}
    assert metrics["bypassed_contact_force_max"] == 0.0
    time = contact["time"]
    np.testing.assert_allclose(log["time"][1:], time, atol=1e-9)  # the log sees every step
    truth = -contact["force_on_table"][:, 2]
    sensed = -log["force_measured"][1:, NORMAL]
    phases = constant_force_phases(scenario)
    assert [phase[2] for phase in phases] == [10.0, 15.0, 10.0]
    for start, end, setpoint in phases:
        mask = (time >= start + scenario.metrics.force_settle_time) & (time <= end)
        assert mask.sum() > 300
        np.testing.assert_allclose(truth[mask], setpoint, rtol=FORCE_TOLERANCE, err_msg=f"phase {start}-{end}")
        np.testing.assert_allclose(sensed[mask], setpoint, rtol=FORCE_TOLERANCE, err_msg=f"phase {start}-{end}")
        # The sensor (the probe's weld, tared for its weight) reads what the table feels: it neglects
        # only the probe's inertial force, 0.2 kg × the normal acceleration (0.05 N takes 0.25 m/s²).
        np.testing.assert_allclose(sensed[mask], truth[mask], atol=0.05, err_msg=f"phase {start}-{end}")
    assert metrics["force_error_max_after_settling"] < FORCE_TOLERANCE * 10.0


@pytest.mark.slow
def test_user_arm_tracks_the_path_in_the_plane_without_chatter(ur5_pressing):
    """The in-plane path error stays under the 10 mm specification over the whole run (measured
    2.3 mm, the largest while the probe falls onto the table), no command is clamped, and the
    chatter metric stays below its warning level: k_f = 10 is half the sampled loop's limit."""
    scenario, log, metrics, _ = ur5_pressing
    error = np.linalg.norm((log["p_desired"] - log["p_measured"])[:, :2], axis=1)
    assert error.max() < PATH_TOLERANCE
    np.testing.assert_allclose(metrics["position_error_max"], error.max(), rtol=1e-12)
    assert metrics["torque_saturated_fraction"] == 0.0
    assert metrics["torque_sign_flip_fraction"] < scenario.metrics.chatter_warning
    assert metrics["torque_chatter"] is False


# A shelf (a second table) 2 mm under the UR5's wrist housings, not under the probe (x < 0.38 m).
SHELF = """- add_model:
    name: shelf
    file: package://opspace_models/table/table.sdf
- add_weld:
    parent: world
    child: shelf::top_surface
    X_PC:
      translation: [-0.02, -0.1, 0.178]
"""


@pytest.mark.slow
def test_contact_that_bypasses_the_sensor_is_measured_and_warned(ur5, tmp_path, caplog):
    """With the shelf, the wrists land on it before the probe tip (3 mm above the table) reaches the
    table: the sensor sees only what reaches the probe, and the loop pushes on. The logged
    `bypassed_contact_force` equals the force the plant's contact results give on the arm's bodies
    other than the probe at every step (1e-9 N: the same contact forces, summed apart); once held it
    exceeds the 10 N set-point while the sensor reads less than it, and `run` warns."""
    scenario = ur5_scenario(ur5, tmp_path, duration=0.6, extra_directives=SHELF)
    log, metrics, contact = simulate_reading_contact(scenario)
    truth = np.linalg.norm(contact["force_on_arm"], axis=1)
    np.testing.assert_allclose(log["bypassed_contact_force"][1:, 0], truth, atol=1e-9)
    hold = contact["time"] > 0.5
    assert truth[hold].min() > 10.0 and -log["force_measured"][1:, NORMAL][hold].max() < 10.0
    assert metrics["bypassed_contact_force_max"] == truth.max()
    with caplog.at_level("WARNING", logger="opspace"):
        run_scenario(scenario)
    assert any("contact bypasses the wrist sensor" in r.getMessage() for r in caplog.records)


# ------------------------------------------------------------------------- chatter and the k_f bound


def test_torque_sign_flip_fraction_of_known_signals():
    """A command alternating every tick reverses at every interior tick (fraction 1); a smooth
    one only at its turning points (1 Hz sine and cosine over 2 s: 4 + 3 interior extrema among
    1999 interior ticks); steps below the threshold do not count."""
    t = np.arange(2001) * 1e-3
    limit = np.array([100.0, np.inf])
    alternating = np.stack([50 * (-1.0) ** np.arange(len(t)), np.zeros(len(t))], axis=1)
    assert torque_sign_flip_fraction(alternating, limit, 0.01) == 1.0
    smooth = np.stack([50 * np.sin(2 * np.pi * t), 20 * np.cos(2 * np.pi * t)], axis=1)
    assert torque_sign_flip_fraction(smooth, limit, 0.0) == 7 / 1999
    small = alternating * 0.009  # 0.9 N·m steps against a 1 N·m threshold
    assert torque_sign_flip_fraction(small, limit, 0.01) == 0.0


@pytest.mark.parametrize("ratio", [0.99, 1.01])
@pytest.mark.parametrize(
    "m, k_c, c, m_s, kvf", [(5.5, 1e5, 100.0, 0.2, 80.0), (11.0, 1e6, 0.0, 0.0, 30.0), (2.0, 3e5, 50.0, 1.0, 0.0)]
)
def test_force_gain_limit_is_where_the_sampled_loop_loses_stability(m, k_c, c, m_s, kvf, ratio):
    """The closed form against the roots of the loop's characteristic polynomial (numpy): 1 % below
    the limit every root is inside the unit circle, 1 % above one is outside, at ≈ −1."""
    h = 1e-3
    k_f = ratio * force_gain_limit(
        effective_mass=m, contact_stiffness=k_c, time_step=h, contact_damping=c, sensor_mass=m_s, kvf=kvf
    )
    a, e, mu, b = k_c * h * h / m, c * h / m, m_s / m, kvf * h
    roots = np.roots([1 + a + e, k_f * (a + e + mu) + b - e - 2, 1 - b - k_f * (e + 2 * mu), k_f * mu])
    largest = roots[np.argmax(np.abs(roots))]
    if ratio < 1:
        assert np.abs(roots).max() < 1.0
    else:
        assert abs(largest.imag) < 1e-9 and largest.real < -1.0  # a real root through −1: alternation


TOUCHING = (("probe", "probe_tip_sphere"), ("table_top", "top_collision"))


def _loop_parameters(scenario, built):
    """m (kg), k_c (N/m), c (N·s/m), m_s (kg) of the UR5's force loop at its initial configuration."""
    controller = built.controller_plant
    context = controller.CreateDefaultContext()
    J = built.servo.operational_frames.jacobian(context)
    m = 1.0 / (J @ np.linalg.solve(controller.CalcMassMatrix(context), J.T))[NORMAL, NORMAL]
    plant = built.plant
    inspector = _inspector(built)

    def material(body, geometry, name):
        """A contact property of the named collision shape, as SceneGraph holds it."""
        (found,) = [
            g
            for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(body))
            if inspector.GetName(g).endswith(geometry)
        ]
        return inspector.GetProximityProperties(found).GetProperty("material", name)

    # The shapes that touch: the probe's tip sphere and the table's top.
    k1, k2 = (material(*shape, "point_contact_stiffness") for shape in TOUCHING)
    d1, d2 = (material(*shape, "hunt_crossley_dissipation") for shape in TOUCHING)
    k_c = k1 * k2 / (k1 + k2)  # Drake's combination of point stiffnesses (springs in series)
    d = (k2 * d1 + k1 * d2) / (k1 + k2)  # and of Hunt–Crossley dissipations
    force = -scenario.forces[0].setpoints[-1].wrench[NORMAL]
    return m, k_c, d * force, plant.GetBodyByName("probe").default_mass()


@pytest.mark.slow
def test_force_gain_bound_separates_a_quiet_loop_from_chatter(ur5, tmp_path, caplog):
    """The UR5 pressing at 10 N (no slide), at k_f 15 % under and 20 % over `force_gain_limit` of
    its loop (m = 1/(J A⁻¹ Jᵀ)_zz of the controller model, k_c and c from the geometries' contact
    properties, m_s the probe, k_vf, h; limit ≈ 19.5). Under it: the command reverses on < 5 % of
    the ticks and the force is within 5 %; over it the loop alternates every step (measured:
    flips on 97 % of the ticks, torques ±150 N·m at the limits). The chatter metric is computed
    from every servo tick: a 2 ms log, which sees one phase only, reports the same value."""
    overrides = [
        "trajectories[0].key_poses=[{time: 1.0, xyz: [0.45, -0.1, 0.015], rpy: [0.0, 3.141592653589793, 0.0]}]"
    ]
    overrides += [
        "forces[0].setpoints=[{time: 0.0, wrench: [0, 0, 0, 0, 0, 0.0]}, {time: 0.4, wrench: [0, 0, 0, 0, 0, -10.0]}]"
    ]
    base = ur5_scenario(ur5, tmp_path, overrides=overrides, duration=1.2)
    m, k_c, c, m_s = _loop_parameters(base, build_diagram(scenario=base))
    kvf = base.servo.tasks[0].kvf[0]
    limit = force_gain_limit(
        effective_mass=m,
        contact_stiffness=k_c,
        time_step=base.plant.time_step,
        contact_damping=c,
        sensor_mass=m_s,
        kvf=kvf,
    )
    assert 15.0 < limit < 25.0  # the PUMA's k_f = 14 is within 30 % of it on this arm
    results = {}
    for name, k_f, period in (
        ("under", 0.85 * limit, 0.001),
        ("over", 1.2 * limit, 0.001),
        ("over_2ms", 1.2 * limit, 0.002),
    ):
        scenario = ur5_scenario(
            ur5,
            tmp_path,
            overrides=overrides + [f"servo.tasks[0].kf=[{k_f}]", f"logging.period={period}"],
            duration=1.2,
        )
        results[name] = run_scenario(scenario)
    under, over = results["under"].metrics, results["over"].metrics
    assert under["torque_sign_flip_fraction"] < 0.05 and not under["torque_chatter"]
    assert under["force_error_max_after_settling"] < FORCE_TOLERANCE * 10.0
    assert over["torque_sign_flip_fraction"] > 0.5 and over["torque_chatter"]
    warnings = [r.getMessage() for r in caplog.records if r.levelname == "WARNING" and "chatters" in r.getMessage()]
    assert len(warnings) == 2 and "torque_sign_flip_fraction=" in warnings[0]  # the two runs over the bound
    assert results["over_2ms"].metrics["torque_sign_flip_fraction"] == over["torque_sign_flip_fraction"]


def test_default_log_period_is_the_plant_step():
    """Every logged signal and metric sees each plant step unless the scenario asks otherwise."""
    scenario = load_scenario("puma_free_motion", ["plant.time_step=0.0005"])
    assert scenario.logging.period == 0.0005
    assert load_scenario("puma_free_motion", ["logging.period=0.004"]).logging.period == 0.004


@pytest.mark.slow
def test_puma_chatters_where_its_effective_mass_takes_the_bound_under_its_gain():
    """`puma_surface_force` at k_f = 30 (its own 14 is half the bound): along the +x slide the
    tip's effective mass m = 1/(J A⁻¹ Jᵀ)_zz falls from 10.6 to 8.0 kg, and `force_gain_limit` of
    the loop (tip sphere on the table, k_c = 10⁵ N/m, c = 10 s/m × 10 N, m_s = 0.2 kg, k_vf = 80/s)
    with it, through 30 at m ≈ 8.5 kg (t = 4.48 s). The command starts to flip at (nearly) every
    tick after that instant, within 0.1 s (measured 76 ms: just past the bound the alternating
    mode grows at a rate that starts from zero), and not before it: no 50 ms window before then
    flips on 90 % of its ticks (the 15 -> 10 N step at 4.2 s, at m = 9.5 kg and a bound of 33,
    rings with that lightly damped alternation, which decays)."""
    k_f = 30.0
    result = run_scenario(load_scenario("puma_surface_force", [f"servo.tasks[0].kf=[{k_f}]"]))
    log, built = result.log, result.built
    plant, frames = built.controller_plant, built.servo.operational_frames
    context = plant.CreateDefaultContext()
    time = log["time"]
    limit = np.zeros(len(time))
    for i, q in enumerate(log["q"]):
        plant.SetPositions(context, q)
        J = frames.jacobian(context)
        m = 1.0 / (J @ np.linalg.solve(plant.CalcMassMatrix(context), J.T))[NORMAL, NORMAL]
        limit[i] = force_gain_limit(
            effective_mass=m, contact_stiffness=1e5, time_step=1e-3, contact_damping=100.0, sensor_mass=0.2, kvf=80.0
        )
    crossing = time[np.flatnonzero(limit < k_f)[0]]
    assert 4.0 < crossing < 5.0  # on the +x slide
    lower, upper = built.servo.torque_limits
    step = np.diff(log["tau"], axis=0)
    large = np.abs(step) > 0.01 * upper
    flips = np.any((step[1:] * step[:-1] < 0) & large[1:] & large[:-1], axis=1)  # at time[1:-1]
    window = 50  # ticks: 50 ms
    share = np.convolve(flips, np.ones(window) / window, mode="valid")  # share[i]: ticks i+1 .. i+window
    onset = time[1 + np.flatnonzero(share > 0.9)[0]]
    assert 0.0 < onset - crossing < 0.1
