"""BypassedContactForce: the contact force a robot takes on bodies its wrist sensor cannot see."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector

from opspace.systems.leaf_system import LeafSystemWithoutWitnesses
from opspace.systems.wrist_force_sensor import bodies_beyond


class BypassedContactForce(LeafSystemWithoutWitnesses):
    """For each wrist sensor, the contact force the environment applies to its robot before it.

    .. pydrake_system::

        name: BypassedContactForce
        input_ports:
        - contact_results
        output_ports:
        - bypassed_force

    A wrist sensor measures the contact on the bodies beyond its weld. Contact that lands on the
    robot's other bodies (a wrist housing that reaches the surface before the tool) bypasses it:
    the force loop does not see, hence does not regulate, that force. Output k is ‖Σ f‖, N, over
    the contacts between a body of sensor k's robot that is not beyond the sensor and a body of
    another model instance (the robot's contacts with itself excluded), point contacts and
    hydroelastic ones alike; 0 while every contact is seen.

    Args:
        plant: the simulated, finalized MultibodyPlant.
        sensors: (robot model instance, sensor weld joint) per sensor.
    """

    def __init__(self, *, plant, sensors):
        super().__init__()
        self._inboard = []
        self._robot = []
        for instance, joint in sensors:
            robot = set(plant.GetBodyIndices(instance))
            self._robot.append(robot)
            self._inboard.append(robot - bodies_beyond(plant, joint))
        # Geometry -> body, for hydroelastic contacts (reported by geometry).
        bodies = [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())]
        self._body_of_geometry = {
            geometry: body.index() for body in bodies for geometry in plant.GetCollisionGeometriesForBody(body)
        }
        self._contact_port = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("bypassed_force", BasicVector(len(sensors)), self._calc)

    def get_contact_results_input_port(self):
        return self._contact_port

    @staticmethod
    def AddToBuilder(*, builder, plant, sensors):
        """Adds the monitor and connects it to `plant`'s contact results."""
        monitor = builder.AddSystem(BypassedContactForce(plant=plant, sensors=sensors))
        monitor.set_name("bypassed_contact_force")
        builder.Connect(plant.get_contact_results_output_port(), monitor.get_contact_results_input_port())
        return monitor

    def _calc(self, context, output):
        results = self._contact_port.Eval(context)
        pairs = []  # (body A, body B, force on B in W)
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            pairs.append((info.bodyA_index(), info.bodyB_index(), np.asarray(info.contact_force())))
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            a = self._body_of_geometry.get(surface.id_M())
            b = self._body_of_geometry.get(surface.id_N())
            if a is not None and b is not None:  # F_Ac_W acts on the body of id_M
                pairs.append((a, b, -np.asarray(info.F_Ac_W().translational())))
        forces = np.zeros(len(self._inboard))
        for k, (inboard, robot) in enumerate(zip(self._inboard, self._robot)):
            total = np.zeros(3)
            for a, b, f_B in pairs:
                if b in inboard and a not in robot:
                    total += f_B
                elif a in inboard and b not in robot:
                    total -= f_B
            forces[k] = np.linalg.norm(total)
        output.SetFromVector(forces)
