"""Redundant manipulators (eq. 7-10, 13) on the 7-DoF iiwa: J̄, the null space, in simulation."""

import numpy as np
import pytest

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import RobotConfig, TrajectoryConfig, load_scenario
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.operational_space import dynamically_consistent_inverse, inverse_mass_matrix, kinetic_energy_matrix

IIWA = "package://opspace_models/iiwa14/iiwa14.urdf"


@pytest.fixture(scope="module")
def iiwa():
    plant = make_controller_plant(RobotConfig(file=IIWA))
    return plant, OperationalFrames(plant, [OperationalFrameConfig(frame="tool_tip")])


def test_dynamically_consistent_inverse_minimizes_kinetic_energy(iiwa):
    """q̇ = J̄ ẋ has the least kinetic energy ½ q̇ᵀ A q̇ of all q̇ with J q̇ = ẋ (eq. 8).

    Compared with the Moore–Penrose inverse and with inverses weighted by random SPD matrices, all
    of which also solve J q̇ = ẋ. Closed form: its energy is ½ ẋᵀ Λ ẋ. Tolerances: rounding.
    """
    plant, frames = iiwa
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(0)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    compared = 0
    for _ in range(40):
        plant.SetPositions(context, rng.uniform(lower, upper))
        A, J = plant.CalcMassMatrix(context), frames.jacobian(context)
        if np.linalg.svd(J, compute_uv=False)[-1] < 0.05:
            continue
        A_inv = inverse_mass_matrix(A)
        Lambda = kinetic_energy_matrix(J, A_inv, epsilon=1e-9)
        Jbar = dynamically_consistent_inverse(J, A_inv, Lambda)
        others = [np.linalg.pinv(J)]
        for _ in range(5):
            X = rng.normal(size=(7, 7))
            W_inv = np.linalg.inv(X @ X.T + 0.1 * np.eye(7))
            others.append(W_inv @ J.T @ np.linalg.inv(J @ W_inv @ J.T))
        for _ in range(5):
            xdot = rng.normal(size=6)
            qdot = Jbar @ xdot
            energy = 0.5 * qdot @ A @ qdot
            np.testing.assert_allclose(J @ qdot, xdot, atol=1e-9)
            np.testing.assert_allclose(energy, 0.5 * xdot @ Lambda @ xdot, rtol=1e-9)
            for inverse in others:
                other = inverse @ xdot
                np.testing.assert_allclose(J @ other, xdot, atol=1e-9)
                assert energy <= 0.5 * other @ A @ other * (1 + 1e-12)
                compared += 1
    assert compared > 500


def effector_accelerations(built, log):
    """ẍ over every plant step, from the logged states (as in test_decoupling)."""
    plant = built.controller_plant
    frames = OperationalFrames(plant, built.servo.operational_frames.configs)
    context = plant.CreateDefaultContext()
    h = np.diff(log["time"])
    result = []
    for k in range(len(h)):
        plant.SetPositions(context, log["q"][k])
        plant.SetVelocities(context, log["v"][k])
        result.append(
            frames.jacobian(context) @ (log["v"][k + 1] - log["v"][k]) / h[k] + frames.bias_acceleration(context)
        )
    return np.array(result)


def hold_with_posture_task(projector):
    """The iiwa holds its tool-tip pose while the null-space posture task swings its elbow."""
    scenario = load_scenario(
        "iiwa_redundant",
        [f"dextrous.projector={projector}", "estimator.rate=1000.0", "logging.period=0.001", "duration=1.5"],
    )
    scenario.trajectories = [TrajectoryConfig()]  # hold the initial pose
    return run_scenario(scenario)


@pytest.fixture(scope="module")
def consistent():
    return hold_with_posture_task("dynamically_consistent")


@pytest.fixture(scope="module")
def inconsistent():
    return hold_with_posture_task("pseudo_inverse")


@pytest.mark.slow
def test_null_space_torques_move_the_joints_but_not_the_effector(consistent):
    """Γ = Jᵀ F + [I − Jᵀ J̄ᵀ] Γ₀ (eq. 9): the posture torques (up to ~85 N·m) move the joints by
    more than 0.5 rad while the effector does not accelerate. What leaks is the model being one
    1 ms step old while the joints move at ~2 rad/s: measured 0.39 m/s² and 1.3 rad/s² at the
    peak, 2 mm/s² median. Tolerance: 1 m/s², 3 rad/s²; the effector stays within 1 mm, 3 mrad."""
    log = consistent.log
    assert np.abs(log["q"] - log["q"][0]).max() > 0.5
    assert np.abs(log["null_space_torque"]).max() > 50.0
    xddot = effector_accelerations(consistent.built, log)
    assert np.linalg.norm(xddot[:, 3:], axis=1).max() < 1.0
    assert np.linalg.norm(xddot[:, :3], axis=1).max() < 3.0
    assert consistent.metrics["position_error_max"] < 1e-3
    assert consistent.metrics["rotation_error_max"] < 3e-3


@pytest.mark.slow
def test_an_inconsistent_projector_disturbs_the_effector(consistent, inconsistent):
    """The same posture torques projected with I − J⁺J (kinematic, not dynamically consistent)
    accelerate the effector: over 100 times more than with N_T, and off by centimetres."""
    consistent_peak = np.linalg.norm(effector_accelerations(consistent.built, consistent.log)[:, 3:], axis=1).max()
    inconsistent_peak = np.linalg.norm(
        effector_accelerations(inconsistent.built, inconsistent.log)[:, 3:], axis=1
    ).max()
    assert inconsistent_peak > 100 * consistent_peak
    assert inconsistent.metrics["position_error_max"] > 10 * consistent.metrics["position_error_max"]
    assert inconsistent.metrics["position_error_max"] > 0.01


@pytest.mark.parametrize(
    "overrides, settles",
    [
        ([], True),  # posture task + null-space damping (the scenario as shipped)
        (["dextrous=null", "servo.null_space_damping=10.0"], True),  # eq. (10) damping only
        (["dextrous=null", "servo.null_space_damping=0.0"], False),  # no dissipation in the null space
    ],
)
@pytest.mark.slow
def test_dissipative_null_space_forces_make_the_whole_arm_settle(overrides, settles):
    """After the effector's trajectory ends (4.5 s), the effector is at rest either way; the joints
    settle only with dissipative null-space forces (eq. 10): without them the self-motion the
    trajectory excited goes on (measured ~1.8 rad/s after 5 s)."""
    result = run_scenario(load_scenario("iiwa_redundant", overrides))
    time, v = result.log["time"], result.log["v"]
    late = time > 5.5
    assert result.metrics["position_error_max"] < 1e-2  # the effector tracks in every case
    if settles:
        assert np.abs(v[late]).max() < 1e-2
    else:
        assert np.abs(v[late]).max() > 0.1


@pytest.mark.slow
def test_iiwa_redundant_tracks_with_the_posture_task():
    result = run_scenario(load_scenario("iiwa_redundant"))
    metrics = result.metrics
    # 6-D tracking with a 100 Hz model while the null space works: under 1 mm and 10 mrad.
    assert metrics["position_error_max"] < 1e-3 and metrics["rotation_error_max"] < 1e-2
    assert metrics["torque_ratio_max"] < 1.0 and metrics["joint_limit_margin_min"] > 0.1
    # The posture task pulls joint 1 toward its 0.6 rad target within the null space.
    assert result.log["q"][-1, 0] > 0.15
