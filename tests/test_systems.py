"""Unit tests of the LeafSystems: build the device under test, fix its inputs, compare its outputs."""

import pathlib

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.estimator import DynamicParameterEstimator, DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig, resolve_frame
from opspace.systems.operational_space import operational_space_model
from opspace.systems.pose_trajectory_source import (
    MakeSampledPoseTrajectorySource,
    PoseTrajectory,
    PoseTrajectorySource,
    minimum_jerk,
)
from opspace.systems.servo import (
    DESIRED_MOTION_SIZE,
    STATUS_NON_FINITE_HELD,
    STATUS_TORQUE_SATURATED,
    OperationalSpaceServo,
    OperationalSpaceServoConfig,
    TaskGainsConfig,
)

TOOL_TIP = [OperationalFrameConfig(frame="tool_tip")]


def make_estimator(plant, rate=100.0):
    return DynamicParameterEstimator(plant=plant, frames=TOOL_TIP, config=DynamicParameterEstimatorConfig(rate=rate))


def forced_update(estimator, context):
    """Runs the estimator's update event (its initialization event, as the Simulator does)."""
    simulator = Simulator(estimator, context)
    simulator.Initialize()


def estimator_output(estimator, x, time=0.0):
    """The estimator's model after an update at state x (a forced unrestricted update)."""
    context = estimator.CreateDefaultContext()
    context.SetTime(time)
    estimator.get_estimated_state_input_port().FixValue(context, x)
    forced_update(estimator, context)
    return estimator.get_operational_model_output_port().Eval(context)


def test_estimator_output_is_the_operational_space_model_at_its_state(puma, puma_configurations):
    plant, context, frames = puma
    dut = make_estimator(plant)
    for q in puma_configurations[:3]:
        x = np.concatenate([q, np.full(6, 0.3)])
        model = estimator_output(dut, x, time=0.25)
        plant.SetPositions(context, q)
        expected = operational_space_model(
            time=0.25,
            q=q,
            A=plant.CalcMassMatrix(context),
            J=frames.jacobian(context),
            g=-plant.CalcGravityGeneralizedForces(context),
            epsilon=dut._epsilon,
        )
        assert model.time == 0.25
        for name in ("A", "J", "Lambda", "Jbar", "N_T", "g", "p"):
            np.testing.assert_allclose(getattr(model, name), getattr(expected, name), rtol=1e-12, atol=1e-12)


def test_estimator_keeps_its_last_model_on_a_non_finite_state(puma, puma_configurations):
    plant, *_ = puma
    dut = make_estimator(plant)
    context = dut.CreateDefaultContext()
    q = puma_configurations[0]
    dut.get_estimated_state_input_port().FixValue(context, np.concatenate([q, np.zeros(6)]))
    forced_update(dut, context)
    before = dut.get_operational_model_output_port().Eval(context)
    dut.get_estimated_state_input_port().FixValue(context, np.full(12, np.nan))
    forced_update(dut, context)
    after = dut.get_operational_model_output_port().Eval(context)
    np.testing.assert_array_equal(after.Lambda, before.Lambda)


def desired_motion_vector(X_WD, V=None, A=None):
    V = np.zeros(6) if V is None else V
    A = np.zeros(6) if A is None else A
    out = np.empty(DESIRED_MOTION_SIZE)
    out[0:9] = X_WD.rotation().matrix().reshape(-1)
    out[9:12] = X_WD.translation()
    out[12:18] = V
    out[18:24] = A
    return out


def forced_tick(servo, context):
    """One servo tick: Drake evaluates the servo's periodic discrete update at `context`."""
    context.SetDiscreteState(servo.EvalUniquePeriodicDiscreteUpdate(context))


def servo_update(servo, *, x, model, desired_motion, desired_wrench=None, measured_wrench=None):
    desired_wrench = np.zeros(6) if desired_wrench is None else desired_wrench
    measured_wrench = np.zeros(6) if measured_wrench is None else measured_wrench
    context = servo.CreateDefaultContext()
    servo.get_estimated_state_input_port().FixValue(context, x)
    servo.get_operational_model_input_port().FixValue(context, model)
    servo.get_desired_motion_input_port().FixValue(context, desired_motion)
    servo.get_desired_wrench_input_port().FixValue(context, desired_wrench)
    servo.get_measured_wrench_input_port().FixValue(context, measured_wrench)
    forced_tick(servo, context)
    return (
        servo.get_generalized_force_output_port().Eval(context),
        servo.get_operational_force_output_port().Eval(context),
        int(servo.get_status_output_port().Eval(context)[0]),
    )


def test_servo_torques_produce_the_commanded_operational_acceleration(puma, puma_configurations):
    """Eq. (5): with Λ̂ = Λ etc., Drake's forward dynamics under Γ gives ẍ = F* exactly.

    The reference is independent of the servo's arithmetic: Drake's articulated-body forward
    dynamics (continuous plant) under the servo's torque, and F* computed here from the pose error
    by Drake's AngleAxis.
    """
    plant, context, frames = puma
    kp, kv = 400.0, 40.0
    servo = OperationalSpaceServo(
        plant=plant,
        frames=TOOL_TIP,
        config=OperationalSpaceServoConfig(tasks=[TaskGainsConfig(kp=[kp], kv=[kv])], saturate_torques=False),
    )
    estimator = make_estimator(plant)
    rng = np.random.default_rng(7)
    for q in puma_configurations[:5]:
        v = rng.uniform(-0.5, 0.5, 6)
        x = np.concatenate([q, v])
        model = estimator_output(estimator, x)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        ((R_WE, p_WO),) = frames.poses(context)
        X_WD = RigidTransform(
            RotationMatrix(AngleAxis(0.05, [0.6, 0.0, 0.8])) @ RotationMatrix(R_WE), p_WO + [0.01, -0.02, 0.015]
        )
        V_d, A_d = rng.uniform(-0.2, 0.2, 6), rng.uniform(-1, 1, 6)
        Gamma, F, status = servo_update(servo, x=x, model=model, desired_motion=desired_motion_vector(X_WD, V_d, A_d))
        assert status == 0
        # Forward dynamics (articulated body algorithm) under Γ, applied as a generalized force:
        # the actuation port would clamp Γ to the effort limits.
        plant.get_actuation_input_port().FixValue(context, np.zeros(6))
        plant.get_applied_generalized_force_input_port().FixValue(context, Gamma)
        vdot = plant.EvalTimeDerivatives(context).get_vector().CopyToVector()[6:]
        xddot = frames.jacobian(context) @ vdot + frames.bias_acceleration(context)
        angle_axis = RotationMatrix(X_WD.rotation().matrix() @ R_WE.T).ToAngleAxis()
        error = np.concatenate([angle_axis.axis() * angle_axis.angle(), X_WD.translation() - p_WO])
        F_star = A_d + kp * error + kv * (V_d - frames.jacobian(context) @ v)
        # Rounding only: the servo and the reference share Drake's kinematics but not its dynamics.
        np.testing.assert_allclose(xddot, F_star, rtol=0, atol=1e-8 * np.abs(F_star).max())


def test_servo_holds_its_last_command_on_non_finite_inputs(puma, puma_configurations):
    plant, *_ = puma
    servo = OperationalSpaceServo(plant=plant, frames=TOOL_TIP, config=OperationalSpaceServoConfig())
    estimator = make_estimator(plant)
    q = puma_configurations[0]
    x = np.concatenate([q, np.zeros(6)])
    model = estimator_output(estimator, x)
    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, q)
    X = plant.GetFrameByName("tool_tip").CalcPoseInWorld(plant_context)
    context = servo.CreateDefaultContext()
    ports = {
        "x": servo.get_estimated_state_input_port(),
        "model": servo.get_operational_model_input_port(),
        "motion": servo.get_desired_motion_input_port(),
        "wrench": servo.get_desired_wrench_input_port(),
        "measured": servo.get_measured_wrench_input_port(),
    }
    ports["x"].FixValue(context, x)
    ports["model"].FixValue(context, model)
    ports["motion"].FixValue(context, desired_motion_vector(X))
    ports["wrench"].FixValue(context, np.zeros(6))
    ports["measured"].FixValue(context, np.zeros(6))

    def tick():
        forced_tick(servo, context)
        return servo.get_generalized_force_output_port().Eval(context).copy(), servo.get_status_output_port().Eval(
            context
        )[0]

    good, status = tick()
    assert status == 0 and np.all(np.isfinite(good))
    for port, bad in (("x", np.full(12, np.nan)), ("motion", np.full(DESIRED_MOTION_SIZE, np.nan))):
        ports[port].FixValue(context, bad)
        held, status = tick()
        np.testing.assert_array_equal(held, good)  # never NaN: the last finite command
        assert int(status) & STATUS_NON_FINITE_HELD
        ports["x"].FixValue(context, x)
        ports["motion"].FixValue(context, desired_motion_vector(X))


def test_servo_saturates_torques_at_the_effort_limits(puma, puma_configurations):
    plant, *_ = puma
    servo = OperationalSpaceServo(
        plant=plant, frames=TOOL_TIP, config=OperationalSpaceServoConfig(tasks=[TaskGainsConfig(kp=[1e6], kv=[0.0])])
    )
    q = puma_configurations[1]
    x = np.concatenate([q, np.zeros(6)])
    model = estimator_output(make_estimator(plant), x)
    X = RigidTransform(RollPitchYaw(0, 0, 0), [0.0, 0.9, 0.0])  # far away: an enormous command
    Gamma, _, status = servo_update(servo, x=x, model=model, desired_motion=desired_motion_vector(X))
    lower, upper = servo.torque_limits
    np.testing.assert_array_equal(upper, plant.GetEffortUpperLimits())
    assert np.all(Gamma <= upper) and np.all(Gamma >= lower)
    assert np.any(np.isclose(np.abs(Gamma), upper))
    assert status & STATUS_TORQUE_SATURATED


@pytest.mark.parametrize(
    "change, message",
    [
        ({"kp": [1.0, 2.0]}, r"servo.tasks\[0\].kp=\[1.0, 2.0\] has 2 values; give 1 or 6"),
        ({"kv": [-1.0]}, r"servo.tasks\[0\].kv=\[-1.0\] must be finite and non-negative"),
        ({"force_directions": ["fz"]}, r"direction='fz'"),
        ({"task_frame_rpy": [0.0, 0.0]}, r"task_frame_rpy=\[0.0, 0.0\]"),
    ],
)
def test_servo_rejects_bad_gains_naming_the_value(puma, change, message):
    plant, *_ = puma
    task = TaskGainsConfig(**change)
    with pytest.raises(ValueError, match=message):
        OperationalSpaceServo(plant=plant, frames=TOOL_TIP, config=OperationalSpaceServoConfig(tasks=[task]))


def test_unknown_operational_frame_is_named(puma):
    plant, *_ = puma
    with pytest.raises(ValueError, match=r"frame='gripper' is not a frame of the robot model"):
        make_estimator_with(plant, [OperationalFrameConfig(frame="gripper")])


@pytest.mark.parametrize(
    "file",
    [
        "package://opspace_models/iiwa14/iiwa14.urdf",  # two <frame>s; Drake adds a `<joint>_parent` frame per joint
        str(pathlib.Path(__file__).parent / "data" / "trees" / "arm7_gripper.urdf"),  # a mimic joint: `_F`/`_M` frames
    ],
)
def test_unknown_frame_hint_lists_the_frames_the_file_names(file):
    """The hint lists the file's own frames, read off the file here: its <frame>s, then its links in
    file order; none of Drake's (world, __model__, the frames Drake makes for joints)."""
    import xml.etree.ElementTree as ElementTree

    from opspace.diagrams.robot import make_parser, resolve_model_file

    plant = make_controller_plant(RobotConfig(name="left", file=file))
    root = ElementTree.parse(resolve_model_file(make_parser(plant), file)).getroot()
    expected = [f.get("name") for f in root.iter("frame")] + [
        link.get("name") for link in root.iter("link") if link.get("name") != "world"
    ]
    for model_instance in ("", "left"):
        with pytest.raises(ValueError, match=r"is not a frame of") as error:
            resolve_frame(plant, "gripper", model_instance)
        listed = str(error.value).split("(frames: ", 1)[1].rstrip(")").split(", ")
        assert listed == (expected if len(expected) <= 16 else expected[:16] + ["..."])


def make_estimator_with(plant, frames):
    return DynamicParameterEstimator(plant=plant, frames=frames, config=DynamicParameterEstimatorConfig())


def test_pose_trajectory_source_velocity_and_acceleration_are_derivatives_of_the_pose():
    poses = [
        RigidTransform(RollPitchYaw(0.1, 1.2, -0.3), [0.5, 0.1, 0.6]),
        RigidTransform(RollPitchYaw(-0.4, 1.7, 0.5), [0.7, -0.3, 0.4]),
        RigidTransform(RollPitchYaw(0.0, 2.0, 0.2), [0.6, 0.2, 0.3]),
    ]
    dut = PoseTrajectory(times=[0.0, 1.2, 2.0], poses=poses)
    h = 1e-5
    for t in np.linspace(0.05, 1.95, 23):
        now, before, after = dut.Evaluate(t), dut.Evaluate(t - h), dut.Evaluate(t + h)
        R = now[0:9].reshape(3, 3)
        # ω from dR/dt Rᵀ (skew), v from dp/dt; accelerations from the velocities. Central
        # differences: O(h²) ≈ 1e-10 truncation, ~1e-11/h rounding.
        dR = (after[0:9] - before[0:9]).reshape(3, 3) / (2 * h) @ R.T
        omega = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(now[12:15], omega, atol=1e-6)
        np.testing.assert_allclose(now[15:18], (after[9:12] - before[9:12]) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(now[18:24], (after[12:18] - before[12:18]) / (2 * h), atol=1e-5)
    # At rest at every key pose, and exactly there.
    for t, X in zip([0.0, 1.2, 2.0], poses):
        out = dut.Evaluate(t)
        np.testing.assert_allclose(out[9:12], X.translation(), atol=1e-12)
        np.testing.assert_allclose(out[0:9].reshape(3, 3), X.rotation().matrix(), atol=1e-12)
        np.testing.assert_allclose(out[12:24], 0.0, atol=1e-12)


def test_minimum_jerk_profile_is_rest_to_rest():
    assert minimum_jerk(0.0) == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(minimum_jerk(1.0), (1.0, 0.0, 0.0), atol=1e-15)
    np.testing.assert_allclose(minimum_jerk(0.5), (0.5, 1.875, 0.0), atol=1e-15)


def test_pose_sources_equal_the_trajectory_at_the_servo_ticks():
    """The Python source is exact at any time; the sampled C++ source at every tick, bit for bit."""
    poses = [
        RigidTransform(RollPitchYaw(0.1, 1.2, -0.3), [0.5, 0.1, 0.6]),
        RigidTransform(RollPitchYaw(-0.4, 1.7, 0.5), [0.7, -0.3, 0.4]),
    ]
    trajectory = PoseTrajectory(times=[0.2, 1.1], poses=poses)
    period, lookahead = 0.001, 0.001
    python_source = PoseTrajectorySource(trajectory=trajectory, lookahead=lookahead)
    sampled_source = MakeSampledPoseTrajectorySource(trajectory=trajectory, period=period, lookahead=lookahead)
    python_context, sampled_context = python_source.CreateDefaultContext(), sampled_source.CreateDefaultContext()
    for k in list(range(0, 1400, 7)) + [1099, 1100, 1101]:
        t = k * period
        python_context.SetTime(t)
        sampled_context.SetTime(t)
        expected = trajectory.Evaluate(t + lookahead)
        np.testing.assert_array_equal(python_source.get_output_port().Eval(python_context), expected)
        np.testing.assert_array_equal(sampled_source.get_output_port().Eval(sampled_context), expected)
