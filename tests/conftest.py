"""Shared fixtures: the PUMA 560 controller model and random configurations away from singularity;
the tree-structured robots of the topology and symbolic-kinematics tests."""

import pathlib

import numpy as np
import pytest

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames

PUMA_URDF = "package://opspace_models/puma560/puma560.urdf"


@pytest.fixture(scope="session")
def puma():
    """(plant, context, frames) of the PUMA 560 with its tool tip as the operational point."""
    plant = make_controller_plant(RobotConfig(file=PUMA_URDF))
    frames = OperationalFrames(plant, [OperationalFrameConfig(frame="tool_tip")])
    return plant, plant.CreateDefaultContext(), frames


def random_puma_configurations(plant, frames, count, *, seed=0, min_singular_value=0.1):
    """Configurations within the joint limits whose Jacobian's smallest singular value exceeds a bound."""
    rng = np.random.default_rng(seed)
    context = plant.CreateDefaultContext()
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    found = []
    while len(found) < count:
        q = rng.uniform(lower, upper)
        plant.SetPositions(context, q)
        if np.linalg.svd(frames.jacobian(context), compute_uv=False)[-1] > min_singular_value:
            found.append(q)
    return found


@pytest.fixture(scope="session")
def puma_configurations(puma):
    """Ten random PUMA configurations, σ_min(J) > 0.1 (well away from singularities)."""
    plant, _, frames = puma
    return random_puma_configurations(plant, frames, 10)


# ---------------------------------------------------------------- tree-structured robots

TREES = pathlib.Path(__file__).parent / "data" / "trees"
FIVE_LINK_TREE_URDF = "package://opspace_models/tree/five_link_tree.urdf"
TORSO_BIMANUAL_URDF = "package://opspace_models/tree/torso_bimanual.urdf"


@pytest.fixture(scope="session")
def five_link_tree():
    """Controller plant of models/tree/five_link_tree.urdf."""
    return make_controller_plant(RobotConfig(file=FIVE_LINK_TREE_URDF))


@pytest.fixture(scope="session")
def torso_bimanual():
    """Controller plant of models/tree/torso_bimanual.urdf."""
    return make_controller_plant(RobotConfig(file=TORSO_BIMANUAL_URDF))


@pytest.fixture(scope="session")
def three_finger_hand():
    """Controller plant of the test-only tests/data/trees/three_finger_hand.urdf (welded forearm)."""
    return make_controller_plant(RobotConfig(file=str(TREES / "three_finger_hand.urdf")))


@pytest.fixture(scope="session")
def floating_upper_body():
    """tests/data/trees/upper_body.sdf in a plain plant, not welded: the pelvis floats (quaternion joint)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(time_step=0.0)
    Parser(plant).AddModels(str(TREES / "upper_body.sdf"))
    plant.Finalize()
    return plant


def _random_tree_positions(plant, rng) -> np.ndarray:
    """q within the position limits (within ±2 where a joint has none), unit quaternions."""
    lower = np.maximum(plant.GetPositionLowerLimits(), -2.0)
    upper = np.minimum(plant.GetPositionUpperLimits(), 2.0)
    q = rng.uniform(lower, upper)
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.type_name() == "quaternion_floating":
            start = joint.position_start()
            quaternion = rng.normal(size=4)
            q[start : start + 4] = quaternion / np.linalg.norm(quaternion)
    return q


@pytest.fixture(scope="session")
def random_positions():
    """random_positions(plant, rng) -> q within the limits, unit quaternions for floating joints."""
    return _random_tree_positions
