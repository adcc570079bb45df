"""Operational-space control of your own MultibodyPlant, wired by hand (no scenario file).

A KUKA iiwa 14 (swap in your own URDF) is welded to the world; the controller's own model of it
is a second MultibodyPlant built from the same file. The estimator (low rate) and the servo (high
rate) move the flange's tool point 10 cm while holding its orientation.

    python examples/own_plant.py
"""

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from opspace import models
from opspace.systems.estimator import DynamicParameterEstimator, DynamicParameterEstimatorConfig
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames
from opspace.systems.pose_trajectory_source import MakeSampledPoseTrajectorySource, PoseTrajectory
from opspace.systems.servo import OperationalSpaceServo, OperationalSpaceServoConfig, TaskGainsConfig

ARM = "package://opspace_models/iiwa14/iiwa14.urdf"  # your robot: any URDF/SDFormat with actuators
BASE = "iiwa_link_0"  # the link to weld to the world
FLANGE = "iiwa_link_7"  # the frame that carries the operational point
Q0 = [0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0]
TIME_STEP = 0.001
SERVO_RATE = 1000.0


def load_arm(plant):
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(models.PACKAGE_XML))  # or your own package.xml
    (arm,) = parser.AddModels(url=ARM)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(BASE, arm))
    return arm


def main(duration: float = 2.0) -> float:
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=TIME_STEP)
    arm = load_arm(plant)
    plant.Finalize()
    plant.SetDefaultPositions(arm, Q0)

    controller_plant = MultibodyPlant(time_step=0.0)  # the controller's own model of the arm
    load_arm(controller_plant)
    controller_plant.Finalize()
    controller_plant.SetDefaultPositions(Q0)

    frames = [OperationalFrameConfig(frame=FLANGE, offset=[0.0, 0.0, 0.1])]
    estimator = builder.AddSystem(
        DynamicParameterEstimator(
            plant=controller_plant, frames=frames, config=DynamicParameterEstimatorConfig(rate=100.0)
        )
    )
    servo = builder.AddSystem(
        OperationalSpaceServo(
            plant=controller_plant,
            frames=frames,
            config=OperationalSpaceServoConfig(rate=SERVO_RATE, tasks=[TaskGainsConfig(kp=[400.0], kv=[40.0])]),
        )
    )
    builder.Connect(plant.get_state_output_port(arm), estimator.get_estimated_state_input_port())
    builder.Connect(plant.get_state_output_port(arm), servo.get_estimated_state_input_port())
    builder.Connect(estimator.get_operational_model_output_port(), servo.get_operational_model_input_port())
    builder.Connect(servo.get_generalized_force_output_port(), plant.get_actuation_input_port(arm))

    # The desired motion: from the initial pose, 10 cm along x in 1.5 s (minimum jerk).
    context = controller_plant.CreateDefaultContext()
    R, p = OperationalFrames(controller_plant, frames).pose(context, 0)
    start = RigidTransform(RotationMatrix(R), p)
    goal = RigidTransform(start.rotation(), p + [0.1, 0.0, 0.0])
    trajectory = PoseTrajectory(times=[0.0, 1.5], poses=[start, goal])
    # The discrete plant steps before the servo at each tick: give the servo the reference one
    # step ahead (see the README's "Timing").
    reference = builder.AddSystem(
        MakeSampledPoseTrajectorySource(trajectory=trajectory, period=1.0 / SERVO_RATE, lookahead=TIME_STEP)
    )
    builder.Connect(reference.get_output_port(), servo.get_desired_motion_input_port())
    no_wrench = builder.AddSystem(ConstantVectorSource(np.zeros(6)))  # free motion: no force control
    builder.Connect(no_wrench.get_output_port(), servo.get_desired_wrench_input_port())
    builder.Connect(no_wrench.get_output_port(), servo.get_measured_wrench_input_port())
    logger = LogVectorOutput(plant.get_state_output_port(arm), builder, 0.01)

    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)

    # The tool point's error at the end, against the trajectory's goal.
    log = logger.FindLog(simulator.get_context())
    controller_plant.SetPositionsAndVelocities(context, log.data()[:, -1])
    _, p_end = OperationalFrames(controller_plant, frames).pose(context, 0)
    error = float(np.linalg.norm(p_end - goal.translation()))
    print(f"tool point {1e3 * error:.3f} mm from its goal after {duration:g} s")
    return error


if __name__ == "__main__":
    main()
