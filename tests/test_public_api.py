"""What other modules use of a module is its public API: no private name crosses a module boundary.

Benchmarks, reports, examples and tests compose diagrams from `diagrams.builder`'s public steps
(`AddScenarioPlant`, `AddSimulatedStation`, `AddOperationalSpaceController`, `AddLoggers`,
`AddScenarioVisualizer`) and the systems' public ports, never from a `_private` helper.
"""

import ast
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PROJECT = ("systems", "diagrams", "reports", "models", "opspace")
MODULE_PRIVATE = r"\b(?:opspace\.)?(?:systems|diagrams|reports)\.\w+\._\w+"
FOLDERS = ("systems", "diagrams", "reports", "models", "tests", "benchmarks", "examples")


def sources():
    for folder in FOLDERS:
        yield from sorted((ROOT / folder).rglob("*.py"))


def project_module(module: str | None) -> bool:
    return bool(module) and module.split(".")[0] in PROJECT


def test_no_private_name_is_imported_from_another_module():
    private = []
    for path in sources():
        where = path.relative_to(ROOT)
        text = path.read_text()
        for node in ast.walk(ast.parse(text, filename=str(path))):
            if isinstance(node, ast.ImportFrom) and project_module(node.module):
                private += [f"{where}: from {node.module} import {a.name}" for a in node.names if a.name[0] == "_"]
        # `module._name` through an imported module object
        private += [f"{where}: {m}" for m in re.findall(MODULE_PRIVATE, text)]
    assert len(list(sources())) > 80  # the walk sees the project
    assert private == [], private


@pytest.mark.parametrize("name", ["puma_free_motion", "dual_puma_object"])
def test_build_diagram_is_its_public_steps(name):
    """The steps composed by hand give the same systems and the same simulation, bit for bit."""
    import numpy as np
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from opspace.diagrams.builder import AddLoggers, AddOperationalSpaceController, AddSimulatedStation, build_diagram
    from opspace.diagrams.scenario import load_scenario

    scenario = load_scenario(name, ["duration=0.05"])
    builder = DiagramBuilder()
    station = AddSimulatedStation(builder, scenario)
    controller = AddOperationalSpaceController(
        builder, scenario, state=station.measured_state, measured_wrench=station.measured_wrench
    )
    builder.Connect(controller.generalized_force, station.generalized_force)
    loggers = AddLoggers(builder, scenario, station=station, controller=controller)
    by_hand = builder.Build()
    built = build_diagram(scenario=scenario)
    names = sorted(system.get_name() for system in by_hand.GetSystems())
    assert names == sorted(system.get_name() for system in built.diagram.GetSystems())
    logs = []
    for diagram, sinks in ((by_hand, loggers), (built.diagram, built.loggers)):
        simulator = Simulator(diagram)
        simulator.AdvanceTo(scenario.duration)
        logs.append({key: sink.FindLog(simulator.get_context()).data() for key, sink in sinks.items()})
    assert logs[0].keys() == logs[1].keys()
    for key in logs[0]:
        np.testing.assert_array_equal(logs[0][key], logs[1][key], err_msg=key)
