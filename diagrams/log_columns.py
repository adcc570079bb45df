"""Names and units of the columns of a run's log: what `log.npz` carries beside its arrays.

`describe_log` labels every column of every array of a log (one row per sample) and gives its unit,
from the controller model (joint names and types) and the operational frames. `log.npz` stores
them as string arrays:

- `columns`: one label per column, `array[label]` (`q[shoulder_pan_joint]`,
  `p_desired[tool_tip.x]`), or the array's name for a one-column array (`time`);
- `units`: the SI unit of each column (`rad`, `m/s`, `N·m`; empty for counts and status bits);
- `joint_names`, `velocity_names`: the controller model's position and velocity coordinates
  (a joint's name, `<robot>/<joint>` with several robots, with Drake's suffix for a joint of
  several coordinates: `ball_qw`);
- `frame_names`: the operational frames with references (the object's name for a held object),
  `effector_names`: every operational frame (an object's grasps).

`opspace export RUN_DIR --csv` writes them as one CSV with a header per column,
`q[shoulder_pan_joint] (rad)`.
"""

from __future__ import annotations

import numpy as np

from opspace.systems.operational_space import SPATIAL_DIRECTIONS

# The arrays `describe_log` adds to a log: the names, not data.
NAME_ARRAYS = ("columns", "units", "joint_names", "velocity_names", "frame_names", "effector_names")

_WRENCH = {"wx": ("tau_x", "N·m"), "wy": ("tau_y", "N·m"), "wz": ("tau_z", "N·m")} | {
    f"v{a}": (f"f_{a}", "N") for a in "xyz"
}
_ACCELERATION = {f"w{a}": (f"alpha_{a}", "rad/s²") for a in "xyz"} | {f"v{a}": (f"a_{a}", "m/s²") for a in "xyz"}
_XYZ = ("x", "y", "z")
# Per joint type: the kind of each position coordinate and of each velocity coordinate.
_ANGLE, _LENGTH, _UNITLESS = "angle", "length", "unitless"
_JOINT_KINDS = {
    "revolute": ([_ANGLE], [_ANGLE]),
    "continuous": ([_ANGLE], [_ANGLE]),
    "prismatic": ([_LENGTH], [_LENGTH]),
    "screw": ([_ANGLE], [_ANGLE]),
    "universal": ([_ANGLE] * 2, [_ANGLE] * 2),
    "ball_rpy": ([_ANGLE] * 3, [_ANGLE] * 3),
    "planar": ([_LENGTH, _LENGTH, _ANGLE], [_LENGTH, _LENGTH, _ANGLE]),
    "rpy_floating": ([_ANGLE] * 3 + [_LENGTH] * 3, [_ANGLE] * 3 + [_LENGTH] * 3),
    "quaternion_floating": ([_UNITLESS] * 4 + [_LENGTH] * 3, [_ANGLE] * 3 + [_LENGTH] * 3),
}
_POSITION_UNIT = {_ANGLE: "rad", _LENGTH: "m", _UNITLESS: ""}
_VELOCITY_UNIT = {_ANGLE: "rad/s", _LENGTH: "m/s"}
_EFFORT_UNIT = {_ANGLE: "N·m", _LENGTH: "N"}


def coordinate_names(plant) -> tuple[list[str], list[str], list[str], list[str]]:
    """(position names, velocity names, position kinds, velocity kinds) of a finalized plant.

    A coordinate is named after its joint, `<robot>/<joint>` when the plant holds several model
    instances with joints (a robot's instance is `<robot>::<model>`), with Drake's suffix when the
    joint has several (`ball_qw`, `ball_wx`).
    """
    nq, nv = plant.num_positions(), plant.num_velocities()
    positions, velocities = [""] * nq, [""] * nv
    position_kinds, velocity_kinds = [_UNITLESS] * nq, [_ANGLE] * nv
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    moving = [joint for joint in joints if joint.num_velocities() > 0]
    instances = {joint.model_instance() for joint in moving}
    for joint in moving:
        prefix = ""
        if len(instances) > 1:
            prefix = plant.GetModelInstanceName(joint.model_instance()).split("::")[0] + "/"
        kinds_q, kinds_v = _JOINT_KINDS.get(
            joint.type_name(), ([_UNITLESS] * joint.num_positions(), [_ANGLE] * joint.num_velocities())
        )
        for i in range(joint.num_positions()):
            suffix = f"_{joint.position_suffix(i)}" if joint.num_positions() > 1 else ""
            positions[joint.position_start() + i] = f"{prefix}{joint.name()}{suffix}"
            position_kinds[joint.position_start() + i] = kinds_q[i] if i < len(kinds_q) else _UNITLESS
        for i in range(joint.num_velocities()):
            suffix = f"_{joint.velocity_suffix(i)}" if joint.num_velocities() > 1 else ""
            velocities[joint.velocity_start() + i] = f"{prefix}{joint.name()}{suffix}"
            velocity_kinds[joint.velocity_start() + i] = kinds_v[i] if i < len(kinds_v) else _ANGLE
    return positions, velocities, position_kinds, velocity_kinds


def operational_frame_names(scenario) -> list[str]:
    """A label per operational frame with references: the object's name for a held object; each
    frame's name otherwise, `<model_instance>/<frame>` where names repeat."""
    if scenario.object is not None:
        return [scenario.object.name or "object"]
    return _unique_frame_names(scenario.operational_frames)


def effector_names(frames) -> list[str]:
    """A label per operational frame of the servo (an object's grasps: one per effector)."""
    return _unique_frame_names(frames)


def _unique_frame_names(frames) -> list[str]:
    names = [f.frame for f in frames]
    return [
        f"{f.model_instance}/{f.frame}" if names.count(f.frame) > 1 and f.model_instance else f.frame for f in frames
    ]


def describe_log(log: dict, *, plant, frame_names, frame_rows, effector_names, effector_rows, internal_labels=()):
    """The name arrays of `NAME_ARRAYS` for the arrays of `log` (see the module docstring).

    Args:
        log: the log's arrays (name -> samples × columns, or samples).
        plant: the controller's model (its [q; v] is the log's `q`, `v`).
        frame_names, frame_rows: a label and the kept spatial rows (indices into [ω; v]) of each
            frame with references.
        effector_names, effector_rows: the same for every operational frame of the servo.
        internal_labels: the allocator's internal wrench components (`squeeze_0_1`, `twist_0_1`).

    An array this function does not know gets its column indices as labels and no unit.
    """
    q_names, v_names, q_kinds, v_kinds = coordinate_names(plant)
    all_rows = range(6)

    def per_frame(names, rows_of, components):
        labels, units = [], []
        for name, rows in zip(names, rows_of):
            for row in rows:
                label, unit = components(row)
                labels.append(f"{name}.{label}")
                units.append(unit)
        return labels, units

    def wrench(row):
        return _WRENCH[SPATIAL_DIRECTIONS[row]]

    def acceleration(row):
        return _ACCELERATION[SPATIAL_DIRECTIONS[row]]

    full = [all_rows] * len(frame_names)
    layouts = {
        "q": (q_names, [_POSITION_UNIT[k] for k in q_kinds]),
        "v": (v_names, [_VELOCITY_UNIT[k] for k in v_kinds]),
        "tau": (v_names, [_EFFORT_UNIT[k] for k in v_kinds]),
        "null_space_torque": (v_names, [_EFFORT_UNIT[k] for k in v_kinds]),
        "allocator_null_space_torque": (v_names, [_EFFORT_UNIT[k] for k in v_kinds]),
        "operational_force": per_frame(frame_names, frame_rows, wrench),
        "p_desired": per_frame(frame_names, [range(3)] * len(frame_names), lambda i: (_XYZ[i], "m")),
        "p_measured": per_frame(frame_names, [range(3)] * len(frame_names), lambda i: (_XYZ[i], "m")),
        "rotation_error_vector": per_frame(frame_names, [range(3)] * len(frame_names), lambda i: (_XYZ[i], "rad")),
        "rotation_error": (list(frame_names), ["rad"] * len(frame_names)),
        "force_desired": per_frame(frame_names, full, wrench),
        "force_measured": per_frame(frame_names, full, wrench),
        "desired_acceleration": per_frame(frame_names, full, acceleration),
        "effector_wrenches": per_frame(effector_names, effector_rows, wrench),
        "effector_dynamics": per_frame(effector_names, effector_rows, wrench),
        "grasp_wrenches": per_frame(effector_names, [all_rows] * len(effector_names), wrench),
        "internal_wrench": (
            list(internal_labels),
            ["N·m" if label.startswith("twist") else "N" for label in internal_labels],
        ),
    }
    one_column_units = {"time": "s", "status": "", "allocation_status": ""}
    columns, units = [], []
    for key, values in log.items():
        if key in NAME_ARRAYS:
            continue
        values = np.asarray(values)
        if values.ndim == 1:
            columns.append(key)
            units.append(one_column_units.get(key, ""))
            continue
        labels, column_units = layouts.get(key, ([], []))
        if len(labels) != values.shape[1]:  # an array of another layout: indices, no unit
            labels, column_units = [str(i) for i in range(values.shape[1])], [""] * values.shape[1]
        columns += [f"{key}[{label}]" for label in labels]
        units += column_units
    return {
        "columns": np.array(columns, dtype=str),
        "units": np.array(units, dtype=str),
        "joint_names": np.array(q_names, dtype=str),
        "velocity_names": np.array(v_names, dtype=str),
        "frame_names": np.array(frame_names, dtype=str),
        "effector_names": np.array(effector_names, dtype=str),
    }


def table(log) -> tuple[list[str], list[np.ndarray]]:
    """(header per column, the arrays as samples × columns blocks) of a log, in `columns` order.

    The header is `label (unit)`, or the label alone for a column without unit. A log written
    without `columns` gets index labels (`q[0]`) and no units.
    """
    if "columns" in log:
        columns, units = [str(c) for c in log["columns"]], [str(u) for u in log["units"]]
        keys = list(dict.fromkeys(column.split("[", 1)[0] for column in columns))
        missing = [key for key in keys if key not in log]
        if missing:
            raise ValueError(f"the log names columns of {missing!r} but has no such arrays")
    else:
        keys = [key for key in log if key not in NAME_ARRAYS and np.asarray(log[key]).ndim in (1, 2)]
        columns = [
            key if np.asarray(log[key]).ndim == 1 else f"{key}[{i}]" for key in keys for i in range(_width(log[key]))
        ]
        units = [""] * len(columns)
    blocks = [np.asarray(log[key]).reshape(len(log[key]), -1) for key in keys]
    samples = sorted({block.shape[0] for block in blocks})
    if len(samples) > 1:
        raise ValueError(f"the log's arrays have different numbers of samples: {samples}")
    if len(columns) != sum(block.shape[1] for block in blocks):
        raise ValueError(f"the log names {len(columns)} columns but holds {sum(b.shape[1] for b in blocks)}")
    headers = [f"{c} ({u})" if u else c for c, u in zip(columns, units)]
    return headers, blocks


def _width(values) -> int:
    values = np.asarray(values)
    return 1 if values.ndim == 1 else values.shape[1]
