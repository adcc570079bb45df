"""Builds the Diagram of a scenario: plant + SceneGraph, estimator, servo, sources and loggers."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    LogVectorOutput,
    MatrixGain,
    Multiplexer,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from diagrams.log_columns import operational_frame_names
from diagrams.robot import (
    add_object,
    add_payload,
    add_robot,
    apply_initial_positions,
    grasp_frame,
    make_controller_plant,
    make_parser,
    robot_instance,
)
from diagrams.scenario import RobotConfig, Scenario, TrajectoryConfig
from diagrams.visualization import AddVisualizer, force_drawing_scale
from systems.allocator import AugmentedObjectAllocator
from systems.bypassed_contact import BypassedContactForce
from systems.dextrous_null_space import DextrousNullSpace
from systems.estimator import DynamicParameterEstimator
from systems.measurement_noise import MeasurementNoise
from systems.operational_frames import OperationalFrameConfig, OperationalFrames, resolve_frame
from systems.pose_trajectory_source import MakeSampledPoseTrajectorySource, PoseTrajectory
from systems.servo import STATUS_TORQUE_SATURATED, OperationalSpaceServo
from systems.wrist_force_sensor import WristForceSensor, bodies_beyond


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


class _EffortLimits(LeafSystem):
    """The last stage before the plant: Γ within the effort limits, and the status of that Γ.

    .. pydrake_system::

        name: _EffortLimits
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
    """

    def __init__(self, *, lower: np.ndarray, upper: np.ndarray, clamp: bool, controller_drives: bool):
        super().__init__()
        n = len(lower)
        self._lower, self._upper, self._clamp = np.asarray(lower, float), np.asarray(upper, float), bool(clamp)
        self._keep = ~0 if controller_drives else ~STATUS_TORQUE_SATURATED
        self._force_port = self.DeclareVectorInputPort(name="generalized_force", size=n)
        self._status_port = self.DeclareVectorInputPort(name="controller_status", size=1)
        self.DeclareVectorOutputPort("generalized_force", BasicVector(n), self._calc_force)
        self.DeclareVectorOutputPort("status", BasicVector(1), self._calc_status)

    def _calc_force(self, context, output):
        Gamma = self._force_port.Eval(context)
        output.SetFromVector(np.clip(Gamma, self._lower, self._upper) if self._clamp else Gamma)

    def _calc_status(self, context, output):
        Gamma = self._force_port.Eval(context)
        beyond = bool(np.any(Gamma > self._upper) or np.any(Gamma < self._lower))
        status = int(self._status_port.Eval(context)[0]) & self._keep
        output.SetAtIndex(0, float(status | (STATUS_TORQUE_SATURATED if beyond else 0)))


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


def load_inertia(scenario: Scenario, object_body) -> np.ndarray:
    """The held object's spatial inertia about its operational point O, expressed in O (6×6)."""
    X_BO = scenario.object.X_BO.GetDeterministicValue()
    M_BBo_B = object_body.default_spatial_inertia()
    return M_BBo_B.Shift(X_BO.translation()).ReExpress(X_BO.rotation().inverse()).CopyToFullMatrix6()


def operational_frames(scenario: Scenario) -> list[OperationalFrameConfig]:
    return object_frames(scenario) if scenario.object is not None else scenario.operational_frames


def _add_models(builder, scenario: Scenario):
    """The simulated plant: robots, the held object with one weld constraint per grasp, directives."""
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
        # The object starts where the first grasp holds it at the robots' initial configuration;
        # every other grasp must hold it there too (1 mm, 1 mrad), or the welds would yank it.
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
    return plant, robots, object_body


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


def build_diagram(*, scenario: Scenario, controller_plant=None, meshcat=None, live: bool = False) -> BuiltDiagram:
    """Builds the simulation Diagram of `scenario`.

    Args:
        scenario: the validated scenario.
        controller_plant: the controller's model of the robots; by default built from
            `scenario.robots` (and the held object) like the simulated ones (a test may pass a
            perturbed one).
        meshcat: when given, the scene and the operational frames are drawn into it and
            recorded (`diagrams.visualization.AddVisualizer`); `live` also sends them to its
            browsers while the simulation runs.
    """
    builder = DiagramBuilder()
    plant, robots, object_body = _add_models(builder, scenario)
    if controller_plant is None:
        controller_plant = make_controller_plant(scenario.robots, model_error=scenario.controller_model)
    if controller_plant.num_velocities() != sum(plant.num_velocities(r) for r in robots):
        raise ValueError("the controller model and the simulated robots have different numbers of velocities")

    frames = operational_frames(scenario)
    augmented = scenario.object is not None
    estimator = builder.AddSystem(
        DynamicParameterEstimator(plant=controller_plant, frames=frames, config=scenario.estimator)
    )
    estimator.set_name("estimator")
    servo = builder.AddSystem(
        OperationalSpaceServo(
            plant=controller_plant,
            frames=frames,
            config=scenario.servo,
            augmented_object=augmented,
            load_inertia=load_inertia(scenario, object_body) if augmented else None,
        )
    )
    servo.set_name("servo")
    true_state = _state_selector(builder, plant, robots, controller_plant, scenario)
    state = _measured_state(builder, scenario, controller_plant, true_state)
    builder.Connect(state, estimator.get_estimated_state_input_port())
    builder.Connect(state, servo.get_estimated_state_input_port())
    builder.Connect(estimator.get_operational_model_output_port(), servo.get_operational_model_input_port())

    # Desired motion, one source per task frame (the object's alone when there is one), and
    # desired wrench (6 per task frame).
    task_frames = frames[:1] if augmented else frames
    lookahead = reference_lookahead(scenario)
    X_W0 = initial_frame_poses(controller_plant, task_frames)
    configs = scenario.trajectories or [TrajectoryConfig() for _ in task_frames]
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
    end_time = max(trajectory.end_time for trajectory in trajectories)
    desired_motion = _stack(builder, [s.get_output_port() for s in sources], "desired_motion")
    builder.Connect(desired_motion, servo.get_desired_motion_input_port())

    wrench_trajectories, wrench_ports = [], []
    for k in range(len(task_frames)):
        setpoints = scenario.forces[k].setpoints if k < len(scenario.forces) else []
        wrench_trajectories.append(make_wrench_trajectory(setpoints))
        source = builder.AddSystem(TrajectorySource(make_wrench_trajectory(setpoints, advance=lookahead)))
        source.set_name(f"desired_wrench_{k}")
        wrench_ports.append(source.get_output_port())
    desired_wrench = _stack(builder, wrench_ports, "desired_wrench")
    builder.Connect(desired_wrench, servo.get_desired_wrench_input_port())

    for k, (instance, robot_config) in enumerate(zip(robots, scenario.robots)):
        wrist_sensor_joint(plant, instance, robot_config, setting=f"robots[{k}]")  # names a bad sensor_joint
    measured_ports, force_sensors = [], []
    for k, frame_config in enumerate(task_frames):
        force_directions = [d for task in _tasks_of_frame(scenario, k) for d in task.force_directions]
        robot_config, instance = _robot_of_frame(plant, robots, scenario, frame_config)
        if force_directions:
            # Force control needs a measured wrench: a weld with the robot's contact geometry beyond it.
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
            measured_ports.append(sensor.get_output_port())
            force_sensors.append((instance, joint))
        else:
            zero = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
            zero.set_name(f"no_wrist_sensor_{k}")
            measured_ports.append(zero.get_output_port())
    measured_wrench = _stack(builder, measured_ports, "measured_wrench")
    # Contact that lands on a force-controlled robot before its sensor: unseen, hence unregulated.
    bypassed = None
    if force_sensors:
        bypassed = BypassedContactForce.AddToBuilder(builder=builder, plant=plant, sensors=force_sensors)
    builder.Connect(_measured_wrench(builder, scenario, measured_wrench), servo.get_measured_wrench_input_port())

    # Each grasp's wrist sensor (where its robot has one) measures the wrench its tool applies to
    # the object at O: the physical internal wrenches, logged as `grasp_wrenches`.
    grasp_wrenches = None
    if augmented:
        sensed = []
        for k, frame_config in enumerate(frames):
            robot_config, instance = _robot_of_frame(plant, robots, scenario, frame_config)
            if not robot_config.wrist_sensor_joint:
                sensed = []
                break
            sensor = WristForceSensor.AddToBuilder(
                builder=builder,
                plant=plant,
                sensor_joint=plant.GetJointByName(robot_config.wrist_sensor_joint, instance),
                frame=resolve_frame(plant, frame_config.frame, plant.GetModelInstanceName(instance)),
                offset=frame_config.offset,
            )
            sensor.set_name(f"grasp_sensor_{k}")
            sensed.append(sensor.get_output_port())
        if sensed:
            grasp_wrenches = _stack(builder, sensed, "grasp_wrenches")

    # The null-space torques (eq. 9, 10 from the servo; eq. 13 from the dextrous section) belong
    # to Γ whichever systems are present, each once: the servo's Γ holds its own, and the
    # dextrous torque joins it; the allocator, which replaces the servo's Γ by Σ J_iᵀ F_i, is
    # given both to add (and to keep within the limits and count in the effort).
    n = controller_plant.num_velocities()
    dextrous = None
    if scenario.dextrous is not None:
        dextrous = builder.AddSystem(DextrousNullSpace(plant=controller_plant, config=scenario.dextrous))
        dextrous.set_name("dextrous_null_space")
        builder.Connect(state, dextrous.get_estimated_state_input_port())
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
    allocator = None
    if scenario.allocator is not None:
        if not augmented:
            raise ValueError("allocator needs an object: it splits the augmented object's force among its grasps")
        rate = scenario.allocator.rate  # a bad rate is the allocator's to name
        config = dataclasses.replace(scenario.allocator, offset=0.5 / rate if rate > 0 else 0.0)
        allocator = builder.AddSystem(AugmentedObjectAllocator(plant=controller_plant, frames=frames, config=config))
        allocator.set_name("allocator")
        builder.Connect(state, allocator.get_estimated_state_input_port())
        builder.Connect(servo.get_operational_force_output_port(), allocator.get_augmented_force_input_port())
        builder.Connect(servo.get_effector_dynamics_output_port(), allocator.get_effector_dynamics_input_port())
        null_space = plus_dextrous(servo.get_null_space_force_output_port(), "null_space_torques")
        builder.Connect(null_space, allocator.get_null_space_torque_input_port())
        command = allocator.get_generalized_force_output_port()
    else:
        command = plus_dextrous(servo.get_generalized_force_output_port(), "servo_plus_null_space")
    lower, upper = servo.torque_limits
    limits = builder.AddSystem(
        _EffortLimits(
            lower=lower,
            upper=upper,
            clamp=scenario.servo.saturate_torques and bool(np.isfinite(upper).any()),
            controller_drives=allocator is None,
        )
    )
    limits.set_name("effort_limits")
    builder.Connect(command, limits.get_input_port(0))
    builder.Connect(servo.get_status_output_port(), limits.get_input_port(1))
    applied = limits.get_output_port(0)
    _connect_actuation(builder, plant, robots, controller_plant, scenario, applied)

    period = scenario.logging.period or scenario.plant.time_step
    ports = {
        "state": true_state,
        "generalized_force": applied,
        "operational_force": servo.get_operational_force_output_port(),
        "status": limits.get_output_port(1),
        "measured_wrench": measured_wrench,
    }
    if bypassed is not None:
        ports["bypassed_contact_force"] = bypassed.get_output_port()
    if dextrous is not None:
        ports["null_space_torque"] = dextrous.get_generalized_force_output_port()
    if grasp_wrenches is not None:
        ports["grasp_wrenches"] = grasp_wrenches
    if augmented:
        ports["effector_dynamics"] = servo.get_effector_dynamics_output_port()
    if allocator is not None:
        ports["effector_wrenches"] = allocator.get_effector_wrenches_output_port()
        ports["internal_wrench"] = allocator.get_internal_wrench_output_port()
        ports["allocation_status"] = allocator.get_status_output_port()
        ports["allocator_null_space_torque"] = null_space
    visualizer = None
    if meshcat is not None:
        visualizer = AddVisualizer(
            builder=builder,
            scene_graph=builder.GetSubsystemByName("scene_graph"),
            meshcat=meshcat,
            controller_plant=controller_plant,
            frames=task_frames,
            estimated_state=state,
            desired_motion=desired_motion,
            desired_wrench=desired_wrench,
            measured_wrench=measured_wrench,
            names=operational_frame_names(scenario),
            force_frames=[k for k in range(len(task_frames)) if _force_controlled(scenario, k)],
            force_scale=force_drawing_scale(scenario),
            camera_target=np.mean([X.translation() for X in X_W0], axis=0),
            live=live,
        )
    loggers = {}
    for name, port in ports.items():
        logger = LogVectorOutput(port, builder, period)
        logger.set_name(f"log_{name}")
        loggers[name] = logger
    if not np.isclose(period, 1.0 / scenario.servo.rate, rtol=1e-9, atol=0.0):
        # The command at every servo tick, whatever the logging period: the chatter metric needs each.
        logger = LogVectorOutput(applied, builder, 1.0 / scenario.servo.rate)
        logger.set_name("log_servo_ticks")
        loggers["servo_ticks"] = logger
    diagram = builder.Build()
    diagram.set_name(scenario.name or "opspace")
    return BuiltDiagram(
        diagram=diagram,
        plant=plant,
        robots=robots,
        object_body=object_body,
        controller_plant=controller_plant,
        estimator=estimator,
        servo=servo,
        dextrous=dextrous,
        allocator=allocator,
        loggers=loggers,
        motion_trajectories=trajectories,
        wrench_trajectories=wrench_trajectories,
        end_time=end_time,
        visualizer=visualizer,
    )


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


def _force_controlled(scenario: Scenario, k: int) -> bool:
    return any(task.force_directions for task in _tasks_of_frame(scenario, k))


def _tasks_of_frame(scenario: Scenario, k: int):
    tasks = scenario.servo.tasks
    return [tasks[0]] if len(tasks) == 1 else [tasks[k]] if k < len(tasks) else []


def _stack(builder, ports, name):
    if len(ports) == 1:
        return ports[0]
    mux = builder.AddSystem(Multiplexer([port.size() for port in ports]))
    mux.set_name(name)
    for i, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(i))
    return mux.get_output_port()
