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

The sections live in `reports/sections/`, one module per section (scenario pages, two-level
architecture, redundancy, held object, trees, singularities, robustness) and the title page; every
page reads the runs' folders (`reports/runs.py`), never the systems that simulated them.
"""

from __future__ import annotations

import datetime
import os
import pathlib
import secrets
from collections.abc import Sequence

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from pydrake.common.yaml import yaml_dump_typed

from opspace.diagrams.scenario import builtin_scenarios, load_scenario
from opspace.reports import robustness_study
from opspace.reports.context import ReportContext, Section, SectionBuilder
from opspace.reports.pages import stamp_footer
from opspace.reports.parallel_pages import shares_file_system, write_report_on_engine
from opspace.reports.runs import ScenarioRun, read_run
from opspace.reports.sections.common import METRIC_UNITS, metric_rows
from opspace.reports.sections.held_object import held_object_scenario_names, held_object_sections
from opspace.reports.sections.rate_study import RATE_STUDY_ESTIMATOR_RATES, rate_study_runs, rate_study_sections
from opspace.reports.sections.redundancy import (
    REDUNDANCY_DIR,
    REDUNDANCY_METRICS,
    REDUNDANCY_THEOREM1_SEED,
    REDUNDANCY_WITHOUT_DEXTROUS,
    dextrous_scenario_names,
    redundancy_sections,
)
from opspace.reports.sections.robustness import robustness_sections
from opspace.reports.sections.scenario import scenario_sections
from opspace.reports.sections.singularity import CONTACT_LOSS_RUNS, contact_loss_runs, singularity_sections
from opspace.reports.sections.title import REPORT_TITLE, title_page
from opspace.reports.sections.trees import tree_models, tree_sections

REPORT_FILE = "opspace_report.pdf"

__all__ = [
    "CONTACT_LOSS_RUNS",
    "METRIC_UNITS",
    "RATE_STUDY_ESTIMATOR_RATES",
    "REDUNDANCY_METRICS",
    "REDUNDANCY_THEOREM1_SEED",
    "REPORT_FILE",
    "SECTIONS",
    "ReportContext",
    "ScenarioRun",
    "Section",
    "build_report",
    "contact_loss_runs",
    "dextrous_scenario_names",
    "held_object_scenario_names",
    "held_object_sections",
    "metric_rows",
    "read_run",
    "redundancy_sections",
    "register_section_builder",
    "scenario_sections",
    "tree_models",
    "tree_sections",
]

# The report's sections, in order: each entry gives the sections it contributes to a context.
SECTIONS: list[SectionBuilder] = [
    scenario_sections,
    rate_study_sections,
    redundancy_sections,
    held_object_sections,
    tree_sections,
    singularity_sections,
    robustness_sections,
]


def register_section_builder(builder: SectionBuilder) -> SectionBuilder:
    """Appends a section builder to the report (usable as a decorator); the order is the report's."""
    SECTIONS.append(builder)
    return builder


def planned_runs(context: ReportContext) -> list[tuple[str, list[str], str | None]]:
    """(scenario, overrides, subdir) of every run the sections ask `context.run` for."""
    runs = [(name, [], None) for name in context.scenario_names]
    if context.rate_study:
        runs += rate_study_runs(context)
    if context.redundancy_study:
        for name in dextrous_scenario_names(context):
            runs.append((name, [REDUNDANCY_WITHOUT_DEXTROUS], f"{REDUNDANCY_DIR}/{name}_dextrous_null"))
    if context.robustness_study:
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
