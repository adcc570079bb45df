"""WristForceSensor: a wrist force/torque sensor read from a welded tool joint's reaction wrench."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import BasicVector

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.operational_space import cross3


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


class WristForceSensor(LeafSystemWithoutWitnesses):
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
        super().__init__()
        self._joint_index = int(sensor_joint.index())
        self._child_index = sensor_joint.child_body().index()
        self._X_CJc = sensor_joint.frame_on_child().GetFixedPoseInBodyFrame()
        self._frame_body_index = frame.body().index()
        self._X_BF = frame.GetFixedPoseInBodyFrame()
        self._offset = np.asarray(offset, dtype=float)
        # Mass and centre of mass of everything the sensor carries.
        context = plant.CreateDefaultContext()
        carried = bodies_beyond(plant, sensor_joint)
        self._tool_bodies = []
        mass = 0.0
        for index in sorted(carried):
            body = plant.get_body(index)
            m = body.default_mass()
            if m > 0:
                p_BoBcm = body.CalcCenterOfMassInBodyFrame(context)
                self._tool_bodies.append((int(index), m, np.asarray(p_BoBcm)))
                mass += m
        self._tool_mass = mass
        self._gravity = np.asarray(plant.gravity_field().gravity_vector())
        # What _calc needs, as arrays (h: a point in homogeneous coordinates, for a 3×4 pose):
        # R_CJc and p_CJc, p_BO = X_BF p_FO, each carried body's mass and centre of mass.
        self._R_CJc = self._X_CJc.rotation().matrix()
        self._h_CJc = np.append(self._X_CJc.translation(), 1.0)
        self._h_BO = np.append(self._X_BF @ self._offset, 1.0)
        self._tool_points = [(index, m, np.append(p, 1.0)) for index, m, p in self._tool_bodies]
        self._tool_weight = mass * self._gravity
        self._reaction_port = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._poses_port = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareVectorOutputPort("measured_wrench", BasicVector(6), self._calc)

    @property
    def tool_mass(self) -> float:
        return self._tool_mass

    def get_reaction_forces_input_port(self):
        return self._reaction_port

    def get_body_poses_input_port(self):
        return self._poses_port

    @staticmethod
    def AddToBuilder(*, builder, plant, sensor_joint, frame, offset):
        """Adds the sensor and connects it to `plant`'s reaction forces and body poses."""
        sensor = builder.AddSystem(WristForceSensor(plant=plant, sensor_joint=sensor_joint, frame=frame, offset=offset))
        sensor.set_name(f"wrist_sensor_{sensor_joint.name()}")
        builder.Connect(plant.get_reaction_forces_output_port(), sensor.get_reaction_forces_input_port())
        builder.Connect(plant.get_body_poses_output_port(), sensor.get_body_poses_input_port())
        return sensor

    def _calc(self, context, output):
        # This runs at every logged step, and each pydrake call costs a microsecond or more: one
        # call per pose (its 3×4 matrix) and one for the reaction ([τ; f]), the rest in numpy.
        reactions = self._reaction_port.Eval(context)
        poses = self._poses_port.Eval(context)
        X_WC = poses[self._child_index].GetAsMatrix34()
        R_WJc = X_WC[:, :3] @ self._R_CJc
        p_WJc = X_WC @ self._h_CJc
        tau, force = (R_WJc @ self._reaction_blocks(reactions[self._joint_index])).T
        p_WO = poses[self._frame_body_index].GetAsMatrix34() @ self._h_BO
        # Shift from Jc to O: τ_O = τ_Jc + (p_Jc − p_O) × f. The carried bodies' weights m_i g
        # are parallel: their moment about O is (Σ m_i p_i − M p_O) × g.
        first_moment = -self._tool_mass * p_WO
        for index, m, h_BoBcm in self._tool_points:
            first_moment += m * (poses[index].GetAsMatrix34() @ h_BoBcm)
        tau = tau + cross3(p_WJc - p_WO, force) + cross3(first_moment, self._gravity)
        output.SetFromVector(np.concatenate([tau, force + self._tool_weight]))

    @staticmethod
    def _reaction_blocks(F):
        """[[τ], [f]] columns of a SpatialForce (3 × 2), in one pydrake call."""
        return F.get_coeffs().reshape(2, 3).T
