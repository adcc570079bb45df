"""What several sections draw from a run's files: the metrics' units and table rows, the error
norms, the force components, the joints' names, units and limits, the key-pose times."""

from __future__ import annotations

import json
import math

import numpy as np

from opspace.diagrams.log_columns import coordinate_names
from opspace.diagrams.run import motion_position_errors
from opspace.diagrams.scenario import Scenario
from opspace.reports.runs import ScenarioRun, tasks_of_frames
from opspace.systems.operational_space import SPATIAL_DIRECTIONS, frame_rotation, spatial_rotation

# The metrics table: its columns and their relative widths.
METRIC_COLUMNS = ["metric", "metrics.json value", "SI unit", "readable", "meaning"]
METRIC_WIDTHS = [3.2, 2.4, 0.9, 1.1, 4.7]

# Unit (SI, as metrics.json stores it), display scale and unit, and meaning of each known metric.
METRIC_UNITS = {
    "position_error_rms": ("m", 1e3, "mm", "RMS of the position error norm (motion directions)"),
    "position_error_max": ("m", 1e3, "mm", "largest position error norm (motion directions)"),
    "rotation_error_max": ("rad", 1e3, "mrad", "largest orientation error angle |log(R_d R^T)|"),
    "torque_ratio_max": ("1", 100.0, "%", "largest |tau| / effort limit over joints and time"),
    "torque_saturated_fraction": ("1", 100.0, "%", "fraction of samples commanding beyond an effort limit (clamped)"),
    "effort_limited_fraction": ("1", 100.0, "%", "fraction of samples with an applied torque at its effort limit"),
    "non_finite_held_samples": ("samples", 1.0, "samples", "samples where a non-finite input held the command"),
    "torque_sign_flip_fraction": ("1", 100.0, "%", "servo ticks where a joint's torque step reverses (chatter)"),
    "torque_chatter": ("", 1.0, "", "true: the flip fraction is above metrics.chatter_warning (lower k_f, README)"),
    "bypassed_contact_force_max": ("N", 1.0, "N", "largest contact force on a robot before its wrist sensor"),
    "singularity_bounded_fraction": ("1", 100.0, "%", "fraction of samples with the singularity bound acting"),
    "force_direction_speed_max": ("m/s", 1e3, "mm/s", "largest tip speed along the force-controlled translations"),
    "force_measured_max": ("N", 1.0, "N", "largest measured force along the force-controlled translations"),
    "contact_lost_fraction": ("1", 100.0, "%", "fraction of samples with contact lost (the speed guard acting)"),
    "wall_time": ("s", 1.0, "s", "wall-clock time of the simulation"),
    "real_time_factor": ("1", 1.0, "x", "simulated time / wall time"),
    "duration": ("s", 1.0, "s", "simulated time"),
    "force_error_rms": ("N", 1.0, "N", "RMS force error norm (force directions) while holding"),
    "force_error_max_after_settling": ("N", 1.0, "N", "largest force error norm while holding"),
    "force_setpoint": ("N", 1.0, "N", "largest desired wrench norm while holding"),
    "force_hold_start": ("s", 1.0, "s", "holding starts: last set-point + settle time"),
    "joint_limit_margin_min": ("rad", 1.0, "rad", "closest approach of a joint moving an operational frame to a limit"),
    "off_chain_joint_limit_margin_min": ("rad", 1.0, "rad", "closest approach of an off-chain joint to a limit"),
    "dextrous_joint_margin_min": ("rad", 1.0, "rad", "closest approach of a dextrous (micro) joint to a limit"),
    "dextrous_center_deviation_max": ("1", 100.0, "%", "largest |q - centre c_i| of a dextrous joint / half range"),
}


def motion_position_error(run: ScenarioRun) -> np.ndarray:
    """Position error norm in each frame's motion-controlled directions, m (as metrics.json's)."""
    return motion_position_errors(run.log, run.model)


def force_components(log: dict, scenario: Scenario) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(label, desired, measured) of every force-controlled task-frame direction of every frame.

    The logged wrenches are [τ; f] in world; each is re-expressed in its task frame T and the
    directions named in `force_directions` are kept (N for v*, N·m for w*).
    """
    series = []
    for k, task in enumerate(tasks_of_frames(scenario)):
        if not task.force_directions:
            continue
        S_TW = spatial_rotation(frame_rotation(task.task_frame_rpy)).T
        desired = log["force_desired"][:, 6 * k : 6 * k + 6] @ S_TW.T
        measured = log["force_measured"][:, 6 * k : 6 * k + 6] @ S_TW.T
        frame = scenario.operational_frames[k].frame
        for direction in task.force_directions:
            i = SPATIAL_DIRECTIONS.index(direction)
            kind = "torque" if direction.startswith("w") else "force"
            unit = "N·m" if kind == "torque" else "N"
            series.append((f"{frame} {kind} {direction[1]} (task frame), {unit}", desired[:, i], measured[:, i]))
    return series


def column_labels(run: ScenarioRun, key: str) -> tuple[list[str], list[str]]:
    """(label, unit) of each column of log array `key` (`q`, `v`, `tau`): the names and units
    log.npz carries beside its arrays (diagrams/log_columns.py); for a log written without them,
    from the controller's model where it loads, else by index without a unit."""
    log = run.log
    width = log[key].shape[1]
    if "columns" in log:
        prefix = f"{key}["
        pairs = [
            (str(c)[len(prefix) : -1], str(u))
            for c, u in zip(log["columns"], log["units"])
            if str(c).startswith(prefix)
        ]
        if len(pairs) == width:
            return [name for name, _ in pairs], [unit for _, unit in pairs]
    if not run.model_note:
        positions, velocities, position_kinds, velocity_kinds = coordinate_names(run.model.controller_plant)
        units = {"q": ("rad", "m", ""), "v": ("rad/s", "m/s", ""), "tau": ("N·m", "N", "")}.get(key)
        if units is not None:
            names, kinds = (positions, position_kinds) if key == "q" else (velocities, velocity_kinds)
            by_kind = dict(zip(("angle", "length", "unitless"), units))
            return list(names), [by_kind.get(kind, "") for kind in kinds]
    return [f"{key}[{i}]" for i in range(width)], [""] * width


def position_limits(run: ScenarioRun) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) of every generalized position from the controller's model; None without it."""
    if run.model_note:
        return None
    plant = run.model.controller_plant
    return plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()


def torque_limits(run: ScenarioRun) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) effort limit of every generalized velocity; None without the model."""
    return None if run.model_note else run.model.torque_limits


def key_pose_times(scenario: Scenario) -> list[float]:
    return sorted({key.time for trajectory in scenario.trajectories for key in trajectory.key_poses})


def format_metric(value) -> str:
    """A metric as metrics.json writes it (json.dumps), so the table shows the file's exact value."""
    return json.dumps(value)


def readable_metric(name: str, value) -> str:
    if name not in METRIC_UNITS or not isinstance(value, (int, float)) or isinstance(value, bool):
        return ""
    _, scale, unit, _ = METRIC_UNITS[name]
    if isinstance(value, int) and scale == 1.0:
        return f"{value} {unit}"
    if not math.isfinite(value):
        return "n/a" if math.isnan(value) else f"{value} {unit}"
    return f"{value * scale:.4g} {unit}"


def metric_rows(metrics: dict) -> list[list[str]]:
    """One table row per metric: name, metrics.json value, SI unit, readable value, meaning.

    Known metrics come first in METRIC_UNITS order, then any others alphabetically.
    """
    known = [name for name in METRIC_UNITS if name in metrics]
    others = sorted(name for name in metrics if name not in METRIC_UNITS)
    rows = []
    for name in known + others:
        unit, _, _, meaning = METRIC_UNITS.get(name, ("", 1.0, "", ""))
        rows.append([name, format_metric(metrics[name]), unit, readable_metric(name, metrics[name]), meaning])
    return rows


def mark_key_poses(axes, scenario: Scenario) -> None:
    """Grey vertical lines at the key-pose arrival times of the desired motion."""
    for t in key_pose_times(scenario):
        if t <= scenario.duration:
            axes.axvline(t, color="0.8", linewidth=0.6, zorder=0)
