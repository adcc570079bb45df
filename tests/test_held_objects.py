"""Several arms on one object, in simulation: dual_puma_object and triple_planar_object."""

import numpy as np
import pytest

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import KeyPose, load_scenario
from opspace.systems.allocator import STATUS_EXACT, STATUS_HELD, STATUS_INTERNAL_SOFTENED, STATUS_SOFTENED
from opspace.systems.servo import STATUS_TORQUE_SATURATED

pytestmark = pytest.mark.slow  # each test simulates seconds of a scenario

SCENARIOS = ["dual_puma_object", "triple_planar_object"]
SENSOR_TOLERANCE = 0.3  # N: the wrist sensors neglect the tools' inertial wrench (0.1-0.2 kg × ~1 m/s²)


@pytest.fixture(scope="module", params=SCENARIOS)
def held(request):
    return run_scenario(load_scenario(request.param))


def measured_internal_wrenches(result):
    """E W with W the wrenches the tools apply to the object, as their wrist sensors read them."""
    log, allocator = result.log, result.built.allocator
    frames = allocator.operational_frames
    rows, N = frames.rows(0), frames.num_frames
    internal = []
    for q, v, wrenches in zip(log["q"], log["v"], log["grasp_wrenches"]):
        *_, E = allocator.CalcKinematics(np.concatenate([q, v]))
        internal.append(E @ wrenches.reshape(N, 6)[:, rows].reshape(-1))
    return np.array(internal)


def test_the_object_follows_its_trajectory(held):
    """Augmented-object control (eq. 14 with Theorem 2's Λ⊕) tracks the object's pose to 0.05 mm
    and 0.1 mrad (measured); tolerance 0.2 mm and 0.5 mrad, for the 100 Hz model of arms moving
    at up to 0.4 m/s."""
    assert held.metrics["position_error_max"] < 2e-4
    assert held.metrics["rotation_error_max"] < 5e-4


def test_no_joint_exceeds_its_effort_limit_and_every_split_is_exact(held):
    assert held.metrics["torque_ratio_max"] < 1.0
    assert np.all(held.log["allocation_status"] == STATUS_EXACT)


def test_commanded_internal_wrenches_stay_within_their_bounds(held):
    lower, upper = held.built.allocator.internal_bounds
    internal = held.log["internal_wrench"]
    # OSQP's tolerance: 1e-6 absolute plus 1e-6 relative to the forces (tens of N).
    assert np.all(internal >= lower - 1e-4) and np.all(internal <= upper + 1e-4)


def test_measured_internal_wrenches_stay_within_their_bounds(held):
    """The squeeze (and twist) the tools really apply, from the wrist sensors, stay in the bounds
    from the second millisecond on, and match what the allocator commands within the sensors'
    tolerance once the start has settled (10 ms): the welds start unloaded (0 N), the first
    command loads them within a millisecond, overshooting by 0.33 N, 0.10 N, 0.02 N (dual)."""
    lower, upper = held.built.allocator.internal_bounds
    measured = measured_internal_wrenches(held)
    time = held.log["time"]
    after_start = time >= 0.002
    assert np.all(measured[after_start] >= lower - 0.5)
    assert np.all(measured[after_start] <= upper + 0.5)
    settled = time >= 0.01
    assert np.all(measured[settled] >= lower - SENSOR_TOLERANCE)
    assert np.all(measured[settled] <= upper + SENSOR_TOLERANCE)
    np.testing.assert_allclose(measured[settled], held.log["internal_wrench"][settled], atol=SENSOR_TOLERANCE)


def test_the_minimum_effort_split_uses_less_effort_than_each_arm_for_itself():
    """Without the allocator each effector applies its own dynamics and the first carries the load
    (the servo's natural split); the QP's split meets the same F⊕ with less effort Σ (Γ/τ_limit)²."""
    with_qp = run_scenario(load_scenario("dual_puma_object", ["duration=3.0"]))
    natural = run_scenario(load_scenario("dual_puma_object", ["duration=3.0", "allocator=null"]))
    limits = np.abs(with_qp.built.servo.torque_limits[1])

    def effort(result):
        return np.sum((result.log["tau"] / limits) ** 2, axis=1)

    late = with_qp.log["time"] > 0.01
    assert np.all(effort(with_qp)[late] <= effort(natural)[late] * (1 + 1e-6))
    assert np.mean(effort(with_qp)[late]) < 0.8 * np.mean(effort(natural)[late])  # measured: 0.5
    # Both track the object equally well: the split changes internal forces, not the motion.
    assert abs(with_qp.metrics["position_error_max"] - natural.metrics["position_error_max"]) < 2e-5


def test_a_request_beyond_the_arms_is_softened_within_the_limits_and_exact_again():
    """A key pose 0.25 m away reached in 0.25 s needs more than the PUMAs' joints can give: the
    allocator returns the closest split within the effort limits (status 1) on those ticks, never
    a torque beyond a limit, and exact splits (status 0) once the request is feasible again."""
    scenario = load_scenario("dual_puma_object", ["duration=1.5", "logging.period=0.001"])
    scenario.trajectories[0].key_poses = [
        KeyPose(time=0.25, xyz=[0.75, 0.25, 0.60], rpy=[0.0, 0.0, 0.0]),
        KeyPose(time=1.0, xyz=[0.75, 0.25, 0.60], rpy=[0.0, 0.0, 0.0]),
    ]
    result = run_scenario(scenario)
    status = result.log["allocation_status"]
    softened = np.flatnonzero(status == STATUS_SOFTENED)
    assert softened.size > 5  # the request was beyond the arms for a while
    lower, upper = result.built.servo.torque_limits
    tau = result.log["tau"]
    # Within the limits on every tick, to OSQP's tolerance (1e-5 N·m measured on softened ticks).
    assert np.all(tau <= upper + 1e-3) and np.all(tau >= lower - 1e-3)
    # Exact again after the last softened tick, and to the end.
    assert softened[-1] < len(status) - 100
    assert np.all(status[softened[-1] + 1 :] == STATUS_EXACT)


BOX_SIZE = (0.30, 0.20, 0.15)  # m, models/objects/box.sdf


def box_of_mass(folder, mass: float) -> str:
    """models/objects/box.sdf with another mass (uniform density: I = m/12 (b² + c²) per axis)."""
    a, b, c = BOX_SIZE
    inertia = [mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b)]
    path = folder / f"box_{mass:g}kg.sdf"
    path.write_text(
        f"""<?xml version="1.0"?>
<sdf version="1.9"><model name="box"><link name="box"><inertial><mass>{mass}</mass><inertia>
<ixx>{inertia[0]}</ixx><iyy>{inertia[1]}</iyy><izz>{inertia[2]}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>
</inertia></inertial></link></model></sdf>
"""
    )
    return str(path)


def test_status_and_metrics_describe_the_torque_the_plant_receives(tmp_path):
    """A 20 kg box. With the allocator the torque the plant receives peaks at 37 % of the limits
    (measured), so no sample is saturated (the servo's own Γ, which the allocator replaces, would
    be: 100 % of the samples were reported saturated). Without the allocator (each arm its own
    share, the first the load) the command is beyond the first arm's limits: status bit 0 is set
    on exactly the samples where the plant receives a torque clamped to a limit."""
    overrides = ["duration=0.2", f"object.file={box_of_mass(tmp_path, 20.0)}", "logging.period=0.001"]
    with_qp = run_scenario(load_scenario("dual_puma_object", overrides))
    assert with_qp.metrics["torque_ratio_max"] < 0.5
    assert with_qp.metrics["torque_saturated_fraction"] == 0.0
    assert np.all((with_qp.log["status"] & STATUS_TORQUE_SATURATED) == 0)
    natural = run_scenario(load_scenario("dual_puma_object", [*overrides, "allocator=null"]))
    lower, upper = natural.built.servo.torque_limits
    tau = natural.log["tau"]
    at_limit = np.any((tau >= upper) | (tau <= lower), axis=1)  # clamped: exactly at the limit
    saturated = (natural.log["status"] & STATUS_TORQUE_SATURATED) > 0
    assert saturated.mean() > 0.5
    np.testing.assert_array_equal(saturated, at_limit)
    assert natural.metrics["torque_saturated_fraction"] == saturated.mean()


@pytest.mark.slow
def test_a_box_far_beyond_reach_gets_a_fresh_command_within_the_limits_every_tick(tmp_path):
    """A 300 kg box: far beyond what two PUMAs lift. Every tick the allocator outputs a new split
    within the effort limits: status 1 (F⊕ softened) or 3 (the squeeze band softened too), never
    2 (a held, stale split: 1.6 s of them before), and the torque the plant receives never beyond a
    limit (to the last bit: the allocator puts Γ within them exactly). The box sags (0.76 m in
    2 s, measured): the arms sit at their limits, which is all they can do."""
    overrides = ["duration=0.5", f"object.file={box_of_mass(tmp_path, 300.0)}", "logging.period=0.001"]
    result = run_scenario(load_scenario("dual_puma_object", overrides))
    status = result.log["allocation_status"]
    assert not np.any(status == STATUS_HELD)
    assert np.any(status == STATUS_INTERNAL_SOFTENED) and np.all(status[1:] != STATUS_EXACT)
    lower, upper = result.built.servo.torque_limits
    tau = result.log["tau"]
    assert np.all(tau <= upper) and np.all(tau >= lower)
    assert result.metrics["effort_limited_fraction"] > 0.9


def test_effort_limits_stage_reports_the_torque_the_plant_receives():
    """The diagram's last stage: a command beyond a limit is clamped to it and sets bit 0; the
    servo's bit 0 (it clamped its own share) is passed on where the servo's Γ is the command, not
    where the allocator's replaces it; bit 1 (a non-finite input held) passes through. With
    clamp=False the command passes as it is, bit 0 still saying it is beyond a limit."""
    from opspace.diagrams.builder import EffortLimits

    lower, upper = np.array([-10.0, -5.0, -np.inf]), np.array([10.0, 5.0, np.inf])
    for clamp in (True, False):
        for controller_drives in (True, False):
            dut = EffortLimits(lower=lower, upper=upper, clamp=clamp, controller_drives=controller_drives)
            context = dut.CreateDefaultContext()
            servo_bit = STATUS_TORQUE_SATURATED if controller_drives else 0
            for command, controller, expected_bits in (
                ([12.0, -1.0, 1e6], 0, STATUS_TORQUE_SATURATED),
                ([3.0, -5.0, -1e6], STATUS_TORQUE_SATURATED, servo_bit),
                ([3.0, -6.0, 0.0], 2, 2 | STATUS_TORQUE_SATURATED),
                ([3.0, 2.0, 0.0], 2 | STATUS_TORQUE_SATURATED, 2 | servo_bit),
                ([3.0, 2.0, 0.0], 0, 0),
            ):
                dut.get_input_port(0).FixValue(context, command)
                dut.get_input_port(1).FixValue(context, [float(controller)])
                applied = dut.get_output_port(0).Eval(context)
                np.testing.assert_array_equal(applied, np.clip(command, lower, upper) if clamp else command)
                assert int(dut.get_output_port(1).Eval(context)[0]) == expected_bits


def _grasp_sensor_station():
    """dual_puma_object's simulated plant in a new builder, and each grasp's wrist sensor as
    (sensor joint, frame, offset)."""
    from pydrake.systems.framework import DiagramBuilder

    from opspace.diagrams.builder import AddScenarioPlant, operational_frames
    from opspace.systems.operational_frames import resolve_frame

    scenario = load_scenario("dual_puma_object")
    builder = DiagramBuilder()
    station = AddScenarioPlant(builder, scenario)
    plant = station.plant
    sensors = [
        (
            plant.GetJointByName(robot_config.wrist_sensor_joint, instance),
            resolve_frame(plant, frame_config.frame, plant.GetModelInstanceName(instance)),
            frame_config.offset,
        )
        for frame_config, robot_config, instance in zip(operational_frames(scenario), scenario.robots, station.robots)
    ]
    return builder, plant, sensors


def _after_holding(builder, seconds=0.3):
    """The root context after `seconds` of the unactuated arms holding the object under gravity
    (non-zero reactions at every sensor)."""
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    return simulator.get_context()


def test_one_system_of_grasp_sensors_gives_each_single_sensors_wrench_to_the_bit():
    """WristForceSensors reads the plant's lists once for every grasp; each of its wrenches is
    the one a lone WristForceSensor of that joint, frame and offset gives."""
    from opspace.systems.wrist_force_sensor import WristForceSensor, WristForceSensors

    builder, plant, sensors = _grasp_sensor_station()
    together = WristForceSensors.AddToBuilder(builder=builder, plant=plant, sensors=sensors)
    alone = [
        WristForceSensor.AddToBuilder(builder=builder, plant=plant, sensor_joint=j, frame=f, offset=o)
        for j, f, o in sensors
    ]
    for k, sensor in enumerate(alone):
        sensor.set_name(f"alone_{k}")  # the robots' sensor joints share a name
    root = _after_holding(builder)
    stacked = together.get_output_port().Eval(together.GetMyContextFromRoot(root))
    singles = np.concatenate([s.get_output_port().Eval(s.GetMyContextFromRoot(root)) for s in alone])
    assert np.linalg.norm(singles) > 1.0
    np.testing.assert_array_equal(stacked, singles)
    assert together.tool_masses == [s.tool_mass for s in alone]


def test_a_wrist_sensor_agrees_with_drakes_spatial_algebra():
    """The sensor's scalar arithmetic against Drake's own: the weld's reaction re-expressed in
    world (SpatialForce.Rotate) and shifted to O (SpatialForce.Shift), plus each carried
    body's weight shifted from its centre of mass; to 1e-12 relative (round-off)."""
    from pydrake.multibody.math import SpatialForce

    from opspace.systems.wrist_force_sensor import WristForceSensor, bodies_beyond

    builder, plant, sensors = _grasp_sensor_station()
    joint, frame, offset = sensors[0]
    sensor = WristForceSensor.AddToBuilder(builder=builder, plant=plant, sensor_joint=joint, frame=frame, offset=offset)
    root = _after_holding(builder)
    measured = sensor.get_output_port().Eval(sensor.GetMyContextFromRoot(root))

    context = plant.GetMyContextFromRoot(root)
    reaction = plant.get_reaction_forces_output_port().Eval(context)[int(joint.index())]
    X_WJc = plant.CalcRelativeTransform(context, plant.world_frame(), joint.frame_on_child())
    p_WO = plant.CalcPointsPositions(context, frame, np.reshape(offset, (3, 1)), plant.world_frame())[:, 0]
    total = reaction.Rotate(X_WJc.rotation()).Shift(p_WO - X_WJc.translation())
    g = plant.gravity_field().gravity_vector()
    for index in bodies_beyond(plant, joint):
        body = plant.get_body(index)
        p_WBcm = plant.EvalBodyPoseInWorld(context, body) @ body.CalcCenterOfMassInBodyFrame(context)
        weight = SpatialForce(np.zeros(3), body.default_mass() * g)
        total += weight.Shift(p_WO - p_WBcm)
    expected = total.get_coeffs()
    assert np.linalg.norm(expected) > 1.0
    np.testing.assert_allclose(measured, expected, rtol=0, atol=1e-12 * np.linalg.norm(expected))
