"""`opspace report`: run the built-in scenarios and write one PDF, `opspace_report.pdf`.

The report is a list of sections. Each entry of `SECTIONS` is a *section builder*: a function of
the `ReportContext` returning the sections it contributes (none when it does not apply). A
`Section` has a title and a `pages` function that yields matplotlib Figures, one per page; the
page helpers of `reports.pages` keep the layout uniform. A later issue adds a section with

    def my_sections(context: ReportContext) -> list[Section]:
        return [Section(title="Dual-arm object", pages=my_pages)]

    register_section_builder(my_sections)

and asks `context.run(name, overrides)` for the runs it needs (runs are cached, so sections
that share a run simulate it once). Every run's scenario.yaml, log.npz and metrics.json land in
a folder of the output directory, so each number in the PDF can be reproduced.

The PDF is written to a temporary file beside the final one and renamed over it only when every
section has succeeded: a failed report leaves no PDF and keeps the previous one.
"""

from __future__ import annotations

import dataclasses
import datetime
import functools
import importlib.metadata
import json
import math
import os
import pathlib
import platform
import secrets
import shutil
import subprocess
import sys
from collections.abc import Callable, Iterable, Sequence

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from pydrake.common.yaml import yaml_dump_typed

from opspace.diagrams.builder import BuiltDiagram, build_diagram
from opspace.diagrams.run import dextrous_joint_metrics, motion_position_errors, rotation_errors, run_scenario
from opspace.diagrams.scenario import Scenario, builtin_scenarios, load_scenario
from opspace.reports.diagram_drawing import diagram_structure, draw_block_diagram, render_graphviz
from opspace.reports.held_object_study import (
    ALLOCATIONS,
    BOUND_TOLERANCE,
    allocation_statistics,
    compare_allocations,
    measured_internal_wrenches,
    solve_times,
)
from opspace.reports.inertia_study import (
    MACRO_MICRO_MODELS,
    MIN_SINGULAR_VALUE,
    WITHIN_BOUNDS_RTOL,
    theorem1_study,
    within_bounds,
)
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    PAGE_SIZE,
    SMALL_SIZE,
    add_image,
    add_table,
    add_text_block,
    figure_page,
    line_width,
    new_page,
    stamp_footer,
    table_page,
    wrap,
)
from opspace.reports.parallel_pages import shares_file_system, write_report_on_engine
from opspace.reports.singularity_study import (
    CONTACT_LOSS_COLUMNS,
    CONTACT_LOSS_WIDTHS,
    SINGULARITY_TABLE_COLUMNS,
    SINGULARITY_TABLE_WIDTHS,
    available_arms,
    contact_loss_rows,
    load_studies,
    save_studies,
    singularity_study,
    singularity_table_rows,
)
from opspace.reports.tree_study import (
    TreeModel,
    draw_jacobian_blocks,
    draw_topology,
    find_tree_models,
    index_ranges,
    shared_joint_names,
    topology_legend_handles,
    tree_layout,
)
from opspace.systems.expression_graph import OperationCount
from opspace.systems.operational_space import SPATIAL_DIRECTIONS, frame_rotation, spatial_rotation
from opspace.systems.symbolic_kinematics import TreeKinematicsAnalysis, analyze_tree_kinematics

REPORT_TITLE = "opspace — operational-space control in Drake"
REPORT_FILE = "opspace_report.pdf"
PAPER = (
    'O. Khatib, "Dynamic control of multi-structure robot systems at the manipulation object level", '
    "Current Advances in Mechanical Design & Production, Fourth Cairo University MDP Conference, 1988."
)

# The two-level architecture study: puma_free_motion at a fixed servo rate, estimator rates below.
RATE_STUDY_SCENARIO = "puma_free_motion"
RATE_STUDY_SERVO_RATE = 1000.0  # Hz
RATE_STUDY_ESTIMATOR_RATES = (1000.0, 200.0, 50.0, 10.0)  # Hz
RATE_STUDY_METRICS = (
    "position_error_rms",
    "position_error_max",
    "rotation_error_max",
    "torque_ratio_max",
    "real_time_factor",
)

# The redundancy section: Theorem 1 over random samples of each macro/micro model (seeds
# REDUNDANCY_THEOREM1_SEED, + 1, ... in MACRO_MICRO_MODELS order), and every covered scenario
# with a `dextrous` section run again with the override below; outputs in REDUNDANCY_DIR.
REDUNDANCY_THEOREM1_SAMPLES = 1000
REDUNDANCY_THEOREM1_SEED = 0
REDUNDANCY_WITHOUT_DEXTROUS = "dextrous=null"
REDUNDANCY_DIR = "redundancy"
REDUNDANCY_METRICS = (
    "position_error_max",
    "rotation_error_max",
    "dextrous_joint_margin_min",
    "dextrous_center_deviation_max",
    "torque_ratio_max",
)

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


# --------------------------------------------------------------------------------------------
# Context, runs and the section registry.


@dataclasses.dataclass
class ScenarioRun:
    """One simulated scenario as the report uses it.

    Attributes:
        label: the run's name in the report (the scenario name, or e.g. `estimator.rate=50`).
        scenario: the resolved scenario that was simulated.
        built: the simulated build of the scenario: its Diagram for the drawing, the servo for
            the specification matrices and torque limits.
        log: the run's log arrays (as in log.npz).
        metrics: the run's metrics, as read back from its metrics.json.
        out_dir: the folder holding its scenario.yaml, log.npz and metrics.json.
    """

    label: str
    scenario: Scenario
    built: BuiltDiagram
    log: dict
    metrics: dict
    out_dir: pathlib.Path


@dataclasses.dataclass
class ReportContext:
    """What every section sees: where outputs go, which scenarios, and a cache of runs.

    Attributes:
        out_dir: the report's output folder.
        scenario_names: the built-in scenarios the report covers, in order.
        overrides: `--set`-style overrides applied to every run (a short test sets `duration`).
        rate_study: include the two-level architecture study.
        redundancy_study: include the redundancy and macro/micro section (Theorem 1, dextrous
            coordination on and off).
        held_object_study: include the section on several arms holding one object (allocation
            effort, internal wrenches, the allocator's solve time).
        tree_study: include the section on tree-structured robots (topology, sub-model kinematics
            operation counts, each effector's tracking).
        robustness_study: include the robustness section (model errors, unknown payloads, noise).
        robustness_draws: the number of seeded model-error draws per scenario in that section.
        singularity_study: include the section on the singularity bound over random
            configurations and the force loop's speed guard when contact is lost.
        progress: print progress lines on stderr.
    """

    out_dir: pathlib.Path
    scenario_names: list[str]
    overrides: list[str] = dataclasses.field(default_factory=list)
    rate_study: bool = True
    redundancy_study: bool = True
    held_object_study: bool = True
    tree_study: bool = True
    robustness_study: bool = True
    robustness_draws: int = 20
    singularity_study: bool = True
    progress: bool = False
    _runs: dict = dataclasses.field(default_factory=dict, repr=False)
    _simulated: dict = dataclasses.field(default_factory=dict, repr=False)  # key -> folder (simulate_planned_runs)

    def say(self, message: str) -> None:
        if self.progress:
            print(f"report: {message}", file=sys.stderr, flush=True)

    def run(
        self, name: str, overrides: Sequence[str] = (), *, subdir: str | None = None, label: str | None = None
    ) -> ScenarioRun:
        """Simulates built-in scenario `name` with the context's then these overrides (cached).

        Its outputs go to `out_dir / (subdir or name)`.
        """
        all_overrides = [*self.overrides, *overrides]
        key = (name, tuple(all_overrides))
        if key not in self._runs:
            scenario = load_scenario(name, all_overrides)
            folder = self.out_dir / (subdir or name)
            if key in self._simulated:  # simulated on the engine: its folder holds the results
                folder = self._simulated[key]
                built, log = build_diagram(scenario=scenario), dict(np.load(folder / "log.npz"))
            else:
                self.say(f"running {name}" + (f" ({', '.join(overrides)})" if overrides else "") + f" -> {folder}")
                # A scenario's own run (no overrides) writes the replay its overview page links.
                result = run_scenario(scenario, folder, progress=self.progress, replay=not overrides)
                built, log = result.built, result.log
            metrics = json.loads((folder / "metrics.json").read_text())
            self._runs[key] = ScenarioRun(
                label=label or name,
                scenario=scenario,
                built=built,
                log=log,
                metrics=metrics,
                out_dir=folder,
            )
        return self._runs[key]


def planned_runs(context: ReportContext) -> list[tuple[str, list[str], str | None]]:
    """(scenario, overrides, subdir) of every run the sections ask `context.run` for."""
    runs = [(name, [], None) for name in context.scenario_names]
    if context.rate_study:
        for rate in RATE_STUDY_ESTIMATOR_RATES:
            overrides = [f"servo.rate={RATE_STUDY_SERVO_RATE:g}", f"estimator.rate={rate:g}"]
            runs.append((RATE_STUDY_SCENARIO, overrides, f"two_level/estimator_rate_{rate:g}"))
    if context.redundancy_study:
        for name in dextrous_scenario_names(context):
            runs.append((name, [REDUNDANCY_WITHOUT_DEXTROUS], f"{REDUNDANCY_DIR}/{name}_dextrous_null"))
    if context.robustness_study:
        from opspace.reports import robustness_study

        runs += robustness_study.planned_runs(context)
    return runs


def simulate_planned_runs(context: ReportContext, client) -> None:
    """Simulates the planned runs at once on a Dask client's workers (diagrams.sweep.map_runs);
    `context.run` then reads them from their folders. A run that fails there is left to
    `context.run`, which simulates it in this process and raises its error as before."""
    from opspace.diagrams.sweep import RunTask, map_runs

    tasks, keys = [], {}
    for name, overrides, subdir in planned_runs(context):
        all_overrides = [*context.overrides, *overrides]
        key = (name, tuple(all_overrides))
        if key in keys.values():
            continue
        folder = context.out_dir / (subdir or name)
        task = RunTask(
            id=str(len(tasks)),
            scenario_yaml=yaml_dump_typed(load_scenario(name, all_overrides)),
            out_dir=str(folder),
            replay=not overrides,  # as context.run: a scenario's own run writes the replay its overview links
        )
        tasks.append(task)
        keys[task.id] = key
    context.say(f"simulating {len(tasks)} runs on {len(client.nthreads())} workers")
    for outcome, task in zip(map_runs(tasks, client=client, skip_finished=False, progress=context.say), tasks):
        if outcome.status == "done":
            context._simulated[keys[task.id]] = pathlib.Path(task.out_dir)


@dataclasses.dataclass(frozen=True)
class Section:
    """A section of the report: its title and the function that yields its pages.

    Attributes:
        title: shown on the title page, in every page title and in the footer.
        pages: `pages(context, number)` yields one Figure per page (`number` is the section's
            number in the report, for page titles).
        summary: one line for the title page's list of sections.
    """

    title: str
    pages: Callable[[ReportContext, int], Iterable[Figure]]
    summary: str = ""


SectionBuilder = Callable[[ReportContext], list[Section]]
SECTIONS: list[SectionBuilder] = []


def register_section_builder(builder: SectionBuilder) -> SectionBuilder:
    """Appends a section builder to the report (usable as a decorator); the order is the report's."""
    SECTIONS.append(builder)
    return builder


# --------------------------------------------------------------------------------------------
# Quantities plotted (computed from a run's log as run.py's metrics are).


def tasks_of_frames(scenario: Scenario) -> list:
    """The servo task of each operational frame (one task entry may serve every frame)."""
    tasks = scenario.servo.tasks
    count = len(scenario.operational_frames)
    return tasks * count if len(tasks) == 1 else list(tasks[:count])


def motion_position_error(log: dict, built: BuiltDiagram) -> np.ndarray:
    """Position error norm in each frame's motion-controlled directions, m (as metrics.json's)."""
    return motion_position_errors(log, built.servo)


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


def joint_labels(plant) -> tuple[list[str], list[str]]:
    """Name and effort unit of each generalized velocity of `plant` (N·m revolute, N prismatic)."""
    n = plant.num_velocities()
    names = [f"v[{i}]" for i in range(n)]
    units = ["N·m"] * n
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        for d in range(joint.num_velocities()):
            i = joint.velocity_start() + d
            names[i] = joint.name() if joint.num_velocities() == 1 else f"{joint.name()}[{d}]"
            if "prismatic" in joint.type_name():
                units[i] = "N"
    return names, units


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


# --------------------------------------------------------------------------------------------
# Pages of one scenario.


def _format_list(values) -> str:
    values = list(values)
    if len(values) > 1 and all(v == values[0] for v in values):
        return f"{values[0]:g}"
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def scenario_settings(scenario: Scenario, built: BuiltDiagram) -> list[str]:
    """The settings a reader of the plots needs, one line each."""
    plant = scenario.plant
    lines = [
        f"duration {scenario.duration:g} s; plant time step {plant.time_step * 1e3:g} ms "
        f"({plant.discrete_contact_approximation or 'default'} contact); logging period "
        f"{scenario.logging.period * 1e3:g} ms",
        f"servo level {scenario.servo.rate:g} Hz; dynamic-parameter level {scenario.estimator.rate:g} Hz "
        f"(singularity bound: effective mass {built.estimator.max_effective_inertia:.3g} kg, rotations scaled by "
        f"L = {built.estimator.characteristic_length:.3g} m); null-space damping "
        f"{scenario.servo.null_space_damping:g} 1/s; torque saturation "
        f"{'on' if scenario.servo.saturate_torques else 'off'}",
        f"robot {scenario.robots[0].name!r}: {pathlib.Path(scenario.robots[0].file).name}, "
        f"{built.controller_plant.num_velocities()} joints"
        + (f", wrist sensor joint {scenario.robots[0].sensor_joint!r}" if scenario.robots[0].sensor_joint else ""),
    ]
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
    return lines


def diagram_drawing(figure: Figure, built: BuiltDiagram, *, rect: tuple[float, float, float, float]) -> str:
    """Draws the Diagram into `rect`: Graphviz when `dot` is on PATH, else matplotlib. Returns a caption."""
    dot = shutil.which("dot")
    reason = "Graphviz (dot) was not available"
    if dot:
        try:
            image = render_graphviz(built.diagram, dot=dot, max_depth=1)
        except RuntimeError as error:
            reason = f"Graphviz failed ({error})"
        else:
            add_image(figure, image, rect=rect)
            return "The Diagram, drawn by Graphviz dot from Diagram.GetGraphvizString(max_depth=1)."
    axes = figure.add_axes(rect)
    structure = diagram_structure(built.diagram)
    draw_block_diagram(axes, structure)
    return (
        f"{reason}: the Diagram is drawn from its connection map with matplotlib "
        f"({len(structure.systems)} systems in topological layers, {len(structure.connections)} connections; "
        "dashed red arrows close a feedback loop)."
    )


def overview_page(run: ScenarioRun, number: int) -> Figure:
    scenario = run.scenario
    figure = new_page(f"{number}  {run.label}", subtitle=scenario.description)
    lines = []
    for line in scenario_settings(scenario, run.built):
        lines.extend(wrap(line, fontsize=SMALL_SIZE + 1))
    lines.append(f"results: {run.out_dir}/ (scenario.yaml, log.npz, metrics.json)")
    bottom = add_text_block(figure, lines, fontsize=SMALL_SIZE + 1)
    if (run.out_dir / "replay.html").is_file():
        # A link relative to the PDF, which lies beside the scenario's folder (`<scenario>/`).
        replay = f"{run.out_dir.name}/replay.html"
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
    caption = diagram_drawing(figure, run.built, rect=rect)
    add_text_block(figure, wrap(caption, fontsize=SMALL_SIZE), top=BODY_BOTTOM + 0.035, fontsize=SMALL_SIZE)
    return figure


def _mark_key_poses(axes, scenario: Scenario) -> None:
    for t in key_pose_times(scenario):
        if t <= scenario.duration:
            axes.axvline(t, color="0.8", linewidth=0.6, zorder=0)


def tracking_page(run: ScenarioRun, number: int) -> Figure:
    """Position error (mm) and rotation error (mrad) against time; operational forces if controlled."""
    scenario, log = run.scenario, run.log
    forces = force_components(log, scenario)
    figure, axes = figure_page(
        f"{number}  {run.label}: tracking" + (" and operational force" if forces else ""),
        nrows=3 if forces else 2,
        sharex=True,
        subtitle="grey lines: key-pose arrival times of the desired motion",
    )
    axes = axes[:, 0]
    t = log["time"]
    position = motion_position_error(log, run.built) * 1e3
    rotation = log["rotation_error"] * 1e3
    servo = run.built.servo
    frames = servo.operational_frames
    for k in range(servo.task_frame_count):
        rows = frames.rows(k)
        label = scenario.object.name if servo.augmented_object else frames.configs[k].frame
        axes[0].plot(t, position[:, k], linewidth=1.0, label=label)
        controlled = "" if np.any(rows < 3) else " (rotation not controlled)"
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
        axes[2].set_title(
            "operational force exerted on the environment: desired vs measured (wrist sensor)", fontsize=BODY_SIZE
        )
    for ax in axes:
        _mark_key_poses(ax, scenario)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=SMALL_SIZE, loc="best")
    axes[-1].set_xlabel("time, s")
    axes[-1].set_xlim(t[0], t[-1])
    return figure


def torque_page(run: ScenarioRun, number: int) -> Figure:
    """Each joint's commanded torque with its ± effort limit."""
    tau = run.log["tau"]
    t = run.log["time"]
    lower, upper = run.built.servo.torque_limits
    names, units = joint_labels(run.built.controller_plant)
    n = tau.shape[1]
    ncols = 2 if n <= 8 else 3
    nrows = math.ceil(n / ncols)
    saturated = run.metrics.get("torque_saturated_fraction", 0.0)
    figure, axes = figure_page(
        f"{number}  {run.label}: joint torques",
        nrows=nrows,
        ncols=ncols,
        sharex=True,
        hspace=0.6,
        subtitle=(
            "commanded generalized force; dashed: the controller model's effort limits; "
            f"samples with a clamped command: {100 * saturated:.3g} %"
            + (
                f"; CHATTER: {100 * run.metrics['torque_sign_flip_fraction']:.3g} % of the servo ticks reverse a "
                "torque step"
                if run.metrics.get("torque_chatter")
                else ""
            )
        ),
    )
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_axis_off()
            continue
        ax.plot(t, tau[:, i], linewidth=1.0, color="C0")
        limit = max(abs(lower[i]), abs(upper[i]))
        if np.isfinite(limit) and limit > 0:
            ax.axhline(upper[i], color="C3", linestyle="--", linewidth=0.8)
            ax.axhline(lower[i], color="C3", linestyle="--", linewidth=0.8)
            ratio = np.max(np.abs(tau[:, i])) / limit
            title = f"{names[i]}: max |tau| = {100 * ratio:.3g} % of the limit ({limit:g} {units[i]})"
        else:
            title = f"{names[i]}: no effort limit"
        ax.set_title(title, fontsize=SMALL_SIZE + 1)
        ax.set_ylabel(f"tau, {units[i]}", fontsize=SMALL_SIZE)
        ax.tick_params(labelsize=SMALL_SIZE)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(t[0], t[-1])
    for ax in axes[-1, :]:
        ax.set_xlabel("time, s", fontsize=SMALL_SIZE)
    return figure


def metrics_page(run: ScenarioRun, number: int) -> Figure:
    return table_page(
        f"{number}  {run.label}: metrics",
        ["metric", "metrics.json value", "SI unit", "readable", "meaning"],
        metric_rows(run.metrics),
        subtitle=f"{run.out_dir / 'metrics.json'}",
        column_widths=[3.2, 2.4, 0.9, 1.1, 4.7],
        monospace_columns=(0, 1),
    )


def scenario_pages(context: ReportContext, number: int, *, name: str) -> Iterable[Figure]:
    """The four pages of one scenario: overview and drawing, tracking, torques, metrics."""
    run = context.run(name)
    yield overview_page(run, number)
    yield tracking_page(run, number)
    yield torque_page(run, number)
    yield metrics_page(run, number)


@register_section_builder
def scenario_sections(context: ReportContext) -> list[Section]:
    """One section per built-in scenario, in builtin order."""
    sections = []
    for name in context.scenario_names:
        description = load_scenario(name).description
        sections.append(Section(title=name, pages=functools.partial(scenario_pages, name=name), summary=description))
    return sections


# --------------------------------------------------------------------------------------------
# Two-level architecture: tracking against the estimator rate.


def rate_study_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    runs = []
    for rate in RATE_STUDY_ESTIMATOR_RATES:
        overrides = [f"servo.rate={RATE_STUDY_SERVO_RATE:g}", f"estimator.rate={rate:g}"]
        runs.append(
            (
                rate,
                context.run(
                    RATE_STUDY_SCENARIO,
                    overrides,
                    subdir=f"two_level/estimator_rate_{rate:g}",
                    label=f"estimator.rate={rate:g}",
                ),
            )
        )
    figure = new_page(
        f"{number}  Two-level architecture: tracking against the dynamic-parameter rate",
        subtitle=f"{RATE_STUDY_SCENARIO} with the servo level at {RATE_STUDY_SERVO_RATE:g} Hz",
    )
    intro = wrap(
        "Fig. 2 of the paper splits the controller into a low-rate dynamic-parameter evaluation level "
        "(here the estimator: Λ, J̄, N_T, p evaluated at the current configuration and held) and a high-rate "
        "servo level that computes the command from the held coefficients. The same large-range free motion is "
        "run with the estimator at each rate below while the servo stays at the rate above; kinematics (J, J̇v) "
        "and the bias term b(q, v) are evaluated at the servo rate in every run. Outputs: "
        f"{context.out_dir / 'two_level'}/estimator_rate_<rate>/."
    )
    top = add_text_block(figure, intro)
    columns = [
        "estimator rate",
        "position_error_rms",
        "position_error_max",
        "rotation_error_max",
        "torque_ratio_max",
        "real_time_factor",
    ]
    rows = []
    for rate, run in runs:
        rows.append([f"{rate:g} Hz"] + [readable_metric(name, run.metrics[name]) for name in RATE_STUDY_METRICS])
    height = 0.045 * (len(rows) + 1)
    add_table(
        figure,
        columns,
        rows,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        fontsize=BODY_SIZE,
    )
    plot_top = top - height - 0.08
    axes = figure.add_axes(
        (MARGIN_LEFT + 0.03, BODY_BOTTOM + 0.04, MARGIN_RIGHT - MARGIN_LEFT - 0.03, plot_top - BODY_BOTTOM - 0.04)
    )
    peaks = []
    for i, (rate, run) in enumerate(runs):
        error = np.max(motion_position_error(run.log, run.built), axis=1) * 1e3
        peaks.append(error.max())
        axes.plot(run.log["time"], error, linewidth=1.0, color=f"C{i}", label=f"estimator {rate:g} Hz")
    positive = [p for p in peaks if p > 0]
    if positive and max(positive) > 20 * min(positive):
        axes.set_yscale("log")
    axes.set_xlabel("time, s")
    axes.set_ylabel("position error, mm")
    axes.set_title("position error norm in the motion directions (worst frame)", fontsize=BODY_SIZE)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=SMALL_SIZE)
    yield figure


@register_section_builder
def rate_study_sections(context: ReportContext) -> list[Section]:
    if not context.rate_study:
        return []
    return [
        Section(
            title="Two-level architecture",
            pages=rate_study_pages,
            summary=f"{RATE_STUDY_SCENARIO}: tracking error against the estimator rate at a "
            f"{RATE_STUDY_SERVO_RATE:g} Hz servo",
        )
    ]


# --------------------------------------------------------------------------------------------
# Redundancy and macro/micro manipulators: Theorem 1 over random samples, dextrous coordination.


def theorem1_statistics(study: dict) -> dict:
    """The numbers the report shows for one Theorem 1 study (SI units; k = 1..m, largest first)."""
    within = within_bounds(study)
    ratios, lower = study["ratios"], study["lower_bounds"]
    directions = []
    for k in range(ratios.shape[1]):
        directions.append(
            {
                "k": k + 1,
                "ratio_min": float(ratios[:, k].min()),
                "ratio_max": float(ratios[:, k].max()),
                "lower_bound_min": float(lower[:, k].min()),
                "within_bounds_share": float(within[:, k].mean()),
                "macro_median": float(np.median(study["eigenvalues_macro"][:, k])),
                "micro_median": float(np.median(study["eigenvalues_micro"][:, k])),
                "combined_median": float(np.median(study["eigenvalues"][:, k])),
            }
        )
    return {
        "samples": int(study["samples"]),
        "rejected": int(study["rejected"]),
        "seed": int(study["seed"]),
        "within_bounds_share": float(within.all(axis=1).mean()),
        "eta_min": float(study["eta"].min()),
        "eta_median": float(np.median(study["eta"])),
        "eta_p95": float(np.percentile(study["eta"], 95)),
        "eta_max": float(study["eta"].max()),
        "eta_bound_median": float(np.median(study["eta_bound"])),
        "eta_bound_p95": float(np.percentile(study["eta_bound"], 95)),
        "directions": directions,
    }


def format_statistic(value: float) -> str:
    """A statistic in the Theorem 1 tables: six significant digits."""
    return f"{value:.6g}"


def format_ratio(value: float) -> str:
    """A ratio or bound near 1 in the Theorem 1 tables: nine significant digits (so 1 − 1e-7 is not 1)."""
    return f"{value:.9g}"


def format_share(share: float) -> str:
    return f"{100 * share:.4g} %"


def theorem1_studies(context: ReportContext) -> dict[str, dict]:
    """Model name -> Theorem 1 study of every built-in macro/micro model; arrays and statistics saved."""
    folder = context.out_dir / REDUNDANCY_DIR
    folder.mkdir(parents=True, exist_ok=True)
    studies, statistics = {}, {}
    for index, (name, spec) in enumerate(MACRO_MICRO_MODELS.items()):
        context.say(f"Theorem 1 study of {name}: {REDUNDANCY_THEOREM1_SAMPLES} samples")
        study = theorem1_study(**spec, samples=REDUNDANCY_THEOREM1_SAMPLES, seed=REDUNDANCY_THEOREM1_SEED + index)
        np.savez_compressed(folder / f"theorem1_{pathlib.Path(spec['model_file']).stem}.npz", **study)
        studies[name] = study
        statistics[name] = theorem1_statistics(study) | {"model_file": spec["model_file"]}
    (folder / "theorem1_statistics.json").write_text(json.dumps(statistics, indent=2) + "\n")
    return studies


def dextrous_scenario_names(context: ReportContext) -> list[str]:
    """The report's scenarios whose resolved scenario has a `dextrous` section."""
    return [name for name in context.scenario_names if load_scenario(name, context.overrides).dextrous is not None]


def position_joint_names(plant) -> list[str]:
    """The name of the joint of each generalized position of `plant`."""
    names = [f"q[{i}]" for i in range(plant.num_positions())]
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        for d in range(joint.num_positions()):
            names[joint.position_start() + d] = joint.name() if joint.num_positions() == 1 else f"{joint.name()}[{d}]"
    return names


def redundancy_intro_page(number: int, dextrous_names: list[str]) -> Figure:
    samples = REDUNDANCY_THEOREM1_SAMPLES
    models = "; ".join(
        f"{name}: {pathlib.Path(spec['model_file']).name}, micro joints {', '.join(spec['micro_joints'])}, "
        f"operational frame {spec['frame']}, rows [{', '.join(spec['directions'])}]"
        for name, spec in MACRO_MICRO_MODELS.items()
    )
    if dextrous_names:
        runs = (
            f"Scenarios of this report with a dextrous section: {', '.join(dextrous_names)}. Each is run as is "
            f"and again with --set {REDUNDANCY_WITHOUT_DEXTROUS}, which removes the null-space torques of eq. "
            "(11)-(13) and leaves plain minimum-kinetic-energy redundancy (the joint motion of J̄, eq. 8; "
            "the servo's own null-space damping of eq. 10 only where the scenario sets servo.null_space_damping)."
        )
    else:
        runs = "None of the scenarios this report covers has a dextrous section, so no runs are compared."
    text = (
        "Theorem 1 (reduced effective inertia). For a macro-manipulator (n_M joints, M) carrying a "
        "micro-manipulator (n_μ ≥ m joints, μ), the pseudo kinetic energy matrix of the combined system, "
        "Λ = (J A⁻¹ Jᵀ)⁻¹, and that of the micro alone with the macro joints locked, Λ_μ = (J_μ A_μμ⁻¹ J_μᵀ)⁻¹, "
        "satisfy 1/(1 + η λ_k(Λ_μ)) ≤ λ_k(Λ)/λ_k(Λ_μ) ≤ 1 for k = 1..m, eigenvalues largest first: in no "
        "direction is the combined system heavier than the micro alone.\n\n"
        "How η is obtained. Inverting A by blocks around the micro block A_μμ gives Λ⁻¹ = Λ_μ⁻¹ + W S⁻¹ Wᵀ, with "
        "S = A_MM − A_Mμ A_μμ⁻¹ A_μM (the Schur complement of A_μμ: the macro's inertia with the micro joints "
        "free) and W = J_M − J_μ A_μμ⁻¹ A_μM. The added term is positive semi-definite, which gives the upper "
        "bound; Weyl's inequality, λ_k(Λ⁻¹) ≤ λ_k(Λ_μ⁻¹) + λ_max(W S⁻¹ Wᵀ), gives the lower bound with "
        "η = λ_max(W S⁻¹ Wᵀ) = λ_max(Λ⁻¹ − Λ_μ⁻¹), the largest inverse inertia the macro adds at the effector. "
        "Since ‖W S⁻¹ Wᵀ‖ ≤ ‖W‖² ‖S⁻¹‖, η ≤ σ_max(W)²/λ_min(S), a bound computable without an eigen-"
        "decomposition: a heavy macro (λ_min(S) large) gives a small η and a lower bound near 1.\n\n"
        f"The study. {samples} configurations per model, uniform within the joint limits (a configuration where "
        f"the micro's Jacobian has σ_min(J_μ) < {MIN_SINGULAR_VALUE:g} is redrawn; σ_min(J) ≥ σ_min(J_μ)), each "
        "with its own mass distribution: every moving body's mass and its rotational inertia about its centre of "
        "mass are scaled by independent factors, log-uniform in [0.5, 2], set as parameters of the controller "
        "model's Context (centres of mass and the motors' reflected inertias nominal). A = CalcMassMatrix, J = "
        "the operational rows of the frame's spatial Jacobian; Λ, Λ_μ and η from "
        "systems.operational_space.reduced_effective_inertia. For the comparison of Fig. 3, the macro alone "
        "(micro joints locked): Λ_M = (J_M A_MM⁻¹ J_Mᵀ)⁻¹. Models: " + models + ".\n\n"
        "Dextrous dynamic coordination (eq. 11-13) treats macro and micro as one redundant system and uses "
        "null-space torques to attract the micro joints toward their mid-range (or a configured centre), so "
        "that they keep a margin to their limits while the effector follows its task unaffected. " + runs
    )
    figure = new_page(
        f"{number}  Redundancy and macro/micro manipulators",
        subtitle="Theorem 1 (reduced effective inertia) and dextrous dynamic coordination",
    )
    add_text_block(figure, wrap(text))
    return figure


def theorem1_page(number: int, name: str, study: dict) -> Figure:
    """Ratios against their bounds (linear and as 1 - ratio on log axes), eta, and Fig. 3's inertias."""
    statistics = theorem1_statistics(study)
    figure, axes = figure_page(
        f"{number}  Theorem 1: {name}",
        nrows=2,
        ncols=2,
        hspace=0.5,
        wspace=0.25,
        subtitle=(
            f"{statistics['samples']} random configurations x mass distributions (seed {statistics['seed']}, "
            f"{statistics['rejected']} near-singular redrawn); rows [{', '.join(study['directions'])}]; within "
            f"bounds: {format_share(statistics['within_bounds_share'])} of the samples"
        ),
    )
    ratios, lower = study["ratios"], study["lower_bounds"]
    m = ratios.shape[1]
    ax = axes[0, 0]
    for k in range(m):
        ax.scatter(lower[:, k], ratios[:, k], s=3, color=f"C{k}", label=f"k = {k + 1}", rasterized=True)
    ax.plot([0, 1], [0, 1], color="k", linewidth=0.8, label="y = x (lower bound)")
    ax.axhline(1.0, color="k", linestyle="--", linewidth=0.8, label="y = 1 (upper bound)")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("lower bound 1/(1 + η λ_k(Λ_μ))")
    ax.set_ylabel("λ_k(Λ) / λ_k(Λ_μ)")
    ax.set_title("eigenvalue ratios against their bounds (between the lines)", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="lower right")

    ax = axes[0, 1]
    gap, bound_gap = 1.0 - ratios, 1.0 - lower
    floor = 1e-12
    for k in range(m):
        ax.scatter(
            np.maximum(bound_gap[:, k], floor),
            np.maximum(gap[:, k], floor),
            s=3,
            color=f"C{k}",
            label=f"k = {k + 1}",
            rasterized=True,
        )
    span = [max(min(bound_gap.min(), gap.min()), floor), 1.0]
    ax.plot(span, span, color="k", linewidth=0.8, label="y = x")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("1 − lower bound = η λ_k(Λ_μ) / (1 + η λ_k(Λ_μ))")
    ax.set_ylabel("1 − λ_k(Λ) / λ_k(Λ_μ)")
    ax.set_title("the same on log axes: 0 ≤ 1 − ratio ≤ 1 − bound (on or below y = x)", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper left")

    ax = axes[1, 0]
    eta, eta_bound = study["eta"], study["eta_bound"]
    bins = np.geomspace(min(eta.min(), eta_bound.min()), max(eta.max(), eta_bound.max()), 50)
    ax.hist(eta, bins=bins, color="C0", alpha=0.8, label="η = λ_max(W S⁻¹ Wᵀ)")
    ax.hist(eta_bound, bins=bins, histtype="step", color="C3", label="its bound σ_max(W)² / λ_min(S)")
    ax.axvline(
        statistics["eta_median"],
        color="k",
        linewidth=0.8,
        label=f"median η {format_statistic(statistics['eta_median'])}",
    )
    ax.axvline(
        statistics["eta_p95"],
        color="k",
        linestyle="--",
        linewidth=0.8,
        label=f"95th percentile {format_statistic(statistics['eta_p95'])}",
    )
    ax.set_xscale("log")
    ax.set_ylim(0, 1.6 * ax.get_ylim()[1])  # room for the legend
    ax.set_xlabel("η, 1/kg (1/(kg·m²) in rotation)")
    ax.set_ylabel("samples")
    ax.set_title("distribution of η", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper left")

    ax = axes[1, 1]
    kinds = [
        ("macro alone", "eigenvalues_macro", "C7"),
        ("micro alone", "eigenvalues_micro", "C1"),
        ("combined", "eigenvalues", "C0"),
    ]
    for j, (label, key, color) in enumerate(kinds):
        positions = np.arange(m) * (len(kinds) + 1) + j
        parts = ax.boxplot(
            [study[key][:, k] for k in range(m)],
            positions=positions,
            widths=0.8,
            whis=(5, 95),
            showfliers=False,
            patch_artist=True,
        )
        for box in parts["boxes"]:
            box.set_facecolor(color)
            box.set_alpha(0.7)
        ax.plot([], [], color=color, linewidth=6, alpha=0.7, label=label)
    ax.set_xticks(np.arange(m) * (len(kinds) + 1) + 1, [f"k = {k + 1}" for k in range(m)])
    ax.set_yscale("log")
    ax.set_ylabel("λ_k, kg (kg·m² in rotation)")
    ax.set_title("effective inertia (Fig. 3): box 25-75 %, whiskers 5-95 %", fontsize=BODY_SIZE)
    ax.legend(fontsize=SMALL_SIZE, loc="upper right")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=SMALL_SIZE)
    return figure


THEOREM1_SUMMARY_COLUMNS = [
    "model",
    "samples",
    "redrawn",
    "within bounds",
    "η median",
    "η 95th pct",
    "η max",
    "η bound median",
    "η bound 95th pct",
]
THEOREM1_DIRECTION_COLUMNS = [
    "model, k",
    "min ratio",
    "max ratio",
    "min bound",
    "within bounds",
    "macro λ_k(Λ_M)",
    "micro λ_k(Λ_μ)",
    "combined λ_k(Λ)",
]


def theorem1_summary_row(name: str, statistics: dict) -> list[str]:
    return [
        name,
        str(statistics["samples"]),
        str(statistics["rejected"]),
        format_share(statistics["within_bounds_share"]),
    ] + [
        format_statistic(statistics[key])
        for key in ("eta_median", "eta_p95", "eta_max", "eta_bound_median", "eta_bound_p95")
    ]


def theorem1_direction_row(name: str, direction: dict) -> list[str]:
    return [
        f"{name}, k = {direction['k']}",
        format_ratio(direction["ratio_min"]),
        format_ratio(direction["ratio_max"]),
        format_ratio(direction["lower_bound_min"]),
        format_share(direction["within_bounds_share"]),
    ] + [format_statistic(direction[key]) for key in ("macro_median", "micro_median", "combined_median")]


def theorem1_table_page(number: int, studies: dict[str, dict], out_dir: pathlib.Path) -> Figure:
    statistics = {name: theorem1_statistics(study) for name, study in studies.items()}
    figure = new_page(
        f"{number}  Theorem 1: statistics",
        subtitle=f"{out_dir / REDUNDANCY_DIR}/theorem1_statistics.json, theorem1_<model>.npz",
    )
    top = add_text_block(
        figure,
        wrap(
            "η = λ_max(W S⁻¹ Wᵀ) and its bound σ_max(W)²/λ_min(S) over the samples, 1/kg (1/(kg·m²) in rotation); "
            "redrawn: configurations rejected as near-singular (σ_min(J_μ) < "
            f"{MIN_SINGULAR_VALUE:g}); within bounds: the share of samples with (1 − {WITHIN_BOUNDS_RTOL:g})/"
            f"(1 + η λ_k(Λ_μ)) ≤ λ_k(Λ)/λ_k(Λ_μ) ≤ 1 + {WITHIN_BOUNDS_RTOL:g} for every k (a rounding tolerance, "
            "the eigenvalues taken from Λ⁻¹ and Λ_μ⁻¹ directly; Theorem 1 demands 100 %)."
        ),
    )
    rows = [theorem1_summary_row(name, s) for name, s in statistics.items()]
    height = 0.045 * (len(rows) + 1)
    add_table(
        figure,
        THEOREM1_SUMMARY_COLUMNS,
        rows,
        fontsize=SMALL_SIZE + 1,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[1.5, 0.8, 0.8, 1.1, 1.0, 1.0, 1.0, 1.25, 1.35],
    )
    top = top - height - 0.05
    top = add_text_block(
        figure,
        wrap(
            "Per eigenvalue k (largest first): the smallest and largest ratio λ_k(Λ)/λ_k(Λ_μ) and the smallest lower "
            "bound 1/(1 + η λ_k(Λ_μ)) over the samples, and the medians over the samples of the effective inertia λ_k "
            "of the macro alone (micro joints locked, Λ_M), the micro alone (macro joints locked, Λ_μ) and the "
            "combined system (Λ), kg. The planar model's "
            "rows [wz, vx, vy] mix kg·m² (rotation) and kg: its smallest eigenvalue is mostly rotational. There (k = 3) "
            "the lower bound is nearly attained (the points on y = x of the log plot): the micro's lightest direction "
            "and the direction of the macro's largest inverse inertia W S⁻¹ Wᵀ are both close to the rotation wz, "
            "and Weyl's inequality is an equality when the two top eigenvectors coincide."
        ),
        top=top,
    )
    rows = [theorem1_direction_row(name, d) for name, s in statistics.items() for d in s["directions"]]
    height = 0.04 * (len(rows) + 1)
    add_table(
        figure,
        THEOREM1_DIRECTION_COLUMNS,
        rows,
        fontsize=SMALL_SIZE + 1,
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[1.9, 1.0, 1.0, 1.15, 1.05, 1.4, 1.4, 1.3],
    )
    return figure


def dextrous_pair(context: ReportContext, name: str) -> tuple[ScenarioRun, ScenarioRun]:
    """The scenario as is (shared with its own section) and with dextrous=null."""
    with_dextrous = context.run(name)
    without = context.run(
        name,
        [REDUNDANCY_WITHOUT_DEXTROUS],
        subdir=f"{REDUNDANCY_DIR}/{name}_dextrous_null",
        label=f"{name}, {REDUNDANCY_WITHOUT_DEXTROUS}",
    )
    return with_dextrous, without


def dextrous_comparison_metrics(with_dextrous: ScenarioRun, without: ScenarioRun) -> tuple[dict, dict]:
    """The REDUNDANCY_METRICS of both runs: metrics.json's, and for the run without a DextrousNullSpace
    the dextrous joint metrics measured over the dextrous run's joints and centre."""
    plant = with_dextrous.built.controller_plant
    joints = with_dextrous.built.dextrous.joint_indices
    lower, upper = plant.GetPositionLowerLimits()[joints], plant.GetPositionUpperLimits()[joints]
    measured = dextrous_joint_metrics(
        without.log, joints=joints, center=with_dextrous.built.dextrous.center, lower=lower, upper=upper
    )
    first = {key: with_dextrous.metrics[key] for key in REDUNDANCY_METRICS if key in with_dextrous.metrics}
    second = {
        key: without.metrics.get(key, measured.get(key))
        for key in REDUNDANCY_METRICS
        if key in without.metrics or key in measured
    }
    return first, second


def dextrous_joints_page(number: int, with_dextrous: ScenarioRun, without: ScenarioRun) -> Figure:
    dextrous = with_dextrous.built.dextrous
    plant = with_dextrous.built.controller_plant
    joints, center = dextrous.joint_indices, dextrous.center
    names = position_joint_names(plant)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    count = len(joints)
    ncols = 1 if count == 1 else 2 if count <= 4 else 3
    nrows = math.ceil(count / ncols)
    figure, axes = figure_page(
        f"{number}  {with_dextrous.scenario.name}: dextrous joints with and without eq. (11)-(13)",
        nrows=nrows,
        ncols=ncols,
        sharex=True,
        hspace=0.6,
        subtitle=(
            f"k_d {with_dextrous.scenario.dextrous.k_d:g}; dashed red: position limits; dotted black: the "
            "potential's centre c_i; grey: mid-range (when it differs from c_i)"
        ),
    )
    for i, ax in enumerate(axes.flat):
        if i >= count:
            ax.set_axis_off()
            continue
        j = joints[i]
        for run, color, label in ((with_dextrous, "C0", "dextrous"), (without, "C1", REDUNDANCY_WITHOUT_DEXTROUS)):
            ax.plot(run.log["time"], run.log["q"][:, j], color=color, linewidth=1.0, label=label)
        for limit in (lower[j], upper[j]):
            if np.isfinite(limit):
                ax.axhline(limit, color="C3", linestyle="--", linewidth=0.8)
        ax.axhline(center[i], color="k", linestyle=":", linewidth=1.0)
        middle = 0.5 * (lower[j] + upper[j])
        if np.isfinite(middle) and abs(middle - center[i]) > 1e-12:
            ax.axhline(middle, color="0.6", linestyle=":", linewidth=1.0)
        ax.set_title(
            f"{names[j]}: limits [{lower[j]:.4g}, {upper[j]:.4g}], centre {center[i]:.4g}", fontsize=SMALL_SIZE + 1
        )
        ax.set_ylabel("q", fontsize=SMALL_SIZE)
        ax.tick_params(labelsize=SMALL_SIZE)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(with_dextrous.log["time"][0], with_dextrous.log["time"][-1])
        if i == 0:
            ax.legend(fontsize=SMALL_SIZE, loc="best")
    for ax in axes[-1, :]:
        ax.set_xlabel("time, s", fontsize=SMALL_SIZE)
    return figure


REDUNDANCY_COLUMNS = [
    "metric",
    "dextrous: value",
    "readable",
    f"{REDUNDANCY_WITHOUT_DEXTROUS}: value",
    "readable",
    "meaning",
]


def dextrous_metric_rows(first: dict, second: dict) -> list[list[str]]:
    rows = []
    for key in REDUNDANCY_METRICS:
        if key not in first and key not in second:
            continue  # e.g. rotation_error_max where no rotation is controlled
        a, b = first.get(key), second.get(key)
        rows.append(
            [
                key,
                format_metric(a),
                readable_metric(key, a),
                format_metric(b),
                readable_metric(key, b),
                METRIC_UNITS[key][3],
            ]
        )
    return rows


def dextrous_error_page(number: int, with_dextrous: ScenarioRun, without: ScenarioRun) -> Figure:
    name = with_dextrous.scenario.name
    figure = new_page(
        f"{number}  {name}: effector error and metrics with and without eq. (11)-(13)",
        subtitle=f"{with_dextrous.out_dir}/ and {without.out_dir}/",
    )
    width = (MARGIN_RIGHT - MARGIN_LEFT - 0.08) / 2
    axes = [figure.add_axes((MARGIN_LEFT + 0.03 + i * (width + 0.06), 0.47, width, 0.36)) for i in range(2)]
    frames = with_dextrous.built.servo.operational_frames
    rotation_controlled = any(np.any(frames.rows(k) < 3) for k in range(frames.num_frames))
    peaks = ([], [])
    for run, color, label in ((with_dextrous, "C0", "dextrous"), (without, "C1", REDUNDANCY_WITHOUT_DEXTROUS)):
        t = run.log["time"]
        errors = (
            np.max(motion_position_error(run.log, run.built), axis=1) * 1e3,
            np.max(run.log["rotation_error"], axis=1) * 1e3,
        )
        for ax, error, peak in zip(axes, errors, peaks):
            ax.plot(t, error, color=color, linewidth=1.0, label=label)
            peak.append(float(error.max()))
    for ax, peak in zip(axes, peaks):
        if min(peak) > 0 and max(peak) > 20 * min(peak):
            ax.set_yscale("log")  # errors orders of magnitude apart: both visible
    axes[0].set_ylabel("position error, mm")
    axes[0].set_title("position error norm in the motion directions", fontsize=BODY_SIZE)
    axes[1].set_ylabel("rotation error, mrad")
    axes[1].set_title(
        "orientation error angle |log(R_d R^T)|" + ("" if rotation_controlled else " (rotation not controlled)"),
        fontsize=BODY_SIZE,
    )
    for ax in axes:
        _mark_key_poses(ax, with_dextrous.scenario)
        ax.set_xlabel("time, s")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=SMALL_SIZE, loc="best")
        ax.set_xlim(with_dextrous.log["time"][0], with_dextrous.log["time"][-1])
    first, second = dextrous_comparison_metrics(with_dextrous, without)
    rows = dextrous_metric_rows(first, second)
    height = 0.04 * (len(rows) + 1)
    add_table(
        figure,
        REDUNDANCY_COLUMNS,
        rows,
        fontsize=SMALL_SIZE,
        monospace_columns=(0, 1, 3),
        rect=(MARGIN_LEFT, 0.36 - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[2.1, 1.7, 0.9, 1.7, 0.9, 3.2],
    )
    add_text_block(
        figure,
        wrap(
            "Values as metrics.json stores them (SI units). Without a DextrousNullSpace the run's metrics.json has no "
            "dextrous_* metrics: they are measured here from its log over the dextrous run's joints and centre, with "
            "the formula of diagrams/run.py."
            + (
                ""
                if rotation_controlled
                else " The operational frames do not control rotation: "
                "there is no rotation_error_max, and the plotted angle is not a "
                "tracking error."
            ),
            fontsize=SMALL_SIZE,
        ),
        top=0.36 - height - 0.02,
        fontsize=SMALL_SIZE,
    )
    return figure


def redundancy_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    names = dextrous_scenario_names(context)
    yield redundancy_intro_page(number, names)
    studies = theorem1_studies(context)
    for name, study in studies.items():
        yield theorem1_page(number, name, study)
    yield theorem1_table_page(number, studies, context.out_dir)
    for name in names:
        with_dextrous, without = dextrous_pair(context, name)
        yield dextrous_joints_page(number, with_dextrous, without)
        yield dextrous_error_page(number, with_dextrous, without)


@register_section_builder
def redundancy_sections(context: ReportContext) -> list[Section]:
    if not context.redundancy_study:
        return []
    return [
        Section(
            title="Redundancy and macro/micro manipulators",
            pages=redundancy_pages,
            summary=f"Theorem 1 over {REDUNDANCY_THEOREM1_SAMPLES} random configurations and mass distributions of "
            "each macro/micro model; dextrous coordination (eq. 11-13) on and off",
        )
    ]


# --------------------------------------------------------------------------------------------
# Several arms on one object: Theorem 2's augmented object and the allocation of F⊕.

HELD_OBJECT_TITLE = "Several arms on one object"
# Measured internal wrenches are compared with the commanded ones from this time on: the welds
# start unloaded and the first command loads them within a few milliseconds.
HELD_OBJECT_SETTLE_TIME = 0.01  # s
HELD_OBJECT_COLUMNS = [
    "allocation",
    "mean effort",
    "max effort",
    "ticks over a limit",
    "ticks outside the band",
    "ticks with either",
    "share of ticks",
]


def held_object_scenario_names(context: ReportContext) -> list[str]:
    """The report's scenarios whose resolved scenario holds an object."""
    return [name for name in context.scenario_names if load_scenario(name, context.overrides).object is not None]


def held_object_intro_page(number: int, names: list[str], skipped: list[str]) -> Figure:
    covered = ", ".join(names) if names else "none"
    text = (
        "Theorem 2 (augmented object). N effectors rigidly hold one object whose operational point is O. Seen at "
        "O, the object and the effectors move as one augmented object whose kinetic energy matrix is the sum of the "
        "object's and the effectors' own, Λ⊕ = Λ_L + Σ Λ_i, and likewise μ⊕ and p⊕ (eq. 14). The servo computes "
        "F⊕ = Λ⊕ F* + μ⊕ + p⊕ = Σ a_i + F_L, where a_i = Λ_i (F* − J̇_i v) + J̄_iᵀ b + p_i is what effector i "
        "spends on its own motion and F_L what the object needs. Any split Σ F_i = F⊕ moves the object alike; "
        'the paper chooses it "based on the minimization of the total joint actuator efforts".\n\n'
        "The allocation. The AugmentedObjectAllocator (systems/allocator.py) solves, every servo tick, "
        "minimize ‖Γ‖²_W, the effort of the torques the joints receive, Γ = Σ_i J_iᵀ F_i + Γ_N (a joint that "
        "several effectors share counted once; Γ_N the null-space torques of eq. 9, 10, 13), W = diag(1/τ_limit²) "
        "(so that 1 is one joint at its effort limit), subject to Σ F_i = F⊕, every joint's effort limit, and "
        "s − δ ≤ E (F − a) ≤ s + δ: E maps the wrenches the effectors apply to the object, F_i − a_i, to its "
        "internal wrenches (per consecutive grasp pair, the squeeze ½ (f_i − f_j)·e along the grasp line e, in "
        "N, and for spatial grasps the twist about it, in N·m), held within the band s ± δ of the scenario's "
        "allocator section. A QP (OSQP, warm-started).\n\n"
        "The pages. For each scenario: the object's pose error (its point O through the first grasp); each arm's "
        "|τ|/τ_limit per joint; the internal wrenches, commanded (the allocator's E (F − a), logged) and measured "
        "(E W with W the wrench each tool applies to the object at O, from its wrist sensor's weld reaction, "
        "logged as grasp_wrenches), against the band. Then three splits of the same F⊕ on the same logged "
        "states, all with J and E from the allocator's CalcKinematics and the effort of "
        "systems/force_allocation.py: the QP's (logged), the naive equal split F_i = F⊕/N, and the closed-form "
        "weighted pseudo-inverse F_i = H_i⁻¹ (Σ H_j⁻¹)⁻¹ F⊕, H_i = J_i W J_iᵀ, the minimum effort without any "
        "inequality (so never above the QP's): their effort along the run, the ticks on which the equal split or "
        "the closed form would leave an effort limit or the internal band, and a table. Then the QP's solve time "
        "on the logged ticks against the closed form's, and the run's metrics.\n\n"
        f"Scenarios of this report with a held object: {covered}."
        + (f" Left out (no allocator in the resolved scenario): {', '.join(skipped)}." if skipped else "")
    )
    figure = new_page(
        f"{number}  {HELD_OBJECT_TITLE}",
        subtitle="Theorem 2 (augmented object, eq. 14) and the minimum-effort split of F⊕",
    )
    add_text_block(figure, wrap(text))
    return figure


def _internal_unit(label: str) -> str:
    return "N·m" if label.startswith("twist") else "N"


def held_object_motion_page(number: int, run: ScenarioRun, comparison: dict, measured) -> Figure:
    """Object pose error (mm, mrad) and the internal wrenches, commanded and measured, in their band."""
    log, built = run.log, run.built
    labels, bounds = comparison["labels"], comparison["bounds"]
    k = len(labels)
    ncols = max(2, k)
    figure, axes = figure_page(
        f"{number}  {run.label}: object pose and internal wrenches",
        nrows=2,
        ncols=ncols,
        hspace=0.45,
        top=BODY_TOP - 0.03,
        subtitle="top: the object's point O through the first grasp; bottom: internal wrenches of what the "
        "effectors apply to the object; grey band: s ± δ, dashed: s",
    )
    t = log["time"]
    position = np.max(motion_position_error(log, built), axis=1) * 1e3
    rotation = rotation_errors(log, built.servo)
    axes[0, 0].plot(t, position, linewidth=1.0, color="C0")
    axes[0, 0].set_ylabel("position error, mm")
    axes[0, 0].set_title(f"position error norm (max {position.max():.4g} mm)", fontsize=BODY_SIZE)
    if rotation is not None:
        rotation = np.max(rotation, axis=1) * 1e3
        axes[0, 1].plot(t, rotation, linewidth=1.0, color="C1")
        axes[0, 1].set_title(
            f"rotation error in the controlled directions (max {rotation.max():.4g} mrad)", fontsize=BODY_SIZE
        )
    else:
        axes[0, 1].set_title("no rotation controlled", fontsize=BODY_SIZE)
    axes[0, 1].set_ylabel("rotation error, mrad")
    for ax in axes[0, 2:]:
        ax.set_axis_off()
    for j in range(ncols):
        ax = axes[1, j]
        if j >= k:
            ax.set_axis_off()
            continue
        label, unit = labels[j], _internal_unit(labels[j])
        if bounds is not None:
            low, high = bounds[0][j], bounds[1][j]
            ax.axhspan(low, high, color="0.85", zorder=0, label=f"band [{low:g}, {high:g}] {unit}")
            ax.axhline(0.5 * (low + high), color="k", linestyle="--", linewidth=0.8)
        ax.plot(t, log["internal_wrench"][:, j], color="C0", linewidth=1.2, label="commanded E (F − a)")
        if measured is not None:
            ax.plot(t, measured[:, j], color="C3", linewidth=0.8, label="measured (wrist sensors)")
            settled = t >= HELD_OBJECT_SETTLE_TIME
            if settled.any():
                gap = np.abs(measured[settled, j] - log["internal_wrench"][settled, j]).max()
                label += f"; |measured − commanded| ≤ {gap:.3g} {unit} after {1e3 * HELD_OBJECT_SETTLE_TIME:g} ms"
        ax.set_title(label, fontsize=SMALL_SIZE + 1)
        ax.set_ylabel(f"{unit}")
        ax.legend(fontsize=SMALL_SIZE, loc="best")
    for ax in axes.flat:
        if ax.axison:
            _mark_key_poses(ax, run.scenario)
            ax.grid(True, alpha=0.3)
            ax.set_xlim(t[0], t[-1])
            ax.set_xlabel("time, s")
            ax.tick_params(labelsize=SMALL_SIZE)
    return figure


def effector_names(scenario: Scenario) -> list[str]:
    """Each grasp's robot (and its frame where one robot holds several grasps), in the allocator's
    effector order."""
    grasps = scenario.object.grasps
    robots = [grasp.robot for grasp in grasps]
    return [robot if robots.count(robot) == 1 else f"{robot} {grasp.frame}" for robot, grasp in zip(robots, grasps)]


def held_object_torque_page(number: int, run: ScenarioRun) -> Figure:
    """|τ|/τ_limit of every joint, one panel per arm."""
    allocator, log = run.built.allocator, run.log
    chains = allocator.effector_joints
    lower, upper = allocator.torque_limits
    limit = np.maximum(np.abs(lower), np.abs(upper))
    names, _ = joint_labels(run.built.controller_plant)
    figure, axes = figure_page(
        f"{number}  {run.label}: joint torques against their effort limits",
        nrows=len(chains),
        sharex=True,
        hspace=0.5,
        subtitle="|τ_j| / τ_limit,j of the applied torque, per joint of each effector's chain (a joint "
        "two effectors share appears in both); dashed red: the limit (1)",
    )
    t = log["time"]
    for ax, joints, arm in zip(axes[:, 0], chains, effector_names(run.scenario)):
        ratios = np.abs(log["tau"][:, joints]) / limit[joints]
        for column, j in enumerate(joints):
            ax.plot(t, ratios[:, column], linewidth=1.0, label=f"{names[j]} ({limit[j]:g})")
        peak = np.unravel_index(np.argmax(ratios), ratios.shape)
        ax.axhline(1.0, color="C3", linestyle="--", linewidth=0.8)
        ax.set_ylim(0, max(1.05, 1.05 * ratios.max()))
        ax.set_title(
            f"effector {arm!r}: max |τ|/τ_limit = {100 * ratios.max():.3g} % ({names[joints[peak[1]]]} "
            f"at {t[peak[0]]:.3g} s)",
            fontsize=BODY_SIZE,
        )
        ax.set_ylabel("|τ| / τ_limit")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=SMALL_SIZE - 1, loc="upper right", ncols=min(len(joints), 6))
        ax.set_xlim(t[0], t[-1])
        _mark_key_poses(ax, run.scenario)
    axes[-1, 0].set_xlabel("time, s")
    return figure


def format_effort(value: float) -> str:
    """An effort in the held-object table: six significant digits."""
    return f"{value:.6g}"


def held_object_effort_rows(statistics: dict) -> list[list[str]]:
    rows = []
    for key, label in ALLOCATION_TABLE_LABELS.items():
        s = statistics[key]
        internal = "n/a" if s["internal_violation_ticks"] is None else str(s["internal_violation_ticks"])
        rows.append(
            [
                label,
                format_effort(s["effort_mean"]),
                format_effort(s["effort_max"]),
                str(s["torque_violation_ticks"]),
                internal,
                str(s["any_violation_ticks"]),
                f"{100 * s['any_violation_ticks'] / s['ticks']:.4g} % of {s['ticks']}",
            ]
        )
    return rows


# The table's row labels (ASCII, as the PDF's text is searched by the tests).
ALLOCATION_TABLE_LABELS = {"qp": "QP (logged)", "equal": "equal split", "closed": "closed form"}


def held_object_effort_page(number: int, run: ScenarioRun, comparison: dict) -> Figure:
    statistics = allocation_statistics(comparison)
    figure = new_page(
        f"{number}  {run.label}: effort of three allocations of the same F⊕",
        subtitle="‖Γ‖²_W = Σ (Γ/τ_limit)², Γ = Σ_i J_iᵀ F_i + Γ_N, on the logged states and F⊕ "
        "(1: one joint at its limit)",
    )
    left = MARGIN_LEFT + 0.1
    width = MARGIN_RIGHT - left
    ax = figure.add_axes((left, 0.59, width, 0.27))
    strip = figure.add_axes((left, 0.44, width, 0.10), sharex=ax)
    t = comparison["time"]
    colors = {"qp": "C0", "equal": "C1", "closed": "C2"}
    for key, label in ALLOCATIONS.items():
        ax.plot(t, comparison["effort"][key], color=colors[key], linewidth=1.0, label=label)
    efforts = np.concatenate(list(comparison["effort"].values()))
    positive = efforts[efforts > 0]
    if positive.size and positive.max() > 20 * positive.min():
        ax.set_yscale("log")
        # Near rest F⊕ may vanish, and with it the effort of the splits proportional to it: keep
        # three decades below the largest value in view.
        ax.set_ylim(bottom=max(positive.min(), 1e-3 * positive.max()) / 1.5, top=1.5 * positive.max())
    ax.set_ylabel("effort")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=SMALL_SIZE, loc="best")
    ax.tick_params(labelbottom=False, labelsize=SMALL_SIZE)
    # Ticks where a split would leave an effort limit or the internal band.
    rows, names = [], []
    for key in ("equal", "closed", "qp"):
        rows.append(t[comparison["torque_violation"][key]])
        names.append(f"{ALLOCATION_TABLE_LABELS[key]}: effort limit")
        if comparison["internal_violation"] is not None:
            rows.append(t[comparison["internal_violation"][key]])
            names.append(f"{ALLOCATION_TABLE_LABELS[key]}: internal band")
    strip.eventplot(rows, colors="C3", linelengths=0.8, linewidths=0.6)
    strip.set_yticks(range(len(names)), names, fontsize=SMALL_SIZE - 1)
    strip.set_ylim(-0.6, len(names) - 0.4)
    strip.invert_yaxis()
    strip.set_xlim(t[0], t[-1])
    strip.set_xlabel("time, s", fontsize=SMALL_SIZE)
    strip.tick_params(labelsize=SMALL_SIZE)
    strip.set_title("ticks outside a bound (red)", fontsize=SMALL_SIZE, loc="left")
    rows = held_object_effort_rows(statistics)
    height = 0.035 * (len(rows) + 1)
    top = 0.35
    add_table(
        figure,
        HELD_OBJECT_COLUMNS,
        rows,
        fontsize=SMALL_SIZE,
        monospace_columns=(1, 2, 3, 4, 5),
        rect=(MARGIN_LEFT, top - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[1.4, 1.1, 1.1, 1.5, 1.5, 1.1, 1.3],
    )
    bounds = comparison["bounds"]
    band = (
        "no internal bounds"
        if bounds is None
        else "internal band "
        + ", ".join(
            f"{label} [{low:g}, {high:g}] {_internal_unit(label)}"
            for label, low, high in zip(comparison["labels"], bounds[0], bounds[1])
        )
    )
    qp, equal = statistics["qp"], statistics["equal"]
    add_text_block(
        figure,
        wrap(
            f"Every logged tick ({len(t)}, every {run.scenario.logging.period * 1e3:g} ms). A tick counts as outside a "
            f"bound when a joint torque Σ_i J_iᵀ F_i exceeds its effort limit, or an internal component of E (F − a) "
            f"leaves the band, by more than {BOUND_TOLERANCE:g} (N·m or N, OSQP's tolerance with a margin); {band}. "
            "The closed form is the minimum of the effort under Σ F_i = F⊕ alone, so its effort is never above the "
            "QP's: the QP pays the difference to hold the internal wrenches in their band. The equal split ignores "
            "that each arm must carry its own dynamics a_i (its gravity included), which F⊕ contains, and leaves the "
            f"internal wrenches to chance: here its mean effort is {equal['effort_mean'] / qp['effort_mean']:.3g} "
            f"times the QP's, and {100 * equal['any_violation_ticks'] / equal['ticks']:.3g} % of its ticks leave a "
            "bound.",
            line_width(SMALL_SIZE) - 10,
            fontsize=SMALL_SIZE,
        ),
        top=top - height - 0.02,
        fontsize=SMALL_SIZE,
    )
    return figure


def held_object_solve_time_page(number: int, run: ScenarioRun, timing: dict) -> Figure:
    qp, closed = timing["qp_us"], timing["closed_us"]
    figure = new_page(
        f"{number}  {run.label}: the allocator's solve time",
        subtitle=f"wall times of this machine ({machine()}), for information",
    )
    ax = figure.add_axes((MARGIN_LEFT + 0.03, 0.36, MARGIN_RIGHT - MARGIN_LEFT - 0.03, 0.48))
    values = np.concatenate([qp, closed])
    bins = np.geomspace(max(values.min(), 1e-3), values.max(), 60)
    for data, color, label in (
        (qp, "C0", "QP (MinimumEffortQP.solve, warm)"),
        (closed, "C2", "closed form (minimum_effort_wrenches)"),
    ):
        ax.hist(data, bins=bins, color=color, alpha=0.7, label=f"{label}: median {np.median(data):.3g} µs")
        ax.axvline(np.median(data), color=color, linewidth=1.0)
    ax.set_xscale("log")
    ax.set_xlabel("wall time per call, µs")
    ax.set_ylabel("ticks")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=SMALL_SIZE)
    statuses = ", ".join(f"{name} {count}" for name, count in timing["statuses"].items())
    text = (
        f"The allocator's QP (a MinimumEffortQP set up as the allocator's: weights, limits, internal band, the "
        f"scenario's solver settings) solved again on {len(qp)} logged ticks in order, warm from the previous one "
        f"(one logging period, {run.scenario.logging.period * 1e3:g} ms, apart; in the run the allocator is warm "
        f"from the previous servo tick; an untimed first solve sets OSQP up), and the closed form on the same "
        f"ticks; the two calls alternate which goes first, the garbage collector is off, J and E are computed "
        f"beforehand. Median QP / closed form: "
        f"{timing['median_ratio']:.3g}. QP: p90 {np.percentile(qp, 90):.3g} µs, max {qp.max():.3g} µs; closed "
        f"form: p90 {np.percentile(closed, 90):.3g} µs, max {closed.max():.3g} µs. Outcomes: {statuses}. The "
        f"re-solved splits match the logged ones to {timing['max_relative_difference']:.2g} (relative). These are "
        "wall times of one run on this machine, for information only (the machine may be shared: the few longest "
        "ticks differ from run to run): benchmarks/bench_allocator.py measures the "
        "ratio interleaved over rounds, and benchmarks/bench_dual_arm.py the whole run against Drake's C++ "
        "controllers."
    )
    add_text_block(figure, wrap(text, fontsize=SMALL_SIZE + 1), top=0.28, fontsize=SMALL_SIZE + 1)
    return figure


def held_object_numbers(run: ScenarioRun, measured) -> list[list[str]]:
    """Rows of the held-object table: allocation outcomes and internal wrench ranges."""
    log, allocator = run.log, run.built.allocator
    status = log["allocation_status"]
    rows = [
        [
            "allocation_status",
            f"exact {int(np.sum(status == 0))}, softened {int(np.sum(status == 1))}, "
            f"internal band softened too {int(np.sum(status == 3))}, "
            f"held {int(np.sum(status == 2))} of {status.size} samples",
        ]
    ]
    bounds = allocator.internal_bounds
    settled = log["time"] >= HELD_OBJECT_SETTLE_TIME
    for j, label in enumerate(allocator.internal_labels):
        unit = _internal_unit(label)
        commanded = log["internal_wrench"][:, j]
        line = f"commanded [{commanded.min():.6g}, {commanded.max():.6g}] {unit}"
        if bounds is not None:
            line += f" (band [{bounds[0][j]:g}, {bounds[1][j]:g}])"
        if measured is not None and settled.any():
            m = measured[settled, j]
            line += (
                f"; measured from {1e3 * HELD_OBJECT_SETTLE_TIME:g} ms [{m.min():.6g}, {m.max():.6g}] {unit}, "
                f"max |measured - commanded| {np.abs(m - commanded[settled]).max():.3g} {unit}"
            )
        rows.append([label, line])
    return rows


def held_object_metrics_page(number: int, run: ScenarioRun, measured) -> Figure:
    figure = new_page(f"{number}  {run.label}: metrics", subtitle=f"{run.out_dir / 'metrics.json'}")
    rows = metric_rows(run.metrics)
    height = 0.032 * (len(rows) + 1)
    top = BODY_TOP
    add_table(
        figure,
        ["metric", "metrics.json value", "SI unit", "readable", "meaning"],
        rows,
        fontsize=SMALL_SIZE,
        rect=(MARGIN_LEFT, top - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[3.2, 2.4, 0.9, 1.1, 4.7],
        monospace_columns=(0, 1),
    )
    numbers = held_object_numbers(run, measured)
    top = top - height - 0.05
    second = 0.04 * (len(numbers) + 1)
    add_table(
        figure,
        ["held object", "from log.npz"],
        numbers,
        fontsize=SMALL_SIZE,
        rect=(MARGIN_LEFT, top - second, MARGIN_RIGHT - MARGIN_LEFT, second),
        column_widths=[1.6, 10.7],
    )
    return figure


def held_object_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    names = held_object_scenario_names(context)
    runs = [(name, context.run(name)) for name in names]
    covered = [name for name, run in runs if run.built.allocator is not None]
    skipped = [name for name, run in runs if run.built.allocator is None]
    yield held_object_intro_page(number, covered, skipped)
    for name, run in runs:
        if run.built.allocator is None:
            continue
        context.say(f"held object {name}: allocations on {len(run.log['time'])} logged ticks")
        comparison = compare_allocations(run.log, run.built.allocator)
        measured = measured_internal_wrenches(run.log, run.built.allocator)
        yield held_object_motion_page(number, run, comparison, measured)
        yield held_object_torque_page(number, run)
        yield held_object_effort_page(number, run, comparison)
        yield held_object_solve_time_page(
            number, run, solve_times(run.log, run.built.allocator, run.scenario.allocator)
        )
        yield held_object_metrics_page(number, run, measured)


@register_section_builder
def held_object_sections(context: ReportContext) -> list[Section]:
    if not context.held_object_study or not held_object_scenario_names(context):
        return []
    return [
        Section(
            title=HELD_OBJECT_TITLE,
            pages=held_object_pages,
            summary="Theorem 2: each held-object scenario's pose error, torques and internal wrenches (commanded and "
            "measured), the QP's effort against the equal split and the closed form, its solve time",
        )
    ]


# --------------------------------------------------------------------------------------------
# Tree-structure manipulators: Megahed's sub-models, closed-form kinematics counts, tracking.

TREE_TITLE = "Tree-structure manipulators"
TREE_SCENARIOS_PER_PAGE = 3  # tracking panels per page
TREE_COUNT_COLUMNS = [
    "model",
    "outputs",
    "raw: add",
    "raw: mul",
    "raw: sin/cos",
    "CSE: add",
    "CSE: mul",
    "CSE: sin/cos",
]


def tree_models(context: ReportContext) -> list[TreeModel]:
    """The tree models the report's scenarios (resolved with the context's overrides) drive."""
    return find_tree_models((name, load_scenario(name, context.overrides)) for name in context.scenario_names)


def tree_count_rows(analysis: TreeKinematicsAnalysis) -> list[list[str]]:
    """The operation-count table: `analysis.rows()`, a model's name on its first row only."""
    rows, previous = [], None
    for row in analysis.rows():
        rows.append(
            [
                row.model if row.model != previous else "",
                row.part,
                *(
                    str(n)
                    for n in (
                        row.raw.additions,
                        row.raw.multiplications,
                        row.raw.trigonometric,
                        row.cse.additions,
                        row.cse.multiplications,
                        row.cse.trigonometric,
                    )
                ),
            ]
        )
        previous = row.model
    return rows


def _operations(count: OperationCount) -> str:
    text = f"{count.additions} additions, {count.multiplications} multiplications and {count.trigonometric} sin/cos"
    return text + (f" (and {count.other} other function evaluations)" if count.other else "")


def decomposition_comparison(analysis: TreeKinematicsAnalysis) -> str:
    """Sentences comparing the sum of the sub-models with the whole tree at once (CSE and raw)."""
    topology = analysis.topology
    k = len(topology.effectors)
    parts, whole = analysis.sum_of_submodels(), analysis.tree.count()
    raw_parts = sum((s.count(cse=False) for s in analysis.submodels.values()), OperationCount())
    raw_whole = analysis.tree.count(cse=False)
    saved = parts - whole
    text = (
        f"Sub-model by sub-model (Megahed's decomposition, each sub-model's common subexpressions evaluated "
        f"once), the pose and Jacobian of the {k} effectors take {_operations(parts)}; the whole tree at once, "
        f"{_operations(whole)}. "
    )
    if saved.total == 0:
        text += "The two cost the same: the sub-models share no subexpression. "
    elif saved.total >= 0:
        text += (
            f"The decomposition costs {_operations(saved)} more, {100 * saved.total / parts.total:.2g} % of its "
            "operations: what the trunk's subexpressions save when they are evaluated once for all effectors. "
        )
    else:
        text += f"The whole tree costs {_operations(whole - parts)} more than the decomposition. "
    # A revolute trunk joint's sin and cos, once per sub-model that contains it instead of once.
    shared = shared_joint_names(topology)
    uses: dict[str, int] = {}
    for effector in topology.effectors:
        for joint in topology.submodel(effector).mobile_joints:
            if joint.name in shared and joint.type_name == "revolute":
                uses[joint.name] = uses.get(joint.name, 0) + 1
    if saved.trigonometric > 0 and saved.trigonometric == 2 * sum(n - 1 for n in uses.values()):
        text += (
            f"Its {saved.trigonometric} extra sin/cos are those of the trunk's revolute joints "
            f"({', '.join(uses)}), evaluated in every sub-model that contains them instead of once. "
        )
    if raw_parts == raw_whole:
        text += (
            f"Written out without sharing (raw), the two cost exactly the same, {raw_parts.total} operations: "
            "the whole tree's Jacobian entries in the columns of the joints off an effector's chain are the "
            "structural zeros (they cost nothing), and its other entries are the sub-models' own. "
        )
    else:
        text += (
            f"Written out without sharing (raw): sub-models {raw_parts.total}, whole tree {raw_whole.total} "
            "operations. "
        )
    text += (
        f"Common-subexpression elimination is what matters: it takes the {raw_parts.total} operations of the "
        f"sub-models written out to {parts.total} (a factor {raw_parts.total / max(parts.total, 1):.3g})."
    )
    if saved.total >= 0 and saved.total <= 0.05 * parts.total:
        text += (
            " The decomposition so gives up only the trunk's sharing and in exchange keeps every sub-model a "
            "serial chain, evaluated on its own (one per arm, in parallel, or only for the arms in use)."
        )
    return text


def _joint_list(names) -> str:
    names = list(names)
    if len(names) > 3:
        return f"{names[0]} ... {names[-1]} ({len(names)} joints)"
    return ", ".join(names) if names else "none"


def tree_topology_lines(model: TreeModel) -> list[str]:
    """The topology in words: sizes, root, branching bodies, sub-models, shared joints."""
    topology = model.topology
    plant = topology.plant
    layout = tree_layout(topology)
    mobile = sum(1 for edge in layout.edges if edge.mobile)
    lines = [
        f"{plant.num_bodies() - 1} bodies, {mobile} mobile joints, {len(layout.edges) - mobile} welds; "
        f"nq = {plant.num_positions()}, nv = {plant.num_velocities()}"
    ]
    root_edges = [edge for edge in layout.edges if edge.child == topology.root]
    if root_edges:
        edge = root_edges[0]
        how = "welded to the world" if not edge.mobile else f"joined to the world by {edge.type_name} {edge.joint}"
        lines.append(f"root: {topology.root} ({how})")
    else:
        lines.append("root: the world (the effectors lie on separate trees)")
    for body in topology.branching:
        subtrees = "; ".join(f"{', '.join(effectors)} through {joint}" for joint, effectors in body.effector_subtrees)
        lines.append(f"branching body {body.body}: {subtrees or ', '.join(body.mobile_child_joints)}")
    source = (
        "the frames the scenarios control"
        if model.effectors_from == "scenario frames"
        else "the model's default effectors (one per moving leaf)"
    )
    lines.append(f"end effectors ({source}):")
    for name in topology.effectors:
        submodel = topology.submodel(name)
        lines.append(
            f"  {name}: sub-model of {len(submodel.mobile_joints)} joints, "
            f"v[{index_ranges(submodel.velocity_indices)}]: {_joint_list(submodel.joint_names)}"
        )
    for i, a in enumerate(topology.effectors):
        for b in topology.effectors[i + 1 :]:
            lines.append(
                f"{a} & {b} share {_joint_list(topology.shared_joints(a, b))} "
                f"(chains part at {topology.divergence_body(a, b)})"
            )
    for leaf, why in topology.ignored_leaves.items():
        lines.append(f"not an effector: {leaf} ({why})")
    return lines


def tree_intro_page(number: int, models: list[TreeModel]) -> Figure:
    covered = "; ".join(f"{model.name} ({model.file}): {', '.join(model.scenarios)}" for model in models)
    text = (
        "Megahed (1988) decomposes a tree-structured manipulator, several end effectors on shared links, into one "
        "sub-model per arm: the serial chain of joints from the root to that arm's end effector. Two sub-models "
        "share the trunk, the joints from the root to the body where their chains part. Each sub-model's "
        "kinematics is derived symbolically as a serial arm's, and the arithmetic operations each needs are "
        "counted.\n\n"
        "Here the topology is read off the controller's MultibodyPlant of the robot (systems/topology.py, "
        "TreeTopology.FromPlant), and the closed forms come from the plant itself (systems/symbolic_kinematics.py, "
        "analyze_tree_kinematics): plant.ToSymbolic() evaluated at symbolic positions q[i] gives each effector's "
        "pose X_WE (R, p) and Jacobian J_WE (rows [w; v] in world) as Drake Expressions, cleaned of the round-off "
        "in the model's fixed rotations. A sub-model has only its chain's positions symbolic and keeps its "
        "chain's Jacobian columns (6 x n_i); the whole tree has every position symbolic and every effector's "
        "full 6 x nv Jacobian in one expression graph, so the trunk's subexpressions are shared across "
        "effectors. Counted: additions/subtractions, multiplications/divisions, sin/cos (negations are not); raw "
        "= every output entry written out as a tree, CSE = every distinct subexpression once. The same table: "
        "opspace tree <model file>.\n\n"
        "In operational-space control the effectors of a tree are controlled at once: their stacked Jacobian "
        "[J_1; ...; J_k] has structurally zero blocks (an effector's rows in the columns of the joints off its "
        "chain), and their stacked Lambda is coupled through the trunk. Per model: its topology and the block "
        "structure; the operation counts, sub-models against the whole tree; each effector's position error in "
        "the scenarios on that model (the runs of their own sections), or, holding an object with both hands, "
        "the object's.\n\n"
        "A scenario's robot is a tree here when it has two or more end effectors: two or more of its frames "
        "that the scenario controls (operational frames, the grasp frames of a held object), or else the model's "
        f"default effectors. Tree models of this report's scenarios: {covered or 'none'}."
    )
    figure = new_page(
        f"{number}  {TREE_TITLE}",
        subtitle="Megahed's sub-models of a tree, their closed-form kinematics, and operational-space "
        "control of several effectors at once",
    )
    add_text_block(figure, wrap(text))
    return figure


def tree_topology_page(number: int, model: TreeModel) -> Figure:
    topology = model.topology
    figure = new_page(
        f"{number}  {model.name}: topology", subtitle=f"{model.file}; scenarios: {', '.join(model.scenarios)}"
    )
    left, bottom, width, top = MARGIN_LEFT, BODY_BOTTOM + 0.01, 0.56, BODY_TOP
    axes = figure.add_axes((left, bottom, width, top - bottom))
    draw_topology(axes, topology, height_inches=(top - bottom) * PAGE_SIZE[1], width_inches=width * PAGE_SIZE[0])
    column = left + width + 0.03
    span = MARGIN_RIGHT - column
    characters = line_width(SMALL_SIZE, span=span)
    lines = []
    for line in tree_topology_lines(model):
        indent = "    " if line.startswith("  ") else "  "
        lines.extend(wrap(line, characters, indent=indent))
    y = add_text_block(figure, lines, top=top, left=column, fontsize=SMALL_SIZE)
    legend = figure.legend(
        handles=topology_legend_handles(),
        loc="upper left",
        bbox_to_anchor=(column, y - 0.005),
        fontsize=SMALL_SIZE - 1,
        frameon=False,
        borderaxespad=0.0,
        handlelength=2.5,
    )
    legend_height = 0.019 * len(legend.legend_handles)  # one line of SMALL_SIZE - 1 points per entry
    y -= legend_height + 0.05
    effectors = len(topology.effectors)
    matrix_height = min(0.045 * effectors, 0.25)
    label_width = 0.012 * max(len(e) for e in topology.effectors) * SMALL_SIZE / 10
    matrix = figure.add_axes((column + label_width, y - matrix_height, span - label_width, matrix_height))
    draw_jacobian_blocks(matrix, topology, fontsize=SMALL_SIZE)
    mask = topology.jacobian_mask()
    zeros = int(mask.size - mask.sum())
    caption = (
        f"The stacked Jacobian [J_1; ...; J_k], {mask.shape[0]} x {mask.shape[1]} (6 rows per effector, "
        f"[w; v] in world): {zeros} of its {mask.size} entries ({100 * zeros / mask.size:.3g} %) are "
        "structurally zero. Columns: "
        + "; ".join(
            f"v[{index_ranges(block.velocity_indices)}] {_joint_list(block.joints)} -> "
            f"{', '.join(block.effectors) or 'no effector'}"
            for block in topology.column_blocks()
        )
    )
    add_text_block(figure, wrap(caption, characters), top=y - matrix_height - 0.02, left=column, fontsize=SMALL_SIZE)
    return figure


def tree_counts_page(number: int, model: TreeModel, analysis: TreeKinematicsAnalysis) -> Figure:
    figure = new_page(
        f"{number}  {model.name}: closed-form kinematics, operation counts",
        subtitle="per sub-model and for the whole tree at once (systems.symbolic_kinematics.analyze_tree_kinematics)",
    )
    top = add_text_block(
        figure,
        wrap(
            "add = additions and subtractions, mul = multiplications and divisions, sin/cos = evaluations of sin and "
            "cos (negations are not counted). Raw: every output entry written out as an expression tree; CSE: every "
            "distinct subexpression of the set evaluated once (sin q_i and cos q_i once per angle). Pose (R, p): the "
            "12 entries of R_WE and p_WE; Jacobian: J_WE, 6 x n_i for a sub-model (its chain's columns), 6 x nv per "
            "effector for the whole tree; the sum of the sub-models' pose + Jacobian counts each separately.",
            fontsize=SMALL_SIZE + 1,
        ),
        fontsize=SMALL_SIZE + 1,
    )
    rows = tree_count_rows(analysis)
    height = min(0.034 * (len(rows) + 1), top - BODY_BOTTOM - 0.2)
    add_table(
        figure,
        TREE_COUNT_COLUMNS,
        rows,
        fontsize=SMALL_SIZE + 1,
        monospace_columns=(2, 3, 4, 5, 6, 7),
        rect=(MARGIN_LEFT, top - height - 0.01, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=[2.2, 2.2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    )
    tree = analysis.tree
    parameters = tree.parameter_cleaning
    constants = [k.expression_cleaning for k in [*analysis.submodels.values(), tree]]
    notes = decomposition_comparison(analysis) + (
        f"\n\nNoise cleaning (tolerance {parameters.tolerance:g}): {parameters.snapped_constants} fixed-frame pose "
        f"entries snapped (largest change {parameters.max_deviation:.2g}); "
        f"{sum(c.snapped_constants for c in constants)} expression constants snapped (largest change "
        f"{max(c.max_deviation for c in constants):.2g}). The controller's model of robot {model.robot.name!r} of "
        f"{model.scenarios[0]} (its base pose included)."
    )
    others = [f"{r.model} {r.part}: raw {r.raw.other}, CSE {r.cse.other}" for r in analysis.rows() if r.raw.other]
    if others:
        notes += "\nOther functions (sqrt, atan2, ...): " + "; ".join(others) + "."
    add_text_block(figure, wrap(notes, fontsize=BODY_SIZE), top=top - height - 0.05)
    return figure


def tree_task_frames(model: TreeModel, run: ScenarioRun) -> list[tuple[int, str]]:
    """(task frame index, label) of the run's task frames on the model's effectors; for a held
    object, its one task frame (the object's point O)."""
    servo, scenario = run.built.servo, run.scenario
    if servo.augmented_object:
        holders = [g.frame for g in scenario.object.grasps if g.robot == model.robot.name]
        return [(0, f"object {scenario.object.name} (its point O), held by {', '.join(holders)}")]
    frames = []
    for k, config in enumerate(servo.operational_frames.configs[: servo.task_frame_count]):
        if config.frame in model.topology.effectors:
            submodel = model.topology.submodel(config.frame)
            frames.append((k, f"{config.frame} (sub-model of {len(submodel.mobile_joints)} joints)"))
        elif len(scenario.robots) == 1:  # a frame of this robot that is not one of its effectors
            frames.append((k, config.frame))
    return frames


def tree_tracking_page(number: int, model: TreeModel, runs: list[ScenarioRun], *, page: int, pages: int) -> Figure:
    figure, axes = figure_page(
        f"{number}  {model.name}: each effector's tracking" + (f" ({page}/{pages})" if pages > 1 else ""),
        nrows=TREE_SCENARIOS_PER_PAGE if pages > 1 else len(runs),
        hspace=0.55,
        top=BODY_TOP - 0.03,
        subtitle="position error norm in each task frame's motion directions "
        "(diagrams.run.motion_position_errors); grey lines: key-pose arrival times",
    )
    for ax, run in zip(axes[:, 0], runs):
        t = run.log["time"]
        errors = motion_position_errors(run.log, run.built.servo) * 1e3
        frames = run.built.servo.operational_frames
        task_frames = tree_task_frames(model, run)
        for k, label in task_frames:
            e = errors[:, k]
            text = f"{label}: max {e.max():.3g} mm, RMS {np.sqrt(np.mean(e**2)):.3g} mm"
            rotational = frames.rows(k)[frames.rows(k) < 3]
            if len(rotational):
                rotation = np.linalg.norm(run.log["rotation_error_vector"][:, 3 * k : 3 * k + 3][:, rotational], axis=1)
                text += f"; rotation error max {1e3 * rotation.max():.3g} mrad"
            ax.plot(t, e, linewidth=1.0, label=text)
        ax.set_title(f"{run.label}: {run.scenario.description}", fontsize=BODY_SIZE)
        ax.set_ylabel("position error, mm")
        ax.set_xlabel("time, s")
        ax.set_xlim(t[0], t[-1])
        _mark_key_poses(ax, run.scenario)
        ax.grid(True, alpha=0.3)
        if task_frames:
            ax.legend(fontsize=SMALL_SIZE, loc="best")
    for ax in axes[len(runs) :, 0]:
        ax.set_axis_off()
    return figure


def tree_pages(context: ReportContext, number: int, *, models: list[TreeModel]) -> Iterable[Figure]:
    yield tree_intro_page(number, models)
    for model in models:
        yield tree_topology_page(number, model)
        context.say(
            f"tree {model.name}: symbolic kinematics of {len(model.topology.effectors)} sub-models and the whole tree"
        )
        yield tree_counts_page(number, model, analyze_tree_kinematics(model.topology))
        runs = [context.run(name) for name in model.scenarios]
        pages = math.ceil(len(runs) / TREE_SCENARIOS_PER_PAGE)
        for page in range(pages):
            chunk = runs[page * TREE_SCENARIOS_PER_PAGE : (page + 1) * TREE_SCENARIOS_PER_PAGE]
            yield tree_tracking_page(number, model, chunk, page=page + 1, pages=pages)


@register_section_builder
def tree_sections(context: ReportContext) -> list[Section]:
    if not context.tree_study:
        return []
    models = tree_models(context)
    if not models:
        return []
    return [
        Section(
            title=TREE_TITLE,
            pages=functools.partial(tree_pages, models=models),
            summary="Megahed's sub-models of each tree robot: topology, operation counts, per-effector tracking",
        )
    ]


# --------------------------------------------------------------------------------------------
# Singularities and contact loss (reports/singularity_study.py computes the table).

SINGULARITY_TITLE = "Singularities and contact loss"
SINGULARITY_DIR = "singularity"
SINGULARITY_SAMPLES = 2000
# (label, scenario, overrides) of the contact-loss table; each needs its scenario in the report.
CONTACT_LOSS_RUNS = (
    ("puma_surface_force", "puma_surface_force", ()),
    (
        "table 5 cm lower",
        "puma_surface_force",
        ("duration=1.0", "directives[1].add_weld.X_PC.translation=[0.6,-0.15,0.35]"),
    ),
    (
        "table removed, 40 N",
        "puma_surface_force",
        ("duration=0.9", "directives=[]", "forces[0].setpoints[1].wrench=[0,0,0,0,0,-40.0]"),
    ),
    ("puma_surface_drop", "puma_surface_drop", ()),
    ("puma_surface_drop, no guard", "puma_surface_drop", ("servo.force_speed_limit=.inf",)),
)


def contact_loss_runs(context: ReportContext) -> list[tuple[str, dict, float]]:
    """(label, metrics, force_speed_limit) of the contact-loss runs whose scenario the report
    covers (the singularity and robustness sections share them through the run cache)."""
    rows = []
    for label, name, overrides in CONTACT_LOSS_RUNS:
        if name not in context.scenario_names:
            continue
        subdir = f"{SINGULARITY_DIR}/{label.replace(' ', '_').replace(',', '')}" if overrides else None
        run = context.run(name, overrides, subdir=subdir, label=label)
        rows.append((label, run.metrics, run.scenario.servo.force_speed_limit))
    return rows


def singularity_pages(context: ReportContext, number: int) -> Iterable[Figure]:
    folder = context.out_dir / SINGULARITY_DIR
    context.say(f"singularity study: {SINGULARITY_SAMPLES} configurations per arm -> {folder}")
    arms = available_arms()
    save_studies(
        {
            name: singularity_study(robot=robot, frame=frame, samples=SINGULARITY_SAMPLES, seed=0)
            for name, (robot, frame) in arms.items()
        },
        folder,
    )
    yield table_page(
        f"{number}  The singularity bound over random configurations",
        SINGULARITY_TABLE_COLUMNS,
        singularity_table_rows(load_studies(folder)),
        subtitle=f"{folder}/singularity_<k>.npz",
        column_widths=SINGULARITY_TABLE_WIDTHS,
        intro=wrap(
            "The estimator scales the rotational rows of J by the arm's characteristic length L (the length of "
            "its kinematic chain to the operational point), so that Λ_s⁻¹ = D J A⁻¹ Jᵀ D is in 1/kg in every "
            "direction, and bounds Λ_s's eigenvalues (effective masses) by M_max = moving mass / 0.02². Λ is "
            "exact wherever no effective mass exceeds M_max; within that neighbourhood of a singularity it is "
            "clipped, continuously. Configurations are uniform within the joint limits (±π where a joint has "
            "none); 'old bound': where an eigenvalue of the unscaled Λ (kg and kg·m² mixed) exceeded 500, the "
            "former bound. Changes "
            "are relative, in the scaled single-unit norm, over the configurations where the bound acts: there "
            "the exact Λ has an effective mass far above M_max, which the bound removes, so the change is large "
            "by design, and confined to those few configurations. 'eff. mass': the median, over those "
            "configurations, of the largest effective mass of the exact Λ_s."
        ),
    )
    names = context.scenario_names
    if "puma_surface_drop" not in names:
        return
    rows = contact_loss_runs(context)
    yield table_page(
        f"{number}  Contact lost under force control",
        CONTACT_LOSS_COLUMNS,
        contact_loss_rows(rows),
        column_widths=CONTACT_LOSS_WIDTHS,
        subtitle=f"{context.out_dir}/<scenario>/metrics.json, {context.out_dir / SINGULARITY_DIR}/<variant>/",
        intro=wrap(
            "The force loop of puma_surface_force (10 N along z) when the surface is not where it expects it: the"
            " table 5 cm lower, the table removed with a 40 N set-point, and puma_surface_drop, where the tip "
            "slides over the edge of its table onto one 5 cm lower. Where contact is lost (measured force below "
            "half the set-point) and the force loop would drive the tip faster than servo.force_speed_limit, the "
            "force-controlled translation is velocity controlled at that limit (status bit 3, 'contact lost'), so"
            " the tip follows the missing surface at no more than the limit and meets it with an impact bounded "
            "by that speed. 'no guard': the limit set to infinity, as before the guard existed."
        ),
    )


@register_section_builder
def singularity_sections(context: ReportContext) -> list[Section]:
    if not context.singularity_study:
        return []
    return [
        Section(
            title=SINGULARITY_TITLE,
            pages=singularity_pages,
            summary="where the singularity bound acts on random configurations; the force loop's speed guard",
        )
    ]


# --------------------------------------------------------------------------------------------
# Title page and the writer.


# --------------------------------------------------------------------------------------------
# Robustness: model errors, unknown payloads and sensor noise (reports/robustness_study.py).


@register_section_builder
def robustness_sections(context: ReportContext) -> list[Section]:
    from opspace.reports import robustness_study

    if not context.robustness_study or not robustness_study.applies(context):
        return []
    return [
        Section(
            title="Robustness",
            pages=robustness_study.robustness_pages,
            summary="seeded ±20 % model errors, unknown payloads with and without integral action, sensor noise",
        )
    ]


def _distribution_version(name: str, module_name: str | None = None) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        pass
    try:
        module = __import__(module_name or name)
    except ImportError:
        return "not installed"
    return str(getattr(module, "__version__", "unknown"))


def versions() -> dict[str, str]:
    """Versions of opspace and what it runs on."""
    import matplotlib

    result = {
        "opspace": _distribution_version("opspace"),
        "drake": _distribution_version("drake", "pydrake"),
        "numpy": np.__version__,
    }
    try:
        import osqp
    except ImportError:
        pass
    else:
        result["osqp"] = str(getattr(osqp, "__version__", None) or _distribution_version("osqp"))
    result["matplotlib"] = matplotlib.__version__
    result["Python"] = platform.python_version()
    return result


def git_commit(root: pathlib.Path | None = None) -> str:
    """`git rev-parse --short HEAD` of the checkout holding opspace (+dirty), or "unknown"."""
    root = (root or pathlib.Path(__file__).resolve().parents[1]).resolve()

    def git(*args) -> str:
        completed = subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10, check=True
        )
        return completed.stdout.strip()

    try:
        if pathlib.Path(git("rev-parse", "--show-toplevel")).resolve() != root:
            return "unknown"  # installed inside some other repository, not an opspace checkout
        commit = git("rev-parse", "--short", "HEAD")
        dirty = bool(git("status", "--porcelain"))
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def machine() -> str:
    return f"{platform.platform()} ({platform.machine()}, {os.cpu_count()} CPUs)"


def title_page(context: ReportContext, sections: list[Section], *, date: str) -> Figure:
    figure = Figure(figsize=PAGE_SIZE)
    figure.text(0.5, 0.82, REPORT_TITLE, fontsize=24, fontweight="bold", ha="center")
    figure.text(
        0.5,
        0.77,
        "Khatib's operational-space formulation: unified motion and force control, two-level architecture",
        fontsize=12,
        ha="center",
        color="0.3",
    )
    for i, line in enumerate(wrap(PAPER, line_width(SMALL_SIZE, span=0.8))):
        figure.text(0.5, 0.735 - 0.02 * i, line, fontsize=SMALL_SIZE, ha="center", color="0.4")
    lines = [f"date: {date}", f"git commit: {git_commit()}", f"machine: {machine()}"]
    lines.append("versions: " + ", ".join(f"{name} {version}" for name, version in versions().items()))
    if context.overrides:
        lines.append("overrides on every run: " + ", ".join(context.overrides))
    lines.append(f"outputs: {context.out_dir}")
    top = add_text_block(figure, lines, top=0.66, left=0.12)
    # The sections in two columns (titles only), so that the list fits however many there are.
    entries = [f"{i}.  {section.title}" for i, section in enumerate(sections, start=1)]
    half = (len(entries) + 1) // 2
    figure.text(0.12, top - 0.04, "Sections", fontsize=BODY_SIZE, fontweight="bold", va="top")
    for column, chunk in enumerate((entries[:half], entries[half:])):
        add_text_block(figure, chunk, top=top - 0.075, left=0.12 + 0.40 * column, fontsize=SMALL_SIZE)
    return figure


class _PageWriter:
    """Saves Figures into a PdfPages, stamping the running footer and counting pages."""

    def __init__(self, pdf: PdfPages):
        self._pdf = pdf
        self.page_count = 0

    def add(self, figure: Figure, footer: str) -> None:
        self.page_count += 1
        stamp_footer(figure, left=footer, page_number=self.page_count)
        self._pdf.savefig(figure)


def build_report(
    *,
    out_dir: pathlib.Path,
    progress: bool = False,
    scenarios: list[str] | None = None,
    rate_study: bool = True,
    redundancy_study: bool = True,
    held_object_study: bool = True,
    tree_study: bool = True,
    robustness_study: bool = True,
    robustness_draws: int = 20,
    singularity_study: bool = True,
    overrides: Sequence[str] = (),
    client=None,
) -> pathlib.Path:
    """Runs the report's scenarios and writes `out_dir/opspace_report.pdf`; returns its path.

    Args:
        out_dir: output folder; each run writes its scenario.yaml, log.npz and metrics.json in a
            folder of it (`<scenario>/`, `two_level/estimator_rate_<rate>/`,
            `redundancy/<scenario>_dextrous_null/`); the Theorem 1 study's arrays and statistics
            go to `redundancy/`.
        progress: progress lines on stderr.
        scenarios: built-in scenario names to cover (default: all, in builtin order).
        rate_study: include the two-level architecture study (four runs of puma_free_motion).
        redundancy_study: include the redundancy and macro/micro section: Theorem 1 over random
            samples of the macro/micro models, and each covered scenario with a `dextrous`
            section run again without it.
        held_object_study: include the section on several arms holding one object: each covered
            scenario with a held object, its allocation recomputed on the logged ticks (QP, equal
            split, closed form), internal wrenches commanded and measured, the QP's solve time.
        tree_study: include the section on tree-structured robots: for each robot model of a covered
            scenario with two or more end effectors, its topology and stacked-Jacobian block
            structure, the operation counts of its closed-form kinematics (per sub-model and for the
            whole tree), and each effector's position error in the scenarios on it (their own runs).
        robustness_study: include the robustness section (reports/robustness_study.py): seeded
            model-error draws on puma_free_motion and dual_puma_object, unknown payloads with and
            without integral action, sensor noise on puma_surface_force (those that are covered).
        robustness_draws: model-error draws per scenario in that section.
        singularity_study: include the section on the singularity bound (where it acts over random
            configurations of the PUMA, the UR5, the iiwa) and on contact lost under force control
            (puma_surface_force's variants and puma_surface_drop, when covered).
        overrides: `--set`-style overrides applied to every run, e.g. ["duration=0.5"].
        client: a Dask client (`diagrams.sweep.engine`): every run is simulated on its workers at
            once, then (on a LocalCluster, whose workers read the run folders) each section is
            drawn by a worker too and the sections joined in order; none: each run in this
            process when a page needs it.

    Raises:
        ValueError: an unknown scenario name or a bad override. Whatever a section raises
            propagates; the PDF is then neither written nor replaced.
    """
    builtins = builtin_scenarios()
    names = list(builtins) if scenarios is None else list(scenarios)
    for name in names:
        if name not in builtins:
            raise ValueError(f"scenarios: {name!r} is not a built-in scenario ({', '.join(builtins)})")
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    context = ReportContext(
        out_dir=out_dir,
        scenario_names=names,
        overrides=list(overrides),
        rate_study=rate_study,
        redundancy_study=redundancy_study,
        held_object_study=held_object_study,
        tree_study=tree_study,
        robustness_study=robustness_study,
        robustness_draws=robustness_draws,
        singularity_study=singularity_study,
        progress=progress,
    )
    if client is not None:
        simulate_planned_runs(context, client)
    sections = [section for builder in SECTIONS for section in builder(context)]
    now = datetime.datetime.now().astimezone()
    target = out_dir / REPORT_FILE
    # Beside the target (same file system, so os.replace is atomic); opened by PdfPages like any
    # file, so the report gets the umask's permissions.
    temporary = out_dir / f".{REPORT_FILE}.{os.getpid()}-{secrets.token_hex(4)}.partial"
    metadata = {
        "Title": REPORT_TITLE,
        "Author": "opspace",
        "Subject": "operational-space control report",
        "CreationDate": now,
    }
    if client is not None and shares_file_system(client):  # the workers draw the sections too
        count = write_report_on_engine(
            context,
            sections,
            client,
            title=title_page(context, sections, date=now.strftime("%Y-%m-%d %H:%M %Z")),
            title_footer=REPORT_TITLE,
            target=target,
            metadata=metadata,
        )
        context.say(f"wrote {target} ({count} pages)")
        return target
    try:
        with PdfPages(temporary, metadata=metadata) as pdf:
            writer = _PageWriter(pdf)
            writer.add(title_page(context, sections, date=now.strftime("%Y-%m-%d %H:%M %Z")), REPORT_TITLE)
            for number, section in enumerate(sections, start=1):
                context.say(f"section {number}: {section.title}")
                for figure in section.pages(context, number):
                    writer.add(figure, f"{REPORT_TITLE} · {number}. {section.title}")
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    context.say(f"wrote {target} ({writer.page_count} pages)")
    return target
