"""The typed scenario: what a run simulates, loaded from YAML with Drake's `yaml_load_typed`.

A scenario file is a YAML map whose keys are the fields of `Scenario`; an unknown key is an
error, a missing one keeps its default. `--set dotted.key=value` overrides apply on top.
"""

import copy
import dataclasses
import math
import pathlib
import re
import typing

from pydrake.common.schema import Transform
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective
from pydrake.multibody.plant import MultibodyPlantConfig

from opspace.diagrams.validation import check_numbers, check_plant
from opspace.systems.allocator import AugmentedObjectAllocatorConfig
from opspace.systems.dextrous_null_space import DextrousNullSpaceConfig
from opspace.systems.estimator import DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig
from opspace.systems.servo import OperationalSpaceServoConfig

SCENARIO_DIR = pathlib.Path(__file__).resolve().parent / "scenarios"


@dataclasses.dataclass
class ToolGeometryConfig:
    """One shape of a tool, registered as collision and visual geometry in the simulated plant.

    Attributes:
        name: geometry name (unique on the tool); empty: `<tool>_<index>`.
        shape: "sphere" (size = [radius]), "box" (size = [x, y, z]) or "cylinder"
            (size = [radius, length], along its z), m.
        size: the shape's dimensions, m.
        X_TG: pose of the shape in the tool frame T.
        collision: register it as contact (proximity) geometry.
        visual: register it as illustration geometry, in `color` (rgba).
        mu_static, mu_dynamic: Coulomb friction; none: Drake's default (mu_dynamic defaults to
            mu_static).
        point_contact_stiffness: N/m; hunt_crossley_dissipation: s/m; relaxation_time: s (SAP);
            none: Drake's defaults.
        hydroelastic_modulus: Pa; set, the shape is compliant-hydroelastic (resolution_hint, m,
            for its mesh); none: no hydroelastic role (point contact).
    """

    name: str = ""
    shape: str = "sphere"
    size: list[float] = dataclasses.field(default_factory=lambda: [0.01])
    X_TG: Transform = dataclasses.field(default_factory=Transform)
    collision: bool = True
    visual: bool = True
    color: list[float] = dataclasses.field(default_factory=lambda: [0.2, 0.2, 0.2, 1.0])
    mu_static: typing.Optional[float] = None
    mu_dynamic: typing.Optional[float] = None
    point_contact_stiffness: typing.Optional[float] = None
    hunt_crossley_dissipation: typing.Optional[float] = None
    relaxation_time: typing.Optional[float] = None
    hydroelastic_modulus: typing.Optional[float] = None
    resolution_hint: float = 0.01


@dataclasses.dataclass
class ToolConfig:
    """A tool mounted on a robot through a wrist force/torque sensor, without editing its file.

    The tool is one rigid body T welded to the robot's `parent_frame` P by a weld joint
    `<name>_sensor` (the sensor: its reaction wrench is the wrist measurement). It joins the
    controller's model (its inertia, no geometry) and the simulated plant (with its geometry),
    both built by `diagrams/robot.py: add_tool` from this config.

    Attributes:
        name: the tool body's name (and frame T), in the robot's model instance.
        parent_frame: the robot's frame the sensor is mounted on (a flange, `tool0`, ...).
        X_PT: pose of the tool frame T in P: where and how the sensor is mounted.
        mass: kg.
        center_of_mass: p_TTcm, m.
        inertia: rotational inertia about the centre of mass, in T: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz],
            kg·m².
        geometries: its shapes (contact and visual).
        frame: name of the tool's operational frame (usable in `operational_frames`); empty:
            `<name>_tip`.
        X_TO: pose of that frame in T.
    """

    name: str = "tool"
    parent_frame: str = ""
    X_PT: Transform = dataclasses.field(default_factory=Transform)
    mass: float = 0.0
    center_of_mass: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    inertia: list[float] = dataclasses.field(default_factory=lambda: [0.0] * 6)
    geometries: list[ToolGeometryConfig] = dataclasses.field(default_factory=list)
    frame: str = ""
    X_TO: Transform = dataclasses.field(default_factory=Transform)

    @property
    def sensor_joint(self) -> str:
        return f"{self.name}_sensor"

    @property
    def frame_name(self) -> str:
        return self.frame or f"{self.name}_tip"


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
        sensor_joint: name of the weld joint between flange and tool whose reaction wrench is the
            wrist force/torque measurement (contact geometry must lie beyond it); empty: the
            `tool`'s sensor weld when there is a tool, else no wrist sensor.
        tool: a tool mounted through a wrist force/torque sensor weld, or none.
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
    tool: typing.Optional[ToolConfig] = None
    add_missing_actuators: bool = True
    default_effort_limit: float = math.inf

    @property
    def wrist_sensor_joint(self) -> str:
        """The sensor weld's name: `sensor_joint`, else the tool's, else empty (no sensor)."""
        if self.sensor_joint:
            return self.sensor_joint
        return self.tool.sensor_joint if self.tool is not None else ""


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
    """What a run records.

    Attributes:
        period: sampling period of every logged signal, s; none (the default): the plant's time
            step, so that the log and every metric see each step (a coarser period can alias a
            loop that alternates every step into a steady, wrong value).
    """

    period: typing.Optional[float] = None


@dataclasses.dataclass
class MetricsConfig:
    """How metrics.json summarises a run.

    Attributes:
        force_settle_time: the force error is measured from this long after the last wrench
            set-point on (the holding phase), s.
        chatter_threshold: a servo tick counts towards `torque_sign_flip_fraction` when a joint's
            torque step Δτ reverses sign and both steps exceed this fraction of the joint's effort
            limit (of its largest |τ| where it has none).
        chatter_warning: `torque_sign_flip_fraction` above which the run warns of chatter and
            the report flags it.
    """

    force_settle_time: float = 0.5
    chatter_threshold: float = 0.01
    chatter_warning: float = 0.05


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
    "puma_surface_drop",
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
    text = _read_scenario_text(path)
    tree = _parse_yaml(text, f"scenario file {str(path)!r}")
    if not isinstance(tree, dict):
        raise ValueError(f"scenario file {str(path)!r} does not hold a YAML map")
    base_tree = copy.deepcopy(tree)
    for override in overrides:
        _apply_override(tree, override)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=_dump_tree(tree))
    except Exception:
        _name_the_load_error(path, base_tree, overrides)
        raise
    if not scenario.name:
        scenario.name = path.stem
    _resolve_relative_paths(scenario, path.parent)
    validate_scenario(scenario)
    if scenario.logging.period is None:  # resolved, so that scenario.yaml states it
        scenario.logging.period = scenario.plant.time_step
    return scenario


def _name_the_load_error(path: pathlib.Path, tree: dict, overrides) -> None:
    """Raises the ValueError that names what fails to load: the file's own setting when the file
    alone fails, else the first --set that breaks it (applied in order), and the dotted path."""
    error = _load_error(Scenario, tree)
    if error is not None:
        raise ValueError(f"scenario file {str(path)!r}: {_locate_error(Scenario, tree, error)}")
    for override in overrides:
        _apply_override(tree, override)
        error = _load_error(Scenario, tree)
        if error is not None:
            raise ValueError(f"--set {override}: {_locate_error(Scenario, tree, error)}")


def _read_scenario_text(path: pathlib.Path) -> str:
    if path.is_dir():
        raise ValueError(f"scenario file {str(path)!r} is a folder, not a YAML file")
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        byte = error.object[error.start]
        raise ValueError(
            f"scenario file {str(path)!r} is not a text (UTF-8) YAML file: byte {error.start} is {byte:#04x}"
        ) from None
    except OSError as error:
        raise ValueError(f"scenario file {str(path)!r} cannot be read: {error.strerror}") from None


def _parse_yaml(text: str, what: str):
    """The YAML tree of `text` (Drake's tags kept); ValueError for syntax errors and repeated keys."""
    import yaml

    try:
        node = yaml.compose(text, Loader=_drake_yaml_loader())
    except yaml.YAMLError as error:
        raise ValueError(f"{what} is not valid YAML: {' '.join(str(error).split())}") from None
    if node is None:
        return {}
    _refuse_repeated_keys(node, what, "")
    return _drake_yaml_loader()(text).construct_document(node)


def _refuse_repeated_keys(node, what: str, path: str) -> None:
    """PyYAML keeps the last of repeated keys silently; a scenario refuses them."""
    import yaml

    if isinstance(node, yaml.MappingNode):
        seen = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            where = f"{path}.{key}" if path else str(key)
            if key in seen:
                raise ValueError(
                    f"{what}: {where} is given twice (lines {seen[key] + 1} and {key_node.start_mark.line + 1})"
                )
            seen[key] = key_node.start_mark.line
            _refuse_repeated_keys(value_node, what, where)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _refuse_repeated_keys(item, what, f"{path}[{i}]")


def save_scenario(scenario: Scenario, path: pathlib.Path) -> None:
    path.write_text(yaml_dump_typed(scenario))


def _load_error(schema, tree) -> Exception | None:
    try:
        yaml_load_typed(schema=schema, data=_dump_tree(tree))
    except Exception as error:
        return error
    return None


def _schema_fields(schema) -> dict | None:
    """Field name -> type of a dataclass or of a Drake schema struct (Transform, ModelDirective)."""
    if dataclasses.is_dataclass(schema):
        return typing.get_type_hints(schema)
    names = getattr(schema, "__fields__", None)
    if isinstance(names, tuple) and all(hasattr(n, "name") for n in names):
        return {n.name: n.type for n in names}
    return None


def _unwrap_optional(schema):
    if typing.get_origin(schema) is typing.Union:
        options = [a for a in typing.get_args(schema) if a is not type(None)]
        if len(options) == 1:
            return options[0]
    return schema


def _error_path(schema, tree, path: str = "") -> tuple[str, object, bool]:
    """(dotted path, value, unknown key?) of the deepest value under `path` that fails to load."""
    schema = _unwrap_optional(schema)
    fields = _schema_fields(schema)
    if fields is not None and isinstance(tree, dict):
        for key, value in tree.items():
            where = f"{path}.{key}" if path else str(key)
            if key not in fields:
                return where, value, True
            if _load_error(schema, {key: value}) is not None:
                return _error_path(fields[key], value, where)
        return path, tree, False
    item = typing.get_args(schema)[0] if typing.get_origin(schema) is list else None
    if item is not None and isinstance(tree, list) and _schema_fields(_unwrap_optional(item)) is not None:
        for i, value in enumerate(tree):
            if not isinstance(value, dict) or _load_error(_unwrap_optional(item), value) is not None:
                return _error_path(item, value, f"{path}[{i}]")
    return path, tree, False


# Settings that existed once and now have one place elsewhere: the refusal says where.
MOVED_SETTINGS = {
    "dextrous.rate": "the dextrous section runs at servo.rate",
    "dextrous.damping": "the null-space damping of eq. (10) is servo.null_space_damping",
    "allocator.rate": "the allocator runs at servo.rate",
    "allocator.offset": "the builder runs the allocator half a servo period after the servo",
}


def _locate_error(schema, tree, error: Exception) -> str:
    """The load error, as '<dotted.path>: <what is wrong>'."""
    path, value, unknown = _error_path(schema, tree)
    if unknown:
        if path in MOVED_SETTINGS:
            return f"{path} is not a setting: {MOVED_SETTINGS[path]}"
        parent = path.rsplit(".", 1)[0] if "." in path else ""
        return f"{path} is not a setting" + (f" of {parent}" if parent else "") + f" ({_first_line(error)})"
    if not path:
        return _first_line(error)
    shown = value.value if isinstance(value, _Tagged) else value
    text = repr(shown)
    return f"{path}={text if len(text) <= 60 else text[:57] + '...'}: {_first_line(error)}"


def _first_line(error: Exception) -> str:
    text = str(error).strip().splitlines()
    return text[0] if text else type(error).__name__


def _drake_yaml_loader():
    """A PyYAML loader that keeps Drake's tags (!Rpy, !AngleAxis, ...) as tagged maps."""
    import yaml

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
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

    class Dumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
        pass

    def represent_tagged(dumper, data):
        if isinstance(data.value, dict):
            return dumper.represent_mapping(data.tag, data.value)
        if isinstance(data.value, list):
            return dumper.represent_sequence(data.tag, data.value)
        return dumper.represent_scalar(data.tag, data.value)

    Dumper.add_representer(_Tagged, represent_tagged)
    return yaml.dump(tree, Dumper=Dumper, sort_keys=False)


_OVERRIDE_KEY = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")
_OVERRIDE_PART = re.compile(r"([A-Za-z_]\w*)|\[(\d+)\]")


def _from_working_directory(value):
    """A relative model file or package folder given with --set is relative to where it is typed."""
    if isinstance(value, str) and value and "://" not in value and not pathlib.Path(value).is_absolute():
        return str(pathlib.Path(value).resolve())
    if isinstance(value, dict):
        return {k: _from_working_directory(v) for k, v in value.items()}
    return value


def _apply_override(tree: dict, override: str) -> None:
    """Sets `a.b[2].c=value` (value parsed as YAML) in the scenario's YAML tree."""
    import yaml

    if "=" not in override:
        raise ValueError(f"--set {override!r} is not of the form dotted.key=value")
    key, text = override.split("=", 1)
    key = key.strip()
    if not _OVERRIDE_KEY.fullmatch(key):
        raise ValueError(f"--set {override!r}: {key!r} is not a dotted key like servo.tasks[0].kp")
    try:
        value = yaml.load(text, Loader=_drake_yaml_loader()) if text.strip() else ""
    except yaml.YAMLError:
        raise ValueError(f"--set {override!r}: {text!r} is not a YAML value") from None
    parts = []
    for name, index in _OVERRIDE_PART.findall(key):
        parts.append(name if name else int(index))
    if parts[-1] == "file" or "package_paths" in parts:
        value = _from_working_directory(value)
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
    check_numbers(scenario)  # every number in the tree is finite, every pose a fixed rotation
    check_plant(scenario.plant)
    _check_finite("duration", scenario.duration)
    if scenario.duration <= 0:
        raise ValueError(f"duration={scenario.duration!r} must be positive")
    if not (math.isfinite(scenario.plant.time_step) and scenario.plant.time_step > 0):
        raise ValueError(f"plant.time_step={scenario.plant.time_step!r} must be positive (a discrete plant)")
    if not scenario.robots:
        raise ValueError("robots is empty: name at least one robot")
    names = [robot.name for robot in scenario.robots]
    for k, name in enumerate(names):
        if name in names[:k]:
            raise ValueError(
                f"robots[{k}].name={name!r} is robots[{names.index(name)}].name too: give each robot a distinct name"
            )
    for k, robot in enumerate(scenario.robots):
        if not robot.file:
            raise ValueError(f"robots[{k}].file is empty: name a URDF or SDFormat file")
        if not robot.default_effort_limit > 0:
            raise ValueError(f"robots[{k}].default_effort_limit={robot.default_effort_limit!r} must be positive")
        _check_finite(f"robots[{k}].initial_positions", robot.initial_positions)
        _check_finite(f"robots[{k}].X_WB.translation", list(robot.X_WB.translation))
        if robot.tool is not None:
            _validate_tool(robot.tool, f"robots[{k}].tool")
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
        if payload.mass < 0:
            raise ValueError(f"{where}.mass={payload.mass!r} must be >= 0")
        if payload.radius <= 0:
            raise ValueError(f"{where}.radius={payload.radius!r} must be positive")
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


def _validate_tool(tool: ToolConfig, where: str) -> None:
    _check_finite(f"{where}.mass", tool.mass)
    if tool.mass < 0:
        raise ValueError(f"{where}.mass={tool.mass!r} must be >= 0")
    for name, values, count in (("center_of_mass", tool.center_of_mass, 3), ("inertia", tool.inertia, 6)):
        _check_finite(f"{where}.{name}", values)
        if len(values) != count:
            raise ValueError(f"{where}.{name}={values!r} must have {count} values")
    for name, transform in (("X_PT", tool.X_PT), ("X_TO", tool.X_TO)):
        _check_finite(f"{where}.{name}.translation", list(transform.translation))
    for i, geometry in enumerate(tool.geometries):
        _check_finite(f"{where}.geometries[{i}].size", geometry.size)
        _check_finite(f"{where}.geometries[{i}].X_TG.translation", list(geometry.X_TG.translation))
        for name in (
            "mu_static",
            "mu_dynamic",
            "point_contact_stiffness",
            "hunt_crossley_dissipation",
            "relaxation_time",
            "hydroelastic_modulus",
        ):
            value = getattr(geometry, name)
            if value is not None:
                _check_finite(f"{where}.geometries[{i}].{name}", value)
                if value < 0:
                    raise ValueError(f"{where}.geometries[{i}].{name}={value!r} must be >= 0")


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
        previous_name = "the start (t = 0)"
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
                raise ValueError(f"{where}.time={key.time!r} must come after {previous_name}")
            previous, previous_name = key.time, f"trajectories[{k}].key_poses[{j}].time={key.time!r}"
    if len(scenario.forces) > num_frames:
        raise ValueError(f"forces has {len(scenario.forces)} entries for {num_frames} frames")
    for k, force in enumerate(scenario.forces):
        for j, setpoint in enumerate(force.setpoints):
            _check_finite(f"forces[{k}].setpoints[{j}].time", setpoint.time)
            _check_finite(f"forces[{k}].setpoints[{j}].wrench", setpoint.wrench)
            if len(setpoint.wrench) != 6:
                raise ValueError(f"forces[{k}].setpoints[{j}].wrench={setpoint.wrench!r} must have 6 values")
    if scenario.logging.period is not None:
        _check_finite("logging.period", scenario.logging.period)
        if scenario.logging.period <= 0:
            raise ValueError(f"logging.period={scenario.logging.period!r} must be positive (or null: the plant step)")
    for name in ("chatter_threshold", "chatter_warning"):
        value = getattr(scenario.metrics, name)
        _check_finite(f"metrics.{name}", value)
        if value < 0:
            raise ValueError(f"metrics.{name}={value!r} must be >= 0")
    if scenario.metrics.force_settle_time < 0:
        raise ValueError(f"metrics.force_settle_time={scenario.metrics.force_settle_time!r} must be >= 0")
