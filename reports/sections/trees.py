"""Tree-structure manipulators: Megahed's sub-models, closed-form kinematics counts, each
effector's tracking (reports/tree_study.py finds and draws the trees)."""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable

import numpy as np
from matplotlib.figure import Figure

from opspace.diagrams.run import motion_position_errors
from opspace.diagrams.scenario import load_scenario
from opspace.reports.context import ReportContext, Section
from opspace.reports.pages import (
    BODY_BOTTOM,
    BODY_SIZE,
    BODY_TOP,
    MARGIN_LEFT,
    MARGIN_RIGHT,
    PAGE_SIZE,
    SMALL_SIZE,
    add_table,
    add_text_block,
    figure_page,
    line_width,
    new_page,
    wrap,
)
from opspace.reports.runs import ScenarioRun
from opspace.reports.sections.common import mark_key_poses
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
from opspace.systems.symbolic_kinematics import TreeKinematicsAnalysis, analyze_tree_kinematics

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
    servo, scenario = run.model, run.scenario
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
        errors = motion_position_errors(run.log, run.model) * 1e3
        frames = run.model.operational_frames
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
        mark_key_poses(ax, run.scenario)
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
