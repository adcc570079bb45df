"""Pictures of a run: Drake's MeshcatVisualizer, live or recorded into an offline replay file.

`AddVisualizer` wires a `MeshcatVisualizer` (the robots, the held object, the table: every
illustration geometry of the SceneGraph) and `OperationalFrameIllustration` (the operational
frames' desired and actual triads, and the force vectors under force control) into a diagram.
Both draw at the same period and, while the Meshcat records, into its animation at the
simulation time, so that after the simulation `replay_html` gives one self-contained HTML page
(`Meshcat.StaticHtml`, the viewer's scripts inlined) that plays the run offline, as
manipulation's notebooks save their recordings.
"""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Rgba
from pydrake.math import RigidTransform, RotationMatrix

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.servo import DESIRED_MOTION_SIZE, DESIRED_POSITION, DESIRED_ROTATION

# Drawing and recording period: MeshcatVisualizer's default (64 frames per simulated second).
PUBLISH_PERIOD = 1.0 / 64.0
# Where the operational frames are drawn in the Meshcat scene tree (beside Drake's "/drake").
FRAMES_PATH = "/opspace/operational_frames"
FORCES_PATH = "/opspace/forces"
# The replay's camera relative to the point it looks at (world, m): in front, to the side, above.
CAMERA_OFFSET = np.array([0.9, -1.2, 0.7])


def MakeMeshcat(*, live: bool) -> Meshcat:
    """A Meshcat for a run.

    Args:
        live: serve the viewer for a person to watch (Drake's default port, 7000 and up, on
            every interface; print `web_url()`); otherwise an ephemeral port on localhost, only
            to record the replay.
    """
    if live:
        return Meshcat()
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # no "listening at ..." line for a server nobody watches
    try:
        return Meshcat(MeshcatParams(host="localhost", port=0))
    finally:
        drake_log.setLevel(level)


class OperationalFrameIllustration(LeafSystemWithoutWitnesses):
    """Draws each operational frame's desired and actual pose as triads, and its force vectors.

    .. pydrake_system::

        name: OperationalFrameIllustration
        input_ports:
        - estimated_state
        - desired_motion
        - desired_wrench
        - measured_wrench

    Every `publish_period` (and at initialization) it sets, at the context's time (recorded
    when the Meshcat records), the transform of `FRAMES_PATH/<name>/actual` to X_WO from the
    estimated state and of `FRAMES_PATH/<name>/desired` to X_WD from the desired motion (the
    reference the servo is given at that tick). For the frames in `force_frames` it draws the
    force part f of the measured and the desired wrench (what the effector exerts on its
    environment, world frame) as an arrow that ends at the actual operational point,
    `force_scale` m per N long, under `FORCES_PATH/<name>/measured` and `.../desired`.

    Args:
        meshcat: where to draw.
        plant: the controller's MultibodyPlant (its state is `estimated_state`).
        frames: the operational frames with references, in the order of `desired_motion`.
        names: a label per frame (the Meshcat path element), default the frame names.
        force_frames: indices of the frames under force control.
        force_scale: arrow length per newton, m/N.
        triad_length: length of the triads' axes, m.
        publish_period: s.
    """

    def __init__(
        self,
        *,
        meshcat: Meshcat,
        plant,
        frames: list[OperationalFrameConfig],
        names: list[str] | None = None,
        force_frames=(),
        force_scale: float = 0.01,
        triad_length: float = 0.1,
        publish_period: float = PUBLISH_PERIOD,
    ):
        super().__init__()
        if not (math.isfinite(force_scale) and force_scale > 0):
            raise ValueError(f"force_scale={force_scale!r} must be a positive number of m/N")
        self._meshcat = meshcat
        self._plant = plant
        self._plant_context = plant.CreateDefaultContext()  # scratch: kinematics only
        self._frames = OperationalFrames(plant, frames)
        self._nq = plant.num_positions()
        k = self._frames.num_frames
        self._names = [_path_element(n) for n in (names or [f.frame for f in frames])]
        if len(self._names) != k or len(set(self._names)) != k:
            raise ValueError(f"names={names!r} must name each of the {k} frames once")
        self._force_frames = sorted(int(i) for i in force_frames)
        self._force_scale = float(force_scale)
        self._state_port = self.DeclareVectorInputPort(name="estimated_state", size=plant.num_multibody_states())
        self._desired_motion_port = self.DeclareVectorInputPort(name="desired_motion", size=DESIRED_MOTION_SIZE * k)
        self._desired_wrench_port = self.DeclareVectorInputPort(name="desired_wrench", size=6 * k)
        self._measured_wrench_port = self.DeclareVectorInputPort(name="measured_wrench", size=6 * k)
        for name in self._names:
            _set_triad(
                meshcat, f"{FRAMES_PATH}/{name}/actual", length=triad_length, radius=triad_length / 30, alpha=1.0
            )
            _set_triad(
                meshcat, f"{FRAMES_PATH}/{name}/desired", length=1.3 * triad_length, radius=triad_length / 60, alpha=0.5
            )
        for i in self._force_frames:
            for kind, color in (("measured", Rgba(0.9, 0.1, 0.6, 1.0)), ("desired", Rgba(0.2, 0.8, 0.9, 0.6))):
                _set_arrow(meshcat, f"{FORCES_PATH}/{self._names[i]}/{kind}", radius=triad_length / 25, rgba=color)
        self.DeclareInitializationPublishEvent(self._publish)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)

    def get_estimated_state_input_port(self):
        return self._state_port

    def get_desired_motion_input_port(self):
        return self._desired_motion_port

    def get_desired_wrench_input_port(self):
        return self._desired_wrench_port

    def get_measured_wrench_input_port(self):
        return self._measured_wrench_port

    @property
    def names(self) -> list[str]:
        return list(self._names)

    def _publish(self, context):
        time = context.get_time()
        x = self._state_port.Eval(context)
        motion = self._desired_motion_port.Eval(context)
        if not math.isfinite(x.sum()):  # pydrake's setters raise SystemExit on NaN: draw nothing
            return
        self._plant.SetPositions(self._plant_context, x[: self._nq])
        poses = self._frames.poses(self._plant_context)
        for k, name in enumerate(self._names):
            R, p = poses[k]
            self._meshcat.SetTransform(f"{FRAMES_PATH}/{name}/actual", _transform(R, p), time)
            base = DESIRED_MOTION_SIZE * k
            R_WD = motion[base + DESIRED_ROTATION.start : base + DESIRED_ROTATION.stop].reshape(3, 3)
            p_WD = motion[base + DESIRED_POSITION.start : base + DESIRED_POSITION.stop]
            if math.isfinite(R_WD.sum() + p_WD.sum()):
                self._meshcat.SetTransform(f"{FRAMES_PATH}/{name}/desired", _transform(R_WD, p_WD), time)
        if not self._force_frames:
            return
        wrenches = {
            "measured": self._measured_wrench_port.Eval(context),
            "desired": self._desired_wrench_port.Eval(context),
        }
        for k in self._force_frames:
            p = poses[k][1]
            for kind, wrench in wrenches.items():
                f = wrench[6 * k + 3 : 6 * k + 6]
                path = f"{FORCES_PATH}/{self._names[k]}/{kind}"
                length = self._force_scale * float(np.linalg.norm(f)) if math.isfinite(f.sum()) else 0.0
                # The arrow is a unit-length shaft along its z axis, scaled to the force's length,
                # that ends at the operational point (pushing on what the effector touches); a zero
                # force is drawn as a very short arrow (a zero scale is singular).
                R = _rotation_taking_z_to(f) if length > 0 else RotationMatrix()
                tail = p - self._force_scale * f if length > 0 else p
                self._meshcat.SetTransform(path, RigidTransform(R, tail), time)
                self._meshcat.SetProperty(path, "scale", [1.0, 1.0, max(length, 1e-6)], time)


@dataclasses.dataclass
class Visualizer:
    """What `AddVisualizer` added.

    Attributes:
        meshcat: the Meshcat it draws into (and records into, when asked).
        scene: the MeshcatVisualizer of the SceneGraph's illustration geometry.
        frames: the OperationalFrameIllustration.
    """

    meshcat: Meshcat
    scene: MeshcatVisualizer
    frames: OperationalFrameIllustration


def AddVisualizer(
    *,
    builder,
    scene_graph,
    meshcat: Meshcat,
    controller_plant,
    frames: list[OperationalFrameConfig],
    estimated_state,
    desired_motion,
    desired_wrench,
    measured_wrench,
    names: list[str] | None = None,
    force_frames=(),
    force_scale: float = 0.01,
    triad_length: float = 0.1,
    publish_period: float = PUBLISH_PERIOD,
    camera_target=None,
    record: bool = True,
    live: bool = False,
) -> Visualizer:
    """Adds the scene's MeshcatVisualizer and the operational frames' illustration to `builder`.

    Args:
        builder: the DiagramBuilder (not yet built).
        scene_graph: the simulated plant's SceneGraph.
        meshcat: see `MakeMeshcat`.
        controller_plant, frames, names, force_frames, force_scale, triad_length: see
            `OperationalFrameIllustration`.
        estimated_state, desired_motion, desired_wrench, measured_wrench: the output ports
            that feed the servo's inputs of the same names.
        publish_period: drawing and recording period, s.
        camera_target: a point to look at (world, m), e.g. where the operational frames start;
            the camera is placed 1.65 m from it, above and in front (−y) of it. Default:
            Meshcat's view.
        record: start recording now (at 1/publish_period frames per second), for `replay_html`.
        live: while recording, send the drawing to the browsers too (a live `--meshcat` view);
            otherwise it is only recorded.
    """
    scene = MeshcatVisualizer.AddToBuilder(
        builder, scene_graph, meshcat, MeshcatVisualizerParams(publish_period=publish_period)
    )
    illustration = builder.AddSystem(
        OperationalFrameIllustration(
            meshcat=meshcat,
            plant=controller_plant,
            frames=frames,
            names=names,
            force_frames=force_frames,
            force_scale=force_scale,
            triad_length=triad_length,
            publish_period=publish_period,
        )
    )
    illustration.set_name("operational_frame_illustration")
    builder.Connect(estimated_state, illustration.get_estimated_state_input_port())
    builder.Connect(desired_motion, illustration.get_desired_motion_input_port())
    builder.Connect(desired_wrench, illustration.get_desired_wrench_input_port())
    builder.Connect(measured_wrench, illustration.get_measured_wrench_input_port())
    if camera_target is not None:
        target = np.asarray(camera_target, dtype=float)
        meshcat.SetCameraPose(target + CAMERA_OFFSET, target)
    if record:
        meshcat.StartRecording(frames_per_second=1.0 / publish_period, set_visualizations_while_recording=live)
    return Visualizer(meshcat=meshcat, scene=scene, frames=illustration)


def force_drawing_scale(scenario, *, length: float = 0.25) -> float:
    """m/N at which the largest force set-point of `scenario` is drawn `length` m long (0.01 m/N
    when it sets no force)."""
    largest = max(
        (float(np.linalg.norm(np.asarray(s.wrench, dtype=float)[3:])) for f in scenario.forces for s in f.setpoints),
        default=0.0,
    )
    return length / largest if math.isfinite(largest) and largest > 0 else 0.01


def replay_html(meshcat: Meshcat) -> str:
    """Stops the recording, publishes it as the viewer's animation and returns the replay page.

    The page (`Meshcat.StaticHtml`) holds the scene, the animation and the viewer's scripts, so it
    plays from a file without a server or a network.
    """
    meshcat.StopRecording()
    meshcat.PublishRecording()
    return meshcat.StaticHtml()


def _path_element(name: str) -> str:
    cleaned = "".join(c if c.isalnum() or c in "_-." else "_" for c in str(name))
    return cleaned or "frame"


def _transform(R: np.ndarray, p: np.ndarray) -> RigidTransform:
    # The desired rotation is a product of interpolations: re-orthonormalize before use.
    return RigidTransform(
        RotationMatrix.ProjectToRotationMatrix(np.asarray(R, dtype=float)), np.asarray(p, dtype=float)
    )


def _rotation_taking_z_to(direction: np.ndarray) -> RotationMatrix:
    return RotationMatrix.MakeFromOneVector(np.asarray(direction, dtype=float), 2)


def _set_triad(meshcat: Meshcat, path: str, *, length: float, radius: float, alpha: float) -> None:
    """Three cylinders along the x (red), y (green) and z (blue) axes of `path`."""
    axes = (
        ("x", RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2), [length / 2, 0, 0]), Rgba(1, 0, 0, alpha)),
        ("y", RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [0, length / 2, 0]), Rgba(0, 1, 0, alpha)),
        ("z", RigidTransform([0, 0, length / 2]), Rgba(0, 0, 1, alpha)),
    )
    for axis, X, rgba in axes:
        meshcat.SetTransform(f"{path}/{axis}", X)
        meshcat.SetObject(f"{path}/{axis}", Cylinder(radius, length), rgba)


def _set_arrow(meshcat: Meshcat, path: str, *, radius: float, rgba: Rgba) -> None:
    """A unit-length shaft from the origin of `path` along its z axis."""
    meshcat.SetTransform(f"{path}/shaft", RigidTransform([0, 0, 0.5]))
    meshcat.SetObject(f"{path}/shaft", Cylinder(radius, 1.0), rgba)
