"""dual_arm_gripper_object: two world-joined vendor-style files placed by X_WB, one of them a
redundant arm with a mimic-joint gripper, carrying one box (issue 8's scenario)."""

import numpy as np
import pytest

from opspace.diagrams.builder import initial_frame_poses, object_frames
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario
from opspace.systems.operational_frames import OperationalFrames

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def carried():
    return run_scenario(load_scenario("dual_arm_gripper_object"))


@pytest.mark.slow
def test_the_box_follows_its_trajectory_within_a_millimetre(carried):
    # Measured 0.035 mm (max) and 0.017 mm (rms) with the 100 Hz model; the bound is 1 mm.
    assert carried.metrics["position_error_max"] < 1e-3
    # 2.6 mrad about the grasp line at the 100 Hz model (0.46 mrad with the estimator at 1 kHz):
    # bound 5 mrad.
    assert carried.metrics["rotation_error_max"] < 5e-3


@pytest.mark.slow
def test_no_limit_is_exceeded(carried):
    metrics = carried.metrics
    assert metrics["torque_ratio_max"] < 1.0 and metrics["effort_limited_fraction"] == 0.0
    # Every joint with limits stays inside them: the arms' joints, and the gripper's fingers
    # (0 to 40 mm), which move no operational frame and are reported on their own.
    assert metrics["joint_limit_margin_min"] > 0.0
    assert metrics["off_chain_joint_limit_margin_min"] > 0.0
    assert metrics["non_finite_held_samples"] == 0


@pytest.mark.slow
def test_each_arm_stands_at_its_X_WB(carried):
    built, scenario = carried.built, load_scenario("dual_arm_gripper_object")
    plant = built.plant
    context = plant.GetMyContextFromRoot(built.simulator.get_context())
    for instance, config, base in zip(built.robots, scenario.robots, ("base_link", "iiwa_link_0")):
        # Both files' world joints have the identity origin: the base link is at X_WB, exactly.
        X_WB = config.X_WB.GetDeterministicValue()
        actual = plant.GetBodyByName(base, instance).EvalPoseInWorld(context)
        np.testing.assert_allclose(actual.GetAsMatrix4(), X_WB.GetAsMatrix4(), atol=1e-14)


@pytest.mark.slow
def test_the_mimic_finger_follows_its_leader_in_simulation(carried):
    plant, log = carried.built.controller_plant, carried.log
    left = plant.GetJointByName("left_finger_joint").position_start()
    right = plant.GetJointByName("right_finger_joint").position_start()
    # SAP's coupler constraint q_right = 1·q_left + 0 is compliant: measured agreement 1e-8 m.
    np.testing.assert_allclose(log["q"][:, right], log["q"][:, left], atol=1e-6)


@pytest.mark.slow
def test_both_grasps_hold_the_box_where_it_started(carried):
    """The weld constraints hold: each grasp frame's pose composed with its X_FO gives the same
    object pose at every sample (SAP's welds open by micrometres)."""
    scenario = load_scenario("dual_arm_gripper_object")
    plant = carried.built.controller_plant
    frames = OperationalFrames(plant, object_frames(scenario))
    context = plant.CreateDefaultContext()
    worst = 0.0
    for q in carried.log["q"][::50]:
        plant.SetPositions(context, q)
        (_, p_first), (_, p_second) = frames.poses(context)
        worst = max(worst, np.linalg.norm(p_first - p_second))
    assert worst < 1e-4  # 0.1 mm


def test_the_scenario_starts_with_the_grasps_meeting():
    scenario = load_scenario("dual_arm_gripper_object")
    plant = make_controller_plant(scenario.robots)
    first, second = initial_frame_poses(plant, object_frames(scenario))
    # The initial positions are written to 1e-8 rad: with lever arms of about a metre both grasps
    # meet the box to a few micrometres and microradians (measured 1.6 µm, 7 µrad).
    assert np.linalg.norm(first.translation() - second.translation()) < 1e-5
    assert (first.rotation().inverse() @ second.rotation()).ToAngleAxis().angle() < 2e-5
