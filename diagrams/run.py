"""Simulating a scenario and writing its results: scenario.yaml, log.npz, metrics.json, replay.html."""

from __future__ import annotations

import dataclasses
import json
import logging
import pathlib
import sys
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from opspace.diagrams import log_columns
from opspace.diagrams.builder import BuiltDiagram, build_diagram
from opspace.diagrams.outputs import check_output_folder, publish_run, write_delay
from opspace.diagrams.scenario import Scenario, save_scenario
from opspace.diagrams.validation import WorkLimits, preflight
from opspace.diagrams.visualization import MakeMeshcat, replay_html
from opspace.systems.operational_space import rotation_error
from opspace.systems.servo import (
    DESIRED_MOTION_SIZE,
    STATUS_CONTACT_LOST,
    STATUS_NON_FINITE_HELD,
    STATUS_SINGULARITY_BOUNDED,
    STATUS_TORQUE_SATURATED,
)


@dataclasses.dataclass
class RunResult:
    """What a run produced: the log arrays, the metrics, and the simulated diagram."""

    log: dict
    metrics: dict
    built: BuiltDiagram


def simulate(built: BuiltDiagram, duration: float, *, progress=None) -> float:
    """Advances the built diagram to `duration`; returns the wall time of the simulation, s."""
    simulator = Simulator(built.diagram)
    simulator.Initialize()
    start = time.perf_counter()
    chunks = 10 if progress else 1
    for i in range(1, chunks + 1):
        simulator.AdvanceTo(duration * i / chunks)
        if progress:
            progress(i / chunks, duration * i / chunks, time.perf_counter() - start)
    wall = time.perf_counter() - start
    built.simulator = simulator  # owns the context the loggers are read from
    return wall


def collect_log(built: BuiltDiagram, scenario: Scenario) -> dict:
    """Turns the loggers' data into named arrays, one row per sample."""
    context = built.simulator.get_context()
    data = {}
    for name, logger in built.loggers.items():
        log = logger.FindLog(context)
        data[name] = (log.sample_times().copy(), log.data().T.copy())
    t, x = data["state"]
    plant = built.controller_plant
    nq, nv = plant.num_positions(), plant.num_velocities()
    frames = built.servo.operational_frames
    plant_context = plant.CreateDefaultContext()
    num_frames = len(built.motion_trajectories)  # the frames with references (the object's alone)
    p_measured = np.zeros((len(t), 3 * num_frames))
    R_measured = np.zeros((len(t), 9 * num_frames))
    for i, row in enumerate(x):
        plant.SetPositions(plant_context, row[:nq])
        for k in range(num_frames):
            R, p = frames.pose(plant_context, k)
            p_measured[i, 3 * k : 3 * k + 3] = p
            R_measured[i, 9 * k : 9 * k + 9] = R.reshape(-1)
    # The references for the logged instants (the servo was given them one lookahead earlier).
    motion = np.array([np.concatenate([source.Evaluate(time) for source in built.motion_trajectories]) for time in t])
    force_desired = np.array([np.concatenate([w.value(time)[:, 0] for w in built.wrench_trajectories]) for time in t])
    p_desired = np.zeros_like(p_measured)
    rotation_err = np.zeros((len(t), 3 * num_frames))
    for k in range(num_frames):
        base = DESIRED_MOTION_SIZE * k
        p_desired[:, 3 * k : 3 * k + 3] = motion[:, base + 9 : base + 12]
        for i in range(len(t)):
            rotation_err[i, 3 * k : 3 * k + 3] = rotation_error(
                motion[i, base : base + 9].reshape(3, 3), R_measured[i, 9 * k : 9 * k + 9].reshape(3, 3)
            )
    extra = {}
    for name in (
        "null_space_torque",
        "effector_wrenches",
        "internal_wrench",
        "grasp_wrenches",
        "effector_dynamics",
        "allocator_null_space_torque",
    ):
        if name in data:
            extra[name] = data[name][1]
    if "allocation_status" in data:
        extra["allocation_status"] = data["allocation_status"][1][:, 0].astype(int)
    log = extra | {
        "time": t,
        "q": x[:, :nq],
        "v": x[:, nq : nq + nv],
        "tau": data["generalized_force"][1],
        "operational_force": data["operational_force"][1],
        "status": data["status"][1][:, 0].astype(int),
        "p_desired": p_desired,
        "p_measured": p_measured,
        "rotation_error_vector": rotation_err,
        "rotation_error": np.linalg.norm(rotation_err.reshape(len(t), num_frames, 3), axis=2),
        "force_desired": force_desired,
        "desired_acceleration": motion[
            :, [DESIRED_MOTION_SIZE * k + 18 + j for k in range(num_frames) for j in range(6)]
        ],
        "force_measured": data["measured_wrench"][1],
    }
    if "bypassed_contact_force" in data:  # after the common arrays, so that their columns come first
        log["bypassed_contact_force"] = data["bypassed_contact_force"][1]
    # The names and units of every column, beside the arrays.
    return log | log_columns.describe_log(
        log,
        plant=plant,
        frame_names=log_columns.operational_frame_names(scenario),
        frame_rows=[frames.rows(k) for k in range(built.servo.task_frame_count)],
        effector_names=log_columns.effector_names(frames.configs),
        effector_rows=[frames.rows(k) for k in range(frames.num_frames)],
        internal_labels=built.allocator.internal_labels if built.allocator is not None else (),
    )


def motion_position_errors(log: dict, servo) -> np.ndarray:
    """‖p_d − p‖ in each frame's motion-controlled translational directions, m (samples × frames).

    The world-frame position error in the frame's translational rows, projected by the motion
    block Ω of the specification (eq. 6): under force control along the surface normal, this is
    the path error in the surface plane.
    """
    frames = servo.operational_frames
    Omega, _ = servo.specification()
    error = log["p_desired"] - log["p_measured"]
    norms = np.zeros((len(log["time"]), servo.task_frame_count))
    for k in range(servo.task_frame_count):
        rows, s = frames.rows(k), frames.slices[k]
        translational = np.flatnonzero(rows >= 3)
        e = error[:, 3 * k : 3 * k + 3][:, rows[translational] - 3]
        norms[:, k] = np.linalg.norm(e @ Omega[s, s][np.ix_(translational, translational)].T, axis=1)
    return norms


def dextrous_joint_metrics(log: dict, *, joints, center, lower, upper) -> dict:
    """Closest approach of the given joints to their limits (rad) and largest |q − c| per half
    range; usable on a run without the DextrousNullSpace too (same joints and centre)."""
    q = log["q"][:, joints]
    half_range = 0.5 * (upper - lower)
    return {
        "dextrous_joint_margin_min": float(np.min(np.minimum(q - lower, upper - q))),
        "dextrous_center_deviation_max": float(np.max(np.abs(q - center) / half_range)),
    }


def joint_limit_metrics(log: dict, plant, frames) -> dict:
    """Closest approach to a position limit (rad, or m for a slide) of the limited joints that move
    some operational frame (`joint_limit_margin_min`) and, on their own, of the other limited
    joints, such as gripper fingers (`off_chain_joint_limit_margin_min`)."""
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    limited = np.isfinite(lower) & np.isfinite(upper)
    on_chain = np.zeros(plant.num_positions(), dtype=bool)
    parent_joint = {plant.get_joint(j).child_body().index(): plant.get_joint(j) for j in plant.GetJointIndices()}
    for k in range(frames.num_frames):
        body = frames.frame(k).body().index()
        while body in parent_joint:
            joint = parent_joint[body]
            on_chain[joint.position_start() : joint.position_start() + joint.num_positions()] = True
            body = joint.parent_body().index()
    q = log["q"]
    metrics = {}
    for name, group in (
        ("joint_limit_margin_min", limited & on_chain),
        ("off_chain_joint_limit_margin_min", limited & ~on_chain),
    ):
        if group.any():
            margins = np.minimum(q[:, group] - lower[group], upper[group] - q[:, group])
            metrics[name] = float(np.min(margins))
    return metrics


def rotation_errors(log: dict, servo) -> np.ndarray | None:
    """‖e_rot‖ in each frame's controlled rotational directions (samples × frames); None when no
    frame controls a rotation."""
    frames = servo.operational_frames
    columns = []
    for k in range(servo.task_frame_count):
        rotational = frames.rows(k)[frames.rows(k) < 3]
        if len(rotational):
            e = log["rotation_error_vector"][:, 3 * k : 3 * k + 3][:, rotational]
            columns.append(np.linalg.norm(e, axis=1))
    return np.stack(columns, axis=1) if columns else None


def torque_sign_flip_fraction(tau: np.ndarray, limit: np.ndarray, threshold: float) -> float:
    """The fraction of servo ticks at which some joint's torque step reverses: Δτ_k Δτ_{k−1} < 0
    with both |Δτ| above `threshold` × the joint's effort limit (× its largest |τ| where it has
    none). A smooth command reverses its steps only at turning points (≈ 0); a loop alternating
    every tick reverses at every one (→ 1).

    Args:
        tau: the command at consecutive servo ticks (ticks × joints).
        limit: each joint's effort limit (inf where none).
    """
    if len(tau) < 3:
        return 0.0
    scale = np.where(np.isfinite(limit), limit, np.max(np.abs(tau), axis=0))
    step = np.diff(tau, axis=0)
    large = np.abs(step) > threshold * scale
    reversed_step = (step[1:] * step[:-1] < 0) & large[1:] & large[:-1]
    return float(np.mean(np.any(reversed_step, axis=1)))


def compute_metrics(log: dict, built: BuiltDiagram, scenario: Scenario, wall_time: float) -> dict:
    """The scalar results of a run (SI units); see the README's table."""
    servo = built.servo
    frames = servo.operational_frames
    t = log["time"]
    force_error = []
    _, Omega_bar_all = servo.specification()
    for k in range(servo.task_frame_count):
        rows, s = frames.rows(k), frames.slices[k]
        Omega_bar = Omega_bar_all[s, s]
        if np.any(Omega_bar):
            F_d = log["force_desired"][:, 6 * k : 6 * k + 6][:, rows]
            F_m = log["force_measured"][:, 6 * k : 6 * k + 6][:, rows]
            force_error.append((F_d - F_m) @ Omega_bar.T)
    position_norm = motion_position_errors(log, servo).max(axis=1)
    lower, upper = servo.torque_limits
    limit = np.where(np.isfinite(upper), np.maximum(np.abs(lower), np.abs(upper)), np.inf)
    torque_ratio = np.abs(log["tau"]) / limit
    status = log["status"]
    metrics = {
        "position_error_rms": float(np.sqrt(np.mean(position_norm**2))),
        "position_error_max": float(position_norm.max()),
        "torque_ratio_max": float(torque_ratio.max()) if np.isfinite(limit).any() else 0.0,
        "torque_saturated_fraction": float(np.mean((status & STATUS_TORQUE_SATURATED) > 0)),
        "effort_limited_fraction": float(np.mean(np.any(torque_ratio >= 1.0 - 1e-9, axis=1))),
        "non_finite_held_samples": int(np.sum((status & STATUS_NON_FINITE_HELD) > 0)),
        "singularity_bounded_fraction": float(np.mean((status & STATUS_SINGULARITY_BOUNDED) > 0)),
        "wall_time": float(wall_time),
        "real_time_factor": float(scenario.duration / wall_time) if wall_time > 0 else float("inf"),
        "duration": float(scenario.duration),
    }
    ticks = log["tau"]
    if "servo_ticks" in built.loggers:  # the command at every servo tick, logged apart from a coarser log
        ticks = built.loggers["servo_ticks"].FindLog(built.simulator.get_context()).data().T
    flips = torque_sign_flip_fraction(ticks, limit, scenario.metrics.chatter_threshold)
    metrics["torque_sign_flip_fraction"] = flips
    metrics["torque_chatter"] = bool(flips > scenario.metrics.chatter_warning)
    rotation = rotation_errors(log, servo)
    if rotation is not None:
        metrics["rotation_error_max"] = float(rotation.max())
    lower_q = built.controller_plant.GetPositionLowerLimits()
    upper_q = built.controller_plant.GetPositionUpperLimits()
    metrics |= joint_limit_metrics(log, built.controller_plant, frames)
    if built.dextrous is not None:
        joints = built.dextrous.joint_indices
        metrics |= dextrous_joint_metrics(
            log, joints=joints, center=built.dextrous.center, lower=lower_q[joints], upper=upper_q[joints]
        )
    if force_error:
        hold = _force_hold_start(scenario)
        mask = t >= hold
        norm = np.linalg.norm(np.concatenate(force_error, axis=1), axis=1)
        setpoint = np.linalg.norm(log["force_desired"][mask], axis=1)
        metrics["force_error_rms"] = float(np.sqrt(np.mean(norm[mask] ** 2))) if mask.any() else float("nan")
        metrics["force_error_max_after_settling"] = float(norm[mask].max()) if mask.any() else float("nan")
        metrics["force_setpoint"] = float(setpoint.max()) if mask.any() else 0.0
        metrics["force_hold_start"] = float(hold)
        metrics |= force_direction_metrics(log, built)
    if "bypassed_contact_force" in log:
        metrics["bypassed_contact_force_max"] = float(log["bypassed_contact_force"].max())
    return metrics


def force_direction_metrics(log: dict, built: BuiltDiagram) -> dict:
    """The force-controlled translations' largest speed (m/s) and measured force (N), and the
    fraction of samples the servo reported contact lost (its speed guard clipped a push)."""
    servo, plant = built.servo, built.controller_plant
    frames = servo.operational_frames
    _, Omega_bar_all = servo.specification()
    context = plant.CreateDefaultContext()
    nq = plant.num_positions()
    speed = np.zeros(len(log["time"]))
    force = np.zeros(len(log["time"]))
    for k in range(servo.task_frame_count):
        rows, s = frames.rows(k), frames.slices[k]
        translational = rows >= 3
        Omega_bar = Omega_bar_all[s, s][np.ix_(translational, translational)]
        if not np.any(Omega_bar):
            continue
        F_m = log["force_measured"][:, 6 * k : 6 * k + 6][:, rows[translational]]
        force = np.maximum(force, np.linalg.norm(F_m @ Omega_bar.T, axis=1))
        for i, (q, v) in enumerate(zip(log["q"], log["v"])):
            plant.SetPositions(context, q[:nq])
            V = frames.full_jacobian(context, k)[rows[translational]] @ v
            speed[i] = max(speed[i], float(np.linalg.norm(Omega_bar @ V)))
    return {
        "force_direction_speed_max": float(speed.max()),
        "force_measured_max": float(force.max()),
        "contact_lost_fraction": float(np.mean((log["status"] & STATUS_CONTACT_LOST) > 0)),
    }


def _force_hold_start(scenario: Scenario) -> float:
    """Start of the force-holding phase: the last set-point time plus the scenario's settle time."""
    last = max((s.time for f in scenario.forces for s in f.setpoints), default=0.0)
    return last + scenario.metrics.force_settle_time


def run_scenario(
    scenario: Scenario,
    out_dir: pathlib.Path | None = None,
    *,
    progress: bool = False,
    controller_plant=None,
    meshcat=None,
    replay: bool = True,
    limits: WorkLimits | None = None,
    on_start=None,
) -> RunResult:
    """Checks, builds, simulates and (when `out_dir` is given) publishes a scenario's results.

    Everything that can be checked is checked before the simulation starts (`preflight`: the
    numbers, the models, the work against `limits`; the output folder), so bad input costs no
    simulated time and leaves nothing behind.

    Args:
        meshcat: a Meshcat to watch the run in live (`diagrams.visualization.MakeMeshcat`). A
            run with `out_dir` records into it (or into one of its own) for `replay.html`.
        replay: whether a run with `out_dir` also writes `replay.html` (about 2 MB; a study of
            many runs may leave it out).
        limits: the work a run may ask for (`diagrams.validation.WorkLimits`).
        on_start: called once the diagram is built, just before the simulation starts.
    """
    preflight(scenario, limits)
    if out_dir is not None:
        check_output_folder(out_dir, setting="out_dir")
    live = meshcat is not None
    if meshcat is None and out_dir is not None and replay:
        meshcat = MakeMeshcat(live=False)
    built = build_diagram(scenario=scenario, controller_plant=controller_plant, meshcat=meshcat, live=live)
    if on_start is not None:
        on_start()
    reporter = _progress_printer(scenario.name) if progress else None
    wall = simulate(built, scenario.duration, progress=reporter)
    log = collect_log(built, scenario)
    metrics = compute_metrics(log, built, scenario, wall)
    if metrics["torque_chatter"]:
        logging.getLogger("opspace").warning(
            "%s: the command chatters: torque_sign_flip_fraction=%.3g of servo ticks reverse a joint's torque "
            "step (above metrics.chatter_warning=%g); lower the force gain k_f (README: choosing k_f)",
            scenario.name,
            metrics["torque_sign_flip_fraction"],
            scenario.metrics.chatter_warning,
        )
    bypassed, largest = metrics.get("bypassed_contact_force_max", 0.0), np.abs(log["force_desired"]).max()
    if bypassed > 0.05 * largest:
        logging.getLogger("opspace").warning(
            "%s: contact bypasses the wrist sensor: up to %.3g N on the robot's bodies before it (desired "
            "force up to %.3g N), which the force loop does not see; extend the tool's contact geometry",
            scenario.name,
            bypassed,
            largest,
        )
    if out_dir is not None:
        files = {"replay.html": replay_html(meshcat)} if meshcat is not None else {}
        write_outputs(out_dir, scenario, log, metrics, files=files)
    elif live:
        replay_html(meshcat)  # the recording, published to the live viewer for replaying
    return RunResult(log=log, metrics=metrics, built=built)


def write_outputs(out_dir: pathlib.Path, scenario: Scenario, log: dict, metrics: dict, files=None) -> None:
    """Publishes scenario.yaml, log.npz and metrics.json (and `files`, name -> text, such as
    replay.html) as one folder: `out_dir` is at every instant the complete previous run or the
    complete new one (see `diagrams/outputs.py`)."""
    # Strict JSON: a metric that could not be measured (NaN) is written as null.
    strict = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in metrics.items()}
    delay = write_delay()

    def write(staging: pathlib.Path) -> None:
        save_scenario(scenario, staging / "scenario.yaml")
        time.sleep(delay)
        np.savez_compressed(staging / "log.npz", **log)
        time.sleep(delay)
        (staging / "metrics.json").write_text(json.dumps(strict, indent=2, sort_keys=True, allow_nan=False) + "\n")
        for name, text in (files or {}).items():
            (staging / name).write_text(text, encoding="utf-8")
        time.sleep(delay)

    publish_run(out_dir, write)


def _progress_printer(name: str):
    def report(fraction, simulated, wall):
        print(f"{name}: {fraction:4.0%} ({simulated:.2f} s simulated in {wall:.1f} s)", file=sys.stderr, flush=True)

    return report
