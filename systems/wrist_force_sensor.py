"""WristForceSensor: a wrist force/torque sensor read from a welded tool joint's reaction wrench."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import BasicVector

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses


def bodies_beyond(plant, joint) -> set:
    """The indices of the bodies `joint` carries: its child and every body outboard of it.

    (GetBodiesKinematicallyAffectedBy is empty for a weld: it has no mobility.)
    """
    carried = {joint.child_body().index()}
    grew = True
    while grew:
        grew = False
        for index in plant.GetJointIndices():
            other = plant.get_joint(index)
            if other.parent_body().index() in carried and other.child_body().index() not in carried:
                carried.add(other.child_body().index())
                grew = True
    return carried


class _WristForceSensors(LeafSystemWithoutWitnesses):
    """The reaction and pose inputs and the stacked wrench output shared by both sensor systems."""

    def __init__(self, geometries, output_name):
        super().__init__()
        self._geometries = geometries
        self._reaction_port = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses_port = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort(output_name, BasicVector(6 * len(geometries)), self._calc)

    def get_reaction_forces_input_port(self):
        return self._reaction_port

    def get_body_poses_input_port(self):
        return self._poses_port

    def _connect(self, builder, plant):
        builder.Connect(plant.get_reaction_forces_output_port(), self.get_reaction_forces_input_port())
        builder.Connect(plant.get_body_poses_output_port(), self.get_body_poses_input_port())
        return self

    def _calc(self, context, output):
        # The plant's lists are converted to Python once per evaluation, for every sensor here.
        reactions = self._reaction_port.Eval(context)
        poses = self._poses_port.Eval(context)
        output.SetFromVector([value for g in self._geometries for value in g.wrench(reactions, poses)])


class WristForceSensor(_WristForceSensors):
    """The wrench a tool exerts on its environment, measured at the wrist of the simulated plant.

    .. pydrake_system::

        name: WristForceSensor
        input_ports:
        - reaction_forces
        - body_poses
        output_ports:
        - measured_wrench

    The tool is welded to the flange by the fixed joint `sensor_joint`; the plant reports that
    joint's reaction, the wrench F_parent→tool the flange applies on the tool. The tool's balance
    F_parent→tool + W_gravity + F_env→tool = m_T a_T gives the wrench the tool exerts on its
    environment, F_tool→env = F_parent→tool + W_gravity, neglecting the tool's own inertial wrench
    (the sensor is tared for the tool's weight as a real one is; with a 0.2 kg tool the neglected
    term is 0.2 N per m/s² of tool acceleration). The output is that wrench at the operational
    point O, [τ; f] in world.

    Args:
        plant: the simulated, finalized MultibodyPlant.
        sensor_joint: the weld joint between flange and tool.
        frame: the frame F that carries the operational point.
        offset: p_FO, m.
    """

    def __init__(self, *, plant, sensor_joint, frame, offset):
        super().__init__([_SensorGeometry(plant, sensor_joint, frame, offset)], "measured_wrench")

    @property
    def tool_mass(self) -> float:
        return self._geometries[0].tool_mass

    @staticmethod
    def AddToBuilder(*, builder, plant, sensor_joint, frame, offset):
        """Adds the sensor and connects it to `plant`'s reaction forces and body poses."""
        sensor = builder.AddSystem(WristForceSensor(plant=plant, sensor_joint=sensor_joint, frame=frame, offset=offset))
        sensor.set_name(f"wrist_sensor_{sensor_joint.name()}")
        return sensor._connect(builder, plant)


class WristForceSensors(_WristForceSensors):
    """Several `WristForceSensor`s in one system: `measured_wrenches`, 6 per sensor, stacked.

    .. pydrake_system::

        name: WristForceSensors
        input_ports:
        - reaction_forces
        - body_poses
        output_ports:
        - measured_wrenches

    Each wrench is the one a `WristForceSensor` of the same joint, frame and offset gives, to the
    bit. One system reads the plant's reaction and pose lists once for all of them: pydrake
    converts each list to Python objects at every evaluation, the larger part of a sensor's cost.

    Args:
        plant: the simulated, finalized MultibodyPlant.
        sensors: (sensor_joint, frame, offset) of each sensor, as `WristForceSensor` takes them.
    """

    def __init__(self, *, plant, sensors):
        if not sensors:
            raise ValueError("WristForceSensors needs at least one sensor")
        geometries = [_SensorGeometry(plant, joint, frame, offset) for joint, frame, offset in sensors]
        super().__init__(geometries, "measured_wrenches")

    @property
    def tool_masses(self) -> list[float]:
        return [g.tool_mass for g in self._geometries]

    @staticmethod
    def AddToBuilder(*, builder, plant, sensors):
        """Adds the sensors and connects them to `plant`'s reaction forces and body poses."""
        return builder.AddSystem(WristForceSensors(plant=plant, sensors=sensors))._connect(builder, plant)


class _SensorGeometry:
    """One sensor's fixed geometry as arrays, and its wrench from the plant's lists."""

    def __init__(self, plant, sensor_joint, frame, offset):
        self.joint_index = int(sensor_joint.index())
        self.child_index = int(sensor_joint.child_body().index())
        X_CJc = sensor_joint.frame_on_child().GetFixedPoseInBodyFrame()
        self.frame_body_index = int(frame.body().index())
        X_BF = frame.GetFixedPoseInBodyFrame()
        # Mass and centre of mass of everything the sensor carries.
        context = plant.CreateDefaultContext()
        points, mass = [], 0.0
        for index in sorted(bodies_beyond(plant, sensor_joint)):
            body = plant.get_body(index)
            m = body.default_mass()
            if m > 0:
                points.append((int(index), m, np.asarray(body.CalcCenterOfMassInBodyFrame(context)).tolist()))
                mass += m
        self.tool_points = points
        self.tool_mass = mass
        gravity = np.asarray(plant.gravity_field().gravity_vector(), dtype=float)
        self.gravity = gravity.tolist()
        self.tool_weight = (mass * gravity).tolist()
        self.R_CJc = X_CJc.rotation().matrix().tolist()
        self.p_CJc = X_CJc.translation().tolist()
        self.p_BO = (X_BF @ np.asarray(offset, dtype=float)).tolist()  # p_BO = X_BF p_FO

    def wrench(self, reactions, poses) -> list[float]:
        """[τ; f] at O in world. It runs at every logged step: one pydrake call per pose (its
        3×4 matrix) and one for the reaction [τ; f], then scalar arithmetic on Python floats
        (numpy's per-call cost on 3-vectors is ten times the arithmetic)."""
        X_WC = poses[self.child_index].GetAsMatrix34().tolist()
        tau_J = _rotate(self.R_CJc, (coeffs := reactions[self.joint_index].get_coeffs().tolist())[:3])
        force_J = _rotate(self.R_CJc, coeffs[3:])
        tau, force = _rotate(X_WC, tau_J), _rotate(X_WC, force_J)  # R_WJc = R_WC R_CJc
        p_WJc = _transform(X_WC, self.p_CJc)
        p_WO = _transform(poses[self.frame_body_index].GetAsMatrix34().tolist(), self.p_BO)
        # Shift from Jc to O: τ_O = τ_Jc + (p_Jc − p_O) × f. The carried bodies' weights m_i g
        # are parallel: their moment about O is (Σ m_i p_i − M p_O) × g.
        M = self.tool_mass
        moment = [-M * p_WO[0], -M * p_WO[1], -M * p_WO[2]]
        for index, m, p_BoBcm in self.tool_points:
            p = _transform(poses[index].GetAsMatrix34().tolist(), p_BoBcm)
            moment = [moment[0] + m * p[0], moment[1] + m * p[1], moment[2] + m * p[2]]
        lever = [p_WJc[0] - p_WO[0], p_WJc[1] - p_WO[1], p_WJc[2] - p_WO[2]]
        shift, weight = _cross(lever, force), _cross(moment, self.gravity)
        W = self.tool_weight
        return [
            tau[0] + shift[0] + weight[0],
            tau[1] + shift[1] + weight[1],
            tau[2] + shift[2] + weight[2],
            force[0] + W[0],
            force[1] + W[1],
            force[2] + W[2],
        ]


def _rotate(X, v):
    """R v, R the upper-left 3×3 of X (rows, Python floats)."""
    return [X[0][0] * v[0] + X[0][1] * v[1] + X[0][2] * v[2],
            X[1][0] * v[0] + X[1][1] * v[1] + X[1][2] * v[2],
            X[2][0] * v[0] + X[2][1] * v[1] + X[2][2] * v[2]]  # fmt: skip


def _transform(X, v):
    """R v + p of a 3×4 pose [R p] (rows, Python floats)."""
    return [X[0][0] * v[0] + X[0][1] * v[1] + X[0][2] * v[2] + X[0][3],
            X[1][0] * v[0] + X[1][1] * v[1] + X[1][2] * v[2] + X[1][3],
            X[2][0] * v[0] + X[2][1] * v[1] + X[2][2] * v[2] + X[2][3]]  # fmt: skip


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
