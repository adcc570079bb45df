"""OperationalSpaceServo: the high-rate level of the two-level architecture (Fig. 2)."""

import dataclasses
import logging
import math

import numpy as np
from pydrake.common.value import AbstractValue

from opspace.systems.compiled_kernel import COMPILED_SETTINGS, CompiledServoLaw, load_kernel
from opspace.systems.joints import joint_effort_limits
from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.operational_space import (
    SPATIAL_DIRECTIONS,
    OperationalSpaceModel,
    direction_indices,
    frame_rotation,
    load_wrench,
    rotation_error,
    spatial_rotation,
    specification_matrices,
)

# Layout of one frame's desired motion: R_WD (9, row-major), p_WD (3), V_WD (6), A_WD (6).
# V and A are spatial velocity and acceleration of the operational point, [ω; v] in world.
DESIRED_MOTION_SIZE = 24
DESIRED_ROTATION = slice(0, 9)
DESIRED_POSITION = slice(9, 12)
DESIRED_VELOCITY = slice(12, 18)
DESIRED_ACCELERATION = slice(18, 24)

LOG = logging.getLogger(__name__)

# Bits of the `status` output.
STATUS_TORQUE_SATURATED = 1
STATUS_NON_FINITE_HELD = 2
STATUS_SINGULARITY_BOUNDED = 4  # the estimator's model had the singularity bound acting
STATUS_CONTACT_LOST = 8  # the force loop pushed toward a surface faster than force_speed_limit allows


@dataclasses.dataclass
class TaskGainsConfig:
    """Gains and specification of one operational frame, expressed in its task frame T.

    Each gain list has 1 value (the same in every direction) or 6 values, one per task-frame
    direction in Drake's order (wx, wy, wz, vx, vy, vz). Units: k_p in 1/s², k_v and k_vf in 1/s,
    k_f dimensionless (force error gain).

    Attributes:
        kp, kv: motion position and velocity gains (Fig. 2).
        kf, kvf: force error gain and velocity damping in the force directions (Fig. 2).
        ki: integral gain in the motion directions, 1/s³: F*_m gains K_i ∫e dt, for steady loads
            the model lacks (an unknown payload). 0 (the default): no integral action.
        integral_limit: anti-windup: the integral's acceleration |K_i ∫e| is kept within this, per
            direction, m/s² (rad/s²); and the integral stops while the torques saturate.
        force_directions: task-frame directions under active force control (Ω̄, eq. 6).
        task_frame_rpy: orientation R_WT of the task frame, roll-pitch-yaw in radians.
    """

    kp: list[float] = dataclasses.field(default_factory=lambda: [400.0])
    kv: list[float] = dataclasses.field(default_factory=lambda: [40.0])
    kf: list[float] = dataclasses.field(default_factory=lambda: [1.0])
    kvf: list[float] = dataclasses.field(default_factory=lambda: [30.0])
    ki: list[float] = dataclasses.field(default_factory=lambda: [0.0])
    integral_limit: list[float] = dataclasses.field(default_factory=lambda: [2.0])
    force_directions: list[str] = dataclasses.field(default_factory=list)
    task_frame_rpy: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclasses.dataclass
class OperationalSpaceServoConfig:
    """Settings of the servo level.

    Attributes:
        rate: servo rate, Hz (the command is held between ticks).
        tasks: one TaskGainsConfig per operational frame, in the frames' order (one entry may
            serve every frame).
        null_space_damping: k_vn of the dissipative null-space torque −k_vn A v (eq. 10), 1/s.
        saturate_torques: clamp Γ to the controller model's effort limits (the plant would
            otherwise clamp silently); the `status` output reports when it happens. In a
            scenario it means the command the plant receives: where other torques join the
            servo's (the dextrous section), the builder's effort-limit stage clamps the sum once
            and the servo leaves its own share unclamped.
        compiled: "auto": the tick runs in a kernel compiled from the controller plant
            (`systems/compiled_kernel.py`) when a C compiler is present and the model's joints
            are covered (revolute, prismatic, weld), else Drake's evaluation below, logged;
            "never": always Drake's evaluation (not "off", which YAML reads as false). The
            kernel holds the whole law: force control and its speed guard, integral action, and
            an augmented object's (eq. 14, the load included).
        force_speed_limit: v_max, the guard of the translational force-controlled directions, m/s.
            Along each such task-frame axis e, where contact is lost (the measured force is less
            than half the set-point) and the net force of the force loop beyond the surface's
            reaction could drive the tip faster than v_max against the loop's damping k_vf, the
            axis is velocity controlled at v_max instead: a surface that is not where the
            set-point expects it, or that drops away, is approached at no more than v_max and met
            with an impact bounded by that speed; the `status` output reports contact lost. In
            contact the force loop is unchanged. inf disables the guard.
    """

    rate: float = 1000.0
    tasks: list[TaskGainsConfig] = dataclasses.field(default_factory=lambda: [TaskGainsConfig()])
    null_space_damping: float = 10.0
    saturate_torques: bool = True
    compiled: str = "auto"
    force_speed_limit: float = 0.1

    def tasks_of_frames(self, count: int) -> list[TaskGainsConfig]:
        """The task of each of `count` task frames: one entry of `tasks` serves every frame."""
        if len(self.tasks) == 1:
            return self.tasks * count
        if len(self.tasks) != count:
            raise ValueError(f"servo.tasks has {len(self.tasks)} entries for {count} operational frames")
        return list(self.tasks)


def _gain_matrix(values, name: str, R_WT: np.ndarray, rows: np.ndarray) -> np.ndarray:
    gains = np.asarray(values, dtype=float).reshape(-1)
    if gains.size == 1:
        gains = np.repeat(gains, 6)
    if gains.size != 6:
        raise ValueError(f"{name}={list(values)!r} has {gains.size} values; give 1 or 6")
    if not np.all(np.isfinite(gains)) or np.any(gains < 0):
        raise ValueError(f"{name}={list(values)!r} must be finite and non-negative")
    S = spatial_rotation(R_WT)
    K = S @ np.diag(gains) @ S.T
    return K[np.ix_(rows, rows)]


class OperationalSpaceServo(LeafSystemWithoutWitnesses):
    """Unified motion and active force control in operational space, eq. (3), (4), (6).

    .. pydrake_system::

        name: OperationalSpaceServo
        input_ports:
        - estimated_state
        - operational_model
        - desired_motion
        - desired_wrench
        - measured_wrench
        output_ports:
        - generalized_force
        - operational_force
        - null_space_force
        - status

    Every tick (1/rate seconds) it evaluates the kinematics at the current state (poses, J, J̇v)
    and Drake's bias term b(q, v), takes the dynamic coefficients Λ̂, J̄, N_T, p̂ from the
    estimator's `operational_model`, and computes

        F*_m = ẍ_d + K_p e + K_v (ẋ_d − ẋ) [+ K_i ∫e dt]  motion, e = [log(R_d Rᵀ); p_d − p]
        F*_f = −K_vf ẋ                                   damping in the force directions
        F    = Λ̂ (Ω F*_m + Ω̄ F*_f) + Ω̄ [F_d + K_f (F_d − F_s)] + μ̂ + p̂      eq. (4), (6)
        Γ    = Jᵀ F + N_T (g + b − k_vn A v)                                 eq. (3), (9), (10)

    with μ̂ = J̄ᵀ b − Λ̂ J̇v, so that Jᵀ(J̄ᵀ b + p̂) + N_T (b + g) = b + g: gravity and the
    Coriolis/centrifugal torques are compensated in every direction, including those the
    singularity bound leaves to N_T. For a non-redundant arm away from singularities N_T = 0 and
    Γ = Jᵀ F. Eq. (6) is written here
    in the expanded form of the paper's ref. [7] (Khatib 1987): Ω and Ω̄ select the accelerations
    F*, which Λ̂ then turns into forces, and the compensation μ̂ + p̂ acts in every direction, so
    that the arm's weight does not load the force loop. Fig. 2 evaluates the
    Coriolis/centrifugal coefficients at the low rate; here b(q, v) comes from Drake's recursive
    Newton–Euler at the servo rate, because it costs about one Jacobian, less than contracting the
    n×n×n coefficient tensor, and keeps the estimator O(n³).

    Port layouts (k operational frames, m stacked directions, n velocities):
        desired_motion: 24 per frame, R_WD (9, row-major), p_WD (3, m), V_WD (6), A_WD (6).
        desired_wrench, measured_wrench: 6 per frame, the wrench the effector exerts on its
            environment at the operational point, [τ; f] in world (N·m, N).
        generalized_force: Γ, n (N, N·m), held between ticks.
        operational_force: F, m.
        null_space_force: N_T (g − k_vn A v) (n), the part of Γ in the null space (eq. 9, 10), for
            a system that replaces Jᵀ F (the allocator) to add; zero for a non-redundant arm.
        status: bit 0 torque saturation, bit 1 a non-finite input was met and the last finite
            command held (the plant never receives NaN), bit 2 the singularity bound acted in the
            estimator's model, bit 3 contact lost (the force-direction speed guard clipped a push).

    Args:
        plant: a finalized MultibodyPlant of the robot (the controller's model; kinematics).
        frames: the operational frames, the same list as the estimator's.
        config: rates, gains, specification matrices.
    """

    def __init__(
        self,
        *,
        plant,
        frames: list[OperationalFrameConfig],
        config: OperationalSpaceServoConfig,
        augmented_object: bool = False,
        load_inertia=None,
    ):
        super().__init__()
        if not (np.isfinite(config.rate) and config.rate > 0):
            raise ValueError(f"servo.rate={config.rate!r} must be a positive number of Hz")
        if not np.isfinite(config.null_space_damping) or config.null_space_damping < 0:
            raise ValueError(f"servo.null_space_damping={config.null_space_damping!r} must be >= 0")
        if config.compiled not in COMPILED_SETTINGS:
            raise ValueError(f"servo.compiled={config.compiled!r} is not one of {', '.join(COMPILED_SETTINGS)}")
        if not (config.force_speed_limit > 0):  # inf is allowed: no guard
            raise ValueError(f"servo.force_speed_limit={config.force_speed_limit!r} must be positive m/s (or inf)")
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._frames = OperationalFrames(plant, frames)
        self._config = dataclasses.replace(config)
        self._augmented = bool(augmented_object)
        if self._augmented and any(
            not np.array_equal(self._frames.rows(k), self._frames.rows(0)) for k in range(self._frames.num_frames)
        ):
            raise ValueError("an augmented object's frames must all have the object's directions")
        if load_inertia is not None and not self._augmented:
            raise ValueError("load_inertia is the held object's: it needs augmented_object=True")
        self._load = None if load_inertia is None else np.array(load_inertia, dtype=float).reshape(6, 6)
        self._gravity = np.asarray(plant.gravity_field().gravity_vector(), dtype=float)
        # Frames with a task of their own: every frame, or the object's operational frame alone.
        task_frames = 1 if self._augmented else self._frames.num_frames
        self._task_frames = task_frames
        tasks = config.tasks_of_frames(task_frames)
        m_stacked = self._frames.num_directions
        m = self._frames.slices[task_frames - 1].stop  # the directions that have references
        n = plant.num_velocities()
        self._n = n
        self._nq = plant.num_positions()
        self._m = m
        self._m_stacked = m_stacked
        self._Kp = np.zeros((m, m))
        self._Kv = np.zeros((m, m))
        self._Kf = np.zeros((m, m))
        self._Kvf = np.zeros((m, m))
        self._Ki = np.zeros((m, m))
        self._integral_limit = np.zeros(m)
        self._Omega = np.zeros((m, m))
        self._Omega_bar = np.zeros((m, m))
        self._has_force = False
        guard_axes = []  # unit vectors, stacked operational coordinates, of translational force axes
        for k, task in enumerate(tasks):
            rpy = np.asarray(task.task_frame_rpy, dtype=float)
            if rpy.shape != (3,) or not np.all(np.isfinite(rpy)):
                raise ValueError(f"servo.tasks[{k}].task_frame_rpy={task.task_frame_rpy!r} is not 3 finite angles")
            R_WT = frame_rotation(rpy)
            rows = self._frames.rows(k)
            directions = [SPATIAL_DIRECTIONS[i] for i in rows]
            s = self._frames.slices[k]
            for name, target in (
                ("kp", self._Kp),
                ("kv", self._Kv),
                ("kf", self._Kf),
                ("kvf", self._Kvf),
                ("ki", self._Ki),
            ):
                target[s, s] = _gain_matrix(getattr(task, name), f"servo.tasks[{k}].{name}", R_WT, rows)
            limit = np.abs(np.diag(_gain_matrix(task.integral_limit, f"servo.tasks[{k}].integral_limit", R_WT, rows)))
            self._integral_limit[s] = limit
            for direction in task.force_directions:
                direction_indices([direction])  # names the bad value
            Omega, Omega_bar = specification_matrices(R_WT, task.force_directions, directions)
            self._Omega[s, s] = Omega
            self._Omega_bar[s, s] = Omega_bar
            self._has_force = self._has_force or bool(task.force_directions)
            for direction in task.force_directions:
                index = SPATIAL_DIRECTIONS.index(direction)
                if index < 3:
                    continue  # the speed guard bounds translations only
                axis = np.zeros(m)
                axis[s] = np.where(rows >= 3, R_WT[np.clip(rows - 3, 0, 2), index - 3], 0.0)
                guard_axes.append(axis)
        if self._has_force and self._augmented:
            raise ValueError("servo.tasks[0].force_directions: force control of an augmented object is not supported")
        # Rows of the 6-per-frame wrench ports that the stacked operational vector keeps.
        self._wrench_rows = np.concatenate([6 * k + self._frames.rows(k) for k in range(task_frames)])
        self._motion_rows = np.concatenate(
            [DESIRED_MOTION_SIZE * k + 12 + self._frames.rows(k) for k in range(task_frames)]
        )
        self._acceleration_rows = self._motion_rows + 6
        # Integral action acts in the motion directions only (Ω K_i), and only where asked for.
        self._Omega_Ki = self._Omega @ self._Ki
        self._integral_on = bool(np.any(self._Omega_Ki))
        self._Omega_Ki_pinv = np.linalg.pinv(self._Omega_Ki) if self._integral_on else None
        self._Omega_Kp = self._Omega @ self._Kp
        self._Omega_Kv = self._Omega @ self._Kv
        self._damping = self._Omega_Kv + self._Omega_bar @ self._Kvf
        self._full_pose = m == 6 and task_frames == 1
        self._zero_wrench = np.zeros(6 * task_frames)
        self._Omega_bar_gain = self._Omega_bar @ (np.eye(m) + self._Kf)
        self._Omega_bar_Kf = self._Omega_bar @ self._Kf
        self._guard_axes = np.array(guard_axes) if np.isfinite(config.force_speed_limit) else np.zeros((0, m))
        self._guard_acceleration = np.array(  # k_vf,e v_max per axis, m/s²
            [axis @ self._Kvf @ axis * config.force_speed_limit for axis in self._guard_axes]
        )

        self._torque_lower, self._torque_upper, _ = joint_effort_limits(plant)
        self._saturate = bool(config.saturate_torques) and bool(np.any(np.isfinite(self._torque_upper)))
        finite_lower = np.where(np.isfinite(self._torque_lower), self._torque_lower, -1e300)
        finite_upper = np.where(np.isfinite(self._torque_upper), self._torque_upper, 1e300)
        self._torque_middle = 0.5 * (finite_lower + finite_upper)
        self._torque_half_range = 0.5 * (finite_upper - finite_lower)

        k = task_frames
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=plant.num_multibody_states())
        self._model_port = self.DeclareAbstractInputPort(
            "operational_model", AbstractValue.Make(OperationalSpaceModel.placeholder(n, m_stacked))
        )
        self._desired_motion_port = self.DeclareVectorInputPort(name="desired_motion", size=DESIRED_MOTION_SIZE * k)
        self._desired_wrench_port = self.DeclareVectorInputPort(name="desired_wrench", size=6 * k)
        self._measured_wrench_port = self.DeclareVectorInputPort(name="measured_wrench", size=6 * k)
        torque_index = self.DeclareDiscreteState(n)
        force_index = self.DeclareDiscreteState(m)
        status_index = self.DeclareDiscreteState(1)
        self._torque_index, self._force_index, self._status_index = (
            int(torque_index),
            int(force_index),
            int(status_index),
        )
        self.DeclareStateOutputPort("generalized_force", torque_index)
        self.DeclareStateOutputPort("operational_force", force_index)
        null_space_index = self.DeclareDiscreteState(n)
        self._null_space_index = int(null_space_index)
        self.DeclareStateOutputPort("null_space_force", null_space_index)
        self.DeclareStateOutputPort("status", status_index)
        self._integral_index = int(self.DeclareDiscreteState(m)) if self._integral_on else None
        self._dynamics_index = None
        if self._augmented:
            dynamics_index = self.DeclareDiscreteState(m_stacked)
            self._dynamics_index = int(dynamics_index)
            self.DeclareStateOutputPort("effector_dynamics", dynamics_index)
        # The first command is computed in Drake's unrestricted initialization phase, before the
        # discrete one, so that systems downstream (the allocator) initialize from it; it uses
        # the estimator's model as constructed (at the controller plant's default configuration,
        # the scenario's initial one).
        self._compiled = self._make_compiled_law(plant, frames)
        self._tick = self._update if self._compiled is None else self._make_compiled_update()
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / config.rate, 0.0, self._tick)

    # ---- compiled tick (systems/compiled_kernel.py): the same law as CalcControl, in C --------
    def _make_compiled_law(self, plant, frames):
        if self._config.compiled == "never":
            return None
        kernel = load_kernel(plant, frames)
        if kernel is None:
            return None
        m = self._m
        integral = {
            "Omega_Ki": self._Omega_Ki,
            "Omega_Ki_pinv": self._Omega_Ki_pinv if self._integral_on else np.zeros((m, m)),
            "integral_limit": self._integral_limit,
            "integral_on": float(self._integral_on),
            "rate": self._config.rate,
        }
        limits = {
            "torque_lower": self._torque_lower,
            "torque_upper": self._torque_upper,
            "torque_middle": self._torque_middle,
            "torque_half_range": self._torque_half_range,
            "null_space_damping": self._config.null_space_damping,
            "saturate": float(self._saturate),
        }
        if self._augmented:
            parameters = {
                "Kp": self._Kp,
                "Kv": self._Kv,
                **integral,
                **limits,
                "has_load": float(self._load is not None),
                "load_inertia": np.zeros((6, 6)) if self._load is None else self._load,
                "gravity": self._gravity,
            }
            return CompiledServoLaw(kernel, parameters, num_task_frames=1, augmented=True)
        count = len(self._guard_axes)
        guard_axes = np.zeros((m, m))
        guard_axes[:count] = np.reshape(self._guard_axes, (count, m))
        guard_acceleration = np.zeros(m)
        guard_acceleration[:count] = self._guard_acceleration
        parameters = {
            "Kp": self._Kp,
            "Kv": self._Kv,
            "Omega": self._Omega,
            "Omega_Kp": self._Omega_Kp,
            "Omega_Kv": self._Omega_Kv,
            "damping": self._damping,
            "Omega_bar_gain": self._Omega_bar_gain,
            "Omega_bar_Kf": self._Omega_bar_Kf,
            **integral,
            "guard_axes": guard_axes,
            "guard_acceleration": guard_acceleration,
            "guard_count": float(count),
            "has_force": float(self._has_force),
            **limits,
        }
        return CompiledServoLaw(kernel, parameters, num_task_frames=self._task_frames)

    @property
    def compiled(self) -> bool:
        """Whether the tick runs in a compiled kernel (see OperationalSpaceServoConfig.compiled)."""
        return self._compiled is not None

    def _make_compiled_update(self):
        """The periodic update through the kernel: one Eval per input, one kernel call writing
        the discrete state in place. It runs at every tick, so every name is bound here once:
        each pybind call costs ~2 µs, each Python attribute lookup a fraction of that."""
        tick = self._compiled.tick_into
        state, model, motion = self._state_port.Eval, self._model_port.Eval, self._desired_motion_port.Eval
        torque, force, status, null_space = (
            self._torque_index,
            self._force_index,
            self._status_index,
            self._null_space_index,
        )
        integral, dynamics = self._integral_index, self._dynamics_index
        scratch_integral, scratch_dynamics = self._compiled.scratch_integral, self._compiled.scratch_dynamics
        if self._has_force:
            wrench, measured = self._desired_wrench_port.Eval, self._measured_wrench_port.Eval
        else:
            zero = self._zero_wrench

            def wrench(context):
                return zero

            measured = wrench
        if integral is None and dynamics is None and not self._has_force:

            def update(context, discrete_state):
                get = discrete_state.get_mutable_value
                tick(
                    state(context),
                    model(context),
                    motion(context),
                    zero,
                    zero,
                    get(torque),
                    get(force),
                    get(status),
                    get(null_space),
                    scratch_integral,
                    scratch_dynamics,
                )

            return update

        def update(context, discrete_state):
            get = discrete_state.get_mutable_value
            tick(
                state(context),
                model(context),
                motion(context),
                wrench(context),
                measured(context),
                get(torque),
                get(force),
                get(status),
                get(null_space),
                scratch_integral if integral is None else get(integral),  # ∫e, advanced in place
                scratch_dynamics if dynamics is None else get(dynamics),
            )

        return update

    # ---- end of the compiled tick ----------------------------------------------------------------

    # Port getters, Drake style.
    def get_estimated_state_input_port(self):
        return self._state_port

    def get_operational_model_input_port(self):
        return self._model_port

    def get_desired_motion_input_port(self):
        return self._desired_motion_port

    def get_desired_wrench_input_port(self):
        return self._desired_wrench_port

    def get_measured_wrench_input_port(self):
        return self._measured_wrench_port

    def get_generalized_force_output_port(self):
        return self.GetOutputPort("generalized_force")

    def get_operational_force_output_port(self):
        return self.GetOutputPort("operational_force")

    def get_null_space_force_output_port(self):
        return self.GetOutputPort("null_space_force")

    def get_status_output_port(self):
        return self.GetOutputPort("status")

    def get_effector_dynamics_output_port(self):
        """An augmented object's effectors' own dynamics a_i (stacked); only in that mode."""
        return self.GetOutputPort("effector_dynamics")

    @property
    def operational_frames(self) -> OperationalFrames:
        return self._frames

    @property
    def torque_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self._torque_lower.copy(), self._torque_upper.copy()

    @property
    def task_frame_count(self) -> int:
        """Frames with references of their own: all of them, or one for an augmented object."""
        return self._task_frames

    @property
    def augmented_object(self) -> bool:
        return self._augmented

    @property
    def has_force_control(self) -> bool:
        return self._has_force

    def specification(self) -> tuple[np.ndarray, np.ndarray]:
        """(Ω, Ω̄) of eq. (6) over the stacked operational directions, world coordinates."""
        return self._Omega.copy(), self._Omega_bar.copy()

    def gains(self) -> dict[str, np.ndarray]:
        """K_p, K_v, K_f, K_vf, K_i over the stacked operational directions, world coordinates."""
        return {
            "kp": self._Kp.copy(),
            "kv": self._Kv.copy(),
            "kf": self._Kf.copy(),
            "kvf": self._Kvf.copy(),
            "ki": self._Ki.copy(),
        }

    @property
    def has_integral_action(self) -> bool:
        return self._integral_on

    def CalcControl(
        self, *, x, model: OperationalSpaceModel, desired_motion, desired_wrench, measured_wrench, integral=None
    ):
        """The servo law for one tick: (Γ, F, status, a). Pure in its arguments.

        F is the operational force (F⊕ for an augmented object); status holds the bits
        STATUS_TORQUE_SATURATED and STATUS_CONTACT_LOST of this tick (true when any is set); a is,
        for an augmented object, each effector's own dynamics (stacked), else None. `integral` is
        ∫e dt (m) where the tasks have integral action.
        """
        Gamma, F, status, a, _ = self._control(
            x=x,
            model=model,
            desired_motion=desired_motion,
            desired_wrench=desired_wrench,
            measured_wrench=measured_wrench,
            integral=integral,
        )
        return Gamma, F, status, a

    def IntegrateError(self, integral: np.ndarray, error: np.ndarray, saturated: bool) -> np.ndarray:
        """∫e dt after one tick, with anti-windup: it stops while the torques saturate, and
        |Ω K_i ∫e| stays within integral_limit in every direction."""
        if saturated:
            return integral
        integral = integral + error / self._config.rate
        acceleration = self._Omega_Ki @ integral
        bounded = np.clip(acceleration, -self._integral_limit, self._integral_limit)
        if np.any(bounded != acceleration):
            integral = self._Omega_Ki_pinv @ bounded
        return integral

    def _control(self, *, x, model, desired_motion, desired_wrench, measured_wrench, integral):
        plant, context, frames = self._plant, self._plant_context, self._frames
        plant.SetPositionsAndVelocities(context, x)
        v = x[self._nq :]
        J = frames.jacobian(context)
        Jdot_v = frames.bias_acceleration(context)
        b = plant.CalcBiasTerm(context)
        xdot = J @ v
        if self._full_pose:
            R_WE, p_WO = frames.pose(context, 0)
            error = np.empty(6)
            error[:3] = rotation_error(desired_motion[0:9].reshape(3, 3), R_WE)
            error[3:] = desired_motion[9:12] - p_WO
        else:
            error = np.empty(self._m)
            for k in range(self._task_frames):
                R_WE, p_WO = frames.pose(context, k)
                base = DESIRED_MOTION_SIZE * k
                e6 = np.empty(6)
                e6[:3] = rotation_error(desired_motion[base : base + 9].reshape(3, 3), R_WE)
                e6[3:] = desired_motion[base + 9 : base + 12] - p_WO
                error[frames.slices[k]] = e6[frames.rows(k)]
        if self._augmented:
            xdot = xdot[: self._m]  # the object's velocity, through the first grasp
        if self._full_pose:
            xdot_d, xddot_d = desired_motion[12:18], desired_motion[18:24]
        else:
            xdot_d = desired_motion[self._motion_rows]
            xddot_d = desired_motion[self._acceleration_rows]
        if self._has_force:
            # Ω F*_m + Ω̄ F*_f, with F*_f = −K_vf ẋ.
            F_star = self._Omega @ xddot_d + self._Omega_Kp @ error + self._Omega_Kv @ xdot_d - self._damping @ xdot
        else:
            F_star = xddot_d + self._Kp @ error + self._Kv @ (xdot_d - xdot)
        if integral is not None and self._integral_on:
            F_star = F_star + self._Omega_Ki @ integral
        if self._augmented:
            return (*self._augmented_control(context, model, J, Jdot_v, b, F_star, v), error)
        # F = Λ̂ (F* − J̇v) + J̄ᵀ b + p̂: eq. (4) with μ̂ = J̄ᵀ b − Λ̂ J̇v.
        F = model.Lambda @ (F_star - Jdot_v) + model.Jbar.T @ b + model.p
        status = 0
        if self._has_force:
            # Ω̄ [F_d + K_f (F_d − F_s)], eq. (6).
            F_d, F_s = desired_wrench[self._wrench_rows], measured_wrench[self._wrench_rows]
            F += self._Omega_bar_gain @ F_d - self._Omega_bar_Kf @ F_s
            if len(self._guard_axes):
                F, status = self._guarded(F, model, F_d, F_s)
        Gamma = J.T @ F  # eq. (3)
        if model.has_null_space:
            # N_T (g + b − k_vn A v), eq. (9), (10): with Jᵀ J̄ᵀ (b + g) above, all of b and g are
            # compensated, also in the directions the singularity bound leaves to the null space.
            Gamma += self.CalcNullSpaceForce(model, v, b)
        Gamma, saturated = self._saturated(Gamma)
        return Gamma, F, status | (STATUS_TORQUE_SATURATED if saturated else 0), None, error

    def _guarded(self, F, model, F_d, F_s):
        """The speed guard of the force-controlled translations (see `force_speed_limit`).

        Along each axis e the force loop applies, as a pure force, the net force
        r = eᵀ(Ω̄[F_d + K_f(F_d − F_s)] − F_s) beyond the surface's reaction. It accelerates the tip
        along e by at most r eᵀΛ⁻¹e (Λ⁻¹ = J A⁻¹ Jᵀ, the exact inverse inertia; the motion loop
        holding the other directions lowers it toward r/λ_e), against the loop's damping k_vf ẋ_e:
        the tip's speed stays within v_max while |r| eᵀΛ⁻¹e ≤ k_vf v_max. Where contact is lost
        (the measured force along e is less than half the set-point's) and |r| is larger, the axis
        is velocity controlled at v_max instead: the loop's force along e is replaced by e eᵀF_s
        (the reaction, balanced) plus Λ̂ e k_vf v_max sign(r), so that with F*_f = −K_vf ẋ the model
        gives ẍ_e = k_vf (v_max sign(r) − ẋ_e) and no other acceleration. Returns the guarded F and
        STATUS_CONTACT_LOST when the guard acted.
        """
        status = 0
        loop = self._Omega_bar_gain @ F_d - self._Omega_bar_Kf @ F_s
        for axis, acceleration in zip(self._guard_axes, self._guard_acceleration):
            setpoint, reaction = float(axis @ F_d), float(axis @ F_s)
            if abs(reaction) >= 0.5 * abs(setpoint) and reaction * setpoint >= 0:
                continue  # in contact: the force loop alone
            push = float(axis @ loop) - reaction
            J_axis = model.J.T @ axis
            if abs(push) * float(J_axis @ model.A_inv @ J_axis) <= acceleration:
                continue  # slow enough
            F = F + axis * (reaction - float(axis @ loop)) + (model.Lambda @ axis) * math.copysign(acceleration, push)
            status = STATUS_CONTACT_LOST
        return F, status

    def CalcNullSpaceForce(
        self, model: OperationalSpaceModel, v: np.ndarray, b: np.ndarray | None = None
    ) -> np.ndarray:
        """N_T (g + b − k_vn A v), eq. (9), (10), with b = b(q, v) the bias term at the state (the
        part of b that J̄ᵀ b leaves to the null space where the singularity bound acts; None
        leaves it out); zero for a non-redundant arm."""
        if not model.has_null_space:
            return np.zeros(self._n)
        force = model.N_T_g - self._config.null_space_damping * (model.N_T_A @ v)
        if b is not None:
            force = force + model.N_T @ b
        return force

    def _saturated(self, Gamma):
        if self._saturate and (np.abs(Gamma - self._torque_middle) > self._torque_half_range).any():
            return np.minimum(np.maximum(Gamma, self._torque_lower), self._torque_upper), True
        return Gamma, False

    def _augmented_control(self, context, model, J, Jdot_v, b, F_star, v):
        """Eq. (14) for an object held by N effectors, all of whose frames are its point O.

        Each effector contributes its own dynamics a_i = Λ_i (F* − J̇_i v) + J̄_iᵀ b + p_i (its share
        of Λ⊕ F* + μ⊕ + p⊕), the load needs F_L = Λ_L F* + μ_L + p_L, and F⊕ = Σ_i a_i + F_L
        (Theorem 2). Γ without an allocator: a_i through each effector, F_L through the first.
        """
        frames, N, m = self._frames, self._frames.num_frames, self._m
        a = model.Lambda @ (np.tile(F_star, N) - Jdot_v) + model.Jbar.T @ b + model.p
        F_plus = a.reshape(N, m).sum(axis=0)
        Gamma = J.T @ a
        if self._load is not None:
            rows = frames.rows(0)
            R_WO, _ = frames.pose(context, 0)
            V_WO = self._frame0_velocity(context)
            star = np.zeros(6)
            star[rows] = F_star
            F_load = load_wrench(self._load, R_WO, V_WO[:3], star, self._gravity)[rows]
            F_plus = F_plus + F_load
            Gamma = Gamma + J[:m].T @ F_load
        if model.has_null_space:
            # N_T (g + b − k_vn A v), eq. (9), (10): with Jᵀ J̄ᵀ (b + g) above, all of b and g are
            # compensated, also in the directions the singularity bound leaves to the null space.
            Gamma += self.CalcNullSpaceForce(model, v, b)
        Gamma, saturated = self._saturated(Gamma)
        return Gamma, F_plus, STATUS_TORQUE_SATURATED if saturated else 0, a

    def _frame0_velocity(self, context) -> np.ndarray:
        """V_WO = [ω; v] of the object's point O through the first grasp, full 6-vector."""
        return self._frames.full_jacobian(context, 0) @ self._plant.GetVelocities(context)

    def _initialize(self, context, state):
        self._update(context, state.get_mutable_discrete_state())

    def _update(self, context, discrete_state):
        if self._compiled is not None:
            self._tick(context, discrete_state)
            return
        x = self._state_port.Eval(context)
        if not math.isfinite(x.sum()):
            # pydrake's state setters raise SystemExit on NaN: hold the last command.
            discrete_state.get_mutable_value(self._status_index)[0] = STATUS_NON_FINITE_HELD
            return
        if self._has_force:
            desired_wrench = self._desired_wrench_port.Eval(context)
            measured_wrench = self._measured_wrench_port.Eval(context)
        else:
            desired_wrench = measured_wrench = self._zero_wrench
        integral = None
        if self._integral_on:
            integral = context.get_discrete_state(self._integral_index).get_value()
        model = self._model_port.Eval(context)
        Gamma, F, status_bits, effector_dynamics, error = self._control(
            x=x,
            model=model,
            desired_motion=self._desired_motion_port.Eval(context),
            desired_wrench=desired_wrench,
            measured_wrench=measured_wrench,
            integral=integral,
        )
        # A non-finite desired motion or wrench makes Γ non-finite: hold the last command.
        if math.isfinite(Gamma.sum() + F.sum()):
            discrete_state.get_mutable_value(self._torque_index)[:] = Gamma
            discrete_state.get_mutable_value(self._force_index)[:] = F
            if effector_dynamics is not None:
                discrete_state.get_mutable_value(self._dynamics_index)[:] = effector_dynamics
            if self._integral_on:
                discrete_state.get_mutable_value(self._integral_index)[:] = self.IntegrateError(
                    integral, error, bool(status_bits & STATUS_TORQUE_SATURATED)
                )
            # For a system that replaces Jᵀ F (the allocator): N_T (g − k_vn A v). The allocator's
            # split is tested with this term; N_T b there is left for a later change (see README).
            null_space = self.CalcNullSpaceForce(model, x[self._nq :])
            if math.isfinite(null_space.sum()):
                discrete_state.get_mutable_value(self._null_space_index)[:] = null_space
            status = status_bits
        else:
            status = STATUS_NON_FINITE_HELD
        if model.bounded:
            status |= STATUS_SINGULARITY_BOUNDED
        discrete_state.get_mutable_value(self._status_index)[0] = status
