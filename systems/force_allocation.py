"""Minimum-effort allocation of the augmented object's operational force among N effectors.

Khatib (1988), "MULTI-EFFECTOR ROBOT SYSTEM": N effectors rigidly hold one object, whose operational
point is O. The object-level servo computes the augmented operational force F⊕ (eq. 14), the wrench
[τ; f] at O in world that the N effectors together must exert on the object. This module splits it
into one wrench F_i per effector, "based on the minimization of the total joint actuator efforts":

    minimize   ‖Γ‖²_W = Fᵀ H F,    Γ = Jᵀ F = Σ_i J_iᵀ F_i,   H = J W Jᵀ
    subject to G F = Σ_i F_i = F⊕                                  (G = [I … I])

with J_i the m×n Jacobian of effector i's operational frame at O (rows of the stacked Jacobian J,
zero outside effector i's chain of joints, Drake's [ω; v] order in world) and W a diagonal joint
weight (W = diag(1/τ_limit²) makes the effort dimensionless: 1 means one joint at its limit). Γ is
what the joints receive: a joint that several effectors share (the torso of a tree) gets the sum of
their shares, and its effort is counted once, on that sum, so H has the cross blocks J_i W J_jᵀ of
effectors that share joints (for separate arms H = blockdiag(J_i W J_iᵀ) and the effort is
Σ_i Γ_iᵀ W Γ_i). Every F_i is already a wrench at O in world, so the grasp map is the sum. Its
closed form is the weighted pseudo-inverse F = H⁻¹Gᵀ(G H⁻¹ Gᵀ)⁻¹ F⊕ (`minimum_effort_wrenches`,
which also takes torques Γ_N the joints receive besides Jᵀ F, the null-space torques).
`MinimumEffortQP` adds the limits as a QP solved by OSQP: joint torque limits and bounds on the
internal wrenches.

Internal wrenches (virtual-linkage style). For a pair of grasp points p_i, p_j (unit vector
e = (p_j − p_i)/|p_j − p_i|) the squeeze s_ij = ½ (f_i − f_j)·e is positive when the effectors push
toward each other, and the twist t_ij = ½ (τ_i^g − τ_j^g)·e, with τ^g = τ_O − (p − O)×f the moment
about the grasp point, is positive when effector i turns the object about +e and j about −e.
Stacking them for consecutive pairs gives internal = E F (E: k × mN).

How E relates to the null space of G: for every x, E [x; …; x] = 0 (equal wrenches squeeze and
twist nothing: f_i − f_j = 0 and (τ_i^g − τ_j^g)·e = ((p_j − p_i)×f)·e = 0). So E Gᵀ = 0, i.e. each
row of E lies in null(G): the internal wrench is a function of the part of F that G does not see,
exactly the freedom (mN − m dimensions) that the effort minimization fills by itself. When
rank E = k (≤ mN − m), [G; E] has full row rank m + k, so F⊕ and the internal set-point s can be
requested independently. The remaining mN − m − k internal directions (for two spatial grasps:
2 of the 6, the other 4 being shears and bending moments) are left to the effort criterion.

Components the operational directions cannot represent are left out (`internal_components`): the
squeeze needs a translational direction; the twist, a moment about the grasp line, needs all three
rotational directions (in a planar [wz, vx, vy] space it is identically zero, and with forces only
it would be just a lever-arm artifact).
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np
import osqp
import scipy.linalg
import scipy.sparse

TRANSLATIONAL_ROWS = (3, 4, 5)
ROTATIONAL_ROWS = (0, 1, 2)


class AllocationStatus(enum.IntEnum):
    """Outcome of one allocation.

    EXACT: Σ F_i = F⊕ and every limit holds (to the solver's tolerance).
    SOFTENED: the limits cannot all hold with Σ F_i = F⊕; F is the closest distribution within the
        effort limits and the internal-wrench bands (see `MinimumEffortQP`).
    FAILED: the input was not finite; F is not to be used (a system holds its last output).
    INTERNAL_SOFTENED: not even the internal-wrench bands can hold within the effort limits; F is
        within the effort limits, closest to F⊕ and to the bands.
    """

    EXACT = 0
    SOFTENED = 1
    FAILED = 2
    INTERNAL_SOFTENED = 3


def grasp_map(num_effectors: int, num_directions: int) -> np.ndarray:
    """G = [I … I] (m × mN): every F_i is a wrench at O in world, so the net wrench is their sum."""
    return np.tile(np.eye(num_directions), (1, num_effectors))


def effort_weights(torque_lower: np.ndarray, torque_upper: np.ndarray) -> np.ndarray:
    """The diagonal of W: 1/τ_limit² where a joint's limit is finite (τ_limit = max |bound|), else 1."""
    limit = np.maximum(np.abs(np.asarray(torque_lower, dtype=float)), np.abs(np.asarray(torque_upper, dtype=float)))
    weights = np.ones_like(limit)
    finite = np.isfinite(limit) & (limit > 0)
    weights[finite] = 1.0 / limit[finite] ** 2
    return weights


def effort_matrices(J: np.ndarray, weights: np.ndarray, num_directions: int) -> np.ndarray:
    """H_i = J_i W J_iᵀ of every effector, shape (N, m, m); J is the stacked mN × n Jacobian.

    The diagonal blocks of `effort_matrix`; alone they are the whole of it only when no joint is
    shared by two effectors."""
    blocks = np.asarray(J, dtype=float).reshape(-1, num_directions, J.shape[1])  # (N, m, n)
    return (blocks * weights) @ blocks.transpose(0, 2, 1)


def effort_matrix(J: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """H = J W Jᵀ (mN × mN): ‖Γ‖²_W = Fᵀ H F for Γ = Jᵀ F = Σ_i J_iᵀ F_i.

    Block (i, j) is J_i W J_jᵀ, non-zero exactly where the chains of effectors i and j share a
    joint (a torso): the torque a shared joint receives is the sum of the effectors' shares, and
    its effort is counted once, on that sum."""
    J = np.asarray(J, dtype=float)
    return (J * np.asarray(weights, dtype=float)) @ J.T


def minimum_effort_wrenches(
    J: np.ndarray, weights: np.ndarray, F_plus: np.ndarray, null_space_torque: np.ndarray | None = None
) -> np.ndarray:
    """The closed-form minimum-effort split, stacked (mN).

    Minimizes the effort of the torques the joints receive, ‖Jᵀ F + Γ_N‖²_W, subject to
    G F = F⊕ (Γ_N: torques added to Jᵀ F, e.g. the null-space torques; default 0). With
    H = J W Jᵀ positive definite it is F = H⁻¹ (Gᵀ ν − J W Γ_N), ν from
    G H⁻¹ Gᵀ ν = F⊕ + G H⁻¹ J W Γ_N: for Γ_N = 0 the weighted pseudo-inverse H⁻¹Gᵀ(G H⁻¹ Gᵀ)⁻¹ F⊕.
    Where H is singular (more operational directions than the joints can produce independently),
    the minimum-norm solution of the optimality conditions [2H Gᵀ; G 0] [F; λ] = [−2 J W Γ_N; F⊕].
    """
    F_plus = np.asarray(F_plus, dtype=float)
    J = np.asarray(J, dtype=float)
    m = F_plus.shape[0]
    mN = J.shape[0]
    N = mN // m
    H = effort_matrix(J, weights)
    G = grasp_map(N, m)
    linear = None if null_space_torque is None else (J * weights) @ np.asarray(null_space_torque, dtype=float)
    try:
        # F = H⁻¹ (Gᵀ ν − J W Γ_N) with G H⁻¹ Gᵀ ν = F⊕ + G H⁻¹ J W Γ_N: one solve with H.
        right = G.T if linear is None else np.column_stack([G.T, linear])
        solved = np.linalg.solve(H, right)
        H_inv_Gt = solved[:, :m]
        rhs = F_plus if linear is None else F_plus + G @ solved[:, m]
        F = H_inv_Gt @ np.linalg.solve(G @ H_inv_Gt, rhs)
        if linear is not None:
            F -= solved[:, m]
        if np.all(np.isfinite(F)):
            return F
    except np.linalg.LinAlgError:
        pass
    # A singular H: the minimum-norm solution of the optimality conditions.
    K = np.zeros((mN + m, mN + m))
    K[:mN, :mN] = 2.0 * H
    K[:mN, mN:] = G.T
    K[mN:, :mN] = G
    rhs = np.concatenate([np.zeros(mN) if linear is None else -2.0 * linear, F_plus])
    return np.linalg.lstsq(K, rhs, rcond=None)[0][:mN]


def equal_split_wrenches(F_plus: np.ndarray, num_effectors: int) -> np.ndarray:
    """The naive split F_i = F⊕/N, stacked."""
    return np.tile(np.asarray(F_plus, dtype=float) / num_effectors, num_effectors)


def effector_torques(J: np.ndarray, F: np.ndarray, num_directions: int) -> np.ndarray:
    """Γ_i = J_iᵀ F_i of every effector, shape (N, n); the joints receive their sum Jᵀ F."""
    m = num_directions
    N = J.shape[0] // m
    return np.stack([J[i * m : (i + 1) * m].T @ F[i * m : (i + 1) * m] for i in range(N)])


def total_effort(
    J: np.ndarray, weights: np.ndarray, F: np.ndarray, num_directions: int, null_space_torque=None
) -> float:
    """‖Γ‖²_W of the torques the joints receive, Γ = Σ_i J_iᵀ F_i (+ Γ_N): a joint shared by
    several effectors counted once, on its total torque (the objective the allocation minimizes)."""
    Gamma = np.asarray(J, dtype=float).T @ np.asarray(F, dtype=float)
    if null_space_torque is not None:
        Gamma = Gamma + null_space_torque
    return float(np.sum(Gamma**2 * weights))


def internal_components(rows) -> tuple[str, ...]:
    """The internal components (per grasp pair) that operational directions `rows` can represent.

    Args:
        rows: indices into [wx, wy, wz, vx, vy, vz] of the kept operational directions.
    """
    kept = set(int(r) for r in rows)
    components = []
    if kept & set(TRANSLATIONAL_ROWS):
        components.append("squeeze")
    if kept >= set(ROTATIONAL_ROWS):
        components.append("twist")
    return tuple(components)


def consecutive_pairs(num_effectors: int) -> list[tuple[int, int]]:
    return [(i, i + 1) for i in range(num_effectors - 1)]


class InternalWrenchMap:
    """E (k × mN) for fixed effectors, directions and grasp pairs, evaluated at given grasp points.

    Precomputes the layout; `matrix` (called every tick) is scalar arithmetic on a few pairs.

    Args:
        num_effectors: N.
        rows: the m kept operational directions (indices into [wx, wy, wz, vx, vy, vz]), the same
            for every effector.
        pairs: the grasp pairs (i, j); default the consecutive pairs (0, 1), (1, 2), ...
    """

    def __init__(self, num_effectors: int, rows, pairs: list[tuple[int, int]] | None = None):
        N = int(num_effectors)
        rows = np.asarray(rows, dtype=int)
        pairs = consecutive_pairs(N) if pairs is None else [(int(i), int(j)) for i, j in pairs]
        for i, j in pairs:
            if not (0 <= i < N and 0 <= j < N and i != j):
                raise ValueError(f"internal pair {(i, j)!r} does not name two of the {N} effectors")
        self.num_effectors, self.rows, self.pairs = N, rows, pairs
        self.components = internal_components(rows)
        self.labels = [f"{c}_{i}_{j}" for i, j in pairs for c in self.components]
        self.num_internal = len(self.labels)
        m = rows.size
        self._shape = (self.num_internal, m * N)
        self._kept = rows.tolist()
        self._squeeze = self.components.index("squeeze") if "squeeze" in self.components else None
        self._twist = self.components.index("twist") if "twist" in self.components else None
        # Row p C + c of E is component c of pair p = (i, j); its entries in the blocks of i and
        # j are the kept directions (`_kept`) of two 6-vector rows over the wrenches [τ; f].

    def matrix(self, grasp_points: np.ndarray, operational_point: np.ndarray) -> np.ndarray:
        """E at grasp points p_i (N × 3, world, m) for wrenches at O (3); see the module docstring.

        It runs at every allocator tick: a few pairs of 3-vectors, in scalar arithmetic on Python
        floats (the same operations, in the same order, as the vectorized form it replaced).

        Raises:
            ValueError: two grasp points of a pair coincide (no grasp line).
        """
        if not self.num_internal:
            return np.zeros(self._shape)
        points = np.asarray(grasp_points, dtype=float).tolist()
        O0, O1, O2 = np.asarray(operational_point, dtype=float).tolist()
        m, C, kept = self.rows.size, len(self.components), self._kept
        E = [[0.0] * self._shape[1] for _ in range(self.num_internal)]
        scale = None
        for p, (i, j) in enumerate(self.pairs):
            (a0, a1, a2), (b0, b1, b2) = points[i], points[j]
            l0, l1, l2 = b0 - a0, b1 - a1, b2 - a2
            length = math.sqrt(l0 * l0 + l1 * l1 + l2 * l2)
            if scale is None:
                scale = 1e-9 * max(1.0, max(abs(v - o) for point in points for v, o in zip(point, (O0, O1, O2))))
            if length <= scale:
                raise ValueError(f"grasp points {i} and {j} coincide ({points[i]}): no grasp line")
            e0, e1, e2 = 0.5 * l0 / length, 0.5 * l1 / length, 0.5 * l2 / length
            # The 6-vector rows of component c for the wrenches [τ; f] of i (first) and j (second).
            rows = {}
            if self._squeeze is not None:
                # s = ½ (f_i − f_j)·e
                rows[self._squeeze] = ((0.0, 0.0, 0.0, e0, e1, e2), (0.0, 0.0, 0.0, -e0, -e1, -e2))
            if self._twist is not None:
                # t = ½ (τ_i^g − τ_j^g)·e,  τ^g·e = τ_O·e − f·(e × (p − O)); e × (p_j − O) =
                # e × (p_i − O) because p_j − p_i is along e, so both grasps share one lever term.
                d0, d1, d2 = a0 - O0, a1 - O1, a2 - O2
                v0, v1, v2 = e1 * d2 - e2 * d1, e2 * d0 - e0 * d2, e0 * d1 - e1 * d0
                rows[self._twist] = ((e0, e1, e2, -v0, -v1, -v2), (-e0, -e1, -e2, v0, v1, v2))
            for c, (first, second) in rows.items():
                row = E[p * C + c]
                for a, direction in enumerate(kept):
                    row[i * m + a] = first[direction]
                    row[j * m + a] = second[direction]
        return np.array(E)


def internal_wrench_matrix(
    grasp_points: np.ndarray,
    operational_point: np.ndarray,
    rows,
    *,
    pairs: list[tuple[int, int]] | None = None,
    check_rank: bool = True,
) -> tuple[np.ndarray, list[str]]:
    """E (k × mN) with internal = E F: squeeze and twist of each grasp pair.

    Args:
        grasp_points: p_i of each effector, world, metres (N × 3).
        operational_point: O, world, metres; every F_i is a wrench at O.
        rows: the m kept operational directions (indices into [wx, wy, wz, vx, vy, vz]), the same
            for every effector.
        pairs: the grasp pairs (i, j); default the consecutive pairs (0, 1), (1, 2), ...
        check_rank: raise ValueError unless rank E = k ≤ mN − m (internal components independent).

    Returns:
        (E, labels), labels like "squeeze_0_1", in E's row order (pair by pair, squeeze first).

    Raises:
        ValueError: two grasp points of a pair coincide (no grasp line), or rank E < k.
    """
    points = np.asarray(grasp_points, dtype=float)
    internal = InternalWrenchMap(points.shape[0], rows, pairs)
    E = internal.matrix(points, operational_point)
    m, N = internal.rows.size, internal.num_effectors
    if check_rank and E.shape[0]:
        singular_values = np.linalg.svd(E, compute_uv=False)
        if singular_values[-1] <= 1e-9 * max(1.0, singular_values[0]) or E.shape[0] > m * N - m:
            raise ValueError(
                f"the internal wrenches {internal.labels} are not independent at these grasp points "
                f"(singular values {np.round(singular_values, 12).tolist()})"
            )
    return E, internal.labels


@dataclasses.dataclass
class AllocationInfo:
    """What one `MinimumEffortQP.solve` did.

    Attributes:
        iterations: ADMM iterations of the problem(s) solved this call (every level tried).
        hard_status, soft_status, softer_status: OSQP's status strings of the levels EXACT,
            SOFTENED, INTERNAL_SOFTENED ("" where not run).
        polished: OSQP's polishing succeeded on the accepted problem.
        completed: OSQP stopped unconverged (max_iter) and the active-set completion of its
            iterate was accepted (verified optimal, see `active_set_solution`).
        active_set_first: the warm start's active set gave the answer, verified optimal, and
            OSQP did not run (`MinimumEffortQP`'s `active_set_first`).
        fallback: OSQP failed at every level; F is the closed form scaled into the limits.
        y: the multipliers of the accepted problem's constraints, OSQP's convention (P F + q + Aᵀ y
            = 0; y > 0 at an upper bound, < 0 at a lower one): the hard problem's rows [G; Jᵀ; E]
            (see `MinimumEffortQP.bounds`) when EXACT, the soft problems' [Jᵀ; E] otherwise.
        softening_weight: the absolute ρ used when softened, else 0.
        slack: σ (k), how far each internal wrench is outside its band, when INTERNAL_SOFTENED.
        null_space_scale: α of the null-space torque α Γ_N the joints receive (1 unless Γ_N alone
            exceeds a limit).
        residual: ‖G F − F⊕‖∞ (a property, computed when read).
    """

    iterations: int = 0
    hard_status: str = ""
    soft_status: str = ""
    softer_status: str = ""
    polished: bool = False
    completed: bool = False
    active_set_first: bool = False
    fallback: bool = False
    y: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    softening_weight: float = 0.0
    slack: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    null_space_scale: float = 1.0
    F: np.ndarray | None = dataclasses.field(default=None, repr=False)
    F_plus: np.ndarray | None = dataclasses.field(default=None, repr=False)

    @property
    def residual(self) -> float:
        if self.F is None or not np.all(np.isfinite(self.F)):
            return math.nan
        m = self.F_plus.size
        return float(np.abs(self.F.reshape(-1, m).sum(axis=0) - self.F_plus).max())


def active_set_solution(P, q, A, l, u, y, *, eps_abs: float, eps_rel: float):
    """The QP min ½ xᵀPx + qᵀx s.t. l ≤ Ax ≤ u solved on the active set that multipliers y name.

    Returns (x, multipliers), or None when that active set is not the optimal one.

    Takes the rows whose multiplier is not negligible (and every equality row, l = u) as the
    active set, solves the equality-constrained QP on it (its KKT system) and accepts the result
    only if it is optimal: primal feasible to eps_abs + eps_rel · (size of the terms), and every
    multiplier of the right sign (≥ 0 at an upper bound, ≤ 0 at a lower one, OSQP's convention
    P x + q + Aᵀ y = 0). For a convex QP these conditions are sufficient: an accepted result is
    the solution, verified. `MinimumEffortQP` applies it to an OSQP iterate that stopped at
    max_iter: near the boundary of feasibility ADMM can need more iterations to converge than its
    multipliers need to name the active set (measured: 100 iterations for a request 1 % inside the
    boundary, which took 5740 to converge).
    """
    if y is None or not np.all(np.isfinite(y)):
        return None
    size = float(np.abs(y).max()) if y.size else 0.0
    equality = l == u
    upper = equality | (y > 1e-6 * size)
    lower = ~upper & (y < -1e-6 * size)
    active = upper | lower
    b = np.where(upper, u, l)[active]
    n, n_active = P.shape[0], int(active.sum())
    if n_active > n or not np.all(np.isfinite(b)):
        return None
    A_active = A[active]
    K = np.zeros((n + n_active,) * 2)
    K[:n, :n] = P
    K[:n, n:] = A_active.T
    K[n:, :n] = A_active
    try:
        z = np.linalg.solve(K, np.concatenate([-q, b]))
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(z)):
        return None
    x = z[:n]
    multipliers = np.zeros(A.shape[0])
    multipliers[active] = z[n:]
    Ax = A @ x
    tolerance = eps_abs + eps_rel * max(float(np.abs(Ax).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
    if np.any(Ax > u + tolerance) or np.any(Ax < l - tolerance):
        return None
    sign_tolerance = 1e-9 * max(float(np.abs(multipliers).max(initial=0.0)), 1e-300)
    if np.any(multipliers[upper & ~equality] < -sign_tolerance) or np.any(multipliers[lower] > sign_tolerance):
        return None
    return x, multipliers


# OSQP outcomes whose iterate may still name the right active set.
_UNCONVERGED = (osqp.SolverStatus.OSQP_MAX_ITER_REACHED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)


class _SparsePattern:
    """A CSC matrix of fixed pattern whose values are gathered, each call, from one dense source."""

    def __init__(self, shape, rows, cols, source_index, constant_values):
        """`source_index[k] >= 0`: entry k takes source[source_index[k]]; else `constant_values[k]`."""
        rows, cols = np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)
        nnz = rows.size
        order = scipy.sparse.coo_matrix((np.arange(1, nnz + 1, dtype=float), (rows, cols)), shape=shape).tocsc()
        order.sort_indices()
        if order.nnz != nnz:
            raise RuntimeError("duplicate entries in a sparsity pattern")
        permutation = order.data.astype(int) - 1  # CSC position -> entry
        self.shape = shape
        self.indices, self.indptr = order.indices.copy(), order.indptr.copy()
        source_index = np.asarray(source_index, dtype=int)[permutation]
        self._constant = np.asarray(constant_values, dtype=float)[permutation]
        self.varying = np.flatnonzero(source_index >= 0)  # CSC positions whose values change
        self.gather = source_index[self.varying]

    def matrix(self, source: np.ndarray) -> scipy.sparse.csc_matrix:
        data = self._constant.copy()
        data[self.varying] = source[self.gather]
        return scipy.sparse.csc_matrix((data, self.indices, self.indptr), shape=self.shape)

    def values(self, source: np.ndarray) -> np.ndarray:
        """The changing values, in CSC order of `varying` (for OSQP's update with an index map)."""
        return source[self.gather]


class MinimumEffortQP:
    """The minimum-effort allocation with limits, as OSQP problems set up once.

    Hard problem (variables F, mN), with Γ_N the torques added to Jᵀ F (the null-space torques
    of eq. 9, 10, 13; default 0) and Γ = Jᵀ F + Γ_N what the joints receive:

        minimize ‖Jᵀ F + Γ_N‖²_W = ½ Fᵀ P F + qᵀ F + const,  P = 2 J W Jᵀ,  q = 2 J W Γ_N
        subject to  G F = F⊕                                   (m equality rows)
                    τ_min ≤ Jᵀ F + Γ_N ≤ τ_max                 (one row per joint with a finite limit)
                    s − δ ≤ E F ≤ s + δ                        (k internal rows, when bounded)

    Jᵀ F = Σ_i J_iᵀ F_i, so a joint shared by several effectors (a torso) is bounded, and its
    effort counted, on its total torque: P has the cross blocks 2 J_i W J_jᵀ of effectors whose
    chains share joints (for disjoint chains it is 2 blockdiag(J_i W J_iᵀ)).

    When the hard problem is primal infeasible (or OSQP fails), the levels below are tried in
    order; the effort limits stay hard in every one:

    1. SOFTENED, F⊕ gives way: minimize ½ FᵀPF + qᵀF + ½ ρ ‖G F − F⊕‖² subject to the torque
       and internal rows, with ρ = softening_weight · max diag(P) at that tick, so that the
       residual outweighs the effort by that factor whatever the units ("the closest
       distribution within the limits").
    2. INTERNAL_SOFTENED, the internal-wrench bands give way too (only when there are internal
       rows: the torque limits and the bands can conflict when F⊕ is far beyond reach): slack
       variables σ (k) turn the internal rows into s − δ ≤ E F + σ ≤ s + δ and add
       ½ ρ_σ ‖σ‖² to the objective, ρ_σ = internal_softening_weight · max diag(P) (≫ ρ: the bands
       give way after F⊕ does). It is feasible whenever Γ_N is within the limits (F = 0, σ = the
       band's offset), which `solve` ensures by scaling Γ_N down (`info.null_space_scale`).
    3. If OSQP fails even there, the closed-form split scaled into the limits,
       F = α F_min (α ∈ [0, 1], the largest that keeps every limit): always finite and within
       the limits (status of level 2, or 1 without internal rows; `info.fallback`).

    So every call returns a finite split within the effort limits (FAILED only for non-finite
    input); the next feasible tick is EXACT again. OSQP sees each problem scaled (objective
    divided by max diag(P), variables scaled to a unit diagonal of P, see `_sources`); F and the
    multipliers `info.y` are returned in the problem's own units.

    Sparsity: the pattern is fixed at construction with a dense block wherever a value may be
    non-zero: P's diagonal m×m blocks (upper triangle) and its off-diagonal blocks (i, j) of
    effectors whose chains share a joint (the soft problems add the diagonals of the remaining
    off-diagonal blocks, from ρ GᵀG, and unit entries for the slacks); in A, G's identity blocks,
    for each constrained joint j and each effector i whose chain contains j a dense 1×m block
    (the entries J_i[:, j]), dense E rows and the slacks' constant entries. Each call gathers the
    values from J, E and the scaling through index maps precomputed into the CSC data arrays and
    passes them to `OSQP.update(Px=, Px_idx=, Ax=, Ax_idx=, q=, l=, u=)`: no setup after the
    first call.

    Warm start: OSQP starts each solve from the previous iterate. An infeasible solve leaves an
    iterate that diverged along the infeasibility certificate, so after one the next hard solve is
    re-seeded with the last EXACT solution (primal and dual), or with the closed form if there was
    none; the first soft (softer) tick of an episode starts from F = 0. A caller that keeps the
    warm starts elsewhere (a Drake Context) passes them to `solve`.

    Unconverged solves: near the boundary of feasibility ADMM can stop at max_iter; its iterate's
    multipliers then usually name the active set already, and `active_set_solution` solves the
    problem on that active set and accepts the result only if it satisfies the KKT conditions
    (`info.completed`). Otherwise that level counts as failed and the next one runs.

    Args:
        effector_joints: for each effector, the velocity indices of the joints that move its frame.
        weights: the diagonal of W (n), positive.
        torque_lower, torque_upper: joint torque limits (n); ±inf where a joint has none.
        num_directions: m.
        num_internal: k internal rows, 0 for no internal bound.
        eps_abs, eps_rel, eps_prim_inf, max_iter, polish: OSQP settings (see the allocator's
            configuration).
        active_set_first: with a `warm_start`, first solve the hard problem on the active set its
            multipliers name (`active_set_solution`: the KKT system in closed form, accepted only
            if it satisfies the KKT conditions of the whole QP, which makes it the QP's unique
            optimum); OSQP runs only when it is not (`info.active_set_first` says which answered).
        active_set_solver: a function with `active_set_solution`'s signature and results to use in
            its place (the compiled one, `compiled_kernel.load_active_set_solver().solve`);
            None: `active_set_solution`.
        exact_allocation: with `active_set_first`, a factory of the whole hard-level active-set
            path in one call (`compiled_kernel.load_active_set_solver().exact_allocation`: the
            scaled problem, its solve and the unscaling, compiled); None: that path in numpy
            around `active_set_solver`. Both give the same answer to round-off.
        check_termination: OSQP checks convergence every this many iterations (OSQP's default is
            25; a warm-started tick here converges in 20 to 50, so 5 saves up to 20 iterations).
        softening_weight: ρ relative to max diag(P).
        internal_softening_weight: ρ_σ relative to max diag(P).
    """

    def __init__(
        self,
        *,
        effector_joints,
        weights,
        torque_lower,
        torque_upper,
        num_directions: int,
        num_internal: int = 0,
        eps_abs: float = 1e-6,
        eps_rel: float = 1e-6,
        eps_prim_inf: float = 1e-4,
        max_iter: int = 4000,
        polish: bool = True,
        active_set_first: bool = False,
        active_set_solver=None,
        exact_allocation=None,
        check_termination: int = 5,
        softening_weight: float = 1e4,
        internal_softening_weight: float = 1e6,
    ):
        self.m = m = int(num_directions)
        self.N = N = len(effector_joints)
        weights = np.asarray(weights, dtype=float)
        self.n = n = weights.size
        if N < 1 or m < 1:
            raise ValueError(f"MinimumEffortQP needs at least one effector and one direction (N={N}, m={m})")
        if not (np.all(np.isfinite(weights)) and np.all(weights > 0)):
            raise ValueError(f"joint weights {weights.tolist()} must be finite and positive")
        for name, value in (
            ("softening_weight", softening_weight),
            ("internal_softening_weight", internal_softening_weight),
        ):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r} must be positive")
        lower = np.asarray(torque_lower, dtype=float)
        upper = np.asarray(torque_upper, dtype=float)
        if lower.shape != (n,) or upper.shape != (n,) or np.any(lower > upper):
            raise ValueError("torque limits must be n values each with lower <= upper")
        if np.any(lower > 0) or np.any(upper < 0):
            raise ValueError("torque limits must contain zero (the soft problems need F = 0 feasible)")
        self.k = k = int(num_internal)
        self._two_weights = 2.0 * weights
        self._weights = weights
        self._lower_all, self._upper_all = lower, upper
        self._softening_weight = float(softening_weight)
        self._slack_scale = 1.0 / math.sqrt(float(internal_softening_weight))  # σ = slack_scale · σ̃
        self._scale_variables = True
        self._A_source = np.zeros(m * N * n + k * m * N + m * N)  # [J D, E D, D], reused
        self._A_source_J = self._A_source[: m * N * n].reshape(m * N, n)
        self._A_source_E = self._A_source[m * N * n : m * N * n + k * m * N].reshape(k, m * N)
        self._A_source_D = self._A_source[m * N * n + k * m * N :]

        joints_of = [np.unique(np.asarray(j, dtype=int)) for j in effector_joints]
        on_chain = np.zeros((n, N), dtype=bool)
        for i, joints in enumerate(joints_of):
            if joints.size and (joints.min() < 0 or joints.max() >= n):
                raise ValueError(f"effector {i}: joint indices {joints.tolist()} out of range for n={n}")
            on_chain[joints, i] = True
        # J entries outside every chain must be zero: they have no place in the pattern.
        self._outside = np.flatnonzero(np.repeat(~on_chain.T, m, axis=0))  # flat indices into J (mN × n)
        # Effectors i, j whose chains share a joint: P's block (i, j) is not zero.
        self.shared = (on_chain.T.astype(int) @ on_chain.astype(int)) > 0
        constrained = (np.isfinite(lower) | np.isfinite(upper)) & on_chain.any(axis=1)
        self.torque_rows = np.flatnonzero(constrained)
        nt = self.torque_rows.size
        self._mN = mN = m * N
        # Value sources (`_sources`): P from the scaled mN × mN 2 J W Jᵀ (+ ρ GᵀG), A from [J D, E D, D].
        # P pattern: the upper triangle of the diagonal blocks and of the blocks of sharing effectors.
        P_mask = np.kron(self.shared, np.ones((m, m), dtype=bool))
        P_rows, P_cols = np.nonzero(np.triu(P_mask))
        P_source = P_rows * mN + P_cols
        self._P = _SparsePattern((mN, mN), P_rows, P_cols, P_source, np.zeros(P_rows.size))
        self._P_mask = P_mask.astype(float)
        # The soft problems add ρ GᵀG: the diagonals of every off-diagonal block, from the same source.
        GtG = grasp_map(N, m).T @ grasp_map(N, m)
        soft_mask = P_mask | (GtG != 0)
        Ps_rows, Ps_cols = np.nonzero(np.triu(soft_mask))
        self._P_soft = _SparsePattern((mN, mN), Ps_rows, Ps_cols, Ps_rows * mN + Ps_cols, np.zeros(Ps_rows.size))
        self._GtG = GtG

        def inequality_entries(row_offset):
            rows, cols, source = [], [], []
            for t, j in enumerate(self.torque_rows):
                for i in np.flatnonzero(on_chain[j]):
                    c = i * m + np.arange(m)
                    rows.append(np.full(m, row_offset + t))
                    cols.append(c)
                    source.append(c * n + j)  # (Jᵀ)[j, c] = J[c, j]
            for r in range(k):
                rows.append(np.full(mN, row_offset + nt + r))
                cols.append(np.arange(mN))
                source.append(mN * n + r * mN + np.arange(mN))  # E[r, c]
            if not rows:
                return [np.zeros(0, dtype=int)] * 3
            return [np.concatenate(v) for v in (rows, cols, source)]

        # G's entries are the variable scaling D (G D), the last mN values of A's source.
        G_rows = np.tile(np.arange(m), N)
        G_cols = np.arange(mN)
        rows, cols, source = inequality_entries(m)
        self._A = _SparsePattern(
            (m + nt + k, mN),
            np.concatenate([G_rows, rows]),
            np.concatenate([G_cols, cols]),
            np.concatenate([mN * n + k * mN + G_cols, source]),
            np.zeros(mN + rows.size),
        )
        rows, cols, source = inequality_entries(0)
        self.has_soft = nt + k > 0
        if self.has_soft:
            self._A_soft = _SparsePattern((nt + k, mN), rows, cols, source, np.zeros(rows.size))
        if k:
            # The softer problem: variables [F̃; σ̃], P̃ = blockdiag(P̃_soft, I), A = [Ã_soft, [0; s_σ I]].
            slack = mN + np.arange(k)
            self._P_softer = _SparsePattern(
                (mN + k, mN + k),
                np.concatenate([Ps_rows, slack]),
                np.concatenate([Ps_cols, slack]),
                np.concatenate([Ps_rows * mN + Ps_cols, np.full(k, -1)]),
                np.concatenate([np.zeros(Ps_rows.size), np.ones(k)]),
            )
            self._A_softer = _SparsePattern(
                (nt + k, mN + k),
                np.concatenate([rows, nt + np.arange(k)]),
                np.concatenate([cols, slack]),
                np.concatenate([source, np.full(k, -1)]),
                np.concatenate([np.zeros(rows.size), np.full(k, self._slack_scale)]),
            )
        self._torque_lower = lower[self.torque_rows]
        self._torque_upper = upper[self.torque_rows]
        self.num_constraints = m + nt + k
        self._l = np.concatenate([np.zeros(m), self._torque_lower, np.full(k, -np.inf)])
        self._u = np.concatenate([np.zeros(m), self._torque_upper, np.full(k, np.inf)])
        self._l_work, self._u_work = self._l.copy(), self._u.copy()
        self._settings = dict(
            eps_abs=float(eps_abs),
            eps_rel=float(eps_rel),
            eps_prim_inf=float(eps_prim_inf),
            max_iter=int(max_iter),
            polishing=bool(polish),
            check_termination=int(check_termination),
            verbose=False,
        )
        self._active_set_first = bool(active_set_first)
        self._G_dense = np.tile(np.eye(m), (1, N))
        self._P_dense = np.zeros((m * N, m * N))
        self._A_dense = np.zeros((m + self.torque_rows.size + k, m * N))
        self._active_set_solver = active_set_solution if active_set_solver is None else active_set_solver
        self._exact = None
        if exact_allocation is not None and self._active_set_first:
            self._exact = exact_allocation(
                n=n, m=m, N=N, k=k, two_weights=self._two_weights, mask=self._P_mask, G=self._G_dense,
                torque_rows=self.torque_rows, eps_abs=eps_abs, eps_rel=eps_rel,
            )  # fmt: skip
        self._hard = None
        self._soft = None
        self._softer = None
        self._last_exact = None  # (x, y) of the last EXACT solve
        self._hard_spoiled = False
        self._soft_fresh = True
        self._softer_fresh = True
        self._zero_torque = np.zeros(n)

    # ----------------------------------------------------------------------------------------
    def _sources(self, J, E):
        """The scaled problem's values: (P̃ source, c, D, Ã source).

        The objective is divided by c = max diag(P), and the variables are scaled, F = D F̃ with
        D = diag(P/c)^(-1/2), so that P̃ = D P D / c has a unit diagonal and Ã = A D. Neither
        changes the minimizer, the feasible set, the multipliers (up to the factor c) or the
        primal residuals OSQP tests (A F is unchanged). Measured on the two-PUMA problem: without
        the objective normalization, polishing (regularized by δ = 1e-6) leaves a 1e-7 relative error
        for W = diag(1/τ_max²); without the variable scaling, a cold solve near the boundary of
        feasibility takes 1.5 to 2 times more iterations (OSQP's own Ruiz equilibration does not
        make diag(P) uniform). Warm ticks take the same number either way.
        """
        H2, c, D = self._objective(J)
        return H2, c, D, self._fill_A_source(J, E, D)

    def _objective(self, J):
        """(P̃, c, D) of `_sources`, without Ã (the active-set path needs only its dense form)."""
        H2 = (J * self._two_weights) @ J.T
        diagonal = H2.diagonal()
        c = float(diagonal.max())
        if not (c > 0 and math.isfinite(c)):
            c = 1.0
        if self._scale_variables:
            # P̃_ij = P_ij D_i D_j / c = P_ij s_i s_j with s = diag(P)^(-1/2), D = √c s.
            s = 1.0 / np.sqrt(np.maximum(diagonal, 1e-12 * c))
            H2 *= s[:, None] * s
            D = s * math.sqrt(c)
        else:
            H2 *= 1.0 / c
            D = np.ones(self._mN)
        return H2, c, D

    def _fill_A_source(self, J, E, D):
        """Ã's value source [J D, E D, D] of `_sources`, in its reused buffer."""
        np.multiply(J, D[:, None], out=self._A_source_J)
        if self.k:
            np.multiply(E, D, out=self._A_source_E)
        self._A_source_D[:] = D
        return self._A_source

    def _soft_P_source(self, H2, D):
        return (H2 + self._softening_weight * (D[:, None] * self._GtG * D)).ravel()

    def setup(self, J: np.ndarray, E: np.ndarray | None = None) -> None:
        """Sets the OSQP problems up with the pattern (values from J, E). Called by the first solve."""
        J, E = self._check(J, E)
        H2, _, D, A_source = self._sources(J, E)
        self._hard = osqp.OSQP()
        self._hard.setup(
            self._P.matrix(H2.ravel()),
            np.zeros(self._mN),
            self._A.matrix(A_source),
            self._l,
            self._u,
            **self._settings,
        )
        if self.has_soft:
            self._soft = osqp.OSQP()
            soft_P = self._soft_P_source(H2, D)
            self._soft.setup(
                self._P_soft.matrix(soft_P),
                np.zeros(self._mN),
                self._A_soft.matrix(A_source),
                self._l[self.m :],
                self._u[self.m :],
                **self._settings,
            )
        if self.k:
            self._softer = osqp.OSQP()
            self._softer.setup(
                self._P_softer.matrix(soft_P),
                np.zeros(self._mN + self.k),
                self._A_softer.matrix(A_source),
                self._l[self.m :],
                self._u[self.m :],
                **self._settings,
            )

    def _check(self, J, E):
        J = np.ascontiguousarray(J, dtype=float)
        if J.shape != (self._mN, self.n):
            raise ValueError(f"J has shape {J.shape}; expected {(self._mN, self.n)}")
        if J.ravel()[self._outside].any():
            raise ValueError("J has non-zero entries for joints outside the effectors' chains")
        if self.k:
            if E is None:
                raise ValueError(f"E is required: the problem has {self.k} internal rows")
            E = np.ascontiguousarray(E, dtype=float)
            if E.shape != (self.k, self._mN):
                raise ValueError(f"E has shape {E.shape}; expected {(self.k, self._mN)}")
        return J, E

    def null_space_within_limits(self, null_space_torque) -> tuple[np.ndarray, float]:
        """(α Γ_N, α): Γ_N scaled by the largest α ∈ [0, 1] that keeps every joint within its
        limits, so that F = 0 keeps them (every soft problem stays feasible). α = 1 unless Γ_N
        alone exceeds a limit; scaling (rather than clipping) keeps Γ_N in the null space."""
        if null_space_torque is None:
            return self._zero_torque, 1.0
        Gamma_N = np.asarray(null_space_torque, dtype=float)
        if Gamma_N.shape != (self.n,):
            raise ValueError(f"null_space_torque has shape {Gamma_N.shape}; expected {(self.n,)}")
        if ((Gamma_N <= self._upper_all) & (Gamma_N >= self._lower_all)).all():
            return Gamma_N, 1.0  # within every limit: α = 1 (the common case, without the divisions)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(
                Gamma_N > self._upper_all,
                self._upper_all / Gamma_N,
                np.where(Gamma_N < self._lower_all, self._lower_all / Gamma_N, 1.0),
            )
        alpha = float(np.clip(ratio.min(initial=1.0), 0.0, 1.0))
        return (Gamma_N * alpha if alpha < 1.0 else Gamma_N), alpha

    def bounds(
        self, F_plus, internal_lower=None, internal_upper=None, null_space_torque=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(l, u) of the hard problem's rows [G; Jᵀ (torque_rows); E] (the torque rows bound Jᵀ F,
        i.e. τ − Γ_N with Γ_N as `null_space_within_limits` scales it)."""
        Gamma_N, _ = self.null_space_within_limits(null_space_torque)
        l, u = self._fill_bounds(F_plus, internal_lower, internal_upper, Gamma_N)
        return l.copy(), u.copy()

    def _fill_bounds(self, F_plus, internal_lower, internal_upper, Gamma_N):
        l, u = self._l_work, self._u_work
        m, nt = self.m, self.torque_rows.size
        l[:m] = F_plus
        u[:m] = F_plus
        Gamma_rows = Gamma_N[self.torque_rows]
        np.subtract(self._torque_lower, Gamma_rows, out=l[m : m + nt])
        np.subtract(self._torque_upper, Gamma_rows, out=u[m : m + nt])
        if self.k:
            l[m + nt :] = -np.inf if internal_lower is None else internal_lower
            u[m + nt :] = np.inf if internal_upper is None else internal_upper
        return l, u

    def _dense_problem(self, H2, D, J, E, level: AllocationStatus):
        """The scaled problem of a level as dense arrays (P̃, Ã) for the active-set completion.

        The hard level's arrays are written into buffers reused from tick to tick (the caller
        reads them before the next call)."""
        mN, k = self._mN, self.k
        if level == AllocationStatus.EXACT:
            P, A = self._P_dense, self._A_dense
            np.multiply(H2, self._P_mask, out=P)
            m, nt = self.m, self.torque_rows.size
            np.multiply(self._G_dense, D, out=A[:m])
            np.multiply(J.T[self.torque_rows], D, out=A[m : m + nt])
            if k:
                np.multiply(E, D, out=A[m + nt :])
            return P, A
        P = H2 * self._P_mask
        blocks = [self._G_dense * D] if level == AllocationStatus.EXACT else []
        blocks.append(J[:, self.torque_rows].T * D)
        if k:
            blocks.append(E * D)
        A = np.vstack(blocks) if blocks else np.zeros((0, mN))
        if level != AllocationStatus.EXACT:
            P = P + self._softening_weight * (D[:, None] * self._GtG * D)
        if level == AllocationStatus.INTERNAL_SOFTENED:
            P = scipy.linalg.block_diag(P, np.eye(k))
            slack = np.zeros((A.shape[0], k))
            slack[-k:] = self._slack_scale * np.eye(k)
            A = np.hstack([A, slack])
        return P, A

    def _complete(self, P, q, A, l, u, y):
        settings = self._settings
        return self._active_set_solver(P, q, A, l, u, y, eps_abs=settings["eps_abs"], eps_rel=settings["eps_rel"])

    def _run(self, solver, level, H2, D, J, E, q, l, u, info):
        """Solves one level; (x, y) of the scaled problem, or None."""
        result = solver.solve(raise_error=False)
        info.iterations += int(result.info.iter)
        if level == AllocationStatus.EXACT:
            info.hard_status = result.info.status
        elif level == AllocationStatus.SOFTENED:
            info.soft_status = result.info.status
        else:
            info.softer_status = result.info.status
        solution = None
        if result.info.status_val == osqp.SolverStatus.OSQP_SOLVED:
            solution = (result.x, result.y)
            info.polished = result.info.status_polish == 1
        elif result.info.status_val in _UNCONVERGED:
            P, A = self._dense_problem(H2, D, J, E, level)
            solution = self._complete(P, q, A, l, u, result.y)
            info.completed = solution is not None
            if solution is not None:
                solver.warm_start(x=solution[0], y=solution[1])  # the next tick starts from the solution
        if solution is not None and math.isfinite(solution[0].sum()) and math.isfinite(solution[1].sum()):
            return solution
        return None

    def solve(
        self,
        *,
        J: np.ndarray,
        F_plus: np.ndarray,
        E: np.ndarray | None = None,
        internal_lower: np.ndarray | None = None,
        internal_upper: np.ndarray | None = None,
        null_space_torque: np.ndarray | None = None,
        warm_start: tuple[np.ndarray, np.ndarray] | None = None,
        soft_warm_start: tuple[np.ndarray, np.ndarray] | None = None,
        softer_warm_start: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, AllocationStatus, AllocationInfo]:
        """One allocation. Returns (F (mN), status, info); Γ = Jᵀ F + info.null_space_scale · Γ_N.

        Args:
            J: the stacked Jacobian (mN × n), every effector's frame at O.
            F_plus: F⊕ (m).
            E: the internal wrench matrix (k × mN), when the problem has internal rows.
            internal_lower, internal_upper: s − δ and s + δ (k).
            null_space_torque: Γ_N (n), torques the joints receive besides Jᵀ F; default 0.
            warm_start: (x, y) to start the hard problem from, y in the units of `info.y`; default
                OSQP's previous iterate (re-seeded after an infeasible solve, see the class
                docstring).
            soft_warm_start, softer_warm_start: (x, y) to start levels 1 and 2 from, if they run
                (x of level 2 is [F; σ]); default the previous solution of that level within its
                episode, else zero.
        """
        J, E = self._check(J, E)
        F_plus = np.asarray(F_plus, dtype=float)
        if self._hard is None:
            self.setup(J, E)
        Gamma_N, alpha = self.null_space_within_limits(null_space_torque)
        l, u = self._fill_bounds(F_plus, internal_lower, internal_upper, Gamma_N)
        info = AllocationInfo(F_plus=F_plus, null_space_scale=alpha)
        if self._exact is not None and warm_start is not None:
            # The path below in one compiled call: the scaled problem, its solve, the unscaling.
            solution = self._exact(J, E, Gamma_N, l, u, warm_start[1])
            if solution is not None:
                F, info.y = solution
                info.F = F
                info.active_set_first = True
                self._last_exact = (F.copy(), info.y.copy())
                self._soft_fresh = self._softer_fresh = True
                self._hard_spoiled = False
                return F, AllocationStatus.EXACT, info
        H2, c, D = self._objective(J)
        q = D * (J @ (self._two_weights * Gamma_N)) / c  # 2 J W Γ_N, scaled
        if self._exact is None and self._active_set_first and warm_start is not None:
            # Last tick's active set, solved in closed form and verified against the whole QP's
            # KKT conditions: where it holds, it is the optimum OSQP would polish to.
            P, A = self._dense_problem(H2, D, J, E, AllocationStatus.EXACT)
            solution = self._complete(P, q, A, l, u, np.asarray(warm_start[1], dtype=float) / c)
            if solution is not None and math.isfinite(solution[0].sum() + solution[1].sum()):
                F = D * solution[0]
                info.y = c * solution[1]
                info.F = F
                info.active_set_first = True
                self._last_exact = (F.copy(), info.y.copy())
                self._soft_fresh = self._softer_fresh = True
                self._hard_spoiled = False
                return F, AllocationStatus.EXACT, info
        A_source = self._fill_A_source(J, E, D)
        hard = self._hard
        hard.update(
            Px=self._P.values(H2.ravel()),
            Px_idx=self._P.varying,
            Ax=self._A.values(A_source),
            Ax_idx=self._A.varying,
            q=q,
            l=l,
            u=u,
        )
        if warm_start is None and self._hard_spoiled:
            if self._last_exact is not None:
                warm_start = self._last_exact
            else:
                warm_start = (
                    minimum_effort_wrenches(J, self._weights, F_plus, Gamma_N),
                    np.zeros(self.num_constraints),
                )
        if warm_start is not None:
            hard.warm_start(x=warm_start[0] / D, y=np.asarray(warm_start[1]) / c)
        self._hard_spoiled = False
        solution = self._run(hard, AllocationStatus.EXACT, H2, D, J, E, q, l, u, info)
        if solution is not None:
            F = D * solution[0]
            info.y = c * solution[1]
            info.F = F
            self._last_exact = (F.copy(), info.y.copy())
            self._soft_fresh = self._softer_fresh = True
            return F, AllocationStatus.EXACT, info
        # Infeasible or failed: the hard iterate is no start for the next tick.
        self._hard_spoiled = True
        info.completed = False
        mN, m = self._mN, self.m
        l_soft, u_soft = l[m:], u[m:]
        q_soft = q - self._softening_weight * D * np.tile(F_plus, self.N)
        soft_P = self._soft_P_source(H2, D)
        if self.has_soft:
            soft = self._soft
            soft.update(
                Px=self._P_soft.values(soft_P),
                Px_idx=self._P_soft.varying,
                Ax=self._A_soft.values(A_source),
                Ax_idx=self._A_soft.varying,
                q=q_soft,
                l=l_soft,
                u=u_soft,
            )
            if soft_warm_start is None and self._soft_fresh:
                # First soft tick of an episode: start from F = 0, y = 0 (inside every torque limit),
                # never from an old episode. (Measured: starting from the last exact split with y = 0
                # instead made the soft problem hit max_iter on near-infeasible ticks.)
                soft_warm_start = (np.zeros(mN), np.zeros(self.num_constraints - m))
            if soft_warm_start is not None:
                soft.warm_start(x=soft_warm_start[0] / D, y=np.asarray(soft_warm_start[1]) / c)
            info.softening_weight = self._softening_weight * c
            solution = self._run(soft, AllocationStatus.SOFTENED, H2, D, J, E, q_soft, l_soft, u_soft, info)
            if solution is not None:
                F = D * solution[0]
                info.y = c * solution[1]
                info.F = F
                self._soft_fresh = False
                self._softer_fresh = True
                return F, AllocationStatus.SOFTENED, info
            self._soft_fresh = True
        if self.k:
            softer = self._softer
            q_softer = np.concatenate([q_soft, np.zeros(self.k)])
            softer.update(
                Px=self._P_softer.values(soft_P),
                Px_idx=self._P_softer.varying,
                Ax=self._A_softer.values(A_source),
                Ax_idx=self._A_softer.varying,
                q=q_softer,
                l=l_soft,
                u=u_soft,
            )
            if softer_warm_start is None and self._softer_fresh:
                softer_warm_start = (np.zeros(mN + self.k), np.zeros(self.num_constraints - m))
            if softer_warm_start is not None:
                x0 = np.asarray(softer_warm_start[0], dtype=float)
                softer.warm_start(
                    x=np.concatenate([x0[:mN] / D, x0[mN:] / self._slack_scale]),
                    y=np.asarray(softer_warm_start[1]) / c,
                )
            info.softening_weight = self._softening_weight * c
            solution = self._run(
                softer, AllocationStatus.INTERNAL_SOFTENED, H2, D, J, E, q_softer, l_soft, u_soft, info
            )
            if solution is not None:
                F = D * solution[0][:mN]
                info.slack = self._slack_scale * solution[0][mN:]
                info.y = c * solution[1]
                info.F = F
                self._softer_fresh = False
                return F, AllocationStatus.INTERNAL_SOFTENED, info
            self._softer_fresh = True
        # OSQP failed at every level: the closed-form split scaled into the limits.
        F = self.scaled_into_limits(J, minimum_effort_wrenches(J, self._weights, F_plus, Gamma_N), Gamma_N)
        info.fallback = True
        info.F = F
        info.y = np.zeros(0)
        return F, (AllocationStatus.INTERNAL_SOFTENED if self.k else AllocationStatus.SOFTENED), info

    def scaled_into_limits(self, J, F, Gamma_N) -> np.ndarray:
        """α F with the largest α ∈ [0, 1] such that α Jᵀ F + Γ_N keeps every limit (Γ_N within
        them); zero where F is not finite."""
        F = np.asarray(F, dtype=float)
        if not np.all(np.isfinite(F)):
            return np.zeros(self._mN)
        Gamma = J.T @ F
        with np.errstate(divide="ignore", invalid="ignore"):
            room_up = np.where(Gamma > 0, (self._upper_all - Gamma_N) / Gamma, np.inf)
            room_down = np.where(Gamma < 0, (self._lower_all - Gamma_N) / Gamma, np.inf)
        alpha = float(np.clip(min(room_up.min(initial=1.0), room_down.min(initial=1.0), 1.0), 0.0, 1.0))
        return alpha * F
