"""AugmentedObjectAllocator: splits the augmented object's operational force among N effectors."""

import dataclasses
import math

import numpy as np
from pydrake.math import RollPitchYaw

from opspace.systems.compiled_kernel import COMPILED_SETTINGS, load_active_set_solver, load_kernel
from opspace.systems.force_allocation import AllocationStatus, InternalWrenchMap, MinimumEffortQP, effort_weights
from opspace.systems.joints import joint_effort_limits
from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames, resolve_frame
from opspace.systems.operational_space import SPATIAL_DIRECTIONS

# Values of the `status` output.
STATUS_EXACT = 0
STATUS_SOFTENED = 1
STATUS_HELD = 2
STATUS_INTERNAL_SOFTENED = 3


@dataclasses.dataclass
class AugmentedObjectAllocatorConfig:
    """Settings of the minimum-effort force allocation.

    Attributes:
        joint_weights: the diagonal of W in the effort ‖Γ‖²_W, one per generalized velocity
            of the controller plant; empty: 1/τ_limit² where a joint's effort limit is finite, else 1.
        internal_setpoint: s, the internal wrenches' set-point (k values, N for squeezes, N·m for
            twists, in the order of `AugmentedObjectAllocator.internal_labels`); empty: zeros.
        internal_bound: δ ≥ 0 of the constraint s − δ ≤ E F ≤ s + δ (1 value for every component,
            or k); empty: the internal wrenches are left to the effort criterion (not constrained).
        equality_softening_weight: ρ of the soft problem ½ FᵀPF + ½ ρ‖G F − F⊕‖², relative to
            max diag(P): how much more the residual weighs than the effort when F⊕ cannot be met.
        internal_softening_weight: ρ_σ of the slack ½ ρ_σ‖σ‖² by which the internal wrenches may
            leave their bands when not even the bands can hold within the effort limits, relative
            to max diag(P); larger than ρ, so that the bands give way after F⊕ does.
        eps_abs, eps_rel: OSQP's absolute (N, N·m) and relative tolerances. OSQP stops when every
            residual of the optimality conditions is below eps_abs + eps_rel · (size of the terms),
            e.g. each torque within its limit to 1e-6 + 1e-6 · max(|F⊕|, |Γ|). Polishing (on by
            default) then makes an exact tick exact to rounding: it succeeded on every exact tick
            of the tests and the benchmark (1e-15 relative against the closed form). 1e-6 is far
            below what a force sensor resolves, and looser values gain little: 1e-3 saves 10 of
            40 iterations, about 5 µs, because a warm tick's cost is mostly per call.
        eps_prim_inf: OSQP's tolerance of the primal infeasibility certificate. 1e-3 halves the
            iterations OSQP takes to certify infeasibility near the boundary (measured), at the
            price of softening some barely feasible requests.
        max_iter: OSQP's iteration limit for each problem (exact, softened, bands softened too).
            Near the boundary of feasibility OSQP needs up to a few thousand iterations (about
            2 ms) to converge or to certify infeasibility. When it stops at the limit, the active
            set its multipliers name is tried and accepted only if it satisfies the KKT
            conditions (see `MinimumEffortQP`); a lower limit bounds the cost of a tick at the
            price of softening more barely feasible requests.
        polish: OSQP's polishing (an extra reduced KKT solve on the active set).
        active_set_first: each tick first solves the hard problem on the active set that the last
            exact tick's multipliers name (its KKT system, in closed form) and takes that answer
            only if it satisfies the KKT conditions of the whole QP (every row within its bounds
            to OSQP's tolerance, every multiplier of the right sign): for this strictly convex QP
            that is its unique optimum, the answer OSQP's polished solve gives (to round-off).
            Otherwise, and whenever the active set changes, OSQP runs as before.
        compiled: "auto": the kinematics of each tick (J, the frames' poses and grasp points) come
            from the kernel compiled from the controller plant (`systems/compiled_kernel.py`,
            the servo's), and the active-set solve (`active_set_first`, and the completion of an
            unconverged OSQP solve) runs compiled, when a C compiler is present; else Drake's
            evaluation and numpy, logged; "never": always those. Grasp points named by
            `grasp_frames` keep Drake's evaluation.
    """

    joint_weights: list[float] = dataclasses.field(default_factory=list)
    internal_setpoint: list[float] = dataclasses.field(default_factory=list)
    internal_bound: list[float] = dataclasses.field(default_factory=list)
    equality_softening_weight: float = 1e4
    internal_softening_weight: float = 1e6
    eps_abs: float = 1e-6
    eps_rel: float = 1e-6
    eps_prim_inf: float = 1e-4
    max_iter: int = 4000
    polish: bool = True
    active_set_first: bool = True
    compiled: str = "auto"


def chain_velocity_indices(plant, frame) -> np.ndarray:
    """The generalized-velocity indices of the joints between the world and `frame`'s body."""
    parent_joint = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        parent_joint[joint.child_body().index()] = joint
    world = plant.world_body().index()
    indices = []
    body = frame.body().index()
    while body != world and body in parent_joint:
        joint = parent_joint[body]
        indices.extend(range(joint.velocity_start(), joint.velocity_start() + joint.num_velocities()))
        body = joint.parent_body().index()
    return np.array(sorted(indices), dtype=int)


class AugmentedObjectAllocator(LeafSystemWithoutWitnesses):
    """Splits the augmented object's operational force F⊕ among N effectors with minimum effort.

    .. pydrake_system::

        name: AugmentedObjectAllocator
        input_ports:
        - estimated_state
        - augmented_force
        - effector_dynamics (optional)
        - null_space_torque (optional)
        output_ports:
        - generalized_force
        - effector_wrenches
        - internal_wrench
        - status

    N effectors rigidly hold one object whose operational point is O ("MULTI-EFFECTOR ROBOT
    SYSTEM", Theorem 2). The object-level servo computes F⊕, the wrench [τ; f] at O in world of the
    augmented object's equations of motion (eq. 14). Every tick this system evaluates, at the
    estimated configuration, each effector's Jacobian J_i at O and the grasp points, and solves

        minimize ‖Γ‖²_W,  Γ = Σ_i J_iᵀ F_i + Γ_N   s.t.   Σ_i F_i = F⊕,
                 τ_min ≤ Γ ≤ τ_max,   s − δ ≤ E (F − a) ≤ s + δ  (when bounded)

    with `MinimumEffortQP` (systems/force_allocation.py, which documents the internal wrenches E).
    Γ is the torque the joints receive: a joint shared by several effectors (a torso) is counted
    once, on its total torque, and Γ_N, the null-space torques (the servo's N_T (g − k_vn A v) of
    eq. 9, 10 and a DextrousNullSpace's N_T Γ₀ of eq. 13, `null_space_torque`), is part of it, in
    the effort and in the limits. Γ carries each arm's own dynamics, which F⊕ already includes
    (the additive property of eq. 14).

    Beyond reach the effort limits always hold: when F⊕ cannot be met within them, the closest
    split within the limits and the internal bands (status 1); when not even the bands can hold
    within the limits, they give way too (status 3). The next feasible tick is exact again
    (status 0). Every tick with finite inputs outputs a new finite Γ within the limits; Γ_N is
    scaled down (never clipped: it stays in the null space) on a tick where it alone exceeds a
    limit.

    Geometry. Each effector's operational frame (an OperationalFrameConfig: frame F_i and offset
    p_FO) locates O on that effector, so J_i is the Jacobian of F_i's point O. The grasp point p_i
    of effector i is the origin of F_i (where the effector holds the object), unless
    `grasp_frames` names other points. O is the mean of the N effectors' points O (they coincide
    while the grasp holds); every F_i is a wrench at that point.

    Port layouts (N effectors with the same m directions, n velocities, k internal components):
        estimated_state: [q; v] of every arm, the controller plant's order.
        augmented_force: F⊕ (m), the frames' directions, [τ; f] at O in world (N·m, N).
        effector_dynamics: a_i (m each, stacked), the part of F_i effector i spends on its own
            motion, Λ_i (F* − J̇_i v) + J̄_iᵀ b + p_i (the servo's `effector_dynamics`); the
            object receives W_i = F_i − a_i. Unconnected: zero.
        null_space_torque: Γ_N (n), torques the joints receive besides Jᵀ F (the servo's
            `null_space_force`, plus a DextrousNullSpace's output). Unconnected: zero.
        generalized_force: Γ = Jᵀ F + Γ_N (n), within the effort limits, held between ticks;
            never NaN.
        effector_wrenches: F_i (m each, stacked), each effector's operational force at O.
        internal_wrench: E W = E (F − a) (k), the internal wrenches the effectors apply to the
            object, labels `internal_labels` (squeeze N, twist N·m); the bounds apply to these.
        status: 0 exact, 1 softened (F⊕ not met: the limits win), 3 internal bands softened too
            (the limits win over the bands), 2 held (a non-finite input: every output keeps its
            last value).

    State. The outputs and the last exact and soft solutions (OSQP's warm starts) are discrete
    state; OSQP's workspace (factorization, adapted step size ρ) and the plant context are scratch
    in the system, which may change how many iterations a tick takes but not its result beyond the
    solver tolerance.

    Args:
        plant: the controller's MultibodyPlant holding every arm (finalized).
        frames: one operational frame per effector, each at O, all with the same directions.
        config: weights, internal set-point and bounds, solver settings.
        grasp_frames: optional, one per effector: the point (frame + offset) that is p_i.
        rate: update rate, Hz: the object servo's (a scenario's `servo.rate`); the output is
            held between ticks.
        offset: when within its period the update runs, s. A diagram whose servo updates at
            k/rate and whose discrete plant steps at the same instants gives the allocator half a
            period (as `diagrams.builder` does): it then reads the servo's F⊕ of the same tick,
            and its torques reach the plant's next step (with offset 0 they would be a period
            late).
    """

    def __init__(
        self,
        *,
        plant,
        frames: list[OperationalFrameConfig],
        config: AugmentedObjectAllocatorConfig,
        grasp_frames: list[OperationalFrameConfig] | None = None,
        rate: float = 1000.0,
        offset: float = 0.0,
    ):
        super().__init__()
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise ValueError(f"AugmentedObjectAllocator rate={rate!r} must be a positive number of Hz")
        for name in ("equality_softening_weight", "internal_softening_weight"):
            weight = getattr(config, name)
            if not (isinstance(weight, (int, float)) and math.isfinite(weight) and weight > 0):
                raise ValueError(f"allocator.{name}={weight!r} must be positive")
        for name in ("eps_abs", "eps_rel", "eps_prim_inf"):
            value = getattr(config, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"allocator.{name}={value!r} must be a finite non-negative number")
        if config.eps_abs == 0 and config.eps_rel == 0:
            raise ValueError("allocator.eps_abs and allocator.eps_rel cannot both be 0")
        if not (isinstance(offset, (int, float)) and 0 <= offset < 1.0 / rate):
            raise ValueError(f"AugmentedObjectAllocator offset={offset!r} must lie in [0, 1/rate)")
        if not (isinstance(config.max_iter, int) and config.max_iter > 0):
            raise ValueError(f"allocator.max_iter={config.max_iter!r} must be a positive integer")
        if config.compiled not in COMPILED_SETTINGS:
            raise ValueError(f"allocator.compiled={config.compiled!r} is not one of {', '.join(COMPILED_SETTINGS)}")
        self._config = dataclasses.replace(config)
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._frames = OperationalFrames(plant, frames)
        N = self._frames.num_frames
        rows = self._frames.rows(0)
        for i in range(1, N):
            if not np.array_equal(self._frames.rows(i), rows):
                names = [[SPATIAL_DIRECTIONS[r] for r in self._frames.rows(j)] for j in (0, i)]
                raise ValueError(
                    f"allocator frames[{i}].directions={names[1]} differ from frames[0].directions={names[0]}: "
                    "every effector must have the same operational directions"
                )
        self._rows = rows
        # p_FO re-expressed in O, R_FOᵀ p_FO: the frame origin p_WF = p_WO − R_WO R_FOᵀ p_FO.
        self._origin_offsets = np.array(
            [
                RollPitchYaw(np.asarray(c.rpy, dtype=float)).ToRotationMatrix().matrix().T
                @ np.asarray(c.offset, dtype=float)
                for c in self._frames.configs
            ]
        )
        m = rows.size
        n = plant.num_velocities()
        self._N, self._m, self._n, self._nq = N, m, n, plant.num_positions()
        if grasp_frames is None:
            self._grasp = None
        else:
            if len(grasp_frames) != N:
                raise ValueError(f"allocator grasp_frames has {len(grasp_frames)} entries for {N} effectors")
            self._grasp = OperationalFrames(plant, grasp_frames)

        # Joint chains and limits, per generalized velocity.
        self._chains = [
            chain_velocity_indices(plant, resolve_frame(plant, c.frame, c.model_instance)) for c in self._frames.configs
        ]
        lower, upper, actuated = joint_effort_limits(plant)
        # A joint without an actuator carries no torque: its bounds are [0, 0].
        self._torque_lower, self._torque_upper = np.where(actuated, lower, 0.0), np.where(actuated, upper, 0.0)
        if config.joint_weights:
            weights = np.asarray(config.joint_weights, dtype=float)
            if weights.shape != (n,) or not np.all(np.isfinite(weights)) or np.any(weights <= 0):
                raise ValueError(f"allocator.joint_weights={config.joint_weights!r} needs {n} finite positive values")
        else:
            weights = effort_weights(lower, upper)
        self._weights = weights

        # Internal wrenches.
        self._internal = InternalWrenchMap(N, rows)
        self._internal_labels = self._internal.labels
        k = self._internal.num_internal
        self._k = k
        if config.internal_setpoint:
            setpoint = np.asarray(config.internal_setpoint, dtype=float)
            if setpoint.shape != (k,) or not np.all(np.isfinite(setpoint)):
                raise ValueError(
                    f"allocator.internal_setpoint={config.internal_setpoint!r} needs {k} finite values "
                    f"({', '.join(self._internal_labels) or 'no internal component'})"
                )
        else:
            setpoint = np.zeros(k)
        self._bounded = bool(config.internal_bound)
        if self._bounded:
            if k == 0:
                raise ValueError(
                    f"allocator.internal_bound={config.internal_bound!r}: these effectors and directions have "
                    "no internal component to bound"
                )
            bound = np.asarray(config.internal_bound, dtype=float)
            if bound.size == 1:
                bound = np.full(k, float(bound[0]))
            if bound.shape != (k,) or not np.all(np.isfinite(bound)) or np.any(bound < 0):
                raise ValueError(
                    f"allocator.internal_bound={config.internal_bound!r} needs 1 or {k} finite values >= 0"
                )
            self._internal_lower, self._internal_upper = setpoint - bound, setpoint + bound
        else:
            self._internal_lower = self._internal_upper = None

        solver = load_active_set_solver() if config.compiled == "auto" else None
        self._qp_arguments = dict(
            active_set_solver=None if solver is None else solver.solve,
            exact_allocation=None if solver is None else solver.exact_allocation,
            effector_joints=self._chains,
            weights=weights,
            torque_lower=lower,
            torque_upper=upper,
            num_directions=m,
            num_internal=k if self._bounded else 0,
            eps_abs=config.eps_abs,
            eps_rel=config.eps_rel,
            eps_prim_inf=config.eps_prim_inf,
            max_iter=config.max_iter,
            polish=config.polish,
            active_set_first=bool(config.active_set_first),
            softening_weight=config.equality_softening_weight,
            internal_softening_weight=config.internal_softening_weight,
        )
        self._qp = self.MakeQP()
        self._kernel = None
        if config.compiled == "auto" and grasp_frames is None:
            self._kernel = load_kernel(plant, frames, setting="allocator.compiled")
        self._qp_lower, self._qp_upper = lower, upper
        mN = m * N
        self._mN = mN
        self._num_hard = self._qp.num_constraints
        self._num_soft = self._num_hard - m
        # The grasp must define every grasp line at the plant's default configuration.
        if k:
            self.CalcKinematics(np.concatenate([plant.GetPositions(self._plant_context), np.zeros(n)]))

        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=plant.num_multibody_states())
        self._augmented_force_port = self.DeclareVectorInputPort(name="augmented_force", size=m)
        self._dynamics_port = self.DeclareVectorInputPort(name="effector_dynamics", size=mN)
        self._null_space_port = self.DeclareVectorInputPort(name="null_space_torque", size=n)
        self._zero_dynamics = np.zeros(mN)
        torque_index = self.DeclareDiscreteState(n)
        wrench_index = self.DeclareDiscreteState(mN)
        internal_index = self.DeclareDiscreteState(k)
        status_index = self.DeclareDiscreteState(1)
        # Warm starts: [x_exact (mN), y_exact, has_exact, x_soft (mN), y_soft, x_softer (mN + k),
        # y_softer, last status].
        self._softer_size = (mN + k + self._num_soft) if self._bounded else 0
        self._warm_size = mN + self._num_hard + 1 + mN + self._num_soft + self._softer_size + 1
        warm_index = self.DeclareDiscreteState(self._warm_size)
        self._torque_index, self._wrench_index = int(torque_index), int(wrench_index)
        self._internal_index, self._status_index, self._warm_index = (
            int(internal_index),
            int(status_index),
            int(warm_index),
        )
        self.DeclareStateOutputPort("generalized_force", torque_index)
        self.DeclareStateOutputPort("effector_wrenches", wrench_index)
        self.DeclareStateOutputPort("internal_wrench", internal_index)
        self.DeclareStateOutputPort("status", status_index)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / rate, offset, self._update)

    # Port getters, Drake style.
    def get_estimated_state_input_port(self):
        return self._state_port

    def get_effector_dynamics_input_port(self):
        return self._dynamics_port

    def get_null_space_torque_input_port(self):
        return self._null_space_port

    def get_augmented_force_input_port(self):
        return self._augmented_force_port

    def get_generalized_force_output_port(self):
        return self.GetOutputPort("generalized_force")

    def get_effector_wrenches_output_port(self):
        return self.GetOutputPort("effector_wrenches")

    def get_internal_wrench_output_port(self):
        return self.GetOutputPort("internal_wrench")

    def get_status_output_port(self):
        return self.GetOutputPort("status")

    @property
    def operational_frames(self) -> OperationalFrames:
        return self._frames

    def MakeQP(self, *, internal_bounds: bool = True) -> MinimumEffortQP:
        """A new MinimumEffortQP set up as this system's (chains, weights, limits, settings);
        `internal_bounds=False` leaves the internal-wrench rows out."""
        arguments = dict(self._qp_arguments)
        if not internal_bounds:
            arguments["num_internal"] = 0
        return MinimumEffortQP(**arguments)

    @property
    def internal_labels(self) -> list[str]:
        return list(self._internal_labels)

    @property
    def joint_weights(self) -> np.ndarray:
        return self._weights.copy()

    @property
    def torque_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self._torque_lower.copy(), self._torque_upper.copy()

    @property
    def effector_joints(self) -> list[np.ndarray]:
        return [c.copy() for c in self._chains]

    @property
    def internal_bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(s − δ, s + δ), or None when the internal wrenches are not constrained."""
        if not self._bounded:
            return None
        return self._internal_lower.copy(), self._internal_upper.copy()

    @property
    def compiled(self) -> bool:
        """Whether the kinematics come from a compiled kernel (see the config's `compiled`)."""
        return self._kernel is not None

    def CalcKinematics(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(J (mN × n), grasp points (N × 3), O (3), E (k × mN)) at state x, world frame."""
        if self._kernel is not None:
            J, R_WO, p_WO = self._kernel.frame_kinematics(x)
            O = p_WO.sum(axis=0) / self._N  # the mean, without np.mean's overhead
            grasp = p_WO - (R_WO @ self._origin_offsets[:, :, None])[:, :, 0]
            return J, grasp, O, self._internal.matrix(grasp, O)
        context = self._plant_context
        self._plant.SetPositions(context, x[: self._nq])
        J = self._frames.jacobian(context)
        poses = self._frames.poses(context)
        O = np.mean([p_WO for _, p_WO in poses], axis=0)
        if self._grasp is None:
            grasp = np.array([self._frames.frame_origin(context, k) for k in range(self._N)])
        else:
            grasp = np.array([p for _, p in self._grasp.poses(context)])
        return J, grasp, O, self._internal.matrix(grasp, O)

    def _update(self, context, discrete_state):
        status = discrete_state.get_mutable_value(self._status_index)
        x = self._state_port.Eval(context)
        F_plus = self._augmented_force_port.Eval(context)
        if not math.isfinite(x.sum() + F_plus.sum()):
            # pydrake's state setters raise SystemExit on NaN: hold every output.
            status[0] = STATUS_HELD
            return
        try:
            J, _, _, E = self.CalcKinematics(x)
        except ValueError:
            status[0] = STATUS_HELD  # coincident grasp points: no grasp line
            return
        mN, nh, ns, k = self._mN, self._num_hard, self._num_soft, self._k
        warm = context.get_discrete_state(self._warm_index).get_value()
        x_exact, y_exact, has_exact = warm[:mN], warm[mN : mN + nh], warm[mN + nh] > 0
        soft_at = mN + nh + 1
        softer_at = soft_at + mN + ns
        x_soft, y_soft = warm[soft_at : soft_at + mN], warm[soft_at + mN : softer_at]
        last_status = warm[-1]
        # Each soft level starts from its last solution within its episode, else from 0.
        soft_start = (x_soft, y_soft) if last_status == STATUS_SOFTENED else (np.zeros(mN), np.zeros(ns))
        softer_start = None
        if self._bounded:
            x_softer = warm[softer_at : softer_at + mN + k]
            y_softer = warm[softer_at + mN + k : softer_at + self._softer_size]
            softer_start = (
                (x_softer, y_softer) if last_status == STATUS_INTERNAL_SOFTENED else (np.zeros(mN + k), np.zeros(ns))
            )
        # The effectors' own dynamics a_i (the force each needs to move itself as the object
        # moves): what they apply to the object is W_i = F_i − a_i, and the internal wrenches are
        # those of W. Unconnected: a = 0 (massless effectors).
        a = self._dynamics_port.Eval(context) if self._dynamics_port.HasValue(context) else self._zero_dynamics
        Gamma_N = self._null_space_port.Eval(context) if self._null_space_port.HasValue(context) else None
        if not math.isfinite(a.sum()) or (Gamma_N is not None and not math.isfinite(Gamma_N.sum())):
            status[0] = STATUS_HELD
            return
        offset = E @ a if self._k else None
        F, result, info = self._qp.solve(
            J=J,
            F_plus=F_plus,
            E=E if self._bounded else None,
            internal_lower=self._internal_lower + offset if self._bounded else self._internal_lower,
            internal_upper=self._internal_upper + offset if self._bounded else self._internal_upper,
            null_space_torque=Gamma_N,
            warm_start=(x_exact, y_exact) if has_exact else None,
            soft_warm_start=soft_start,
            softer_warm_start=softer_start,
        )
        Gamma = J.T @ F
        if Gamma_N is not None:
            Gamma += info.null_space_scale * Gamma_N
        # OSQP meets a limit to its tolerance (eps_abs + eps_rel · |Γ|): Γ is the torque the plant
        # receives, so it is put within the limits exactly (a change within that tolerance).
        np.clip(Gamma, self._qp_lower, self._qp_upper, out=Gamma)
        discrete_state.get_mutable_value(self._torque_index)[:] = Gamma
        discrete_state.get_mutable_value(self._wrench_index)[:] = F
        if self._k:
            discrete_state.get_mutable_value(self._internal_index)[:] = E @ F - offset
        new_warm = discrete_state.get_mutable_value(self._warm_index)
        if result == AllocationStatus.EXACT:
            new_warm[:mN] = F
            new_warm[mN : mN + nh] = info.y
            new_warm[mN + nh] = 1.0
        elif result == AllocationStatus.SOFTENED and info.y.size == ns:
            new_warm[soft_at : soft_at + mN] = F
            new_warm[soft_at + mN : softer_at] = info.y
        elif result == AllocationStatus.INTERNAL_SOFTENED and info.y.size == ns:
            new_warm[softer_at : softer_at + mN] = F
            new_warm[softer_at + mN : softer_at + mN + k] = info.slack
            new_warm[softer_at + mN + k : softer_at + self._softer_size] = info.y
        new_warm[-1] = int(result)
        status[0] = int(result)
