"""A peer: a robosuite-style numpy operational-space controller on MuJoCo, against ours.

Users who want an operational-space controller often pick robosuite's: numpy on top of MuJoCo.
This benchmark runs that kind of controller on the same robot, the same trajectory, the same
servo rate, plant step and gains as a scenario of ours (`puma_free_motion` by default), and
reports ours/peer real-time factor, interleaved in one process (benchmarks/README.md, "Method:
ratios, interleaved").

The peer's model: MJCF written from the scenario's own controller MultibodyPlant
(`make_controller_plant`, the plant our controller uses and the simulated robot's dynamics): each
body at its pose in its parent at q = 0, its joint's axis and origin, its mass, centre of mass
and rotational inertia, each actuator's reflected rotor inertia as the joint's `armature` and
its effort limit as a motor's `ctrlrange`, Drake's gravity, one site per operational frame.
Loading the URDF in MuJoCo directly would lose the rotor inertias (a Drake extension) and merge
the fixed joints differently; from the plant, the model is the one Drake simulates
(`tests/test_mujoco_peer.py` checks A, g, b, J and J̇v against Drake at random states to 1e-9).
No collision geometry: `puma_free_motion` has none to meet (the arm's own is filtered in Drake).
MuJoCo's Euler integrator is semi-implicit (v⁺ = v + h A⁻¹(τ − b + g), q⁺ = q + h v⁺), the
scheme of Drake's discrete plant when nothing is in contact.

The peer's controller, per tick (MuJoCo's canonical loop: `mj_step1`, control, `mj_step2`), as
robosuite's `OperationalSpaceController` with `uncouple_pos_ori=False` and its
`opspace_matrices`: A by `mj_fullM`, J and J̇ of the site (`mj_jacSite`, `mj_jacDot`),
A⁻¹ = inv(A), Λ = pinv(J A⁻¹ Jᵀ), J̄ = A⁻¹ Jᵀ Λ, N_T = I − Jᵀ J̄ᵀ, and
Γ = Jᵀ Λ (F* − J̇v) + b + g − N_T k_vn A v with F* = a_d + k_p e + k_v (v_d − J v), e the
rotation vector of R_d Rᵀ and p_d − p (the same law as ours: Jᵀ J̄ᵀ (b + g) + N_T (b + g) = b + g),
clipped to the effort limits. The desired motion is our `PoseTrajectory` sampled at every tick
beforehand (ours serves it from a C++ source sampled at the ticks too).

Timed, interleaved (P V P V ..., the variants' order rotated each repeat, fresh state each run):
    peer:       the baseline, the loop above, every term every tick (as robosuite does: its
                controller's update runs at every simulation step);
    variants:   ours as `opspace run` builds it (kernels on, the default), ours with the kernels
                off; the peer written leaner (Λ by a solve and one inverse, no pinv's SVD), the
                peer with its model (A⁻¹, Λ, J̄, N_T) at our estimator's rate (the two levels of
                ours), both; Drake's C++ InverseDynamicsController on our plant tracking our run's
                joint trajectory (bench_single_arm.py's IDC run).
Each ratio is variant/peer real-time factor = (geometric mean of the peer walls just before and
after) / the variant's wall. Each variant's tracking comes from an untimed run of the same
computation (ours: its `position_error_max` metric; the peer: the same, at its ticks).

Needs MuJoCo: `pip install -e .[bench]` (pinned there).

Usage:
    python benchmarks/bench_mujoco_peer.py [--repeats N] [--out FILE.json] [--scenario NAME] [--set KEY=VALUE]
"""

from __future__ import annotations

import argparse
import math
import pathlib
import platform
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import pydrake
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.tree import BodyIndex, PrismaticJoint, RevoluteJoint, WeldJoint

from opspace.diagrams.builder import build_diagram, initial_frame_poses, make_pose_trajectory, operational_frames
from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.run import collect_log, compute_metrics
from opspace.diagrams.scenario import TrajectoryConfig, load_scenario
from opspace.systems.operational_frames import resolve_frame

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_single_arm import (  # noqa: E402
    KERNELS_OFF,
    build_idc_diagram,
    joint_trajectory,
    reference_run,
    spread,
    timed_advance,
    write_report,
)

try:
    import mujoco
except ImportError:  # the report says how to install it
    mujoco = None

INSTALL_HINT = "the peer benchmark needs MuJoCo: pip install -e .[bench]"
# The goals for ours/peer real-time factor.
GOAL_RATIO, STRETCH_RATIO = 0.6, 1.0
# The peer's largest position error may be this many times ours and still count as comparable.
TRACKING_COMPARABLE = 2.0


# ---------------------------------------------------------------------------------------------
# The model: MJCF from a Drake MultibodyPlant.


def _number(x) -> str:
    return repr(float(x))


def _numbers(values) -> str:
    return " ".join(_number(x) for x in np.asarray(values, dtype=float).ravel())


def _quaternion(R) -> np.ndarray:
    """[w, x, y, z] of a rotation matrix (Drake's RotationMatrix)."""
    return R.ToQuaternion().wxyz()


def joint_name(plant, joint) -> str:
    """The MJCF name of a Drake joint: scoped by its model instance, as Drake scopes it."""
    return f"{plant.GetModelInstanceName(joint.model_instance())}::{joint.name()}"


def mjcf_from_plant(plant, *, frames, time_step: float) -> str:
    """MJCF of a finalized MultibodyPlant whose joints are revolute, prismatic or welds.

    Args:
        plant: the controller plant (every body connected to the world by joints).
        frames: the operational frames (OperationalFrameConfig); site `frame_k` is frame k's O.
        time_step: MuJoCo's timestep, s.
    """
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.zeros(plant.num_positions()))  # the MJCF's reference pose
    world = plant.world_body()
    inboard = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if not isinstance(joint, RevoluteJoint | PrismaticJoint | WeldJoint):
            raise ValueError(
                f"joint {joint.name()!r} is a {joint.type_name()} joint: the peer supports revolute, "
                "prismatic and weld joints"
            )
        inboard[int(joint.child_body().index())] = joint
    children = {}
    for index in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(index))
        if body.index() == world.index():
            continue
        if int(body.index()) not in inboard:
            raise ValueError(
                f"body {body.name()!r} has no inboard joint (a floating body): the peer needs a fixed base"
            )
        parent = inboard[int(body.index())].parent_body()
        children.setdefault(int(parent.index()), []).append(body)
    actuators = {}
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        actuators[int(actuator.joint().index())] = actuator

    root = ET.Element("mujoco", model="opspace_peer")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=_number(time_step),
        gravity=_numbers(plant.gravity_field().gravity_vector()),
        integrator="Euler",
    )
    worldbody = ET.SubElement(root, "worldbody")
    actuator_element = ET.SubElement(root, "actuator")
    sites = {}
    for k, config in enumerate(frames):
        frame = resolve_frame(plant, config.frame, config.model_instance)
        X_FO = RigidTransform(RollPitchYaw(config.rpy), np.asarray(config.offset, dtype=float))
        sites.setdefault(int(frame.body().index()), []).append((k, frame.GetFixedPoseInBodyFrame() @ X_FO))

    def add(parent_element, parent_body, body):
        joint = inboard[int(body.index())]
        X_PB = plant.CalcRelativeTransform(context, parent_body.body_frame(), body.body_frame())
        element = ET.SubElement(
            parent_element,
            "body",
            name=f"{plant.GetModelInstanceName(body.model_instance())}::{body.name()}",
            pos=_numbers(X_PB.translation()),
            quat=_numbers(_quaternion(X_PB.rotation())),
        )
        M_BBo_B = body.default_spatial_inertia()
        mass = M_BBo_B.get_mass()
        if mass > 0:
            p_BoBcm = M_BBo_B.get_com()
            I = M_BBo_B.Shift(p_BoBcm).CalcRotationalInertia().CopyToFullMatrix3()  # about Bcm, in B
            ET.SubElement(
                element,
                "inertial",
                pos=_numbers(p_BoBcm),
                mass=_number(mass),
                fullinertia=_numbers([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]),
            )
        if not isinstance(joint, WeldJoint):
            X_BM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            if isinstance(joint, RevoluteJoint):
                kind, axis_M = "hinge", joint.revolute_axis()
            else:
                kind, axis_M = "slide", joint.translation_axis()
            attributes = {
                "name": joint_name(plant, joint),
                "type": kind,
                "pos": _numbers(X_BM.translation()),
                "axis": _numbers(X_BM.rotation().matrix() @ axis_M),
                "damping": _number(joint.default_damping()),
            }
            lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
            if np.isfinite(lower) and np.isfinite(upper):
                attributes["range"] = _numbers([lower, upper])
            actuator = actuators.get(int(joint.index()))
            if actuator is not None:
                attributes["armature"] = _number(actuator.default_reflected_inertia())
            ET.SubElement(element, "joint", **attributes)
            if actuator is not None:
                limit = actuator.effort_limit()
                motor = {"name": f"{joint_name(plant, joint)}::motor", "joint": joint_name(plant, joint), "gear": "1"}
                if np.isfinite(limit):
                    motor["ctrlrange"] = _numbers([-limit, limit])
                ET.SubElement(actuator_element, "motor", **motor)
        for k, X_BO in sites.get(int(body.index()), []):
            ET.SubElement(
                element,
                "site",
                name=f"frame_{k}",
                pos=_numbers(X_BO.translation()),
                quat=_numbers(_quaternion(X_BO.rotation())),
            )
        for child in children.get(int(body.index()), []):
            add(element, body, child)

    for child in children.get(int(world.index()), []):
        add(worldbody, world, child)
    return ET.tostring(root, encoding="unicode")


class PeerModel:
    """The MuJoCo model of a controller plant, and the map between its dofs and Drake's.

    Args:
        plant: the controller plant.
        frames: the operational frames (full 6-D poses).
        time_step: MuJoCo's timestep, s.
    """

    def __init__(self, plant, *, frames, time_step: float):
        if mujoco is None:
            raise RuntimeError(INSTALL_HINT)
        if plant.num_positions() != plant.num_velocities():
            raise ValueError("the peer needs as many positions as velocities (revolute and prismatic joints)")
        for config in frames:
            if sorted(config.directions) != sorted(["wx", "wy", "wz", "vx", "vy", "vz"]):
                raise ValueError(f"frame {config.frame!r}: the peer controls full 6-D poses only")
        self.xml = mjcf_from_plant(plant, frames=frames, time_step=time_step)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        n = plant.num_velocities()
        if self.model.nv != n:
            raise RuntimeError(f"MuJoCo has {self.model.nv} dofs, Drake {n}")
        # drake_index[i]: the Drake velocity (and position) index of MuJoCo dof i.
        self.drake_index = np.empty(n, dtype=int)
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_velocities() == 1:
                mj_joint = self.model.joint(joint_name(plant, joint))
                self.drake_index[mj_joint.dofadr[0]] = joint.velocity_start()
        self.sites = [self.model.site(f"frame_{k}").id for k in range(len(frames))]
        # actuator a drives MuJoCo dof dof_of_actuator[a].
        self.dof_of_actuator = np.array(
            [self.model.jnt_dofadr[self.model.actuator_trnid[a, 0]] for a in range(self.model.nu)], dtype=int
        )
        self.effort_limit = np.full(n, np.inf)
        limited = self.model.actuator_ctrllimited.astype(bool)
        self.effort_limit[self.dof_of_actuator[limited]] = self.model.actuator_ctrlrange[limited, 1]

    def to_mujoco(self, drake_vector):
        return np.asarray(drake_vector)[self.drake_index]

    def to_drake(self, mujoco_vector):
        out = np.empty(len(self.drake_index))
        out[self.drake_index] = mujoco_vector
        return out

    def reset(self, q_drake, v_drake=None):
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.to_mujoco(q_drake)
        if v_drake is not None:
            self.data.qvel[:] = self.to_mujoco(v_drake)


# ---------------------------------------------------------------------------------------------
# The controller.


class PeerController:
    """robosuite-style operational-space control of full 6-D poses, numpy on MuJoCo's data.

    Args:
        peer: the PeerModel.
        kp, kv: 6 gains per frame ([ω; v] order), 1/s², 1/s.
        null_space_damping: k_vn of −N_T k_vn A v, 1/s.
        model_every: recompute A⁻¹, Λ, J̄, N_T every this many ticks (1: every tick, as robosuite).
        lean: Λ by a solve and one inverse, Λ = (J (A⁻¹Jᵀ))⁻¹ with A⁻¹Jᵀ = solve(A, Jᵀ), instead of
            robosuite's inv(A) and pinv (an SVD); the same Λ away from singularities.
    """

    def __init__(self, peer: PeerModel, *, kp, kv, null_space_damping: float, model_every: int = 1, lean: bool = False):
        self.peer = peer
        m, d = peer.model, peer.data
        self.n = m.nv
        self.k = len(peer.sites)
        self.kp = np.tile(np.broadcast_to(np.asarray(kp, dtype=float), (6,)), self.k)
        self.kv = np.tile(np.broadcast_to(np.asarray(kv, dtype=float), (6,)), self.k)
        self.k_vn = float(null_space_damping)
        self.model_every = int(model_every)
        self.lean = bool(lean)
        self.M = np.zeros((self.n, self.n))
        self.J = np.zeros((6 * self.k, self.n))
        self.Jdot = np.zeros((6 * self.k, self.n))
        self._jacp = np.zeros((3, self.n))
        self._jacr = np.zeros((3, self.n))
        self._quat = np.zeros(4)
        self._rotvec = np.zeros(3)
        self._body = [int(m.site_bodyid[s]) for s in peer.sites]
        self._lower = -peer.effort_limit
        self._upper = peer.effort_limit
        self._ctrl = d.ctrl
        self._tick = 0
        self.Lambda = self.N_T = None
        self.Gamma = np.zeros(self.n)

    def reset(self):
        self._tick = 0

    def control(self, desired) -> np.ndarray:
        """Γ (MuJoCo's dof order) at the data's state, after mj_step1; `desired` as our desired_motion."""
        m, d = self.peer.model, self.peer.data
        v = d.qvel
        J, Jdot, jacp, jacr = self.J, self.Jdot, self._jacp, self._jacr
        error = np.empty(6 * self.k)
        for k, (site, body) in enumerate(zip(self.peer.sites, self._body)):
            rows = slice(6 * k, 6 * k + 6)
            mujoco.mj_jacSite(m, d, jacp, jacr, site)
            J[6 * k : 6 * k + 3], J[6 * k + 3 : 6 * k + 6] = jacr, jacp
            mujoco.mj_jacDot(m, d, jacp, jacr, d.site_xpos[site], body)
            Jdot[6 * k : 6 * k + 3], Jdot[6 * k + 3 : 6 * k + 6] = jacr, jacp
            base = 24 * k
            R_WD = desired[base : base + 9].reshape(3, 3)
            R_WE = d.site_xmat[site].reshape(3, 3)
            mujoco.mju_mat2Quat(self._quat, (R_WD @ R_WE.T).ravel())
            mujoco.mju_quat2Vel(self._rotvec, self._quat, 1.0)
            error[rows] = np.concatenate([self._rotvec, desired[base + 9 : base + 12] - d.site_xpos[site]])
        if self._tick % self.model_every == 0:
            mujoco.mj_fullM(m, self.M, d.qM)
            if self.lean:
                M_inv_JT = np.linalg.solve(self.M, J.T)
                self.Lambda = np.linalg.inv(J @ M_inv_JT)
                Jbar = M_inv_JT @ self.Lambda
            else:
                # robosuite's opspace_matrices (the coupled Λ: uncouple_pos_ori=False).
                M_inv = np.linalg.inv(self.M)
                Lambda_inv = J @ M_inv @ J.T
                self.Lambda = np.linalg.pinv(Lambda_inv)
                Jbar = M_inv @ J.T @ self.Lambda
            self.N_T = np.eye(self.n) - J.T @ Jbar.T
            self.N_T_A = self.N_T @ self.M
        self._tick += 1
        if self.k == 1:
            xdot_d, xddot_d = desired[12:18], desired[18:24]
        else:
            motion = desired.reshape(self.k, 24)
            xdot_d, xddot_d = motion[:, 12:18].ravel(), motion[:, 18:24].ravel()
        F_star = xddot_d + self.kp * error + self.kv * (xdot_d - J @ v)
        Gamma = J.T @ (self.Lambda @ (F_star - Jdot @ v)) + d.qfrc_bias - self.k_vn * (self.N_T_A @ v)
        np.clip(Gamma, self._lower, self._upper, out=Gamma)
        self.Gamma = Gamma
        return Gamma


def desired_table(plant, frames, trajectories, *, period: float, steps: int) -> np.ndarray:
    """Row k: our desired_motion (24 per frame) at t = k·period, as our servo reads it."""
    X_W0 = initial_frame_poses(plant, frames)
    configs = trajectories or [TrajectoryConfig() for _ in frames]
    poses = [make_pose_trajectory(config, X_W0[k]) for k, config in enumerate(configs)]
    return np.array([np.concatenate([p.Evaluate(k * period) for p in poses]) for k in range(steps)])


def run_peer(peer: PeerModel, controller: PeerController, table, q0, *, log: bool = False):
    """One whole run: (wall time of the loop, s, and with `log` the sites' positions per tick)."""
    m, d = peer.model, peer.data
    peer.reset(q0)
    controller.reset()
    ctrl, dofs = d.ctrl, peer.dof_of_actuator
    step1, step2, control = mujoco.mj_step1, mujoco.mj_step2, controller.control
    positions = [] if log else None
    sites = peer.sites
    start = time.perf_counter()
    for row in table:
        step1(m, d)
        if log:
            positions.append(np.concatenate([d.site_xpos[s] for s in sites]))
        ctrl[:] = control(row)[dofs]
        step2(m, d)
    wall = time.perf_counter() - start
    return wall, (np.array(positions) if log else None)


def make_peer(scenario, controller_plant=None, *, model_every: int = 1, lean: bool = False):
    """(PeerModel, PeerController, desired table, q0) for a scenario of full-pose frames."""
    if controller_plant is None:
        controller_plant = make_controller_plant(scenario.robots)
    frames = operational_frames(scenario)
    if scenario.object is not None:
        raise ValueError("the peer runs scenarios without a held object")
    task = scenario.servo.tasks[0]
    peer = PeerModel(controller_plant, frames=frames, time_step=scenario.plant.time_step)
    controller = PeerController(
        peer,
        kp=task.kp,
        kv=task.kv,
        null_space_damping=scenario.servo.null_space_damping,
        model_every=model_every,
        lean=lean,
    )
    if not math.isclose(scenario.servo.rate * scenario.plant.time_step, 1.0, rel_tol=1e-9):
        raise ValueError("the peer ticks at every plant step: servo.rate must be 1 / plant.time_step")
    steps = int(round(scenario.duration / scenario.plant.time_step))
    table = desired_table(controller_plant, frames, scenario.trajectories, period=scenario.plant.time_step, steps=steps)
    q0 = controller_plant.GetPositions(controller_plant.CreateDefaultContext())
    return peer, controller, table, q0


# ---------------------------------------------------------------------------------------------
# The benchmark.


def run(scenario_name, overrides, repeats: int) -> dict:
    scenario = load_scenario(scenario_name, overrides)
    built, reference_wall, times, x = reference_run(scenario)
    print(f"{scenario_name}: reference run, {scenario.duration:g} s in {reference_wall:.2f} s", file=sys.stderr)
    nq = built.controller_plant.num_positions()
    idc_diagram, idc_plant, idc_robot, idc_logger = build_idc_diagram(scenario, joint_trajectory(times, x, nq))
    estimator_ticks = max(1, int(round(scenario.servo.rate / scenario.estimator.rate)))
    peers = {
        "peer": make_peer(scenario, built.controller_plant),
        "peer, lean numpy (solve and inv, no pinv)": make_peer(scenario, built.controller_plant, lean=True),
        f"peer, model at {scenario.estimator.rate:g} Hz": make_peer(
            scenario, built.controller_plant, model_every=estimator_ticks
        ),
        f"peer, lean, model at {scenario.estimator.rate:g} Hz": make_peer(
            scenario, built.controller_plant, model_every=estimator_ticks, lean=True
        ),
    }
    ours = {
        "ours (kernels on, default)": build_diagram_of(scenario_name, overrides),
        "ours, kernels off": build_diagram_of(scenario_name, [*overrides, *KERNELS_OFF]),
    }
    duration = scenario.duration

    def timed(label):
        if label in peers:
            wall, _ = run_peer(*peers[label][:2], peers[label][2], peers[label][3])
            return wall
        if label == "Drake IDC":
            return timed_advance(idc_diagram, duration)[0]
        return timed_advance(ours[label][0].diagram, duration)[0]

    # Tracking of every variant (untimed runs; the timed ones are the same computation).
    tracking = {}
    for label, (peer, controller, table, q0) in peers.items():
        _, p = run_peer(peer, controller, table, q0, log=True)
        p_desired = np.column_stack([table[:, 24 * k + 9 : 24 * k + 12] for k in range(len(peer.sites))])
        error = np.linalg.norm((p - p_desired).reshape(len(p), -1, 3), axis=2)
        tracking[label] = float(error.max())
    for label, (built_variant, variant_scenario) in ours.items():
        _, simulator = timed_advance(built_variant.diagram, duration)
        tracking[label] = _our_position_error(built_variant, variant_scenario, simulator)
    # The peer's own check of the IDC is bench_single_arm's; here only its wall time matters.
    labels = [*ours, *list(peers)[1:], "Drake IDC"]
    baseline = "peer"
    for label in [baseline, *list(peers)[1:], "Drake IDC"]:
        timed(label)  # warm-up (ours are warm from their tracking runs)
    walls = {label: [] for label in [baseline, *labels]}
    ratios = {label: [] for label in labels}
    for r in range(repeats):
        order = labels[r % len(labels) :] + labels[: r % len(labels)]
        before = timed(baseline)
        walls[baseline].append(before)
        for label in order:
            wall = timed(label)
            after = timed(baseline)
            walls[label].append(wall)
            walls[baseline].append(after)
            ratios[label].append(math.sqrt(before * after) / wall)
            before = after
    return {
        "scenario": scenario_name,
        "duration": duration,
        "repeats": repeats,
        "mujoco_version": mujoco.__version__,
        "goal_ratio": GOAL_RATIO,
        "stretch_ratio": STRETCH_RATIO,
        "ratios_to_peer": {label: spread(values) for label, values in ratios.items()},
        "real_time_factor": {label: spread(duration / w for w in values) for label, values in walls.items()},
        "position_error_max": tracking,
    }


def build_diagram_of(scenario_name, overrides):
    """(BuiltDiagram, Scenario) of ours, as `opspace run` builds it."""
    variant = load_scenario(scenario_name, overrides)
    return build_diagram(scenario=variant), variant


def _our_position_error(built, scenario, simulator) -> float:
    """The run's position_error_max metric (m), as `opspace run` reports it."""
    built.simulator = simulator
    log = collect_log(built, scenario)
    metrics = compute_metrics(log, built, scenario, 1.0)
    built.simulator = None
    return float(metrics["position_error_max"])


def print_report(report: dict) -> None:
    print(
        f"\n{report['scenario']}: real-time factor against the peer (robosuite-style numpy OSC on MuJoCo "
        f"{report['mujoco_version']}), {report['repeats']} interleaved repeats of {report['duration']:g} s; "
        f"goal ours/peer >= {report['goal_ratio']}, stretch >= {report['stretch_ratio']}"
    )
    width = max(len(label) for label in report["real_time_factor"])
    print(f"  {'variant':<{width}}  {'variant / peer RTF, median [min, max]':<38}  RTF (info)  max position error")
    for label, rtf in report["real_time_factor"].items():
        ratio = report["ratios_to_peer"].get(label)
        cell = f"{ratio['median']:.3f}  [{ratio['min']:.3f}, {ratio['max']:.3f}]" if ratio else "1 (baseline)"
        error = report["position_error_max"].get(label)
        error_cell = f"{1e3 * error:.4f} mm" if error is not None else "(joint space: bench_single_arm.py)"
        print(f"  {label:<{width}}  {cell:<38}  {rtf['median']:<10.2f}  {error_cell}")
    # Sanity check (not a test): the peer runs the same law on the same model, so it must track
    # about as well as ours; a much larger error would mean it does not do the same job.
    errors = report["position_error_max"]
    ours_error, peer_error = errors["ours (kernels on, default)"], errors["peer"]
    comparable = peer_error <= TRACKING_COMPARABLE * ours_error
    print(
        f"  tracking: peer {1e3 * peer_error:.4f} mm, ours {1e3 * ours_error:.4f} mm "
        f"(peer/ours {peer_error / ours_error:.2f}; comparable, within {TRACKING_COMPARABLE:g}x: {comparable})"
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="interleaved repeats of every whole-run timing")
    parser.add_argument("--out", help="write the medians and spreads to this JSON file")
    parser.add_argument("--scenario", default="puma_free_motion", help="a scenario of full-pose frames, no object")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="scenario override for ours and the peer, as `opspace run --set` (repeatable)",
    )
    args = parser.parse_args(argv)
    if mujoco is None:
        parser.error(INSTALL_HINT)
    if args.repeats < 1:
        parser.error(f"--repeats={args.repeats} must be at least 1")
    start = time.perf_counter()
    try:
        result = run(args.scenario, args.set, args.repeats)
    except ValueError as error:
        parser.error(str(error))
    report = {
        "benchmark": "bench_mujoco_peer",
        "overrides": args.set,
        "drake_version": getattr(pydrake, "__version__", "unknown"),
        "python": platform.python_version(),
        "machine": platform.machine(),
        **result,
        "wall_time_of_benchmark": time.perf_counter() - start,
    }
    print_report(report)
    print(f"\n(benchmark took {report['wall_time_of_benchmark']:.0f} s)")
    write_report(report, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
