"""Several arms on one object, in simulation: dual_puma_object and triple_planar_object."""

import numpy as np
import pytest

from diagrams.run import run_scenario
from diagrams.scenario import KeyPose, load_scenario
from systems.allocator import STATUS_EXACT, STATUS_SOFTENED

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
