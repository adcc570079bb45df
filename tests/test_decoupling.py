"""Dynamic decoupling (eq. 5) and the two-level architecture, measured in simulation."""

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator

from opspace.diagrams.builder import build_diagram
from opspace.diagrams.run import collect_log, run_scenario, simulate
from opspace.diagrams.scenario import KeyPose, TrajectoryConfig, load_scenario
from opspace.systems.operational_frames import OperationalFrames

CONFIGURATIONS = [
    [0.0, 0.7854, -3.1416, 0.0, 0.7854, 0.0],
    [0.5, 0.6, -2.8, 0.3, 0.8, 0.2],
    [-0.4, 0.9, -3.4, -0.2, 1.0, -0.3],
]
STEP = np.array([0.004, -0.006, 0.008])  # a 1 cm step of the operational point, m


def operational_accelerations(plant, frames, log):
    """ẍ_k = J(q_k) v̇_k + J̇(q_k, v_k) v_k with v̇_k = (v_{k+1} − v_k)/h: the plant's own step."""
    context = plant.CreateDefaultContext()
    t, q, v = log["time"], log["q"], log["v"]
    h = np.diff(t)
    result = []
    for k in range(len(t) - 1):
        plant.SetPositions(context, q[k])
        plant.SetVelocities(context, v[k])
        vdot = (v[k + 1] - v[k]) / h[k]
        result.append(frames.jacobian(context) @ vdot + frames.bias_acceleration(context))
    return np.array(result)


def random_configurations(plant, frames, count, seed):
    rng = np.random.default_rng(seed)
    context = plant.CreateDefaultContext()
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    found = []
    while len(found) < count:
        q = rng.uniform(lower + 0.2, upper - 0.2)
        plant.SetPositions(context, q)
        if np.linalg.svd(frames.jacobian(context), compute_uv=False)[-1] > 0.15:
            found.append((q, rng.uniform(-0.5, 0.5, 6)))
    return found


@pytest.mark.slow
def test_measured_operational_acceleration_equals_the_commanded_F_star_at_several_configurations():
    """Eq. (5) in simulation: one step of the simulated (SAP, discrete) plant from (q, v) under the
    servo's first command produces ẍ = F* = K_p e + K_v (ẋ_d − ẋ), with F* computed here from the
    pose error by Drake's AngleAxis. The model is current for that first command, so what remains
    is rounding: 1e-9 of |F*|. The commands stay inside the effort limits (checked)."""
    kp, kv = 400.0, 40.0
    scenario = load_scenario("puma_free_motion", ["estimator.rate=1000.0"])
    plant = build_diagram(scenario=scenario).controller_plant
    frames = OperationalFrames(plant, scenario.operational_frames)
    R_offset = RollPitchYaw([0.02, -0.03, 0.01]).ToRotationMatrix()
    p_offset = np.array([0.004, -0.003, 0.005])
    for q0, v0 in random_configurations(plant, frames, 6, seed=11):
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, q0)
        plant.SetVelocities(context, v0)
        ((R_WE, p_WO),) = frames.poses(context)
        R_WD = R_offset @ RotationMatrix(R_WE)
        scenario.robots[0].initial_positions = list(q0)
        scenario.trajectories = [
            TrajectoryConfig(
                start_at_initial_pose=False,
                key_poses=[KeyPose(time=0.0, xyz=list(p_WO + p_offset), rpy=list(RollPitchYaw(R_WD).vector()))],
            )
        ]
        built = build_diagram(scenario=scenario)
        simulator = Simulator(built.diagram)
        root = simulator.get_mutable_context()
        built.plant.SetVelocities(built.plant.GetMyMutableContextFromRoot(root), built.robots[0], v0)
        simulator.Initialize()
        h = scenario.plant.time_step
        simulator.AdvanceTo(h)
        v1 = built.plant.GetVelocities(built.plant.GetMyContextFromRoot(root), built.robots[0])
        status = built.servo.get_status_output_port().Eval(built.servo.GetMyContextFromRoot(root))
        assert status[0] == 0  # no saturation, no held command
        J = frames.jacobian(context)
        xddot = J @ (v1 - v0) / h + frames.bias_acceleration(context)
        angle_axis = (R_WD @ RotationMatrix(R_WE).inverse()).ToAngleAxis()
        error = np.concatenate([angle_axis.axis() * angle_axis.angle(), p_offset])
        F_star = kp * error - kv * (J @ v0)
        np.testing.assert_allclose(xddot, F_star, rtol=0, atol=1e-9 * np.abs(F_star).max())


def test_decoupling_holds_along_a_trajectory_with_the_model_one_step_old():
    """With k_p = k_v = 0 the command is F* = ẍ_d of the trajectory; the arm must produce it.

    The estimator runs beside the servo (Fig. 2): even at 1 kHz the model a servo tick uses was
    evaluated one 1 ms plant step earlier. Over 1 ms at ~1 rad/s the gravity torque moves by
    ~0.04 N·m, ~1e-2 m/s² at the tool; so the tolerance is 2% of max |F*| (0.7 m/s² here) plus
    1e-3 m/s². Measured: 0.009 m/s².
    """
    scenario = load_scenario(
        "puma_free_motion",
        ["servo.tasks[0].kp=[0.0]", "servo.tasks[0].kv=[0.0]", "estimator.rate=1000.0", "logging.period=0.001"],
    )
    scenario.robots[0].initial_positions = CONFIGURATIONS[1]
    scenario.duration = 0.4
    built = build_diagram(scenario=scenario)
    simulate(built, scenario.duration)
    log = collect_log(built, scenario)
    frames = OperationalFrames(built.controller_plant, scenario.operational_frames)
    xddot = operational_accelerations(built.controller_plant, frames, log)
    F_star = log["desired_acceleration"][:-1]  # ẍ_d at the start of each plant step
    assert np.abs(F_star).max() > 0.5  # the trajectory does accelerate (m/s², rad/s²)
    np.testing.assert_allclose(xddot, F_star, rtol=0, atol=0.02 * np.abs(F_star).max() + 1e-3)


def step_scenario(q0, *, estimator_rate=1000.0):
    scenario = load_scenario(
        "puma_free_motion",
        [
            "servo.tasks[0].kp=[100.0]",
            "servo.tasks[0].kv=[20.0]",
            f"estimator.rate={estimator_rate}",
            "logging.period=0.001",
        ],
    )
    scenario.robots[0].initial_positions = list(q0)
    scenario.duration = 0.8
    built = build_diagram(scenario=scenario)  # only to find the initial pose
    X = built.controller_plant.GetFrameByName("tool_tip").CalcPoseInWorld(built.controller_plant.CreateDefaultContext())
    scenario.trajectories = [
        TrajectoryConfig(
            start_at_initial_pose=False,
            key_poses=[KeyPose(time=0.0, xyz=list(X.translation() + STEP), rpy=None)],
        )
    ]
    return scenario


@pytest.fixture(scope="module")
def step_responses():
    return [run_scenario(step_scenario(q0)).log for q0 in CONFIGURATIONS]


@pytest.mark.slow
def test_step_responses_from_different_configurations_coincide(step_responses):
    """Decoupled, every configuration is the same unit mass: e(t) is one curve.

    Reference: the critically damped response e(t) = Δ (1 + ωt) e^(−ωt), ω = 10 rad/s. The 1 ms
    zero-order hold and the plant's semi-implicit Euler step differ from it by O(ωh) = 1%, so the
    tolerance is 1% of |Δ| (measured: 0.25%).
    """
    omega = 10.0
    for log in step_responses:
        t = log["time"]
        error = log["p_desired"] - log["p_measured"]
        closed_form = np.outer((1 + omega * t) * np.exp(-omega * t), STEP)
        np.testing.assert_allclose(error, closed_form, rtol=0, atol=0.01 * np.linalg.norm(STEP))
    first = step_responses[0]["p_desired"] - step_responses[0]["p_measured"]
    for log in step_responses[1:]:
        # The configurations differ; the responses must not. What can differ is the one-step-old
        # model's error (Λ, p move by ~1e-3 per ms here): 0.1% of the step (measured: 0.008%).
        np.testing.assert_allclose(
            log["p_desired"] - log["p_measured"], first, rtol=0, atol=0.001 * np.linalg.norm(STEP)
        )


@pytest.mark.slow
def test_step_responses_travel_straight_lines(step_responses):
    direction = STEP / np.linalg.norm(STEP)
    for log in step_responses:
        travel = log["p_measured"] - log["p_measured"][0]
        along = travel @ direction
        across = np.linalg.norm(travel - np.outer(along, direction), axis=1)
        # Off the line by less than 0.1% of the step (what couples directions is only the model being
        # one step old; measured 0.025%), and the orientation held to 0.1 mrad (measured 0.01).
        assert across.max() < 0.001 * np.linalg.norm(STEP)
        assert along[-1] == pytest.approx(np.linalg.norm(STEP), rel=0.01)
        assert log["rotation_error"].max() < 1e-4


def test_estimator_output_changes_only_at_its_update_times():
    rate = 50.0
    scenario = load_scenario("puma_free_motion", [f"estimator.rate={rate}"])
    built = build_diagram(scenario=scenario)
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    estimator_context = built.estimator.GetMyContextFromRoot(simulator.get_context())
    port = built.estimator.get_operational_model_output_port()
    previous = None
    for t in np.arange(0.0005, 0.2, 0.003):
        simulator.AdvanceTo(t)
        model = port.Eval(estimator_context)
        last_update = np.floor(t * rate) / rate
        assert model.time == pytest.approx(last_update, abs=1e-12)
        if previous is not None and previous.time == model.time:
            np.testing.assert_array_equal(model.Lambda, previous.Lambda)  # held, bit for bit
        elif previous is not None:
            assert not np.array_equal(model.q, previous.q)  # the arm moved: a new evaluation
        previous = model


@pytest.mark.slow
def test_tracking_degrades_gracefully_with_the_estimator_rate():
    """The two-level split: at a fixed 1 kHz servo, lower estimator rates cost some accuracy.

    Not a tolerance on a number the paper gives: a property that must hold. At 1000 Hz the model is
    current; at 10 Hz it lags by up to 100 ms of motion, so the error may not be smaller.
    """
    errors = {}
    for rate in (1000.0, 10.0):
        scenario = load_scenario("puma_free_motion", [f"estimator.rate={rate}"])
        scenario.duration = 3.0
        errors[rate] = run_scenario(scenario).metrics["position_error_max"]
    assert errors[1000.0] <= errors[10.0]
    assert errors[1000.0] < 5e-4  # with a current model the free motion is tracked within 0.5 mm
