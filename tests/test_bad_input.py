"""Bad input, of every setting and every kind: exit status 2, exactly one line on stderr naming the
setting as the user wrote it, and nothing written where the run's outputs would go.

The rows run in-process through `cli.main(argv)` (a bad input is refused before anything is
simulated, so each costs a load and at most a diagram build); `test_as_a_user_runs_it` repeats a
few through real `opspace` processes.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from opspace.diagrams import cli

DATA = pathlib.Path(__file__).parent / "data" / "bad_models"
LOOP, FIXED, NO_EFFORT = DATA / "joint_loop.urdf", DATA / "all_fixed.urdf", DATA / "no_effort_limits.urdf"
NEGATIVE_MASS, NEGATIVE_INERTIA, BINARY = (
    DATA / "negative_mass.urdf",
    DATA / "negative_inertia.urdf",
    DATA / "binary.urdf",
)
GOOD_2R = DATA / "good_2r.urdf"
NAN_RPY = "!Rpy {deg: [.nan, 0, 0]}"


def own_robot(path, frame="l2"):
    """--set lines that swap the PUMA of puma_free_motion for a test model (2R, frame l2)."""
    return [
        f"robots[0].file={path}",
        "robots[0].initial_positions=[]",
        "robots[0].sensor_joint=",
        f"operational_frames[0].frame={frame}",
        "trajectories=[]",
    ]


P, F, D, O, M = (
    "puma_free_motion",
    "puma_surface_force",
    "dual_puma_object",
    "triple_planar_object",
    "macro_micro_planar",
)

# (scenario, --set overrides, the setting the error line must name)
SETTINGS = [
    # robots[k].tool (a tool body on a force/torque-sensor weld) and the settings that came with
    # the singularity bound, the contact-loss guard, the allocator's band softening and chatter
    (P, ["robots[0].tool=7"], "robots[0].tool"),
    (P, ["robots[0].tool={name: '', parent_frame: tool_tip, mass: 0.1}"], "robots[0].tool.name"),
    (P, ["robots[0].tool={name: probe, parent_frame: nosuch, mass: 0.1}"], "robots[0].tool.parent_frame"),
    (
        P,
        ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, X_PT: {translation: [.nan, 0, 0]}}"],
        "robots[0].tool.X_PT",
    ),
    (P, ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: -1}"], "robots[0].tool.mass"),
    (P, ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: .nan}"], "robots[0].tool.mass"),
    (
        P,
        ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, center_of_mass: [0, 0]}"],
        "robots[0].tool.center_of_mass",
    ),
    (P, ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, inertia: [1, 1]}"], "robots[0].tool.inertia"),
    (
        P,
        ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, inertia: [-1, 1, 1, 0, 0, 0]}"],
        "robots[0].tool.inertia",
    ),
    (
        P,
        ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, geometries: [{shape: blob}]}"],
        "robots[0].tool.geometries",
    ),
    (P, ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, frame: tool_tip}"], "robots[0].tool.frame"),
    (
        P,
        ["robots[0].tool={name: probe, parent_frame: tool_tip, mass: 0.1, X_TO: {translation: [.nan, 0, 0]}}"],
        "robots[0].tool.X_TO",
    ),
    (P, ["estimator.singularity_distance=-1"], "estimator.singularity_distance"),
    (P, ["estimator.characteristic_length=.nan"], "estimator.characteristic_length"),
    (P, ["servo.force_speed_limit=0"], "servo.force_speed_limit"),
    # the compiled kernels' switches
    (P, ["servo.compiled=maybe"], "servo.compiled"),
    (P, ["estimator.compiled=off"], "estimator.compiled"),
    (D, ["allocator.compiled=sometimes"], "allocator.compiled"),
    (D, ["allocator.internal_softening_weight=-1"], "allocator.internal_softening_weight"),
    (P, ["metrics.chatter_threshold=-1"], "metrics.chatter_threshold"),
    (P, ["metrics.chatter_warning=.nan"], "metrics.chatter_warning"),
    # top level
    (P, ["duration=.nan"], "duration"),
    (P, ["duration=.inf"], "duration"),
    (P, ["duration=-1"], "duration"),
    (P, ["duration=0"], "duration"),
    (P, ["duration=abc"], "duration"),
    (P, ["duration=[1.0]"], "duration"),
    (P, ["duration=1e9"], "duration"),  # the work bound: it would never end
    (P, ["name=a/b"], "name"),
    (P, ["description=[1, 2]"], "description"),
    (P, ["bogus=1"], "bogus"),
    # plant
    (P, ["plant.time_step=0"], "plant.time_step"),
    (P, ["plant.time_step=-0.001"], "plant.time_step"),
    (P, ["plant.time_step=.nan"], "plant.time_step"),
    (P, ["plant.time_step=abc"], "plant.time_step"),
    (P, ["plant.time_step=1e-9"], "plant.time_step"),  # 7e9 plant steps
    (P, ["plant.discrete_contact_approximation=bogus"], "plant.discrete_contact_approximation"),
    (P, ["plant.contact_model=bogus"], "plant.contact_model"),
    (P, ["plant.contact_surface_representation=bogus"], "plant.contact_surface_representation"),
    (P, ["plant.penetration_allowance=.nan"], "plant.penetration_allowance"),
    (P, ["plant.penetration_allowance=-1"], "plant.penetration_allowance"),
    (P, ["plant.stiction_tolerance=0"], "plant.stiction_tolerance"),
    (P, ["plant.sap_near_rigid_threshold=-1"], "plant.sap_near_rigid_threshold"),
    (P, ["plant.use_sampled_output_ports=maybe"], "plant.use_sampled_output_ports"),
    (P, ["plant.time_stepp=0.001"], "plant.time_stepp"),
    # robots
    (P, ["robots=[]"], "robots"),
    (D, ["robots[1].name=left"], "robots[1].name"),
    (D, ["robots[0].name=right"], "robots[0].name"),
    (D, ["robots[0].name=[1]"], "robots[0].name"),
    (P, ["robots[0].file="], "robots[0].file"),
    (P, ["robots[0].file=/nonexistent/arm.urdf"], "robots[0].file"),
    (P, [f"robots[0].file={DATA}"], "robots[0].file"),
    (P, [f"robots[0].file={BINARY}"], "robots[0].file"),
    (P, [f"robots[0].file={DATA / 'README.txt'}"], "robots[0].file"),
    (P, ["robots[0].file=package://nosuch/arm.urdf"], "robots[0].file"),
    (P, ["robots[0].file=package://opspace_models/nosuch.urdf"], "robots[0].file"),
    (P, own_robot(LOOP, "l3"), "robots[0].file"),
    (P, own_robot(FIXED, "tip"), "robots[0].file"),
    (P, own_robot(NEGATIVE_MASS), "robots[0].file"),
    (P, own_robot(NEGATIVE_INERTIA), "robots[0].file"),
    (P, [*own_robot(NO_EFFORT), "robots[0].default_effort_limit=-1"], "robots[0].default_effort_limit"),
    (P, [*own_robot(NO_EFFORT), "robots[0].default_effort_limit=0"], "robots[0].default_effort_limit"),
    (P, [*own_robot(NO_EFFORT), "robots[0].default_effort_limit=.nan"], "robots[0].default_effort_limit"),
    (P, [*own_robot(NO_EFFORT), "robots[0].default_effort_limit=-.inf"], "robots[0].default_effort_limit"),
    (P, [*own_robot(GOOD_2R), "robots[0].add_missing_actuators=false"], "robots[0].file"),
    (P, ["robots[0].add_missing_actuators=maybe"], "robots[0].add_missing_actuators"),
    (P, ["robots[0].package_paths={mine: /nonexistent}"], "robots[0].package_paths"),
    (P, ["robots[0].package_paths=[1]"], "robots[0].package_paths"),
    (P, ["robots[0].base_frame=nosuch"], "robots[0].base_frame"),
    (P, ["robots[0].X_WB.translation=[.nan, 0, 0]"], "robots[0].X_WB.translation"),
    (P, ["robots[0].X_WB.translation=[0, 0]"], "robots[0].X_WB.translation"),
    (P, ["robots[0].X_WB.translation=abc"], "robots[0].X_WB.translation"),
    (P, [f"robots[0].X_WB.rotation={NAN_RPY}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!Rpy {deg: [0, .inf, 0]}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!Rpy {deg: [1, 2]}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!Rpy {degg: [1, 2, 3]}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!AngleAxis {angle_deg: 10, axis: [0, 0, 0]}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!AngleAxis {angle_deg: .nan, axis: [0, 0, 1]}"], "robots[0].X_WB.rotation"),
    (P, ["robots[0].X_WB.rotation=!Uniform {}"], "robots[0].X_WB"),
    (P, ["robots[0].X_WB.translation=!UniformVector {min: [0, 0, 0], max: [1, 1, 1]}"], "robots[0].X_WB"),
    (P, ["robots[0].initial_positions=[7.0, 0.7854, -3.1416, 0.0, 0.7854, 0.0]"], "robots[0].initial_positions[0]"),
    (P, ["robots[0].initial_positions=[0.0, 0.7854, -3.1416, 0.0, 0.7854, -9.0]"], "robots[0].initial_positions[5]"),
    (P, ["robots[0].initial_positions=[0.1, 0.2]"], "robots[0].initial_positions"),
    (P, ["robots[0].initial_positions=[.nan, 0, 0, 0, 0, 0]"], "robots[0].initial_positions"),
    (P, ["robots[0].initial_positions=abc"], "robots[0].initial_positions"),
    (P, ["robots[0].sensor_joint=nosuch"], "robots[0].sensor_joint"),
    (F, ["robots[0].sensor_joint=nosuch"], "robots[0].sensor_joint"),
    (P, ["robots[0].fille=x.urdf"], "robots[0].fille"),
    (P, ["robots[1].file=x.urdf"], "robots[1]"),
    (P, ["robots[0]=3"], "robots[0]"),
    # operational frames
    (P, ["operational_frames=[]"], "operational_frames"),
    (P, ["operational_frames[0].frame=gripper"], "operational_frames[0].frame"),
    (P, ["operational_frames[0].frame="], "operational_frames[0].frame"),
    (P, ["operational_frames[0].model_instance=nosuch"], "operational_frames[0].model_instance"),
    (P, ["operational_frames[0].offset=[.nan, 0, 0]"], "operational_frames[0].offset"),
    (P, ["operational_frames[0].offset=[0, 0]"], "operational_frames[0].offset"),
    (P, ["operational_frames[0].offset=abc"], "operational_frames[0].offset"),
    (P, ["operational_frames[0].rpy=[0, .inf, 0]"], "operational_frames[0].rpy"),
    (P, ["operational_frames[0].rpy=[1]"], "operational_frames[0].rpy"),
    (P, ["operational_frames[0].directions=[vq]"], "operational_frames[0].directions"),
    (P, ["operational_frames[0].directions=[]"], "operational_frames[0].directions"),
    (P, ["operational_frames[0].directions=[vx, vx]"], "operational_frames[0].directions"),
    (P, ["operational_frames[1].frame=tool_tip"], "operational_frames[1]"),
    (P, ["operational_frames[0].fram=tool_tip"], "operational_frames[0].fram"),
    # estimator
    (P, ["estimator.rate=0"], "estimator.rate"),
    (P, ["estimator.rate=-5"], "estimator.rate"),
    (P, ["estimator.rate=.nan"], "estimator.rate"),
    (P, ["estimator.rate=abc"], "estimator.rate"),
    (P, ["duration=7.0", "estimator.rate=1e7"], "estimator.rate"),
    (P, ["estimator.max_effective_inertia=abc"], "estimator.max_effective_inertia"),  # 0 is valid: derived
    (P, ["estimator.max_effective_inertia=.nan"], "estimator.max_effective_inertia"),
    (P, ["estimator.max_effective_inertia=-1"], "estimator.max_effective_inertia"),
    (P, ["estimator.gain=1"], "estimator.gain"),
    # servo
    (P, ["servo.rate=0"], "servo.rate"),
    (P, ["servo.rate=-1"], "servo.rate"),
    (P, ["servo.rate=.nan"], "servo.rate"),
    (P, ["servo.rate=abc"], "servo.rate"),
    (P, ["duration=7.0", "servo.rate=1e7"], "servo.rate"),
    (P, ["servo.null_space_damping=-1"], "servo.null_space_damping"),
    (P, ["servo.null_space_damping=.nan"], "servo.null_space_damping"),
    (P, ["servo.saturate_torques=maybe"], "servo.saturate_torques"),
    (P, ["servo.gains=[1]"], "servo.gains"),
    (P, ["servo.tasks=[]"], "servo.tasks"),
    (P, ["servo.tasks=[{}, {}]"], "servo.tasks"),
    (P, ["servo.tasks[1].kp=[1]"], "servo.tasks[1]"),
    (P, ["servo.tasks[0].kp=[1.0, 2.0]"], "servo.tasks[0].kp"),
    (P, ["servo.tasks[0].kp=[-1.0]"], "servo.tasks[0].kp"),
    (P, ["servo.tasks[0].kp=[.nan]"], "servo.tasks[0].kp"),
    (P, ["servo.tasks[0].kp=abc"], "servo.tasks[0].kp"),
    (P, ["servo.tasks[0].kv=[1.0, 2.0, 3.0]"], "servo.tasks[0].kv"),
    (P, ["servo.tasks[0].kv=[-40.0]"], "servo.tasks[0].kv"),
    (P, ["servo.tasks[0].kf=[]"], "servo.tasks[0].kf"),
    (P, ["servo.tasks[0].kf=[.inf]"], "servo.tasks[0].kf"),
    (P, ["servo.tasks[0].kvf=[1, 2]"], "servo.tasks[0].kvf"),
    (P, ["servo.tasks[0].kvf=[-1]"], "servo.tasks[0].kvf"),
    (P, ["servo.tasks[0].force_directions=[vq]"], "servo.tasks[0].force_directions"),
    (P, ["servo.tasks[0].force_directions=[vz, vz]"], "servo.tasks[0].force_directions"),
    (P, ["servo.tasks[0].task_frame_rpy=[.nan, 0, 0]"], "servo.tasks[0].task_frame_rpy"),
    (P, ["servo.tasks[0].task_frame_rpy=[1, 2]"], "servo.tasks[0].task_frame_rpy"),
    (P, ["servo.tasks[0].kpp=[1]"], "servo.tasks[0].kpp"),
    (P, ["servo.tasks[0].ki=[-1.0]"], "servo.tasks[0].ki"),
    (P, ["servo.tasks[0].ki=[1.0, 2.0]"], "servo.tasks[0].ki"),
    (P, ["servo.tasks[0].integral_limit=[-1.0]"], "servo.tasks[0].integral_limit"),
    (P, ["servo.tasks[0].integral_limit=[.nan]"], "servo.tasks[0].integral_limit"),
    # the controller's model errors and the sensors
    (P, ["controller_model=3"], "controller_model"),
    (P, ["controller_model.mass_scale=0"], "controller_model.mass_scale"),
    (P, ["controller_model.mass_scale=.nan"], "controller_model.mass_scale"),
    (P, ["controller_model.inertia_scale=-1"], "controller_model.inertia_scale"),
    (P, ["controller_model.link_scales={nosuch: [1.0, 1.0]}"], "controller_model.link_scales"),
    (P, ["controller_model.link_scales={link1: [1.0]}"], "controller_model.link_scales"),
    (P, ["controller_model.random_error=1.5"], "controller_model.random_error"),
    (P, ["controller_model.seed=abc"], "controller_model.seed"),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: nosuch, frame: tool_tip}]"],
        "controller_model.unknown_payloads[0].robot",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: nosuch}]"],
        "controller_model.unknown_payloads[0].frame",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, mass: -1.0}]"],
        "controller_model.unknown_payloads[0].mass",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, mass: .nan}]"],
        "controller_model.unknown_payloads[0].mass",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, p_FCm: [1.0]}]"],
        "controller_model.unknown_payloads[0].p_FCm",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, radius: 0.0}]"],
        "controller_model.unknown_payloads[0].radius",
    ),
    (
        P,
        ["controller_model.unknown_payloads=[{robot: puma, frame: tool_tip, masss: 1.0}]"],
        "controller_model.unknown_payloads[0].masss",
    ),
    (P, ["sensors.seed=abc"], "sensors.seed"),
    (P, ["sensors.position_noise=-1"], "sensors.position_noise"),
    (P, ["sensors.velocity_noise=.nan"], "sensors.velocity_noise"),
    (P, ["sensors.encoder_resolution=-1"], "sensors.encoder_resolution"),
    (P, ["sensors.wrench_noise=[1.0]"], "sensors.wrench_noise"),
    (P, ["sensors.wrench_noise=[-1.0, 0.0]"], "sensors.wrench_noise"),
    (P, ["sensors.bogus=1"], "sensors.bogus"),
    # dextrous null space
    (M, ["dextrous.rate=1000.0"], "dextrous.rate is not a setting: the dextrous section runs at servo.rate"),
    (M, ["dextrous.joints=[nosuch]"], "dextrous.joints"),
    (M, ["dextrous.k_d=-1"], "dextrous.k_d"),
    (M, ["dextrous.center=[1.0]"], "dextrous.center"),
    (M, ["dextrous.joint_limit_gain=-1"], "dextrous.joint_limit_gain"),
    (M, ["dextrous.joint_limit_distance=-0.1"], "dextrous.joint_limit_distance"),
    (M, ["dextrous.damping=2.0"], "dextrous.damping is not a setting: the null-space damping of eq. (10) is servo"),
    (M, ["dextrous.projector=bogus"], "dextrous.projector"),
    (M, ["dextrous.kd=1"], "dextrous.kd"),
    # allocator
    (P, ["allocator={}"], "allocator"),
    (D, ["allocator.rate=1000.0"], "allocator.rate is not a setting: the allocator runs at servo.rate"),
    (D, ["allocator.offset=0.0"], "allocator.offset is not a setting"),
    (D, ["allocator.joint_weights=[1.0]"], "allocator.joint_weights"),
    (D, ["allocator.internal_setpoint=[1.0]"], "allocator.internal_setpoint"),
    (D, ["allocator.internal_bound=[-1.0]"], "allocator.internal_bound"),
    (D, ["allocator.internal_bound=[1.0, 2.0, 3.0]"], "allocator.internal_bound"),
    (D, ["allocator.equality_softening_weight=0"], "allocator.equality_softening_weight"),
    (D, ["allocator.eps_abs=-1"], "allocator.eps_abs"),
    (D, ["allocator.eps_prim_inf=.nan"], "allocator.eps_prim_inf"),
    (D, ["allocator.eps_rel=-1"], "allocator.eps_rel"),
    (D, ["allocator.max_iter=0"], "allocator.max_iter"),
    (D, ["allocator.max_iter=1.5"], "allocator.max_iter"),
    (D, ["allocator.polish=maybe"], "allocator.polish"),
    (D, ["allocator.active_set_first=maybe"], "allocator.active_set_first"),
    # held object
    (D, ["object.name=[1]"], "object.name"),
    (D, ["object.file=/nonexistent/box.sdf"], "object.file"),
    (D, [f"object.file={GOOD_2R}"], "object.file"),
    (D, ["object.grasps=[]"], "object.grasps"),
    (D, ["object.grasps[0].robot=nosuch"], "object.grasps[0].robot"),
    (D, ["object.grasps[0].frame=nosuch"], "object.grasps[0].frame"),
    (D, [f"object.grasps[0].X_FO.rotation={NAN_RPY}"], "object.grasps[0].X_FO.rotation"),
    (D, ["object.grasps[0].X_FO.translation=[0, .nan, 0]"], "object.grasps[0].X_FO.translation"),
    (D, ["object.grasps[1].X_FO.translation=[0.0, 0.0, 0.25]"], "object.grasps[1]"),
    (D, [f"object.X_BO.rotation={NAN_RPY}"], "object.X_BO.rotation"),
    (D, ["object.X_BO.translation=[1, 2]"], "object.X_BO.translation"),
    (D, ["object.directions=[vq]"], "object.directions"),
    (D, ["object.grasps[0].robt=x"], "object.grasps[0].robt"),
    (D, ["operational_frames=[{frame: tool_tip}]"], "operational_frames"),
    # environment
    (F, ["directives[0].add_model.file=package://nosuch/table.sdf"], "directives"),
    (F, ["directives[0].add_modell={}"], "directives[0].add_modell"),
    # trajectories
    (P, ["trajectories=[{}, {}]"], "trajectories"),
    (P, ["trajectories[0].key_poses[0].time=.nan"], "trajectories[0].key_poses[0].time"),
    (P, ["trajectories[0].key_poses[0].time=-1"], "trajectories[0].key_poses[0].time"),
    (P, ["trajectories[0].key_poses[0].time=abc"], "trajectories[0].key_poses[0].time"),
    (P, ["trajectories[0].key_poses[0].time=5.0"], "trajectories[0].key_poses[0].time"),
    (P, ["trajectories[0].key_poses[0].xyz=[1, 2]"], "trajectories[0].key_poses[0].xyz"),
    (P, ["trajectories[0].key_poses[0].xyz=[.nan, 0, 0]"], "trajectories[0].key_poses[0].xyz"),
    (P, ["trajectories[0].key_poses[0].rpy=[1]"], "trajectories[0].key_poses[0].rpy"),
    (P, ["trajectories[0].key_poses[0].rpy=[0, 0, .inf]"], "trajectories[0].key_poses[0].rpy"),
    (P, ["trajectories[0].start_at_initial_pose=maybe"], "trajectories[0].start_at_initial_pose"),
    (P, ["trajectories[0].key_poses[0].tim=1"], "trajectories[0].key_poses[0].tim"),
    # forces
    (F, ["forces=[{}, {}]"], "forces"),
    (F, ["forces[0].setpoints[0].time=.nan"], "forces[0].setpoints[0].time"),
    (F, ["forces[0].setpoints[0].wrench=[1, 2]"], "forces[0].setpoints[0].wrench"),
    (F, ["forces[0].setpoints[0].wrench=[0, 0, 0, 0, 0, .nan]"], "forces[0].setpoints[0].wrench"),
    (F, ["forces[0].setpoints[0].wrnch=[]"], "forces[0].setpoints[0].wrnch"),
    # logging and metrics
    (P, ["logging.period=0"], "logging.period"),
    (P, ["logging.period=-1"], "logging.period"),
    (P, ["logging.period=.nan"], "logging.period"),
    (P, ["logging.period=abc"], "logging.period"),
    (P, ["logging.period=1e-9"], "logging.period"),
    (P, ["logging.perod=1"], "logging.perod"),
    (P, ["metrics.force_settle_time=.nan"], "metrics.force_settle_time"),
    (F, ["metrics.force_settle_time=.nan"], "metrics.force_settle_time"),
    (F, ["metrics.force_settle_time=-1"], "metrics.force_settle_time"),
    (P, ["metrics.force_settle_time=abc"], "metrics.force_settle_time"),
    (P, ["metrics.bogus=1"], "metrics.bogus"),
    # the --set syntax itself
    (P, ["robots[0=1"], "robots[0"),
    (P, ["duration"], "duration"),
    (P, ["=1"], "--set"),
    (P, ["robots[x].file=a.urdf"], "robots[x]"),
    (P, ["servo..rate=1"], "servo..rate"),
    (P, ["servo.rate=[1"], "servo.rate"),
    (P, ["robots[0].initial_positions[9]=1"], "robots[0].initial_positions[9]"),
    (P, ["duration.x=1"], "duration.x"),
]


def bad_files(tmp: pathlib.Path):
    """(argv, the setting or file named) of broken scenario files."""
    text = (pathlib.Path(cli.__file__).parent / "scenarios" / "puma_free_motion.yaml").read_text()
    files = {
        "twice.yaml": text + "duration: 2.0\n",
        "twice_nested.yaml": text.replace("  rate: 1000.0\n", "  rate: 1000.0\n  rate: 500.0\n"),
        "unknown.yaml": text.replace("  rate: 1000.0\n", "  rate: 1000.0\n  gains: [1]\n"),
        "syntax.yaml": text + "servo: [\n",
        "list.yaml": "- 1\n- 2\n",
        "empty.yaml": "",
        "nan.yaml": text.replace("kv: [40.0]", "kv: [.nan]"),
        "rotation.yaml": text.replace(
            "  sensor_joint: ft_sensor\n", "  sensor_joint: ft_sensor\n  X_WB: {rotation: !Rpy {deg: [.nan, 0, 0]}}\n"
        ),
        "tag.yaml": text.replace("duration: 7.0", "duration: !Rpy {deg: [1, 2, 3]}"),
    }
    for name, content in files.items():
        (tmp / name).write_text(content)
    (tmp / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (tmp / "folder.yaml").mkdir()
    return [
        ([str(tmp / "twice.yaml")], "duration"),
        ([str(tmp / "twice_nested.yaml")], "servo.rate"),
        # The file's unknown key is named, not an unrelated --set.
        ([str(tmp / "unknown.yaml"), "--set", "estimator.rate=50"], "servo.gains"),
        ([str(tmp / "syntax.yaml")], "syntax.yaml"),
        ([str(tmp / "list.yaml")], "list.yaml"),
        ([str(tmp / "empty.yaml")], "robots"),
        ([str(tmp / "nan.yaml")], "servo.tasks[0].kv"),
        ([str(tmp / "rotation.yaml")], "robots[0].X_WB.rotation"),
        ([str(tmp / "tag.yaml")], "duration"),
        ([str(tmp / "binary.yaml")], "binary.yaml"),
        ([str(tmp / "folder.yaml")], "folder.yaml"),
        ([str(tmp / "missing.yaml")], "missing.yaml"),
        (["no_such_scenario"], "no_such_scenario"),
        ([str(tmp)], str(tmp)),
    ]


def bad_outputs(tmp: pathlib.Path):
    """(argv, the setting named) of output folders a run cannot be published in."""
    (tmp / "a_file").write_text("not a folder\n")
    (tmp / "busy").mkdir()
    (tmp / "busy" / "notes.txt").write_text("someone's notes\n")
    rows = [
        (["puma_free_motion", "--out", "/dev/null"], "--out"),
        (["puma_free_motion", "--out", str(tmp / "a_file")], "--out"),
        (["puma_free_motion", "--out", str(tmp / "a_file" / "run")], "--out"),
        (["puma_free_motion", "--out", str(tmp / "busy")], "--out"),
        (["puma_free_motion", "--out", "/dev/null/run"], "--out"),
    ]
    if pathlib.Path("/sys").is_dir():
        rows.append((["puma_free_motion", "--out", "/sys/opspace_run"], "--out"))
    return rows


FLAGS = [
    (["run", "puma_free_motion", "--max-ticks", "abc"], "--max-ticks"),
    (["run", "puma_free_motion", "--max-ticks", "0"], "--max-ticks"),
    (["run", "puma_free_motion", "--max-ticks", "1000"], "--max-ticks"),
    (["run", "puma_free_motion", "--max-memory", "-1"], "--max-memory"),
    (["run", "puma_free_motion", "--max-memory", "0.001"], "--max-memory"),
    (["run", "puma_free_motion", "--bogus"], "--bogus"),
    (["run"], "scenario"),
    (["bogus"], "bogus"),
    (["tree", "/no/such/model.urdf"], "/no/such/model.urdf"),
    (["tree", "package://opspace_models/puma560/puma560.urdf", "--package", "nofolder"], "--package"),
    (["tree", "package://opspace_models/puma560/puma560.urdf", "--effector", "nosuch"], "nosuch"),
]


def check_refused(capsys, argv, named, out: pathlib.Path | None):
    """Runs the command line in-process; asserts exit 2, one stderr line naming `named`, no output."""
    watched = out.parent if out is not None else None
    before = sorted(os.listdir(watched)) if watched is not None else None
    try:
        code = cli.main(argv)
    except SystemExit as exit_:  # argparse's usage errors
        code = exit_.code
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == cli.EXIT_BAD_INPUT, f"{argv}: exit {code}\n{captured.err}"
    assert len(lines) == 1, f"{argv}: {len(lines)} stderr lines:\n{captured.err}"
    assert lines[0].startswith("opspace: error: "), lines[0]
    assert named in lines[0], f"{argv}: {named!r} not in {lines[0]!r}"
    assert captured.out == ""
    if watched is not None:
        assert sorted(os.listdir(watched)) == before, f"{argv} left {set(os.listdir(watched)) - set(before)}"


def test_the_table_has_every_setting_and_enough_rows(tmp_path):
    """Every field of the Scenario tree (to the depth users write) has a row, 150 rows at least."""
    import dataclasses
    import typing

    from opspace.diagrams.scenario import Scenario

    named = " ".join(setting for _, _, setting in SETTINGS)
    missing = []  # fields no row names (a row for `robots[0].file` names `robots[0].file`)

    def walk(schema, path, depth):
        hints = typing.get_type_hints(schema) if dataclasses.is_dataclass(schema) else {}
        for name, kind in hints.items():
            dotted = f"{path}{name}"
            if not any(setting == dotted or setting.startswith(dotted) for setting in named.split()):
                missing.append(dotted)
            args = [a for a in typing.get_args(kind) if a is not type(None)]
            inner = args[0] if args else kind
            if dataclasses.is_dataclass(inner) and depth < 2:
                walk(inner, f"{dotted}[0]." if typing.get_origin(kind) is list else f"{dotted}.", depth + 1)

    walk(Scenario, "", 0)
    assert missing == [], missing
    rows = len(SETTINGS) + len(bad_files(tmp_path)) + len(bad_outputs(tmp_path)) + len(FLAGS)
    assert rows >= 150


@pytest.mark.parametrize("scenario, overrides, named", SETTINGS, ids=lambda v: v if isinstance(v, str) else None)
def test_a_bad_setting(capsys, tmp_path, scenario, overrides, named):
    out = tmp_path / "run"
    argv = ["run", scenario, "--quiet", "--out", str(out), "--set", "duration=0.05"]
    for override in overrides:
        argv += ["--set", override]
    check_refused(capsys, argv, named, out)


def test_bad_scenario_files(capsys, tmp_path):
    for argv, named in bad_files(tmp_path):
        check_refused(capsys, ["run", *argv, "--quiet", "--out", str(tmp_path / "run")], named, tmp_path / "run")


def test_bad_output_folders(capsys, tmp_path):
    for argv, named in bad_outputs(tmp_path):
        check_refused(capsys, ["run", *argv, "--quiet", "--set", "duration=0.05"], named, None)
    assert (tmp_path / "busy" / "notes.txt").read_text() == "someone's notes\n"  # never replaced
    assert (tmp_path / "a_file").read_text() == "not a folder\n"


def test_a_read_only_output_folder(capsys, tmp_path):
    """chmod is enough for a user; root (CI containers) ignores it, so there the folder is made immutable."""
    folder = tmp_path / "read_only"
    folder.mkdir()
    folder.chmod(0o555)
    immutable = False
    try:
        if os.access(folder, os.W_OK):  # root
            if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(folder)]).returncode != 0:
                pytest.skip("cannot make a folder read-only here")
            immutable = True
        check_refused(capsys, ["run", "puma_free_motion", "--quiet", "--out", str(folder / "run")], "--out", None)
        assert os.listdir(folder) == []
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(folder)], check=True)
        folder.chmod(0o755)


def test_bad_flags(capsys, tmp_path):
    for argv, named in FLAGS:
        check_refused(capsys, argv, named, None)


def test_a_key_pose_far_beyond_the_run_costs_nothing(monkeypatch):
    """A key pose at t = 1e5 s is not an error, but the reference is sampled only up to the run's
    duration: the builder's sampled source holds duration × servo.rate + 2 samples (not 1e8)."""
    from opspace.diagrams.builder import build_diagram
    from opspace.diagrams.scenario import load_scenario
    from opspace.systems.pose_trajectory_source import PoseTrajectory

    sampled = []
    original = PoseTrajectory.SampledAtTicks

    def recording(self, **kwargs):
        sampled.append(original(self, **kwargs))
        return sampled[-1]

    monkeypatch.setattr(PoseTrajectory, "SampledAtTicks", recording)
    scenario = load_scenario("puma_free_motion", ["duration=0.05", "trajectories[0].key_poses[3].time=1e5"])
    build_diagram(scenario=scenario)
    # 0.05 s at 1 kHz: ticks 0..50, plus the one past the end the hold needs (exactly as counted).
    assert [hold.get_number_of_segments() + 1 for hold in sampled] == [int(round(0.05 * 1000)) + 2]


@pytest.mark.slow
def test_as_a_user_runs_it(tmp_path):
    """A few rows again, through the real command in its own process (what CI's shell sees)."""
    rows = [
        (
            ["run", "dual_puma_object", "--set", "allocator.eps_abs=-1", "--out", str(tmp_path / "b")],
            "allocator.eps_abs",
        ),
        (["run", "puma_free_motion", "--out", "/dev/null"], "--out"),
        (["run", "puma_free_motion", "--set", f"robots[0].file={NEGATIVE_MASS}"], "robots[0].file"),
    ]
    for argv, named in rows:
        result = subprocess.run(
            [sys.executable, "-m", "opspace.diagrams.cli", *argv], capture_output=True, text=True, cwd=tmp_path, timeout=120
        )
        lines = result.stderr.splitlines()
        assert result.returncode == cli.EXIT_BAD_INPUT, result.stderr
        assert len(lines) == 1 and named in lines[0], result.stderr
    assert sorted(os.listdir(tmp_path)) == []
