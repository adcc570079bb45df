"""A scenario's simulated station and its controller composed by hand, with a system of yours between.

`diagrams.builder` builds a scenario in public steps that each take a DiagramBuilder and return
what they added (like manipulation's `MakeHardwareStation`): `AddSimulatedStation` (plant, robots,
sensors, actuation), `AddOperationalSpaceController` (estimator, servo, references, effort
limits), `AddLoggers`. Here the PUMA of `puma_free_motion` holds its initial pose while a
disturbance of 5 N·m on its shoulder joint is added to the controller's command. At rest the
operational-space servo (proportional gain k_p, no integral action) then settles at the error

    e = k_p⁻¹ Λ⁻¹ J̄ᵀ τ_d = k_p⁻¹ J A⁻¹ τ_d,

which the script compares with the measured error.

    python examples/compose.py
"""

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput

from opspace.diagrams.builder import AddOperationalSpaceController, AddSimulatedStation
from opspace.diagrams.scenario import TrajectoryConfig, load_scenario
from opspace.systems.operational_frames import OperationalFrames

DISTURBANCE = [0.0, 5.0, 0.0, 0.0, 0.0, 0.0]  # N·m, on the shoulder joint


def main(duration: float = 1.5) -> dict:
    scenario = load_scenario("puma_free_motion", [f"duration={duration:g}"])
    scenario.trajectories = [TrajectoryConfig()]  # hold the initial pose

    builder = DiagramBuilder()
    station = AddSimulatedStation(builder, scenario)
    controller = AddOperationalSpaceController(
        builder, scenario, state=station.measured_state, measured_wrench=station.measured_wrench
    )
    # Your own system between the controller and the robot: here a constant joint-torque disturbance.
    disturbance = builder.AddSystem(ConstantVectorSource(np.array(DISTURBANCE)))
    total = builder.AddSystem(Adder(2, len(DISTURBANCE)))
    builder.Connect(controller.generalized_force, total.get_input_port(0))
    builder.Connect(disturbance.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), station.generalized_force)
    state_log = LogVectorOutput(station.state, builder, 0.01)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    x = state_log.FindLog(simulator.get_context()).data()[:, -1]

    # Measured: the tool point's pose against the held one, [rotation vector; translation].
    plant = controller.controller_plant
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, x)
    frames = OperationalFrames(plant, controller.frames)
    R, p = frames.pose(context, 0)
    X_d = controller.initial_poses[0]
    error = (RotationMatrix(R) @ X_d.rotation().inverse()).ToAngleAxis()  # Drake's log(R R_dᵀ)
    rotation = error.angle() * error.axis()
    measured = np.r_[rotation, p - X_d.translation()]

    # Predicted: e = J A⁻¹ τ_d / k_p at the measured configuration (Drake's J and A).
    frame = plant.GetFrameByName(controller.frames[0].frame)
    J = plant.CalcJacobianSpatialVelocity(
        context,
        JacobianWrtVariable.kV,
        frame,
        np.asarray(controller.frames[0].offset),
        plant.world_frame(),
        plant.world_frame(),
    )
    A = plant.CalcMassMatrix(context)
    kp = scenario.servo.tasks[0].kp[0]
    predicted = J @ np.linalg.solve(A, DISTURBANCE) / kp
    for name, error in (("measured error: ", measured), ("predicted error:", predicted)):
        rotation, position = np.round(1e3 * error[:3], 4), np.round(1e3 * error[3:], 4)
        print(f"{name} rotation {rotation} mrad, position {position} mm")
    difference = np.linalg.norm(measured - predicted) / np.linalg.norm(predicted)
    print(f"relative difference: {difference:.2e}")
    return {"measured": measured, "predicted": predicted, "difference": difference}


if __name__ == "__main__":
    main()
