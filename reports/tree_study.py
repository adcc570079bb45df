"""What the report's tree-structure section shows: which scenarios drive a tree, and its drawings.

A scenario's robot is a *tree* here when the controller's model of that robot alone
(`diagrams.robot.make_controller_plant`) has at least two end effectors: either the scenario names
two or more of its frames (operational frames, or the grasp frames of a held object), which are
then the effectors, or `TreeTopology.FromPlant` finds two or more by default (one per moving leaf).
Scenarios whose robots share the model file, base pose and effectors share one `TreeModel`.

The drawings are matplotlib only: the topology as a tree laid out from the world (one column per
leaf, a body centred over its children), and the stacked Jacobian [J_1; ...; J_k] as a matrix of
J and 0 blocks (`TreeTopology.column_blocks`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from pydrake.multibody.tree import BodyIndex, JointIndex, ModelInstanceIndex

from opspace.diagrams.robot import make_controller_plant
from opspace.diagrams.scenario import RobotConfig, Scenario
from opspace.systems.topology import TreeTopology

# Fill colours of the drawing's boxes (light, so black labels stay legible).
WORLD_COLOR = "0.8"
ROOT_COLOR = "#c6dbef"
BRANCHING_COLOR = "#fdd0a2"
EFFECTOR_COLOR = "#c7e9c0"
BODY_COLOR = "white"
OFF_CHAIN_COLOR = "0.93"
SHARED_JOINT_COLOR = "C3"
JACOBIAN_COLOR = "#9ecae1"
JOINT_ABBREVIATIONS = {"revolute": "R", "prismatic": "P"}


@dataclasses.dataclass
class TreeModel:
    """One tree-structured robot model and the scenarios that drive it.

    Attributes:
        robot: the robot's configuration in the first scenario that uses it; the topology's plant
            is the controller's model of this robot alone.
        topology: its topology (effectors in row order of the stacked Jacobian).
        scenarios: names of the scenarios that drive it, in the report's order.
        effectors_from: "scenario frames" when the effectors are the frames the scenarios
            control, "default" when they are the model's default effectors.
    """

    robot: RobotConfig
    topology: TreeTopology
    scenarios: list[str]
    effectors_from: str

    @property
    def file(self) -> str:
        return self.robot.file

    @property
    def name(self) -> str:
        """The model file's name ("torso_bimanual.urdf")."""
        return self.robot.file.rstrip("/").rsplit("/", 1)[-1]


def _instance_of_robot(robot: RobotConfig, instance_name: str) -> bool:
    return instance_name == robot.name or instance_name.startswith(f"{robot.name}::")


def robot_frames(scenario: Scenario, robot: RobotConfig, plant) -> list[str]:
    """The frames of `robot` the scenario controls: its operational frames on this robot and the
    grasp frames of a held object held by it, in order, each once. `plant` is the controller's
    model of this robot alone (to attribute an operational frame that names no model instance)."""
    names = []
    for frame in scenario.operational_frames:
        if frame.model_instance:
            mine = _instance_of_robot(robot, frame.model_instance)
        else:
            mine = any(
                plant.HasFrameNamed(frame.frame, ModelInstanceIndex(i)) for i in range(plant.num_model_instances())
            )
        if mine:
            names.append(frame.frame)
    if scenario.object is not None:
        names.extend(grasp.frame for grasp in scenario.object.grasps if grasp.robot == robot.name)
    return list(dict.fromkeys(names))


def _geometry_key(robot: RobotConfig) -> tuple:
    """What the controller's model of a robot (its kinematics) depends on."""
    try:
        X_WB = tuple(np.round(robot.X_WB.GetDeterministicValue().GetAsMatrix4(), 12).ravel())
    except Exception:  # a random base pose: never merged with another scenario's
        X_WB = ("random", id(robot))
    return robot.file, tuple(sorted(robot.package_paths.items())), robot.base_frame, X_WB


def find_tree_models(scenarios: Iterable[tuple[str, Scenario]]) -> list[TreeModel]:
    """The tree models the (name, resolved scenario) pairs drive, in order of first use.

    Raises:
        ValueError: a scenario names two or more frames of a robot that do not make a topology
            (an unknown frame, one welded to the world); the run would fail on them too.
    """
    plants: dict[tuple, object] = {}
    models: dict[tuple, TreeModel] = {}
    for name, scenario in scenarios:
        for robot in scenario.robots:
            geometry = _geometry_key(robot)
            if geometry not in plants:
                plants[geometry] = make_controller_plant(robot)
            plant = plants[geometry]
            frames = robot_frames(scenario, robot, plant)
            if len(frames) >= 2:
                topology, source = TreeTopology.FromPlant(plant, frames), "scenario frames"
            else:
                try:
                    topology, source = TreeTopology.FromPlant(plant), "default"
                except ValueError:
                    continue  # no default effector: not a tree this section can describe
                if len(topology.effectors) < 2:
                    continue
            key = (geometry, topology.effectors)
            if key not in models:
                models[key] = TreeModel(robot=robot, topology=topology, scenarios=[], effectors_from=source)
            if name not in models[key].scenarios:
                models[key].scenarios.append(name)
    return list(models.values())


# --------------------------------------------------------------------------------------------
# The topology as a tree.


@dataclasses.dataclass(frozen=True)
class TreeEdge:
    """A joint of the drawing: from `parent` (nearer the world) to `child` (body labels)."""

    parent: str
    child: str
    joint: str
    type_name: str
    velocity_indices: tuple[int, ...]

    @property
    def mobile(self) -> bool:
        return len(self.velocity_indices) > 0


@dataclasses.dataclass
class TreeLayout:
    """Positions of the bodies (x: column, depth: joints from the world) and the joints between them."""

    position: dict[str, tuple[float, int]]
    edges: list[TreeEdge]
    children: dict[str, list[str]]
    world: str

    @property
    def depth(self) -> int:
        return max(d for _, d in self.position.values())

    @property
    def leaves(self) -> int:
        return sum(1 for body in self.position if not self.children[body])


def _body_labels(plant) -> list[str]:
    """Body names by BodyIndex, scoped where a name repeats (as TreeTopology labels them)."""
    bodies = [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())]
    names = [b.name() for b in bodies]
    return [b.name() if names.count(b.name()) == 1 else b.scoped_name().get_full() for b in bodies]


def tree_layout(topology: TreeTopology) -> TreeLayout:
    """Walks the topology's plant from the world outwards (as TreeTopology does) and places every
    body: each leaf a column of its own in depth-first order, every other body centred over its
    first and last child, one row per joint from the world."""
    plant = topology.plant
    labels = _body_labels(plant)
    world = int(plant.world_body().index())
    adjacency: dict[int, list[tuple[int, int]]] = {i: [] for i in range(plant.num_bodies())}
    for j in sorted(int(j) for j in plant.GetJointIndices()):
        joint = plant.get_joint(JointIndex(j))
        a, b = int(joint.parent_body().index()), int(joint.child_body().index())
        adjacency[a].append((j, b))
        adjacency[b].append((j, a))
    children: dict[int, list[int]] = {i: [] for i in adjacency}
    edges = []
    seen = {world}
    order = [world]
    for body in order:
        for j, other in adjacency[body]:
            if other in seen:
                continue
            seen.add(other)
            order.append(other)
            children[body].append(other)
            joint = plant.get_joint(JointIndex(j))
            velocities = tuple(range(joint.velocity_start(), joint.velocity_start() + joint.num_velocities()))
            edges.append(TreeEdge(labels[body], labels[other], joint.name(), joint.type_name(), velocities))
    position: dict[str, tuple[float, int]] = {}
    next_column = [0]

    def place(body: int, depth: int) -> float:
        if not children[body]:
            x = float(next_column[0])
            next_column[0] += 1
        else:
            xs = [place(child, depth + 1) for child in children[body]]
            x = 0.5 * (xs[0] + xs[-1])
        position[labels[body]] = (x, depth)
        return x

    place(world, 0)
    return TreeLayout(
        position=position,
        edges=edges,
        children={labels[b]: [labels[c] for c in cs] for b, cs in children.items() if b in seen},
        world=labels[world],
    )


def shared_joint_names(topology: TreeTopology) -> set[str]:
    """Mobile joints on the chains of two or more effectors (the trunk)."""
    counts: dict[str, int] = {}
    for name in topology.effectors:
        for joint in topology.submodel(name).joint_names:
            counts[joint] = counts.get(joint, 0) + 1
    return {joint for joint, count in counts.items() if count > 1}


def index_ranges(indices) -> str:
    """'0-2, 5' for (0, 1, 2, 5)."""
    indices = sorted(indices)
    parts, start = [], None
    for k, i in enumerate(indices):
        if start is None:
            start = i
        if k + 1 == len(indices) or indices[k + 1] != i + 1:
            parts.append(f"{start}" if start == i else f"{start}-{i}")
            start = None
    return ", ".join(parts)


def _joint_label(edge: TreeEdge) -> str:
    kind = JOINT_ABBREVIATIONS.get(edge.type_name, edge.type_name)
    return f"{edge.joint} ({kind}, v[{index_ranges(edge.velocity_indices)}])"


@dataclasses.dataclass
class TopologyDrawing:
    """What `draw_topology` drew: a text artist per body, a line per joint, a label per mobile joint."""

    boxes: dict[str, object]
    lines: dict[str, object]
    labels: dict[str, object]
    roles: dict[str, str]


def body_roles(topology: TreeTopology, layout: TreeLayout) -> dict[str, str]:
    """Each body's role in the drawing: world, root, branching, effector, chain (on an effector's
    chain) or off chain (a leaf that is not an effector, and what carries only such leaves)."""
    effector_bodies = {topology.submodel(e).body for e in topology.effectors}
    on_chain = {b for e in topology.effectors for b in topology.submodel(e).bodies}
    branching = {b.body for b in topology.branching}
    roles = {}
    for body in layout.position:
        if body == layout.world:
            roles[body] = "world"
        elif body in effector_bodies:
            roles[body] = "effector"
        elif body in branching:
            roles[body] = "branching"
        elif body == topology.root:
            roles[body] = "root"
        elif body in on_chain:
            roles[body] = "chain"
        else:
            roles[body] = "off chain"
    return roles


ROLE_COLORS = {
    "world": WORLD_COLOR,
    "root": ROOT_COLOR,
    "branching": BRANCHING_COLOR,
    "effector": EFFECTOR_COLOR,
    "chain": BODY_COLOR,
    "off chain": OFF_CHAIN_COLOR,
}


def draw_topology(axes, topology: TreeTopology, *, height_inches: float, width_inches: float) -> TopologyDrawing:
    """Draws the tree into `axes` (whose size on the page is given, to choose the font size).

    Bodies are boxes filled by role (`body_roles`: the root, branching bodies and end effectors
    highlighted); mobile joints are solid edges labelled `name (R|P|type, v[i])`, thick red when
    two or more effectors share them; welds are dashed and unlabelled.
    """
    layout = tree_layout(topology)
    roles = body_roles(topology, layout)
    shared = shared_joint_names(topology)
    rows, columns = layout.depth + 1, max(layout.leaves, 1)
    row_points = height_inches * 72.0 / rows
    column_points = width_inches * 72.0 / columns
    longest = max(len(body) for body in layout.position)
    # A body's box spans about 0.62 em per character; a column holds its box and a joint's label.
    fontsize = float(np.clip(min(row_points / 3.2, column_points / (0.62 * 1.5 * longest)), 4.0, 9.0))
    axes.set_xlim(-0.5, columns - 0.5)
    axes.set_ylim(-(rows - 1) - 0.5, 0.5)
    axes.set_axis_off()
    effector_frames = {}
    for name in topology.effectors:
        body = topology.submodel(name).body
        if name != body:
            effector_frames.setdefault(body, []).append(name)
    boxes, lines, labels = {}, {}, {}
    for body, (x, depth) in layout.position.items():
        text = body + "".join(f"\n-> {frame}" for frame in effector_frames.get(body, []))
        role = roles[body]
        boxes[body] = axes.text(
            x,
            -depth,
            text,
            ha="center",
            va="center",
            fontsize=fontsize,
            zorder=3,
            color="0.45" if role == "off chain" else "black",
            fontweight="bold" if role in ("root", "branching", "effector") else "normal",
            bbox=dict(
                boxstyle="round,pad=0.3",
                facecolor=ROLE_COLORS[role],
                edgecolor="0.5" if role == "off chain" else "black",
                linewidth=0.7,
                linestyle="--" if role == "world" else "-",
            ),
        )
    for edge in layout.edges:
        (x0, d0), (x1, d1) = layout.position[edge.parent], layout.position[edge.child]
        is_shared = edge.joint in shared
        lines[edge.joint] = axes.plot(
            [x0, x1],
            [-d0, -d1],
            zorder=1,
            color=SHARED_JOINT_COLOR if is_shared else ("black" if edge.mobile else "0.4"),
            linestyle="-" if edge.mobile else (0, (3, 2)),
            linewidth=2.2 if is_shared else 1.0,
        )[0]
        if edge.mobile:
            # Beside the edge, on its outer side; a slanted edge's label nearer its child, where the
            # edges that leave one branching body are farther apart.
            right = x1 >= x0
            f = 0.5 if x1 == x0 else 0.72
            labels[edge.joint] = axes.annotate(
                _joint_label(edge),
                xy=(x0 + f * (x1 - x0), -(d0 + f * (d1 - d0))),
                xytext=(4 if right else -4, 0),
                textcoords="offset points",
                ha="left" if right else "right",
                va="center",
                zorder=2,
                fontsize=0.85 * fontsize,
                color=SHARED_JOINT_COLOR if is_shared else "0.15",
            )
    return TopologyDrawing(boxes=boxes, lines=lines, labels=labels, roles=roles)


def topology_legend_handles() -> list:
    """Legend entries of `draw_topology`'s colours and line styles."""
    return [
        Patch(facecolor=ROOT_COLOR, edgecolor="black", label="root (joined to the world)"),
        Patch(facecolor=BRANCHING_COLOR, edgecolor="black", label="branching body"),
        Patch(facecolor=EFFECTOR_COLOR, edgecolor="black", label="end effector (-> a frame on that body)"),
        Patch(facecolor=OFF_CHAIN_COLOR, edgecolor="0.5", label="on no effector's chain"),
        Line2D(
            [],
            [],
            color="black",
            linewidth=1.0,
            label="mobile joint: name (R revolute, P prismatic, v[i] its velocities)",
        ),
        Line2D([], [], color=SHARED_JOINT_COLOR, linewidth=2.2, label="joint shared by several effectors (trunk)"),
        Line2D([], [], color="0.4", linestyle=(0, (3, 2)), linewidth=1.0, label="weld (no velocity)"),
    ]


def draw_jacobian_blocks(axes, topology: TreeTopology, *, fontsize: float = 8.0) -> list[list[str]]:
    """The stacked Jacobian [J_1; ...; J_k] as blocks: a row of 6 per effector, a column per group
    of velocities shared by the same effectors (widths in proportion to their count); J where the
    block is structurally nonzero, 0 where it is exactly zero. Returns the cells drawn, row by row."""
    blocks = topology.column_blocks()
    effectors = topology.effectors
    widths = [max(len(b.velocity_indices), 1) for b in blocks]
    total = float(sum(widths))
    minimum = 0.12 * total  # a one-column block stays wide enough for its label
    widths = [max(w, minimum) for w in widths]
    edges = np.concatenate([[0.0], np.cumsum(widths)])
    cells = []
    for i, name in enumerate(effectors):
        row = []
        for k, block in enumerate(blocks):
            nonzero = name in block.effectors
            axes.add_patch(
                Rectangle(
                    (edges[k], -(i + 1)),
                    widths[k],
                    1.0,
                    facecolor=JACOBIAN_COLOR if nonzero else "white",
                    edgecolor="black",
                    linewidth=0.8,
                )
            )
            label = "J" if nonzero else "0"
            axes.text(
                0.5 * (edges[k] + edges[k + 1]),
                -(i + 0.5),
                f"{label}\n6x{len(block.velocity_indices)}",
                ha="center",
                va="center",
                fontsize=fontsize,
                fontweight="bold" if nonzero else "normal",
                color="black" if nonzero else "0.45",
            )
            row.append(label)
        cells.append(row)
        axes.text(-0.02 * total, -(i + 0.5), name, ha="right", va="center", fontsize=fontsize)
    for k, block in enumerate(blocks):
        axes.text(
            0.5 * (edges[k] + edges[k + 1]),
            0.08,
            f"v[{index_ranges(block.velocity_indices)}]",
            ha="center",
            va="bottom",
            fontsize=fontsize,
        )
    axes.set_xlim(edges[0], edges[-1])
    axes.set_ylim(-len(effectors), 0)
    axes.set_axis_off()
    return cells
