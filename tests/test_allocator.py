"""Minimum-effort force allocation among N effectors holding one object ("MULTI-EFFECTOR ROBOT SYSTEM").

References computed another way: the closed-form weighted pseudo-inverse (and, independently of it,
the least-squares solution of the optimality conditions), the KKT conditions of the QP with
OSQP's multipliers, an equality-constrained re-solve on the active set, SciPy's SLSQP for the
closest distribution within the limits, wrenches shifted to the grasp points with np.cross, and
the effort of random feasible splits.

Two systems: two PUMA 560s on pedestals 1.4 m apart facing each other (m = 6, n = 12), both tool
tips 0.24 m apart holding an object whose operational point O is midway; three planar 3R arms at
120° around an object (m = 3, [wz, vx, vy], n = 9). Both use the same configuration for every arm,
so that the tool tips are images of one another under the rotation that maps the bases, and O (on
that rotation's axis) is where each effector's frame, offset by p_FO, points.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from pydrake.common.schema import Transform
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator

from opspace.diagrams.robot import add_robot, make_parser
from opspace.diagrams.scenario import RobotConfig
from opspace.systems import compiled_kernel
from opspace.systems.allocator import (
    STATUS_EXACT,
    STATUS_HELD,
    STATUS_INTERNAL_SOFTENED,
    STATUS_SOFTENED,
    AugmentedObjectAllocator,
    AugmentedObjectAllocatorConfig,
    chain_velocity_indices,
)
from opspace.systems.force_allocation import (
    AllocationStatus,
    MinimumEffortQP,
    active_set_solution,
    effort_matrices,
    effort_matrix,
    effort_weights,
    equal_split_wrenches,
    grasp_map,
    internal_wrench_matrix,
    minimum_effort_wrenches,
    total_effort,
)
from opspace.systems.joints import joint_effort_limits
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames

PUMA_URDF = "package://opspace_models/puma560/puma560.urdf"
# A PUMA configuration whose tool tip is 0.12 m from the mid-plane, tool axis along the line
# between the pedestals, σ_min(J) = 0.24 (found by least squares, see the module docstring).
PUMA_Q = np.array([0.362, -0.6223, 0.564, 2.7791, 1.5162, 0.3767])
PLANAR_Q = np.array([0.5, -1.1, -0.9])

# OSQP's tolerances in the tests (the allocator's defaults): eps_abs = eps_rel = 1e-6.
EPS = 1e-6


def _link(name, length, mass):
    inertia = mass * length**2 / 12
    return (
        f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="{mass}"/>'
        f'<inertia ixx="1e-4" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )


def _joint(name, parent, child, x, effort):
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{x} 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="{effort}" velocity="5"/>'
        f'</joint><transmission name="{name}_transmission"><type>transmission_interface/SimpleTransmission</type>'
        f'<joint name="{name}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
        f'<actuator name="{name}_motor"/></transmission>'
    )


PLANAR_3R_URDF = (
    '<robot name="planar3r"><link name="base"/>'
    + _link("link1", 0.4, 2.0)
    + _link("link2", 0.35, 1.5)
    + _link("link3", 0.2, 0.5)
    + '<link name="tool_tip"/>'
    + _joint("joint1", "base", "link1", 0.0, 60)
    + _joint("joint2", "link1", "link2", 0.4, 40)
    + _joint("joint3", "link2", "link3", 0.35, 15)
    + '<joint name="tool_tip_joint" type="fixed"><parent link="link3"/><child link="tool_tip"/>'
    + '<origin xyz="0.2 0 0"/></joint></robot>'
)


class Rig:
    """A controller plant with N arms holding one object at O, at configuration q0."""

    def __init__(self, plant, instances, q0, directions):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self.q0 = q0
        plant.SetPositions(self.context, q0)
        tips = [plant.GetFrameByName("tool_tip", i).CalcPoseInWorld(self.context) for i in instances]
        self.O = np.mean([X.translation() for X in tips], axis=0)
        self.grasp_points = np.array([X.translation() for X in tips])
        self.frames = [
            OperationalFrameConfig(
                frame="tool_tip",
                model_instance=plant.GetModelInstanceName(i),
                offset=(X.inverse() @ self.O).tolist(),
                directions=list(directions),
            )
            for i, X in zip(instances, tips)
        ]
        self.kinematics = OperationalFrames(plant, self.frames)
        self.N = len(instances)
        self.m = len(directions)
        self.rows = self.kinematics.rows(0)
        self.n = plant.num_velocities()
        self.lower, self.upper = plant.GetEffortLowerLimits(), plant.GetEffortUpperLimits()
        self.weights = effort_weights(self.lower, self.upper)
        self.chains = [np.arange(k * self.n // self.N, (k + 1) * self.n // self.N) for k in range(self.N)]

    def jacobian(self, q):
        self.plant.SetPositions(self.context, q)
        return self.kinematics.jacobian(self.context)

    def geometry(self, q):
        """(grasp points, O) at q: the tool tips, and the mean of the effectors' points O."""
        self.plant.SetPositions(self.context, q)
        O = np.mean([p for _, p in self.kinematics.poses(self.context)], axis=0)
        tips = [
            self.plant.GetFrameByName("tool_tip", self.plant.GetModelInstanceByName(f.model_instance))
            .CalcPoseInWorld(self.context)
            .translation()
            for f in self.frames
        ]
        return np.array(tips), O

    def qp(self, *, scale=1.0, num_internal=0, **settings):
        return MinimumEffortQP(
            effector_joints=self.chains,
            weights=self.weights,
            torque_lower=scale * self.lower,
            torque_upper=scale * self.upper,
            num_directions=self.m,
            num_internal=num_internal,
            **settings,
        )


@pytest.fixture(scope="module")
def pumas():
    plant = MultibodyPlant(0.0)
    left = add_robot(
        plant,
        RobotConfig(name="left", file=PUMA_URDF, X_WB=Transform(RigidTransform([-0.7, 0, 0]))),
        with_geometry=False,
    )
    X_WB = Transform(RigidTransform(RollPitchYaw(0, 0, np.pi), [0.7, 0, 0]))
    right = add_robot(plant, RobotConfig(name="right", file=PUMA_URDF, X_WB=X_WB), with_geometry=False)
    plant.Finalize()
    return Rig(plant, [left, right], np.concatenate([PUMA_Q, PUMA_Q]), ["wx", "wy", "wz", "vx", "vy", "vz"])


@pytest.fixture(scope="module")
def planar():
    plant = MultibodyPlant(0.0)
    instances = []
    for k in range(3):
        (instance,) = make_parser(plant, model_name_prefix=f"arm{k}").AddModelsFromString(PLANAR_3R_URDF, "urdf")
        angle = 2 * np.pi * k / 3
        plant.WeldFrames(
            plant.world_frame(),
            plant.GetFrameByName("base", instance),
            RigidTransform(RollPitchYaw(0, 0, angle + np.pi), [0.9 * np.cos(angle), 0.9 * np.sin(angle), 0.0]),
        )
        instances.append(instance)
    plant.Finalize()
    return Rig(plant, instances, np.tile(PLANAR_Q, 3), ["wz", "vx", "vy"])


def configurations(rig, count, *, amplitude=0.05, seed=0):
    rng = np.random.default_rng(seed)
    return [rig.q0 + amplitude * rng.standard_normal(rig.q0.size) for _ in range(count)]


def requests(rig, count, *, seed=0):
    """Augmented forces of a typical size: 80 N and 8 N·m per direction (spatial), or 40 N, 4 N·m."""
    rng = np.random.default_rng(seed)
    size = np.array([8.0 if r < 3 else 80.0 for r in rig.rows]) * (0.5 if rig.m == 3 else 1.0)
    return [size * rng.standard_normal(rig.m) for _ in range(count)]


def block_diagonal_P(J, weights, m):
    return scipy.linalg.block_diag(*[2.0 * H for H in effort_matrices(J, weights, m)])


def null_space_of_G(N, m):
    return scipy.linalg.null_space(grasp_map(N, m))


def osqp_tolerance(F_plus, Gamma):
    """OSQP's bound on a primal residual: eps_abs + eps_rel · max(‖A F‖∞, ‖z‖∞) (A F: F⊕ and Γ rows)."""
    return EPS * (1 + max(np.abs(F_plus).max(), np.abs(Gamma).max()))


def torque_violation(J, F, lower, upper):
    Gamma = J.T @ F
    return np.max(np.maximum(Gamma - upper, lower - Gamma) / np.maximum(np.abs(upper), 1.0))


# ---------------------------------------------------------------------------------------------
# Closed form and internal wrenches.


@pytest.mark.parametrize("rig_name", ["pumas", "planar"])
def test_closed_form_meets_the_request_and_its_optimality_conditions(rig_name, request):
    rig = request.getfixturevalue(rig_name)
    G = grasp_map(rig.N, rig.m)
    for q, F_plus in zip(configurations(rig, 5), requests(rig, 5)):
        J = rig.jacobian(q)
        F = minimum_effort_wrenches(J, rig.weights, F_plus)
        np.testing.assert_allclose(G @ F, F_plus, rtol=0, atol=1e-10 * np.abs(F_plus).max())
        # Reference: the least-squares solution of [P Gᵀ; G 0][F; λ] = [0; F⊕] (no inverse of H_i).
        P = block_diagonal_P(J, rig.weights, rig.m)
        K = np.block([[P, G.T], [G, np.zeros((rig.m, rig.m))]])
        reference = np.linalg.lstsq(K, np.concatenate([np.zeros(rig.N * rig.m), F_plus]), rcond=None)[0]
        # Both are direct solves of a well-conditioned system (cond(K) ~ 1e4): agreement to 1e-9.
        np.testing.assert_allclose(F, reference[: rig.N * rig.m], rtol=0, atol=1e-9 * np.abs(F).max())
        # Stationarity: every effector has the same H_i F_i (= λ/2).
        HF = np.einsum("iab,ib->ia", effort_matrices(J, rig.weights, rig.m), F.reshape(rig.N, rig.m))
        np.testing.assert_allclose(HF, np.broadcast_to(HF[0], HF.shape), atol=1e-10 * np.abs(HF).max())


def test_internal_wrench_matrix_squeezes_and_twists_at_the_grasp_points(pumas):
    rig = pumas
    rng = np.random.default_rng(3)
    grasp, O = rig.geometry(rig.q0)
    E, labels = internal_wrench_matrix(grasp, O, rig.rows)
    assert labels == ["squeeze_0_1", "twist_0_1"]
    G = grasp_map(rig.N, rig.m)
    # Every row of E lies in null(G): equal wrenches squeeze and twist nothing.
    np.testing.assert_allclose(E @ G.T, 0.0, atol=1e-15)
    k = E.shape[0]
    assert k <= rig.m * rig.N - rig.m and np.linalg.matrix_rank(np.vstack([G, E])) == rig.m + k
    # Against the definitions, with τ^g shifted to each grasp point by np.cross.
    e = (grasp[1] - grasp[0]) / np.linalg.norm(grasp[1] - grasp[0])
    for _ in range(5):
        F = rng.standard_normal(12) * 10
        tau, f = F.reshape(2, 6)[:, :3], F.reshape(2, 6)[:, 3:]
        tau_g = [tau[i] + np.cross(O - grasp[i], f[i]) for i in range(2)]
        expected = [0.5 * (f[0] - f[1]) @ e, 0.5 * (tau_g[0] - tau_g[1]) @ e]
        np.testing.assert_allclose(E @ F, expected, rtol=1e-12, atol=1e-12)
    # Signs: pushing toward each other is a positive squeeze; turning 0 about +e and 1 about −e a positive twist.
    push = np.concatenate([[0, 0, 0], 5 * e, [0, 0, 0], -5 * e])
    np.testing.assert_allclose(E @ push, [5.0, 0.0], atol=1e-12)
    twist = np.concatenate([2 * e, [0, 0, 0], -2 * e, [0, 0, 0]])
    np.testing.assert_allclose(E @ twist, [0.0, 2.0], atol=1e-12)
    with pytest.raises(ValueError, match="coincide"):
        internal_wrench_matrix(np.array([grasp[0], grasp[0]]), O, rig.rows)


def test_internal_wrench_matrix_with_the_operational_point_off_the_grasp_line():
    """Random grasp points and an O off their line: the twist's lever term, and E Gᵀ = 0 still."""
    rng = np.random.default_rng(11)
    rows = np.arange(6)
    for _ in range(5):
        grasp = rng.standard_normal((3, 3))
        O = rng.standard_normal(3)
        E, labels = internal_wrench_matrix(grasp, O, rows)
        assert labels == ["squeeze_0_1", "twist_0_1", "squeeze_1_2", "twist_1_2"]
        np.testing.assert_allclose(E @ grasp_map(3, 6).T, 0.0, atol=1e-14)
        F = rng.standard_normal(18) * 10
        tau, f = F.reshape(3, 6)[:, :3], F.reshape(3, 6)[:, 3:]
        expected = []
        for i, j in ((0, 1), (1, 2)):
            e = (grasp[j] - grasp[i]) / np.linalg.norm(grasp[j] - grasp[i])
            tau_i, tau_j = tau[i] - np.cross(grasp[i] - O, f[i]), tau[j] - np.cross(grasp[j] - O, f[j])
            expected += [0.5 * (f[i] - f[j]) @ e, 0.5 * (tau_i - tau_j) @ e]
        np.testing.assert_allclose(E @ F, expected, rtol=1e-12, atol=1e-12)
        # A translational subset keeps the squeezes only.
        E_v, labels_v = internal_wrench_matrix(grasp, O, [3, 4, 5])
        assert labels_v == ["squeeze_0_1", "squeeze_1_2"]
        np.testing.assert_allclose(E_v, E[[0, 2]].reshape(2, 3, 6)[:, :, 3:].reshape(2, 9), atol=1e-15)


def test_active_set_solution_accepts_only_the_optimal_active_set():
    """min ½‖x‖² − 2 x₀ s.t. x₀ ≤ u: the optimum x = (min(2, u), 0), multiplier max(0, 2 − u)."""
    P, q, A = np.eye(2), np.array([-2.0, 0.0]), np.array([[1.0, 0.0]])
    l = np.array([-np.inf])
    # Active bound (u = 1): the right guess y > 0 is accepted and exact.
    x, y = active_set_solution(P, q, A, l, np.array([1.0]), np.array([0.7]), eps_abs=1e-9, eps_rel=1e-9)
    np.testing.assert_allclose(x, [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(y, [1.0], atol=1e-15)
    # Inactive bound (u = 3): claiming it active would give x₀ = 3 with y = −1 < 0 at an upper
    # bound, feasible but not optimal: rejected. The right guess (y = 0) gives x = (2, 0).
    assert active_set_solution(P, q, A, l, np.array([3.0]), np.array([0.5]), eps_abs=1e-9, eps_rel=1e-9) is None
    x, y = active_set_solution(P, q, A, l, np.array([3.0]), np.array([0.0]), eps_abs=1e-9, eps_rel=1e-9)
    np.testing.assert_allclose(x, [2.0, 0.0], atol=1e-15)
    # Violated bound (u = 1, guessed inactive): x = (2, 0) is infeasible: rejected.
    assert active_set_solution(P, q, A, l, np.array([1.0]), np.array([0.0]), eps_abs=1e-9, eps_rel=1e-9) is None


@pytest.mark.skipif(compiled_kernel.compiler_command() is None, reason="no C compiler (cc)")
def test_compiled_active_set_solution_matches_numpys(pumas):
    """The compiled active-set solve against `active_set_solution` (numpy, LAPACK's LU): the same
    accept/reject decision and the same x and multipliers, on the hand-made problem above and on
    the two-PUMA QP with torque limits at 10 % and a bounded squeeze and twist, from multipliers
    that name the right active set, the active set without one of its rows, and noise."""
    solver = compiled_kernel.load_active_set_solver()
    assert solver is not None
    P, q, A = np.eye(2), np.array([-2.0, 0.0]), np.array([[1.0, 0.0]])
    cases = [
        (P, q, A, np.array([-np.inf]), np.array([u]), np.array([y]))
        for u, y in ((1.0, 0.7), (3.0, 0.5), (3.0, 0.0), (1.0, 0.0), (1.0, np.nan))
    ]
    rig = pumas
    scale = 0.1
    qp = rig.qp(scale=scale, num_internal=2)
    setpoint, delta = np.array([10.0, 0.0]), np.array([5.0, 1.0])
    lower, upper = scale * rig.lower, scale * rig.upper
    rng = np.random.default_rng(40)
    for q_arm, F_plus in zip(configurations(rig, 8, amplitude=0.02, seed=40), requests(rig, 8, seed=40)):
        J = rig.jacobian(q_arm)
        grasp, O = rig.geometry(q_arm)
        E, _ = internal_wrench_matrix(grasp, O, rig.rows)
        F_plus = F_plus * 1.1 / (torque_violation(J, minimum_effort_wrenches(J, rig.weights, F_plus), lower, upper) + 1)
        bands = dict(internal_lower=setpoint - delta, internal_upper=setpoint + delta)
        F, status, info = qp.solve(J=J, F_plus=F_plus, E=E, **bands)
        if status != AllocationStatus.EXACT:
            continue
        P = block_diagonal_P(J, rig.weights, rig.m)
        A = np.vstack([grasp_map(rig.N, rig.m), J[:, qp.torque_rows].T, E])
        l, u = qp.bounds(F_plus, **bands)
        dropped = info.y.copy()
        dropped[np.argmax(np.abs(dropped[rig.m :])) + rig.m] = 0.0
        for y in (info.y, dropped, rng.normal(size=info.y.size)):
            cases.append((P, np.zeros(P.shape[0]), A, l, u, y))
    accepted = rejected = 0
    for P, q, A, l, u, y in cases:
        expected = active_set_solution(P, q, A, l, u, y, eps_abs=EPS, eps_rel=EPS)
        actual = solver.solve(P, q, A, l, u, y, eps_abs=EPS, eps_rel=EPS)
        assert (actual is None) == (expected is None)
        if expected is None:
            rejected += 1
            continue
        accepted += 1
        # Two LU factorizations with partial pivoting of the same KKT matrix: agreement to round-off
        # (measured ≤ 1.5e-15 relative), bounded by the kernels' 1e-12.
        for a, e in zip(actual, expected):
            np.testing.assert_allclose(a, e, rtol=0, atol=1e-12 * max(1.0, np.abs(e).max()))
    assert accepted >= 6 and rejected >= 6


def test_planar_internal_wrenches_are_squeezes_only(planar):
    rig = planar
    grasp, O = rig.geometry(rig.q0)
    E, labels = internal_wrench_matrix(grasp, O, rig.rows)
    # A twist about an in-plane grasp line needs wx, wy: [wz, vx, vy] cannot represent it.
    assert labels == ["squeeze_0_1", "squeeze_1_2"]
    np.testing.assert_allclose(E @ grasp_map(3, 3).T, 0.0, atol=1e-15)
    assert np.linalg.matrix_rank(E) == 2 <= 3 * 3 - 3


# ---------------------------------------------------------------------------------------------
# The QP.


@pytest.mark.parametrize("rig_name", ["pumas", "planar"])
def test_qp_equals_the_closed_form_when_no_bound_is_active(rig_name, request):
    rig = request.getfixturevalue(rig_name)
    qp = rig.qp()
    for q, F_plus in zip(configurations(rig, 20, amplitude=0.02, seed=1), requests(rig, 20, seed=1)):
        J = rig.jacobian(q)
        F, status, info = qp.solve(J=J, F_plus=F_plus)
        reference = minimum_effort_wrenches(J, rig.weights, F_plus)
        assert status == AllocationStatus.EXACT
        assert torque_violation(J, reference, rig.lower, rig.upper) < 0  # no bound active
        # OSQP stops at eps 1e-6; polishing (on the equality rows only) then makes the split the
        # solution of the same linear system as the closed form: agreement to 1e-9 of the largest force.
        assert info.polished
        np.testing.assert_allclose(F, reference, rtol=0, atol=1e-9 * np.abs(reference).max())


def check_kkt(*, P, A, l, u, F, y, tolerance):
    """Stationarity P F + Aᵀ y = 0, feasibility, complementary slackness and the sign of y."""
    scale = np.abs(P @ F).max() + np.abs(A.T @ y).max()
    np.testing.assert_allclose(P @ F + A.T @ y, 0.0, atol=tolerance * scale)
    AF = A @ F
    width = np.maximum(np.abs(l), np.abs(u))
    width = np.where(np.isfinite(width), width, np.abs(AF)) + 1.0
    assert np.all(AF <= u + tolerance * width) and np.all(AF >= l - tolerance * width)
    y_scale = np.abs(y).max()
    at_upper = np.abs(AF - u) <= tolerance * width
    at_lower = np.abs(AF - l) <= tolerance * width
    # y > 0 only at an upper bound, y < 0 only at a lower bound (OSQP's sign convention).
    assert np.all((y <= tolerance * y_scale) | at_upper)
    assert np.all((y >= -tolerance * y_scale) | at_lower)
    return at_upper | at_lower


def feasible_within(J, F_plus, lower, upper, N, m):
    """Whether some split meets G F = F⊕ and lower ≤ Jᵀ F ≤ upper: SciPy's LP (HiGHS), independent of OSQP."""
    result = scipy.optimize.linprog(
        np.zeros(N * m),
        A_ub=np.vstack([J.T, -J.T]),
        b_ub=np.concatenate([upper, -lower]),
        A_eq=grasp_map(N, m),
        b_eq=F_plus,
        bounds=[(None, None)] * (N * m),
        method="highs",
    )
    return result.status == 0


def test_qp_with_active_torque_limits_holds_them_and_satisfies_kkt(pumas):
    rig = pumas
    scale = 0.1  # 10 % of the PUMA's torque limits
    lower, upper = scale * rig.lower, scale * rig.upper
    qp = rig.qp(scale=scale)
    G = grasp_map(rig.N, rig.m)
    exact_with_active, softened = 0, 0
    for q, F_plus, excess in zip(
        configurations(rig, 12, amplitude=0.02, seed=2), requests(rig, 12, seed=2), [1.02, 1.05, 1.1] * 4
    ):
        J = rig.jacobian(q)
        # Requests whose minimum-effort split exceeds the limits by 2, 5 or 10 % at its worst joint.
        closed = minimum_effort_wrenches(J, rig.weights, F_plus)
        F_plus = F_plus * excess / (torque_violation(J, closed, lower, upper) + 1.0)
        assert torque_violation(J, minimum_effort_wrenches(J, rig.weights, F_plus), lower, upper) > 0
        F, status, info = qp.solve(J=J, F_plus=F_plus)
        # Limits hold whatever the status, to OSQP's tolerance on the primal residual.
        Gamma = J.T @ F
        tolerance = osqp_tolerance(F_plus, Gamma)
        assert np.all(Gamma <= upper + tolerance) and np.all(Gamma >= lower - tolerance)
        # The LP decides feasibility with a 1 % margin either way (OSQP may soften a request that
        # is feasible by less: near that boundary it needs more than max_iter iterations).
        if feasible_within(J, F_plus, 0.99 * lower, 0.99 * upper, rig.N, rig.m):
            assert status == AllocationStatus.EXACT
        if not feasible_within(J, F_plus, 1.01 * lower, 1.01 * upper, rig.N, rig.m):
            assert status == AllocationStatus.SOFTENED
        if status == AllocationStatus.SOFTENED:
            softened += 1
            continue
        assert status == AllocationStatus.EXACT
        np.testing.assert_allclose(G @ F, F_plus, rtol=0, atol=tolerance)
        A = np.vstack([G, J[:, qp.torque_rows].T])
        l, u = qp.bounds(F_plus)
        P = block_diagonal_P(J, rig.weights, rig.m)
        active = check_kkt(P=P, A=A, l=l, u=u, F=F, y=info.y, tolerance=1e-7)
        torque_active = active[rig.m :]
        assert torque_active.any()
        exact_with_active += 1
        # The equality-constrained minimum on the active set (torques pinned at their bounds) is F.
        pinned = np.concatenate([np.ones(rig.m, bool), torque_active])
        A_eq = A[pinned]
        b_eq = np.where(np.abs(A @ F - u) <= np.abs(A @ F - l), u, l)[pinned]
        K = np.block([[P, A_eq.T], [A_eq, np.zeros((A_eq.shape[0],) * 2)]])
        z = np.linalg.lstsq(K, np.concatenate([np.zeros(F.size), b_eq]), rcond=None)[0]
        np.testing.assert_allclose(F, z[: F.size], rtol=0, atol=1e-8 * np.abs(F).max())
    # The test exercised both outcomes.
    assert exact_with_active >= 6 and softened >= 1


def test_unconverged_solve_is_completed_on_its_active_set(pumas):
    """A request 1 % inside the boundary of feasibility: OSQP needs 5740 iterations to converge;
    stopped at 200, the active set its multipliers name gives the same (verified) solution."""
    rig = pumas
    scale = 0.2
    lower, upper = scale * rig.lower, scale * rig.upper
    q, F_plus = configurations(rig, 6, amplitude=0.02, seed=6)[4], requests(rig, 6, seed=6)[4]
    J = rig.jacobian(q)
    F_plus = F_plus * 1.03 / (torque_violation(J, minimum_effort_wrenches(J, rig.weights, F_plus), lower, upper) + 1)
    assert feasible_within(J, F_plus, 0.99 * lower, 0.99 * upper, rig.N, rig.m)
    assert not feasible_within(J, F_plus, 0.98 * lower, 0.98 * upper, rig.N, rig.m)
    converged, status, info = rig.qp(scale=scale, max_iter=20000).solve(J=J, F_plus=F_plus)
    assert status == AllocationStatus.EXACT and not info.completed and info.iterations > 1000
    F, status, info = rig.qp(scale=scale, max_iter=200).solve(J=J, F_plus=F_plus)
    assert status == AllocationStatus.EXACT and info.completed and info.hard_status == "maximum iterations reached"
    # Both are the solution of the same KKT system: agreement to rounding.
    np.testing.assert_allclose(F, converged, rtol=0, atol=1e-9 * np.abs(F).max())
    G = grasp_map(rig.N, rig.m)
    qp = rig.qp(scale=scale)
    l, u = qp.bounds(F_plus)
    check_kkt(
        P=block_diagonal_P(J, rig.weights, rig.m),
        A=np.vstack([G, J[:, qp.torque_rows].T]),
        l=l,
        u=u,
        F=F,
        y=info.y,
        tolerance=1e-7,
    )


def test_qp_with_an_active_internal_bound_holds_it_and_satisfies_kkt(pumas):
    rig = pumas
    G = grasp_map(rig.N, rig.m)
    qp = rig.qp(num_internal=2)
    setpoint = np.array([30.0, 3.0])  # squeeze 30 N, twist 3 N·m
    delta = np.array([1.0, 0.5])
    for q, F_plus in zip(configurations(rig, 6, amplitude=0.02, seed=4), requests(rig, 6, seed=4)):
        J = rig.jacobian(q)
        grasp, O = rig.geometry(q)
        E, _ = internal_wrench_matrix(grasp, O, rig.rows)
        F, status, info = qp.solve(
            J=J, F_plus=F_plus, E=E, internal_lower=setpoint - delta, internal_upper=setpoint + delta
        )
        assert status == AllocationStatus.EXACT
        internal = E @ F
        tolerance = osqp_tolerance(F_plus, J.T @ F)
        assert np.all(np.abs(internal - setpoint) <= delta + tolerance)
        # The unconstrained minimum squeezes and twists nothing like this: the bound is active.
        free = E @ minimum_effort_wrenches(J, rig.weights, F_plus)
        assert np.all(np.abs(free - setpoint) > delta)
        np.testing.assert_allclose(G @ F, F_plus, rtol=0, atol=tolerance)
        A = np.vstack([G, J[:, qp.torque_rows].T, E])
        l, u = qp.bounds(F_plus, setpoint - delta, setpoint + delta)
        active = check_kkt(P=block_diagonal_P(J, rig.weights, rig.m), A=A, l=l, u=u, F=F, y=info.y, tolerance=1e-7)
        assert active[-2:].all()


# Torque limits of the active-set path below, as a fraction of the arms' own.
PATH_TORQUE_SCALE = 0.1


def active_set_path(rig, ticks: int = 80):
    """(J, F⊕, bands) at consecutive ticks along a path, as in a control loop: F⊕ from well within
    the limits (scaled by PATH_TORQUE_SCALE) to 20 % beyond them (the closed form's worst joint)
    and back, with the squeeze and twist bounded."""
    setpoint, delta = np.array([10.0, 0.0]), np.array([5.0, 1.0])
    lower, upper = PATH_TORQUE_SCALE * rig.lower, PATH_TORQUE_SCALE * rig.upper
    base = requests(rig, 1, seed=8)[0]
    phases = np.random.default_rng(8).uniform(0, 2 * np.pi, rig.q0.size)
    for t in range(ticks):
        q = rig.q0 + 0.02 * np.sin(0.05 * t + phases)
        J = rig.jacobian(q)
        grasp, O = rig.geometry(q)
        E, _ = internal_wrench_matrix(grasp, O, rig.rows)
        excess = 0.6 + 0.6 * np.sin(np.pi * t / 40) ** 2
        F_plus = base * excess / (torque_violation(J, minimum_effort_wrenches(J, rig.weights, base), lower, upper) + 1)
        yield J, F_plus, dict(E=E, internal_lower=setpoint - delta, internal_upper=setpoint + delta)


def test_active_set_first_gives_osqps_answer_and_yields_when_the_active_set_changes(pumas):
    """Consecutive ticks along a path, as in a control loop, with torque limits at 10 % and the
    squeeze and twist bounded: the closed-form solve on the last tick's active set, verified
    against the KKT conditions, answers where the active set stays, and OSQP where it changes."""
    rig = pumas
    fast = rig.qp(scale=PATH_TORQUE_SCALE, num_internal=2, active_set_first=True)
    plain = rig.qp(scale=PATH_TORQUE_SCALE, num_internal=2)
    warm = warm_plain = None
    hits = osqp_ticks = active_torque_ticks = 0
    for J, F_plus, bands in active_set_path(rig):
        F_ref, status_ref, info_ref = plain.solve(J=J, F_plus=F_plus, warm_start=warm_plain, **bands)
        F, status, info = fast.solve(J=J, F_plus=F_plus, warm_start=warm, **bands)
        if info.active_set_first:
            hits += 1
            assert status == AllocationStatus.EXACT and info.iterations == 0
        else:
            osqp_ticks += 1
        if status_ref == AllocationStatus.EXACT and info_ref.polished:
            # The same KKT system solved two ways (OSQP's polish, an LU here): agreement to rounding,
            # as the closed form and the polished QP agree elsewhere in these tests.
            assert status == AllocationStatus.EXACT
            np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-9 * np.abs(F_ref).max())
            torque_multipliers = np.abs(info.y[rig.m : rig.m + fast.torque_rows.size])
            active_torque_ticks += bool(torque_multipliers.max() > 1e-6 * np.abs(info.y).max())
        if status == AllocationStatus.EXACT:
            warm = (F, info.y)
        if status_ref == AllocationStatus.EXACT:
            warm_plain = (F_ref, info_ref.y)
    # Both kinds of tick happened, and ticks with active torque limits among the compared ones.
    assert hits >= 40 and osqp_ticks >= 2 and active_torque_ticks >= 10


def test_the_compiled_active_set_path_gives_numpys_answer_tick_by_tick(pumas):
    """`exact_allocation` (the scaled problem, its active-set solve and the unscaling in one
    compiled call) against the same path in numpy, along the path of the test above (torque
    limits at 10 %, squeeze and twist bounded): the same ticks answered, F to 1e-12 relative
    (round-off: the two form J W Jᵀ in different orders), the multipliers to 1e-9."""
    solver = compiled_kernel.load_active_set_solver()
    if solver is None:
        pytest.skip("no C compiler")
    rig = pumas
    settings = dict(scale=PATH_TORQUE_SCALE, num_internal=2, active_set_first=True)
    numpy_path = rig.qp(**settings, active_set_solver=solver.solve)
    fused = rig.qp(**settings, exact_allocation=solver.exact_allocation)
    warm = None
    answered = 0
    for J, F_plus, bands in active_set_path(rig):
        F_ref, status_ref, info_ref = numpy_path.solve(J=J, F_plus=F_plus, warm_start=warm, **bands)
        F, status, info = fused.solve(J=J, F_plus=F_plus, warm_start=warm, **bands)
        assert status == status_ref and info.active_set_first == info_ref.active_set_first
        np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-12 * np.abs(F_ref).max())
        if status == AllocationStatus.EXACT:
            np.testing.assert_allclose(info.y, info_ref.y, rtol=0, atol=1e-9 * np.abs(info_ref.y).max())
            warm = (F_ref, info_ref.y)
        answered += info.active_set_first
    assert answered >= 40


@pytest.mark.parametrize("rig_name", ["pumas", "planar"])
def test_qp_effort_is_at_most_the_equal_split_and_any_random_feasible_split(rig_name, request):
    rig = request.getfixturevalue(rig_name)
    rng = np.random.default_rng(5)
    Z = null_space_of_G(rig.N, rig.m)
    for tight in (False, True):
        # Real limits (no bound active, the equal split feasible), or 20 % of them with requests
        # whose minimum-effort split exceeds them by 3 % (bounds active).
        scale = 0.2 if tight else 1.0
        lower, upper = scale * rig.lower, scale * rig.upper
        qp = rig.qp(scale=scale)
        compared_equal, active_ticks = 0, 0
        for q, F_plus in zip(configurations(rig, 6, amplitude=0.02, seed=6), requests(rig, 6, seed=6)):
            J = rig.jacobian(q)
            if tight:
                closed = minimum_effort_wrenches(J, rig.weights, F_plus)
                F_plus = F_plus * 1.03 / (torque_violation(J, closed, lower, upper) + 1.0)
            else:
                F_plus = 0.2 * F_plus
            F, status, _ = qp.solve(J=J, F_plus=F_plus)
            if status != AllocationStatus.EXACT:
                assert tight and not feasible_within(J, F_plus, 0.99 * lower, 0.99 * upper, rig.N, rig.m)
                continue
            Gamma = J.T @ F
            active_ticks += bool(np.any(np.minimum(np.abs(Gamma - upper), np.abs(Gamma - lower)) < 1e-6 * upper))
            effort = total_effort(J, rig.weights, F, rig.m)
            equal = equal_split_wrenches(F_plus, rig.N)
            if torque_violation(J, equal, lower, upper) <= 0:
                compared_equal += 1
                assert effort <= total_effort(J, rig.weights, equal, rig.m) * (1 + 1e-9)
            # Random splits with the same sum, near and far, that keep every limit: in null(G), and
            # (where bounds are active) along the active face, null([G; active rows of Jᵀ]).
            active = np.minimum(np.abs(Gamma - upper), np.abs(Gamma - lower)) < 1e-6 * upper
            bases = [Z, scipy.linalg.null_space(np.vstack([grasp_map(rig.N, rig.m), J[:, active].T]))]
            feasible = 0
            for basis in bases:
                for size in (1e-4, 1e-3, 1e-2, 1e-1, 1.0):
                    for _ in range(10):
                        step = size * np.abs(F).max() * (basis @ rng.standard_normal(basis.shape[1]))
                        for other in (F + step, F - step):
                            if torque_violation(J, other, lower, upper) <= 1e-12:  # rounding on the face
                                feasible += 1
                                # Polished, the QP's split is optimal to rounding; 1e-9 covers it.
                                assert effort <= total_effort(J, rig.weights, other, rig.m) * (1 + 1e-9)
            assert feasible >= 20, feasible
        if tight:
            assert active_ticks >= 4
        else:
            assert compared_equal == 6 and active_ticks == 0


def closest_within_limits(J, F_plus, lower, upper, N, m, start):
    """SciPy's SLSQP: min ‖G F − F⊕‖² subject to the torque limits (an independent reference)."""
    G = grasp_map(N, m)
    constraints = [
        {"type": "ineq", "fun": lambda F: upper - J.T @ F, "jac": lambda F: -J.T},
        {"type": "ineq", "fun": lambda F: J.T @ F - lower, "jac": lambda F: J.T},
    ]
    result = scipy.optimize.minimize(
        lambda F, F_plus=F_plus: np.sum((G @ F - F_plus) ** 2),
        start,
        jac=lambda F: 2 * G.T @ (G @ F - F_plus),
        constraints=constraints,
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 1000},
    )
    return np.linalg.norm(G @ result.x - F_plus)


@pytest.mark.parametrize("rig_name", ["pumas", "planar"])
def test_infeasible_request_is_softened_within_limits_then_exact_again(rig_name, request):
    rig = request.getfixturevalue(rig_name)
    qp = rig.qp()
    J = rig.jacobian(rig.q0)
    F_plus = requests(rig, 1, seed=7)[0]
    for _ in range(3):
        F, status, info_before = qp.solve(J=J, F_plus=F_plus)
        assert status == AllocationStatus.EXACT
    # Lift 3000 N (spatial) or push 1500 N in the plane: far beyond either system.
    too_much = F_plus.copy()
    too_much[-1] += 3000.0 if rig.m == 6 else 1500.0
    for _ in range(2):
        F_soft, status, info = qp.solve(J=J, F_plus=too_much)
        assert status == AllocationStatus.SOFTENED and info.hard_status.startswith("primal infeasible")
        # Every torque within its limit, to the solver's tolerance.
        Gamma = J.T @ F_soft
        tolerance = osqp_tolerance(too_much, Gamma)
        assert np.all(Gamma <= rig.upper + tolerance) and np.all(Gamma >= rig.lower - tolerance)
        residual = np.linalg.norm(grasp_map(rig.N, rig.m) @ F_soft - too_much)
        reference = closest_within_limits(J, too_much, rig.lower, rig.upper, rig.N, rig.m, F_soft * 0.9)
        # The soft problem weighs the effort 1e-4 of the residual: its residual is the closest within 0.1 %.
        assert reference > 100.0 and residual <= reference * 1.001
    # Back to a feasible request: exact on the very next tick, and the warm start was not spoiled.
    F, status, info = qp.solve(J=J, F_plus=F_plus)
    assert status == AllocationStatus.EXACT
    np.testing.assert_allclose(F, minimum_effort_wrenches(J, rig.weights, F_plus), rtol=0, atol=1e-9 * np.abs(F).max())
    assert info.iterations <= info_before.iterations


# ---------------------------------------------------------------------------------------------
# The LeafSystem.


def test_chain_velocity_indices_are_each_arms_joints(pumas):
    plant = pumas.plant
    for k, name in enumerate(("left::puma560", "right::puma560")):
        frame = plant.GetFrameByName("tool_tip", plant.GetModelInstanceByName(name))
        np.testing.assert_array_equal(chain_velocity_indices(plant, frame), np.arange(6 * k, 6 * k + 6))


def state(rig, q):
    return np.concatenate([q, np.zeros(rig.n)])


def tick(simulator, dut, context, *, x=None, F_plus=None):
    if x is not None:
        dut.get_estimated_state_input_port().FixValue(context, x)
    if F_plus is not None:
        dut.get_augmented_force_input_port().FixValue(context, F_plus)
    simulator.AdvanceTo(context.get_time() + 1e-3)
    return (
        dut.get_generalized_force_output_port().Eval(context).copy(),
        dut.get_effector_wrenches_output_port().Eval(context).copy(),
        dut.get_internal_wrench_output_port().Eval(context).copy(),
        int(dut.get_status_output_port().Eval(context)[0]),
    )


def test_allocator_outputs_match_the_function_level_results(pumas):
    rig = pumas
    dut = AugmentedObjectAllocator(plant=rig.plant, frames=rig.frames, config=AugmentedObjectAllocatorConfig())
    assert dut.internal_labels == ["squeeze_0_1", "twist_0_1"]
    np.testing.assert_allclose(dut.joint_weights, 1 / rig.upper**2)
    context = dut.CreateDefaultContext()
    q, F_plus = configurations(rig, 1, seed=8)[0], requests(rig, 1, seed=8)[0]
    dut.get_estimated_state_input_port().FixValue(context, state(rig, q))
    dut.get_augmented_force_input_port().FixValue(context, F_plus)
    # The periodic update itself, then the same tick through a Simulator (initialization event).
    values = dut.EvalUniquePeriodicDiscreteUpdate(context)
    simulator = Simulator(dut, context)
    simulator.Initialize()
    J = rig.jacobian(q)
    reference = minimum_effort_wrenches(J, rig.weights, F_plus)
    grasp, O = rig.geometry(q)
    E, _ = internal_wrench_matrix(grasp, O, rig.rows)
    Gamma = dut.get_generalized_force_output_port().Eval(context).copy()
    F = dut.get_effector_wrenches_output_port().Eval(context).copy()
    tolerance = 1e-9 * np.abs(reference).max()  # polished: the closed form to rounding
    np.testing.assert_allclose(F, reference, atol=tolerance)
    np.testing.assert_allclose(values.get_vector(1).get_value(), reference, atol=tolerance)
    np.testing.assert_allclose(Gamma, J.T @ reference, atol=tolerance)
    np.testing.assert_allclose(dut.get_internal_wrench_output_port().Eval(context), E @ reference, atol=tolerance)
    assert dut.get_status_output_port().Eval(context)[0] == STATUS_EXACT

    # A non-finite input: every output held, status 2; then a finite one: exact again.
    held = tick(simulator, dut, context, F_plus=np.full(rig.m, np.nan))
    np.testing.assert_array_equal(held[0], Gamma)
    np.testing.assert_array_equal(held[1], F)
    assert held[3] == STATUS_HELD
    x_nan = state(rig, q)
    x_nan[3] = np.nan
    held = tick(simulator, dut, context, x=x_nan, F_plus=F_plus)
    np.testing.assert_array_equal(held[0], Gamma)
    assert held[3] == STATUS_HELD and np.all(np.isfinite(held[0]))

    # Beyond capability: softened, within limits; then feasible: exact on the next tick.
    too_much = F_plus.copy()
    too_much[-1] += 3000.0
    Gamma_soft, F_soft, _, status = tick(simulator, dut, context, x=state(rig, q), F_plus=too_much)
    assert status == STATUS_SOFTENED
    tolerance_soft = osqp_tolerance(too_much, Gamma_soft)
    assert np.all(Gamma_soft <= rig.upper + tolerance_soft) and np.all(Gamma_soft >= rig.lower - tolerance_soft)
    np.testing.assert_allclose(Gamma_soft, J.T @ F_soft, atol=1e-12 * np.abs(Gamma_soft).max())
    Gamma_back, F_back, _, status = tick(simulator, dut, context, F_plus=F_plus)
    assert status == STATUS_EXACT
    np.testing.assert_allclose(F_back, reference, atol=tolerance)


def test_grasp_frames_name_the_grasp_points(pumas):
    """Grasp points given as frames (the tool tips, or 5 cm further along each tool) define E."""
    rig = pumas
    q, F_plus = configurations(rig, 1, seed=10)[0], requests(rig, 1, seed=10)[0]
    outputs = []
    for reach in (0.0, 0.05):
        grasp_frames = [
            OperationalFrameConfig(frame="tool_tip", model_instance=f.model_instance, offset=[0, 0, reach])
            for f in rig.frames
        ]
        dut = AugmentedObjectAllocator(
            plant=rig.plant, frames=rig.frames, config=AugmentedObjectAllocatorConfig(), grasp_frames=grasp_frames
        )
        context = dut.CreateDefaultContext()
        _, F, internal, status = tick(Simulator(dut, context), dut, context, x=state(rig, q), F_plus=F_plus)
        assert status == STATUS_EXACT
        J, grasp, O, E = dut.CalcKinematics(state(rig, q))
        outputs.append(internal)
        rig.plant.SetPositions(rig.context, q)
        expected = [OperationalFrames(rig.plant, [g]).poses(rig.context)[0][1] for g in grasp_frames]
        np.testing.assert_allclose(grasp, expected, atol=1e-15)
        E_reference, _ = internal_wrench_matrix(np.array(expected), rig.geometry(q)[1], rig.rows)
        np.testing.assert_allclose(internal, E_reference @ F, atol=1e-12 * np.abs(F).max())
    # With the tool tips as grasp frames, the same as the default (the effector frames' origins).
    default = AugmentedObjectAllocator(plant=rig.plant, frames=rig.frames, config=AugmentedObjectAllocatorConfig())
    context = default.CreateDefaultContext()
    _, _, internal, _ = tick(Simulator(default, context), default, context, x=state(rig, q), F_plus=F_plus)
    np.testing.assert_allclose(internal, outputs[0], atol=1e-12 * np.abs(internal).max())


def test_allocator_keeps_an_internal_squeeze_on_three_planar_arms(planar):
    rig = planar
    config = AugmentedObjectAllocatorConfig(internal_setpoint=[20.0, 20.0], internal_bound=[0.0])
    dut = AugmentedObjectAllocator(plant=rig.plant, frames=rig.frames, config=config)
    assert dut.internal_labels == ["squeeze_0_1", "squeeze_1_2"]
    context = dut.CreateDefaultContext()
    simulator = Simulator(dut, context)
    G = grasp_map(3, 3)
    for q, F_plus in zip(configurations(rig, 4, amplitude=0.02, seed=9), requests(rig, 4, seed=9)):
        Gamma, F, internal, status = tick(simulator, dut, context, x=state(rig, q), F_plus=F_plus)
        assert status == STATUS_EXACT
        # A squeeze of exactly 20 N on each pair (bound 0: an equality), and the sum is F⊕.
        tolerance = osqp_tolerance(F_plus, Gamma)
        np.testing.assert_allclose(internal, [20.0, 20.0], atol=tolerance)
        np.testing.assert_allclose(G @ F, F_plus, atol=tolerance)
        J = rig.jacobian(q)
        np.testing.assert_allclose(Gamma, J.T @ F, atol=1e-12 * np.abs(Gamma).max())
        grasp, O = rig.geometry(q)
        E, _ = internal_wrench_matrix(grasp, O, rig.rows)
        np.testing.assert_allclose(internal, E @ F, atol=1e-12 * np.abs(F).max())
        # Reference: the minimum effort with G F = F⊕ and E F = s, by the optimality conditions.
        A = np.vstack([G, E])
        P = block_diagonal_P(J, rig.weights, rig.m)
        K = np.block([[P, A.T], [A, np.zeros((5, 5))]])
        z = np.linalg.solve(K, np.concatenate([np.zeros(9), F_plus, [20.0, 20.0]]))
        np.testing.assert_allclose(F, z[:9], atol=1e-8 * np.abs(F).max())


def test_allocator_rejects_bad_configuration(pumas, planar):
    with pytest.raises(ValueError, match="same operational directions"):
        translational = OperationalFrameConfig(**{**vars(pumas.frames[1]), "directions": ["vx", "vy", "vz"]})
        frames = [pumas.frames[0], translational]
        AugmentedObjectAllocator(plant=pumas.plant, frames=frames, config=AugmentedObjectAllocatorConfig())
    with pytest.raises(ValueError, match="joint_weights"):
        AugmentedObjectAllocator(
            plant=pumas.plant, frames=pumas.frames, config=AugmentedObjectAllocatorConfig(joint_weights=[1.0] * 11)
        )
    with pytest.raises(ValueError, match="internal_setpoint"):
        AugmentedObjectAllocator(
            plant=planar.plant, frames=planar.frames, config=AugmentedObjectAllocatorConfig(internal_setpoint=[1.0])
        )
    with pytest.raises(ValueError, match="internal_bound"):
        AugmentedObjectAllocator(
            plant=planar.plant, frames=planar.frames, config=AugmentedObjectAllocatorConfig(internal_bound=[-1.0])
        )
    with pytest.raises(ValueError, match="rate=0"):
        AugmentedObjectAllocator(
            plant=planar.plant, frames=planar.frames, config=AugmentedObjectAllocatorConfig(), rate=0
        )
    with pytest.raises(ValueError, match="offset=0.001"):
        AugmentedObjectAllocator(
            plant=planar.plant, frames=planar.frames, config=AugmentedObjectAllocatorConfig(), rate=1000.0, offset=1e-3
        )


# ---------------------------------------------------------------------------------------------
# Trees: effectors whose chains share joints (a torso, a wrist), issue 9.


class TreeRig:
    """One tree-structured controller plant whose effector frames all point at one O."""

    def __init__(self, plant, tips, directions):
        self.plant, self.tips = plant, tips
        self.context = plant.CreateDefaultContext()
        self.m, self.N, self.n = len(directions), len(tips), plant.num_velocities()
        self.directions = list(directions)
        self.lower, self.upper, _ = joint_effort_limits(plant)
        self.weights = effort_weights(self.lower, self.upper)
        self.chains = [chain_velocity_indices(plant, plant.GetFrameByName(tip)) for tip in tips]

    def jacobian(self, q):
        """The stacked Jacobian of every tip's frame at O = the mean of the tips (mN × n)."""
        self.plant.SetPositions(self.context, q)
        poses = [self.plant.GetFrameByName(tip).CalcPoseInWorld(self.context) for tip in self.tips]
        O = np.mean([X.translation() for X in poses], axis=0)
        frames = [
            OperationalFrameConfig(frame=tip, offset=(X.inverse() @ O).tolist(), directions=self.directions)
            for tip, X in zip(self.tips, poses)
        ]
        return OperationalFrames(self.plant, frames).jacobian(self.context)

    def qp(self, *, scale=1.0, **settings):
        return MinimumEffortQP(
            effector_joints=self.chains,
            weights=self.weights,
            torque_lower=scale * self.lower,
            torque_upper=scale * self.upper,
            num_directions=self.m,
            **settings,
        )

    def configurations(self, random_positions, count, *, seed):
        """Random configurations within the limits with every J_i well conditioned (σ_min > 0.05)."""
        rng = np.random.default_rng(seed)
        found = []
        while len(found) < count:
            q = random_positions(self.plant, rng)
            J = self.jacobian(q)
            if min(np.linalg.svd(J[i * self.m : (i + 1) * self.m], compute_uv=False)[-1] for i in range(self.N)) > 0.05:
                found.append(q)
        return found


@pytest.fixture(scope="module")
def torso_rig():
    from opspace.diagrams.robot import make_controller_plant

    plant = make_controller_plant(RobotConfig(file="package://opspace_models/tree/torso_bimanual.urdf"))
    return TreeRig(plant, ["left_tool_tip", "right_tool_tip"], ["wx", "wy", "wz", "vx", "vy", "vz"])


@pytest.fixture(scope="module")
def hand_rig():
    """The test-only three-finger hand: three fingertips pushing on one point, sharing the 2-DoF wrist."""
    import pathlib

    from opspace.diagrams.robot import make_controller_plant

    urdf = pathlib.Path(__file__).parent / "data" / "trees" / "three_finger_hand.urdf"
    plant = make_controller_plant(RobotConfig(file=str(urdf)))
    return TreeRig(plant, ["index_tip", "middle_tip", "thumb_tip"], ["vx", "vy", "vz"])


def true_minimum_effort(J, weights, F_plus, N, m, null_space_torque=None):
    """min ‖Jᵀ F + Γ_N‖²_W over G F = F⊕, parametrized F = F₀ + Z y (Z spans null(G)): one least
    squares in y, independent of the QP and of the optimality conditions `minimum_effort_wrenches`
    solves. Returns (F, effort)."""
    G = grasp_map(N, m)
    F0 = np.linalg.lstsq(G, F_plus, rcond=None)[0]
    Z = scipy.linalg.null_space(G)
    root = np.sqrt(weights)
    Gamma_N = np.zeros(J.shape[1]) if null_space_torque is None else null_space_torque
    y = np.linalg.lstsq(root[:, None] * (J.T @ Z), -root * (J.T @ F0 + Gamma_N), rcond=None)[0]
    F = F0 + Z @ y
    return F, float(np.sum(weights * (J.T @ F + Gamma_N) ** 2))


def block_diagonal_split(J, weights, F_plus, m):
    """The split that minimizes Σ_i Γ_iᵀ W Γ_i (each effector's torques counted apart): the
    objective that leaves out the cross terms of shared joints."""
    H_inv = np.linalg.inv(effort_matrices(J, weights, m))
    return (H_inv @ np.linalg.solve(H_inv.sum(axis=0), F_plus)).reshape(-1)


@pytest.mark.parametrize("rig_name", ["torso_rig", "hand_rig"])
def test_qp_minimizes_the_effort_of_shared_joints_counted_once(rig_name, request, random_positions):
    """The effort is that of the torques the joints receive, ‖Σ_i J_iᵀ F_i‖²_W: a shared joint's
    torque is the sum of the effectors' shares. Against the least-squares minimum over null(G),
    with no bound active: ratio 1 to 1e-9 (OSQP polished: a direct solve of the same problem).
    Each effector's effort summed apart (blockdiag H_i) gives up to 1.17× (torso) and 1.30× (hand)
    more on these 12 configurations each; the test asks for more than 1.05×, to see the cross terms."""
    rig = request.getfixturevalue(rig_name)
    qp = rig.qp()
    rng = np.random.default_rng(21)
    worst_block_diagonal = 1.0
    for q in rig.configurations(random_positions, 12, seed=21):
        J = rig.jacobian(q)
        F_plus = rng.standard_normal(rig.m) * np.where(np.array(rig.directions) < "w", 1.0, 0.1)
        reference, minimum = true_minimum_effort(J, rig.weights, F_plus, rig.N, rig.m)
        # A request whose minimum-effort torques reach 30 % of the limits: no bound active.
        scale = 0.3 / np.max(np.abs(J.T @ reference) / rig.upper)
        F_plus, reference, minimum = scale * F_plus, scale * reference, scale**2 * minimum
        F, status, info = qp.solve(J=J, F_plus=F_plus)
        assert status == AllocationStatus.EXACT and info.polished
        np.testing.assert_allclose(grasp_map(rig.N, rig.m) @ F, F_plus, rtol=0, atol=1e-12 * np.abs(F_plus).max())
        assert total_effort(J, rig.weights, F, rig.m) <= minimum * (1 + 1e-9)
        assert total_effort(J, rig.weights, F, rig.m) >= minimum * (1 - 1e-9)
        closed = minimum_effort_wrenches(J, rig.weights, F_plus)
        np.testing.assert_allclose(total_effort(J, rig.weights, closed, rig.m), minimum, rtol=1e-9)
        worst_block_diagonal = max(
            worst_block_diagonal,
            total_effort(J, rig.weights, block_diagonal_split(J, rig.weights, F_plus, rig.m), rig.m) / minimum,
        )
    # The cross terms matter on these trees (so the test would see them left out).
    assert worst_block_diagonal > 1.05, worst_block_diagonal


def test_qp_on_a_tree_with_active_limits_satisfies_kkt(torso_rig, random_positions):
    """20 % of the torso's limits and requests whose minimum-effort split exceeds them by 3-10 %:
    KKT of min ½ Fᵀ (2 J W Jᵀ) F with OSQP's multipliers (1e-7: polished), and the
    equality-constrained minimum on the active set equals F (1e-8)."""
    rig = torso_rig
    scale = 0.2
    lower, upper = scale * rig.lower, scale * rig.upper
    qp = rig.qp(scale=scale)
    G = grasp_map(rig.N, rig.m)
    rng = np.random.default_rng(22)
    exact_with_active = 0
    for q, excess in zip(rig.configurations(random_positions, 12, seed=22), [1.03, 1.05, 1.1] * 4):
        J = rig.jacobian(q)
        F_plus = rng.standard_normal(rig.m) * np.array([0.1] * 3 + [1.0] * 3)
        closed = minimum_effort_wrenches(J, rig.weights, F_plus)
        F_plus = F_plus * excess / np.max(np.abs(J.T @ closed) / upper)
        F, status, info = qp.solve(J=J, F_plus=F_plus)
        Gamma = J.T @ F
        tolerance = osqp_tolerance(F_plus, Gamma)
        assert np.all(Gamma <= upper + tolerance) and np.all(Gamma >= lower - tolerance)
        if status != AllocationStatus.EXACT:
            assert not feasible_within(J, F_plus, 0.99 * lower, 0.99 * upper, rig.N, rig.m)
            continue
        P = 2.0 * effort_matrix(J, rig.weights)
        A = np.vstack([G, J[:, qp.torque_rows].T])
        l, u = qp.bounds(F_plus)
        active = check_kkt(P=P, A=A, l=l, u=u, F=F, y=info.y, tolerance=1e-7)
        assert active[rig.m :].any()
        exact_with_active += 1
        pinned = np.concatenate([np.ones(rig.m, bool), active[rig.m :]])
        A_eq = A[pinned]
        b_eq = np.where(np.abs(A @ F - u) <= np.abs(A @ F - l), u, l)[pinned]
        K = np.block([[P, A_eq.T], [A_eq, np.zeros((A_eq.shape[0],) * 2)]])
        z = np.linalg.lstsq(K, np.concatenate([np.zeros(F.size), b_eq]), rcond=None)[0]
        np.testing.assert_allclose(F, z[: F.size], rtol=0, atol=1e-8 * np.abs(F).max())
    assert exact_with_active >= 6


def null_space_projector(plant, q, J):
    """N_T = I − Jᵀ J̄ᵀ from Drake's mass matrix, J̄ = A⁻¹ Jᵀ (J A⁻¹ Jᵀ)⁻¹ (eq. 8, 9)."""
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    A_inv = np.linalg.inv(plant.CalcMassMatrix(context))
    Jbar = A_inv @ J.T @ np.linalg.inv(J @ A_inv @ J.T)
    return np.eye(J.shape[1]) - J.T @ Jbar.T


def test_null_space_torques_count_in_the_effort_and_the_limits(torso_rig, random_positions):
    """Γ = Jᵀ F + Γ_N with Γ_N = N_T γ (eq. 9, 13): F minimizes ‖Γ‖²_W (the least-squares reference
    with Γ_N, ratio 1 to 1e-9); under tight limits Γ keeps them; a Γ_N that alone exceeds a limit
    is scaled (α < 1) until it does not, and stays in the null space (a multiple of N_T γ)."""
    rig = torso_rig
    rng = np.random.default_rng(23)
    for q in rig.configurations(random_positions, 4, seed=23):
        J = rig.jacobian(q)
        N_T = null_space_projector(rig.plant, q, J)
        Gamma_N = N_T @ (0.1 * rig.upper * rng.standard_normal(rig.n))
        F_plus = rng.standard_normal(rig.m) * np.array([1.0] * 3 + [10.0] * 3)
        reference, minimum = true_minimum_effort(J, rig.weights, F_plus, rig.N, rig.m, Gamma_N)
        scale = 0.3 / np.max(np.abs(J.T @ reference + Gamma_N) / rig.upper)
        if scale < 1:
            F_plus, Gamma_N = scale * F_plus, scale * Gamma_N
            reference, minimum = true_minimum_effort(J, rig.weights, F_plus, rig.N, rig.m, Gamma_N)
        F, status, info = rig.qp().solve(J=J, F_plus=F_plus, null_space_torque=Gamma_N)
        assert status == AllocationStatus.EXACT and info.null_space_scale == 1.0
        effort = total_effort(J, rig.weights, F, rig.m, Gamma_N)
        assert minimum * (1 - 1e-9) <= effort <= minimum * (1 + 1e-9)
        np.testing.assert_allclose(
            minimum_effort_wrenches(J, rig.weights, F_plus, Gamma_N), reference, atol=1e-9 * np.abs(reference).max()
        )
        # Tight limits (Γ_N within them): every torque the joints receive keeps them.
        tight = 1.2 * np.max(np.abs(Gamma_N) / rig.upper)
        F, status, info = rig.qp(scale=tight).solve(J=J, F_plus=F_plus, null_space_torque=Gamma_N)
        Gamma = J.T @ F + Gamma_N
        tolerance = osqp_tolerance(F_plus, Gamma)
        assert status != AllocationStatus.FAILED
        assert np.all(np.abs(Gamma) <= tight * rig.upper + tolerance)
        # Γ_N at twice the limits: scaled to α Γ_N with α = 1/2 (its largest ratio exactly at a limit).
        big = Gamma_N * 2.0 / np.max(np.abs(Gamma_N) / rig.upper)
        F, status, info = rig.qp().solve(J=J, F_plus=F_plus, null_space_torque=big)
        assert status != AllocationStatus.FAILED
        np.testing.assert_allclose(info.null_space_scale, 0.5, rtol=1e-12)
        Gamma = J.T @ F + info.null_space_scale * big
        tolerance = osqp_tolerance(F_plus, Gamma)
        assert np.all(Gamma <= rig.upper + tolerance) and np.all(Gamma >= rig.lower - tolerance)


# ---------------------------------------------------------------------------------------------
# Beyond reach: the effort limits always hold, the internal bands give way after F⊕ (issue 9).


def lp_feasible(J, lower, upper, *, E, band_lower, band_upper, F_plus=None):
    """Whether some F keeps lower ≤ Jᵀ F ≤ upper and the bands on E F (and G F = F⊕, when given):
    SciPy's LP (HiGHS), independent of OSQP."""
    N_m = J.shape[0]
    m = F_plus.size if F_plus is not None else 6
    result = scipy.optimize.linprog(
        np.zeros(N_m),
        A_ub=np.vstack([J.T, -J.T, E, -E]),
        b_ub=np.concatenate([upper, -lower, band_upper, -band_lower]),
        A_eq=None if F_plus is None else grasp_map(N_m // m, m),
        b_eq=F_plus,
        bounds=[(None, None)] * N_m,
        method="highs",
    )
    return result.status == 0


def closest_within(J, lower, upper, E, band_lower, band_upper, objective, start):
    """SciPy's SLSQP: min objective(F) subject to the torque limits and the bands (a reference)."""
    constraints = [
        {"type": "ineq", "fun": lambda F: upper - J.T @ F, "jac": lambda F: -J.T},
        {"type": "ineq", "fun": lambda F: J.T @ F - lower, "jac": lambda F: J.T},
    ]
    if E is not None:
        constraints += [
            {"type": "ineq", "fun": lambda F: band_upper - E @ F, "jac": lambda F: -E},
            {"type": "ineq", "fun": lambda F: E @ F - band_lower, "jac": lambda F: E},
        ]
    result = scipy.optimize.minimize(
        objective, start, constraints=constraints, method="SLSQP", options={"ftol": 1e-14, "maxiter": 2000}
    )
    return result.x


def band_distance(internal, band_lower, band_upper):
    return float(np.linalg.norm(np.maximum(internal - band_upper, 0.0) + np.maximum(band_lower - internal, 0.0)))


def test_beyond_reach_the_limits_hold_and_the_internal_bands_give_way_after_the_request(pumas):
    """Lifts from half the two PUMAs' reach to 100× beyond it, with the band 10 ± 5 N squeeze,
    0 ± 1 N·m twist, and with that band moved to a 3000 N squeeze (beyond what the limits allow,
    as when the arms' own dynamics a are large: the band is on E (F − a)). Every call gives a
    finite split within the effort limits; the status is the level the LP says: 0 where F⊕, the
    limits and the band are feasible together, 1 where the band and the limits are, 3 where not
    even they are. Level 1 keeps the band and is the closest split (SLSQP, 0.1 %); level 3 leaves
    the band by no more than 0.1 % beyond the least any split within the limits must."""
    rig = pumas
    q = rig.q0
    J = rig.jacobian(q)
    grasp, O = rig.geometry(q)
    E, _ = internal_wrench_matrix(grasp, O, rig.rows)
    setpoint, delta = np.array([10.0, 0.0]), np.array([5.0, 1.0])
    G = grasp_map(rig.N, rig.m)
    base = requests(rig, 1, seed=30)[0]
    lift = np.zeros(rig.m)
    lift[-1] = 1.0

    def feasible(load, offset, with_request=True):
        return lp_feasible(
            J,
            rig.lower,
            rig.upper,
            E=E,
            band_lower=setpoint - delta + offset,
            band_upper=setpoint + delta + offset,
            F_plus=base + load * lift if with_request else None,
        )

    # The reach: the largest lift the LP finds feasible, by bisection (1e-6 relative).
    low, high = 0.0, 1e5
    while high - low > 1e-6 * high:
        low, high = ((low + high) / 2, high) if feasible((low + high) / 2, 0.0) else (low, (low + high) / 2)
    reach = low
    assert 100.0 < reach < 1e5
    statuses = set()
    for offset in (np.zeros(2), np.array([3000.0, 0.0])):
        qp = rig.qp(num_internal=2)
        band_lower, band_upper = setpoint - delta + offset, setpoint + delta + offset
        for factor in (0.5, 0.9, 1.1, 2.0, 10.0, 100.0):
            F_plus = base + factor * reach * lift
            F, status, info = qp.solve(J=J, F_plus=F_plus, E=E, internal_lower=band_lower, internal_upper=band_upper)
            statuses.add(status)
            Gamma = J.T @ F
            tolerance = osqp_tolerance(F_plus, Gamma)
            assert np.all(np.isfinite(F))
            assert np.all(Gamma <= rig.upper + tolerance) and np.all(Gamma >= rig.lower - tolerance)
            if feasible(factor * reach, offset):
                expected = AllocationStatus.EXACT
            elif feasible(factor * reach, offset, with_request=False):
                expected = AllocationStatus.SOFTENED
            else:
                expected = AllocationStatus.INTERNAL_SOFTENED
            assert status == expected, (offset, factor, status, info)
            internal = E @ F
            if status == AllocationStatus.SOFTENED:
                assert np.all(internal >= band_lower - tolerance) and np.all(internal <= band_upper + tolerance)
                closest = closest_within(
                    J,
                    rig.lower,
                    rig.upper,
                    E,
                    band_lower,
                    band_upper,
                    lambda F, F_plus=F_plus: np.sum((G @ F - F_plus) ** 2),
                    F * 0.9,
                )
                assert np.linalg.norm(G @ F - F_plus) <= np.linalg.norm(G @ closest - F_plus) * 1.001
            if status == AllocationStatus.INTERNAL_SOFTENED:
                np.testing.assert_allclose(
                    np.clip(internal + info.slack, band_lower, band_upper), internal + info.slack, atol=tolerance
                )
                least = closest_within(
                    J,
                    rig.lower,
                    rig.upper,
                    None,
                    None,
                    None,
                    lambda F, lo=band_lower, hi=band_upper: band_distance(E @ F, lo, hi) ** 2,
                    F,
                )
                least_distance = band_distance(E @ least, band_lower, band_upper)
                assert least_distance > 100.0
                assert band_distance(internal, band_lower, band_upper) <= least_distance * 1.001
    assert statuses == {AllocationStatus.EXACT, AllocationStatus.SOFTENED, AllocationStatus.INTERNAL_SOFTENED}


def test_allocator_never_holds_a_stale_command_beyond_reach(pumas):
    """The LeafSystem through growing loads, tick after tick, and the arms' own dynamics a growing
    until the band on E (F − a) conflicts with the limits: every tick solves its own inputs (its
    status is the level a fresh MinimumEffortQP gives them, never 2 = held, and its internal
    output is E (F − a) of this tick's a), Γ = Jᵀ F within the limits, and exact again once the
    request is back within reach."""
    rig = pumas
    config = AugmentedObjectAllocatorConfig(internal_setpoint=[10.0, 0.0], internal_bound=[5.0, 1.0])
    dut = AugmentedObjectAllocator(plant=rig.plant, frames=rig.frames, config=config)
    context = dut.CreateDefaultContext()
    simulator = Simulator(dut, context)
    q = rig.q0
    J = rig.jacobian(q)
    grasp, O = rig.geometry(q)
    E, _ = internal_wrench_matrix(grasp, O, rig.rows)
    e = (grasp[1] - grasp[0]) / np.linalg.norm(grasp[1] - grasp[0])
    base = requests(rig, 1, seed=31)[0]
    lift = np.zeros(rig.m)
    lift[-1] = 1.0
    dut.get_estimated_state_input_port().FixValue(context, state(rig, q))
    statuses = []
    for load, squeeze in [
        (0.0, 0.0),
        (1e3, 0.0),
        (1e4, 0.0),
        (1e5, 0.0),
        (1e5, 1e3),
        (1e5, 1e4),
        (1e3, 1e4),
        (0.0, 0.0),
    ]:
        a = np.concatenate([np.zeros(3), squeeze * e, np.zeros(3), -squeeze * e])
        dut.get_effector_dynamics_input_port().FixValue(context, a)
        F_plus = base + load * lift
        Gamma, F, internal, status = tick(simulator, dut, context, F_plus=F_plus)
        statuses.append(status)
        _, expected, _ = rig.qp(num_internal=2).solve(
            J=J, F_plus=F_plus, E=E, internal_lower=[5.0, -1.0] + E @ a, internal_upper=[15.0, 1.0] + E @ a
        )
        assert status == int(expected) and status != STATUS_HELD
        np.testing.assert_allclose(internal, E @ (F - a), atol=1e-9 * np.abs(E @ a).max(initial=1.0))
        assert np.all(np.isfinite(Gamma)) and np.all(Gamma <= rig.upper) and np.all(Gamma >= rig.lower)
        # Γ is Jᵀ F, put exactly within the limits (a change within OSQP's tolerance).
        np.testing.assert_allclose(Gamma, J.T @ F, atol=osqp_tolerance(F_plus, Gamma))
    assert STATUS_INTERNAL_SOFTENED in statuses and STATUS_SOFTENED in statuses
    assert statuses[0] == statuses[-1] == STATUS_EXACT


@pytest.mark.slow  # two 0.3 s runs of dual_puma_object, their diagrams built: a few seconds each
def test_active_set_first_leaves_the_scenario_run_unchanged():
    # The allocator's first try on last tick's active set gives the QP's optimum (verified by its
    # KKT conditions), as OSQP's polished solve does: the whole closed loop, with the squeeze on its
    # band, is the same run either way.
    from opspace.diagrams.run import run_scenario
    from opspace.diagrams.scenario import load_scenario

    logs = {}
    for setting in ("true", "false"):
        scenario = load_scenario("dual_puma_object", ["duration=0.3", f"allocator.active_set_first={setting}"])
        logs[setting] = run_scenario(scenario).log
    fast, osqp_only = logs["true"], logs["false"]
    # Measured: |Δτ| ≤ 5.2e-13 N·m (torques up to 35 N·m): the two solutions' round-off, 1e-15
    # relative, carried through 300 ticks. 1e-9 N·m leaves a factor of 2000 and would still catch
    # a split that is only within OSQP's tolerance (1e-6 relative, 3.5e-5 N·m here).
    np.testing.assert_allclose(fast["tau"], osqp_only["tau"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast["q"], osqp_only["q"], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fast["allocation_status"], osqp_only["allocation_status"])
