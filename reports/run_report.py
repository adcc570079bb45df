"""`opspace report RUN_DIR...`: a PDF of runs a user made, their own robots included.

Every page is drawn from the three files a run folder holds, `scenario.yaml`, `log.npz` and
`metrics.json`, never from live systems: a report can be redrawn from any run, on any machine
that has the run folder. The robots' files (named in scenario.yaml) give the joints' names, types
and limits where they can still be loaded; where they cannot, the pages say so and label the
joints by index.
"""

from __future__ import annotations

import json
import os
import pathlib
import secrets
from collections.abc import Iterable, Sequence

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from opspace.diagrams.scenario import Scenario, load_scenario
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    new_page,
    stamp_footer,
    wrap,
)

RUN_REPORT_FILE = "opspace_runs_report.pdf"
RUN_FILES = ("scenario.yaml", "log.npz", "metrics.json")
# Units of metrics.json's entries (the README's table); others are shown without one.
METRIC_UNITS = {
    "position_error_rms": "m",
    "position_error_max": "m",
    "rotation_error_max": "rad",
    "force_error_rms": "N",
    "force_error_max_after_settling": "N",
    "force_setpoint": "N",
    "force_hold_start": "s",
    "joint_limit_margin_min": "rad or m",
    "dextrous_joint_margin_min": "rad or m",
    "wall_time": "s",
    "duration": "s",
}


class SavedRun:
    """A run folder read back: its resolved scenario, log arrays and metrics.

    Attributes:
        folder: the run folder.
        scenario: scenario.yaml, loaded (and validated) as `opspace run` would load it.
        log: log.npz's arrays.
        metrics: metrics.json.
        joints: per position of the controller's model: (name, kind, unit, lower, upper, effort
            limit), from the robots' files; None when they cannot be loaded.
        joints_note: why `joints` is None ('' otherwise).
    """

    def __init__(self, folder: pathlib.Path):
        folder = pathlib.Path(folder)
        if not folder.is_dir():
            raise ValueError(f"run folder {str(folder)!r} does not exist (give folders `opspace run` wrote)")
        for name in RUN_FILES:
            if not (folder / name).is_file():
                raise ValueError(f"run folder {str(folder)!r} has no {name} (it is not a complete opspace run)")
        self.folder = folder
        self.scenario: Scenario = load_scenario(str(folder / "scenario.yaml"))
        try:
            with np.load(folder / "log.npz") as data:
                self.log = {key: data[key] for key in data.files}
        except (OSError, ValueError) as error:
            raise ValueError(f"run folder {str(folder)!r}: log.npz cannot be read: {error}") from None
        try:
            self.metrics = json.loads((folder / "metrics.json").read_text())
        except (OSError, ValueError) as error:
            raise ValueError(f"run folder {str(folder)!r}: metrics.json cannot be read: {error}") from None
        for key in ("time", "q", "tau", "p_desired", "p_measured"):
            if key not in self.log:
                raise ValueError(f"run folder {str(folder)!r}: log.npz has no {key!r} array")
        self.joints, self.joints_note = self._joints()

    @property
    def label(self) -> str:
        return self.scenario.name or self.folder.name

    def _joints(self):
        from opspace.diagrams.robot import make_controller_plant

        try:
            plant = make_controller_plant(self.scenario.robots)
        except ValueError as error:
            return None, f"the robots' files could not be loaded ({error}); joints are labelled by index"
        if plant.num_positions() != self.log["q"].shape[1]:
            return None, "the robots' files no longer match the log; joints are labelled by index"
        rows = [None] * plant.num_positions()
        effort = {}
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            effort[actuator.joint().index()] = actuator.effort_limit()
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_positions() != 1:
                continue
            kind = "prismatic" if "prismatic" in joint.type_name() else "revolute"
            unit = "m" if kind == "prismatic" else "rad"
            rows[joint.position_start()] = (
                joint.name(),
                kind,
                unit,
                float(joint.position_lower_limits()[0]),
                float(joint.position_upper_limits()[0]),
                float(effort.get(joint.index(), np.inf)),
            )
        if any(row is None for row in rows):
            return None, "the model has multi-dof joints; joints are labelled by index"
        return rows, ""


def _format(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, (bool, float)):  # as metrics.json writes it (true/false, not True/False)
        return json.dumps(value)
    return str(value)


def overview_page(run: SavedRun, number: int) -> Figure:
    scenario = run.scenario
    figure = new_page(f"{number}  {run.label}", subtitle=str(run.folder))
    lines = wrap(scenario.description or "(no description)")
    lines.append("")
    for k, robot in enumerate(scenario.robots):
        X = robot.X_WB.GetDeterministicValue()
        lines.append(f"robots[{k}] {robot.name}: {robot.file}")
        lines.append(f"    X_WB: p = {np.round(X.translation(), 4).tolist()} m")
    frames = [f.frame for f in scenario.operational_frames] or [
        f"{g.robot}:{g.frame}" for g in (scenario.object.grasps if scenario.object else [])
    ]
    lines.append(f"operational frames: {', '.join(frames)}")
    lines.append(
        f"estimator {scenario.estimator.rate:g} Hz, servo {scenario.servo.rate:g} Hz, "
        f"plant step {scenario.plant.time_step:g} s, duration {scenario.duration:g} s"
    )
    if run.joints_note:
        lines.append(run.joints_note)
    top = add_text_block(figure, lines, fontsize=BODY_SIZE)
    rows = [[key, _format(value), METRIC_UNITS.get(key, "")] for key, value in sorted(run.metrics.items())]
    height = min(top - BODY_BOTTOM - 0.02, 0.034 * (len(rows) + 1))
    add_table(
        figure,
        ["metric (metrics.json)", "value", "unit"],
        rows,
        rect=(MARGIN_LEFT, top - height - 0.02, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[3.0, 2.2, 1.0],
        fontsize=SMALL_SIZE if len(rows) > 14 else BODY_SIZE,
        monospace_columns=(0, 1),
    )
    return figure


def path_page(run: SavedRun, number: int) -> Figure:
    log = run.log
    figure = new_page(
        f"{number}  {run.label}: desired and actual paths",
        subtitle="operational points in world; the desired path dashed",
    )
    frames = log["p_desired"].shape[1] // 3
    axes3d = figure.add_axes((MARGIN_LEFT, BODY_BOTTOM + 0.02, 0.42, BODY_TOP - BODY_BOTTOM - 0.04), projection="3d")
    for k in range(frames):
        desired, actual = log["p_desired"][:, 3 * k : 3 * k + 3], log["p_measured"][:, 3 * k : 3 * k + 3]
        axes3d.plot(*desired.T, "--", color=f"C{k}", linewidth=1.0, label=f"frame {k} desired")
        axes3d.plot(*actual.T, "-", color=f"C{k}", linewidth=1.6, alpha=0.7, label=f"frame {k} actual")
    axes3d.set_xlabel("x, m")
    axes3d.set_ylabel("y, m")
    axes3d.set_zlabel("z, m")
    axes3d.legend(fontsize=SMALL_SIZE)
    time = log["time"]
    left = MARGIN_LEFT + 0.5
    width = MARGIN_RIGHT - left
    height = (BODY_TOP - BODY_BOTTOM - 0.12) / 2
    error_axes = figure.add_axes((left, BODY_BOTTOM + height + 0.1, width, height))
    for k in range(frames):
        error = np.linalg.norm(log["p_desired"][:, 3 * k : 3 * k + 3] - log["p_measured"][:, 3 * k : 3 * k + 3], axis=1)
        error_axes.plot(time, 1e3 * error, color=f"C{k}", linewidth=1.0, label=f"frame {k}")
    error_axes.set_xlabel("time, s")
    error_axes.set_ylabel("‖p_d − p‖, mm")
    error_axes.grid(True, alpha=0.3)
    error_axes.legend(fontsize=SMALL_SIZE)
    rotation_axes = figure.add_axes((left, BODY_BOTTOM + 0.04, width, height))
    if "rotation_error" in log:
        for k in range(log["rotation_error"].shape[1]):
            rotation_axes.plot(time, 1e3 * log["rotation_error"][:, k], color=f"C{k}", linewidth=1.0)
    rotation_axes.set_xlabel("time, s")
    rotation_axes.set_ylabel("angle of R_d Rᵀ, mrad")
    rotation_axes.grid(True, alpha=0.3)
    return figure


def joints_page(run: SavedRun, number: int) -> Figure:
    log = run.log
    figure = new_page(f"{number}  {run.label}: joints", subtitle="positions and commanded torques; limits dotted")
    time, q, tau = log["time"], log["q"], log["tau"]
    n = q.shape[1]
    joints = run.joints
    height = (BODY_TOP - BODY_BOTTOM - 0.12) / 2
    q_axes = figure.add_axes((MARGIN_LEFT + 0.03, BODY_BOTTOM + height + 0.1, 0.62, height))
    tau_axes = figure.add_axes((MARGIN_LEFT + 0.03, BODY_BOTTOM + 0.04, 0.62, height))
    units = {row[2] for row in joints} if joints else set()
    for i in range(n):
        name = joints[i][0] if joints else f"q[{i}]"
        q_axes.plot(time, q[:, i], color=f"C{i % 10}", linewidth=1.0, label=name)
        if i < tau.shape[1]:
            tau_axes.plot(time, tau[:, i], color=f"C{i % 10}", linewidth=1.0)
        if joints:
            _, _, _, lower, upper, effort = joints[i]
            for value, axes in ((lower, q_axes), (upper, q_axes), (effort, tau_axes), (-effort, tau_axes)):
                if np.isfinite(value):
                    axes.axhline(value, color=f"C{i % 10}", linestyle=":", linewidth=0.7)
    q_axes.set_ylabel("q, " + (" or ".join(sorted(units)) if units else "rad or m"))
    tau_axes.set_ylabel("τ, " + ("N·m or N" if "m" in units or not units else "N·m"))
    for axes in (q_axes, tau_axes):
        axes.set_xlabel("time, s")
        axes.grid(True, alpha=0.3)
    q_axes.set_ylim(*_padded(q))
    tau_axes.set_ylim(*_padded(tau))
    q_axes.legend(fontsize=SMALL_SIZE, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1 + n // 12)
    return figure


def _padded(values: np.ndarray) -> tuple[float, float]:
    low, high = float(np.min(values)), float(np.max(values))
    pad = 0.1 * (high - low) or 0.1 * max(abs(high), 1.0)
    return low - pad, high + pad


def force_page(run: SavedRun, number: int) -> Figure | None:
    log = run.log
    if "force_desired" not in log or not np.any(log["force_desired"]):
        return None
    figure = new_page(f"{number}  {run.label}: wrench", subtitle="desired (dashed) and measured, in world")
    time = log["time"]
    axes = figure.add_axes((MARGIN_LEFT + 0.03, BODY_BOTTOM + 0.04, MARGIN_RIGHT - MARGIN_LEFT - 0.05, 0.72))
    labels = ["τx", "τy", "τz", "fx", "fy", "fz"]
    for column in range(log["force_desired"].shape[1]):
        if not np.any(log["force_desired"][:, column]) and not np.any(log["force_measured"][:, column]):
            continue
        label = f"{labels[column % 6]} (frame {column // 6})"
        axes.plot(time, log["force_desired"][:, column], "--", color=f"C{column % 10}", linewidth=1.0)
        axes.plot(time, log["force_measured"][:, column], color=f"C{column % 10}", linewidth=1.0, label=label)
    axes.set_xlabel("time, s")
    axes.set_ylabel("wrench on the environment, N·m (τ) and N (f)")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=SMALL_SIZE)
    return figure


def run_pages(run: SavedRun, number: int) -> Iterable[Figure]:
    yield overview_page(run, number)
    yield path_page(run, number)
    yield joints_page(run, number)
    page = force_page(run, number)
    if page is not None:
        yield page


def build_run_report(*, run_dirs: Sequence[pathlib.Path], out_dir: pathlib.Path) -> pathlib.Path:
    """Writes `out_dir/opspace_runs_report.pdf` from the run folders; returns its path.

    Every folder is read (and checked) before a page is drawn; the PDF is written beside its
    final name and renamed over it only once complete.

    Raises:
        ValueError: a folder that is not a complete run (naming it and the missing file).
    """
    if not run_dirs:
        raise ValueError("report: give at least one run folder")
    runs = [SavedRun(pathlib.Path(folder)) for folder in run_dirs]
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / RUN_REPORT_FILE
    temporary = out_dir / f".{RUN_REPORT_FILE}.{os.getpid()}-{secrets.token_hex(4)}.partial"
    page_number = 0
    try:
        with PdfPages(temporary, metadata={"Title": "opspace: runs"}) as pdf:
            for number, run in enumerate(runs, start=1):
                for figure in run_pages(run, number):
                    page_number += 1
                    stamp_footer(figure, left=f"opspace runs · {run.label}", page_number=page_number)
                    pdf.savefig(figure)
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)
    return target
