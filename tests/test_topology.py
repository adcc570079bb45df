"""TreeTopology: root, branching bodies, end effectors, sub-models and the stacked Jacobian's blocks.

The kinematic identities (a sub-model's pose and Jacobian equal the whole tree's) are checked
against two references computed another way: the sub-model as its own MultibodyPlant
(`make_submodel_plant`), and a composition of the chain's joint transforms written out here from
the joints' parameters (Rodrigues' formula, the geometric Jacobian), which uses none of Drake's
kinematics. Models: ours (five-link tree, torso with two iiwa arms, PUMA, iiwa) and two trees the
code was not written for (tests/data/trees: a three-finger hand, a floating upper body).
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, JointIndex

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.diagrams.tree import tree_report_text
from opspace.systems.topology import TreeTopology

# Kinematics of the same chain computed two ways: round-off of a dozen 3x3 products (~1e-16).
KINEMATICS_TOLERANCE = 1e-12


def _axis_rotation(axis, angle) -> np.ndarray:
    """Rodrigues' formula, written out (not Drake's)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def chain_reference(plant, submodel, frame, q):
    """(R_WE, p_WE, J_WE 6×nv) of `frame` at q, composed joint by joint from the joints' parameters
    (revolute, prismatic, weld), X_WC = X_WP · X_PJp · X_JpJc(q) · X_CJc⁻¹, and the geometric
    Jacobian: revolute column [a_W; a_W × (p_WE − p_WJ)], prismatic column [0; a_W]."""
    R, p = np.eye(3), np.zeros(3)
    columns = []
    for chain_joint in submodel.joints:
        joint = plant.get_joint(JointIndex(chain_joint.index))
        X_PJp = joint.frame_on_parent().GetFixedPoseInBodyFrame().GetAsMatrix4()
        X_CJc = joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4()
        R_WJp, p_WJp = R @ X_PJp[:3, :3], p + R @ X_PJp[:3, 3]
        if joint.type_name() == "revolute":
            axis = np.asarray(joint.revolute_axis()) / np.linalg.norm(joint.revolute_axis())
            R_JpJc, p_JpJc = _axis_rotation(axis, q[joint.position_start()]), np.zeros(3)
            columns.append((joint.velocity_start(), "revolute", R_WJp @ axis, p_WJp))
        elif joint.type_name() == "prismatic":
            axis = np.asarray(joint.translation_axis()) / np.linalg.norm(joint.translation_axis())
            R_JpJc, p_JpJc = np.eye(3), q[joint.position_start()] * axis
            columns.append((joint.velocity_start(), "prismatic", R_WJp @ axis, None))
        elif joint.type_name() == "weld":
            X_FM = joint.X_FM().GetAsMatrix4()
            R_JpJc, p_JpJc = X_FM[:3, :3], X_FM[:3, 3]
        else:
            raise ValueError(f"chain_reference does not handle joint type {joint.type_name()!r}")
        R_WJc, p_WJc = R_WJp @ R_JpJc, p_WJp + R_WJp @ p_JpJc
        R = R_WJc @ X_CJc[:3, :3].T
        p = p_WJc - R @ X_CJc[:3, 3]
    X_BE = frame.GetFixedPoseInBodyFrame().GetAsMatrix4()
    R_WE, p_WE = R @ X_BE[:3, :3], p + R @ X_BE[:3, 3]
    J = np.zeros((6, plant.num_velocities()))
    for v, kind, axis_W, origin in columns:
        if kind == "revolute":
            J[:3, v] = axis_W
            J[3:, v] = np.cross(axis_W, p_WE - origin)
        else:
            J[3:, v] = axis_W
    return R_WE, p_WE, J


def drake_kinematics(plant, context, frame):
    X_WE = frame.CalcPoseInWorld(context)
    J_WE = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, frame, np.zeros(3), plant.world_frame(), plant.world_frame()
    )
    return X_WE.rotation().matrix(), X_WE.translation(), J_WE


# ---------------------------------------------------------------- structure of our models


def test_five_link_tree_structure(five_link_tree):
    dut = TreeTopology.FromPlant(five_link_tree)
    assert dut.root == "base_link"
    assert dut.root_joint == "world_welds_to_base_link"
    assert dut.effectors == ("left_tip", "right_tip")
    assert [b.body for b in dut.branching] == ["trunk"]
    assert dut.branching[0].mobile_child_joints == ("left_shoulder", "right_shoulder")
    left, right = dut.submodel("left_tip"), dut.submodel("right_tip")
    assert left.joint_names == ("trunk_joint", "left_shoulder", "left_elbow")
    assert right.joint_names == ("trunk_joint", "right_shoulder", "right_elbow")
    assert left.velocity_indices == (0, 1, 2) and right.velocity_indices == (0, 3, 4)
    assert left.bodies == ("base_link", "trunk", "left_upper_arm", "left_forearm", "left_tip")
    assert dut.shared_joints("left_tip", "right_tip") == ("trunk_joint",)
    assert dut.divergence_body("left_tip", "right_tip") == "trunk"
    blocks = dut.column_blocks()
    assert [(b.velocity_indices, b.effectors) for b in blocks] == [
        ((0,), ("left_tip", "right_tip")),
        ((1, 2), ("left_tip",)),
        ((3, 4), ("right_tip",)),
    ]
    expected_mask = np.zeros((12, 5), dtype=bool)
    expected_mask[:6, [0, 1, 2]] = True
    expected_mask[6:, [0, 3, 4]] = True
    np.testing.assert_array_equal(dut.jacobian_mask(), expected_mask)


def test_torso_bimanual_structure(torso_bimanual):
    dut = TreeTopology.FromPlant(torso_bimanual)
    assert dut.root == "base_link"
    assert dut.effectors == ("left_tool_tip", "right_tool_tip")
    # The arms hang from the torso through welded mounts: the torso branches into two effector
    # subtrees without having two mobile child joints itself.
    (branching,) = dut.branching
    assert branching.body == "torso_link"
    assert branching.mobile_child_joints == ()
    assert [j for j, _ in branching.effector_subtrees] == ["left_arm_mount", "right_arm_mount"]
    assert dut.ignored_leaves == {"head_camera": "welded to 'torso_link', which carries further joints"}
    assert dut.shared_joints("left_tool_tip", "right_tool_tip") == ("waist_yaw", "torso_pitch")
    assert dut.submodel("left_tool_tip").velocity_indices == tuple(range(0, 9))
    assert dut.submodel("right_tool_tip").velocity_indices == (0, 1, *range(9, 16))


@pytest.mark.parametrize(
    "file, effector, alternatives",
    [
        ("package://opspace_models/puma560/puma560.urdf", "tool_tip", None),
        # iiwa_link_7 carries two welded leaves; the one farther from link 7 is the tool tip.
        ("package://opspace_models/iiwa14/iiwa14.urdf", "tool_tip", ("iiwa_link_ee",)),
    ],
)
def test_serial_chains_have_one_effector_and_no_branching(file, effector, alternatives):
    plant = make_controller_plant(RobotConfig(file=file))
    dut = TreeTopology.FromPlant(plant)
    assert dut.effectors == (effector,)
    assert dut.branching == ()
    assert dut.submodel(effector).velocity_indices == tuple(range(plant.num_velocities()))
    assert dut.alternatives.get(effector) == alternatives
    assert dut.jacobian_mask().all()


def test_three_finger_hand_structure(three_finger_hand):
    dut = TreeTopology.FromPlant(three_finger_hand)
    assert dut.root == "forearm"
    assert dut.effectors == ("index_tip", "middle_tip", "thumb_tip")
    assert dut.alternatives == {"index_tip": ("index_nail",)}
    assert set(dut.ignored_leaves) == {"palm_camera"}
    (palm,) = dut.branching
    assert palm.body == "palm" and len(palm.mobile_child_joints) == 3
    for a in dut.effectors:
        for b in dut.effectors:
            if a != b:
                assert dut.shared_joints(a, b) == ("wrist_yaw", "wrist_pitch")
    assert dut.submodel("middle_tip").joint_names == (
        "wrist_yaw",
        "wrist_pitch",
        "middle_slide",
        "middle_proximal",
        "middle_distal",
    )


def test_floating_base_is_the_shared_root(floating_upper_body):
    dut = TreeTopology.FromPlant(floating_upper_body)
    assert dut.root == "pelvis"
    floating = floating_upper_body.get_joint(floating_upper_body.GetJointByName("pelvis").index())
    assert floating.type_name() == "quaternion_floating"
    assert set(dut.effectors) == {"head", "l_hand", "r_lower"}
    for effector in dut.effectors:
        assert dut.submodel(effector).velocity_indices[:7] == tuple(range(7))  # 6 floating + waist
    assert dut.submodel("head").mobile_joints[-1].type_name == "ball_rpy"
    assert dut.submodel("l_hand").mobile_joints[2].type_name == "universal"
    (shared_block, *_) = dut.column_blocks()
    assert shared_block.velocity_indices == tuple(range(7))
    assert set(shared_block.effectors) == set(dut.effectors)


def test_named_effectors_override_the_leaves(torso_bimanual):
    dut = TreeTopology.FromPlant(torso_bimanual, ["right_flange", "head_camera", "left_iiwa_link_4"])
    assert dut.effectors == ("right_flange", "head_camera", "left_iiwa_link_4")
    assert dut.submodel("right_flange").body == "right_iiwa_link_7"
    assert dut.submodel("head_camera").joint_names == ("waist_yaw", "torso_pitch")
    assert dut.submodel("left_iiwa_link_4").joint_names[-1] == "left_iiwa_joint_4"
    assert dut.shared_joints("head_camera", "left_iiwa_link_4") == ("waist_yaw", "torso_pitch")


# ---------------------------------------------------------------- kinematic identities


TREES = ["five_link_tree", "torso_bimanual", "three_finger_hand", "floating_upper_body"]


@pytest.mark.parametrize("model", TREES)
def test_submodel_plant_kinematics_equal_the_whole_tree(model, request, random_positions):
    plant = request.getfixturevalue(model)
    dut = TreeTopology.FromPlant(plant)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(1)
    subs = {e: dut.make_submodel_plant(e) for e in dut.effectors}
    sub_contexts = {e: s.plant.CreateDefaultContext() for e, s in subs.items()}
    for e, sub in subs.items():
        assert sub.plant.num_velocities() == dut.submodel(e).num_velocities
        assert sorted(sub.velocity_indices) == sorted(dut.submodel(e).velocity_indices)
    for _ in range(5):
        q = random_positions(plant, rng)
        plant.SetPositions(context, q)
        for e, sub in subs.items():
            R, p, J = drake_kinematics(plant, context, dut.effector_frame(e))
            sub.plant.SetPositions(sub_contexts[e], q[sub.position_indices])
            R_sub, p_sub, J_sub = drake_kinematics(sub.plant, sub_contexts[e], sub.frame)
            np.testing.assert_allclose(R_sub, R, atol=KINEMATICS_TOLERANCE)
            np.testing.assert_allclose(p_sub, p, atol=KINEMATICS_TOLERANCE)
            np.testing.assert_allclose(J_sub, J[:, sub.velocity_indices], atol=KINEMATICS_TOLERANCE)


@pytest.mark.parametrize("model", ["five_link_tree", "torso_bimanual", "three_finger_hand"])
def test_chain_composition_equals_the_whole_tree(model, request, random_positions):
    plant = request.getfixturevalue(model)
    dut = TreeTopology.FromPlant(plant)
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = random_positions(plant, rng)
        plant.SetPositions(context, q)
        for e in dut.effectors:
            frame = dut.effector_frame(e)
            R, p, J = drake_kinematics(plant, context, frame)
            R_ref, p_ref, J_ref = chain_reference(plant, dut.submodel(e), frame, q)
            np.testing.assert_allclose(R_ref, R, atol=KINEMATICS_TOLERANCE)
            np.testing.assert_allclose(p_ref, p, atol=KINEMATICS_TOLERANCE)
            np.testing.assert_allclose(J_ref, J, atol=KINEMATICS_TOLERANCE)


@pytest.mark.parametrize("model", TREES)
def test_stacked_jacobian_structural_zeros_are_exactly_zero(model, request, random_positions):
    plant = request.getfixturevalue(model)
    dut = TreeTopology.FromPlant(plant)
    mask = dut.jacobian_mask()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(3)
    for _ in range(5):
        plant.SetPositions(context, random_positions(plant, rng))
        J = np.vstack([drake_kinematics(plant, context, dut.effector_frame(e))[2] for e in dut.effectors])
        assert np.all(J[~mask] == 0.0)  # exactly: these columns do not move the effector
        # and every column the mask keeps does move its effector somewhere in the sample
        for i in range(len(dut.effectors)):
            block = J[6 * i : 6 * i + 6][:, mask[6 * i]]
            assert np.all(np.abs(block).max(axis=0) > 1e-9)


def test_describe_names_the_structure(five_link_tree):
    text = TreeTopology.FromPlant(five_link_tree).describe()
    assert "Root: base_link (welded to the world)" in text
    assert "trunk: 2 mobile child joint(s): left_shoulder, right_shoulder" in text
    assert "left_tip & right_tip: trunk_joint (chains part at trunk)" in text
    lines = text.splitlines()
    header = next(i for i, line in enumerate(lines) if "block structure" in line)
    assert lines[header + 1].split() == ["v[0]", "v[1-2]", "v[3-4]"]
    assert lines[header + 2].split() == ["left_tip", "J", "J", "0"]
    assert lines[header + 3].split() == ["right_tip", "J", "0", "J"]


def test_tree_report_text_has_topology_and_counts():
    text = tree_report_text("package://opspace_models/tree/five_link_tree.urdf")
    assert "Branching bodies:" in text and "Operation counts" in text
    assert text.count("pose + Jacobian") == 4  # two sub-models, their sum, the whole tree
    assert "whole tree" in text


# ---------------------------------------------------------------- bad input


def test_unknown_effector_frame_is_named(five_link_tree):
    with pytest.raises(ValueError, match="'left_hand' is not a frame"):
        TreeTopology.FromPlant(five_link_tree, ["left_tip", "left_hand"])
    with pytest.raises(ValueError, match="'left_hand' is not a frame"):
        tree_report_text("package://opspace_models/tree/five_link_tree.urdf", end_effectors=["left_hand"])


def test_bad_effector_lists(five_link_tree):
    with pytest.raises(ValueError, match="'left_tip' is named more than once"):
        TreeTopology.FromPlant(five_link_tree, ["left_tip", "left_tip"])
    with pytest.raises(ValueError, match="'base_link' is welded to the world"):
        TreeTopology.FromPlant(five_link_tree, ["base_link"])
    with pytest.raises(ValueError, match=r"end_effectors=\[\]"):
        TreeTopology.FromPlant(five_link_tree, [])
    with pytest.raises(ValueError, match="'left_tip' must be a list"):
        TreeTopology.FromPlant(five_link_tree, "left_tip")


INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'


def _revolute(name, parent, child, xyz):
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="0 0 1"/></joint>'
    )


# A four-bar linkage: the coupler is the child of two joints.
LOOP_URDF = "\n".join(
    [
        '<robot name="four_bar">',
        '<link name="ground"/>',
        *[f'<link name="{name}">{INERTIAL}</link>' for name in ("crank", "rocker", "coupler")],
        _revolute("crank_joint", "ground", "crank", "0 0 0"),
        _revolute("rocker_joint", "ground", "rocker", "0.5 0 0"),
        _revolute("crank_coupler", "crank", "coupler", "0.2 0 0"),
        _revolute("rocker_coupler", "rocker", "coupler", "0.3 0 0"),
        "</robot>",
    ]
)

# Two links glued together: nothing moves.
STATIC_URDF = "\n".join(
    [
        '<robot name="statue">',
        f'<link name="plinth">{INERTIAL}</link>',
        f'<link name="bust">{INERTIAL}</link>',
        '<joint name="glue" type="fixed"><parent link="plinth"/><child link="bust"/><origin xyz="0 0 0.5"/></joint>',
        "</robot>",
    ]
)


def test_closed_loop_model_is_rejected(tmp_path):
    path = tmp_path / "four_bar.urdf"
    path.write_text(LOOP_URDF)
    with pytest.raises(ValueError, match=r"four_bar\.urdf.*closed kinematic loop"):
        tree_report_text(str(path))


def test_loop_closing_constraint_is_rejected():
    plant = MultibodyPlant(time_step=0.001)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    parser = Parser(plant)
    parser.package_map().PopulateFromFolder(str(__import__("models").MODELS_DIR))
    parser.AddModelsFromUrl("package://opspace_models/tree/five_link_tree.urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.AddWeldConstraint(
        plant.GetBodyByName("left_tip"), RigidTransform(), plant.GetBodyByName("right_tip"), RigidTransform()
    )
    plant.Finalize()
    with pytest.raises(ValueError, match="'five_link_tree' has 1 constraint"):
        TreeTopology.FromPlant(plant)
    assert TreeTopology.FromPlant(plant, ignore_constraints=True).effectors == ("left_tip", "right_tip")


def test_model_without_moving_joints_is_rejected(tmp_path):
    path = tmp_path / "statue.urdf"
    path.write_text(STATIC_URDF)
    plant = make_controller_plant(RobotConfig(file=str(path)))
    with pytest.raises(ValueError, match="'robot::statue' has no moving joints"):
        TreeTopology.FromPlant(plant)
    with pytest.raises(ValueError, match="'robot::statue' has no moving joints"):
        tree_report_text(str(path))


def test_unfinalized_plant_is_rejected():
    with pytest.raises(ValueError, match="not finalized"):
        TreeTopology.FromPlant(MultibodyPlant(time_step=0.0))
