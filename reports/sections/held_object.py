"""Several arms on one object: Theorem 2's augmented object and the allocation of F⊕ (the
computations in reports/held_object_study.py, on an allocator set up from the saved scenario)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.diagrams.run import rotation_errors
from opspace.diagrams.scenario import Scenario, load_scenario
from opspace.reports.context import ReportContext, Section
from opspace.reports.held_object_study import (
    ALLOCATIONS,
    BOUND_TOLERANCE,
    allocation_statistics,
    compare_allocations,
    measured_internal_wrenches,
    solve_times,
)
from opspace.reports.pages import (
    BODY_SIZE,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    SMALL_SIZE,
    add_table,
    add_text_block,
    figure_page,
    line_width,
    new_page,
    wrap,
)
from opspace.reports.runs import ScenarioRun
from opspace.reports.sections.common import (
    METRIC_COLUMNS,
    METRIC_WIDTHS,
    column_labels,
    mark_key_poses,
    metric_rows,
    motion_position_error,
)
from opspace.reports.sections.title import machine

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
    log = run.log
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
    position = np.max(motion_position_error(run), axis=1) * 1e3
    rotation = rotation_errors(log, run.model)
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
            mark_key_poses(ax, run.scenario)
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
    allocator, log = run.model.allocator, run.log
    chains = allocator.effector_joints
    lower, upper = allocator.torque_limits
    limit = np.maximum(np.abs(lower), np.abs(upper))
    names, _ = column_labels(run, "tau")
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
        mark_key_poses(ax, run.scenario)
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
    log, allocator = run.log, run.model.allocator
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
        METRIC_COLUMNS,
        rows,
        fontsize=SMALL_SIZE,
        rect=(MARGIN_LEFT, top - height, MARGIN_RIGHT - MARGIN_LEFT, height),
        column_widths=METRIC_WIDTHS,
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
    covered = [name for name, run in runs if run.model.allocator is not None]
    skipped = [name for name, run in runs if run.model.allocator is None]
    yield held_object_intro_page(number, covered, skipped)
    for name, run in runs:
        if run.model.allocator is None:
            continue
        context.say(f"held object {name}: allocations on {len(run.log['time'])} logged ticks")
        comparison = compare_allocations(run.log, run.model.allocator)
        measured = measured_internal_wrenches(run.log, run.model.allocator)
        yield held_object_motion_page(number, run, comparison, measured)
        yield held_object_torque_page(number, run)
        yield held_object_effort_page(number, run, comparison)
        yield held_object_solve_time_page(
            number, run, solve_times(run.log, run.model.allocator, run.scenario.allocator)
        )
        yield held_object_metrics_page(number, run, measured)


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
