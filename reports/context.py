"""What every section of the report sees: the `ReportContext` (options, and a cache of runs read
back from their folders) and the `Section` a section builder returns."""

from __future__ import annotations

import dataclasses
import pathlib
import sys
from collections.abc import Callable, Iterable, Sequence

from matplotlib.figure import Figure

from opspace.diagrams.run import run_scenario
from opspace.diagrams.scenario import load_scenario
from opspace.reports.runs import ScenarioRun, read_run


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
        """Simulates built-in scenario `name` with the context's then these overrides (cached),
        and reads the run back from its folder, `out_dir / (subdir or name)`: the pages see what
        the folder holds, as `opspace report RUN_DIR` does."""
        all_overrides = [*self.overrides, *overrides]
        key = (name, tuple(all_overrides))
        if key not in self._runs:
            folder = self.out_dir / (subdir or name)
            if key in self._simulated:  # simulated on the engine: its folder holds the results
                folder = self._simulated[key]
            else:
                scenario = load_scenario(name, all_overrides)
                self.say(f"running {name}" + (f" ({', '.join(overrides)})" if overrides else "") + f" -> {folder}")
                # A scenario's own run (no overrides) writes the replay its overview page links.
                run_scenario(scenario, folder, progress=self.progress, replay=not overrides)
            self._runs[key] = read_run(folder, label=label or name)
        return self._runs[key]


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
