"""DynamicParameterEstimator: the low-rate level of the two-level architecture (Fig. 2)."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue

from opspace.systems.compiled_kernel import COMPILED_SETTINGS, load_kernel
from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.operational_space import OperationalSpaceModel, operational_space_model


@dataclasses.dataclass
class DynamicParameterEstimatorConfig:
    """Settings of the dynamic-parameter evaluation level.

    The singularity bound (`systems.operational_space`): rotational rows of J are scaled by a
    characteristic length L, so that the scaled Λ_s is an effective mass in kg in every direction;
    Λ is exact wherever no effective mass of Λ_s exceeds M_max, and within that neighbourhood of a
    singularity Λ_s is bounded by M_max, continuously. By default M_max = m / δ² with m the moving
    mass of the model and δ = `singularity_distance`: the effective mass of a direction that a
    singularity removes grows like m / d² with d the dimensionless distance to it, so the bound acts
    within roughly d < δ (measured: on 2.3 % of 2000 uniformly random PUMA 560 configurations and 3.5 %
    of UR5 ones for δ = 0.02, see reports/singularity_study.py).

    Attributes:
        rate: update rate, Hz. The model is held constant between updates.
        max_effective_inertia: M_max, kg; 0 (default) derives it as m / singularity_distance².
        singularity_distance: δ, dimensionless, when max_effective_inertia is 0.
        characteristic_length: L, m; 0 (default) derives it from the model as the length of the
            kinematic chain to the operational point (`OperationalFrames.chain_length`).
        compiled: "auto": the model (A, J, g and every term of `operational_space_model`) comes
            from the kernel compiled from the controller plant (`systems/compiled_kernel.py`) in
            one call, when one can be had, else from Drake and numpy, logged; "never": always
            from Drake and numpy.
    """

    rate: float = 100.0
    max_effective_inertia: float = 0.0
    singularity_distance: float = 0.02
    characteristic_length: float = 0.0
    compiled: str = "auto"

    def validate(self) -> None:
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"estimator.rate={self.rate!r} must be a positive number of Hz")
        if not (np.isfinite(self.max_effective_inertia) and self.max_effective_inertia >= 0):
            raise ValueError(
                f"estimator.max_effective_inertia={self.max_effective_inertia!r} must be positive kg (0: derived)"
            )
        if not (np.isfinite(self.singularity_distance) and self.singularity_distance > 0):
            raise ValueError(f"estimator.singularity_distance={self.singularity_distance!r} must be positive")
        if not (np.isfinite(self.characteristic_length) and self.characteristic_length >= 0):
            raise ValueError(
                f"estimator.characteristic_length={self.characteristic_length!r} must be positive metres (0: derived)"
            )
        if self.compiled not in COMPILED_SETTINGS:
            raise ValueError(f"estimator.compiled={self.compiled!r} is not one of {', '.join(COMPILED_SETTINGS)}")


def moving_mass(plant) -> float:
    """The total mass of the bodies of `plant` that are not welded to the world, kg."""
    from pydrake.multibody.tree import BodyIndex

    welded = {body.index() for body in plant.GetBodiesWeldedTo(plant.world_body())}
    return float(
        sum(
            plant.get_body(BodyIndex(i)).default_mass() for i in range(plant.num_bodies()) if BodyIndex(i) not in welded
        )
    )


def singularity_bound(plant, frames: OperationalFrames, config: DynamicParameterEstimatorConfig) -> tuple[float, float]:
    """(M_max in kg, L in m) of the singularity bound, as configured or derived from the model."""
    length = config.characteristic_length or frames.chain_length()
    if not length > 0:
        raise ValueError("estimator.characteristic_length=0: the model has no length to derive it from; set it (m)")
    mass = config.max_effective_inertia or moving_mass(plant) / config.singularity_distance**2
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"estimator.max_effective_inertia={config.max_effective_inertia!r}: set it (kg)")
    return float(mass), float(length)


class DynamicParameterEstimator(LeafSystemWithoutWitnesses):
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

    Raises:
        ValueError: a bad setting, named as in the scenario (`estimator.X`).
    """

    def __init__(self, *, plant, frames: list[OperationalFrameConfig], config: DynamicParameterEstimatorConfig):
        super().__init__()
        config.validate()
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()
        self._frames = OperationalFrames(plant, frames)
        self._config = dataclasses.replace(config)
        self._max_effective_inertia, self._length = singularity_bound(plant, self._frames, config)
        self._epsilon = 1.0 / self._max_effective_inertia
        self._row_scale = np.where(self._frames.rotational_rows(), self._length, 1.0)
        self._num_positions = plant.num_positions()
        nx = plant.num_multibody_states()
        self._kernel = None
        if config.compiled == "auto":
            self._kernel = load_kernel(plant, frames, setting="estimator.compiled")
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=nx)
        initial = self._evaluate(0.0, plant.GetPositionsAndVelocities(self._plant_context))
        model_index = self.DeclareAbstractState(AbstractValue.Make(initial))
        self._model_index = int(model_index)
        self.DeclareStateOutputPort("operational_model", model_index)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / config.rate, 0.0, self._update)

    @property
    def operational_frames(self) -> OperationalFrames:
        return self._frames

    @property
    def plant(self):
        return self._plant

    @property
    def max_effective_inertia(self) -> float:
        """M_max of the singularity bound, kg (as configured or derived)."""
        return self._max_effective_inertia

    @property
    def characteristic_length(self) -> float:
        """L, m, by which rotational rows are scaled before the bound (as configured or derived)."""
        return self._length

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
            model = self._kernel.operational_model(time, q, self._epsilon, self._row_scale)
            if model is not None:
                return model
        context = self._plant_context
        self._plant.SetPositions(context, x[: self._num_positions])
        A = self._plant.CalcMassMatrix(context)
        J = self._frames.jacobian(context)
        g = -self._plant.CalcGravityGeneralizedForces(context)
        return operational_space_model(
            time=time, q=x[: self._num_positions], A=A, J=J, g=g, epsilon=self._epsilon, row_scale=self._row_scale
        )

    def _update(self, context, state):
        x = self._state_port.Eval(context)
        if not np.isfinite(x).all():
            return  # keep the last model: a NaN state must not reach the servo's coefficients
        state.get_mutable_abstract_state(self._model_index).set_value(self._evaluate(context.get_time(), x))
