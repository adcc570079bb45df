"""Mimic joints (Drake coupler constraints) in the tree topology and its symbolic kinematics.

Models: vendor-style URDFs the code was not written for (tests/data/trees, written by
make_mimic_models.py): a 7-DoF arm with a two-finger gripper (prismatic fingers, one mimicking
the other, a `world` link), a dual-arm robot with two such grippers, and a humanoid (floating
pelvis, legs, waist, neck, arms) whose left hand has revolute fingers with mimicking distal
phalanges (a chain of mimics: finger_b mimics finger_a, finger_b's distal mimics finger_b) and
whose right hand is a parallel gripper.

References: the topology facts are read off the URDF here with ElementTree (links, joints,
`<mimic>`), not through Drake; the kinematics are Drake's own numeric CalcJacobianSpatialVelocity
at configurations that satisfy the couplings, folded by the chain rule written out here, and
finite differences of Drake's poses; the meaning of `<mimic>` is checked against Drake's SAP
simulation of the coupler constraints.
"""

import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from opspace.diagrams import cli
from opspace.diagrams.robot import make_controller_plant, stated_mimic_joints
from opspace.diagrams.scenario import RobotConfig
from opspace.diagrams.tree import tree_report_text
from opspace.systems.symbolic_kinematics import derive_submodel_kinematics, derive_tree_kinematics
from opspace.systems.topology import TreeTopology

from .conftest import TREES

ARM = TREES / "arm7_gripper.urdf"
DUAL = TREES / "dual_arm_grippers.urdf"
HUMANOID = TREES / "humanoid_grippers.urdf"

# Closed forms against Drake's double kinematics of the same chain: round-off of a few dozen 3x3
# products and of the folded sums (~1e-16 each), far below 1e-12.
KINEMATICS_TOLERANCE = 1e-12


# ---------------------------------------------------------------- the file, read independently


class UrdfTree:
    """Links, joints and mimic elements of a URDF, read with ElementTree (no Drake)."""

    def __init__(self, path):
        root = ElementTree.parse(path).getroot()
        self.joints = {}
        for joint in root.iter("joint"):
            mimic = joint.find("mimic")
            self.joints[joint.get("name")] = {
                "type": joint.get("type"),
                "parent": joint.find("parent").get("link"),
                "child": joint.find("child").get("link"),
                "mimic": None
                if mimic is None
                else (mimic.get("joint"), float(mimic.get("multiplier", 1)), float(mimic.get("offset", 0))),
            }
        self.links = [link.get("name") for link in root.iter("link") if link.get("name") != "world"]
        self.parent_joint = {j["child"]: name for name, j in self.joints.items()}
        parents = [j["parent"] for j in self.joints.values()]
        self.leaves = [link for link in self.links if link not in parents]
        self.branching = {link for link in self.links if parents.count(link) >= 2}

    def chain(self, link):
        """The mobile joints from the root to `link`, root first."""
        names = []
        while link in self.parent_joint:
            name = self.parent_joint[link]
            if self.joints[name]["type"] != "fixed":
                names.append(name)
            link = self.joints[name]["parent"]
        return tuple(reversed(names))

    def independent(self, name):
        """(independent joint, ratio, bias): q_name = ratio·q_independent + bias, mimics followed."""
        ratio, bias = 1.0, 0.0
        while self.joints[name]["mimic"]:
            leader, multiplier, offset = self.joints[name]["mimic"]
            ratio, bias, name = ratio * multiplier, ratio * offset + bias, leader
        return name, ratio, bias


def floating_humanoid():
    """The humanoid in a plain plant, pelvis floating (quaternion: nq = nv + 1)."""
    plant = MultibodyPlant(time_step=0.0)
    Parser(plant).AddModels(str(HUMANOID))
    plant.Finalize()
    return plant


@pytest.fixture(scope="module")
def models():
    """name -> (plant, file facts): the controller plants (welded) and the floating humanoid."""
    return {
        "arm": (make_controller_plant(RobotConfig(file=str(ARM))), UrdfTree(ARM)),
        "dual": (make_controller_plant(RobotConfig(file=str(DUAL))), UrdfTree(DUAL)),
        "humanoid": (make_controller_plant(RobotConfig(file=str(HUMANOID))), UrdfTree(HUMANOID)),
        "floating_humanoid": (floating_humanoid(), UrdfTree(HUMANOID)),
    }


FILES = {"arm": ARM, "dual": DUAL, "humanoid": HUMANOID, "floating_humanoid": HUMANOID}


def topology_of(models, name):
    plant, _ = models[name]
    return TreeTopology.FromPlant(plant, mimic_joints=stated_mimic_joints(FILES[name]))


def coupling_matrix(plant, facts):
    """G (nv × nv): v = G v for v that satisfies the couplings, from the file's mimic chain: a
    follower's row moves with its independent joint; its own column is zero."""
    G = np.eye(plant.num_velocities())
    for name, joint in facts.joints.items():
        if joint["mimic"]:
            leader, ratio, _ = facts.independent(name)
            f, i = plant.GetJointByName(name).velocity_start(), plant.GetJointByName(leader).velocity_start()
            G[f, f], G[f, i] = 0.0, ratio
    return G


def coupled_random_positions(plant, facts, rng):
    """Random q within the limits (±2 without), unit quaternions, followers from their leaders."""
    q = rng.uniform(np.maximum(plant.GetPositionLowerLimits(), -2.0), np.minimum(plant.GetPositionUpperLimits(), 2.0))
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.type_name() == "quaternion_floating":
            quaternion = rng.normal(size=4)
            q[joint.position_start() : joint.position_start() + 4] = quaternion / np.linalg.norm(quaternion)
    for name, joint in facts.joints.items():
        if joint["mimic"]:
            leader, ratio, bias = facts.independent(name)
            q[plant.GetJointByName(name).position_start()] = (
                ratio * q[plant.GetJointByName(leader).position_start()] + bias
            )
    return q


def drake_folded(plant, context, frame, G):
    X_WE = frame.CalcPoseInWorld(context)
    world = plant.world_frame()
    J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
    return X_WE.rotation().matrix(), X_WE.translation(), J @ G


# ---------------------------------------------------------------- what Drake does with <mimic>


def test_drake_makes_each_mimic_a_coupler_that_holds_as_the_file_states(models):
    """Drake 1.51.1 adds one constraint per <mimic>, also to a continuous plant (the controller's);
    a discrete SAP simulation of the humanoid's left hand, its leader finger driven, keeps every
    follower at q = ratio·q_leader + bias with the file's multiplier and offset (chained through
    finger_b for finger_b's distal phalanx)."""
    for name in ("arm", "dual", "humanoid"):
        plant, facts = models[name]
        assert plant.time_step() == 0.0
        assert plant.num_constraints() == sum(1 for j in facts.joints.values() if j["mimic"])
    facts = models["humanoid"][1]
    plant = MultibodyPlant(time_step=0.001)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    Parser(plant).AddModels(str(HUMANOID))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("pelvis"))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    context = plant.CreateDefaultContext()
    q0 = np.zeros(plant.num_positions())
    leader = plant.GetJointByName("l_finger_a")
    followers = ["l_finger_a_distal_joint", "l_finger_b", "l_finger_b_distal_joint"]
    for follower in followers:
        _, ratio, bias = facts.independent(follower)
        q0[plant.GetJointByName(follower).position_start()] = bias
    plant.SetPositions(context, q0)
    v0 = np.zeros(plant.num_velocities())
    v0[leader.velocity_start()] = 1.0
    for follower in followers:
        v0[plant.GetJointByName(follower).velocity_start()] = facts.independent(follower)[1]
    plant.SetVelocities(context, v0)
    simulator = Simulator(plant, context)
    simulator.AdvanceTo(0.3)
    q = plant.GetPositions(context)
    q_leader = q[leader.position_start()]
    assert q_leader > 0.2  # the fingers moved: the check below is not at q = 0
    for follower in followers:
        independent, ratio, bias = facts.independent(follower)
        assert independent == "l_finger_a"
        # SAP's coupler is a near-rigid compliant constraint: measured within 1.1e-11 rad here; a
        # wrong reading of the multiplier or offset would be off by >= 0.05 rad.
        np.testing.assert_allclose(
            q[plant.GetJointByName(follower).position_start()], ratio * q_leader + bias, atol=1e-8
        )


def test_stated_mimic_joints_reads_urdf_and_drake_sdformat(tmp_path):
    """URDF defaults (multiplier 1, offset 0) and SDFormat's <drake:mimic>; the SDFormat 1.11
    <axis><mimic>, which Drake 1.51.1 does not turn into a constraint, is not listed either."""
    urdf = tmp_path / "g.urdf"
    urdf.write_text(
        '<robot name="g"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j1" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/></joint>'
        '<joint name="j2" type="prismatic"><parent link="a"/><child link="c"/><axis xyz="0 1 0"/>'
        '<mimic joint="j1"/></joint></robot>'
    )
    assert stated_mimic_joints(urdf) == [("j2", "j1", 1.0, 0.0)]
    sdf = tmp_path / "g.sdf"
    inertial = "<inertial><mass>1</mass><inertia><ixx>1</ixx><iyy>1</iyy><izz>1</izz></inertia></inertial>"
    sdf.write_text(
        '<?xml version="1.0"?><sdf version="1.11" xmlns:drake="http://drake.mit.edu"><model name="g">'
        + "".join(f'<link name="{n}">{inertial}</link>' for n in "abcd")
        + '<joint name="j1" type="revolute"><parent>a</parent><child>b</child><axis><xyz>0 0 1</xyz></axis></joint>'
        '<joint name="j2" type="revolute"><parent>a</parent><child>c</child><axis><xyz>0 0 1</xyz>'
        '<mimic joint="j1"><multiplier>2</multiplier><offset>0</offset><reference>0</reference></mimic></axis></joint>'
        '<joint name="j3" type="revolute"><parent>a</parent><child>d</child><axis><xyz>0 0 1</xyz></axis>'
        '<drake:mimic joint="j1" multiplier="-0.5" offset="0.1"/></joint>'
        "</model></sdf>"
    )
    assert stated_mimic_joints(sdf) == [("j3", "j1", -0.5, 0.1)]
    plant = MultibodyPlant(time_step=0.0)
    Parser(plant).AddModels(str(sdf))
    plant.Finalize()
    assert plant.num_constraints() == 1  # Drake agrees: one coupler, from <drake:mimic>
    dut = TreeTopology.FromPlant(plant, mimic_joints=stated_mimic_joints(sdf))
    assert [(c.follower, c.leader, c.gear_ratio, c.offset) for c in dut.couplings] == [("j3", "j1", -0.5, 0.1)]


# ---------------------------------------------------------------- topology facts from the file


@pytest.mark.parametrize("name", ["arm", "dual", "humanoid", "floating_humanoid"])
def test_topology_matches_the_file(models, name):
    plant, facts = models[name]
    dut = topology_of(models, name)
    # Effectors: the file's leaf links (every leaf of these models is moved by some joint).
    assert set(dut.effectors) == set(facts.leaves)
    # Branching bodies: the links with two or more child joints.
    assert {b.body for b in dut.branching} == facts.branching
    for effector in dut.effectors:
        sub = dut.submodel(effector)
        chain = facts.chain(effector)
        if name == "floating_humanoid":
            chain = ("pelvis",) + chain  # Drake's floating joint, named after the body, is the first
        assert sub.joint_names == chain
        # The effector depends on its chain's joints that mimic none and on the independent joint
        # of each that does, once: its velocities are those, in chain order.
        expected = []
        for joint in chain:
            independent = facts.independent(joint)[0] if joint in facts.joints else joint
            j = plant.GetJointByName(independent)
            for v in range(j.velocity_start(), j.velocity_start() + j.num_velocities()):
                if v not in expected:
                    expected.append(v)
        assert sub.velocity_indices == tuple(expected)
        followers = {c.follower for c in sub.couplings}
        assert followers == {j for j in chain if j in facts.joints and facts.joints[j]["mimic"]}
        for other in dut.effectors:
            if other != effector:
                other_chain = facts.chain(other)
                if name == "floating_humanoid":
                    other_chain = ("pelvis",) + other_chain
                common = []
                for a, b in zip(chain, other_chain):
                    if a != b:
                        break
                    common.append(a)
                assert dut.shared_joints(effector, other) == tuple(common)
    # Couplings: the file's <mimic>s, the chains of mimics resolved.
    stated = {n: j["mimic"] for n, j in facts.joints.items() if j["mimic"]}
    assert {c.follower: (c.leader, c.gear_ratio, c.offset) for c in dut.couplings} == stated
    for c in dut.couplings:
        assert (c.independent, c.ratio, c.bias) == pytest.approx(facts.independent(c.follower))
    assert len(dut.independent_velocity_indices) == plant.num_velocities() - len(stated)


def test_describe_shows_the_coupled_joints(models):
    text = topology_of(models, "humanoid").describe()
    assert "4 of them mimic joints (32 independent velocities)" in text
    assert "l_finger_b mimics l_finger_a: q_l_finger_b = -1·q_l_finger_a + 0" in text
    assert (
        "l_finger_b_distal_joint mimics l_finger_b: q_l_finger_b_distal_joint = 0.5·q_l_finger_b + 0.05 "
        "(so q_l_finger_b_distal_joint = -0.5·q_l_finger_a + 0.05)"
    ) in text
    arm = topology_of(models, "arm").describe()
    assert "panda_finger_joint2 mimics panda_finger_joint1: q_panda_finger_joint2 = 1·q_panda_finger_joint1 + 0" in arm
    assert "panda_finger_joint2          prismatic            v[8]" in arm and "(mimics panda_finger_joint1" in arm


# ---------------------------------------------------------------- kinematics


@pytest.mark.parametrize("name", ["arm", "dual", "humanoid", "floating_humanoid"])
def test_folded_jacobian_structure_is_exact(models, name):
    """fold_couplings(J) equals Drake's J·G with G from the file, and its structural zeros
    (jacobian_mask) are exactly zero, every kept column nonzero somewhere in the sample."""
    plant, facts = models[name]
    dut = topology_of(models, name)
    G = coupling_matrix(plant, facts)
    mask = dut.jacobian_mask()
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(4)
    seen = np.zeros_like(mask)
    for _ in range(5):
        q = coupled_random_positions(plant, facts, rng)
        np.testing.assert_array_equal(dut.coupled_positions(q), q)  # the topology couples as the file does
        plant.SetPositions(context, q)
        blocks = []
        for e in dut.effectors:
            _, _, J_folded = drake_folded(plant, context, dut.effector_frame(e), G)
            world = plant.world_frame()
            J = plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, dut.effector_frame(e), np.zeros(3), world, world
            )
            np.testing.assert_allclose(dut.fold_couplings(J), J_folded, atol=KINEMATICS_TOLERANCE)
            blocks.append(J_folded)
        stacked = np.vstack(blocks)
        assert np.all(stacked[~mask] == 0.0)  # exactly: these columns do not move the effector
        seen |= np.abs(stacked) > 1e-9
    for i in range(len(dut.effectors)):
        assert np.all(seen[6 * i : 6 * i + 6][:, mask[6 * i]].any(axis=0))


def test_folded_jacobian_is_the_derivative_along_the_independent_coordinates(models):
    """Chain rule, checked without the folding formula: moving one independent coordinate (and
    the followers with it) moves the fingers at the folded Jacobian's column. Central differences,
    h = 1e-6: truncation ~h²·|p'''| ≈ 1e-12, round-off ~1e-16/h = 1e-10: tolerance 1e-8 m."""
    plant, facts = models["humanoid"]
    dut = topology_of(models, "humanoid")
    context = plant.CreateDefaultContext()
    q = coupled_random_positions(plant, facts, np.random.default_rng(5))
    h = 1e-6
    for effector in ("l_finger_b_distal", "r_finger_b"):
        frame = dut.effector_frame(effector)
        plant.SetPositions(context, q)
        _, _, J = drake_folded(plant, context, frame, coupling_matrix(plant, facts))
        for v in dut.submodel(effector).velocity_indices:  # revolute/prismatic: q index = v index here
            positions = []
            for step in (h, -h):
                q_step = q.copy()
                q_step[v] += step
                plant.SetPositions(context, dut.coupled_positions(q_step))
                positions.append(frame.CalcPoseInWorld(context).translation())
            np.testing.assert_allclose((positions[0] - positions[1]) / (2 * h), J[3:, v], atol=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, effectors",
    [("arm", None), ("humanoid", ["l_finger_a_distal", "l_finger_b_distal", "r_finger_b"])],
)
def test_symbolic_kinematics_match_drake_with_the_coupling(models, name, effectors):
    """The emitted closed forms (sub-models; the whole tree for the arm) read only independent
    positions and give Drake's pose and folded Jacobian J·G at coupled configurations."""
    plant, facts = models[name]
    dut = topology_of(models, name)
    G = coupling_matrix(plant, facts)
    followers = {c.follower_position for c in dut.couplings}
    derived = [derive_submodel_kinematics(dut, e) for e in (effectors or dut.effectors)]
    if effectors is None:
        derived.append(derive_tree_kinematics(dut))
        tree = derived[-1]
        assert tree.velocity_indices == dut.independent_velocity_indices
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(6)
    for kinematics in derived:
        assert not followers & set(kinematics.position_indices)  # a follower's q is not read
        function = kinematics.compile()
        for _ in range(3):
            q = coupled_random_positions(plant, facts, rng)
            plant.SetPositions(context, q)
            q_read = np.full_like(q, np.nan)  # NaN where the code must not read
            q_read[list(kinematics.position_indices)] = q[list(kinematics.position_indices)]
            for effector, (R, p, J) in function(q_read).items():
                R_ref, p_ref, J_ref = drake_folded(plant, context, dut.effector_frame(effector), G)
                np.testing.assert_allclose(R, R_ref, atol=KINEMATICS_TOLERANCE)
                np.testing.assert_allclose(p, p_ref, atol=KINEMATICS_TOLERANCE)
                np.testing.assert_allclose(J, J_ref[:, list(kinematics.velocity_indices)], atol=KINEMATICS_TOLERANCE)


# ---------------------------------------------------------------- opspace tree and bad input


@pytest.mark.slow
def test_opspace_tree_on_an_arm_with_a_gripper(capsys):
    assert cli.main(["tree", str(ARM)]) == 0
    out = capsys.readouterr().out
    assert "Coupled joints (mimic joints" in out
    assert "panda_leftfinger (8 dof)" in out and "panda_rightfinger (8 dof)" in out
    assert "Jacobian 2 x 6x8" in out  # the whole tree over the 8 independent velocities of nv = 9


@pytest.mark.slow
@pytest.mark.parametrize("path, effectors, independent", [(DUAL, 4, 16), (HUMANOID, 7, 32)])
def test_opspace_tree_on_a_dual_arm_and_a_humanoid(path, effectors, independent):
    text = tree_report_text(str(path))
    assert f"End effectors ({effectors}):" in text
    assert f"Jacobian {effectors} x 6x{independent}" in text


def test_a_mimic_plant_without_its_mimic_joints_is_refused_in_one_line(models):
    plant, _ = models["arm"]
    with pytest.raises(ValueError, match=r"has 1 constraint\(s\);.*a coupler constraint \(a mimic joint\) does not"):
        TreeTopology.FromPlant(plant)
    assert TreeTopology.FromPlant(plant, ignore_constraints=True).couplings == ()
    with pytest.raises(ValueError, match="mimic joint follower 'nope' is not a joint"):
        TreeTopology.FromPlant(plant, mimic_joints=[("nope", "panda_finger_joint1", 1, 0)])
    with pytest.raises(ValueError, match="mimic joint leader 'panda_hand_joint' is a weld joint"):
        TreeTopology.FromPlant(plant, mimic_joints=[("panda_finger_joint2", "panda_hand_joint", 1, 0)])
    with pytest.raises(ValueError, match=r"mimic_joints names 2 mimic joint\(s\): Drake ignored some"):
        TreeTopology.FromPlant(
            plant,
            mimic_joints=[("panda_finger_joint2", "panda_finger_joint1", 1, 0), ("panda_joint7", "panda_joint6", 1, 0)],
        )
    with pytest.raises(ValueError, match="in a cycle"):
        TreeTopology.FromPlant(
            plant,
            mimic_joints=[
                ("panda_finger_joint2", "panda_finger_joint1", 1, 0),
                ("panda_finger_joint1", "panda_finger_joint2", 1, 0),
            ],
            ignore_constraints=True,
        )


# ---------------------------------------------------------------- joint-limit metrics of an arm with a gripper


def test_joint_limit_margin_reports_the_arm_and_the_gripper_on_its_own(tmp_path):
    """The arm holds its hand near a pose while its fingers rest 2 mm from their closed limit:
    `joint_limit_margin_min` is the arm's (the joints that move the operational frame), the
    fingers' is `off_chain_joint_limit_margin_min`; both recomputed here from the log and the
    file's <limit>s (same arithmetic on the same numbers: equal to round-off)."""
    from opspace.diagrams.run import run_scenario
    from opspace.diagrams.scenario import load_scenario

    path = tmp_path / "arm_gripper.yaml"
    path.write_text(
        f"""
description: a 7-DoF arm with a parallel gripper moves its hand 3 cm
duration: 0.5
plant:
  time_step: 0.001
  discrete_contact_approximation: sap
robots:
- name: panda
  file: {ARM}
  initial_positions: [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8, 0.002, 0.002]
operational_frames:
- frame: panda_hand
servo:
  tasks:
  - kp: [100.0]
    kv: [20.0]
trajectories:
- key_poses:
  - {{time: 0.4, xyz: [0.50, 0.02, 0.58], rpy: null}}
"""
    )
    result = run_scenario(load_scenario(str(path)))
    plant = result.built.controller_plant
    limits = {
        joint.get("name"): (float(joint.find("limit").get("lower")), float(joint.find("limit").get("upper")))
        for joint in ElementTree.parse(ARM).getroot().iter("joint")
        if joint.find("limit") is not None
    }

    def margin(names):
        columns = [plant.GetJointByName(n).position_start() for n in names]
        lower, upper = np.array([limits[n][0] for n in names]), np.array([limits[n][1] for n in names])
        q = result.log["q"][:, columns]
        return np.min(np.minimum(q - lower, upper - q))

    arm = [f"panda_joint{i}" for i in range(1, 8)]
    fingers = ["panda_finger_joint1", "panda_finger_joint2"]
    assert margin(fingers) < 0.01 < margin(arm)  # the case this test is about: the slides are closest
    np.testing.assert_allclose(result.metrics["joint_limit_margin_min"], margin(arm), rtol=1e-12)
    np.testing.assert_allclose(result.metrics["off_chain_joint_limit_margin_min"], margin(fingers), rtol=1e-12)
