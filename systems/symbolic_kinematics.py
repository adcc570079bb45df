"""Closed-form kinematics of tree-structured robots, per sub-model and for the whole tree.

Megahed (1988) derives the symbolic kinematics of a tree robot one sub-model (arm) at a time and
counts the arithmetic operations each model needs. Here the closed forms come from the
MultibodyPlant itself: `plant.ToSymbolic()` evaluated on a context whose positions are Drake
Variables `q[i]` gives the pose X_WE (R, p) and the Jacobian J_WE = ∂V_WE/∂v ([ω; v], expressed in
the world) of each end-effector frame E as `pydrake.symbolic.Expression`s.

* **Sub-model** (`derive_submodel_kinematics`): only the positions of the joints on the effector's
  chain are Variables; every other joint is at its default position (a constant, which the
  effector's kinematics do not depend on). The Jacobian keeps the chain's columns (6 × n_i).
* **Whole tree** (`derive_tree_kinematics`): every position is a Variable and all effectors' poses
  and full 6 × nv Jacobians come from one context, so common subexpressions of the trunk are one
  node of one graph and are counted once.
* **Mimic joints** (the topology's couplings, q_f = ratio · q_i + bias): the follower's position is
  not a Variable but that affine function of its independent joint's Variable, so poses are
  functions of the independent positions only, and the Jacobians are w.r.t. the independent
  velocities: a follower's column, times its ratio, is added to its leader's
  (`TreeTopology.fold_couplings`) and is not a column. The whole tree's Jacobian then has
  `topology.independent_velocity_indices` as columns (nv minus the number of mimic joints); a
  sub-model's has its `velocity_indices`, which hold the leader of a follower on its chain.

Noise cleaning, in two stages, both with `tolerance` (default 1e-12, `DEFAULT_TOLERANCE`):

1. *Parameters, before the derivation.* URDF/SDFormat rpy rotations give fixed-frame rotation
   matrices with entries like cos(π/2) = 6.1e-17; multiplied through a chain they leave terms like
   6e-17·sin(q) and, worse, turn every sparse rotation dense, so the trees grow by orders of
   magnitude (a 7-DoF arm: 225,000 nodes instead of 4,600). Every FixedOffsetFrame pose (URDF joint
   origins, `<frame>`s, Drake's own axis frames) is therefore snapped in the symbolic context:
   rotation entries within `tolerance` of 0 become 0, entries within `tolerance` of ±1 whose row
   and column are otherwise 0 become ±1, translation entries within `tolerance` of 0 become 0.
2. *Expressions, after it.* Every constant leaf of the derived trees is snapped the same way while
   the expressions are rebuilt into an `ExpressionGraph` (see `systems/expression_graph.py`), which
   also merges like terms and interns equal subexpressions.

Both stages record what they changed (`CleaningReport`: how many values, largest deviation), so a
snap that would matter (a deviation near the tolerance) is visible. A snapped value moves by less
than the tolerance, so the cleaned closed forms agree with Drake's double kinematics to about the
tolerance times the model's lengths (≈1e-16 in practice: only round-off is removed).

Dynamics for the compiled kernels (`derive_dynamics`): the scalar-generic recursions of
`systems/recursive_dynamics.py` (poses, J and J̇v of the operational frames, b(q, v) = C(q, v) v,
A(q), g(q)) run on `GraphScalar`s, which record every operation as an interned, cleaned node of one
ExpressionGraph over the state x = [q; v]; `systems/kernel_codegen.py` emits C from it. This path
does not go through Drake's symbolic Expressions: converting Drake's symbolic CalcBiasTerm into a
graph walks its trees without sharing (18.7 s for the PUMA's b, against 0.1 s for the recursions).

Operation counts (`SymbolicKinematics.count`) follow the rules of `systems/expression_graph.py`:
additions/subtractions, multiplications/divisions, sin/cos; raw = every output entry written out as
a tree, CSE = each distinct subexpression of the set once (sin q_i, cos q_i once per angle).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from pydrake.math import RigidTransform_, RotationMatrix_
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame_, FrameIndex, JacobianWrtVariable
from pydrake.symbolic import Expression, Variable

from opspace.systems.expression_graph import DEFAULT_TOLERANCE, CleaningReport, ExpressionGraph, OperationCount
from opspace.systems.topology import TreeTopology, fold_couplings

PARTS = ("pose", "jacobian", "all")


def snap_rotation(R: np.ndarray, tolerance: float, report: CleaningReport | None = None) -> np.ndarray:
    """R with entries within `tolerance` of 0 set to 0, then entries within `tolerance` of ±1 whose
    row and column are otherwise exactly 0 set to ±1 (so orthonormality is kept to round-off)."""
    R = np.array(R, dtype=float)
    cleaned = R.copy()
    cleaned[np.abs(cleaned) < tolerance] = 0.0
    for i in range(3):
        for j in range(3):
            near_one = abs(abs(cleaned[i, j]) - 1.0) < tolerance
            others_zero = np.count_nonzero(cleaned[i, :]) == 1 and np.count_nonzero(cleaned[:, j]) == 1
            if near_one and others_zero:
                cleaned[i, j] = np.copysign(1.0, cleaned[i, j])
    if report is not None:
        for before, after in zip(R.ravel(), cleaned.ravel()):
            if before != after:
                report.record(abs(before - after))
    return cleaned + 0.0


def snap_translation(p: np.ndarray, tolerance: float, report: CleaningReport | None = None) -> np.ndarray:
    p = np.array(p, dtype=float)
    cleaned = np.where(np.abs(p) < tolerance, 0.0, p) + 0.0
    if report is not None:
        for before, after in zip(p, cleaned):
            if before != after:
                report.record(abs(before - after))
    return cleaned


def clean_fixed_frame_poses(
    plant, symbolic_plant, symbolic_context, tolerance: float = DEFAULT_TOLERANCE
) -> CleaningReport:
    """Sets every FixedOffsetFrame pose of `symbolic_plant` (= plant.ToSymbolic()) in
    `symbolic_context` to the double plant's default pose, snapped (see the module docstring)."""
    report = CleaningReport(tolerance=tolerance)
    context = plant.CreateDefaultContext()
    for i in range(plant.num_frames()):
        frame = plant.get_frame(FrameIndex(i))
        if not isinstance(frame, FixedOffsetFrame_[float]):
            continue
        X_PF = frame.GetPoseInParentFrame(context)
        R = snap_rotation(X_PF.rotation().matrix(), tolerance, report)
        p = snap_translation(X_PF.translation(), tolerance, report)
        to_expression = np.vectorize(Expression, otypes=[object])
        X_clean = RigidTransform_[Expression](RotationMatrix_[Expression](to_expression(R)), to_expression(p))
        symbolic_plant.get_frame(FrameIndex(i)).SetPoseInParentFrame(symbolic_context, X_clean)
    return report


@dataclasses.dataclass
class SymbolicKinematics:
    """Closed-form poses and Jacobians of some effectors, as a cleaned expression graph.

    Attributes:
        name: what was derived (an effector's name for a sub-model, "whole tree").
        effectors: the effectors, in output order.
        graph: the cleaned, interned expression DAG of every output.
        nodes: effector -> {"R": 3×3, "p": (3,), "J": 6×len(velocity_indices)} node-id arrays.
        position_indices: the plant positions that are Variables (the emitted code reads q[i] for these).
        velocity_indices: the plant velocities that are the Jacobian's columns, in column order.
        variables: position index -> the Drake Variable `q[i]`.
        parameter_cleaning: what snapping the fixed-frame poses changed.
        derivation_seconds: Drake's symbolic evaluation; conversion_seconds: cleaning + interning.
    """

    name: str
    effectors: tuple[str, ...]
    graph: ExpressionGraph
    nodes: dict[str, dict[str, np.ndarray]]
    position_indices: tuple[int, ...]
    velocity_indices: tuple[int, ...]
    variables: dict[int, Variable]
    parameter_cleaning: CleaningReport
    derivation_seconds: float
    conversion_seconds: float

    def __post_init__(self):
        self._expression_cache = {}

    @property
    def expression_cleaning(self) -> CleaningReport:
        return self.graph.cleaning

    def _check(self, effector: str) -> str:
        if effector not in self.nodes:
            raise ValueError(f"effector={effector!r} is not derived here (effectors: {list(self.effectors)})")
        return effector

    def _expressions(self, nodes: np.ndarray) -> np.ndarray:
        flat = [self.graph.to_expression(int(n), self._expression_cache) for n in nodes.ravel()]
        return np.array(flat, dtype=object).reshape(nodes.shape)

    def pose(self, effector: str) -> tuple[np.ndarray, np.ndarray]:
        """(R_WE 3×3, p_WE (3,)) as cleaned Drake Expressions of the Variables q[i]."""
        nodes = self.nodes[self._check(effector)]
        return self._expressions(nodes["R"]), self._expressions(nodes["p"])

    def jacobian(self, effector: str) -> np.ndarray:
        """J_WE (6 × len(velocity_indices)), rows [ω; v] in the world, as cleaned Drake Expressions."""
        return self._expressions(self.nodes[self._check(effector)]["J"])

    def roots(self, effectors=None, part: str = "all") -> np.ndarray:
        """The output node ids of `part` ("pose": R and p, "jacobian": J, "all") of the effectors."""
        if part not in PARTS:
            raise ValueError(f"part={part!r} is not one of {PARTS}")
        effectors = self.effectors if effectors is None else [self._check(e) for e in effectors]
        arrays = []
        for e in effectors:
            if part in ("pose", "all"):
                arrays += [self.nodes[e]["R"].ravel(), self.nodes[e]["p"].ravel()]
            if part in ("jacobian", "all"):
                arrays.append(self.nodes[e]["J"].ravel())
        return np.concatenate(arrays).astype(np.int64)

    def count(self, effectors=None, part: str = "all", *, cse: bool = True) -> OperationCount:
        """Operations to evaluate `part` of the effectors' kinematics; see `ExpressionGraph.count`."""
        return self.graph.count(self.roots(effectors, part), cse=cse)

    def distinct_angles(self, effectors=None, part: str = "all") -> int:
        return self.graph.distinct_trigonometric_arguments(self.roots(effectors, part))

    def function_name(self) -> str:
        text = "".join(c if c.isalnum() else "_" for c in self.name).strip("_") or "model"
        if text[0].isdigit():
            text = "_" + text
        return f"{text}_kinematics"

    def python_source(self, function_name: str | None = None, *, cse: bool = True) -> str:
        """Source of a module with `def <name>(q)`: q is the plant's position vector; returns
        {effector: (R_WE, p_WE, J_WE)} as numpy arrays (J: the columns `velocity_indices`)."""
        name = function_name or self.function_name()
        columns = ", ".join(str(v) for v in self.velocity_indices)
        doc = (
            f"Pose and Jacobian of {', '.join(self.effectors)} ({self.name}); generated by opspace from "
            f"Drake's symbolic kinematics.\n\n    q: the plant's positions (reads q[i], i in "
            f"{list(self.position_indices)}). Returns {{effector: (R_WE 3x3, p_WE (3,), J_WE 6x"
            f"{len(self.velocity_indices)})}}, J's columns = velocities [{columns}], rows [w; v] in world.\n    "
        )
        outputs = {
            e: {"R": self.nodes[e]["R"], "p": self.nodes[e]["p"], "J": self.nodes[e]["J"]} for e in self.effectors
        }
        return self.graph.python_function_source(outputs, function_name=name, docstring=doc, cse=cse)

    def compile(self, *, cse: bool = True):
        """The function of `python_source`, exec'd: q -> {effector: (R, p, J)}."""
        source = self.python_source(cse=cse)
        namespace: dict = {}
        exec(compile(source, f"<opspace generated {self.name}>", "exec"), namespace)
        return namespace[self.function_name()]


def _require_double_plant(plant) -> None:
    if not isinstance(plant, MultibodyPlant):
        raise ValueError(
            f"plant of type {type(plant).__name__} is not a double MultibodyPlant (use the model's own plant)"
        )
    if not plant.is_finalized():
        raise ValueError("plant is not finalized")


def derive_kinematics(
    plant,
    frames: list[tuple[str, int]],
    *,
    symbolic_positions=None,
    velocity_columns=None,
    export_positions=None,
    export_velocities=None,
    couplings=(),
    name: str = "model",
    tolerance: float = DEFAULT_TOLERANCE,
) -> SymbolicKinematics:
    """Symbolic poses and Jacobians of `frames` of a double MultibodyPlant.

    Args:
        plant: a finalized MultibodyPlant (double).
        frames: (effector name, FrameIndex as int) pairs.
        symbolic_positions: the position indices that become Variables (None: all); the others stay
            at the plant's default positions.
        velocity_columns: the velocity indices kept as Jacobian columns (None: all).
        export_positions, export_velocities: map this plant's position / velocity indices to the
            indices the results are expressed in (the Variables' names `q[i]`, `position_indices`,
            `velocity_indices`); for a sub-model plant, its indices in the tree plant. Default: same.
        couplings: `systems.topology.JointCoupling`s (this plant's indices): each follower's position
            becomes ratio · q_independent + bias, and J is folded (see the module docstring); a
            follower's velocity should then not be among `velocity_columns` (its column is zero).
        name: the derivation's name.
        tolerance: snap threshold (see the module docstring).
    """
    _require_double_plant(plant)
    if not (tolerance >= 0 and np.isfinite(tolerance)):
        raise ValueError(f"tolerance={tolerance!r} is not a finite non-negative number")
    nq, nv = plant.num_positions(), plant.num_velocities()
    symbolic_positions = list(range(nq)) if symbolic_positions is None else [int(i) for i in symbolic_positions]
    velocity_columns = list(range(nv)) if velocity_columns is None else [int(i) for i in velocity_columns]
    export_positions = list(range(nq)) if export_positions is None else [int(i) for i in export_positions]
    export_velocities = list(range(nv)) if export_velocities is None else [int(i) for i in export_velocities]
    start = time.perf_counter()
    symbolic = plant.ToSymbolic()
    context = symbolic.CreateDefaultContext()
    parameter_cleaning = clean_fixed_frame_poses(plant, symbolic, context, tolerance)
    q = np.array([Expression(float(c)) for c in plant.GetPositions(plant.CreateDefaultContext())], dtype=object)
    variables = {}
    for i in symbolic_positions:
        exported = export_positions[i]
        variables[exported] = Variable(f"q[{exported}]")
        q[i] = Expression(variables[exported])
    for c in couplings:
        q[c.follower_position] = c.ratio * q[c.independent_position] + c.bias
    symbolic.SetPositions(context, q)
    world = symbolic.world_frame()
    derived = {}
    for effector, frame_index in frames:
        frame = symbolic.get_frame(FrameIndex(frame_index))
        X_WE = frame.CalcPoseInWorld(context)
        J_WE = symbolic.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
        J_WE = fold_couplings(J_WE, couplings)
        derived[effector] = (X_WE.rotation().matrix(), X_WE.translation(), J_WE[:, velocity_columns])
    derivation_seconds = time.perf_counter() - start
    start = time.perf_counter()
    graph = ExpressionGraph({v: i for i, v in variables.items()}, tolerance)
    nodes = {}
    for effector, (R, p, J) in derived.items():
        nodes[effector] = {"R": graph.add_expressions(R), "p": graph.add_expressions(p), "J": graph.add_expressions(J)}
    conversion_seconds = time.perf_counter() - start
    return SymbolicKinematics(
        name=name,
        effectors=tuple(e for e, _ in frames),
        graph=graph,
        nodes=nodes,
        position_indices=tuple(sorted(export_positions[i] for i in symbolic_positions)),
        velocity_indices=tuple(export_velocities[i] for i in velocity_columns),
        variables=dict(sorted(variables.items())),
        parameter_cleaning=parameter_cleaning,
        derivation_seconds=derivation_seconds,
        conversion_seconds=conversion_seconds,
    )


def derive_submodel_kinematics(
    topology: TreeTopology, effector: str, *, tolerance: float = DEFAULT_TOLERANCE
) -> SymbolicKinematics:
    """The closed-form kinematics of one sub-model: only its chain's joints symbolic, J its columns
    (with mimic joints: its independent positions and velocities, see the module docstring)."""
    submodel = topology.submodel(effector)
    return derive_kinematics(
        topology.plant,
        [(effector, submodel.frame_index)],
        symbolic_positions=submodel.position_indices,
        velocity_columns=submodel.velocity_indices,
        couplings=topology.couplings,
        name=effector,
        tolerance=tolerance,
    )


def derive_submodel_plant_kinematics(
    topology: TreeTopology, effector: str, *, tolerance: float = DEFAULT_TOLERANCE
) -> SymbolicKinematics:
    """The same closed forms derived from the sub-model as its own plant (`make_submodel_plant`).

    The chain plant has no couplings: a mimic joint on the chain is its own coordinate here."""
    sub = topology.make_submodel_plant(effector)
    return derive_kinematics(
        sub.plant,
        [(effector, int(sub.frame.index()))],
        export_positions=sub.position_indices,
        export_velocities=sub.velocity_indices,
        name=effector,
        tolerance=tolerance,
    )


def derive_tree_kinematics(topology: TreeTopology, *, tolerance: float = DEFAULT_TOLERANCE) -> SymbolicKinematics:
    """Every effector's pose and full 6 × nv Jacobian from one symbolic context (one graph); with
    mimic joints, over the independent positions and velocities (see the module docstring)."""
    frames = [(e, topology.submodel(e).frame_index) for e in topology.effectors]
    return derive_kinematics(
        topology.plant,
        frames,
        symbolic_positions=topology.independent_position_indices,
        velocity_columns=topology.independent_velocity_indices,
        couplings=topology.couplings,
        name="whole tree",
        tolerance=tolerance,
    )


@dataclasses.dataclass(frozen=True)
class CountRow:
    """One line of the operation-count table."""

    model: str
    part: str
    raw: OperationCount
    cse: OperationCount


@dataclasses.dataclass
class TreeKinematicsAnalysis:
    """Sub-model-by-sub-model against whole-tree symbolic kinematics of one topology.

    Attributes:
        topology: the tree.
        submodels: effector -> its sub-model's SymbolicKinematics.
        tree: the whole-tree SymbolicKinematics.
    """

    topology: TreeTopology
    submodels: dict[str, SymbolicKinematics]
    tree: SymbolicKinematics

    def rows(self) -> list[CountRow]:
        rows = []
        labels = {"pose": "pose (R, p)", "jacobian": "Jacobian", "all": "pose + Jacobian"}
        total_raw, total_cse = OperationCount(), OperationCount()
        for effector, kinematics in self.submodels.items():
            n = len(kinematics.velocity_indices)
            for part in PARTS:
                label = labels[part] + (f" 6x{n}" if part == "jacobian" else "")
                rows.append(
                    CountRow(
                        f"{effector} ({n} dof)",
                        label,
                        kinematics.count(part=part, cse=False),
                        kinematics.count(part=part),
                    )
                )
            total_raw = total_raw + kinematics.count(cse=False)
            total_cse = total_cse + kinematics.count()
        rows.append(CountRow("sum of sub-models", labels["all"], total_raw, total_cse))
        nv = len(self.tree.velocity_indices)
        for part in PARTS:
            label = labels[part] + (f" {len(self.tree.effectors)} x 6x{nv}" if part == "jacobian" else "")
            rows.append(
                CountRow("whole tree", label, self.tree.count(part=part, cse=False), self.tree.count(part=part))
            )
        return rows

    def table(self) -> str:
        """The operation counts as a text table."""
        rows = self.rows()
        width_model = max(len(r.model) for r in rows)
        width_part = max(len(r.part) for r in rows)
        head = (
            f"{'model':<{width_model}}  {'outputs':<{width_part}}  "
            f"{'raw: add':>9} {'mul':>8} {'trig':>7}   {'CSE: add':>8} {'mul':>6} {'trig':>5}"
        )
        lines = [
            "Operation counts (add = additions/subtractions, mul = multiplications/divisions, trig = sin/cos;",
            "raw = each output entry written out as a tree, CSE = each distinct subexpression once;",
            "negations not counted)",
            head,
            "-" * len(head),
        ]
        previous = None
        for r in rows:
            model = r.model if r.model != previous else ""
            previous = r.model
            lines.append(
                f"{model:<{width_model}}  {r.part:<{width_part}}  {r.raw.additions:>9} {r.raw.multiplications:>8} "
                f"{r.raw.trigonometric:>7}   {r.cse.additions:>8} {r.cse.multiplications:>6} {r.cse.trigonometric:>5}"
            )
        saved = self.sum_of_submodels() - self.tree.count()
        lines.append(
            f"Whole-tree CSE shares the trunk: {saved.additions} additions, {saved.multiplications} multiplications, "
            f"{saved.trigonometric} sin/cos fewer than the sub-models one by one."
        )
        others = sum(r.cse.other for r in rows) + sum(r.raw.other for r in rows)
        if others:
            lines.append(
                "Other functions (sqrt, atan2, ...): "
                + ", ".join(f"{r.model} {r.part}: raw {r.raw.other}, CSE {r.cse.other}" for r in rows if r.cse.other)
            )
        return "\n".join(lines)

    def sum_of_submodels(self) -> OperationCount:
        total = OperationCount()
        for kinematics in self.submodels.values():
            total = total + kinematics.count()
        return total


def analyze_tree_kinematics(topology: TreeTopology, *, tolerance: float = DEFAULT_TOLERANCE) -> TreeKinematicsAnalysis:
    """Each sub-model's closed-form kinematics and the whole tree's, for the count comparison."""
    submodels = {e: derive_submodel_kinematics(topology, e, tolerance=tolerance) for e in topology.effectors}
    return TreeKinematicsAnalysis(
        topology=topology, submodels=submodels, tree=derive_tree_kinematics(topology, tolerance=tolerance)
    )


# ------------------------------------------------------------------ dynamics for compiled kernels


class GraphScalar:
    """A scalar recorded into an ExpressionGraph: arithmetic on it adds (interned) nodes.

    The scalar-generic recursions of `systems.recursive_dynamics` run on it to build the closed
    forms of the servo's and the estimator's terms; results that fold to constants come back as
    Python floats.
    """

    __slots__ = ("graph", "node")

    def __init__(self, graph: ExpressionGraph, node: int):
        self.graph = graph
        self.node = node

    def _wrap(self, node: int):
        if self.graph.is_constant(node):
            return self.graph.constant_value(node)
        return GraphScalar(self.graph, node)

    def __add__(self, other):
        if isinstance(other, GraphScalar):
            return self._wrap(self.graph.add(0.0, [(1.0, self.node), (1.0, other.node)]))
        return self._wrap(self.graph.add(float(other), [(1.0, self.node)]))

    __radd__ = __add__

    def __sub__(self, other):
        if isinstance(other, GraphScalar):
            return self._wrap(self.graph.add(0.0, [(1.0, self.node), (-1.0, other.node)]))
        return self._wrap(self.graph.add(-float(other), [(1.0, self.node)]))

    def __rsub__(self, other):
        return self._wrap(self.graph.add(float(other), [(-1.0, self.node)]))

    def __mul__(self, other):
        if isinstance(other, GraphScalar):
            return self._wrap(self.graph.multiply(1.0, [(self.node, 1), (other.node, 1)]))
        return self._wrap(self.graph.scale(float(other), self.node))

    __rmul__ = __mul__

    def __neg__(self):
        return self._wrap(self.graph.negate(self.node))

    def sin(self):
        return self._wrap(self.graph.sin(self.node))

    def cos(self):
        return self._wrap(self.graph.cos(self.node))


@dataclasses.dataclass
class SymbolicDynamics:
    """The closed forms of a tree's servo and estimator terms, one cleaned graph.

    The graph's variables are the state x = [q; v]: variable i is x[i].

    Attributes:
        model: the tree (`systems.recursive_dynamics.TreeModel`) they were derived from.
        graph: the expression DAG.
        frames: per operational frame {"R": 3×3, "p": (3,), "J": 6×nv, "Jdot_v": (6,)} node ids.
        b: (nv,) node ids of the bias term C(q, v) v.
        A: nv×nv node ids of the mass matrix; g: (nv,) of the paper's gravity vector −τ_g.
        derivation_seconds: the recursions on the graph.
    """

    model: object
    graph: ExpressionGraph
    frames: list
    b: np.ndarray
    A: np.ndarray
    g: np.ndarray
    derivation_seconds: float

    def count(self, part: str = "servo") -> OperationCount:
        """Operations (after CSE) of "servo" (poses, J, J̇v, b) or "estimator" (A, J, g)."""
        return self.graph.count(self.roots(part))

    def roots(self, part: str) -> np.ndarray:
        if part == "servo":
            arrays = [f[k].ravel() for f in self.frames for k in ("R", "p", "J", "Jdot_v")] + [self.b]
        elif part == "estimator":
            arrays = [self.A.ravel(), self.g] + [f["J"].ravel() for f in self.frames]
        else:
            raise ValueError(f"part={part!r} is not 'servo' or 'estimator'")
        return np.concatenate(arrays).astype(np.int64)


def derive_dynamics(model, *, tolerance: float = DEFAULT_TOLERANCE) -> SymbolicDynamics:
    """Poses, J, J̇v of the operational frames, b(q, v), A(q) and g(q) of a TreeModel, as closed forms.

    The recursions of `systems.recursive_dynamics` (checked against Drake's CalcBiasTerm,
    CalcMassMatrix, CalcGravityGeneralizedForces, CalcJacobianSpatialVelocity and
    CalcBiasSpatialAcceleration in the tests) run on GraphScalars, so every operation is one
    interned, cleaned node and shared terms are computed once.
    """
    from opspace.systems import recursive_dynamics as rd

    start = time.perf_counter()
    nx = model.num_positions + model.num_velocities
    graph = ExpressionGraph([(Variable(f"x[{i}]"), i) for i in range(nx)], tolerance)
    x = [GraphScalar(graph, graph.variable(i)) for i in range(nx)]
    states = rd.outward(model, x)

    def nodes(values) -> np.ndarray:
        array = np.asarray(values, dtype=object)
        flat = [v.node if isinstance(v, GraphScalar) else graph.constant(float(v)) for v in array.ravel()]
        return np.array(flat, dtype=np.int64).reshape(array.shape)

    frames = []
    for k in range(len(model.frames)):
        R, p, J, Jdot_v = rd.frame_kinematics(model, states, k)
        frames.append({"R": nodes(R).reshape(3, 3), "p": nodes(p), "J": nodes(J), "Jdot_v": nodes(Jdot_v)})
    b = nodes(rd.bias_term(model, states))
    A = nodes(rd.mass_matrix(model, states))
    g = nodes(rd.gravity_vector(model, states))
    return SymbolicDynamics(
        model=model, graph=graph, frames=frames, b=b, A=A, g=g, derivation_seconds=time.perf_counter() - start
    )
