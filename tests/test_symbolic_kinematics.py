"""Closed-form kinematics from Drake's symbolic plant: agreement with the double plant, noise
cleaning, operation counts (by hand, against the emitted code, deterministic), sub-models against
the whole tree.

Timing (this machine): deriving and cleaning the torso with two 7-DoF arms (2 + 7 + 7 joints) takes
about 0.5 s for both sub-models and the whole tree together, so it is tested in full.
"""

import ast
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.symbolic import Expression, Variable

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig
from opspace.systems.expression_graph import ADD, CONST, ExpressionGraph, OperationCount, snap
from opspace.systems.symbolic_kinematics import (
    DEFAULT_TOLERANCE,
    analyze_tree_kinematics,
    derive_kinematics,
    derive_submodel_kinematics,
    derive_submodel_plant_kinematics,
    derive_tree_kinematics,
)
from opspace.systems.topology import TreeTopology

# The closed forms and Drake's double kinematics differ by round-off only (the snapped values are
# ~1e-16 noise); 1e-12 is the agreement the closed forms promise.
AGREEMENT = 1e-12

_LINK = '<link name="{name}"><inertial><origin xyz="{com} 0 0"/><mass value="1"/>' + (
    '<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>'
)
_JOINT = (
    '<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{x} 0 0"/>'
    '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>'
)
# The 2R planar arm of the hand count: l1 = 0.5, l2 = 0.4, both axes z.
TWO_LINK_URDF = "\n".join(
    [
        '<robot name="two_link">',
        '<link name="base"/>',
        _LINK.format(name="link1", com=0.25),
        _LINK.format(name="link2", com=0.2),
        '<link name="tip"/>',
        _JOINT.format(name="joint1", parent="base", child="link1", x=0),
        _JOINT.format(name="joint2", parent="link1", child="link2", x=0.5),
        '<joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>',
        "</robot>",
    ]
)


@pytest.fixture(scope="module")
def two_link(tmp_path_factory):
    path = tmp_path_factory.mktemp("two_link") / "two_link.urdf"
    path.write_text(TWO_LINK_URDF)
    return make_controller_plant(RobotConfig(file=str(path)))


def ast_count(source: str) -> OperationCount:
    """Arithmetic operations in the body of the first function of `source`, read with `ast`.

    x**k counts k − 1 multiplications; a unary minus is a negation unless it is part of a literal.
    """
    function = next(n for n in ast.parse(source).body if isinstance(n, ast.FunctionDef))
    add = mul = trig = other = neg = 0
    for node in ast.walk(function):
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, (ast.Add, ast.Sub)):
                add += 1
            elif isinstance(node.op, (ast.Mult, ast.Div)):
                mul += 1
            elif isinstance(node.op, ast.Pow):
                mul += node.right.value - 1
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            neg += not isinstance(node.operand, ast.Constant)
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            if node.func.id in ("sin", "cos"):
                trig += 1
            else:
                other += 1
    return OperationCount(additions=add, multiplications=mul, trigonometric=trig, other=other, negations=neg)


def counted(count: OperationCount) -> tuple[int, int, int]:
    """(additions, multiplications, sin/cos); no other function occurs in these models."""
    assert count.other == 0
    return count.additions, count.multiplications, count.trigonometric


def drake_kinematics(plant, context, frame):
    X = frame.CalcPoseInWorld(context)
    J = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, frame, np.zeros(3), plant.world_frame(), plant.world_frame()
    )
    return X.rotation().matrix(), X.translation(), J


# ---------------------------------------------------------------- counts by hand


def test_two_link_planar_arm_counts_by_hand(two_link):
    """The 2R planar arm, l1 = 0.5, l2 = 0.4, both axes z, tip at l2 along link 2.

    With s_i = sin q_i, c_i = cos q_i, Drake builds (signs as built, up to order):
        a = c0 c1 − s0 s1,   b = s0 c1 + c0 s1            (cos, sin of q0 + q1)
        R = [[a, −b, 0], [b, a, 0], [0, 0, 1]]
        p = (l1 c0 + l2 a, l1 s0 + l2 b, 0)
        J rows [ω; v]: ω = (0, 0, 1) per column; v col 0 = (−p_y, p_x, 0), v col 1 = (−l2 b, l2 a, 0).
    Raw (every entry written out as a tree):
        a, −b, b, a: 1 add + 2 mul + 4 trig each            ->  4 add,  8 mul, 16 trig
        p_x, p_y: l1·c + l2·(a or b): 1 + 1 add, 2 + 2 mul, 1 + 4 trig each  ->  4 add, 8 mul, 10 trig
        pose: 8 add, 16 mul, 26 trig
        J v col 0 = (−p_y, p_x): as p                       ->  4 add,  8 mul, 10 trig
        J v col 1 = (−l2 b, l2 a): 1 add + 3 mul + 4 trig each ->  2 add,  6 mul,  8 trig
        J: 6 add, 14 mul, 18 trig; pose + J: 14 add, 30 mul, 44 trig
    CSE (each distinct subexpression once; −b and −p_y are negations of b and p_y, not counted):
        sin q0, sin q1, cos q0, cos q1: 4 trig; c0 c1, s0 s1, s0 c1, c0 s1: 4 mul; a, b: 2 add
        p: l1 c0, l2 a, l1 s0, l2 b: 4 mul; 2 add           ->  pose: 4 add, 8 mul, 4 trig
        J: needs a, b, p (4 add, 8 mul, 4 trig) and l2 b, l2 a as new products (2 mul): 4 add, 10 mul
        pose + J: the pose adds nothing to J                ->  4 add, 10 mul, 4 trig
    """
    k = derive_tree_kinematics(TreeTopology.FromPlant(two_link))
    assert counted(k.count(part="pose", cse=False)) == (8, 16, 26)
    assert counted(k.count(part="jacobian", cse=False)) == (6, 14, 18)
    assert counted(k.count(cse=False)) == (14, 30, 44)
    assert counted(k.count(part="pose")) == (4, 8, 4)
    assert counted(k.count(part="jacobian")) == (4, 10, 4)
    assert counted(k.count()) == (4, 10, 4)
    assert k.distinct_angles() == 2


def test_five_link_tree_whole_tree_evaluates_each_angle_once(five_link_tree):
    """Five revolute joints: the whole tree needs sin and cos of each angle once (10); the two
    sub-models one by one need 6 each, the trunk angle twice. Every other subexpression of the
    five-link tree's kinematics lies on one arm (the trunk's rotation about z costs no arithmetic)."""
    analysis = analyze_tree_kinematics(TreeTopology.FromPlant(five_link_tree))
    tree, left, right = analysis.tree, analysis.submodels["left_tip"], analysis.submodels["right_tip"]
    assert tree.count().trigonometric == 10
    assert left.count().trigonometric == right.count().trigonometric == 6
    assert counted(analysis.sum_of_submodels() - tree.count()) == (0, 0, 2)
    # Raw trees are the same expressions however they were derived.
    assert tree.count(cse=False) == left.count(cse=False) + right.count(cse=False)


@pytest.mark.parametrize("model", ["five_link_tree", "torso_bimanual", "three_finger_hand", "floating_upper_body"])
@pytest.mark.slow
def test_whole_tree_restricted_to_one_effector_counts_as_its_submodel(model, request):
    topology = TreeTopology.FromPlant(request.getfixturevalue(model))
    analysis = analyze_tree_kinematics(topology)
    for effector, submodel in analysis.submodels.items():
        for part in ("pose", "jacobian", "all"):
            assert analysis.tree.count([effector], part) == submodel.count(part=part)
            assert analysis.tree.count([effector], part, cse=False) == submodel.count(part=part, cse=False)
    assert analysis.tree.count().total <= analysis.sum_of_submodels().total


@pytest.mark.parametrize("model", ["three_finger_hand", "floating_upper_body"])
@pytest.mark.slow
def test_submodel_plant_derivation_gives_the_same_closed_forms(model, request):
    """Megahed's decomposition done literally (each arm its own plant) against the tree's chain."""
    topology = TreeTopology.FromPlant(request.getfixturevalue(model))
    for effector in topology.effectors:
        from_chain = derive_submodel_kinematics(topology, effector)
        from_plant = derive_submodel_plant_kinematics(topology, effector)
        assert from_plant.velocity_indices == from_chain.velocity_indices
        assert from_plant.count() == from_chain.count()
        assert from_plant.count(cse=False) == from_chain.count(cse=False)


# ---------------------------------------------------------------- agreement with the double plant


@pytest.mark.parametrize(
    "model", ["two_link", "five_link_tree", "torso_bimanual", "three_finger_hand", "floating_upper_body"]
)
@pytest.mark.slow
def test_emitted_functions_match_drake(model, request, random_positions):
    plant = request.getfixturevalue(model)
    topology = TreeTopology.FromPlant(plant)
    analysis = analyze_tree_kinematics(topology)
    functions = {k.name: (k, k.compile()) for k in [*analysis.submodels.values(), analysis.tree]}
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = random_positions(plant, rng)
        plant.SetPositions(context, q)
        for kinematics, function in functions.values():
            outputs = function(q)
            assert list(outputs) == list(kinematics.effectors)
            for effector, (R, p, J) in outputs.items():
                R_drake, p_drake, J_drake = drake_kinematics(plant, context, topology.effector_frame(effector))
                np.testing.assert_allclose(R, R_drake, rtol=0, atol=AGREEMENT)
                np.testing.assert_allclose(p, p_drake, rtol=0, atol=AGREEMENT)
                np.testing.assert_allclose(J, J_drake[:, list(kinematics.velocity_indices)], rtol=0, atol=AGREEMENT)


def test_cleaned_drake_expressions_match_drake(five_link_tree, random_positions):
    topology = TreeTopology.FromPlant(five_link_tree)
    kinematics = derive_submodel_kinematics(topology, "right_tip")
    R, p = kinematics.pose("right_tip")
    J = kinematics.jacobian("right_tip")
    assert isinstance(R[0, 0], Expression)
    variables = {v.get_name() for e in [*R.ravel(), *p, *J.ravel()] for v in e.GetVariables()}
    assert variables == {"q[0]", "q[3]", "q[4]"}  # only the chain's joints
    context = five_link_tree.CreateDefaultContext()
    q = random_positions(five_link_tree, np.random.default_rng(5))
    five_link_tree.SetPositions(context, q)
    env = {kinematics.variables[i]: q[i] for i in kinematics.position_indices}

    def evaluate(array):
        return np.array([e.Evaluate(env) for e in np.ravel(array)]).reshape(np.shape(array))

    R_drake, p_drake, J_drake = drake_kinematics(five_link_tree, context, topology.effector_frame("right_tip"))
    np.testing.assert_allclose(evaluate(R), R_drake, rtol=0, atol=AGREEMENT)
    np.testing.assert_allclose(evaluate(p), p_drake, rtol=0, atol=AGREEMENT)
    np.testing.assert_allclose(evaluate(J), J_drake[:, [0, 3, 4]], rtol=0, atol=AGREEMENT)


def test_source_can_be_written_and_imported(tmp_path, five_link_tree):
    kinematics = derive_tree_kinematics(TreeTopology.FromPlant(five_link_tree))
    path = tmp_path / "five_link_kinematics.py"
    path.write_text(kinematics.python_source(function_name="five_link_kinematics"))
    namespace = {}
    exec(compile(path.read_text(), str(path), "exec"), namespace)
    outputs = namespace["five_link_kinematics"](np.zeros(5))
    np.testing.assert_allclose(outputs["left_tip"][1], [0.65, 0.20, 0.80], atol=1e-15)  # q = 0 (URDF header)
    assert outputs["right_tip"][2].shape == (6, 5)


# ---------------------------------------------------------------- counting and determinism


@pytest.mark.parametrize("model", ["two_link", "five_link_tree", "three_finger_hand", "floating_upper_body"])
@pytest.mark.slow
def test_counts_are_the_operations_of_the_emitted_code(model, request):
    topology = TreeTopology.FromPlant(request.getfixturevalue(model))
    for kinematics in [derive_submodel_kinematics(topology, topology.effectors[0]), derive_tree_kinematics(topology)]:
        assert ast_count(kinematics.python_source()) == kinematics.count()
        assert ast_count(kinematics.python_source(cse=False)) == kinematics.count(cse=False)


def test_counts_and_source_are_the_same_on_every_run(five_link_tree):
    topology = TreeTopology.FromPlant(five_link_tree)
    first, second = derive_tree_kinematics(topology), derive_tree_kinematics(topology)
    assert first.count() == second.count() and first.count(cse=False) == second.count(cse=False)
    assert first.python_source() == second.python_source()
    # Another interpreter with another string-hash seed derives the same counts and source.
    script = (
        "from diagrams.tree import analyze_model\n"
        "a = analyze_model('package://opspace_models/tree/five_link_tree.urdf')\n"
        "print(repr((a.tree.count(), a.tree.count(cse=False))))\n"
        "print(a.tree.python_source(), end='')\n"
    )
    environment = dict(os.environ, PYTHONHASHSEED="12345")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=environment, check=True)
    counts_line, source = result.stdout.split("\n", 1)
    assert counts_line == repr((first.count(), first.count(cse=False)))
    assert source == first.python_source()


# ---------------------------------------------------------------- noise cleaning


def test_rpy_noise_is_cleaned(five_link_tree):
    """The shoulders' rpy (−π/2, 0, 0) puts cos(π/2) = 6.1e-17 into the joint frames."""
    topology = TreeTopology.FromPlant(five_link_tree)
    kinematics = derive_tree_kinematics(topology)
    assert kinematics.parameter_cleaning.snapped_constants > 0
    assert 0 < kinematics.parameter_cleaning.max_deviation < 1e-15
    graph = kinematics.graph
    for node in graph._reachable(kinematics.roots()):
        key = graph.key(node)
        constants = [key[1]] if key[0] == CONST else []
        if key[0] == ADD:
            constants = [key[1], *(c for c, _ in key[2])]
        for c in constants:
            assert c == 0 or abs(c) >= DEFAULT_TOLERANCE
            assert abs(abs(c) - 1) == 0 or abs(abs(c) - 1) >= DEFAULT_TOLERANCE
    # Without cleaning the same kinematics carry noise terms: longer trees, still correct.
    noisy = derive_kinematics(
        five_link_tree, [(e, topology.submodel(e).frame_index) for e in topology.effectors], tolerance=0.0
    )
    assert noisy.count(cse=False).total > kinematics.count(cse=False).total
    assert noisy.count().total > kinematics.count().total
    q = np.linspace(-1.0, 1.0, 5)
    for (R, p, J), (R_clean, p_clean, J_clean) in zip(noisy.compile()(q).values(), kinematics.compile()(q).values()):
        np.testing.assert_allclose(R_clean, R, atol=AGREEMENT)
        np.testing.assert_allclose(p_clean, p, atol=AGREEMENT)
        np.testing.assert_allclose(J_clean, J, atol=AGREEMENT)


def test_expression_graph_cleaning_and_interning():
    x, y = Variable("x"), Variable("y")
    graph = ExpressionGraph({x: 0, y: 1})
    # Coefficients within the tolerance of 0 or ±1 snap; the rest stay.
    assert snap(6e-17, 1e-12) == 0.0 and snap(-0.9999999999999998, 1e-12) == -1.0 and snap(0.4, 1e-12) == 0.4
    assert graph.add_expression(x + 6e-17 * y) == graph.add_expression(Expression(x))
    assert graph.add_expression(0.9999999999999998 * x) == graph.add_expression(Expression(x))
    assert graph.cleaning.snapped_constants == 2
    # x − y and y − x are one sum and its negation; sin(−x) = −sin(x); cos(−x) = cos(x).
    a, b = graph.add_expression(x - y), graph.add_expression(y - x)
    assert graph.key(b) == (graph.key(b)[0], a)
    assert graph.count([a, b]) == OperationCount(additions=1, negations=1)
    from pydrake.symbolic import cos, sin

    assert graph.key(graph.add_expression(sin(-x)))[1] == graph.add_expression(sin(x))
    assert graph.add_expression(cos(-x)) == graph.add_expression(cos(x))
    # sin(x) used twice is evaluated once under CSE, twice as raw trees.
    e1, e2 = graph.add_expression(2 * sin(x) + y), graph.add_expression(3 * sin(x) * y)
    assert graph.count([e1, e2]) == OperationCount(additions=1, multiplications=3, trigonometric=1)
    assert graph.count([e1, e2], cse=False) == OperationCount(additions=1, multiplications=3, trigonometric=2)


def test_bad_arguments():
    x = Variable("x")
    with pytest.raises(ValueError, match="tolerance=-1"):
        ExpressionGraph({x: 0}, tolerance=-1)
    with pytest.raises(ValueError, match="'z' is not one of the graph's variables"):
        ExpressionGraph({x: 0}).add_expression(Expression(Variable("z")))


def test_unknown_effector_is_named(five_link_tree):
    kinematics = derive_submodel_kinematics(TreeTopology.FromPlant(five_link_tree), "left_tip")
    with pytest.raises(ValueError, match="effector='right_tip' is not derived here"):
        kinematics.pose("right_tip")
    with pytest.raises(ValueError, match="effector='nose' is not an end effector"):
        derive_submodel_kinematics(TreeTopology.FromPlant(five_link_tree), "nose")


@pytest.mark.slow
def test_rounded_angles_in_a_vendor_file_are_kept_not_snapped():
    """Kinova's Gen3 URDF (tests/data/third_party, unedited) writes π as rpy="3.1416": a real 7.3e-6
    rad rotation, not round-off. The default tolerance keeps it (the closed form stays exact); a
    tolerance of 1e-4 snaps it, shrinks the trees and moves the kinematics by about as much."""
    from opspace.diagrams.tree import analyze_model

    package = "kortex_description"
    root = os.path.join(os.path.dirname(__file__), "data", "third_party", package)
    urdf = os.path.join(root, "arms", "gen3", "7dof", "urdf", "GEN3_URDF_V12.urdf")
    exact = analyze_model(urdf, {package: root}).tree
    snapped = analyze_model(urdf, {package: root}, tolerance=1e-4).tree
    assert exact.parameter_cleaning.max_deviation < 1e-14
    assert 7e-6 < snapped.parameter_cleaning.max_deviation < 7.5e-6
    assert snapped.count(cse=False).total * 10 < exact.count(cse=False).total
    plant = make_controller_plant(RobotConfig(file=urdf, package_paths={package: root}))
    context = plant.CreateDefaultContext()
    q = np.random.default_rng(6).uniform(-1.0, 1.0, plant.num_positions())
    plant.SetPositions(context, q)
    (effector,) = exact.effectors
    R_drake, p_drake, J_drake = drake_kinematics(plant, context, plant.GetFrameByName(effector))
    R, p, J = exact.compile()(q)[effector]
    np.testing.assert_allclose(p, p_drake, rtol=0, atol=AGREEMENT)
    np.testing.assert_allclose(J, J_drake, rtol=0, atol=AGREEMENT)
    _, p_snapped, _ = snapped.compile()(q)[effector]
    assert 1e-9 < np.abs(p_snapped - p_drake).max() < 1e-4


def test_powers_quotients_and_other_functions_count_as_emitted():
    """3·x³·y⁻² + sqrt(x)/y: x³ is 2 multiplications, y⁻² one multiplication and one division, the
    coefficient 3 one more; the quotient one division, sqrt one "other"; one addition joins them."""
    from pydrake.symbolic import sqrt

    x, y = Variable("x"), Variable("y")
    graph = ExpressionGraph({x: 0, y: 1})
    node = graph.add_expression(3 * x**3 * y**-2 + sqrt(x) / y)
    expected = OperationCount(additions=1, multiplications=6, other=1)
    assert graph.count([node]) == graph.count([node], cse=False) == expected
    outputs = {"e": {"value": np.array([node])}}
    for cse in (True, False):
        source = graph.python_function_source(outputs, function_name="f", cse=cse)
        assert ast_count(source) == expected
        namespace = {}
        exec(source, namespace)
        q = np.array([1.7, 0.6])
        np.testing.assert_allclose(namespace["f"](q)["e"][0], [3 * 1.7**3 / 0.6**2 + np.sqrt(1.7) / 0.6], rtol=1e-15)
