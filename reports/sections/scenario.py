"""The pages of one run: overview and block diagram, tracking (the desired against the actual
path), joint positions, joint torques, metrics. Drawn from the run's files alone
(`reports.runs.ScenarioRun`): the built-in report draws them for each scenario's own run,
`opspace report RUN_DIR...` for each folder it is given."""

from __future__ import annotations

import functools
import math
import os
import pathlib
import shutil
from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.diagrams.scenario import load_scenario
from opspace.reports.context import ReportContext, Section
from opspace.reports.diagram_drawing import diagram_structure, draw_block_diagram, render_graphviz
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_image,
    add_table,
    add_text_block,
    figure_page,
    new_page,
    table_height,
    wrap,
)
from opspace.reports.runs import ScenarioRun, tasks_of_frames
from opspace.reports.sections.common import (
    METRIC_COLUMNS,
    METRIC_WIDTHS,
    column_labels,
    force_components,
    mark_key_poses,
    metric_rows,
    motion_position_error,
    position_limits,
    torque_limits,
)

MIN_PATH_SPAN = 0.01  # m: the path plot's smallest cube side, so that a still point is not a blow-up of noise


def _format_list(values) -> str:
    values = list(values)
    if len(values) > 1 and all(v == values[0] for v in values):
        return f"{values[0]:g}"
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def scenario_settings(run: ScenarioRun) -> list[str]:
    """The settings a reader of the plots needs, one line each."""
    scenario = run.scenario
    plant = scenario.plant
    if run.model_note:
        bound = f"singularity bound not shown: {run.model_note}"
    else:
        M_max, L = run.model.singularity_bound
        bound = f"singularity bound: effective mass {M_max:.3g} kg, rotations scaled by L = {L:.3g} m"
    lines = [
        f"duration {scenario.duration:g} s; plant time step {plant.time_step * 1e3:g} ms "
        f"({plant.discrete_contact_approximation or 'default'} contact); logging period "
        f"{scenario.logging.period * 1e3:g} ms",
        f"servo level {scenario.servo.rate:g} Hz; dynamic-parameter level {scenario.estimator.rate:g} Hz "
        f"({bound}); null-space damping {scenario.servo.null_space_damping:g} 1/s; torque saturation "
        f"{'on' if scenario.servo.saturate_torques else 'off'}",
    ]
    names, _ = column_labels(run, "q")
    for k, robot in enumerate(scenario.robots):
        lines.append(
            f"robots[{k}] {robot.name!r}: {robot.file}"
            + (f", wrist sensor joint {robot.sensor_joint!r}" if robot.sensor_joint else "")
        )
    lines.append(f"{len(names)} joints: {', '.join(names)}")
    for k, (frame, task) in enumerate(zip(scenario.operational_frames, tasks_of_frames(scenario))):
        line = (
            f"operational frame {k}: {frame.frame}, offset [{', '.join(f'{v:g}' for v in frame.offset)}] m, directions "
            f"{', '.join(frame.directions)}; kp {_format_list(task.kp)} 1/s², kv {_format_list(task.kv)} 1/s"
        )
        if task.force_directions:
            line += (
                f"; force directions {', '.join(task.force_directions)} (task frame rpy "
                f"[{', '.join(f'{v:g}' for v in task.task_frame_rpy)}] rad), kf {_format_list(task.kf)}, "
                f"kvf {_format_list(task.kvf)} 1/s"
            )
        lines.append(line)
    if scenario.object is not None:
        grasps = ", ".join(f"{g.robot}:{g.frame}" for g in scenario.object.grasps)
        lines.append(
            f"held object {scenario.object.name!r}, directions {', '.join(scenario.object.directions)}, "
            f"grasped by {grasps}"
        )
    return lines


def diagram_drawing(figure: Figure, run: ScenarioRun, *, rect: tuple[float, float, float, float]) -> str:
    """Draws the run's Diagram, rebuilt from its scenario.yaml, into `rect`: Graphviz when `dot` is
    on PATH, else matplotlib. Returns a caption."""
    try:
        diagram = run.model.diagram
    except (ValueError, RuntimeError) as error:  # a bad value, or a model file Drake cannot parse
        return f"No block diagram: the Diagram could not be built again from scenario.yaml ({error})."
    dot = shutil.which("dot")
    reason = "Graphviz (dot) was not available"
    if dot:
        try:
            image = render_graphviz(diagram, dot=dot, max_depth=1)
        except RuntimeError as error:
            reason = f"Graphviz failed ({error})"
        else:
            add_image(figure, image, rect=rect)
            return (
                "The Diagram built from scenario.yaml, drawn by Graphviz dot from "
                "Diagram.GetGraphvizString(max_depth=1)."
            )
    axes = figure.add_axes(rect)
    structure = diagram_structure(diagram)
    draw_block_diagram(axes, structure)
    return (
        f"{reason}: the Diagram built from scenario.yaml is drawn from its connection map with matplotlib "
        f"({len(structure.systems)} systems in topological layers, {len(structure.connections)} connections, "
        "each arrow labelled with the input port it feeds; dashed red arrows close a feedback loop)."
    )


def overview_page(run: ScenarioRun, number: int, *, report_dir: pathlib.Path) -> Figure:
    """The settings, the run's files, the replay link (relative to the PDF in `report_dir`), and
    the block diagram."""
    scenario = run.scenario
    figure = new_page(f"{number}  {run.label}", subtitle=scenario.description)
    lines = []
    for line in scenario_settings(run):
        lines.extend(wrap(line, fontsize=SMALL_SIZE + 1))
    lines.append(f"results: {run.out_dir}/ (scenario.yaml, log.npz, metrics.json)")
    bottom = add_text_block(figure, lines, fontsize=SMALL_SIZE + 1)
    if (run.out_dir / "replay.html").is_file():
        replay = pathlib.Path(os.path.relpath(run.out_dir / "replay.html", report_dir)).as_posix()
        figure.text(
            MARGIN_LEFT,
            bottom,
            f"replay: {replay} (Meshcat: robots, frames, forces; plays offline in a browser)",
            fontsize=SMALL_SIZE + 1,
            va="top",
            color="tab:blue",
            url=replay,
        )
        bottom -= (SMALL_SIZE + 1) * 1.45 / 72.0 / figure.get_figheight()
    rect = (MARGIN_LEFT, BODY_BOTTOM + 0.05, MARGIN_RIGHT - MARGIN_LEFT, bottom - BODY_BOTTOM - 0.08)
    caption = diagram_drawing(figure, run, rect=rect)
    add_text_block(figure, wrap(caption, fontsize=SMALL_SIZE), top=BODY_BOTTOM + 0.035, fontsize=SMALL_SIZE)
    return figure


def frame_labels(run: ScenarioRun) -> list[str]:
    """A label per task frame: the object's name, or the frame's."""
    if run.scenario.object is not None:
        return [run.scenario.object.name or "object"]
    return [config.frame for config in run.model.operational_frames.configs[: run.model.task_frame_count]]


def draw_paths(axes, run: ScenarioRun) -> None:
    """The desired (dashed) and actual (solid) path of every task frame's point in world, m, on
    equal axes (a cube around the paths, at least MIN_PATH_SPAN wide), the start marked."""
    log = run.log
    points = []
    for k, label in enumerate(frame_labels(run)):
        desired, actual = log["p_desired"][:, 3 * k : 3 * k + 3], log["p_measured"][:, 3 * k : 3 * k + 3]
        axes.plot(*desired.T, "--", color=f"C{k}", linewidth=1.2, label=f"{label}: desired")
        axes.plot(*actual.T, "-", color=f"C{k}", linewidth=1.8, alpha=0.6, label=f"{label}: actual")
        axes.scatter(*actual[0], color=f"C{k}", s=12, marker="o")
        points += [desired, actual]
    points = np.concatenate(points)
    low, high = points.min(axis=0), points.max(axis=0)
    half = max(float(np.max(high - low)), MIN_PATH_SPAN) / 2
    middle = (low + high) / 2
    axes.set_xlim(middle[0] - half, middle[0] + half)
    axes.set_ylim(middle[1] - half, middle[1] + half)
    axes.set_zlim(middle[2] - half, middle[2] + half)
    axes.set_box_aspect((1, 1, 1))
    axes.set_xlabel("x, m", fontsize=SMALL_SIZE)
    axes.set_ylabel("y, m", fontsize=SMALL_SIZE)
    axes.set_zlabel("z, m", fontsize=SMALL_SIZE)
    axes.tick_params(labelsize=SMALL_SIZE - 1)
    axes.set_title("operational point in world (dot: start)", fontsize=BODY_SIZE)
    axes.legend(fontsize=SMALL_SIZE, loc="upper left")


def tracking_page(run: ScenarioRun, number: int) -> Figure:
    """The desired against the actual path in 3-D (m); position error (mm) and rotation error
    (mrad) against time; the operational forces where they are controlled (N, N·m)."""
    scenario, log = run.scenario, run.log
    forces = force_components(log, scenario)
    figure = new_page(
        f"{number}  {run.label}: tracking" + (" and operational force" if forces else ""),
        subtitle="the desired path dashed, the actual solid; grey lines: key-pose arrival times of the desired motion",
    )
    path_width = 0.36
    figure.add_axes(
        (MARGIN_LEFT - 0.02, BODY_BOTTOM + 0.08, path_width, BODY_TOP - BODY_BOTTOM - 0.12), projection="3d"
    )
    draw_paths(figure.axes[-1], run)
    left = MARGIN_LEFT + path_width + 0.06
    grid = figure.add_gridspec(
        3 if forces else 2, 1, left=left, right=MARGIN_RIGHT, top=BODY_TOP, bottom=BODY_BOTTOM + 0.03, hspace=0.45
    )
    axes = grid.subplots(sharex=True, squeeze=False)[:, 0]
    t = log["time"]
    position = motion_position_error(run) * 1e3
    rotation = log["rotation_error"] * 1e3
    frames = run.model.operational_frames
    for k, label in enumerate(frame_labels(run)):
        axes[0].plot(t, position[:, k], linewidth=1.0, label=label)
        controlled = "" if np.any(frames.rows(k) < 3) else " (rotation not controlled)"
        axes[1].plot(t, rotation[:, k], linewidth=1.0, label=label + controlled)
    axes[0].set_ylabel("position error, mm")
    axes[0].set_title("position error norm in the motion directions", fontsize=BODY_SIZE)
    axes[1].set_ylabel("rotation error, mrad")
    axes[1].set_title("orientation error angle |log(R_d R^T)|", fontsize=BODY_SIZE)
    if forces:
        for i, (label, desired, measured) in enumerate(forces):
            color = f"C{i}"
            axes[2].plot(t, measured, color=color, linewidth=0.8, label=f"measured {label}")
            axes[2].plot(
                t,
                desired,
                color="k" if len(forces) == 1 else color,
                linestyle="--",
                linewidth=1.2,
                label=f"desired {label}",
                zorder=3,
            )
        if "force_hold_start" in run.metrics:
            axes[2].axvline(
                run.metrics["force_hold_start"], color="k", linestyle=":", linewidth=0.8, label="holding phase starts"
            )
        axes[2].set_ylabel("force, N (torque, N·m)")
        axes[2].set_title("exerted on the environment: desired vs measured (wrist sensor)", fontsize=BODY_SIZE)
    for ax in axes:
        mark_key_poses(ax, scenario)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=SMALL_SIZE, loc="best")
    axes[-1].set_xlabel("time, s")
    axes[-1].set_xlim(t[0], t[-1])
    return figure


def joint_panels(run: ScenarioRun, number: int, *, key: str, what: str, symbol: str, limits, subtitle: str):
    """A page with one panel per column of log array `key` against time, its unit on the axis,
    dashed red lines at `limits` (lower, upper) where finite; returns (figure, axes, names, units)."""
    values, t = run.log[key], run.log["time"]
    names, units = column_labels(run, key)
    n = values.shape[1]
    ncols = 1 if n == 1 else 2 if n <= 8 else 3
    nrows = math.ceil(n / ncols)
    figure, axes = figure_page(
        f"{number}  {run.label}: {what}", nrows=nrows, ncols=ncols, sharex=True, hspace=0.6, subtitle=subtitle
    )
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_axis_off()
            continue
        ax.plot(t, values[:, i], linewidth=1.0, color="C0")
        if limits is not None:
            for limit in (limits[0][i], limits[1][i]):
                if np.isfinite(limit):
                    ax.axhline(limit, color="C3", linestyle="--", linewidth=0.8)
        ax.set_ylabel(f"{symbol}, {units[i]}" if units[i] else symbol, fontsize=SMALL_SIZE)
        ax.tick_params(labelsize=SMALL_SIZE)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(t[0], t[-1])
    for ax in axes[-1, :]:
        ax.set_xlabel("time, s", fontsize=SMALL_SIZE)
    return figure, axes, names, units


def joint_position_page(run: ScenarioRun, number: int) -> Figure:
    """Each joint's position (rad, or m for a slide) with its position limits."""
    limits = position_limits(run)
    figure, axes, names, units = joint_panels(
        run,
        number,
        key="q",
        what="joint positions",
        symbol="q",
        limits=limits,
        subtitle="dashed: the controller model's position limits"
        + (f" (not shown: {run.model_note})" if limits is None else ""),
    )
    q = run.log["q"]
    for i, ax in zip(range(q.shape[1]), axes.flat):
        title = names[i]
        if limits is not None and np.isfinite(limits[0][i]) and np.isfinite(limits[1][i]):
            margin = float(np.min(np.minimum(q[:, i] - limits[0][i], limits[1][i] - q[:, i])))
            title += f": limits [{limits[0][i]:.4g}, {limits[1][i]:.4g}] {units[i]}, closest {margin:.3g} {units[i]}"
        ax.set_title(title, fontsize=SMALL_SIZE + 1)
    return figure


def torque_page(run: ScenarioRun, number: int) -> Figure:
    """Each joint's commanded torque (N·m, or N for a slide) with its ± effort limit."""
    limits = torque_limits(run)
    saturated = run.metrics.get("torque_saturated_fraction", 0.0)
    figure, axes, names, units = joint_panels(
        run,
        number,
        key="tau",
        what="joint torques",
        symbol="τ",
        limits=limits,
        subtitle=(
            "commanded generalized force; dashed: the controller model's effort limits"
            + (f" (not shown: {run.model_note})" if limits is None else "")
            + f"; samples with a clamped command: {100 * saturated:.3g} %"
            + (
                f"; CHATTER: {100 * run.metrics['torque_sign_flip_fraction']:.3g} % of the servo ticks reverse a "
                "torque step"
                if run.metrics.get("torque_chatter")
                else ""
            )
        ),
    )
    tau = run.log["tau"]
    for i, ax in zip(range(tau.shape[1]), axes.flat):
        limit = max(abs(limits[0][i]), abs(limits[1][i])) if limits is not None else np.inf
        if np.isfinite(limit) and limit > 0:
            ratio = np.max(np.abs(tau[:, i])) / limit
            title = f"{names[i]}: max |τ| = {100 * ratio:.3g} % of the limit ({limit:g} {units[i]})"
        else:
            title = f"{names[i]}: no effort limit" + (" known" if limits is None else "")
        ax.set_title(title, fontsize=SMALL_SIZE + 1)
    return figure


def metrics_pages(run: ScenarioRun, number: int) -> Iterable[Figure]:
    """The metrics table (metrics.json's values exactly, with units and meanings): on one page at
    the largest font from BODY_SIZE down to SMALL_SIZE that holds every row, else on as many pages
    as the rows need at SMALL_SIZE."""
    rows = metric_rows(run.metrics)
    space = BODY_TOP - BODY_BOTTOM - 0.02

    def height(chunk, fontsize):
        return table_height(METRIC_COLUMNS, chunk, METRIC_WIDTHS, (0, 1), fontsize=fontsize)

    fontsize = next((size for size in (BODY_SIZE, BODY_SIZE - 1, SMALL_SIZE) if height(rows, size) <= space), None)
    if fontsize is not None:
        pages = [rows]
    else:
        fontsize, pages, page = SMALL_SIZE, [], []
        for row in rows:
            if page and height([*page, row], fontsize) > space:
                pages.append(page)
                page = []
            page.append(row)
        pages.append(page)
    for i, chunk in enumerate(pages):
        figure = new_page(
            f"{number}  {run.label}: metrics" + (f" ({i + 1}/{len(pages)})" if len(pages) > 1 else ""),
            subtitle=f"{run.out_dir / 'metrics.json'}",
        )
        table = min(space, height(chunk, fontsize))
        add_table(
            figure,
            METRIC_COLUMNS,
            chunk,
            rect=(MARGIN_LEFT, BODY_TOP - table, MARGIN_RIGHT - MARGIN_LEFT, table),
            column_widths=METRIC_WIDTHS,
            fontsize=fontsize,
            monospace_columns=(0, 1),
        )
        yield figure


def run_pages(run: ScenarioRun, number: int, *, report_dir: pathlib.Path) -> Iterable[Figure]:
    """The pages of one run: overview and drawing, tracking, joint positions, torques, metrics."""
    yield overview_page(run, number, report_dir=report_dir)
    yield tracking_page(run, number)
    yield joint_position_page(run, number)
    yield torque_page(run, number)
    yield from metrics_pages(run, number)


def scenario_pages(context: ReportContext, number: int, *, name: str) -> Iterable[Figure]:
    """The pages of a built-in scenario's own run (its folder beside the PDF)."""
    yield from run_pages(context.run(name), number, report_dir=context.out_dir)


def scenario_sections(context: ReportContext) -> list[Section]:
    """One section per built-in scenario, in builtin order."""
    sections = []
    for name in context.scenario_names:
        description = load_scenario(name).description
        sections.append(Section(title=name, pages=functools.partial(scenario_pages, name=name), summary=description))
    return sections
