"""Loading a robot description, ours or a user's, into a MultibodyPlant.

One function, `add_robot`, serves both the simulated plant (with a SceneGraph) and the
controller's own model (`make_controller_plant`, no SceneGraph), so the two are built from the
same scenario the same way and differ only where the scenario says so.

What it does to make an unedited description usable, each step logged:
- joints without an actuator (a URDF without `<transmission>`) get one, with the effort limit the
  file states for the joint (`<limit effort>` in URDF, `<effort>` in SDFormat);
- a model that is not welded to the world has its base frame (or root link) welded at X_WB;
- a model that welds itself to the world (a URDF `world` link and a fixed joint to it) is placed by
  X_WB all the same: its own world joints are replaced by welds at X_WB (logged, see `_place`);
- a model that joins itself to the world through a moving joint is refused where X_WB or
  base_frame would have to move it;
- an SDFormat file that includes a URDF with a `world` link is refused with one line (Drake's
  SDFormat parser stops the process on an internal check for it);
- a scenario's `tool:` (a body, its inertia, geometry and operational frame) is welded to a frame
  of the robot through a force/torque sensor weld, in both plants (`add_tool`);
- where SceneGraph cannot use a mesh (the simulated plant registers geometry; the controller
  model does not), the simulated plant loads a rewritten copy, see `diagrams/meshes.py`.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import pathlib

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from opspace import models
from opspace.diagrams import meshes, model_xml
from opspace.diagrams.scenario import ControllerModelConfig, GraspConfig, ObjectConfig, PayloadConfig, RobotConfig, ToolConfig

log = logging.getLogger("opspace")


def make_parser(
    plant, *, package_paths: dict[str, str] | None = None, model_name_prefix: str = "", setting: str = "robot"
) -> Parser:
    """A Parser whose package map knows `opspace_models` and the scenario's packages."""
    parser = Parser(plant=plant, model_name_prefix=model_name_prefix) if model_name_prefix else Parser(plant)
    package_map = parser.package_map()
    package_map.AddPackageXml(str(models.PACKAGE_XML))
    for name, folder in (package_paths or {}).items():
        folder_path = pathlib.Path(folder)
        if not folder_path.is_dir():
            raise ValueError(f"{setting}.package_paths[{name!r}]={folder!r} is not a folder")
        if package_map.Contains(name):
            continue
        package_map.Add(name, str(folder_path.resolve()))
    return parser


def resolve_model_file(parser: Parser, file: str, setting: str = "robot") -> pathlib.Path:
    """The local path of a model URI or path; ValueError when it does not exist."""
    if file.startswith("package://"):
        package = file[len("package://") :].split("/", 1)[0]
        if not parser.package_map().Contains(package):
            raise ValueError(
                f"{setting}.file={file!r}: package {package!r} is not known (add it to {setting}.package_paths)"
            )
        try:
            path = pathlib.Path(parser.package_map().ResolveUrl(file))
        except RuntimeError:
            raise ValueError(f"{setting}.file={file!r} does not exist") from None
    elif file.startswith("file://"):
        path = pathlib.Path(file[len("file://") :])
    else:
        path = pathlib.Path(file)
    if not path.is_file():
        raise ValueError(f"{setting}.file={file!r} does not exist")
    if path.suffix.lower() not in (".urdf", ".sdf", ".xml"):
        raise ValueError(f"{setting}.file={file!r} is neither a URDF nor an SDFormat file")
    return path


def stated_effort_limits(path: pathlib.Path, setting: str = "robot") -> dict[str, float]:
    """Joint name -> effort limit, as the URDF or SDFormat file states it (none when absent)."""
    root = read_model_xml(path, str(path), setting).getroot()
    limits = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        urdf_limit = joint.find("limit")
        sdf_effort = joint.find("axis/limit/effort")
        if urdf_limit is not None and urdf_limit.get("effort") is not None:
            text = urdf_limit.get("effort")
        elif sdf_effort is not None:
            text = sdf_effort.text
        else:
            continue
        try:
            value = float(text)
        except (TypeError, ValueError):
            continue
        if name and value > 0 and math.isfinite(value):
            limits[name] = value
    return limits


def read_model_xml(path: pathlib.Path, name: str, setting: str = "robot"):
    """The file's XML tree, prefixed tags as written; ValueError naming the setting when malformed."""
    try:
        return model_xml.parse(path)
    except model_xml.ModelXmlError as error:
        raise ValueError(f"{setting}.file={name!r} is not valid XML: {error}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{setting}.file={name!r} is not a text file") from None


def stated_mimic_joints(path: pathlib.Path, setting: str = "robot") -> list[tuple[str, str, float, float]]:
    """The mimic joints a URDF or SDFormat file states: (follower, leader, gear_ratio, offset) each,
    q_follower = gear_ratio · q_leader + offset, as Drake's parser turns them into coupler constraints.

    URDF: `<joint><mimic joint= multiplier= offset=/>` (multiplier 1 and offset 0 when absent).
    SDFormat: `<joint><drake:mimic joint= multiplier= offset=/>`; Drake 1.51.1 does not read the
    SDFormat 1.11 `<axis><mimic>` element (no constraint results), so neither does this.
    """
    root = read_model_xml(path, str(path), setting).getroot()
    mimics = []
    for joint in root.iter("joint"):
        for child in joint:
            if not isinstance(child.tag, str):
                continue
            urdf = child.tag == "mimic" and root.tag == "robot"
            drake = child.tag == "drake:mimic"  # model_xml keeps prefixed names as written
            if not (urdf or drake) or not child.get("joint"):
                continue
            try:
                ratio = float(child.get("multiplier", "1"))
                offset = float(child.get("offset", "0"))
            except ValueError:
                raise ValueError(
                    f"{setting}.file={str(path)!r}: joint {joint.get('name')!r} has a mimic element whose "
                    f"multiplier or offset is not a number"
                ) from None
            mimics.append((joint.get("name"), child.get("joint"), ratio, offset))
    return mimics


def add_robot(
    plant, config: RobotConfig, *, with_geometry: bool, setting: str = "robot", inertial_scales=None
) -> ModelInstanceIndex:
    """Adds the robot of `config` to the unfinalized `plant` and returns its model instance.

    Args:
        plant: an unfinalized MultibodyPlant.
        config: the scenario's robot.
        with_geometry: whether `plant` registers geometry with a SceneGraph (the simulated plant).
        inertial_scales: for a model with errors (the controller's, in a robustness study): a
            function of a link's name giving (mass scale, inertia scale), applied to the link's
            inertial in the file before it is parsed; None: the file as it is.
    """
    parser = make_parser(plant, package_paths=config.package_paths, model_name_prefix=config.name, setting=setting)
    path = resolve_model_file(parser, config.file, setting)
    tree = read_model_xml(path, config.file, setting)
    _refuse_included_world_links(tree, path, parser.package_map(), config.file, setting)
    placement = _world_placement(path, config, setting)
    source = path
    rewrite_geometry = with_geometry and meshes.needs_rewrite(path, parser.package_map(), tree.getroot())
    scaled = inertial_scales is not None and scale_inertials(tree.getroot(), inertial_scales)
    if placement.replace or rewrite_geometry or scaled:
        root = tree.getroot()
        if placement.replace:
            _drop_world_joints(root)
        if rewrite_geometry:
            meshes.rewrite_geometry(root, path, parser.package_map())
        meshes.make_references_absolute(root, path)
        source = meshes.write_copy(tree, path, tag=f"{placement.replace}{rewrite_geometry}{scaled}{config.name}")
    instances = _parse(parser, source, config.file, setting, original=path)
    if len(instances) != 1:
        raise ValueError(f"{setting}.file={config.file!r} holds {len(instances)} models; give a file with one robot")
    instance = instances[0]
    _add_missing_actuators(plant, instance, config, path, setting)
    _place(plant, instance, config, setting, placement)
    if config.tool is not None:
        add_tool(plant, instance, config.tool, with_geometry=with_geometry, setting=f"{setting}.tool")
    return instance


def _parse(parser: Parser, path: pathlib.Path, name: str, setting: str = "robot", original: pathlib.Path | None = None):
    try:
        return parser.AddModels(str(path))
    except RuntimeError as error:
        message = _first_line(error)
        if original is not None and original != path:  # name the user's file, not our rewritten copy
            message = message.replace(str(path), str(original))
        raise ValueError(f"{setting}.file={name!r} could not be parsed: {message}") from None


def _first_line(error: Exception) -> str:
    lines = [line for line in str(error).strip().splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


def _load_with_geometry(parser: Parser, path: pathlib.Path, name: str, setting: str = "robot"):
    """Parses the file as it is when SceneGraph accepts its geometry, else a rewritten copy."""
    if not meshes.needs_rewrite(path, parser.package_map()):
        return _parse(parser, path, name, setting)
    return _parse(parser, meshes.rewrite_for_scene_graph(path, parser.package_map()), name, setting)


def scale_inertials(root, scales) -> bool:
    """Scales each link's mass and rotational inertia in a parsed URDF or SDFormat file, in place.

    Args:
        root: the file's root element.
        scales: link name -> (mass scale, inertia scale), or None to leave the link alone.

    Returns whether any inertial changed. The centre of mass stays where it is; scaling the
    rotational inertia about it by a positive factor keeps it physically valid.
    """
    changed = False
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        factors = scales(link.get("name", ""))
        if factors is None:
            continue
        mass_scale, inertia_scale = factors
        mass = inertial.find("mass")
        if mass is not None and mass.get("value") is not None:  # URDF
            mass.set("value", repr(float(mass.get("value")) * mass_scale))
        elif mass is not None and mass.text:  # SDFormat
            mass.text = repr(float(mass.text) * mass_scale)
        inertia = inertial.find("inertia")
        if inertia is not None:
            for name in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
                if inertia.get(name) is not None:  # URDF
                    inertia.set(name, repr(float(inertia.get(name)) * inertia_scale))
                element = inertia.find(name)  # SDFormat
                if element is not None and element.text:
                    element.text = repr(float(element.text) * inertia_scale)
        changed = changed or mass_scale != 1.0 or inertia_scale != 1.0
    return changed


def _refuse_included_world_links(tree, path: pathlib.Path, package_map, name: str, setting: str, depth: int = 0):
    """An SDFormat file that includes (at any depth) a URDF with a `world` link is refused.

    Drake 1.51's SDFormat parser ends the process on an internal check
    (detail_sdf_parser.cc, GetRelativeBodyName) for such an include, so it is found first.
    """
    root = tree.getroot()
    if root.tag != "sdf" or depth > 16:
        return
    for include in root.iter("include"):
        uri = include.find("uri")
        if uri is None or not uri.text:
            continue
        target = meshes.resolve_mesh_uri(uri.text, path, package_map)
        if target is not None and target.is_dir():
            target = next((target / f for f in ("model.sdf", "model.urdf") if (target / f).is_file()), None)
        if target is None or not target.is_file():
            continue  # Drake names it
        try:
            included = model_xml.parse(target)
        except (model_xml.ModelXmlError, UnicodeDecodeError):
            continue  # Drake names it
        if included.getroot().tag == "robot" and any(
            link.get("name") == "world" for link in included.getroot().findall("link")
        ):
            raise ValueError(
                f"{setting}.file={name!r} includes {uri.text.strip()!r}, a URDF with a `world` link, which "
                "Drake's SDFormat parser cannot include; load that URDF directly, or include a copy without "
                "its `world` link and the joints to it"
            )
        _refuse_included_world_links(included, target, package_map, name, setting, depth + 1)


@dataclasses.dataclass
class _WorldPlacement:
    """How the file itself joins the world (read from the file parsed alone).

    Attributes:
        joints: (joint name, joint type, child body name, X_WC in the file) of every joint of the
            model whose parent is the world.
        replace: whether those joints are replaced by welds that place the model by X_WB.
        X_W_base: with `replace`, the pose in the file's world of the frame X_WB places.
    """

    joints: list
    replace: bool = False
    X_W_base: RigidTransform = dataclasses.field(default_factory=RigidTransform)


def _world_placement(path: pathlib.Path, config: RobotConfig, setting: str) -> _WorldPlacement:
    probe = MultibodyPlant(time_step=0.0)
    parser = make_parser(probe, package_paths=config.package_paths, model_name_prefix=config.name, setting=setting)
    instances = _parse(parser, path, config.file, setting)
    world = probe.world_body().index()
    joints = [
        probe.get_joint(j)
        for instance in instances
        for j in probe.GetJointIndices(instance)
        if probe.get_joint(j).parent_body().index() == world
    ]
    if not joints:
        return _WorldPlacement(joints=[])
    probe.Finalize()
    context = probe.CreateDefaultContext()
    records = [
        (joint.name(), joint.type_name(), joint.child_body().name(), joint.child_body().EvalPoseInWorld(context))
        for joint in joints
    ]
    X_WB = config.X_WB.GetDeterministicValue()
    moved = config.base_frame or not X_WB.IsExactlyIdentity()
    if not moved:
        return _WorldPlacement(joints=records)  # the file's own placement is what the user asked for
    moving = [(name, kind) for name, kind, _, _ in records if kind != "weld"]
    setting_name = f"{setting}.base_frame={config.base_frame!r}" if config.base_frame else f"{setting}.X_WB"
    if moving:
        name, kind = moving[0]
        raise ValueError(
            f"{setting_name}: {config.file!r} joins itself to the world through its {kind} joint {name!r}, "
            "so it cannot be placed; remove that joint from the file, or leave X_WB and base_frame unset"
        )
    X_W_base = RigidTransform()
    if config.base_frame:
        if not probe.HasFrameNamed(config.base_frame, instances[0]):
            raise ValueError(
                f"{setting}.base_frame={config.base_frame!r} is not a frame of {config.file!r}"
                f"{_frame_hint(probe, instances[0])}"
            )
        frame = probe.GetFrameByName(config.base_frame, instances[0])
        welded = {body.index() for body in probe.GetBodiesWeldedTo(probe.world_body())}
        if frame.body().index() not in welded:
            raise ValueError(
                f"{setting}.base_frame={config.base_frame!r} moves relative to the world {config.file!r} "
                "welds itself to; name a frame of a link welded to it"
            )
        X_W_base = frame.CalcPoseInWorld(context)
    return _WorldPlacement(joints=records, replace=True, X_W_base=X_W_base)


def _drop_world_joints(root) -> None:
    """Removes the model's joints to the world (and a URDF's `world` link) from a parsed file."""
    for parent in list(root.iter()):
        for element in list(parent):
            if element.tag == "joint":
                parent_link = element.find("parent")
                linked = None if parent_link is None else (parent_link.get("link") or (parent_link.text or "").strip())
                if linked == "world":
                    parent.remove(element)
            elif element.tag == "link" and root.tag == "robot" and element.get("name") == "world":
                parent.remove(element)


def _frame_hint(plant, instance) -> str:
    names = [plant.get_frame(f).name() for f in plant.GetFrameIndices(instance)]
    names = [n for n in names if not n.startswith("__")]
    return f" (its frames: {', '.join(names[:12])}{', ...' if len(names) > 12 else ''})" if names else ""


def _add_missing_actuators(plant, instance, config: RobotConfig, path: pathlib.Path, setting: str) -> None:
    # GetJointActuatorIndices(instance) is empty before Finalize(): filter all actuators instead.
    actuated = {
        plant.get_joint_actuator(a).joint().index()
        for a in plant.GetJointActuatorIndices()
        if plant.get_joint_actuator(a).model_instance() == instance
    }
    efforts = stated_effort_limits(path, setting)
    added = []
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() == 0 or index in actuated:
            continue
        if joint.num_velocities() != 1:
            continue  # floating or ball joints: not actuated by a single motor
        if not config.add_missing_actuators:
            continue
        effort = efforts.get(joint.name(), config.default_effort_limit)
        plant.AddJointActuator(f"{joint.name()}_actuator", joint, effort)
        added.append(f"{joint.name()} ({effort:g})")
    if added:
        log.info("%s: added an actuator to every unactuated joint: %s", config.file, ", ".join(added))


def _place(plant, instance, config: RobotConfig, setting: str, placement: _WorldPlacement) -> None:
    """Welds the model into the world so that X_WB holds.

    - A file that does not join itself to the world: its base_frame (default: its one root link)
      is welded at X_WB.
    - A file that welds itself to the world: with base_frame, the model is placed so that
      base_frame is at X_WB; without, X_WB is the pose of the file's own world frame (for the usual
      `world` link with an identity joint, that is the root link's pose, as above). The file's
      world joints are replaced by welds that do so (logged); with X_WB the identity and no
      base_frame, the file is used as it is.
    - A file that joins itself to the world through a moving joint: used as it is (`_world_placement`
      refuses an X_WB or base_frame it would have to ignore).
    """
    X_WB = config.X_WB.GetDeterministicValue()
    if placement.joints:
        if not placement.replace:
            return
        correction = X_WB @ placement.X_W_base.inverse()
        for _, _, child, X_WC in placement.joints:
            plant.WeldFrames(plant.world_frame(), plant.GetBodyByName(child, instance).body_frame(), correction @ X_WC)
        log.info(
            "%s: its world joint%s %s replaced by a weld placing %s at %s.X_WB",
            config.file,
            "s" if len(placement.joints) > 1 else "",
            ", ".join(repr(name) for name, *_ in placement.joints) + (" are" if len(placement.joints) > 1 else " is"),
            repr(config.base_frame) if config.base_frame else "the file's world frame",
            setting,
        )
        return
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(instance)]
    children = {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices(instance)}
    if config.base_frame:
        if not plant.HasFrameNamed(config.base_frame, instance):
            raise ValueError(
                f"{setting}.base_frame={config.base_frame!r} is not a frame of {config.file!r}"
                f"{_frame_hint(plant, instance)}"
            )
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(config.base_frame, instance), X_WB)
        return
    roots = [body for body in bodies if body.index() not in children]
    if len(roots) != 1:
        raise ValueError(f"{setting}.file={config.file!r} has {len(roots)} root links; set {setting}.base_frame")
    plant.WeldFrames(plant.world_frame(), roots[0].body_frame(), X_WB)


def apply_initial_positions(plant, instance, config: RobotConfig, setting: str = "robot") -> None:
    if not config.initial_positions:
        return
    q0 = np.asarray(config.initial_positions, dtype=float)
    nq = plant.num_positions(instance)
    if q0.shape != (nq,):
        raise ValueError(f"{setting}.initial_positions has {q0.size} values; the robot has {nq} positions")
    plant.SetDefaultPositions(instance, q0)


def add_object(plant, config: ObjectConfig, *, with_geometry: bool, setting: str = "object"):
    """Adds the held object's model; returns its (single) body."""
    parser = make_parser(plant, model_name_prefix=config.name, setting=setting)
    path = resolve_model_file(parser, config.file, setting)
    if with_geometry:
        instances = _load_with_geometry(parser, path, config.file, setting)
    else:
        instances = _parse(parser, path, config.file, setting)
    bodies = [plant.get_body(index) for instance in instances for index in plant.GetBodyIndices(instance)]
    if len(bodies) != 1:
        raise ValueError(f"{setting}.file={config.file!r} has {len(bodies)} bodies; the object must be one rigid body")
    return bodies[0]


def robot_instance(plant, config: RobotConfig):
    """The model instance of the robot `config` in a plant built by `add_robot`."""
    from opspace.systems.operational_frames import resolve_model_instance

    return resolve_model_instance(plant, config.name)


def grasp_frame(plant, robots: list[RobotConfig], grasp: GraspConfig):
    """The effector frame F of a grasp."""
    from opspace.systems.operational_frames import resolve_frame

    robot = next(r for r in robots if r.name == grasp.robot)
    return resolve_frame(plant, grasp.frame, plant.GetModelInstanceName(robot_instance(plant, robot)))


class InertialErrors:
    """The inertial scales of a `controller_model` section, link by link, draws included.

    The random draws are taken in the order the links are met (robots in the scenario's order,
    links in each file's order), two per link (mass, then inertia), from one generator seeded by
    `seed`: the same scenario gives the same model. `applied` records every scale used.
    """

    def __init__(self, config: ControllerModelConfig):
        self._config = config
        self._rng = np.random.default_rng(config.seed)
        self.applied: dict[tuple[str, str], tuple[float, float]] = {}

    @staticmethod
    def acts(config: ControllerModelConfig) -> bool:
        return bool(
            config.mass_scale != 1.0 or config.inertia_scale != 1.0 or config.link_scales or config.random_error
        )

    def of_robot(self, robot: str):
        def scales(link: str):
            config = self._config
            mass, inertia = config.mass_scale, config.inertia_scale
            if link in config.link_scales:
                link_mass, link_inertia = config.link_scales[link]
                mass, inertia = mass * link_mass, inertia * link_inertia
            if config.random_error:
                draw = self._rng.uniform(1.0 - config.random_error, 1.0 + config.random_error, size=2)
                mass, inertia = mass * draw[0], inertia * draw[1]
            mass, inertia = float(mass), float(inertia)
            self.applied[(robot, link)] = (mass, inertia)
            return mass, inertia

        return scales


def make_controller_plant(
    robots, *, held_object: ObjectConfig | None = None, model_error: ControllerModelConfig | None = None
) -> MultibodyPlant:
    """The controller's own model of the robots: a finalized plant without SceneGraph.

    Args:
        robots: a RobotConfig or a list of them (the controller holds every robot, in order).
        held_object: an object the robots hold; it becomes a payload welded to the first
            grasp's effector frame (the grasp is rigid), so the model's dynamics include the load.
        model_error: the scenario's `controller_model`: the links' inertials are scaled as it
            says (its unknown payloads belong to the simulated plant alone); None: exact.
    """
    robots = [robots] if isinstance(robots, RobotConfig) else list(robots)
    plant = MultibodyPlant(time_step=0.0)
    scales = InertialErrors(model_error) if model_error is not None and InertialErrors.acts(model_error) else None
    instances = [
        add_robot(
            plant,
            config,
            with_geometry=False,
            setting=f"robots[{k}]",
            inertial_scales=None if scales is None else scales.of_robot(config.name),
        )
        for k, config in enumerate(robots)
    ]
    if held_object is not None:
        body = add_object(plant, held_object, with_geometry=False)
        grasp = held_object.grasps[0]
        X_FO = grasp.X_FO.GetDeterministicValue()
        X_BO = held_object.X_BO.GetDeterministicValue()
        plant.WeldFrames(grasp_frame(plant, robots, grasp), body.body_frame(), X_FO @ X_BO.inverse())
    plant.Finalize()
    for k, (instance, config) in enumerate(zip(instances, robots)):
        apply_initial_positions(plant, instance, config, f"robots[{k}]")
    _check_mass_matrix(plant, robots)
    return plant


def _check_mass_matrix(plant, robots) -> None:
    """A moving link without mass or inertia makes A singular: no dynamics to control or simulate."""
    A = plant.CalcMassMatrix(plant.CreateDefaultContext())
    try:
        np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        files = ", ".join(repr(config.file) for config in robots)
        raise ValueError(
            f"robot file {files}: the mass matrix is not positive definite at the initial configuration "
            "(a moving link without mass or rotational inertia?)"
        ) from None


def add_payload(plant, robots: list[RobotConfig], payload: PayloadConfig, *, name: str, with_geometry: bool):
    """Welds a solid-sphere payload to a robot's frame in the unfinalized `plant`; returns its body."""
    from pydrake.geometry import Sphere
    from pydrake.multibody.tree import SpatialInertia

    from opspace.systems.operational_frames import resolve_frame

    robot = next(r for r in robots if r.name == payload.robot)
    frame = resolve_frame(plant, payload.frame, plant.GetModelInstanceName(robot_instance(plant, robot)))
    body = plant.AddRigidBody(
        name, frame.body().model_instance(), SpatialInertia.SolidSphereWithMass(payload.mass, payload.radius)
    )
    plant.WeldFrames(frame, body.body_frame(), RigidTransform(np.asarray(payload.p_FCm, dtype=float)))
    if with_geometry:
        plant.RegisterVisualGeometry(body, RigidTransform(), Sphere(payload.radius), name, [0.8, 0.6, 0.1, 1.0])
    return body


def add_tool(plant, instance, tool: ToolConfig, *, with_geometry: bool, setting: str = "robot.tool"):
    """Mounts `tool` on the robot `instance` of the unfinalized `plant`; returns its sensor weld.

    The tool body T (named `tool.name`, in the robot's model instance) is welded to the robot's
    `tool.parent_frame` P at X_PT by the WeldJoint `<name>_sensor`, whose reaction wrench is the
    wrist force/torque measurement; its operational frame `tool.frame_name` sits at X_TO in T.
    With `with_geometry` (the simulated plant), its shapes are registered as collision and visual
    geometry with the contact properties the config gives. The controller model gets the same
    body, inertia, weld and frame, without geometry.
    """
    from pydrake.geometry import (
        AddCompliantHydroelasticProperties,
        AddContactMaterial,
        Box,
        Cylinder,
        ProximityProperties,
        Sphere,
    )
    from pydrake.multibody.plant import CoulombFriction
    from pydrake.multibody.tree import FixedOffsetFrame, RotationalInertia, SpatialInertia, WeldJoint

    if not tool.parent_frame:
        raise ValueError(f"{setting}.parent_frame is empty: name the robot's frame the tool is mounted on")
    if not plant.HasFrameNamed(tool.parent_frame, instance):
        names = sorted(plant.get_frame(f).name() for f in plant.GetFrameIndices(instance))
        names = [name for name in names if name and not name.startswith("_")]
        hint = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
        raise ValueError(f"{setting}.parent_frame={tool.parent_frame!r} is not a frame of the robot (frames: {hint})")
    for name, what in ((tool.name, "name"), (tool.frame_name, "frame")):
        if not name or plant.HasFrameNamed(name, instance):
            raise ValueError(f"{setting}.{what}={name!r} is empty or already a frame of the robot")
    if tool.frame_name == tool.name:
        raise ValueError(f"{setting}.frame={tool.frame!r} must differ from {setting}.name")
    try:
        M_TTo_T = SpatialInertia.MakeFromCentralInertia(
            tool.mass, np.asarray(tool.center_of_mass, dtype=float), RotationalInertia(*tool.inertia)
        )
    except (RuntimeError, TypeError) as error:
        raise ValueError(f"{setting}.inertia={tool.inertia!r} with mass={tool.mass!r}: {_first_line(error)}") from None
    body = plant.AddRigidBody(tool.name, instance, M_TTo_T)
    parent = plant.GetFrameByName(tool.parent_frame, instance)
    sensor = plant.AddJoint(WeldJoint(tool.sensor_joint, parent, body.body_frame(), tool.X_PT.GetDeterministicValue()))
    plant.AddFrame(FixedOffsetFrame(tool.frame_name, body.body_frame(), tool.X_TO.GetDeterministicValue()))
    if not with_geometry:
        return sensor
    shapes = {"sphere": (Sphere, 1), "box": (Box, 3), "cylinder": (Cylinder, 2)}
    for i, geometry in enumerate(tool.geometries):
        where = f"{setting}.geometries[{i}]"
        if geometry.shape not in shapes:
            raise ValueError(f"{where}.shape={geometry.shape!r} is not one of {sorted(shapes)}")
        make, count = shapes[geometry.shape]
        size = [float(x) for x in geometry.size]
        if len(size) != count or not all(math.isfinite(x) and x > 0 for x in size):
            raise ValueError(f"{where}.size={geometry.size!r}: a {geometry.shape} takes {count} positive sizes")
        shape = make(*size)
        name = geometry.name or f"{tool.name}_{i}"
        X_TG = geometry.X_TG.GetDeterministicValue()
        if geometry.collision:
            properties = ProximityProperties()
            friction = None
            if geometry.mu_static is not None or geometry.mu_dynamic is not None:
                mu_static = geometry.mu_static if geometry.mu_static is not None else geometry.mu_dynamic
                mu_dynamic = geometry.mu_dynamic if geometry.mu_dynamic is not None else mu_static
                friction = CoulombFriction(mu_static, mu_dynamic)
            try:
                AddContactMaterial(
                    properties=properties,
                    dissipation=geometry.hunt_crossley_dissipation,
                    point_stiffness=geometry.point_contact_stiffness,
                    friction=friction,
                )
                if geometry.relaxation_time is not None:
                    properties.AddProperty("material", "relaxation_time", float(geometry.relaxation_time))
                if geometry.hydroelastic_modulus is not None:
                    AddCompliantHydroelasticProperties(
                        geometry.resolution_hint, geometry.hydroelastic_modulus, properties
                    )
            except RuntimeError as error:
                raise ValueError(f"{where}: {_first_line(error)}") from None
            plant.RegisterCollisionGeometry(body, X_TG, shape, name, properties)
        if geometry.visual:
            plant.RegisterVisualGeometry(body, X_TG, shape, f"{name}_visual", np.asarray(geometry.color, dtype=float))
    return sensor
