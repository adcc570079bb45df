"""The recursive kinematics and dynamics of a MultibodyPlant's tree, generic in the scalar type.

The servo needs, every tick, the poses R_WO, p_WO of its operational points, their Jacobian J
(rows [ω; v] in world), the bias acceleration J̇v, and Drake's bias term b(q, v) = C(q, v) v; the
estimator needs the mass matrix A(q) and the paper's gravity vector g(q) = −τ_g(q). This module
reads the tree once from the plant (`TreeModel.from_plant`: joints, their frames and axes, every
body's spatial inertia, reflected rotor inertias, the operational frames) and evaluates those terms
with one outward pass (poses, velocities, bias accelerations) and one inward pass (Newton–Euler
forces summed over subtrees; composite inertias for A):

* outward: X_WB = X_WP X_PF X_FM(q) X_MB for each body B with inboard joint frames F (on the parent
  P) and M (on B); ω_B = ω_P + â q̇ (revolute), the velocity of B's origin from the joint's point;
  the bias accelerations (v̇ = 0) α_B = α_P + ω_P × â q̇, a_Bo = a_Fo + α_B × r + ω_B × (ω_B × r)
  about the joint's point Fo (revolute), a_Bo = a_P(Bo) + 2 ω_P × â q̇ (prismatic);
* inward: each body's inertial wrench about the world origin, [I α + ω × I ω + c × m a_c; m a_c],
  summed over its subtree, projected on the joint's axis (b); the same with the weight (g); the
  composite inertia of each subtree against the joint axes (A, CRBA), plus the reflected inertia of
  the joint's actuator on A's diagonal, as Drake adds it.

It runs on floats (the tests compare it with Drake's own CalcBiasTerm, CalcMassMatrix,
CalcGravityGeneralizedForces, CalcJacobianSpatialVelocity and CalcBiasSpatialAcceleration) and on
`systems.symbolic_kinematics.GraphScalar`, which records the operations into an ExpressionGraph for
code generation. Revolute, prismatic and weld joints are supported (every built-in model);
`UnsupportedModel` names any other joint, and the callers then keep Drake's own evaluation.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.multibody.tree import BodyIndex, JointActuatorIndex, JointIndex, ModelInstanceIndex

from opspace.systems.operational_frames import OperationalFrameConfig, resolve_frame
from opspace.systems.operational_space import direction_indices


class UnsupportedModel(ValueError):
    """The plant has a joint type the recursive evaluation does not cover."""


@dataclasses.dataclass(frozen=True)
class JointModel:
    """The inboard joint of one moving body.

    Attributes:
        kind: "revolute", "prismatic" or "weld".
        parent: index into TreeModel.bodies of the parent body (-1: the world).
        position, velocity: the plant's position / velocity index of the joint (-1 for a weld).
        axis: the joint axis in F (= in M), unit.
        R_PF, p_PF: pose of the joint's parent frame F in the parent body.
        R_FM, p_FM: fixed X_FM of a weld.
        R_MB, p_MB: pose of the child body in the joint's child frame M (X_BM⁻¹).
        reflected_inertia: of the joint's actuator (added to A's diagonal), kg·m² or kg.
    """

    kind: str
    parent: int
    position: int
    velocity: int
    axis: tuple
    R_PF: tuple
    p_PF: tuple
    R_FM: tuple
    p_FM: tuple
    R_MB: tuple
    p_MB: tuple
    reflected_inertia: float


@dataclasses.dataclass(frozen=True)
class BodyModel:
    """One moving body: its inboard joint and spatial inertia (mass m, centre of mass c_B in B,
    rotational inertia about the centre of mass in B)."""

    name: str
    joint: JointModel
    mass: float
    p_BBcm: tuple
    I_Bcm_B: tuple


@dataclasses.dataclass(frozen=True)
class FrameModel:
    """An operational frame O on body `body` (-1: the world): X_BO and the rows it keeps."""

    body: int
    R_BO: tuple
    p_BO: tuple
    rows: tuple


def _tuple(array) -> tuple:
    return tuple(float(x) + 0.0 for x in np.asarray(array, dtype=float).ravel())


@dataclasses.dataclass(frozen=True)
class TreeModel:
    """A plant's tree as plain numbers: what the recursive evaluation and its code need.

    Attributes:
        bodies: the moving bodies, parents before children.
        frames: the operational frames, in stacking order.
        num_positions, num_velocities: of the plant.
        gravity: the gravity vector in world, m/s².
    """

    bodies: tuple
    frames: tuple
    num_positions: int
    num_velocities: int
    gravity: tuple

    @staticmethod
    def from_plant(plant, frames: list[OperationalFrameConfig]) -> TreeModel:
        """Reads the tree of a finalized double MultibodyPlant at its default parameters.

        Raises:
            UnsupportedModel: a joint that is not revolute, prismatic or weld, or a floating body.
        """
        context = plant.CreateDefaultContext()
        world = plant.world_body().index()
        inboard = {}
        for i in range(plant.num_joints()):
            joint = plant.get_joint(JointIndex(i))
            inboard[joint.child_body().index()] = joint
        reflected = {}
        for i in range(plant.num_actuators()):
            actuator = plant.get_joint_actuator(JointActuatorIndex(i))
            reflected[actuator.joint().index()] = float(actuator.default_reflected_inertia())
        # Parents before children: order the bodies by depth in the tree.
        depth = {world: 0}

        def depth_of(index):
            if index not in depth:
                if index not in inboard:
                    raise UnsupportedModel(f"body {plant.get_body(index).name()!r} has no inboard joint")
                depth[index] = depth_of(inboard[index].parent_body().index()) + 1
            return depth[index]

        moving = [BodyIndex(i) for i in range(plant.num_bodies()) if BodyIndex(i) != world]
        moving.sort(key=lambda b: (depth_of(b), int(b)))
        position_of = {b: k for k, b in enumerate(moving)}
        position_of[world] = -1
        bodies = []
        for b in moving:
            joint = inboard[b]
            kind = joint.type_name()
            if kind not in ("revolute", "prismatic", "weld"):
                raise UnsupportedModel(
                    f"joint {joint.name()!r} of type {kind!r}: kernels cover revolute, prismatic and weld joints"
                )
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_MB = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse()
            if kind == "revolute":
                axis = joint.revolute_axis()
            elif kind == "prismatic":
                axis = joint.translation_axis()
            else:
                axis = np.zeros(3)
            if kind == "weld":
                X_FM = joint.X_FM()
                R_FM, p_FM = X_FM.rotation().matrix(), X_FM.translation()
            else:
                R_FM, p_FM = np.eye(3), np.zeros(3)
            body = plant.get_body(b)
            M_BBo_B = body.CalcSpatialInertiaInBodyFrame(context)
            mass = M_BBo_B.get_mass()
            p_BBcm = M_BBo_B.get_com()
            I_Bcm = M_BBo_B.Shift(p_BBcm).CalcRotationalInertia().CopyToFullMatrix3()
            bodies.append(
                BodyModel(
                    name=body.name(),
                    joint=JointModel(
                        kind=kind,
                        parent=position_of[joint.parent_body().index()],
                        position=joint.position_start() if kind != "weld" else -1,
                        velocity=joint.velocity_start() if kind != "weld" else -1,
                        axis=_tuple(axis),
                        R_PF=_tuple(X_PF.rotation().matrix()),
                        p_PF=_tuple(X_PF.translation()),
                        R_FM=_tuple(R_FM),
                        p_FM=_tuple(p_FM),
                        R_MB=_tuple(X_MB.rotation().matrix()),
                        p_MB=_tuple(X_MB.translation()),
                        reflected_inertia=reflected.get(joint.index(), 0.0),
                    ),
                    mass=float(mass),
                    p_BBcm=_tuple(p_BBcm),
                    I_Bcm_B=_tuple(I_Bcm),
                )
            )
        for i in range(plant.num_model_instances()):
            if not plant.gravity_field().is_enabled(ModelInstanceIndex(i)):
                name = plant.GetModelInstanceName(ModelInstanceIndex(i))
                raise UnsupportedModel(f"gravity is disabled for model instance {name!r}")
        if plant.num_positions() != plant.num_velocities():
            raise UnsupportedModel("the plant has quaternion positions (num_positions != num_velocities)")
        frame_models = []
        for config in frames:
            frame = resolve_frame(plant, config.frame, config.model_instance)
            X_BF = frame.GetFixedPoseInBodyFrame()
            R_FO = RollPitchYaw(np.asarray(config.rpy, dtype=float)).ToRotationMatrix().matrix()
            R_BF = X_BF.rotation().matrix()
            frame_models.append(
                FrameModel(
                    body=position_of[frame.body().index()],
                    R_BO=_tuple(R_BF @ R_FO),
                    p_BO=_tuple(X_BF.translation() + R_BF @ np.asarray(config.offset, dtype=float)),
                    rows=tuple(int(r) for r in direction_indices(config.directions)),
                )
            )
        return TreeModel(
            bodies=tuple(bodies),
            frames=tuple(frame_models),
            num_positions=plant.num_positions(),
            num_velocities=plant.num_velocities(),
            gravity=_tuple(plant.gravity_field().gravity_vector()),
        )

    def fingerprint(self) -> str:
        """A hash of every number and index the evaluation uses (exact: floats by their bits)."""
        return hashlib.sha256(repr(self).encode()).hexdigest()

    @property
    def num_directions(self) -> int:
        return sum(len(f.rows) for f in self.frames)


# ------------------------------------------------------------------ scalar-generic 3-vector algebra


def _sin(x):
    return math.sin(x) if isinstance(x, float | int) else x.sin()


def _cos(x):
    return math.cos(x) if isinstance(x, float | int) else x.cos()


def _mul(a, b):
    # Exact zeros and ones stay Python numbers, so the symbolic records stay small.
    if isinstance(a, float | int):
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
    if isinstance(b, float | int):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
    return a * b


def _add(a, b):
    if isinstance(a, float | int) and a == 0.0:
        return b
    if isinstance(b, float | int) and b == 0.0:
        return a
    return a + b


def _sub(a, b):
    if isinstance(b, float | int) and b == 0.0:
        return a
    if isinstance(a, float | int) and a == 0.0:
        return -b
    return a - b


def _sum(values):
    total = 0.0
    for v in values:
        total = _add(total, v)
    return total


def add3(a, b):
    return [_add(a[0], b[0]), _add(a[1], b[1]), _add(a[2], b[2])]


def sub3(a, b):
    return [_sub(a[0], b[0]), _sub(a[1], b[1]), _sub(a[2], b[2])]


def scale3(s, a):
    return [_mul(s, a[0]), _mul(s, a[1]), _mul(s, a[2])]


def dot3(a, b):
    return _sum([_mul(a[0], b[0]), _mul(a[1], b[1]), _mul(a[2], b[2])])


def cross3(a, b):
    return [
        _sub(_mul(a[1], b[2]), _mul(a[2], b[1])),
        _sub(_mul(a[2], b[0]), _mul(a[0], b[2])),
        _sub(_mul(a[0], b[1]), _mul(a[1], b[0])),
    ]


def matvec(R, a):
    """R a for R a 3×3 as 9 row-major entries."""
    return [_sum([_mul(R[3 * i + j], a[j]) for j in range(3)]) for i in range(3)]


def matmul(A, B):
    return [_sum([_mul(A[3 * i + k], B[3 * k + j]) for k in range(3)]) for i in range(3) for j in range(3)]


def transpose(R):
    return [R[3 * j + i] for i in range(3) for j in range(3)]


def _axis_rotation(axis, q):
    """Rodrigues: R = I + sin q [a]× + (1 − cos q) [a]×² for the unit axis a."""
    s, c = _sin(q), _cos(q)
    one_minus_c = _sub(1.0, c)
    x, y, z = axis
    K = [0.0, -z, y, z, 0.0, -x, -y, x, 0.0]
    K2 = [float(v) for v in np.outer(axis, axis).ravel() - np.eye(3).ravel()]  # [a]×² = a aᵀ − I
    identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    return [_add(identity[i], _add(_mul(s, K[i] + 0.0), _mul(one_minus_c, K2[i] + 0.0))) for i in range(9)]


@dataclasses.dataclass
class BodyState:
    """Outward-pass results for one body, all in world: R_WB, p_WBo, ω, v_Bo, α, a_Bo (v̇ = 0),
    and the joint's world axis and point (for J, b and A)."""

    R: list
    p: list
    w: list
    v: list
    alpha: list
    a: list
    axis: list
    point: list


def outward(model: TreeModel, x) -> list[BodyState]:
    """Poses, velocities and bias accelerations of every body for the state x = [q; v]."""
    nq = model.num_positions
    zero = [0.0, 0.0, 0.0]
    world = BodyState([1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], zero, zero, zero, zero, zero, zero, zero)
    states = []
    for body in model.bodies:
        j = body.joint
        P = world if j.parent < 0 else states[j.parent]
        R_WF = matmul(P.R, list(j.R_PF))
        p_WF = add3(P.p, matvec(P.R, list(j.p_PF)))
        r_PF = sub3(p_WF, P.p)
        # The point Fo, fixed in P: its velocity and bias acceleration.
        v_F = add3(P.v, cross3(P.w, r_PF))
        a_F = add3(P.a, add3(cross3(P.alpha, r_PF), cross3(P.w, cross3(P.w, r_PF))))
        axis_W = matvec(R_WF, list(j.axis))
        if j.kind == "revolute":
            q, qd = x[j.position], x[nq + j.velocity]
            R_WM = matmul(R_WF, _axis_rotation(j.axis, q))
            p_WM = p_WF
        elif j.kind == "prismatic":
            q, qd = x[j.position], x[nq + j.velocity]
            R_WM = R_WF
            p_WM = add3(p_WF, scale3(q, axis_W))
        else:
            R_WM = matmul(R_WF, list(j.R_FM))
            p_WM = add3(p_WF, matvec(R_WF, list(j.p_FM)))
        R_WB = matmul(R_WM, list(j.R_MB))
        p_WB = add3(p_WM, matvec(R_WM, list(j.p_MB)))
        r_FB = sub3(p_WB, p_WF)
        if j.kind == "revolute":
            w_rel = scale3(qd, axis_W)
            w = add3(P.w, w_rel)
            v = add3(v_F, cross3(w, r_FB))
            alpha = add3(P.alpha, cross3(P.w, w_rel))
            a = add3(a_F, add3(cross3(alpha, r_FB), cross3(w, cross3(w, r_FB))))
        elif j.kind == "prismatic":
            v_rel = scale3(qd, axis_W)
            w, alpha = P.w, P.alpha
            v = add3(add3(v_F, cross3(w, r_FB)), v_rel)
            a = add3(add3(a_F, add3(cross3(alpha, r_FB), cross3(w, cross3(w, r_FB)))), scale3(2.0, cross3(w, v_rel)))
        else:
            w, alpha = P.w, P.alpha
            v = add3(v_F, cross3(w, r_FB))
            a = add3(a_F, add3(cross3(alpha, r_FB), cross3(w, cross3(w, r_FB))))
        states.append(BodyState(R_WB, p_WB, w, v, alpha, a, axis_W, p_WF))
    return states


def _ancestors(model: TreeModel, body: int) -> list[int]:
    chain = []
    while body >= 0:
        chain.append(body)
        body = model.bodies[body].joint.parent
    return chain


def frame_kinematics(model: TreeModel, states: list[BodyState], k: int):
    """(R_WO 9 row-major, p_WO 3, J_WO 6×nv as rows of lists, J̇v 6) of operational frame k."""
    frame = model.frames[k]
    nv = model.num_velocities
    J = [[0.0] * nv for _ in range(6)]
    if frame.body < 0:
        R_WO = list(frame.R_BO)
        return R_WO, list(frame.p_BO), J, [0.0] * 6
    B = states[frame.body]
    R_WO = matmul(B.R, list(frame.R_BO))
    r_BO = matvec(B.R, list(frame.p_BO))
    p_WO = add3(B.p, r_BO)
    for index in _ancestors(model, frame.body):
        joint = model.bodies[index].joint
        S = states[index]
        if joint.kind == "revolute":
            column = S.axis + cross3(S.axis, sub3(p_WO, S.point))
        elif joint.kind == "prismatic":
            column = [0.0, 0.0, 0.0] + S.axis
        else:
            continue
        for r in range(6):
            J[r][joint.velocity] = column[r]
    a_O = add3(B.a, add3(cross3(B.alpha, r_BO), cross3(B.w, cross3(B.w, r_BO))))
    return R_WO, p_WO, J, list(B.alpha) + a_O


def _children(model: TreeModel) -> list[list[int]]:
    children = [[] for _ in model.bodies]
    for index, body in enumerate(model.bodies):
        if body.joint.parent >= 0:
            children[body.joint.parent].append(index)
    return children


def _project(model: TreeModel, states, index: int, torque_O, force):
    """The generalized force of joint `index` from a wrench [torque about the world origin; force]."""
    joint = model.bodies[index].joint
    S = states[index]
    if joint.kind == "revolute":
        return dot3(S.axis, sub3(torque_O, cross3(S.point, force)))
    return dot3(S.axis, force)


def bias_term(model: TreeModel, states: list[BodyState]) -> list:
    """b(q, v) = C(q, v) v, Drake's CalcBiasTerm: inverse dynamics at v̇ = 0 without gravity."""
    nv = model.num_velocities
    torque = [None] * len(model.bodies)
    force = [None] * len(model.bodies)
    for index, body in enumerate(model.bodies):
        S = states[index]
        r = matvec(S.R, list(body.p_BBcm))
        c = add3(S.p, r)
        a_c = add3(S.a, add3(cross3(S.alpha, r), cross3(S.w, cross3(S.w, r))))
        I_W = matmul(matmul(S.R, list(body.I_Bcm_B)), transpose(S.R))
        f = scale3(body.mass, a_c)
        tau_cm = add3(matvec(I_W, S.alpha), cross3(S.w, matvec(I_W, S.w)))
        torque[index] = add3(tau_cm, cross3(c, f))
        force[index] = f
    return _inward(model, states, torque, force, nv)


def _inward(model, states, torque, force, nv):
    children = _children(model)
    result = [0.0] * nv
    for index in reversed(range(len(model.bodies))):
        for child in children[index]:
            torque[index] = add3(torque[index], torque[child])
            force[index] = add3(force[index], force[child])
        joint = model.bodies[index].joint
        if joint.kind != "weld":
            result[joint.velocity] = _project(model, states, index, torque[index], force[index])
    return result


def gravity_vector(model: TreeModel, states: list[BodyState]) -> list:
    """The paper's g(q) = −τ_g(q) (Drake's −CalcGravityGeneralizedForces)."""
    g = list(model.gravity)
    torque = [None] * len(model.bodies)
    force = [None] * len(model.bodies)
    for index, body in enumerate(model.bodies):
        S = states[index]
        c = add3(S.p, matvec(S.R, list(body.p_BBcm)))
        f = scale3(-body.mass, g)
        torque[index] = cross3(c, f)
        force[index] = f
    return _inward(model, states, torque, force, model.num_velocities)


def mass_matrix(model: TreeModel, states: list[BodyState]) -> list[list]:
    """A(q) by composite inertias about the world origin (CRBA), reflected inertias on the diagonal."""
    nv = model.num_velocities
    count = len(model.bodies)
    mass = [0.0] * count
    moment = [None] * count  # m c, first moment about the world origin
    inertia = [None] * count  # rotational inertia about the world origin, 9 entries
    for index, body in enumerate(model.bodies):
        S = states[index]
        c = add3(S.p, matvec(S.R, list(body.p_BBcm)))
        I_W = matmul(matmul(S.R, list(body.I_Bcm_B)), transpose(S.R))
        m = body.mass
        cc = dot3(c, c)
        shift = [_sub(_mul(cc, 1.0 if i % 4 == 0 else 0.0), _mul(c[i // 3], c[i % 3])) for i in range(9)]
        mass[index] = m
        moment[index] = scale3(m, c)
        inertia[index] = [_add(I_W[i], _mul(m, shift[i])) for i in range(9)]
    children = _children(model)
    for index in reversed(range(count)):
        for child in children[index]:
            mass[index] = _add(mass[index], mass[child])
            moment[index] = add3(moment[index], moment[child])
            inertia[index] = [_add(inertia[index][i], inertia[child][i]) for i in range(9)]
    A = [[0.0] * nv for _ in range(nv)]

    def motion(index):
        joint, S = model.bodies[index].joint, states[index]
        if joint.kind == "revolute":
            return S.axis, cross3(S.point, S.axis)  # [ω; velocity of the point at the world origin]
        return [0.0, 0.0, 0.0], S.axis

    for index in range(count):
        joint = model.bodies[index].joint
        if joint.kind == "weld":
            continue
        w, u = motion(index)
        # Momentum of the composite body of `index` moving with the joint's unit motion.
        h_lin = add3(scale3(mass[index], u), cross3(w, moment[index]))
        h_ang = add3(matvec(inertia[index], w), cross3(moment[index], u))
        ancestor = index
        while ancestor >= 0:
            other = model.bodies[ancestor].joint
            if other.kind != "weld":
                w_j, u_j = motion(ancestor)
                value = _add(dot3(w_j, h_ang), dot3(u_j, h_lin))
                A[joint.velocity][other.velocity] = value
                A[other.velocity][joint.velocity] = value
            ancestor = other.parent
        if joint.reflected_inertia:
            A[joint.velocity][joint.velocity] = _add(A[joint.velocity][joint.velocity], joint.reflected_inertia)
    return A
