"""DynamicParameterEstimator: the low-rate level of the two-level architecture (Fig. 2)."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from systems.compiled_kernel import COMPILED_SETTINGS, load_kernel
from systems.operational_frames import OperationalFrameConfig, OperationalFrames
from systems.operational_space import OperationalSpaceModel, operational_space_model


@dataclasses.dataclass
class DynamicParameterEstimatorConfig:
    """Settings of the dynamic-parameter evaluation level.

    Attributes:
        rate: update rate, Hz. The model is held constant between updates.
        max_effective_inertia: bound on every eigenvalue of Λ (kg, or kg·m² for rotations); the
            singularity threshold ε = 1/max_effective_inertia of `bounded_inverse`.
        compiled: "auto": the model (A, J, g and every term of `operational_space_model`) comes
            from the kernel compiled from the controller plant (`systems/compiled_kernel.py`) in
            one call, when one can be had, else from Drake and numpy, logged; "never": always
            from Drake and numpy.
    """

    rate: float = 100.0
    max_effective_inertia: float = 500.0
    compiled: str = "auto"

    def validate(self) -> None:
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"estimator.rate={self.rate!r} must be a positive number of Hz")
        if not (np.isfinite(self.max_effective_inertia) and self.max_effective_inertia > 0):
            raise ValueError(f"estimator.max_effective_inertia={self.max_effective_inertia!r} must be positive")
        if self.compiled not in COMPILED_SETTINGS:
            raise ValueError(f"estimator.compiled={self.compiled!r} is not one of {', '.join(COMPILED_SETTINGS)}")


class DynamicParameterEstimator(LeafSystem):
    """Evaluates the operational-space model (J, Λ, J̄, N_T, g, p) at a low rate and holds it.

    .. pydrake_system::

        name: DynamicParameterEstimator
        input_ports:
        - estimated_state
        output_ports:
        - operational_model

    The model is the abstract state of this system, an `OperationalSpaceModel`: it is evaluated at
    initialization and then by a periodic unrestricted update every 1/rate seconds, and the output
    port is that state, so it changes only at update times. Updates run before the servo's
    discrete updates at the same instant, so a servo tick that coincides with an update uses it.

    It forms J̄ = A⁻¹ Jᵀ Λ (eq. 8) and N_T = I − Jᵀ J̄ᵀ explicitly. The paper's implementation
    avoided that (its control vector was arranged so that J̄ never appears), because evaluating it
    per servo tick was costly in 1988. Here it is evaluated once per estimator update, at the
    cost of two n×m products, and holding N_T (and N_T g, N_T A) lets the servo and the
    DextrousNullSpace project null-space torques (eq. 9, 10, 13) with one matrix product a tick.

    The estimator owns its model of the robot (`plant`), which may differ from the simulated plant
    (a perturbed mass, a missing tool): its dynamic coefficients are the servo's estimates Λ̂, p̂.

    Args:
        plant: a finalized MultibodyPlant of the robot alone (the controller's model).
        frames: the operational frames, stacked in this order.
        config: rate and singularity bound.
    """

    def __init__(self, *, plant, frames: list[OperationalFrameConfig], config: DynamicParameterEstimatorConfig):
        super().__init__()
        config.validate()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._frames = OperationalFrames(plant, frames)
        self._config = dataclasses.replace(config)
        self._epsilon = 1.0 / config.max_effective_inertia
        self._num_positions = plant.num_positions()
        nx = plant.num_multibody_states()
        self._kernel = None
        if config.compiled == "auto":
            self._kernel = load_kernel(plant, frames, setting="estimator.compiled")
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=nx)
        initial = self._evaluate(0.0, plant.GetPositionsAndVelocities(self._plant_context))
        self._model_index = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclareStateOutputPort("operational_model", self._model_index)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / config.rate, 0.0, self._update)

    @property
    def operational_frames(self) -> OperationalFrames:
        return self._frames

    @property
    def plant(self):
        return self._plant

    @property
    def config(self) -> DynamicParameterEstimatorConfig:
        return dataclasses.replace(self._config)

    def get_estimated_state_input_port(self):
        return self._state_port

    def get_operational_model_output_port(self):
        return self.get_output_port(0)

    @property
    def compiled(self) -> bool:
        """Whether the model comes from a compiled kernel (see the config's `compiled`)."""
        return self._kernel is not None

    def _evaluate(self, time: float, x: np.ndarray) -> OperationalSpaceModel:
        q = x[: self._num_positions]
        if self._kernel is not None:
            model = self._kernel.operational_model(time, q, self._epsilon)
            if model is not None:
                return model
        context = self._plant_context
        self._plant.SetPositions(context, x[: self._num_positions])
        A = self._plant.CalcMassMatrix(context)
        J = self._frames.jacobian(context)
        g = -self._plant.CalcGravityGeneralizedForces(context)
        return operational_space_model(time=time, q=x[: self._num_positions], A=A, J=J, g=g, epsilon=self._epsilon)

    def _update(self, context, state):
        x = self._state_port.Eval(context)
        if not np.all(np.isfinite(x)):
            return  # keep the last model: a NaN state must not reach the servo's coefficients
        state.get_mutable_abstract_state(int(self._model_index)).set_value(self._evaluate(context.get_time(), x))
