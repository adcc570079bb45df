"""The typed scenario: what a run simulates, loaded from YAML with Drake's `yaml_load_typed`.

A scenario file is a YAML map whose keys are the fields of `Scenario`; an unknown key is an
error, a missing one keeps its default. `--set dotted.key=value` overrides apply on top.
"""

import copy
import dataclasses
import math
import pathlib
import typing

from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from systems.allocator import AugmentedObjectAllocatorConfig
from systems.dextrous_null_space import DextrousNullSpaceConfig
from systems.estimator import DynamicParameterEstimatorConfig
from systems.operational_frames import OperationalFrameConfig
from systems.servo import OperationalSpaceServoConfig

SCENARIO_DIR = pathlib.Path(__file__).resolve().parent / "scenarios"


@dataclasses.dataclass
class RobotConfig:
    """The robot: any URDF or SDFormat file, and how it stands in the world.

    Attributes:
        name: model instance name.
        file: a `package://` URI, an absolute path, or a path relative to the scenario file.
        package_paths: extra packages, name -> folder holding its package.xml (or its root).
        base_frame: the frame welded to the world; empty: the model's root link, unless the model
            already welds itself to the world.
        X_WB: pose of base_frame in the world.
        initial_positions: q at t = 0 (all joints); empty: the model's defaults.
        sensor_joint: name of the fixed joint between flange and tool whose reaction wrench is the
            wrist force/torque measurement; empty when the robot has no wrist sensor.
        add_missing_actuators: give every non-fixed joint without an actuator one (logged), with
            the model file's effort limit where it states one.
        default_effort_limit: effort limit (N·m or N) of an added actuator whose joint states none.
    """

    name: str = "robot"
    file: str = ""
    package_paths: dict[str, str] = dataclasses.field(default_factory=dict)
    base_frame: str = ""
    X_WB: Transform = dataclasses.field(default_factory=Transform)
    initial_positions: list[float] = dataclasses.field(default_factory=list)
    sensor_joint: str = ""
    add_missing_actuators: bool = True
    default_effort_limit: float = math.inf


@dataclasses.dataclass
class GraspConfig:
    """A rigid grasp: effector frame F of a robot holds the object.

    Attributes:
        robot: the `name` of one of the scenario's robots.
        frame: the effector frame F of that robot.
        X_FO: pose of the object's operational frame O in F at the grasp.
    """

    robot: str = ""
    frame: str = ""
    X_FO: Transform = dataclasses.field(default_factory=Transform)


@dataclasses.dataclass
class ObjectConfig:
    """An object held rigidly by several effectors: the augmented object of Theorem 2.

    The simulated plant holds it with one weld constraint per grasp (Drake's SAP solver); its
    initial pose follows from the first grasp at the robots' initial configuration. The
    controller knows its spatial inertia (Λ_L of Theorem 2, μ_L, p_L) from the model file.

    Attributes:
        name: model instance name.
        file: a `package://` URI or path of a model with one body.
        X_BO: the operational frame O in the object's body frame.
        directions: the object's operational directions (Drake's order, in world).
        grasps: one per effector; N = len(grasps).
    """

    name: str = "object"
    file: str = ""
    X_BO: Transform = dataclasses.field(default_factory=Transform)
    directions: list[str] = dataclasses.field(default_factory=lambda: ["wx", "wy", "wz", "vx", "vy", "vz"])
    grasps: list[GraspConfig] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class PayloadConfig:
    """A rigid payload the simulated robot carries and the controller's model does not know.

    Attributes:
        robot: the `name` of one of the scenario's robots.
        frame: the frame of that robot it is welded to.
        mass: kg.
        p_FCm: its centre of mass in that frame, m.
        radius: it is a solid sphere of this radius (rotational inertia ⅖ m r², and its picture), m.
    """

    robot: str = ""
    frame: str = ""
    mass: float = 1.0
    p_FCm: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.03


@dataclasses.dataclass
class ControllerModelConfig:
    """How the controller's model of the robots differs from the simulated robots.

    The simulated plant always loads the robots' files as they are; the controller's model
    (`diagrams.robot.make_controller_plant`) loads them with every link's inertial scaled as
    below, so a run measures what an imperfect model costs. The default is a perfect model.

    Attributes:
        mass_scale: every link's mass in the controller's model is the file's times this.
        inertia_scale: every link's rotational inertia about its centre of mass, times this.
        link_scales: link name -> [mass scale, inertia scale], on top of the two above (every
            robot's link of that name).
        random_error: on top, each link's mass and inertia are scaled by independent draws,
            uniform in [1 − x, 1 + x] (x = 0.2: ±20 %), in the robots' and the files' order.
        seed: the seed of those draws: the same seed gives the same model.
        unknown_payloads: payloads the simulated robots carry that the model leaves out.
    """

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    link_scales: dict[str, list[float]] = dataclasses.field(default_factory=dict)
    random_error: float = 0.0
    seed: int = 0
    unknown_payloads: list[PayloadConfig] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class SensorsConfig:
    """What the controller measures: the simulated state and wrist wrenches, with seeded noise.

    Every draw is a function of the seed and the servo tick alone (the measurement of a tick is
    the same whoever reads it, and the same in every run with that seed). The logs keep the true
    state.

    Attributes:
        seed: the noise's seed.
        position_noise: standard deviation of the joint position noise, rad (m for prismatic joints).
        velocity_noise: standard deviation of the joint velocity noise, rad/s (m/s).
        encoder_resolution: joint positions are quantised to this step (an encoder's count),
            after the noise, rad (m); 0: not quantised.
        wrench_noise: standard deviations of the wrist wrench noise, [torque (N·m), force (N)].
    """

    seed: int = 0
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    encoder_resolution: float = 0.0
    wrench_noise: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])


@dataclasses.dataclass
class KeyPose:
    """One key pose of the operational point's desired motion.

    Attributes:
        time: arrival time, s.
        xyz: position of the operational point in world, m.
        rpy: orientation of the operational frame in world, roll-pitch-yaw, rad; null keeps the
            previous key pose's orientation.
    """

    time: float = 0.0
    xyz: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy: list[float] | None = None


@dataclasses.dataclass
class TrajectoryConfig:
    """Desired motion of one operational frame: rest-to-rest minimum-jerk moves between key poses.

    Attributes:
        start_at_initial_pose: prepend the operational frame's pose at the initial configuration,
            at t = 0, so the motion starts where the robot is.
        key_poses: the following key poses.
    """

    start_at_initial_pose: bool = True
    key_poses: list[KeyPose] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class WrenchSetpoint:
    """Desired wrench the effector exerts on its environment, [τ; f] in world (N·m, N)."""

    time: float = 0.0
    wrench: list[float] = dataclasses.field(default_factory=lambda: [0.0] * 6)


@dataclasses.dataclass
class ForceConfig:
    """Desired wrench of one operational frame, linearly interpolated between set-points."""

    setpoints: list[WrenchSetpoint] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class LoggingConfig:
    """Attributes: period: sampling period of every logged signal, s."""

    period: float = 0.002


@dataclasses.dataclass
class MetricsConfig:
    """How metrics.json summarises a run.

    Attributes:
        force_settle_time: the force error is measured from this long after the last wrench
            set-point on (the holding phase), s.
    """

    force_settle_time: float = 0.5


@dataclasses.dataclass
class Scenario:
    """A complete run: plant, robot, environment, controller and task.

    Attributes:
        name: short name (the built-in scenario's file stem).
        description: one sentence for `opspace list` and the report.
        duration: simulated time, s.
        plant: Drake's MultibodyPlantConfig of the simulated plant (must be discrete).
        robots: the robots; the controller's model holds all of them, in this order.
        object: an object the robots hold together (the augmented object), or none.
        directives: Drake model directives for the environment (a table, objects).
        operational_frames: the operational frames the controller acts on (with an object: empty,
            the frames are the object's operational point O through each grasp).
        estimator: the low-rate dynamic parameter level.
        servo: the high-rate servo level.
        dextrous: null-space torques of dextrous dynamic coordination (eq. 11-13), or none.
        allocator: with an object, the minimum-effort split of F⊕ among the effectors (a QP);
            none: each effector applies its own share Λ_i (F* − J̇_i v) + J̄_iᵀ b + p_i.
        trajectories: one per operational frame, in order.
        forces: desired wrenches, one per operational frame with force directions (or none).
        controller_model: errors of the controller's model of the robots (robustness studies).
        sensors: noise and quantisation of what the controller measures (robustness studies).
        logging: what the run records.
        metrics: how the run is summarised.
    """

    name: str = ""
    description: str = ""
    duration: float = 1.0
    plant: MultibodyPlantConfig = dataclasses.field(
        default_factory=lambda: MultibodyPlantConfig(time_step=0.001, discrete_contact_approximation="sap")
    )
    robots: list[RobotConfig] = dataclasses.field(default_factory=list)
    object: typing.Optional[ObjectConfig] = None
    directives: list[ModelDirective] = dataclasses.field(default_factory=list)
    operational_frames: list[OperationalFrameConfig] = dataclasses.field(default_factory=list)
    estimator: DynamicParameterEstimatorConfig = dataclasses.field(default_factory=DynamicParameterEstimatorConfig)
    servo: OperationalSpaceServoConfig = dataclasses.field(default_factory=OperationalSpaceServoConfig)
    dextrous: typing.Optional[DextrousNullSpaceConfig] = None
    allocator: typing.Optional[AugmentedObjectAllocatorConfig] = None
    trajectories: list[TrajectoryConfig] = dataclasses.field(default_factory=list)
    forces: list[ForceConfig] = dataclasses.field(default_factory=list)
    controller_model: ControllerModelConfig = dataclasses.field(default_factory=ControllerModelConfig)
    sensors: SensorsConfig = dataclasses.field(default_factory=SensorsConfig)
    logging: LoggingConfig = dataclasses.field(default_factory=LoggingConfig)
    metrics: MetricsConfig = dataclasses.field(default_factory=MetricsConfig)


# The order of `opspace list` and of the report: as the framework builds up.
_BUILTIN_ORDER = (
    "puma_free_motion",
    "puma_surface_force",
    "iiwa_redundant",
    "macro_micro_planar",
    "macro_micro_spatial",
    "dual_puma_object",
    "triple_planar_object",
    "dual_arm_gripper_object",
    "tree_five_link",
    "torso_bimanual",
    "torso_bimanual_object",
)


def builtin_scenarios() -> dict[str, pathlib.Path]:
    """Name -> file of every built-in scenario."""
    paths = {path.stem: path for path in SCENARIO_DIR.glob("*.yaml")}
    order = [name for name in _BUILTIN_ORDER if name in paths] + sorted(set(paths) - set(_BUILTIN_ORDER))
    return {name: paths[name] for name in order}


def load_scenario(name_or_file: str, overrides: typing.Sequence[str] = ()) -> Scenario:
    """Loads a built-in scenario by name, or a YAML file, then applies `key.path=value` overrides.

    Raises:
        ValueError: an unknown scenario, a missing file, an unknown key, a bad override, or a
            value that fails validation; the message names the bad value.
    """
    builtins = builtin_scenarios()
    if name_or_file in builtins:
        path = builtins[name_or_file]
    else:
        path = pathlib.Path(name_or_file)
        if not path.exists():
            known = ", ".join(builtins)
            if path.suffix in (".yaml", ".yml") or "/" in name_or_file:
                raise ValueError(f"scenario file {name_or_file!r} does not exist")
            raise ValueError(f"scenario={name_or_file!r} is neither a built-in scenario ({known}) nor a file")
    text = path.read_text()
    try:
        import yaml

        tree = yaml.load(text, Loader=_drake_yaml_loader()) or {}
    except Exception as error:  # a YAML syntax error
        raise ValueError(f"scenario file {str(path)!r} is not valid YAML: {_first_line(error)}") from None
    if not isinstance(tree, dict):
        raise ValueError(f"scenario file {str(path)!r} does not hold a YAML map")
    base_tree = copy.deepcopy(tree)
    for override in overrides:
        _apply_override(tree, override)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=_dump_tree(tree))
    except Exception as error:
        for override in overrides:  # name the override that breaks it, if one does
            single = copy.deepcopy(base_tree)
            _apply_override(single, override)
            if _load_error(Scenario, single) is not None:
                raise ValueError(f"--set {override}: {_first_line(_load_error(Scenario, single))}") from None
        where = _locate_error(Scenario, tree)
        raise ValueError(f"scenario {str(path)!r}: {where}{_first_line(error)}") from None
    if not scenario.name:
        scenario.name = path.stem
    _resolve_relative_paths(scenario, path.parent)
    validate_scenario(scenario)
    return scenario


def save_scenario(scenario: Scenario, path: pathlib.Path) -> None:
    path.write_text(yaml_dump_typed(scenario))


def _load_error(schema, tree) -> Exception | None:
    try:
        yaml_load_typed(schema=schema, data=_dump_tree(tree))
    except Exception as error:
        return error
    return None


def _locate_error(schema, tree, prefix: str = "") -> str:
    """'key.path: ' of the first field whose value fails to load, found by loading field by field."""
    if not isinstance(tree, dict) or not dataclasses.is_dataclass(schema):
        return f"{prefix}: " if prefix else ""
    hints = typing.get_type_hints(schema)
    for key, value in tree.items():
        if key not in hints or _load_error(schema, {key: value}) is None:
            continue
        field_type = hints[key]
        if dataclasses.is_dataclass(field_type):
            return _locate_error(field_type, value, f"{prefix}{key}.")
        return f"{prefix}{key}: "
    return f"{prefix.rstrip('.')}: " if prefix else ""


def _first_line(error: Exception) -> str:
    text = str(error).strip().splitlines()
    return text[0] if text else type(error).__name__


def _drake_yaml_loader():
    """A PyYAML loader that keeps Drake's tags (!Rpy, !AngleAxis, ...) as tagged maps."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def construct_tagged(loader, tag_suffix, node):
        if isinstance(node, yaml.MappingNode):
            value = loader.construct_mapping(node, deep=True)
        elif isinstance(node, yaml.SequenceNode):
            value = loader.construct_sequence(node, deep=True)
        else:
            value = loader.construct_scalar(node)
        return _Tagged("!" + tag_suffix, value)

    Loader.add_multi_constructor("!", construct_tagged)
    return Loader


class _Tagged:
    def __init__(self, tag, value):
        self.tag = tag
        self.value = value


def _dump_tree(tree) -> str:
    import yaml

    class Dumper(yaml.SafeDumper):
        pass

    def represent_tagged(dumper, data):
        if isinstance(data.value, dict):
            return dumper.represent_mapping(data.tag, data.value)
        if isinstance(data.value, list):
            return dumper.represent_sequence(data.tag, data.value)
        return dumper.represent_scalar(data.tag, data.value)

    Dumper.add_representer(_Tagged, represent_tagged)
    return yaml.dump(tree, Dumper=Dumper, sort_keys=False)


def _apply_override(tree: dict, override: str) -> None:
    """Sets `a.b[2].c=value` (value parsed as YAML) in the scenario's YAML tree."""
    import yaml

    if "=" not in override:
        raise ValueError(f"--set {override!r} is not of the form dotted.key=value")
    key, text = override.split("=", 1)
    try:
        value = yaml.safe_load(text) if text.strip() else ""
    except yaml.YAMLError:
        raise ValueError(f"--set {override!r}: {text!r} is not a YAML value") from None
    parts = parse_key(key, where=f"--set {override!r}")
    node = tree
    for i, part in enumerate(parts[:-1]):
        following = parts[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise ValueError(f"--set {override!r}: index [{part}] is out of range")
            node = node[part]
        else:
            if not isinstance(node, dict):
                raise ValueError(f"--set {override!r}: {part!r} is not a map key here")
            if part not in node or node[part] is None:
                node[part] = [] if isinstance(following, int) else {}
            node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"--set {override!r}: index [{last}] is out of range")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise ValueError(f"--set {override!r}: {last!r} is not a map key here")
        node[last] = value


def parse_key(key: str, *, where: str) -> list[str | int]:
    """`a.b[2].c` -> ["a", "b", 2, "c"]; `where` names the setting in an error."""
    parts = []
    for part in key.strip().split("."):
        while "[" in part:
            head, rest = part.split("[", 1)
            if head:
                parts.append(head)
            if "]" not in rest:
                raise ValueError(f"{where}: [{rest} has no closing bracket")
            index, part = rest.split("]", 1)
            if not index.isdigit():
                raise ValueError(f"{where}: index [{index}] is not a number")
            parts.append(int(index))
        if part:
            parts.append(part)
    if not parts:
        raise ValueError(f"{where} names no key")
    return parts


def _resolve_relative_paths(scenario: Scenario, base: pathlib.Path) -> None:
    def resolve(file: str) -> str:
        if file and "://" not in file and not pathlib.Path(file).is_absolute():
            return str((base / file).resolve())
        return file

    for robot in scenario.robots:
        robot.file = resolve(robot.file)
        robot.package_paths = {name: resolve(folder) for name, folder in robot.package_paths.items()}
    if scenario.object is not None:
        scenario.object.file = resolve(scenario.object.file)


def _check_finite(name: str, values) -> None:
    for i, value in enumerate(values if isinstance(values, (list, tuple)) else [values]):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{name}={values!r} is not finite" + (f" (entry {i})" if isinstance(values, list) else ""))


def validate_scenario(scenario: Scenario) -> None:
    """Checks every number a run depends on; raises ValueError naming the first bad value."""
    _check_finite("duration", scenario.duration)
    if scenario.duration <= 0:
        raise ValueError(f"duration={scenario.duration!r} must be positive")
    if not (math.isfinite(scenario.plant.time_step) and scenario.plant.time_step > 0):
        raise ValueError(f"plant.time_step={scenario.plant.time_step!r} must be positive (a discrete plant)")
    if not scenario.robots:
        raise ValueError("robots is empty: name at least one robot")
    names = [robot.name for robot in scenario.robots]
    if len(set(names)) != len(names):
        raise ValueError(f"robots have repeated names {names}: give each a distinct `name`")
    for k, robot in enumerate(scenario.robots):
        if not robot.file:
            raise ValueError(f"robots[{k}].file is empty: name a URDF or SDFormat file")
        _check_finite(f"robots[{k}].initial_positions", robot.initial_positions)
        _check_finite(f"robots[{k}].X_WB.translation", list(robot.X_WB.translation))
    _validate_robustness(scenario, names)
    if scenario.object is not None:
        if not scenario.object.file:
            raise ValueError("object.file is empty: name the object's model file")
        if len(scenario.object.grasps) < 1:
            raise ValueError("object.grasps is empty: at least one effector must hold the object")
        for k, grasp in enumerate(scenario.object.grasps):
            if grasp.robot not in names:
                raise ValueError(f"object.grasps[{k}].robot={grasp.robot!r} is not one of the robots {names}")
            _check_finite(f"object.grasps[{k}].X_FO.translation", list(grasp.X_FO.translation))
        if scenario.operational_frames:
            raise ValueError("operational_frames must be empty with an object: its frames are the grasps")
        return _validate_task(scenario, num_frames=1)
    if not scenario.operational_frames:
        raise ValueError("operational_frames is empty: name at least one operational frame")
    for k, frame in enumerate(scenario.operational_frames):
        _check_finite(f"operational_frames[{k}].offset", frame.offset)
    _validate_task(scenario, num_frames=len(scenario.operational_frames))


def _validate_robustness(scenario: Scenario, names: list[str]) -> None:
    """The controller_model and sensors sections: scales positive, noise non-negative, payloads."""
    model = scenario.controller_model
    for name in ("mass_scale", "inertia_scale"):
        value = getattr(model, name)
        _check_finite(f"controller_model.{name}", value)
        if value <= 0:
            raise ValueError(f"controller_model.{name}={value!r} must be positive")
    for link, scales in model.link_scales.items():
        _check_finite(f"controller_model.link_scales[{link!r}]", scales)
        if len(scales) != 2 or min(scales) <= 0:
            raise ValueError(
                f"controller_model.link_scales[{link!r}]={scales!r} must be two positive scales [mass, inertia]"
            )
    _check_finite("controller_model.random_error", model.random_error)
    if not 0 <= model.random_error < 1:
        raise ValueError(f"controller_model.random_error={model.random_error!r} must be in [0, 1)")
    for k, payload in enumerate(model.unknown_payloads):
        where = f"controller_model.unknown_payloads[{k}]"
        if payload.robot not in names:
            raise ValueError(f"{where}.robot={payload.robot!r} is not one of the robots {names}")
        for name in ("mass", "radius"):
            _check_finite(f"{where}.{name}", getattr(payload, name))
        if payload.mass < 0 or payload.radius <= 0:
            raise ValueError(f"{where}: mass={payload.mass!r} must be >= 0 and radius={payload.radius!r} positive")
        _check_finite(f"{where}.p_FCm", payload.p_FCm)
        if len(payload.p_FCm) != 3:
            raise ValueError(f"{where}.p_FCm={payload.p_FCm!r} must have 3 values")
    sensors = scenario.sensors
    for name in ("position_noise", "velocity_noise", "encoder_resolution"):
        value = getattr(sensors, name)
        _check_finite(f"sensors.{name}", value)
        if value < 0:
            raise ValueError(f"sensors.{name}={value!r} must be >= 0")
    _check_finite("sensors.wrench_noise", sensors.wrench_noise)
    if len(sensors.wrench_noise) != 2 or min(sensors.wrench_noise) < 0:
        raise ValueError(f"sensors.wrench_noise={sensors.wrench_noise!r} must be two values >= 0 [torque, force]")


def _validate_task(scenario: Scenario, *, num_frames: int) -> None:
    scenario.estimator.validate()
    _check_finite("servo.rate", scenario.servo.rate)
    _check_finite("servo.null_space_damping", scenario.servo.null_space_damping)
    for k, task in enumerate(scenario.servo.tasks):
        for gain in ("kp", "kv", "kf", "kvf", "ki", "integral_limit"):
            _check_finite(f"servo.tasks[{k}].{gain}", getattr(task, gain))
        _check_finite(f"servo.tasks[{k}].task_frame_rpy", task.task_frame_rpy)
    if len(scenario.trajectories) not in (0, num_frames):
        raise ValueError(f"trajectories has {len(scenario.trajectories)} entries for {num_frames} operational frames")
    for k, trajectory in enumerate(scenario.trajectories):
        previous = -math.inf if not trajectory.start_at_initial_pose else 0.0
        for j, key in enumerate(trajectory.key_poses):
            where = f"trajectories[{k}].key_poses[{j}]"
            _check_finite(f"{where}.time", key.time)
            _check_finite(f"{where}.xyz", key.xyz)
            if len(key.xyz) != 3:
                raise ValueError(f"{where}.xyz={key.xyz!r} must have 3 values")
            if key.rpy is not None:
                _check_finite(f"{where}.rpy", key.rpy)
                if len(key.rpy) != 3:
                    raise ValueError(f"{where}.rpy={key.rpy!r} must have 3 values")
            if key.time <= previous:
                raise ValueError(f"{where}.time={key.time!r} must come after the previous key pose ({previous})")
            previous = key.time
    if len(scenario.forces) > num_frames:
        raise ValueError(f"forces has {len(scenario.forces)} entries for {num_frames} frames")
    for k, force in enumerate(scenario.forces):
        for j, setpoint in enumerate(force.setpoints):
            _check_finite(f"forces[{k}].setpoints[{j}].time", setpoint.time)
            _check_finite(f"forces[{k}].setpoints[{j}].wrench", setpoint.wrench)
            if len(setpoint.wrench) != 6:
                raise ValueError(f"forces[{k}].setpoints[{j}].wrench={setpoint.wrench!r} must have 6 values")
    _check_finite("logging.period", scenario.logging.period)
    if scenario.logging.period <= 0:
        raise ValueError(f"logging.period={scenario.logging.period!r} must be positive")
