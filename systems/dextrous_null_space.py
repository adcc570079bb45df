"""DextrousNullSpace: dextrous dynamic coordination of a macro/micro manipulator (eq. 11-13)."""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue

from opspace.systems.joints import joint_effort_limits, one_dof_joint_indices
from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_space import (
    OperationalSpaceModel,
    joint_limit_potential_gradient,
    mid_range_potential_gradient,
    pseudo_inverse_null_space_projector,
)

PROJECTORS = ("dynamically_consistent", "pseudo_inverse")


@dataclasses.dataclass
class DextrousNullSpaceConfig:
    """Null-space torques: mid-range attraction and joint-limit avoidance.

    The dissipative torque −k_vn A v of eq. (10) is the servo's (`servo.null_space_damping`);
    the update rate is the servo's too (the system's `rate` argument).

    Attributes:
        joints: the joints the potential of eq. (11) sums over: the micro-manipulator's (or, for
            a posture task, any joints). Empty: every joint.
        k_d: the gain k_d of eq. (11), N·m/rad² (N/m² for prismatic joints): V = k_d Σ (q_i − c_i)².
        center: the c_i; empty: the mid-range (q̄_i + q_i)/2 of each joint, as in eq. (11).
        joint_limit_gain: η of the joint-limit potential ½ η (1/ρ − 1/ρ₀)², N·m·rad (0: off); its
            push on a joint is capped at that joint's effort limit.
        joint_limit_distance: ρ₀, the distance to a limit within which that potential acts, rad.
        projector: "dynamically_consistent" (eq. 13, I − Jᵀ J̄ᵀ) or "pseudo_inverse" (I − J⁺J,
            which ignores the dynamics; for comparison only).
    """

    joints: list[str] = dataclasses.field(default_factory=list)
    k_d: float = 10.0
    center: list[float] = dataclasses.field(default_factory=list)
    joint_limit_gain: float = 0.0
    joint_limit_distance: float = 0.1
    projector: str = "dynamically_consistent"


class DextrousNullSpace(LeafSystemWithoutWitnesses):
    """Joint torques from the null space associated with J̄ that keep the micro joints dextrous.

    .. pydrake_system::

        name: DextrousNullSpace
        input_ports:
        - estimated_state
        - operational_model
        output_ports:
        - generalized_force

    Every tick it evaluates Γ₀ = −∇V_dextrous (eq. 11, 12) − ∇V_limits and outputs
    Γ_nd = N_T Γ₀ (eq. 13), with N_T = I − Jᵀ J̄ᵀ from the estimator's model, so that the torques
    change the configuration without accelerating the effector. Its output is added to the
    servo's torque in the diagram.

    Args:
        plant: the controller's model of the robot (joint names, position limits).
        config: gains, joints, projector.
        rate: update rate, Hz: the servo's (a scenario's `servo.rate`).
    """

    def __init__(self, *, plant, config: DextrousNullSpaceConfig, rate: float = 1000.0):
        super().__init__()
        for name in ("k_d", "joint_limit_gain", "joint_limit_distance"):
            value = getattr(config, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"dextrous.{name}={value!r} must be a finite non-negative number")
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise ValueError(f"DextrousNullSpace rate={rate!r} must be a positive number of Hz")
        if config.joint_limit_gain > 0 and config.joint_limit_distance <= 0:
            raise ValueError(f"dextrous.joint_limit_distance={config.joint_limit_distance!r} must be positive")
        if config.projector not in PROJECTORS:
            raise ValueError(f"dextrous.projector={config.projector!r} is not one of {', '.join(PROJECTORS)}")
        self._config = dataclasses.replace(config)
        nq, nv = plant.num_positions(), plant.num_velocities()
        if nq != nv:
            raise ValueError(
                "DextrousNullSpace needs a robot whose positions are its velocities (no ball/floating joints)"
            )
        lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        if config.joints:
            self._indices = one_dof_joint_indices(plant, config.joints, setting="dextrous.joints")
        else:
            self._indices = np.arange(nq)
        indices = self._indices
        self._lower, self._upper = lower[self._indices], upper[self._indices]
        if config.center:
            center = np.asarray(config.center, dtype=float)
            if center.shape != self._indices.shape or not np.all(np.isfinite(center)):
                raise ValueError(f"dextrous.center={config.center!r} needs one finite value per joint ({len(indices)})")
        else:
            if not (np.all(np.isfinite(self._lower)) and np.all(np.isfinite(self._upper))):
                raise ValueError("dextrous.center is empty but some of the joints have no finite limits")
            center = 0.5 * (self._lower + self._upper)
        self._center = center
        # The joint-limit push never exceeds the joint's effort limit: near (or past) a limit the
        # potential's gradient grows without bound.
        _, effort, _ = joint_effort_limits(plant)
        self._push_limit = effort[self._indices]
        self._limits_on = config.joint_limit_gain > 0 and bool(
            np.all(np.isfinite(self._lower)) and np.all(np.isfinite(self._upper))
        )
        self._nq = nq
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=nq + nv)
        self._model_port = self.DeclareAbstractInputPort(
            "operational_model", AbstractValue.Make(OperationalSpaceModel.placeholder(nv, 1))
        )
        index = self.DeclareDiscreteState(nv)
        self._torque_index = int(index)
        self.DeclareStateOutputPort("generalized_force", index)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / rate, 0.0, self._update)

    def get_estimated_state_input_port(self):
        return self._state_port

    def get_operational_model_input_port(self):
        return self._model_port

    def get_generalized_force_output_port(self):
        return self.get_output_port(0)

    @property
    def joint_indices(self) -> np.ndarray:
        return self._indices.copy()

    @property
    def center(self) -> np.ndarray:
        return self._center.copy()

    def CalcNullSpaceTorque(self, x: np.ndarray, model: OperationalSpaceModel) -> np.ndarray:
        """Γ_nd = N Γ₀ for state x and the estimator's model (pure in its arguments)."""
        config = self._config
        q = x[: self._nq]
        gradient = np.zeros(self._nq)
        q_joints = q[self._indices]
        gradient[self._indices] = mid_range_potential_gradient(q_joints, center=self._center, gain=config.k_d)
        if self._limits_on:
            push = joint_limit_potential_gradient(
                q_joints,
                lower=self._lower,
                upper=self._upper,
                gain=config.joint_limit_gain,
                distance=config.joint_limit_distance,
            )
            gradient[self._indices] += np.clip(push, -self._push_limit, self._push_limit)
        Gamma0 = -gradient  # eq. (12)
        if config.projector == "dynamically_consistent":
            return model.N_T @ Gamma0  # eq. (13)
        return pseudo_inverse_null_space_projector(model.J) @ Gamma0

    def _update(self, context, discrete_state):
        x = self._state_port.Eval(context)
        if not math.isfinite(x.sum()):
            return  # hold the last torque
        torque = self.CalcNullSpaceTorque(x, self._model_port.Eval(context))
        if math.isfinite(torque.sum()):
            discrete_state.get_mutable_value(self._torque_index)[:] = torque
