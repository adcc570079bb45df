"""Operational frames: which point of which body the operational space is attached to.

The estimator and the servo both need the kinematics of the same set of operational points: their
poses, the stacked Jacobian J (eq. 3) and the bias acceleration J̇v. This module resolves the
frames once against a controller MultibodyPlant and evaluates those quantities for a plant context.
"""

import dataclasses

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.multibody.tree import JacobianWrtVariable

from opspace.systems.operational_space import SPATIAL_DIRECTIONS, direction_indices


@dataclasses.dataclass
class OperationalFrameConfig:
    """One operational point O attached to a frame F of the robot.

    Attributes:
        frame: name of F in the controller model (a body frame or any frame the model file names).
        model_instance: the model instance that holds F, or the name of the robot whose instance
            it is (instances are named `<robot>::<model>`); empty when the frame name is unique.
        offset: p_FO, the operational point in F, metres.
        rpy: R_FO, the orientation of the operational frame O in F, roll-pitch-yaw, rad.
        directions: the operational directions this frame controls, in world coordinates, from
            ("wx", "wy", "wz", "vx", "vy", "vz"); all six for a full pose.
    """

    frame: str = ""
    model_instance: str = ""
    offset: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    directions: list[str] = dataclasses.field(default_factory=lambda: list(SPATIAL_DIRECTIONS))


def resolve_model_instance(plant, name: str):
    """The model instance called `name`, or the one robot `name` was loaded as (`name::model`)."""
    if plant.HasModelInstanceNamed(name):
        return plant.GetModelInstanceByName(name)
    from pydrake.multibody.tree import ModelInstanceIndex

    matches = [
        ModelInstanceIndex(i)
        for i in range(plant.num_model_instances())
        if plant.GetModelInstanceName(ModelInstanceIndex(i)).startswith(f"{name}::")
    ]
    if len(matches) != 1:
        raise ValueError(f"model_instance={name!r} is not a model instance (or robot) of the plant")
    return matches[0]


def resolve_frame(plant, name: str, model_instance: str = ""):
    """Returns the frame `name` of `plant`, with a one-line ValueError naming what is wrong."""
    if model_instance:
        instance = resolve_model_instance(plant, model_instance)
        if not plant.HasFrameNamed(name, instance):
            hint = _hint(model_frame_names(plant, [instance]))
            raise ValueError(f"frame={name!r} is not a frame of model instance {model_instance!r} (frames: {hint})")
        return plant.GetFrameByName(name, instance)
    if not plant.HasFrameNamed(name):
        raise ValueError(
            f"frame={name!r} is not a frame of the robot model (frames: {_hint(model_frame_names(plant))})"
        )
    try:
        return plant.GetFrameByName(name)
    except RuntimeError:
        raise ValueError(f"frame={name!r} is in several model instances: set model_instance") from None


def _hint(names: list[str], count: int = 16) -> str:
    return ", ".join(names[:count]) + (", ..." if len(names) > count else "")


def model_frame_names(plant, instances=None) -> list[str]:
    """The frames a model file names, for a hint: its named frames (`<frame>`s), then its body
    frames in model order; not Drake's own frames (the world, `__model__`, the frames Drake adds
    for each joint, `<joint>_parent`, `<joint>_..._F`, ...).

    Args:
        instances: the model instances to list (default: every instance but the world's).
    """
    from pydrake.multibody.tree import ModelInstanceIndex

    if instances is None:
        instances = [ModelInstanceIndex(i) for i in range(plant.num_model_instances())]
    instances = [i for i in instances if i != plant.world_body().model_instance()]
    joints = [plant.get_joint(j) for j in plant.GetJointIndices()]
    joint_frames = {int(f.index()) for j in joints for f in (j.frame_on_parent(), j.frame_on_child())}
    joint_prefixes = tuple(f"{j.name()}_" for j in joints)
    named, bodies = [], []
    for instance in instances:
        for index in plant.GetFrameIndices(instance):
            frame = plant.get_frame(index)
            if frame.is_body_frame():
                bodies.append(frame.name())
            elif not (
                int(index) in joint_frames
                or frame.name().startswith("_")
                or (frame.name().startswith(joint_prefixes) and frame.name().endswith(("_F", "_M")))
            ):
                named.append(frame.name())
    return list(dict.fromkeys(named + bodies))


class OperationalFrames:
    """The stacked kinematics of several operational frames of one controller plant.

    Args:
        plant: a finalized MultibodyPlant (the controller's model).
        frames: the operational frames, in the order their rows are stacked.
    """

    def __init__(self, plant, frames: list[OperationalFrameConfig]):
        if not frames:
            raise ValueError("operational_frames=[] names no operational frame")
        self._plant = plant
        self._configs = [dataclasses.replace(f) for f in frames]
        self._frames = []
        self._offsets = []
        self._R_FO = []
        self._rows = []
        for config in self._configs:
            self._frames.append(resolve_frame(plant, config.frame, config.model_instance))
            offset = np.asarray(config.offset, dtype=float)
            if offset.shape != (3,) or not np.all(np.isfinite(offset)):
                raise ValueError(f"offset={config.offset!r} of frame {config.frame!r} is not 3 finite numbers")
            self._offsets.append(offset)
            rpy = np.asarray(config.rpy, dtype=float)
            if rpy.shape != (3,) or not np.all(np.isfinite(rpy)):
                raise ValueError(f"rpy={config.rpy!r} of frame {config.frame!r} is not 3 finite angles")
            self._R_FO.append(RollPitchYaw(rpy).ToRotationMatrix().matrix())
            self._rows.append(direction_indices(config.directions))
        self._world = plant.world_frame()
        # One frame with all six directions: the servo's common case, served without copies.
        self._single_full = len(self._frames) == 1 and len(self._rows[0]) == 6
        self._sizes = [len(r) for r in self._rows]
        self.num_directions = int(sum(self._sizes))
        self.num_frames = len(self._frames)
        # Row slices of each frame in the stacked operational vector.
        starts = np.cumsum([0] + self._sizes)
        self.slices = [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]

    @property
    def configs(self) -> list[OperationalFrameConfig]:
        return self._configs

    def frame(self, k: int):
        """The plant frame F of operational frame k."""
        return self._frames[k]

    def rows(self, k: int) -> np.ndarray:
        """The spatial rows (into [ω; v]) kept for frame k."""
        return self._rows[k]

    def rotational_rows(self) -> np.ndarray:
        """Per stacked operational row: True for a rotational ([ω]) row, False for a translational one."""
        return np.concatenate([rows < 3 for rows in self._rows])

    def chain_length(self) -> float:
        """The characteristic length L of the arm, m: the longest kinematic chain from the world to an
        operational point, summed over its links (the distance, fixed in each body, from where a
        joint enters the body to where the next one leaves it, or to the operational point), plus
        the travel of its prismatic joints. An upper bound on the reach; it scales with the model's
        lengths (a model drawn in mm gives 1000 × the value in m).
        """
        plant = self._plant
        joint_of_child = {}
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            joint_of_child[joint.child_body().index()] = joint
        world = plant.world_body().index()
        lengths = []
        for frame, offset in zip(self._frames, self._offsets):
            X_BF = frame.GetFixedPoseInBodyFrame()
            point = X_BF.translation() + X_BF.rotation().matrix() @ offset  # O in its body B
            body = frame.body().index()
            length = 0.0
            while body != world and body in joint_of_child:
                joint = joint_of_child[body]
                length += float(np.linalg.norm(point - joint.frame_on_child().GetFixedPoseInBodyFrame().translation()))
                if joint.type_name() == "prismatic":
                    travel = np.abs(np.concatenate([joint.position_lower_limits(), joint.position_upper_limits()]))
                    length += float(travel[np.isfinite(travel)].max(initial=0.0))
                point = joint.frame_on_parent().GetFixedPoseInBodyFrame().translation()
                body = joint.parent_body().index()
            lengths.append(length)
        return max(lengths)

    def pose(self, context, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(R_WO, p_WO) of operational frame k for the positions in `context`."""
        X_WF = self._frames[k].CalcPoseInWorld(context).GetAsMatrix4()
        R_WF = X_WF[:3, :3]
        return R_WF @ self._R_FO[k], X_WF[:3, 3] + R_WF @ self._offsets[k]

    def frame_origin(self, context, k: int) -> np.ndarray:
        """p_WF: the origin of frame k's frame F (where an effector holds an object)."""
        return self._frames[k].CalcPoseInWorld(context).translation()

    def poses(self, context) -> list[tuple[np.ndarray, np.ndarray]]:
        """(R_WO, p_WO) of every operational frame for the positions in `context`."""
        result = []
        for frame, offset, R_FO in zip(self._frames, self._offsets, self._R_FO):
            X_WF = frame.CalcPoseInWorld(context).GetAsMatrix4()
            R_WF = X_WF[:3, :3]
            result.append((R_WF @ R_FO, X_WF[:3, 3] + R_WF @ offset))
        return result

    def full_jacobian(self, context, k: int) -> np.ndarray:
        """The 6×n Jacobian of operational frame k's point O, all rows [ω; v] in W."""
        return self._plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, self._frames[k], self._offsets[k], self._world, self._world
        )

    def jacobian(self, context) -> np.ndarray:
        """The stacked Jacobian J (m×n) of the operational points w.r.t. v, rows [ω; v] in W."""
        if self._single_full:
            return self._plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, self._frames[0], self._offsets[0], self._world, self._world
            )
        blocks = []
        for frame, offset, rows in zip(self._frames, self._offsets, self._rows):
            J_WO = self._plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, frame, offset, self._world, self._world
            )
            blocks.append(J_WO[rows])
        return blocks[0] if len(blocks) == 1 else np.vstack(blocks)

    def bias_acceleration(self, context) -> np.ndarray:
        """J̇v of the operational points (stacked, selected rows), for the state in `context`."""
        if self._single_full:
            return self._plant.CalcBiasSpatialAcceleration(
                context, JacobianWrtVariable.kV, self._frames[0], self._offsets[0], self._world, self._world
            ).get_coeffs()
        blocks = []
        for frame, offset, rows in zip(self._frames, self._offsets, self._rows):
            A_WO = self._plant.CalcBiasSpatialAcceleration(
                context, JacobianWrtVariable.kV, frame, offset, self._world, self._world
            )
            blocks.append(A_WO.get_coeffs()[rows])
        return blocks[0] if len(blocks) == 1 else np.concatenate(blocks)
