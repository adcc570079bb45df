"""The PDF report: its pages, its metrics table, the drawing without Graphviz, the atomic write."""

import json
import math
import pathlib
import re
import shutil
import zlib

import pytest

from opspace.diagrams.builder import build_diagram
from opspace.diagrams.scenario import builtin_scenarios, load_scenario
from opspace.reports import context as report_context
from opspace.reports import report
from opspace.reports.diagram_drawing import diagram_structure, draw_block_diagram, topological_layers
from opspace.reports.pages import text_page
from opspace.reports.report import REPORT_FILE, Section, build_report
from opspace.reports.sections import redundancy as redundancy_section
from opspace.reports.sections import scenario as scenario_section
from opspace.reports.sections import singularity as singularity_section

SHORT = ["duration=0.3"]  # enough for every page to have data; keeps each run well under a second
PAGES_PER_SCENARIO = 5  # overview and drawing, tracking (path, errors, force), joint positions, torques, metrics
TITLE_PAGES = 1
RATE_STUDY_PAGES = 1


def page_count(path) -> int:
    """Page objects in the PDF (`/Type /Page`, not the `/Type /Pages` tree root)."""
    return len(re.findall(rb"/Type\s*/Page(?![A-Za-z])", path.read_bytes()))


def _unescape(literal: bytes) -> bytes:
    return re.sub(
        rb"\\([nrtbf()\\]|[0-7]{1,3})", lambda m: _ESCAPES.get(m.group(1)) or bytes([int(m.group(1), 8)]), literal
    )


_ESCAPES = {b"n": b"\n", b"r": b"\r", b"t": b"\t", b"b": b"\b", b"f": b"\f", b"(": b"(", b")": b")", b"\\": b"\\"}


def pdf_text_runs(path) -> list[str]:
    """The text of every BT…ET block of the PDF's content streams, in drawing order.

    matplotlib's PDF backend (Type 3 fonts, its default) writes each Text artist as one BT…ET block
    of literal strings of character codes, split where it kerns; for ASCII text, joining a block's
    strings gives the drawn text. Tables draw their cells row by row.
    """
    runs = []
    for stream in re.findall(rb"stream\r?\n(.*?)endstream", path.read_bytes(), re.S):
        try:
            content = zlib.decompressobj().decompress(stream)
        except zlib.error:
            continue
        if b"Tf" not in content:
            continue
        for block in re.findall(rb"\bBT\b(.*?)\bET\b", content, re.S):
            strings = re.findall(rb"\(((?:\\.|[^\\)])*)\)", block, re.S)
            runs.append(b"".join(_unescape(s) for s in strings).decode("latin-1"))
    return runs


def table_values(runs: list[str], key: str) -> list[str]:
    """The cells that follow a cell reading `key` and hold a JSON number: the metrics.json values."""
    values = []
    for i, text in enumerate(runs[:-1]):
        if text == key:
            try:
                json.loads(runs[i + 1])
            except ValueError:
                continue
            values.append(runs[i + 1])
    return values


def same(a, b) -> bool:
    return (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)) or a == b


@pytest.mark.slow
def test_report_of_one_short_scenario(tmp_path):
    path = build_report(
        out_dir=tmp_path,
        scenarios=["puma_free_motion"],
        overrides=SHORT,
        rate_study=True,
        redundancy_study=False,
        held_object_study=False,
        tree_study=False,
        robustness_study=False,
        singularity_study=False,
    )
    assert path == tmp_path / REPORT_FILE
    assert path.read_bytes().startswith(b"%PDF")
    assert page_count(path) == TITLE_PAGES + PAGES_PER_SCENARIO + RATE_STUDY_PAGES
    for folder in ["puma_free_motion", *(f"two_level/estimator_rate_{rate}" for rate in (1000, 200, 50, 10))]:
        for name in ("scenario.yaml", "log.npz", "metrics.json"):
            assert (tmp_path / folder / name).is_file(), f"{folder}/{name}"
    # The metrics table shows metrics.json's values exactly (as json writes them).
    metrics = json.loads((tmp_path / "puma_free_motion" / "metrics.json").read_text())
    runs = pdf_text_runs(path)
    for key, value in metrics.items():
        shown = table_values(runs, key)
        assert len(shown) == 1, (key, shown)
        assert same(json.loads(shown[0]), value), (key, shown[0], value)
    assert any(text.startswith("git commit: ") for text in runs)
    # The overview page links the scenario's Meshcat replay, relative to the PDF.
    assert (tmp_path / "puma_free_motion" / "replay.html").is_file()
    assert b"/URI (puma_free_motion/replay.html)" in path.read_bytes()
    # The rate study ran at the fixed servo rate and the rates asked for.
    for rate in (1000, 200, 50, 10):
        resolved = load_scenario(str(tmp_path / "two_level" / f"estimator_rate_{rate}" / "scenario.yaml"))
        assert resolved.estimator.rate == rate
        assert resolved.servo.rate == 1000.0


@pytest.mark.parametrize("name", list(builtin_scenarios()))
@pytest.mark.slow
def test_report_pages_of_every_builtin_scenario(tmp_path, name):
    path = build_report(
        out_dir=tmp_path,
        scenarios=[name],
        overrides=SHORT,
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
        tree_study=False,
        robustness_study=False,
        singularity_study=False,
    )
    assert page_count(path) == TITLE_PAGES + PAGES_PER_SCENARIO
    metrics = json.loads((tmp_path / name / "metrics.json").read_text())
    runs = pdf_text_runs(path)
    for key, value in metrics.items():
        (shown,) = table_values(runs, key)
        assert same(json.loads(shown), value), (key, shown, value)


@pytest.mark.slow
def test_drawing_without_graphviz(tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name, *args, **kwargs: None)

    def no_graphviz(*args, **kwargs):
        raise AssertionError("render_graphviz called although dot is absent")

    monkeypatch.setattr(scenario_section, "render_graphviz", no_graphviz)
    path = build_report(
        out_dir=tmp_path,
        scenarios=["puma_free_motion"],
        overrides=["duration=0.1"],
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
        tree_study=False,
        robustness_study=False,
        singularity_study=False,
    )
    assert page_count(path) == TITLE_PAGES + PAGES_PER_SCENARIO
    text = " ".join(pdf_text_runs(path))
    assert "Graphviz (dot) was not available" in text


def test_block_diagram_drawing_has_a_box_per_system_and_an_arrow_per_connection():
    from matplotlib.figure import Figure

    diagram = build_diagram(scenario=load_scenario("puma_free_motion")).diagram
    structure = diagram_structure(diagram)
    assert set(structure.systems) == {system.get_name() for system in diagram.GetSystems()}
    assert len(structure.connections) == len(diagram.connection_map())
    drawing = draw_block_diagram(Figure().add_subplot(), structure)
    assert set(drawing.boxes) == set(structure.systems)
    assert len(drawing.arrows) == len(structure.connections)
    layers, feedback = topological_layers(structure)
    # Every connection that is not feedback runs left to right.
    for c in structure.connections:
        if (c.source, c.destination) not in feedback:
            assert layers[c.source] < layers[c.destination], c
    assert layers["desired_motion_0"] < layers["servo"]


def _failing_builder(context):
    def pages(context, number):
        yield text_page("a page before the failure", ["text"])
        raise RuntimeError("section failed")

    return [Section(title="failing", pages=pages)]


def test_a_failing_section_leaves_no_pdf(tmp_path, monkeypatch):
    monkeypatch.setattr(report, "SECTIONS", [*report.SECTIONS, _failing_builder])
    with pytest.raises(RuntimeError, match="section failed"):
        build_report(
            out_dir=tmp_path,
            scenarios=[],
            rate_study=False,
            redundancy_study=False,
            held_object_study=False,
            tree_study=False,
            robustness_study=False,
            singularity_study=False,
        )
    assert list(tmp_path.iterdir()) == []


def test_a_failing_section_keeps_the_previous_pdf(tmp_path, monkeypatch):
    previous = b"%PDF-1.4 the previous report\n"
    (tmp_path / REPORT_FILE).write_bytes(previous)
    monkeypatch.setattr(report, "SECTIONS", [*report.SECTIONS, _failing_builder])
    with pytest.raises(RuntimeError, match="section failed"):
        build_report(
            out_dir=tmp_path,
            scenarios=[],
            rate_study=False,
            redundancy_study=False,
            held_object_study=False,
            tree_study=False,
            robustness_study=False,
            singularity_study=False,
        )
    assert (tmp_path / REPORT_FILE).read_bytes() == previous
    assert [p.name for p in tmp_path.iterdir()] == [REPORT_FILE]


def test_unknown_scenario_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="'no_such_scenario' is not a built-in scenario"):
        build_report(
            out_dir=tmp_path,
            scenarios=["no_such_scenario"],
            rate_study=False,
            redundancy_study=False,
            held_object_study=False,
            tree_study=False,
            robustness_study=False,
            singularity_study=False,
        )
    assert not (tmp_path / REPORT_FILE).exists()


# --------------------------------------------------------------------------------------------
# The redundancy and macro/micro section.

DEXTROUS_SCENARIO = """\
description: planar macro/micro holding its tip while eq. (11)-(13) pull the micro joints to mid-range
duration: 1.0
robots:
- name: planar
  file: package://opspace_models/macro_micro/planar_macro_micro.urdf
  initial_positions: [0.3, 0.6, 0.6, 0.4, 1.2, -0.7]
operational_frames:
- frame: tool_tip
  directions: [wz, vx, vy]
estimator:
  rate: 1000.0
servo:
  rate: 1000.0
  tasks:
  - kp: [400.0]
    kv: [40.0]
  null_space_damping: 20.0
dextrous:
  joints: [micro_joint1, micro_joint2, micro_joint3]
  k_d: 0.5
"""
REDUNDANCY_SAMPLES = 100  # the report uses 1000; the statistics are checked, not their values


def cells_after(runs: list[str], label: str, count: int) -> list[str]:
    """The `count` table cells drawn after the one cell reading `label` (tables draw row by row)."""
    (index,) = [i for i, text in enumerate(runs) if text == label]
    return runs[index + 1 : index + 1 + count]


@pytest.mark.slow
def test_redundancy_section(tmp_path, monkeypatch):
    """Theorem 1 pages and tables, and a dextrous scenario run with and without eq. (11)-(13).

    No built-in scenario is needed: a temporary dextrous scenario is added to the built-ins. The
    tables must show what an independent computation from the study arrays and the runs' files gives.
    """
    import numpy as np

    import opspace.diagrams.scenario
    from opspace.reports.inertia_study import MACRO_MICRO_MODELS, theorem1_study

    name = "test_dextrous_planar"
    (tmp_path / "scenarios").mkdir()
    scenario_file = tmp_path / "scenarios" / f"{name}.yaml"
    scenario_file.write_text(DEXTROUS_SCENARIO)
    builtins = builtin_scenarios() | {name: scenario_file}
    monkeypatch.setattr(opspace.diagrams.scenario, "builtin_scenarios", lambda: dict(builtins))
    monkeypatch.setattr(report, "builtin_scenarios", lambda: dict(builtins))
    monkeypatch.setattr(report, "SECTIONS", [report.redundancy_sections])
    monkeypatch.setattr(redundancy_section, "REDUNDANCY_THEOREM1_SAMPLES", REDUNDANCY_SAMPLES)
    out = tmp_path / "out"
    # puma_free_motion has no dextrous section: it is not run.
    path = build_report(
        out_dir=out,
        scenarios=[name, "puma_free_motion"],
        overrides=["duration=0.3"],
        rate_study=False,
        robustness_study=False,
    )
    intro, theorem1_pages, statistics_page, pages_per_dextrous_scenario = 1, len(MACRO_MICRO_MODELS), 1, 2
    assert page_count(path) == TITLE_PAGES + intro + theorem1_pages + statistics_page + pages_per_dextrous_scenario
    assert not (out / "puma_free_motion").exists()
    without = out / "redundancy" / f"{name}_dextrous_null"
    for folder in (out / name, without):
        for file in ("scenario.yaml", "log.npz", "metrics.json"):
            assert (folder / file).is_file(), f"{folder}/{file}"
    assert load_scenario(str(out / name / "scenario.yaml")).dextrous is not None
    assert load_scenario(str(without / "scenario.yaml")).dextrous is None
    runs = pdf_text_runs(path)

    # Theorem 1 tables: recompute each study (same seeds) and its statistics with numpy.
    def shown(value: float) -> str:
        return f"{value:.6g}"

    for index, (model, spec) in enumerate(MACRO_MICRO_MODELS.items()):
        study = theorem1_study(**spec, samples=REDUNDANCY_SAMPLES, seed=report.REDUNDANCY_THEOREM1_SEED + index)
        saved = np.load(out / "redundancy" / f"theorem1_{pathlib.Path(spec['model_file']).stem}.npz")
        np.testing.assert_array_equal(saved["ratios"], study["ratios"])
        ratios, lower, eta = study["ratios"], study["lower_bounds"], study["eta"]
        inside = (ratios <= 1 + 1e-9) & (ratios >= lower * (1 - 1e-9))
        assert inside.all()
        summary = cells_after(runs, model, 8)
        assert summary[:3] == [str(REDUNDANCY_SAMPLES), str(int(study["rejected"])), "100 %"]
        assert summary[3:] == [
            shown(v)
            for v in (
                np.median(eta),
                np.percentile(eta, 95),
                eta.max(),
                np.median(study["eta_bound"]),
                np.percentile(study["eta_bound"], 95),
            )
        ]
        for k in range(ratios.shape[1]):
            row = cells_after(runs, f"{model}, k = {k + 1}", 7)
            nine = [f"{value:.9g}" for value in (ratios[:, k].min(), ratios[:, k].max(), lower[:, k].min())]
            assert row == [
                *nine,
                "100 %",
                shown(np.median(study["eigenvalues_macro"][:, k])),
                shown(np.median(study["eigenvalues_micro"][:, k])),
                shown(np.median(study["eigenvalues"][:, k])),
            ]
    statistics = json.loads((out / "redundancy" / "theorem1_statistics.json").read_text())
    assert set(statistics) == set(MACRO_MICRO_MODELS)

    # The dextrous comparison: metrics.json's values; the run without DextrousNullSpace has no
    # dextrous_* metrics, so they are measured from its log (the dextrous run's joints and centre).
    with_metrics = json.loads((out / name / "metrics.json").read_text())
    without_metrics = json.loads((without / "metrics.json").read_text())
    assert "dextrous_joint_margin_min" not in without_metrics
    lower_q, upper_q = np.array([-0.8, -0.5, -1.2]), np.array([0.8, 1.5, 1.2])  # models/README.md
    center = 0.5 * (lower_q + upper_q)
    with_log, without_log = np.load(out / name / "log.npz"), np.load(without / "log.npz")
    for metrics, log in ((with_metrics, with_log), (without_metrics, without_log)):
        q = log["q"][:, 3:6]  # micro_joint1..3
        measured = {
            "dextrous_joint_margin_min": float(np.min(np.minimum(q - lower_q, upper_q - q))),
            "dextrous_center_deviation_max": float(np.max(np.abs(q - center) / (0.5 * (upper_q - lower_q)))),
        }
        for key, value in measured.items():
            if key in metrics:  # run.py's value (the dextrous run): the same formula
                np.testing.assert_allclose(metrics[key], value, rtol=1e-12, err_msg=key)
            metrics.setdefault(key, value)
    for key in report.REDUNDANCY_METRICS:
        dextrous_value, _, null_value, _, _ = cells_after(runs, key, 5)
        assert same(json.loads(dextrous_value), with_metrics[key]), (key, dextrous_value)
        np.testing.assert_allclose(json.loads(null_value), without_metrics[key], rtol=1e-12, err_msg=key)
    # Dextrous dynamic coordination moved the micro joints toward mid-range; without it they stay.
    assert with_metrics["dextrous_center_deviation_max"] <= without_metrics["dextrous_center_deviation_max"]
    final_with = np.abs(with_log["q"][-1, 3:6] - center).sum()
    final_without = np.abs(without_log["q"][-1, 3:6] - center).sum()
    assert final_with < final_without
    text = " ".join(runs)
    for joint in ("micro_joint1", "micro_joint2", "micro_joint3"):
        assert f"{joint}: limits" in text


def test_redundancy_section_finds_the_builtin_dextrous_scenarios(tmp_path):
    names = list(builtin_scenarios())
    context = report.ReportContext(out_dir=tmp_path, scenario_names=names)
    expected = [name for name in names if load_scenario(name).dextrous is not None]
    assert report.dextrous_scenario_names(context) == expected
    assert [section.title for section in report.redundancy_sections(context)] == [
        "Redundancy and macro/micro manipulators"
    ]
    context.redundancy_study = False
    assert report.redundancy_sections(context) == []


# --------------------------------------------------------------------------------------------
# The held-object section.

HELD_OBJECT_SCENARIOS = ["dual_puma_object", "triple_planar_object"]
HELD_OBJECT_INTRO_PAGES = 1
HELD_OBJECT_PAGES_PER_SCENARIO = 5  # pose and internal wrenches, torques, effort, solve time, metrics
EFFORT_ROWS = ("QP (logged)", "equal split", "closed form")


def independent_efforts(folder):
    """Per logged tick, Σ (Γ/τ_limit)² of the logged torques, of the equal split and of the
    minimum-effort split without inequalities, and whether the equal split leaves an effort limit,
    from the run's scenario.yaml and log.npz with Drake's Jacobians and a numpy KKT solve (not
    reports.held_object_study's path: no CalcKinematics, no force_allocation)."""
    import numpy as np
    from pydrake.multibody.tree import JacobianWrtVariable

    from opspace.diagrams.robot import make_controller_plant, robot_instance
    from opspace.systems.operational_space import SPATIAL_DIRECTIONS

    scenario = load_scenario(str(folder / "scenario.yaml"))
    log = np.load(folder / "log.npz")
    plant = make_controller_plant(scenario.robots)
    context = plant.CreateDefaultContext()
    n = plant.num_velocities()
    limit = np.full(n, np.inf)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        limit[actuator.joint().velocity_start()] = actuator.effort_limit()
    weight = 1.0 / limit**2
    rows = [SPATIAL_DIRECTIONS.index(d) for d in scenario.object.directions]
    robots = {config.name: robot_instance(plant, config) for config in scenario.robots}
    grasps = [
        (plant.GetFrameByName(g.frame, robots[g.robot]), g.X_FO.GetDeterministicValue().translation())
        for g in scenario.object.grasps
    ]
    N, m = len(grasps), len(rows)
    logged, equal, closed, equal_over = [], [], [], []
    for q, tau, F_plus in zip(log["q"], log["tau"], log["operational_force"]):
        plant.SetPositions(context, q)
        J = [
            plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, frame, p_FO, plant.world_frame(), plant.world_frame()
            )[rows]
            for frame, p_FO in grasps
        ]
        logged.append(np.sum(weight * tau**2))
        Gamma = [J_i.T @ F_plus / N for J_i in J]
        equal.append(sum(np.sum(weight * G**2) for G in Gamma))
        equal_over.append(bool(np.any(np.abs(sum(Gamma)) > limit + 1e-4)))
        # min Σ F_iᵀ H_i F_i s.t. Σ F_i = F⊕: [2H Gᵀ; G 0] [F; λ] = [0; F⊕].
        K = np.zeros((m * N + m, m * N + m))
        for i, J_i in enumerate(J):
            K[i * m : (i + 1) * m, i * m : (i + 1) * m] = 2 * (J_i * weight) @ J_i.T
            K[i * m : (i + 1) * m, m * N :] = np.eye(m)
            K[m * N :, i * m : (i + 1) * m] = np.eye(m)
        F = np.linalg.solve(K, np.concatenate([np.zeros(m * N), F_plus]))[: m * N]
        closed.append(sum(np.sum(weight * (J_i.T @ F[i * m : (i + 1) * m]) ** 2) for i, J_i in enumerate(J)))
    return {
        "QP (logged)": np.array(logged),
        "equal split": np.array(equal),
        "closed form": np.array(closed),
        "equal_over": np.array(equal_over),
        "log": log,
        "scenario": scenario,
    }


@pytest.mark.slow
def test_held_object_section(tmp_path, monkeypatch):
    """The section alone on both held-object scenarios, shortened: its pages, and an effort table
    that shows what Drake's Jacobians and a KKT solve give from the runs' files."""
    import numpy as np

    monkeypatch.setattr(report, "SECTIONS", [report.held_object_sections])
    path = build_report(
        robustness_study=False,
        out_dir=tmp_path,
        scenarios=["puma_free_motion", *HELD_OBJECT_SCENARIOS],
        overrides=["duration=0.5"],
        rate_study=False,
        redundancy_study=False,
    )
    assert page_count(path) == TITLE_PAGES + HELD_OBJECT_INTRO_PAGES + HELD_OBJECT_PAGES_PER_SCENARIO * len(
        HELD_OBJECT_SCENARIOS
    )
    assert not (tmp_path / "puma_free_motion").exists()  # no object: not run
    runs = pdf_text_runs(path)

    # The effort tables, one per scenario in order: allocation label, then six cells (the legends
    # name the allocations too, followed by other text).
    def number_follows(i):
        try:
            float(runs[i + 1])
        except ValueError:
            return False
        return True

    starts = {label: [i for i, text in enumerate(runs) if text == label and number_follows(i)] for label in EFFORT_ROWS}
    for label in EFFORT_ROWS:
        assert len(starts[label]) == len(HELD_OBJECT_SCENARIOS), (label, starts[label])
    for k, name in enumerate(HELD_OBJECT_SCENARIOS):
        expected = independent_efforts(tmp_path / name)
        for label in EFFORT_ROWS:
            index = starts[label][k]
            mean, peak, torque_ticks, internal_ticks, either, _ = runs[index + 1 : index + 7]
            effort = expected[label]
            # Six significant digits are shown; J from Drake's own call agrees to rounding.
            np.testing.assert_allclose(float(mean), effort.mean(), rtol=1e-5, err_msg=f"{name} {label} mean")
            np.testing.assert_allclose(float(peak), effort.max(), rtol=1e-5, err_msg=f"{name} {label} max")
            if label == "equal split":
                assert int(torque_ticks) == int(expected["equal_over"].sum()), (name, torque_ticks)
            if label == "QP (logged)":
                assert (torque_ticks, internal_ticks, either) == ("0", "0", "0"), name
                # The logged internal wrenches are within the scenario's band (what the zero claims).
                allocator = expected["scenario"].allocator
                setpoint, bound = np.array(allocator.internal_setpoint), np.array(allocator.internal_bound)
                internal = expected["log"]["internal_wrench"]
                assert np.all(np.abs(internal - setpoint) <= bound + 1e-4), name
        # The closed form is the minimum effort without inequalities: never above the QP's.
        assert np.all(expected["closed form"] <= expected["QP (logged)"] * (1 + 1e-9) + 1e-12), name
    text = " ".join(runs)
    assert text.count("wall times of this machine") == len(HELD_OBJECT_SCENARIOS)
    for name in HELD_OBJECT_SCENARIOS:
        for file in ("scenario.yaml", "log.npz", "metrics.json"):
            assert (tmp_path / name / file).is_file(), f"{name}/{file}"


def test_held_object_section_finds_the_builtin_held_object_scenarios(tmp_path):
    names = list(builtin_scenarios())
    context = report.ReportContext(out_dir=tmp_path, scenario_names=names)
    expected = [name for name in names if load_scenario(name).object is not None]
    assert set(HELD_OBJECT_SCENARIOS) <= set(expected)
    assert report.held_object_scenario_names(context) == expected
    assert [section.title for section in report.held_object_sections(context)] == ["Several arms on one object"]
    context.held_object_study = False
    assert report.held_object_sections(context) == []
    no_object = report.ReportContext(out_dir=tmp_path, scenario_names=["puma_free_motion"])
    assert report.held_object_sections(no_object) == []


# --------------------------------------------------------------------------------------------
# The tree-structure section.

FIVE_LINK_TREE = "package://opspace_models/tree/five_link_tree.urdf"
TORSO_BIMANUAL = "package://opspace_models/tree/torso_bimanual.urdf"
TREE_MODEL_SCENARIOS = {FIVE_LINK_TREE: ["tree_five_link"], TORSO_BIMANUAL: ["torso_bimanual", "torso_bimanual_object"]}
TREE_INTRO_PAGES = 1
TREE_PAGES_PER_MODEL = 3  # topology and Jacobian blocks, operation counts, tracking (up to three scenarios)
TREE_COUNT_HEADER = ["model", "outputs", "raw: add", "raw: mul", "raw: sin/cos", "CSE: add", "CSE: mul", "CSE: sin/cos"]


def expected_count_cells(model_file: str) -> list[str]:
    """The operation-count table's cells, row by row (a model's name on its first row only), from
    `analyze_tree_kinematics` on the model as `opspace tree` loads it (default effectors), each
    count asked of the SymbolicKinematics directly."""
    from opspace.diagrams.tree import load_tree_plant
    from opspace.systems.expression_graph import OperationCount
    from opspace.systems.symbolic_kinematics import analyze_tree_kinematics
    from opspace.systems.topology import TreeTopology

    analysis = analyze_tree_kinematics(TreeTopology.FromPlant(load_tree_plant(model_file)))

    def numbers(kinematics_or_counts, part=None):
        if isinstance(kinematics_or_counts, tuple):
            raw, cse = kinematics_or_counts
        else:
            raw, cse = kinematics_or_counts.count(part=part, cse=False), kinematics_or_counts.count(part=part)
        return [
            str(n)
            for n in (
                raw.additions,
                raw.multiplications,
                raw.trigonometric,
                cse.additions,
                cse.multiplications,
                cse.trigonometric,
            )
        ]

    cells = []
    raw_sum, cse_sum = OperationCount(), OperationCount()
    for effector, kinematics in analysis.submodels.items():
        n = len(kinematics.velocity_indices)
        cells += [
            f"{effector} ({n} dof)",
            "pose (R, p)",
            *numbers(kinematics, "pose"),
            f"Jacobian 6x{n}",
            *numbers(kinematics, "jacobian"),
            "pose + Jacobian",
            *numbers(kinematics, "all"),
        ]
        raw_sum, cse_sum = raw_sum + kinematics.count(cse=False), cse_sum + kinematics.count()
    cells += ["sum of sub-models", "pose + Jacobian", *numbers((raw_sum, cse_sum))]
    tree = analysis.tree
    k, nv = len(tree.effectors), len(tree.velocity_indices)
    cells += [
        "whole tree",
        "pose (R, p)",
        *numbers(tree, "pose"),
        f"Jacobian {k} x 6x{nv}",
        *numbers(tree, "jacobian"),
        "pose + Jacobian",
        *numbers(tree, "all"),
    ]
    # Every angle of a revolute tree once in the whole tree's CSE: sin and cos of each of its nv joints.
    assert tree.count().trigonometric == 2 * nv
    return cells


@pytest.mark.slow
def test_tree_section(tmp_path, monkeypatch):
    """The section alone, shortened: its pages, the operation-count tables exactly as
    analyze_tree_kinematics counts, and each effector's largest error as the run's log gives it."""
    import numpy as np

    monkeypatch.setattr(report, "SECTIONS", [report.tree_sections])
    scenarios = ["puma_free_motion", *(name for names in TREE_MODEL_SCENARIOS.values() for name in names)]
    path = build_report(
        robustness_study=False,
        out_dir=tmp_path,
        scenarios=scenarios,
        overrides=["duration=0.5"],
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
    )
    assert page_count(path) == TITLE_PAGES + TREE_INTRO_PAGES + TREE_PAGES_PER_MODEL * len(TREE_MODEL_SCENARIOS)
    assert not (tmp_path / "puma_free_motion").exists()  # a serial arm: not run
    runs = pdf_text_runs(path)
    headers = [i for i in range(len(runs)) if runs[i : i + len(TREE_COUNT_HEADER)] == TREE_COUNT_HEADER]
    assert len(headers) == len(TREE_MODEL_SCENARIOS)
    for start, model_file in zip(headers, TREE_MODEL_SCENARIOS):
        expected = expected_count_cells(model_file)
        table = runs[start + len(TREE_COUNT_HEADER) : start + len(TREE_COUNT_HEADER) + len(expected)]
        assert table == expected, model_file
    text = " ".join(runs)
    for names in TREE_MODEL_SCENARIOS.values():
        for name in names:
            for file in ("scenario.yaml", "log.npz", "metrics.json"):
                assert (tmp_path / name / file).is_file(), f"{name}/{file}"
            # The legend's largest error of each task frame, from log.npz: ‖p_d − p‖ in the frame's
            # translational directions (the task frames are the world's here, Ω = I on them).
            scenario = load_scenario(str(tmp_path / name / "scenario.yaml"))
            log = np.load(tmp_path / name / "log.npz")
            error = (log["p_desired"] - log["p_measured"]).reshape(len(log["time"]), -1, 3)
            if scenario.object is not None:
                frames = [(f"object {scenario.object.name} (its point O)", scenario.object.directions)]
            else:
                frames = [(f.frame, f.directions) for f in scenario.operational_frames]
            assert error.shape[1] == len(frames)
            for k, (label, directions) in enumerate(frames):
                columns = ["xyz".index(d[1]) for d in directions if d.startswith("v")]
                peak = 1e3 * np.linalg.norm(error[:, k, columns], axis=1).max()
                assert re.search(re.escape(label) + r"[^:]*: max " + re.escape(f"{peak:.3g} mm"), text), (name, label)
    assert text.count("(chains part at ") == len(TREE_MODEL_SCENARIOS)  # one pair of effectors per model


@pytest.mark.slow
def test_tree_section_shares_the_scenario_runs(tmp_path, monkeypatch):
    """The tracking pages use the scenario's own run: one simulation for both sections."""
    calls = []
    run_scenario = report_context.run_scenario

    def counting(scenario, *args, **kwargs):
        calls.append(scenario.name)
        return run_scenario(scenario, *args, **kwargs)

    monkeypatch.setattr(report_context, "run_scenario", counting)
    monkeypatch.setattr(report, "SECTIONS", [report.scenario_sections, report.tree_sections])
    path = build_report(
        robustness_study=False,
        out_dir=tmp_path,
        scenarios=["tree_five_link"],
        overrides=SHORT,
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
    )
    assert page_count(path) == TITLE_PAGES + PAGES_PER_SCENARIO + TREE_INTRO_PAGES + TREE_PAGES_PER_MODEL
    assert calls == ["tree_five_link"]


def test_tree_section_finds_the_builtin_trees(tmp_path):
    names = list(builtin_scenarios())
    context = report.ReportContext(out_dir=tmp_path, scenario_names=names)
    models = report.tree_models(context)
    assert {model.file: model.scenarios for model in models} == TREE_MODEL_SCENARIOS
    for model in models:
        assert len(model.topology.effectors) == 2
        assert model.topology.shared_joints(*model.topology.effectors)
    assert [section.title for section in report.tree_sections(context)] == ["Tree-structure manipulators"]
    context.tree_study = False
    assert report.tree_sections(context) == []
    serial = report.ReportContext(out_dir=tmp_path, scenario_names=["puma_free_motion", "dual_puma_object"])
    assert report.tree_sections(serial) == []  # two arms, but each its own serial chain


def test_tree_drawing_has_a_box_per_body_and_a_line_per_joint():
    import numpy as np
    from matplotlib.figure import Figure
    from pydrake.multibody.tree import BodyIndex

    from opspace.diagrams.tree import load_tree_plant
    from opspace.reports.tree_study import draw_jacobian_blocks, draw_topology
    from opspace.systems.topology import TreeTopology

    plant = load_tree_plant(FIVE_LINK_TREE)
    topology = TreeTopology.FromPlant(plant)
    figure = Figure()
    drawing = draw_topology(figure.add_subplot(), topology, height_inches=5.0, width_inches=6.0)
    bodies = {plant.get_body(BodyIndex(i)).name() for i in range(plant.num_bodies())}
    assert set(drawing.boxes) == bodies and len(bodies) == plant.num_bodies()  # the world and every body
    joints = [plant.get_joint(j) for j in plant.GetJointIndices()]
    assert set(drawing.lines) == {j.name() for j in joints}
    assert set(drawing.labels) == {j.name() for j in joints if j.num_velocities() > 0}
    assert drawing.lines["trunk_joint"].get_linestyle() == "-"
    assert drawing.lines["left_tip_joint"].get_linestyle() != "-"  # a weld: dashed
    assert {body for body, role in drawing.roles.items() if role == "effector"} == {"left_tip", "right_tip"}
    assert {body for body, role in drawing.roles.items() if role == "branching"} == {"trunk"}
    cells = draw_jacobian_blocks(Figure().add_subplot(), topology)
    mask = topology.jacobian_mask()
    blocks = topology.column_blocks()
    for i in range(len(topology.effectors)):
        expected = ["J" if mask[6 * i, block.velocity_indices[0]] else "0" for block in blocks]
        assert cells[i] == expected
    assert np.array_equal(np.array(cells) == "J", [[True, True, False], [True, False, True]])


@pytest.mark.slow
def test_singularity_section_shows_the_saved_study_and_the_contact_loss_runs(tmp_path, monkeypatch):
    """The section's two tables show what its saved files hold: each arm's share of configurations
    where the bound acts (singularity/singularity_<k>.npz) and each contact-loss run's speed and
    peak force (its metrics.json), formatted as the tables format them."""
    import numpy as np

    from opspace.reports.singularity_study import load_studies

    monkeypatch.setattr(singularity_section, "SINGULARITY_SAMPLES", 100)
    path = build_report(
        out_dir=tmp_path,
        scenarios=["puma_surface_force", "puma_surface_drop"],
        overrides=SHORT,
        rate_study=False,
        redundancy_study=False,
        held_object_study=False,
        tree_study=False,
        robustness_study=False,
        singularity_study=True,
    )
    assert page_count(path) == TITLE_PAGES + 2 * PAGES_PER_SCENARIO + 2
    runs = pdf_text_runs(path)
    studies = load_studies(tmp_path / "singularity")
    assert len(studies) >= 2  # the PUMA and the UR5 (whose vendor file the tests hold), the iiwa
    for name, study in studies.items():
        assert int(study["samples"]) == 100
        assert f"{float(np.mean(study['bounded'])):.1%} of 100" in runs, name
    for label, name, overrides in report.CONTACT_LOSS_RUNS:
        folder = tmp_path / (f"singularity/{label.replace(' ', '_').replace(',', '')}" if overrides else name)
        metrics = json.loads((folder / "metrics.json").read_text())
        assert f"{metrics['force_direction_speed_max']:.3f}" in runs, label
        assert f"{metrics['force_measured_max']:.1f}" in runs, label


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not on PATH (.ci/run installs it with apt)")
def test_graphviz_drawing_is_embedded_at_its_own_resolution(tmp_path):
    """With dot on PATH the overview page shows Graphviz's drawing, port names included, and the
    PDF holds its pixels unresampled (the drawing is about 3x wider than the page: resampled to
    the figure's 100 dpi its 3.5-point port names would not survive a zoom)."""
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from opspace.reports.diagram_drawing import render_graphviz
    from opspace.reports.runs import ScenarioRun
    from opspace.reports.sections.scenario import diagram_drawing

    scenario = load_scenario("puma_free_motion")
    run = ScenarioRun(label="puma_free_motion", scenario=scenario, log={}, metrics={}, out_dir=tmp_path)
    diagram = run.model.diagram
    source = diagram.GetGraphvizString(max_depth=1)
    for port in ("estimated_state", "operational_model", "desired_motion", "generalized_force"):
        assert port in source, port  # Graphviz draws every port with its name
    image = render_graphviz(diagram, dot=shutil.which("dot"), max_depth=1)
    figure = Figure(figsize=(11.69, 8.27))
    caption = diagram_drawing(figure, run, rect=(0.05, 0.1, 0.9, 0.5))
    assert caption.startswith("The Diagram built from scenario.yaml, drawn by Graphviz dot")
    with PdfPages(tmp_path / "page.pdf") as pdf:
        pdf.savefig(figure)
    widths = [int(w) for w in re.findall(rb"/Width (\d+)", (tmp_path / "page.pdf").read_bytes())]
    assert image.shape[1] in widths, (image.shape, widths)
