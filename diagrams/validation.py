"""Checks a scenario before anything is built or simulated, each failure a `ValueError` naming the
setting as the user wrote it (`robots[0].X_WB.rotation.deg`, `servo.rate`):

- `check_numbers`: every number in the scenario, found by walking its dataclass tree, is finite
  (and every pose fixed and a proper rotation);
- `check_models`: the robot and object files load into a MultibodyPlant, have something to
  control, physically valid inertias, initial positions within the joint limits, and the frames
  and joints the scenario names;
- `check_work`: the periodic updates, logged samples and memory a run asks for, estimated before
  it starts, are within `WorkLimits` (which the command line's `--max-ticks`/`--max-memory`
  raise).
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import re

import numpy as np

# Fields where an infinite value has a meaning (no limit).
ALLOWED_INFINITE = frozenset({"default_effort_limit", "force_speed_limit"})

# How far (rad or m) an initial position may lie outside its joint's limits: rounding in a file.
INITIAL_POSITION_TOLERANCE = 1e-6


def _fields(value):
    """(name, value) of a dataclass's or a Drake schema struct's fields; None for other values."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [(field.name, getattr(value, field.name)) for field in dataclasses.fields(value)]
    names = getattr(type(value), "__fields__", None)
    if isinstance(names, tuple) and all(hasattr(n, "name") for n in names):
        return [(n.name, getattr(value, n.name)) for n in names]
    return None


def check_numbers(value, path: str = "") -> None:
    """Raises ValueError naming the dotted path of the first non-finite number below `value`.

    Walks dataclasses, Drake's schema structs (Transform, Rotation, MultibodyPlantConfig, model
    directives), lists, dicts and arrays; a `Rotation`'s variant is named as written in YAML
    (`X_WB.rotation.deg`, not `.value.deg`). Every pose (anything with `IsDeterministic`) must be
    fixed and its rotation proper.
    """
    if value is None or isinstance(value, (bool, str)):
        return
    if isinstance(value, (int, float, np.floating, np.integer)):
        if not math.isfinite(value) and path.rsplit(".", 1)[-1] not in ALLOWED_INFINITE:
            raise ValueError(f"{path}={float(value)!r} is not finite")
        return
    if isinstance(value, np.ndarray):
        for i, item in enumerate(value.reshape(-1)):
            if not np.isfinite(item):
                raise ValueError(f"{path}={value.tolist()!r} is not finite (entry {i})")
        return
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            if isinstance(item, (int, float)) and not isinstance(item, bool) and not math.isfinite(item):
                raise ValueError(f"{path}={list(value)!r} is not finite (entry {i})")
            check_numbers(item, f"{path}[{i}]")
        return
    if isinstance(value, dict):
        for key, item in value.items():
            check_numbers(item, f"{path}[{key!r}]")
        return
    fields = _fields(value)
    if fields is None:
        return
    for name, item in fields:
        if name == "value" and type(value).__name__ == "Rotation":
            check_numbers(item, path)  # the variant (!Rpy, !AngleAxis) is written as a tag
        else:
            check_numbers(item, f"{path}.{name}" if path else name)
    if hasattr(value, "IsDeterministic") and hasattr(value, "GetDeterministicValue"):
        if not value.IsDeterministic():
            raise ValueError(f"{path} is a random distribution: give a fixed value")
        fixed = value.GetDeterministicValue()
        rotation = getattr(fixed, "rotation", None)
        if callable(rotation) and not rotation().IsValid():
            raise ValueError(f"{path}.rotation is not a rotation (an !AngleAxis axis of zero length?)")


# MultibodyPlantConfig's choices (Drake 1.51); Drake refuses others only once it builds the plant.
_PLANT_CHOICES = {
    "contact_model": ("point", "hydroelastic", "hydroelastic_with_fallback"),
    "discrete_contact_approximation": ("", "tamsi", "sap", "similar", "lagged"),
    "contact_surface_representation": ("triangle", "polygon"),
}


def check_plant(config, setting: str = "plant") -> None:
    """The simulated plant's MultibodyPlantConfig, checked as Drake would when it builds it."""
    for name, choices in _PLANT_CHOICES.items():
        if getattr(config, name) not in choices:
            raise ValueError(
                f"{setting}.{name}={getattr(config, name)!r} is not one of {', '.join(map(repr, choices))}"
            )
    for name in ("penetration_allowance", "stiction_tolerance"):
        if not getattr(config, name) > 0:
            raise ValueError(f"{setting}.{name}={getattr(config, name)!r} must be positive")
    if not config.sap_near_rigid_threshold >= 0:
        raise ValueError(f"{setting}.sap_near_rigid_threshold={config.sap_near_rigid_threshold!r} must be >= 0")


@dataclasses.dataclass
class WorkLimits:
    """What a run may ask for before it is refused (the command line's --max-ticks, --max-memory).

    Attributes:
        max_ticks: periodic updates in all: plant steps, servo, estimator, allocator and
            null-space ticks, and logged samples (each logger's).
        max_memory_mb: the estimated memory of the logs and the sampled references, MB.
    """

    max_ticks: float = 5e6
    max_memory_mb: float = 2000.0


# Bytes held per logged number: the logger's storage (grown by doubling), its copy in the log
# dictionary, and the arrays derived from it (collect_log).
_BYTES_PER_LOGGED_NUMBER = 8 * 4
# desired_motion numbers per servo tick and frame, in the sampled C++ trajectory source (values
# and the polynomial's coefficients).
_REFERENCE_NUMBERS_PER_TICK = 2 * 24


def estimate_work(scenario, *, num_positions: int, num_velocities: int) -> tuple[list, float]:
    """([(ticks, setting, value), ...] per periodic source, estimated memory in MB) of a run."""
    duration = scenario.duration
    sources = [
        (duration / scenario.plant.time_step, "plant.time_step", scenario.plant.time_step),
        (duration * scenario.servo.rate, "servo.rate", scenario.servo.rate),
        (duration * scenario.estimator.rate, "estimator.rate", scenario.estimator.rate),
    ]
    num_frames = max(len(scenario.operational_frames), len(scenario.object.grasps) if scenario.object else 0, 1)
    samples = duration / scenario.logging.period + 1
    num_loggers = 5 + (scenario.dextrous is not None) + 4 * (scenario.object is not None)
    # The log samples every plant step by default: a tiny plant step is then what asks for them.
    log_setting = "plant.time_step" if scenario.logging.period == scenario.plant.time_step else "logging.period"
    sources.append((samples * num_loggers, log_setting, scenario.logging.period))
    # Logged numbers per sample: the state, Γ (twice with the null space or the allocator), the
    # operational force and wrenches (6 per frame, several signals), the references and errors.
    width = num_positions + num_velocities + 3 * num_velocities + 6 * 8 * num_frames + 8
    memory = samples * width * _BYTES_PER_LOGGED_NUMBER
    reference_ticks = min(duration, max_key_pose_time(scenario)) * scenario.servo.rate + 2
    memory += reference_ticks * num_frames * _REFERENCE_NUMBERS_PER_TICK * 8
    return sources, memory / 1e6


def max_key_pose_time(scenario) -> float:
    return max((key.time for t in scenario.trajectories for key in t.key_poses), default=0.0)


def check_work(scenario, limits: WorkLimits, *, num_positions: int, num_velocities: int) -> None:
    """Refuses a run whose estimated updates or memory pass `limits`, naming the largest term."""
    sources, memory_mb = estimate_work(scenario, num_positions=num_positions, num_velocities=num_velocities)
    total = sum(ticks for ticks, _, _ in sources)
    ticks, setting, value = max(sources, key=lambda source: source[0])
    if total > limits.max_ticks:
        raise ValueError(
            f"{setting}={value!r} with duration={scenario.duration!r}: the run needs {total:.3g} periodic updates "
            f"({ticks:.3g} from {setting}), more than the limit {limits.max_ticks:.3g} (raise it with --max-ticks)"
        )
    if memory_mb > limits.max_memory_mb:
        log_setting = "plant.time_step" if scenario.logging.period == scenario.plant.time_step else "logging.period"
        raise ValueError(
            f"{log_setting}={scenario.logging.period!r} with duration={scenario.duration!r}: the run's logs need "
            f"about {memory_mb:.4g} MB, more than the limit {limits.max_memory_mb:.4g} MB (raise it with --max-memory)"
        )


def _first_line(error: Exception) -> str:
    lines = [line for line in str(error).strip().splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


def _check_inertias(plant, instances, setting: str, file: str) -> None:
    """Drake only warns about these; a negative mass or an invalid inertia makes no physics."""
    for instance in instances:
        for index in plant.GetBodyIndices(instance):
            body = plant.get_body(index)
            M = body.default_spatial_inertia()
            mass = M.get_mass()
            if not (math.isfinite(mass) and mass >= 0):
                raise ValueError(f"{setting}.file={file!r}: link {body.name()!r} has mass {mass!r} kg (must be >= 0)")
            if not M.IsPhysicallyValid():
                moments = np.linalg.eigvalsh(M.CalcRotationalInertia().CopyToFullMatrix3())
                raise ValueError(
                    f"{setting}.file={file!r}: link {body.name()!r} has an inertia that is not physically valid "
                    f"(principal moments {np.round(moments, 6).tolist()} kg·m² must be >= 0, each at most the sum "
                    "of the other two)"
                )


def _check_initial_positions(plant, instance, config, setting: str) -> None:
    if not config.initial_positions or len(config.initial_positions) != plant.num_positions(instance):
        return  # the count is checked where the positions are applied
    order = list(plant.GetPositionsFromArray(instance, np.arange(plant.num_positions(), dtype=float)).astype(int))
    for joint_index in plant.GetJointIndices(instance):
        joint = plant.get_joint(joint_index)
        lower, upper = joint.position_lower_limits(), joint.position_upper_limits()
        for i in range(joint.num_positions()):
            position = order.index(joint.position_start() + i)
            value = config.initial_positions[position]
            if value < lower[i] - INITIAL_POSITION_TOLERANCE or value > upper[i] + INITIAL_POSITION_TOLERANCE:
                raise ValueError(
                    f"{setting}.initial_positions[{position}]={value!r} is outside the limits "
                    f"[{lower[i]:.6g}, {upper[i]:.6g}] of joint {joint.name()!r}"
                )


class _DrakeWarnings(logging.Handler):
    """Collects what Drake's parser logs while a model loads (it only warns about bad inertias,
    then substitutes a placeholder inertia)."""

    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())

    def __enter__(self):
        logging.getLogger("drake").addHandler(self)
        return self

    def __exit__(self, *exc):
        logging.getLogger("drake").removeHandler(self)


def _refuse_bad_inertia(messages, setting: str, file: str) -> None:
    for message in messages:
        if "inertia" not in message.lower():
            continue
        match = re.search(r":(\d+): warning: (.*)", message, re.DOTALL)
        line, text = (match[1], match[2]) if match else (None, message)
        text = re.sub(r"Failure at \S+ in \w+\(\): ", "", " ".join(text.split()))
        text = re.sub(r"The rotational inertia \[.*\] did not pass the test CouldBePhysicallyValid\(\)\. ", "", text)
        where = f", line {line}" if line else ""
        raise ValueError(f"{setting}.file={file!r}{where}: the mass or inertia is not physically valid ({text})")


def _load_robot(config, setting: str):
    """The robot alone in a plant without geometry; Drake's refusals named by the file setting."""
    from pydrake.multibody.plant import MultibodyPlant

    from opspace.diagrams.robot import add_robot

    plant = MultibodyPlant(time_step=0.0)
    try:
        with _DrakeWarnings() as warnings:
            instance = add_robot(plant, config, with_geometry=False, setting=setting)
        _refuse_bad_inertia(warnings.messages, setting, config.file)
        plant.Finalize()
    except RuntimeError as error:
        raise ValueError(f"{setting}.file={config.file!r}: {_first_line(error)}") from None
    return plant, instance


def check_models(scenario):
    """Loads every model the scenario names and checks what a simulation would trip over later.

    Returns:
        (num_positions, num_velocities) of the robots together, for `check_work`.
    """
    from opspace.diagrams.robot import add_object, make_controller_plant
    from opspace.systems.operational_frames import resolve_frame
    from opspace.systems.operational_space import direction_indices

    if scenario.name in (".", "..") or "/" in scenario.name or "\0" in scenario.name:
        raise ValueError(f"name={scenario.name!r} must be usable as a folder name")
    for k, config in enumerate(scenario.robots):
        setting = f"robots[{k}]"
        if not (config.default_effort_limit > 0):
            raise ValueError(f"{setting}.default_effort_limit={config.default_effort_limit!r} must be positive")
        plant, instance = _load_robot(config, setting)
        if plant.num_velocities(instance) == 0:
            raise ValueError(f"{setting}.file={config.file!r} has no moving joint: there is nothing to control")
        if plant.num_actuated_dofs(instance) == 0:
            raise ValueError(
                f"{setting}.file={config.file!r} has no actuated joint"
                + (" (and robots[k].add_missing_actuators is false)" if not config.add_missing_actuators else "")
            )
        _check_inertias(plant, [instance], setting, config.file)
        _check_initial_positions(plant, instance, config, setting)
        if config.sensor_joint and not plant.HasJointNamed(config.sensor_joint, instance):
            raise ValueError(f"{setting}.sensor_joint={config.sensor_joint!r} is not a joint of {config.file!r}")
    try:
        plant = make_controller_plant(scenario.robots)
    except RuntimeError as error:
        raise ValueError(f"robots: {_first_line(error)}") from None
    for k, frame in enumerate(scenario.operational_frames):
        where = f"operational_frames[{k}]"
        for name in ("offset", "rpy"):
            if len(getattr(frame, name)) != 3:
                raise ValueError(f"{where}.{name}={getattr(frame, name)!r} must have 3 values")
        try:
            resolve_frame(plant, frame.frame, frame.model_instance)
        except ValueError as error:  # "frame=... is not ..." or "model_instance=... is not ..."
            raise ValueError(f"{where}.{error}") from None
        try:
            direction_indices(frame.directions)
        except ValueError as error:
            raise ValueError(f"{where}.directions: {error}") from None
    for k, task in enumerate(scenario.servo.tasks):
        try:
            if task.force_directions:
                direction_indices(task.force_directions)
        except ValueError as error:
            raise ValueError(f"servo.tasks[{k}].force_directions: {error}") from None
    model_error = getattr(scenario, "controller_model", None)
    if model_error is not None:
        from pydrake.multibody.tree import BodyIndex

        links = {plant.get_body(BodyIndex(i)).name() for i in range(plant.num_bodies())}
        for link in model_error.link_scales:
            if link not in links:
                raise ValueError(f"controller_model.link_scales[{link!r}]: {link!r} is not a link of the robots")
        for k, payload in enumerate(model_error.unknown_payloads):
            try:
                resolve_frame(plant, payload.frame, payload.robot)
            except ValueError as error:
                raise ValueError(f"controller_model.unknown_payloads[{k}].{error}") from None
    held = scenario.object
    if held is not None:
        from pydrake.multibody.plant import MultibodyPlant

        object_plant = MultibodyPlant(time_step=0.0)
        try:
            with _DrakeWarnings() as warnings:
                body = add_object(object_plant, held, with_geometry=False)
            _refuse_bad_inertia(warnings.messages, "object", held.file)
            object_plant.Finalize()
        except RuntimeError as error:
            raise ValueError(f"object.file={held.file!r}: {_first_line(error)}") from None
        if not body.default_mass() > 0:
            raise ValueError(f"object.file={held.file!r}: its body has mass {body.default_mass()!r} kg (must be > 0)")
        _check_inertias(object_plant, [body.model_instance()], "object", held.file)
        try:
            direction_indices(held.directions)
        except ValueError as error:
            raise ValueError(f"object.directions: {error}") from None
        for k, grasp in enumerate(held.grasps):
            try:
                resolve_frame(plant, grasp.frame, grasp.robot)
            except ValueError as error:
                raise ValueError(f"object.grasps[{k}].{error}") from None
    _check_controller_systems(scenario, plant)
    return plant.num_positions(), plant.num_velocities()


def _check_controller_systems(scenario, plant) -> None:
    """Constructs the controller's systems on its model, as the builder does
    (`diagrams.builder.controller_systems`), for their own checks of their configuration (gains,
    rates, joints, bounds), without the simulated plant."""
    from opspace.diagrams.builder import controller_systems

    controller_systems(scenario, plant)


@contextlib.contextmanager
def _quietly():
    """The builder loads the same files again and logs what it does then: the checks stay silent
    (Drake's warnings still reach `_DrakeWarnings`, which listens on Drake's own logger)."""
    opspace, drake = logging.getLogger("opspace"), logging.getLogger("drake")
    saved = opspace.disabled, drake.propagate
    opspace.disabled, drake.propagate = True, False
    try:
        yield
    finally:
        opspace.disabled, drake.propagate = saved


def preflight(scenario, limits: WorkLimits | None = None) -> None:
    """All of the above, in order; what `run_scenario` does before it builds anything."""
    from opspace.diagrams.scenario import validate_scenario

    validate_scenario(scenario)  # starts with check_numbers; also for a Scenario made in code
    with _quietly():
        nq, nv = check_models(scenario)
    check_work(scenario, limits or WorkLimits(), num_positions=nq, num_velocities=nv)
