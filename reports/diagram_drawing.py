"""Drawings of a Diagram for the report: Graphviz's `dot` when installed, else matplotlib.

`render_graphviz` runs `dot -Tpng` on `Diagram.GetGraphvizString`. `draw_block_diagram` draws the
same structure without Graphviz: the diagram's subsystems as boxes in topological layers (left to
right, feedback edges drawn back right to left), one arrow per connection from
`Diagram.connection_map()`, labelled with the input port it feeds.
"""

from __future__ import annotations

import dataclasses
import io
import re
import subprocess

import numpy as np
from matplotlib.image import imread
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

GRAPHVIZ_DPI = 100  # port names ~13 px tall: sharp under zoom, as the PDF holds the pixels (add_image)
GRAPHVIZ_TIMEOUT = 60.0  # s; a diagram of a few dozen systems renders in well under a second


@dataclasses.dataclass(frozen=True)
class Connection:
    """One connection of a Diagram: output `source.output_port` feeds `destination.input_port`."""

    source: str
    output_port: str
    destination: str
    input_port: str


@dataclasses.dataclass(frozen=True)
class DiagramStructure:
    """The subsystems of a Diagram (name -> class name, in the Diagram's order) and its connections."""

    systems: dict[str, str]
    connections: list[Connection]


@dataclasses.dataclass(frozen=True)
class BlockDrawing:
    """What `draw_block_diagram` drew: the boxes (system name -> patch) and the arrows."""

    boxes: dict[str, FancyBboxPatch]
    arrows: list[FancyArrowPatch]
    layers: dict[str, int]


def class_name(system) -> str:
    """The class name without pydrake's template suffix: `MultibodyPlant_[float]` -> `MultibodyPlant`."""
    return re.sub(r"_\[.*\]$", "", type(system).__name__)


def diagram_structure(diagram) -> DiagramStructure:
    """The subsystems and connections of `diagram` (one level deep)."""
    systems = {system.get_name(): class_name(system) for system in diagram.GetSystems()}
    connections = []
    for (destination, input_index), (source, output_index) in diagram.connection_map().items():
        connections.append(
            Connection(
                source=source.get_name(),
                output_port=source.get_output_port(int(output_index)).get_name(),
                destination=destination.get_name(),
                input_port=destination.get_input_port(int(input_index)).get_name(),
            )
        )
    order = {name: i for i, name in enumerate(systems)}
    connections.sort(key=lambda c: (order[c.source], c.output_port, order[c.destination], c.input_port))
    return DiagramStructure(systems=systems, connections=connections)


def render_graphviz(diagram, *, dot: str, max_depth: int = 1) -> np.ndarray:
    """The diagram rendered by Graphviz (`dot` is the executable's path), as an RGBA image array.

    Raises:
        RuntimeError: `dot` failed or timed out; the message carries its first line of stderr.
    """
    source = diagram.GetGraphvizString(max_depth=max_depth)
    try:
        completed = subprocess.run(
            [dot, "-Tpng", f"-Gdpi={GRAPHVIZ_DPI}"],
            input=source.encode(),
            capture_output=True,
            timeout=GRAPHVIZ_TIMEOUT,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as error:
        raise RuntimeError(f"{dot} -Tpng failed: {error}") from None
    if completed.returncode != 0 or not completed.stdout:
        message = completed.stderr.decode(errors="replace").strip().splitlines()
        raise RuntimeError(f"{dot} -Tpng exited with status {completed.returncode}: {message[0] if message else ''}")
    return imread(io.BytesIO(completed.stdout), format="png")


def topological_layers(structure: DiagramStructure) -> tuple[dict[str, int], set[tuple[str, str]]]:
    """Layer (column) of every system and the set of feedback edges (source, destination).

    A depth-first search from the systems nobody feeds (then from the rest, in the Diagram's order)
    marks the edges that close a cycle as feedback; on the remaining acyclic graph each system's
    layer is the length of the longest path reaching it.
    """
    names = list(structure.systems)
    successors = {name: [] for name in names}
    indegree = {name: 0 for name in names}
    for c in structure.connections:
        if c.destination not in successors[c.source]:
            successors[c.source].append(c.destination)
            indegree[c.destination] += 1
    feedback = set()
    state = dict.fromkeys(names, 0)  # 0 unvisited, 1 on the stack, 2 done
    roots = [n for n in names if indegree[n] == 0] + [n for n in names if indegree[n] > 0]
    for root in roots:
        if state[root]:
            continue
        stack = [(root, iter(successors[root]))]
        state[root] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
            elif state[child] == 1:
                feedback.add((node, child))
            elif state[child] == 0:
                state[child] = 1
                stack.append((child, iter(successors[child])))
    layer = dict.fromkeys(names, 0)
    forward = {n: [m for m in successors[n] if (n, m) not in feedback] for n in names}
    remaining = {n: 0 for n in names}
    for n in names:
        for m in forward[n]:
            remaining[m] += 1
    ready = [n for n in names if remaining[n] == 0]
    while ready:
        node = ready.pop(0)
        for m in forward[node]:
            layer[m] = max(layer[m], layer[node] + 1)
            remaining[m] -= 1
            if remaining[m] == 0:
                ready.append(m)
    return layer, feedback


def _order_within_layers(structure: DiagramStructure, layer: dict[str, int]) -> dict[str, float]:
    """Vertical slot of each system: the Diagram's order, then two barycentre sweeps."""
    names = list(structure.systems)
    columns: dict[int, list[str]] = {}
    for name in names:
        columns.setdefault(layer[name], []).append(name)
    position = {}
    for members in columns.values():
        for i, name in enumerate(members):
            position[name] = float(i)
    neighbours = {name: [] for name in names}
    for c in structure.connections:
        neighbours[c.destination].append(c.source)
        neighbours[c.source].append(c.destination)
    for _ in range(2):
        for column in sorted(columns):
            members = columns[column]

            def barycentre(name, column=column):
                others = [position[m] for m in neighbours[name] if layer[m] != column]
                return float(np.mean(others)) if others else position[name]

            members.sort(key=lambda name: (barycentre(name), position[name]))
            for i, name in enumerate(members):
                position[name] = float(i)
    # Centre every column on the tallest one.
    tallest = max(len(m) for m in columns.values())
    for members in columns.values():
        shift = 0.5 * (tallest - len(members))
        for name in members:
            position[name] += shift
    return position


def _split_name(name: str, width: int) -> list[str]:
    """`name` in lines of at most about `width` characters, broken after underscores."""
    lines, current = [], ""
    for piece in re.findall(r"[^_]+_?|_", name):
        if current and len(current) + len(piece) > width:
            lines.append(current)
            current = ""
        current += piece
    return lines + [current] if current else lines


def draw_block_diagram(axes, structure: DiagramStructure, *, fontsize: float = 7.0) -> BlockDrawing:
    """Draws `structure` into `axes` (boxes in layers, arrows per connection) without Graphviz.

    Text shrinks below `fontsize` (points) where a system's name would not fit its box.
    """
    layer, feedback = topological_layers(structure)
    slot = _order_within_layers(structure, layer)
    box_width, box_height = 1.2, 0.6
    column_step, row_step = 2.0, 0.9
    centres = {name: (layer[name] * column_step, -slot[name] * row_step) for name in structure.systems}
    xs = [x for x, _ in centres.values()]
    ys = [y for _, y in centres.values()]
    axes.set_xlim(min(xs) - 0.9 * box_width, max(xs) + 0.9 * box_width)
    axes.set_ylim(min(ys) - box_height - 0.6, max(ys) + box_height + 0.3)
    axes.set_axis_off()
    # Points per data unit, to fit the text into the boxes.
    figure_width, figure_height = axes.figure.get_size_inches()
    position = axes.get_position()
    points_x = position.width * figure_width * 72.0 / (axes.get_xlim()[1] - axes.get_xlim()[0])
    points_y = position.height * figure_height * 72.0 / (axes.get_ylim()[1] - axes.get_ylim()[0])
    labels = {name: _split_name(name, 16) for name in structure.systems}
    widest = max((len(line) for lines in labels.values() for line in lines), default=1)
    tallest = max((len(lines) for lines in labels.values()), default=1) + 1
    text_size = min(
        fontsize, 0.9 * box_width * points_x / (0.62 * widest), 0.8 * box_height * points_y / (1.3 * tallest)
    )
    widest_class = max((len(kind) for kind in structure.systems.values()), default=1)
    class_size = min(0.8 * text_size, 0.92 * box_width * points_x / (0.58 * widest_class))
    port_size = max(0.7 * text_size, 3.0)
    boxes = {}
    for name, kind in structure.systems.items():
        x, y = centres[name]
        box = FancyBboxPatch(
            (x - box_width / 2, y - box_height / 2),
            box_width,
            box_height,
            boxstyle="round,pad=0.02,rounding_size=0.05",
            facecolor="#eef3fb",
            edgecolor="#2b4c7e",
            linewidth=0.8,
        )
        axes.add_patch(box)
        boxes[name] = box
        axes.text(
            x,
            y + 0.08,
            "\n".join(labels[name]),
            ha="center",
            va="center",
            fontsize=text_size,
            fontweight="bold",
            linespacing=1.1,
        )
        axes.text(x, y - box_height / 2 + 0.1, kind, ha="center", va="center", fontsize=class_size, color="0.3")
    # Spread the ends of a system's arrows along its left (inputs) and right (outputs) edges.
    inputs = {name: [] for name in structure.systems}
    outputs = {name: [] for name in structure.systems}
    for c in structure.connections:
        if c.input_port not in inputs[c.destination]:
            inputs[c.destination].append(c.input_port)
        if c.output_port not in outputs[c.source]:
            outputs[c.source].append(c.output_port)

    def end(name, ports, port, side):
        x, y = centres[name]
        k, count = ports[name].index(port), len(ports[name])
        return x + side * box_width / 2, y + box_height / 2 - (k + 1) * box_height / (count + 1)

    arrows = []
    for c in structure.connections:
        start = end(c.source, outputs, c.output_port, +1)
        finish = end(c.destination, inputs, c.input_port, -1)
        is_feedback = (c.source, c.destination) in feedback or layer[c.destination] <= layer[c.source]
        arrow = FancyArrowPatch(
            start,
            finish,
            arrowstyle="-|>",
            mutation_scale=7,
            linewidth=0.7,
            color="#b03a2e" if is_feedback else "0.2",
            linestyle="--" if is_feedback else "-",
            connectionstyle="arc3,rad=-0.3" if is_feedback else "arc3,rad=0.0",
            shrinkA=0,
            shrinkB=0,
        )
        axes.add_patch(arrow)
        arrows.append(arrow)
        axes.text(
            finish[0] - 0.03, finish[1] + 0.01, c.input_port, ha="right", va="bottom", fontsize=port_size, color="0.25"
        )
    return BlockDrawing(boxes=boxes, arrows=arrows, layers=layer)
