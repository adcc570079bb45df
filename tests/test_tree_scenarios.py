"""Several effectors on one tree, in simulation: tree_five_link, torso_bimanual, torso_bimanual_object."""

import numpy as np
import pytest

from diagrams.run import run_scenario
from diagrams.scenario import load_scenario
from systems.allocator import STATUS_EXACT
from systems.topology import TreeTopology

pytestmark = pytest.mark.slow  # each test simulates seconds of a scenario


@pytest.fixture(scope="module", params=["tree_five_link", "torso_bimanual"])
def two_effectors(request):
    return run_scenario(load_scenario(request.param))


def test_both_effectors_are_controlled_through_a_shared_trunk(two_effectors):
    """The two operational frames' chains share joints (the trunk), so their stacked Λ is coupled:
    its off-diagonal block is not zero. A stacked model of two independent arms would have it 0."""
    built = two_effectors.built
    topology = TreeTopology.FromPlant(built.controller_plant)
    names = [config.frame for config in built.servo.operational_frames.configs]
    assert topology.shared_joints(*names)
    model = built.estimator.get_operational_model_output_port().Eval(
        built.estimator.GetMyContextFromRoot(built.simulator.get_context())
    )
    first = built.servo.operational_frames.slices[0]
    second = built.servo.operational_frames.slices[1]
    coupling = np.abs(model.Lambda[first, second]).max()
    assert coupling > 1e-3 * np.abs(model.Lambda).max()


def test_both_effectors_track_their_trajectories(two_effectors):
    """Each effector follows its own trajectory at the same time: measured 0.07 mm (five-link) and
    0.22 mm, 0.8 mrad (torso); tolerance 0.5 mm, 3 mrad, for the 100 Hz model of the coupled
    stack while both arms move."""
    metrics = two_effectors.metrics
    errors = two_effectors.log["p_desired"] - two_effectors.log["p_measured"]
    per_frame = np.linalg.norm(errors.reshape(len(errors), 2, 3), axis=2)
    frames = two_effectors.built.servo.operational_frames
    for k in range(2):
        translational = frames.rows(k)[frames.rows(k) >= 3] - 3
        e = errors.reshape(len(errors), 2, 3)[:, k, translational]
        assert np.linalg.norm(e, axis=1).max() < 5e-4, f"frame {k}"
    assert per_frame.shape[1] == 2
    if "rotation_error_max" in metrics:
        assert metrics["rotation_error_max"] < 3e-3
    assert metrics["torque_ratio_max"] < 1.0


def test_the_torso_holds_one_box_with_both_hands():
    """The two grasps are on one tree (their chains share the waist and torso): the augmented
    object's F⊕ is split by the allocator with the shared joints' limits on their total torque.
    Measured 0.08 mm, 0.7 mrad; tolerance 0.5 mm, 3 mrad."""
    result = run_scenario(load_scenario("torso_bimanual_object"))
    assert result.metrics["position_error_max"] < 5e-4
    assert result.metrics["rotation_error_max"] < 3e-3
    assert result.metrics["torque_ratio_max"] < 1.0
    assert np.all(result.log["allocation_status"] == STATUS_EXACT)
    lower, upper = result.built.allocator.internal_bounds
    internal = result.log["internal_wrench"]
    assert np.all(internal >= lower - 1e-4) and np.all(internal <= upper + 1e-4)
