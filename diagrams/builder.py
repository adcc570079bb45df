"""Builds the Diagram of a scenario, in public steps that each take a DiagramBuilder.

`build_diagram(scenario=...)` composes them, as `opspace run` does:

* `AddSimulatedStation`: the plant and SceneGraph, the robots, the held object and its welds,
  payloads, directives, wrist force sensors and sensor noise (a `SimulatedStation`);
* `AddOperationalSpaceController`: the estimator, the servo, the dextrous null space and the
  allocator when the scenario has them, the references and the effort limits (an
  `OperationalSpaceController`);
* `AddLoggers`: the logged signals of a run (`log_ports`);
* `AddScenarioVisualizer`: the Meshcat scene and the operational frames.

Like manipulation's `MakeHardwareStation`, each returns what it added, so a diagram of your own
can take the station alone, or the controller alone on your own plant.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.symbolic import Variable, floor, if_then_else, logical_or
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    PassThrough,
    Saturation,
    SymbolicVectorSystem,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from opspace.diagrams.log_columns import operational_frame_names
from opspace.diagrams.robot import (
    add_object,
    add_payload,
    add_robot,
    apply_initial_positions,
    grasp_frame,
    make_controller_plant,
    make_parser,
    robot_instance,
)
from opspace.diagrams.scenario import RobotConfig, Scenario, TrajectoryConfig
from opspace.diagrams.visualization import AddVisualizer, force_drawing_scale
from opspace.systems.allocator import AugmentedObjectAllocator
from opspace.systems.bypassed_contact import BypassedContactForce
from opspace.systems.dextrous_null_space import DextrousNullSpace
from opspace.systems.estimator import DynamicParameterEstimator
from opspace.systems.measurement_noise import MeasurementNoise
from opspace.systems.operational_frames import OperationalFrameConfig, OperationalFrames, resolve_frame
from opspace.systems.pose_trajectory_source import MakeSampledPoseTrajectorySource, PoseTrajectory
from opspace.systems.servo import OperationalSpaceServo
from opspace.systems.wrist_force_sensor import WristForceSensor, WristForceSensors, bodies_beyond


@dataclasses.dataclass
class BuiltDiagram:
    """A built scenario and the handles a run needs.

    Attributes:
        diagram: the Diagram.
        plant: the simulated MultibodyPlant.
        robots: the robots' model instances in `plant`, in the scenario's order.
        object_body: the held object's body in `plant`, or None.
        controller_plant: the controller's own model of the robots.
        estimator, servo: the two levels of the controller.
        dextrous: the DextrousNullSpace, when the scenario has one.
        allocator: the AugmentedObjectAllocator, when the scenario has one.
        loggers: signal name -> VectorLogSink (state, generalized_force, operational_force,
            status, measured_wrench).
        motion_trajectories: the desired motion of each frame (`Evaluate(t)` gives the
            reference for time t, without the servo's lookahead).
        wrench_trajectories: the desired wrench of each frame, [τ; f] in world, against time.
        end_time: the time at which the desired motion ends.
        visualizer: the `diagrams.visualization.Visualizer`, when built with a Meshcat.
        station: what `AddSimulatedStation` added (ports included).
        controller: what `AddOperationalSpaceController` added (ports included).
    """

    diagram: object
    plant: object
    robots: list
    object_body: object
    controller_plant: object
    estimator: DynamicParameterEstimator
    servo: OperationalSpaceServo
    dextrous: object
    allocator: object
    loggers: dict
    motion_trajectories: list
    wrench_trajectories: list
    end_time: float
    simulator: object = None
    visualizer: object = None
    station: SimulatedStation = None
    controller: OperationalSpaceController = None


class EffortLimits(Diagram):
    """The last stage before the plant: Γ within the effort limits, and the status of that Γ.

    .. pydrake_system::

        name: EffortLimits
        input_ports:
        - generalized_force
        - controller_status
        output_ports:
        - generalized_force
        - status

    Whichever systems compose Γ (the servo alone, the servo plus the dextrous null-space torques,
    or the allocator), the command is limited here, and `status` describes the torque the plant
    receives: bit 0 when the command was beyond an effort limit on that sample (and was clamped
    here, when `clamp`; the plant clamps it otherwise), or, when `controller_drives` (the servo's
    Γ is part of the command), when the servo clamped its own share; the controller's other bits
    as they are (bit 1: a non-finite input held). With an allocator the servo's Γ is not the
    plant's and its bit 0 is not passed on. Stateless: both outputs follow their inputs.

    It is evaluated at every plant step, so it is made of Drake's C++ systems alone: a
    `Saturation` (or a `PassThrough` when not clamping) for Γ, and a `SymbolicVectorSystem` for
    the status bits (for status s and beyond b: s | b, or (s & ~1) | b without the servo's bit).
    """

    def __init__(self, *, lower: np.ndarray, upper: np.ndarray, clamp: bool, controller_drives: bool):
        super().__init__()
        lower, upper = np.asarray(lower, float), np.asarray(upper, float)
        n = len(lower)
        builder = DiagramBuilder()
        force = builder.AddSystem(Saturation(lower, upper) if clamp else PassThrough(n))
        force.set_name("clamp" if clamp else "pass_through")
        Gamma = [Variable(f"Gamma_{i}") for i in range(n)]
        status = Variable("controller_status")
        beyond = [Gamma[i] > upper[i] for i in range(n) if np.isfinite(upper[i])]
        beyond += [Gamma[i] < lower[i] for i in range(n) if np.isfinite(lower[i])]
        # The status bits are small non-negative integers held as doubles: s & ~1 = 2 ⌊s/2⌋.
        without_bit = 2.0 * floor(status / 2.0)
        kept = status if controller_drives else without_bit
        if beyond:
            beyond_any = beyond[0] if len(beyond) == 1 else logical_or(*beyond)
            bits = if_then_else(beyond_any, without_bit + 1.0, kept)
        else:
            bits = kept
        stage = builder.AddSystem(SymbolicVectorSystem(input=[*Gamma, status], output=[bits]))
        stage.set_name("status_bits")
        inputs = builder.AddSystem(Multiplexer([n, 1]))
        inputs.set_name("status_inputs")
        builder.Connect(inputs.get_output_port(), stage.get_input_port())
        builder.ExportInput(force.get_input_port(), "generalized_force")
        builder.ConnectInput("generalized_force", inputs.get_input_port(0))
        builder.ExportInput(inputs.get_input_port(1), "controller_status")
        builder.ExportOutput(force.get_output_port(), "generalized_force")
        builder.ExportOutput(stage.get_output_port(), "status")
        builder.BuildInto(self)


def initial_frame_poses(controller_plant, frames: list[OperationalFrameConfig]) -> list[RigidTransform]:
    """X_WO of every operational frame at the robots' initial configuration."""
    frames = OperationalFrames(controller_plant, frames)
    context = controller_plant.CreateDefaultContext()
    return [RigidTransform(RotationMatrix(R), p) for R, p in frames.poses(context)]


def make_pose_trajectory(trajectory: TrajectoryConfig, X_W0: RigidTransform) -> PoseTrajectory:
    """The desired motion of one frame: from its initial pose through the key poses."""
    times, poses = [], []
    R = X_W0.rotation()
    if trajectory.start_at_initial_pose or not trajectory.key_poses:
        times.append(0.0)
        poses.append(X_W0)
    for key in trajectory.key_poses:
        if key.rpy is not None:
            R = RollPitchYaw(key.rpy).ToRotationMatrix()
        times.append(key.time)
        poses.append(RigidTransform(R, np.asarray(key.xyz, dtype=float)))
    return PoseTrajectory(times=times, poses=poses)


def make_wrench_trajectory(setpoints, *, advance: float = 0.0) -> PiecewisePolynomial:
    """Desired wrench through the set-points (first-order hold), `advance` seconds early."""
    if not setpoints:
        return PiecewisePolynomial(np.zeros((6, 1)))
    times = [s.time - advance for s in setpoints]
    values = np.array([s.wrench for s in setpoints], dtype=float).T
    if len(times) == 1:
        return PiecewisePolynomial(values[:, :1])
    return PiecewisePolynomial.FirstOrderHold(times, values)


def reference_lookahead(scenario: Scenario) -> float:
    """How far ahead of its tick the servo needs its references, s.

    With sampled output ports (Drake's default for a discrete plant) the plant advances in an
    unrestricted update, before the servo's discrete update at the same tick: the servo sees the
    state at t + h and its command acts from t + h on, so it is given the reference for t + h.
    With live output ports both updates happen together and no lookahead applies.
    """
    return scenario.plant.time_step if scenario.plant.use_sampled_output_ports else 0.0


def object_frames(scenario: Scenario) -> list[OperationalFrameConfig]:
    """The object's operational point O through each grasp: one operational frame per effector."""
    held = scenario.object
    frames = []
    for grasp in held.grasps:
        X_FO = grasp.X_FO.GetDeterministicValue()
        frames.append(
            OperationalFrameConfig(
                frame=grasp.frame,
                model_instance=grasp.robot,
                offset=list(X_FO.translation()),
                rpy=list(RollPitchYaw(X_FO.rotation()).vector()),
                directions=list(held.directions),
            )
        )
    return frames


def load_inertia(scenario: Scenario, object_body=None) -> np.ndarray:
    """The held object's spatial inertia about its operational point O, expressed in O (6×6).

    From `object_body` when given (a body of `scenario.object`), else from the object's file.
    """
    if object_body is None:
        object_body = add_object(MultibodyPlant(time_step=0.0), scenario.object, with_geometry=False)
    X_BO = scenario.object.X_BO.GetDeterministicValue()
    M_BBo_B = object_body.default_spatial_inertia()
    return M_BBo_B.Shift(X_BO.translation()).ReExpress(X_BO.rotation().inverse()).CopyToFullMatrix6()


def operational_frames(scenario: Scenario) -> list[OperationalFrameConfig]:
    return object_frames(scenario) if scenario.object is not None else scenario.operational_frames


@dataclasses.dataclass
class SimulatedStation:
    """What `AddSimulatedStation` added: the simulated world the controller acts on.

    Attributes:
        plant: the simulated MultibodyPlant (discrete, with its SceneGraph).
        scene_graph: its SceneGraph.
        robots: the robots' model instances in `plant`, in the scenario's order.
        object_body: the held object's body, or None.
        state: output port, the robots' true state [q; v] in the controller model's order.
        measured_state: output port, that state as the joint sensors report it (`sensors:`).
        wrist_wrench: output port, the true wrist wrench of every task frame, 6 each ([τ; f] at
            the operational point, in world): the force-controlled frames' sensors, zeros for
            the other frames.
        measured_wrench: output port, those wrenches as the sensors report them (`sensors:`).
        grasp_wrenches: output port, the wrench each grasp's tool applies to the object at O
            (where every robot that holds it has a wrist sensor), or None.
        bypassed_contact_force: output port, contact that reaches a force-controlled robot
            before its sensor (unseen, hence unregulated), or None.
        generalized_force: input port, Γ in the controller model's order, sent to the robots'
            actuation inputs (u = B⁺ Γ).
    """

    plant: object
    scene_graph: object
    robots: list
    object_body: object
    state: object
    measured_state: object
    wrist_wrench: object
    measured_wrench: object
    grasp_wrenches: object
    bypassed_contact_force: object
    generalized_force: object


@dataclasses.dataclass
class OperationalSpaceController:
    """What `AddOperationalSpaceController` added: the two levels and what feeds them.

    Attributes:
        controller_plant: the controller's own model of the robots.
        estimator, servo: the two levels of the controller.
        dextrous: the DextrousNullSpace, or None.
        allocator: the AugmentedObjectAllocator, or None.
        effort_limits: the last stage before the plant (Γ within the effort limits, its status).
        frames: the operational frames (one per grasp for an object).
        task_frames: the frames with a desired motion of their own (the object's point O alone
            for an object).
        desired_motion, desired_wrench: output ports of the reference sources, stacked over the
            task frames.
        generalized_force: output port, the command Γ within the effort limits.
        status: output port, the status of that command (`systems.servo` STATUS_* bits).
        null_space_torque: output port, the null-space torques the allocator adds, or None.
        motion_trajectories: the desired motion of each task frame (`Evaluate(t)` gives the
            reference for time t, without the servo's lookahead).
        wrench_trajectories: the desired wrench of each task frame, [τ; f] in world, against time.
        initial_poses: X_W of each task frame at the robots' initial configuration.
        end_time: the time at which the desired motion ends.
    """

    controller_plant: object
    estimator: DynamicParameterEstimator
    servo: OperationalSpaceServo
    dextrous: object
    allocator: object
    effort_limits: object
    frames: list
    task_frames: list
    desired_motion: object
    desired_wrench: object
    generalized_force: object
    status: object
    null_space_torque: object
    motion_trajectories: list
    wrench_trajectories: list
    initial_poses: list
    end_time: float


@dataclasses.dataclass
class ScenarioPlant:
    """What `AddScenarioPlant` added: the simulated plant and its SceneGraph, the robots' model
    instances (in the scenario's order) and the held object's body (or None)."""

    plant: object
    scene_graph: object
    robots: list
    object_body: object


def AddScenarioPlant(builder, scenario: Scenario) -> ScenarioPlant:
    """Adds the simulated plant of `scenario` to `builder`, finalized, with nothing connected.

    The plant and SceneGraph (`scenario.plant`), the robots at their initial positions, the held
    object with one weld constraint per grasp (placed where the first grasp holds it), the
    unknown payloads and the directives. `AddSimulatedStation` adds the sensors and the
    actuation to it; a baseline controller of your own can take the plant alone.
    """
    plant, scene_graph = AddMultibodyPlant(scenario.plant, builder)
    robots = [
        add_robot(plant, config, with_geometry=True, setting=f"robots[{k}]") for k, config in enumerate(scenario.robots)
    ]
    object_body = None
    if scenario.object is not None:
        held = scenario.object
        object_body = add_object(plant, held, with_geometry=True)
        X_BO = held.X_BO.GetDeterministicValue()
        for grasp in held.grasps:
            frame = grasp_frame(plant, scenario.robots, grasp)
            X_AO = frame.GetFixedPoseInBodyFrame() @ grasp.X_FO.GetDeterministicValue()
            plant.AddWeldConstraint(frame.body(), X_AO, object_body, X_BO)
    for k, payload in enumerate(scenario.controller_model.unknown_payloads):
        # Carried by the simulated robot only: the controller's model does not know it.
        add_payload(plant, scenario.robots, payload, name=f"unknown_payload_{k}", with_geometry=True)
    if scenario.directives:
        parser = make_parser(plant, package_paths={k: v for r in scenario.robots for k, v in r.package_paths.items()})
        try:
            ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant, parser)
        except RuntimeError as error:
            raise ValueError(f"directives: {str(error).strip().splitlines()[0]}") from None
    plant.Finalize()
    for k, (instance, config) in enumerate(zip(robots, scenario.robots)):
        apply_initial_positions(plant, instance, config, f"robots[{k}]")
    if object_body is not None:
        _place_object(plant, scenario, object_body)
    return ScenarioPlant(plant=plant, scene_graph=scene_graph, robots=robots, object_body=object_body)


def AddSimulatedStation(builder, scenario: Scenario, *, controller_plant=None) -> SimulatedStation:
    """Adds the simulated world of `scenario` to `builder`; returns what it added.

    `AddScenarioPlant` (plant, robots, object, welds, payloads, directives), the wrist force
    sensors of the force-controlled frames and of the grasps, the joint and wrist sensors'
    noise, and the actuation of every robot from one Γ input.

    Args:
        builder: a DiagramBuilder.
        scenario: the validated scenario.
        controller_plant: the controller's model of the robots, which fixes the order of
            `state` and `generalized_force` (only its structure is used); by default one built
            from `scenario.robots`.
    """
    simulated = AddScenarioPlant(builder, scenario)
    plant, robots, object_body = simulated.plant, simulated.robots, simulated.object_body
    scene_graph = simulated.scene_graph
    if controller_plant is None:
        controller_plant = make_controller_plant(scenario.robots)
    if controller_plant.num_velocities() != sum(plant.num_velocities(r) for r in robots):
        raise ValueError("the controller model and the simulated robots have different numbers of velocities")

    state = _state_selector(builder, plant, robots, controller_plant, scenario)
    wrist_wrench, force_sensors = _wrist_sensors(builder, plant, robots, scenario)
    bypassed = None
    if force_sensors:
        bypassed = BypassedContactForce.AddToBuilder(builder=builder, plant=plant, sensors=force_sensors)
        bypassed = bypassed.get_output_port()
    generalized_force = builder.AddSystem(PassThrough(controller_plant.num_velocities()))
    generalized_force.set_name("generalized_force")
    _connect_actuation(builder, plant, robots, controller_plant, scenario, generalized_force.get_output_port())
    return SimulatedStation(
        plant=plant,
        scene_graph=scene_graph,
        robots=robots,
        object_body=object_body,
        state=state,
        measured_state=_measured_state(builder, scenario, controller_plant, state),
        wrist_wrench=wrist_wrench,
        measured_wrench=_measured_wrench(builder, scenario, wrist_wrench),
        grasp_wrenches=_grasp_sensors(builder, plant, robots, scenario),
        bypassed_contact_force=bypassed,
        generalized_force=generalized_force.get_input_port(),
    )


def AddOperationalSpaceController(
    builder, scenario: Scenario, *, state=None, measured_wrench=None, controller_plant=None
) -> OperationalSpaceController:
    """Adds the controller of `scenario` to `builder`; returns what it added.

    The estimator and the servo (`scenario.estimator`, `scenario.servo`), the dextrous null
    space and the allocator when the scenario has them, the reference sources of the task frames
    (`scenario.trajectories`, `scenario.forces`) and the effort limits of the command.

    Args:
        builder: a DiagramBuilder.
        scenario: the validated scenario.
        state: the output port of the robots' measured [q; v] in the controller model's order
            (a SimulatedStation's `measured_state`, or your own); None leaves the estimated-state
            inputs unconnected.
        measured_wrench: the output port of the task frames' measured wrist wrenches, 6 each
            (a SimulatedStation's `measured_wrench`); None leaves that input unconnected.
        controller_plant: the controller's model of the robots; by default built from
            `scenario.robots` with the scenario's `controller_model` errors (a test may pass a
            perturbed one).
    """
    if controller_plant is None:
        controller_plant = make_controller_plant(scenario.robots, model_error=scenario.controller_model)
    frames = operational_frames(scenario)
    systems = controller_systems(scenario, controller_plant)
    estimator = builder.AddSystem(systems.estimator)
    estimator.set_name("estimator")
    servo = builder.AddSystem(systems.servo)
    servo.set_name("servo")
    builder.Connect(estimator.get_operational_model_output_port(), servo.get_operational_model_input_port())
    inputs = [estimator.get_estimated_state_input_port(), servo.get_estimated_state_input_port()]

    # Desired motion, one source per task frame (the object's alone when there is one), and
    # desired wrench (6 per task frame).
    own_frames = task_frames(scenario)
    lookahead = reference_lookahead(scenario)
    X_W0 = initial_frame_poses(controller_plant, own_frames)
    configs = scenario.trajectories or [TrajectoryConfig() for _ in own_frames]
    trajectories = [make_pose_trajectory(config, X_W0[k]) for k, config in enumerate(configs)]
    sources = []
    for k, trajectory in enumerate(trajectories):
        # The servo reads its reference only at its ticks: a C++ source exact there.
        source = builder.AddSystem(
            MakeSampledPoseTrajectorySource(
                trajectory=trajectory, period=1.0 / scenario.servo.rate, lookahead=lookahead, until=scenario.duration
            )
        )
        source.set_name(f"desired_motion_{k}")
        sources.append(source)
    desired_motion = _stack(builder, [s.get_output_port() for s in sources], "desired_motion")
    builder.Connect(desired_motion, servo.get_desired_motion_input_port())
    wrench_trajectories, wrench_ports = [], []
    for k in range(len(own_frames)):
        setpoints = scenario.forces[k].setpoints if k < len(scenario.forces) else []
        wrench_trajectories.append(make_wrench_trajectory(setpoints))
        source = builder.AddSystem(TrajectorySource(make_wrench_trajectory(setpoints, advance=lookahead)))
        source.set_name(f"desired_wrench_{k}")
        wrench_ports.append(source.get_output_port())
    desired_wrench = _stack(builder, wrench_ports, "desired_wrench")
    builder.Connect(desired_wrench, servo.get_desired_wrench_input_port())

    # The null-space torques (eq. 9, 10 from the servo; eq. 13 from the dextrous section) belong
    # to Γ whichever systems are present, each once: the servo's Γ holds its own, and the
    # dextrous torque joins it; the allocator, which replaces the servo's Γ by Σ J_iᵀ F_i, is
    # given both to add (and to keep within the limits and count in the effort). The dextrous
    # section and the allocator are part of the servo's tick: they run at its rate.
    n = controller_plant.num_velocities()
    dextrous = None
    if systems.dextrous is not None:
        dextrous = builder.AddSystem(systems.dextrous)
        dextrous.set_name("dextrous_null_space")
        inputs.append(dextrous.get_estimated_state_input_port())
        builder.Connect(estimator.get_operational_model_output_port(), dextrous.get_operational_model_input_port())

    def plus_dextrous(port, name):
        if dextrous is None:
            return port
        total = builder.AddSystem(Adder(2, n))
        total.set_name(name)
        builder.Connect(port, total.get_input_port(0))
        builder.Connect(dextrous.get_generalized_force_output_port(), total.get_input_port(1))
        return total.get_output_port()

    # With an allocator, F⊕ is split among the effectors by the minimum-effort QP.
    allocator = null_space = None
    if systems.allocator is not None:
        allocator = builder.AddSystem(systems.allocator)
        allocator.set_name("allocator")
        inputs.append(allocator.get_estimated_state_input_port())
        builder.Connect(servo.get_operational_force_output_port(), allocator.get_augmented_force_input_port())
        builder.Connect(servo.get_effector_dynamics_output_port(), allocator.get_effector_dynamics_input_port())
        null_space = plus_dextrous(servo.get_null_space_force_output_port(), "null_space_torques")
        builder.Connect(null_space, allocator.get_null_space_torque_input_port())
        command = allocator.get_generalized_force_output_port()
    else:
        command = plus_dextrous(servo.get_generalized_force_output_port(), "servo_plus_null_space")
    lower, upper = servo.torque_limits
    limits = builder.AddSystem(
        EffortLimits(
            lower=lower,
            upper=upper,
            clamp=scenario.servo.saturate_torques and bool(np.isfinite(upper).any()),
            controller_drives=allocator is None,
        )
    )
    limits.set_name("effort_limits")
    builder.Connect(command, limits.get_input_port(0))
    builder.Connect(servo.get_status_output_port(), limits.get_input_port(1))
    if state is not None:
        for port in inputs:
            builder.Connect(state, port)
    if measured_wrench is not None:
        builder.Connect(measured_wrench, servo.get_measured_wrench_input_port())
    return OperationalSpaceController(
        controller_plant=controller_plant,
        estimator=estimator,
        servo=servo,
        dextrous=dextrous,
        allocator=allocator,
        effort_limits=limits,
        frames=frames,
        task_frames=own_frames,
        desired_motion=desired_motion,
        desired_wrench=desired_wrench,
        generalized_force=limits.get_output_port(0),
        status=limits.get_output_port(1),
        null_space_torque=null_space,
        motion_trajectories=trajectories,
        wrench_trajectories=wrench_trajectories,
        initial_poses=X_W0,
        end_time=max(trajectory.end_time for trajectory in trajectories),
    )


@dataclasses.dataclass
class ControllerSystems:
    """The controller's LeafSystems of a scenario, not yet in a diagram (`controller_systems`)."""

    estimator: DynamicParameterEstimator
    servo: OperationalSpaceServo
    dextrous: DextrousNullSpace | None
    allocator: AugmentedObjectAllocator | None


def controller_systems(scenario: Scenario, controller_plant) -> ControllerSystems:
    """Constructs the estimator, the servo, and the dextrous section and the allocator when the
    scenario has them, on `controller_plant`; each checks its own configuration.

    The dextrous section and the allocator are part of the servo's tick and run at its rate. The
    allocator runs half a period after the servo's tick: the servo's F⊕ of that tick is then
    ready, and the split reaches the plant's next step (at the tick itself it would be a period
    late).
    """
    frames = operational_frames(scenario)
    augmented = scenario.object is not None
    estimator = DynamicParameterEstimator(plant=controller_plant, frames=frames, config=scenario.estimator)
    servo_config = scenario.servo
    if scenario.dextrous is not None:
        # Γ is the servo's torque plus the dextrous section's: the effort limits clamp that sum,
        # once, as `servo.saturate_torques` asks. The servo clamping its own share too would cut
        # torques that the dextrous ones offset (on macro_micro_planar the two reach ±200 N·m on
        # the base joint while their sum stays below 62).
        servo_config = dataclasses.replace(scenario.servo, saturate_torques=False)
    servo = OperationalSpaceServo(
        plant=controller_plant,
        frames=frames,
        config=servo_config,
        augmented_object=augmented,
        load_inertia=load_inertia(scenario) if augmented else None,
    )
    rate = scenario.servo.rate
    dextrous = allocator = None
    if scenario.dextrous is not None:
        dextrous = DextrousNullSpace(plant=controller_plant, config=scenario.dextrous, rate=rate)
    if scenario.allocator is not None:
        if not augmented:
            raise ValueError("allocator needs an object: it splits the augmented object's force among its grasps")
        allocator = AugmentedObjectAllocator(
            plant=controller_plant, frames=frames, config=scenario.allocator, rate=rate, offset=0.5 / rate
        )
    return ControllerSystems(estimator=estimator, servo=servo, dextrous=dextrous, allocator=allocator)


def log_ports(station: SimulatedStation, controller: OperationalSpaceController) -> dict:
    """Signal name -> output port of every signal a run logs (the names of log.npz)."""
    ports = {
        "state": station.state,
        "generalized_force": controller.generalized_force,
        "operational_force": controller.servo.get_operational_force_output_port(),
        "status": controller.status,
        "measured_wrench": station.wrist_wrench,
    }
    if station.bypassed_contact_force is not None:
        ports["bypassed_contact_force"] = station.bypassed_contact_force
    if controller.dextrous is not None:
        ports["null_space_torque"] = controller.dextrous.get_generalized_force_output_port()
    if station.grasp_wrenches is not None:
        ports["grasp_wrenches"] = station.grasp_wrenches
    if station.object_body is not None:
        ports["effector_dynamics"] = controller.servo.get_effector_dynamics_output_port()
    if controller.allocator is not None:
        ports["effector_wrenches"] = controller.allocator.get_effector_wrenches_output_port()
        ports["internal_wrench"] = controller.allocator.get_internal_wrench_output_port()
        ports["allocation_status"] = controller.allocator.get_status_output_port()
        ports["allocator_null_space_torque"] = controller.null_space_torque
    return ports


def AddLoggers(
    builder, scenario: Scenario, *, station: SimulatedStation, controller: OperationalSpaceController
) -> dict:
    """Adds the run's loggers (`log_ports`) at `scenario.logging.period`; returns name -> VectorLogSink.

    When that period is not the servo's, `servo_ticks` also logs the command at every servo tick
    (the chatter metrics need each).
    """
    period = scenario.logging.period or scenario.plant.time_step
    loggers = {}
    for name, port in log_ports(station, controller).items():
        logger = LogVectorOutput(port, builder, period)
        logger.set_name(f"log_{name}")
        loggers[name] = logger
    if not np.isclose(period, 1.0 / scenario.servo.rate, rtol=1e-9, atol=0.0):
        logger = LogVectorOutput(controller.generalized_force, builder, 1.0 / scenario.servo.rate)
        logger.set_name("log_servo_ticks")
        loggers["servo_ticks"] = logger
    return loggers


def AddScenarioVisualizer(
    builder,
    scenario: Scenario,
    *,
    station: SimulatedStation,
    controller: OperationalSpaceController,
    meshcat,
    live: bool = False,
):
    """Adds `diagrams.visualization.AddVisualizer` for the scenario: the scene, the desired and
    actual operational-frame triads, and the force arrows of the force-controlled frames, drawn
    into `meshcat` and recorded; `live` also sends them to its browsers while the simulation
    runs. Returns the `Visualizer`."""
    return AddVisualizer(
        builder=builder,
        scene_graph=station.scene_graph,
        meshcat=meshcat,
        controller_plant=controller.controller_plant,
        frames=controller.task_frames,
        estimated_state=station.measured_state,
        desired_motion=controller.desired_motion,
        desired_wrench=controller.desired_wrench,
        measured_wrench=station.wrist_wrench,
        names=operational_frame_names(scenario),
        force_frames=[k for k in range(len(controller.task_frames)) if _force_controlled(scenario, k)],
        force_scale=force_drawing_scale(scenario),
        camera_target=np.mean([X.translation() for X in controller.initial_poses], axis=0),
        live=live,
    )


def build_diagram(*, scenario: Scenario, controller_plant=None, meshcat=None, live: bool = False) -> BuiltDiagram:
    """Builds the simulation Diagram of `scenario`: `AddSimulatedStation`,
    `AddOperationalSpaceController`, `AddLoggers` and, with a Meshcat, `AddScenarioVisualizer`.

    Args:
        scenario: the validated scenario.
        controller_plant: the controller's model of the robots; by default built from
            `scenario.robots` (with the scenario's `controller_model` errors) like the simulated
            ones (a test may pass a perturbed one).
        meshcat: when given, the scene and the operational frames are drawn into it and
            recorded; `live` also sends them to its browsers while the simulation runs.
    """
    builder = DiagramBuilder()
    if controller_plant is None:
        controller_plant = make_controller_plant(scenario.robots, model_error=scenario.controller_model)
    station = AddSimulatedStation(builder, scenario, controller_plant=controller_plant)
    controller = AddOperationalSpaceController(
        builder,
        scenario,
        state=station.measured_state,
        measured_wrench=station.measured_wrench,
        controller_plant=controller_plant,
    )
    builder.Connect(controller.generalized_force, station.generalized_force)
    visualizer = None
    if meshcat is not None:
        visualizer = AddScenarioVisualizer(
            builder, scenario, station=station, controller=controller, meshcat=meshcat, live=live
        )
    loggers = AddLoggers(builder, scenario, station=station, controller=controller)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "opspace")
    return BuiltDiagram(
        diagram=diagram,
        plant=station.plant,
        robots=station.robots,
        object_body=station.object_body,
        controller_plant=controller_plant,
        estimator=controller.estimator,
        servo=controller.servo,
        dextrous=controller.dextrous,
        allocator=controller.allocator,
        loggers=loggers,
        motion_trajectories=controller.motion_trajectories,
        wrench_trajectories=controller.wrench_trajectories,
        end_time=controller.end_time,
        visualizer=visualizer,
        station=station,
        controller=controller,
    )


def _place_object(plant, scenario: Scenario, object_body) -> None:
    """The object starts where the first grasp holds it at the robots' initial configuration;
    every other grasp must hold it there too (1 mm, 1 mrad), or the welds would yank it."""
    context = plant.CreateDefaultContext()
    poses = [
        grasp_frame(plant, scenario.robots, grasp).CalcPoseInWorld(context) @ grasp.X_FO.GetDeterministicValue()
        for grasp in scenario.object.grasps
    ]
    for k, X_WO in enumerate(poses[1:], start=1):
        gap = poses[0].inverse() @ X_WO
        distance, angle = np.linalg.norm(gap.translation()), gap.rotation().ToAngleAxis().angle()
        if distance > 1e-3 or angle > 1e-3:
            raise ValueError(
                f"object.grasps[{k}] does not meet the object where grasps[0] holds it at the initial "
                f"configuration: {1e3 * distance:.1f} mm, {1e3 * angle:.1f} mrad apart"
            )
    X_WB = poses[0] @ scenario.object.X_BO.GetDeterministicValue().inverse()
    plant.SetDefaultFloatingBaseBodyPose(object_body, X_WB)


def _wrist_sensors(builder, plant, robots, scenario: Scenario):
    """The true wrist wrench of every task frame (stacked) and the (instance, joint) of each sensor.

    Force control needs a measured wrench: a weld with the robot's contact geometry beyond it.
    """
    for k, (instance, robot_config) in enumerate(zip(robots, scenario.robots)):
        wrist_sensor_joint(plant, instance, robot_config, setting=f"robots[{k}]")  # names a bad sensor_joint
    frames = task_frames(scenario)
    tasks = scenario.servo.tasks_of_frames(len(frames))
    ports, sensors = [], []
    for k, frame_config in enumerate(frames):
        force_directions = list(tasks[k].force_directions)
        robot_config, instance = _robot_of_frame(plant, robots, scenario, frame_config)
        if force_directions:
            joint = wrist_sensor_joint(
                plant,
                instance,
                robot_config,
                setting=f"robots[{scenario.robots.index(robot_config)}]",
                force_control=f"servo.tasks[{k if len(scenario.servo.tasks) > 1 else 0}].force_directions="
                f"{force_directions}",
            )
            frame = resolve_frame(plant, frame_config.frame, plant.GetModelInstanceName(instance))
            sensor = WristForceSensor.AddToBuilder(
                builder=builder, plant=plant, sensor_joint=joint, frame=frame, offset=frame_config.offset
            )
            ports.append(sensor.get_output_port())
            sensors.append((instance, joint))
        else:
            zero = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
            zero.set_name(f"no_wrist_sensor_{k}")
            ports.append(zero.get_output_port())
    return _stack(builder, ports, "measured_wrench"), sensors


def _grasp_sensors(builder, plant, robots, scenario: Scenario):
    """Each grasp's wrist sensor (where every holding robot has one) measures the wrench its tool
    applies to the object at O: the physical internal wrenches (stacked), or None."""
    if scenario.object is None:
        return None
    sensors = []
    for frame_config in operational_frames(scenario):
        robot_config, instance = _robot_of_frame(plant, robots, scenario, frame_config)
        if not robot_config.wrist_sensor_joint:
            return None
        sensors.append(
            (
                plant.GetJointByName(robot_config.wrist_sensor_joint, instance),
                resolve_frame(plant, frame_config.frame, plant.GetModelInstanceName(instance)),
                frame_config.offset,
            )
        )
    if not sensors:
        return None
    # One system for every grasp: it reads the plant's reaction and pose lists once for all.
    sensor = WristForceSensors.AddToBuilder(builder=builder, plant=plant, sensors=sensors)
    sensor.set_name("grasp_sensors")
    return sensor.get_output_port()


def _state_selector(builder, plant, robots, controller_plant, scenario: Scenario):
    """The robots' states of the simulated plant, in the controller model's [q; v] order."""
    if len(robots) == 1:
        return plant.get_state_output_port(robots[0])
    nq, nv = controller_plant.num_positions(), controller_plant.num_velocities()
    ports, columns = [], 0
    P = np.zeros((nq + nv, sum(plant.num_multibody_states(r) for r in robots)))
    for instance, config in zip(robots, scenario.robots):
        mine = robot_instance(controller_plant, config)
        q_index = controller_plant.GetPositionsFromArray(mine, np.arange(nq, dtype=float)).astype(int)
        v_index = controller_plant.GetVelocitiesFromArray(mine, np.arange(nv, dtype=float)).astype(int)
        for j, row in enumerate(q_index):
            P[row, columns + j] = 1.0
        for j, row in enumerate(v_index):
            P[nq + row, columns + len(q_index) + j] = 1.0
        columns += len(q_index) + len(v_index)
        ports.append(plant.get_state_output_port(instance))
    gather = builder.AddSystem(MatrixGain(P))
    gather.set_name("estimated_state")
    builder.Connect(_stack(builder, ports, "robot_states"), gather.get_input_port())
    return gather.get_output_port()


def _measured_state(builder, scenario: Scenario, controller_plant, true_state):
    """The state the controller measures: the true one, or with the scenario's sensor noise."""
    sensors = scenario.sensors
    if not (sensors.position_noise or sensors.velocity_noise or sensors.encoder_resolution):
        return true_state
    nq, nv = controller_plant.num_positions(), controller_plant.num_velocities()
    noise = builder.AddSystem(
        MeasurementNoise(
            size=nq + nv,
            standard_deviation=np.r_[np.full(nq, sensors.position_noise), np.full(nv, sensors.velocity_noise)],
            resolution=np.r_[np.full(nq, sensors.encoder_resolution), np.zeros(nv)],
            period=1.0 / scenario.servo.rate,
            seed=sensors.seed,
        )
    )
    noise.set_name("joint_sensors")
    builder.Connect(true_state, noise.get_true_value_input_port())
    return noise.get_measured_value_output_port()


def _measured_wrench(builder, scenario: Scenario, true_wrench):
    """The wrist wrenches the servo measures: the true ones, or with the scenario's sensor noise."""
    torque, force = scenario.sensors.wrench_noise
    if not (torque or force):
        return true_wrench
    noise = builder.AddSystem(
        MeasurementNoise(
            size=true_wrench.size(),
            standard_deviation=np.tile([torque] * 3 + [force] * 3, true_wrench.size() // 6),
            period=1.0 / scenario.servo.rate,
            seed=scenario.sensors.seed,
            stream=1,  # independent of the joint sensors' draws
        )
    )
    noise.set_name("wrist_sensors")
    builder.Connect(true_wrench, noise.get_true_value_input_port())
    return noise.get_measured_value_output_port()


def _connect_actuation(builder, plant, robots, controller_plant, scenario: Scenario, generalized_force) -> None:
    """Γ of the controller model -> the actuation input of every simulated robot."""
    to_actuation = np.linalg.pinv(controller_plant.MakeActuationMatrix())  # u = B⁺ Γ
    for instance, config in zip(robots, scenario.robots):
        mine = robot_instance(controller_plant, config)
        rows = [
            controller_plant.get_joint_actuator(a).input_start() for a in controller_plant.GetJointActuatorIndices(mine)
        ]
        gain = builder.AddSystem(MatrixGain(to_actuation[rows, :]))
        gain.set_name(f"{config.name}_actuation")
        builder.Connect(generalized_force, gain.get_input_port())
        builder.Connect(gain.get_output_port(), plant.get_actuation_input_port(instance))


def wrist_sensor_joint(plant, instance, config: RobotConfig, *, setting: str, force_control: str = ""):
    """The robot's wrist sensor weld in the finalized simulated `plant`, checked; None without one.

    `robots[k].sensor_joint` (or the tool's sensor weld) must be a joint of the robot. When
    `force_control` names the force-controlled task that reads it, the sensor must also exist,
    be a weld (a moving joint's reaction is not the wrench the tool exerts) and carry contact
    geometry on the bodies beyond it (else contact bypasses it and it reads 0); each refusal is
    one line naming the setting.
    """
    name = config.wrist_sensor_joint
    written = f"{setting}.sensor_joint={config.sensor_joint!r}" if config.sensor_joint else f"{setting}.tool"
    if not name:
        if force_control:
            raise ValueError(
                f"{setting}.sensor_joint='' and no {setting}.tool: {force_control} needs a wrist force/torque "
                f"sensor (set {setting}.tool, or {setting}.sensor_joint to a weld between flange and tool)"
            )
        return None
    if not plant.HasJointNamed(name, instance):
        joints = sorted(plant.get_joint(j).name() for j in plant.GetJointIndices(instance))
        raise ValueError(f"{written} is not a joint of the robot (joints: {', '.join(joints)})")
    joint = plant.GetJointByName(name, instance)
    if not force_control:
        return joint
    if joint.type_name() != "weld":
        raise ValueError(
            f"{written} is a {joint.type_name()} joint: {force_control} needs a weld (fixed) joint between "
            "flange and tool as the wrist sensor"
        )
    outboard = bodies_beyond(plant, joint)
    if not any(plant.GetCollisionGeometriesForBody(plant.get_body(b)) for b in outboard):
        bodies = ", ".join(sorted(plant.get_body(b).name() for b in outboard))
        raise ValueError(
            f"{written if config.sensor_joint else setting + '.tool.geometries'}: no contact geometry beyond the "
            f"sensor (bodies {bodies}): contact would bypass it and it would read 0; {force_control} needs the "
            "tool's collision geometry outboard of the sensor"
        )
    return joint


def _robot_of_frame(plant, robots, scenario: Scenario, frame_config: OperationalFrameConfig):
    """(RobotConfig, simulated instance) of the robot that carries an operational frame."""
    if len(robots) == 1 and not frame_config.model_instance:
        return scenario.robots[0], robots[0]
    for instance, config in zip(robots, scenario.robots):
        name = plant.GetModelInstanceName(instance)
        if frame_config.model_instance in (config.name, name):
            return config, instance
    for instance, config in zip(robots, scenario.robots):
        if plant.HasFrameNamed(frame_config.frame, instance):
            return config, instance
    raise ValueError(f"frame={frame_config.frame!r} is not a frame of any robot")


def task_frames(scenario: Scenario) -> list[OperationalFrameConfig]:
    """The frames with a desired motion of their own: every operational frame, or the object's
    point O alone (through the first grasp) when the robots hold an object."""
    frames = operational_frames(scenario)
    return frames[:1] if scenario.object is not None else frames


def _force_controlled(scenario: Scenario, k: int) -> bool:
    return bool(scenario.servo.tasks_of_frames(len(task_frames(scenario)))[k].force_directions)


def _stack(builder, ports, name):
    if len(ports) == 1:
        return ports[0]
    mux = builder.AddSystem(Multiplexer([port.size() for port in ports]))
    mux.set_name(name)
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    return mux.get_output_port()
