"""The operational-space model as plain functions on numpy arrays.

Everything here follows Khatib (1988), "Dynamic control of multi-structure robot systems at the
manipulation object level" (the equation numbers in comments refer to it), with the joint-space
model written the way Drake writes it:

    A(q) v̇ + b(q, v) = τ_g(q) + Γ          (Drake: M v̇ + C(q, v) v = τ_g + τ)

so the paper's gravity vector is g(q) = -τ_g(q). Operational velocities are stacked spatial
velocities in Drake's order, rotational part first: ẋ = [ω_WE; v_WE] expressed in the world frame,
restricted to the task's chosen directions (rows of J).

Singularities. Λ⁻¹ = J A⁻¹ Jᵀ loses rank at a kinematic singularity, and its rows mix units:
1/kg for forces, 1/(kg·m²) for moments. Before any threshold is applied, every rotational row of J
is multiplied by a characteristic length L of the arm (`row_scale`), so that the scaled
Λ_s⁻¹ = D J A⁻¹ Jᵀ D (D = diag(L for [ω] rows, 1 for [v] rows)) is in 1/kg throughout: a rotation
by θ counts as a displacement L θ. `bounded_inverse` inverts Λ_s⁻¹ through its eigen-decomposition
Λ_s⁻¹ = U diag(σ) Uᵀ with

    f(σ) = 1/σ          for σ ≥ ε
    f(σ) = σ/ε²         for σ < ε          (damped least squares with variable damping
                                            λ² = ε² - σ², which joins 1/σ continuously at ε)

and Λ = D Λ_s D. ε = 1/M_max, with M_max an effective mass in kg: the result is exact wherever no
direction of the scaled operational space has an effective mass above M_max (every σ ≥ ε), and
only within that neighbourhood of a singularity is any eigenvalue of Λ_s clipped (to at most
M_max); at an exactly singular configuration the outputs are finite, and the singular direction
gets no inertia, hence no force. The same physics in other length units (lengths × s, inertias ×
s², L × s) gives the same Λ_s, so the bound acts at the same configurations.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

# Drake's ordering of the six spatial directions (rotational part first).
SPATIAL_DIRECTIONS = ("wx", "wy", "wz", "vx", "vy", "vz")


def direction_indices(directions) -> np.ndarray:
    """Row indices into a 6-row spatial quantity for the named directions.

    Raises:
        ValueError: a name that is not one of SPATIAL_DIRECTIONS, or a repeated name.
    """
    indices = []
    for name in directions:
        if name not in SPATIAL_DIRECTIONS:
            raise ValueError(f"direction={name!r} is not one of {', '.join(SPATIAL_DIRECTIONS)}")
        index = SPATIAL_DIRECTIONS.index(name)
        if index in indices:
            raise ValueError(f"direction={name!r} is listed twice in {list(directions)}")
        indices.append(index)
    if not indices:
        raise ValueError("directions=[] names no operational direction")
    return np.array(indices, dtype=int)


def bounded_inverse(matrix: np.ndarray, epsilon: float) -> np.ndarray:
    """Inverse of a symmetric positive semi-definite matrix whose eigenvalues are bounded by 1/ε.

    See the module docstring: exact where every eigenvalue is at least ε, a continuous damped
    inverse below. Finite for any finite input, including a singular one. ε has the units of the
    matrix's eigenvalues: pass a matrix in one unit (the scaled Λ_s⁻¹, 1/kg), not a mixed one.
    """
    return _bounded_inverse_and_min_eigenvalue(matrix, epsilon)[0]


def _bounded_inverse_and_min_eigenvalue(matrix: np.ndarray, epsilon: float) -> tuple[np.ndarray, float]:
    sigma, U = np.linalg.eigh(0.5 * (matrix + matrix.T))
    sigma_min = float(sigma[0])
    sigma = np.maximum(sigma, 0.0)
    inverse_sigma = np.where(sigma >= epsilon, 1.0 / np.maximum(sigma, epsilon), sigma / epsilon**2)
    return (U * inverse_sigma) @ U.T, sigma_min


def inverse_mass_matrix(A: np.ndarray) -> np.ndarray:
    """A⁻¹, symmetrized (A is symmetric positive definite)."""
    A_inv = np.linalg.inv(A)
    return 0.5 * (A_inv + A_inv.T)


def kinetic_energy_matrix(J: np.ndarray, A_inv: np.ndarray, *, epsilon: float) -> np.ndarray:
    """Λ = [J A⁻¹ Jᵀ]⁻¹, eq. (7); for a square, non-singular J this equals eq. (2) J⁻ᵀ A J⁻¹."""
    return bounded_inverse(J @ A_inv @ J.T, epsilon)


def dynamically_consistent_inverse(J: np.ndarray, A_inv: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """J̄ = A⁻¹ Jᵀ Λ, eq. (8): the generalized inverse of J that minimizes kinetic energy."""
    return A_inv @ J.T @ Lambda


def null_space_projector(J: np.ndarray, Jbar: np.ndarray) -> np.ndarray:
    """N_T = I − Jᵀ J̄ᵀ, the projector of eq. (9) acting on joint torques.

    Torques N_T Γ₀ produce no operational acceleration: J A⁻¹ N_T Γ₀ = 0.
    """
    return np.eye(J.shape[1]) - J.T @ Jbar.T


def operational_gravity(Jbar: np.ndarray, g: np.ndarray) -> np.ndarray:
    """p = J̄ᵀ g, the gravity term of eq. (1), with g the paper's joint gravity vector (−τ_g)."""
    return Jbar.T @ g


def operational_bias(Jbar: np.ndarray, Lambda: np.ndarray, b: np.ndarray, Jdot_v: np.ndarray) -> np.ndarray:
    """μ = J̄ᵀ b − Λ J̇ v: the centrifugal and Coriolis term Π(x)[ẋẋ] of eq. (1).

    Args:
        b: Drake's bias term C(q, v) v (joint space).
        Jdot_v: the bias acceleration J̇ v of the operational directions.
    """
    return Jbar.T @ b - Lambda @ Jdot_v


@dataclasses.dataclass(frozen=True)
class OperationalSpaceModel:
    """The low-rate dynamic parameters of Fig. 2, evaluated at configuration `q` at `time`.

    Immutable: its arrays are read-only, so Drake's copies of the estimator's abstract state share
    them instead of duplicating them (`__deepcopy__` returns the model itself).

    Attributes (m stacked operational directions, n generalized velocities):
        time: simulation time of the evaluation, s.
        q: configuration of the evaluation.
        A: joint-space kinetic energy matrix, n×n.
        A_inv: its inverse.
        J: stacked operational Jacobian, m×n (rows [ω; v] in world per frame, selected).
        Lambda: (pseudo) kinetic energy matrix, m×m, eq. (2)/(7).
        Jbar: dynamically consistent inverse, n×m, eq. (8).
        N_T: torque null-space projector I − Jᵀ J̄ᵀ, n×n, eq. (9).
        g: joint gravity vector (the paper's g, i.e. −τ_g), n.
        p: operational gravity J̄ᵀ g, m, eq. (1).
        N_T_g: N_T g, the part of gravity the operational force leaves to the null space, n.
        N_T_A: N_T A, for the dissipative null-space torque −N_T A k_vn v of eq. (10), n×n.
        has_null_space: whether N_T is non-zero: n > m (redundancy) or the singularity bound is
            active; when False the servo skips the null-space terms (they vanish).
        min_singular_value: smallest eigenvalue of the scaled Λ_s⁻¹ (1/kg): the inverse of the
            largest effective mass, a distance to singularity.
        bounded: True where the singularity bound of `bounded_inverse` was active (an effective
            mass above 1/ε); then N_T ≠ 0 even without redundancy.
    """

    time: float
    q: np.ndarray
    A: np.ndarray
    A_inv: np.ndarray
    J: np.ndarray
    Lambda: np.ndarray
    Jbar: np.ndarray
    N_T: np.ndarray
    g: np.ndarray
    p: np.ndarray
    N_T_g: np.ndarray
    N_T_A: np.ndarray
    has_null_space: bool
    min_singular_value: float
    bounded: bool

    def __post_init__(self):
        for name in _MODEL_ARRAY_FIELDS:
            value = getattr(self, name)
            if isinstance(value, np.ndarray) and value.flags.writeable:
                value.flags.writeable = False

    def __deepcopy__(self, memo):
        return self

    @classmethod
    def placeholder(cls, n: int, m: int) -> OperationalSpaceModel:
        """A well-formed model of the right sizes, for declaring abstract ports (never used)."""
        zeros = np.zeros
        return cls(
            time=0.0,
            q=zeros(n),
            A=np.eye(n),
            A_inv=np.eye(n),
            J=zeros((m, n)),
            Lambda=zeros((m, m)),
            Jbar=zeros((n, m)),
            N_T=np.eye(n),
            g=zeros(n),
            p=zeros(m),
            N_T_g=zeros(n),
            N_T_A=np.eye(n),
            has_null_space=False,
            min_singular_value=0.0,
            bounded=False,
        )

    def __copy__(self):
        return self


# The fields that hold arrays (made read-only by __post_init__), in declaration order.
_MODEL_ARRAY_FIELDS = tuple(
    field.name for field in dataclasses.fields(OperationalSpaceModel) if field.type in ("np.ndarray", np.ndarray)
)


def operational_space_model(
    *,
    time: float,
    q: np.ndarray,
    A: np.ndarray,
    J: np.ndarray,
    g: np.ndarray,
    epsilon: float,
    row_scale: np.ndarray | None = None,
) -> OperationalSpaceModel:
    """Evaluates every low-rate term of the operational-space model from A, J and g.

    Args:
        epsilon: the singularity threshold ε on the eigenvalues of the scaled Λ_s⁻¹, 1/kg.
        row_scale: D's diagonal, one factor per row of J (the characteristic length L, m, for
            rotational rows, 1 for translational ones), so that D J A⁻¹ Jᵀ D is in 1/kg; None: 1.
    """
    A_inv = inverse_mass_matrix(A)
    D = np.ones(J.shape[0]) if row_scale is None else np.asarray(row_scale, dtype=float)
    J_scaled = D[:, None] * J
    Lambda_scaled, sigma_min = _bounded_inverse_and_min_eigenvalue(J_scaled @ A_inv @ J_scaled.T, epsilon)
    Lambda = D[:, None] * Lambda_scaled * D[None, :]  # eq. (7), Λ = D Λ_s D
    Jbar = dynamically_consistent_inverse(J, A_inv, Lambda)  # eq. (8)
    N_T = null_space_projector(J, Jbar)  # eq. (9)
    p = operational_gravity(Jbar, g)
    bounded = bool(sigma_min < epsilon)
    # Without redundancy and away from singularities N_T vanishes (to rounding): the servo skips it.
    has_null_space = bool(J.shape[1] > J.shape[0] or bounded)
    return OperationalSpaceModel(
        time=float(time),
        q=np.array(q, dtype=float),
        A=np.array(A, dtype=float),
        A_inv=A_inv,
        J=np.array(J, dtype=float),
        Lambda=Lambda,
        Jbar=Jbar,
        N_T=N_T,
        g=np.array(g, dtype=float),
        p=p,
        N_T_g=N_T @ g if has_null_space else np.zeros_like(g),
        N_T_A=N_T @ A if has_null_space else np.zeros_like(A),
        has_null_space=has_null_space,
        min_singular_value=sigma_min,
        bounded=bounded,
    )


def rotation_error(R_WD: np.ndarray, R_WE: np.ndarray) -> np.ndarray:
    """Orientation error as a rotation vector in world: log(R_WD R_WEᵀ) (axis × angle, rad).

    Computed from rotation matrices, never from Euler-angle differences; exact up to π, where
    the axis is taken from the symmetric part. Written with scalar arithmetic: the servo calls it
    every tick.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (R_WD @ R_WE.T).ravel().tolist()
    sx, sy, sz = r21 - r12, r02 - r20, r10 - r01  # 2 sin(θ) a
    two_sin = math.sqrt(sx * sx + sy * sy + sz * sz)
    cos_angle = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.atan2(0.5 * two_sin, cos_angle)
    if angle < 1e-9:
        return np.array([0.5 * sx, 0.5 * sy, 0.5 * sz])
    if math.pi - angle > 1e-6:
        scale = angle / two_sin
        return np.array([sx * scale, sy * scale, sz * scale])
    # Near π the skew part vanishes: R + I ≈ 2 a aᵀ gives the axis, the skew part its sign.
    B = 0.5 * (np.array([[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]) + np.eye(3))
    column = int(np.argmax(np.diag(B)))
    axis = B[:, column] / math.sqrt(max(B[column, column], 1e-300))
    if sx * axis[0] + sy * axis[1] + sz * axis[2] < 0.0:
        axis = -axis
    return axis * angle


def frame_rotation(rpy) -> np.ndarray:
    """Rotation matrix R_WT of a task frame given as roll-pitch-yaw (rad), Drake's convention."""
    from pydrake.math import RollPitchYaw

    return RollPitchYaw(np.asarray(rpy, dtype=float)).ToRotationMatrix().matrix()


def spatial_rotation(R_WT: np.ndarray) -> np.ndarray:
    """The 6×6 block-diagonal rotation that re-expresses [ω; v] (or [τ; f]) from T to W."""
    S = np.zeros((6, 6))
    S[:3, :3] = R_WT
    S[3:, 3:] = R_WT
    return S


def specification_matrices(R_WT: np.ndarray, force_directions, directions) -> tuple[np.ndarray, np.ndarray]:
    """The generalized specification matrices Ω and Ω̄ = I − Ω of eq. (6), in world coordinates.

    Args:
        R_WT: orientation of the task frame T in the world.
        force_directions: names (SPATIAL_DIRECTIONS) of the task-frame directions under active
            force control; the others are under motion control.
        directions: the frame's operational directions (the rows of J it keeps), in world.

    Returns:
        (Omega, Omega_bar), each k×k for the k operational directions. Where the task frame is not
        aligned with the world, a force direction must lie in the span of the kept directions.
    """
    sigma_bar = np.zeros(6)
    if len(force_directions):
        sigma_bar[direction_indices(force_directions)] = 1.0
    S = spatial_rotation(R_WT)
    Omega_bar_full = S @ np.diag(sigma_bar) @ S.T
    rows = direction_indices(directions)
    Omega_bar = Omega_bar_full[np.ix_(rows, rows)]
    leaked = np.delete(Omega_bar_full, rows, axis=0)
    if np.any(np.abs(leaked) > 1e-9):
        raise ValueError(
            f"force_directions={list(force_directions)} do not lie in the operational "
            f"directions {list(directions)} for this task frame"
        )
    return np.eye(len(rows)) - Omega_bar, Omega_bar


def mid_range_potential_gradient(q: np.ndarray, *, center: np.ndarray, gain: float) -> np.ndarray:
    """∇V of V = k_d Σ (q_i − c_i)², eq. (11), over the given joints: 2 k_d (q − c)."""
    return 2.0 * gain * (q - center)


def joint_limit_potential_gradient(
    q: np.ndarray, *, lower: np.ndarray, upper: np.ndarray, gain: float, distance: float
) -> np.ndarray:
    """∇V of the joint-limit artificial potential of Khatib (1986), active within ρ₀ of a limit.

    V = ½ η (1/ρ − 1/ρ₀)² for ρ < ρ₀, with ρ the distance to the nearer limit (0 beyond ρ₀), so
    −∇V pushes away from the limit and grows without bound as ρ → 0; ρ is floored at ρ₀/100 so
    that a joint at or past its limit still gets a finite (and large) push back.
    """
    gradient = np.zeros_like(q)
    rho_floor = 0.01 * distance
    to_lower = np.maximum(q - lower, rho_floor)
    to_upper = np.maximum(upper - q, rho_floor)
    near_lower = to_lower < distance
    near_upper = to_upper < distance
    # dV/dρ = −η (1/ρ − 1/ρ₀)/ρ²; ρ = q − lower (dρ/dq = +1) or upper − q (dρ/dq = −1).
    gradient[near_lower] -= gain * (1 / to_lower[near_lower] - 1 / distance) / to_lower[near_lower] ** 2
    gradient[near_upper] += gain * (1 / to_upper[near_upper] - 1 / distance) / to_upper[near_upper] ** 2
    return gradient


def pseudo_inverse_null_space_projector(J: np.ndarray) -> np.ndarray:
    """I − J⁺J with J⁺ the Moore–Penrose inverse: a null-space projector that ignores the dynamics.

    It is the kinematic null space of J; applied to torques it is not dynamically consistent
    (J A⁻¹ (I − J⁺J) Γ₀ ≠ 0 in general), which is what eq. (9) corrects. Kept for comparison.
    """
    return np.eye(J.shape[1]) - np.linalg.pinv(J) @ J


@dataclasses.dataclass(frozen=True)
class ReducedEffectiveInertia:
    """Theorem 1 at one configuration of a macro/micro manipulator.

    Attributes:
        Lambda: the combined system's (pseudo) kinetic energy matrix (J A⁻¹ Jᵀ)⁻¹, m×m.
        Lambda_micro: the micro-manipulator's alone, macro joints locked: (J_μ A_μμ⁻¹ J_μᵀ)⁻¹.
        eigenvalues, eigenvalues_micro: λ_k of each, largest first (k = 1..m).
        eta: η = λ_max(Λ⁻¹ − Λ_μ⁻¹) = λ_max(W S⁻¹ Wᵀ), the macro's contribution to the inverse
            inertia, with S = A_MM − A_Mμ A_μμ⁻¹ A_μM and W = J_M − J_μ A_μμ⁻¹ A_μM.
        lower_bounds: 1 / (1 + η λ_k(Λ_μ)), Theorem 1's bound on λ_k(Λ)/λ_k(Λ_μ).
    """

    Lambda: np.ndarray
    Lambda_micro: np.ndarray
    eigenvalues: np.ndarray
    eigenvalues_micro: np.ndarray
    eta: float
    lower_bounds: np.ndarray

    @property
    def ratios(self) -> np.ndarray:
        """λ_k(Λ)/λ_k(Λ_μ), k = 1..m; Theorem 1: lower_bounds ≤ ratios ≤ 1."""
        return self.eigenvalues / self.eigenvalues_micro


def reduced_effective_inertia(A: np.ndarray, J: np.ndarray, micro: np.ndarray) -> ReducedEffectiveInertia:
    """Theorem 1 (reduced effective inertia) of a macro/micro system at one configuration.

    Block-inverting A over the macro (M) and micro (μ) joints gives
    Λ⁻¹ = J A⁻¹ Jᵀ = Λ_μ⁻¹ + W S⁻¹ Wᵀ, a positive semi-definite addition, so every eigenvalue of Λ
    is at most the micro's (the upper bound); Weyl's inequality λ_k(Λ⁻¹) ≤ λ_k(Λ_μ⁻¹) + η gives
    the lower bound with η = λ_max(W S⁻¹ Wᵀ). η is small when the macro is heavy (S large).

    Args:
        A: the combined joint-space kinetic energy matrix, n×n.
        J: the combined operational Jacobian, m×n (m ≤ n_μ).
        micro: indices of the micro-manipulator's velocities.
    """
    n = A.shape[0]
    micro = np.asarray(micro, dtype=int)
    macro = np.setdiff1d(np.arange(n), micro)
    A_mm, A_mM = A[np.ix_(micro, micro)], A[np.ix_(micro, macro)]
    J_micro, J_macro = J[:, micro], J[:, macro]
    Lambda_inv = J @ np.linalg.solve(A, J.T)
    Lambda_micro_inv = J_micro @ np.linalg.solve(A_mm, J_micro.T)
    S = A[np.ix_(macro, macro)] - A_mM.T @ np.linalg.solve(A_mm, A_mM)
    W = J_macro - J_micro @ np.linalg.solve(A_mm, A_mM)
    eta = float(np.linalg.eigvalsh(W @ np.linalg.solve(S, W.T)).max())
    Lambda_inv = 0.5 * (Lambda_inv + Lambda_inv.T)
    Lambda_micro_inv = 0.5 * (Lambda_micro_inv + Lambda_micro_inv.T)
    Lambda = np.linalg.inv(Lambda_inv)
    Lambda_micro = np.linalg.inv(Lambda_micro_inv)
    # λ_k(Λ) = 1/σ_k(Λ⁻¹), taken from Λ⁻¹ itself (ascending σ: largest λ first): an explicit
    # inverse first would add an error of about κ(Λ⁻¹)·ε to every eigenvalue.
    eigenvalues = 1.0 / np.linalg.eigvalsh(Lambda_inv)
    eigenvalues_micro = 1.0 / np.linalg.eigvalsh(Lambda_micro_inv)
    return ReducedEffectiveInertia(
        Lambda=Lambda,
        Lambda_micro=Lambda_micro,
        eigenvalues=eigenvalues,
        eigenvalues_micro=eigenvalues_micro,
        eta=eta,
        lower_bounds=1.0 / (1.0 + eta * eigenvalues_micro),
    )


def cross3(a, b) -> np.ndarray:
    """a × b of two 3-vectors in scalar arithmetic (np.cross costs ten times more on one pair)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def load_wrench(
    M_O: np.ndarray, R_WO: np.ndarray, omega: np.ndarray, acceleration: np.ndarray, gravity: np.ndarray
) -> np.ndarray:
    """F_L = Λ_L ẍ + μ_L + p_L: the wrench at O, in world, that gives a rigid load the spatial
    acceleration ẍ = [α; a_O] of its point O (the load's part of eq. 14).

    Args:
        M_O: the load's spatial inertia about O, expressed in its frame O, 6×6 in Drake's [ω; v]
            order ([[I_O, m[c]×], [m[c]×ᵀ, m I]], c the centre of mass from O).
        R_WO: the load's orientation.
        omega: its angular velocity in world.
        acceleration: ẍ, in world.
        gravity: the gravity vector g in world.

    Newton–Euler about a body point O: Λ_L = S M_O Sᵀ (S = blockdiag(R_WO, R_WO)),
    μ_L = [ω × (I_O ω); m ω × (ω × c)], p_L = −[c × m g; m g].
    """
    S = spatial_rotation(R_WO)
    M = S @ M_O @ S.T
    I_O, m = M[:3, :3], M[3, 3]
    mc_cross = M[:3, 3:]  # m [c]×
    c = np.array([mc_cross[2, 1], mc_cross[0, 2], mc_cross[1, 0]]) / m
    F = M @ acceleration
    F[:3] += cross3(omega, I_O @ omega) - cross3(c, m * gravity)  # μ_L, p_L
    F[3:] += m * cross3(omega, cross3(omega, c)) - m * gravity
    return F


def force_gain_limit(
    *,
    effective_mass: float,
    contact_stiffness: float,
    time_step: float,
    contact_damping: float = 0.0,
    sensor_mass: float = 0.0,
    kvf: float = 0.0,
) -> float:
    """The largest stable force gain k_f of the sampled force loop against a stiff contact.

    The loop along one force-controlled direction: the effective mass m = 1/(J A⁻¹ Jᵀ) of that
    direction, a contact of stiffness k_c and damping c (implicit in the plant's step h), and a
    command computed from the wrist sensor's reading of the step before, which includes the
    sensed mass m_s's inertial force (the sensor is tared for weight, not inertia):

        m (v_{k+1} − v_k)/h = −k_f F_s,k − m k_vf v_k − k_c x_{k+1} − c v_{k+1}
        F_s,k = k_c x_k + c v_k + m_s (v_k − v_{k−1})/h,      x_{k+1} = x_k + h v_{k+1}

    Its characteristic polynomial (1 + a + e) z³ + (k_f (a + e + μ) + b − e − 2) z²
    + (1 − b − k_f (e + 2μ)) z + k_f μ, with a = k_c h²/m, e = c h/m, μ = m_s/m, b = k_vf h, first
    leaves the unit circle at z = −1 (a command alternating every step) when

        k_f = (4 + a + 2e − 2b) / (a + 2e + 4μ)  ≈  (4 − 2 k_vf h) m / (k_c h² + 2 c h + 4 m_s).

    Args:
        effective_mass: m, kg.
        contact_stiffness: k_c, N/m.
        time_step: h, the plant step and servo period, s.
        contact_damping: c, N·s/m (Hunt–Crossley: dissipation × normal force).
        sensor_mass: m_s, the mass outboard of the sensor, kg.
        kvf: the force directions' velocity gain, 1/s.
    """
    a = contact_stiffness * time_step**2 / effective_mass
    e = contact_damping * time_step / effective_mass
    mu = sensor_mass / effective_mass
    b = kvf * time_step
    return (4.0 + a + 2.0 * e - 2.0 * b) / (a + 2.0 * e + 4.0 * mu)
